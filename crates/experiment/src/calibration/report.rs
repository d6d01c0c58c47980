//! The calibration experiment's report: `results.md` (test success against on-line runs, the baselines, the
//! Mann–Whitney tests, the fitted model's error, the robot's time), `seeds.csv` (every controller tested),
//! `model.csv` (the model's error at every refit), `outcomes.json`, and a figure per world of test success against
//! on-line runs.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::prelude::*;
use robot_client::layers::behaviour::LearnedBehaviour;
use robot_plots::{FONT, register_font};
use sim::WalkingCommand;

use super::run::{CalibrationOutcome, CheckpointTest};
use crate::error::ExperimentError;
use crate::figures::figure_error;
use crate::mann_whitney::MannWhitney;
use crate::report::{median, median_range, range};

/// The outcomes of a calibration experiment, with what is needed to report them.
#[derive(Debug, Clone)]
pub struct CalibrationResults {
    /// The worlds' names, in order.
    pub worlds: Vec<String>,
    /// The checkpoints (on-line runs per behaviour).
    pub checkpoints: Vec<usize>,
    /// Every (world, seed).
    pub outcomes: Vec<CalibrationOutcome>,
    /// The command that made them, for the report's first lines.
    pub command: String,
}

/// The share of starts a test reached, in percent.
fn percent(test: &CheckpointTest) -> f64 {
    100.0 * test.successes as f64 / test.starts.max(1) as f64
}

/// Spearman's rank correlation of two equally long samples (mid-ranks for ties).
fn spearman(x: &[f64], y: &[f64]) -> f64 {
    fn ranks(v: &[f64]) -> Vec<f64> {
        let mut order: Vec<usize> = (0..v.len()).collect();
        order.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
        let mut ranks = vec![0.0; v.len()];
        let mut i = 0;
        while i < order.len() {
            let mut j = i;
            while j + 1 < order.len() && v[order[j + 1]] == v[order[i]] {
                j += 1;
            }
            for &k in &order[i..=j] {
                ranks[k] = (i + j) as f64 / 2.0 + 1.0;
            }
            i = j + 1;
        }
        ranks
    }
    let (rx, ry) = (ranks(x), ranks(y));
    let n = rx.len() as f64;
    let mean = (n + 1.0) / 2.0;
    let cov: f64 = rx
        .iter()
        .zip(&ry)
        .map(|(a, b)| (a - mean) * (b - mean))
        .sum();
    let var_x: f64 = rx.iter().map(|a| (a - mean).powi(2)).sum();
    let var_y: f64 = ry.iter().map(|b| (b - mean).powi(2)).sum();
    cov / (var_x * var_y).sqrt()
}

