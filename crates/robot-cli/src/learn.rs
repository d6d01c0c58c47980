//! `learn`, the default command: the whole learning of the paper, with its progress and its log.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use experiment::MAX_TEST_STARTS;
use nalgebra::Point2;
use robot_client::app::{LearnOutcome, ModelRuns};
use robot_client::calibration::ModelSearch;
use robot_client::learning::{
    CalibratedConfig, ControlChange, LearningControls, Method, Pace, SeedPopulation,
};
use robot_client::{
    Behaviours, LearnOptions, LearnedBehaviour, LearningConfig, Schedule, WorldLink, learn,
    learn_logged,
};
use robot_live::{DEFAULT_ADDRESS, LiveConfig, LiveServer};
use robot_log::write::LiveSink;
use robot_log::write::Provenance;
use robot_log::{LogDetail, McapLogAt};
use sim::WorldConfig;

use crate::ga_args::GaArgs;
use crate::monitor_args::MonitorArgs;
use crate::numbers::parse_point;
use crate::progress::{Progress, ProgressMode};
use crate::signals::{StopOnSignal, StopSignal};

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ScheduleArg {
    /// The paper's embodied evolution: ball-chasing and position-reaching runs alternate, both learned, nothing
    /// is repositioned.
    Alternating,
    /// Learn only --behaviour; the other behaviour's runs are driven by a hand-written heuristic.
    Alone,
    /// Place the robot and the ball at random before each run (needs placement on the monitor).
    Episodic,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum LogDetailArg {
    /// Generations, runs, the log lines and the scene: no per-period topic.
    Summary,
    /// That, and every control period of the learned behaviours' runs (frames, the period's message, and the
    /// monitor's reports where the robot asked for them), with a trail of one frame per simulated second elsewhere.
    Runs,
    /// Every control period's topics.
    Full,
}

impl From<LogDetailArg> for LogDetail {
    fn from(arg: LogDetailArg) -> LogDetail {
        match arg {
            LogDetailArg::Summary => LogDetail::Summary,
            LogDetailArg::Runs => LogDetail::Runs,
            LogDetailArg::Full => LogDetail::Full,
        }
    }
}

/// The `--method` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum MethodArg {
    /// The paper's GA.
    Ga,
    /// The calibrated learning: fit the motion model, learn in it, deploy when not worse.
    Calibrated,
}

