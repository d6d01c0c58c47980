//! `calibration`: the calibration experiment. The calibrated learning on-line in target worlds (by default the three
//! shipped ones, embedded), 10 seeds each, against the paper's GA on the same robot, the hand-written FLC and the
//! transfer experiment's controllers, every controller tested from 1 000 starts.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use experiment::calibration::{
    Baseline, CalibrationConfig, CalibrationResults, NamedWorld, run_calibration,
};

use crate::monitor_args::read_world;

/// The shipped target worlds.
const WORLDS: [(&str, &str); 3] = [
    (
        "real-robot",
        include_str!("../../../worlds/real-robot.json"),
    ),
    ("left-dog", include_str!("../../../worlds/left-dog.json")),
    ("slow-dog", include_str!("../../../worlds/slow-dog.json")),
];

#[derive(Debug, Clone, Args)]
pub(crate) struct CalibrationArgs {
    /// The output directory (results.md, seeds.csv, model.csv, outcomes.json, figures/, learnings/); must be new or
    /// empty.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// A target world (JSON, the `sim::WorldConfig` shape; repeat for several) [default: the shipped
    /// worlds/real-robot.json, worlds/left-dog.json and worlds/slow-dog.json].
    #[arg(long = "world", value_name = "FILE")]
    worlds: Vec<PathBuf>,
    /// Seeds per world.
    #[arg(long, default_value_t = 10, value_name = "N")]
    seeds: usize,
    /// The first seed.
    #[arg(long, default_value_t = 1, value_name = "N")]
    first_seed: u64,
    /// Test starts per controller.
    #[arg(long, default_value_t = 1000, value_name = "N")]
    test_starts: usize,
    /// A transfer experiment's seeds.csv whose unrefined simulation controllers and transfer + GA controllers are
    /// retested here, per seed (e.g. docs/results/transfer/seeds.csv).
    #[arg(long, value_name = "FILE")]
    baselines: Option<PathBuf>,
    /// Worker threads (default: every core).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// No progress lines.
    #[arg(long, short)]
    quiet: bool,
}

/// The transfer experiment's controllers in the target world: its `simulation_learning` and `transfer` rows.
fn read_baselines(path: &Path) -> Result<Vec<Baseline>> {
    let text = robot_client::read_bounded(path, "a transfer results file")?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let column = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .with_context(|| format!("{} has no column `{name}`", path.display()))
    };
    let (condition, behaviour, seed, world, genes) = (
        column("condition")?,
        column("behaviour")?,
        column("seed")?,
        column("world")?,
        column("tested_chromosome")?,
    );
    let mut baselines = Vec::new();
    for (n, line) in lines.enumerate() {
        let fields: Vec<&str> = line.split(',').collect();
        let at = |i: usize| {
            fields
                .get(i)
                .copied()
                .with_context(|| format!("{} line {}: too few fields", path.display(), n + 2))
        };
        let name = match at(condition)? {
            "simulation_learning" if at(world)? == "target" => "simulation_controller",
            "transfer" => "transfer_paper_ga",
            _ => continue,
        };
        baselines.push(Baseline {
            condition: name.into(),
            seed: at(seed)?
                .parse()
                .with_context(|| format!("{} line {}: seed", path.display(), n + 2))?,
            behaviour: at(behaviour)?
                .parse()
                .map_err(|e| anyhow::anyhow!("{} line {}: {e}", path.display(), n + 2))?,
            genes: at(genes)?
                .split_whitespace()
                .map(str::parse)
                .collect::<Result<_, _>>()
                .with_context(|| format!("{} line {}: chromosome", path.display(), n + 2))?,
        });
    }
    Ok(baselines)
}

/// Runs the calibration experiment, writes its files and prints where they are.
pub(crate) fn run(args: &CalibrationArgs) -> Result<()> {
    crate::experiment::refuse_used_output(&args.out, "calibration")?;
    let worlds = if args.worlds.is_empty() {
        WORLDS
            .iter()
            .map(|(name, text)| {
                Ok(NamedWorld {
                    name: (*name).into(),
                    world: serde_json::from_str(text)
                        .with_context(|| format!("the embedded worlds/{name}.json"))?,
                })
            })
            .collect::<Result<Vec<_>>>()?
    } else {
        args.worlds
            .iter()
            .map(|path| {
                Ok(NamedWorld {
                    name: path
                        .file_stem()
                        .map_or("world".into(), |s| s.to_string_lossy().into_owned()),
                    world: read_world(path)?,
                })
            })
            .collect::<Result<Vec<_>>>()?
    };
    let mut config = CalibrationConfig::new(worlds, args.out.join("learnings"));
    config.seeds = args.seeds;
    config.first_seed = args.first_seed;
    config.test_starts = args.test_starts;
    if let Some(threads) = args.threads {
        config.threads = threads.max(1);
    }
    if let Some(path) = &args.baselines {
        config.baselines = read_baselines(path)?;
    }
    let started = Instant::now();
    let quiet = args.quiet;
    let outcomes = run_calibration(&config, &|outcome, done, total| {
        if !quiet {
            eprintln!(
                "[{done:>3}/{total}] {:.0} s: {} seed {} done",
                started.elapsed().as_secs_f64(),
                outcome.world,
                outcome.seed
            );
        }
    })?;
    let results = CalibrationResults {
        worlds: config.worlds.iter().map(|w| w.name.clone()).collect(),
        checkpoints: config.checkpoints.clone(),
        outcomes,
        command: std::iter::once("robot-client".to_owned())
            .chain(std::env::args().skip(1))
            .collect::<Vec<_>>()
            .join(" "),
    };
    let written = results.write(&args.out)?;
    outln!(
        "{} files written to {} in {:.1} s (wall time)",
        written.len(),
        args.out.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
