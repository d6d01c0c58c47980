//! `review`: a learning's MCAP log read back, its configuration and table of generations printed, its figures
//! drawn.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use robot_log::plots::FigureFormat;
use robot_log::review::{ReviewOptions, RunChoice, review};

use crate::test::parse_format;

/// The flags of `review`.
#[derive(Debug, Clone, Args)]
pub(crate) struct ReviewArgs {
    /// The MCAP log of a learning.
    file: PathBuf,
    /// Write figures into this directory: per behaviour, the mean fitness per generation (± one standard
    /// deviation) and a run's trajectory on the pitch (existing figures of the same names are replaced).
    #[arg(long, value_name = "DIR")]
    plots: Option<PathBuf>,
    /// The format of the `--plots` figures: png (bitmaps, `*.png`) or svg (vector, `*.svg`, for papers; the text
    /// is left to the viewer's sans-serif font).
    #[arg(long, default_value_t = FigureFormat::Png, value_name = "FORMAT", value_parser = parse_format, requires = "plots")]
    format: FigureFormat,
    /// The run whose trajectory to draw, as BEHAVIOUR:GENERATION:INDIVIDUAL (e.g. ball-chasing:29:3); may be
    /// repeated. Default: each behaviour's best individual of its last generation, its last run.
    #[arg(long = "run", value_name = "RUN")]
    runs: Vec<RunChoice>,
}

/// Prints the review of a log and the figures written.
pub(crate) fn run(args: &ReviewArgs) -> Result<()> {
    let outcome = review(&ReviewOptions {
        file: args.file.clone(),
        plots: args.plots.clone(),
        format: args.format,
        runs: args.runs.clone(),
    })?;
    print!("{}", outcome.review);
    for figure in &outcome.figures {
        println!("wrote {}", figure.display());
    }
    Ok(())
}
