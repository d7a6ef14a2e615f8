//! Scanning a segment record by record, as replay reads it ([`Mode::Read`]) or as `verify`
//! checks it ([`Mode::Verify`]): definitions collected into [`Tables`], every complete chunk's
//! messages handed on as one batch, and for verify the data and summary CRCs, statistics and
//! chunk indexes checked against what the file holds.
//!
//! A segment that ends with a footer and the closing magic is complete, and any fault in it
//! is an error: the file is corrupt. A segment without them is torn: it is read up to its last
//! complete chunk (a chunk is taken whole or not at all), skipping any chunk in between that
//! fails its checks, and a warning says what was dropped. A writer that stopped early leaves a
//! file that ends inside a record (the torn tail); a damaged chunk with valid data after it is
//! something else, damage to the file, and the warning and `verify` say so.

use super::LogError;
use super::decode::{ChannelCounts, Decoded, decode_message};
use super::framing::{
    MAGIC, MAX_CHUNK_BYTES, RawMessage, RawRecord, RecordSource, looks_complete, missing_tail, parse, parse_message,
    record_name,
};
use super::reader::{ChannelReport, SegmentReport};
use mcap::records::{Metadata, Record, op};
use std::collections::{BTreeMap, BTreeSet};
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

/// Check that `path` is a complete, valid MCAP segment: magic, records, chunk CRCs, data and
/// summary CRCs, statistics and chunk indexes agreeing with the data, footer; and that every
/// message parses as its channel's JSON (squirm channels as their record type).
pub fn verify_segment(path: &Path) -> Result<SegmentReport, LogError> {
    let mut counts = ChannelCounts::default();
    let scan = scan_segment(path, Mode::Verify, &mut |tables, batch| {
        for message in batch {
            let channel = tables.channel(message.channel_id)?;
            let item = decode_message(tables, channel, message)?;
            counts.add(message.channel_id, item.as_ref().and_then(Decoded::step));
        }
        Ok(())
    })?;
    Ok(counts.report(path, &scan))
}

/// A schema record.
pub(crate) struct SchemaEntry {
    pub(crate) name: String,
    pub(crate) encoding: String,
    pub(crate) data: Vec<u8>,
}

/// A channel record.
pub(crate) struct ChannelEntry {
    pub(crate) schema_id: u16,
    pub(crate) topic: String,
    pub(crate) message_encoding: String,
    pub(crate) metadata: BTreeMap<String, String>,
}

/// Schemas, channels and metadata seen so far.
#[derive(Default)]
pub(crate) struct Tables {
    pub(crate) schemas: BTreeMap<u16, SchemaEntry>,
    pub(crate) channels: BTreeMap<u16, ChannelEntry>,
    pub(crate) metadata: Vec<Metadata>,
}

impl Tables {
    pub(crate) fn channel(&self, id: u16) -> Result<&ChannelEntry, BatchError> {
        self.channels.get(&id).ok_or_else(|| BatchError::Invalid(format!("a message refers to unknown channel {id}")))
    }
}

/// Why a batch of messages was refused.
pub(crate) enum BatchError {
    /// The content is wrong: a fault of the file (an error, or the end of a torn segment).
    Invalid(String),
    /// Something else failed (writing a repair): always an error.
    Fatal(LogError),
}

impl BatchError {
    pub(super) fn into_log_error(path: &Path) -> impl Fn(BatchError) -> LogError + '_ {
        move |error| match error {
            BatchError::Invalid(reason) => LogError::corrupt(path, reason),
            BatchError::Fatal(error) => error,
        }
    }
}

/// Receives each batch of messages: a complete chunk, or one message outside chunks.
pub(crate) type BatchSink<'a> = dyn FnMut(&Tables, &[RawMessage]) -> Result<(), BatchError> + 'a;

/// How strict the scan is.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Mode {
    /// Faults of a complete segment are errors; a torn segment is read up to its last
    /// complete chunk.
    Read,
    /// The segment must be complete, with every CRC, index and count right.
    Verify,
}

/// What a scan found.
pub(crate) struct Scan {
    pub(crate) tables: Tables,
    pub(crate) complete: bool,
    pub(crate) bytes: u64,
    pub(crate) chunks: u64,
    pub(crate) messages: u64,
    pub(crate) warning: Option<String>,
    /// Damaged chunks of a torn segment that were skipped, one description each.
    pub(crate) damaged: Vec<String>,
    /// How many of the first `damaged` have valid data after them: damage to the file, which a
    /// writer that stopped early does not leave.
    pub(crate) corrupted: usize,
}

