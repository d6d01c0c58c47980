//! The review's own reading of an MCAP file's records, which trusts no length the file states: every record,
//! string, map and chunk is checked against the bytes that hold it before anything is reserved for it, and the
//! first record that lies ends the reading with where and why. The `mcap` crate's readers reserve what a length
//! asks for (a damaged length aborted the process on a petabyte allocation), so they only decompress a chunk
//! here, after its sizes were checked, under a ceiling.
//!
//! The file is streamed, front to back, through a bounded buffer: a record the review takes (a chunk, a message,
//! a channel, a schema, metadata, an attachment) is read into memory alone, under [`MAX_RECORD_BYTES`], and
//! every other record is read through without being kept, so memory does not grow with the file. The checksums
//! are computed on the way.
//!
//! The layout (MCAP spec): the magic, then records (opcode u8, body length u64 LE, body) up to a data end
//! record, then the summary section's records, a footer and the magic again. A chunk's body holds its header
//! (start and end time, uncompressed size and CRC, compression, records length) and its records, themselves
//! records of the same framing once decompressed.

use std::collections::{BTreeMap, HashSet};
use std::io::{self, BufReader, Read, Seek, SeekFrom};

use mcap::records::op;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

/// The most bytes a chunk may decompress to. The log's writer closes a chunk at 1 MiB; a chunk that claims more
/// than this is damaged, and its claim is refused before anything is reserved.
pub(super) const MAX_CHUNK_BYTES: u64 = 64 * 1024 * 1024;

/// The most bytes a record the review takes may hold: a chunk of [`MAX_CHUNK_BYTES`] compressed (neither zstd
/// nor lz4 grows what it compresses by more than 1/128) with room for its header. A longer record is refused as
/// damage before anything is reserved for it; a log's other records (messages, attachments) are far smaller.
pub(super) const MAX_RECORD_BYTES: u64 = MAX_CHUNK_BYTES + MAX_CHUNK_BYTES / 128 + 64 * 1024;

/// The buffer the file is read through.
const READ_BUFFER_BYTES: usize = 256 * 1024;

/// An opcode and a length: the head of every record.
const RECORD_HEAD: usize = 1 + 8;

/// The footer's body: summary start, summary offset start (u64 each), summary CRC (u32).
const FOOTER_BODY: usize = 8 + 8 + 4;

/// One record the review takes, read out of the data section or a chunk.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Item {
    /// A schema.
    Schema {
        /// Its id, which channels name.
        id: u16,
        /// Its name.
        name: String,
        /// Its encoding (`jsonschema`).
        encoding: String,
        /// Its bytes.
        data: Vec<u8>,
    },
    /// A channel.
    Channel {
        /// The channel's id, which messages name.
        id: u16,
        /// The id of its schema (0: none).
        schema_id: u16,
        /// Its topic.
        topic: String,
        /// Its messages' encoding (`json`).
        message_encoding: String,
        /// Its metadata.
        metadata: BTreeMap<String, String>,
    },
    /// A message on a channel.
    Message {
        /// The channel's id.
        channel: u16,
        /// Its sequence number.
        sequence: u32,
        /// The log time (ns).
        log_time: u64,
        /// The publish time (ns).
        publish_time: u64,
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
    /// The file does not start with the MCAP magic: nothing was read.
    NotMcap,
    /// The data section, its checksum, the summary and the footer are all sound.
    Whole,
    /// Reading stopped early, or the file's end is missing or damaged: why, and where.
    Stopped(String),
}

/// A damaged or cut file: what is wrong, said for the user.
type Damage = String;

/// Why a step of the reading could not go on: the file is damaged there, or the system failed to read it.
#[derive(Debug)]
enum Stop {
    Damage(Damage),
    Io(io::Error),
}

impl From<io::Error> for Stop {
    fn from(error: io::Error) -> Self {
        Stop::Io(error)
    }
}

