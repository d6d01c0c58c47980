//! The learning's settings: everything that decides what the robot does and learns, checkpointed with its state
//! so that a resumed run continues under the same settings.

use ga::GaConfig;
use nalgebra::Point2;
use serde::{Deserialize, Serialize};

use super::{Evaluation, SeedPopulation, check_fits};
use crate::calibration::ModelSearch;
use crate::error::ClientError;
use crate::layers::behaviour::{Behaviours, BehavioursFile, LearnedBehaviour, Nearness};
use crate::layers::{AvoidConfig, SearchConfig};

/// How runs follow one another.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Schedule {
    /// The paper's embodied evolution: the cognition layer alternates ball-chasing and position-reaching runs, both
    /// learned; nothing is ever repositioned.
    Alternating,
    /// As `Alternating`, but only `behaviour` is learned; the other behaviour's runs still take place (so the robot
    /// moves on between runs) and are driven by a hand-written homing heuristic, not scored.
    Alone {
        /// The behaviour learned.
        behaviour: LearnedBehaviour,
    },
    /// Controlled experiments: before each run the robot and the ball are placed at random (from the client's
    /// seeded generator); runs alternate between the learned behaviours (`behaviour`, or both when `None`). Needs
    /// placement on the monitor.
    Episodic {
        /// The one behaviour learned, or both when `None`.
        behaviour: Option<LearnedBehaviour>,
    },
}

impl Schedule {
    /// The behaviours this schedule learns, ball-chasing first.
    #[must_use]
    pub fn learned(self) -> Vec<LearnedBehaviour> {
        match self {
            Schedule::Alternating | Schedule::Episodic { behaviour: None } => {
                LearnedBehaviour::ALL.to_vec()
            }
            Schedule::Alone { behaviour }
            | Schedule::Episodic {
                behaviour: Some(behaviour),
            } => vec![behaviour],
        }
    }

    /// Whether the schedule places the robot and the ball (and so needs placement on the monitor).
    #[must_use]
    pub fn needs_placement(self) -> bool {
        matches!(self, Schedule::Episodic { .. })
    }
}

/// Where the episodic schedule's starts come from.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EpisodeStarts {
    /// Every run gets a start of its own, drawn in turn from the client's generator.
    #[default]
    Independent,
    /// Every individual of a generation gets the same starts (its first run the first start, and so on), drawn
    /// from the seed, the behaviour, the generation and the run's number: the GA then compares individuals on
    /// equal terms, not on the luck of their starts.
    Shared,
}

/// Everything that decides the learning; `Default` is the paper's setting (PAPER-NOTES.md for what it leaves
/// open).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearningConfig {
    /// The client's seed: the GA engines' and the client's generators derive from it.
    pub seed: u64,
    /// The GA's settings, the same for both behaviours (paper: population 10, p_c 0.2, p_m 0.1).
    pub ga: GaConfig,
    /// Generations per learned behaviour (paper: 30 in simulation).
    pub generations: usize,
    /// How many runs evaluate one individual; the GA is told their mean fitness (paper: 1, each run evaluates one
    /// individual). More runs average out the start each run happens to get, at that many times the runs.
    #[serde(default = "one_run")]
    pub runs_per_individual: usize,
    /// How runs follow one another.
    pub schedule: Schedule,
    /// T, the maximum time of one run, in seconds of simulated time (*assumed* 30).
    pub max_run_time_s: f64,
    /// Position-reaching's targets, in mm, visited in turn.
    pub targets: Vec<Point2<f64>>,
    /// p3: the onboard ball distance that is near enough, in mm (*assumed* 250).
    pub ball_near_mm: f64,
    /// p4: the monitor's target distance that is near enough, in mm (*assumed* 150).
    pub target_near_mm: f64,
    /// p2: an infrared range below this is an obstacle, in mm (*assumed* 200); so is a bump.
    pub obstacle_range_mm: f64,
    /// How often a missed detection at the end of a run is asked again (walking `stop` one period each time)
    /// before the run is redone.
    pub detection_retries: u32,
    /// Episodic placement keeps the robot and the ball this far inside the field's edges, in mm.
    pub placement_margin_mm: f64,
    /// Where the episodic schedule's starts come from (the other schedules never place anything).
    #[serde(default)]
    pub episode_starts: EpisodeStarts,
    /// The ball-searching heuristic.
    pub search: SearchConfig,
    /// The obstacle-avoiding heuristic.
    pub avoid: AvoidConfig,
    /// The antecedents of the learned behaviours and the walking-command singletons.
    pub behaviours: BehavioursFile,
    /// How the GA is told an individual's fitness (default the paper's).
    #[serde(default)]
    pub evaluation: Evaluation,
    /// The first generation of the behaviours that do not start from random chromosomes (transfer), and where it
    /// came from.
    #[serde(default)]
    pub seed_population: Option<SeedPopulation>,
    /// How the learned behaviours' controllers are chosen: the paper's GA (the default, left out of a saved
    /// configuration so that it reads as before) or the calibrated learning.
    #[serde(default, skip_serializing_if = "Method::is_ga")]
    pub method: Method,
}

