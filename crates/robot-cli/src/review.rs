//! `review`: a learning's MCAP log read back, its configuration and table of generations printed, its figures
//! drawn.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use robot_log::review::{ReviewOptions, RunChoice, review};

/// The flags of `review`.
#[derive(Debug, Clone, Args)]
pub(crate) struct ReviewArgs {
    /// The MCAP log of a learning.
    file: PathBuf,
    /// Write PNG figures into this directory: per behaviour, the mean fitness per generation (± one standard
    /// deviation) and a run's trajectory on the pitch.
    #[arg(long, value_name = "DIR")]
    plots: Option<PathBuf>,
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
        runs: args.runs.clone(),
    })?;
    print!("{}", outcome.review);
    for figure in &outcome.figures {
        println!("wrote {}", figure.display());
    }
    Ok(())
}
