//! Ball-chasing (paper 4.1): walk to the ball. Its inputs are the ball's distance and angle from the onboard
//! camera and the goal's angle; it reached its goal when the ball is near (p3).

use nalgebra::Point2;
use sim::OverheadObservation;

use super::RunEnd;
use super::spec::{LearnedSpec, Nearness, Situation};

/// The names of ball-chasing's inputs, in the order the robot fills them.
pub const BALL_CHASING_INPUTS: [&str; 3] = ["ball_distance", "ball_angle", "goal_angle"];

/// Ball-chasing as the learner and `test` see it.
pub(super) const SPEC: LearnedSpec = LearnedSpec {
    inputs: &BALL_CHASING_INPUTS,
    bearing_input: 1,
    file_section: |file| &file.ball_chasing,
    feature_states,
    reached,
    reached_end: RunEnd::BallReached,
    goal,
};

/// Ball distance (mm), ball angle and goal angle (degrees); the last sighting stands in while the ball is unseen
/// (far and straight ahead if it was never seen).
fn feature_states(situation: &Situation<'_>) -> Vec<f64> {
    let readings = situation.readings;
    let (distance, angle) = readings
        .ball
        .or(situation.last_ball)
        .map_or((3000.0, 0.0), |ball| {
            (ball.distance, ball.bearing.to_degrees())
        });
    vec![distance, angle, readings.goal_bearing.to_degrees()]
}

/// p3: the onboard camera sees the ball within the threshold.
fn reached(situation: &Situation<'_>, nearness: &Nearness) -> bool {
    situation
        .readings
        .ball
        .is_some_and(|ball| ball.distance <= nearness.ball_near_mm)
}

/// The ball, where the monitor saw it.
fn goal(observation: &OverheadObservation, _target: Point2<f64>) -> Option<Point2<f64>> {
    observation.ball
}
