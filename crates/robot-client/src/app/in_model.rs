//! Learning in the fitted model: runs there cost no robot time, so a controller is scored from many starts at once,
//! and the consequents are chosen by a per-rule coordinate search with common random numbers.
//!
//! Every candidate is run from the same seeded starts (the robot's and the ball's placement, and the world's noise
//! stream), so two candidates differ by what they do, not by the luck of their starts; a rule's consequent is
//! changed only when all six have been tried on those starts and another did better. A candidate is dropped as soon
//! as it has failed more starts than the incumbent failed in all (it can no longer beat it), so most of the
//! hopeless candidates cost a few runs, not all of them; the outcome is the same as without the cut.

use fuzzy::Controller;
use sim::{World, WorldConfig};

use super::TestOptions;
use super::test::run_test;
use crate::calibration::{ModelScore, ModelSearch, SearchOutcome};
use crate::error::ClientError;
use crate::layers::behaviour::{Behaviours, LearnedBehaviour, RunEnd};
use crate::learning::LearningConfig;
use crate::link::{LocalLink, WorldLink};

/// Starts are run in chunks of this many (split over the threads), and a candidate is cut between chunks: the runs
/// a search takes do not depend on the threads.
const CHUNK: usize = 8;

/// Where a model's runs happen: the world, the thresholds, the behaviour and its rule base, and the starts.
#[derive(Debug, Clone, Copy)]
pub struct ModelRuns<'a> {
    /// The world the runs happen in (the fitted model's).
    pub world: &'a WorldConfig,
    /// The thresholds, maximum run time, search heuristic and targets.
    pub config: &'a LearningConfig,
    /// The rule bases.
    pub behaviours: &'a Behaviours,
    /// The behaviour run.
    pub behaviour: LearnedBehaviour,
    /// How many starts, the first seed and the threads.
    pub search: &'a ModelSearch,
}

impl ModelRuns<'_> {
    /// Scores `genes` from every start.
    ///
    /// # Errors
    ///
    /// An invalid chromosome for the behaviour, or an error of a run in the world.
    pub fn score(&self, genes: &[usize]) -> Result<ModelScore, ClientError> {
        Ok(self.score_within(genes, usize::MAX)?.0)
    }

    /// Scores `genes`, stopping after the chunk in which it failed more than `max_failures` starts; gives the score
    /// (of every start, or of those run) and whether it was cut.
    fn score_within(
        &self,
        genes: &[usize],
        max_failures: usize,
    ) -> Result<(ModelScore, bool), ClientError> {
        let controller = self.behaviours.controller(self.behaviour, genes)?;
        let starts = self.search.starts;
        let threads = self.search.threads.clamp(1, CHUNK);
        let mut score = ModelScore::default();
        for chunk in (0..starts).step_by(CHUNK) {
            let end = (chunk + CHUNK).min(starts);
            let mut results: Vec<Option<(bool, f64)>> = vec![None; end - chunk];
            std::thread::scope(|scope| {
                let handles: Vec<_> = (0..threads)
                    .map(|t| {
                        let controller = &controller;
                        scope.spawn(move || -> Result<Vec<(usize, bool, f64)>, ClientError> {
                            (chunk + t..end)
                                .step_by(threads)
                                .map(|k| {
                                    let (reached, fitness) = self.run_once(controller, k)?;
                                    Ok((k, reached, fitness))
                                })
                                .collect()
                        })
                    })
                    .collect();
                for handle in handles {
                    let done = handle.join().map_err(|_| {
                        ClientError::Protocol("a model run's thread panicked".into())
                    })??;
                    for (k, reached, fitness) in done {
                        results[k - chunk] = Some((reached, fitness));
                    }
                }
                Ok::<(), ClientError>(())
            })?;
            // Summed in start order, so the score is the same whatever the threads.
            for (reached, fitness) in results.into_iter().flatten() {
                score.successes += usize::from(reached);
                score.fitness_sum += fitness;
                score.runs += 1;
            }
            if score.runs - score.successes > max_failures && end < starts {
                return Ok((score, true));
            }
        }
        Ok((score, false))
    }

    /// One run of `controller` from start `k` (position-reaching's target the `k`-th of the configuration's, in
    /// turn).
    fn run_once(&self, controller: &Controller, k: usize) -> Result<(bool, f64), ClientError> {
        let seed = self.search.first_seed + k as u64;
        let options = TestOptions {
            controller: controller.clone(),
            link: WorldLink::InProcess {
                world: WorldConfig::default(),
                seed,
            },
            start: None,
            ball: None,
            target: Some(self.config.targets[k % self.config.targets.len()]),
            seed,
            config: self.config.clone(),
        };
        let link = LocalLink::new(World::new(self.world.clone(), seed)?, true);
        let (mut body, mut monitor) = (link.clone(), link);
        let report = run_test(&options, &mut body, &mut monitor)?;
        let reached = matches!(report.end, RunEnd::BallReached | RunEnd::TargetReached);
        Ok((reached, report.fitness.map_or(0.0, |f| f.value)))
    }

    /// Searches the consequents from `initial`, one rule at a time: every other consequent of the rule is scored
    /// from the same starts and the best kept if it beats the current one; sweeps over the rules until one changes
    /// nothing or `max_sweeps` are done.
    ///
    /// # Errors
    ///
    /// As [`ModelRuns::score`].
    pub fn search(&self, initial: &[usize]) -> Result<SearchOutcome, ClientError> {
        let alleles = self.behaviours.template(self.behaviour).singletons().len();
        let mut genes = initial.to_vec();
        let initial_score = self.score(&genes)?;
        let mut best = initial_score;
        let mut runs = initial_score.runs as u64;
        let mut sweeps = 0;
        while sweeps < self.search.max_sweeps {
            sweeps += 1;
            let mut changed = false;
            for rule in 0..genes.len() {
                let current = genes[rule];
                let mut best_allele = current;
                for allele in (0..alleles).filter(|&a| a != current) {
                    genes[rule] = allele;
                    let (candidate, cut) = self.score_within(&genes, best.runs - best.successes)?;
                    runs += candidate.runs as u64;
                    if !cut && candidate.beats(&best) {
                        best = candidate;
                        best_allele = allele;
                    }
                }
                genes[rule] = best_allele;
                changed |= best_allele != current;
            }
            if !changed {
                break;
            }
        }
        Ok(SearchOutcome {
            genes,
            score: best,
            initial_score,
            sweeps,
            runs,
        })
    }
}

/// The calibrated learning's search in its model: [`ModelRuns::search`] over the learning's thresholds and rule
/// bases.
#[derive(Debug, Clone)]
pub struct InModel {
    /// The thresholds, maximum run time, search heuristic and targets of the runs.
    pub config: LearningConfig,
    /// The rule bases.
    pub behaviours: Behaviours,
}

impl InModel {
    /// The search in the model for a learning under `config`.
    ///
    /// # Errors
    ///
    /// As [`LearningConfig::validate`].
    pub fn for_learning(config: &LearningConfig) -> Result<InModel, ClientError> {
        Ok(InModel {
            behaviours: config.validate()?,
            config: config.clone(),
        })
    }
}

impl crate::calibration::ModelLearning for InModel {
    fn learn(
        &mut self,
        world: &WorldConfig,
        behaviour: LearnedBehaviour,
        deployed: &[usize],
        search: &ModelSearch,
    ) -> Result<SearchOutcome, ClientError> {
        ModelRuns {
            world,
            config: &self.config,
            behaviours: &self.behaviours,
            behaviour,
            search,
        }
        .search(deployed)
    }
}
