//! Hashed checkpoint files (layout in `schemas/checkpoint.md`): magic, format version, a JSON
//! header (step, time, configuration hash, state hash, part table, lengths) and its blake3
//! digest, then the zstd-compressed canonical state parts. Writing streams the state through the
//! digests and the compressor a piece at a time (no copy of the state in memory) and is atomic
//! (temporary file in the same folder, fsync, rename, fsync of the folder); reading checks
//! magic, version and lengths before it allocates, and the hash of every part before anything
//! is used.

use std::fs;
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::simulation::State;
use crate::simulation::serialize::{PartSink, write_parts};

/// First bytes of every checkpoint.
pub const MAGIC: &[u8; 8] = b"SQRMCKPT";
/// Format version; files of another version are refused. Version 2: the state hash leaves out
/// the log's sequence counters (version 1 hashed them too).
pub const FORMAT_VERSION: u32 = 2;
/// Name of the part holding the log's per-channel sequence counters: bookkeeping of the log
/// that a resume continues, not state of the model, so outside the state hash.
pub const LOG_SEQUENCES_PART: &str = "log_sequences";
/// Largest header accepted (a forged length guard).
const MAX_HEADER_BYTES: u32 = 1 << 20;
/// Compression level: fast, since checkpoints are frequent.
const ZSTD_LEVEL: i32 = 3;

/// One named part of the state with its own digest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartEntry {
    pub name: String,
    pub length: u64,
    pub blake3: String,
}

/// The header of a checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Header {
    pub step: u64,
    pub time: f64,
    /// blake3 of the resolved configuration text (`run.toml`).
    pub config_hash: String,
    /// The state hash of the parts ([`state_hash`]).
    pub state_hash: String,
    pub parts: Vec<PartEntry>,
    /// Bytes of the compressed body that follows the header.
    pub compressed_length: u64,
    /// blake3 of the compressed body: every byte of the file is covered by a digest.
    pub compressed_blake3: String,
    pub squirm_version: String,
}

/// A checkpoint read and verified.
#[derive(Debug, Clone)]
pub struct Checkpoint {
    pub header: Header,
    pub parts: Vec<(String, Vec<u8>)>,
}

/// A checkpoint fault, naming the file.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("{path}: {message}")]
    Corrupt { path: PathBuf, message: String },
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
}

fn corrupt(path: &Path, message: impl Into<String>) -> CheckpointError {
    CheckpointError::Corrupt { path: path.to_path_buf(), message: message.into() }
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> CheckpointError + '_ {
    move |source| CheckpointError::Io { path: path.to_path_buf(), source }
}

/// File name of the checkpoint of `step`.
pub fn file_name(step: u64) -> String {
    format!("step-{step:08}.ckpt")
}

/// Path of the checkpoint of `step` in the run folder `run_dir`.
pub fn path_of(run_dir: &Path, step: u64) -> PathBuf {
    run_dir.join("checkpoints").join(file_name(step))
}

/// The state hash, the one number that says two runs are in the same state: what `squirm hash`
/// prints, what a checkpoint header carries and what `runs/regression/golden.json` keeps. It
/// is blake3 over the canonical parts of the model state (`simulation::serialize::write_parts`:
/// clock, velocity, pressure, previous convection, bodies) in order, each fed as its name, its
/// length (u64 LE) and its bytes; a [`LOG_SEQUENCES_PART`] is left out, so the hash does not
/// depend on what was logged, and that part is covered by its own digest.
#[derive(Default)]
pub struct StateHasher {
    hasher: blake3::Hasher,
    skipping: bool,
}

impl StateHasher {
    pub fn finalize(&self) -> blake3::Hash {
        self.hasher.finalize()
    }
}

impl PartSink for StateHasher {
    fn begin_part(&mut self, name: &str, length: u64) {
        self.skipping = name == LOG_SEQUENCES_PART;
        if !self.skipping {
            self.hasher.update(name.as_bytes());
            self.hasher.update(&length.to_le_bytes());
        }
    }
    fn write(&mut self, bytes: &[u8]) {
        if !self.skipping {
            self.hasher.update(bytes);
        }
    }
}

