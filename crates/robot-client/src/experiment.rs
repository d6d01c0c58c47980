//! The paper's simulated experiments (section 4.3) reproduced over many seeds, with baselines: the learning of
//! ball-chasing and position-reaching by the paper's GA, by the GA with tournament selection, by random search
//! over the consequents and by a hand-written FLC, on the same evaluation budget, the same seeds and the same
//! test starts, under the alternating and the episodic schedule, with the monitor's and the walk's troubles at
//! their defaults and raised (a robustness study).
//!
//! Every learning of one method, condition and seed is a job: a [`Learner`] over the in-process [`LocalLink`] of
//! a world of its own, followed by tests of its best controller from the same seeded random starts
//! ([`test_controller`]). The jobs run on `std::thread::available_parallelism` worker threads. The in-process link
//! is used rather than an embedded server over TCP because it runs the very same learning loop (the robot reaches
//! the world only through its [`Body`](crate::Body) and [`Monitor`](crate::Monitor) traits) about four times
//! faster (no lockstep round trip per control period, see `BENCHMARKS.md`), and needs no port per worker; the TCP
//! path is covered by the end-to-end tests. Each job depends only on its seeds, so the results do not depend on
//! the number of threads or their timing.
//!
//! [`ExperimentResults::write`] writes `results.md` (the table, with a Mann–Whitney U test of the GA against
//! random search), `generations.csv` (per generation, the mean across seeds and its spread), `seeds.csv` (one line
//! per learning) and the figures (`figures/`).

mod figures;
mod hand_written;
mod mann_whitney;
mod report;
#[cfg(test)]
mod tests;

use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use ga::{Chromosome, Engine, GaConfig, GenerationStats, Mutation, Selection};
use serde::{Deserialize, Serialize};
use sim::{World, WorldConfig};

pub use self::hand_written::hand_written_consequents;
pub use self::mann_whitney::MannWhitney;
use crate::{
    Behaviours, ClientError, Connection, LearnedBehaviour, Learner, LearningConfig,
    LearningObserver, LearningState, LocalLink, RunEnd, RunRecord, Schedule, TestOptions,
    TestReport, test_controller,
};

/// A way of choosing the consequents of a learned behaviour's rules.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The paper's GA: roulette selection, one-point crossover, per-gene mutation, one elite (the learning's
    /// [`GaConfig`]).
    Ga,
    /// The same GA with tournament selection instead of roulette.
    GaTournament,
    /// Random search: every individual a uniformly random chromosome (the GA with p_c 0, p_m 1 and no elite, so
    /// no offspring inherits anything); the best ever is kept.
    RandomSearch,
    /// The hand-written FLC ([`hand_written_consequents`]), run as many times as the others are evaluated.
    HandWritten,
}

impl Method {
    /// Every method, in the order the table lists them.
    pub const ALL: [Method; 4] = [
        Method::Ga,
        Method::GaTournament,
        Method::RandomSearch,
        Method::HandWritten,
    ];

    /// The method's name in files and on the command line (`ga`, `ga_tournament`, `random_search`,
    /// `hand_written`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Method::Ga => "ga",
            Method::GaTournament => "ga_tournament",
            Method::RandomSearch => "random_search",
            Method::HandWritten => "hand_written",
        }
    }

    /// The method's name in tables and figures.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Method::Ga => "GA, roulette (paper)",
            Method::GaTournament => "GA, tournament",
            Method::RandomSearch => "random search",
            Method::HandWritten => "hand-written FLC",
        }
    }

    /// The GA settings that make the engine behave as this method, from the learning's `base` settings.
    fn ga_config(self, base: GaConfig, tournament_size: usize) -> GaConfig {
        match self {
            Method::Ga => base,
            Method::GaTournament => GaConfig {
                selection: Selection::Tournament {
                    size: tournament_size,
                },
                ..base
            },
            // Every gene of every offspring redrawn: nothing inherited, whatever the learning's GA options.
            Method::RandomSearch => GaConfig {
                crossover_probability: 0.0,
                mutation_probability: 1.0,
                mutation: Mutation::PerGene,
                elite_count: 0,
                ..base
            },
            Method::HandWritten => GaConfig {
                crossover_probability: 0.0,
                mutation_probability: 0.0,
                ..base
            },
        }
    }
}

