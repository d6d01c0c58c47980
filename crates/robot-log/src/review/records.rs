//! The review's own reading of an MCAP file's records, which trusts no length the file states: every record,
//! string, map and chunk is checked against the bytes that hold it before anything is reserved for it, and the
//! first record that lies ends the reading with where and why. The `mcap` crate's readers reserve what a length
//! asks for (a damaged length aborted the process on a petabyte allocation), so they only decompress a chunk
//! here, after its sizes were checked, under a ceiling.
//!
//! The layout (MCAP spec): the magic, then records (opcode u8, body length u64 LE, body) up to a data end
//! record, then the summary section's records, a footer and the magic again. A chunk's body holds its header
//! (start and end time, uncompressed size and CRC, compression, records length) and its records, themselves
//! records of the same framing once decompressed.

use std::collections::BTreeMap;

use mcap::records::op;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

/// The most bytes a chunk may decompress to. The log's writer closes a chunk at 1 MiB; a chunk that claims more
/// than this is damaged, and its claim is refused before anything is reserved.
pub(super) const MAX_CHUNK_BYTES: u64 = 64 * 1024 * 1024;

/// An opcode and a length: the head of every record.
const RECORD_HEAD: usize = 1 + 8;

/// The footer's body: summary start, summary offset start (u64 each), summary CRC (u32).
const FOOTER_BODY: usize = 8 + 8 + 4;

/// One record the review takes, read out of the data section or a chunk.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Item {
    /// A channel: its id and topic.
    Channel {
        /// The channel's id, which messages name.
        id: u16,
        /// Its topic.
        topic: String,
    },
    /// A message on a channel.
    Message {
        /// The channel's id.
        channel: u16,
        /// The log time (ns).
        log_time: u64,
        /// The message's bytes.
        data: Vec<u8>,
    },
    /// An attachment, its CRC checked.
    Attachment(AttachmentItem),
    /// A metadata record.
    Metadata {
        /// Its name.
        name: String,
        /// Its fields.
        fields: BTreeMap<String, String>,
    },
}

/// An attachment record's fields.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct AttachmentItem {
    /// Its name.
    pub(super) name: String,
    /// Its media type.
    pub(super) media_type: String,
    /// The log time (ns).
    pub(super) log_time: u64,
    /// The creation time (ns).
    pub(super) create_time: u64,
    /// Its bytes.
    pub(super) data: Vec<u8>,
}

/// How far a file could be read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) enum Ending {
    /// The data section, its checksum, the summary and the footer are all sound.
    Whole,
    /// Reading stopped early, or the file's end is missing or damaged: why, and where.
    Stopped(String),
}

/// A damaged or cut file: what is wrong, said for the user.
type Damage = String;

/// Reads the records of `bytes` (which start with the MCAP magic) in file order, handing each [`Item`] to
/// `take`; a chunk's items are handed over only once the whole chunk has been read. `take` returns `Err(why)` to
/// stop the reading at a record that does not make sense to it.
pub(super) fn read(bytes: &[u8], mut take: impl FnMut(Item) -> Result<(), Damage>) -> Ending {
    let mut at = mcap::MAGIC.len();
    let mut chunks = Vec::new();
    loop {
        let (opcode, body) = match record_at(bytes, at) {
            Ok(Some(record)) => record,
            Ok(None) => {
                return Ending::Stopped(format!(
                    "the file ends at byte {at}, after its last complete record, before its data end record"
                ));
            }
            Err(damage) => return Ending::Stopped(damage),
        };
        match opcode {
            op::DATA_END => {
                if let Err(damage) = check_data_crc(bytes, at, body) {
                    return Ending::Stopped(damage);
                }
                let summary_start = at + RECORD_HEAD + body.len();
                return match check_summary(bytes, summary_start, &chunks) {
                    Ok(()) => Ending::Whole,
                    Err(damage) => Ending::Stopped(format!(
                        "the data section is whole but the summary is missing or damaged ({damage})"
                    )),
                };
            }
            op::FOOTER => {
                return Ending::Stopped(format!(
                    "a footer at byte {at} before any data end record: the file is damaged there"
                ));
            }
            op::CHUNK => {
                let items = match chunk_items(body) {
                    Ok(items) => items,
                    Err(damage) => {
                        return Ending::Stopped(format!(
                            "the chunk at byte {at} is damaged ({damage})"
                        ));
                    }
                };
                for item in items {
                    if let Err(damage) = take(item) {
                        return Ending::Stopped(format!("in the chunk at byte {at}: {damage}"));
                    }
                }
                chunks.push((at, RECORD_HEAD + body.len()));
            }
            _ => match item(opcode, body) {
                Ok(Some(item)) => {
                    if let Err(damage) = take(item) {
                        return Ending::Stopped(format!(
                            "at the {} record at byte {at}: {damage}",
                            record_name(opcode)
                        ));
                    }
                }
                Ok(None) => {}
                Err(damage) => {
                    return Ending::Stopped(format!(
                        "the {} record at byte {at} is damaged ({damage})",
                        record_name(opcode)
                    ));
                }
            },
        }
        at += RECORD_HEAD + body.len();
    }
}

