//! The transfer experiment's numbers as text and figures: the gap between the worlds, the test successes in the
//! target world per condition with the Mann–Whitney U tests between them, one CSV line per controller, and the
//! on-line learnings' fitness per generation. A pure function of the results: the same seeds give the same files.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::style::RGBColor;

use super::config::TransferCondition;
use super::run::{SavedSimulations, Tested, TransferResults};
use crate::error::ExperimentError;
use crate::figures::{Series, fitness_figure};
use crate::mann_whitney::MannWhitney;
use crate::report::{curves_of, mean_std, median, range};
use robot_client::layers::behaviour::LearnedBehaviour;
use robot_plots::{register_font, title};

/// The pairs compared, the first expected to be the better.
const COMPARISONS: [(TransferCondition, TransferCondition); 8] = [
    (TransferCondition::Transfer, TransferCondition::Simulation),
    (TransferCondition::Transfer, TransferCondition::Scratch),
    (
        TransferCondition::TransferRobust,
        TransferCondition::Simulation,
    ),
    (
        TransferCondition::TransferRobust,
        TransferCondition::Scratch,
    ),
    (
        TransferCondition::TransferRobust,
        TransferCondition::Transfer,
    ),
    (TransferCondition::Scratch, TransferCondition::RandomSearch),
    (
        TransferCondition::ScratchRobust,
        TransferCondition::RandomSearch,
    ),
    (TransferCondition::ScratchRobust, TransferCondition::Scratch),
];

fn colour(condition: TransferCondition) -> RGBColor {
    match condition {
        TransferCondition::Simulation => RGBColor(120, 120, 120),
        TransferCondition::Scratch => RGBColor(40, 90, 200),
        TransferCondition::ScratchRobust => RGBColor(120, 60, 200),
        TransferCondition::RandomSearch => RGBColor(230, 120, 20),
        TransferCondition::Transfer => RGBColor(30, 150, 70),
        TransferCondition::TransferRobust => RGBColor(190, 30, 40),
    }
}

fn percent(successes: f64, starts: usize) -> f64 {
    100.0 * successes / starts as f64
}

/// Median, mean ± std and range of test success rates, in %.
fn rates(values: &[f64]) -> String {
    let (mean, std) = mean_std(values);
    let (low, high) = range(values);
    format!(
        "{:.1} % | {mean:.1} % ± {std:.1} | {low:.0}–{high:.0} %",
        median(values)
    )
}

impl TransferResults {
    /// The test success rates (in %) of `condition`'s controllers of `behaviour` in the target world, by seed.
    #[must_use]
    pub fn success_rates(
        &self,
        condition: TransferCondition,
        behaviour: LearnedBehaviour,
    ) -> Vec<f64> {
        self.outcomes
            .iter()
            .filter(|o| o.condition == condition)
            .filter_map(|o| o.behaviour(behaviour))
            .map(|b| percent(b.test.successes as f64, self.config.test_starts))
            .collect()
    }

    fn simulation_rates(
        &self,
        behaviour: LearnedBehaviour,
        pick: fn(&super::run::SimulationBehaviour) -> Tested,
    ) -> Vec<f64> {
        self.simulations
            .iter()
            .filter_map(|s| s.behaviour(behaviour))
            .map(|b| percent(pick(b).successes as f64, self.config.test_starts))
            .collect()
    }

