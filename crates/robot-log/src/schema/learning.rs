//! The learning's own messages (`/learning/…` topics), in the paper's units, with JSON Schemas derived by
//! `schemars`.
//!
//! The schemas follow the Foxglove viewer's rules (which the tests check, `schema/viewer.rs`): one `type` per
//! field, no `$ref`, no map without its `properties`. So an absent value is left out of the message, never `null`:
//! every `Option` field is `#[serde(default, skip_serializing_if = "Option::is_none")]` (not required in the schema)
//! with the schema of its inner type (`#[schemars(with = …)]`), and reading still accepts the `null` of older logs.

use std::borrow::Cow;
use std::collections::BTreeMap;

use ga::GenerationStats;
use schemars::{JsonSchema, Schema, SchemaGenerator, json_schema};
use serde::{Deserialize, Serialize};
use sim::Pose;

use super::{Time, rounded};
use robot_client::layers::behaviour::{
    BALL_CHASING_INPUTS, Behaviour, LearnedBehaviour, POSITION_REACHING_INPUTS,
};
use robot_client::learning::{ControlPeriodRecord, RefitRecord, RunRecord};

/// A pose on the pitch in the paper's units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PoseMm {
    /// x, towards the opponent goal, in mm.
    pub x_mm: f64,
    /// y, to the left, in mm.
    pub y_mm: f64,
    /// The heading, counter-clockwise from +x, in degrees.
    pub heading_deg: f64,
}

/// The learning's own numbers (mm, degrees, the behaviours' inputs) are logged to 1e-3 of their unit.
pub(crate) const OWN_SCALE: f64 = 1e3;

impl From<Pose> for PoseMm {
    fn from(pose: Pose) -> PoseMm {
        PoseMm {
            x_mm: rounded(pose.position.x, OWN_SCALE),
            y_mm: rounded(pose.position.y, OWN_SCALE),
            heading_deg: rounded(pose.heading.to_degrees(), OWN_SCALE),
        }
    }
}

impl PoseMm {
    /// Back to a `sim::Pose` (mm, rad).
    #[must_use]
    pub fn to_pose(self) -> Pose {
        Pose::new(self.x_mm, self.y_mm, self.heading_deg.to_radians())
    }
}

/// A point on the pitch, in mm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PointMm {
    /// x, towards the opponent goal, in mm.
    pub x_mm: f64,
    /// y, to the left, in mm.
    pub y_mm: f64,
}

/// What the robot's own sensors reported after a control period.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ReadingsMessage {
    /// Whether the onboard camera saw the ball.
    pub ball_seen: bool,
    /// The ball's distance, in mm, when seen (absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub ball_distance_mm: Option<f64>,
    /// The ball's bearing relative to the heading, positive to the left, in degrees, when seen (absent
    /// otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub ball_bearing_deg: Option<f64>,
    /// The opponent goal's bearing relative to the heading, in degrees.
    pub goal_bearing_deg: f64,
    /// The infrared range ahead, in mm, when something is in range (absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub infrared_range_mm: Option<f64>,
    /// Whether the body bumped into something during the period.
    pub bumped: bool,
}

/// One control period of the robot (topic `/learning/control_period`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ControlPeriodMessage {
    /// The simulation time after the period.
    pub timestamp: Time,
    /// The world's step after the period.
    pub step: u64,
    /// The behaviour that chose the command (`ball_searching`, `ball_chasing`, `position_reaching`,
    /// `obstacle_avoiding`).
    pub behaviour: Cow<'static, str>,
    /// The walking command executed (`move_forward`, `left_forward`, `right_forward`, `left_turn`, `right_turn`,
    /// `stop`).
    pub command: Cow<'static, str>,
    /// The command's index in the paper's order (0 move forward … 5 stop), for plotting.
    pub command_index: u8,
    /// The behaviour's feature states by input name (mm and degrees); empty for the heuristics.
    #[schemars(schema_with = "inputs_schema")]
    pub inputs: BTreeMap<Cow<'static, str>, f64>,
    /// The onboard readings after the period.
    pub readings: ReadingsMessage,
    /// The robot's pose as the monitor reported it, when the robot asked in this period (absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "PoseMm")]
    pub monitor_pose: Option<PoseMm>,
}

