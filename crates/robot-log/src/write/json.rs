//! The JSON of the log's messages of every control period (`/learning/control_period`, `/tf`, `/monitor/*`),
//! written straight into the logger's buffer.
//!
//! serde_json spends most of its time on these small messages in per-field bookkeeping: escaping every key,
//! building the period's map of inputs. Here the keys are literals and the numbers go through serde_json's own
//! formatter, so the bytes are exactly those `serde_json::to_writer` writes for the [`log_schema`](crate::log_schema)
//! types (the tests compare the two on every message of a learning), only written faster.

use serde_json::ser::{CompactFormatter, Formatter};

use crate::schema::{
    FoxglovePose, FrameTransform, FrameTransformsRef, OWN_SCALE, PoseInFrame, PoseMm, Quaternion,
    Time, Vector3, rounded,
};
use robot_client::layers::behaviour::{BALL_CHASING_INPUTS, Behaviour, POSITION_REACHING_INPUTS};
use robot_client::learning::ControlPeriodRecord;

/// A JSON text being written into a buffer.
pub(crate) struct Json<'a>(pub(crate) &'a mut Vec<u8>);

impl Json<'_> {
    /// Writes text that is already JSON (punctuation and keys).
    fn raw(&mut self, text: &str) {
        self.0.extend_from_slice(text.as_bytes());
    }

    /// A number as serde_json writes it; like serde_json, `null` for a NaN or an infinity.
    fn f64(&mut self, value: f64) {
        if value.is_finite() {
            // Writing into a `Vec` cannot fail.
            let _ = CompactFormatter.write_f64(self.0, value);
        } else {
            self.raw("null");
        }
    }

    fn u64(&mut self, value: u64) {
        let _ = CompactFormatter.write_u64(self.0, value);
    }

    fn bool(&mut self, value: bool) {
        self.raw(if value { "true" } else { "false" });
    }

    /// A field whose value may be absent: `key` (its `,"name":` text) and the value when there is one, nothing
    /// otherwise, as serde writes a `skip_serializing_if = "Option::is_none"` field.
    fn optional_f64(&mut self, key: &str, value: Option<f64>) {
        if let Some(value) = value {
            self.raw(key);
            self.f64(value);
        }
    }

    /// A string, escaped as serde_json escapes it (our names never need it, so they are copied as they are).
    fn str(&mut self, text: &str) {
        if text.bytes().all(|b| b >= 0x20 && b != b'"' && b != b'\\') {
            self.0.push(b'"');
            self.raw(text);
            self.0.push(b'"');
        } else {
            let _ = serde_json::to_writer(&mut *self.0, text);
        }
    }

    fn time(&mut self, time: Time) {
        self.raw(r#"{"sec":"#);
        self.u64(u64::from(time.sec));
        self.raw(r#","nsec":"#);
        self.u64(u64::from(time.nsec));
        self.raw("}");
    }

    fn vector3(&mut self, v: Vector3) {
        self.raw(r#"{"x":"#);
        self.f64(v.x);
        self.raw(r#","y":"#);
        self.f64(v.y);
        self.raw(r#","z":"#);
        self.f64(v.z);
        self.raw("}");
    }

    fn quaternion(&mut self, q: Quaternion) {
        self.raw(r#"{"x":"#);
        self.f64(q.x);
        self.raw(r#","y":"#);
        self.f64(q.y);
        self.raw(r#","z":"#);
        self.f64(q.z);
        self.raw(r#","w":"#);
        self.f64(q.w);
        self.raw("}");
    }

    fn pose(&mut self, pose: FoxglovePose) {
        self.raw(r#"{"position":"#);
        self.vector3(pose.position);
        self.raw(r#","orientation":"#);
        self.quaternion(pose.orientation);
        self.raw("}");
    }

    fn pose_mm(&mut self, pose: PoseMm) {
        self.raw(r#"{"x_mm":"#);
        self.f64(pose.x_mm);
        self.raw(r#","y_mm":"#);
        self.f64(pose.y_mm);
        self.raw(r#","heading_deg":"#);
        self.f64(pose.heading_deg);
        self.raw("}");
    }

    fn transform(&mut self, transform: &FrameTransform<'_>) {
        self.raw(r#"{"timestamp":"#);
        self.time(transform.timestamp);
        self.raw(r#","parent_frame_id":"#);
        self.str(&transform.parent_frame_id);
        self.raw(r#","child_frame_id":"#);
        self.str(&transform.child_frame_id);
        self.raw(r#","translation":"#);
        self.vector3(transform.translation);
        self.raw(r#","rotation":"#);
        self.quaternion(transform.rotation);
        self.raw("}");
    }

    /// A `foxglove.FrameTransforms`.
    pub(crate) fn frame_transforms(&mut self, message: &FrameTransformsRef<'_>) {
        self.raw(r#"{"transforms":["#);
        for (k, transform) in message.transforms.iter().enumerate() {
            if k > 0 {
                self.raw(",");
            }
            self.transform(transform);
        }
        self.raw("]}");
    }

    /// A `foxglove.PoseInFrame`.
    pub(crate) fn pose_in_frame(&mut self, message: &PoseInFrame) {
        self.raw(r#"{"timestamp":"#);
        self.time(message.timestamp);
        self.raw(r#","frame_id":"#);
        self.str(&message.frame_id);
        self.raw(r#","pose":"#);
        self.pose(message.pose);
        self.raw("}");
    }

    /// The `ga_robotics.ControlPeriod` of `record`: what `ControlPeriodMessage::from(record)` serialises to,
    /// without building it (its map of inputs costs an allocation per input).
    /// Writes `record` as its message at log time `time_ns` (the record's own, or later after a monitor restart).
    pub(crate) fn control_period(&mut self, record: &ControlPeriodRecord, time_ns: u64) {
        self.raw(r#"{"timestamp":"#);
        self.time(Time::from_ns(time_ns));
        self.raw(r#","step":"#);
        self.u64(record.step);
        self.raw(r#","behaviour":"#);
        self.str(record.behaviour.name());
        self.raw(r#","command":"#);
        self.str(record.command.name());
        self.raw(r#","command_index":"#);
        self.u64(record.command.index() as u64);
        self.raw(r#","inputs":{"#);
        let names: &[&str] = match record.behaviour {
            Behaviour::BallChasing => &BALL_CHASING_INPUTS,
            Behaviour::PositionReaching => &POSITION_REACHING_INPUTS,
            Behaviour::BallSearching | Behaviour::ObstacleAvoiding => &[],
        };
        // In the order of the names, as the message's map keeps them (at most three: sorted in place).
        let mut inputs = [("", 0.0); 3];
        let count = names.len().min(record.inputs.len()).min(inputs.len());
        for (slot, (name, value)) in inputs.iter_mut().zip(names.iter().zip(&record.inputs)) {
            *slot = (*name, *value);
        }
        let inputs = &mut inputs[..count];
        inputs.sort_by(|a, b| a.0.cmp(b.0));
        for (k, (name, value)) in inputs.iter().enumerate() {
            if k > 0 {
                self.raw(",");
            }
            self.str(name);
            self.raw(":");
            self.f64(rounded(*value, OWN_SCALE));
        }
        let r = &record.readings;
        self.raw(r#"},"readings":{"ball_seen":"#);
        self.bool(r.ball.is_some());
        self.optional_f64(
            r#","ball_distance_mm":"#,
            r.ball.map(|ball| rounded(ball.distance, OWN_SCALE)),
        );
        self.optional_f64(
            r#","ball_bearing_deg":"#,
            r.ball
                .map(|ball| rounded(ball.bearing.to_degrees(), OWN_SCALE)),
        );
        self.raw(r#","goal_bearing_deg":"#);
        self.f64(rounded(r.goal_bearing.to_degrees(), OWN_SCALE));
        self.optional_f64(
            r#","infrared_range_mm":"#,
            r.infrared_range.map(|range| rounded(range, OWN_SCALE)),
        );
        self.raw(r#","bumped":"#);
        self.bool(r.bumped);
        self.raw("}");
        if let Some(pose) = record.monitor_pose {
            self.raw(r#","monitor_pose":"#);
            self.pose_mm(PoseMm::from(pose));
        }
        self.raw("}");
    }
}

#[cfg(test)]
mod tests {
    use std::borrow::Cow;

    use sim::{BallSighting, OnboardReadings, Pose, WalkingCommand};

    use super::*;
    use crate::schema::ControlPeriodMessage;

    fn check_control_period(record: &ControlPeriodRecord) {
        let mut fast = Vec::new();
        Json(&mut fast).control_period(record, record.time_ns);
        let serde = serde_json::to_vec(&ControlPeriodMessage::from(record)).unwrap();
        assert_eq!(
            String::from_utf8(fast).unwrap(),
            String::from_utf8(serde).unwrap()
        );
    }

    #[test]
    fn control_periods_are_written_as_serde_writes_them() {
        let readings = OnboardReadings {
            ball: Some(BallSighting {
                distance: 1_234.567_891,
                bearing: -0.5,
            }),
            goal_bearing: 3.0,
            infrared_range: None,
            bumped: true,
        };
        let record = ControlPeriodRecord {
            step: 12,
            time_ns: 1_200_000_000,
            behaviour: Behaviour::BallChasing,
            inputs: vec![1_234.567_891, -28.647_889, 171.887_338],
            command: WalkingCommand::LeftForward,
            readings,
            monitor_pose: Some(Pose::new(-1_500.25, 3.0, 1e-9)),
        };
        check_control_period(&record);
        let searching = ControlPeriodRecord {
            behaviour: Behaviour::BallSearching,
            inputs: Vec::new(),
            readings: OnboardReadings {
                ball: None,
                infrared_range: Some(f64::NAN),
                ..readings
            },
            monitor_pose: None,
            ..record.clone()
        };
        check_control_period(&searching);
        let reaching = ControlPeriodRecord {
            behaviour: Behaviour::PositionReaching,
            inputs: vec![2_911.237_5, f64::INFINITY],
            ..record
        };
        check_control_period(&reaching);
    }

    #[test]
    fn frames_and_poses_are_written_as_serde_writes_them() {
        let pose = FoxglovePose::from_pose(Pose::new(-1_234.567_89, 0.001, -2.5));
        let transforms = [
            FrameTransform {
                timestamp: Time::from_ns(7),
                parent_frame_id: Cow::Borrowed("world"),
                child_frame_id: Cow::Borrowed("robot_0"),
                translation: pose.position,
                rotation: pose.orientation,
            },
            FrameTransform {
                timestamp: Time::from_ns(u64::MAX),
                parent_frame_id: Cow::Borrowed("world"),
                child_frame_id: Cow::Owned("a \"quoted\" \\ frame\n".into()),
                translation: Vector3 {
                    x: 0.0,
                    y: -0.0,
                    z: 1e21,
                },
                rotation: Quaternion::yaw(0.0),
            },
        ];
        for transforms in [&transforms[..], &transforms[..1], &[]] {
            let message = FrameTransformsRef { transforms };
            let mut fast = Vec::new();
            Json(&mut fast).frame_transforms(&message);
            assert_eq!(fast, serde_json::to_vec(&message).unwrap());
        }
        let message = PoseInFrame {
            timestamp: Time::from_ns(3_100_000_000),
            frame_id: Cow::Borrowed("world"),
            pose,
        };
        let mut fast = Vec::new();
        Json(&mut fast).pose_in_frame(&message);
        assert_eq!(fast, serde_json::to_vec(&message).unwrap());
    }
}
