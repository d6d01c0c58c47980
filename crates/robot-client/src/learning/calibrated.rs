//! The calibrated learning's state and decisions: the robot's windows of walking and its fitted model, and per
//! behaviour the controller in use (deployed), the one learned in the model that is being tried against it (the
//! challenger), and how their on-line runs scored.
//!
//! The GA engine still keeps the generations: each generation is the deployed controller's and the challenger's
//! runs, alternating, so that both meet the same mix of starts; at its close the challenger replaces the deployed
//! controller unless its runs scored worse beyond what a handful of runs can tell, so that a model that is wrong
//! cannot make the robot worse, while a model that is right is not overruled by the luck of five starts.

use ga::Chromosome;
use protocol::SessionFacts;
use serde::{Deserialize, Serialize};
use sim::{MotionModel, WorldConfig};

use crate::calibration::{
    FittedMotion, ModelScore, SearchOutcome, Window, WindowRecorder, fit_motion,
};
use crate::layers::behaviour::{LearnedBehaviour, PerBehaviour};

/// The runs of one controller in a generation: how many, how many reached their goal, and their fitness.
///
/// A run's *score* is 1 for reaching the goal plus the paper's fitness (within 0..=1), so that a reached goal
/// outweighs any fitness, as in the model's ranking ([`ModelScore::beats`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Tally {
    /// Runs scored.
    pub runs: usize,
    /// Their fitness, summed.
    pub fitness_sum: f64,
    /// The runs that reached their goal.
    #[serde(default)]
    pub reached: usize,
    /// The runs' scores, squared and summed.
    #[serde(default)]
    pub score_squares: f64,
}

impl Tally {
    /// Counts one more run.
    pub fn add(&mut self, reached: bool, fitness: f64) {
        let score = f64::from(u8::from(reached)) + fitness;
        self.runs += 1;
        self.reached += usize::from(reached);
        self.fitness_sum += fitness;
        self.score_squares += score * score;
    }

    /// The mean score (0 with no runs).
    #[must_use]
    pub fn mean_score(&self) -> f64 {
        if self.runs == 0 {
            0.0
        } else {
            (self.reached as f64 + self.fitness_sum) / self.runs as f64
        }
    }

    /// The squared standard error of the mean score (0 with fewer than two runs).
    fn mean_score_variance(&self) -> f64 {
        if self.runs < 2 {
            return 0.0;
        }
        let n = self.runs as f64;
        let mean = self.mean_score();
        ((self.score_squares - n * mean * mean) / (n - 1.0)).max(0.0) / n
    }

    /// Whether these runs scored worse than `other`'s by more than their noise: the mean score lower by more than
    /// [`WORSE_BEYOND_NOISE`] standard errors of the difference (lower at all when neither varies).
    #[must_use]
    pub fn worse_than(&self, other: &Tally) -> bool {
        let difference = other.mean_score() - self.mean_score();
        let error = (self.mean_score_variance() + other.mean_score_variance()).sqrt();
        if error == 0.0 {
            difference > 0.0
        } else {
            difference > WORSE_BEYOND_NOISE * error
        }
    }
}

/// How many standard errors lower a challenger's on-line runs must score to be refused: a one-sided test at 10 %.
/// A generation gives each controller about five runs, from starts of their own, so a small difference is the
/// starts' luck, while the model's verdict came from hundreds of starts; the on-line runs are there to catch a
/// model that is wrong, which shows as runs that fail or crawl. At 10 % rather than 5 %, two failures in five
/// against none refuse a challenger; one does not.
pub const WORSE_BEYOND_NOISE: f64 = 1.2816;

/// One behaviour's controllers in the calibrated learning.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CalibratedBehaviour {
    /// The controller in use (`None` before the first search).
    pub deployed: Option<Vec<usize>>,
    /// The controller learned in the model that this generation tries against it.
    pub challenger: Option<Vec<usize>>,
    /// This generation's runs of the deployed controller.
    pub deployed_runs: Tally,
    /// This generation's runs of the challenger.
    pub challenger_runs: Tally,
    /// Searches in the model so far.
    pub searches: usize,
    /// Runs in the model so far.
    pub model_runs: u64,
    /// Challengers that replaced the deployed controller.
    pub deployments: usize,
}

/// What the calibrated learning remembers between runs; checkpointed with the rest of the state.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CalibrationState {
    /// Whether the calibration walk is done.
    pub walked: bool,
    /// Cuts the walking into windows.
    pub recorder: WindowRecorder,
    /// Every window so far.
    pub windows: Vec<Window>,
    /// The latest fit.
    pub fitted: Option<FittedMotion>,
    /// Per behaviour.
    pub behaviours: PerBehaviour<CalibratedBehaviour>,
}