/// The schema of a period's inputs: an object whose properties are every learned behaviour's input names, none
/// required (a period holds one behaviour's, or none). The viewer needs the names: it reads an object only through
/// its `properties`, and refuses a map; no other key is allowed, so a behaviour whose inputs are not listed here
/// fails the validation of its messages.
fn inputs_schema(_generator: &mut SchemaGenerator) -> Schema {
    let properties: serde_json::Map<String, serde_json::Value> = BALL_CHASING_INPUTS
        .iter()
        .chain(&POSITION_REACHING_INPUTS)
        .map(|name| ((*name).to_owned(), serde_json::json!({"type": "number"})))
        .collect();
    json_schema!({
        "type": "object",
        "properties": properties,
        "additionalProperties": false,
    })
}

impl From<&ControlPeriodRecord> for ControlPeriodMessage {
    fn from(record: &ControlPeriodRecord) -> ControlPeriodMessage {
        let names: &[&str] = match record.behaviour {
            Behaviour::BallChasing => &BALL_CHASING_INPUTS,
            Behaviour::PositionReaching => &POSITION_REACHING_INPUTS,
            Behaviour::BallSearching | Behaviour::ObstacleAvoiding => &[],
        };
        let inputs = names
            .iter()
            .zip(&record.inputs)
            .map(|(name, value)| (Cow::Borrowed(*name), rounded(*value, OWN_SCALE)))
            .collect();
        let r = &record.readings;
        ControlPeriodMessage {
            timestamp: Time::from_ns(record.time_ns),
            step: record.step,
            behaviour: Cow::Borrowed(record.behaviour.name()),
            command: Cow::Borrowed(record.command.name()),
            command_index: record.command.index() as u8,
            inputs,
            readings: ReadingsMessage {
                ball_seen: r.ball.is_some(),
                ball_distance_mm: r.ball.map(|ball| rounded(ball.distance, OWN_SCALE)),
                ball_bearing_deg: r
                    .ball
                    .map(|ball| rounded(ball.bearing.to_degrees(), OWN_SCALE)),
                goal_bearing_deg: rounded(r.goal_bearing.to_degrees(), OWN_SCALE),
                infrared_range_mm: r.infrared_range.map(|range| rounded(range, OWN_SCALE)),
                bumped: r.bumped,
            },
            monitor_pose: record.monitor_pose.map(PoseMm::from),
        }
    }
}

/// A run's fitness and its three factors (paper 4.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FitnessMessage {
    /// f, the product of the three factors, in [0, 1].
    pub value: f64,
    /// 1 − d/3000 mm, clamped to [0, 1].
    pub distance_factor: f64,
    /// 1 − a/180°, clamped to [0, 1].
    pub angle_factor: f64,
    /// 1 − t/T, clamped to [0, 1].
    pub time_factor: f64,
    /// The final distance d to the ball or target, in mm.
    pub distance_mm: f64,
    /// The final angle a to the ball or target, in degrees.
    pub angle_deg: f64,
    /// The time spent t, in seconds.
    pub time_s: f64,
}

/// One scored run of a learned behaviour: one evaluation of one individual (topic `/learning/run`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RunMessage {
    /// The simulation time the run was scored at: its end (`end_time_ns`), or a period or two later when the
    /// monitor missed the robot or its goal then and was asked again.
    pub timestamp: Time,
    /// `ball_chasing` or `position_reaching`.
    pub behaviour: String,
    /// The individual's generation, from 0.
    pub generation: usize,
    /// The individual's index in its population.
    pub individual: usize,
    /// Which of the individual's runs this was, from 0 (always 0 with the paper's one run per individual).
    #[serde(default)]
    pub trial: usize,
    /// The run's number among its behaviour's scored runs, from 0: `(generation × population + individual) ×
    /// runs per individual + trial`, so that the runs count up generation by generation (the x axis of a plot of
    /// the fitness run by run), and a resumed learning's later log goes on counting. Absent in logs written
    /// before it was.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "usize")]
    pub run_index: Option<usize>,
    /// The chromosome: the consequent (walking-command singleton index) of each rule.
    pub chromosome: Vec<usize>,
    /// This run's fitness with its three factors.
    pub fitness: FitnessMessage,
    /// The fitness the GA was told for the individual (the mean over its runs), present on its last run only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub individual_fitness: Option<f64>,
    /// Why the run ended (`ball_reached`, `target_reached`, `timed_out`, `obstacle`).
    pub end: String,
    /// The robot's pose at the start, as the monitor reported it (absent if it was missed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "PoseMm")]
    pub start_pose: Option<PoseMm>,
    /// The robot's pose at the end, as the monitor reported it.
    pub end_pose: PoseMm,
    /// What the run went for: the ball at the end, or the target.
    pub goal: PointMm,
    /// The simulation time at the start, in nanoseconds.
    pub start_time_ns: u64,
    /// The simulation time at the end, in nanoseconds.
    pub end_time_ns: u64,
}

