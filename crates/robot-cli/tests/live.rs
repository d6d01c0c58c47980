//! `learn --live` and `--pace` through the binary: the view's address rule, a pace that is not a speed, a start
//! paused that needs a viewer to resume it, and a paced learning served live (with and without its log file) that
//! is the same learning as one run without either.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::{fresh_path, stderr};

fn robot_client(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_robot-client"))
        .args(args)
        .env("NO_COLOR", "1")
        .output()
        .expect("the binary runs")
}

/// A one-generation learning of seed 5 into `out`, with `extra` flags.
fn learn(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "--quiet",
        "--method",
        "ga",
        "--test-starts",
        "0",
        "--seed",
        "5",
        "--generations",
        "1",
        "--population",
        "2",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    robot_client(&args)
}

#[test]
fn a_live_view_beyond_loopback_needs_its_flag_and_nothing_is_created() {
    let out = fresh_path("live", "beyond-loopback");
    let output = learn(&out, &["--live", "0.0.0.0:0"]);
    assert!(!output.status.success());
    let error = stderr(&output);
    assert!(error.contains("beyond loopback"), "{error}");
    assert!(error.contains("--live-beyond-loopback"), "{error}");
    assert!(!out.exists(), "a refused learning creates nothing");
}

#[test]
fn a_learning_started_paused_needs_a_live_view_to_resume_it() {
    let out = fresh_path("live", "start-paused");
    let output = learn(&out, &["--start-paused"]);
    assert!(!output.status.success());
    assert!(stderr(&output).contains("--live"), "{}", stderr(&output));
    assert!(!out.exists());
}

#[test]
fn a_pace_that_is_not_a_speed_is_refused() {
    for pace in ["0", "-2", "nan", "1e9", "slow"] {
        let out = fresh_path("live", "bad-pace");
        let output = learn(&out, &["--pace", pace]);
        assert!(!output.status.success(), "--pace {pace} is accepted");
        assert!(stderr(&output).contains("--pace"), "{}", stderr(&output));
        assert!(!out.exists());
    }
}

#[test]
fn a_paced_learning_served_live_is_the_same_learning() {
    let plain = fresh_path("live", "plain");
    assert!(learn(&plain, &[]).status.success());
    let watched = fresh_path("live", "watched");
    let output = learn(&watched, &["--live", "127.0.0.1:0", "--pace", "1000"]);
    assert!(output.status.success(), "{}", stderr(&output));
    let printed = String::from_utf8_lossy(&output.stdout);
    assert!(
        printed.contains("live view on ws://127.0.0.1:"),
        "{printed}"
    );
    assert!(printed.contains("live view closed: 0 viewers"), "{printed}");
    let checkpoint = |dir: &Path| std::fs::read(dir.join("checkpoint.json")).unwrap();
    assert_eq!(checkpoint(&watched), checkpoint(&plain));
    assert!(watched.join("log.mcap").exists());

    let unlogged = fresh_path("live", "unlogged");
    let output = learn(&unlogged, &["--live", "127.0.0.1:0", "--no-log"]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert_eq!(checkpoint(&unlogged), checkpoint(&plain));
    assert!(
        !unlogged.join("log.mcap").exists(),
        "--no-log writes no file, even watched live"
    );
    let printed = String::from_utf8_lossy(&output.stdout);
    assert!(!printed.contains("log in"), "{printed}");
}
