//! `experiment`: the paper's experiments over many seeds with baselines; its flags, and the run that prints
//! progress and the wall time.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use experiment::{Disturbance, ExperimentConfig, Method, SeedOutcome, run_experiment};
use robot_client::{LearningConfig, Schedule};

use crate::ga_args::GaArgs;
use crate::monitor_args::read_world;

/// A schedule of the experiment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ExperimentSchedule {
    /// The paper's embodied evolution: ball-chasing and position-reaching runs alternate, both learned.
    Alternating,
    /// The robot and the ball placed at random before each run, both behaviours learned.
    Episodic,
}

/// The flags of `experiment`; a flag left out takes the library's default (the paper's setting).
#[derive(Debug, Args)]
pub(crate) struct ExperimentArgs {
    /// The output directory (results.md, generations.csv, seeds.csv, figures/, timing.txt).
    #[arg(long, default_value = "results", value_name = "DIR")]
    out: PathBuf,
    /// Seeds per method and condition.
    #[arg(long, default_value_t = 10, value_name = "N")]
    seeds: usize,
    /// The first seed (seeds first, first+1, …; each seeds a learning's client and world).
    #[arg(long, default_value_t = 1, value_name = "N")]
    first_seed: u64,
    #[command(flatten)]
    ga: GaArgs,
    /// A schedule to run (repeat for several; default both).
    #[arg(long = "schedule", value_enum, value_name = "SCHEDULE")]
    schedules: Vec<ExperimentSchedule>,
    /// A method to compare: ga, ga_tournament, random_search, hand_written (repeat for several; default all).
    #[arg(long = "method", value_name = "METHOD")]
    methods: Vec<Method>,
    /// Leave out the robustness study (the conditions with raised noise).
    #[arg(long)]
    no_robustness: bool,
    /// Robustness study: the monitor's position noise, std per axis in mm.
    #[arg(long, default_value_t = Disturbance::default().camera_position_std_mm, value_name = "MM")]
    camera_noise_mm: f64,
    /// Robustness study: the monitor's heading noise, std in degrees.
    #[arg(long, default_value_t = Disturbance::default().camera_heading_std_deg, value_name = "DEG")]
    camera_heading_noise_deg: f64,
    /// Robustness study: the probability of a missed detection per object and monitor frame.
    #[arg(long, default_value_t = Disturbance::default().miss_probability, value_name = "P")]
    miss_probability: f64,
    /// Robustness study: the probability of a slip per control period.
    #[arg(long, default_value_t = Disturbance::default().slip_probability, value_name = "P")]
    slip_probability: f64,
    /// Robustness study: the probability that the robot's own camera misses a ball in view, per control period.
    #[arg(long, default_value_t = Disturbance::default().ball_miss_probability, value_name = "P")]
    ball_miss_probability: f64,
    /// The world the learnings and tests run in (JSON, the `sim::WorldConfig` shape), e.g.
    /// `worlds/real-robot.json` [default: the simulator's nominal world].
    #[arg(long, value_name = "FILE")]
    world: Option<PathBuf>,
    /// Random test starts per best controller.
    #[arg(long, default_value_t = 100, value_name = "N")]
    test_starts: usize,
    /// Choose the tested controller on N validation starts (not the paper's rule): of every generation's best
    /// individual, the one with the best mean fitness from them; 0 tests the learning's best-scoring individual.
    #[arg(long, default_value_t = 0, value_name = "N")]
    validation_starts: usize,
    /// Contestants per tournament (ga_tournament).
    #[arg(long, default_value_t = 2, value_name = "N")]
    tournament_size: usize,
    /// Worker threads (default: every core).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// No progress lines.
    #[arg(long, short)]
    quiet: bool,
}

impl ExperimentArgs {
    fn config(&self) -> Result<ExperimentConfig> {
        let defaults = ExperimentConfig::default();
        let world = match &self.world {
            Some(path) => read_world(path)?,
            None => defaults.world.clone(),
        };
        let learning = self.ga.apply(LearningConfig::default());
        let schedules = if self.schedules.is_empty() {
            defaults.schedules.clone()
        } else {
            self.schedules
                .iter()
                .map(|schedule| match schedule {
                    ExperimentSchedule::Alternating => Schedule::Alternating,
                    ExperimentSchedule::Episodic => Schedule::Episodic { behaviour: None },
                })
                .collect()
        };
        Ok(ExperimentConfig {
            seeds: self.seeds,
            first_seed: self.first_seed,
            learning,
            world,
            schedules,
            methods: if self.methods.is_empty() {
                defaults.methods.clone()
            } else {
                self.methods.clone()
            },
            disturbance: (!self.no_robustness).then_some(Disturbance {
                camera_position_std_mm: self.camera_noise_mm,
                camera_heading_std_deg: self.camera_heading_noise_deg,
                miss_probability: self.miss_probability,
                slip_probability: self.slip_probability,
                ball_miss_probability: self.ball_miss_probability,
            }),
            test_starts: self.test_starts,
            validation_starts: self.validation_starts,
            tournament_size: self.tournament_size,
            threads: self.threads.unwrap_or(0),
            ..defaults
        })
    }
}

/// Runs the experiment, writes its files and prints where they are and how long it took.
pub(crate) fn run(args: &ExperimentArgs) -> Result<()> {
    let config = args.config()?;
    refuse_used_output(&args.out, "experiment")?;
    let conditions = config.conditions();
    let started = Instant::now();
    let quiet = args.quiet;
    let progress = |outcome: &SeedOutcome, done: usize, total: usize| {
        if !quiet {
            eprintln!(
                "[{done:>4}/{total}] {:.0} s: {} {} seed {} done",
                started.elapsed().as_secs_f64(),
                conditions[outcome.condition].name(),
                outcome.method.name(),
                outcome.seed
            );
        }
    };
    let results = run_experiment(&config, &progress)?;
    let elapsed = started.elapsed().as_secs_f64();
    let written = results.write(&args.out)?;
    let threads = if config.threads == 0 {
        std::thread::available_parallelism().map_or(1, std::num::NonZero::get)
    } else {
        config.threads
    };
    let timing = args.out.join("timing.txt");
    std::fs::write(
        &timing,
        format!(
            "{} learnings ({} conditions × {} methods × {} seeds) and their tests took {elapsed:.1} s of wall time \
             on {threads} worker threads\n",
            results.outcomes.len(),
            conditions.len(),
            config.methods.len(),
            config.seeds
        ),
    )
    .with_context(|| format!("cannot write {}", timing.display()))?;
    println!("{}", results.results_markdown());
    println!(
        "{} files written to {} in {elapsed:.1} s (wall time, {threads} threads)",
        written.len() + 1,
        args.out.display()
    );
    Ok(())
}

/// Refuses an output directory that exists and is not empty (or is not a directory), before hours of work rather
/// than after: the experiments never overwrite results (`what` names the command in the message).
pub(crate) fn refuse_used_output(out: &std::path::Path, what: &str) -> Result<()> {
    let used =
        out.exists() && std::fs::read_dir(out).map_or(true, |mut entries| entries.next().is_some());
    if used {
        anyhow::bail!(
            "{} is not a new or empty directory: give a new one (the {what} experiment does not overwrite results)",
            out.display()
        );
    }
    Ok(())
}
