//! The `robot-client` binary: parses the command line, starts logging, and calls into the library.
//!
//! `robot-client` alone runs the whole learning of the paper with an embedded monitor server; `test` runs a
//! saved controller once; `show` prints a controller's rules, evaluates it and exports it to FLL; `experiment` runs
//! the paper's experiments over many seeds with baselines.

use std::net::{SocketAddr, ToSocketAddrs};
use std::path::PathBuf;
use std::time::Duration;

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand, ValueEnum};
use nalgebra::Point2;
use robot_client::{
    Behaviours, Connection, LearnOptions, LearnedBehaviour, LearningConfig, LinkConfig, Progress,
    ProgressMode, ReconnectPolicy, Schedule, TestOptions, learn, test_controller,
};
use sim::{Pose, WorldConfig};

mod experiment_args;

/// The robot of "GA-based Learning in Behaviour Based Robotics" (Gu, Hu, Reynolds, Tsang, 2003): it learns
/// ball-chasing and position-reaching on-line, talking to the global monitor over TCP.
#[derive(Debug, Parser)]
#[command(version, args_conflicts_with_subcommands = true)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    learn: LearnArgs,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Learn ball-chasing and position-reaching (the default when no command is given).
    Learn(LearnArgs),
    /// Run a saved controller once from a given or random start; print where it ended, why, and its fitness.
    Test(TestArgs),
    /// Print a controller's rules in words, evaluate it at given inputs, export it to FLL.
    Show(ShowArgs),
    /// Review a learning's MCAP log: its configuration and, per behaviour, the table of generations; `--plots`
    /// writes the figures.
    Review(robot_client::ReviewArgs),
    /// Run the paper's simulated experiments over many seeds with baselines; write a results table, CSV files and
    /// figures.
    Experiment(experiment_args::ExperimentArgs),
}

/// Where the monitor is.
#[derive(Debug, Clone, Args)]
struct MonitorArgs {
    /// Connect to a running monitor server at ADDR (host:port); without it an embedded server is started
    /// in-process on a free loopback port and reached over TCP.
    #[arg(long, value_name = "ADDR")]
    monitor: Option<String>,
    /// The monitor's shared token (needed when it listens beyond loopback).
    #[arg(long, env = "MONITOR_TOKEN", hide_env_values = true)]
    token: Option<String>,
    /// Skip TCP altogether: run the world in-process through the local link (for benchmarks and comparisons).
    #[arg(long, conflicts_with = "monitor")]
    in_process: bool,
    /// The embedded or in-process world's seed (default: the client's seed).
    #[arg(long, value_name = "N")]
    world_seed: Option<u64>,
    /// Make the embedded or in-process world noiseless (no motion spread, slips, sensor noise or missed
    /// detections).
    #[arg(long)]
    noiseless: bool,
    /// Connection attempts after a lost connection before giving up.
    #[arg(long, default_value_t = 10, value_name = "N")]
    reconnect_attempts: u32,
    /// The first wait between reconnection attempts, in milliseconds (it doubles after each failure).
    #[arg(long, default_value_t = 100, value_name = "MS")]
    reconnect_delay_ms: u64,
    /// The longest wait between reconnection attempts, in milliseconds.
    #[arg(long, default_value_t = 2000, value_name = "MS")]
    reconnect_max_delay_ms: u64,
}

impl MonitorArgs {
    fn connection(&self, seed: u64) -> Result<Connection> {
        let reconnect = ReconnectPolicy {
            attempts: self.reconnect_attempts,
            initial_delay: Duration::from_millis(self.reconnect_delay_ms),
            max_delay: Duration::from_millis(self.reconnect_max_delay_ms),
        };
        let world = if self.noiseless {
            WorldConfig::noiseless()
        } else {
            WorldConfig::default()
        };
        let seed = self.world_seed.unwrap_or(seed);
        Ok(match &self.monitor {
            Some(address) => {
                let address: SocketAddr = address
                    .to_socket_addrs()
                    .with_context(|| format!("cannot resolve the monitor address `{address}`"))?
                    .next()
                    .with_context(|| {
                        format!("the monitor address `{address}` resolves to nothing")
                    })?;
                Connection::Remote(LinkConfig {
                    address,
                    token: self.token.clone(),
                    reconnect,
                })
            }
            None if self.in_process => Connection::InProcess { world, seed },
            None => Connection::Embedded {
                world,
                seed,
                reconnect,
                share_core: true,
            },
        })
    }
}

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

/// Where the episodic schedule's starts come from (the flag of `learn` and `experiment`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum EpisodeStartsArg {
    /// Every run gets a start of its own.
    Independent,
    /// Every individual of a generation gets the same starts, so individuals are compared on equal terms.
    Shared,
}