/// How the learned behaviours' controllers are chosen.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The paper's GA: every run evaluates an individual, the generation is bred from their fitness.
    #[default]
    Ga,
    /// The calibrated learning (off the paper's path): the robot fits its own motion model from the monitor's
    /// frames, learns the consequents in that model, and deploys what it learned when its on-line runs do not
    /// score worse than the controller in use.
    Calibrated(CalibratedConfig),
}

impl Method {
    /// Whether this is the paper's GA.
    #[must_use]
    pub fn is_ga(&self) -> bool {
        matches!(self, Method::Ga)
    }
}

/// The settings of the calibrated learning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibratedConfig {
    /// Control periods the calibration walk spends on each walking command before the first run (30: 3 s each, 18
    /// s in all), so that the first model knows every command, also those the first controllers rarely send.
    pub walk_periods: u32,
    /// After which of a behaviour's generations (counted from 1) the model is fitted again from everything seen so
    /// far and the behaviour learned in it again (from the controller in use).
    pub refits: Vec<usize>,
    /// The first search, before any on-line run, from the GA's first random individual.
    pub first_search: ModelSearch,
    /// Every later search, from the controller in use; each from starts of its own (its first seed moved on by
    /// 100 000 per search), so that no search inherits a fit to an earlier one's starts.
    pub search: ModelSearch,
    /// The last refit's search, from more starts than the others: it decides the controller the learning ends
    /// with, and at 100 starts a search tells 99 % from 100 % by a single run, so it drifts among near-equal
    /// controllers on the fitness alone.
    #[serde(default = "default_last_search")]
    pub last_search: ModelSearch,
    /// A later search's find becomes a challenger only if it also beats the controller in use from this many
    /// other starts in the model (held out from every search); 0 skips the check.
    #[serde(default = "default_validation_starts")]
    pub validation_starts: usize,
}

/// The most starts a search in the model may take (each a whole run in the model).
pub const MAX_MODEL_STARTS: usize = 100_000;

impl CalibratedConfig {
    /// Whether the refit after generation `done` is the last of a learning of `generations` generations (the
    /// latest refit that still comes before the learning's end), which searches with `last_search`.
    #[must_use]
    pub fn is_last_refit(&self, done: usize, generations: usize) -> bool {
        self.refits.iter().filter(|&&r| r < generations).max() == Some(&done)
    }

    /// Why these settings cannot be used, if they cannot.
    ///
    /// # Errors
    ///
    /// The reason, naming the setting.
    pub fn check(&self) -> Result<(), String> {
        for (name, search) in [
            ("first_search", &self.first_search),
            ("search", &self.search),
            ("last_search", &self.last_search),
        ] {
            if search.starts == 0 || search.starts > MAX_MODEL_STARTS {
                return Err(format!(
                    "{name}.starts must be within 1..={MAX_MODEL_STARTS}"
                ));
            }
            if search.threads == 0 || search.threads > 256 {
                return Err(format!("{name}.threads must be within 1..=256"));
            }
        }
        if self.validation_starts > MAX_MODEL_STARTS {
            return Err(format!(
                "validation_starts must be at most {MAX_MODEL_STARTS}"
            ));
        }
        if self.refits.contains(&0) {
            return Err("refits count generations from 1".into());
        }
        if self.walk_periods > 10_000 {
            return Err(
                "walk_periods must be at most 10 000 (1 000 s of walking per command)".into(),
            );
        }
        Ok(())
    }
}