impl FromStr for Method {
    type Err = String;

    fn from_str(text: &str) -> Result<Method, String> {
        Method::ALL
            .into_iter()
            .find(|method| method.name() == text.replace('-', "_"))
            .ok_or_else(|| {
                format!(
                    "unknown method `{text}` (expected one of ga, ga_tournament, random_search, hand_written)"
                )
            })
    }
}

/// The paper's real-robot troubles, raised for the robustness study: the overhead camera's noise and missed
/// detections, and the walk's slips.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Disturbance {
    /// The monitor's position noise, std per axis, in mm (default 30; the world's default is 10).
    pub camera_position_std_mm: f64,
    /// The monitor's heading noise, std in degrees (default 6; the world's default is 2).
    pub camera_heading_std_deg: f64,
    /// The probability of a missed detection per object per monitor frame (default 0.15; the world's 0.02).
    pub miss_probability: f64,
    /// The probability of a slip per control period (default 0.10; the world's 0.02).
    pub slip_probability: f64,
}

impl Default for Disturbance {
    fn default() -> Self {
        Disturbance {
            camera_position_std_mm: 30.0,
            camera_heading_std_deg: 6.0,
            miss_probability: 0.15,
            slip_probability: 0.10,
        }
    }
}

impl Disturbance {
    /// `world` with these troubles instead of its own.
    #[must_use]
    pub fn apply(&self, world: &WorldConfig) -> WorldConfig {
        let mut world = world.clone();
        world.camera.position_std_mm = self.camera_position_std_mm;
        world.camera.heading_std = self.camera_heading_std_deg.to_radians();
        world.camera.miss_probability = self.miss_probability;
        world.motion.slip.probability = self.slip_probability;
        world
    }
}

/// One experimental condition: a schedule, with the world's troubles as they are or raised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Condition {
    /// How runs follow one another (the paper's alternating embodied schedule, or episodic random placement).
    pub schedule: Schedule,
    /// Whether the [`Disturbance`] is applied.
    pub disturbed: bool,
}

impl Condition {
    /// The condition's name in files: the schedule (`alternating`, `episodic`, `alone_<behaviour>`, …), with
    /// `_disturbed` appended when the troubles are raised.
    #[must_use]
    pub fn name(&self) -> String {
        let schedule = match self.schedule {
            Schedule::Alternating => "alternating".to_owned(),
            Schedule::Alone { behaviour } => format!("alone_{behaviour}"),
            Schedule::Episodic { behaviour: None } => "episodic".to_owned(),
            Schedule::Episodic {
                behaviour: Some(behaviour),
            } => format!("episodic_{behaviour}"),
        };
        if self.disturbed {
            format!("{schedule}_disturbed")
        } else {
            schedule
        }
    }

    /// The condition in words, for headings and figure titles.
    #[must_use]
    pub fn title(&self) -> String {
        let schedule = match self.schedule {
            Schedule::Alternating => "alternating embodied schedule (paper)".to_owned(),
            Schedule::Alone { behaviour } => format!("{behaviour} alone"),
            Schedule::Episodic { behaviour: None } => "episodic schedule".to_owned(),
            Schedule::Episodic {
                behaviour: Some(behaviour),
            } => format!("episodic schedule, {behaviour} only"),
        };
        if self.disturbed {
            format!("{schedule}, raised noise")
        } else {
            schedule
        }
    }
}

