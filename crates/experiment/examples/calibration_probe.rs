//! A probe of the calibration's parts: the fit's error on a walk in a target world, and the coordinate search in a
//! world against the hand-written FLC.
//!
//! cargo run --release -p experiment --example calibration_probe -- fit worlds/real-robot.json 3000
//! cargo run --release -p experiment --example calibration_probe -- search WORLD BEHAVIOUR INIT STARTS SEED [TRUE_WORLD]
//! (INIT: `hand`, `random`, or a controller file; PROBE_SWEEPS=N in the environment sets its sweeps, 4 by default)
//! cargo run --release -p experiment --example calibration_probe -- stages MODEL_WORLD CONTROLLER TRUE_WORLD SEED...
//! cargo run --release -p experiment --example calibration_probe -- nominal-study SEEDS
//! cargo run --release -p experiment --example calibration_probe -- same-budget NOMINAL_MD CHASE_CSV REACH_CSV
//!
//! `nominal-study` is the in-model learner alone in the nominal world (its model exact), as the calibrated learning
//! runs it: for each seed and behaviour, its first search from a random chromosome and its four refits' searches,
//! then the kept controller and the hand-written FLC tested from 1 000 starts (docs/results/calibration/nominal.md).
//! `stages` searches from a controller as the last refit does (400 starts from each SEED, 2 sweeps), each stage from
//! the last one's find, kept when it also wins 400 held-out starts, and tests every find in the true world.
//! `same-budget` sets the nominal study's per-seed test successes (its markdown table) beside an experiment's
//! `seeds.csv` per method, ball-chasing from the first file and position-reaching from the second, with
//! Mann–Whitney tests.

use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robot_client::app::ModelRuns;
use robot_client::calibration::ModelSearch;
use robot_client::calibration::{WindowRecorder, fit_motion};
use robot_client::learning::{CalibratedConfig, MODEL_SUBSTEPS};
use robot_client::{Behaviours, LearnedBehaviour, LearningConfig};
use sim::{RobotId, WalkingCommand, World, WorldConfig};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args[0].as_str() {
        "fit" => fit(&args[1], args[2].parse()?),
        "search" => search(&args[1..]),
        "eval" => eval(&args[1], &args[2], args[3].parse()?),
        "stages" => stages(&args[1..]),
        "nominal-study" => nominal_study(args[1].parse()?),
        "same-budget" => same_budget(&args[1], &args[2], &args[3]),
        other => anyhow::bail!("unknown probe {other}"),
    }
}

fn load(path: &str) -> anyhow::Result<WorldConfig> {
    if path == "nominal" {
        return Ok(WorldConfig::default());
    }
    Ok(serde_json::from_str(&std::fs::read_to_string(path)?)?)
}

