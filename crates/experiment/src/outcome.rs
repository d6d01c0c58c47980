//! What an experiment gave: per learning, per behaviour, the generations, the tested controllers and how runs
//! ended; and the files written from them.

use std::path::{Path, PathBuf};

use ga::{Chromosome, GenerationStats};
use serde::{Deserialize, Serialize};

use crate::config::{ExperimentConfig, Method};
use crate::error::ExperimentError;
use crate::figures;
use robot_client::app::TestReport;
use robot_client::layers::behaviour::{LearnedBehaviour, PerBehaviour, RunEnd};
use robot_client::learning::{LearningObserver, RunRecord, TimeBudget};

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
pub(crate) struct RunEndTally(pub(crate) PerBehaviour<RunEnds>);

impl LearningObserver for RunEndTally {
    fn on_run(&mut self, record: &RunRecord) {
        let ends = &mut self.0[record.behaviour];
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
    /// Where that time went: by behaviour, inside scored runs, and the searches for the ball.
    #[serde(default)]
    pub time: TimeBudget,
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

impl ExperimentResults {
    /// Writes `results.md`, `generations.csv`, `seeds.csv` and the figures (`figures/fitness_<condition>_<behaviour>.png`,
    /// `figures/trajectory_<condition>_<behaviour>.png`) into `dir` (created if missing); returns the files
    /// written.
    ///
    /// # Errors
    ///
    /// [`ExperimentError::Io`] when a file cannot be written, [`ExperimentError::Figure`] when a figure cannot be
    /// drawn.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, ExperimentError> {
        self.write_with_notice(dir, None)
    }

    /// [`ExperimentResults::write`], with `notice` (a partial plan's warning) opening `results.md`.
    pub(crate) fn write_with_notice(
        &self,
        dir: &Path,
        notice: Option<&str>,
    ) -> Result<Vec<PathBuf>, ExperimentError> {
        std::fs::create_dir_all(dir).map_err(|error| ExperimentError::io(dir, error))?;
        let mut written = Vec::new();
        let markdown = match notice {
            Some(notice) => format!("{notice}\n\n{}", self.results_markdown()),
            None => self.results_markdown(),
        };
        for (name, text) in [
            ("results.md", markdown),
            ("generations.csv", self.generations_csv()),
            ("seeds.csv", self.seeds_csv()),
        ] {
            let path = dir.join(name);
            std::fs::write(&path, text).map_err(|error| ExperimentError::io(&path, error))?;
            written.push(path);
        }
        written.extend(figures::write_figures(self, &dir.join("figures"))?);
        Ok(written)
    }

    /// The outcomes of one condition, behaviour and method, by seed.
    pub(crate) fn cell(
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