/// Everything the experiment does.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentConfig {
    /// Seeds per method and condition (S); seed `first_seed + i` seeds both the client and the world of the
    /// `i`th learning, the same for every method.
    pub seeds: usize,
    /// The first seed.
    pub first_seed: u64,
    /// The learning's settings (GA, generations, maximum run time, thresholds); its `seed` and `schedule` are
    /// replaced per learning and its `ga` is adapted per [`Method`].
    pub learning: LearningConfig,
    /// The simulated world at its default troubles.
    pub world: WorldConfig,
    /// The schedules compared.
    pub schedules: Vec<Schedule>,
    /// The methods compared.
    pub methods: Vec<Method>,
    /// The robustness study: when given, every schedule runs a second time under this disturbance.
    pub disturbance: Option<Disturbance>,
    /// Random starts each best controller is tested from.
    pub test_starts: usize,
    /// The test starts' seeds are `test_seed + k`, the same for every method and seed.
    pub test_seed: u64,
    /// Random starts that choose the tested controller; 0 tests the learning's best-scoring individual.
    ///
    /// With V > 0 the best individual of every generation is run from the same V validation starts and the one
    /// with the best mean fitness there is tested. This is not the paper's rule: a learning's best score is the
    /// luckiest of many noisy evaluations, and with shared starts a whole generation scores high when its starts
    /// are easy.
    pub validation_starts: usize,
    /// The validation starts' seeds are `validation_seed + k`, apart from the test starts.
    pub validation_seed: u64,
    /// Contestants per tournament for [`Method::GaTournament`].
    pub tournament_size: usize,
    /// Worker threads; 0 uses `std::thread::available_parallelism`.
    pub threads: usize,
}

impl Default for ExperimentConfig {
    /// The paper's setting (population 10, p_c 0.2, p_m 0.1, 30 generations) over 10 seeds, every method, both
    /// schedules, with the robustness study, 100 test starts.
    fn default() -> Self {
        ExperimentConfig {
            seeds: 10,
            first_seed: 1,
            learning: LearningConfig::default(),
            world: WorldConfig::default(),
            schedules: vec![
                Schedule::Alternating,
                Schedule::Episodic { behaviour: None },
            ],
            methods: Method::ALL.to_vec(),
            disturbance: Some(Disturbance::default()),
            test_starts: 100,
            test_seed: 1_000_000,
            validation_starts: 0,
            validation_seed: 2_000_000,
            tournament_size: 2,
            threads: 0,
        }
    }
}

impl ExperimentConfig {
    /// The conditions, in order: each schedule as it is, then (with a disturbance) each schedule disturbed.
    #[must_use]
    pub fn conditions(&self) -> Vec<Condition> {
        let plain = self.schedules.iter().map(|&schedule| Condition {
            schedule,
            disturbed: false,
        });
        let disturbed = self
            .disturbance
            .iter()
            .flat_map(|_| self.schedules.iter())
            .map(|&schedule| Condition {
                schedule,
                disturbed: true,
            });
        plain.chain(disturbed).collect()
    }

    /// The world of `condition`.
    #[must_use]
    pub fn world_of(&self, condition: Condition) -> WorldConfig {
        match (condition.disturbed, &self.disturbance) {
            (true, Some(disturbance)) => disturbance.apply(&self.world),
            _ => self.world.clone(),
        }
    }

