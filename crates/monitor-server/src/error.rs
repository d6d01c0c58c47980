//! The server library's error type.

use std::io;

/// Why the server could not start or keep running.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ServerError {
    /// The world could not be built from the configuration.
    #[error("invalid world configuration: {0}")]
    World(#[from] sim::SimError),
    /// The listener is not on loopback and no token was configured.
    #[error("listening on {0}, beyond loopback, requires a token (--token or MONITOR_TOKEN)")]
    TokenRequired(std::net::SocketAddr),
    /// A configuration value is impossible.
    #[error("invalid server configuration: {0}")]
    InvalidConfig(String),
    /// Accepting connections or reading the listener's address failed.
    #[error("listener failed: {0}")]
    Io(#[from] io::Error),
}
