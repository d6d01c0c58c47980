//! `review` as one call: read a log and, when asked, write its figures.

use std::path::PathBuf;

use robot_plots::FigureFormat;

use crate::choice::RunChoice;
use crate::error::ReviewError;
use crate::figures::write_plots_as;
use crate::review::Review;

/// What to review: a learning's MCAP log, and what to draw from it.
#[derive(Debug, Clone, PartialEq)]
pub struct ReviewOptions {
    /// The MCAP log of a learning.
    pub file: PathBuf,
    /// Write figures into this directory: per behaviour, the mean fitness per generation (± one standard
    /// deviation) and a run's trajectory on the pitch.
    pub plots: Option<PathBuf>,
    /// The figures' file format (PNG by default).
    pub format: FigureFormat,
    /// The runs whose trajectories to draw; empty: each behaviour's best individual of its last generation, its
    /// last run.
    pub runs: Vec<RunChoice>,
}

/// What [`review`] produced.
#[derive(Debug, Clone, PartialEq)]
pub struct ReviewOutcome {
    /// What was read.
    pub review: Review,
    /// The figures written, if [`ReviewOptions::plots`] asked for them.
    pub figures: Vec<PathBuf>,
}

/// Reads the log and, when asked, writes the figures.
///
/// # Errors
///
/// As [`Review::read`] and [`write_plots_as`].
pub fn review(options: &ReviewOptions) -> Result<ReviewOutcome, ReviewError> {
    let review = Review::read_for(&options.file, &options.runs)?;
    // Checked before any figure is drawn, and without `--plots` too, where a run not in the log would otherwise
    // be taken silently.
    for choice in &options.runs {
        review.chosen_run(*choice)?;
    }
    let figures = match &options.plots {
        Some(dir) => write_plots_as(&review, dir, &options.runs, options.format)?,
        None => Vec::new(),
    };
    Ok(ReviewOutcome { review, figures })
}
