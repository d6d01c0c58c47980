//! The log's file sink: one indexed MCAP file with every schema and channel registered up front, written one
//! message, metadata record or attachment at a time, stopped at its first error (which it keeps).

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{Seek, Write};

use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, WriteOptions, Writer};

use crate::channel::Channel;
use crate::error::LogError;

/// How our logs are written, by the learning and by `review --recover` alike, with `library` naming the writer.
#[must_use]
pub fn write_options(library: &'static str) -> WriteOptions {
    WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .profile("")
        .library(library)
        // One thread: the machine's cores belong to the simulation, and the bytes stay the same run to run.
        .compression_threads(0)
        // zstd's fastest level: a log is written far more often than it is read, and it still compresses ~8×.
        .compression_level(1)
}

/// The MCAP channel id of every [`Channel`], by its index.
#[derive(Debug, Clone, Copy, Default)]
struct ChannelIds([u16; Channel::ALL.len()]);

impl ChannelIds {
    /// Registers every schema (once each, in the order of the channels that first use them), then every channel.
    fn register<W: Write + Seek>(writer: &mut Writer<W>) -> Result<ChannelIds, LogError> {
        let mut schemas: Vec<(&str, u16)> = Vec::new();
        for channel in Channel::ALL {
            let name = channel.schema_name();
            if !schemas.iter().any(|(known, _)| *known == name) {
                let id = writer.add_schema(name, "jsonschema", channel.schema().as_bytes())?;
                schemas.push((name, id));
            }
        }
        let none = BTreeMap::new();
        let mut ids = ChannelIds::default();
        for channel in Channel::ALL {
            let schema = schemas
                .iter()
                .find(|(name, _)| *name == channel.schema_name())
                .map_or(0, |(_, id)| *id);
            ids.0[channel.index()] = writer.add_channel(schema, channel.topic(), "json", &none)?;
        }
        Ok(ids)
    }

    fn of(self, channel: Channel) -> u16 {
        self.0[channel.index()]
    }
}

/// The MCAP file a log writes, or none (a log that only feeds a live view); after its first error it writes
/// nothing more and keeps the error.
pub(super) struct McapFile<W: Write + Seek> {
    writer: Option<Writer<W>>,
    channels: ChannelIds,
    sequence: u32,
    error: Option<LogError>,
    /// A second handle on the file the writer writes, to flush it to disk ([`McapFile::make_durable`]).
    disk: Option<File>,
}

impl<W: Write + Seek> McapFile<W> {
    /// Starts the file on `writer`: the MCAP header, every schema and every channel (so the summary lists every
    /// topic even when a short learning leaves some empty).
    pub(super) fn start(writer: W) -> Result<Self, LogError> {
        let mut writer = write_options(concat!(
            "robot-client ",
            env!("CARGO_PKG_VERSION"),
            " (mcap 0.26)"
        ))
        .create(writer)?;
        let channels = ChannelIds::register(&mut writer)?;
        Ok(McapFile {
            writer: Some(writer),
            channels,
            sequence: 0,
            error: None,
            disk: None,
        })
    }

    /// No file at all.
    pub(super) fn none() -> Self {
        McapFile {
            writer: None,
            channels: ChannelIds::default(),
            sequence: 0,
            error: None,
            disk: None,
        }
    }

    /// Whether the file is open (started, not yet closed, no error met).
    pub(super) fn is_open(&self) -> bool {
        self.writer.is_some()
    }

    /// The first error the file met, if any.
    pub(super) fn error(&self) -> Option<&LogError> {
        self.error.as_ref()
    }

    /// Takes the first error the file met, if any.
    pub(super) fn take_error(&mut self) -> Option<LogError> {
        self.error.take()
    }

    /// Keeps the first error and stops the file there.
    pub(super) fn keep(&mut self, result: Result<(), LogError>) {
        if let Err(error) = result {
            tracing::warn!(%error, "the MCAP log stopped");
            self.writer = None;
            if self.error.is_none() {
                self.error = Some(error);
            }
        }
    }

    /// Writes the encoded message `data` on `channel` at log time `time_ns`.
    pub(super) fn message(&mut self, channel: Channel, time_ns: u64, data: &[u8]) {
        let Some(writer) = self.writer.as_mut() else {
            return;
        };
        self.sequence = self.sequence.wrapping_add(1);
        let header = MessageHeader {
            channel_id: self.channels.of(channel),
            sequence: self.sequence,
            log_time: time_ns,
            publish_time: time_ns,
        };
        let result = writer.write_to_known_channel(&header, data);
        self.keep(result.map_err(LogError::from));
    }

    /// Writes the metadata record `name` with `fields`.
    pub(super) fn metadata(&mut self, name: &str, fields: BTreeMap<String, String>) {
        let Some(writer) = self.writer.as_mut() else {
            return;
        };
        let result = writer.write_metadata(&Metadata {
            name: name.to_owned(),
            metadata: fields,
        });
        self.keep(result.map_err(LogError::from));
    }

    /// Writes one attachment at log time `time_ns` (its creation time too: the simulation clock, so the bytes
    /// stay the same run to run). The writer closes the chunk under way first: attachments sit between chunks.
    pub(super) fn attach(&mut self, time_ns: u64, name: String, media_type: &str, data: &[u8]) {
        let Some(writer) = self.writer.as_mut() else {
            return;
        };
        let result = writer.attach(&Attachment {
            log_time: time_ns,
            create_time: time_ns,
            name,
            media_type: media_type.to_owned(),
            data: Cow::Borrowed(data),
        });
        self.keep(result.map_err(LogError::from));
    }

    /// Closes the current chunk, so that everything so far is readable even if the process dies.
    pub(super) fn flush(&mut self) {
        if let Some(writer) = self.writer.as_mut() {
            let result = writer.flush();
            self.keep(result.map_err(LogError::from));
        }
    }

    /// Flushes `disk`, a handle on the file the writer writes, to disk when asked ([`McapFile::make_durable`]).
    pub(super) fn set_disk(&mut self, disk: File) {
        self.disk = Some(disk);
    }

    /// Flushes what the writer has handed to the system (every closed chunk: one closes after every run) to disk.
    /// The file's bytes stay what they would be: no chunk is closed for it.
    pub(super) fn make_durable(&mut self) {
        if let (Some(_), Some(disk)) = (&self.writer, &self.disk)
            && let Err(error) = disk.sync_data()
        {
            tracing::warn!(%error, "the MCAP log could not be flushed to disk");
        }
    }

    /// Writes the summary section and the footer; the file is closed afterwards.
    pub(super) fn close(&mut self) {
        if let Some(mut writer) = self.writer.take() {
            let result = writer.finish().map(drop);
            self.keep(result.map_err(LogError::from));
        }
    }
}

impl<W: Write + Seek> Drop for McapFile<W> {
    fn drop(&mut self) {
        if let Some(mut writer) = self.writer.take() {
            // `Writer` would do the same on drop; doing it here keeps the order explicit.
            let _ = writer.finish();
        }
    }
}
