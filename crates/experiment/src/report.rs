//! The experiment's numbers as text: the Markdown results table with the significance tests, and the CSV files
//! (per generation across seeds, and per learning). Everything here is a pure function of the results, so the
//! same seeds give byte-identical files.

use std::fmt::Write as _;

use ga::GenerationStats;

use crate::config::Method;
use crate::mann_whitney::MannWhitney;
use crate::outcome::{BehaviourOutcome, ExperimentResults, RunEnds, SeedOutcome};
use robot_client::layers::behaviour::LearnedBehaviour;
use robot_client::learning::EpisodeStarts;

/// The mean and the sample standard deviation (n − 1; 0 for a single value) of `values`.
pub(crate) fn mean_std(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    if values.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let mean = values.iter().sum::<f64>() / n;
    if values.len() < 2 {
        return (mean, 0.0);
    }
    let variance = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, variance.sqrt())
}

/// Per generation, across the seeds of one cell: the generation's mean fitness, the best fitness so far, and the
/// generation's best, each as (mean, std) across seeds.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct Curves {
    pub(crate) mean: Vec<(f64, f64)>,
    pub(crate) best_so_far: Vec<(f64, f64)>,
    pub(crate) generation_max: Vec<(f64, f64)>,
    /// The generation's own standard deviation (within the population, as the paper's figures show it).
    pub(crate) population_std: Vec<(f64, f64)>,
}

pub(crate) fn curves(cell: &[(u64, &BehaviourOutcome)]) -> Curves {
    let histories: Vec<&[GenerationStats]> = cell.iter().map(|(_, b)| &b.history[..]).collect();
    curves_of(&histories)
}

/// The curves across the learnings whose generation statistics are `histories` (as many generations as the
/// shortest has).
pub(crate) fn curves_of(histories: &[&[GenerationStats]]) -> Curves {
    let generations = histories.iter().map(|h| h.len()).min().unwrap_or(0);
    let mut curves = Curves::default();
    let mut best: Vec<f64> = vec![f64::NEG_INFINITY; histories.len()];
    for g in 0..generations {
        let stats: Vec<_> = histories.iter().map(|h| &h[g]).collect();
        for (best, s) in best.iter_mut().zip(&stats) {
            *best = best.max(s.max);
        }
        let means: Vec<f64> = stats.iter().map(|s| s.mean).collect();
        let maxima: Vec<f64> = stats.iter().map(|s| s.max).collect();
        let spreads: Vec<f64> = stats.iter().map(|s| s.std_dev).collect();
        curves.population_std.push(mean_std(&spreads));
        curves.mean.push(mean_std(&means));
        curves.best_so_far.push(mean_std(&best));
        curves.generation_max.push(mean_std(&maxima));
    }
    curves
}

/// A per-seed value of a learning's outcome, as the significance tests compare them.
type Measure = fn(&BehaviourOutcome) -> f64;

fn pm((mean, std): (f64, f64)) -> String {
    format!("{mean:.3} ± {std:.3}")
}

impl ExperimentResults {
    /// The behaviours learned under condition `condition`.
    pub(crate) fn behaviours_of(&self, condition: usize) -> Vec<LearnedBehaviour> {
        LearnedBehaviour::ALL
            .into_iter()
            .filter(|&b| {
                self.outcomes
                    .iter()
                    .any(|o| o.condition == condition && o.behaviour(b).is_some())
            })
            .collect()
    }

    /// The results table in Markdown: the setting, then per condition each behaviour and method's final best
    /// fitness, last-generation mean fitness and test success rate (mean ± std across seeds), and the Mann–Whitney
    /// U tests of the paper's GA against random search (and against the hand-written FLC).
    #[must_use]
    pub fn results_markdown(&self) -> String {
        let config = &self.config;
        let mut md = self.settings_markdown();
        for (c, condition) in config.conditions().iter().enumerate() {
            let _ = writeln!(md, "## {}\n", condition.title());
            let _ = writeln!(
                md,
                "| behaviour | method | final best fitness | last-generation mean fitness | test success rate | \
                 test mean fitness | learning runs reached / obstacle / timed out | mean fitness of reached / \
                 obstacle runs |"
            );
            let _ = writeln!(md, "|---|---|---|---|---|---|---|---|");
            for behaviour in self.behaviours_of(c) {
                for &method in &config.methods {
                    let cell = self.cell(c, behaviour, method);
                    if !cell.is_empty() {
                        let _ = writeln!(md, "{}", self.table_row(behaviour, method, &cell));
                    }
                }
            }
            for behaviour in self.behaviours_of(c) {
                let _ = writeln!(
                    md,
                    "\n![{behaviour}, {}](figures/fitness_{}_{behaviour}.png)",
                    condition.title(),
                    condition.name()
                );
            }
            md.push('\n');
            md.push_str(&self.time_markdown(c));
        }
        md.push_str(&self.significance_markdown());
        md
    }

