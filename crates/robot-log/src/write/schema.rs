//! What the MCAP log holds: its topics, the Foxglove well-known messages it writes (with Foxglove's own JSON
//! Schemas, copied unchanged from the `@foxglove/schemas` 2.1.0 package into `schemas/foxglove/`), and the
//! learning's own messages, whose JSON Schemas are derived from the Rust types with `schemars`.
//!
//! Foxglove messages are in SI units (metres, radians, a `{sec, nsec}` time); the learning's own messages keep the
//! paper's units (millimetres and degrees) and say so in their field names.

use std::borrow::Cow;
use std::collections::BTreeMap;

use ga::GenerationStats;
use schemars::JsonSchema;
use schemars::generate::SchemaSettings;
use serde::{Deserialize, Serialize};
use sim::Pose;

use robot_client::layers::behaviour::{
    BALL_CHASING_INPUTS, Behaviour, LearnedBehaviour, POSITION_REACHING_INPUTS,
};
use robot_client::learning::{ControlPeriodRecord, RunRecord};

/// The topics of the log, each with its schema name.
pub mod topics {
    /// The pitch drawn once (`foxglove.SceneUpdate`): outline, halfway line, goals, landmarks, targets.
    pub const PITCH: &str = "/pitch";
    /// The robot's body and the ball as 3-D entities attached to their frames (`foxglove.SceneUpdate`, once).
    pub const BODIES: &str = "/bodies";
    /// The frames, every control period: `world` → `robot_<id>` for every robot and `world` → `ball`, the
    /// true poses (`foxglove.FrameTransforms`); this is where the ground truth is. Without a ground truth (a real
    /// robot) only `world` → `robot_<id>` of this robot, as the monitor reported it, and no `ball` frame.
    pub const TF: &str = "/tf";
    /// The robot's pose as the monitor reported it (`foxglove.PoseInFrame`; absent when it missed the robot).
    pub const MONITOR_ROBOT: &str = "/monitor/robot";
    /// The ball's position as the monitor reported it (`foxglove.PoseInFrame`; absent when it missed the ball).
    pub const MONITOR_BALL: &str = "/monitor/ball";
    /// FSM transitions, referee events, scored and discarded runs, closed generations (`foxglove.Log`).
    pub const LOG: &str = "/log";
    /// Every control period: behaviour, feature states, walking command, onboard readings.
    pub const CONTROL_PERIOD: &str = "/learning/control_period";
    /// Every scored run of a learned behaviour.
    pub const RUN: &str = "/learning/run";
    /// Every closed generation of a learned behaviour.
    pub const GENERATION: &str = "/learning/generation";
}

/// The schema names of the learning's own messages.
pub(crate) mod schema_names {
    pub(crate) const CONTROL_PERIOD: &str = "ga_robotics.ControlPeriod";
    pub(crate) const RUN: &str = "ga_robotics.Run";
    pub(crate) const GENERATION: &str = "ga_robotics.Generation";
    pub(crate) const SCENE_UPDATE: &str = "foxglove.SceneUpdate";
    pub(crate) const FRAME_TRANSFORMS: &str = "foxglove.FrameTransforms";
    pub(crate) const POSE_IN_FRAME: &str = "foxglove.PoseInFrame";
    pub(crate) const LOG: &str = "foxglove.Log";
}

/// Foxglove's JSON Schema of `foxglove.SceneUpdate` (from `@foxglove/schemas` 2.1.0).
pub(crate) const SCENE_UPDATE_SCHEMA: &str =
    include_str!("../../schemas/foxglove/SceneUpdate.json");
/// Foxglove's JSON Schema of `foxglove.FrameTransforms`.
pub(crate) const FRAME_TRANSFORMS_SCHEMA: &str =
    include_str!("../../schemas/foxglove/FrameTransforms.json");
/// Foxglove's JSON Schema of `foxglove.PoseInFrame`.
pub(crate) const POSE_IN_FRAME_SCHEMA: &str =
    include_str!("../../schemas/foxglove/PoseInFrame.json");
/// Foxglove's JSON Schema of `foxglove.Log`.
pub(crate) const LOG_SCHEMA: &str = include_str!("../../schemas/foxglove/Log.json");

/// The JSON Schema of one of our own message types, every sub-schema inlined (no `$ref`), as JSON text.
pub(crate) fn own_schema<T: JsonSchema>() -> String {
    let generator = SchemaSettings::draft2020_12()
        .with(|settings| settings.inline_subschemas = true)
        .into_generator();
    generator.into_root_schema_for::<T>().to_value().to_string()
}