    /// The results in Markdown: the settings, the gap between the worlds, the conditions' test successes in the
    /// target world, the goals, and the Mann–Whitney U tests.
    #[must_use]
    pub fn results_markdown(&self) -> String {
        let config = &self.config;
        let starts = config.test_starts;
        let mut md = String::from(
            "# Transfer from simulation to a world that stands for the real robot\n\n",
        );
        let sim = &config.simulation;
        let online = &config.online;
        let median_time_h = median(
            &self
                .simulations
                .iter()
                .map(|s| s.simulated_time_s / 3600.0)
                .collect::<Vec<_>>(),
        );
        let _ = writeln!(
            md,
            "Seeds {}..={}. **Simulation** (the nominal world; its runs cost no robot time): {} generations of {}, \
             {} run(s) per individual{}, p_m {}: **{} runs per behaviour**, {:.1} h of simulated walking per \
             learning (median). Its controller is its last generation's best; its last population seeds the \
             transfer. **On-line** (the target world, the paper's alternating schedule, nothing repositioned): {} \
             generations of {}, {} run(s) per individual: **{} runs per behaviour**. Every controller is tested \
             from the same {} seeded random starts in the target world; a test succeeds when the robot reaches \
             the ball (≤ {} mm) or the target (≤ {} mm) within {} s. The tested controller of an on-line learning \
             is its best-scoring run's (the paper's evaluation) or, with the noise-robust evaluation (each \
             chromosome's fitness the mean of all its runs so far), the chromosome with the best mean over at \
             least two runs.\n",
            config.first_seed,
            config.first_seed + config.seeds as u64 - 1,
            sim.generations,
            sim.ga.population_size,
            sim.runs_per_individual,
            if sim.episode_starts == robot_client::learning::EpisodeStarts::Shared {
                " from starts shared by each generation"
            } else {
                ""
            },
            sim.ga.mutation_probability,
            config.simulation_runs(),
            median_time_h,
            online.generations,
            online.ga.population_size,
            online.runs_per_individual,
            config.online_runs(),
            starts,
            online.ball_near_mm,
            online.target_near_mm,
            online.max_run_time_s,
        );
        if let Some(p) = config.robust_mutation {
            let _ = writeln!(
                md,
                "The noise-robust conditions' GA mutates with p_m {p} (the paper's GA: {}).\n",
                online.ga.mutation_probability
            );
        }
        md.push_str("## The gap: the same controllers in both worlds\n\n");
        md.push_str(
            "| behaviour | controller | in simulation: median | mean ± std | range | in the target world: median | mean ± std | range |\n\
             |---|---|---|---|---|---|---|---|\n",
        );
        for behaviour in LearnedBehaviour::ALL {
            let nominal = self.simulation_rates(behaviour, |b| b.in_simulation);
            let target = self.simulation_rates(behaviour, |b| b.in_target);
            if nominal.is_empty() {
                continue;
            }
            let _ = writeln!(
                md,
                "| {behaviour} | simulation's ({} seeds) | {} | {} |",
                nominal.len(),
                rates(&nominal),
                rates(&target)
            );
            if let Some(hand) = self.hand_written.iter().find(|h| h.behaviour == behaviour) {
                let one = |t: Tested| percent(t.successes as f64, starts);
                let _ = writeln!(
                    md,
                    "| {behaviour} | hand-written FLC | {:.0} % | | | {:.0} % | | |",
                    one(hand.in_simulation),
                    one(hand.in_target)
                );
            }
        }
        md.push_str("\n## In the target world\n\n");
        md.push_str(
            "| behaviour | condition | on-line runs per behaviour | test success: median | mean ± std | range | test mean fitness |\n\
             |---|---|---|---|---|---|---|\n",
        );
        for behaviour in LearnedBehaviour::ALL {
            for &condition in &config.conditions {
                let values = self.success_rates(condition, behaviour);
                if values.is_empty() {
                    continue;
                }
                let fitness: Vec<f64> = self
                    .outcomes
                    .iter()
                    .filter(|o| o.condition == condition)
                    .filter_map(|o| o.behaviour(behaviour))
                    .map(|b| b.test.mean_fitness)
                    .collect();
                let runs = if condition.learns_online() {
                    config.online_runs()
                } else {
                    0
                };
                let _ = writeln!(
                    md,
                    "| {behaviour} | {} | {runs} | {} | {:.3} |",
                    condition.label(),
                    rates(&values),
                    mean_std(&fitness).0
                );
            }
        }
        md.push_str(&self.goals_markdown());
        md.push_str(&self.significance_markdown());
        for behaviour in LearnedBehaviour::ALL {
            let _ = writeln!(
                md,
                "\n![{behaviour}, on-line in the target world](figures/fitness_{behaviour}.png)"
            );
        }
        md
    }

    /// The goals, each with what was measured.
    fn goals_markdown(&self) -> String {
        let mut md = String::from("\n## The goals\n\n");
        let targets = [
            (LearnedBehaviour::BallChasing, 90.0),
            (LearnedBehaviour::PositionReaching, 97.0),
        ];
        for condition in [
            TransferCondition::Transfer,
            TransferCondition::TransferRobust,
        ] {
            if !self.config.conditions.contains(&condition) {
                continue;
            }
            for (behaviour, goal) in targets {
                let values = self.success_rates(condition, behaviour);
                if values.is_empty() {
                    continue;
                }
                let (low, _) = range(&values);
                let med = median(&values);
                let _ = writeln!(
                    md,
                    "- {}, {behaviour}: median {med:.1} % (goal ≥ {goal} %: {}), lowest seed {low:.0} % (goal ≥ 75 %: {})",
                    condition.label(),
                    if med >= goal { "met" } else { "not met" },
                    if low >= 75.0 { "met" } else { "not met" },
                );
            }
        }
        md
    }

