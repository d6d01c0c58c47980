//! What the binary writes to stderr: a user's mistake is one clear line and a failing exit status, never a stack
//! backtrace, even with `RUST_BACKTRACE=1` set (as it is in this project's environment); log lines carry colour
//! codes only on a terminal.

use std::process::Command;

fn robot_client(args: &[&str]) -> (bool, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_robot-client"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("the binary runs");
    (
        output.status.success(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

#[test]
fn a_missing_controller_file_is_one_line_naming_it() {
    let (ok, stderr) = robot_client(&["test", "/nonexistent/gen-029.json"]);
    assert!(!ok, "a failing exit status");
    assert!(!stderr.contains("backtrace"), "no backtrace: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line: {stderr}");
    assert!(lines[0].starts_with("error: "), "{stderr}");
    assert!(
        lines[0].contains("/nonexistent/gen-029.json"),
        "names the file: {stderr}"
    );
}

#[test]
fn a_bad_world_file_says_what_is_wrong_with_it() {
    let dir = std::env::temp_dir().join(format!("robot-cli-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let world = dir.join("world.json");
    std::fs::write(&world, "{\"pitch\": 3}").unwrap();
    let (ok, stderr) = robot_client(&["--world", world.to_str().unwrap(), "--in-process"]);
    assert!(!ok);
    assert!(!stderr.contains("backtrace"), "no backtrace: {stderr}");
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(stderr.contains("world.json"), "names the file: {stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn log_lines_to_a_pipe_carry_no_colour_codes() {
    let dir = std::env::temp_dir().join(format!("robot-cli-colour-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let output = Command::new(env!("CARGO_BIN_EXE_robot-client"))
        .args([
            "--quiet",
            "--no-log",
            "--generations",
            "1",
            "--population",
            "2",
        ])
        .args(["--max-run-time", "2", "--out", dir.to_str().unwrap()])
        .env("RUST_LOG", "info")
        .output()
        .expect("the binary runs");
    assert!(output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("embedded monitor server started"),
        "{stderr}"
    );
    assert!(
        !stderr.contains('\u{1b}'),
        "no escape codes in a pipe: {stderr:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_negative_number_reaches_the_settings_check() {
    let (ok, stderr) = robot_client(&["--mutation", "-0.1", "--quiet", "--in-process"]);
    assert!(!ok);
    assert!(!stderr.contains("unexpected argument"), "{stderr}");
    assert_eq!(
        stderr.matches("mutation_probability").count(),
        1,
        "said once, not again as its own cause: {stderr}"
    );
}

#[test]
fn a_test_names_its_end_as_the_log_does_and_its_path_csv_has_a_header() {
    let dir = std::env::temp_dir().join(format!("robot-cli-path-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let run = Command::new(env!("CARGO_BIN_EXE_robot-client"))
        .args(["--quiet", "--no-log", "--in-process", "--generations", "1"])
        .args(["--population", "2", "--out", dir.to_str().unwrap()])
        .output()
        .expect("the binary runs");
    assert!(run.status.success());
    let controller = dir.join("position_reaching/gen-000.json");
    let output = Command::new(env!("CARGO_BIN_EXE_robot-client"))
        .args([
            "test",
            controller.to_str().unwrap(),
            "--in-process",
            "--path",
        ])
        .args(["--start", "-1000,-500,-90"])
        .output()
        .expect("the binary runs");
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "{stdout}");
    let mut lines = stdout.lines();
    let summary = lines.next().unwrap();
    assert!(
        summary.contains("from (-1000, -500, -90°)"),
        "a negative start: {summary}"
    );
    assert!(
        ["target_reached", "timed_out", "obstacle"]
            .iter()
            .any(|end| summary.contains(&format!("ended {end}"))),
        "snake_case, as in the log: {summary}"
    );
    assert_eq!(lines.next(), Some("x_mm,y_mm,heading_deg"));
    assert!(
        lines
            .next()
            .is_some_and(|line| line.split(',').count() == 3)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_cause_is_said_once() {
    // A file that cannot be read: the IO error is the cause (a missing --resume directory is refused before any
    // read, see tests/run_directories.rs).
    let missing = std::env::temp_dir().join(format!(
        "robot-cli-missing-{}/behaviours.json",
        std::process::id()
    ));
    let missing = missing.to_str().unwrap();
    let (ok, stderr) = robot_client(&["--behaviours", missing, "--quiet", "--in-process"]);
    assert!(!ok);
    assert!(stderr.contains(missing), "{stderr}");
    assert_eq!(
        stderr.matches("No such file or directory").count(),
        1,
        "{stderr}"
    );
}