impl Scan {
    /// The report of the segment at `path` that this scan read, with its `channels`.
    pub(crate) fn report(&self, path: &Path, channels: BTreeMap<String, ChannelReport>) -> SegmentReport {
        SegmentReport {
            path: path.to_path_buf(),
            complete: self.complete,
            bytes: self.bytes,
            chunks: self.chunks,
            messages: self.messages,
            version: self.version(),
            channels,
            warning: self.warning.clone(),
            corrupted_chunks: self.corrupted as u64,
        }
    }

    /// squirm version from the `squirm` metadata record.
    pub(crate) fn version(&self) -> Option<String> {
        self.tables
            .metadata
            .iter()
            .find(|metadata| metadata.name == "squirm")
            .and_then(|metadata| metadata.metadata.get("version").cloned())
    }
}

/// What the summary section said, for the verify checks.
#[derive(Default)]
struct SummaryFacts {
    statistics: Option<mcap::records::Statistics>,
    chunk_index_offsets: Vec<u64>,
    first_record: Option<u64>,
}

/// Scan a segment record by record, handing every complete chunk's messages (or a message
/// outside chunks) to `on_batch` as one batch.
pub(crate) fn scan_segment(path: &Path, mode: Mode, on_batch: &mut BatchSink<'_>) -> Result<Scan, LogError> {
    let read_error = |error| LogError::io(path, "read the log segment", error);
    let file = File::open(path).map_err(read_error)?;
    let length = file.metadata().map_err(read_error)?.len();
    let complete_tail = looks_complete(path)?;
    let mut source = RecordSource {
        reader: BufReader::with_capacity(1 << 20, file),
        offset: 0,
        length,
        data_crc: crc32fast::Hasher::new(),
        summary_crc: crc32fast::Hasher::new(),
        in_summary: false,
    };
    let mut scan = Scan {
        tables: Tables::default(),
        complete: false,
        bytes: length,
        chunks: 0,
        messages: 0,
        warning: None,
        damaged: Vec::new(),
        corrupted: 0,
    };
    let magic_present = (length as usize).min(MAGIC.len());
    let mut magic = vec![0u8; magic_present];
    source.read_exact(&mut magic).map_err(|reason| LogError::corrupt(path, reason))?;
    source.data_crc.update(&magic);
    if magic[..] != MAGIC[..magic_present] {
        return Err(LogError::NotMcap { path: path.to_path_buf() });
    }
    if mode == Mode::Verify && !complete_tail {
        let missing = missing_tail(path)?;
        let read = scan_segment(path, Mode::Read, &mut |_, _| Ok(()))?;
        let what = if read.corrupted == 0 {
            format!("torn: the writing process stopped early ({missing}); `squirm resume` repairs the segment")
        } else {
            format!(
                "corrupt: {}; it also has {missing}; `squirm resume` keeps every chunk that verifies and the \
                 original beside it as .torn",
                corruption(&read)
            )
        };
        return Err(LogError::corrupt(path, what));
    }
    // In a torn segment, a chunk that fails its checks is skipped and reading goes on: the
    // records after it are framed by their own lengths and carry their own CRCs, so every chunk
    // that verifies is kept. In a complete segment any fault is corruption.
    let skip_damaged = mode == Mode::Read && !complete_tail;
    let outcome = scan_records(&mut source, mode, skip_damaged, &mut scan, on_batch);
    match outcome {
        Ok(()) => {
            scan.complete = true;
            Ok(scan)
        }
        Err(BatchError::Fatal(error)) => Err(error),
        Err(BatchError::Invalid(reason)) if complete_tail || mode == Mode::Verify => {
            Err(LogError::corrupt(path, reason))
        }
        Err(BatchError::Invalid(reason)) => {
            let missing = missing_tail(path)?;
            let kept = format!(
                "kept {} complete chunks with {} messages, dropped bytes {}..{}: {reason}",
                scan.chunks,
                scan.messages,
                source.offset.min(length),
                length
            );
            let at_the_end = &scan.damaged[scan.corrupted..];
            let damaged_at_the_end = match at_the_end.len() {
                0 => String::new(),
                count => format!("; skipped {count} damaged chunks at the end: {}", at_the_end.join("; ")),
            };
            let path = path.display();
            scan.warning = Some(if scan.corrupted == 0 {
                format!(
                    "{path}: torn segment (the writing process stopped early: {missing}): {kept}{damaged_at_the_end}"
                )
            } else {
                format!(
                    "{path}: corrupt segment: {}; it also has {missing}: {kept}{damaged_at_the_end}",
                    corruption(&scan)
                )
            });
            Ok(scan)
        }
    }
}