    /// Checks the settings.
    ///
    /// # Errors
    ///
    /// [`ClientError::InvalidConfig`] for no seeds, schedules or methods, no test starts, a tournament of 0, a
    /// seed range that overflows, or validation starts that overlap the test starts; any error of
    /// [`LearningConfig::validate`] under each schedule, or of the world's validation, also under the disturbance.
    pub fn validate(&self) -> Result<(), ClientError> {
        let invalid = |field: &'static str, reason: &str| {
            Err(ClientError::InvalidConfig {
                field,
                reason: reason.into(),
            })
        };
        if self.seeds == 0 {
            return invalid("seeds", "must be at least 1");
        }
        if self.first_seed.checked_add(self.seeds as u64).is_none() {
            return invalid("first_seed", "the seed range overflows u64");
        }
        if self.schedules.is_empty() {
            return invalid("schedules", "must name at least one schedule");
        }
        if self.methods.is_empty() {
            return invalid("methods", "must name at least one method");
        }
        if self.test_starts == 0 {
            return invalid("test_starts", "must be at least 1");
        }
        if self
            .test_seed
            .checked_add(self.test_starts as u64)
            .is_none()
        {
            return invalid("test_seed", "the test seed range overflows u64");
        }
        let tests = self.test_seed..self.test_seed + self.test_starts as u64;
        let Some(validation_end) = self
            .validation_seed
            .checked_add(self.validation_starts as u64)
        else {
            return invalid("validation_seed", "the validation seed range overflows u64");
        };
        if self.validation_starts > 0
            && self.validation_seed < tests.end
            && tests.start < validation_end
        {
            return invalid(
                "validation_seed",
                "the validation starts must not overlap the test starts",
            );
        }
        if self.tournament_size == 0 {
            return invalid("tournament_size", "must be at least 1");
        }
        // The learning runs under each schedule in turn (its own `schedule` field is not used), so it is checked
        // under each: shared starts, say, are valid with the episodic schedule only.
        for schedule in &self.schedules {
            LearningConfig {
                schedule: *schedule,
                ..self.learning.clone()
            }
            .validate()?;
        }
        for condition in self.conditions() {
            self.world_of(condition).validate()?;
        }
        Ok(())
    }

    fn thread_count(&self, jobs: usize) -> usize {
        let available = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
        let threads = if self.threads == 0 {
            available
        } else {
            self.threads
        };
        threads.clamp(1, jobs.max(1))
    }
}

/// What one learning gave for one of its learned behaviours.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BehaviourOutcome {
    /// The behaviour.
    pub behaviour: LearnedBehaviour,
    /// Every generation's statistics.
    pub history: Vec<GenerationStats>,
    /// The best fitness of any run of the learning (the best individual kept).
    pub best_fitness: f64,
    /// The controller tested: the chromosome of that run or, with validation starts, the generation best that
    /// did best from them.
    pub best_chromosome: Chromosome,
    /// With validation starts: the tested controller's mean fitness from them.
    pub validation_mean_fitness: Option<f64>,
    /// Test starts from which that controller reached the ball (or the target) within the maximum time.
    pub test_successes: usize,
    /// The mean fitness of its test runs (0 for a run the monitor could not score).
    pub test_mean_fitness: f64,
    /// Its test run from the first test start (for the trajectory figure).
    pub first_test: TestReport,
    /// How the learning's runs ended.
    pub run_ends: RunEnds,
}

/// How the scored runs of a learning ended, counted by reason, with the fitness they scored.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RunEnds {
    /// Runs that reached the ball or the target.
    pub reached: u64,
    /// Runs that used up the maximum time (they score 0: the time factor is 0).
    pub timed_out: u64,
    /// Runs cut short by an obstacle (scored at that moment).
    pub obstacle: u64,
    /// The sum of the fitness of the runs that reached.
    pub reached_fitness: f64,
    /// The sum of the fitness of the runs cut short by an obstacle.
    pub obstacle_fitness: f64,
}

impl RunEnds {
    /// All runs counted.
    #[must_use]
    pub fn total(&self) -> u64 {
        self.reached + self.timed_out + self.obstacle
    }
}

/// Counts how each learned behaviour's scored runs ended.
#[derive(Debug, Default)]
struct RunEndTally([RunEnds; 2]);

impl LearningObserver for RunEndTally {
    fn on_run(&mut self, record: &RunRecord) {
        let ends = &mut self.0[record.behaviour.index()];
        let fitness = record.fitness.value;
        match record.end {
            RunEnd::BallReached | RunEnd::TargetReached => {
                ends.reached += 1;
                ends.reached_fitness += fitness;
            }
            RunEnd::TimedOut => ends.timed_out += 1,
            RunEnd::Obstacle => {
                ends.obstacle += 1;
                ends.obstacle_fitness += fitness;
            }
        }
    }
}

