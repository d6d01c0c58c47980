//! Running the transfer experiment: the simulation learnings first (one per seed), then every on-line learning in
//! the target world, each a job on a worker thread with an in-process world of its own, and the tests of every
//! controller from the same seeded starts.

use std::path::{Path, PathBuf};

use ga::{Chromosome, GenerationStats};
use serde::{Deserialize, Serialize};
use sim::{World, WorldConfig};

use super::config::{TransferCondition, TransferConfig};
use super::progress::{Keeper, TransferProgress};
use crate::error::ExperimentError;
use crate::run::{run_from_starts, run_jobs, tested_chromosome};
use robot_client::layers::behaviour::hand_written_consequents;
use robot_client::layers::behaviour::{Behaviours, LearnedBehaviour, PerBehaviour};
use robot_client::learning::{
    Evaluation, Learner, LearningConfig, LearningState, LearningSummary, NoopObserver, SeedKind,
    SeedPopulation, SeedSource, StopFlag,
};
use robot_client::link::LocalLink;

/// How a controller did from the test starts of one world.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tested {
    /// Starts from which it reached the ball (or the target) within the maximum time.
    pub successes: usize,
    /// The mean fitness of its test runs.
    pub mean_fitness: f64,
}

/// One behaviour of one seed's simulation learning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimulationBehaviour {
    /// The behaviour.
    pub behaviour: LearnedBehaviour,
    /// Every generation's statistics.
    pub history: Vec<GenerationStats>,
    /// The controller it hands on: its last generation's best.
    pub controller: Chromosome,
    /// Its population at the end (the generation it would evaluate next), which seeds the transfer.
    pub population: Vec<Chromosome>,
    /// The controller tested in the simulation's world.
    pub in_simulation: Tested,
    /// The controller tested in the target world.
    pub in_target: Tested,
}

/// One seed's simulation learning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimulationOutcome {
    /// The seed.
    pub seed: u64,
    /// Ball-chasing, then position-reaching.
    pub behaviours: Vec<SimulationBehaviour>,
    /// Runs scored (both behaviours).
    pub runs_scored: u64,
    /// Its simulated time, in seconds.
    pub simulated_time_s: f64,
}

impl SimulationOutcome {
    /// The outcome of `behaviour`.
    #[must_use]
    pub fn behaviour(&self, behaviour: LearnedBehaviour) -> Option<&SimulationBehaviour> {
        self.behaviours.iter().find(|b| b.behaviour == behaviour)
    }
}

/// One behaviour of one on-line learning (or of the unrefined simulation controller).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OnlineBehaviour {
    /// The behaviour.
    pub behaviour: LearnedBehaviour,
    /// Every generation's statistics (none for the unrefined simulation controller).
    pub history: Vec<GenerationStats>,
    /// The controller tested.
    pub tested: Chromosome,
    /// Its tests in the target world.
    pub test: Tested,
}

/// One condition for one seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransferOutcome {
    /// The condition.
    pub condition: TransferCondition,
    /// The seed.
    pub seed: u64,
    /// Ball-chasing, then position-reaching.
    pub behaviours: Vec<OnlineBehaviour>,
    /// On-line runs scored (both behaviours; 0 for the unrefined simulation controller).
    pub runs_scored: u64,
    /// The on-line learning's simulated time (robot time), in seconds.
    pub simulated_time_s: f64,
}

impl TransferOutcome {
    /// The outcome of `behaviour`.
    #[must_use]
    pub fn behaviour(&self, behaviour: LearnedBehaviour) -> Option<&OnlineBehaviour> {
        self.behaviours.iter().find(|b| b.behaviour == behaviour)
    }
}

/// The hand-written FLC of one behaviour, tested in both worlds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HandWrittenOutcome {
    /// The behaviour.
    pub behaviour: LearnedBehaviour,
    /// In the simulation's world.
    pub in_simulation: Tested,
    /// In the target world.
    pub in_target: Tested,
}

