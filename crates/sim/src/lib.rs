//! A deterministic 2-D simulation of the learning environment of Gu, Hu, Reynolds and Tsang,
//! *GA-based Learning in Behaviour Based Robotics* (CIRA 2003), sections 2.1, 2.3 and 4.3: the
//! walled 4 m × 3 m pitch with its goals and landmarks, a rolling ball, and legged robots whose
//! walking commands move them by a statistical motion model, built on rapier2d.
//!
//! A plain synchronous library: no IO, no threads, no clock but the step count. Public units are
//! millimetres and radians; the origin is the pitch centre, x points at the opponent goal, y to
//! the left, headings are counter-clockwise from +x, and relative angles are positive to the
//! left, normalised to (−π, π] (see [`normalise_angle`]).
//!
//! # Examples
//! ```
//! use nalgebra::Point2;
//! use sim::{RobotId, WalkingCommand, World, WorldConfig};
//! let mut world = World::new(WorldConfig::default(), 7).unwrap();
//! world.set_ball_position(Point2::new(500.0, 0.0)).unwrap();
//! world.set_command(RobotId(0), WalkingCommand::MoveForward).unwrap();
//! let report = world.step();
//! assert!(report.events.is_empty());
//! assert!(world.onboard_readings(RobotId(0)).unwrap().ball.is_some());
//! ```

mod error;
mod motion_model;
mod pitch;
mod pose;
mod readings;
mod walking_command;
mod world;
mod world_config;

pub use error::SimError;
pub use motion_model::{AxisMotion, CommandMotion, Displacement, MotionModel, Slip};
pub use pitch::{Landmark, Pitch, named_colour};
pub use pose::{Pose, RobotId, normalise_angle};
pub use readings::{BallSighting, OnboardReadings, OverheadObservation, RobotSighting};
pub use walking_command::WalkingCommand;
pub use world::{StepReport, World, WorldEvent};
pub use world_config::{
    BallConfig, OnboardSensorConfig, OverheadCameraConfig, RefereeConfig, RobotsConfig,
    TimingConfig, WorldConfig,
};