/// One learning: a method, a condition and a seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedOutcome {
    /// The index of the condition in [`ExperimentConfig::conditions`].
    pub condition: usize,
    /// The method.
    pub method: Method,
    /// The client's and the world's seed.
    pub seed: u64,
    /// One entry per learned behaviour, ball-chasing first.
    pub behaviours: Vec<BehaviourOutcome>,
    /// Runs scored.
    pub runs_scored: u64,
    /// The simulated time of the learning, in seconds.
    pub simulated_time_s: f64,
}

impl SeedOutcome {
    /// The outcome of `behaviour`, if it was learned.
    #[must_use]
    pub fn behaviour(&self, behaviour: LearnedBehaviour) -> Option<&BehaviourOutcome> {
        self.behaviours.iter().find(|b| b.behaviour == behaviour)
    }
}

/// Every learning of an experiment, in the order condition, method, seed.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentResults {
    /// What was run.
    pub config: ExperimentConfig,
    /// One entry per learning.
    pub outcomes: Vec<SeedOutcome>,
}

/// Runs every learning of the experiment (and the tests of its best controllers) on worker threads, telling
/// `on_done` about each finished learning with the number done so far and the total (from the worker threads, in
/// no particular order).
///
/// # Errors
///
/// Any error of [`ExperimentConfig::validate`], or the first error of a learning or a test (the remaining
/// learnings are then skipped).
///
/// # Examples
///
/// A tiny experiment: one seed, the hand-written FLC and random search, one generation of two.
///
/// ```
/// use robot_client::{ExperimentConfig, LearnedBehaviour, LearningConfig, Method, Schedule, run_experiment};
///
/// let config = ExperimentConfig {
///     seeds: 1,
///     learning: LearningConfig {
///         generations: 1,
///         ga: ga::GaConfig { population_size: 2, ..ga::GaConfig::default() },
///         max_run_time_s: 3.0,
///         ..LearningConfig::default()
///     },
///     schedules: vec![Schedule::Episodic { behaviour: Some(LearnedBehaviour::PositionReaching) }],
///     methods: vec![Method::HandWritten, Method::RandomSearch],
///     disturbance: None,
///     test_starts: 2,
///     ..ExperimentConfig::default()
/// };
/// let results = run_experiment(&config, &|_, _, _| {}).unwrap();
/// assert_eq!(results.outcomes.len(), 2);
/// assert_eq!(results.outcomes[0].runs_scored, 2);
/// assert!(results.results_markdown().contains("hand-written FLC"));
/// ```
pub fn run_experiment(
    config: &ExperimentConfig,
    on_done: &(dyn Fn(&SeedOutcome, usize, usize) + Sync),
) -> Result<ExperimentResults, ClientError> {
    config.validate()?;
    let conditions = config.conditions();
    let mut jobs = Vec::new();
    for condition in 0..conditions.len() {
        for &method in &config.methods {
            for i in 0..config.seeds {
                jobs.push((condition, method, config.first_seed + i as u64));
            }
        }
    }
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    let slots: Mutex<Vec<Option<Result<SeedOutcome, ClientError>>>> =
        Mutex::new((0..jobs.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..config.thread_count(jobs.len()) {
            scope.spawn(|| {
                loop {
                    let index = next.fetch_add(1, Ordering::Relaxed);
                    if index >= jobs.len() || failed.load(Ordering::Relaxed) {
                        break;
                    }
                    let (condition, method, seed) = jobs[index];
                    let result =
                        run_learning(config, conditions[condition], condition, method, seed);
                    match &result {
                        Ok(outcome) => {
                            let count = done.fetch_add(1, Ordering::Relaxed) + 1;
                            on_done(outcome, count, jobs.len());
                        }
                        Err(_) => failed.store(true, Ordering::Relaxed),
                    }
                    // A poisoned lock only means another worker panicked; its panic is propagated by the scope.
                    if let Ok(mut slots) = slots.lock() {
                        slots[index] = Some(result);
                    }
                }
            });
        }
    });
    let slots = slots
        .into_inner()
        .map_err(|_| ClientError::Protocol("an experiment worker panicked".into()))?;
    let mut outcomes = Vec::with_capacity(jobs.len());
    let mut skipped = false;
    for slot in slots {
        match slot {
            Some(Ok(outcome)) => outcomes.push(outcome),
            Some(Err(error)) => return Err(error),
            None => skipped = true,
        }
    }
    if skipped {
        return Err(ClientError::Protocol(
            "an experiment learning was skipped without an error".into(),
        ));
    }
    Ok(ExperimentResults {
        config: config.clone(),
        outcomes,
    })
}