/// The simulation learnings of a transfer experiment with the settings they were made with, as
/// `simulations.json` keeps them for [`run_transfer_from`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SavedSimulations {
    /// The simulation learning's settings.
    pub simulation: LearningConfig,
    /// Its world.
    pub simulation_world: WorldConfig,
    /// One per seed.
    pub simulations: Vec<SimulationOutcome>,
}

/// Everything the transfer experiment gave.
#[derive(Debug, Clone, PartialEq)]
pub struct TransferResults {
    /// What was run.
    pub config: TransferConfig,
    /// One simulation learning per seed.
    pub simulations: Vec<SimulationOutcome>,
    /// One entry per condition and seed, in the order condition, seed.
    pub outcomes: Vec<TransferOutcome>,
    /// The hand-written FLC of each behaviour.
    pub hand_written: Vec<HandWrittenOutcome>,
}

/// Runs the transfer experiment: every simulation learning, then every on-line learning, on worker threads,
/// telling `on_done` what finished with the number done so far and the total of its stage.
///
/// # Errors
///
/// Any error of [`TransferConfig::validate`], or the first error of a learning or a test.
///
/// # Examples
///
/// A tiny one: one seed, two generations of two in simulation, one on-line generation.
///
/// ```
/// use experiment::transfer::{TransferCondition, TransferConfig, run_transfer};
///
/// let mut config = TransferConfig::new(sim::WorldConfig::default());
/// config.seeds = 1;
/// for learning in [&mut config.simulation, &mut config.online] {
///     learning.ga.population_size = 2;
///     learning.generations = 1;
///     learning.runs_per_individual = 1;
///     learning.max_run_time_s = 3.0;
/// }
/// config.conditions = vec![TransferCondition::Simulation, TransferCondition::Transfer];
/// config.test_starts = 2;
/// let results = run_transfer(&config, &|_, _, _| {}).unwrap();
/// assert_eq!(results.outcomes.len(), 2);
/// assert!(results.results_markdown().contains("transfer + paper's GA"));
/// ```
pub fn run_transfer(
    config: &TransferConfig,
    on_done: &(dyn Fn(&str, usize, usize) + Sync),
) -> Result<TransferResults, ExperimentError> {
    run_transfer_from(config, None, on_done)
}

/// As [`run_transfer`], but with the simulation learnings of an earlier run (its [`SavedSimulations`], e.g. read
/// from its `simulations.json`) instead of learning them again; their controllers are tested again, in both
/// worlds, from this configuration's test starts.
///
/// # Errors
///
/// As [`run_transfer`]; [`ExperimentError::InvalidConfig`] (`simulations`) when the saved learnings are not this
/// configuration's (other settings, other seeds).
pub fn run_transfer_from(
    config: &TransferConfig,
    saved: Option<SavedSimulations>,
    on_done: &(dyn Fn(&str, usize, usize) + Sync),
) -> Result<TransferResults, ExperimentError> {
    run_stages(config, saved, None, &StopFlag::default(), on_done)
}

/// As [`run_transfer_from`], keeping what it finishes in `dir` (its [`PROGRESS_FILE`](super::PROGRESS_FILE),
/// written after each learning) and starting from what `dir` keeps of an earlier run of the same settings that
/// did not finish. Once `stop` is requested no learning starts and those running stop at their next run; they are
/// redone whole by the next run.
///
/// # Errors
///
/// As [`run_transfer_from`]; [`ExperimentError::Stopped`] when `stop` left learnings undone (what was done is
/// kept), [`ExperimentError::InvalidConfig`] (`out`) when `dir` keeps the progress of other settings,
/// [`ExperimentError::Learning`] when the progress cannot be read (too large, or unreadable), and
/// [`ExperimentError::Io`] when it cannot be written.
pub fn run_transfer_kept(
    config: &TransferConfig,
    saved: Option<SavedSimulations>,
    dir: &Path,
    stop: &StopFlag,
    on_done: &(dyn Fn(&str, usize, usize) + Sync),
) -> Result<TransferResults, ExperimentError> {
    let progress = match TransferProgress::read(dir)? {
        Some(progress) if !progress.is_of(config) => {
            return Err(ExperimentError::InvalidConfig {
                field: "out",
                reason: format!(
                    "{} keeps the progress of a transfer experiment of other settings: give a new directory, or \
                     the settings it was started with",
                    dir.display()
                ),
            });
        }
        Some(progress) => progress,
        None => TransferProgress::new(config),
    };
    let keeper = Keeper::new(dir, progress);
    let results = run_stages(config, saved, Some(&keeper), stop, on_done);
    keeper.check()?;
    results
}

