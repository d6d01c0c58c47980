//! The learning's MCAP log, kept apart from the robot so that its control code cannot name the log's format:
//!
//! - [`write`](mod@write): the [`McapLogger`](write::McapLogger), an observer of the learning that writes everything it
//!   reports, with the simulation's ground truth, into one indexed MCAP file that Foxglove opens;
//! - [`truth`]: where that ground truth comes from (an observer connection of the log's own, or the in-process
//!   world), for the log only;
//! - [`live`]: the same messages served while the learning runs, to Foxglove over its WebSocket protocol;
//! - [`review`]: reading a log back (also one cut short) and the table of generations;
//! - [`plots`]: the paper's figures as PNG or SVG, from plain data ([`plots::TrajectoryFigure`]) or from a review;
//! - [`McapLog`] and [`McapLogAt`]: the log as the learning's [`LearningLog`](robot_client::app::LearningLog), at
//!   full detail or at the [`LogDetail`] chosen.

pub mod live;
pub mod plots;
pub mod review;
pub mod truth;
pub mod write;

mod error;
mod sink;

pub use self::error::LogError;
pub use self::sink::{McapLog, McapLogAt, ThreadedLog, threaded_local_log};
pub use self::write::LogDetail;