impl From<EpisodeStartsArg> for robot_client::EpisodeStarts {
    fn from(arg: EpisodeStartsArg) -> Self {
        match arg {
            EpisodeStartsArg::Independent => robot_client::EpisodeStarts::Independent,
            EpisodeStartsArg::Shared => robot_client::EpisodeStarts::Shared,
        }
    }
}

#[derive(Debug, Clone, Args)]
struct LearnArgs {
    #[command(flatten)]
    monitor: MonitorArgs,
    /// The client's seed (GA populations, episodic placement).
    #[arg(long, default_value_t = 2003, value_name = "N")]
    seed: u64,
    /// Generations per learned behaviour (paper: 30 in simulation).
    #[arg(long, default_value_t = 30, value_name = "N")]
    generations: usize,
    /// Runs that evaluate one individual; the GA gets their mean fitness (paper: 1).
    #[arg(long, default_value_t = 1, value_name = "N")]
    runs_per_individual: usize,
    /// Individuals per generation (paper: 10).
    #[arg(long, default_value_t = 10, value_name = "N")]
    population: usize,
    /// Crossover probability p_c (paper: 0.2).
    #[arg(long, default_value_t = 0.2, value_name = "P")]
    crossover: f64,
    /// Mutation probability p_m per gene (paper: 0.1).
    #[arg(long, default_value_t = 0.1, value_name = "P")]
    mutation: f64,
    /// How many of the best individuals are copied unchanged into the next generation (paper: 1).
    #[arg(long, default_value_t = 1, value_name = "N")]
    elite: usize,
    /// How p_m is applied: to every gene of an offspring (`per-gene`), or to one gene of each offspring
    /// (`one-gene-per-offspring`); the paper's sentence reads either way.
    #[arg(long, value_enum, default_value_t = MutationArg::PerGene)]
    mutation_scheme: MutationArg,
    /// How runs follow one another.
    #[arg(long, value_enum, default_value_t = ScheduleArg::Alternating)]
    schedule: ScheduleArg,
    /// With `episodic` (refused with the other schedules): a start of its own for every run, or the same starts
    /// for every individual of a generation (not the paper's: it has no episodes).
    #[arg(long, value_enum, default_value_t = EpisodeStartsArg::Independent)]
    episode_starts: EpisodeStartsArg,
    /// The behaviour learned by the `alone` schedule (ball-chasing or position-reaching); with `episodic`, learn
    /// only this one instead of both.
    #[arg(long, value_name = "BEHAVIOUR")]
    behaviour: Option<LearnedBehaviour>,
    /// T, the maximum time of one run, in seconds of simulated time.
    #[arg(long, default_value_t = 30.0, value_name = "S")]
    max_run_time: f64,
    /// A position-reaching target X,Y in mm (repeat for several, visited in turn; default four points spread
    /// over the pitch).
    #[arg(long = "target", value_name = "X,Y", value_parser = parse_point, allow_hyphen_values = true)]
    targets: Vec<Point2<f64>>,
    /// How often a missed detection at the end of a run is asked again before the run is redone.
    #[arg(long, default_value_t = 5, value_name = "N")]
    detection_retries: u32,
    /// A behaviours file (fuzzy sets of the learned behaviours, walking-command singletons) instead of the
    /// embedded default.
    #[arg(long, value_name = "FILE")]
    behaviours: Option<PathBuf>,
    /// The output directory (default: a fresh runs/seed-<seed>).
    #[arg(long, value_name = "DIR", conflicts_with = "resume")]
    out: Option<PathBuf>,
    /// Continue the learning checkpointed in DIR (its settings are used; DIR stays the output directory).
    #[arg(long, value_name = "DIR")]
    resume: Option<PathBuf>,
    /// Stop after N scored runs, right after their checkpoint (for tests and scheduled battery changes; continue
    /// with --resume).
    #[arg(long, value_name = "N")]
    stop_after_runs: Option<u64>,
    /// No progress display.
    #[arg(long, short)]
    quiet: bool,
    /// Write no MCAP log (by default the learning is logged to log.mcap in the output directory).
    #[arg(long)]
    no_log: bool,
}

/// How the GA applies its mutation probability.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum MutationArg {
    PerGene,
    OneGenePerOffspring,
}

