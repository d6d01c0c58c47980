//! Which link a job uses to reach the world: an embedded monitor server reached over TCP, a remote one, or the
//! in-process world; and where the log's ground truth can be read for each.

use monitor_server::BackgroundServer;
use protocol::ClockMode;
use sim::{World, WorldConfig};

use super::core_sharing::{CorePlan, pin_current_thread};
use super::{
    Body, Heartbeat, LinkConfig, LocalLink, Monitor, ReconnectPolicy, TcpBody, TcpMonitor,
};
use crate::error::ClientError;

/// Where the monitor is, and so how the robot reaches the world.
#[derive(Debug, Clone)]
pub enum WorldLink {
    /// A monitor server started in-process on a free loopback port, reached over TCP like a remote one (the
    /// default for a new user); it allows placement when the job needs it.
    Embedded {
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
            let server = BackgroundServer::start(monitor_server::Config {
                world: world.clone(),
                seed: *seed,
                clock: ClockMode::Lockstep,
                allow_placement: placement,
                ..monitor_server::Config::default()
            })?;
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
