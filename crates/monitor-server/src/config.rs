//! The server's settings, passed explicitly to [`crate::run`].

use std::time::Duration;

use sim::WorldConfig;

use crate::protocol::{ClockMode, DEFAULT_MAX_FRAME_BYTES};

/// Everything the monitor server needs to know to run; `Default` is loopback-friendly and lockstep.
#[derive(Debug, Clone)]
pub struct Config {
    /// The simulated world it hosts (pitch, robot count, noise, motion model, referee).
    pub world: WorldConfig,
    /// The world's seed: the same seed and the same commands give the same run.
    pub seed: u64,
    /// Lockstep (default) or real time.
    pub clock: ClockMode,
    /// Extra delay on monitor replies (`positions`) in real-time mode, as over the paper's network.
    pub monitor_latency: Duration,
    /// Whether clients may place robots and the ball.
    pub allow_placement: bool,
    /// The shared token clients must present; required when listening beyond loopback.
    pub token: Option<String>,
    /// The largest frame accepted, in bytes; a longer one closes the connection after an error.
    pub max_frame_bytes: usize,
    /// A connection that sends nothing for this long is closed.
    pub idle_timeout: Duration,
    /// How many observers may be connected at once.
    pub max_observers: usize,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            world: WorldConfig::default(),
            seed: 0,
            clock: ClockMode::Lockstep,
            monitor_latency: Duration::ZERO,
            allow_placement: false,
            token: None,
            max_frame_bytes: DEFAULT_MAX_FRAME_BYTES,
            idle_timeout: Duration::from_secs(120),
            max_observers: 16,
        }
    }
}