fn scan_records(
    source: &mut RecordSource,
    mode: Mode,
    skip_damaged: bool,
    scan: &mut Scan,
    on_batch: &mut BatchSink<'_>,
) -> Result<(), BatchError> {
    let invalid = BatchError::Invalid;
    if source.length < MAGIC.len() as u64 {
        return Err(invalid(format!("the file ends inside the opening magic ({} bytes)", source.length)));
    }
    let mut chunk_offsets = BTreeSet::new();
    let mut message_counts: BTreeMap<u16, u64> = BTreeMap::new();
    let mut summary = SummaryFacts::default();
    let mut seen_header = false;
    let mut data_end = false;
    loop {
        let Some(record) = source.next().map_err(invalid)? else {
            return Err(invalid(format!("the file ends after byte {} without a footer", source.offset)));
        };
        let RawRecord { opcode, offset, body } = record;
        if !seen_header {
            if opcode != op::HEADER {
                return Err(invalid("the first record is not a header".into()));
            }
            parse(opcode, offset, &body).map_err(invalid)?;
            seen_header = true;
            continue;
        }
        if data_end {
            summary.first_record.get_or_insert(offset);
        }
        match opcode {
            op::SCHEMA | op::CHANNEL => {
                let record = parse(opcode, offset, &body).map_err(invalid)?;
                add_definition(&mut scan.tables, record, data_end).map_err(invalid)?;
            }
            op::MESSAGE | op::CHUNK if data_end => {
                return Err(invalid(format!("{} record in the summary section at byte {offset}", record_name(opcode))));
            }
            op::MESSAGE => {
                let message = parse_message(offset, &body).map_err(invalid)?;
                scan.tables.channel(message.channel_id)?;
                on_batch(&scan.tables, std::slice::from_ref(&message))?;
                *message_counts.entry(message.channel_id).or_default() += 1;
                scan.messages += 1;
                scan.corrupted = scan.damaged.len();
            }
            op::CHUNK => {
                let messages = match read_chunk(&mut scan.tables, offset, &body) {
                    Ok(messages) => messages,
                    Err(reason) if skip_damaged => {
                        scan.damaged.push(damaged_chunk(offset, &body, reason));
                        continue;
                    }
                    Err(reason) => return Err(invalid(reason)),
                };
                for message in &messages {
                    scan.tables.channel(message.channel_id)?;
                }
                on_batch(&scan.tables, &messages)?;
                for message in &messages {
                    *message_counts.entry(message.channel_id).or_default() += 1;
                }
                chunk_offsets.insert(offset);
                scan.chunks += 1;
                scan.messages += messages.len() as u64;
                scan.corrupted = scan.damaged.len();
            }
            op::METADATA => {
                if let Record::Metadata(metadata) = parse(opcode, offset, &body).map_err(invalid)? {
                    scan.tables.metadata.push(metadata);
                }
            }
            op::DATA_END => {
                let Record::DataEnd(end) = parse(opcode, offset, &body).map_err(invalid)? else {
                    return Err(invalid(format!("bad data end record at byte {offset}")));
                };
                let computed = std::mem::replace(&mut source.data_crc, crc32fast::Hasher::new()).finalize();
                if mode == Mode::Verify && end.data_section_crc != 0 && end.data_section_crc != computed {
                    return Err(invalid(format!(
                        "data section CRC is {computed:08x}, the data end record says {:08x}",
                        end.data_section_crc
                    )));
                }
                data_end = true;
            }
            op::STATISTICS => {
                if let Record::Statistics(statistics) = parse(opcode, offset, &body).map_err(invalid)? {
                    summary.statistics = Some(statistics);
                }
            }
            op::CHUNK_INDEX => {
                if let Record::ChunkIndex(index) = parse(opcode, offset, &body).map_err(invalid)? {
                    summary.chunk_index_offsets.push(index.chunk_start_offset);
                }
            }
            op::FOOTER => {
                let Record::Footer(footer) = parse(opcode, offset, &body).map_err(invalid)? else {
                    return Err(invalid(format!("bad footer record at byte {offset}")));
                };
                let mut magic = [0u8; 8];
                source.read_exact(&mut magic).map_err(invalid)?;
                if magic != MAGIC || source.offset != source.length {
                    return Err(invalid(
                        "the footer is not followed by the closing magic and the end of the file".into(),
                    ));
                }
                if !data_end {
                    return Err(invalid("the footer comes without a data end record".into()));
                }
                if mode == Mode::Verify {
                    let computed = std::mem::replace(&mut source.summary_crc, crc32fast::Hasher::new()).finalize();
                    verify_summary(&footer, computed, &summary, &chunk_offsets, &message_counts, scan)
                        .map_err(invalid)?;
                }
                return Ok(());
            }
            op::ATTACHMENT if mode == Mode::Verify => {
                return Err(invalid(format!("unexpected attachment record at byte {offset}")));
            }
            op::MESSAGE_INDEX | op::METADATA_INDEX | op::SUMMARY_OFFSET | op::ATTACHMENT_INDEX
                if mode == Mode::Verify =>
            {
                parse(opcode, offset, &body).map_err(invalid)?;
            }
            // Indexes outside verify, attachments and unknown records: not needed to read the
            // messages, skipped as the MCAP specification allows.
            _ => {}
        }
    }
}

