//! The bodies of an MCAP file's records read into [`Item`]s, every string, map and chunk checked against the
//! bytes that hold it before anything is reserved for it; a chunk decompressed by the `mcap` crate only after its
//! sizes were checked, under a ceiling.

use std::collections::BTreeMap;

use mcap::records::op;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

use crate::item::{AttachmentItem, Damage, Item, MAX_CHUNK_BYTES, RECORD_HEAD};

/// The record at `at` of `bytes` (a chunk's records): its opcode and body, `None` at the very end of `bytes`, or
/// what is wrong with its framing.
pub(crate) fn record_at(bytes: &[u8], at: usize) -> Result<Option<(u8, &[u8])>, Damage> {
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
pub(crate) fn record_name(opcode: u8) -> String {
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
pub(crate) struct Fields<'a> {
    pub(crate) bytes: &'a [u8],
}

impl<'a> Fields<'a> {
    pub(crate) fn take(&mut self, len: u64, what: &str) -> Result<&'a [u8], Damage> {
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

    pub(crate) fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N], Damage> {
        let taken = self.take(N as u64, what)?;
        Ok(taken.try_into().expect("N bytes"))
    }

    pub(crate) fn u16(&mut self, what: &str) -> Result<u16, Damage> {
        self.array(what).map(u16::from_le_bytes)
    }

    pub(crate) fn u32(&mut self, what: &str) -> Result<u32, Damage> {
        self.array(what).map(u32::from_le_bytes)
    }

    pub(crate) fn u64(&mut self, what: &str) -> Result<u64, Damage> {
        self.array(what).map(u64::from_le_bytes)
    }

    pub(crate) fn string(&mut self, what: &str) -> Result<String, Damage> {
        let len = self.u32(what)?;
        let bytes = self.take(u64::from(len), what)?;
        String::from_utf8(bytes.to_vec()).map_err(|_| format!("its {what} is not UTF-8"))
    }

    /// A map of strings: its length in bytes (u32), then key and value pairs.
    pub(crate) fn string_map(&mut self, what: &str) -> Result<BTreeMap<String, String>, Damage> {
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
pub(crate) fn item(opcode: u8, body: &[u8]) -> Result<Option<Item>, Damage> {
    let mut fields = Fields { bytes: body };
    Ok(Some(match opcode {
        op::SCHEMA => {
            let id = fields.u16("schema id")?;
            let name = fields.string("name")?;
            let encoding = fields.string("encoding")?;
            let len = fields.u32("data length")?;
            let data = fields.take(u64::from(len), "data")?.to_vec();
            Item::Schema {
                id,
                name,
                encoding,
                data,
            }
        }
        op::CHANNEL => {
            let id = fields.u16("channel id")?;
            let schema_id = fields.u16("schema id")?;
            let topic = fields.string("topic")?;
            let message_encoding = fields.string("message encoding")?;
            let metadata = fields.string_map("metadata")?;
            Item::Channel {
                id,
                schema_id,
                topic,
                message_encoding,
                metadata,
            }
        }
        op::MESSAGE => {
            let channel = fields.u16("channel id")?;
            let sequence = fields.u32("sequence")?;
            let log_time = fields.u64("log time")?;
            let publish_time = fields.u64("publish time")?;
            Item::Message {
                channel,
                sequence,
                log_time,
                publish_time,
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
pub(crate) fn chunk_items(body: &[u8]) -> Result<Vec<Item>, Damage> {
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