/// A refit and search for one behaviour, as the learner reports it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RefitRecord {
    /// The behaviour learned in the model.
    pub behaviour: LearnedBehaviour,
    /// The behaviour's generations done when it was learned again (0 before the first on-line run).
    pub generation: usize,
    /// The simulated time, in nanoseconds.
    pub time_ns: u64,
    /// The fitted model and its uncertainty.
    pub fitted: FittedMotion,
    /// What the search found.
    pub outcome: SearchOutcome,
    /// Whether it found a challenger to try on-line (other consequents than the deployed ones).
    pub challenger: bool,
    /// The find's and the deployed controller's scores from the held-out starts, when the find differed.
    #[serde(default)]
    pub validation: Option<(ModelScore, ModelScore)>,
}

impl CalibrationState {
    /// Records a period walked with `command`: `bumped` as the body sensed it, `pose` as the monitor reported it.
    pub fn period(&mut self, command: sim::WalkingCommand, bumped: bool, pose: Option<sim::Pose>) {
        if let Some(window) = self.recorder.period(command, bumped, pose) {
            self.windows.push(window);
        }
    }

    /// Fits the model from every window, starting from the nominal model for `control_period_ns`.
    pub fn refit(&mut self, control_period_ns: u64) -> &FittedMotion {
        let prior = MotionModel::for_period(std::time::Duration::from_nanos(control_period_ns));
        self.fitted.insert(fit_motion(&self.windows, &prior))
    }

    /// The population of `behaviour`'s next generation of `size`: the challenger and the deployed controller in
    /// turn (challenger first), or the deployed controller alone.
    #[must_use]
    pub fn population(&self, behaviour: LearnedBehaviour, size: usize) -> Option<Vec<Chromosome>> {
        let b = &self.behaviours[behaviour];
        let deployed = b.deployed.as_ref()?;
        Some(
            (0..size)
                .map(|i| match &b.challenger {
                    Some(challenger) if i % 2 == 0 => Chromosome::new(challenger.clone()),
                    _ => Chromosome::new(deployed.clone()),
                })
                .collect(),
        )
    }

    /// Counts a scored run of `behaviour` with `genes`: whether it reached its goal, and its fitness.
    pub fn tally(
        &mut self,
        behaviour: LearnedBehaviour,
        genes: &[usize],
        reached: bool,
        fitness: f64,
    ) {
        let b = &mut self.behaviours[behaviour];
        let tally = if b.challenger.as_deref() == Some(genes) {
            &mut b.challenger_runs
        } else {
            &mut b.deployed_runs
        };
        tally.add(reached, fitness);
    }

    /// Closes a generation of `behaviour`: the challenger replaces the deployed controller when it ran on-line and
    /// its runs did not score worse beyond their noise ([`Tally::worse_than`]); returns whether it did. Both tallies
    /// start over.
    pub fn decide(&mut self, behaviour: LearnedBehaviour) -> bool {
        let b = &mut self.behaviours[behaviour];
        let replaced = match b.challenger.take() {
            Some(challenger)
                if b.challenger_runs.runs > 0
                    && !b.challenger_runs.worse_than(&b.deployed_runs) =>
            {
                b.deployed = Some(challenger);
                b.deployments += 1;
                true
            }
            _ => false,
        };
        b.deployed_runs = Tally::default();
        b.challenger_runs = Tally::default();
        replaced
    }

    /// Takes in what a search in the model found for `behaviour`: the first becomes the deployed controller, a
    /// later one that differs from it and beat it (from the search's starts and, when `validated` says so, from
    /// held-out ones) the challenger. Returns whether there is a challenger.
    pub fn searched(
        &mut self,
        behaviour: LearnedBehaviour,
        outcome: &SearchOutcome,
        validated: bool,
    ) -> bool {
        let b = &mut self.behaviours[behaviour];
        b.searches += 1;
        b.model_runs += outcome.runs;
        match &b.deployed {
            None => {
                b.deployed = Some(outcome.genes.clone());
                false
            }
            Some(deployed)
                if *deployed != outcome.genes
                    && validated
                    && outcome.score.beats(&outcome.initial_score) =>
            {
                b.challenger = Some(outcome.genes.clone());
                true
            }
            Some(_) => false,
        }
    }
}

/// Physics steps per control period in the robot's own model world: one is enough for a walk of ~14 mm a period
/// (the fit knows the motion only per period anyway), and costs a fifth of the monitor's five.
pub const MODEL_SUBSTEPS: u32 = 1;

