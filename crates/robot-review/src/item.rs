//! The records the review takes out of an MCAP file ([`Item`]), how far a file could be read ([`Ending`]), and
//! the ceilings every record is held to.

use std::collections::BTreeMap;

/// The most bytes a chunk may decompress to. The log's writer closes a chunk at 1 MiB; a chunk that claims more
/// than this is damaged, and its claim is refused before anything is reserved.
pub(crate) const MAX_CHUNK_BYTES: u64 = 64 * 1024 * 1024;

/// The most bytes a record the review takes may hold: a chunk of [`MAX_CHUNK_BYTES`] compressed (neither zstd
/// nor lz4 grows what it compresses by more than 1/128) with room for its header. A longer record is refused as
/// damage before anything is reserved for it; a log's other records (messages, attachments) are far smaller.
pub(crate) const MAX_RECORD_BYTES: u64 = MAX_CHUNK_BYTES + MAX_CHUNK_BYTES / 128 + 64 * 1024;

/// An opcode and a length: the head of every record.
pub(crate) const RECORD_HEAD: usize = 1 + 8;

/// One record the review takes, read out of the data section or a chunk.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Item {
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
pub(crate) struct AttachmentItem {
    /// Its name.
    pub(crate) name: String,
    /// Its media type.
    pub(crate) media_type: String,
    /// The log time (ns).
    pub(crate) log_time: u64,
    /// The creation time (ns).
    pub(crate) create_time: u64,
    /// Its bytes.
    pub(crate) data: Vec<u8>,
}

/// How far a file could be read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Ending {
    /// The file does not start with the MCAP magic: nothing was read.
    NotMcap,
    /// The data section, its checksum, the summary and the footer are all sound.
    Whole,
    /// Reading stopped early, or the file's end is missing or damaged: why, and where.
    Stopped(String),
}

/// A damaged or cut file: what is wrong, said for the user.
pub(crate) type Damage = String;
