//! Running the calibration experiment: per (world, seed), the calibrated learning and the paper's GA on-line in
//! the world, then the tests of their controllers, of the hand-written FLC and of the baselines from that seed's
//! block of starts.

use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Instant;

use serde::{Deserialize, Serialize};
use sim::{MotionModel, WalkingCommand, World, WorldConfig};

use crate::config::{check_seeds, check_test_starts};
use crate::error::ExperimentError;
use crate::run::run_jobs;
use robot_client::app::{InModel, ModelRuns};
use robot_client::calibration::ModelSearch;
use robot_client::layers::behaviour::{Behaviours, LearnedBehaviour, hand_written_consequents};
use robot_client::learning::StopFlag;
use robot_client::learning::{
    CalibratedConfig, Learner, LearningConfig, LearningObserver, Method, RefitRecord, RunDirectory,
};
use robot_client::link::LocalLink;

/// A target world with its name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NamedWorld {
    /// Its name in the tables (e.g. the file's stem).
    pub name: String,
    /// The world.
    pub world: WorldConfig,
}

/// A controller of another experiment, retested here: e.g. the transfer experiment's simulation controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Baseline {
    /// The condition it stands for (e.g. `simulation_learning`).
    pub condition: String,
    /// The seed it belongs to.
    pub seed: u64,
    /// Its behaviour.
    pub behaviour: LearnedBehaviour,
    /// Its consequents.
    pub genes: Vec<usize>,
}

/// How far apart two seeds' test starts begin: seed `s` tests from `test_seed + TEST_SEED_STRIDE × s`, so a seed
/// takes at most this many test starts, its own.
pub const TEST_SEED_STRIDE: u64 = 10_000;

/// What the calibration experiment runs.
#[derive(Debug, Clone)]
pub struct CalibrationConfig {
    /// The target worlds.
    pub worlds: Vec<NamedWorld>,
    /// How many seeds per world.
    pub seeds: usize,
    /// The first seed.
    pub first_seed: u64,
    /// The calibrated learning (its `method` is set to the calibrated one if it is not).
    pub learning: LearningConfig,
    /// The on-line runs per behaviour after which the deployed controller is tested (0: before any run, after the
    /// calibration walk); multiples of the population size.
    pub checkpoints: Vec<usize>,
    /// Test starts per controller.
    pub test_starts: usize,
    /// The first test seed; seed `s` tests from starts `test_seed + 10 000 s ..` ([`TEST_SEED_STRIDE`]).
    pub test_seed: u64,
    /// Controllers of other experiments, retested per seed.
    pub baselines: Vec<Baseline>,
    /// Where each learning's run directory goes (`<dir>/<world>-seed-<s>`).
    pub learnings_dir: PathBuf,
    /// Worker threads.
    pub threads: usize,
}

impl CalibrationConfig {
    /// The experiment on `worlds` with the defaults: 10 seeds, the default calibrated learning, checkpoints 0, 20,
    /// 50, 100, 200 and 300 runs, 1 000 test starts, learnings kept under `learnings_dir`.
    #[must_use]
    pub fn new(worlds: Vec<NamedWorld>, learnings_dir: PathBuf) -> CalibrationConfig {
        CalibrationConfig {
            worlds,
            seeds: 10,
            first_seed: 1,
            learning: LearningConfig {
                method: Method::Calibrated(CalibratedConfig::default()),
                ..LearningConfig::default()
            },
            checkpoints: vec![0, 20, 50, 100, 200, 300],
            test_starts: 1000,
            test_seed: 1_000_000,
            baselines: Vec::new(),
            learnings_dir,
            threads: std::thread::available_parallelism().map_or(1, usize::from),
        }
    }
}

/// One controller's test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckpointTest {
    /// `calibrated`, `paper_ga`, `hand_written` or a baseline's condition.
    pub condition: String,
    /// The behaviour.
    pub behaviour: LearnedBehaviour,
    /// On-line runs of the behaviour before this controller (the paper's GA: all of its 300).
    pub online_runs: usize,
    /// Starts from which it reached its goal.
    pub successes: usize,
    /// Test starts.
    pub starts: usize,
    /// The mean of the paper's fitness over the test runs.
    pub mean_fitness: f64,
    /// Its consequents.
    pub genes: Vec<usize>,
}

/// The fitted model's error on one command after some on-line runs, against the world's true model (its means,
/// with the slips' mean loss).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ModelError {
    /// The behaviour whose refit it was.
    pub behaviour: LearnedBehaviour,
    /// On-line runs of that behaviour before the refit.
    pub online_runs: usize,
    /// The command.
    pub command: WalkingCommand,
    /// The fitted forward step minus the true one, in mm per period.
    pub forward_error_mm: f64,
    /// The true forward step, in mm per period.
    pub forward_true_mm: f64,
    /// The fitted turn rate minus the true one, in degrees per second.
    pub turn_error_deg_s: f64,
    /// The periods of the command the fit had.
    pub periods: u64,
}