/// A random walk in the middle of the pitch, the camera asked every period; the fit against the world's model.
fn fit(path: &str, periods: usize) -> anyhow::Result<()> {
    let config = load(path)?;
    let truth = config.motion.clone();
    let mut world = World::new(config, 7)?;
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut recorder = WindowRecorder::default();
    let mut windows = Vec::new();
    let mut command = WalkingCommand::Stop;
    let mut hold = 0;
    for _ in 0..periods {
        let pose = world.robot_pose(RobotId(0))?;
        if hold == 0 {
            command = WalkingCommand::ALL[rng.random_range(0..6)];
            hold = rng.random_range(3..15);
            // Keep away from the walls: turn when near one.
            // Near a wall and facing it: turn (either way) until facing the centre.
            let to_centre = pose.bearing_to(nalgebra::Point2::origin());
            if (pose.position.x.abs() > 1500.0 || pose.position.y.abs() > 1000.0)
                && to_centre.abs() > 1.0
            {
                command = if to_centre > 0.0 {
                    WalkingCommand::LeftTurn
                } else {
                    WalkingCommand::RightTurn
                };
                hold = 3;
            }
        }
        hold -= 1;
        world.set_command(RobotId(0), command)?;
        world.step();
        let bumped = world.onboard_readings(RobotId(0))?.bumped;
        let seen = world.overhead_observation().robots[0].pose;
        windows.extend(recorder.period(command, bumped, seen));
    }
    let fitted = fit_motion(&windows, &sim::MotionModel::default());
    println!(
        "windows {} dropped {} camera {:.1} mm {:.2} deg",
        fitted.windows,
        fitted.dropped,
        fitted.camera_position_std_mm,
        fitted.camera_heading_std.to_degrees()
    );
    let effective = 1.0
        - truth.slip.probability * (1.0 - 0.5 * (truth.slip.min_factor + truth.slip.max_factor));
    for c in WalkingCommand::ALL {
        let t = truth.command(c);
        let f = fitted.model.command(c);
        let s = fitted.command(c);
        println!(
            "{:14} n={:5} fwd {:7.2} (true {:7.2}, eff {:7.2}, se {:.2}) side {:6.2} (true {:6.2}) turn {:7.2} deg/s (true {:7.2}, eff {:7.2}) std f {:.2}/{:.2} t {:.2}/{:.2}",
            c.name(),
            s.periods,
            f.forward.mean,
            t.forward.mean,
            t.forward.mean * effective,
            s.forward_se,
            f.sideways.mean,
            t.sideways.mean,
            f.turning.mean.to_degrees() * 10.0,
            t.turning.mean.to_degrees() * 10.0,
            t.turning.mean.to_degrees() * 10.0 * effective,
            f.forward.std,
            t.forward.std,
            f.turning.std.to_degrees() * 10.0,
            t.turning.std.to_degrees() * 10.0,
        );
    }
    Ok(())
}

fn search(args: &[String]) -> anyhow::Result<()> {
    let world = load(&args[0])?;
    let behaviour = match args[1].as_str() {
        "chase" => LearnedBehaviour::BallChasing,
        _ => LearnedBehaviour::PositionReaching,
    };
    let starts: usize = args[3].parse()?;
    let seed: u64 = args[4].parse()?;
    let config = LearningConfig::default();
    let behaviours = Behaviours::paper_default();
    let hand = robot_client::layers::behaviour::hand_written_consequents(&behaviours, behaviour)?;
    let genes = behaviours.template(behaviour).rule_count();
    let initial: Vec<usize> = match args[2].as_str() {
        "hand" => hand.clone(),
        path if path.ends_with(".json") => {
            fuzzy::Controller::from_json(&std::fs::read_to_string(path)?)?
                .consequents()
                .to_vec()
        }
        _ => {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            (0..genes).map(|_| rng.random_range(0..6)).collect()
        }
    };
    let test_search = ModelSearch {
        starts: 500,
        first_seed: 1_000_000,
        max_sweeps: 0,
        threads: 2,
    };
    let test_runs = ModelRuns {
        world: &world,
        config: &config,
        behaviours: &behaviours,
        behaviour,
        search: &test_search,
    };
    let test = |genes: &[usize]| test_runs.score(genes);
    let t = Instant::now();
    let hand_score = test(&hand)?;
    println!(
        "hand-written: {:.1} % fitness {:.3} ({:.1} s for 500 runs)",
        100.0 * hand_score.success_rate(),
        hand_score.mean_fitness(),
        t.elapsed().as_secs_f64()
    );
    let t = Instant::now();
    let search = ModelSearch {
        starts,
        first_seed: 5_000_000 + seed * 10_000,
        max_sweeps: std::env::var("PROBE_SWEEPS").map_or(Ok(4), |s| s.parse())?,
        threads: 2,
    };
    let outcome = ModelRuns {
        search: &search,
        ..test_runs
    }
    .search(&initial)?;
    println!(
        "search: {} sweeps {} runs {:.1} s; search score {:.1} % (initial {:.1} %)",
        outcome.sweeps,
        outcome.runs,
        t.elapsed().as_secs_f64(),
        100.0 * outcome.score.success_rate(),
        100.0 * outcome.initial_score.success_rate()
    );
    let tested = test(&outcome.genes)?;
    println!(
        "found: {:.1} % fitness {:.3}; genes {:?}",
        100.0 * tested.success_rate(),
        tested.mean_fitness(),
        outcome.genes
    );
    if let Some(truth) = args.get(5) {
        let truth = load(truth)?;
        let truth_search = ModelSearch {
            starts: 1000,
            ..test_search
        };
        let in_truth = ModelRuns {
            world: &truth,
            search: &truth_search,
            ..test_runs
        };
        let (init, found, written) = (
            in_truth.score(&initial)?,
            in_truth.score(&outcome.genes)?,
            in_truth.score(&hand)?,
        );
        println!(
            "in the true world from 1000 starts: initial {:.1} % found {:.1} % hand-written {:.1} %",
            100.0 * init.success_rate(),
            100.0 * found.success_rate(),
            100.0 * written.success_rate()
        );
    }
    Ok(())
}

