//! The server library's error type.

use std::io;

/// Why the server could not start or keep running.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ServerError {
    /// The world could not be built from the configuration.
    #[error("invalid world configuration: {0}")]
    World(sim::SimError),
    /// The listener is not on loopback and no token was configured.
    #[error("listening on {0}, beyond loopback, requires a token (--token or MONITOR_TOKEN)")]
    TokenRequired(std::net::SocketAddr),
    /// A configuration value is impossible.
    #[error("invalid server configuration: {0}")]
    InvalidConfig(String),
    /// Accepting connections or reading the listener's address failed.
    #[error("listener failed: {0}")]
    Io(io::Error),
}

// By hand rather than `#[from]`: the message already says the inner error, which as a `source` would be said a
// second time by every printer of the chain (`anyhow`'s `{:#}`).
impl From<sim::SimError> for ServerError {
    fn from(error: sim::SimError) -> Self {
        ServerError::World(error)
    }
}

impl From<io::Error> for ServerError {
    fn from(error: io::Error) -> Self {
        ServerError::Io(error)
    }
}
