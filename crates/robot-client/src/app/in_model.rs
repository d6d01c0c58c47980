//! Learning in the fitted model: runs there cost no robot time, so a controller is scored from many starts at once,
//! and the consequents are chosen by a per-rule coordinate search with common random numbers.
//!
//! Every candidate is run from the same seeded starts (the robot's and the ball's placement, and the world's noise
//! stream), so two candidates differ by what they do, not by the luck of their starts; a rule's consequent is
//! changed only when all six have been tried on those starts and another did better. A candidate is dropped as soon
//! as it has failed more starts than the incumbent failed in all (it can no longer beat it), so most of the
//! hopeless candidates cost a few runs, not all of them; the outcome is the same as without the cut.

use std::sync::atomic::{AtomicUsize, Ordering};

use fuzzy::Controller;
use sim::{World, WorldConfig};

use super::TestOptions;
use super::test::run_test;
use crate::calibration::{ModelScore, ModelSearch, SearchOutcome};
use crate::error::ClientError;
use crate::layers::behaviour::{Behaviours, LearnedBehaviour};
use crate::learning::LearningConfig;
use crate::link::{LocalLink, WorldLink, machine_cores, pin_current_thread};

/// Starts are run in chunks of this many (split over the threads), and a candidate is cut between chunks: the runs
/// a search takes do not depend on the threads.
const CHUNK: usize = 8;

/// A crisp output this close (in squared distance) to being as near to a second singleton as to its own counts as
/// possibly changed: the rearranged sums of a changed rule's weight need not round as inference does.
const MARGIN: f64 = 1e-9;

/// Puts worker `t` on a core of its own: a learning over the embedded server pins its thread (and so every thread
/// it spawns) to one core, which would leave the model's runs one core of two.
fn spread_over_cores(t: usize) {
    let cores = machine_cores();
    if !cores.is_empty() {
        pin_current_thread(Some(cores[t % cores.len()]));
    }
}

/// One control period of a recorded run: what each rule weighed and the crisp output's sums.
#[derive(Debug, Clone)]
struct TracedPeriod {
    strengths: Vec<f64>,
    /// The weighted sum of the rules' singleton points.
    sum: Vec<f64>,
    /// The sum of the weights.
    total: f64,
    /// The singleton chosen.
    chosen: usize,
}

/// One start's run: how it went and, period by period, what decided its commands.
#[derive(Debug, Clone)]
struct TracedRun {
    reached: bool,
    fitness: f64,
    periods: Vec<TracedPeriod>,
}