/// One (world, seed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrationOutcome {
    /// The world's name.
    pub world: String,
    /// The seed.
    pub seed: u64,
    /// Every controller tested.
    pub tests: Vec<CheckpointTest>,
    /// The fitted model's errors at every refit.
    pub model_errors: Vec<ModelError>,
    /// The calibrated learning's robot time (walking, calibration walk included), in seconds.
    pub calibrated_robot_time_s: f64,
    /// Its calibration walk, in seconds.
    pub calibration_walk_s: f64,
    /// The paper's GA's robot time for its 600 runs, in seconds.
    pub paper_ga_robot_time_s: f64,
    /// Runs in the fitted models (both behaviours).
    pub model_runs: u64,
    /// The calibrated learning's wall time, in seconds (this machine, with the other jobs running beside it).
    pub wall_time_s: f64,
}

/// Gathers the refits of a learning.
#[derive(Debug, Default)]
struct Refits(Vec<RefitRecord>);

impl LearningObserver for Refits {
    fn on_refit(&mut self, record: &RefitRecord) {
        self.0.push(record.clone());
    }
}

/// Runs the calibration experiment, telling `on_done` each (world, seed) done with the count so far and the total.
///
/// # Errors
///
/// An invalid setting (seeds, test starts or a first seed beyond their bounds are
/// [`ExperimentError::InvalidConfig`] naming the bound), or the first error of a learning or a test.
pub fn run_calibration(
    config: &CalibrationConfig,
    on_done: &(dyn Fn(&CalibrationOutcome, usize, usize) + Sync),
) -> Result<Vec<CalibrationOutcome>, ExperimentError> {
    let mut learning = config.learning.clone();
    if learning.method.is_ga() {
        learning.method = Method::Calibrated(CalibratedConfig::default());
    }
    let behaviours = learning.validate()?;
    check_counts(config)?;
    let population = learning.ga.population_size;
    if let Some(&bad) = config
        .checkpoints
        .iter()
        .find(|&&c| c % population != 0 || c > population * learning.generations)
    {
        return Err(ExperimentError::InvalidConfig {
            field: "checkpoints",
            reason: format!(
                "{bad} is not a multiple of the population ({population}) within the learning's runs"
            ),
        });
    }
    let jobs: Vec<(usize, u64)> = (0..config.worlds.len())
        .flat_map(|w| (0..config.seeds as u64).map(move |s| (w, config.first_seed + s)))
        .collect();
    let done = Mutex::new(());
    run_jobs(
        &jobs,
        config.threads,
        &StopFlag::default(),
        |&(w, seed)| run_one(config, &learning, &behaviours, &config.worlds[w], seed),
        &|outcome, count, total| {
            let _guard = done.lock();
            on_done(outcome, count, total);
        },
    )
}

/// One (world, seed): both learnings and every test.
fn run_one(
    config: &CalibrationConfig,
    learning: &LearningConfig,
    behaviours: &Behaviours,
    world: &NamedWorld,
    seed: u64,
) -> Result<CalibrationOutcome, ExperimentError> {
    let learning = LearningConfig {
        seed,
        ..learning.clone()
    };
    let dir = config
        .learnings_dir
        .join(format!("{}-seed-{seed}", world.name));
    let directory = RunDirectory::start(&dir, true)?;
    let link = LocalLink::new(World::new(world.world.clone(), seed)?, false);
    let started = Instant::now();
    let mut learner = Learner::new(
        learning.clone(),
        None,
        link.clone(),
        link,
        Refits::default(),
        Some(directory.clone()),
    )?
    .with_model_learning(Box::new(InModel::for_learning(&learning)?));
    learner.run()?;
    let wall_time_s = started.elapsed().as_secs_f64();
    let state = learner.state().clone();
    let refits = learner.into_observer().0;
    directory.release();
    // The paper's GA on the same robot, from the same seed.
    let ga_learning = LearningConfig {
        method: Method::Ga,
        ..learning.clone()
    };
    let link = LocalLink::new(World::new(world.world.clone(), seed)?, false);
    let mut ga = Learner::new(
        ga_learning,
        None,
        link.clone(),
        link,
        Refits::default(),
        None,
    )?;
    ga.run()?;
    let population = learning.ga.population_size;
    let test = ModelSearch {
        starts: config.test_starts,
        first_seed: config.test_seed + TEST_SEED_STRIDE * seed,
        max_sweeps: 0,
        threads: 1,
    };
    let mut tests = Vec::new();
    let mut tested = |condition: &str,
                      behaviour: LearnedBehaviour,
                      online_runs: usize,
                      genes: &[usize]|
     -> Result<(), ExperimentError> {
        let score = ModelRuns {
            world: &world.world,
            config: &learning,
            behaviours,
            behaviour,
            search: &test,
        }
        .score(genes)?;
        tests.push(CheckpointTest {
            condition: condition.into(),
            behaviour,
            online_runs,
            successes: score.successes,
            starts: score.runs,
            mean_fitness: score.mean_fitness(),
            genes: genes.to_vec(),
        });
        Ok(())
    };
    for behaviour in LearnedBehaviour::ALL {
        for &runs in &config.checkpoints {
            let genes = if runs == 0 {
                refits
                    .iter()
                    .find(|r| r.behaviour == behaviour && r.generation == 0)
                    .map(|r| r.outcome.genes.clone())
            } else {
                let path = dir
                    .join(behaviour.to_string())
                    .join(format!("gen-{:03}.json", runs / population - 1));
                let text = robot_client::read_bounded(&path, "a controller file")?;
                Some(
                    fuzzy::Controller::from_json(&text)
                        .map_err(|error| ExperimentError::InvalidConfig {
                            field: "learnings_dir",
                            reason: format!("{}: {error}", path.display()),
                        })?
                        .consequents()
                        .to_vec(),
                )
            };
            let genes = genes.ok_or(ExperimentError::NoGeneration { behaviour })?;
            tested("calibrated", behaviour, runs, &genes)?;
        }
        let engine = ga
            .state()
            .engine(behaviour)
            .ok_or(ExperimentError::NoGeneration { behaviour })?;
        let last = engine
            .history()
            .last()
            .ok_or(ExperimentError::NoGeneration { behaviour })?;
        let ga_runs = engine.history().len() * population;
        tested("paper_ga", behaviour, ga_runs, last.best_chromosome.genes())?;
        tested(
            "hand_written",
            behaviour,
            0,
            &hand_written_consequents(behaviours, behaviour)?,
        )?;
        for baseline in config
            .baselines
            .iter()
            .filter(|b| b.seed == seed && b.behaviour == behaviour)
        {
            tested(&baseline.condition, behaviour, 0, &baseline.genes)?;
        }
    }
    let calibration = state.calibration.as_ref();
    Ok(CalibrationOutcome {
        world: world.name.clone(),
        seed,
        tests,
        model_errors: model_errors(&refits, &world.world.motion, population),
        calibrated_robot_time_s: state.time.total_ns() as f64 * 1e-9,
        calibration_walk_s: state.time.calibration_walk_ns as f64 * 1e-9,
        paper_ga_robot_time_s: ga.state().time.total_ns() as f64 * 1e-9,
        model_runs: calibration.map_or(0, |c| {
            LearnedBehaviour::ALL
                .iter()
                .map(|&b| c.behaviours[b].model_runs)
                .sum()
        }),
        wall_time_s,
    })
}