/// The record at `at`: its opcode and body, `None` at the very end of `bytes`, or what is wrong with its framing.
fn record_at(bytes: &[u8], at: usize) -> Result<Option<(u8, &[u8])>, Damage> {
    let rest = &bytes[at..];
    if rest.is_empty() {
        return Ok(None);
    }
    let Some((head, body)) = rest.split_first_chunk::<RECORD_HEAD>() else {
        return Err(format!(
            "the file ends inside the head of a record at byte {at}"
        ));
    };
    let opcode = head[0];
    let len = u64::from_le_bytes(head[1..].try_into().expect("eight bytes"));
    match usize::try_from(len) {
        Ok(len) if len <= body.len() => Ok(Some((opcode, &body[..len]))),
        _ => Err(format!(
            "the {} record at byte {at} claims {len} bytes but only {} follow: the file is cut or damaged there",
            record_name(opcode),
            body.len()
        )),
    }
}

/// What a record is called in messages.
fn record_name(opcode: u8) -> String {
    match opcode {
        op::HEADER => "header".to_owned(),
        op::FOOTER => "footer".to_owned(),
        op::SCHEMA => "schema".to_owned(),
        op::CHANNEL => "channel".to_owned(),
        op::MESSAGE => "message".to_owned(),
        op::CHUNK => "chunk".to_owned(),
        op::MESSAGE_INDEX => "message index".to_owned(),
        op::CHUNK_INDEX => "chunk index".to_owned(),
        op::ATTACHMENT => "attachment".to_owned(),
        op::ATTACHMENT_INDEX => "attachment index".to_owned(),
        op::STATISTICS => "statistics".to_owned(),
        op::METADATA => "metadata".to_owned(),
        op::METADATA_INDEX => "metadata index".to_owned(),
        op::SUMMARY_OFFSET => "summary offset".to_owned(),
        op::DATA_END => "data end".to_owned(),
        other => format!("unknown (opcode {other:#04x})"),
    }
}

/// Reads the fields of one record's body, each checked against the bytes left.
struct Fields<'a> {
    bytes: &'a [u8],
}

impl<'a> Fields<'a> {
    fn take(&mut self, len: u64, what: &str) -> Result<&'a [u8], Damage> {
        match usize::try_from(len) {
            Ok(len) if len <= self.bytes.len() => {
                let (taken, rest) = self.bytes.split_at(len);
                self.bytes = rest;
                Ok(taken)
            }
            _ => Err(format!(
                "its {what} claims {len} bytes but only {} are left",
                self.bytes.len()
            )),
        }
    }

    fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N], Damage> {
        let taken = self.take(N as u64, what)?;
        Ok(taken.try_into().expect("N bytes"))
    }

    fn u16(&mut self, what: &str) -> Result<u16, Damage> {
        self.array(what).map(u16::from_le_bytes)
    }

    fn u32(&mut self, what: &str) -> Result<u32, Damage> {
        self.array(what).map(u32::from_le_bytes)
    }

    fn u64(&mut self, what: &str) -> Result<u64, Damage> {
        self.array(what).map(u64::from_le_bytes)
    }

    fn string(&mut self, what: &str) -> Result<String, Damage> {
        let len = self.u32(what)?;
        let bytes = self.take(u64::from(len), what)?;
        String::from_utf8(bytes.to_vec()).map_err(|_| format!("its {what} is not UTF-8"))
    }

    /// A map of strings: its length in bytes (u32), then key and value pairs.
    fn string_map(&mut self, what: &str) -> Result<BTreeMap<String, String>, Damage> {
        let len = self.u32(what)?;
        let mut entries = Fields {
            bytes: self.take(u64::from(len), what)?,
        };
        let mut map = BTreeMap::new();
        while !entries.bytes.is_empty() {
            let key = entries.string(what)?;
            let value = entries.string(what)?;
            map.insert(key, value);
        }
        Ok(map)
    }
}

