//! MCAP record framing: the reader frames records itself and bounds every length by the bytes
//! actually present, so no input, however damaged, makes it panic or allocate beyond the
//! file's size (chunk decompression is capped by the chunk's declared size). Record bodies are
//! parsed with the `mcap` crate's `parse_record`, only for the record kinds whose parsing is
//! bounds-checked.

use super::LogError;
use mcap::records::{Record, op};
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::Path;

/// A message record.
pub(crate) struct RawMessage {
    pub(crate) channel_id: u16,
    pub(crate) sequence: u32,
    pub(crate) log_time: u64,
    pub(crate) publish_time: u64,
    pub(crate) data: Vec<u8>,
}

pub(super) const MAGIC: &[u8] = mcap::MAGIC;
/// Opcode, length and the 20-byte body of a footer record.
pub(super) const FOOTER_RECORD_BYTES: u64 = 1 + 8 + 20;
/// Largest chunk the reader decompresses, uncompressed.
pub(super) const MAX_CHUNK_BYTES: u64 = 1 << 30;
/// Largest record the reader reads: a chunk of the largest size plus its header, with room for
/// a compressor's worst case.
pub(super) const MAX_RECORD_BYTES: u64 = MAX_CHUNK_BYTES + (MAX_CHUNK_BYTES >> 7) + (1 << 20);

pub(super) fn file_length(path: &Path) -> Result<u64, LogError> {
    std::fs::metadata(path)
        .map(|metadata| metadata.len())
        .map_err(|error| LogError::io(path, "read the log segment", error))
}

/// Does the file end with a footer record and the closing magic?
pub(super) fn looks_complete(path: &Path) -> Result<bool, LogError> {
    let read_error = |error| LogError::io(path, "read the log segment", error);
    let mut file = File::open(path).map_err(read_error)?;
    let length = file.metadata().map_err(read_error)?.len();
    let tail_length = FOOTER_RECORD_BYTES + MAGIC.len() as u64;
    if length < MAGIC.len() as u64 + tail_length {
        return Ok(false);
    }
    file.seek(SeekFrom::Start(length - tail_length)).map_err(read_error)?;
    let mut tail = [0u8; (FOOTER_RECORD_BYTES as usize) + 8];
    file.read_exact(&mut tail).map_err(read_error)?;
    Ok(tail[0] == op::FOOTER && tail[1..9] == 20u64.to_le_bytes() && &tail[29..] == MAGIC)
}

/// What an incomplete file lacks at its end: the closing magic alone (the footer record is the
/// last thing in the file, followed by part of the magic or none of it), or summary and footer.
pub(super) fn missing_tail(path: &Path) -> Result<String, LogError> {
    let read_error = |error| LogError::io(path, "read the log segment", error);
    let mut file = File::open(path).map_err(read_error)?;
    let length = file.metadata().map_err(read_error)?.len();
    let tail_length = (FOOTER_RECORD_BYTES + MAGIC.len() as u64).min(length);
    file.seek(SeekFrom::Start(length - tail_length)).map_err(read_error)?;
    let mut tail = vec![0u8; tail_length as usize];
    file.read_exact(&mut tail).map_err(read_error)?;
    for kept in (0..MAGIC.len()).rev() {
        let footer_length = FOOTER_RECORD_BYTES as usize;
        if length < (MAGIC.len() + footer_length + kept) as u64 || tail.len() < footer_length + kept {
            continue;
        }
        let footer = &tail[tail.len() - kept - footer_length..tail.len() - kept];
        if footer[0] == op::FOOTER && footer[1..9] == 20u64.to_le_bytes() && tail[tail.len() - kept..] == MAGIC[..kept]
        {
            return Ok(format!(
                "summary and footer are complete but the closing magic after them is not ({kept} of its {} bytes)",
                MAGIC.len()
            ));
        }
    }
    Ok("no summary and footer".to_string())
}

/// Reads records sequentially, keeping the data and summary section CRCs.
pub(super) struct RecordSource {
    pub(super) reader: BufReader<File>,
    pub(super) offset: u64,
    pub(super) length: u64,
    pub(super) data_crc: crc32fast::Hasher,
    pub(super) summary_crc: crc32fast::Hasher,
    pub(super) in_summary: bool,
}

