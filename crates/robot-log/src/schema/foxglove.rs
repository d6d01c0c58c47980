//! The Foxglove well-known messages the log writes (`foxglove.SceneUpdate`, `foxglove.FrameTransforms`,
//! `foxglove.PoseInFrame`, `foxglove.Log`), in SI units, their numbers rounded to what is meaningful.

use std::borrow::Cow;

use serde::{Deserialize, Serialize};
use sim::Pose;

use super::{Time, rounded};

/// Positions in metres are logged to 0.1 mm (the monitor's own noise is millimetres).
const METRE_SCALE: f64 = 1e4;
/// Quaternion components are logged to 1e-6 (a heading to about 2e-6 rad).
const QUATERNION_SCALE: f64 = 1e6;

/// A `foxglove.Vector3`: a position or translation in metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    /// x, towards the opponent goal (m).
    pub x: f64,
    /// y, to the left (m).
    pub y: f64,
    /// z, up (m).
    pub z: f64,
}

/// A `foxglove.Quaternion`: a rotation (on the pitch, about +z only).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// The x component.
    pub x: f64,
    /// The y component.
    pub y: f64,
    /// The z component.
    pub z: f64,
    /// The w (scalar) component.
    pub w: f64,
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
    #[must_use]
    pub fn to_yaw(self) -> f64 {
        2.0 * self.z.atan2(self.w)
    }
}

/// A `foxglove.Pose`: a position and an orientation, in metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FoxglovePose {
    /// Where (m).
    pub position: Vector3,
    /// Which way.
    pub orientation: Quaternion,
}

impl FoxglovePose {
    /// A pose on the pitch, from mm and a heading in radians, at height `z` metres (rounded to 0.1 mm).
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
    #[must_use]
    pub fn to_pose(self) -> Pose {
        Pose::new(
            self.position.x * 1000.0,
            self.position.y * 1000.0,
            self.orientation.to_yaw(),
        )
    }
}

/// A `foxglove.PoseInFrame`: what the monitor reported of the robot or the ball.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseInFrame {
    /// When.
    pub timestamp: Time,
    /// The frame the pose is in (`world`).
    pub frame_id: Cow<'static, str>,
    /// The pose.
    pub pose: FoxglovePose,
}

/// A `foxglove.FrameTransform`: where a frame (a robot, the ball) is in its parent (`world`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrameTransform<'a> {
    /// When.
    pub timestamp: Time,
    /// The parent frame (`world`).
    pub parent_frame_id: Cow<'a, str>,
    /// The frame placed (`robot_<id>`, `ball`).
    pub child_frame_id: Cow<'a, str>,
    /// Where the child is (m).
    pub translation: Vector3,
    /// Which way it faces.
    pub rotation: Quaternion,
}

/// A `foxglove.FrameTransforms`: the frames of one control period.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrameTransforms {
    /// Every frame placed.
    pub transforms: Vec<FrameTransform<'static>>,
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
