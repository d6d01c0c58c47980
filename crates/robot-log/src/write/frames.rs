//! The frames of one control period (`/tf`: every robot's and the ball's true pose, or without the truth the
//! robot's pose as the monitor reported it) and the monitor's poses (`/monitor/robot`, `/monitor/ball`), as
//! Foxglove messages in the world frame.

use std::borrow::Cow;

use nalgebra::Point2;
use sim::{Pose, RobotId};

use super::scene::{BALL_FRAME, WORLD_FRAME, robot_frame};
use crate::schema::{FoxglovePose, FrameTransform, PoseInFrame, Time};
use crate::truth::TruthFrame;

/// A pose the monitor reported, at log time `time_ns`, in the world frame.
pub(super) fn pose_message(time_ns: u64, pose: Pose) -> PoseInFrame {
    PoseInFrame {
        timestamp: Time::from_ns(time_ns),
        frame_id: Cow::Borrowed(WORLD_FRAME),
        pose: FoxglovePose::from_pose(pose),
    }
}

/// The frame `child` at `pose` in the world frame, at log time `time_ns`.
fn transform(time_ns: u64, child: Cow<'static, str>, pose: Pose) -> FrameTransform<'static> {
    let p = FoxglovePose::from_pose(pose);
    FrameTransform {
        timestamp: Time::from_ns(time_ns),
        parent_frame_id: Cow::Borrowed(WORLD_FRAME),
        child_frame_id: child,
        translation: p.position,
        rotation: p.orientation,
    }
}

/// Fills `transforms` (emptied first) with the frames of the period at log time `time_ns` for the learning
/// robot `robot`, from the period's `truth` if there is one, else from the robot's `monitor_pose`; returns what the
/// monitor saw of the robot and of the ball then.
pub(super) fn period_frames(
    time_ns: u64,
    robot: RobotId,
    truth: Option<TruthFrame>,
    monitor_pose: Option<Pose>,
    transforms: &mut Vec<FrameTransform<'static>>,
) -> (Option<Pose>, Option<Point2<f64>>) {
    transforms.clear();
    match truth {
        // The true poses are the frames: every robot's, and the ball's.
        Some(frame) => {
            transforms.extend(
                frame
                    .robots
                    .iter()
                    .enumerate()
                    .map(|(i, pose)| transform(time_ns, robot_frame(RobotId(i as u32)), *pose)),
            );
            let ball = Pose {
                position: frame.ball,
                heading: 0.0,
            };
            transforms.push(transform(time_ns, Cow::Borrowed(BALL_FRAME), ball));
            let seen = frame
                .observation
                .robots
                .iter()
                .find(|s| s.robot == robot)
                .and_then(|s| s.pose);
            (seen.or(monitor_pose), frame.observation.ball)
        }
        // No truth (a real robot): the robot's frame follows what the monitor reported, and there is no ball
        // frame (which is how a reader tells the two apart).
        None => {
            transforms
                .extend(monitor_pose.map(|pose| transform(time_ns, robot_frame(robot), pose)));
            (monitor_pose, None)
        }
    }
}