/// The robot's own simulator as the calibrated learning sees it: the nominal world, on the monitor's pitch and
/// control period, with the fitted motion model and the monitor noise the fit found, and [`MODEL_SUBSTEPS`] physics
/// steps a period. Nothing in it comes from the world the robot walks in but what the monitor's session says and
/// what the robot saw.
#[must_use]
pub fn model_world(session: &SessionFacts, fitted: &FittedMotion) -> WorldConfig {
    let mut world = WorldConfig {
        pitch: session.pitch.clone(),
        ..WorldConfig::default()
    };
    world.timing.control_period_ns = session.control_period_ns;
    world.timing.substeps = MODEL_SUBSTEPS;
    world.motion = fitted.model.clone();
    world.motion.control_period_ns = session.control_period_ns;
    if fitted.windows > 0 {
        world.camera.position_std_mm = fitted.camera_position_std_mm;
        world.camera.heading_std = fitted.camera_heading_std;
    }
    world
}

#[cfg(test)]
mod tests {
    use super::*;

    fn found(genes: Vec<usize>, successes: usize, initial_successes: usize) -> SearchOutcome {
        let score = |successes| ModelScore {
            successes,
            fitness_sum: 0.0,
            runs: 10,
        };
        SearchOutcome {
            genes,
            score: score(successes),
            initial_score: score(initial_successes),
            sweeps: 1,
            runs: 10,
        }
    }

    const B: LearnedBehaviour = LearnedBehaviour::PositionReaching;

    #[test]
    fn the_challenger_alternates_with_the_deployed_controller_and_replaces_it_only_when_not_worse()
    {
        let mut state = CalibrationState::default();
        assert_eq!(state.population(B, 4), None);
        assert!(!state.searched(B, &found(vec![0, 0], 9, 2), true));
        assert_eq!(state.behaviours[B].deployed, Some(vec![0, 0]));
        assert_eq!(
            state.population(B, 3).unwrap(),
            vec![Chromosome::new(vec![0, 0]); 3]
        );
        // A search that finds other genes that beat the deployed ones in the model: a challenger.
        assert!(state.searched(B, &found(vec![1, 0], 10, 9), true));
        let population = state.population(B, 4).unwrap();
        assert_eq!(population[0].genes(), &[1, 0]);
        assert_eq!(population[1].genes(), &[0, 0]);
        assert_eq!(population[2].genes(), &[1, 0]);
        // Its on-line runs failed where the deployed controller's reached their goal: it is dropped.
        for (genes, reached, fitness) in [
            (vec![1, 0], false, 0.2),
            (vec![0, 0], true, 0.5),
            (vec![1, 0], false, 0.3),
            (vec![0, 0], true, 0.4),
            (vec![1, 0], false, 0.3),
            (vec![0, 0], true, 0.45),
        ] {
            state.tally(B, &genes, reached, fitness);
        }
        assert!(!state.decide(B));
        assert_eq!(state.behaviours[B].deployed, Some(vec![0, 0]));
        assert_eq!(state.behaviours[B].challenger, None);
        assert_eq!(state.behaviours[B].deployed_runs, Tally::default());
        // Another whose runs scored a little lower, within their noise, replaces it: five starts cannot overrule
        // the model's hundreds.
        assert!(state.searched(B, &found(vec![2, 2], 10, 9), true));
        for (genes, fitness) in [
            (vec![2, 2], 0.40),
            (vec![0, 0], 0.50),
            (vec![2, 2], 0.55),
            (vec![0, 0], 0.45),
        ] {
            state.tally(B, &genes, true, fitness);
        }
        assert!(state.decide(B));
        assert_eq!(state.behaviours[B].deployed, Some(vec![2, 2]));
        assert_eq!(state.behaviours[B].deployments, 1);
        // A challenger that never ran on-line is not deployed.
        assert!(state.searched(B, &found(vec![1, 1], 10, 9), true));
        state.tally(B, &[2, 2], true, 0.5);
        assert!(!state.decide(B));
        assert_eq!(state.behaviours[B].deployed, Some(vec![2, 2]));
        // Genes that did not beat the deployed ones in the model are no challenger.
        assert!(!state.searched(B, &found(vec![3, 3], 9, 9), true));
        assert_eq!(state.behaviours[B].challenger, None);
        // Nor are genes that lost on the held-out starts.
        assert!(!state.searched(B, &found(vec![3, 3], 10, 9), false));
        assert_eq!(state.behaviours[B].challenger, None);
    }

