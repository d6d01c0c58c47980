//! What the learning loop reports to a [`LearningObserver`](crate::LearningObserver): one record type per kind of
//! happening, with serde derives so a logger can write them as they are.

use ga::Chromosome;
use nalgebra::Point2;
use serde::{Deserialize, Serialize};
use sim::{OnboardReadings, Pose, WalkingCommand};

use super::Fitness;
use crate::layers::CognitionState;
use crate::layers::behaviour::{Behaviour, LearnedBehaviour, RunEnd};

/// One control period of the robot: what it sensed, what it decided.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControlPeriodRecord {
    /// The world's step after the period.
    pub step: u64,
    /// The world's time after the period, in nanoseconds.
    pub time_ns: u64,
    /// The behaviour that chose the command.
    pub behaviour: Behaviour,
    /// The feature states the behaviour's FLC was given (mm and degrees), empty for the heuristics.
    pub inputs: Vec<f64>,
    /// The walking command executed in the period.
    pub command: WalkingCommand,
    /// The onboard readings after the period.
    pub readings: OnboardReadings,
    /// The robot's pose as the monitor reported it after the period, when the monitor was asked.
    pub monitor_pose: Option<Pose>,
}

/// A change of the cognition layer's state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TransitionRecord {
    /// The world's time of the change, in nanoseconds.
    pub time_ns: u64,
    /// The state before.
    pub from: CognitionState,
    /// The state after.
    pub to: CognitionState,
    /// Set when the change ended a run, with the reason.
    pub run_ended: Option<RunEnd>,
}

/// One finished, scored run of a learned behaviour: one evaluation of one individual.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// The behaviour run.
    pub behaviour: LearnedBehaviour,
    /// The generation of the individual.
    pub generation: usize,
    /// The individual's index in its population.
    pub individual: usize,
    /// Which of the individual's runs this was, from 0 (always 0 with the paper's one run per individual).
    pub trial: usize,
    /// The individual's chromosome (the consequent of each rule).
    pub chromosome: Chromosome,
    /// This run's fitness, with the three factors.
    pub fitness: Fitness,
    /// The fitness the GA was told for the individual, the mean over its runs, when this run was its last one.
    pub individual_fitness: Option<f64>,
    /// Why the run ended.
    pub end: RunEnd,
    /// The robot's pose at the start, as the monitor reported it (`None` if it was missed then).
    pub start_pose: Option<Pose>,
    /// The robot's pose at the end, as the monitor reported it.
    pub end_pose: Pose,
    /// What the run went for: the ball's position at the end (ball-chasing) or the target (position-reaching).
    pub goal: Point2<f64>,
    /// The world's time at the start, in nanoseconds.
    pub start_time_ns: u64,
    /// The world's time at the end, in nanoseconds.
    pub end_time_ns: u64,
}

/// A run that was thrown away and will be run again, never scored from partial data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DiscardedRun {
    /// The behaviour whose run was discarded, if a run was in progress.
    pub behaviour: Option<LearnedBehaviour>,
    /// Why: a lost connection, or no monitor detection at the end.
    pub reason: String,
    /// The world's time when it was discarded, in nanoseconds (as last known).
    pub time_ns: u64,
}