/// How runs are numbered: the population size and the runs per individual of the learning.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunNumbering {
    /// Individuals per generation.
    pub population_size: usize,
    /// Runs per individual.
    pub runs_per_individual: usize,
}

impl RunNumbering {
    /// The number of `record` among its behaviour's scored runs, from 0.
    #[must_use]
    pub fn index(self, record: &RunRecord) -> usize {
        (record.generation * self.population_size + record.individual) * self.runs_per_individual
            + record.trial
    }
}

impl RunMessage {
    /// The message of `record`, numbered by `numbering` when it is known (the learning's configuration).
    #[must_use]
    pub fn new(record: &RunRecord, numbering: Option<RunNumbering>) -> RunMessage {
        let f = &record.fitness;
        RunMessage {
            timestamp: Time::from_ns(record.end_time_ns),
            behaviour: record.behaviour.name().to_owned(),
            generation: record.generation,
            individual: record.individual,
            trial: record.trial,
            run_index: numbering.map(|numbering| numbering.index(record)),
            chromosome: record.chromosome.genes().to_vec(),
            fitness: FitnessMessage {
                value: f.value,
                distance_factor: f.distance_factor,
                angle_factor: f.angle_factor,
                time_factor: f.time_factor,
                distance_mm: f.distance_mm,
                angle_deg: f.angle_deg,
                time_s: f.time_s,
            },
            individual_fitness: record.individual_fitness,
            end: serde_json::to_value(record.end)
                .ok()
                .and_then(|v| v.as_str().map(str::to_owned))
                .unwrap_or_default(),
            start_pose: record.start_pose.map(PoseMm::from),
            end_pose: record.end_pose.into(),
            goal: PointMm {
                x_mm: record.goal.x,
                y_mm: record.goal.y,
            },
            start_time_ns: record.start_time_ns,
            end_time_ns: record.end_time_ns,
        }
    }
}

/// The statistics of one closed generation of a learned behaviour (topic `/learning/generation`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct GenerationMessage {
    /// The simulation time when the generation closed.
    pub timestamp: Time,
    /// `ball_chasing` or `position_reaching`.
    pub behaviour: String,
    /// The generation, from 0.
    pub generation: usize,
    /// The mean fitness.
    pub mean: f64,
    /// The population standard deviation of the fitness.
    pub std_dev: f64,
    /// `mean + std_dev`, the top of the band a plot draws (a viewer's message path does no arithmetic). Absent
    /// in logs written before it was.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub mean_plus_std_dev: Option<f64>,
    /// `mean − std_dev`, the bottom of the band. Absent in logs written before it was.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub mean_minus_std_dev: Option<f64>,
    /// The lowest fitness.
    pub min: f64,
    /// The highest fitness: the generation's best.
    pub max: f64,
    /// The best individual's index in the population.
    pub best_index: usize,
    /// The best individual's chromosome.
    pub best_chromosome: Vec<usize>,
}

