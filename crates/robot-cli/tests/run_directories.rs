//! Run directories as a user meets them through the binary: a fresh learning never overwrites one (`--force`
//! starts over, and only over a learning's own files), a refused setting, an unreachable monitor or a missing
//! `--resume` directory leaves nothing behind, resuming a finished learning changes nothing, a second learner is
//! locked out of a directory in use, but not by a learner killed with SIGKILL, and the experiments refuse a used
//! `--out`.

use std::net::TcpListener;
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::sync::mpsc;
use std::time::Duration;

mod common;
use common::{files_where, fresh_path, stderr};

/// A short learning: one behaviour alone, population 2, runs of at most 2 s.
const SMALL: &[&str] = &[
    "--quiet",
    "--method",
    "ga",
    "--test-starts",
    "0",
    "--schedule",
    "alone",
    "--behaviour",
    "ball-chasing",
    "--population",
    "2",
    "--max-run-time",
    "2",
];

fn robot_client(args: &[&str]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_robot-client"));
    command.args(args).env("RUST_BACKTRACE", "1");
    command
}

fn run(args: &[&str]) -> Output {
    robot_client(args).output().expect("the binary runs")
}

/// A small learning of `generations` generations into `out`, `extra` flags appended.
fn learn(out: &Path, generations: &str, extra: &[&str]) -> Output {
    let mut args = SMALL.to_vec();
    args.extend(["--generations", generations, "--out", out.to_str().unwrap()]);
    args.extend(extra);
    run(&args)
}

#[test]
fn a_fresh_learning_refuses_a_used_directory_and_changes_nothing_in_it() {
    let out = fresh_path("rundir", "used");
    assert!(learn(&out, "2", &["--no-log"]).status.success());
    let before = files_where(&out, |_| true);
    assert!(before.contains_key(Path::new("checkpoint.json")));

    let again = learn(&out, "1", &["--no-log", "--seed", "5"]);
    assert!(!again.status.success(), "refused");
    let message = stderr(&again);
    assert!(message.starts_with("error: "), "{message}");
    assert!(
        message.contains(out.to_str().unwrap()),
        "names it: {message}"
    );
    assert!(
        message.contains("--resume") && message.contains("--force"),
        "says what to do: {message}"
    );
    assert_eq!(files_where(&out, |_| true), before, "nothing in it changed");
    std::fs::remove_dir_all(out).unwrap();
}

#[test]
fn force_starts_over_but_only_over_a_learnings_own_files() {
    let out = fresh_path("rundir", "force");
    assert!(learn(&out, "2", &[]).status.success());
    let controller = |generation: usize| {
        out.join("ball_chasing")
            .join(format!("gen-{generation:03}.json"))
    };
    assert!(controller(1).exists());

    // A file of the user's own: --force refuses, and removes nothing.
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let before = files_where(&out, |_| true);
    let refused = learn(&out, "1", &["--force", "--no-log"]);
    assert!(!refused.status.success());
    let message = stderr(&refused);
    assert!(message.contains("notes.txt"), "names the file: {message}");
    assert_eq!(files_where(&out, |_| true), before, "nothing removed");

    std::fs::remove_file(out.join("notes.txt")).unwrap();
    let forced = learn(&out, "1", &["--force", "--no-log", "--seed", "5"]);
    assert!(forced.status.success(), "{}", stderr(&forced));
    // Only the new learning's files: one generation, no old controller or log mixed in.
    assert!(controller(0).exists());
    assert!(
        !controller(1).exists(),
        "the old learning's generation 1 is gone"
    );
    assert!(!out.join("log.mcap").exists(), "the old log is gone");
    let checkpoint: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("checkpoint.json")).unwrap()).unwrap();
    assert_eq!(checkpoint["config"]["seed"], 5);
    assert_eq!(checkpoint["config"]["generations"], 1);
    std::fs::remove_dir_all(out).unwrap();
}

#[test]
fn a_refused_setting_leaves_no_directory_behind() {
    let out = fresh_path("rundir", "refused");
    let refused = learn(&out, "0", &["--no-log"]);
    assert!(!refused.status.success());
    assert!(
        stderr(&refused).contains("generations"),
        "{}",
        stderr(&refused)
    );
    assert!(!out.exists(), "no empty --out directory left behind");
}

#[test]
fn resuming_a_missing_directory_is_an_error_and_creates_nothing() {
    let out = fresh_path("rundir", "missing");
    let refused = run(&[
        "--quiet",
        "--test-starts",
        "0",
        "--no-log",
        "--resume",
        out.to_str().unwrap(),
    ]);
    assert!(!refused.status.success());
    let message = stderr(&refused);
    assert!(message.contains(out.to_str().unwrap()), "{message}");
    assert!(message.contains("does not exist"), "{message}");
    assert!(!out.exists(), "not created");
}

#[test]
fn resuming_a_finished_learning_says_so_and_changes_nothing() {
    let out = fresh_path("rundir", "finished");
    assert!(learn(&out, "1", &[]).status.success());
    let before = files_where(&out, |_| true);
    let resumed = run(&[
        "--quiet",
        "--test-starts",
        "0",
        "--resume",
        out.to_str().unwrap(),
    ]);
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    let stdout = String::from_utf8_lossy(&resumed.stdout);
    assert!(stdout.contains("already finished"), "{stdout}");
    assert_eq!(
        files_where(&out, |_| true),
        before,
        "no new log, the summary's simulated time kept"
    );
    std::fs::remove_dir_all(out).unwrap();
}

