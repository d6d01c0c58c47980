//! The end of a run, as the learner and `test` both see it: where the monitor puts the robot and the behaviour's
//! goal, asked again after a missed detection.

use nalgebra::Point2;
use sim::{OverheadObservation, Pose, RobotId};

use crate::error::ClientError;
use crate::layers::behaviour::LearnedBehaviour;
use crate::link::Monitor;

/// The robot's pose in a monitor frame, if it was detected.
pub(crate) fn robot_pose(observation: &OverheadObservation, robot: RobotId) -> Option<Pose> {
    observation
        .robots
        .iter()
        .find(|sighting| sighting.robot == robot)
        .and_then(|sighting| sighting.pose)
}

/// The robot's pose and its goal (the ball, or `target`) at the end of a run of `behaviour`, from up to
/// `retries + 1` monitor frames with `wait` (one stopped control period) between two of them; `None` when every
/// frame missed one of them.
pub(crate) fn detect_end<M: Monitor + ?Sized>(
    monitor: &mut M,
    robot: RobotId,
    behaviour: LearnedBehaviour,
    target: Point2<f64>,
    retries: u32,
    mut wait: impl FnMut() -> Result<(), ClientError>,
) -> Result<Option<(Pose, Point2<f64>)>, ClientError> {
    let goal = behaviour.spec().goal;
    for attempt in 0..=retries {
        if attempt > 0 {
            wait()?;
        }
        let observation = monitor.positions()?;
        if let (Some(pose), Some(goal)) =
            (robot_pose(&observation, robot), goal(&observation, target))
        {
            return Ok(Some((pose, goal)));
        }
    }
    Ok(None)
}