    /// Where the simulated time of a condition's learnings went, per method: the share inside scored runs (the
    /// rest is searching for the ball, avoiding obstacles and runs that were not scored), the share spent
    /// searching, and the longest search of any seed.
    fn time_markdown(&self, condition: usize) -> String {
        let mut md = String::new();
        let _ = writeln!(
            md,
            "Where the simulated time went (per learning, over its seeds: median, and the range):\n\n\
             | method | simulated time (s) | inside scored runs | ball-searching | searches | longest search (s) |\n\
             |---|---|---|---|---|---|"
        );
        for &method in &self.config.methods {
            let seeds: Vec<_> = self
                .outcomes
                .iter()
                .filter(|o| o.condition == condition && o.method == method && o.time.total_ns() > 0)
                .collect();
            // A hand-written controller learns nothing, so it has no time to account for.
            if seeds.is_empty() {
                continue;
            }
            let spread = |f: &dyn Fn(&SeedOutcome) -> f64, scale: f64, digits: usize| {
                let values: Vec<f64> = seeds.iter().map(|o| f(o) * scale).collect();
                let (low, high) = range(&values);
                format!(
                    "{:.digits$} ({low:.digits$}–{high:.digits$})",
                    median(&values)
                )
            };
            let longest = seeds
                .iter()
                .map(|o| o.time.longest_search_s())
                .fold(0.0, f64::max);
            let _ = writeln!(
                md,
                "| {} | {} | {} % | {} % | {} | {longest:.1} |",
                method.name(),
                spread(&|o| o.simulated_time_s, 1.0, 0),
                spread(&|o| o.time.scored_share(), 100.0, 1),
                spread(&|o| o.time.searching_share(), 100.0, 1),
                spread(&|o| o.time.searches as f64, 1.0, 0),
            );
        }
        md.push('\n');
        md
    }

    /// The title and the paragraphs that say what was run and what the table's columns are.
    fn settings_markdown(&self) -> String {
        let config = &self.config;
        let learning = &config.learning;
        let ga = &learning.ga;
        let mut md = String::new();
        let _ = writeln!(md, "# Results of the simulated experiments\n");
        let _ = writeln!(
            md,
            "Seeds {}..={} ({} per method and condition); {} generations of {} individuals (p_c {}, p_m {} {}, {} \
             elite); {} run(s) per individual{}; maximum run time {} s; every method gets the same {} runs per \
             behaviour and learning. \
             Tournament size {}. Each learning's best controller ({}) is tested from {} \
             seeded random starts (seeds {}..), the same for every method; a test succeeds when the robot reaches \
             the ball (≤ {} mm) or the target (≤ {} mm) within {} s.\n",
            config.first_seed,
            config.first_seed + config.seeds as u64 - 1,
            config.seeds,
            learning.generations,
            ga.population_size,
            ga.crossover_probability,
            ga.mutation_probability,
            match ga.mutation {
                ga::Mutation::PerGene => "per gene",
                ga::Mutation::OneGenePerOffspring => "for one gene per offspring",
            },
            ga.elite_count,
            learning.runs_per_individual,
            match learning.episode_starts {
                EpisodeStarts::Independent => "",
                EpisodeStarts::Shared =>
                    ", episodic starts shared by every individual of a generation",
            },
            learning.max_run_time_s,
            learning.generations * ga.population_size * learning.runs_per_individual,
            config.tournament_size,
            match (config.validation_starts, learning.runs_per_individual) {
                (0, 1) => "its best run's chromosome".to_string(),
                (0, _) => "the chromosome with the best mean fitness over its runs".to_string(),
                (v, _) => format!(
                    "of the best individuals of its generations, the one with the best mean fitness from {v} \
                     validation starts, seeds {}.., the same for every method",
                    config.validation_seed
                ),
            },
            config.test_starts,
            config.test_seed,
            learning.ball_near_mm,
            learning.target_near_mm,
            learning.max_run_time_s,
        );
        if let Some(d) = &config.disturbance {
            let _ = writeln!(
                md,
                "Raised noise: monitor position noise {} mm, heading noise {}°, missed detections {}, slips {}, \
                 onboard missed sightings of the ball {} (the world's defaults: {} mm, {:.0}°, {}, {}, {}).\n",
                d.camera_position_std_mm,
                d.camera_heading_std_deg,
                d.miss_probability,
                d.slip_probability,
                d.ball_miss_probability,
                config.world.camera.position_std_mm,
                config.world.camera.heading_std.to_degrees(),
                config.world.camera.miss_probability,
                config.world.motion.slip.probability,
                config.world.onboard.ball_miss_probability,
            );
        }
        let _ = writeln!(
            md,
            "Final best: the best single-run fitness of the learning. Last mean: the mean fitness of the last \
             generation. Test success: the share of the test starts reached. All as mean ± std across seeds. The \
             last column: how the learning's own runs ended, pooled over its seeds (a run that times out scores 0, \
             its time factor being 0; a run cut short by an obstacle is scored at that moment), and the mean fitness \
             those that reached and those cut short scored.\n"
        );
        md
    }

