//! `review`: a learning's MCAP log read back, its configuration, provenance, table of generations and attachments
//! printed (as text, or with `--json` as one JSON document), its figures drawn, one attachment extracted, or what
//! is readable of it recovered into a new, whole and indexed file.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;
use robot_client::layers::behaviour::LearnedBehaviour;
use robot_client::learning::{EpisodeStarts, Schedule};
use robot_log::schema::{
    CommandFitMessage, FitnessMessage, GenerationMessage, PointMm, PoseMm, RefitMessage, RunMessage,
};
use robot_plots::FigureFormat;
use robot_review::{Readable, Recovery, Review, ReviewOptions, RunChoice, recover, review};
use serde::Serialize;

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
    /// Print the review as one JSON document instead of text, for scripts: the configuration and provenance, per
    /// behaviour every generation, the refits, the attachments; each `--run`'s run with its path, the figures
    /// `--plots` wrote, what `--recover` copied (docs/robot-client.md gives the shape). Not with `--extract`, whose
    /// output is the attachment's own bytes.
    #[arg(long, conflicts_with = "extract")]
    json: bool,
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
        if args.json {
            let document = ReviewDocument {
                recovery: Some(RecoveryJson::of(&recovery)),
                ..ReviewDocument::of(&recovery.review, &[])?
            };
            outln!("{}", serde_json::to_string_pretty(&document)?);
        } else {
            out!("{}", recovered(&recovery));
        }
        return Ok(());
    }
    if let Some(name) = &args.extract {
        let review = Review::read(&args.file)?;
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
    if args.json {
        let document = ReviewDocument {
            figures: args.plots.as_ref().map(|_| outcome.figures.as_slice()),
            ..ReviewDocument::of(&outcome.review, &args.runs)?
        };
        outln!("{}", serde_json::to_string_pretty(&document)?);
        return Ok(());
    }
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

/// `review --json`: everything the text prints, as data (docs/robot-client.md, "A review as JSON"). Numbers are
/// numbers and names the log's snake_case names; a field the log does not hold is `null`.
#[derive(Serialize)]
struct ReviewDocument<'a> {
    /// The log read.
    file: &'a Path,
    /// The configuration and provenance, from the log's `learning` metadata.
    learning: LearningJson<'a>,
    /// The scored runs read.
    runs_scored: usize,
    /// The messages read, all topics.
    messages: u64,
    /// `whole`, or `sequential` for a cut or damaged file read up to its first damage.
    readable: &'static str,
    /// Why and where a `sequential` reading stopped; `null` for a whole file.
    stopped: Option<&'a str>,
    /// Per behaviour with generations or runs, ball-chasing first, its closed generations.
    behaviours: Vec<BehaviourJson<'a>>,
    /// The calibrated learning's refits in order (the last is the model the text's table shows); empty for the
    /// paper's GA.
    refits: Vec<RefitJson<'a>>,
    /// The attachments, in file order.
    attachments: Vec<AttachmentJson<'a>>,
    /// With `--run`: each chosen run, in the order asked.
    #[serde(skip_serializing_if = "Option::is_none")]
    runs: Option<Vec<RunJson<'a>>>,
    /// With `--plots`: the figures written.
    #[serde(skip_serializing_if = "Option::is_none")]
    figures: Option<&'a [PathBuf]>,
    /// With `--recover`: what was copied, and where.
    #[serde(skip_serializing_if = "Option::is_none")]
    recovery: Option<RecoveryJson<'a>>,
}

