//! Where the monitor is: the flags shared by `learn` and `test`.

use std::net::{SocketAddr, ToSocketAddrs};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use anyhow::{Context, Result};
use clap::Args;
use robot_client::{Heartbeat, LinkConfig, ReconnectPolicy, WorldLink};
use sim::WorldConfig;

use crate::embedded::EmbeddedMonitor;

/// Where the monitor is.
#[derive(Debug, Clone, Args)]
pub(crate) struct MonitorArgs {
    /// Connect to a running monitor server at ADDR (host:port); without it an embedded server is started
    /// in-process on a free loopback port and reached over TCP.
    #[arg(long, value_name = "ADDR")]
    monitor: Option<String>,
    /// The monitor's shared token (needed when it listens beyond loopback).
    #[arg(long, env = "MONITOR_TOKEN", hide_env_values = true)]
    token: Option<String>,
    /// Skip TCP altogether: run the world in-process through the local link (for benchmarks and comparisons).
    #[arg(long, conflicts_with = "monitor")]
    in_process: bool,
    /// The embedded or in-process world's seed (default: the client's seed).
    #[arg(long, value_name = "N")]
    world_seed: Option<u64>,
    /// Make the embedded or in-process world noiseless (no motion spread, slips, sensor noise or missed
    /// detections).
    #[arg(long)]
    noiseless: bool,
    /// The embedded or in-process world's configuration (JSON, the `sim::WorldConfig` shape, as the monitor
    /// server's `--world-config` reads it), e.g. `worlds/real-robot.json`; `--noiseless` then takes its noise away.
    #[arg(long, value_name = "FILE", conflicts_with = "monitor")]
    world: Option<PathBuf>,
    /// Connection attempts after a lost connection before giving up.
    #[arg(long, default_value_t = 10, value_name = "N")]
    reconnect_attempts: u32,
    /// The first wait between reconnection attempts, in milliseconds (it doubles after each failure; 1 to 60 000).
    #[arg(long, default_value_t = 100, value_name = "MS", value_parser = clap::value_parser!(u64).range(1..=60_000))]
    reconnect_delay_ms: u64,
    /// The longest wait between reconnection attempts, in milliseconds (1 to 600 000).
    #[arg(long, default_value_t = 2000, value_name = "MS", value_parser = clap::value_parser!(u64).range(1..=600_000))]
    reconnect_max_delay_ms: u64,
    /// With `--monitor`: ping the monitor after this many milliseconds without a word from it while waiting for
    /// it (a lockstep walk may wait long for other robots; the monitor answers pings meanwhile).
    #[arg(long, default_value_t = 2000, value_name = "MS", value_parser = clap::value_parser!(u64).range(1..))]
    heartbeat_ms: u64,
    /// With `--monitor`: count the connection as lost, and reconnect, after this many milliseconds without a byte
    /// from the monitor (a frozen monitor, a broken link); longer than `--heartbeat-ms`.
    #[arg(long, default_value_t = 10_000, value_name = "MS")]
    link_timeout_ms: u64,
}

impl MonitorArgs {
    /// The link to the world these flags name, with `seed` for a world that has none of its own.
    pub(crate) fn link(&self, seed: u64) -> Result<WorldLink> {
        let reconnect = ReconnectPolicy {
            attempts: self.reconnect_attempts,
            initial_delay: Duration::from_millis(self.reconnect_delay_ms),
            max_delay: Duration::from_millis(self.reconnect_max_delay_ms),
        };
        let heartbeat = Heartbeat {
            interval: Duration::from_millis(self.heartbeat_ms),
            timeout: Duration::from_millis(self.link_timeout_ms),
        };
        heartbeat
            .validate()
            .context("--heartbeat-ms and --link-timeout-ms")?;
        let mut world = match &self.world {
            Some(path) => read_world(path)?,
            None => WorldConfig::default(),
        };
        if self.noiseless {
            world = world.without_noise();
        }
        let seed = self.world_seed.unwrap_or(seed);
        Ok(match &self.monitor {
            Some(address) => {
                let address: SocketAddr = address
                    .to_socket_addrs()
                    .with_context(|| format!("cannot resolve the monitor address `{address}`"))?
                    .next()
                    .with_context(|| {
                        format!("the monitor address `{address}` resolves to nothing")
                    })?;
                WorldLink::Remote(LinkConfig {
                    address,
                    token: self.token.clone(),
                    reconnect,
                    heartbeat,
                })
            }
            None if self.in_process => WorldLink::InProcess { world, seed },
            None => WorldLink::Embedded {
                server: Arc::new(EmbeddedMonitor),
                world,
                seed,
                reconnect,
                share_core: true,
            },
        })
    }
}

/// Reads and validates a world configuration file.
pub(crate) fn read_world(path: &Path) -> Result<WorldConfig> {
    let text = robot_client::read_bounded(path, "a world file")?;
    let world: WorldConfig = serde_json::from_str(&text)
        .with_context(|| format!("parsing the world configuration {}", path.display()))?;
    world
        .validate()
        .with_context(|| format!("invalid world configuration {}", path.display()))?;
    Ok(world)
}
