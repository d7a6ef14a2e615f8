//! [`repair_segment`], which `resume` runs on a torn segment: the segment rewritten as a valid,
//! indexed MCAP file holding every chunk the scan keeps, atomically, the original kept aside
//! while it still holds bytes of damaged chunks.

use super::LogError;
use super::framing::{RawMessage, file_length, looks_complete};
use super::scan::{BatchError, Mode, Tables, scan_segment, verify_segment};
use super::writer::segment_options;
use mcap::records::MessageHeader;
use serde::Serialize;
use std::collections::BTreeSet;
use std::fs::File;
use std::path::{Path, PathBuf};

/// What [`repair_segment`] did.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct RepairReport {
    pub path: PathBuf,
    /// The segment was already complete and valid; nothing was rewritten.
    pub already_complete: bool,
    pub chunks_kept: u64,
    pub messages_kept: u64,
    pub bytes_before: u64,
    pub bytes_after: u64,
    /// What the torn tail held that could not be kept.
    pub dropped: Option<String>,
    /// Damaged chunks skipped (every chunk that verifies is kept).
    pub damaged_chunks: u64,
    /// The original file, kept as `*.mcap.torn` when damaged chunks were skipped.
    pub kept_original: Option<PathBuf>,
}

/// Rewrite a torn segment (one without summary and footer) as a valid, indexed MCAP file
/// holding its metadata, channels and every chunk that verifies. Atomic: the new file is
/// written beside it, synced, and renamed over it. A complete segment is only verified, never rewritten.
pub fn repair_segment(path: &Path) -> Result<RepairReport, LogError> {
    let bytes_before = file_length(path)?;
    if looks_complete(path)? {
        let report = verify_segment(path)?;
        return Ok(RepairReport {
            path: path.to_path_buf(),
            already_complete: true,
            chunks_kept: report.chunks,
            messages_kept: report.messages,
            bytes_before,
            bytes_after: bytes_before,
            dropped: None,
            damaged_chunks: 0,
            kept_original: None,
        });
    }
    let name = path.file_name().map(|name| name.to_string_lossy().into_owned()).unwrap_or_default();
    let temporary = path.with_file_name(format!("{name}.repair.tmp"));
    let mut output = RepairOutput::create(&temporary)?;
    let written =
        scan_segment(path, Mode::Read, &mut |tables, batch| output.write_batch(tables, batch)).and_then(|scan| {
            output.declare(&scan.tables).map_err(BatchError::into_log_error(&temporary))?;
            Ok(scan)
        });
    let (chunks_kept, messages_kept) = (output.chunks, output.messages);
    let scan = match written.and_then(|scan| output.finish().map(|()| scan)) {
        Ok(scan) => scan,
        Err(error) => {
            // Best effort: the torn segment itself is untouched, only the partial repair goes.
            let _ = std::fs::remove_file(&temporary);
            return Err(error);
        }
    };
    // The original stays reachable as `*.mcap.torn` (a second name, so the segment's own name
    // never goes missing) until the repaired file has replaced it; it is kept for good when
    // damaged chunks were skipped, since only it still holds their bytes.
    let original = path.with_file_name(format!("{name}.torn"));
    let keep_original = |error| LogError::io(&original, "keep the torn segment", error);
    match std::fs::remove_file(&original) {
        Err(error) if error.kind() != std::io::ErrorKind::NotFound => return Err(keep_original(error)),
        _ => {}
    }
    std::fs::hard_link(path, &original).map_err(keep_original)?;
    std::fs::rename(&temporary, path)
        .map_err(|error| LogError::io(path, "replace the torn segment with its repair", error))?;
    if let Some(parent) = path.parent().filter(|parent| !parent.as_os_str().is_empty()) {
        File::open(parent)
            .and_then(|folder| folder.sync_all())
            .map_err(|error| LogError::io(parent, "sync the log folder", error))?;
    }
    let kept_original = if scan.damaged.is_empty() {
        std::fs::remove_file(&original).map_err(keep_original)?;
        None
    } else {
        Some(original)
    };
    Ok(RepairReport {
        path: path.to_path_buf(),
        already_complete: false,
        chunks_kept,
        messages_kept,
        bytes_before,
        bytes_after: file_length(path)?,
        dropped: scan.warning,
        damaged_chunks: scan.damaged.len() as u64,
        kept_original,
    })
}

/// The repaired file being written.
struct RepairOutput {
    path: PathBuf,
    writer: mcap::Writer<std::io::BufWriter<File>>,
    metadata_written: usize,
    schemas: BTreeSet<u16>,
    channels: BTreeSet<u16>,
    chunks: u64,
    messages: u64,
}

impl RepairOutput {
    fn create(path: &Path) -> Result<Self, LogError> {
        let file = File::create(path).map_err(|error| LogError::io(path, "create the repaired segment", error))?;
        let writer = segment_options(env!("CARGO_PKG_VERSION"))
            .create(std::io::BufWriter::new(file))
            .map_err(|error| LogError::mcap(path, error))?;
        Ok(RepairOutput {
            path: path.to_path_buf(),
            writer,
            metadata_written: 0,
            schemas: BTreeSet::new(),
            channels: BTreeSet::new(),
            chunks: 0,
            messages: 0,
        })
    }

    /// Write the metadata, schemas and channels not yet written, keeping their ids.
    fn declare(&mut self, tables: &Tables) -> Result<(), BatchError> {
        let fatal = |error| BatchError::Fatal(LogError::mcap(&self.path, error));
        for metadata in &tables.metadata[self.metadata_written..] {
            self.writer.write_metadata(metadata).map_err(fatal)?;
        }
        self.metadata_written = tables.metadata.len();
        let mut declared = false;
        for (id, schema) in &tables.schemas {
            if self.schemas.insert(*id) {
                self.writer.add_schema_with_id(*id, &schema.name, &schema.encoding, &schema.data).map_err(fatal)?;
                declared = true;
            }
        }
        for (id, channel) in &tables.channels {
            if self.channels.insert(*id) {
                self.writer
                    .add_channel_with_id(
                        *id,
                        channel.schema_id,
                        &channel.topic,
                        &channel.message_encoding,
                        &channel.metadata,
                    )
                    .map_err(fatal)?;
                declared = true;
            }
        }
        if declared {
            self.writer.flush().map_err(fatal)?;
        }
        Ok(())
    }

    /// One complete chunk of the torn file becomes one chunk of the repair.
    fn write_batch(&mut self, tables: &Tables, batch: &[RawMessage]) -> Result<(), BatchError> {
        self.declare(tables)?;
        for message in batch {
            let header = MessageHeader {
                channel_id: message.channel_id,
                sequence: message.sequence,
                log_time: message.log_time,
                publish_time: message.publish_time,
            };
            self.writer
                .write_to_known_channel(&header, &message.data)
                .map_err(|error| BatchError::Fatal(LogError::mcap(&self.path, error)))?;
        }
        self.writer.flush().map_err(|error| BatchError::Fatal(LogError::mcap(&self.path, error)))?;
        self.chunks += 1;
        self.messages += batch.len() as u64;
        Ok(())
    }

    fn finish(mut self) -> Result<(), LogError> {
        self.writer.finish().map_err(|error| LogError::mcap(&self.path, error))?;
        let file = self
            .writer
            .into_inner()
            .into_inner()
            .map_err(|error| LogError::io(&self.path, "write the repaired segment", error.into_error()))?;
        file.sync_all().map_err(|error| LogError::io(&self.path, "sync the repaired segment", error))
    }
}