/// Runs the transfer experiment's two stages, skipping the learnings `keeper` has kept and keeping those done.
fn run_stages(
    config: &TransferConfig,
    saved: Option<SavedSimulations>,
    keeper: Option<&Keeper<'_>>,
    stop: &StopFlag,
    on_done: &(dyn Fn(&str, usize, usize) + Sync),
) -> Result<TransferResults, ExperimentError> {
    config.validate()?;
    let behaviours = config.online.validate()?;
    let seeds: Vec<u64> = (0..config.seeds)
        .map(|i| config.first_seed + i as u64)
        .collect();
    let kept = keeper.map(Keeper::progress);
    let simulations = match saved {
        None => {
            let done: Vec<SimulationOutcome> = kept
                .as_ref()
                .map(|kept| kept.simulations.clone())
                .unwrap_or_default();
            let todo: Vec<u64> = seeds
                .iter()
                .copied()
                .filter(|seed| done.iter().all(|d| d.seed != *seed))
                .collect();
            let ran = run_jobs(
                &todo,
                config.thread_count(todo.len()),
                stop,
                |&seed| run_simulation(config, seed, stop),
                &|outcome: &SimulationOutcome, finished, total| {
                    if let Some(keeper) = keeper {
                        keeper.keep(|progress| progress.simulations.push(outcome.clone()));
                    }
                    on_done(
                        &format!("the simulation learning of seed {}", outcome.seed),
                        finished,
                        total,
                    );
                },
            )?;
            in_order(&seeds, done.into_iter().chain(ran), |s| s.seed)
        }
        Some(saved) => {
            let saved_seeds: Vec<u64> = saved.simulations.iter().map(|s| s.seed).collect();
            if saved.simulation != config.simulation
                || saved.simulation_world != config.simulation_world
                || saved_seeds != seeds
            {
                return Err(ExperimentError::InvalidConfig {
                    field: "simulations",
                    reason: "the saved simulation learnings were made with other settings or seeds"
                        .into(),
                });
            }
            let mut simulations = saved.simulations;
            // Tested again in both worlds: the test starts, the thresholds and the target world may have changed.
            for simulation in &mut simulations {
                for b in &mut simulation.behaviours {
                    for (world, tested) in [
                        (&config.simulation_world, &mut b.in_simulation),
                        (&config.target_world, &mut b.in_target),
                    ] {
                        *tested = test(config, &behaviours, b.behaviour, &b.controller, world)?;
                    }
                }
            }
            if let Some(keeper) = keeper {
                keeper.keep(|progress| progress.simulations.clone_from(&simulations));
            }
            simulations
        }
    };
    let done: Vec<TransferOutcome> = kept.map(|kept| kept.outcomes).unwrap_or_default();
    let mut jobs = Vec::new();
    let mut order = Vec::new();
    for &condition in &config.conditions {
        for (index, &seed) in seeds.iter().enumerate() {
            order.push((condition, seed));
            if done
                .iter()
                .all(|d| (d.condition, d.seed) != (condition, seed))
            {
                jobs.push((condition, seed, index));
            }
        }
    }
    let ran = run_jobs(
        &jobs,
        config.thread_count(jobs.len()),
        stop,
        |&(condition, seed, index)| {
            run_condition(config, condition, seed, &simulations[index], stop)
        },
        &|outcome: &TransferOutcome, finished, total| {
            if let Some(keeper) = keeper {
                keeper.keep(|progress| progress.outcomes.push(outcome.clone()));
            }
            on_done(
                &format!("{}, seed {}", outcome.condition.label(), outcome.seed),
                finished,
                total,
            );
        },
    )?;
    let outcomes = in_order(&order, done.into_iter().chain(ran), |o| {
        (o.condition, o.seed)
    });
    let mut hand_written = Vec::new();
    for behaviour in LearnedBehaviour::ALL {
        let genes = hand_written_consequents(&behaviours, behaviour)?;
        let chromosome = Chromosome::new(genes);
        hand_written.push(HandWrittenOutcome {
            behaviour,
            in_simulation: test(
                config,
                &behaviours,
                behaviour,
                &chromosome,
                &config.simulation_world,
            )?,
            in_target: test(
                config,
                &behaviours,
                behaviour,
                &chromosome,
                &config.target_world,
            )?,
        });
    }
    Ok(TransferResults {
        config: config.clone(),
        simulations,
        outcomes,
        hand_written,
    })
}