/// Tests a saved controller from N starts (seeds 1 000 000..) in a world, position-reaching's targets in turn.
fn eval(world: &str, controller: &str, starts: usize) -> anyhow::Result<()> {
    let world = load(world)?;
    let controller = fuzzy::Controller::from_json(&std::fs::read_to_string(controller)?)?;
    let behaviours = Behaviours::paper_default();
    let behaviour =
        Behaviours::behaviour_of(&controller).ok_or_else(|| anyhow::anyhow!("which behaviour?"))?;
    let genes = controller.consequents().to_vec();
    let config = LearningConfig::default();
    let search = ModelSearch {
        starts,
        first_seed: 1_000_000,
        max_sweeps: 0,
        threads: 2,
    };
    let score = ModelRuns {
        world: &world,
        config: &config,
        behaviours: &behaviours,
        behaviour,
        search: &search,
    }
    .score(&genes)?;
    println!(
        "{behaviour}: {:.1} % of {starts} (fitness {:.3})",
        100.0 * score.success_rate(),
        score.mean_fitness()
    );
    Ok(())
}

/// The in-model learner in the nominal world over `seeds` seeds, as the calibrated learning runs it with an exact
/// model (the nominal world with the model world's one physics step per period): the first search (30 starts, up
/// to 4 sweeps) from a random chromosome, then the four refits' searches
/// (100 starts of their own, the last 400, up to 2 sweeps), each find kept only if it also beats the kept
/// controller from as many held-out starts, at least 200. The kept controller and the hand-written FLC are tested from the same 1 000 starts per seed.
/// Prints a markdown table per seed, the medians and the Mann–Whitney test.
fn nominal_study(seeds: u64) -> anyhow::Result<()> {
    let truth = WorldConfig::default();
    // The learner's own simulator of an exactly fitted dog: the nominal world with one physics step per period.
    let mut world = truth.clone();
    world.timing.substeps = MODEL_SUBSTEPS;
    let config = LearningConfig::default();
    let calibrated = CalibratedConfig::default();
    let behaviours = Behaviours::paper_default();
    println!(
        "| behaviour | seed | model runs | search wall s | found: test success | hand-written: test success |"
    );
    println!("|---|---|---|---|---|---|");
    let mut summary = Vec::new();
    for behaviour in LearnedBehaviour::ALL {
        let hand =
            robot_client::layers::behaviour::hand_written_consequents(&behaviours, behaviour)?;
        let genes = behaviours.template(behaviour).rule_count();
        let (mut found_rates, mut hand_rates, mut all_runs) = (Vec::new(), Vec::new(), Vec::new());
        for seed in 1..=seeds {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let initial: Vec<usize> = (0..genes).map(|_| rng.random_range(0..6)).collect();
            let base = ModelRuns {
                world: &world,
                config: &config,
                behaviours: &behaviours,
                behaviour,
                search: &calibrated.first_search,
            };
            let started = Instant::now();
            let own = |search: &ModelSearch, k: u64| ModelSearch {
                first_seed: search.first_seed + 10_000_000 * seed + 100_000 * k,
                ..*search
            };
            let first_search = own(&calibrated.first_search, 0);
            let first = ModelRuns {
                search: &first_search,
                ..base
            }
            .search(&initial)?;
            let mut kept = first.genes;
            let mut model_runs = first.runs;
            let refits = calibrated.refits.len() as u64;
            for k in 1..=refits {
                let last = if k == refits {
                    &calibrated.last_search
                } else {
                    &calibrated.search
                };
                let search = own(last, k);
                let found = ModelRuns {
                    search: &search,
                    ..base
                }
                .search(&kept)?;
                model_runs += found.runs;
                if found.genes == kept {
                    continue;
                }
                let held_out = ModelSearch {
                    starts: calibrated.validation_starts.max(search.starts),
                    first_seed: calibrated.search.first_seed
                        + 50_000_000
                        + 10_000_000 * seed
                        + 100_000 * k,
                    max_sweeps: 0,
                    ..calibrated.search
                };
                let validation = ModelRuns {
                    search: &held_out,
                    ..base
                };
                let (new, old) = (validation.score(&found.genes)?, validation.score(&kept)?);
                model_runs += (new.runs + old.runs) as u64;
                if new.beats(&old) {
                    kept = found.genes;
                }
            }
            let wall = started.elapsed().as_secs_f64();
            let test_starts = ModelSearch {
                starts: 1000,
                first_seed: 1_000_000 + 10_000 * seed,
                max_sweeps: 0,
                threads: 2,
            };
            let tests = ModelRuns {
                world: &truth,
                search: &test_starts,
                ..base
            };
            let found = tests.score(&kept)?;
            let written = tests.score(&hand)?;
            println!(
                "| {behaviour} | {seed} | {model_runs} | {wall:.1} | {:.1} % | {:.1} % |",
                100.0 * found.success_rate(),
                100.0 * written.success_rate()
            );
            found_rates.push(100.0 * found.success_rate());
            hand_rates.push(100.0 * written.success_rate());
            all_runs.push(model_runs as f64);
        }
        summary.push((behaviour, found_rates, hand_rates, all_runs));
    }
    println!();
    println!(
        "| behaviour | in-model learner: test success | hand-written FLC | Mann–Whitney p (two-sided) | model runs |"
    );
    println!("|---|---|---|---|---|");
    for (behaviour, found, hand, runs) in summary {
        let p = experiment::MannWhitney::test(&found, &hand).map_or(f64::NAN, |t| t.p_two_sided);
        println!(
            "| {behaviour} | {} | {} | {p:.3} | {:.0} (median) |",
            experiment::median_range(&found),
            experiment::median_range(&hand),
            experiment::median(&runs)
        );
    }
    Ok(())
}

