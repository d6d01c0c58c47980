//! Position-reaching (paper 4.1): walk to a target point. Its inputs are the target's distance and angle from the
//! monitor's last pose; it reached its goal when the target is near (p4).

use nalgebra::Point2;
use sim::OverheadObservation;

use super::RunEnd;
use super::spec::{LearnedSpec, Nearness, Situation};

/// The names of position-reaching's inputs, in the order the robot fills them.
pub const POSITION_REACHING_INPUTS: [&str; 2] = ["target_distance", "target_angle"];

/// Position-reaching as the learner and `test` see it.
pub(super) const SPEC: LearnedSpec = LearnedSpec {
    inputs: &POSITION_REACHING_INPUTS,
    bearing_input: 1,
    file_section: |file| &file.position_reaching,
    feature_states,
    reached,
    reached_end: RunEnd::TargetReached,
    goal,
};

/// Target distance (mm) and target angle (degrees) from the pose estimate (far and straight ahead without one).
fn feature_states(situation: &Situation<'_>) -> Vec<f64> {
    let target = situation.target;
    situation.pose_estimate.map_or(vec![3000.0, 0.0], |pose| {
        vec![
            pose.distance_to(target),
            pose.bearing_to(target).to_degrees(),
        ]
    })
}

/// p4: the pose estimate is within the threshold of the target.
fn reached(situation: &Situation<'_>, nearness: &Nearness) -> bool {
    situation
        .pose_estimate
        .is_some_and(|pose| pose.distance_to(situation.target) <= nearness.target_near_mm)
}

/// The run's target.
fn goal(_observation: &OverheadObservation, target: Point2<f64>) -> Option<Point2<f64>> {
    Some(target)
}
