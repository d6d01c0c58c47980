//! Helpers shared by the end-to-end tests: a monitor server on a free loopback port, and small learning budgets.

use std::path::PathBuf;
use std::time::Duration;

use monitor_server::{BackgroundServer, Config};
use protocol::ClockMode;
use robot_client::{
    LearnOptions, LearnedBehaviour, LearningConfig, LinkConfig, ReconnectPolicy, Schedule,
    WorldLink,
};
use sim::WorldConfig;

/// Starts a lockstep monitor server with the default (noisy) world and `seed`, on 127.0.0.1 and a free port.
pub(crate) fn start_server(seed: u64, allow_placement: bool) -> BackgroundServer {
    BackgroundServer::start(server_config(seed, allow_placement)).expect("the server starts")
}

/// The configuration [`start_server`] uses.
pub(crate) fn server_config(seed: u64, allow_placement: bool) -> Config {
    Config {
        world: WorldConfig::default(),
        seed,
        clock: ClockMode::Lockstep,
        allow_placement,
        ..Config::default()
    }
}

/// A link to `server` that retries quickly.
pub(crate) fn link(address: std::net::SocketAddr) -> LinkConfig {
    LinkConfig {
        address,
        token: None,
        reconnect: ReconnectPolicy {
            attempts: 20,
            initial_delay: Duration::from_millis(10),
            max_delay: Duration::from_millis(200),
        },
        ..LinkConfig::new(address)
    }
}

/// A fresh learning of `config` over TCP with the monitor at `address`, into `out`.
pub(crate) fn learn_options(
    config: LearningConfig,
    address: std::net::SocketAddr,
    out: PathBuf,
) -> LearnOptions {
    LearnOptions {
        config,
        link: WorldLink::Remote(link(address)),
        out: Some(out),
        force: false,
        resume: None,
        stop_after_runs: None,
        stop: robot_client::learning::StopFlag::default(),
        controls: None,
    }
}

/// A short learning: population 4, `generations` generations, runs of at most 10 s.
pub(crate) fn small_learning(seed: u64, generations: usize, schedule: Schedule) -> LearningConfig {
    LearningConfig {
        seed,
        ga: ga::GaConfig {
            population_size: 4,
            ..ga::GaConfig::default()
        },
        generations,
        schedule,
        max_run_time_s: 10.0,
        ..LearningConfig::default()
    }
}

/// Ball-chasing alone.
pub(crate) const BALL_CHASING_ALONE: Schedule = Schedule::Alone {
    behaviour: LearnedBehaviour::BallChasing,
};

/// A fresh, empty directory under the system's temporary directory.
pub(crate) fn temporary_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("e2e-robot-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a temporary directory");
    dir
}
