//! How a live view serves: where it listens, who may reach it, and how much it queues for each viewer.

use std::net::SocketAddr;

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
