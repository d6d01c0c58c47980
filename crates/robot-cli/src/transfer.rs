//! `transfer`: the transfer experiment. A simulation learning per seed in the nominal world, then on-line
//! learnings at the paper's budget in a world that stands for the real robot (by default the shipped
//! `worlds/real-robot.json`, embedded), from scratch and seeded from the simulation, all tested there.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use experiment::ExperimentError;
use experiment::transfer::{
    PROGRESS_FILE, SavedSimulations, TransferCondition, TransferConfig, TransferProgress,
    run_transfer_kept,
};
use sim::WorldConfig;

use crate::monitor_args::read_world;
use crate::signals::{StopOnSignal, StopSignal};

/// The shipped target world, `worlds/real-robot.json`.
const REAL_ROBOT_WORLD: &str = include_str!("../../../worlds/real-robot.json");

#[derive(Debug, Clone, Args)]
pub(crate) struct TransferArgs {
    /// The output directory (results.md, seeds.csv, simulations.json, figures/, timing.txt); must be new or
    /// empty, or hold the progress.json of a run of the same settings that did not finish (stopped by a signal,
    /// killed), which then continues.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// The world that stands for the real robot (JSON, the `sim::WorldConfig` shape) [default: the shipped
    /// worlds/real-robot.json].
    #[arg(long, value_name = "FILE")]
    target_world: Option<PathBuf>,
    /// Seeds (one simulation learning each, and every condition on-line from it).
    #[arg(long, default_value_t = 10, value_name = "N")]
    seeds: usize,
    /// The first seed.
    #[arg(long, default_value_t = 1, value_name = "N")]
    first_seed: u64,
    /// The simulation learning's generations.
    #[arg(long, default_value_t = 150, value_name = "N")]
    simulation_generations: usize,
    /// The simulation learning's runs per individual (from starts shared by each generation).
    #[arg(long, default_value_t = 10, value_name = "N")]
    simulation_runs_per_individual: usize,
    /// The simulation learning's mutation probability.
    #[arg(long, default_value_t = 0.05, value_name = "P")]
    simulation_mutation: f64,
    /// The on-line learning's generations (of 10, one run each: 30 is the paper's 300 runs per behaviour).
    #[arg(long, default_value_t = 30, value_name = "N")]
    generations: usize,
    /// The noise-robust conditions' mutation probability [default: the on-line GA's, the paper's 0.1].
    #[arg(long, value_name = "P")]
    robust_mutation: Option<f64>,
    /// Reuse the simulation learnings of an earlier transfer experiment (its output directory's
    /// simulations.json; the same simulation settings and seeds) instead of learning them again.
    #[arg(long, value_name = "DIR")]
    simulations: Option<PathBuf>,
    /// A condition to run (repeat for several; default all): simulation, scratch, scratch_robust,
    /// random_search, transfer, transfer_robust.
    #[arg(long = "condition", value_name = "CONDITION")]
    conditions: Vec<TransferCondition>,
    /// Random test starts per controller.
    #[arg(long, default_value_t = 100, value_name = "N")]
    test_starts: usize,
    /// Worker threads (default: every core).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// No progress lines.
    #[arg(long, short)]
    quiet: bool,
}

impl TransferArgs {
    fn config(&self) -> Result<TransferConfig> {
        let target_world: WorldConfig = match &self.target_world {
            Some(path) => read_world(path)?,
            None => serde_json::from_str(REAL_ROBOT_WORLD)
                .context("the embedded worlds/real-robot.json")?,
        };
        let mut config = TransferConfig::new(target_world);
        config.seeds = self.seeds;
        config.first_seed = self.first_seed;
        config.simulation.generations = self.simulation_generations;
        config.simulation.runs_per_individual = self.simulation_runs_per_individual;
        config.simulation.ga.mutation_probability = self.simulation_mutation;
        config.online.generations = self.generations;
        if !self.conditions.is_empty() {
            config.conditions = self.conditions.clone();
        }
        config.robust_mutation = self.robust_mutation;
        config.test_starts = self.test_starts;
        config.threads = self.threads.unwrap_or(0);
        config.validate()?;
        Ok(config)
    }
}

