//! Running an experiment: every learning a job on a worker thread with an in-process world of its own, then the
//! tests of its best controllers from seeded random starts.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, PoisonError};

use ga::{Chromosome, Engine, GenerationStats};
use sim::{World, WorldConfig};

use crate::config::{ExperimentConfig, Method};
use crate::error::ExperimentError;
use crate::outcome::{BehaviourOutcome, ExperimentResults, RunEndTally, RunEnds, SeedOutcome};
use crate::plan::{Job, Plan};
use robot_client::app::{TestOptions, TestReport, test_controller};
use robot_client::layers::behaviour::hand_written_consequents;
use robot_client::layers::behaviour::{Behaviours, LearnedBehaviour};
use robot_client::learning::{
    Evaluation, FitnessMemory, Learner, LearningConfig, LearningState, StopFlag,
};
use robot_client::link::{LocalLink, WorldLink};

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
/// use experiment::{ExperimentConfig, Method, run_experiment};
/// use robot_client::{LearnedBehaviour, LearningConfig, Schedule};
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
) -> Result<ExperimentResults, ExperimentError> {
    let plan = Plan::new(config)?;
    let never = StopFlag::default();
    let outcomes = run_jobs(
        plan.jobs(),
        config.thread_count(plan.jobs().len()),
        &never,
        |job| run_learning(job, &never),
        on_done,
    )?;
    Ok(ExperimentResults {
        config: config.clone(),
        outcomes,
    })
}