fn verify_summary(
    footer: &mcap::records::Footer,
    summary_crc: u32,
    summary: &SummaryFacts,
    chunk_offsets: &BTreeSet<u64>,
    message_counts: &BTreeMap<u16, u64>,
    scan: &Scan,
) -> Result<(), String> {
    let first = summary.first_record.unwrap_or(0);
    if footer.summary_start != first {
        return Err(format!("the footer puts the summary at byte {}, it starts at {first}", footer.summary_start));
    }
    if footer.summary_crc != 0 && footer.summary_crc != summary_crc {
        return Err(format!("summary CRC is {summary_crc:08x}, the footer says {:08x}", footer.summary_crc));
    }
    let Some(statistics) = &summary.statistics else {
        return Err("the summary has no statistics record".into());
    };
    if statistics.message_count != scan.messages {
        return Err(format!(
            "statistics count {} messages, the file holds {}",
            statistics.message_count, scan.messages
        ));
    }
    if u64::from(statistics.chunk_count) != scan.chunks {
        return Err(format!("statistics count {} chunks, the file holds {}", statistics.chunk_count, scan.chunks));
    }
    for (channel, count) in message_counts {
        let listed = statistics.channel_message_counts.get(channel).copied().unwrap_or(0);
        if listed != *count {
            return Err(format!("statistics count {listed} messages on channel {channel}, the file holds {count}"));
        }
    }
    let indexed: BTreeSet<u64> = summary.chunk_index_offsets.iter().copied().collect();
    if indexed != *chunk_offsets || summary.chunk_index_offsets.len() != chunk_offsets.len() {
        return Err(format!(
            "the chunk indexes list {} chunks that do not match the {} chunks in the file",
            summary.chunk_index_offsets.len(),
            chunk_offsets.len()
        ));
    }
    Ok(())
}

/// Record a schema or channel; the summary section may repeat one, but not change it.
fn add_definition(tables: &mut Tables, record: Record<'_>, in_summary: bool) -> Result<(), String> {
    match record {
        Record::Schema { header, data } => {
            if header.id == 0 {
                return Err("a schema record has id 0".into());
            }
            let entry = SchemaEntry { name: header.name, encoding: header.encoding, data: data.into_owned() };
            match tables.schemas.get(&header.id) {
                Some(known)
                    if known.name != entry.name || known.encoding != entry.encoding || known.data != entry.data =>
                {
                    Err(format!("schema {} is defined twice, differently", header.id))
                }
                Some(_) => Ok(()),
                None if in_summary => {
                    Err(format!("the summary lists schema {} that the data never defined", header.id))
                }
                None => {
                    tables.schemas.insert(header.id, entry);
                    Ok(())
                }
            }
        }
        Record::Channel(channel) => {
            if channel.schema_id != 0 && !tables.schemas.contains_key(&channel.schema_id) {
                return Err(format!("channel {} refers to unknown schema {}", channel.topic, channel.schema_id));
            }
            let entry = ChannelEntry {
                schema_id: channel.schema_id,
                topic: channel.topic,
                message_encoding: channel.message_encoding,
                metadata: channel.metadata,
            };
            match tables.channels.get(&channel.id) {
                Some(known)
                    if known.schema_id != entry.schema_id
                        || known.topic != entry.topic
                        || known.message_encoding != entry.message_encoding
                        || known.metadata != entry.metadata =>
                {
                    Err(format!("channel {} is defined twice, differently", channel.id))
                }
                Some(_) => Ok(()),
                None if in_summary => {
                    Err(format!("the summary lists channel {} that the data never defined", entry.topic))
                }
                None => {
                    tables.channels.insert(channel.id, entry);
                    Ok(())
                }
            }
        }
        _ => Ok(()),
    }
}