    /// The table's row of one behaviour and method: their outcomes over the seeds.
    fn table_row(
        &self,
        behaviour: LearnedBehaviour,
        method: Method,
        cell: &[(u64, &BehaviourOutcome)],
    ) -> String {
        let config = &self.config;
        let column = |f: &dyn Fn(&BehaviourOutcome) -> f64| {
            mean_std(&cell.iter().map(|(_, b)| f(b)).collect::<Vec<_>>())
        };
        let rate = column(&|b| b.test_successes as f64 / config.test_starts as f64);
        let share = |f: fn(&RunEnds) -> u64| {
            let runs: u64 = cell.iter().map(|(_, b)| b.run_ends.total()).sum();
            let part: u64 = cell.iter().map(|(_, b)| f(&b.run_ends)).sum();
            100.0 * part as f64 / runs.max(1) as f64
        };
        let mean_of = |count: fn(&RunEnds) -> u64, sum: fn(&RunEnds) -> f64| {
            let n: u64 = cell.iter().map(|(_, b)| count(&b.run_ends)).sum();
            let total: f64 = cell.iter().map(|(_, b)| sum(&b.run_ends)).sum();
            if n == 0 {
                "-".to_owned()
            } else {
                format!("{:.3}", total / n as f64)
            }
        };
        format!(
            "| {behaviour} | {} | {} | {} | {:.1} % ± {:.1} | {} | {:.0} / {:.0} / {:.0} % | {} / {} |",
            method.label(),
            pm(column(&|b| b.best_fitness)),
            pm(column(&|b| b.history.last().map_or(f64::NAN, |s| s.mean))),
            100.0 * rate.0,
            100.0 * rate.1,
            pm(column(&|b| b.test_mean_fitness)),
            share(|e| e.reached),
            share(|e| e.obstacle),
            share(|e| e.timed_out),
            mean_of(|e| e.reached, |e| e.reached_fitness),
            mean_of(|e| e.obstacle, |e| e.obstacle_fitness),
        )
    }

