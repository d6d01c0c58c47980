//! The robot of Gu, Hu, Reynolds and Tsang, *GA-based Learning in Behaviour Based Robotics* (CIRA 2003): its
//! layered architecture (sections 2.3, 4.1), its four behaviours, and the embodied evolution of two of them
//! (sections 3, 4.2), learning on-line while talking to the global monitor over TCP.
//!
//! - The **walking layer** ([`WalkingLayer`]) turns a behaviour's crisp FLC output into one of the six walking
//!   commands.
//! - The **behaviour layer**: ball-searching ([`BallSearching`]) and obstacle-avoiding ([`ObstacleAvoiding`])
//!   are hand-written heuristics; ball-chasing and position-reaching are FLCs whose antecedents are predefined
//!   in a data file ([`Behaviours`], `behaviours.json`) and whose consequents the GA learns.
//! - The **cognition layer** is the finite state machine of Fig. 5 ([`transition`] over [`Predicates`]).
//! - The **learning** ([`Learner`]) evaluates one GA individual per run, scores it with the paper's
//!   [`Fitness`] from the monitor's positions, and checkpoints after every run ([`Checkpoint`]).
//!
//! The robot reaches the world through two small traits, its [`Body`] and the [`Monitor`], implemented over TCP
//! ([`TcpBody`], [`TcpMonitor`]) and in-process ([`LocalLink`]); what happens is reported to a
//! [`LearningObserver`]. [`learn`] and [`test_controller`] put it all together as the binary does.

mod app;
mod ball_searching;
mod behaviour;
mod behaviours;
mod checkpoint;
mod client_error;
mod cognition_state;
mod core_sharing;
mod episode;
mod fitness;
mod homing;
mod learner;
mod learning_config;
mod learning_observer;
mod learning_state;
mod learning_summary;
mod link;
mod local_link;
mod obstacle_avoiding;
mod progress;
mod records;
mod run_directory;
mod tcp_link;
mod threaded_observer;
mod walking_layer;

// The MCAP log and its offline review.
mod ground_truth;
mod log_error;
mod log_json;
mod log_schema;
mod mcap_log;
mod plots;
mod review;

pub use self::app::{
    Connection, LearnOptions, LearnOutcome, TestOptions, TestReport, learn, test_controller,
};
pub use self::ball_searching::{BallSearching, SearchConfig};
pub use self::behaviour::{Behaviour, LearnedBehaviour};
pub use self::behaviours::{
    BALL_CHASING_INPUTS, BehaviourInputs, Behaviours, BehavioursFile, DEFAULT_BEHAVIOURS_JSON,
    POSITION_REACHING_INPUTS,
};
pub use self::checkpoint::Checkpoint;
pub use self::client_error::ClientError;
pub use self::cognition_state::{CognitionState, Predicates, RunEnd, Transition, transition};
pub use self::fitness::{FITNESS_DISTANCE_MM, Fitness};
pub use self::homing::homing_command;
pub use self::learner::Learner;
pub use self::learning_config::{EpisodeStarts, LearningConfig, Schedule, default_targets};
pub use self::learning_observer::{LearningObserver, NoopObserver};
pub use self::learning_state::{LearningState, Trials};
pub use self::learning_summary::{BehaviourSummary, LearningSummary};
pub use self::link::{Body, Monitor, Sensed, TimedEvent};
pub use self::local_link::LocalLink;
pub use self::obstacle_avoiding::{AvoidConfig, ObstacleAvoiding};
pub use self::progress::{Progress, ProgressMode};
pub use self::records::{ControlPeriodRecord, DiscardedRun, RunRecord, TransitionRecord};
pub use self::run_directory::RunDirectory;
pub use self::tcp_link::{LinkConfig, ReconnectPolicy, TcpBody, TcpMonitor};
pub use self::threaded_observer::ThreadedObserver;
pub use self::walking_layer::WalkingLayer;

pub use self::app::{LOG_FILE, threaded_local_log};
pub use self::ground_truth::{
    GroundTruth, HandedTruth, LocalGroundTruth, NoGroundTruth, TcpGroundTruth, TruthFrame,
};
pub use self::log_error::LogError;
pub use self::log_schema::{
    ControlPeriodMessage, FitnessMessage, GenerationMessage, PointMm, PoseMm, ReadingsMessage,
    RunMessage, Time, topics,
};
pub use self::mcap_log::{LEARNING_METADATA, McapLogger};
pub use self::plots::write_plots;
pub use self::review::{
    Readable, Review, ReviewArgs, ReviewOutcome, RunChoice, Trajectory, review,
};

// The paper's experiments over many seeds, with baselines.
mod experiment;

pub use self::experiment::{
    BehaviourOutcome, Condition, Disturbance, ExperimentConfig, ExperimentResults, MannWhitney,
    Method, RunEnds, SeedOutcome, hand_written_consequents, run_experiment,
};