#[derive(Debug, Clone, Args)]
pub(crate) struct LearnArgs {
    #[command(flatten)]
    monitor: MonitorArgs,
    /// The client's seed (GA populations, episodic placement).
    #[arg(
        long,
        default_value_t = 2003,
        value_name = "N",
        conflicts_with = "resume"
    )]
    seed: u64,
    #[command(flatten)]
    ga: GaArgs,
    /// How the controllers are chosen: `calibrated`, the robot fits its own motion model from the monitor's frames,
    /// learns in that model, and deploys what it learned unless its on-line runs score worse beyond their noise
    /// (docs/calibration.md); or `ga`, the paper's GA exactly (every run evaluates an individual).
    #[arg(long, value_enum, default_value_t = MethodArg::Calibrated, conflicts_with = "resume")]
    method: MethodArg,
    /// At the end, test each learned controller from N seeded random starts in the learning's world (the embedded
    /// or in-process one; a `--monitor`'s world is not known to the client) and print how often it reached its
    /// goal; 0 skips the test.
    #[arg(long, default_value_t = 1000, value_name = "N", value_parser = parse_test_starts)]
    test_starts: usize,
    /// How runs follow one another.
    #[arg(long, value_enum, default_value_t = ScheduleArg::Alternating, conflicts_with = "resume")]
    schedule: ScheduleArg,
    /// The behaviour learned by the `alone` schedule (ball-chasing or position-reaching); with `episodic`, learn
    /// only this one instead of both.
    #[arg(long, value_name = "BEHAVIOUR", conflicts_with = "resume")]
    behaviour: Option<LearnedBehaviour>,
    /// A position-reaching target X,Y in mm (repeat for several, visited in turn; default four points spread
    /// over the pitch).
    #[arg(
        long = "target",
        value_name = "X,Y",
        value_parser = parse_point,
        allow_hyphen_values = true,
        conflicts_with = "resume"
    )]
    targets: Vec<Point2<f64>>,
    /// How often a missed detection at the end of a run is asked again before the run is redone.
    #[arg(long, default_value_t = 5, value_name = "N", conflicts_with = "resume")]
    detection_retries: u32,
    /// A behaviours file (fuzzy sets of the learned behaviours, walking-command singletons) instead of the
    /// embedded default.
    #[arg(long, value_name = "FILE", conflicts_with = "resume")]
    behaviours: Option<PathBuf>,
    /// Start the GA from another learning's last population (a run directory, e.g. a simulation's, to refine it
    /// on-line: transfer), or from a saved controller and mutants of it (a controller file, for its behaviour);
    /// repeat for one source per behaviour. The others start from random chromosomes as usual.
    #[arg(
        long = "seed-population",
        value_name = "FROM",
        conflicts_with = "resume"
    )]
    seed_population: Vec<PathBuf>,
    /// The output directory (default: a fresh runs/seed-<seed>); it must be new or empty, unless --force.
    #[arg(long, value_name = "DIR", conflicts_with = "resume")]
    out: Option<PathBuf>,
    /// Start over in a used --out DIR: first remove the earlier learning's files there (checkpoint, summary,
    /// logs, controllers, histories); refused if DIR holds any file a learning did not write.
    #[arg(long, requires = "out")]
    force: bool,
    /// Continue the learning checkpointed in DIR with its own settings (DIR stays the output directory); a flag
    /// that would change them (the GA's, the schedule's, the seed, the method, the behaviours) is refused. A
    /// learning that is already finished is left as it is.
    #[arg(long, value_name = "DIR")]
    resume: Option<PathBuf>,
    /// Stop after N scored runs, right after their checkpoint (for tests and scheduled battery changes; continue
    /// with --resume).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    stop_after_runs: Option<u64>,
    /// No progress display.
    #[arg(long, short)]
    quiet: bool,
    /// Write no MCAP log (by default the learning is logged to log.mcap in the output directory).
    #[arg(long)]
    no_log: bool,
    /// How much of the learning the MCAP log holds.
    #[arg(long, value_enum, value_name = "LEVEL", default_value_t = LogDetailArg::Runs, conflicts_with = "no_log")]
    log_detail: LogDetailArg,
    /// Serve the learning live while it runs, over the Foxglove WebSocket protocol, on ADDR [default:
    /// 127.0.0.1:8765]: in Foxglove or Lichtblick, Open connection → Foxglove WebSocket → ws://ADDR. The same
    /// topics as the log, every control period; a slow viewer loses its oldest messages, the learning never waits for
    /// it. A viewer controls the learning through the Parameters panel (Add panel → Parameters): `paused` (wait at the
    /// end of a control
    /// period), `pace` (simulated seconds per wall second, 0 as fast as possible), `checkpoint` (at the end of the
    /// run in progress, the checkpoint and the log made durable; reads back false once taken), and reads
    /// `state`, `runsScored`, `simulatedSeconds`, `checkpointsTaken`, `checkpointRuns`. None of it changes what
    /// the learning computes.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = DEFAULT_ADDRESS)]
    live: Option<SocketAddr>,
    /// Let --live listen beyond loopback (the view has no access control: anyone who reaches it can watch, and
    /// pause).
    #[arg(long, requires = "live")]
    live_beyond_loopback: bool,
    /// Start the learning paused at the end of its first control period, until a viewer of --live resumes it
    /// (sets `paused` to false): connect the viewer first, miss nothing.
    #[arg(long, requires = "live")]
    start_paused: bool,
    /// Run at X simulated seconds per wall-clock second (1 = the real dog's speed), for watching with --live; by
    /// default as fast as possible. A viewer of --live may change it (`pace`). Pacing only waits: the learning is
    /// the same.
    #[arg(long, value_name = "X")]
    pace: Option<Pace>,
}