/// One learning and the tests of its best controllers.
fn run_learning(
    config: &ExperimentConfig,
    condition: Condition,
    condition_index: usize,
    method: Method,
    seed: u64,
) -> Result<SeedOutcome, ClientError> {
    let learning = LearningConfig {
        seed,
        schedule: condition.schedule,
        ga: method.ga_config(config.learning.ga, config.tournament_size),
        ..config.learning.clone()
    };
    let behaviours = learning.validate()?;
    let mut state = LearningState::new(&learning, &behaviours)?;
    if method == Method::HandWritten {
        for behaviour in condition.schedule.learned() {
            let genes = hand_written_consequents(&behaviours, behaviour)?;
            let population = vec![Chromosome::new(genes); learning.ga.population_size];
            let engine = Some(Engine::with_population(
                learning.ga,
                behaviours.singleton_count(),
                population,
                seed,
            )?);
            match behaviour {
                LearnedBehaviour::BallChasing => state.ball_chasing = engine,
                LearnedBehaviour::PositionReaching => state.position_reaching = engine,
            }
        }
    }
    let world = config.world_of(condition);
    let link = LocalLink::new(
        World::new(world.clone(), seed)?,
        condition.schedule.needs_placement(),
    );
    let mut learner = Learner::new(
        learning.clone(),
        Some(state),
        link.clone(),
        link,
        RunEndTally::default(),
        None,
    )?;
    let summary = learner.run()?;
    let mut outcomes = Vec::new();
    for behaviour in condition.schedule.learned() {
        let Some(engine) = learner.state().engine(behaviour) else {
            continue;
        };
        let best = engine
            .best_ever()
            .ok_or_else(|| ClientError::Protocol(format!("{behaviour} closed no generation")))?;
        let (tested, validation_mean_fitness) = if config.validation_starts == 0 {
            (best.best_chromosome.clone(), None)
        } else {
            let (chromosome, mean) = validate(
                config,
                &world,
                &learning,
                &behaviours,
                behaviour,
                engine.history(),
            )?;
            (chromosome, Some(mean))
        };
        let controller = behaviours.controller(behaviour, tested.genes())?;
        let test = run_from_starts(
            &controller,
            &world,
            &learning,
            config.test_seed,
            config.test_starts,
        )?;
        outcomes.push(BehaviourOutcome {
            behaviour,
            history: engine.history().to_vec(),
            best_fitness: best.max,
            best_chromosome: tested,
            validation_mean_fitness,
            test_successes: test.successes,
            test_mean_fitness: test.mean_fitness,
            first_test: test.first,
            run_ends: learner.observer().0[behaviour.index()],
        });
    }
    Ok(SeedOutcome {
        condition: condition_index,
        method,
        seed,
        behaviours: outcomes,
        runs_scored: summary.runs_scored,
        simulated_time_s: summary.simulated_time_s,
    })
}

/// How a controller did from a range of seeded random starts.
struct StartsOutcome {
    /// Starts from which it reached the ball (or the target) within the maximum time.
    successes: usize,
    /// The mean fitness of its runs (0 for a run the monitor could not score).
    mean_fitness: f64,
    /// Its run from the first start.
    first: TestReport,
}

