//! Hashed checkpoint files (layout in `schemas/checkpoint.md`): magic, format version, a JSON
//! header (step, time, configuration hash, state hash, part table, lengths) and its blake3
//! digest, then the zstd-compressed canonical state parts. Writing is atomic (temporary file in the same folder,
//! fsync, rename, fsync of the folder); reading checks magic, version and lengths before it
//! allocates, and the hash of every part before anything is used.

use std::fs;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::simulation::State;
use crate::simulation::serialize::state_parts;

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
/// is blake3 over the canonical parts of the model state (`simulation::serialize::state_parts`:
/// clock, velocity, pressure, previous convection, bodies) in order, each fed as its name, its
/// length (u64 LE) and its bytes; a [`LOG_SEQUENCES_PART`] among `parts` is left out, so the
/// hash does not depend on what was logged, and that part is covered by its own digest.
pub fn state_hash<'a>(parts: impl IntoIterator<Item = (&'a str, &'a [u8])>) -> blake3::Hash {
    let mut hasher = blake3::Hasher::new();
    for (name, bytes) in parts.into_iter().filter(|(name, _)| *name != LOG_SEQUENCES_PART) {
        hasher.update(name.as_bytes());
        hasher.update(&(bytes.len() as u64).to_le_bytes());
        hasher.update(bytes);
    }
    hasher.finalize()
}

/// The state hash of a state, as hex.
pub fn state_hash_of(state: &State) -> String {
    let parts = state_parts(state);
    state_hash(parts.iter().map(|(name, bytes)| (*name, bytes.as_slice()))).to_hex().to_string()
}

/// Serialize to bytes (header + compressed body); the header's state hash is computed here.
pub fn encode(step: u64, time: f64, config_hash: &str, parts: &[(&str, &[u8])]) -> Vec<u8> {
    // The parts go through one zstd stream instead of being concatenated first: a copy of the
    // whole state (56 bytes per cell) less at the peak of a run (issue 13).
    let mut encoder = zstd::stream::write::Encoder::new(Vec::new(), ZSTD_LEVEL).expect("zstd encoder");
    let entries = parts
        .iter()
        .map(|(name, bytes)| {
            encoder.write_all(bytes).expect("in-memory zstd compression does not fail");
            PartEntry {
                name: (*name).to_string(),
                length: bytes.len() as u64,
                blake3: blake3::hash(bytes).to_hex().to_string(),
            }
        })
        .collect();
    let body = encoder.finish().expect("in-memory zstd compression does not fail");
    let header = Header {
        step,
        time,
        config_hash: config_hash.to_string(),
        state_hash: state_hash(parts.iter().copied()).to_hex().to_string(),
        parts: entries,
        compressed_length: body.len() as u64,
        compressed_blake3: blake3::hash(&body).to_hex().to_string(),
        squirm_version: env!("CARGO_PKG_VERSION").to_string(),
    };
    let header_bytes = serde_json::to_vec(&header).expect("header serializes");
    let mut prefix = Vec::with_capacity(16 + header_bytes.len() + 32);
    prefix.extend_from_slice(MAGIC);
    prefix.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    prefix.extend_from_slice(&(header_bytes.len() as u32).to_le_bytes());
    prefix.extend_from_slice(&header_bytes);
    prefix.extend_from_slice(blake3::hash(&header_bytes).as_bytes());
    // The prefix goes in front of the body in the body's own buffer, not into a second copy of
    // the compressed state.
    let mut out = body;
    out.splice(0..0, prefix);
    out
}

/// Write atomically into `directory`; returns the final path.
pub fn write_atomic(directory: &Path, step: u64, bytes: &[u8]) -> Result<PathBuf, CheckpointError> {
    fs::create_dir_all(directory).map_err(io(directory))?;
    let path = directory.join(file_name(step));
    let temporary = directory.join(format!(".{}.tmp", file_name(step)));
    {
        let mut file = fs::File::create(&temporary).map_err(io(&temporary))?;
        file.write_all(bytes).map_err(io(&temporary))?;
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
    let raw_length: u64 = header.parts.iter().map(|p| p.length).fold(0u64, |sum, l| sum.saturating_add(l));
    // Stream the decompression, reading at most the declared length plus one byte, so a forged
    // length never allocates more than the data really holds.
    let mut raw = Vec::new();
    zstd::stream::read::Decoder::new(body)
        .map_err(io(path))?
        .take(raw_length.saturating_add(1))
        .read_to_end(&mut raw)
        .map_err(|e| corrupt(path, format!("compressed state is damaged ({e})")))?;
    if raw.len() as u64 != raw_length {
        return Err(corrupt(path, format!("state holds {} bytes, the header says {raw_length}", raw.len())));
    }
    let mut parts = Vec::with_capacity(header.parts.len());
    let mut offset = 0usize;
    for entry in &header.parts {
        let part = raw[offset..offset + entry.length as usize].to_vec();
        offset += entry.length as usize;
        if blake3::hash(&part).to_hex().as_str() != entry.blake3 {
            return Err(corrupt(path, format!("state part `{}` does not match its digest", entry.name)));
        }
        parts.push((entry.name.clone(), part));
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
