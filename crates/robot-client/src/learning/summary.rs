//! What a learning ended with, per behaviour: the figures printed at the end and saved as `summary.json`.

use std::fmt;

use ga::Chromosome;
use serde::{Deserialize, Serialize};

use super::{LearningState, TimeBudget};
use crate::layers::behaviour::LearnedBehaviour;

/// The outcome of one learned behaviour.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BehaviourSummary {
    /// The behaviour.
    pub behaviour: LearnedBehaviour,
    /// Generations closed.
    pub generations: usize,
    /// The best fitness of any run (one lucky run, with a noisy fitness), `None` before the first generation closed.
    pub best_fitness: Option<f64>,
    /// The first generation's mean fitness.
    pub first_mean: Option<f64>,
    /// The last generation's mean fitness.
    pub last_mean: Option<f64>,
    /// The last generation's standard deviation.
    pub last_std_dev: Option<f64>,
    /// The last generation's best chromosome.
    pub last_best: Option<Chromosome>,
}

/// The outcome of a learning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearningSummary {
    /// One entry per learned behaviour.
    pub behaviours: Vec<BehaviourSummary>,
    /// Runs scored.
    pub runs_scored: u64,
    /// Runs discarded and run again.
    pub runs_discarded: u64,
    /// Whether every behaviour did its generations (false when stopped early by `--stop-after-runs`).
    pub finished: bool,
    /// The simulated time the learning took, in seconds: each session's world clock counted from its first
    /// period, across reconnections and resumes.
    pub simulated_time_s: f64,
    /// Where the simulated time went: by behaviour, inside scored runs, and the searches for the ball.
    #[serde(default)]
    pub time: TimeBudget,
}

impl LearningSummary {
    /// Summarises a learning state.
    #[must_use]
    pub fn from_state(state: &LearningState, finished: bool, time_ns: u64) -> LearningSummary {
        let behaviours = LearnedBehaviour::ALL
            .into_iter()
            .filter_map(|behaviour| {
                let engine = state.engine(behaviour)?;
                let history = engine.history();
                let last = history.last();
                Some(BehaviourSummary {
                    behaviour,
                    generations: history.len(),
                    best_fitness: engine.best_ever().map(|stats| stats.max),
                    first_mean: history.first().map(|stats| stats.mean),
                    last_mean: last.map(|stats| stats.mean),
                    last_std_dev: last.map(|stats| stats.std_dev),
                    last_best: last.map(|stats| stats.best_chromosome.clone()),
                })
            })
            .collect();
        LearningSummary {
            behaviours,
            runs_scored: state.runs_scored,
            runs_discarded: state.runs_discarded,
            finished,
            simulated_time_s: time_ns as f64 * 1e-9,
            time: state.time,
        }
    }

    /// The summary of one behaviour, if it was learned.
    #[must_use]
    pub fn behaviour(&self, behaviour: LearnedBehaviour) -> Option<&BehaviourSummary> {
        self.behaviours
            .iter()
            .find(|summary| summary.behaviour == behaviour)
    }
}

impl fmt::Display for LearningSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let number = |x: Option<f64>| x.map_or_else(|| "-".to_owned(), |x| format!("{x:.3}"));
        writeln!(
            f,
            "{:<18} {:>11} {:>8} {:>10} {:>9} {:>9}",
            "behaviour", "generations", "best", "first mean", "last mean", "last std"
        )?;
        for b in &self.behaviours {
            writeln!(
                f,
                "{:<18} {:>11} {:>8} {:>10} {:>9} {:>9}",
                b.behaviour.name(),
                b.generations,
                number(b.best_fitness),
                number(b.first_mean),
                number(b.last_mean),
                number(b.last_std_dev)
            )?;
        }
        let time = &self.time;
        writeln!(
            f,
            "{:.1} % of the time in scored runs, {:.1} % ball-searching ({} searches, the longest {:.1} s)",
            100.0 * time.scored_share(),
            100.0 * time.searching_share(),
            time.searches,
            time.longest_search_s()
        )?;
        write!(
            f,
            "{} runs scored, {} discarded and run again, {:.0} s of simulated time{}",
            self.runs_scored,
            self.runs_discarded,
            self.simulated_time_s,
            if self.finished {
                ""
            } else {
                " (stopped before the end)"
            }
        )
    }
}