impl<'a> ReviewDocument<'a> {
    /// The document of `review`, with the runs `choices` pick (none without `--run`); no figures, no recovery.
    fn of(review: &'a Review, choices: &[RunChoice]) -> Result<ReviewDocument<'a>> {
        let runs = if choices.is_empty() {
            None
        } else {
            let runs = choices
                .iter()
                .map(|choice| Ok(RunJson::of(review, review.chosen_run(*choice)?)))
                .collect::<Result<_>>()?;
            Some(runs)
        };
        let (readable, stopped) = match &review.readable {
            Readable::Whole => ("whole", None),
            Readable::Sequential { stopped } => ("sequential", Some(stopped.as_str())),
        };
        Ok(ReviewDocument {
            file: &review.path,
            learning: LearningJson::of(review),
            runs_scored: review.runs.len(),
            messages: review.messages,
            readable,
            stopped,
            behaviours: review
                .behaviours()
                .into_iter()
                .map(|behaviour| BehaviourJson {
                    behaviour,
                    generations: review
                        .generations_of(behaviour)
                        .into_iter()
                        .map(GenerationJson::from)
                        .collect(),
                })
                .collect(),
            refits: review.refits.iter().map(RefitJson::from).collect(),
            attachments: review
                .attachments
                .iter()
                .map(|attachment| AttachmentJson {
                    name: &attachment.name,
                    media_type: &attachment.media_type,
                    bytes: attachment.data.len(),
                    log_time_ns: attachment.log_time,
                })
                .collect(),
            runs,
            figures: None,
            recovery: None,
        })
    }
}

/// The heading of the review: what the learning was, and what built it.
#[derive(Serialize)]
struct LearningJson<'a> {
    program: Option<&'a str>,
    version: Option<&'a str>,
    commit: Option<&'a str>,
    /// The command line, one word an element.
    command_line: Option<Vec<String>>,
    seed: Option<u64>,
    generations: Option<usize>,
    population_size: Option<usize>,
    crossover_probability: Option<f64>,
    mutation_probability: Option<f64>,
    elite_count: Option<usize>,
    /// As the checkpoint and the log hold it: `{"kind": "alternating"}`, `{"kind": "alone", "behaviour": …}`,
    /// `{"kind": "episodic", "behaviour": … or null}`.
    schedule: Option<Schedule>,
    max_run_time_s: Option<f64>,
    runs_per_individual: Option<usize>,
    episode_starts: Option<EpisodeStarts>,
    log_detail: Option<&'a str>,
    behaviours_fnv1a64: Option<&'a str>,
}

impl<'a> LearningJson<'a> {
    /// The metadata's fields, its numbers parsed (the metadata record holds only strings), and what only the
    /// configuration says.
    fn of(review: &'a Review) -> LearningJson<'a> {
        let field = |key: &str| review.metadata.get(key).map(String::as_str);
        let config = review.config.as_ref();
        LearningJson {
            program: field("program"),
            version: field("version"),
            commit: field("commit"),
            command_line: review.command_line(),
            seed: field("seed").and_then(|text| text.parse().ok()),
            generations: field("generations").and_then(|text| text.parse().ok()),
            population_size: field("population_size").and_then(|text| text.parse().ok()),
            crossover_probability: field("crossover_probability")
                .and_then(|text| text.parse().ok()),
            mutation_probability: field("mutation_probability").and_then(|text| text.parse().ok()),
            elite_count: field("elite_count").and_then(|text| text.parse().ok()),
            schedule: review.schedule(),
            max_run_time_s: config.map(|config| config.max_run_time_s),
            runs_per_individual: config.map(|config| config.runs_per_individual),
            episode_starts: config.map(|config| config.episode_starts),
            log_detail: field("log_detail"),
            behaviours_fnv1a64: field("behaviours_fnv1a64"),
        }
    }
}

/// One behaviour's table of generations.
#[derive(Serialize)]
struct BehaviourJson<'a> {
    behaviour: LearnedBehaviour,
    generations: Vec<GenerationJson<'a>>,
}

/// A row of the table of generations.
#[derive(Serialize)]
struct GenerationJson<'a> {
    generation: usize,
    /// The simulation time it closed at, in nanoseconds.
    time_ns: u64,
    mean: f64,
    std_dev: f64,
    min: f64,
    max: f64,
    best_index: usize,
    best_chromosome: &'a [usize],
}

impl<'a> From<&'a GenerationMessage> for GenerationJson<'a> {
    fn from(g: &'a GenerationMessage) -> Self {
        GenerationJson {
            generation: g.generation,
            time_ns: g.timestamp.as_ns(),
            mean: g.mean,
            std_dev: g.std_dev,
            min: g.min,
            max: g.max,
            best_index: g.best_index,
            best_chromosome: &g.best_chromosome,
        }
    }
}

