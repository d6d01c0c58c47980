//! The robot of Gu, Hu, Reynolds and Tsang, *GA-based Learning in Behaviour Based Robotics* (CIRA 2003): its
//! layered architecture (sections 2.3, 4.1), its four behaviours, and the embodied evolution of two of them
//! (sections 3, 4.2), learning on-line while talking to the global monitor over TCP.
//!
//! The crate's map, one module per domain:
//!
//! - [`link`]: how the robot reaches the world: its [`Body`] and the [`Monitor`] (the overhead camera), over TCP
//!   or in-process, and which of them a job uses ([`WorldLink`]);
//! - [`layers`]: the walking layer, the behaviour layer ([`layers::behaviour`]: the two hand-written heuristics
//!   and the two learned behaviours, each described by a [`LearnedSpec`]) and the cognition layer's state machine;
//! - [`learning`]: the [`Learner`], its settings, state and checkpoint, the fitness, the records it reports to a
//!   [`LearningObserver`], and the run directory;
//! - [`app`]: the jobs as the binary runs them: [`learn`] (with a [`LearningLog`] beside it, see `robot-log`) and
//!   [`test_controller`].
//!
//! The MCAP log, its review and the figures are the `robot-log` crate, the experiments over many seeds the
//! `experiment` crate, the command line the `robot-cli` package: none of them is reachable from here.

pub mod app;
pub mod calibration;
pub mod layers;
pub mod learning;
pub mod link;

mod error;
mod file;

pub use self::app::{
    LearnOptions, LearnOutcome, LearningLog, TestOptions, TestReport, learn, learn_logged,
    test_controller,
};
pub use self::error::ClientError;
pub use self::file::{MAX_FILE_BYTES, read_bounded};
pub use self::layers::behaviour::{
    BALL_CHASING_INPUTS, Behaviour, Behaviours, LearnedBehaviour, LearnedSpec,
    POSITION_REACHING_INPUTS, PerBehaviour, RunEnd,
};
pub use self::layers::{CognitionState, Predicates, transition};
pub use self::learning::{
    Checkpoint, ControlPeriodRecord, DiscardedRun, EpisodeStarts, Fitness, LOCK_FILE, LOG_FILE,
    Learner, LearningConfig, LearningObserver, LearningState, LearningSummary, NoopObserver,
    RunRecord, Schedule, TimeBudget, TransitionRecord, Trials,
};
pub use self::link::{
    Body, Heartbeat, LinkConfig, LocalLink, Monitor, ReconnectPolicy, Sensed, TimedEvent, WorldLink,
};
