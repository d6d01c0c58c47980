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

use std::collections::HashSet;
use std::io::{self, BufReader, Read, Seek, SeekFrom};

use mcap::records::op;

use crate::item::{Damage, Ending, Item, MAX_RECORD_BYTES, RECORD_HEAD};
use crate::record_body::{Fields, chunk_items, item, record_name};

/// The buffer the file is read through.
const READ_BUFFER_BYTES: usize = 256 * 1024;

/// The footer's body: summary start, summary offset start (u64 each), summary CRC (u32).
const FOOTER_BODY: usize = 8 + 8 + 4;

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
    let (footer, computed) = read_footer(source, footer_at)?;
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

/// The footer's body (the source is at it, the footer at `footer_at` began there) and the summary's CRC, which
/// covers the summary up to the footer's own CRC; the end magic must follow, and nothing else.
fn read_footer<R: Read + Seek>(
    source: &mut Source<R>,
    footer_at: u64,
) -> Result<([u8; FOOTER_BODY], u32), Stop> {
    let mut footer = [0; FOOTER_BODY];
    source.fill(&mut footer[..16])?;
    let computed = source
        .summary_crc
        .take()
        .expect("the summary's CRC is started before its records")
        .finalize();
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
    Ok((footer, computed))
}