/// The held-out starts a challenger must win in the model.
fn default_validation_starts() -> usize {
    200
}

/// The last refit's search: 400 starts of its own, up to 2 sweeps.
fn default_last_search() -> ModelSearch {
    ModelSearch {
        starts: 400,
        first_seed: 7_000_000,
        max_sweeps: 2,
        threads: 2,
    }
}

impl Default for CalibratedConfig {
    fn default() -> Self {
        CalibratedConfig {
            walk_periods: 30,
            refits: vec![1, 2, 4, 8],
            first_search: ModelSearch {
                starts: 30,
                first_seed: 5_000_000,
                max_sweeps: 4,
                threads: 2,
            },
            search: ModelSearch {
                starts: 100,
                first_seed: 6_000_000,
                max_sweeps: 2,
                threads: 2,
            },
            last_search: default_last_search(),
            validation_starts: default_validation_starts(),
        }
    }
}

impl Default for LearningConfig {
    fn default() -> Self {
        LearningConfig {
            seed: 2003,
            ga: GaConfig::default(),
            generations: 30,
            runs_per_individual: 1,
            schedule: Schedule::Alternating,
            max_run_time_s: 30.0,
            targets: default_targets(),
            ball_near_mm: 250.0,
            target_near_mm: 150.0,
            obstacle_range_mm: 200.0,
            detection_retries: 5,
            placement_margin_mm: 300.0,
            episode_starts: EpisodeStarts::Independent,
            search: SearchConfig::default(),
            avoid: AvoidConfig::default(),
            behaviours: Behaviours::paper_default().file().clone(),
            evaluation: Evaluation::Paper,
            seed_population: None,
            method: Method::Ga,
        }
    }
}

/// The largest population a learning accepts (the paper's is 10).
pub const MAX_POPULATION: usize = 10_000;

/// The most generations a learning accepts (the paper's are 30).
pub const MAX_GENERATIONS: usize = 1_000_000;

/// The most runs per individual a learning accepts (the paper's is 1).
pub const MAX_RUNS_PER_INDIVIDUAL: usize = 10_000;

/// The longest run a learning accepts, in seconds of simulated time (the paper's T is *assumed* 30 s).
pub const MAX_RUN_TIME_S: f64 = 3600.0;

/// The shortest maximum run time taken, in seconds: a run shorter than a second (ten of the paper's control periods)
/// ends before a behaviour can do anything, so every run would time out unseen.
pub const MIN_RUN_TIME_S: f64 = 1.0;

/// The most detection retries a learning accepts (each is one control period).
pub const MAX_DETECTION_RETRIES: u32 = 1_000;

/// The paper's one run per individual (and what a checkpoint written before the setting existed means).
fn one_run() -> usize {
    1
}

/// Four targets spread over the pitch, one in each quarter, 1000 mm from the halfway line and 700 mm from the
/// centre line.
#[must_use]
pub fn default_targets() -> Vec<Point2<f64>> {
    vec![
        Point2::new(1000.0, 700.0),
        Point2::new(-1000.0, 700.0),
        Point2::new(-1000.0, -700.0),
        Point2::new(1000.0, -700.0),
    ]
}

impl LearningConfig {
    /// The thresholds of p3 and p4.
    #[must_use]
    pub fn nearness(&self) -> Nearness {
        Nearness {
            ball_near_mm: self.ball_near_mm,
            target_near_mm: self.target_near_mm,
        }
    }

