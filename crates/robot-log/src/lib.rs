//! The learning's MCAP log, kept apart from the robot so that its control code cannot name the log's format:
//!
//! - [`channel`]: the log's channels, each a topic with its schema, the one list that the file and the live view
//!   (the `robot-live` crate) both carry;
//! - [`schema`]: the messages on them (Foxglove's well-known ones and the learning's own) with their JSON
//!   Schemas, which the review (the `robot-review` crate) decodes too;
//! - [`write`](mod@write): the [`McapLogger`](write::McapLogger), an observer of the learning that writes everything
//!   it reports, with the simulation's ground truth, into one indexed MCAP file that Foxglove opens, and hands the
//!   same messages to a live view if one is plugged in ([`LiveSink`](write::LiveSink));
//! - [`truth`]: where that ground truth comes from (an observer connection of the log's own, or the in-process
//!   world), for the log only;
//! - [`McapLog`] and [`McapLogAt`]: the log as the learning's [`LearningLog`](robot_client::app::LearningLog), at
//!   full detail or at the [`LogDetail`] chosen.
//!
//! Reading a log back is `robot-review`'s, drawing its figures `robot-plots`'s: this crate depends on neither,
//! nor on plotting or WebSocket libraries.

pub mod channel;
pub mod schema;
pub mod truth;
pub mod write;

#[cfg(any(test, feature = "test-support"))]
pub mod testing;

mod error;
mod sink;

pub use self::error::LogError;
pub use self::sink::{McapLog, McapLogAt, ThreadedLog, threaded_local_log};
pub use self::write::LogDetail;
