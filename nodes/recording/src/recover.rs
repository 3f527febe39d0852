//! Reading damaged recordings: every length read from the file bounded before anything is
//! allocated, and the salvage of every intact message (`brash recover`, like `mcap recover`).
//!
//! An MCAP file is a sequence of records, each an opcode and a length; the data section's
//! records are chunks (zstd-compressed runs of schema, channel and message records, each with
//! the CRC-32 of its uncompressed bytes) and metadata records. A flipped bit inside a chunk is
//! caught by its CRC; one in a record's length ends the walk there (what follows cannot be
//! framed); a cut file ends it where it is cut.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::path::Path;

use mcap::records::Record;

/// The largest chunk brash decompresses, bytes: a chunk declaring more is damaged (brash
/// writes chunks of 512 KiB; other writers' defaults are a few MiB).
pub const MAX_CHUNK_BYTES: u64 = 256 << 20;

/// What a walk over a file's records found.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Salvage {
    /// Messages in intact chunks.
    pub messages: u64,
    /// Chunks whose records were all read (their CRC matching).
    pub intact_chunks: u64,
    /// Chunks left out: their CRC did not match, they did not decompress, or their records did
    /// not parse; each with its number in the file (1 = the first chunk) and why.
    pub damaged_chunks: Vec<(u64, String)>,
    /// Metadata records read.
    pub metadata_records: u64,
    /// Where and why the walk stopped before the data section's end (a cut or mis-framed file).
    pub stopped: Option<String>,
    /// The data section's CRC does not match: something outside the chunks (a metadata record,
    /// a message index) is damaged.
    pub data_section_damaged: bool,
    /// Why the summary section (after the data section: indexes, statistics, the footer) cannot
    /// be read, if it cannot: every record's lengths are checked as the data section's are.
    pub summary_damaged: Option<String>,
}

/// The summary section from `pos` to the footer: every record framed and its layout checked.
fn check_summary(bytes: &[u8], mut pos: usize) -> Result<(), String> {
    loop {
        let (opcode, body) = frame(bytes, pos)?;
        crate::layout::check(opcode, body).map_err(|e| format!("at byte {pos}: {e}"))?;
        pos += 9 + body.len();
        if opcode == 0x02 {
            return Ok(());
        }
    }
}

/// One intact chunk's records, decompressed and checked against its CRC.
fn chunk_records(
    header: &mcap::records::ChunkHeader,
    data: &[u8],
) -> Result<Vec<Record<'static>>, String> {
    if header.uncompressed_size > MAX_CHUNK_BYTES {
        return Err(format!(
            "declares {} bytes uncompressed, more than the {} MiB brash reads",
            header.uncompressed_size,
            MAX_CHUNK_BYTES >> 20
        ));
    }
    let size = header.uncompressed_size as usize;
    let bytes: Cow<[u8]> = match header.compression.as_str() {
        "" => Cow::Borrowed(data),
        "zstd" => Cow::Owned(
            zstd::bulk::decompress(data, size).map_err(|e| format!("does not decompress: {e}"))?,
        ),
        other => return Err(format!("compression '{other}' is not one brash reads")),
    };
    if bytes.len() != size {
        return Err(format!(
            "decompresses to {} bytes, its header says {size}",
            bytes.len()
        ));
    }
    if header.uncompressed_crc != 0 && crc32fast::hash(&bytes) != header.uncompressed_crc {
        return Err("its CRC does not match its contents".into());
    }
    let mut records = Vec::new();
    let mut pos = 0;
    while pos < bytes.len() {
        let (opcode, body) = frame(&bytes, pos).map_err(|e| format!("inside it, {e}"))?;
        pos += 9 + body.len();
        if let Some(r) = parse(opcode, body).map_err(|e| format!("inside it, {e}"))? {
            records.push(r.into_owned());
        }
    }
    Ok(records)
}

/// The record at `pos`: its opcode and body, its length checked against what `bytes` has left.
fn frame(bytes: &[u8], pos: usize) -> Result<(u8, &[u8]), String> {
    if bytes.len() - pos < 9 {
        return Err(format!("at byte {pos}: cut short"));
    }
    let opcode = bytes[pos];
    let len = u64::from_le_bytes(bytes[pos + 1..pos + 9].try_into().expect("8 bytes"));
    let left = (bytes.len() - pos - 9) as u64;
    if len > left {
        return Err(format!(
            "at byte {pos}: a record declares {len} bytes, {left} are left (cut short, or a damaged length)"
        ));
    }
    Ok((opcode, &bytes[pos + 9..pos + 9 + len as usize]))
}

/// A record parsed once its layout is checked ([`crate::layout`]); `None` for opcodes brash
/// does not read (left unparsed).
fn parse(opcode: u8, body: &[u8]) -> Result<Option<Record<'_>>, String> {
    if !matches!(opcode, 0x03 | 0x04 | 0x05 | 0x06 | 0x0C | 0x0F) {
        return Ok(None);
    }
    crate::layout::check(opcode, body).map_err(|e| format!("a record is damaged: {e}"))?;
    mcap::read::parse_record(opcode, body)
        .map(Some)
        .map_err(|e| format!("a record does not parse: {e}"))
}

