//! What the sensors report: the robot's own onboard readings and the overhead camera's
//! observation that the monitor serves.

use nalgebra::Point2;
use serde::{Deserialize, Serialize};

use crate::{Pose, RobotId};

/// The ball as the robot's own camera sees it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BallSighting {
    /// From the robot's centre to the ball's centre, in mm.
    pub distance: f64,
    /// Relative to the heading, positive to the left, in rad, in (−π, π].
    pub bearing: f64,
}

/// What one robot senses itself, as of the end of the last control period.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OnboardReadings {
    /// The ball, if it is within the field of regard and range; `None` when not seen.
    pub ball: Option<BallSighting>,
    /// The bearing of the opponent goal's centre relative to the heading (from
    /// self-localisation), positive to the left, in rad, in (−π, π].
    pub goal_bearing: f64,
    /// The infrared range straight ahead from the body's front, in mm, clamped up to the
    /// sensor's minimum; `None` when nothing is within its maximum range.
    pub infrared_range: Option<f64>,
    /// Whether the body touched a wall, a goal or another robot during the last period.
    pub bumped: bool,
}

/// One robot as the overhead camera sees it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RobotSighting {
    /// Which robot.
    pub robot: RobotId,
    /// Its observed pose; `None` when tracking missed it this frame.
    pub pose: Option<Pose>,
}

/// One frame of the overhead camera: every robot and the ball, noisy, with tracking failures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OverheadObservation {
    /// The world's step count when the frame was taken.
    pub step: u64,
    /// The simulated time of the frame, in nanoseconds.
    pub time_ns: u64,
    /// Every robot, in id order.
    pub robots: Vec<RobotSighting>,
    /// The ball's observed position; `None` when tracking missed it this frame.
    pub ball: Option<Point2<f64>>,
}