/// The state hash ([`StateHasher`]) of parts held in memory.
pub fn state_hash<'a>(parts: impl IntoIterator<Item = (&'a str, &'a [u8])>) -> blake3::Hash {
    let mut hasher = StateHasher::default();
    for (name, bytes) in parts {
        hasher.part(name, bytes);
    }
    hasher.finalize()
}

/// The state hash of a state, as hex.
pub fn state_hash_of(state: &State) -> String {
    let mut hasher = StateHasher::default();
    write_parts(state, &mut hasher);
    hasher.finalize().to_hex().to_string()
}

/// Passes bytes on to `inner`, counting and hashing them.
struct HashingWriter<W> {
    inner: W,
    hasher: blake3::Hasher,
    length: u64,
}

impl<W: Write> Write for HashingWriter<W> {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        let written = self.inner.write(bytes)?;
        self.hasher.update(&bytes[..written]);
        self.length += written as u64;
        Ok(written)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// The header's account of a body: the part table, the state hash, the compressed length and
/// digest, all taken while the parts stream through [`BodyWriter`].
struct BodySummary {
    parts: Vec<PartEntry>,
    state_hash: String,
    compressed_length: u64,
    compressed_blake3: String,
}

/// Compresses the parts streamed into it (one zstd frame of their concatenation) into `W`,
/// digesting every part, the state and the compressed bytes on the way. The first I/O error is
/// kept and returned by [`BodyWriter::finish`] (a sink cannot fail mid-part).
struct BodyWriter<W: Write> {
    encoder: zstd::stream::write::Encoder<'static, HashingWriter<W>>,
    parts: Vec<PartEntry>,
    part_hasher: blake3::Hasher,
    part_written: u64,
    state_hasher: StateHasher,
    error: Option<std::io::Error>,
}

impl<W: Write> BodyWriter<W> {
    fn new(inner: W) -> std::io::Result<Self> {
        let sink = HashingWriter { inner, hasher: blake3::Hasher::new(), length: 0 };
        Ok(Self {
            encoder: zstd::stream::write::Encoder::new(sink, ZSTD_LEVEL)?,
            parts: Vec::new(),
            part_hasher: blake3::Hasher::new(),
            part_written: 0,
            state_hasher: StateHasher::default(),
            error: None,
        })
    }

    /// Seal the open part's entry with its digest.
    fn close_part(&mut self) {
        if let Some(entry) = self.parts.last_mut()
            && entry.blake3.is_empty()
        {
            assert_eq!(self.part_written, entry.length, "state part `{}` announced another length", entry.name);
            entry.blake3 = self.part_hasher.finalize().to_hex().to_string();
            self.part_hasher.reset();
            self.part_written = 0;
        }
    }

