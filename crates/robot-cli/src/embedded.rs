//! The embedded monitor server: a `monitor-server` on a thread of this process, started for a job by the robot's
//! link ([`robot_client::link::EmbeddedServer`]), since the robot's own crate cannot name the server.

use std::error::Error;

use monitor_server::{BackgroundServer, Config};
use protocol::ClockMode;
use robot_client::link::{EmbeddedServer, StartedServer};
use sim::WorldConfig;

/// Starts a [`BackgroundServer`] in lockstep for each job of a `WorldLink::Embedded` link.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct EmbeddedMonitor;

impl EmbeddedServer for EmbeddedMonitor {
    fn start(
        &self,
        world: &WorldConfig,
        seed: u64,
        placement: bool,
    ) -> Result<StartedServer, Box<dyn Error + Send + Sync>> {
        let server = BackgroundServer::start(Config {
            world: world.clone(),
            seed,
            clock: ClockMode::Lockstep,
            allow_placement: placement,
            ..Config::default()
        })?;
        Ok(StartedServer::new(server.address(), move || server.stop()))
    }
}
