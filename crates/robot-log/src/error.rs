//! What can go wrong writing, reading and reviewing an MCAP log.

use std::path::PathBuf;

use robot_client::ClientError;

/// An error of the MCAP log, its review or its figures.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LogError {
    /// A file could not be created, read or written.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the system said.
        error: std::io::Error,
    },
    /// The MCAP writer failed (the log stops at the first failure; the learning goes on).
    #[error("writing the MCAP log: {0}")]
    Write(mcap::McapError),
    /// The file is not an MCAP file at all (wrong magic bytes).
    #[error("{path} is not an MCAP file (it does not start with the MCAP magic bytes)")]
    NotMcap {
        /// The file.
        path: PathBuf,
    },
    /// The file is MCAP but holds no learning: no `learning` metadata record before its first damage.
    #[error("{path} holds no learning log (no `learning` metadata record{detail})")]
    NotALearningLog {
        /// The file.
        path: PathBuf,
        /// Where reading stopped, if it did.
        detail: String,
    },
    /// A message or the metadata did not decode as the schema of its topic says.
    #[error("message on `{topic}` does not match its schema: {reason}")]
    BadMessage {
        /// The topic (or `metadata`).
        topic: String,
        /// What is wrong.
        reason: String,
    },
    /// The log holds no attachment of the name asked for.
    #[error("{path} has no attachment `{name}`: {available}")]
    NoSuchAttachment {
        /// The file.
        path: PathBuf,
        /// The name asked for.
        name: String,
        /// What it holds instead.
        available: String,
    },
    /// The ground-truth source failed; the log goes on without the truth.
    #[error("ground truth: {0}")]
    GroundTruth(#[source] ClientError),
    /// The live view was asked to listen beyond loopback without being allowed to.
    #[error(
        "the live view would listen on {address}, beyond loopback, where anyone who reaches it can watch: allow it \
         explicitly (--live-beyond-loopback) or use a loopback address"
    )]
    LiveBeyondLoopback {
        /// The address asked for.
        address: std::net::SocketAddr,
    },
    /// The live view cannot listen where it was asked to.
    #[error("the live view cannot listen on {address}: {error}")]
    LiveListen {
        /// The address asked for.
        address: std::net::SocketAddr,
        /// What the system said.
        error: std::io::Error,
    },
    /// A figure could not be drawn or saved.
    #[error("figure {path}: {reason}")]
    Plot {
        /// The figure's file.
        path: PathBuf,
        /// What failed.
        reason: String,
    },
}

impl LogError {
    /// Wraps an IO error with the path it concerns.
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> LogError {
        LogError::Io {
            path: path.into(),
            error: source,
        }
    }
}

// By hand rather than `#[from]`: the message already says the inner error, which as a `source` would be said a
// second time by every printer of the chain (`anyhow`'s `{:#}`).
impl From<mcap::McapError> for LogError {
    fn from(error: mcap::McapError) -> Self {
        LogError::Write(error)
    }
}
