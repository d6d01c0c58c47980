//! What an experiment runs: the methods compared, the conditions (schedule and disturbance), the seeds, the
//! budget and the tests.

use std::str::FromStr;

use ga::{GaConfig, Mutation, Selection};
use serde::{Deserialize, Serialize};
use sim::WorldConfig;

use crate::error::ExperimentError;
use robot_client::learning::{LearningConfig, Schedule};

/// A way of choosing the consequents of a learned behaviour's rules.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The paper's GA: roulette selection, one-point crossover, per-gene mutation, one elite (the learning's
    /// [`GaConfig`]).
    Ga,
    /// The same GA with tournament selection instead of roulette.
    GaTournament,
    /// Random search: every individual a uniformly random chromosome (the GA with p_c 0, p_m 1 and no elite, so
    /// no offspring inherits anything); the best ever is kept.
    RandomSearch,
    /// The hand-written FLC ([`hand_written_consequents`](robot_client::layers::behaviour::hand_written_consequents)), run as many times as the others are evaluated.
    HandWritten,
}

impl Method {
    /// Every method, in the order the table lists them.
    pub const ALL: [Method; 4] = [
        Method::Ga,
        Method::GaTournament,
        Method::RandomSearch,
        Method::HandWritten,
    ];

    /// The method's name in files and on the command line (`ga`, `ga_tournament`, `random_search`,
    /// `hand_written`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Method::Ga => "ga",
            Method::GaTournament => "ga_tournament",
            Method::RandomSearch => "random_search",
            Method::HandWritten => "hand_written",
        }
    }

    /// The method's name in tables and figures.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Method::Ga => "GA, roulette (paper)",
            Method::GaTournament => "GA, tournament",
            Method::RandomSearch => "random search",
            Method::HandWritten => "hand-written FLC",
        }
    }

    /// The GA settings that make the engine behave as this method, from the learning's `base` settings.
    pub(crate) fn ga_config(self, base: GaConfig, tournament_size: usize) -> GaConfig {
        match self {
            Method::Ga => base,
            Method::GaTournament => GaConfig {
                selection: Selection::Tournament {
                    size: tournament_size,
                },
                ..base
            },
            // Every gene of every offspring redrawn: nothing inherited, whatever the learning's GA options.
            Method::RandomSearch => GaConfig {
                crossover_probability: 0.0,
                mutation_probability: 1.0,
                mutation: Mutation::PerGene,
                elite_count: 0,
                ..base
            },
            Method::HandWritten => GaConfig {
                crossover_probability: 0.0,
                mutation_probability: 0.0,
                ..base
            },
        }
    }
}

impl FromStr for Method {
    type Err = String;

    fn from_str(text: &str) -> Result<Method, String> {
        Method::ALL
            .into_iter()
            .find(|method| method.name() == text.replace('-', "_"))
            .ok_or_else(|| {
                format!(
                    "unknown method `{text}` (expected one of ga, ga_tournament, random_search, hand_written)"
                )
            })
    }
}

/// The paper's real-robot troubles, raised for the robustness study: the overhead camera's noise and missed
/// detections, the walk's slips, and the onboard camera's missed sightings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Disturbance {
    /// The monitor's position noise, std per axis, in mm (default 30; the world's default is 10).
    pub camera_position_std_mm: f64,
    /// The monitor's heading noise, std in degrees (default 6; the world's default is 2).
    pub camera_heading_std_deg: f64,
    /// The probability of a missed detection per object per monitor frame (default 0.15; the world's 0.02).
    pub miss_probability: f64,
    /// The probability of a slip per control period (default 0.10; the world's 0.02).
    pub slip_probability: f64,
    /// The probability that the robot's own camera misses a ball in view, per control period (default 0.20; the
    /// world's 0.05).
    #[serde(default = "raised_ball_miss_probability")]
    pub ball_miss_probability: f64,
}

fn raised_ball_miss_probability() -> f64 {
    0.20
}

impl Default for Disturbance {
    fn default() -> Self {
        Disturbance {
            camera_position_std_mm: 30.0,
            camera_heading_std_deg: 6.0,
            miss_probability: 0.15,
            slip_probability: 0.10,
            ball_miss_probability: raised_ball_miss_probability(),
        }
    }
}

impl Disturbance {
    /// `world` with these troubles instead of its own.
    #[must_use]
    pub fn apply(&self, world: &WorldConfig) -> WorldConfig {
        let mut world = world.clone();
        world.camera.position_std_mm = self.camera_position_std_mm;
        world.camera.heading_std = self.camera_heading_std_deg.to_radians();
        world.camera.miss_probability = self.miss_probability;
        world.motion.slip.probability = self.slip_probability;
        world.onboard.ball_miss_probability = self.ball_miss_probability;
        world
    }
}