#[test]
fn a_setting_given_with_resume_is_refused_with_the_reason_and_changes_nothing() {
    let out = fresh_path("rundir", "resume-settings");
    assert!(learn(&out, "1", &[]).status.success());
    let before = files_where(&out, |_| true);
    for (flags, named) in [
        (&["--generations", "5"][..], "--generations"),
        (
            &["--mutation", "0.05", "--elite", "2"][..],
            "--mutation, --elite",
        ),
        (&["--seed", "7"][..], "--seed"),
        (&["--method", "calibrated"][..], "--method"),
    ] {
        let mut args = vec!["--quiet", "--test-starts", "0"];
        args.extend_from_slice(flags);
        args.extend_from_slice(&["--resume", out.to_str().unwrap()]);
        let refused = run(&args);
        assert!(!refused.status.success(), "{flags:?} was taken");
        let message = stderr(&refused);
        assert!(message.contains(named), "{flags:?}: {message}");
        assert!(message.contains("--resume"), "{message}");
        assert_eq!(files_where(&out, |_| true), before, "{flags:?}");
    }
    std::fs::remove_dir_all(out).unwrap();
}

/// Waits (at most a minute, for a slow machine) until a learner connects to `listener`, which never answers,
/// so the learner stays in its run directory until it is killed.
fn accepted(listener: &TcpListener) -> std::net::TcpStream {
    let listener = listener.try_clone().unwrap();
    let (send, receive) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = send.send(listener.accept().map(|(stream, _)| stream));
    });
    receive
        .recv_timeout(Duration::from_secs(60))
        .expect("the learner connects")
        .unwrap()
}

fn held_learner(out: &Path, address: &str) -> Child {
    let mut args = SMALL.to_vec();
    args.extend([
        "--no-log",
        "--monitor",
        address,
        "--out",
        out.to_str().unwrap(),
    ]);
    robot_client(&args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

#[test]
fn a_second_learner_is_locked_out_but_a_killed_one_holds_nothing() {
    let out = fresh_path("rundir", "locked");
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let address = listener.local_addr().unwrap().to_string();

    let mut first = held_learner(&out, &address);
    // It opens its run directory before it connects.
    let _first_link = accepted(&listener);
    let second = learn(&out, "1", &["--no-log"]);
    assert!(!second.status.success(), "locked out");
    let message = stderr(&second);
    assert!(message.contains(out.to_str().unwrap()), "{message}");
    assert!(
        message.contains(&format!("pid {}", first.id())),
        "names the holder: {message}"
    );

    // SIGKILL: no chance to clean up, yet the OS drops its lock.
    first.kill().unwrap();
    first.wait().unwrap();
    let mut third = held_learner(&out, &address);
    let _third_link = accepted(&listener);
    third.kill().unwrap();
    third.wait().unwrap();
    std::fs::remove_dir_all(out).unwrap();
}

#[test]
fn absurd_settings_are_refused_by_name() {
    for (flag, value, field) in [
        ("--max-run-time", "1e308", "max_run_time_s"),
        ("--population", "1000000000", "population_size"),
        ("--target", "99999,0", "targets"),
    ] {
        let out = fresh_path("rundir", "absurd");
        // With the log on: a learning refused once the monitor tells the pitch creates no log either.
        let mut args = vec![
            "--quiet",
            "--method",
            "ga",
            "--test-starts",
            "0",
            "--generations",
            "1",
            flag,
            value,
        ];
        for (default_flag, default_value) in [("--population", "2"), ("--max-run-time", "2")] {
            if default_flag != flag {
                args.extend([default_flag, default_value]);
            }
        }
        args.extend(["--out", out.to_str().unwrap()]);
        let refused = run(&args);
        let message = stderr(&refused);
        assert_eq!(refused.status.code(), Some(1), "{flag} {value}: {message}");
        assert!(
            message.contains(field),
            "{flag} {value} names {field}: {message}"
        );
        assert!(
            !out.exists(),
            "{flag} {value}: no directory, no log left behind"
        );
    }
}

#[test]
fn the_experiments_refuse_a_used_output_directory_and_change_nothing() {
    for command in ["experiment", "transfer"] {
        let out = fresh_path("rundir", command);
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("results.md"), "earlier results").unwrap();
        let mut args = vec![
            command,
            "--quiet",
            "--seeds",
            "1",
            "--out",
            out.to_str().unwrap(),
        ];
        if command == "experiment" {
            // Small enough to finish quickly if it were not refused.
            args.extend([
                "--method",
                "hand_written",
                "--schedule",
                "episodic",
                "--no-robustness",
            ]);
            args.extend(["--test-starts", "1", "--threads", "1"]);
        }
        let refused = run(&args);
        let message = stderr(&refused);
        assert_eq!(refused.status.code(), Some(1), "{command}: {message}");
        assert!(message.contains(out.to_str().unwrap()), "{message}");
        assert_eq!(
            std::fs::read_to_string(out.join("results.md")).unwrap(),
            "earlier results"
        );
        std::fs::remove_dir_all(out).unwrap();
    }
}

#[test]
fn a_learning_that_never_reaches_its_monitor_leaves_no_directory_behind() {
    let out = fresh_path("rundir", "unreachable");
    // A port nobody listens on any more.
    let address = TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .to_string();
    let mut args = SMALL.to_vec();
    args.extend(["--monitor", &address, "--reconnect-attempts", "1"]);
    args.extend(["--reconnect-delay-ms", "1", "--out", out.to_str().unwrap()]);
    let refused = run(&args);
    assert_eq!(refused.status.code(), Some(1), "{}", stderr(&refused));
    assert!(!out.exists(), "no empty directory left behind");
}