/// The item a record holds, if it is one the review takes.
fn item(opcode: u8, body: &[u8]) -> Result<Option<Item>, Damage> {
    let mut fields = Fields { bytes: body };
    Ok(Some(match opcode {
        op::CHANNEL => {
            let id = fields.u16("channel id")?;
            let _schema = fields.u16("schema id")?;
            let topic = fields.string("topic")?;
            let _encoding = fields.string("message encoding")?;
            let _metadata = fields.string_map("metadata")?;
            Item::Channel { id, topic }
        }
        op::MESSAGE => {
            let channel = fields.u16("channel id")?;
            let _sequence = fields.u32("sequence")?;
            let log_time = fields.u64("log time")?;
            let _publish_time = fields.u64("publish time")?;
            Item::Message {
                channel,
                log_time,
                data: fields.bytes.to_vec(),
            }
        }
        op::METADATA => {
            let name = fields.string("name")?;
            let fields = fields.string_map("metadata")?;
            Item::Metadata { name, fields }
        }
        op::ATTACHMENT => {
            let log_time = fields.u64("log time")?;
            let create_time = fields.u64("create time")?;
            let name = fields.string("name")?;
            let media_type = fields.string("media type")?;
            let len = fields.u64("data length")?;
            let data = fields.take(len, "data")?;
            let crc_at = body.len() - fields.bytes.len();
            let crc = fields.u32("CRC")?;
            // The CRC covers every field before it (0: none was written).
            if crc != 0 && crc32fast::hash(&body[..crc_at]) != crc {
                return Err(format!("the attachment `{name}` does not match its CRC"));
            }
            Item::Attachment(AttachmentItem {
                name,
                media_type,
                log_time,
                create_time,
                data: data.to_vec(),
            })
        }
        _ => return Ok(None),
    }))
}

/// The items of a chunk's body, all or none: its header's sizes are checked against the body and the ceiling,
/// its records decompressed and their CRC checked before any is taken.
fn chunk_items(body: &[u8]) -> Result<Vec<Item>, Damage> {
    let mut fields = Fields { bytes: body };
    let _start = fields.u64("start time")?;
    let _end = fields.u64("end time")?;
    let uncompressed_size = fields.u64("uncompressed size")?;
    let crc = fields.u32("uncompressed CRC")?;
    let compression = fields.string("compression")?;
    let compressed_size = fields.u64("records length")?;
    let records = fields.take(compressed_size, "records")?;
    if uncompressed_size > MAX_CHUNK_BYTES {
        return Err(format!(
            "it claims {uncompressed_size} bytes once decompressed, more than the {MAX_CHUNK_BYTES} a chunk may hold"
        ));
    }
    let mut items = Vec::new();
    match compression.as_str() {
        "" => {
            if compressed_size != uncompressed_size {
                return Err(format!(
                    "it is not compressed but its sizes differ ({compressed_size} and {uncompressed_size} bytes)"
                ));
            }
            if crc != 0 && crc32fast::hash(records) != crc {
                return Err("its records do not match their CRC".to_owned());
            }
            let mut at = 0;
            while let Some((opcode, record)) =
                record_at(records, at).map_err(|damage| format!("inside it: {damage}"))?
            {
                items.extend(item(opcode, record)?);
                at += RECORD_HEAD + record.len();
            }
        }
        "zstd" | "lz4" => items = decompressed_items(body)?,
        other => {
            return Err(format!(
                "it is compressed with `{other}`, which the review cannot read"
            ));
        }
    }
    Ok(items)
}