/// One experimental condition: a schedule, with the world's troubles as they are or raised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Condition {
    /// How runs follow one another (the paper's alternating embodied schedule, or episodic random placement).
    pub schedule: Schedule,
    /// Whether the [`Disturbance`] is applied.
    pub disturbed: bool,
}

impl Condition {
    /// The condition's name in files: the schedule (`alternating`, `episodic`, `alone_<behaviour>`, …), with
    /// `_disturbed` appended when the troubles are raised.
    #[must_use]
    pub fn name(&self) -> String {
        let schedule = match self.schedule {
            Schedule::Alternating => "alternating".to_owned(),
            Schedule::Alone { behaviour } => format!("alone_{behaviour}"),
            Schedule::Episodic { behaviour: None } => "episodic".to_owned(),
            Schedule::Episodic {
                behaviour: Some(behaviour),
            } => format!("episodic_{behaviour}"),
        };
        if self.disturbed {
            format!("{schedule}_disturbed")
        } else {
            schedule
        }
    }

    /// The condition in words, for headings and figure titles.
    #[must_use]
    pub fn title(&self) -> String {
        let schedule = match self.schedule {
            Schedule::Alternating => "alternating embodied schedule (paper)".to_owned(),
            Schedule::Alone { behaviour } => format!("{behaviour} alone"),
            Schedule::Episodic { behaviour: None } => "episodic schedule".to_owned(),
            Schedule::Episodic {
                behaviour: Some(behaviour),
            } => format!("episodic schedule, {behaviour} only"),
        };
        if self.disturbed {
            format!("{schedule}, raised noise")
        } else {
            schedule
        }
    }
}

/// Everything the experiment does (serialised into a plan's `plan.json`, so that `report` knows the settings).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentConfig {
    /// Seeds per method and condition (S); seed `first_seed + i` seeds both the client and the world of the
    /// `i`th learning, the same for every method.
    pub seeds: usize,
    /// The first seed.
    pub first_seed: u64,
    /// The learning's settings (GA, generations, maximum run time, thresholds); its `seed` and `schedule` are
    /// replaced per learning and its `ga` is adapted per [`Method`].
    pub learning: LearningConfig,
    /// The simulated world at its default troubles.
    pub world: WorldConfig,
    /// The schedules compared.
    pub schedules: Vec<Schedule>,
    /// The methods compared.
    pub methods: Vec<Method>,
    /// The robustness study: when given, every schedule runs a second time under this disturbance.
    pub disturbance: Option<Disturbance>,
    /// Random starts each best controller is tested from.
    pub test_starts: usize,
    /// The test starts' seeds are `test_seed + k`, the same for every method and seed.
    pub test_seed: u64,
    /// Random starts that choose the tested controller; 0 tests the learning's best-scoring individual.
    ///
    /// With V > 0 the best individual of every generation is run from the same V validation starts and the one
    /// with the best mean fitness there is tested. This is not the paper's rule: a learning's best score is the
    /// luckiest of many noisy evaluations, and with shared starts a whole generation scores high when its starts
    /// are easy.
    pub validation_starts: usize,
    /// The validation starts' seeds are `validation_seed + k`, apart from the test starts.
    pub validation_seed: u64,
    /// Contestants per tournament for [`Method::GaTournament`].
    pub tournament_size: usize,
    /// Worker threads; 0 uses `std::thread::available_parallelism`.
    pub threads: usize,
}

impl Default for ExperimentConfig {
    /// The paper's setting (population 10, p_c 0.2, p_m 0.1, 30 generations) over 10 seeds, every method, both
    /// schedules, with the robustness study, 100 test starts.
    fn default() -> Self {
        ExperimentConfig {
            seeds: 10,
            first_seed: 1,
            learning: LearningConfig::default(),
            world: WorldConfig::default(),
            schedules: vec![
                Schedule::Alternating,
                Schedule::Episodic { behaviour: None },
            ],
            methods: Method::ALL.to_vec(),
            disturbance: Some(Disturbance::default()),
            test_starts: 100,
            test_seed: 1_000_000,
            validation_starts: 0,
            validation_seed: 2_000_000,
            tournament_size: 2,
            threads: 0,
        }
    }
}

impl ExperimentConfig {
    /// The conditions, in order: each schedule as it is, then (with a disturbance) each schedule disturbed.
    #[must_use]
    pub fn conditions(&self) -> Vec<Condition> {
        let plain = self.schedules.iter().map(|&schedule| Condition {
            schedule,
            disturbed: false,
        });
        let disturbed = self
            .disturbance
            .iter()
            .flat_map(|_| self.schedules.iter())
            .map(|&schedule| Condition {
                schedule,
                disturbed: true,
            });
        plain.chain(disturbed).collect()
    }