impl LearnArgs {
    /// The learning these flags ask for.
    fn config(&self) -> Result<LearningConfig> {
        let schedule = match (self.schedule, self.behaviour) {
            (ScheduleArg::Alternating, None) => Schedule::Alternating,
            (ScheduleArg::Alternating, Some(_)) => {
                bail!("--behaviour goes with --schedule alone or episodic")
            }
            (ScheduleArg::Alone, Some(behaviour)) => Schedule::Alone { behaviour },
            (ScheduleArg::Alone, None) => bail!("--schedule alone needs --behaviour"),
            (ScheduleArg::Episodic, behaviour) => Schedule::Episodic { behaviour },
        };
        let behaviours = match &self.behaviours {
            Some(path) => {
                let text = robot_client::read_bounded(path, "a behaviours file")?;
                Behaviours::from_json(&text)?.file().clone()
            }
            None => Behaviours::paper_default().file().clone(),
        };
        let defaults = LearningConfig::default();
        let config = LearningConfig {
            seed: self.seed,
            schedule,
            targets: if self.targets.is_empty() {
                defaults.targets.clone()
            } else {
                self.targets.clone()
            },
            detection_retries: self.detection_retries,
            behaviours,
            method: match self.method {
                MethodArg::Ga => Method::Ga,
                MethodArg::Calibrated => Method::Calibrated(CalibratedConfig::default()),
            },
            ..defaults
        };
        let mut config = self.ga.apply(config);
        if !self.seed_population.is_empty() {
            let behaviours = config.validate()?;
            config.seed_population = Some(SeedPopulation::load(
                &self.seed_population,
                &config,
                &behaviours,
            )?);
        }
        Ok(config)
    }
}

/// The seed of the end-of-learning test's first start: far from the seeds the learning itself runs from.
const TEST_SEED: u64 = 900_000_000;

/// Parses `--test-starts`: 0 to skip, else at most [`MAX_TEST_STARTS`] (an experiment's bound: a thousand is a
/// figure to ±1.5 %; a million runs takes hours).
fn parse_test_starts(text: &str) -> Result<usize, String> {
    let starts: usize = text
        .parse()
        .map_err(|_| format!("`{text}` is not a number of starts"))?;
    if starts > MAX_TEST_STARTS {
        return Err(format!(
            "{starts} starts is more than the {MAX_TEST_STARTS} a test takes"
        ));
    }
    Ok(starts)
}

/// Tests the last controller of each learned behaviour from `starts` seeded random starts in `world` (starts of its
/// own, position-reaching's targets in turn, on both cores: the calibration experiment's test) and prints the tally.
fn test_learned(outcome: &LearnOutcome, world: &WorldConfig, starts: usize) -> Result<()> {
    let config = &outcome.config;
    let behaviours = config.validate()?;
    let search = ModelSearch {
        starts,
        first_seed: TEST_SEED,
        max_sweeps: 0,
        threads: 2,
    };
    for summary in &outcome.summary.behaviours {
        let Some(last) = summary.generations.checked_sub(1) else {
            continue;
        };
        let path = outcome
            .directory
            .join(summary.behaviour.name())
            .join(format!("gen-{last:03}.json"));
        let text = robot_client::read_bounded(&path, "a controller file")?;
        let controller = fuzzy::Controller::from_json(&text)
            .with_context(|| format!("{} is not a controller", path.display()))?;
        let score = ModelRuns {
            world,
            config,
            behaviours: &behaviours,
            behaviour: summary.behaviour,
            search: &search,
        }
        .score(controller.consequents())
        .with_context(|| format!("testing {}", path.display()))?;
        outln!(
            "tested {}: reached {} from {} of {} random starts ({:.1} %), mean fitness {:.3}",
            path.display(),
            match summary.behaviour {
                LearnedBehaviour::BallChasing => "the ball",
                LearnedBehaviour::PositionReaching => "the target",
            },
            score.successes,
            score.runs,
            100.0 * score.success_rate(),
            score.mean_fitness()
        );
    }
    Ok(())
}

