//! What can go wrong starting the live view.

use std::net::SocketAddr;

/// An error of the live view.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LiveError {
    /// The live view was asked to listen beyond loopback without being allowed to.
    #[error(
        "the live view would listen on {address}, beyond loopback, where anyone who reaches it can watch: allow it \
         explicitly (--live-beyond-loopback) or use a loopback address"
    )]
    BeyondLoopback {
        /// The address asked for.
        address: SocketAddr,
    },
    /// The live view cannot listen where it was asked to.
    #[error("the live view cannot listen on {address}: {error}")]
    Listen {
        /// The address asked for.
        address: SocketAddr,
        /// What the system said.
        error: std::io::Error,
    },
}