/// The MCAP magic at both ends of a file.
const MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// Walks `bytes` record by record — each record's length checked against what the file has
/// left before it is read — handing every record of the data section that can be read (chunks'
/// contents flattened, damaged chunks left out) to `each`; at the data section's end its CRC is
/// checked.
pub fn walk(bytes: &[u8], mut each: impl FnMut(&Record<'_>)) -> Salvage {
    let mut salvage = Salvage::default();
    if !bytes.starts_with(MAGIC) {
        salvage.stopped = Some("at its start: not an MCAP file (no magic)".into());
        return salvage;
    }
    let (mut pos, mut chunks) = (MAGIC.len(), 0u64);
    loop {
        let (opcode, body) = match frame(bytes, pos) {
            Ok(f) => f,
            Err(e) => {
                salvage.stopped = Some(format!("{e}; the data section does not end properly"));
                return salvage;
            }
        };
        let record = match parse(opcode, body) {
            Ok(Some(r)) => r,
            Ok(None) => {
                pos += 9 + body.len();
                continue;
            }
            Err(e) => {
                salvage.stopped = Some(format!("at byte {pos}: {e}"));
                return salvage;
            }
        };
        match &record {
            Record::Chunk { header, data } => {
                chunks += 1;
                match chunk_records(header, data) {
                    Ok(records) => {
                        salvage.intact_chunks += 1;
                        for r in &records {
                            if matches!(r, Record::Message { .. }) {
                                salvage.messages += 1;
                            }
                            each(r);
                        }
                    }
                    Err(why) => salvage.damaged_chunks.push((chunks, why)),
                }
            }
            Record::Metadata(_) => {
                salvage.metadata_records += 1;
                each(&record);
            }
            Record::Schema { .. } | Record::Channel(_) | Record::Message { .. } => {
                if let Record::Message { .. } = record {
                    salvage.messages += 1;
                }
                each(&record);
            }
            Record::DataEnd(end) => {
                // The CRC of everything before this record: it covers what no chunk CRC does
                // (the metadata records, the message indexes).
                if end.data_section_crc != 0
                    && crc32fast::hash(&bytes[..pos]) != end.data_section_crc
                {
                    salvage.data_section_damaged = true;
                }
                salvage.summary_damaged = check_summary(bytes, pos + 9 + body.len()).err();
                return salvage;
            }
            _ => {}
        }
        pos += 9 + body.len();
    }
}

/// What [`recover`] wrote.
#[derive(Debug, Clone)]
pub struct Recovered {
    /// The walk's findings.
    pub salvage: Salvage,
    /// Channels written.
    pub channels: usize,
    /// Messages written (those whose channel was defined in an intact part).
    pub messages_written: u64,
}

/// Salvages every intact message, schema, channel and metadata record of `input` into a new,
/// complete MCAP file `output` (zstd chunks, indexes, statistics, summary).
pub fn recover(input: &Path, output: &Path) -> Result<Recovered, String> {
    let bytes = std::fs::read(input).map_err(|e| format!("{}: {e}", input.display()))?;
    let file = std::fs::File::create(output).map_err(|e| format!("{}: {e}", output.display()))?;
    let mut writer = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .chunk_size(Some(512 * 1024))
        .profile("")
        .library(format!("brash {} (recover)", env!("CARGO_PKG_VERSION")))
        .create(std::io::BufWriter::new(file))
        .map_err(|e| format!("{}: {}", output.display(), crate::writer::mcap_cause(&e)))?;
    let mut schemas: BTreeMap<u16, u16> = BTreeMap::new();
    let mut channels: BTreeMap<u16, u16> = BTreeMap::new();
    let mut written = 0u64;
    let mut failure: Option<String> = None;
    let salvage = walk(&bytes, |r| {
        if failure.is_some() {
            return;
        }
        let result = match r {
            Record::Schema { header, data } if !schemas.contains_key(&header.id) => writer
                .add_schema(&header.name, &header.encoding, data)
                .map(|id| {
                    schemas.insert(header.id, id);
                }),
            Record::Channel(c) if !channels.contains_key(&c.id) => {
                let schema = if c.schema_id == 0 {
                    Some(0)
                } else {
                    schemas.get(&c.schema_id).copied()
                };
                match schema {
                    Some(s) => writer
                        .add_channel(s, &c.topic, &c.message_encoding, &c.metadata)
                        .map(|id| {
                            channels.insert(c.id, id);
                        }),
                    // Its schema was in a damaged part: the channel cannot be described.
                    None => Ok(()),
                }
            }
            Record::Message { header, data } => match channels.get(&header.channel_id) {
                Some(&id) => {
                    let mut h = *header;
                    h.channel_id = id;
                    writer
                        .write_to_known_channel(&h, data)
                        .map(|()| written += 1)
                }
                None => Ok(()),
            },
            Record::Metadata(m) => writer.write_metadata(m),
            _ => Ok(()),
        };
        if let Err(e) = result {
            failure = Some(format!(
                "{}: {}",
                output.display(),
                crate::writer::mcap_cause(&e)
            ));
        }
    });
    if let Some(f) = failure {
        return Err(f);
    }
    writer
        .finish()
        .map_err(|e| format!("{}: {}", output.display(), crate::writer::mcap_cause(&e)))?;
    Ok(Recovered {
        salvage,
        channels: channels.len(),
        messages_written: written,
    })
}