/// Runs the transfer experiment (or continues one that did not finish in `--out`), writes its files and prints
/// where they are and how long it took; gives the signal that stopped it, if one did (what it finished kept in
/// `--out`'s progress.json).
pub(crate) fn run(args: &TransferArgs) -> Result<Option<StopSignal>> {
    let signals = StopOnSignal::install(
        "stopping: no learning starts, those running stop at their next run and are redone next time",
    )?;
    let config = args.config()?;
    let kept = TransferProgress::read(&args.out)?;
    match &kept {
        Some(kept) if !args.out.join("timing.txt").exists() => outln!(
            "continuing the transfer experiment in {}: {} simulation and {} on-line learnings were done before",
            args.out.display(),
            kept.simulations.len(),
            kept.outcomes.len()
        ),
        _ => crate::experiment::refuse_used_output(&args.out, "transfer")?,
    }
    let started = Instant::now();
    let quiet = args.quiet;
    let progress = |what: &str, done: usize, total: usize| {
        if !quiet {
            eprintln!(
                "[{done:>3}/{total}] {:.0} s: {what} done",
                started.elapsed().as_secs_f64()
            );
        }
    };
    let saved = match &args.simulations {
        Some(dir) => {
            let path = dir.join("simulations.json");
            let text = robot_client::read_bounded(&path, "a simulations file")?;
            let saved: SavedSimulations = serde_json::from_str(&text)
                .with_context(|| format!("parsing {}", path.display()))?;
            Some(saved)
        }
        None => None,
    };
    let results = match run_transfer_kept(&config, saved, &args.out, &signals.flag(), &progress) {
        Err(ExperimentError::Stopped) => {
            let signal = signals.received().unwrap_or(StopSignal::Interrupt);
            let kept = TransferProgress::read(&args.out)?;
            outln!(
                "stopped on {}: {} of {} simulation and {} of {} on-line learnings are done, kept in {}; the same \
                 command continues with the rest",
                signal.name(),
                kept.as_ref().map_or(0, |kept| kept.simulations.len()),
                config.seeds,
                kept.as_ref().map_or(0, |kept| kept.outcomes.len()),
                config.seeds * config.conditions.len(),
                args.out.join(PROGRESS_FILE).display()
            );
            return Ok(Some(signal));
        }
        results => results?,
    };
    let elapsed = started.elapsed().as_secs_f64();
    let mut written = results.write(&args.out)?;
    let timing = args.out.join("timing.txt");
    std::fs::write(
        &timing,
        format!(
            "{} simulation learnings and {} on-line learnings and their tests took {elapsed:.1} s of wall time{}\n",
            results.simulations.len(),
            results
                .outcomes
                .iter()
                .filter(|o| o.condition.learns_online())
                .count(),
            // This process's time only: say how much a stopped run had already done.
            kept.as_ref().map_or_else(String::new, |kept| format!(
                " (resumed: {} simulation and {} on-line learnings were done before)",
                kept.simulations.len(),
                kept.outcomes.len()
            ))
        ),
    )
    .with_context(|| format!("writing {}", timing.display()))?;
    written.push(timing);
    // Done: the results hold everything the progress kept.
    let progress_file = args.out.join(PROGRESS_FILE);
    match std::fs::remove_file(&progress_file) {
        Err(error) if error.kind() != std::io::ErrorKind::NotFound => {
            return Err(error).with_context(|| format!("removing {}", progress_file.display()));
        }
        _ => {}
    }
    outln!(
        "{} files written to {} in {elapsed:.1} s (wall time)",
        written.len(),
        args.out.display()
    );
    Ok(signals.nothing_left_to_save())
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use sim::{MotionModel, WalkingCommand};

    use super::*;

    const SAMPLES: &str = include_str!("../../../worlds/real-robot-samples.csv");

    /// The shipped world is what its recipe (docs/robot-client.md) makes: the motion model of its samples with the
    /// slips, and the raised noise, on the nominal pitch.
    #[test]
    fn the_real_robot_world_is_built_from_its_samples() {
        let world: WorldConfig = serde_json::from_str(REAL_ROBOT_WORLD).unwrap();
        world.validate().unwrap();
        let mut motion =
            MotionModel::from_samples_csv(SAMPLES, Duration::from_millis(100)).unwrap();
        motion.slip.probability = 0.08;
        assert_eq!(world.motion, motion);
        assert_eq!(
            (
                world.camera.position_std_mm,
                world.camera.miss_probability,
                world.onboard.ball_miss_probability
            ),
            (25.0, 0.1, 0.15)
        );
        assert!((world.camera.heading_std - 5f64.to_radians()).abs() < 1e-12);
        let nominal = WorldConfig::default();
        assert_eq!(world.pitch, nominal.pitch);
        // The gap docs/robot-client.md names: turns slower, walking forward to the left hardly turns, a drift to the
        // right.
        let turn = |w: &WorldConfig, c| w.motion.command(c).turning.mean;
        assert!(
            turn(&world, WalkingCommand::LeftTurn) < 0.8 * turn(&nominal, WalkingCommand::LeftTurn)
        );
        assert!(turn(&world, WalkingCommand::LeftForward).abs() < 0.01);
        assert!(turn(&world, WalkingCommand::MoveForward) < -0.01);
    }
}