/// Runs `controller` from the `count` random starts seeded `first_seed`, `first_seed + 1`, …, each in a fresh
/// world of that seed, with the learning's targets in turn.
fn run_from_starts(
    controller: &fuzzy::Controller,
    world: &WorldConfig,
    learning: &LearningConfig,
    first_seed: u64,
    count: usize,
) -> Result<StartsOutcome, ClientError> {
    let mut successes = 0;
    let mut fitness_sum = 0.0;
    let mut first = None;
    for k in 0..count {
        let seed = first_seed + k as u64;
        let report = test_controller(&TestOptions {
            controller: controller.clone(),
            connection: Connection::InProcess {
                world: world.clone(),
                seed,
            },
            start: None,
            ball: None,
            target: Some(learning.targets[k % learning.targets.len()]),
            seed,
            config: learning.clone(),
        })?;
        if matches!(report.end, RunEnd::BallReached | RunEnd::TargetReached) {
            successes += 1;
        }
        fitness_sum += report.fitness.map_or(0.0, |f| f.value);
        first.get_or_insert(report);
    }
    Ok(StartsOutcome {
        successes,
        mean_fitness: fitness_sum / count as f64,
        first: first.ok_or_else(|| ClientError::InvalidConfig {
            field: "test_starts",
            reason: "must be at least 1".into(),
        })?,
    })
}

/// Chooses the controller to test: of the best individuals of the generations in `history` (each distinct one
/// once), the one with the best mean fitness from the validation starts, the earliest on a tie; returns it with
/// that mean.
fn validate(
    config: &ExperimentConfig,
    world: &WorldConfig,
    learning: &LearningConfig,
    behaviours: &Behaviours,
    behaviour: LearnedBehaviour,
    history: &[GenerationStats],
) -> Result<(Chromosome, f64), ClientError> {
    let mut candidates: Vec<&Chromosome> = Vec::new();
    for stats in history {
        if !candidates.contains(&&stats.best_chromosome) {
            candidates.push(&stats.best_chromosome);
        }
    }
    let mut chosen: Option<(Chromosome, f64)> = None;
    for chromosome in candidates {
        let controller = behaviours.controller(behaviour, chromosome.genes())?;
        let mean = run_from_starts(
            &controller,
            world,
            learning,
            config.validation_seed,
            config.validation_starts,
        )?
        .mean_fitness;
        if chosen.as_ref().is_none_or(|(_, best)| mean > *best) {
            chosen = Some((chromosome.clone(), mean));
        }
    }
    chosen.ok_or_else(|| ClientError::Protocol(format!("{behaviour} closed no generation")))
}

impl ExperimentResults {
    /// Writes `results.md`, `generations.csv`, `seeds.csv` and the figures (`figures/fitness_<condition>_<behaviour>.png`,
    /// `figures/trajectory_<condition>_<behaviour>.png`) into `dir` (created if missing); returns the files
    /// written.
    ///
    /// # Errors
    ///
    /// [`ClientError::Io`] when a file cannot be written or a figure cannot be drawn.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, ClientError> {
        std::fs::create_dir_all(dir).map_err(|error| ClientError::io(dir, error))?;
        let mut written = Vec::new();
        for (name, text) in [
            ("results.md", self.results_markdown()),
            ("generations.csv", self.generations_csv()),
            ("seeds.csv", self.seeds_csv()),
        ] {
            let path = dir.join(name);
            std::fs::write(&path, text).map_err(|error| ClientError::io(&path, error))?;
            written.push(path);
        }
        written.extend(figures::write_figures(self, &dir.join("figures"))?);
        Ok(written)
    }

    /// The outcomes of one condition, behaviour and method, by seed.
    fn cell(
        &self,
        condition: usize,
        behaviour: LearnedBehaviour,
        method: Method,
    ) -> Vec<(u64, &BehaviourOutcome)> {
        self.outcomes
            .iter()
            .filter(|o| o.condition == condition && o.method == method)
            .filter_map(|o| o.behaviour(behaviour).map(|b| (o.seed, b)))
            .collect()
    }
}