    #[test]
    fn runs_are_worse_only_beyond_their_noise() {
        let tally = |runs: &[(bool, f64)]| {
            let mut tally = Tally::default();
            for &(reached, fitness) in runs {
                tally.add(reached, fitness);
            }
            tally
        };
        let deployed = tally(&[
            (true, 0.5),
            (true, 0.4),
            (true, 0.6),
            (true, 0.5),
            (true, 0.45),
        ]);
        assert!((deployed.mean_score() - 1.49).abs() < 1e-12);
        // A slightly lower mean among varied runs is noise.
        let close = tally(&[
            (true, 0.45),
            (true, 0.4),
            (true, 0.55),
            (true, 0.5),
            (true, 0.4),
        ]);
        assert!(!close.worse_than(&deployed));
        // One failure of five among varied runs is not yet evidence; two are.
        let one = tally(&[
            (false, 0.2),
            (true, 0.4),
            (true, 0.6),
            (true, 0.5),
            (true, 0.45),
        ]);
        assert!(!one.worse_than(&deployed));
        let two = tally(&[
            (false, 0.2),
            (false, 0.3),
            (true, 0.6),
            (true, 0.5),
            (true, 0.45),
        ]);
        assert!(two.worse_than(&deployed));
        // Runs that do not vary are compared as they are.
        let flat = tally(&[(true, 0.5), (true, 0.5)]);
        assert!(tally(&[(true, 0.4), (true, 0.4)]).worse_than(&flat));
        assert!(!flat.worse_than(&flat));
        // A tally saved before the squares were kept (a checkpoint of an older version) never reads as a negative
        // variance.
        let old = Tally {
            score_squares: 0.0,
            ..deployed
        };
        assert!(old.mean_score_variance() == 0.0);
    }

    #[test]
    fn the_last_refit_is_the_latest_before_the_learnings_end() {
        let config = crate::learning::CalibratedConfig::default();
        assert_eq!(config.refits, [1, 2, 4, 8]);
        assert!(config.is_last_refit(8, 30));
        assert!(!config.is_last_refit(4, 30));
        // A learning of 5 generations never reaches the refit after 8: its last is after 4.
        assert!(config.is_last_refit(4, 5));
        assert!(!config.is_last_refit(8, 5));
        // Nor one of 8, which ends where that refit would come.
        assert!(config.is_last_refit(4, 8));
    }

    #[test]
    fn impossible_calibrated_settings_are_refused_with_their_name() {
        use crate::learning::{CalibratedConfig, LearningConfig, Method};
        let mut config = LearningConfig {
            method: Method::Calibrated(CalibratedConfig::default()),
            ..LearningConfig::default()
        };
        assert!(config.validate().is_ok());
        for (breaks, name) in [
            (
                (|c: &mut CalibratedConfig| c.search.starts = 0) as fn(&mut CalibratedConfig),
                "search.starts",
            ),
            (|c| c.first_search.threads = 0, "first_search.threads"),
            (|c| c.last_search.starts = 0, "last_search.starts"),
            (|c| c.refits = vec![0, 3], "refits"),
        ] {
            let mut broken = config.clone();
            if let Method::Calibrated(c) = &mut broken.method {
                breaks(c);
            }
            let error = broken.validate().unwrap_err().to_string();
            assert!(error.contains(name), "{error}");
        }
        config.runs_per_individual = 2;
        assert!(
            config
                .validate()
                .unwrap_err()
                .to_string()
                .contains("runs_per_individual")
        );
    }

    #[test]
    fn the_model_world_is_the_sessions_pitch_and_period_with_the_fit_and_one_physics_step_a_period()
    {
        let mut pitch = WorldConfig::default().pitch;
        pitch.length += 400.0;
        let session = SessionFacts {
            robot: None,
            robot_count: 1,
            pitch: pitch.clone(),
            control_period_ns: 200_000_000,
            clock: protocol::ClockMode::Lockstep,
            step: 0,
            placement_allowed: false,
        };
        let mut fitted = fit_motion(&[], &MotionModel::default());
        fitted.model.move_forward.forward.mean = 17.5;
        let world = model_world(&session, &fitted);
        world.validate().expect("a world the monitor would serve");
        assert_eq!(world.pitch, pitch);
        assert_eq!(world.timing.control_period_ns, 200_000_000);
        assert_eq!(world.motion.control_period_ns, 200_000_000);
        assert_eq!(world.timing.substeps, MODEL_SUBSTEPS);
        assert_eq!(MODEL_SUBSTEPS, 1);
        assert_eq!(world.motion.move_forward.forward.mean, 17.5);
    }
}
