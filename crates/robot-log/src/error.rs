//! What can go wrong writing an MCAP log.

use std::path::PathBuf;

use robot_client::ClientError;

/// An error of writing the MCAP log.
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
    /// A message could not be encoded as the schema of its topic says.
    #[error("message on `{topic}` does not match its schema: {reason}")]
    BadMessage {
        /// The topic.
        topic: String,
        /// What is wrong.
        reason: String,
    },
    /// The ground-truth source failed; the log goes on without the truth.
    #[error("ground truth: {0}")]
    GroundTruth(#[source] ClientError),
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
