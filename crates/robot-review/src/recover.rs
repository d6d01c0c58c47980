//! The recovery of a cut or damaged log (`review FILE --recover OUT`, the `mcap recover` of our logs): the file
//! is read as the review reads it, and every record the review took (schemas, channels, messages, metadata,
//! attachments) is written, with its ids, times and sequence numbers, into a new file by the `mcap` crate's
//! writer, which closes it with everything a cut file lacks: the data end, the summary with its schemas and
//! channels, statistics, chunk, message, metadata and attachment indexes, and the footer. So a viewer that reads
//! only indexed files (Foxglove) opens the copy.

use std::collections::BTreeSet;
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, McapError, Writer};

use robot_log::write::write_options;

use crate::error::ReviewError;
use crate::item::Item;
use crate::paths::Keep;
use crate::review::{Review, open_log, read_log};

/// What [`recover`] copied.
#[derive(Debug, Clone, PartialEq)]
pub struct Recovery {
    /// The copy written.
    pub out: PathBuf,
    /// The schemas copied.
    pub schemas: usize,
    /// The channels copied.
    pub channels: usize,
    /// The messages copied.
    pub messages: u64,
    /// The metadata records copied.
    pub metadata: usize,
    /// The attachments copied, with their CRCs checked.
    pub attachments: usize,
    /// The review of the file read: how much of it could be read, and where and why reading stopped.
    pub review: Review,
}

/// The recovery's copy under way.
struct Copy {
    writer: Writer<BufWriter<File>>,
    schemas: BTreeSet<u16>,
    channels: BTreeSet<u16>,
    messages: u64,
    metadata: usize,
    attachments: usize,
    /// The first failure to write the copy, which stops the reading.
    failed: Option<ReviewError>,
}

impl Copy {
    /// Writes one item; `Err(why)` when the copy cannot hold it (a message on a channel never defined, ids
    /// that contradict each other), which ends the reading there as damage does.
    fn take(&mut self, item: &Item) -> Result<(), String> {
        let written = match item {
            Item::Schema {
                id,
                name,
                encoding,
                data,
            } => self
                .writer
                .add_schema_with_id(*id, name, encoding, data)
                .map(|_| {
                    self.schemas.insert(*id);
                }),
            Item::Channel {
                id,
                schema_id,
                topic,
                message_encoding,
                metadata,
            } => self
                .writer
                .add_channel_with_id(*id, *schema_id, topic, message_encoding, metadata)
                .map(|_| {
                    self.channels.insert(*id);
                }),
            Item::Message {
                channel,
                sequence,
                log_time,
                publish_time,
                data,
            } => {
                let header = MessageHeader {
                    channel_id: *channel,
                    sequence: *sequence,
                    log_time: *log_time,
                    publish_time: *publish_time,
                };
                self.writer
                    .write_to_known_channel(&header, data)
                    .map(|()| self.messages += 1)
            }
            Item::Metadata { name, fields } => self
                .writer
                .write_metadata(&Metadata {
                    name: name.clone(),
                    metadata: fields.clone(),
                })
                .map(|()| self.metadata += 1),
            Item::Attachment(attachment) => self
                .writer
                .attach(&Attachment {
                    log_time: attachment.log_time,
                    create_time: attachment.create_time,
                    name: attachment.name.clone(),
                    media_type: attachment.media_type.clone(),
                    data: attachment.data.as_slice().into(),
                })
                .map(|()| self.attachments += 1),
        };
        match written {
            Ok(()) => Ok(()),
            Err(McapError::Io(error)) => {
                let why = format!("the copy could not be written ({error})");
                self.failed = Some(ReviewError::Write(McapError::Io(error)));
                Err(why)
            }
            Err(refused) => Err(format!("the copy cannot hold it ({refused})")),
        }
    }
}

/// Writes everything readable in the log at `file`, up to its end or its first damage, into `out`, a new file,
/// complete and indexed (chunked and zstd-compressed, with the summary, statistics and every index): the
/// schemas, channels, messages, metadata and attachments the review reads, with their ids and times.
///
/// `out` is created only if it does not exist (never over a file, so never over `file`), and removed again when
/// the recovery fails.
///
/// # Errors
///
/// [`ReviewError::Io`] naming `out` when it exists already or cannot be written, or naming `file` when that cannot
/// be read; [`ReviewError::NotMcap`] and [`ReviewError::NotALearningLog`] as [`Review::read`]; [`ReviewError::Write`]
/// when the writer fails.
pub fn recover(file: &Path, out: &Path) -> Result<Recovery, ReviewError> {
    let input = open_log(file)?;
    // `create_new`: an existing file (the input among them) is refused rather than replaced, atomically.
    let created = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(out)
        .map_err(|error| ReviewError::io(out, error))?;
    let copied = copy(file, input, created, out);
    if copied.is_err() {
        let _ = std::fs::remove_file(out);
    }
    copied
}

/// The recovery into `created` (the new file `out`) of the log `input` (at `file`).
fn copy(file: &Path, input: File, created: File, out: &Path) -> Result<Recovery, ReviewError> {
    let options = write_options(concat!(
        "robot-client ",
        env!("CARGO_PKG_VERSION"),
        " review --recover (mcap 0.26)"
    ));
    let mut copy = Copy {
        writer: options.create(BufWriter::new(created))?,
        schemas: BTreeSet::new(),
        channels: BTreeSet::new(),
        messages: 0,
        metadata: 0,
        attachments: 0,
        failed: None,
    };
    let review = read_log(file, input, Keep::Drawn(&[]), |item| copy.take(item))?;
    if let Some(failed) = copy.failed {
        return Err(failed);
    }
    copy.writer.finish()?;
    let written = copy.writer.into_inner();
    written
        .into_inner()
        .map_err(|error| ReviewError::io(out, error.into_error()))
        .and_then(|mut file| {
            file.flush()
                .and_then(|()| file.sync_all())
                .map_err(|error| ReviewError::io(out, error))
        })?;
    Ok(Recovery {
        out: out.to_owned(),
        schemas: copy.schemas.len(),
        channels: copy.channels.len(),
        messages: copy.messages,
        metadata: copy.metadata,
        attachments: copy.attachments,
        review,
    })
}
