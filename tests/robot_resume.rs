//! Resume: a lockstep learning stopped right after a checkpoint and resumed against the same server ends with the
//! same populations and histories as an uninterrupted one with the same seed.

use std::path::Path;

use robot_client::{Checkpoint, LearnOptions, NoopObserver, WorldLink, learn};

use crate::util::{BALL_CHASING_ALONE, link, small_learning, start_server, temporary_dir};

fn options(
    address: std::net::SocketAddr,
    out: &Path,
    resume: bool,
    stop_after_runs: Option<u64>,
) -> LearnOptions {
    LearnOptions {
        config: small_learning(21, 3, BALL_CHASING_ALONE),
        link: WorldLink::Remote(link(address)),
        out: (!resume).then(|| out.to_owned()),
        force: false,
        resume: resume.then(|| out.to_owned()),
        stop_after_runs,
        stop: robot_client::learning::StopFlag::default(),
        controls: None,
    }
}

/// The learned state of a run directory, as JSON: both engines (populations, fitness, histories, generators).
fn engines(dir: &Path) -> String {
    let checkpoint = Checkpoint::load(&dir.join("checkpoint.json")).unwrap();
    serde_json::to_string(&(
        &checkpoint.state.ball_chasing,
        &checkpoint.state.position_reaching,
    ))
    .unwrap()
}

#[test]
fn an_interrupted_then_resumed_learning_ends_like_an_uninterrupted_one() {
    let interrupted = temporary_dir("resume-interrupted");
    let uninterrupted = temporary_dir("resume-uninterrupted");

    let server = start_server(8, false);
    let first = learn(
        options(server.address(), &interrupted, false, Some(5)),
        NoopObserver,
    )
    .unwrap();
    assert!(!first.summary.finished);
    assert_eq!(first.summary.runs_scored, 5);
    // A second stop, mid-generation, as a battery change would.
    let second = learn(
        options(server.address(), &interrupted, true, Some(3)),
        NoopObserver,
    )
    .unwrap();
    assert_eq!(second.summary.runs_scored, 8);
    let resumed = learn(
        options(server.address(), &interrupted, true, None),
        NoopObserver,
    )
    .unwrap();
    assert!(resumed.summary.finished);
    drop(server);

    let fresh = start_server(8, false);
    let whole = learn(
        options(fresh.address(), &uninterrupted, false, None),
        NoopObserver,
    )
    .unwrap();
    assert!(whole.summary.finished);
    assert_eq!(resumed.summary, whole.summary);
    assert_eq!(engines(&interrupted), engines(&uninterrupted));

    std::fs::remove_dir_all(interrupted).unwrap();
    std::fs::remove_dir_all(uninterrupted).unwrap();
}

#[test]
fn a_learning_resumed_on_a_fresh_monitor_counts_the_simulated_time_before_it() {
    let dir = temporary_dir("resume-fresh-monitor");
    let server = start_server(8, false);
    let first = learn(
        options(server.address(), &dir, false, Some(5)),
        NoopObserver,
    )
    .unwrap();
    drop(server);
    assert!(first.summary.simulated_time_s > 0.0);
    // A monitor started again: its world's clock starts from 0.
    let fresh = start_server(8, false);
    let resumed = learn(options(fresh.address(), &dir, true, None), NoopObserver).unwrap();
    assert!(resumed.summary.finished);
    // The learning's simulated time is every period it walked, the first process's included (the periods' time
    // budget differs from it only by the periods outside any layer's count, a fraction of a second).
    let walked_s = resumed.summary.time.total_ns() as f64 * 1e-9;
    assert!(
        (resumed.summary.simulated_time_s - walked_s).abs() < 1.0,
        "simulated {} s, walked {walked_s} s, {} s of it before the resume",
        resumed.summary.simulated_time_s,
        first.summary.simulated_time_s
    );
    std::fs::remove_dir_all(dir).unwrap();
}