impl LearnArgs {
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
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("cannot read {}", path.display()))?;
                Behaviours::from_json(&text)?.file().clone()
            }
            None => Behaviours::paper_default().file().clone(),
        };
        let defaults = LearningConfig::default();
        Ok(LearningConfig {
            seed: self.seed,
            ga: ga::GaConfig {
                population_size: self.population,
                crossover_probability: self.crossover,
                mutation_probability: self.mutation,
                elite_count: self.elite,
                mutation: match self.mutation_scheme {
                    MutationArg::PerGene => ga::Mutation::PerGene,
                    MutationArg::OneGenePerOffspring => ga::Mutation::OneGenePerOffspring,
                },
                ..ga::GaConfig::default()
            },
            generations: self.generations,
            runs_per_individual: self.runs_per_individual,
            schedule,
            episode_starts: self.episode_starts.into(),
            max_run_time_s: self.max_run_time,
            targets: if self.targets.is_empty() {
                defaults.targets.clone()
            } else {
                self.targets.clone()
            },
            detection_retries: self.detection_retries,
            behaviours,
            ..defaults
        })
    }
}

#[derive(Debug, Args)]
struct TestArgs {
    /// The controller file (fuzzy's JSON, e.g. runs/seed-2003/ball_chasing/gen-029.json).
    controller: PathBuf,
    #[command(flatten)]
    monitor: MonitorArgs,
    /// The robot's start X,Y,HEADING (mm, mm, degrees); random when absent.
    #[arg(long, value_name = "X,Y,HEADING", value_parser = parse_pose, allow_hyphen_values = true)]
    start: Option<Pose>,
    /// The ball's position X,Y in mm; random when absent.
    #[arg(long, value_name = "X,Y", value_parser = parse_point, allow_hyphen_values = true)]
    ball: Option<Point2<f64>>,
    /// Position-reaching's target X,Y in mm (default the first default target).
    #[arg(long, value_name = "X,Y", value_parser = parse_point, allow_hyphen_values = true)]
    target: Option<Point2<f64>>,
    /// The seed of the random start.
    #[arg(long, default_value_t = 1, value_name = "N")]
    seed: u64,
    /// Test from N random starts (seeds seed, seed+1, …) and print a tally.
    #[arg(long, default_value_t = 1, value_name = "N")]
    runs: u64,
    /// T, the maximum time of the run, in seconds of simulated time.
    #[arg(long, default_value_t = 30.0, value_name = "S")]
    max_run_time: f64,
    /// Print the robot's path (the monitor's poses) as CSV lines `x_mm,y_mm,heading_deg`.
    #[arg(long)]
    path: bool,
}

#[derive(Debug, Args)]
struct ShowArgs {
    /// The controller file (fuzzy's JSON).
    controller: PathBuf,
    /// Evaluate the controller at these inputs, comma-separated in its input order (repeatable), e.g.
    /// `--at 1200,30,0` for ball-chasing (ball distance mm, ball angle deg, goal angle deg).
    #[arg(long, value_name = "V1,V2,...", allow_hyphen_values = true)]
    at: Vec<String>,
    /// Write the controller in the FuzzyLite Language to FILE (`-` for stdout).
    #[arg(long, value_name = "FILE")]
    fll: Option<PathBuf>,
}

