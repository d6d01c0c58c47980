//! The server's settings, passed explicitly to [`crate::run`].

use std::time::Duration;

use protocol::{ClockMode, DEFAULT_MAX_FRAME_BYTES};
use sim::WorldConfig;

/// The default of [`Config::max_queued_bytes`]: 4 MiB, some thousands of camera frames.
pub const DEFAULT_MAX_QUEUED_BYTES: usize = 4 * 1024 * 1024;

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
    /// A connection that sends nothing for this long is closed; a robot waiting at the lockstep barrier for the
    /// others is not silent, the world is.
    pub idle_timeout: Duration,
    /// A connection that has not said `hello` this long after it opened is closed, whatever else it sends.
    pub hello_timeout: Duration,
    /// How many connections may be open at once without having said `hello`; more are refused at once.
    pub max_unopened: usize,
    /// A write to a client that does not finish within this long (the client is not reading) closes it.
    pub write_timeout: Duration,
    /// The most bytes that may wait to be written to one client. Pushes beyond it are dropped (and counted);
    /// a reply beyond it closes the connection, as the client asks faster than it reads.
    pub max_queued_bytes: usize,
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
            hello_timeout: Duration::from_secs(10),
            max_unopened: 64,
            write_timeout: Duration::from_secs(10),
            max_queued_bytes: DEFAULT_MAX_QUEUED_BYTES,
            max_observers: 16,
        }
    }
}