/// The nominal study's test success per seed (in %) of `behaviour`, read from its markdown table.
fn study_rates(markdown: &str, behaviour: LearnedBehaviour) -> Vec<f64> {
    markdown
        .lines()
        .filter_map(|line| {
            let cells: Vec<&str> = line.split('|').map(str::trim).collect();
            // | behaviour | seed | model runs | search wall s | found | hand-written |
            if cells.len() == 8 && cells[1] == behaviour.name() && cells[2].parse::<u64>().is_ok() {
                cells[5].trim_end_matches(" %").parse().ok()
            } else {
                None
            }
        })
        .collect()
}

/// An experiment's test success per seed (in %) of `behaviour` and `method`, read from its `seeds.csv`.
fn experiment_rates(csv: &str, behaviour: LearnedBehaviour, method: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name);
    let (Some(b), Some(m), Some(s), Some(n)) = (
        column("behaviour"),
        column("method"),
        column("test_successes"),
        column("test_starts"),
    ) else {
        return Vec::new();
    };
    lines
        .map(|line| line.split(',').collect::<Vec<_>>())
        .filter(|cells| cells.len() > n && cells[b] == behaviour.name() && cells[m] == method)
        .filter_map(|cells| {
            let successes: f64 = cells[s].parse().ok()?;
            let starts: f64 = cells[n].parse().ok()?;
            Some(100.0 * successes / starts)
        })
        .collect()
}