// ---------------------------------------------------------------------------------------------------------------
// Foxglove's well-known messages (field names exactly as Foxglove defines them).

/// A Foxglove time: seconds and nanoseconds of the simulation clock.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct Time {
    /// Whole seconds.
    pub sec: u32,
    /// Nanoseconds within the second.
    pub nsec: u32,
}

impl Time {
    /// The time of `ns` nanoseconds of the simulation clock.
    #[must_use]
    pub fn from_ns(ns: u64) -> Time {
        Time {
            sec: u32::try_from(ns / 1_000_000_000).unwrap_or(u32::MAX),
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// `value` rounded to a multiple of `1 / scale`: the log keeps what is meaningful (a micrometre on the pitch, a
/// ten-millionth of a quaternion component) and its JSON numbers stay short, which is most of the log's cost.
pub(crate) fn rounded(value: f64, scale: f64) -> f64 {
    (value * scale).round() / scale
}

/// Positions in metres are logged to the micrometre.
const METRE_SCALE: f64 = 1e6;
/// Quaternion components are logged to 1e-7.
const QUATERNION_SCALE: f64 = 1e7;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct Vector3 {
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) z: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct Quaternion {
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) z: f64,
    pub(crate) w: f64,
}

impl Quaternion {
    /// A rotation by `yaw` radians about +z.
    pub(crate) fn yaw(yaw: f64) -> Quaternion {
        let (sin, cos) = (yaw / 2.0).sin_cos();
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: rounded(sin, QUATERNION_SCALE),
            w: rounded(cos, QUATERNION_SCALE),
        }
    }

    /// The rotation about +z this quaternion stands for, in radians.
    pub(crate) fn to_yaw(self) -> f64 {
        2.0 * self.z.atan2(self.w)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct FoxglovePose {
    pub(crate) position: Vector3,
    pub(crate) orientation: Quaternion,
}

impl FoxglovePose {
    /// A pose on the pitch, from mm and a heading in radians, at height `z` metres (rounded to the micrometre).
    pub(crate) fn on_pitch(x_mm: f64, y_mm: f64, heading: f64, z: f64) -> FoxglovePose {
        FoxglovePose {
            position: Vector3 {
                x: rounded(x_mm / 1000.0, METRE_SCALE),
                y: rounded(y_mm / 1000.0, METRE_SCALE),
                z: rounded(z, METRE_SCALE),
            },
            orientation: Quaternion::yaw(heading),
        }
    }

    pub(crate) fn from_pose(pose: Pose) -> FoxglovePose {
        FoxglovePose::on_pitch(pose.position.x, pose.position.y, pose.heading, 0.0)
    }

    /// Back to the crate's units (mm, rad).
    pub(crate) fn to_pose(self) -> Pose {
        Pose::new(
            self.position.x * 1000.0,
            self.position.y * 1000.0,
            self.orientation.to_yaw(),
        )
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct PoseInFrame {
    pub(crate) timestamp: Time,
    pub(crate) frame_id: Cow<'static, str>,
    pub(crate) pose: FoxglovePose,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct FrameTransform<'a> {
    pub(crate) timestamp: Time,
    pub(crate) parent_frame_id: Cow<'a, str>,
    pub(crate) child_frame_id: Cow<'a, str>,
    pub(crate) translation: Vector3,
    pub(crate) rotation: Quaternion,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct FrameTransforms {
    pub(crate) transforms: Vec<FrameTransform<'static>>,
}

/// A `foxglove.FrameTransforms` written from a borrowed list (the logger reuses one list every period).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub(crate) struct FrameTransformsRef<'a> {
    pub(crate) transforms: &'a [FrameTransform<'static>],
}

/// Foxglove's log levels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum LogLevel {
    Info = 2,
    Warning = 3,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct Log {
    pub(crate) timestamp: Time,
    pub(crate) level: u8,
    pub(crate) message: String,
    pub(crate) name: String,
    pub(crate) file: String,
    pub(crate) line: u32,
}

impl Log {
    pub(crate) fn new(time_ns: u64, level: LogLevel, name: &str, message: String) -> Log {
        Log {
            timestamp: Time::from_ns(time_ns),
            level: level as u8,
            message,
            name: name.to_owned(),
            file: String::new(),
            line: 0,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub(crate) struct Color {
    pub(crate) r: f64,
    pub(crate) g: f64,
    pub(crate) b: f64,
    pub(crate) a: f64,
}

impl Color {
    pub(crate) const fn rgb(r: f64, g: f64, b: f64) -> Color {
        Color { r, g, b, a: 1.0 }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub(crate) struct Point3 {
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) z: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct LinePrimitive {
    /// 0 line strip, 1 line loop, 2 line list.
    #[serde(rename = "type")]
    pub(crate) kind: u8,
    pub(crate) pose: FoxglovePose,
    pub(crate) thickness: f64,
    pub(crate) scale_invariant: bool,
    pub(crate) points: Vec<Point3>,
    pub(crate) color: Color,
    pub(crate) colors: Vec<Color>,
    pub(crate) indices: Vec<u32>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct CubePrimitive {
    pub(crate) pose: FoxglovePose,
    pub(crate) size: Vector3,
    pub(crate) color: Color,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct SpherePrimitive {
    pub(crate) pose: FoxglovePose,
    pub(crate) size: Vector3,
    pub(crate) color: Color,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct CylinderPrimitive {
    pub(crate) pose: FoxglovePose,
    pub(crate) size: Vector3,
    pub(crate) bottom_scale: f64,
    pub(crate) top_scale: f64,
    pub(crate) color: Color,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct TextPrimitive {
    pub(crate) pose: FoxglovePose,
    pub(crate) billboard: bool,
    pub(crate) font_size: f64,
    pub(crate) scale_invariant: bool,
    pub(crate) color: Color,
    pub(crate) text: String,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct KeyValuePair {
    pub(crate) key: String,
    pub(crate) value: String,
}

/// A `foxglove.Duration`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub(crate) struct Duration {
    pub(crate) sec: i32,
    pub(crate) nsec: u32,
}

/// A scene entity; the primitives Foxglove defines and we do not use (arrows, triangles, models) stay empty.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct SceneEntity {
    pub(crate) timestamp: Time,
    pub(crate) frame_id: String,
    pub(crate) id: String,
    pub(crate) lifetime: Duration,
    pub(crate) frame_locked: bool,
    pub(crate) metadata: Vec<KeyValuePair>,
    pub(crate) arrows: Vec<serde_json::Value>,
    pub(crate) cubes: Vec<CubePrimitive>,
    pub(crate) spheres: Vec<SpherePrimitive>,
    pub(crate) cylinders: Vec<CylinderPrimitive>,
    pub(crate) lines: Vec<LinePrimitive>,
    pub(crate) triangles: Vec<serde_json::Value>,
    pub(crate) texts: Vec<TextPrimitive>,
    pub(crate) models: Vec<serde_json::Value>,
}

impl SceneEntity {
    /// An empty, permanent entity in `frame_id`.
    pub(crate) fn new(time_ns: u64, frame_id: &str, id: &str, frame_locked: bool) -> SceneEntity {
        SceneEntity {
            timestamp: Time::from_ns(time_ns),
            frame_id: frame_id.to_owned(),
            id: id.to_owned(),
            lifetime: Duration { sec: 0, nsec: 0 },
            frame_locked,
            metadata: Vec::new(),
            arrows: Vec::new(),
            cubes: Vec::new(),
            spheres: Vec::new(),
            cylinders: Vec::new(),
            lines: Vec::new(),
            triangles: Vec::new(),
            texts: Vec::new(),
            models: Vec::new(),
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct SceneUpdate {
    pub(crate) deletions: Vec<serde_json::Value>,
    pub(crate) entities: Vec<SceneEntity>,
}

// ---------------------------------------------------------------------------------------------------------------
// The learning's own messages.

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

/// The learning's own numbers (mm, degrees, the behaviours' inputs) are logged to 1e-4 of their unit.
pub(crate) const OWN_SCALE: f64 = 1e4;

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
    /// The ball's distance, in mm, when seen.
    pub ball_distance_mm: Option<f64>,
    /// The ball's bearing relative to the heading, positive to the left, in degrees, when seen.
    pub ball_bearing_deg: Option<f64>,
    /// The opponent goal's bearing relative to the heading, in degrees.
    pub goal_bearing_deg: f64,
    /// The infrared range ahead, in mm, when something is in range.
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
    pub inputs: BTreeMap<Cow<'static, str>, f64>,
    /// The onboard readings after the period.
    pub readings: ReadingsMessage,
    /// The robot's pose as the monitor reported it, when the robot asked in this period.
    pub monitor_pose: Option<PoseMm>,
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
    /// The simulation time at the end of the run.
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
    /// The chromosome: the consequent (walking-command singleton index) of each rule.
    pub chromosome: Vec<usize>,
    /// This run's fitness with its three factors.
    pub fitness: FitnessMessage,
    /// The fitness the GA was told for the individual (the mean over its runs), present on its last run.
    #[serde(default)]
    pub individual_fitness: Option<f64>,
    /// Why the run ended (`ball_reached`, `target_reached`, `timed_out`, `obstacle`).
    pub end: String,
    /// The robot's pose at the start, as the monitor reported it (absent if it was missed).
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

impl From<&RunRecord> for RunMessage {
    fn from(record: &RunRecord) -> RunMessage {
        let f = &record.fitness;
        RunMessage {
            timestamp: Time::from_ns(record.end_time_ns),
            behaviour: record.behaviour.name().to_owned(),
            generation: record.generation,
            individual: record.individual,
            trial: record.trial,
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
            min: stats.min,
            max: stats.max,
            best_index: stats.best_index,
            best_chromosome: stats.best_chromosome.genes().to_vec(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn foxglove_schemas_are_the_well_known_ones() {
        for (text, title) in [
            (SCENE_UPDATE_SCHEMA, schema_names::SCENE_UPDATE),
            (FRAME_TRANSFORMS_SCHEMA, schema_names::FRAME_TRANSFORMS),
            (POSE_IN_FRAME_SCHEMA, schema_names::POSE_IN_FRAME),
            (LOG_SCHEMA, schema_names::LOG),
        ] {
            let schema: serde_json::Value = serde_json::from_str(text).unwrap();
            assert_eq!(schema["title"], title);
            assert_eq!(schema["type"], "object");
        }
    }

    #[test]
    fn own_schemas_are_self_contained() {
        for schema in [
            own_schema::<RunMessage>(),
            own_schema::<GenerationMessage>(),
            own_schema::<ControlPeriodMessage>(),
        ] {
            assert!(!schema.contains("$ref"), "{schema}");
            let value: serde_json::Value = serde_json::from_str(&schema).unwrap();
            assert_eq!(value["type"], "object");
        }
    }

    #[test]
    fn time_and_yaw_round_trip() {
        assert_eq!(
            Time::from_ns(2_500_000_001),
            Time {
                sec: 2,
                nsec: 500_000_001
            }
        );
        // Logged to the micrometre and to 1e-7 per quaternion component (≤ 3e-7 rad).
        for heading in [-3.0, -1.0, 0.0, 0.5, 3.1] {
            let pose = FoxglovePose::from_pose(Pose::new(1_500.000_4, -700.0, heading)).to_pose();
            assert!((pose.heading - heading).abs() < 1e-6, "{heading}");
            assert!((pose.position.x - 1500.0).abs() < 1e-9);
            assert!((pose.position.y + 700.0).abs() < 1e-9);
        }
        let pose = FoxglovePose::from_pose(Pose::new(1_234.567_891_234, 0.0, 1.234_567_891));
        assert_eq!(pose.position.x, 1.234_568);
        assert_eq!(pose.orientation.w, 0.815_453_6);
    }

    #[test]
    fn the_foxglove_layout_names_only_topics_of_the_log() {
        let layout: serde_json::Value =
            serde_json::from_str(include_str!("../../foxglove/layout.json")).unwrap();
        let known = [
            topics::PITCH,
            topics::BODIES,
            topics::TF,
            topics::MONITOR_ROBOT,
            topics::MONITOR_BALL,
            topics::LOG,
            topics::CONTROL_PERIOD,
            topics::RUN,
            topics::GENERATION,
        ];
        let mut named = Vec::new();
        for panel in layout["configById"].as_object().unwrap().values() {
            if let Some(topics) = panel["topics"].as_object() {
                named.extend(topics.keys().cloned());
            }
            for path in panel["paths"].as_array().into_iter().flatten() {
                let value = path["value"].as_str().unwrap();
                named.push(value[..value.find(['{', '.']).unwrap()].to_owned());
            }
            for key in ["topicToRender", "topicPath"] {
                if let Some(topic) = panel[key].as_str() {
                    named.push(topic.to_owned());
                }
            }
        }
        assert!(named.len() >= 10);
        for topic in named {
            assert!(
                known.contains(&topic.as_str()),
                "{topic} is not a topic of the log"
            );
        }
    }
}
