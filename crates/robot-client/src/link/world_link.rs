//! Which link a job uses to reach the world: an embedded monitor server reached over TCP, a remote one, or the
//! in-process world; and where the log's ground truth can be read for each.
//!
//! The robot's code cannot name the server: an embedded one is started by the application, through the
//! [`EmbeddedServer`] it hands in with the link, when a job needs it, and the job is handed its address.

use std::error::Error;
use std::fmt;
use std::net::SocketAddr;
use std::sync::Arc;

use sim::{World, WorldConfig};

use super::core_sharing::{CorePlan, pin_current_thread};
use super::{
    Body, Heartbeat, LinkConfig, LocalLink, Monitor, ReconnectPolicy, TcpBody, TcpMonitor,
};
use crate::error::ClientError;

/// Starts the monitor server of a [`WorldLink::Embedded`] link: the application's part (the robot's code has no
/// server), called once per job, after the job's own checks and before its first connection.
pub trait EmbeddedServer: fmt::Debug + Send + Sync {
    /// Starts a monitor server in lockstep on a free loopback port, hosting `world` with `seed` and allowing
    /// placement when `placement`, and returns once it accepts connections.
    ///
    /// # Errors
    ///
    /// The server could not start (binding failed, the world or the settings were refused); the job fails with
    /// [`ClientError::Server`] carrying it.
    fn start(
        &self,
        world: &WorldConfig,
        seed: u64,
        placement: bool,
    ) -> Result<StartedServer, Box<dyn Error + Send + Sync>>;
}

/// A monitor server the application started for one job: the address the job connects to, and how it stops.
///
/// Stopped by [`StartedServer::stop`] when the job is over; dropping it drops what stops it, which must then stop
/// the server too (a `BackgroundServer` does).
pub struct StartedServer {
    address: SocketAddr,
    stop: Box<dyn FnOnce() + Send>,
}

impl StartedServer {
    /// A server listening on `address`, which `stop` stops (gracefully, returning once it has).
    #[must_use]
    pub fn new(address: SocketAddr, stop: impl FnOnce() + Send + 'static) -> StartedServer {
        StartedServer {
            address,
            stop: Box::new(stop),
        }
    }

    /// The address clients connect to.
    #[must_use]
    pub fn address(&self) -> SocketAddr {
        self.address
    }

    /// Stops the server.
    pub fn stop(self) {
        (self.stop)();
    }
}

impl fmt::Debug for StartedServer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("StartedServer")
            .field("address", &self.address)
            .finish_non_exhaustive()
    }
}

/// Where the monitor is, and so how the robot reaches the world.
#[derive(Debug, Clone)]
pub enum WorldLink {
    /// A monitor server started for the job on a free loopback port by the application's [`EmbeddedServer`],
    /// reached over TCP like a remote one (the default for a new user); it allows placement when the job needs
    /// it.
    Embedded {
        /// Starts the server.
        server: Arc<dyn EmbeddedServer>,
        /// The simulated world it hosts.
        world: WorldConfig,
        /// The world's seed.
        seed: u64,
        /// How a lost connection is retried.
        reconnect: ReconnectPolicy,
        /// Runs the robot's thread and the embedded server's thread on one core, and the MCAP logger on another
        /// (lockstep turns are then context switches, not wake-ups of an idle core: several times faster on an
        /// otherwise idle machine). Pins the calling thread for good.
        share_core: bool,
    },
    /// A running monitor server.
    Remote(LinkConfig),
    /// No network: the in-process [`LocalLink`] over a world of its own.
    InProcess {
        /// The simulated world.
        world: WorldConfig,
        /// The world's seed.
        seed: u64,
    },
}

/// Where the log's ground truth can be read, given to a job by `with_links_and_truth` and to the log by the
/// learning.
#[derive(Debug, Clone, Copy)]
pub enum TruthSource<'a> {
    /// A monitor server: an observer connection of the log's own (a real monitor without truth refuses it), and
    /// the core the logger should run on.
    Tcp(&'a LinkConfig, Option<core_affinity::CoreId>),
    /// The in-process world.
    Local(&'a LocalLink),
}

/// Runs `job` over the body and monitor of `link` (the embedded server, if any, lives while it runs).
pub(crate) fn with_links<R>(
    link: &WorldLink,
    placement: bool,
    robot: Option<sim::RobotId>,
    job: impl FnOnce(&mut dyn Body, &mut dyn Monitor) -> Result<R, ClientError>,
) -> Result<R, ClientError> {
    with_links_and_truth(link, placement, robot, |body, monitor, _| {
        job(body, monitor)
    })
}

/// As [`with_links`], and tells the job where the ground truth of the log can be read.
pub(crate) fn with_links_and_truth<R>(
    link: &WorldLink,
    placement: bool,
    robot: Option<sim::RobotId>,
    job: impl FnOnce(&mut dyn Body, &mut dyn Monitor, TruthSource<'_>) -> Result<R, ClientError>,
) -> Result<R, ClientError> {
    match link {
        WorldLink::Embedded {
            server,
            world,
            seed,
            reconnect,
            share_core,
        } => {
            let cores = if *share_core {
                CorePlan::for_this_machine()
            } else {
                CorePlan::none()
            };
            // Before the server starts, so that its thread inherits the core.
            pin_current_thread(cores.pair);
            let server = server
                .start(world, *seed, placement)
                .map_err(ClientError::Server)?;
            tracing::info!(address = %server.address(), "embedded monitor server started");
            let link = LinkConfig {
                address: server.address(),
                token: None,
                reconnect: *reconnect,
                // An embedded server cannot freeze apart from this process; the default only bounds a bug.
                heartbeat: Heartbeat::default(),
            };
            let mut body = TcpBody::connect(link.clone(), robot)?;
            let mut monitor = TcpMonitor::connect(link.clone())?;
            let result = job(
                &mut body,
                &mut monitor,
                TruthSource::Tcp(&link, cores.others),
            );
            drop((body, monitor));
            server.stop();
            result
        }
        WorldLink::Remote(link) => {
            let mut body = TcpBody::connect(link.clone(), robot)?;
            let mut monitor = TcpMonitor::connect(link.clone())?;
            job(&mut body, &mut monitor, TruthSource::Tcp(link, None))
        }
        WorldLink::InProcess { world, seed } => {
            let link = LocalLink::new(World::new(world.clone(), *seed)?, placement);
            let (mut body, mut monitor) = (link.clone(), link.clone());
            job(&mut body, &mut monitor, TruthSource::Local(&link))
        }
    }
}