/// Tests `chromosome` of `behaviour` from the experiment's starts in `world`.
fn test(
    config: &TransferConfig,
    behaviours: &Behaviours,
    behaviour: LearnedBehaviour,
    chromosome: &Chromosome,
    world: &WorldConfig,
) -> Result<Tested, ExperimentError> {
    let controller = behaviours.controller(behaviour, chromosome.genes())?;
    let outcome = run_from_starts(
        &controller,
        world,
        &config.online,
        config.test_seed,
        config.test_starts,
    )?;
    Ok(Tested {
        successes: outcome.successes,
        mean_fitness: outcome.mean_fitness,
    })
}

/// `items` in the order of their keys in `order` (each key's first item; a key without one is left out).
fn in_order<K: PartialEq, T>(
    order: &[K],
    items: impl IntoIterator<Item = T>,
    key: impl Fn(&T) -> K,
) -> Vec<T> {
    let mut items: Vec<Option<T>> = items.into_iter().map(Some).collect();
    order
        .iter()
        .filter_map(|wanted| {
            items
                .iter_mut()
                .find(|item| item.as_ref().is_some_and(|item| key(item) == *wanted))
                .and_then(Option::take)
        })
        .collect()
}

/// Runs `learning` to its end over an in-process world of `world` seeded `seed`, or until `stop` is requested
/// ([`ExperimentError::Stopped`]).
fn learn(
    learning: &LearningConfig,
    world: &WorldConfig,
    seed: u64,
    stop: &StopFlag,
) -> Result<(LearningState, LearningSummary), ExperimentError> {
    let link = LocalLink::new(
        World::new(world.clone(), seed)?,
        learning.schedule.needs_placement(),
    );
    let mut learner = Learner::new(
        learning.clone(),
        None,
        link.clone(),
        link,
        NoopObserver,
        None,
    )?
    .stop_when(stop.clone());
    let summary = learner.run()?;
    if !summary.finished {
        return Err(ExperimentError::Stopped);
    }
    Ok((learner.state().clone(), summary))
}

/// The GA of `behaviour` in a finished learning's state.
fn engine(
    state: &LearningState,
    behaviour: LearnedBehaviour,
) -> Result<&ga::Engine, ExperimentError> {
    state
        .engine(behaviour)
        .ok_or(ExperimentError::NoGeneration { behaviour })
}

