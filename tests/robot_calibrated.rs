//! The calibrated learning end to end: over TCP it learns exactly what it learns in-process (the same checkpoint
//! and controllers, byte for byte), and a learning stopped twice and resumed ends as an uninterrupted one.

use std::path::Path;

use robot_client::calibration::ModelSearch;
use robot_client::learning::{CalibratedConfig, Method};
use robot_client::{
    LearnOptions, LearnedBehaviour, LearningConfig, NoopObserver, Schedule, WorldLink, learn,
};
use sim::WorldConfig;

use crate::util::{link, server_config, start_server, temporary_dir};

/// A short calibrated learning of position-reaching: a walk of 10 periods per command, refits after the first
/// and second generations (the second with the last search's starts), searches from 4 starts.
fn calibrated(seed: u64) -> LearningConfig {
    let search = |first_seed| ModelSearch {
        starts: 4,
        first_seed,
        max_sweeps: 1,
        threads: 2,
    };
    LearningConfig {
        seed,
        ga: ga::GaConfig {
            population_size: 2,
            ..ga::GaConfig::default()
        },
        generations: 3,
        schedule: Schedule::Alone {
            behaviour: LearnedBehaviour::PositionReaching,
        },
        max_run_time_s: 10.0,
        method: Method::Calibrated(CalibratedConfig {
            walk_periods: 10,
            refits: vec![1, 2],
            first_search: search(5_000_000),
            search: search(6_000_000),
            last_search: search(7_000_000),
            validation_starts: 4,
        }),
        ..LearningConfig::default()
    }
}

fn options(
    link: WorldLink,
    out: &Path,
    resume: bool,
    stop_after_runs: Option<u64>,
) -> LearnOptions {
    LearnOptions {
        config: calibrated(31),
        link,
        out: (!resume).then(|| out.to_owned()),
        force: false,
        resume: resume.then(|| out.to_owned()),
        stop_after_runs,
        stop: robot_client::learning::StopFlag::default(),
        controls: None,
    }
}

/// Every file a learning wrote, as bytes, by name.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files = Vec::new();
    for entry in walk(dir) {
        let name = entry.strip_prefix(dir).unwrap().display().to_string();
        files.push((name, std::fs::read(&entry).unwrap()));
    }
    files.sort();
    files
}

fn walk(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut paths = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            paths.extend(walk(&path));
        } else {
            paths.push(path);
        }
    }
    paths
}

#[test]
fn a_calibrated_learning_over_tcp_is_the_in_process_one_and_resumes_where_it_stopped() {
    let in_process = temporary_dir("calibrated-in-process");
    let over_tcp = temporary_dir("calibrated-tcp");
    let resumed = temporary_dir("calibrated-resumed");
    let world = WorldLink::InProcess {
        world: WorldConfig::default(),
        seed: 8,
    };
    let local = learn(options(world, &in_process, false, None), NoopObserver).unwrap();
    assert!(local.summary.finished);
    assert_eq!(local.summary.runs_scored, 6);

    let server = start_server(8, false);
    let remote = WorldLink::Remote(link(server.address()));
    let tcp = learn(
        options(remote.clone(), &over_tcp, false, None),
        NoopObserver,
    )
    .unwrap();
    assert_eq!(tcp.summary, local.summary);
    assert_eq!(files(&over_tcp), files(&in_process));
    drop(server);
    // The fitted model is a world file a monitor server serves.
    let fitted: WorldConfig = serde_json::from_str(
        &std::fs::read_to_string(in_process.join("fitted-world.json")).unwrap(),
    )
    .unwrap();
    assert_ne!(fitted.motion, WorldConfig::default().motion);
    let served = monitor_server::BackgroundServer::start(monitor_server::Config {
        world: fitted,
        ..server_config(1, false)
    })
    .unwrap();
    served.stop();

    // Stopped after the first run (the walk and the first search done), then mid-generation, then to the end.
    let server = start_server(8, false);
    let remote = WorldLink::Remote(link(server.address()));
    let first = learn(
        options(remote.clone(), &resumed, false, Some(1)),
        NoopObserver,
    )
    .unwrap();
    assert!(!first.summary.finished);
    learn(
        options(remote.clone(), &resumed, true, Some(2)),
        NoopObserver,
    )
    .unwrap();
    let last = learn(options(remote, &resumed, true, None), NoopObserver).unwrap();
    assert!(last.summary.finished);
    let checkpoint = |dir: &Path| std::fs::read(dir.join("checkpoint.json")).unwrap();
    assert_eq!(checkpoint(&resumed), checkpoint(&in_process));
    for generation in 0..3 {
        let controller = |dir: &Path| {
            std::fs::read(dir.join(format!("position_reaching/gen-{generation:03}.json"))).unwrap()
        };
        assert_eq!(controller(&resumed), controller(&in_process));
    }
    for dir in [in_process, over_tcp, resumed] {
        std::fs::remove_dir_all(dir).unwrap();
    }
}