    /// The Mann–Whitney U tests, one row per condition, behaviour and comparison.
    fn significance_markdown(&self) -> String {
        let mut md = String::new();
        let comparisons: Vec<(Method, Method)> = [
            (Method::Ga, Method::RandomSearch),
            (Method::GaTournament, Method::RandomSearch),
            (Method::Ga, Method::HandWritten),
        ]
        .into_iter()
        .filter(|(a, b)| self.config.methods.contains(a) && self.config.methods.contains(b))
        .collect();
        if comparisons.is_empty() {
            return md;
        }
        let _ = writeln!(
            md,
            "## Significance (two-sided Mann–Whitney U, normal approximation)\n"
        );
        let _ = writeln!(
            md,
            "Per-seed values of the first method (x) against the second (y). A12 is the probability that x beats \
             y (0.5: no difference). With {} seeds per method the normal approximation is {}.\n",
            self.config.seeds,
            if self.config.seeds >= 8 {
                "adequate"
            } else {
                "only indicative"
            }
        );
        let _ = writeln!(
            md,
            "| condition | behaviour | x vs y | measure | median x | median y | U_x | z | p | A12 |"
        );
        let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|");
        for (c, condition) in self.config.conditions().iter().enumerate() {
            for behaviour in self.behaviours_of(c) {
                for &(x, y) in &comparisons {
                    let (cx, cy) = (self.cell(c, behaviour, x), self.cell(c, behaviour, y));
                    let measures: [(&str, Measure); 2] = [
                        ("final best fitness", |b| b.best_fitness),
                        ("test successes", |b| b.test_successes as f64),
                    ];
                    for (measure, value) in measures {
                        let xs: Vec<f64> = cx.iter().map(|(_, b)| value(b)).collect();
                        let ys: Vec<f64> = cy.iter().map(|(_, b)| value(b)).collect();
                        let Some(test) = MannWhitney::test(&xs, &ys) else {
                            continue;
                        };
                        let _ = writeln!(
                            md,
                            "| {} | {behaviour} | {} vs {} | {measure} | {:.3} | {:.3} | {} | {:.2} | {:.4} | {:.2} |",
                            condition.name(),
                            x.label(),
                            y.label(),
                            median(&xs),
                            median(&ys),
                            test.u_x,
                            test.z,
                            test.p_two_sided,
                            test.a12
                        );
                    }
                }
            }
        }
        md
    }

    /// Per condition, behaviour, method and generation: the number of seeds and, as mean and std across them, the
    /// generation's mean fitness, the best fitness so far, the generation's best, and the generation's own standard
    /// deviation (the spread within the population that the paper's figures show).
    #[must_use]
    pub fn generations_csv(&self) -> String {
        let mut csv = String::from(
            "condition,behaviour,method,generation,seeds,mean_fitness_mean,mean_fitness_std,best_so_far_mean,\
             best_so_far_std,generation_best_mean,generation_best_std,population_std_mean,population_std_std\n",
        );
        for (c, condition) in self.config.conditions().iter().enumerate() {
            for behaviour in self.behaviours_of(c) {
                for &method in &self.config.methods {
                    let cell = self.cell(c, behaviour, method);
                    let curves = curves(&cell);
                    for g in 0..curves.mean.len() {
                        let _ = writeln!(
                            csv,
                            "{},{behaviour},{},{g},{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}",
                            condition.name(),
                            method.name(),
                            cell.len(),
                            curves.mean[g].0,
                            curves.mean[g].1,
                            curves.best_so_far[g].0,
                            curves.best_so_far[g].1,
                            curves.generation_max[g].0,
                            curves.generation_max[g].1,
                            curves.population_std[g].0,
                            curves.population_std[g].1,
                        );
                    }
                }
            }
        }
        csv
    }

    /// One line per learning and behaviour: its final best fitness, first and last generation means, test
    /// successes and mean test fitness, and the best chromosome (its genes separated by spaces).
    #[must_use]
    pub fn seeds_csv(&self) -> String {
        let mut csv = String::from(
            "condition,behaviour,method,seed,best_fitness,first_mean,last_mean,test_successes,test_starts,\
             test_mean_fitness,runs_reached,runs_obstacle,runs_timed_out,runs_scored,simulated_time_s,scored_time_share,searching_time_share,searches,\
             longest_search_s,best_chromosome\n",
        );
        let conditions = self.config.conditions();
        for outcome in &self.outcomes {
            for b in &outcome.behaviours {
                let genes: Vec<String> = b
                    .best_chromosome
                    .genes()
                    .iter()
                    .map(ToString::to_string)
                    .collect();
                let _ = writeln!(
                    csv,
                    "{},{},{},{},{:.6},{:.6},{:.6},{},{},{:.6},{},{},{},{},{:.1},{:.4},{:.4},{},{:.1},{}",
                    conditions[outcome.condition].name(),
                    b.behaviour,
                    outcome.method.name(),
                    outcome.seed,
                    b.best_fitness,
                    b.history.first().map_or(f64::NAN, |s| s.mean),
                    b.history.last().map_or(f64::NAN, |s| s.mean),
                    b.test_successes,
                    self.config.test_starts,
                    b.test_mean_fitness,
                    b.run_ends.reached,
                    b.run_ends.obstacle,
                    b.run_ends.timed_out,
                    outcome.runs_scored,
                    outcome.simulated_time_s,
                    outcome.time.scored_share(),
                    outcome.time.searching_share(),
                    outcome.time.searches,
                    outcome.time.longest_search_s(),
                    genes.join(" ")
                );
            }
        }
        csv
    }
}

