//! What can go wrong reading, reviewing and recovering an MCAP log, and drawing its figures.

use std::path::PathBuf;

use robot_plots::PlotError;

/// An error of the review.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReviewError {
    /// A file could not be created, read or written.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the system said.
        error: std::io::Error,
    },
    /// The MCAP writer of a recovery failed.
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
    /// A run was chosen (`--run`) that the log does not hold.
    #[error("run {run} is not in {path}: it holds {holds}")]
    NoSuchRun {
        /// The log.
        path: PathBuf,
        /// The run, as `--run` names it (`ball_chasing:29:3`).
        run: String,
        /// The runs the log holds, in words (`runs ball_chasing:0..=29:0..=9 and …`, or `no runs`).
        holds: String,
    },
    /// A figure was asked of a run whose path the review did not keep.
    #[error("figure {path}: {reason}")]
    Plot {
        /// The figure's file.
        path: PathBuf,
        /// What is missing.
        reason: String,
    },
    /// A figure could not be drawn or saved.
    #[error(transparent)]
    Figure(#[from] PlotError),
}

impl ReviewError {
    /// Wraps an IO error with the path it concerns.
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> ReviewError {
        ReviewError::Io {
            path: path.into(),
            error: source,
        }
    }
}

// By hand rather than `#[from]`: the message already says the inner error, which as a `source` would be said a
// second time by every printer of the chain (`anyhow`'s `{:#}`).
impl From<mcap::McapError> for ReviewError {
    fn from(error: mcap::McapError) -> Self {
        ReviewError::Write(error)
    }
}