/// The items of a compressed chunk whose sizes [`chunk_items`] checked: decompressed by the `mcap` crate under
/// the ceiling, their CRC checked before any record is read.
fn decompressed_items(body: &[u8]) -> Result<Vec<Item>, Damage> {
    let ceiling = usize::try_from(MAX_CHUNK_BYTES).unwrap_or(usize::MAX);
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_skip_start_magic(true)
            .with_skip_end_magic(true)
            .with_prevalidate_chunk_crcs(true)
            .with_validate_chunk_crcs(true)
            .with_record_length_limit(ceiling),
    );
    let mut head = [0; RECORD_HEAD];
    head[0] = op::CHUNK;
    head[1..].copy_from_slice(&(body.len() as u64).to_le_bytes());
    let mut sources = [&head[..], body];
    let mut items = Vec::new();
    while let Some(event) = reader.next_event() {
        match event.map_err(|error| error.to_string())? {
            LinearReadEvent::ReadRequest(need) => {
                // Giving nothing tells the reader the chunk ends here.
                let mut given = 0;
                if let Some(source) = sources.iter_mut().find(|source| !source.is_empty()) {
                    given = need.min(source.len());
                    reader.insert(given).copy_from_slice(&source[..given]);
                    *source = &source[given..];
                }
                reader.notify_read(given);
            }
            LinearReadEvent::Record { opcode, data } => items.extend(item(opcode, data)?),
        }
    }
    Ok(items)
}

/// Checks the data end record's CRC of everything before it (0: none was written).
fn check_data_crc(bytes: &[u8], at: usize, body: &[u8]) -> Result<(), Damage> {
    let saved = Fields { bytes: body }
        .u32("data section CRC")
        .map_err(|damage| format!("the data end record at byte {at} is damaged ({damage})"))?;
    if saved != 0 && crc32fast::hash(&bytes[..at]) != saved {
        return Err(format!(
            "the data section's checksum does not match: a record before byte {at} is damaged, so what was read \
             may be wrong"
        ));
    }
    Ok(())
}

/// Checks the summary section from `start` on: its records' framing, the footer and the end magic, the footer's
/// offsets and CRC, and that every chunk read has its index (`chunks`: offset and length of each).
fn check_summary(bytes: &[u8], start: usize, chunks: &[(usize, usize)]) -> Result<(), Damage> {
    let mut at = start;
    let mut records = Vec::new();
    let footer = loop {
        let Some((opcode, body)) = record_at(bytes, at)? else {
            return Err(format!("the file ends at byte {at} without a footer"));
        };
        if opcode == op::FOOTER {
            break body;
        }
        records.push((at, opcode, body));
        at += RECORD_HEAD + body.len();
    };
    let footer_at = at;
    let end = footer_at + RECORD_HEAD + footer.len();
    if footer.len() != FOOTER_BODY || &bytes[end..] != mcap::MAGIC {
        return Err(format!(
            "the footer at byte {footer_at} is not followed by the end magic alone"
        ));
    }
    let mut fields = Fields { bytes: footer };
    let summary_start = fields.u64("summary start")?;
    let summary_offset_start = fields.u64("summary offset start")?;
    let saved = fields.u32("summary CRC")?;
    if summary_start == 0 || records.is_empty() {
        return Err("the footer says there is none".to_owned());
    }
    if summary_start != start as u64 {
        return Err(format!(
            "the footer places the summary at byte {summary_start}, not at byte {start}"
        ));
    }
    if summary_offset_start != 0
        && !records.iter().any(|&(at, opcode, _)| {
            at as u64 == summary_offset_start && opcode == op::SUMMARY_OFFSET
        })
    {
        return Err(format!(
            "the footer's summary offsets at byte {summary_offset_start} are not there"
        ));
    }
    if saved != 0 && crc32fast::hash(&bytes[start..footer_at + RECORD_HEAD + 16]) != saved {
        return Err("its checksum does not match".to_owned());
    }
    for &(chunk_at, chunk_len) in chunks {
        let indexed = records.iter().any(|&(_, opcode, body)| {
            let mut fields = Fields { bytes: body };
            opcode == op::CHUNK_INDEX
                && fields.u64("").is_ok()
                && fields.u64("").is_ok()
                && fields.u64("") == Ok(chunk_at as u64)
                && fields.u64("") == Ok(chunk_len as u64)
        });
        if !indexed {
            return Err(format!("the chunk at byte {chunk_at} has no index"));
        }
    }
    Ok(())
}