/// Runs the learning `args` asks for and prints its summary and where its files are; gives the signal it stopped
/// on, if one stopped it (its checkpoint, summary and log then written, its directory unlocked).
pub(crate) fn run(args: &LearnArgs) -> Result<Option<StopSignal>> {
    let given = args.ga.given();
    if let (Some(dir), false) = (&args.resume, given.is_empty()) {
        bail!(
            "{} cannot be changed when resuming: --resume {} continues with the settings in its checkpoint \
             (start a new learning with --out to use others)",
            given.join(", "),
            dir.display()
        );
    }
    let signals = StopOnSignal::install(
        "stopping after the run in progress, once its checkpoint, the summary and the log are written",
    )?;
    let config = args.config()?;
    if let Some(seed) = &config.seed_population {
        outln!("seeded: {}", seed.describe());
    }
    let link = args.monitor.link(config.seed)?;
    let world = match &link {
        WorldLink::Embedded { world, .. } | WorldLink::InProcess { world, .. } => {
            Some(world.clone())
        }
        WorldLink::Remote(_) => None,
    };
    // The controls of a watched or paced learning: the pace, and what a viewer asks.
    let controls = (args.live.is_some() || args.pace.is_some()).then(|| {
        let controls = LearningControls::new();
        let asked = controls.change(ControlChange {
            paused: Some(args.start_paused),
            pace: Some(args.pace),
            checkpoint: None,
        });
        debug_assert!(asked.is_ok(), "a learning not started takes any request");
        controls
    });
    let options = LearnOptions {
        config,
        link,
        out: args.out.clone(),
        force: args.force,
        resume: args.resume.clone(),
        stop_after_runs: args.stop_after_runs,
        stop: signals.flag(),
        controls: controls.clone(),
    };
    let live = args
        .live
        .map(|address| {
            let config = LiveConfig {
                address,
                beyond_loopback: args.live_beyond_loopback,
                ..LiveConfig::default()
            };
            match &controls {
                Some(controls) => LiveServer::start_with_controls(&config, controls.clone()),
                None => LiveServer::start(&config),
            }
        })
        .transpose()?;
    if let Some(server) = &live {
        outln!(
            "live view on {}: in Foxglove, Open connection → Foxglove WebSocket → {} (layout: \
             crates/robot-log/foxglove/layout.json)",
            server.url(),
            server.url()
        );
    }
    if args.start_paused {
        outln!(
            "the learning waits at its first control period until a viewer resumes it (sets `paused` to false)"
        );
    }
    // The pacer that reads the controls goes first among the observers (`LearnOptions::controls`).
    let observer = Progress::new(ProgressMode::detect(args.quiet));
    let outcome = if args.no_log && live.is_none() {
        learn(options, observer)?
    } else {
        let log = McapLogAt {
            detail: args.log_detail.into(),
            provenance: Provenance::of_this_process(env!("ROBOT_CLIENT_COMMIT")),
            live: live
                .as_ref()
                .map(|server| Arc::new(server.feed()) as Arc<dyn LiveSink>),
            live_only: args.no_log,
            every_period: false,
            controls: controls.clone(),
        };
        learn_logged(options, observer, &log)?
    };
    if let Some(server) = live {
        let totals = server.feed().totals();
        match signals.received() {
            Some(signal) => server.stop_with_reason(&format!(
                "the learning stopped on {}; it continues with --resume",
                signal.name()
            )),
            None => server.stop(),
        }
        outln!(
            "live view closed: {} viewers, {} messages sent, {} dropped",
            totals.viewers,
            totals.sent,
            totals.dropped
        );
    }
    if outcome.already_finished {
        outln!(
            "the learning in {} is already finished (all its generations done): nothing to resume, nothing changed",
            outcome.directory.display()
        );
    }
    outln!("{}", outcome.summary);
    outln!("results in {}", outcome.directory.display());
    if let Some(log) = outcome.log.as_ref().filter(|_| !args.no_log) {
        outln!(
            "log in {} (open it in Foxglove, or `robot-client review`)",
            log.display()
        );
    }
    // The learning's files are all written and its viewers told: a signal from here on ends the process at once.
    if let Some(signal) = signals.nothing_left_to_save() {
        if outcome.summary.finished {
            outln!(
                "{}: the learning had finished; its controllers are not tested",
                signal.name()
            );
        } else {
            outln!(
                "stopped on {} after {} runs: continue with `robot-client learn --resume {}`",
                signal.name(),
                outcome.summary.runs_scored,
                outcome.directory.display()
            );
        }
        return Ok(Some(signal));
    }
    match (&world, args.test_starts) {
        (_, 0) => {}
        (_, _) if !outcome.summary.finished => {}
        (Some(world), starts) => test_learned(&outcome, world, starts)?,
        (None, _) => outln!(
            "not tested: the monitor's world is not known here (test a controller with `robot-client test FILE \
             --runs N --monitor ADDR`)"
        ),
    }
    Ok(signals.received())
}
