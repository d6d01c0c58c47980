//! The behaviour layer (paper 4.1): the four behaviours, the two the GA learns, and everything one learned
//! behaviour is ([`LearnedSpec`]: inputs, feature states, end predicate, the goal of its fitness, its FLC template
//! from the behaviours file).
//!
//! Adding a learned behaviour is one file like `ball_chasing.rs` plus its registration in
//! [`LearnedBehaviour::spec`] (see ARCHITECTURE.md).

mod ball_chasing;
mod behaviours_file;
mod hand_written;
mod kinds;
mod per_behaviour;
mod position_reaching;
mod spec;

pub use self::ball_chasing::BALL_CHASING_INPUTS;
pub use self::behaviours_file::{
    BehaviourInputs, Behaviours, BehavioursFile, DEFAULT_BEHAVIOURS_JSON,
};
pub use self::hand_written::hand_written_consequents;
pub use self::kinds::{Behaviour, LearnedBehaviour, RunEnd};
pub use self::per_behaviour::PerBehaviour;
pub use self::position_reaching::POSITION_REACHING_INPUTS;
pub use self::spec::{LearnedSpec, Nearness, Situation};