impl From<Damage> for Stop {
    fn from(damage: Damage) -> Self {
        Stop::Damage(damage)
    }
}

/// The file, read front to back through a bounded buffer: where the reading is, how long the file was when
/// reading began, and the CRCs of the bytes read (all of them, and those of the summary section once it starts).
struct Source<R> {
    reader: BufReader<R>,
    at: u64,
    len: u64,
    crc: crc32fast::Hasher,
    summary_crc: Option<crc32fast::Hasher>,
}

impl<R: Read + Seek> Source<R> {
    fn new(mut reader: R) -> io::Result<Self> {
        let len = reader.seek(SeekFrom::End(0))?;
        reader.seek(SeekFrom::Start(0))?;
        Ok(Source {
            reader: BufReader::with_capacity(READ_BUFFER_BYTES, reader),
            at: 0,
            len,
            crc: crc32fast::Hasher::new(),
            summary_crc: None,
        })
    }

    /// The bytes after the reading's position.
    fn left(&self) -> u64 {
        self.len - self.at
    }

    /// Fills `into` with the next bytes, which the caller checked are there.
    fn fill(&mut self, into: &mut [u8]) -> io::Result<()> {
        self.reader.read_exact(into)?;
        self.crc.update(into);
        if let Some(summary) = &mut self.summary_crc {
            summary.update(into);
        }
        self.at += into.len() as u64;
        Ok(())
    }

    /// Reads through the next `len` bytes, which the caller checked are there, keeping none.
    fn skip(&mut self, mut len: u64) -> io::Result<()> {
        let mut scratch = [0; 8192];
        while len > 0 {
            let step = usize::try_from(len).map_or(scratch.len(), |len| len.min(scratch.len()));
            self.fill(&mut scratch[..step])?;
            len -= step as u64;
        }
        Ok(())
    }

    /// The next `len` bytes, which the caller checked are there and under the ceiling, in `into`.
    fn take(&mut self, len: u64, into: &mut Vec<u8>) -> io::Result<()> {
        into.clear();
        into.resize(usize::try_from(len).expect("under the ceiling"), 0);
        self.fill(into)
    }

    /// The head of the record at the reading's position: its opcode and length, checked against the bytes that
    /// follow; `None` at the very end of the file.
    fn head(&mut self) -> Result<Option<(u8, u64)>, Stop> {
        let at = self.at;
        if self.left() == 0 {
            return Ok(None);
        }
        if self.left() < RECORD_HEAD as u64 {
            return Err(Stop::Damage(format!(
                "the file ends inside the head of a record at byte {at}"
            )));
        }
        let mut head = [0; RECORD_HEAD];
        self.fill(&mut head)?;
        let opcode = head[0];
        let len = u64::from_le_bytes(head[1..].try_into().expect("eight bytes"));
        if len == u64::MAX {
            // The `mcap` writer fills a chunk's length in once the chunk is closed.
            return Err(Stop::Damage(format!(
                "the {} record at byte {at} was still being written (its length not filled in yet): the file was cut \
                 while it was written, or is damaged there",
                record_name(opcode)
            )));
        }
        if len > self.left() {
            return Err(Stop::Damage(format!(
                "the {} record at byte {at} claims {len} bytes but only {} follow: the file is cut or damaged there",
                record_name(opcode),
                self.left()
            )));
        }
        Ok(Some((opcode, len)))
    }

    /// The body of the record at `at` that the review takes, `len` bytes long, into `into`: refused above the
    /// ceiling.
    fn body(&mut self, opcode: u8, at: u64, len: u64, into: &mut Vec<u8>) -> Result<(), Stop> {
        if len > MAX_RECORD_BYTES {
            return Err(Stop::Damage(format!(
                "the {} record at byte {at} claims {len} bytes, more than the {MAX_RECORD_BYTES} the review reads a \
                 record in",
                record_name(opcode)
            )));
        }
        Ok(self.take(len, into)?)
    }
}

