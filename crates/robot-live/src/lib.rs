//! The live view: the learning served while it runs over the Foxglove WebSocket protocol
//! (`foxglove.websocket.v1`), so that "Open connection → Foxglove WebSocket" in Foxglove or Lichtblick shows the
//! pitch with the robot and the ball moving, the monitor's reports, the log and the fitness curves growing.
//!
//! The view is a second sink of the logger: `robot-log`'s [`McapLogger`](robot_log::write::McapLogger) encodes each
//! message once, on the channels of [`Channel`](robot_log::channel::Channel), and hands it to the file and to the
//! [`LiveFeed`] (through the writer's [`LiveSink`](robot_log::write::LiveSink)), so both carry the same topics and
//! schemas and the layout in `crates/robot-log/foxglove/layout.json` works on either. The view depends on the log's
//! channel list, never the log on the view. The learning never waits for a slow viewer (only for one that pauses
//! it): each viewer's queue is bounded in bytes and drops its oldest messages first, counting them, and the log
//! says how many ([`LiveNews`](robot_log::write::LiveNews)).
//!
//! A viewer runs on the learning's clock: the server offers the protocol's `time` capability and sends each viewer,
//! after its messages, a time frame at the latest log time the learning reached (simulated time, told at every
//! control period), so Foxglove's "now" is the learning's and not its own wall clock. Every connection to one
//! learning sees one `sessionId` ([`LiveServer::session_id`]), so a reconnecting viewer knows it is the same.
//!
//! A viewer also controls the learning, when the server is started with its [`LearningControls`]
//! ([`LiveServer::start_with_controls`], which `robot-client learn --live` does): the server then offers the
//! protocol's `parameters` and `parametersSubscribe` capabilities, and Foxglove's Parameters panel lists and edits
//! them. A viewer sets `paused` (the learning waits at the end of a control period until it is false again),
//! `pace` (simulated seconds per wall second, 0 as fast as possible, at most
//! [`Pace::MAX`](robot_client::learning::Pace::MAX); from the next control period) and `checkpoint` (at the end of
//! the run in progress the checkpoint is confirmed once the log on disk holds every run it holds and both are
//! flushed to disk; it then reads `false` again), and reads `state`, `runsScored`, `simulatedSeconds`,
//! `checkpointsTaken` and `checkpointRuns`. A request is taken whole or refused whole with a `status` error saying
//! why (an unknown name, a read-only parameter, a wrong type, a pace out of range), and every viewer subscribed
//! hears of each change, whoever made it. None of it changes what the learning computes. The controls cross from
//! this server's thread to the learning's through [`LearningControls`] alone (a mutex, a condition variable and
//! a few atomics), defined in `robot-client` beside the learner that takes them; this crate names it directly
//! (`robot-client` was already in its build through `robot-log`), and nothing else of the robot.
//!
//! The server is our own, on `tokio-tungstenite`, rather than the official Foxglove SDK's (`foxglove` 0.30,
//! `websocket` feature only), which was read and measured for this: its per-viewer queue drops the oldest messages
//! too, but it keeps the count to itself (`SentLossy(dropped)` is never read; only a trace line every 30 s says
//! a queue was full), so the log could not say what a viewer missed; it counts its queue in messages, not bytes;
//! and it adds 30 crates to the build (`prost`, `sha2`, `flume`, `serde_with`, …) against 12 for
//! `tokio-tungstenite` alone. Checked again for the controls (the SDK's source as of its 0.29/0.30 line): the
//! WebSocket sender's `SentLossy(usize)` is still `#[allow(dead_code)]` and the drops still only a throttled trace
//! line, so the reasons stand. The SDK would have given the parameters' wire format for free; here they are about
//! 300 lines (`parameters.rs`) and 200 more in the protocol and the server, and no crate.
//!
//! [`LearningControls`]: robot_client::learning::LearningControls

mod config;
mod error;
mod feed;
mod parameters;
mod protocol;
mod server;
#[cfg(test)]
mod sink_tests;

pub use self::config::{DEFAULT_ADDRESS, LiveConfig};
pub use self::error::LiveError;
pub use self::feed::LiveFeed;
pub use self::protocol::{SUBPROTOCOL, channel_id};
pub use self::server::LiveServer;