/// Runs `work` on every job on `threads` worker threads, telling `on_done` about each finished one (with the
/// number done so far and the total, from the worker threads, in no particular order); returns the results in
/// the jobs' order. No job is started once `stop` is requested (`work` stops those running itself).
///
/// # Errors
///
/// [`ExperimentError::Stopped`] when `stop` left jobs undone, else the first error of a job (the jobs not yet
/// started are then skipped), or [`ExperimentError::Incomplete`].
pub(crate) fn run_jobs<J: Sync, T: Send>(
    jobs: &[J],
    threads: usize,
    stop: &StopFlag,
    work: impl Fn(&J) -> Result<T, ExperimentError> + Sync,
    on_done: &(dyn Fn(&T, usize, usize) + Sync),
) -> Result<Vec<T>, ExperimentError> {
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    let slots: Mutex<Vec<Option<Result<T, ExperimentError>>>> =
        Mutex::new((0..jobs.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..threads.max(1) {
            scope.spawn(|| {
                loop {
                    let index = next.fetch_add(1, Ordering::Relaxed);
                    if index >= jobs.len() || failed.load(Ordering::Relaxed) || stop.is_requested()
                    {
                        break;
                    }
                    let result = work(&jobs[index]);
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
    // A worker's panic was propagated by the scope above, so the slots cannot be poisoned here.
    let mut slots = slots.into_inner().unwrap_or_else(PoisonError::into_inner);
    // A job's own error first: a stop must not pass it off as "the same command continues".
    let failed_itself = slots.iter().position(
        |slot| matches!(slot, Some(Err(error)) if !matches!(error, ExperimentError::Stopped)),
    );
    if let Some(Err(error)) = failed_itself.and_then(|index| slots[index].take()) {
        return Err(error);
    }
    if stop.is_requested() && slots.iter().any(|slot| !matches!(slot, Some(Ok(_)))) {
        return Err(ExperimentError::Stopped);
    }
    let mut outcomes = Vec::with_capacity(jobs.len());
    for slot in slots {
        match slot {
            Some(Ok(outcome)) => outcomes.push(outcome),
            Some(Err(error)) => return Err(error),
            // Skipped after another job's error, which this loop returns.
            None => {}
        }
    }
    if outcomes.len() < jobs.len() {
        return Err(ExperimentError::Incomplete {
            missing: jobs.len() - outcomes.len(),
        });
    }
    Ok(outcomes)
}

/// One job: its learning and the tests of its best controllers, from nothing but the job's own description. The
/// learning stops at its next run once `stop` is requested.
///
/// # Errors
///
/// [`ExperimentError::Stopped`] for a learning `stop` cut short (it keeps nothing), or the learning's or a test's
/// error.
pub(crate) fn run_learning(job: &Job, stop: &StopFlag) -> Result<SeedOutcome, ExperimentError> {
    let learning = &job.learning;
    let schedule = learning.schedule;
    let seed = learning.seed;
    let behaviours = learning.validate()?;
    let mut state = LearningState::new(learning, &behaviours)?;
    if job.method == Method::HandWritten {
        for behaviour in schedule.learned() {
            let genes = hand_written_consequents(&behaviours, behaviour)?;
            let population = vec![Chromosome::new(genes); learning.ga.population_size];
            *state.engine_slot(behaviour) = Some(Engine::with_population(
                learning.ga,
                behaviours.singleton_count(),
                population,
                seed,
            )?);
        }
    }
    let link = LocalLink::new(
        World::new(job.world.clone(), seed)?,
        schedule.needs_placement(),
    );
    let mut learner = Learner::new(
        learning.clone(),
        Some(state),
        link.clone(),
        link,
        RunEndTally::default(),
        None,
    )?
    .stop_when(stop.clone());
    let summary = learner.run()?;
    if !summary.finished {
        return Err(ExperimentError::Stopped);
    }
    let learned = Learned {
        job,
        behaviours: &behaviours,
    };
    let mut outcomes = Vec::new();
    for behaviour in schedule.learned() {
        if let Some(engine) = learner.state().engine(behaviour) {
            let run_ends = learner.observer().0[behaviour];
            let memory = &learner.state().fitness_memory[behaviour];
            outcomes.push(learned.outcome(behaviour, engine, memory, run_ends)?);
        }
    }
    Ok(SeedOutcome {
        condition: job.condition,
        method: job.method,
        seed,
        behaviours: outcomes,
        runs_scored: summary.runs_scored,
        simulated_time_s: summary.simulated_time_s,
        time: summary.time,
    })
}

/// What a finished learning's behaviours are tested with.
struct Learned<'a> {
    job: &'a Job,
    behaviours: &'a Behaviours,
}

impl Learned<'_> {
    /// The outcome of `behaviour`'s learning: its tested controller (the best, or the one validation chose) and
    /// its tests from the experiment's starts.
    fn outcome(
        &self,
        behaviour: LearnedBehaviour,
        engine: &Engine,
        memory: &FitnessMemory,
        run_ends: RunEnds,
    ) -> Result<BehaviourOutcome, ExperimentError> {
        let job = self.job;
        let best = engine
            .best_ever()
            .ok_or(ExperimentError::NoGeneration { behaviour })?;
        let (tested, validation_mean_fitness) = if job.validation_starts == 0 {
            (tested_chromosome(&job.learning, best, memory), None)
        } else {
            let (chromosome, mean) = validate(job, self.behaviours, behaviour, engine.history())?;
            (chromosome, Some(mean))
        };
        let controller = self.behaviours.controller(behaviour, tested.genes())?;
        let test = run_from_starts(
            &controller,
            &job.world,
            &job.learning,
            job.test_seed,
            job.test_starts,
        )?;
        Ok(BehaviourOutcome {
            behaviour,
            history: engine.history().to_vec(),
            best_fitness: best.max,
            best_chromosome: tested,
            validation_mean_fitness,
            test_successes: test.successes,
            test_mean_fitness: test.mean_fitness,
            first_test: test.first,
            run_ends,
        })
    }
}

/// The controller a learning hands on without validation starts: the chromosome of its best-scoring run (the
/// paper's rule), or with the noise-robust evaluation the one with the best mean over at least two runs (the
/// luckiest single run otherwise, when no chromosome ran twice).
pub(crate) fn tested_chromosome(
    learning: &LearningConfig,
    best: &GenerationStats,
    memory: &FitnessMemory,
) -> Chromosome {
    match learning.evaluation {
        Evaluation::Paper => best.best_chromosome.clone(),
        Evaluation::MeanOfEvaluations => memory.best(2).map_or_else(
            || best.best_chromosome.clone(),
            |entry| entry.chromosome.clone(),
        ),
    }
}

/// How a controller did from a range of seeded random starts.
pub(crate) struct StartsOutcome {
    /// Starts from which it reached the ball (or the target) within the maximum time.
    pub(crate) successes: usize,
    /// The mean fitness of its runs (0 for a run the monitor could not score).
    pub(crate) mean_fitness: f64,
    /// Its run from the first start.
    pub(crate) first: TestReport,
}

/// Runs `controller` from the `count` random starts seeded `first_seed`, `first_seed + 1`, …, each in a fresh
/// world of that seed, with the learning's targets in turn.
pub(crate) fn run_from_starts(
    controller: &fuzzy::Controller,
    world: &WorldConfig,
    learning: &LearningConfig,
    first_seed: u64,
    count: usize,
) -> Result<StartsOutcome, ExperimentError> {
    let mut successes = 0;
    let mut fitness_sum = 0.0;
    let mut first = None;
    for k in 0..count {
        let seed = first_seed + k as u64;
        let report = test_controller(&TestOptions {
            controller: controller.clone(),
            link: WorldLink::InProcess {
                world: world.clone(),
                seed,
            },
            start: None,
            ball: None,
            target: Some(learning.targets[k % learning.targets.len()]),
            seed,
            config: learning.clone(),
        })?;
        if report.end.reached_goal() {
            successes += 1;
        }
        fitness_sum += report.fitness.map_or(0.0, |f| f.value);
        first.get_or_insert(report);
    }
    Ok(StartsOutcome {
        successes,
        mean_fitness: fitness_sum / count as f64,
        first: first.ok_or_else(|| ExperimentError::InvalidConfig {
            field: "test_starts",
            reason: "must be at least 1".into(),
        })?,
    })
}

/// Chooses the controller to test: of the best individuals of the generations in `history` (each distinct one
/// once), the one with the best mean fitness from the validation starts, the earliest on a tie; returns it with
/// that mean.
fn validate(
    job: &Job,
    behaviours: &Behaviours,
    behaviour: LearnedBehaviour,
    history: &[GenerationStats],
) -> Result<(Chromosome, f64), ExperimentError> {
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
            &job.world,
            &job.learning,
            job.validation_seed,
            job.validation_starts,
        )?
        .mean_fitness;
        if chosen.as_ref().is_none_or(|(_, best)| mean > *best) {
            chosen = Some((chromosome.clone(), mean));
        }
    }
    chosen.ok_or(ExperimentError::NoGeneration { behaviour })
}
