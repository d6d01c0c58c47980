//! What the MCAP log holds: its topics, the Foxglove well-known messages it writes (with Foxglove's own JSON
//! Schemas, copied unchanged from the `@foxglove/schemas` 2.1.0 package into `schemas/foxglove/`), and the
//! learning's own messages, whose JSON Schemas are derived from the Rust types with `schemars`.
//!
//! Foxglove messages are in SI units (metres, radians, a `{sec, nsec}` time); the learning's own messages keep the
//! paper's units (millimetres and degrees) and say so in their field names.

use schemars::JsonSchema;
use schemars::generate::SchemaSettings;
use serde::{Deserialize, Serialize};

mod foxglove;
mod learning;
#[cfg(test)]
pub(crate) mod viewer;

pub(crate) use self::foxglove::{
    Color, CubePrimitive, CylinderPrimitive, FrameTransformsRef, LinePrimitive, Log, LogLevel,
    Point3, SceneEntity, SceneUpdate, SpherePrimitive, TextPrimitive,
};
pub use self::foxglove::{
    FoxglovePose, FrameTransform, FrameTransforms, PoseInFrame, Quaternion, Vector3,
};
pub(crate) use self::learning::OWN_SCALE;
pub use self::learning::{
    CommandFitMessage, ControlPeriodMessage, FitnessMessage, GenerationMessage, PointMm, PoseMm,
    ReadingsMessage, RefitMessage, RunMessage, RunNumbering,
};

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
    /// Every refit of the calibrated learning: the fitted motion model and what learning in it found.
    pub const REFIT: &str = "/learning/refit";
}

/// The schema names of the learning's own messages.
pub(crate) mod schema_names {
    pub(crate) const CONTROL_PERIOD: &str = "ga_robotics.ControlPeriod";
    pub(crate) const RUN: &str = "ga_robotics.Run";
    pub(crate) const GENERATION: &str = "ga_robotics.Generation";
    pub(crate) const REFIT: &str = "ga_robotics.Refit";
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

    /// The time in nanoseconds of the simulation clock, as [`Time::from_ns`] took it.
    #[must_use]
    pub fn as_ns(self) -> u64 {
        u64::from(self.sec) * 1_000_000_000 + u64::from(self.nsec)
    }
}

/// `value` rounded to a multiple of `1 / scale`: the log keeps what is meaningful (a tenth of a millimetre on the
/// pitch, a millionth of a quaternion component) and its JSON numbers stay short: their digits are what zstd cannot
/// compress, and most of the log's size.
pub(crate) fn rounded(value: f64, scale: f64) -> f64 {
    (value * scale).round() / scale
}