/// A table cell of percentages over seeds: `median % (min–max)`, one decimal each.
#[must_use]
pub fn median_range(values: &[f64]) -> String {
    let (low, high) = range(values);
    format!("{:.1} % ({low:.1}–{high:.1})", median(values))
}

/// The smallest and the largest of `values` (∞ and −∞ when there are none).
pub(crate) fn range(values: &[f64]) -> (f64, f64) {
    values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), &v| {
            (low.min(v), high.max(v))
        })
}

/// The median of `values` (NaN when there are none).
#[must_use]
pub fn median(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    match sorted.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => sorted[n / 2],
        n => (sorted[n / 2 - 1] + sorted[n / 2]) / 2.0,
    }
}

#[cfg(test)]
mod tests {
    use ga::{Chromosome, GenerationStats};
    use nalgebra::Point2;
    use sim::Pose;

    use super::*;
    use robot_client::{RunEnd, TestReport};

    /// A behaviour outcome whose generations had these (mean, max, std) values.
    fn outcome(generations: &[(f64, f64, f64)]) -> BehaviourOutcome {
        let history: Vec<GenerationStats> = generations
            .iter()
            .enumerate()
            .map(|(generation, &(mean, max, std_dev))| GenerationStats {
                generation,
                mean,
                std_dev,
                min: 0.0,
                max,
                best_index: 0,
                best_chromosome: Chromosome::new(vec![0; 9]),
            })
            .collect();
        let start_pose = Pose {
            position: Point2::origin(),
            heading: 0.0,
        };
        BehaviourOutcome {
            behaviour: LearnedBehaviour::PositionReaching,
            best_fitness: history.iter().map(|s| s.max).fold(0.0, f64::max),
            best_chromosome: Chromosome::new(vec![0; 9]),
            validation_mean_fitness: None,
            history,
            test_successes: 0,
            test_mean_fitness: 0.0,
            first_test: TestReport {
                behaviour: LearnedBehaviour::PositionReaching,
                start_pose,
                ball_start: Point2::origin(),
                goal: None,
                end_pose: None,
                end: RunEnd::TimedOut,
                fitness: None,
                path: Vec::new(),
                pitch: sim::Pitch::default(),
            },
            run_ends: RunEnds::default(),
        }
    }

    /// Two seeds by hand: generation means (0.1, 0.3) then (0.2, 0.6); maxima (0.5, 0.7) then (0.4, 0.9), so the
    /// best so far is (0.5, 0.7) then (0.5, 0.9).
    #[test]
    fn curves_across_seeds_by_hand() {
        let a = outcome(&[(0.1, 0.5, 0.2), (0.2, 0.4, 0.1)]);
        let b = outcome(&[(0.3, 0.7, 0.4), (0.6, 0.9, 0.3)]);
        let curves = curves(&[(1, &a), (2, &b)]);
        let close =
            |x: (f64, f64), y: (f64, f64)| (x.0 - y.0).abs() < 1e-12 && (x.1 - y.1).abs() < 1e-12;
        let sd = |d: f64| d / 2f64.sqrt(); // the sample std of two values d apart
        assert!(close(curves.mean[0], (0.2, sd(0.2))), "{:?}", curves.mean);
        assert!(close(curves.mean[1], (0.4, sd(0.4))));
        assert!(close(curves.best_so_far[0], (0.6, sd(0.2))));
        assert!(
            close(curves.best_so_far[1], (0.7, sd(0.4))),
            "{:?}",
            curves.best_so_far
        );
        assert!(close(curves.generation_max[1], (0.65, sd(0.5))));
        assert!(close(curves.population_std[0], (0.3, sd(0.2))));
    }

    #[test]
    fn mean_std_and_median_by_hand() {
        assert_eq!(mean_std(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]).0, 5.0);
        let (_, std) = mean_std(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]);
        assert!((std - (32.0f64 / 7.0).sqrt()).abs() < 1e-12);
        assert_eq!(mean_std(&[0.3]), (0.3, 0.0));
        assert!(mean_std(&[]).0.is_nan());
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
    }
}
