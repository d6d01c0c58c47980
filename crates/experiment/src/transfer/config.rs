//! What the transfer experiment runs: a simulation learning per seed in the nominal world (its runs cost no robot
//! time), then on-line learnings at the paper's budget in a target world that stands for the real robot, from
//! scratch and seeded from the simulation, and the tests of every controller there.

use serde::{Deserialize, Serialize};
use sim::WorldConfig;

use crate::config::{Method, check_seeds, check_test_starts, thread_count};
use crate::error::ExperimentError;
use robot_client::learning::{EpisodeStarts, Evaluation, LearningConfig, Schedule};

/// One way of getting a controller for the target world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TransferCondition {
    /// The simulation's controller as it is, no on-line run.
    Simulation,
    /// The paper's GA on-line from random chromosomes.
    Scratch,
    /// The same with the noise-robust evaluation (the mean of every run of a chromosome).
    ScratchRobust,
    /// Random search on-line (every individual a fresh random chromosome), the baseline of learning from scratch.
    RandomSearch,
    /// The paper's GA on-line from the simulation's last population.
    Transfer,
    /// The same with the noise-robust evaluation.
    TransferRobust,
}

impl TransferCondition {
    /// Every condition, in the order the tables list them.
    pub const ALL: [TransferCondition; 6] = [
        TransferCondition::Simulation,
        TransferCondition::Scratch,
        TransferCondition::ScratchRobust,
        TransferCondition::RandomSearch,
        TransferCondition::Transfer,
        TransferCondition::TransferRobust,
    ];

    /// The name in files (`simulation`, `scratch`, `scratch_robust`, `random_search`, `transfer`,
    /// `transfer_robust`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            TransferCondition::Simulation => "simulation",
            TransferCondition::Scratch => "scratch",
            TransferCondition::ScratchRobust => "scratch_robust",
            TransferCondition::RandomSearch => "random_search",
            TransferCondition::Transfer => "transfer",
            TransferCondition::TransferRobust => "transfer_robust",
        }
    }

    /// The name in tables and figures.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            TransferCondition::Simulation => "simulation controller, unrefined",
            TransferCondition::Scratch => "from scratch, paper's GA",
            TransferCondition::ScratchRobust => "from scratch, noise-robust",
            TransferCondition::RandomSearch => "from scratch, random search",
            TransferCondition::Transfer => "transfer + paper's GA",
            TransferCondition::TransferRobust => "transfer + noise-robust",
        }
    }

    /// Whether the condition learns on-line (all but [`TransferCondition::Simulation`]).
    #[must_use]
    pub fn learns_online(self) -> bool {
        self != TransferCondition::Simulation
    }

    /// Whether the on-line learning starts from the simulation's population.
    #[must_use]
    pub fn seeded(self) -> bool {
        matches!(
            self,
            TransferCondition::Transfer | TransferCondition::TransferRobust
        )
    }

    /// The on-line learning's evaluation.
    #[must_use]
    pub fn evaluation(self) -> Evaluation {
        match self {
            TransferCondition::ScratchRobust | TransferCondition::TransferRobust => {
                Evaluation::MeanOfEvaluations
            }
            _ => Evaluation::Paper,
        }
    }

    /// The GA method the on-line learning runs.
    #[must_use]
    pub fn method(self) -> Method {
        match self {
            TransferCondition::RandomSearch => Method::RandomSearch,
            _ => Method::Ga,
        }
    }
}

impl std::str::FromStr for TransferCondition {
    type Err = String;

    fn from_str(text: &str) -> Result<TransferCondition, String> {
        TransferCondition::ALL
            .into_iter()
            .find(|condition| condition.name() == text.replace('-', "_"))
            .ok_or_else(|| {
                format!(
                    "unknown condition `{text}` (expected simulation, scratch, scratch_robust, random_search, \
                     transfer or transfer_robust)"
                )
            })
    }
}

