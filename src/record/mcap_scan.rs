//! A linear scan of an MCAP file that tolerates a cut-off end: records are delivered one whole,
//! CRC-checked chunk at a time, so a file cut anywhere yields exactly the chunks written before
//! the cut. The summary section is not needed (a killed writer never wrote it).
//!
//! Allocations are bounded: no record (or chunk, compressed or not) longer than the file or than
//! [`MAX_RECORD_BYTES`] is loaded.

use crate::{Error, Result};
use mcap::records::{op, Metadata, Record};
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use std::collections::HashMap;
use std::fs::File;
use std::io::Read;
use std::path::Path;

/// The longest record or chunk a scan loads, bytes.
pub(crate) const MAX_RECORD_BYTES: usize = 128 << 20;

/// A channel as declared in the file.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ChannelEntry {
    pub(crate) topic: String,
    pub(crate) schema_name: String,
    pub(crate) schema_encoding: String,
    pub(crate) message_encoding: String,
}

/// What the scan found besides the records it delivered.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ScanOutcome {
    pub(crate) profile: String,
    pub(crate) library: String,
    pub(crate) complete_chunks: usize,
    /// Why the file ends early (None for a complete, finalised file).
    pub(crate) cut_off: Option<String>,
}

/// One item of the data section, in file order.
#[derive(Debug)]
pub(crate) enum ScanItem<'a> {
    Metadata(&'a Metadata),
    Message { channel: &'a ChannelEntry, log_time: u64, data: &'a [u8] },
}

#[derive(Debug, Default)]
struct Declarations {
    schemas: HashMap<u16, (String, String)>,
    channels: HashMap<u16, ChannelEntry>,
}

impl Declarations {
    /// Registers a schema or channel, or delivers a message or metadata record.
    fn handle(&mut self, record: &Record<'_>, visit: &mut dyn FnMut(ScanItem<'_>) -> Result<()>, path: &Path) -> Result<()> {
        match record {
            Record::Schema { header, .. } => {
                self.schemas.insert(header.id, (header.name.clone(), header.encoding.clone()));
            }
            Record::Channel(channel) => {
                let (schema_name, schema_encoding) = self.schemas.get(&channel.schema_id).cloned().unwrap_or_default();
                let entry = ChannelEntry {
                    topic: channel.topic.clone(),
                    schema_name,
                    schema_encoding,
                    message_encoding: channel.message_encoding.clone(),
                };
                self.channels.insert(channel.id, entry);
            }
            Record::Message { header, data } => {
                let Some(channel) = self.channels.get(&header.channel_id) else {
                    return Err(Error::file(path, format!("message on undeclared channel {}", header.channel_id)));
                };
                visit(ScanItem::Message { channel, log_time: header.log_time, data: data.as_ref() })?;
            }
            Record::Metadata(metadata) => visit(ScanItem::Metadata(metadata))?,
            _ => {}
        }
        Ok(())
    }
}

/// Decodes one whole chunk record (`data` is its body) into its records, checking its CRC first.
/// Its uncompressed size may exceed the file's, not [`MAX_RECORD_BYTES`].
fn chunk_records(data: &[u8]) -> std::result::Result<Vec<Record<'static>>, String> {
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_skip_start_magic(true)
            .with_skip_end_magic(true)
            .with_prevalidate_chunk_crcs(true)
            .with_record_length_limit(MAX_RECORD_BYTES),
    );
    let length = (data.len() as u64).to_le_bytes();
    let mut input = [&[op::CHUNK][..], &length[..], data].into_iter().filter(|part| !part.is_empty());
    let mut records = Vec::new();
    while let Some(event) = reader.next_event() {
        match event.map_err(|e| e.to_string())? {
            LinearReadEvent::ReadRequest(_) => {
                let part = input.next().unwrap_or(&[]);
                reader.insert(part.len()).copy_from_slice(part);
                reader.notify_read(part.len());
            }
            LinearReadEvent::Record { data, opcode } => {
                records.push(mcap::parse_record(opcode, data).map_err(|e| e.to_string())?.into_owned());
            }
        }
    }
    Ok(records)
}

fn read_some(file: &mut File, buffer: &mut [u8], path: &Path) -> Result<usize> {
    loop {
        match file.read(buffer) {
            Ok(n) => return Ok(n),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(Error::io(path, e)),
        }
    }
}

/// Scans `path` from the start, calling `visit` for every message and metadata record of every
/// complete chunk, in file order. Stops at the first incomplete or damaged record; a file
/// without a single complete chunk is an error.
pub(crate) fn scan(path: &Path, visit: &mut dyn FnMut(ScanItem<'_>) -> Result<()>) -> Result<ScanOutcome> {
    let mut file = File::open(path).map_err(|e| Error::io(path, e))?;
    let file_len = file.metadata().map_err(|e| Error::io(path, e))?.len();
    let record_limit = usize::try_from(file_len).unwrap_or(usize::MAX).min(MAX_RECORD_BYTES);
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default().with_emit_chunks(true).with_record_length_limit(record_limit),
    );
    let mut declarations = Declarations::default();
    let mut outcome = ScanOutcome { profile: String::new(), library: String::new(), complete_chunks: 0, cut_off: None };
    let mut header_seen = false;
    let mut data_end_seen = false;
    while let Some(event) = reader.next_event() {
        let (opcode, data) = match event {
            Ok(LinearReadEvent::ReadRequest(need)) => {
                let read = read_some(&mut file, reader.insert(need), path)?;
                reader.notify_read(read);
                continue;
            }
            Ok(LinearReadEvent::Record { opcode, data }) => (opcode, data),
            Err(mcap::McapError::BadMagic) if !header_seen => {
                return Err(Error::file(path, "not an MCAP file (bad magic bytes)"));
            }
            Err(mcap::McapError::RecordTooLarge { len, .. }) if len > file_len => {
                outcome.cut_off = Some(format!("a record of {len} bytes runs past the end of the {file_len}-byte file"));
                break;
            }
            Err(e) => {
                outcome.cut_off = Some(e.to_string());
                break;
            }
        };
        if data_end_seen {
            continue; // The summary section repeats what the data section said.
        }
        if opcode == op::CHUNK {
            match chunk_records(data) {
                Ok(records) => {
                    outcome.complete_chunks += 1;
                    for record in &records {
                        declarations.handle(record, visit, path)?;
                    }
                }
                Err(e) => {
                    outcome.cut_off = Some(format!("damaged chunk after {} complete ones: {e}", outcome.complete_chunks));
                    break;
                }
            }
            continue;
        }
        match mcap::parse_record(opcode, data) {
            Ok(Record::Header(header)) => {
                header_seen = true;
                outcome.profile = header.profile;
                outcome.library = header.library;
            }
            Ok(Record::DataEnd(_)) => data_end_seen = true,
            Ok(record) => declarations.handle(&record, visit, path)?,
            Err(e) => {
                outcome.cut_off = Some(format!("damaged record: {e}"));
                break;
            }
        }
    }
    if outcome.complete_chunks == 0 {
        let why = outcome.cut_off.as_deref().unwrap_or("the file holds no chunk");
        return Err(Error::file(path, format!("not a readable MCAP recording: no complete chunk ({why})")));
    }
    if let Some(why) = &mut outcome.cut_off {
        *why = if data_end_seen {
            format!("the summary section is cut off ({why}); all recorded messages are present")
        } else {
            format!("the recording is cut off after {} complete chunks ({why}); read up to the last complete chunk", outcome.complete_chunks)
        };
    }
    Ok(outcome)
}