/// Reads the records of `reader` (a whole MCAP file) in file order, handing each [`Item`] to `take`; a chunk's
/// items are handed over only once the whole chunk has been read. `take` returns `Err(why)` to stop the reading
/// at a record that does not make sense to it. Only one record (and, for a chunk, its records decompressed) is
/// held at a time.
///
/// # Errors
///
/// When the system fails to read the file; damage is an [`Ending::Stopped`], not an error.
pub(super) fn read<R: Read + Seek>(
    reader: R,
    mut take: impl FnMut(Item) -> Result<(), Damage>,
) -> io::Result<Ending> {
    let mut source = Source::new(reader)?;
    let mut magic = [0; 8];
    if source.left() < magic.len() as u64 {
        return Ok(Ending::NotMcap);
    }
    source.fill(&mut magic)?;
    if magic != mcap::MAGIC {
        return Ok(Ending::NotMcap);
    }
    match read_records(&mut source, &mut take) {
        Ok(ending) => Ok(ending),
        Err(Stop::Damage(damage)) => Ok(Ending::Stopped(damage)),
        Err(Stop::Io(error)) => Err(error),
    }
}

/// The records after the magic, up to the data end record and through the summary.
fn read_records<R: Read + Seek>(
    source: &mut Source<R>,
    take: &mut impl FnMut(Item) -> Result<(), Damage>,
) -> Result<Ending, Stop> {
    let mut body = Vec::new();
    let mut chunks = Vec::new();
    loop {
        let at = source.at;
        // The data end record's CRC covers every byte before it.
        let crc_before = source.crc.clone();
        let Some((opcode, len)) = source.head()? else {
            return Ok(Ending::Stopped(format!(
                "the file ends at byte {at}, after its last complete record, before its data end record"
            )));
        };
        match opcode {
            op::DATA_END => {
                source.body(opcode, at, len, &mut body)?;
                check_data_crc(crc_before.finalize(), at, &body)?;
                let summary_start = source.at;
                return match check_summary(source, summary_start, &chunks) {
                    Ok(()) => Ok(Ending::Whole),
                    Err(Stop::Damage(damage)) => Ok(Ending::Stopped(format!(
                        "the data section is whole but the summary is missing or damaged ({damage})"
                    ))),
                    Err(stop) => Err(stop),
                };
            }
            op::FOOTER => {
                return Ok(Ending::Stopped(format!(
                    "a footer at byte {at} before any data end record: the file is damaged there"
                )));
            }
            op::CHUNK => {
                source.body(opcode, at, len, &mut body)?;
                let items = chunk_items(&body)
                    .map_err(|damage| format!("the chunk at byte {at} is damaged ({damage})"))?;
                for item in items {
                    take(item).map_err(|damage| format!("in the chunk at byte {at}: {damage}"))?;
                }
                chunks.push((at, RECORD_HEAD as u64 + len));
            }
            op::SCHEMA | op::CHANNEL | op::MESSAGE | op::METADATA | op::ATTACHMENT => {
                source.body(opcode, at, len, &mut body)?;
                let taken = item(opcode, &body).map_err(|damage| {
                    format!(
                        "the {} record at byte {at} is damaged ({damage})",
                        record_name(opcode)
                    )
                })?;
                if let Some(taken) = taken {
                    take(taken).map_err(|damage| {
                        format!(
                            "at the {} record at byte {at}: {damage}",
                            record_name(opcode)
                        )
                    })?;
                }
            }
            _ => source.skip(len)?,
        }
    }
}

/// The record at `at` of `bytes` (a chunk's records): its opcode and body, `None` at the very end of `bytes`, or
/// what is wrong with its framing.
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