/// The damaged chunks of `scan` that valid data follows, described.
fn corruption(scan: &Scan) -> String {
    format!(
        "{} damaged chunks with valid data after them, which is damage to the file, not a writer that stopped \
         early: {}",
        scan.corrupted,
        scan.damaged[..scan.corrupted].join("; ")
    )
}

/// What a skipped chunk covered: its bytes and, when its header still parses, the simulated
/// times of its messages.
fn damaged_chunk(offset: u64, body: &[u8], reason: String) -> String {
    let end = offset + 9 + body.len() as u64;
    let times = match parse(op::CHUNK, offset, body) {
        Ok(Record::Chunk { header, .. }) => format!(
            ", messages of t = {} to {}",
            header.message_start_time as f64 / 1e9,
            header.message_end_time as f64 / 1e9
        ),
        _ => String::new(),
    };
    format!("bytes {offset}..{end}{times} ({reason})")
}

/// Decompress and check one chunk; record its schemas and channels, return its messages.
fn read_chunk(tables: &mut Tables, offset: u64, body: &[u8]) -> Result<Vec<RawMessage>, String> {
    let Record::Chunk { header, data } = parse(op::CHUNK, offset, body)? else {
        return Err(format!("bad chunk record at byte {offset}"));
    };
    if header.uncompressed_size > MAX_CHUNK_BYTES {
        return Err(format!("chunk at byte {offset} claims {} uncompressed bytes", header.uncompressed_size));
    }
    let content = match header.compression.as_str() {
        "" => data.into_owned(),
        "zstd" => {
            let mut content = Vec::new();
            zstd::stream::read::Decoder::with_buffer(&data[..])
                .and_then(|decoder| decoder.take(header.uncompressed_size + 1).read_to_end(&mut content))
                .map_err(|error| format!("chunk at byte {offset} does not decompress: {error}"))?;
            content
        }
        other => {
            return Err(format!("chunk at byte {offset} uses unsupported compression {other:?}"));
        }
    };
    if content.len() as u64 != header.uncompressed_size {
        return Err(format!(
            "chunk at byte {offset} holds {} bytes, its header says {}",
            content.len(),
            header.uncompressed_size
        ));
    }
    if header.uncompressed_crc != 0 && crc32fast::hash(&content) != header.uncompressed_crc {
        return Err(format!("chunk at byte {offset} fails its CRC"));
    }
    let mut messages = Vec::new();
    let mut rest = &content[..];
    while !rest.is_empty() {
        if rest.len() < 9 {
            return Err(format!("chunk at byte {offset} ends inside a record header"));
        }
        let opcode = rest[0];
        let mut length_bytes = [0u8; 8];
        length_bytes.copy_from_slice(&rest[1..9]);
        let length = u64::from_le_bytes(length_bytes);
        if length > (rest.len() - 9) as u64 {
            return Err(format!("chunk at byte {offset} ends inside a {} record", record_name(opcode)));
        }
        let (record_body, tail) = rest[9..].split_at(length as usize);
        rest = tail;
        match opcode {
            op::SCHEMA | op::CHANNEL => add_definition(tables, parse(opcode, offset, record_body)?, false)?,
            op::MESSAGE => messages.push(parse_message(offset, record_body)?),
            other => {
                return Err(format!("chunk at byte {offset} holds a {} record", record_name(other)));
            }
        }
    }
    Ok(messages)
}