    /// The world of `condition`.
    #[must_use]
    pub fn world_of(&self, condition: Condition) -> WorldConfig {
        match (condition.disturbed, &self.disturbance) {
            (true, Some(disturbance)) => disturbance.apply(&self.world),
            _ => self.world.clone(),
        }
    }

    /// Checks the settings.
    ///
    /// # Errors
    ///
    /// [`ExperimentError::InvalidConfig`] for no seeds, schedules or methods, no test starts, more seeds than
    /// [`MAX_SEEDS`] or test or validation starts than [`MAX_TEST_STARTS`], a tournament of 0, a seed range that
    /// overflows, or validation starts that overlap the test starts; any error of
    /// [`LearningConfig::validate`] under each schedule, or of the world's validation, also under the disturbance.
    pub fn validate(&self) -> Result<(), ExperimentError> {
        let invalid = |field: &'static str, reason: &str| {
            Err(ExperimentError::InvalidConfig {
                field,
                reason: reason.into(),
            })
        };
        check_seeds(self.seeds, self.first_seed)?;
        if self.schedules.is_empty() {
            return invalid("schedules", "must name at least one schedule");
        }
        if self.methods.is_empty() {
            return invalid("methods", "must name at least one method");
        }
        check_test_starts(self.test_starts, self.test_seed)?;
        if self.validation_starts > MAX_TEST_STARTS {
            return Err(ExperimentError::InvalidConfig {
                field: "validation_starts",
                reason: format!("must be within 0..={MAX_TEST_STARTS}"),
            });
        }
        let tests = self.test_seed..self.test_seed + self.test_starts as u64;
        let Some(validation_end) = self
            .validation_seed
            .checked_add(self.validation_starts as u64)
        else {
            return invalid("validation_seed", "the validation seed range overflows u64");
        };
        if self.validation_starts > 0
            && self.validation_seed < tests.end
            && tests.start < validation_end
        {
            return invalid(
                "validation_seed",
                "the validation starts must not overlap the test starts",
            );
        }
        if self.tournament_size == 0 {
            return invalid("tournament_size", "must be at least 1");
        }
        // The learning runs under each schedule in turn (its own `schedule` field is not used), so it is checked
        // under each: shared starts, say, are valid with the episodic schedule only.
        for schedule in &self.schedules {
            LearningConfig {
                schedule: *schedule,
                ..self.learning.clone()
            }
            .validate()?;
        }
        for condition in self.conditions() {
            self.world_of(condition).validate()?;
        }
        Ok(())
    }

    pub(crate) fn thread_count(&self, jobs: usize) -> usize {
        thread_count(self.threads, jobs)
    }
}

/// Worker threads for `jobs` jobs: `threads`, or with 0 every core, and never more than the jobs.
pub(crate) fn thread_count(threads: usize, jobs: usize) -> usize {
    let available = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    let threads = if threads == 0 { available } else { threads };
    threads.clamp(1, jobs.max(1))
}

/// The most seeds an experiment takes per method and condition: each is a learning of its own (minutes of work),
/// so ten thousand is beyond any study, and the plan's job list (one job per seed, method and condition) stays
/// small enough to hold.
pub const MAX_SEEDS: usize = 10_000;

/// The most test or validation starts per controller: each is a whole run, so a million is hours per controller
/// and a figure to ±0.05 %; the starts are drawn and held at once.
pub const MAX_TEST_STARTS: usize = 1_000_000;

/// Refuses no seeds, more than [`MAX_SEEDS`], or a seed range beyond `u64`.
pub(crate) fn check_seeds(seeds: usize, first_seed: u64) -> Result<(), ExperimentError> {
    if seeds == 0 || seeds > MAX_SEEDS {
        return Err(ExperimentError::InvalidConfig {
            field: "seeds",
            reason: format!("must be within 1..={MAX_SEEDS}"),
        });
    }
    let last_first = u64::MAX - seeds as u64;
    if first_seed > last_first {
        return Err(ExperimentError::InvalidConfig {
            field: "first_seed",
            reason: format!(
                "must be at most {last_first} with {seeds} seeds (the seed range overflows u64)"
            ),
        });
    }
    Ok(())
}

/// Refuses no test starts, more than [`MAX_TEST_STARTS`], or a test seed range beyond `u64`.
pub(crate) fn check_test_starts(test_starts: usize, test_seed: u64) -> Result<(), ExperimentError> {
    if test_starts == 0 || test_starts > MAX_TEST_STARTS {
        return Err(ExperimentError::InvalidConfig {
            field: "test_starts",
            reason: format!("must be within 1..={MAX_TEST_STARTS}"),
        });
    }
    let last_first = u64::MAX - test_starts as u64;
    if test_seed > last_first {
        return Err(ExperimentError::InvalidConfig {
            field: "test_seed",
            reason: format!(
                "must be at most {last_first} with {test_starts} test starts (the test seed range overflows u64)"
            ),
        });
    }
    Ok(())
}
