//! The settings and outcomes of learning in a fitted model, as plain data, and what the learner asks of such a
//! learning ([`ModelLearning`]); the runs themselves are `app`'s (`ModelRuns`).

use serde::{Deserialize, Serialize};
use sim::WorldConfig;

use crate::error::ClientError;
use crate::layers::behaviour::LearnedBehaviour;

/// How a controller did from a set of starts in a world: the runs that reached their goal, then the paper's
/// fitness summed over all of them. A higher score has more successes, or as many with a higher fitness.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ModelScore {
    /// The runs that reached the ball (or the target) within the maximum time.
    pub successes: usize,
    /// The sum of the runs' fitness values.
    pub fitness_sum: f64,
    /// The runs.
    pub runs: usize,
}

impl ModelScore {
    /// The share of runs that reached their goal.
    #[must_use]
    pub fn success_rate(&self) -> f64 {
        if self.runs == 0 {
            0.0
        } else {
            self.successes as f64 / self.runs as f64
        }
    }

    /// The mean fitness of the runs.
    #[must_use]
    pub fn mean_fitness(&self) -> f64 {
        if self.runs == 0 {
            0.0
        } else {
            self.fitness_sum / self.runs as f64
        }
    }

    /// Counts one more run: whether it reached its goal, and its fitness.
    pub fn add(&mut self, reached: bool, fitness: f64) {
        self.successes += usize::from(reached);
        self.fitness_sum += fitness;
        self.runs += 1;
    }

    /// Whether this score is better than `other`'s: more successes, or as many and a higher fitness.
    #[must_use]
    pub fn beats(&self, other: &ModelScore) -> bool {
        (self.successes, self.fitness_sum) > (other.successes, other.fitness_sum)
    }
}

/// The settings of a search in the model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ModelSearch {
    /// The starts every candidate is run from.
    pub starts: usize,
    /// The seed of the first start (start `k` has seed `first_seed + k`).
    pub first_seed: u64,
    /// The most sweeps over the rules; a sweep that changes nothing ends the search sooner.
    pub max_sweeps: usize,
    /// Worker threads (the result does not depend on them).
    pub threads: usize,
}

impl Default for ModelSearch {
    fn default() -> Self {
        ModelSearch {
            starts: 60,
            first_seed: 5_000_000,
            max_sweeps: 3,
            threads: 2,
        }
    }
}

/// What a search in the model found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SearchOutcome {
    /// The best consequents found.
    pub genes: Vec<usize>,
    /// Their score from the search's starts.
    pub score: ModelScore,
    /// The starting consequents' score from the same starts.
    pub initial_score: ModelScore,
    /// The sweeps done.
    pub sweeps: usize,
    /// The runs in the model it took.
    pub runs: u64,
}

/// What the calibrated learning asks of a learning in its fitted model: better consequents for `behaviour` than
/// `deployed`, found in `world` (the robot's own simulator with the fitted motion model), with `search`'s settings.
pub trait ModelLearning: std::fmt::Debug + Send {
    /// Searches from `deployed`; gives what it found (the same genes when nothing beat them) and their scores.
    ///
    /// # Errors
    ///
    /// An error of a run in the model.
    fn learn(
        &mut self,
        world: &WorldConfig,
        behaviour: LearnedBehaviour,
        deployed: &[usize],
        search: &ModelSearch,
    ) -> Result<SearchOutcome, ClientError>;

    /// Scores `genes` of `behaviour` in `world` from `search`'s starts (its sweeps unused).
    ///
    /// # Errors
    ///
    /// An error of a run in the model.
    fn score(
        &mut self,
        world: &WorldConfig,
        behaviour: LearnedBehaviour,
        genes: &[usize],
        search: &ModelSearch,
    ) -> Result<ModelScore, ClientError>;
}
