//! The paper's layered architecture (section 2.3, 4.1), below the learning: the walking layer, the behaviour
//! layer (two hand-written heuristics, the homing stand-in, and the two learned behaviours) and the cognition
//! layer's finite state machine.
//!
//! Nothing here talks to the monitor or keeps a GA: these are the pure pieces the learner and `test` compose.

pub mod behaviour;

mod ball_searching;
mod cognition;
mod homing;
mod obstacle_avoiding;
mod walking;

pub use self::ball_searching::{BallSearching, SearchConfig, vantage_points};
pub use self::cognition::{CognitionState, Predicates, Transition, transition};
pub use self::homing::homing_command;
pub use self::obstacle_avoiding::{AvoidConfig, ObstacleAvoiding, obstacle_found};
pub use self::walking::WalkingLayer;
