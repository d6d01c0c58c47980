//! `review`: a learning's MCAP log read back, its configuration, provenance, table of generations and attachments
//! printed, its figures drawn, one attachment extracted, or what is readable of it recovered into a new, whole and
//! indexed file.

use std::path::{Path, PathBuf};

use std::io::Write;

use anyhow::{Context, Result, bail};
use clap::Args;
use robot_plots::FigureFormat;
use robot_review::{Readable, Recovery, ReviewOptions, RunChoice, recover, review};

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
    /// Write the bytes of the attachment NAME (as listed, e.g. ball_chasing/gen-003.json) to standard output, or
    /// to --out, and nothing else.
    #[arg(long, value_name = "NAME", conflicts_with_all = ["plots", "runs"])]
    extract: Option<String>,
    /// Where --extract writes the attachment: a new file (an existing one is refused).
    #[arg(long, value_name = "PATH", requires = "extract")]
    out: Option<PathBuf>,
    /// Write everything readable in FILE (a log cut by a killed learning, or damaged) into OUT, a new, complete
    /// and indexed MCAP file that viewers reading only indexed files (Foxglove) open: the `mcap recover` of our
    /// logs. An existing OUT, and FILE itself, are refused.
    #[arg(long, value_name = "OUT", conflicts_with_all = ["plots", "runs", "extract"])]
    recover: Option<PathBuf>,
}

/// Prints the review of a log and the figures written, extracts one attachment, or recovers the log.
pub(crate) fn run(args: &ReviewArgs) -> Result<()> {
    if let Some(out) = &args.recover {
        if same_file(out, &args.file) {
            bail!(
                "{} is the log being recovered: --recover writes a new file beside it",
                out.display()
            );
        }
        if out.exists() {
            bail!(
                "{} exists already: --recover writes a new file and never overwrites one",
                out.display()
            );
        }
        let recovery = recover(&args.file, out)?;
        out!("{}", recovered(&recovery));
        return Ok(());
    }
    if let Some(name) = &args.extract {
        let review = robot_review::Review::read(&args.file)?;
        match &args.out {
            Some(out) => {
                if out.exists() {
                    bail!(
                        "{} exists already: --extract does not overwrite it",
                        out.display()
                    );
                }
                review.extract(name, out)?;
                eprintln!("wrote {name} to {}", out.display());
            }
            None => {
                let attachment = review.attachment(name)?;
                let mut stdout = std::io::stdout().lock();
                stdout
                    .write_all(&attachment.data)
                    .and_then(|()| stdout.flush())
                    .context("writing the attachment to standard output")?;
            }
        }
        return Ok(());
    }
    let outcome = review(&ReviewOptions {
        file: args.file.clone(),
        plots: args.plots.clone(),
        format: args.format,
        runs: args.runs.clone(),
    })?;
    out!("{}", outcome.review);
    for figure in &outcome.figures {
        outln!("wrote {}", figure.display());
    }
    Ok(())
}

/// Whether `a` and `b` name the same existing file (through links and relative paths alike).
fn same_file(a: &Path, b: &Path) -> bool {
    matches!((a.canonicalize(), b.canonicalize()), (Ok(a), Ok(b)) if a == b)
}

/// What a recovery copied and where its reading stopped, for the user.
fn recovered(recovery: &Recovery) -> String {
    let review = &recovery.review;
    let read = match &review.readable {
        Readable::Whole => "the whole file was read: nothing was lost".to_owned(),
        Readable::Sequential { stopped } => format!("reading stopped: {stopped}"),
    };
    format!(
        "recovered {} into {}\n  messages      {}\n  channels      {} ({} schemas)\n  attachments   {}\n  \
         metadata      {}\n  runs          {} scored, {} generations closed\n  {read}\n",
        review.path.display(),
        recovery.out.display(),
        recovery.messages,
        recovery.channels,
        recovery.schemas,
        recovery.attachments,
        recovery.metadata,
        review.runs.len(),
        review.generations.len(),
    )
}