impl CalibrationResults {
    /// The outcomes of world `world`.
    fn of_world<'a>(&'a self, world: &'a str) -> impl Iterator<Item = &'a CalibrationOutcome> + 'a {
        self.outcomes.iter().filter(move |o| o.world == world)
    }

    /// Per seed of `world`, the test success (%) of `condition` for `behaviour` after `runs` on-line runs (any runs
    /// when `None`).
    fn successes(
        &self,
        world: &str,
        condition: &str,
        behaviour: LearnedBehaviour,
        runs: Option<usize>,
    ) -> Vec<f64> {
        self.of_world(world)
            .filter_map(|o| {
                o.tests
                    .iter()
                    .find(|t| {
                        t.condition == condition
                            && t.behaviour == behaviour
                            && runs.is_none_or(|r| t.online_runs == r)
                    })
                    .map(percent)
            })
            .collect()
    }

    /// The conditions tested besides the calibrated learning, in a fixed order.
    fn others(&self) -> Vec<String> {
        let mut conditions: Vec<String> = Vec::new();
        for test in self.outcomes.iter().flat_map(|o| &o.tests) {
            if test.condition != "calibrated" && !conditions.contains(&test.condition) {
                conditions.push(test.condition.clone());
            }
        }
        conditions
    }

    /// `results.md`.
    #[must_use]
    pub fn results_markdown(&self) -> String {
        let mut md = String::new();
        let seeds = self.of_world(&self.worlds[0]).count();
        let starts = self
            .outcomes
            .first()
            .and_then(|o| o.tests.first())
            .map_or(0, |t| t.starts);
        let _ = writeln!(md, "# The calibrated learning in target worlds\n");
        let _ = writeln!(md, "```sh\n{}\n```\n", self.command);
        let _ = writeln!(
            md,
            "{seeds} seeds per world; every controller tested from {starts} starts of its seed's own block (seed s: \
             test seeds 1 000 000 + 10 000 s ..), the same starts for every condition of that seed. Test success in \
             % of the starts: median (min–max) over the seeds.\n"
        );
        for world in &self.worlds {
            let _ = writeln!(md, "## `{world}`\n");
            let _ = writeln!(
                md,
                "| on-line runs per behaviour | ball-chasing | position-reaching |"
            );
            let _ = writeln!(md, "|---|---|---|");
            for &runs in &self.checkpoints {
                let chase = self.successes(
                    world,
                    "calibrated",
                    LearnedBehaviour::BallChasing,
                    Some(runs),
                );
                let reach = self.successes(
                    world,
                    "calibrated",
                    LearnedBehaviour::PositionReaching,
                    Some(runs),
                );
                let label = if runs == 0 {
                    "0 (after the calibration walk)".to_owned()
                } else {
                    runs.to_string()
                };
                let _ = writeln!(
                    md,
                    "| calibrated, {label} | {} | {} |",
                    median_range(&chase),
                    median_range(&reach)
                );
            }
            for other in self.others() {
                let chase = self.successes(world, &other, LearnedBehaviour::BallChasing, None);
                let reach = self.successes(world, &other, LearnedBehaviour::PositionReaching, None);
                if chase.is_empty() && reach.is_empty() {
                    continue;
                }
                let _ = writeln!(
                    md,
                    "| {other} | {} | {} |",
                    median_range(&chase),
                    median_range(&reach)
                );
            }
            let last = *self.checkpoints.last().unwrap_or(&0);
            let _ = writeln!(
                md,
                "\nMann–Whitney U, calibrated after {last} runs against each condition (two-sided p, A12):\n"
            );
            let _ = writeln!(md, "| against | ball-chasing | position-reaching |");
            let _ = writeln!(md, "|---|---|---|");
            for other in self.others() {
                let mut cells = Vec::new();
                for behaviour in LearnedBehaviour::ALL {
                    let ours = self.successes(world, "calibrated", behaviour, Some(last));
                    let theirs = self.successes(world, &other, behaviour, None);
                    cells.push(match MannWhitney::test(&ours, &theirs) {
                        Some(test) => {
                            format!("p = {:.2e}, A12 = {:.2}", test.p_two_sided, test.a12)
                        }
                        None => "—".into(),
                    });
                }
                let _ = writeln!(md, "| {other} | {} | {} |", cells[0], cells[1]);
            }
            let first_at = |behaviour, goal: f64| {
                self.checkpoints
                    .iter()
                    .find(|&&runs| {
                        let values = self.successes(world, "calibrated", behaviour, Some(runs));
                        !values.is_empty() && median(&values) >= goal
                    })
                    .map_or("not within the budget".to_owned(), |runs| {
                        format!("{runs} runs")
                    })
            };
            let _ = writeln!(
                md,
                "\nMedian first at the goal: ball-chasing ≥ 90 % after {}, position-reaching ≥ 97 % after {}.\n",
                first_at(LearnedBehaviour::BallChasing, 90.0),
                first_at(LearnedBehaviour::PositionReaching, 97.0)
            );
            let outcomes: Vec<&CalibrationOutcome> = self.of_world(world).collect();
            let values = |f: fn(&CalibrationOutcome) -> f64| -> Vec<f64> {
                outcomes.iter().map(|o| f(o)).collect()
            };
            let _ = writeln!(
                md,
                "Robot time (walking, median over seeds): calibrated {:.0} s (calibration walk {:.0} s), the paper's GA \
                 {:.0} s for its 600 runs. Runs in the fitted models: {:.0} per learning. Wall time of a calibrated \
                 learning: {:.0} s median, in-process, beside the other jobs.\n",
                median(&values(|o| o.calibrated_robot_time_s)),
                median(&values(|o| o.calibration_walk_s)),
                median(&values(|o| o.paper_ga_robot_time_s)),
                median(&values(|o| o.model_runs as f64)),
                median(&values(|o| o.wall_time_s)),
            );
            let _ = writeln!(
                md,
                "The fitted model after the last refit against the world's true one (slips' mean loss included), median over seeds:\n"
            );
            let _ = writeln!(
                md,
                "| command | periods seen | forward: true mm/period | forward error | turn error |"
            );
            let _ = writeln!(md, "|---|---|---|---|---|");
            for command in WalkingCommand::ALL {
                let last_errors: Vec<_> = outcomes
                    .iter()
                    .filter_map(|o| {
                        o.model_errors
                            .iter()
                            .filter(|e| e.command == command)
                            .max_by_key(|e| (e.online_runs, e.periods))
                    })
                    .collect();
                if last_errors.is_empty() {
                    continue;
                }
                let periods: Vec<f64> = last_errors.iter().map(|e| e.periods as f64).collect();
                let truth = last_errors[0].forward_true_mm;
                let forward: Vec<f64> = last_errors
                    .iter()
                    .map(|e| e.forward_error_mm.abs())
                    .collect();
                let turn: Vec<f64> = last_errors
                    .iter()
                    .map(|e| e.turn_error_deg_s.abs())
                    .collect();
                let share = if truth.abs() > 1.0 {
                    format!("{:.1} %", 100.0 * median(&forward) / truth.abs())
                } else {
                    format!("{:.2} mm", median(&forward))
                };
                let _ = writeln!(
                    md,
                    "| {} | {:.0} | {truth:.2} | {share} (max {:.2} mm) | {:.2} °/s (max {:.2}) |",
                    command.name(),
                    median(&periods),
                    range(&forward).1,
                    median(&turn),
                    range(&turn).1
                );
            }
            let _ = writeln!(md);
        }
        let (fitness, success): (Vec<f64>, Vec<f64>) = self
            .outcomes
            .iter()
            .flat_map(|o| &o.tests)
            .map(|t| (t.mean_fitness, percent(t)))
            .unzip();
        let _ = writeln!(
            md,
            "## Does the paper's fitness rank controllers as test success does?\n\nSpearman's rank correlation of \
             the mean fitness and the test success over all {} tested controllers (every world, behaviour and \
             condition): ρ = {:.2}.\n",
            fitness.len(),
            spearman(&fitness, &success)
        );
        md
    }

    /// `seeds.csv`: every controller tested.
    #[must_use]
    pub fn seeds_csv(&self) -> String {
        let mut csv = String::from(
            "world,seed,condition,behaviour,online_runs,successes,starts,mean_fitness,genes\n",
        );
        for o in &self.outcomes {
            for t in &o.tests {
                let genes: Vec<String> = t.genes.iter().map(ToString::to_string).collect();
                let _ = writeln!(
                    csv,
                    "{},{},{},{},{},{},{},{:.6},{}",
                    o.world,
                    o.seed,
                    t.condition,
                    t.behaviour,
                    t.online_runs,
                    t.successes,
                    t.starts,
                    t.mean_fitness,
                    genes.join(" ")
                );
            }
        }
        csv
    }

    /// `model.csv`: the fitted model's error at every refit.
    #[must_use]
    pub fn model_csv(&self) -> String {
        let mut csv = String::from(
            "world,seed,behaviour,online_runs,command,periods,forward_true_mm,forward_error_mm,turn_error_deg_s\n",
        );
        for o in &self.outcomes {
            for e in &o.model_errors {
                let _ = writeln!(
                    csv,
                    "{},{},{},{},{},{},{:.3},{:.3},{:.3}",
                    o.world,
                    o.seed,
                    e.behaviour,
                    e.online_runs,
                    e.command.name(),
                    e.periods,
                    e.forward_true_mm,
                    e.forward_error_mm,
                    e.turn_error_deg_s
                );
            }
        }
        csv
    }

    /// Writes every file into `dir`; returns those written.
    ///
    /// # Errors
    ///
    /// A file that could not be written, or a figure that could not be drawn.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, ExperimentError> {
        let figures = dir.join("figures");
        std::fs::create_dir_all(&figures).map_err(|error| ExperimentError::io(&figures, error))?;
        let outcomes = serde_json::to_string_pretty(&self.outcomes).map_err(|error| {
            ExperimentError::InvalidConfig {
                field: "outcomes",
                reason: error.to_string(),
            }
        })?;
        let mut written = Vec::new();
        for (name, text) in [
            ("results.md", self.results_markdown()),
            ("seeds.csv", self.seeds_csv()),
            ("model.csv", self.model_csv()),
            ("outcomes.json", outcomes),
        ] {
            let path = dir.join(name);
            std::fs::write(&path, text).map_err(|error| ExperimentError::io(&path, error))?;
            written.push(path);
        }
        register_font();
        for world in &self.worlds {
            let path = figures.join(format!("success_{world}.png"));
            self.success_figure(world, &path)?;
            written.push(path);
        }
        Ok(written)
    }

    /// Test success against on-line runs in `world`: per behaviour the median over seeds, with the min–max band.
    fn success_figure(&self, world: &str, path: &Path) -> Result<(), ExperimentError> {
        let error = |e: &dyn std::fmt::Display| figure_error(path, e);
        let root = BitMapBackend::new(path, (760, 480)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| error(&e))?;
        let last = *self.checkpoints.last().unwrap_or(&300) as i32;
        let low = LearnedBehaviour::ALL
            .iter()
            .flat_map(|&b| self.successes(world, "calibrated", b, None))
            .fold(100.0f64, f64::min)
            .min(80.0)
            .floor();
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("calibrated learning in {world}: test success against on-line runs"),
                (FONT, 20),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0..last, low..100.5)
            .map_err(|e| error(&e))?;
        chart
            .configure_mesh()
            .x_desc("on-line runs per behaviour")
            .y_desc("test success (%)")
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 15))
            .draw()
            .map_err(|e| error(&e))?;
        for (behaviour, colour) in [
            (LearnedBehaviour::BallChasing, RGBColor(40, 90, 200)),
            (LearnedBehaviour::PositionReaching, RGBColor(230, 120, 20)),
        ] {
            let points: Vec<(i32, f64, f64, f64)> = self
                .checkpoints
                .iter()
                .map(|&runs| {
                    let values = self.successes(world, "calibrated", behaviour, Some(runs));
                    let (lo, hi) = range(&values);
                    (runs as i32, median(&values), lo, hi)
                })
                .collect();
            let mut band: Vec<(i32, f64)> = points.iter().map(|p| (p.0, p.3)).collect();
            band.extend(points.iter().rev().map(|p| (p.0, p.2)));
            chart
                .draw_series(std::iter::once(Polygon::new(
                    band,
                    colour.mix(0.15).filled(),
                )))
                .map_err(|e| error(&e))?;
            chart
                .draw_series(LineSeries::new(
                    points.iter().map(|p| (p.0, p.1)),
                    colour.stroke_width(3),
                ))
                .map_err(|e| error(&e))?
                .label(format!("{behaviour} (median, min–max band)"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .label_font((FONT, 14))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| error(&e))?;
        root.present().map_err(|e| error(&e))
    }
}