/// Everything the transfer experiment does.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransferConfig {
    /// Seeds; seed `first_seed + i` seeds the `i`th simulation learning and its world; the on-line learnings
    /// seeded from it (and their worlds) are seeded [`online_seed`](super::online_seed)`(first_seed + i)`.
    pub seeds: usize,
    /// The first seed.
    pub first_seed: u64,
    /// The simulation learning (its `seed` is replaced per seed).
    pub simulation: LearningConfig,
    /// The simulation's world.
    pub simulation_world: WorldConfig,
    /// The on-line learning in the target world (its `seed`, `ga`, `evaluation` and `seed_population` are set
    /// per condition).
    pub online: LearningConfig,
    /// The world that stands for the real robot.
    pub target_world: WorldConfig,
    /// The conditions compared.
    pub conditions: Vec<TransferCondition>,
    /// The mutation probability of the noise-robust conditions' GA (`None`: the on-line GA's, the paper's).
    pub robust_mutation: Option<f64>,
    /// Random test starts per controller, in the target world (and the simulation's controller also in the
    /// simulation's world).
    pub test_starts: usize,
    /// The test starts' seeds are `test_seed + k`.
    pub test_seed: u64,
    /// Worker threads; 0 uses `std::thread::available_parallelism`.
    pub threads: usize,
}

impl TransferConfig {
    /// The defaults with `target_world`: the simulation learning of docs/results.md's larger budget (episodic, 10 runs
    /// per individual from shared starts, 150 generations, p_m 0.05: 15 000 runs per behaviour), the paper's
    /// on-line learning (alternating, 30 generations of 10, one run each: 300 runs per behaviour), every
    /// condition, 10 seeds, 100 test starts.
    #[must_use]
    pub fn new(target_world: WorldConfig) -> TransferConfig {
        let paper = LearningConfig::default();
        TransferConfig {
            seeds: 10,
            first_seed: 1,
            simulation: LearningConfig {
                schedule: Schedule::Episodic { behaviour: None },
                episode_starts: EpisodeStarts::Shared,
                runs_per_individual: 10,
                generations: 150,
                ga: ga::GaConfig {
                    mutation_probability: 0.05,
                    ..paper.ga
                },
                ..paper.clone()
            },
            simulation_world: WorldConfig::default(),
            online: paper,
            target_world,
            conditions: TransferCondition::ALL.to_vec(),
            robust_mutation: None,
            test_starts: 100,
            test_seed: 1_000_000,
            threads: 0,
        }
    }

    /// The on-line runs per behaviour and learning.
    #[must_use]
    pub fn online_runs(&self) -> usize {
        self.online.generations * self.online.ga.population_size * self.online.runs_per_individual
    }

    /// The simulation's runs per behaviour and learning.
    #[must_use]
    pub fn simulation_runs(&self) -> usize {
        self.simulation.generations
            * self.simulation.ga.population_size
            * self.simulation.runs_per_individual
    }

    /// Checks the settings.
    ///
    /// # Errors
    ///
    /// [`ExperimentError::InvalidConfig`] for no seeds, no conditions, no test starts, a seed range that
    /// overflows, populations of different sizes (the simulation's seeds the on-line one), or a learning that
    /// learns only one behaviour; any error of the learnings' or the worlds' validation.
    pub fn validate(&self) -> Result<(), ExperimentError> {
        let invalid = |field: &'static str, reason: &str| {
            Err(ExperimentError::InvalidConfig {
                field,
                reason: reason.into(),
            })
        };
        check_seeds(self.seeds, self.first_seed)?;
        if self.conditions.is_empty() {
            return invalid("conditions", "must name at least one condition");
        }
        check_test_starts(self.test_starts, self.test_seed)?;
        if self.simulation.ga.population_size != self.online.ga.population_size {
            return invalid(
                "population",
                "the simulation's and the on-line learning's populations must be the same size",
            );
        }
        if self.simulation.schedule.learned().len() != 2
            || self.online.schedule.learned().len() != 2
        {
            return invalid("schedule", "both learnings must learn both behaviours");
        }
        if let Some(p) = self.robust_mutation
            && !(0.0..=1.0).contains(&p)
        {
            return invalid("robust_mutation", "must be a probability in [0, 1]");
        }
        self.simulation.validate()?;
        self.online.validate()?;
        self.simulation_world.validate()?;
        self.target_world.validate()?;
        Ok(())
    }

    /// Worker threads for `jobs` jobs.
    pub(crate) fn thread_count(&self, jobs: usize) -> usize {
        thread_count(self.threads, jobs)
    }
}
