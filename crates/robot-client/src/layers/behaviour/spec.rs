//! What one learned behaviour is, in one value: its inputs and how the robot fills them (its feature states), when
//! it has reached its goal, and where that goal is for the fitness.
//!
//! The learner and `test` both go through a [`LearnedSpec`], so neither repeats a `match` over the behaviours.

use nalgebra::Point2;
use sim::{BallSighting, OnboardReadings, OverheadObservation, Pose};

use super::{BehaviourInputs, BehavioursFile, RunEnd};

/// What a learned behaviour can see in one control period.
#[derive(Debug, Clone, Copy)]
pub struct Situation<'a> {
    /// The onboard readings of the period.
    pub readings: &'a OnboardReadings,
    /// The last onboard sighting of the ball (it stands in while the ball is unseen).
    pub last_ball: Option<BallSighting>,
    /// The last pose the monitor reported.
    pub pose_estimate: Option<Pose>,
    /// Position-reaching's target of the run.
    pub target: Point2<f64>,
}

/// The thresholds of the "reached" predicates (p3, p4), in millimetres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nearness {
    /// p3: the ball is near at this onboard distance or less.
    pub ball_near_mm: f64,
    /// p4: the target is near at this monitor distance or less.
    pub target_near_mm: f64,
}

/// Everything one learned behaviour is, as plain data and functions.
#[derive(Debug, Clone, Copy)]
pub struct LearnedSpec {
    /// The names of its inputs, in the order [`LearnedSpec::feature_states`] fills them.
    pub inputs: &'static [&'static str],
    /// Which input is the bearing to the goal (degrees, positive left): the homing stand-in steers by it.
    pub bearing_input: usize,
    /// Its section of the behaviours file (the fuzzy sets of its inputs).
    pub file_section: fn(&BehavioursFile) -> &BehaviourInputs,
    /// Its inputs' values in a situation (the FLC's feature states).
    pub feature_states: fn(&Situation<'_>) -> Vec<f64>,
    /// Whether it reached its goal in a situation (p3 or p4).
    pub reached: fn(&Situation<'_>, &Nearness) -> bool,
    /// How a run that reached its goal ends.
    pub reached_end: RunEnd,
    /// Where the goal of the fitness is, from a monitor frame and the run's target (`None` when undetected).
    pub goal: fn(&OverheadObservation, Point2<f64>) -> Option<Point2<f64>>,
}
