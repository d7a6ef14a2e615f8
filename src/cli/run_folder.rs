//! The run folder as a resource: which files make a run, the advisory lock that gives one
//! process at a time the folder, and the move aside of an old run that `run --force` replaces.
//!
//! The lock is `DIR/squirm.lock`, locked with `flock` (through `File::try_lock`) and holding the
//! holder's pid for the messages. The kernel drops an `flock` when its holder dies however it
//! dies, so a crashed run never blocks its folder; the file itself is left in place, since
//! deleting a lock file races with a process that has just opened it.
//!
//! `--force` moves the old run's files into `DIR/replaced-run/` (renames within one folder: no
//! byte is copied and nothing is deleted) only after the new run's configuration, placement,
//! memory estimate and bodies have all passed, and the session deletes that folder once the new
//! run has written its first checkpoint. A new run that dies before then leaves the old one
//! there, whole.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use super::CliError;

/// The files and folders that make a run (and that `--force` replaces).
const RUN_ENTRIES: [&str; 4] = ["run.toml", "log", "checkpoints", "stats"];
/// Lock file name inside the run folder.
pub const LOCK_FILE: &str = "squirm.lock";
/// Where `--force` keeps the run it replaces until the new run's first checkpoint.
pub const REPLACED_RUN: &str = "replaced-run";

/// A run folder holds a run when any of its run files exist.
pub fn holds_run(dir: &Path) -> bool {
    ["run.toml", "log", "checkpoints"].iter().any(|name| dir.join(name).exists())
}

/// The exclusive lock of a run folder, held until this value is dropped (or the process ends).
#[derive(Debug)]
pub struct RunLock {
    _file: File,
}

/// Who holds the lock of `dir`, when someone does.
pub enum LockState {
    Free,
    /// Held by a live process; its pid when the lock file names one.
    Held(Option<u32>),
}

fn open_lock_file(dir: &Path) -> Result<File, CliError> {
    let path = dir.join(LOCK_FILE);
    OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(|e| CliError::Failure(format!("{}: cannot open the run folder's lock ({e})", path.display())))
}

fn holder_pid(file: &mut File) -> Option<u32> {
    let mut text = String::new();
    file.rewind().ok()?;
    file.read_to_string(&mut text).ok()?;
    text.trim().parse().ok()
}

fn in_use(dir: &Path, pid: Option<u32>) -> CliError {
    let holder = pid.map_or("another process".to_string(), |pid| format!("process {pid}"));
    CliError::Usage(format!(
        "{}: in use by {holder} (lock {}); wait for it to finish or stop it, then try again",
        dir.display(),
        dir.join(LOCK_FILE).display()
    ))
}

impl RunLock {
    /// Take the lock of `dir` (which must exist) at once, or refuse naming the holder.
    pub fn acquire(dir: &Path) -> Result<Self, CliError> {
        let mut file = open_lock_file(dir)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => return Err(in_use(dir, holder_pid(&mut file))),
            Err(TryLockError::Error(e)) => {
                return Err(CliError::Failure(format!("{}: cannot lock ({e})", dir.join(LOCK_FILE).display())));
            }
        }
        let path = dir.join(LOCK_FILE);
        let written = file.set_len(0).and_then(|()| {
            file.rewind()?;
            write!(file, "{}", std::process::id())?;
            file.flush()
        });
        written.map_err(|e| CliError::Failure(format!("{}: cannot write ({e})", path.display())))?;
        Ok(Self { _file: file })
    }
}

/// Whether a live process holds the lock of `dir`, without taking it for longer than the test.
pub fn lock_state(dir: &Path) -> LockState {
    let Ok(mut file) = File::open(dir.join(LOCK_FILE)) else {
        return LockState::Free;
    };
    match file.try_lock_shared() {
        Err(TryLockError::WouldBlock) => LockState::Held(holder_pid(&mut file)),
        _ => LockState::Free,
    }
}

/// A locked run folder and, after `--force`, the old run kept aside until the new run's first
/// checkpoint.
#[derive(Debug)]
pub struct Claim {
    _lock: RunLock,
    replaced: Option<PathBuf>,
}

impl Claim {
    /// Lock `dir`, which must exist, and clear the temporary files an interrupted write left
    /// there (under the lock no other process can be writing them).
    pub fn new(dir: &Path) -> Result<Self, CliError> {
        let lock = RunLock::acquire(dir)?;
        remove_stale_temporaries(dir);
        Ok(Self { _lock: lock, replaced: None })
    }

    /// Move the old run aside (see [`move_aside`]); it is deleted by [`Claim::checkpoint_written`].
    pub fn replace_old_run(&mut self, dir: &Path) -> Result<(), CliError> {
        self.replaced = Some(move_aside(dir)?);
        Ok(())
    }

    /// Where the run that `--force` replaced is kept, until the new run's first checkpoint.
    pub fn replaced_run(&self) -> Option<&Path> {
        self.replaced.as_deref()
    }

    /// The new run has a checkpoint: the old run it replaced can go. Failing to delete it loses
    /// nothing, so it is a warning.
    pub fn checkpoint_written(&mut self) {
        if let Some(aside) = self.replaced.take()
            && let Err(e) = std::fs::remove_dir_all(&aside)
        {
            eprintln!("warning: {}: cannot delete the replaced run ({e}); delete it by hand", aside.display());
        }
    }
}

/// Remove `checkpoints/.step-*.ckpt.tmp` and `log/*.repair.tmp`: half-written copies of files
/// whose final names were never given (a full disk, a kill), each named in a warning.
fn remove_stale_temporaries(dir: &Path) {
    for (folder, suffix) in [("checkpoints", ".ckpt.tmp"), ("log", ".repair.tmp")] {
        let Ok(entries) = std::fs::read_dir(dir.join(folder)) else { continue };
        for path in entries.flatten().map(|entry| entry.path()) {
            if path.to_str().is_some_and(|name| name.ends_with(suffix)) {
                match std::fs::remove_file(&path) {
                    Ok(()) => eprintln!("warning: removed {}, left by an interrupted write", path.display()),
                    Err(e) => eprintln!("warning: {}: cannot remove a stale temporary file ({e})", path.display()),
                }
            }
        }
    }
}

/// Move the old run of `dir` into `dir/replaced-run/`; the caller holds the lock. Refused when
/// that folder already holds a run kept by an earlier `--force` whose new run never reached a
/// checkpoint: which of the two is wanted is the user's call.
fn move_aside(dir: &Path) -> Result<PathBuf, CliError> {
    let aside = dir.join(REPLACED_RUN);
    if aside.exists() {
        return Err(CliError::Usage(format!(
            "{}: holds the run an earlier --force replaced (its new run never wrote a checkpoint); \
             move its files back into {} or delete it, then run again",
            aside.display(),
            dir.display()
        )));
    }
    std::fs::create_dir(&aside).map_err(|e| CliError::Failure(format!("{}: cannot create ({e})", aside.display())))?;
    for name in RUN_ENTRIES {
        let from = dir.join(name);
        if from.symlink_metadata().is_ok() {
            std::fs::rename(&from, aside.join(name)).map_err(|e| {
                CliError::Failure(format!("{}: cannot move into {} ({e})", from.display(), aside.display()))
            })?;
        }
    }
    Ok(aside)
}