/// Checks the data end record's CRC (`body`) against `crc`, that of everything before it (0: none was written).
fn check_data_crc(crc: u32, at: u64, body: &[u8]) -> Result<(), Damage> {
    let saved = Fields { bytes: body }
        .u32("data section CRC")
        .map_err(|damage| format!("the data end record at byte {at} is damaged ({damage})"))?;
    if saved != 0 && crc != saved {
        return Err(format!(
            "the data section's checksum does not match: a record before byte {at} is damaged, so what was read \
             may be wrong"
        ));
    }
    Ok(())
}

/// The chunk offset and length that a chunk index's first fields (start and end time, offset, length) name, if
/// its body holds them.
fn indexed_chunk(body: &[u8]) -> Option<(u64, u64)> {
    let mut fields = Fields { bytes: body };
    fields.u64("").ok()?;
    fields.u64("").ok()?;
    Some((fields.u64("").ok()?, fields.u64("").ok()?))
}

/// Checks the summary section from `start` (the reading's position) on: its records' framing, the footer and
/// the end magic, the footer's offsets and CRC, and that every chunk read has its index (`chunks`: offset and
/// length of each). Only the first fields of a chunk index are kept, so a summary is read in bounded memory too.
fn check_summary<R: Read + Seek>(
    source: &mut Source<R>,
    start: u64,
    chunks: &[(u64, u64)],
) -> Result<(), Stop> {
    source.summary_crc = Some(crc32fast::Hasher::new());
    let mut records = 0_u64;
    let mut indexed = HashSet::new();
    let mut summary_offsets = HashSet::new();
    let mut first_fields = Vec::new();
    let footer_at = loop {
        let at = source.at;
        let Some((opcode, len)) = source.head()? else {
            return Err(Stop::Damage(format!(
                "the file ends at byte {at} without a footer"
            )));
        };
        if opcode == op::FOOTER {
            if len != FOOTER_BODY as u64 {
                return Err(Stop::Damage(format!(
                    "the footer at byte {at} is not followed by the end magic alone"
                )));
            }
            break at;
        }
        records += 1;
        match opcode {
            op::CHUNK_INDEX => {
                let kept = len.min(32);
                source.take(kept, &mut first_fields)?;
                source.skip(len - kept)?;
                indexed.extend(indexed_chunk(&first_fields));
            }
            op::SUMMARY_OFFSET => {
                summary_offsets.insert(at);
                source.skip(len)?;
            }
            _ => source.skip(len)?,
        }
    };
    // The summary's CRC covers it up to the footer's own CRC.
    let mut footer = [0; FOOTER_BODY];
    source.fill(&mut footer[..16])?;
    let computed = source.summary_crc.take().expect("started above").finalize();
    source.fill(&mut footer[16..])?;
    let mut end = [0; 8];
    if source.left() != end.len() as u64 || {
        source.fill(&mut end)?;
        end != mcap::MAGIC
    } {
        return Err(Stop::Damage(format!(
            "the footer at byte {footer_at} is not followed by the end magic alone"
        )));
    }
    let mut fields = Fields { bytes: &footer };
    let summary_start = fields.u64("summary start")?;
    let summary_offset_start = fields.u64("summary offset start")?;
    let saved = fields.u32("summary CRC")?;
    if summary_start == 0 || records == 0 {
        return Err(Stop::Damage("the footer says there is none".to_owned()));
    }
    if summary_start != start {
        return Err(Stop::Damage(format!(
            "the footer places the summary at byte {summary_start}, not at byte {start}"
        )));
    }
    if summary_offset_start != 0 && !summary_offsets.contains(&summary_offset_start) {
        return Err(Stop::Damage(format!(
            "the footer's summary offsets at byte {summary_offset_start} are not there"
        )));
    }
    if saved != 0 && computed != saved {
        return Err(Stop::Damage("its checksum does not match".to_owned()));
    }
    if let Some((chunk_at, _)) = chunks.iter().find(|chunk| !indexed.contains(chunk)) {
        return Err(Stop::Damage(format!(
            "the chunk at byte {chunk_at} has no index"
        )));
    }
    Ok(())
}