    /// Checks the settings that depend on the world's pitch (known once the monitor says it): every
    /// position-reaching target inside the field (one off the pitch can never be reached, so every run would
    /// score 0), and an episodic placement margin that leaves room to place anything.
    ///
    /// # Errors
    ///
    /// [`ClientError::InvalidConfig`] naming `targets` and the first target outside, or `placement_margin_mm`.
    pub fn check_pitch(&self, pitch: &sim::Pitch) -> Result<(), ClientError> {
        let (half_length, half_width) = (pitch.length / 2.0, pitch.width / 2.0);
        if let Some(target) = self
            .targets
            .iter()
            .find(|target| !pitch.in_field(**target, 0.0))
        {
            return Err(ClientError::InvalidConfig {
                field: "targets",
                reason: format!(
                    "({}, {}) mm is off the pitch (its field spans x ±{half_length} mm, y ±{half_width} mm): no run \
                     could reach it",
                    target.x, target.y
                ),
            });
        }
        if self.schedule.needs_placement()
            && self.placement_margin_mm >= half_length.min(half_width)
        {
            return Err(ClientError::InvalidConfig {
                field: "placement_margin_mm",
                reason: format!(
                    "{} mm leaves no room on a {} × {} mm field",
                    self.placement_margin_mm, pitch.length, pitch.width
                ),
            });
        }
        Ok(())
    }

    /// Checks the settings and the behaviours file.
    ///
    /// # Errors
    ///
    /// [`ClientError::InvalidConfig`] naming the first bad setting, [`ClientError::Ga`] for bad GA settings,
    /// [`ClientError::Behaviours`] for a bad behaviours file.
    pub fn validate(&self) -> Result<Behaviours, ClientError> {
        let invalid = |field: &'static str, reason: &str| {
            Err(ClientError::InvalidConfig {
                field,
                reason: reason.into(),
            })
        };
        self.ga.validate()?;
        // Bounds far above any learning a robot could run, so that a slip of the keyboard is an error rather than
        // an allocation abort, an overflow or a run that never ends.
        if self.ga.population_size > MAX_POPULATION {
            return invalid(
                "population_size",
                &format!(
                    "must be at most {MAX_POPULATION} (one robot run per individual and generation)"
                ),
            );
        }
        if self.generations == 0 {
            return invalid("generations", "must be at least 1");
        }
        if self.generations > MAX_GENERATIONS {
            return invalid("generations", &format!("must be at most {MAX_GENERATIONS}"));
        }
        if self.runs_per_individual == 0 {
            return invalid("runs_per_individual", "must be at least 1");
        }
        if self.runs_per_individual > MAX_RUNS_PER_INDIVIDUAL {
            return invalid(
                "runs_per_individual",
                &format!("must be at most {MAX_RUNS_PER_INDIVIDUAL}"),
            );
        }
        if self.detection_retries > MAX_DETECTION_RETRIES {
            return invalid(
                "detection_retries",
                &format!("must be at most {MAX_DETECTION_RETRIES}"),
            );
        }
        if self.episode_starts == EpisodeStarts::Shared && !self.schedule.needs_placement() {
            return invalid(
                "episode_starts",
                "shared starts need the episodic schedule (the others never place anything)",
            );
        }
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !(MIN_RUN_TIME_S..=MAX_RUN_TIME_S).contains(&self.max_run_time_s) {
            return invalid(
                "max_run_time_s",
                &format!(
                    "must be a number of seconds from {MIN_RUN_TIME_S} (a run of ten control periods) to \
                     {MAX_RUN_TIME_S} (one hour)"
                ),
            );
        }
        if self.targets.is_empty()
            || self
                .targets
                .iter()
                .any(|t| !(t.x.is_finite() && t.y.is_finite()))
        {
            return invalid(
                "targets",
                "must hold at least one point with finite coordinates",
            );
        }
        for (field, value) in [
            ("ball_near_mm", self.ball_near_mm),
            ("target_near_mm", self.target_near_mm),
            ("obstacle_range_mm", self.obstacle_range_mm),
        ] {
            if !positive(value) {
                return invalid(field, "must be a positive distance in mm");
            }
        }
        if !(self.placement_margin_mm.is_finite() && self.placement_margin_mm >= 0.0) {
            return invalid("placement_margin_mm", "must be a distance of at least 0 mm");
        }
        let behaviours = Behaviours::from_file(self.behaviours.clone())?;
        if let Method::Calibrated(calibrated) = &self.method {
            if let Err(reason) = calibrated.check() {
                return invalid("method", &reason);
            }
            if self.runs_per_individual != 1 {
                return invalid(
                    "runs_per_individual",
                    "the calibrated learning tries one controller per run (its generations alternate two)",
                );
            }
        }
        if let Some(seed) = &self.seed_population {
            for behaviour in LearnedBehaviour::ALL {
                let Some(population) = &seed.populations[behaviour] else {
                    continue;
                };
                if population.len() != self.ga.population_size {
                    return invalid("seed_population", "must hold population-size chromosomes");
                }
                if let Err(reason) = check_fits(population, behaviour, &behaviours) {
                    return invalid("seed_population", &reason);
                }
            }
        }
        Ok(behaviours)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_is_valid_and_the_papers() {
        let config = LearningConfig::default();
        config.validate().unwrap();
        assert_eq!((config.ga.population_size, config.generations), (10, 30));
        assert_eq!(config.schedule.learned(), LearnedBehaviour::ALL);
    }