/// The fitted models' errors against `truth` at every refit.
fn model_errors(refits: &[RefitRecord], truth: &MotionModel, population: usize) -> Vec<ModelError> {
    // A slip scales a period's step by a factor drawn uniformly in [min, max]: its mean loss is in the truth's
    // effective step.
    let slip = &truth.slip;
    let effective = 1.0 - slip.probability * (1.0 - 0.5 * (slip.min_factor + slip.max_factor));
    let period_s = truth.control_period_ns as f64 * 1e-9;
    let mut errors = Vec::new();
    for refit in refits {
        for command in WalkingCommand::ALL {
            let fitted = refit.fitted.model.command(command);
            let true_motion = truth.command(command);
            errors.push(ModelError {
                behaviour: refit.behaviour,
                online_runs: refit.generation * population,
                command,
                forward_error_mm: fitted.forward.mean - effective * true_motion.forward.mean,
                forward_true_mm: effective * true_motion.forward.mean,
                turn_error_deg_s: (fitted.turning.mean - effective * true_motion.turning.mean)
                    .to_degrees()
                    / period_s,
                periods: refit.fitted.command(command).periods,
            });
        }
    }
    errors
}

/// Refuses seeds out of `1..=`[`MAX_SEEDS`](crate::MAX_SEEDS), test starts out of `1..=`[`TEST_SEED_STRIDE`], and
/// a first seed whose last seed's test starts would lie beyond `u64`, each named with its bound, before anything
/// is allocated per seed.
fn check_counts(config: &CalibrationConfig) -> Result<(), ExperimentError> {
    check_seeds(config.seeds, config.first_seed)?;
    if config.test_starts == 0 || config.test_starts as u64 > TEST_SEED_STRIDE {
        return Err(ExperimentError::InvalidConfig {
            field: "test_starts",
            reason: format!(
                "must be within 1..={TEST_SEED_STRIDE} (each seed's test starts are {TEST_SEED_STRIDE} seeds apart)"
            ),
        });
    }
    // The test seed itself first (its own message), so that the room left after it cannot wrap.
    check_test_starts(config.test_starts, config.test_seed)?;
    // The last seed's test starts end at test_seed + STRIDE × last + test_starts.
    let room = u64::MAX - config.test_seed - config.test_starts as u64;
    let last_first = (room / TEST_SEED_STRIDE).checked_sub(config.seeds as u64 - 1);
    if last_first.is_none_or(|last_first| config.first_seed > last_first) {
        return Err(ExperimentError::InvalidConfig {
            field: "first_seed",
            reason: format!(
                "must be at most {} with {} seeds: seed S tests from test_seed + {TEST_SEED_STRIDE} × S, within u64",
                last_first.unwrap_or(0),
                config.seeds
            ),
        });
    }
    Ok(())
}
