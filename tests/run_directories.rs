//! Run directories over TCP: a fresh learning never overwrites an earlier one, a learning refused for its
//! settings (also one refused only once the monitor tells the pitch) leaves no directory behind, resuming a
//! finished learning changes nothing, a directory another learner holds is refused naming the holder, and a
//! checkpoint missing a learned behaviour's GA is refused by name.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::Point2;
use robot_client::learning::RunDirectory;
use robot_client::{LearnOptions, NoopObserver, learn, learn_logged};
use robot_log::McapLog;

use crate::util::{BALL_CHASING_ALONE, learn_options, small_learning, start_server, temporary_dir};

/// Every file under `dir` with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut files = BTreeMap::new();
    let mut pending = vec![dir.to_owned()];
    while let Some(next) = pending.pop() {
        for entry in std::fs::read_dir(&next).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                pending.push(path);
            } else {
                files.insert(path.clone(), std::fs::read(&path).unwrap());
            }
        }
    }
    files
}

/// The options that resume the learning in `dir`.
fn resume(options: LearnOptions, dir: &Path) -> LearnOptions {
    LearnOptions {
        out: None,
        resume: Some(dir.to_owned()),
        ..options
    }
}

#[test]
fn a_fresh_learning_into_a_used_directory_is_refused_and_changes_nothing() {
    let server = start_server(51, false);
    let out = temporary_dir("rundir-used");
    let options = |seed| {
        learn_options(
            small_learning(seed, 2, BALL_CHASING_ALONE),
            server.address(),
            out.clone(),
        )
    };
    learn(options(51), NoopObserver).expect("the first learning runs");
    let before = snapshot(&out);
    let error = learn(options(52), NoopObserver)
        .expect_err("a second fresh learning is refused")
        .to_string();
    assert!(error.contains(out.to_str().unwrap()), "{error}");
    assert_eq!(
        snapshot(&out),
        before,
        "checkpoint and controllers untouched"
    );
    std::fs::remove_dir_all(out).unwrap();
}

#[test]
fn a_learning_refused_for_its_settings_leaves_no_directory() {
    let server = start_server(53, false);
    let parent = temporary_dir("rundir-refused");
    // Refused before anything is created.
    let mut config = small_learning(53, 1, BALL_CHASING_ALONE);
    config.max_run_time_s = 1e308;
    let out = parent.join("run-time");
    let error = learn(
        learn_options(config, server.address(), out.clone()),
        NoopObserver,
    )
    .expect_err("refused")
    .to_string();
    assert!(error.contains("max_run_time_s"), "{error}");
    assert!(!out.exists(), "no directory left behind");
    // Refused once the monitor says the pitch: a target off it.
    let mut config = small_learning(53, 1, BALL_CHASING_ALONE);
    config.targets = vec![Point2::new(0.0, 5000.0)];
    let out = parent.join("off-pitch");
    let error = learn(
        learn_options(config, server.address(), out.clone()),
        NoopObserver,
    )
    .expect_err("refused")
    .to_string();
    assert!(
        error.contains("targets") && error.contains("off the pitch"),
        "{error}"
    );
    assert!(!out.exists(), "no directory left behind");
    std::fs::remove_dir_all(parent).unwrap();
}

#[test]
fn resuming_a_finished_learning_changes_nothing() {
    let server = start_server(54, false);
    let out = temporary_dir("rundir-finished");
    let options = || {
        learn_options(
            small_learning(54, 1, BALL_CHASING_ALONE),
            server.address(),
            out.clone(),
        )
    };
    let first = learn_logged(options(), NoopObserver, &McapLog).expect("the learning runs");
    assert!(first.summary.finished);
    let before = snapshot(&out);
    let again = learn_logged(resume(options(), &out), NoopObserver, &McapLog).expect("resumed");
    assert_eq!(
        again.summary, first.summary,
        "the summary it ended with, simulated time kept"
    );
    assert_eq!(again.log, None, "no new log");
    assert_eq!(snapshot(&out), before, "nothing written");
    std::fs::remove_dir_all(out).unwrap();
}

#[test]
fn a_checkpoint_without_a_learned_behaviours_ga_is_refused_by_name() {
    let server = start_server(55, false);
    let out = temporary_dir("rundir-null-engine");
    let options = || {
        learn_options(
            small_learning(55, 2, BALL_CHASING_ALONE),
            server.address(),
            out.clone(),
        )
    };
    learn(
        LearnOptions {
            stop_after_runs: Some(2),
            ..options()
        },
        NoopObserver,
    )
    .expect("the learning runs");
    let path = out.join("checkpoint.json");
    let mut checkpoint: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    checkpoint["state"]["ball_chasing"] = serde_json::Value::Null;
    std::fs::write(&path, checkpoint.to_string()).unwrap();
    let before = snapshot(&out);
    let error = learn(resume(options(), &out), NoopObserver)
        .expect_err("refused")
        .to_string();
    assert!(
        error.contains("state.ball_chasing") && error.contains("checkpoint.json"),
        "{error}"
    );
    assert_eq!(snapshot(&out), before, "nothing written");
    std::fs::remove_dir_all(out).unwrap();
}

#[test]
fn a_directory_another_learner_holds_is_refused_naming_the_holder() {
    let server = start_server(56, false);
    let out = temporary_dir("rundir-held");
    let options = || {
        learn_options(
            small_learning(56, 1, BALL_CHASING_ALONE),
            server.address(),
            out.clone(),
        )
    };
    let held = RunDirectory::start(&out, false).expect("the directory is free");
    let error = learn(options(), NoopObserver)
        .expect_err("locked out")
        .to_string();
    assert!(
        error.contains(out.to_str().unwrap())
            && error.contains(&format!("pid {}", std::process::id())),
        "{error}"
    );
    held.release();
    learn(options(), NoopObserver).expect("free once released");
    std::fs::remove_dir_all(out).unwrap();
}
