//! What can go wrong drawing a figure.

use std::path::PathBuf;

/// An error of the figures.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// A figure could not be drawn or saved.
    #[error("figure {path}: {reason}")]
    Plot {
        /// The figure's file.
        path: PathBuf,
        /// What failed.
        reason: String,
    },
}