    fn finish(mut self) -> std::io::Result<(BodySummary, W)> {
        self.close_part();
        if let Some(error) = self.error {
            return Err(error);
        }
        let sink = self.encoder.finish()?;
        let summary = BodySummary {
            parts: self.parts,
            state_hash: self.state_hasher.finalize().to_hex().to_string(),
            compressed_length: sink.length,
            compressed_blake3: sink.hasher.finalize().to_hex().to_string(),
        };
        Ok((summary, sink.inner))
    }
}

impl<W: Write> PartSink for BodyWriter<W> {
    fn begin_part(&mut self, name: &str, length: u64) {
        self.close_part();
        self.parts.push(PartEntry { name: name.to_string(), length, blake3: String::new() });
        self.state_hasher.begin_part(name, length);
    }
    fn write(&mut self, bytes: &[u8]) {
        self.part_hasher.update(bytes);
        self.part_written += bytes.len() as u64;
        self.state_hasher.write(bytes);
        if self.error.is_none()
            && let Err(error) = self.encoder.write_all(bytes)
        {
            self.error = Some(error);
        }
    }
}

/// Magic, version, header length, the header and its digest: what precedes the body.
fn prefix(header: &Header) -> Vec<u8> {
    let header_bytes = serde_json::to_vec(header).expect("header serializes");
    let mut prefix = Vec::with_capacity(16 + header_bytes.len() + HEADER_DIGEST_BYTES);
    prefix.extend_from_slice(MAGIC);
    prefix.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    prefix.extend_from_slice(&(header_bytes.len() as u32).to_le_bytes());
    prefix.extend_from_slice(&header_bytes);
    prefix.extend_from_slice(blake3::hash(&header_bytes).as_bytes());
    prefix
}

/// Write the checkpoint of `step` atomically into `directory`, the parts coming from
/// `write_parts` (the state's, then [`LOG_SEQUENCES_PART`]); returns the final path.
///
/// The header comes first in the file but holds the body's length and digest, known only once
/// the body is compressed: the body goes into a scratch file, unlinked as soon as it is open
/// (a crash leaves nothing of it; its errors name the temporary file it is part of), then is
/// copied behind the header in the kernel. So neither the state nor its compressed form is
/// held in memory (issue 13), and the bytes are those the in-memory writer made before.
pub fn write_atomic(
    directory: &Path,
    step: u64,
    time: f64,
    config_hash: &str,
    write_parts: impl FnOnce(&mut dyn PartSink),
) -> Result<PathBuf, CheckpointError> {
    fs::create_dir_all(directory).map_err(io(directory))?;
    let path = directory.join(file_name(step));
    let temporary = directory.join(format!(".{}.tmp", file_name(step)));
    let scratch = fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(true)
        .open(&temporary)
        .and_then(|file| fs::remove_file(&temporary).map(|()| file))
        .map_err(io(&temporary))?;
    let mut body = BodyWriter::new(scratch).map_err(io(&temporary))?;
    write_parts(&mut body);
    let (summary, mut scratch) = body.finish().map_err(io(&temporary))?;
    let header = Header {
        step,
        time,
        config_hash: config_hash.to_string(),
        state_hash: summary.state_hash,
        parts: summary.parts,
        compressed_length: summary.compressed_length,
        compressed_blake3: summary.compressed_blake3,
        squirm_version: env!("CARGO_PKG_VERSION").to_string(),
    };
    {
        let mut file = fs::File::create(&temporary).map_err(io(&temporary))?;
        file.write_all(&prefix(&header)).map_err(io(&temporary))?;
        scratch.rewind().map_err(io(&temporary))?;
        let copied = std::io::copy(&mut scratch, &mut file).map_err(io(&temporary))?;
        if copied != header.compressed_length {
            return Err(corrupt(&temporary, format!("copied {copied} of {} body bytes", header.compressed_length)));
        }
        file.sync_all().map_err(io(&temporary))?;
    }
    fs::rename(&temporary, &path).map_err(io(&path))?;
    fs::File::open(directory).and_then(|d| d.sync_all()).map_err(io(directory))?;
    Ok(path)
}

/// Read the header only (magic, version, header length checked).
pub fn read_header(path: &Path) -> Result<Header, CheckpointError> {
    let mut file = fs::File::open(path).map_err(io(path))?;
    let mut prefix = [0u8; 16];
    file.read_exact(&mut prefix).map_err(|_| corrupt(path, "too short to be a checkpoint"))?;
    let header_length = check_prefix(path, &prefix)?;
    let mut header_bytes = vec![0u8; header_length as usize + HEADER_DIGEST_BYTES];
    file.read_exact(&mut header_bytes).map_err(|_| corrupt(path, "truncated inside the header"))?;
    parse_header(path, &header_bytes)
}

/// Bytes of the blake3 digest that follows the header.
const HEADER_DIGEST_BYTES: usize = 32;
/// Most bytes a part's buffer grows by at a time while it is decompressed.
const DECODE_STEP_BYTES: u64 = 1 << 26;

fn check_prefix(path: &Path, prefix: &[u8; 16]) -> Result<u32, CheckpointError> {
    if &prefix[..8] != MAGIC {
        return Err(corrupt(path, "not a squirm checkpoint (bad magic bytes)"));
    }
    let version = u32::from_le_bytes(prefix[8..12].try_into().expect("4 bytes"));
    if version != FORMAT_VERSION {
        return Err(corrupt(path, format!("checkpoint format version {version}, this squirm reads {FORMAT_VERSION}")));
    }
    let header_length = u32::from_le_bytes(prefix[12..16].try_into().expect("4 bytes"));
    if header_length == 0 || header_length > MAX_HEADER_BYTES {
        return Err(corrupt(path, format!("header length {header_length} is not plausible")));
    }
    Ok(header_length)
}

/// Parse header bytes followed by their digest, checking the digest first.
fn parse_header(path: &Path, bytes: &[u8]) -> Result<Header, CheckpointError> {
    let (header, digest) = bytes.split_at(bytes.len() - HEADER_DIGEST_BYTES);
    if blake3::hash(header).as_bytes() != digest {
        return Err(corrupt(path, "header does not match its digest"));
    }
    serde_json::from_slice(header).map_err(|e| corrupt(path, format!("unreadable header ({e})")))
}

/// Read and verify a checkpoint: every length, every part digest and the state hash.
pub fn read(path: &Path) -> Result<Checkpoint, CheckpointError> {
    let bytes = fs::read(path).map_err(io(path))?;
    decode(path, &bytes)
}

/// Verify and decode checkpoint bytes (`path` only names them in errors).
pub fn decode(path: &Path, bytes: &[u8]) -> Result<Checkpoint, CheckpointError> {
    if bytes.len() < 16 {
        return Err(corrupt(path, "too short to be a checkpoint"));
    }
    let header_length = check_prefix(path, bytes[..16].try_into().expect("16 bytes"))? as usize;
    let body_start = 16 + header_length + HEADER_DIGEST_BYTES;
    if bytes.len() < body_start {
        return Err(corrupt(path, "truncated inside the header"));
    }
    let header = parse_header(path, &bytes[16..body_start])?;
    let body = &bytes[body_start..];
    if body.len() as u64 != header.compressed_length {
        return Err(corrupt(
            path,
            format!(
                "body is {} bytes, the header says {} (truncated or appended)",
                body.len(),
                header.compressed_length
            ),
        ));
    }
    if blake3::hash(body).to_hex().as_str() != header.compressed_blake3 {
        return Err(corrupt(path, "compressed state does not match its digest"));
    }
    // Decompress part by part, each read in bounded steps up to its declared length, so a
    // forged length allocates at most one step more than the data really holds.
    let mut decoder = zstd::stream::read::Decoder::new(body).map_err(io(path))?;
    let damaged = |e: std::io::Error| corrupt(path, format!("compressed state is damaged ({e})"));
    let mut parts = Vec::with_capacity(header.parts.len());
    for entry in &header.parts {
        let mut part = Vec::new();
        while (part.len() as u64) < entry.length {
            let step = (entry.length - part.len() as u64).min(DECODE_STEP_BYTES) as usize;
            part.reserve_exact(step);
            let read = (&mut decoder).take(step as u64).read_to_end(&mut part).map_err(damaged)?;
            if read < step {
                break;
            }
        }
        if part.len() as u64 != entry.length {
            return Err(corrupt(
                path,
                format!("state part `{}` holds {} bytes, the header says {}", entry.name, part.len(), entry.length),
            ));
        }
        if blake3::hash(&part).to_hex().as_str() != entry.blake3 {
            return Err(corrupt(path, format!("state part `{}` does not match its digest", entry.name)));
        }
        parts.push((entry.name.clone(), part));
    }
    if decoder.read(&mut [0u8; 1]).map_err(damaged)? != 0 {
        return Err(corrupt(path, "the state holds more bytes than the header's parts"));
    }
    let hash = state_hash(parts.iter().map(|(n, b)| (n.as_str(), b.as_slice())));
    if hash.to_hex().as_str() != header.state_hash {
        return Err(corrupt(path, "state hash does not match the header"));
    }
    Ok(Checkpoint { header, parts })
}

/// Checkpoint files of a run folder, newest (highest step) first.
pub fn list(directory: &Path) -> Vec<(u64, PathBuf)> {
    let mut found: Vec<(u64, PathBuf)> = fs::read_dir(directory)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|entry| {
            let name = entry.file_name().into_string().ok()?;
            let step = name.strip_prefix("step-")?.strip_suffix(".ckpt")?.parse().ok()?;
            Some((step, entry.path()))
        })
        .collect();
    found.sort_by_key(|entry| std::cmp::Reverse(entry.0));
    found
}

/// Delete all but the newest `keep` checkpoints.
pub fn prune(directory: &Path, keep: usize) -> Result<(), CheckpointError> {
    for (_, path) in list(directory).into_iter().skip(keep) {
        fs::remove_file(&path).map_err(io(&path))?;
    }
    Ok(())
}