#[cfg(test)]
mod tests {
    use sim::Pose;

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
            assert_eq!(viewer::viewer_refusals(&value), Vec::<String>::new());
        }
    }

    #[test]
    fn a_time_gives_back_its_nanoseconds() {
        for ns in [0, 999_999_999, 1_000_000_000, 8_400_000_123] {
            assert_eq!(Time::from_ns(ns).as_ns(), ns);
        }
    }

    #[test]
    fn runs_are_numbered_by_generation_individual_and_trial() {
        let numbering = RunNumbering {
            population_size: 3,
            runs_per_individual: 2,
        };
        let mut seen = Vec::new();
        for generation in 0..2 {
            for individual in 0..3 {
                for trial in 0..2 {
                    seen.push(numbering.index(&run_record(generation, individual, trial)));
                }
            }
        }
        assert_eq!(seen, (0..12).collect::<Vec<_>>());
    }

    /// A run of ball-chasing, everything but its place in the learning arbitrary.
    fn run_record(
        generation: usize,
        individual: usize,
        trial: usize,
    ) -> robot_client::learning::RunRecord {
        robot_client::learning::RunRecord {
            behaviour: robot_client::layers::behaviour::LearnedBehaviour::BallChasing,
            generation,
            individual,
            trial,
            chromosome: ga::Chromosome::new(vec![0, 1]),
            fitness: robot_client::learning::Fitness::evaluate(1500.0, -45.0, 10.0, 40.0),
            individual_fitness: None,
            end: robot_client::layers::behaviour::RunEnd::TimedOut,
            start_pose: None,
            end_pose: Pose::new(0.0, 0.0, 0.0),
            goal: nalgebra::Point2::new(0.0, 0.0),
            start_time_ns: 0,
            end_time_ns: 1,
        }
    }

    #[test]
    fn a_generation_carries_its_band_and_an_older_one_reads_without() {
        let stats = ga::GenerationStats {
            generation: 4,
            mean: 0.5,
            std_dev: 0.125,
            min: 0.25,
            max: 0.75,
            best_index: 1,
            best_chromosome: ga::Chromosome::new(vec![2, 3]),
        };
        let message = GenerationMessage::new(
            robot_client::layers::behaviour::LearnedBehaviour::PositionReaching,
            &stats,
            9,
        );
        let mut value = serde_json::to_value(&message).unwrap();
        assert_eq!(value["mean_plus_std_dev"], 0.625);
        assert_eq!(value["mean_minus_std_dev"], 0.375);
        let object = value.as_object_mut().unwrap();
        object.remove("mean_plus_std_dev");
        object.remove("mean_minus_std_dev");
        let old: GenerationMessage = serde_json::from_value(value).unwrap();
        assert_eq!(
            (old.mean, old.mean_plus_std_dev, old.mean_minus_std_dev),
            (0.5, None, None)
        );
    }

    #[test]
    fn absent_values_are_left_out_and_old_nulls_still_read() {
        let run = serde_json::json!({
            "timestamp": {"sec": 3, "nsec": 0},
            "behaviour": "ball_chasing",
            "generation": 1,
            "individual": 2,
            "trial": 0,
            "chromosome": [0, 5, 3],
            "fitness": {"value": 0.5, "distance_factor": 1.0, "angle_factor": 0.5, "time_factor": 1.0,
                        "distance_mm": 0.0, "angle_deg": 90.0, "time_s": 0.0},
            "end": "timed_out",
            "end_pose": {"x_mm": 1.0, "y_mm": 2.0, "heading_deg": 3.0},
            "goal": {"x_mm": 0.0, "y_mm": 0.0},
            "start_time_ns": 0,
            "end_time_ns": 3_000_000_000u64,
        });
        let absent: RunMessage = serde_json::from_value(run.clone()).unwrap();
        assert_eq!((absent.individual_fitness, absent.start_pose), (None, None));
        // What a log written before the viewer's rules holds: the same run with `null`s.
        let mut with_nulls = run.clone();
        with_nulls["individual_fitness"] = serde_json::Value::Null;
        with_nulls["start_pose"] = serde_json::Value::Null;
        assert_eq!(
            serde_json::from_value::<RunMessage>(with_nulls.clone()).unwrap(),
            absent
        );
        // Written back, the absent values are not there, and the schema validates the message but not the nulls.
        assert_eq!(serde_json::to_value(&absent).unwrap(), run);
        let schema: serde_json::Value = serde_json::from_str(&own_schema::<RunMessage>()).unwrap();
        let validator = jsonschema::validator_for(&schema).unwrap();
        assert!(validator.validate(&run).is_ok());
        assert!(validator.validate(&with_nulls).is_err());
        let mut present = run;
        present["individual_fitness"] = serde_json::json!(0.25);
        present["start_pose"] = serde_json::json!({"x_mm": 4.0, "y_mm": 5.0, "heading_deg": 6.0});
        assert!(validator.validate(&present).is_ok());
        let read: RunMessage = serde_json::from_value(present.clone()).unwrap();
        assert_eq!(read.individual_fitness, Some(0.25));
        assert_eq!(serde_json::to_value(&read).unwrap(), present);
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
        // Logged to 0.1 mm and to 1e-6 per quaternion component (≤ 3e-6 rad).
        for heading in [-3.0, -1.0, 0.0, 0.5, 3.1] {
            let pose = FoxglovePose::from_pose(Pose::new(1_500.000_4, -700.0, heading)).to_pose();
            assert!((pose.heading - heading).abs() < 3e-6, "{heading}");
            assert!((pose.position.x - 1500.0).abs() < 1e-9);
            assert!((pose.position.y + 700.0).abs() < 1e-9);
        }
        let pose = FoxglovePose::from_pose(Pose::new(1_234.567_891_234, 0.0, 1.234_567_891));
        assert_eq!(pose.position.x, 1.2346);
        assert_eq!(pose.orientation.w, 0.815_454);
    }
}
