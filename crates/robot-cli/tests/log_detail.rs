//! `learn --log-detail` as a user meets it through the binary: the default level is `runs`, each level says
//! itself in the log's metadata, the levels hold less and less of the control periods, and the learning, its
//! checkpoint and its controllers are the same whatever the log holds.

use std::path::Path;
use std::process::{Command, Output};

use robot_review::Review;

mod common;
use common::{files_where, fresh_path};

/// A short learning: one behaviour alone, population 2, one generation of runs of at most 2 s.
const SMALL: &[&str] = &[
    "--quiet",
    "--method",
    "ga",
    "--test-starts",
    "0",
    "--seed",
    "3",
    "--schedule",
    "alone",
    "--behaviour",
    "ball-chasing",
    "--population",
    "2",
    "--generations",
    "1",
    "--max-run-time",
    "2",
];

fn learn(out: &Path, extra: &[&str]) -> Output {
    let mut args = SMALL.to_vec();
    args.extend(["--out", out.to_str().unwrap()]);
    args.extend(extra);
    Command::new(env!("CARGO_BIN_EXE_robot-client"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("the binary runs")
}

#[test]
fn each_level_holds_less_of_the_periods_and_the_learning_stays_the_same() {
    let levels = [
        ("summary", vec!["--log-detail", "summary"]),
        ("runs", vec![]),
        ("full", vec!["--log-detail", "full"]),
    ];
    let mut learned = Vec::new();
    let mut sizes = Vec::new();
    for (level, flags) in levels {
        let out = fresh_path("log-detail", level);
        let output = learn(&out, &flags);
        assert!(
            output.status.success(),
            "{level}: {}",
            String::from_utf8_lossy(&output.stderr)
        );
        let log = out.join("log.mcap");
        let review = Review::read(&log).expect("the log reads back");
        // Without the flag, the level is `runs`.
        assert_eq!(review.metadata["log_detail"], level);
        assert_eq!(review.runs.len(), 2, "{level}: every run is there");
        assert_eq!(review.generations.len(), 1, "{level}");
        assert_eq!(!review.truth, level == "summary", "{level}: the true poses");
        sizes.push(std::fs::metadata(&log).unwrap().len());
        learned.push(files_where(&out, |name| {
            !["log.mcap", "learner.lock"].contains(&name)
        }));
        std::fs::remove_dir_all(out).unwrap();
    }
    assert!(sizes[0] < sizes[1] && sizes[1] < sizes[2], "{sizes:?}");
    assert!(learned[0].contains_key(Path::new("checkpoint.json")));
    assert_eq!(learned[0], learned[1], "summary against runs");
    assert_eq!(learned[1], learned[2], "runs against full");
}

#[test]
fn a_level_of_detail_without_a_log_is_refused() {
    let out = fresh_path("log-detail", "refused");
    let output = learn(&out, &["--no-log", "--log-detail", "full"]);
    assert!(!output.status.success());
    let message = String::from_utf8_lossy(&output.stderr);
    assert!(message.contains("--log-detail"), "{message}");
    assert!(!out.exists(), "nothing written");
}