    /// Two-sided Mann–Whitney U on the per-seed test successes in the target world.
    fn significance_markdown(&self) -> String {
        let mut md = String::from(
            "\n## Mann–Whitney U tests (per-seed test successes in the target world, two-sided)\n\n\
             | behaviour | comparison | median (first) | median (second) | U | z | p | A12 |\n\
             |---|---|---|---|---|---|---|---|\n",
        );
        for behaviour in LearnedBehaviour::ALL {
            for (a, b) in COMPARISONS {
                let (x, y) = (
                    self.success_rates(a, behaviour),
                    self.success_rates(b, behaviour),
                );
                let Some(test) = MannWhitney::test(&x, &y) else {
                    continue;
                };
                let _ = writeln!(
                    md,
                    "| {behaviour} | {} vs {} | {:.1} % | {:.1} % | {} | {:.2} | {:.4} | {:.2} |",
                    a.label(),
                    b.label(),
                    median(&x),
                    median(&y),
                    test.u_x,
                    test.z,
                    test.p_two_sided,
                    test.a12
                );
            }
        }
        md
    }

    /// One line per seed, condition and behaviour (the simulation learnings as condition
    /// `simulation_learning`, tested in both worlds).
    #[must_use]
    pub fn seeds_csv(&self) -> String {
        let mut csv = String::from(
            "condition,behaviour,seed,world,test_successes,test_starts,test_mean_fitness,runs_scored,simulated_time_s,tested_chromosome\n",
        );
        let genes = |c: &ga::Chromosome| {
            c.genes()
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join(" ")
        };
        let starts = self.config.test_starts;
        for s in &self.simulations {
            for b in &s.behaviours {
                for (world, tested) in [("simulation", b.in_simulation), ("target", b.in_target)] {
                    let _ = writeln!(
                        csv,
                        "simulation_learning,{},{},{world},{},{starts},{:.6},{},{:.1},{}",
                        b.behaviour,
                        s.seed,
                        tested.successes,
                        tested.mean_fitness,
                        s.runs_scored,
                        s.simulated_time_s,
                        genes(&b.controller)
                    );
                }
            }
        }
        for o in &self.outcomes {
            for b in &o.behaviours {
                let _ = writeln!(
                    csv,
                    "{},{},{},target,{},{starts},{:.6},{},{:.1},{}",
                    o.condition.name(),
                    b.behaviour,
                    o.seed,
                    b.test.successes,
                    b.test.mean_fitness,
                    o.runs_scored,
                    o.simulated_time_s,
                    genes(&b.tested)
                );
            }
        }
        csv
    }

    /// Writes `results.md`, `seeds.csv`, `simulations.json` (the simulation learnings, for
    /// [`run_transfer_from`](super::run_transfer_from)) and `figures/fitness_<behaviour>.png` (every on-line condition's fitness
    /// per generation, across seeds) into `dir` (created if missing); returns the files written.
    ///
    /// # Errors
    ///
    /// [`ExperimentError::Io`] when a file cannot be written, [`ExperimentError::Figure`] when a figure cannot be
    /// drawn.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, ExperimentError> {
        std::fs::create_dir_all(dir).map_err(|error| ExperimentError::io(dir, error))?;
        let mut written = Vec::new();
        let saved = SavedSimulations {
            simulation: self.config.simulation.clone(),
            simulation_world: self.config.simulation_world.clone(),
            simulations: self.simulations.clone(),
        };
        let saved =
            serde_json::to_string(&saved).map_err(|error| ExperimentError::InvalidConfig {
                field: "simulations",
                reason: error.to_string(),
            })?;
        for (name, text) in [
            ("results.md", self.results_markdown()),
            ("seeds.csv", self.seeds_csv()),
            ("simulations.json", saved),
        ] {
            let path = dir.join(name);
            std::fs::write(&path, text).map_err(|error| ExperimentError::io(&path, error))?;
            written.push(path);
        }
        register_font();
        let figures = dir.join("figures");
        std::fs::create_dir_all(&figures).map_err(|error| ExperimentError::io(&figures, error))?;
        for behaviour in LearnedBehaviour::ALL {
            let series: Vec<Series> = self
                .config
                .conditions
                .iter()
                .filter(|c| c.learns_online())
                .map(|&condition| {
                    let histories: Vec<&[ga::GenerationStats]> = self
                        .outcomes
                        .iter()
                        .filter(|o| o.condition == condition)
                        .filter_map(|o| o.behaviour(behaviour))
                        .map(|b| &b.history[..])
                        .collect();
                    Series {
                        label: condition.label().to_owned(),
                        colour: colour(condition),
                        curves: curves_of(&histories),
                    }
                })
                .filter(|series| !series.curves.mean.is_empty())
                .collect();
            let path = figures.join(format!("fitness_{behaviour}.png"));
            let caption = format!(
                "{}, on-line in the target world ({} seeds)",
                title(behaviour),
                self.config.seeds
            );
            fitness_figure(&path, &caption, &series)?;
            written.push(path);
        }
        Ok(written)
    }
}