/// One framed record.
pub(super) struct RawRecord {
    pub(super) opcode: u8,
    pub(super) offset: u64,
    pub(super) body: Vec<u8>,
}

impl RecordSource {
    pub(super) fn read_exact(&mut self, buffer: &mut [u8]) -> Result<(), String> {
        self.reader.read_exact(buffer).map_err(|error| format!("read failed at byte {}: {error}", self.offset))?;
        self.offset += buffer.len() as u64;
        Ok(())
    }

    pub(super) fn hash(&mut self, bytes: &[u8]) {
        if self.in_summary {
            self.summary_crc.update(bytes);
        } else {
            self.data_crc.update(bytes);
        }
    }

    /// The next record; `Ok(None)` exactly at the end of the file.
    pub(super) fn next(&mut self) -> Result<Option<RawRecord>, String> {
        let offset = self.offset;
        let remaining = self.length - offset;
        if remaining == 0 {
            return Ok(None);
        }
        if remaining < 9 {
            return Err(format!("the file ends inside a record header at byte {offset}"));
        }
        let mut header = [0u8; 9];
        self.read_exact(&mut header)?;
        let opcode = header[0];
        let mut length_bytes = [0u8; 8];
        length_bytes.copy_from_slice(&header[1..]);
        let body_length = u64::from_le_bytes(length_bytes);
        if body_length > remaining - 9 {
            return Err(format!("the file ends inside a {} record that starts at byte {offset}", record_name(opcode)));
        }
        // The file's length alone does not bound a record: a sparse file can claim terabytes.
        if body_length > MAX_RECORD_BYTES {
            return Err(format!(
                "the {} record at byte {offset} claims {body_length} bytes, more than the {MAX_RECORD_BYTES} \
                 any squirm record can hold",
                record_name(opcode)
            ));
        }
        let mut body = vec![0u8; body_length as usize];
        self.read_exact(&mut body)?;
        if opcode == op::DATA_END {
            // The data section CRC stops before the data end record; the summary CRC starts
            // after it.
            self.in_summary = true;
        } else if opcode == op::FOOTER {
            self.summary_crc.update(&header);
            self.summary_crc.update(&body[..body.len().min(16)]);
        } else {
            self.hash(&header);
            self.hash(&body);
        }
        Ok(Some(RawRecord { opcode, offset, body }))
    }
}

pub(super) fn record_name(opcode: u8) -> String {
    match opcode {
        op::HEADER => "header".into(),
        op::FOOTER => "footer".into(),
        op::SCHEMA => "schema".into(),
        op::CHANNEL => "channel".into(),
        op::MESSAGE => "message".into(),
        op::CHUNK => "chunk".into(),
        op::MESSAGE_INDEX => "message index".into(),
        op::CHUNK_INDEX => "chunk index".into(),
        op::ATTACHMENT => "attachment".into(),
        op::ATTACHMENT_INDEX => "attachment index".into(),
        op::STATISTICS => "statistics".into(),
        op::METADATA => "metadata".into(),
        op::METADATA_INDEX => "metadata index".into(),
        op::SUMMARY_OFFSET => "summary offset".into(),
        op::DATA_END => "data end".into(),
        other => format!("opcode 0x{other:02x}"),
    }
}

/// Parse a record body with the `mcap` crate. Attachments are never handed over: the crate
/// slices their bodies without checking lengths first.
pub(super) fn parse(opcode: u8, offset: u64, body: &[u8]) -> Result<Record<'_>, String> {
    if matches!(opcode, op::ATTACHMENT) {
        return Err(format!("unexpected attachment record at byte {offset}"));
    }
    mcap::parse_record(opcode, body).map_err(|error| {
        format!(
            "{} record at byte {offset} does not parse: {}",
            record_name(opcode),
            super::one_line(&error.to_string())
        )
    })
}

pub(super) fn parse_message(offset: u64, body: &[u8]) -> Result<RawMessage, String> {
    match parse(op::MESSAGE, offset, body)? {
        Record::Message { header, data } => Ok(RawMessage {
            channel_id: header.channel_id,
            sequence: header.sequence,
            log_time: header.log_time,
            publish_time: header.publish_time,
            data: data.into_owned(),
        }),
        _ => Err(format!("bad message record at byte {offset}")),
    }
}