fn parse_numbers(text: &str, count: usize) -> Result<Vec<f64>, String> {
    let numbers = text
        .split(',')
        .map(|part| {
            part.trim()
                .parse::<f64>()
                .map_err(|error| format!("`{part}`: {error}"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    if numbers.len() != count || numbers.iter().any(|x| !x.is_finite()) {
        return Err(format!(
            "expected {count} finite comma-separated numbers, got `{text}`"
        ));
    }
    Ok(numbers)
}

fn parse_point(text: &str) -> Result<Point2<f64>, String> {
    let n = parse_numbers(text, 2)?;
    Ok(Point2::new(n[0], n[1]))
}

fn parse_pose(text: &str) -> Result<Pose, String> {
    let n = parse_numbers(text, 3)?;
    Ok(Pose {
        position: Point2::new(n[0], n[1]),
        heading: n[2].to_radians(),
    })
}

fn main() -> Result<()> {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    match cli.command {
        None => run_learn(&cli.learn),
        Some(Command::Learn(args)) => run_learn(&args),
        Some(Command::Test(args)) => run_test(&args),
        Some(Command::Show(args)) => run_show(&args),
        Some(Command::Review(args)) => run_review(&args),
        Some(Command::Experiment(args)) => experiment_args::run(&args),
    }
}

/// Prints the review of a log and the figures written.
fn run_review(args: &robot_client::ReviewArgs) -> anyhow::Result<()> {
    let outcome = robot_client::review(args)?;
    print!("{}", outcome.review);
    for figure in &outcome.figures {
        println!("wrote {}", figure.display());
    }
    Ok(())
}

fn run_learn(args: &LearnArgs) -> Result<()> {
    let config = args.config()?;
    let connection = args.monitor.connection(config.seed)?;
    let options = LearnOptions {
        config,
        connection,
        out: args.out.clone(),
        resume: args.resume.clone(),
        stop_after_runs: args.stop_after_runs,
        log: !args.no_log,
    };
    let outcome = learn(options, Progress::new(ProgressMode::detect(args.quiet)))?;
    println!("{}", outcome.summary);
    println!("results in {}", outcome.directory.display());
    if let Some(log) = &outcome.log {
        println!(
            "log in {} (open it in Foxglove, or `robot-client review`)",
            log.display()
        );
    }
    Ok(())
}

fn run_test(args: &TestArgs) -> Result<()> {
    let text = std::fs::read_to_string(&args.controller)
        .with_context(|| format!("cannot read {}", args.controller.display()))?;
    let controller = fuzzy::Controller::from_json(&text)?;
    let config = LearningConfig {
        max_run_time_s: args.max_run_time,
        ..LearningConfig::default()
    };
    let mut reached = 0;
    let mut fitness_sum = 0.0;
    for run in 0..args.runs {
        let seed = args.seed + run;
        let options = TestOptions {
            controller: controller.clone(),
            connection: args.monitor.connection(seed)?,
            start: args.start,
            ball: args.ball,
            target: args.target,
            seed,
            config: config.clone(),
        };
        let report = test_controller(&options)?;
        let start = report.start_pose;
        let fitness = report.fitness.map_or(0.0, |f| f.value);
        fitness_sum += fitness;
        if matches!(
            report.end,
            robot_client::RunEnd::BallReached | robot_client::RunEnd::TargetReached
        ) {
            reached += 1;
        }
        println!(
            "{} from ({:.0}, {:.0}, {:.0}°), ball at ({:.0}, {:.0}): ended {:?}{} after {:.1} s, fitness {}",
            report.behaviour,
            start.position.x,
            start.position.y,
            start.heading.to_degrees(),
            report.ball_start.x,
            report.ball_start.y,
            report.end,
            report.end_pose.map_or_else(String::new, |p| format!(
                " at ({:.0}, {:.0}, {:.0}°)",
                p.position.x,
                p.position.y,
                p.heading.to_degrees()
            )),
            report.fitness.map_or(0.0, |f| f.time_s),
            report.fitness.map_or_else(
                || "unknown (no detection)".to_owned(),
                |f| format!(
                    "{:.3} (distance {:.3} × angle {:.3} × time {:.3})",
                    f.value, f.distance_factor, f.angle_factor, f.time_factor
                )
            ),
        );
        if args.path {
            for pose in &report.path {
                println!(
                    "{:.1},{:.1},{:.1}",
                    pose.position.x,
                    pose.position.y,
                    pose.heading.to_degrees()
                );
            }
        }
    }
    if args.runs > 1 {
        println!(
            "reached {reached} of {} starts within {} s; mean fitness {:.3}",
            args.runs,
            args.max_run_time,
            fitness_sum / args.runs as f64
        );
    }
    Ok(())
}

fn run_show(args: &ShowArgs) -> Result<()> {
    let text = std::fs::read_to_string(&args.controller)
        .with_context(|| format!("cannot read {}", args.controller.display()))?;
    let controller = fuzzy::Controller::from_json(&text)?;
    let inputs: Vec<String> = controller
        .inputs()
        .iter()
        .map(|i| format!("{} [{}, {}]", i.name, i.min, i.max))
        .collect();
    println!("inputs: {}", inputs.join(", "));
    for (m, rule) in controller.rules_in_words().iter().enumerate() {
        println!("rule {:>2}: {rule}", m + 1);
    }
    for at in &args.at {
        let values = parse_numbers(at, controller.inputs().len()).map_err(anyhow::Error::msg)?;
        match controller.infer(&values) {
            Some(output) => {
                let singleton =
                    &controller.singletons()[controller.nearest_singleton(&output)].name;
                println!(
                    "at {values:?}: crisp output {:?} → walking command {singleton}",
                    output.as_slice()
                );
            }
            None => println!("at {values:?}: no rule fires → walking command stop"),
        }
    }
    if let Some(path) = &args.fll {
        let name = args
            .controller
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("controller");
        let fll = controller.to_fll(name);
        if path.as_os_str() == "-" {
            print!("{fll}");
        } else {
            std::fs::write(path, fll)
                .with_context(|| format!("cannot write {}", path.display()))?;
            println!("FLL written to {}", path.display());
        }
    }
    Ok(())
}
