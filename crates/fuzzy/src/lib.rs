//! Fuzzy logic controllers (FLCs) as in section 3.1 of Gu, Hu, Reynolds and Tsang (CIRA 2003).
//!
//! A controller has N input variables with L₁ … L_N fuzzy sets each, and the complete grid of
//! M = L₁ × … × L_N rules, one per combination of input sets. Each rule's consequent is one of K
//! output singletons (points in an output space, e.g. walking commands in (forward speed, turn
//! rate)). The antecedents are fixed when a [`Controller`] is built; the consequents are what a GA
//! learns, and [`Controller::set_consequents`] swaps them cheaply. Inference clamps each input to
//! its range, fires rules by a t-norm of their memberships and returns the centre of area of the
//! fired singletons.
//!
//! Controllers save to and load from versioned JSON ([`Controller::to_json_pretty`],
//! [`Controller::from_json`]) and export to the FuzzyLite Language ([`Controller::to_fll`]).
//! The crate does no IO, spawns no threads and allocates nothing during inference.
//!
//! # Examples
//!
//! ```
//! use fuzzy::{Controller, ControllerDefinition, FuzzySet, InputVariable, Membership, Singleton, TNorm};
//!
//! let angle_sets = vec![
//!     FuzzySet::new("right", Membership::Trapezoid { a: -180.0, b: -180.0, c: -45.0, d: 0.0 }),
//!     FuzzySet::new("centre", Membership::Triangle { a: -45.0, b: 0.0, c: 45.0 }),
//!     FuzzySet::new("left", Membership::Trapezoid { a: 0.0, b: 45.0, c: 180.0, d: 180.0 }),
//! ];
//! let mut controller = Controller::new(ControllerDefinition {
//!     inputs: vec![InputVariable::new("ball_angle", -180.0, 180.0, angle_sets)],
//!     output_dimensions: vec!["forward_speed".to_owned(), "turn_rate".to_owned()],
//!     singletons: vec![
//!         Singleton::new("move_forward", [1.0, 0.0]),
//!         Singleton::new("left_turn", [0.0, 1.0]),
//!         Singleton::new("right_turn", [0.0, -1.0]),
//!     ],
//!     t_norm: TNorm::Minimum,
//!     consequents: vec![2, 0, 1],
//! })?;
//! let output = controller.infer(&[22.5]).expect("the sets cover the range");
//! assert_eq!(output.as_slice(), &[0.5, 0.5]);
//!
//! controller.set_consequents(&[0, 0, 0])?;
//! assert_eq!(controller.infer(&[22.5]).unwrap().as_slice(), &[1.0, 0.0]);
//! # Ok::<(), fuzzy::FuzzyError>(())
//! ```

mod controller;
mod controller_definition;
mod controller_file;
mod crisp_output;
mod fll;
mod fuzzy_error;
mod input_variable;
mod membership;
mod singleton;
mod t_norm;

#[cfg(test)]
mod tests;

pub use self::controller::Controller;
pub use self::controller_definition::ControllerDefinition;
pub use self::crisp_output::CrispOutput;
pub use self::fuzzy_error::FuzzyError;
pub use self::input_variable::{FuzzySet, InputVariable};
pub use self::membership::Membership;
pub use self::singleton::Singleton;
pub use self::t_norm::TNorm;

/// The largest number of output dimensions a controller may have (so [`CrispOutput`] is a small `Copy`).
pub const MAX_OUTPUT_DIMENSIONS: usize = 4;
/// The largest number of input variables a controller may have.
pub const MAX_INPUTS: usize = 6;
/// The largest number of fuzzy sets an input variable may have.
pub const MAX_SETS_PER_INPUT: usize = 8;