/// A controller's runs from every start.
#[derive(Debug, Clone)]
struct Evaluated {
    genes: Vec<usize>,
    runs: Vec<TracedRun>,
    score: ModelScore,
}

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
        Ok(self.evaluate(genes)?.score)
    }

    /// Runs `genes` from every start, recording each run.
    fn evaluate(&self, genes: &[usize]) -> Result<Evaluated, ClientError> {
        let all: Vec<usize> = (0..self.search.starts).collect();
        let controller = self.behaviours.controller(self.behaviour, genes)?;
        let (runs, _) = self.run_starts(&controller, &all, 0, usize::MAX)?;
        let mut score = ModelScore::default();
        let mut traced = Vec::with_capacity(runs.len());
        for (_, run) in runs {
            score.add(run.reached, run.fitness);
            traced.push(run);
        }
        Ok(Evaluated {
            genes: genes.to_vec(),
            runs: traced,
            score,
        })
    }

    /// Runs `controller` from `starts`, in chunks, until done or, after a chunk, `failures` earlier failures plus
    /// its own exceed `max_failures`; gives the runs done, in start order, and whether it was cut.
    fn run_starts(
        &self,
        controller: &Controller,
        starts: &[usize],
        failures: usize,
        max_failures: usize,
    ) -> Result<(Vec<(usize, TracedRun)>, bool), ClientError> {
        let threads = self.search.threads.clamp(1, CHUNK);
        let mut done: Vec<(usize, TracedRun)> = Vec::with_capacity(starts.len());
        let mut failed = failures;
        for (c, chunk) in starts.chunks(CHUNK).enumerate() {
            let mut results: Vec<Option<TracedRun>> = vec![None; chunk.len()];
            // Each thread takes the chunk's next start when it is free: runs differ in length tenfold (a goal
            // reached in 2 s, a timeout at 30 s), so a fixed share would leave a core idle.
            let next = AtomicUsize::new(0);
            let workers = threads.min(chunk.len());
            std::thread::scope(|scope| {
                let handles: Vec<_> = (0..workers)
                    .map(|t| {
                        let next = &next;
                        scope.spawn(move || -> Result<Vec<(usize, TracedRun)>, ClientError> {
                            spread_over_cores(t);
                            let mut runs = Vec::new();
                            loop {
                                let i = next.fetch_add(1, Ordering::Relaxed);
                                if i >= chunk.len() {
                                    return Ok(runs);
                                }
                                runs.push((i, self.run_once(controller, chunk[i])?));
                            }
                        })
                    })
                    .collect();
                for handle in handles {
                    let runs = handle.join().map_err(|_| {
                        ClientError::Protocol("a model run's thread panicked".into())
                    })??;
                    for (i, run) in runs {
                        results[i] = Some(run);
                    }
                }
                Ok::<(), ClientError>(())
            })?;
            for (i, run) in results.into_iter().enumerate() {
                if let Some(run) = run {
                    failed += usize::from(!run.reached);
                    done.push((chunk[i], run));
                }
            }
            let last = (c + 1) * CHUNK >= starts.len();
            if failed > max_failures && !last {
                return Ok((done, true));
            }
        }
        Ok((done, false))
    }

    /// One run of `controller` from start `k` (position-reaching's target the `k`-th of the configuration's, in
    /// turn), recorded.
    fn run_once(&self, controller: &Controller, k: usize) -> Result<TracedRun, ClientError> {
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
        let mut inputs = Vec::new();
        let report = run_test(&options, &mut body, &mut monitor, Some(&mut inputs))?;
        let points: Vec<&[f64]> = controller
            .singletons()
            .iter()
            .map(|s| s.point.as_slice())
            .collect();
        let consequents = controller.consequents();
        let periods = inputs
            .iter()
            .map(|inputs| {
                let mut strengths = Vec::new();
                controller.firing_strengths(inputs, &mut strengths);
                let mut sum = vec![0.0; points[0].len()];
                let mut total = 0.0;
                for (rule, &w) in strengths.iter().enumerate() {
                    for (s, p) in sum.iter_mut().zip(points[consequents[rule]]) {
                        *s += w * p;
                    }
                    total += w;
                }
                let chosen = controller
                    .infer(inputs)
                    .map_or(usize::MAX, |output| controller.nearest_singleton(&output));
                TracedPeriod {
                    strengths,
                    sum,
                    total,
                    chosen,
                }
            })
            .collect();
        Ok(TracedRun {
            reached: report.end.reached_goal(),
            fitness: report.fitness.map_or(0.0, |f| f.value),
            periods,
        })
    }

    /// The starts whose run could change if rule `rule` of `incumbent` had consequent `allele`: those with a
    /// period in which the rule fired and the crisp output would then be nearer another singleton (or close to).
    fn affected(
        &self,
        incumbent: &Evaluated,
        rule: usize,
        allele: usize,
        points: &[&[f64]],
    ) -> Vec<usize> {
        let old = points[incumbent.genes[rule]];
        let new = points[allele];
        incumbent
            .runs
            .iter()
            .enumerate()
            .filter(|(_, run)| {
                run.periods.iter().any(|period| {
                    let w = period.strengths[rule];
                    if w == 0.0 || period.total <= 0.0 {
                        return false;
                    }
                    let output: Vec<f64> = period
                        .sum
                        .iter()
                        .zip(old.iter().zip(new))
                        .map(|(s, (o, n))| (s + w * (n - o)) / period.total)
                        .collect();
                    let mut distances: Vec<(f64, usize)> = points
                        .iter()
                        .enumerate()
                        .map(|(k, p)| {
                            (
                                p.iter().zip(&output).map(|(a, b)| (a - b) * (a - b)).sum(),
                                k,
                            )
                        })
                        .collect();
                    distances.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                    distances[0].1 != period.chosen || distances[1].0 - distances[0].0 < MARGIN
                })
            })
            .map(|(k, _)| k)
            .collect()
    }

    /// Searches the consequents from `initial`, one rule at a time: every other consequent of the rule is scored
    /// from the same starts and the best kept if it beats the current one; sweeps over the rules until one changes
    /// nothing or `max_sweeps` are done. Only the starts a change could affect are run again: the others would run
    /// exactly as before.
    ///
    /// # Errors
    ///
    /// As [`ModelRuns::score`].
    pub fn search(&self, initial: &[usize]) -> Result<SearchOutcome, ClientError> {
        Ok(self.search_recorded(initial)?.0)
    }

    /// [`ModelRuns::search`], giving also the recorded runs of what it found.
    fn search_recorded(
        &self,
        initial: &[usize],
    ) -> Result<(SearchOutcome, Evaluated), ClientError> {
        let template = self.behaviours.template(self.behaviour);
        let alleles = template.singletons().len();
        let points: Vec<&[f64]> = template
            .singletons()
            .iter()
            .map(|s| s.point.as_slice())
            .collect();
        let mut best = self.evaluate(initial)?;
        let initial_score = best.score;
        let mut runs = initial_score.runs as u64;
        let mut sweeps = 0;
        while sweeps < self.search.max_sweeps {
            sweeps += 1;
            let mut changed = false;
            for rule in 0..best.genes.len() {
                let mut winner: Option<Evaluated> = None;
                for allele in (0..alleles).filter(|&a| a != best.genes[rule]) {
                    let affected = self.affected(&best, rule, allele, &points);
                    if affected.is_empty() {
                        continue;
                    }
                    let mut genes = best.genes.clone();
                    genes[rule] = allele;
                    let controller = self.behaviours.controller(self.behaviour, &genes)?;
                    let bar = winner.as_ref().map_or(best.score, |w| w.score);
                    // The starts not affected fail as the incumbent's did.
                    let kept_failures = best
                        .runs
                        .iter()
                        .enumerate()
                        .filter(|(k, run)| !run.reached && !affected.contains(k))
                        .count();
                    let (done, cut) = self.run_starts(
                        &controller,
                        &affected,
                        kept_failures,
                        bar.runs - bar.successes,
                    )?;
                    runs += done.len() as u64;
                    if cut {
                        continue;
                    }
                    let mut candidate = Evaluated {
                        genes,
                        runs: best.runs.clone(),
                        score: ModelScore::default(),
                    };
                    // The runs kept ran the same commands, but their sums now weigh the rule's new singleton.
                    let (old, new) = (points[best.genes[rule]], points[allele]);
                    for period in candidate
                        .runs
                        .iter_mut()
                        .flat_map(|run| run.periods.iter_mut())
                    {
                        let w = period.strengths[rule];
                        for (s, (o, n)) in period.sum.iter_mut().zip(old.iter().zip(new)) {
                            *s += w * (n - o);
                        }
                    }
                    for (k, run) in done {
                        candidate.runs[k] = run;
                    }
                    for run in &candidate.runs {
                        candidate.score.add(run.reached, run.fitness);
                    }
                    if candidate.score.beats(&bar) {
                        winner = Some(candidate);
                    }
                }
                if let Some(winner) = winner {
                    best = winner;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        Ok((
            SearchOutcome {
                genes: best.genes.clone(),
                score: best.score,
                initial_score,
                sweeps,
                runs,
            },
            best,
        ))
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

    fn score(
        &mut self,
        world: &WorldConfig,
        behaviour: LearnedBehaviour,
        genes: &[usize],
        search: &ModelSearch,
    ) -> Result<ModelScore, ClientError> {
        ModelRuns {
            world,
            config: &self.config,
            behaviours: &self.behaviours,
            behaviour,
            search,
        }
        .score(genes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The search without its two shortcuts: every candidate run from every start.
    fn plain_search(runs: &ModelRuns<'_>, initial: &[usize]) -> (Vec<usize>, ModelScore) {
        let alleles = runs.behaviours.template(runs.behaviour).singletons().len();
        let mut genes = initial.to_vec();
        let mut best = runs.score(&genes).unwrap();
        for _ in 0..runs.search.max_sweeps {
            let mut changed = false;
            for rule in 0..genes.len() {
                let current = genes[rule];
                let mut best_allele = current;
                for allele in (0..alleles).filter(|&a| a != current) {
                    genes[rule] = allele;
                    let candidate = runs.score(&genes).unwrap();
                    if candidate.beats(&best) {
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
        (genes, best)
    }

    #[test]
    fn the_search_that_reruns_only_affected_starts_finds_what_running_every_start_finds() {
        let mut world = WorldConfig::default();
        // A dog that veers, so the hand-written rules are not already the best.
        world.motion.move_forward.turning.mean = -0.02;
        let config = LearningConfig {
            max_run_time_s: 12.0,
            ..LearningConfig::default()
        };
        let behaviours = Behaviours::paper_default();
        let search = ModelSearch {
            starts: 6,
            first_seed: 11,
            max_sweeps: 2,
            threads: 2,
        };
        let runs = ModelRuns {
            world: &world,
            config: &config,
            behaviours: &behaviours,
            behaviour: LearnedBehaviour::PositionReaching,
            search: &search,
        };
        let initial = [0, 5, 1, 3, 0, 4, 2, 2, 0];
        let (outcome, recorded) = runs.search_recorded(&initial).unwrap();
        // What the search kept of its runs is what running the found genes again records.
        let fresh = runs.evaluate(&outcome.genes).unwrap();
        for (kept, again) in recorded.runs.iter().zip(&fresh.runs) {
            assert_eq!(kept.periods.len(), again.periods.len());
            for (a, b) in kept.periods.iter().zip(&again.periods) {
                assert_eq!(a.chosen, b.chosen);
                for (x, y) in a.sum.iter().zip(&b.sum) {
                    assert!(
                        (x - y).abs() < 1e-9,
                        "a kept run's sums are stale: {x} against {y}"
                    );
                }
            }
        }
        let (genes, score) = plain_search(&runs, &initial);
        assert_eq!(outcome.genes, genes);
        assert_eq!(outcome.score, score);
        assert_eq!(runs.score(&outcome.genes).unwrap(), outcome.score);
        assert!(outcome.score.beats(&outcome.initial_score));
        // The shortcuts saved runs: the plain search ran 6 starts for each of 45 candidates a sweep.
        assert!(outcome.runs < 6 * 45, "{} runs", outcome.runs);
    }
}
