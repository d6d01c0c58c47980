//! The live view: the learning served while it runs over the Foxglove WebSocket protocol
//! (`foxglove.websocket.v1`), so that "Open connection → Foxglove WebSocket" in Foxglove or Lichtblick shows the
//! pitch with the robot and the ball moving, the monitor's reports, the log and the fitness curves growing.
//!
//! The view is a second sink of the logger: the [`McapLogger`](crate::write::McapLogger) encodes each message
//! once, on the channels of [`Channel`](crate::write::Channel), and hands it to the file and to the
//! [`LiveFeed`], so both carry the same topics and schemas and the layout in `foxglove/layout.json` works on
//! either. The learning never waits for a viewer: each viewer's queue is bounded in bytes and drops its oldest
//! messages first, counting them, and the log says how many ([`LiveNews`]).
//!
//! The server is our own, on `tokio-tungstenite`, rather than the official Foxglove SDK's (`foxglove` 0.30,
//! `websocket` feature only), which was read and measured for this: its per-viewer queue drops the oldest messages
//! too, but it keeps the count to itself (`SentLossy(dropped)` is never read; only a trace line every 30 s says
//! a queue was full), so the log could not say what a viewer missed; it counts its queue in messages, not bytes;
//! and it adds 30 crates to the build (`prost`, `sha2`, `flume`, `serde_with`, …) against 12 for
//! `tokio-tungstenite` alone.

mod feed;
mod protocol;
mod server;

use std::net::SocketAddr;

pub use self::feed::{LiveFeed, LiveNews, LiveTotals};
pub use self::protocol::{SUBPROTOCOL, channel_id};
pub use self::server::LiveServer;

/// The address a live view listens on unless told otherwise: loopback, on the port Foxglove suggests.
pub const DEFAULT_ADDRESS: &str = "127.0.0.1:8765";

/// How a live view serves.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LiveConfig {
    /// Where to listen.
    pub address: SocketAddr,
    /// Whether an address beyond loopback is allowed: the view has no access control, so anyone who can reach
    /// it can watch.
    pub beyond_loopback: bool,
    /// The most bytes a viewer's queue holds before its oldest messages are dropped.
    pub max_queued_bytes: usize,
    /// The send buffer the system keeps for each viewer's connection (it would otherwise grow to megabytes of
    /// messages that are stale by the time a slow viewer reads them).
    pub send_buffer_bytes: u32,
    /// The most viewers served at once; more are refused.
    pub max_viewers: usize,
}

impl Default for LiveConfig {
    fn default() -> Self {
        LiveConfig {
            address: DEFAULT_ADDRESS
                .parse()
                .expect("the default address is an address"),
            beyond_loopback: false,
            // About two seconds of a learning at full speed, every topic subscribed.
            max_queued_bytes: 2 * 1024 * 1024,
            send_buffer_bytes: 128 * 1024,
            max_viewers: 16,
        }
    }
}