impl GenerationMessage {
    /// The message for `stats` of `behaviour`, closed at `time_ns`.
    #[must_use]
    pub fn new(
        behaviour: LearnedBehaviour,
        stats: &GenerationStats,
        time_ns: u64,
    ) -> GenerationMessage {
        GenerationMessage {
            timestamp: Time::from_ns(time_ns),
            behaviour: behaviour.name().to_owned(),
            generation: stats.generation,
            mean: stats.mean,
            std_dev: stats.std_dev,
            mean_plus_std_dev: Some(stats.mean + stats.std_dev),
            mean_minus_std_dev: Some(stats.mean - stats.std_dev),
            min: stats.min,
            max: stats.max,
            best_index: stats.best_index,
            best_chromosome: stats.best_chromosome.genes().to_vec(),
        }
    }
}

/// How well one walking command's motion was known at a refit, per second (topic `/learning/refit`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct CommandFitMessage {
    /// The walking command.
    pub command: String,
    /// The control periods of it the fit had.
    pub periods: u64,
    /// The fitted forward speed, in mm/s.
    pub forward_mm_s: f64,
    /// Its standard error, in mm/s.
    pub forward_se_mm_s: f64,
    /// The fitted sideways speed (positive left), in mm/s.
    pub sideways_mm_s: f64,
    /// Its standard error, in mm/s.
    pub sideways_se_mm_s: f64,
    /// The fitted turn rate (positive left), in degrees per second.
    pub turn_deg_s: f64,
    /// Its standard error, in degrees per second.
    pub turn_se_deg_s: f64,
    /// The fitted spread of the forward step per period, in mm.
    pub forward_std_mm: f64,
    /// The fitted spread of the turn per period, in degrees.
    pub turn_std_deg: f64,
}

/// One refit of the calibrated learning: the motion model the robot fitted from its own walking, with its
/// uncertainty, and what learning a behaviour in it found (topic `/learning/refit`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RefitMessage {
    /// The simulation time of the refit.
    pub timestamp: Time,
    /// The behaviour learned in the model.
    pub behaviour: String,
    /// Its generations done (0: before the first on-line run).
    pub generation: usize,
    /// The windows of walking the fit used.
    pub windows: usize,
    /// The windows dropped as outliers.
    pub dropped: usize,
    /// The monitor's position noise the fit found, in mm.
    pub camera_position_std_mm: f64,
    /// The monitor's heading noise the fit found, in degrees.
    pub camera_heading_std_deg: f64,
    /// Per walking command.
    pub commands: Vec<CommandFitMessage>,
    /// The found controller's share of successes in the model, from the search's starts.
    pub model_success: f64,
    /// The runs in the model the search took.
    pub model_runs: u64,
    /// Whether it found a challenger to try on-line.
    pub challenger: bool,
    /// The consequents it found.
    pub genes: Vec<usize>,
}

impl RefitMessage {
    /// The message of `record`, for a control period of `period_ns`.
    #[must_use]
    pub fn new(record: &RefitRecord, period_ns: u64) -> RefitMessage {
        let per_s = 1e9 / period_ns.max(1) as f64;
        let fitted = &record.fitted;
        RefitMessage {
            timestamp: Time::from_ns(record.time_ns),
            behaviour: record.behaviour.name().to_owned(),
            generation: record.generation,
            windows: fitted.windows,
            dropped: fitted.dropped,
            camera_position_std_mm: fitted.camera_position_std_mm,
            camera_heading_std_deg: fitted.camera_heading_std.to_degrees(),
            commands: fitted
                .commands
                .iter()
                .map(|fit| {
                    let motion = fitted.model.command(fit.command);
                    CommandFitMessage {
                        command: fit.command.name().to_owned(),
                        periods: fit.periods,
                        forward_mm_s: motion.forward.mean * per_s,
                        forward_se_mm_s: fit.forward_se * per_s,
                        sideways_mm_s: motion.sideways.mean * per_s,
                        sideways_se_mm_s: fit.sideways_se * per_s,
                        turn_deg_s: motion.turning.mean.to_degrees() * per_s,
                        turn_se_deg_s: fit.turning_se.to_degrees() * per_s,
                        forward_std_mm: motion.forward.std,
                        turn_std_deg: motion.turning.std.to_degrees(),
                    }
                })
                .collect(),
            model_success: record.outcome.score.success_rate(),
            model_runs: record.outcome.runs,
            challenger: record.challenger,
            genes: record.outcome.genes.clone(),
        }
    }
}
