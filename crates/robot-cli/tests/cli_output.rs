//! What the binary writes to stderr: a user's mistake is one clear line and a failing exit status, never a stack
//! backtrace, even with `RUST_BACKTRACE=1` set (as it is in this project's environment); log lines carry colour
//! codes only on a terminal. And what it generates from its own flags: shell completions and man pages.

use std::process::Command;

mod common;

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
            "--method",
            "ga",
            "--test-starts",
            "0",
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
    let (ok, stderr) = robot_client(&[
        "--mutation",
        "-0.1",
        "--quiet",
        "--method",
        "ga",
        "--test-starts",
        "0",
        "--in-process",
    ]);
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
    let dir = common::fresh_path("cli-output", "path");
    common::small_learning(&dir, &["--no-log"]);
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
    let (ok, stderr) = robot_client(&[
        "--behaviours",
        missing,
        "--quiet",
        "--method",
        "ga",
        "--test-starts",
        "0",
        "--in-process",
    ]);
    assert!(!ok);
    assert!(stderr.contains(missing), "{stderr}");
    assert_eq!(
        stderr.matches("No such file or directory").count(),
        1,
        "{stderr}"
    );
}

#[test]
fn review_prints_the_schedule_in_words_and_a_damaged_log_cleanly() {
    let dir = std::env::temp_dir().join(format!("robot-cli-review-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let learned = Command::new(env!("CARGO_BIN_EXE_robot-client"))
        .args(common::SMALL_LEARNING)
        .args([
            "--max-run-time",
            "2",
            "--schedule",
            "alone",
            "--behaviour",
            "ball-chasing",
        ])
        .args(["--out", dir.to_str().unwrap()])
        .output()
        .expect("the binary runs");
    assert!(learned.status.success(), "{learned:?}");
    let log = dir.join("log.mcap");
    let review = |path: &std::path::Path| {
        let output = Command::new(env!("CARGO_BIN_EXE_robot-client"))
            .arg("review")
            .arg(path)
            .env("RUST_BACKTRACE", "1")
            .output()
            .expect("the binary runs");
        (
            output.status.success(),
            String::from_utf8_lossy(&output.stdout).into_owned(),
            String::from_utf8_lossy(&output.stderr).into_owned(),
        )
    };
    let (ok, stdout, stderr) = review(&log);
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains(
            "\n  schedule      alone: ball-chasing learned, position-reaching runs driven by a hand-written heuristic\n"
        ),
        "{stdout}"
    );
    assert!(!stdout.contains("\"kind\""), "no JSON: {stdout}");

    // Its length said to be 56 PB (the campaign's abort): the review reads what comes before and says where it
    // stopped.
    let bytes = std::fs::read(&log).unwrap();
    let last_chunk = {
        let (mut at, mut chunk) = (8, None);
        while bytes[at] != 0x0f {
            if bytes[at] == 0x06 {
                chunk = Some(at);
            }
            at += 9 + usize::try_from(u64::from_le_bytes(
                bytes[at + 1..at + 9].try_into().unwrap(),
            ))
            .unwrap();
        }
        chunk.expect("a chunk")
    };
    let mut lying = bytes.clone();
    lying[last_chunk + 1..last_chunk + 9]
        .copy_from_slice(&56_301_031_339_687_225_u64.to_le_bytes());
    let damaged = dir.join("damaged.mcap");
    std::fs::write(&damaged, &lying).unwrap();
    let (ok, stdout, stderr) = review(&damaged);
    assert!(ok, "a partial read is not a failure: {stderr}");
    assert!(
        stdout.contains(&format!(
            "read sequentially, not whole: the chunk record at byte {last_chunk} claims 56301031339687225 bytes"
        )),
        "{stdout}"
    );

    // Damaged before its metadata: one line naming the file and where reading stopped.
    let mut garbled = bytes;
    for byte in &mut garbled[8..200] {
        *byte ^= 0x5a;
    }
    std::fs::write(&damaged, &garbled).unwrap();
    let (ok, _, stderr) = review(&damaged);
    assert!(!ok);
    assert!(!stderr.contains("backtrace"), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(
        stderr.contains("damaged.mcap") && stderr.contains("reading stopped"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_controller_file_that_is_not_json_is_named() {
    let path = std::env::temp_dir().join(format!("robot-cli-bad-{}.json", std::process::id()));
    std::fs::write(&path, "{bad").unwrap();
    let path = path.to_str().unwrap();
    let (ok, stderr) = robot_client(&["show", path]);
    assert!(!ok);
    assert!(stderr.contains(path), "names the file: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
}

#[test]
fn a_monitor_never_reached_is_not_called_lost() {
    let out = std::env::temp_dir().join(format!("robot-cli-unreached-{}", std::process::id()));
    let (ok, stderr) = robot_client(&[
        "--monitor",
        "127.0.0.1:1",
        "--reconnect-attempts",
        "1",
        "--quiet",
        "--method",
        "ga",
        "--test-starts",
        "0",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        stderr.contains("cannot reach the monitor at 127.0.0.1:1"),
        "{stderr}"
    );
    assert!(!stderr.contains("lost"), "{stderr}");
}

#[test]
fn a_reader_that_stops_early_ends_the_program_quietly() {
    // A controller to print: the first generation of a tiny learning.
    let dir = std::env::temp_dir().join(format!("robot-cli-pipe-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (ok, stderr) = robot_client(&[
        "--quiet",
        "--method",
        "ga",
        "--test-starts",
        "0",
        "--in-process",
        "--generations",
        "1",
        "--population",
        "2",
        "--no-log",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let controller = dir.join("ball_chasing/gen-000.json");
    // A pipe whose reader has already gone, as `| head` leaves it once head has read its lines.
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let output = Command::new(env!("CARGO_BIN_EXE_robot-client"))
        .args(["show", controller.to_str().unwrap()])
        .env("RUST_BACKTRACE", "1")
        .stdout(writer)
        .output()
        .expect("the binary runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{}: {stderr}", output.status);
    assert!(stderr.is_empty(), "nothing on stderr: {stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_version_names_the_commit_the_binary_was_built_from() {
    let output = Command::new(env!("CARGO_BIN_EXE_robot-client"))
        .arg("--version")
        .output()
        .expect("the binary runs");
    assert!(output.status.success());
    let version = String::from_utf8(output.stdout).unwrap();
    let prefix = concat!("robot-client ", env!("CARGO_PKG_VERSION"), " (");
    assert!(version.starts_with(prefix), "{version}");
    let head = Command::new("git")
        .args(["rev-parse", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output();
    match head {
        Ok(head) if head.status.success() => {
            let head = String::from_utf8(head.stdout).unwrap();
            assert!(version.contains(head.trim()), "{version} names {head}");
        }
        _ => assert!(version.contains("(unknown)"), "{version}"),
    }
}

#[test]
fn a_finished_learning_tests_its_controllers_and_prints_their_success() {
    let dir = std::env::temp_dir().join(format!("robot-cli-end-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let output = Command::new(env!("CARGO_BIN_EXE_robot-client"))
        .args(["--quiet", "--method", "ga", "--in-process", "--no-log"])
        .args([
            "--generations",
            "1",
            "--population",
            "2",
            "--max-run-time",
            "2",
        ])
        .args(["--test-starts", "3", "--out", dir.to_str().unwrap()])
        .output()
        .expect("the binary runs");
    assert!(output.status.success(), "{output:?}");
    let stdout = String::from_utf8(output.stdout).unwrap();
    let tested: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("tested "))
        .collect();
    assert_eq!(tested.len(), 2, "one line per behaviour: {stdout}");
    assert!(
        tested[0].contains("ball_chasing/gen-000.json: reached the ball from "),
        "{stdout}"
    );
    assert!(
        tested[1].contains("position_reaching/gen-000.json: reached the target from "),
        "{stdout}"
    );
    assert!(
        tested.iter().all(|l| l.contains(" of 3 random starts (")),
        "{stdout}"
    );

    let (ok, stderr) = robot_client(&["--test-starts", "2000000", "--in-process"]);
    assert!(!ok);
    assert!(stderr.contains("2000000 starts is more than"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn absurd_numbers_are_refused_with_their_bounds() {
    let dir = std::env::temp_dir().join(format!("robot-cli-absurd-{}", std::process::id()));
    let small = [common::SMALL_LEARNING, &["--no-log", "--max-run-time", "1"]].concat();
    let out = dir.to_str().unwrap();
    for (args, bound) in [
        (
            vec!["test", "/nonexistent.json", "--runs", "1000000000000"],
            "1..=1000000",
        ),
        (
            vec!["test", "/nonexistent.json", "--runs", "0"],
            "1..=1000000",
        ),
        (vec!["--stop-after-runs", "0", "--out", out], "1.."),
        (
            vec!["--reconnect-delay-ms", "18446744073709551615", "--out", out],
            "1..=60000",
        ),
        (
            vec!["--reconnect-max-delay-ms", "0", "--out", out],
            "1..=600000",
        ),
        (
            vec!["experiment", "--seeds", "1000000000", "--out", out],
            "`seeds`: must be within 1..=10000",
        ),
        (
            vec!["experiment", "--seeds", "0", "--out", out],
            "`seeds`: must be within 1..=10000",
        ),
        (
            vec![
                "experiment",
                "--first-seed",
                "18446744073709551615",
                "--out",
                out,
            ],
            "`first_seed`: must be at most 18446744073709551605",
        ),
        (
            vec!["experiment", "--test-starts", "1000000000000", "--out", out],
            "`test_starts`: must be within 1..=1000000",
        ),
        (
            vec![
                "experiment",
                "--validation-starts",
                "1000000000000",
                "--out",
                out,
            ],
            "`validation_starts`: must be within 0..=1000000",
        ),
        (
            vec!["calibration", "--seeds", "1000000000", "--out", out],
            "`seeds`: must be within 1..=10000",
        ),
        (
            vec!["calibration", "--test-starts", "20000", "--out", out],
            "`test_starts`: must be within 1..=10000",
        ),
        (
            vec![
                "calibration",
                "--first-seed",
                "1000000000000000000",
                "--out",
                out,
            ],
            "`first_seed`: must be at most 1844674407370846",
        ),
    ] {
        let mut all = args.clone();
        if !["test", "experiment", "calibration"].contains(&args[0]) {
            all.extend(&small);
        }
        let (ok, stderr) = robot_client(&all);
        assert!(!ok, "{args:?} refused");
        assert!(
            stderr.contains(bound),
            "{args:?} names its bound {bound}: {stderr}"
        );
        assert!(!dir.exists(), "{args:?}: nothing created");
    }
}

/// The completion scripts and man pages come from the flags themselves: bash parses the script, which offers the
/// subcommands and `learn`'s flags, and every subcommand, nested ones included, has its page.
#[test]
fn completions_and_man_pages_are_generated_from_the_flags() {
    let bin = env!("CARGO_BIN_EXE_robot-client");
    let dir = common::fresh_path("cli-output", "generated");
    std::fs::create_dir_all(&dir).unwrap();
    for shell in ["bash", "zsh", "fish"] {
        let output = Command::new(bin)
            .args(["generate", "completions", shell])
            .output()
            .unwrap();
        assert!(output.status.success(), "{shell}");
        let script = String::from_utf8(output.stdout).unwrap();
        for word in ["learn", "review", "calibration", "generations", "resume"] {
            assert!(script.contains(word), "{shell} offers {word}");
        }
        if shell == "bash" {
            let path = dir.join("robot-client.bash");
            std::fs::write(&path, &script).unwrap();
            let parsed = Command::new("bash").arg("-n").arg(&path).status().unwrap();
            assert!(parsed.success(), "bash parses the script");
        }
    }
    let man = dir.join("man");
    let output = Command::new(bin)
        .args(["generate", "man", "--out"])
        .arg(&man)
        .output()
        .unwrap();
    assert!(output.status.success());
    for page in [
        "robot-client.1",
        "robot-client-learn.1",
        "robot-client-review.1",
        "robot-client-experiment-plan.1",
    ] {
        let text =
            std::fs::read_to_string(man.join(page)).unwrap_or_else(|e| panic!("{page}: {e}"));
        assert!(text.contains(".TH"), "{page} is a man page");
    }
    let learn = std::fs::read_to_string(man.join("robot-client-learn.1")).unwrap();
    assert!(
        learn.contains("generations") && learn.contains("resume"),
        "{learn}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

/// `test --json` is one document a script can read: the tally, and per run its start, end and fitness, the path with
/// `--path`; the same runs as the text, and nothing else on stdout.
#[test]
fn a_test_in_json_is_one_document_with_every_run_and_the_tally() {
    let dir = common::fresh_path("cli-output", "json");
    common::small_learning(&dir, &["--no-log"]);
    let controller = dir.join("position_reaching/gen-000.json");
    let test = |extra: &[&str]| {
        let output = Command::new(env!("CARGO_BIN_EXE_robot-client"))
            .args([
                "test",
                controller.to_str().unwrap(),
                "--in-process",
                "--runs",
                "3",
            ])
            .args(extra)
            .output()
            .expect("the binary runs");
        assert!(output.status.success());
        String::from_utf8(output.stdout).unwrap()
    };
    let document: serde_json::Value = serde_json::from_str(&test(&["--json", "--path"])).unwrap();
    assert_eq!(document["behaviour"], "position_reaching");
    assert_eq!(document["starts"], 3);
    let runs = document["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 3);
    let reached = runs.iter().filter(|r| r["end"] == "target_reached").count();
    assert_eq!(document["reached"], reached);
    for (run, seed) in runs.iter().zip(1..) {
        assert_eq!(run["seed"], seed);
        assert!(run["start"]["heading_deg"].is_f64() && run["ball"]["x_mm"].is_f64());
        assert!(!run["path"].as_array().unwrap().is_empty());
    }
    // The text's tally says the same.
    let text = test(&[]);
    assert!(
        text.contains(&format!("reached {reached} of 3 starts")),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The binary run with `args`: its exit status, stdout and stderr.
fn run_robot_client(args: &[&std::ffi::OsStr]) -> (bool, String, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_robot-client"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("the binary runs");
    let stderr = common::stderr(&output);
    (
        output.status.success(),
        String::from_utf8(output.stdout).unwrap(),
        stderr,
    )
}

/// Reads a JSON file of the run directory.
fn json_file(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A failure with `--json` says so on stderr, as one line, and leaves stdout empty.
fn assert_one_error_line(ok: bool, stdout: &str, stderr: &str, says: &str) {
    assert!(!ok, "a failing exit status");
    assert!(stdout.is_empty(), "nothing on stdout: {stdout}");
    let first = stderr.lines().next().unwrap_or_default();
    assert!(
        first.starts_with("error: ") && first.contains(says),
        "{stderr}"
    );
    assert!(!stderr.contains("backtrace"), "{stderr}");
}

/// `review --json` is one document holding what the run directory and the log hold: the configuration as the
/// checkpoint has it, every generation as `history.json` has it, the attachments as the files they are, a `--run`'s
/// run as the log has it, the figures `--plots` wrote and what `--recover` copied; `--extract` is refused with it.
#[test]
fn a_review_in_json_holds_what_the_run_directory_and_the_log_hold() {
    let dir = common::fresh_path("cli-output", "review-json");
    // Seed 1: runs of both behaviours with a fitness above 0, so that the numbers compared are not all zeros.
    common::small_learning(&dir, &["--seed", "1"]);
    let log = dir.join("log.mcap");
    let review = |extra: &[&str]| {
        let mut args = vec![std::ffi::OsStr::new("review"), log.as_os_str()];
        args.extend(extra.iter().map(std::ffi::OsStr::new));
        run_robot_client(&args)
    };
    let (ok, stdout, stderr) = review(&["--json"]);
    assert!(ok, "{stderr}");
    let document: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(document["file"], log.to_str().unwrap());
    assert_eq!(document["readable"], "whole");
    assert!(document["stopped"].is_null());
    assert_eq!(
        document["refits"],
        serde_json::json!([]),
        "the paper's GA refits nothing"
    );
    assert!(document.get("runs").is_none() && document.get("figures").is_none());

    // The configuration, as the checkpoint holds it.
    let config = &json_file(&dir.join("checkpoint.json"))["config"];
    let learning = &document["learning"];
    assert_eq!(learning["program"], "robot-client");
    assert_eq!(learning["seed"], 1);
    for (field, value) in [
        ("seed", &config["seed"]),
        ("generations", &config["generations"]),
        ("population_size", &config["ga"]["population_size"]),
        (
            "crossover_probability",
            &config["ga"]["crossover_probability"],
        ),
        (
            "mutation_probability",
            &config["ga"]["mutation_probability"],
        ),
        ("elite_count", &config["ga"]["elite_count"]),
        ("schedule", &config["schedule"]),
        ("max_run_time_s", &config["max_run_time_s"]),
        ("runs_per_individual", &config["runs_per_individual"]),
        ("episode_starts", &config["episode_starts"]),
    ] {
        assert_eq!(&learning[field], value, "{field}");
    }
    assert_eq!(learning["schedule"]["kind"], "alternating");
    assert_eq!(learning["log_detail"], "runs");
    let command_line = learning["command_line"].as_array().unwrap();
    assert!(
        command_line.contains(&serde_json::json!("--seed")),
        "{command_line:?}"
    );

    // Every generation, as each behaviour's history holds it; 2 individuals of 1 generation of 2 behaviours.
    assert_eq!(document["runs_scored"], 4);
    let behaviours = document["behaviours"].as_array().unwrap();
    let names: Vec<&str> = behaviours
        .iter()
        .map(|b| b["behaviour"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["ball_chasing", "position_reaching"]);
    let mut fitness_above_zero = false;
    for behaviour in behaviours {
        let history = json_file(
            &dir.join(behaviour["behaviour"].as_str().unwrap())
                .join("history.json"),
        );
        let generations = behaviour["generations"].as_array().unwrap();
        assert_eq!(generations.len(), history.as_array().unwrap().len());
        for (row, stats) in generations.iter().zip(history.as_array().unwrap()) {
            for field in [
                "generation",
                "mean",
                "std_dev",
                "min",
                "max",
                "best_index",
                "best_chromosome",
            ] {
                assert_eq!(row[field], stats[field], "{field}");
            }
            assert!(row["time_ns"].as_u64().unwrap() > 0);
            fitness_above_zero |= row["max"].as_f64().unwrap() > 0.0;
        }
    }
    assert!(fitness_above_zero, "{behaviours:?}");

    // The attachments: each controller is the run directory's file of that name, byte for byte.
    let attachments = document["attachments"].as_array().unwrap();
    for name in [
        "ball_chasing/gen-000.json",
        "position_reaching/gen-000.json",
    ] {
        let attachment = attachments
            .iter()
            .find(|a| a["name"] == name)
            .unwrap_or_else(|| panic!("{name} in {attachments:?}"));
        assert_eq!(attachment["media_type"], "application/json");
        assert_eq!(
            attachment["bytes"],
            std::fs::metadata(dir.join(name)).unwrap().len()
        );
    }

    // A `--run` is the log's run of that individual, with its path; `--plots` lists the figures it wrote.
    let plots = dir.join("plots");
    let (ok, stdout, stderr) = review(&[
        "--json",
        "--run",
        "ball-chasing:0:1",
        "--plots",
        plots.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let document: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let choice: robot_review::RunChoice = "ball-chasing:0:1".parse().unwrap();
    let read = robot_review::Review::read_for(&log, &[choice]).unwrap();
    let logged = read.run(choice).unwrap();
    let runs = document["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 1);
    let run = &runs[0];
    assert_eq!(
        (&run["behaviour"], &run["generation"], &run["individual"]),
        (
            &serde_json::json!("ball_chasing"),
            &serde_json::json!(0),
            &serde_json::json!(1)
        )
    );
    assert_eq!(run["chromosome"], serde_json::json!(logged.chromosome));
    assert_eq!(
        run["fitness"],
        serde_json::to_value(logged.fitness).unwrap()
    );
    assert_eq!(run["end"], logged.end.as_str());
    assert_eq!(
        run["end_pose"],
        serde_json::to_value(logged.end_pose).unwrap()
    );
    assert_eq!(run["goal"], serde_json::to_value(logged.goal).unwrap());
    assert_eq!(run["start_time_ns"], logged.start_time_ns);
    assert_eq!(run["end_time_ns"], logged.end_time_ns);
    let trajectory = read.trajectory(logged);
    assert!(!trajectory.robot.is_empty());
    assert_eq!(run["path"]["truth"], trajectory.truth);
    assert_eq!(
        run["path"]["robot"].as_array().unwrap().len(),
        trajectory.robot.len()
    );
    assert_eq!(
        run["path"]["ball"].as_array().unwrap().len(),
        trajectory.ball.len()
    );
    let figures: Vec<&str> = document["figures"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    let mut drawn: Vec<String> = std::fs::read_dir(&plots)
        .unwrap()
        .map(|entry| entry.unwrap().path().to_str().unwrap().to_owned())
        .collect();
    drawn.sort();
    let mut listed: Vec<String> = figures.iter().map(|f| (*f).to_owned()).collect();
    listed.sort();
    assert_eq!(listed, drawn);
    assert!(
        figures.contains(
            &plots
                .join("trajectory_ball_chasing_g0_i1.png")
                .to_str()
                .unwrap()
        ),
        "{figures:?}"
    );

    // `--recover`: the review of what was read, and what was copied into the new file.
    let recovered = dir.join("recovered.mcap");
    let (ok, stdout, stderr) = review(&["--json", "--recover", recovered.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    let document: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let recovery = &document["recovery"];
    assert_eq!(recovery["out"], recovered.to_str().unwrap());
    assert_eq!(recovery["messages"], document["messages"]);
    assert_eq!(
        recovery["messages"],
        robot_review::Review::read(&recovered).unwrap().messages
    );
    assert_eq!(recovery["attachments"], attachments.len());
    assert_eq!(document["runs_scored"], 4);

    // Errors: one line on stderr, nothing on stdout.
    let (ok, stdout, stderr) = review(&["--json", "--extract", "ball_chasing/gen-000.json"]);
    assert_one_error_line(ok, &stdout, &stderr, "--json");
    let (ok, stdout, stderr) = review(&["--json", "--run", "ball-chasing:5:0"]);
    assert_one_error_line(ok, &stdout, &stderr, "run ball_chasing:5:0 is not in");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `show --json` is the controller as its file holds it (inputs, singletons, t-norm) with every rule spelled out as
/// the text says it, each `--at` giving the text's walking command, and the FLL file written; `--fll -` is refused
/// with it.
#[test]
fn a_controller_in_json_is_its_file_with_the_rules_the_text_prints() {
    let dir = common::fresh_path("cli-output", "show-json");
    common::small_learning(&dir, &["--no-log"]);
    let controller = dir.join("ball_chasing/gen-000.json");
    let fll = dir.join("ball_chasing.fll");
    let show = |extra: &[&str]| {
        let mut args = vec![std::ffi::OsStr::new("show"), controller.as_os_str()];
        args.extend(extra.iter().map(std::ffi::OsStr::new));
        run_robot_client(&args)
    };
    let at = ["--at", "1200,30,0", "--at", "400,-90,10"];
    let (ok, stdout, stderr) =
        show(&[&at[..], &["--json", "--fll", fll.to_str().unwrap()]].concat());
    assert!(ok, "{stderr}");
    let document: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let file = json_file(&controller);
    assert_eq!(document["controller"], controller.to_str().unwrap());
    assert_eq!(document["behaviour"], "ball_chasing");
    for field in ["t_norm", "inputs", "output_dimensions", "singletons"] {
        assert_eq!(document[field], file[field], "{field}");
    }
    assert_eq!(document["fll"], fll.to_str().unwrap());
    let written = std::fs::read_to_string(&fll).unwrap();
    assert!(
        written.starts_with("Engine: ") && written.contains("InputVariable: ball_distance"),
        "{written}"
    );

    // The rules: one per consequent of the file, in its order, and in words exactly the text's.
    let (ok, text, stderr) = show(&at);
    assert!(ok, "{stderr}");
    let rules = document["rules"].as_array().unwrap();
    let consequents = file["consequents"].as_array().unwrap();
    assert_eq!(rules.len(), 27);
    assert_eq!(rules.len(), consequents.len());
    let text_rules: Vec<&str> = text.lines().filter(|l| l.starts_with("rule ")).collect();
    assert_eq!(text_rules.len(), rules.len());
    for ((m, rule), line) in rules.iter().enumerate().zip(&text_rules) {
        assert_eq!(rule["index"], m);
        assert_eq!(rule["consequent"], consequents[m]);
        let antecedents: Vec<String> = rule["antecedents"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| {
                format!(
                    "{} IS {}",
                    a["input"].as_str().unwrap(),
                    a["set"].as_str().unwrap()
                )
            })
            .collect();
        let words = format!(
            "rule {:>2}: IF {} THEN {}",
            m + 1,
            antecedents.join(" AND "),
            rule["consequent"].as_str().unwrap()
        );
        assert_eq!(&words, line);
    }
    // The grid: the last input varies fastest.
    assert_eq!(
        rules[1]["antecedents"][2]["set"],
        file["inputs"][2]["sets"][1]["name"]
    );
    assert_eq!(
        rules[3]["antecedents"][1]["set"],
        file["inputs"][1]["sets"][1]["name"]
    );

    // Each `--at`: its inputs as numbers, and the walking command the text names.
    let evaluations = document["at"].as_array().unwrap();
    let commands: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("at "))
        .map(|l| l.rsplit(' ').next().unwrap())
        .collect();
    assert_eq!(evaluations.len(), 2);
    assert_eq!(
        evaluations[0]["inputs"],
        serde_json::json!([1200.0, 30.0, 0.0])
    );
    for (evaluation, command) in evaluations.iter().zip(&commands) {
        assert_eq!(evaluation["command"], *command);
        assert_eq!(evaluation["output"].as_array().unwrap().len(), 2);
        assert!(evaluation["firing_strength"].as_f64().unwrap() > 0.0);
    }

    // Standard output cannot hold both the document and the FLL; a bad `--at` leaves stdout empty.
    let (ok, stdout, stderr) = show(&["--json", "--fll", "-"]);
    assert_one_error_line(ok, &stdout, &stderr, "--fll -");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    let (ok, stdout, stderr) = show(&["--json", "--at", "1,2"]);
    assert_one_error_line(ok, &stdout, &stderr, "expected 3 finite");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}