/// One seed's simulation learning and the tests of its controllers in both worlds.
fn run_simulation(
    config: &TransferConfig,
    seed: u64,
    stop: &StopFlag,
) -> Result<SimulationOutcome, ExperimentError> {
    let learning = LearningConfig {
        seed,
        ..config.simulation.clone()
    };
    let behaviours = learning.validate()?;
    let (state, summary) = learn(&learning, &config.simulation_world, seed, stop)?;
    let mut outcomes = Vec::new();
    for behaviour in LearnedBehaviour::ALL {
        let engine = engine(&state, behaviour)?;
        let last = engine
            .history()
            .last()
            .ok_or(ExperimentError::NoGeneration { behaviour })?;
        let controller = last.best_chromosome.clone();
        outcomes.push(SimulationBehaviour {
            behaviour,
            history: engine.history().to_vec(),
            in_simulation: test(
                config,
                &behaviours,
                behaviour,
                &controller,
                &config.simulation_world,
            )?,
            in_target: test(
                config,
                &behaviours,
                behaviour,
                &controller,
                &config.target_world,
            )?,
            controller,
            population: engine.population().to_vec(),
        });
    }
    Ok(SimulationOutcome {
        seed,
        behaviours: outcomes,
        runs_scored: summary.runs_scored,
        simulated_time_s: summary.simulated_time_s,
    })
}

/// The client's and the world's seed of the on-line learnings of seed `seed`.
#[must_use]
pub fn online_seed(seed: u64) -> u64 {
    seed.wrapping_add(ONLINE_SEED_OFFSET)
}

/// What [`online_seed`] adds.
const ONLINE_SEED_OFFSET: u64 = 10_000;

/// One condition for one seed: the on-line learning in the target world (none for the unrefined simulation
/// controller) and the tests of its controllers there.
fn run_condition(
    config: &TransferConfig,
    condition: TransferCondition,
    seed: u64,
    simulation: &SimulationOutcome,
    stop: &StopFlag,
) -> Result<TransferOutcome, ExperimentError> {
    if !condition.learns_online() {
        let behaviours = simulation
            .behaviours
            .iter()
            .map(|b| OnlineBehaviour {
                behaviour: b.behaviour,
                history: Vec::new(),
                tested: b.controller.clone(),
                test: b.in_target,
            })
            .collect();
        return Ok(TransferOutcome {
            condition,
            seed,
            behaviours,
            runs_scored: 0,
            simulated_time_s: 0.0,
        });
    }
    let seed_population = condition.seeded().then(|| SeedPopulation {
        sources: vec![SeedSource {
            path: PathBuf::from(format!("the simulation learning of seed {seed}")),
            kind: SeedKind::LastPopulation,
            behaviours: LearnedBehaviour::ALL.to_vec(),
        }],
        populations: PerBehaviour::from_fn(|behaviour| {
            simulation
                .behaviour(behaviour)
                .map(|b| b.population.clone())
        }),
    });
    // Not the simulation's seed: its first population would be the simulation's first one.
    let online_seed = online_seed(seed);
    let mut ga = condition.method().ga_config(config.online.ga, 2);
    if let (Evaluation::MeanOfEvaluations, Some(p)) =
        (condition.evaluation(), config.robust_mutation)
    {
        ga.mutation_probability = p;
    }
    let learning = LearningConfig {
        seed: online_seed,
        ga,
        evaluation: condition.evaluation(),
        seed_population,
        ..config.online.clone()
    };
    let behaviours = learning.validate()?;
    let (state, summary) = learn(&learning, &config.target_world, online_seed, stop)?;
    let mut outcomes = Vec::new();
    for behaviour in LearnedBehaviour::ALL {
        let engine = engine(&state, behaviour)?;
        let best = engine
            .best_ever()
            .ok_or(ExperimentError::NoGeneration { behaviour })?;
        let tested = tested_chromosome(&learning, best, &state.fitness_memory[behaviour]);
        outcomes.push(OnlineBehaviour {
            behaviour,
            history: engine.history().to_vec(),
            test: test(
                config,
                &behaviours,
                behaviour,
                &tested,
                &config.target_world,
            )?,
            tested,
        });
    }
    Ok(TransferOutcome {
        condition,
        seed,
        behaviours: outcomes,
        runs_scored: summary.runs_scored,
        simulated_time_s: summary.simulated_time_s,
    })
}