/// The in-model learner of the nominal study against the paper's GA, random search and the hand-written FLC of
/// two experiments run at its budgets: a markdown table with two-sided Mann–Whitney tests.
fn same_budget(study: &str, chase_csv: &str, reach_csv: &str) -> anyhow::Result<()> {
    let study = std::fs::read_to_string(study)?;
    println!(
        "| behaviour | method | test success, median (range) | Mann–Whitney p against the in-model learner |"
    );
    println!("|---|---|---|---|");
    for (behaviour, csv) in [
        (LearnedBehaviour::BallChasing, chase_csv),
        (LearnedBehaviour::PositionReaching, reach_csv),
    ] {
        let csv = std::fs::read_to_string(csv)?;
        let learner = study_rates(&study, behaviour);
        anyhow::ensure!(!learner.is_empty(), "no {behaviour} rows in the study");
        println!(
            "| {behaviour} | in-model learner | {} | |",
            experiment::median_range(&learner)
        );
        for (method, name) in [
            ("ga", "the paper's GA"),
            ("random_search", "random search"),
            ("hand_written", "hand-written FLC"),
        ] {
            let rates = experiment_rates(&csv, behaviour, method);
            anyhow::ensure!(
                !rates.is_empty(),
                "no {behaviour} {method} rows in the experiment"
            );
            let p =
                experiment::MannWhitney::test(&learner, &rates).map_or(f64::NAN, |t| t.p_two_sided);
            println!(
                "| {behaviour} | {name} | {} | {p:.4} |",
                experiment::median_range(&rates)
            );
        }
    }
    Ok(())
}

/// Successive 400-start searches, each from the last's find with starts of its own, kept when they also win
/// 400 held-out starts. stages MODEL_WORLD CONTROLLER TRUE_WORLD FIRST_SEED...
fn stages(args: &[String]) -> anyhow::Result<()> {
    let world = load(&args[0])?;
    let controller = fuzzy::Controller::from_json(&std::fs::read_to_string(&args[1])?)?;
    let truth = load(&args[2])?;
    let behaviours = Behaviours::paper_default();
    let behaviour =
        Behaviours::behaviour_of(&controller).ok_or_else(|| anyhow::anyhow!("which behaviour?"))?;
    let config = LearningConfig::default();
    let test = ModelSearch {
        starts: 1000,
        first_seed: 1_000_000,
        max_sweeps: 0,
        threads: 2,
    };
    let base = ModelRuns {
        world: &world,
        config: &config,
        behaviours: &behaviours,
        behaviour,
        search: &test,
    };
    let truth_runs = ModelRuns {
        world: &truth,
        ..base
    };
    let hand = robot_client::layers::behaviour::hand_written_consequents(&behaviours, behaviour)?;
    println!(
        "hand truth {:.1} %",
        100.0 * truth_runs.score(&hand)?.success_rate()
    );
    let mut genes = controller.consequents().to_vec();
    println!(
        "start truth {:.1} %",
        100.0 * truth_runs.score(&genes)?.success_rate()
    );
    for seed in &args[3..] {
        let seed: u64 = seed.parse()?;
        let t = Instant::now();
        let search = ModelSearch {
            starts: 400,
            first_seed: seed,
            max_sweeps: 2,
            threads: 2,
        };
        let outcome = ModelRuns {
            search: &search,
            ..base
        }
        .search(&genes)?;
        let held = ModelSearch {
            starts: 400,
            first_seed: seed + 50_000_000,
            max_sweeps: 0,
            threads: 2,
        };
        let held_runs = ModelRuns {
            search: &held,
            ..base
        };
        let (found, kept) = (held_runs.score(&outcome.genes)?, held_runs.score(&genes)?);
        let accepted = outcome.genes == genes || found.beats(&kept);
        println!(
            "stage {seed}: {} sweeps {} runs {:.1} s, held {} vs {} -> {}; found truth {:.1} % ({} rules differ from hand)",
            outcome.sweeps,
            outcome.runs,
            t.elapsed().as_secs_f64(),
            found.successes,
            kept.successes,
            if accepted { "kept" } else { "refused" },
            100.0 * truth_runs.score(&outcome.genes)?.success_rate(),
            outcome
                .genes
                .iter()
                .zip(&hand)
                .filter(|(a, b)| a != b)
                .count()
        );
        if accepted {
            genes = outcome.genes;
        }
    }
    println!(
        "end truth {:.1} %",
        100.0 * truth_runs.score(&genes)?.success_rate()
    );
    Ok(())
}