    fn check_refused(edit: impl FnOnce(&mut LearningConfig), field: &str) {
        let mut config = LearningConfig::default();
        edit(&mut config);
        let error = config.validate().expect_err(field).to_string();
        assert!(error.contains(field), "{error} should name {field}");
    }

    #[test]
    fn bad_settings_are_refused_by_name() {
        check_refused(|c| c.generations = 0, "generations");
        check_refused(|c| c.runs_per_individual = 0, "runs_per_individual");
        check_refused(
            |c| c.episode_starts = EpisodeStarts::Shared,
            "episode_starts",
        );
        check_refused(|c| c.max_run_time_s = 0.0, "max_run_time_s");
        check_refused(|c| c.max_run_time_s = 0.0001, "from 1 (a run of ten");
        check_refused(|c| c.max_run_time_s = f64::NAN, "max_run_time_s");
        check_refused(|c| c.targets.clear(), "targets");
        check_refused(|c| c.targets[0].x = f64::NAN, "targets");
        check_refused(|c| c.ball_near_mm = -1.0, "ball_near_mm");
        check_refused(
            |c| c.placement_margin_mm = f64::INFINITY,
            "placement_margin_mm",
        );
        check_refused(|c| c.ga.population_size = 0, "population_size");
    }

    #[test]
    fn absurd_settings_are_refused_by_name_with_their_bound() {
        check_refused(|c| c.max_run_time_s = 1e308, "to 3600 (one hour)");
        check_refused(|c| c.max_run_time_s = 1e308, "max_run_time_s");
        check_refused(|c| c.ga.population_size = 1_000_000_000, "population_size");
        check_refused(|c| c.ga.population_size = 1_000_000_000, "at most 10000");
        check_refused(|c| c.generations = usize::MAX, "generations");
        check_refused(
            |c| c.runs_per_individual = usize::MAX,
            "runs_per_individual",
        );
        check_refused(|c| c.detection_retries = u32::MAX, "detection_retries");
        // The bounds themselves are allowed.
        let mut config = LearningConfig {
            max_run_time_s: MAX_RUN_TIME_S,
            generations: MAX_GENERATIONS,
            ..LearningConfig::default()
        };
        config.ga.population_size = MAX_POPULATION;
        config.validate().unwrap();
    }

    #[test]
    fn targets_off_the_pitch_are_refused_naming_the_target() {
        let pitch = sim::Pitch::default();
        LearningConfig::default().check_pitch(&pitch).unwrap();
        let mut config = LearningConfig::default();
        config.targets.push(Point2::new(2500.0, 0.0));
        let error = config.check_pitch(&pitch).unwrap_err().to_string();
        assert!(
            error.contains("targets") && error.contains("(2500, 0)"),
            "{error}"
        );
        let config = LearningConfig {
            schedule: Schedule::Episodic { behaviour: None },
            placement_margin_mm: 1500.0,
            ..LearningConfig::default()
        };
        let error = config.check_pitch(&pitch).unwrap_err().to_string();
        assert!(error.contains("placement_margin_mm"), "{error}");
    }

    #[test]
    fn schedules_say_what_they_learn() {
        let alone = Schedule::Alone {
            behaviour: LearnedBehaviour::PositionReaching,
        };
        assert_eq!(alone.learned(), [LearnedBehaviour::PositionReaching]);
        assert!(!alone.needs_placement());
        assert!(Schedule::Episodic { behaviour: None }.needs_placement());
        assert_eq!(Schedule::Episodic { behaviour: None }.learned().len(), 2);
    }
}