/// One refit of the calibrated learning: the fitted model per walking command, and what the search found in it.
#[derive(Serialize)]
struct RefitJson<'a> {
    time_ns: u64,
    behaviour: &'a str,
    generation: usize,
    windows: usize,
    dropped: usize,
    camera_position_std_mm: f64,
    camera_heading_std_deg: f64,
    commands: &'a [CommandFitMessage],
    model_success: f64,
    model_runs: u64,
    challenger: bool,
    genes: &'a [usize],
}

impl<'a> From<&'a RefitMessage> for RefitJson<'a> {
    fn from(r: &'a RefitMessage) -> Self {
        RefitJson {
            time_ns: r.timestamp.as_ns(),
            behaviour: &r.behaviour,
            generation: r.generation,
            windows: r.windows,
            dropped: r.dropped,
            camera_position_std_mm: r.camera_position_std_mm,
            camera_heading_std_deg: r.camera_heading_std_deg,
            commands: &r.commands,
            model_success: r.model_success,
            model_runs: r.model_runs,
            challenger: r.challenger,
            genes: &r.genes,
        }
    }
}

/// A row of the attachments.
#[derive(Serialize)]
struct AttachmentJson<'a> {
    name: &'a str,
    media_type: &'a str,
    bytes: usize,
    /// Its log time, in nanoseconds of the simulation clock.
    log_time_ns: u64,
}

/// A run `--run` chose: the log's message of it, and its path.
#[derive(Serialize)]
struct RunJson<'a> {
    behaviour: &'a str,
    generation: usize,
    individual: usize,
    trial: usize,
    run_index: Option<usize>,
    chromosome: &'a [usize],
    fitness: &'a FitnessMessage,
    individual_fitness: Option<f64>,
    end: &'a str,
    start_pose: Option<PoseMm>,
    end_pose: PoseMm,
    goal: PointMm,
    start_time_ns: u64,
    end_time_ns: u64,
    /// When it was scored: its end, or a period or two later when the monitor was asked again.
    scored_time_ns: u64,
    path: PathJson,
}

impl<'a> RunJson<'a> {
    fn of(review: &Review, run: &'a RunMessage) -> RunJson<'a> {
        let trajectory = review.trajectory(run);
        RunJson {
            behaviour: &run.behaviour,
            generation: run.generation,
            individual: run.individual,
            trial: run.trial,
            run_index: run.run_index,
            chromosome: &run.chromosome,
            fitness: &run.fitness,
            individual_fitness: run.individual_fitness,
            end: &run.end,
            start_pose: run.start_pose,
            end_pose: run.end_pose,
            goal: run.goal,
            start_time_ns: run.start_time_ns,
            end_time_ns: run.end_time_ns,
            scored_time_ns: run.timestamp.as_ns(),
            path: PathJson {
                truth: trajectory.truth,
                robot: trajectory.robot.into_iter().map(PoseMm::from).collect(),
                ball: trajectory
                    .ball
                    .into_iter()
                    .map(|ball| PointMm {
                        x_mm: ball.x,
                        y_mm: ball.y,
                    })
                    .collect(),
            },
        }
    }
}

/// A run's path, one pose and one ball position per control period.
#[derive(Serialize)]
struct PathJson {
    /// Whether these are the ground truth's poses (the log has them), or the monitor's reports.
    truth: bool,
    robot: Vec<PoseMm>,
    ball: Vec<PointMm>,
}

/// What `--recover` copied.
#[derive(Serialize)]
struct RecoveryJson<'a> {
    /// The new file.
    out: &'a Path,
    schemas: usize,
    channels: usize,
    messages: u64,
    metadata: usize,
    attachments: usize,
}

impl<'a> RecoveryJson<'a> {
    fn of(recovery: &'a Recovery) -> RecoveryJson<'a> {
        RecoveryJson {
            out: &recovery.out,
            schemas: recovery.schemas,
            channels: recovery.channels,
            messages: recovery.messages,
            metadata: recovery.metadata,
            attachments: recovery.attachments,
        }
    }
}
