//! The experiment as a plan of jobs through the binary: `plan`, then `run-job` for every index (by `--job`, by
//! `SLURM_ARRAY_TASK_ID`, and twice at once for one of them), then `report`, gives the very files of the
//! one-command `experiment` with the same flags, byte for byte (all but `timing.txt`, whose wall time differs
//! from run to run); a partial report fails naming what is missing; bad job indices are refused; a one-command
//! run that did not finish resumes over its own plan, and never over another.

use std::path::Path;
use std::process::{Command, Output};

mod common;
use common::{files_where, fresh_path, stderr};

/// Two jobs: one seed of the hand-written FLC and of random search, episodic, one generation of two.
const TINY: &[&str] = &[
    "--quiet",
    "--seeds",
    "1",
    "--generations",
    "1",
    "--population",
    "2",
    "--max-run-time",
    "2",
    "--test-starts",
    "2",
    "--schedule",
    "episodic",
    "--method",
    "hand_written",
    "--method",
    "random_search",
    "--no-robustness",
];

fn robot_client() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_robot-client"));
    command
        .env("RUST_BACKTRACE", "1")
        .env_remove("SLURM_ARRAY_TASK_ID");
    command
}

fn run(args: &[&str], extra: &[&str]) -> Output {
    robot_client()
        .args(args)
        .args(extra)
        .output()
        .expect("the binary runs")
}

/// Reports the plan in `dir`, runs the one-command experiment of `flags` into a fresh directory named `single`,
/// and checks that every file of both but `timing.txt` is the same (`what` names the plan's files in the
/// failure); removes both.
fn report_is_the_one_command_runs(dir: &Path, flags: &[&str], single: &str, what: &str) {
    let report = run(&["experiment", "report", dir.to_str().unwrap()], &[]);
    assert!(report.status.success(), "{}", stderr(&report));
    let single = fresh_path("plan", single);
    let output = run(
        &[
            "experiment",
            "--threads",
            "2",
            "--out",
            single.to_str().unwrap(),
        ],
        flags,
    );
    assert!(output.status.success(), "{}", stderr(&output));
    assert_eq!(
        files_where(dir, |name| name != "timing.txt"),
        files_where(&single, |name| name != "timing.txt"),
        "{what} are the one-command run's"
    );
    let _ = std::fs::remove_dir_all(dir);
    let _ = std::fs::remove_dir_all(&single);
}

#[test]
fn plan_run_job_and_report_give_the_one_command_experiments_files() {
    let single = fresh_path("plan", "single");
    let single_str = single.to_str().unwrap();
    let output = run(&["experiment", "--threads", "2", "--out", single_str], TINY);
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(single.join("timing.txt").exists());

    let dir = fresh_path("plan", "plan");
    let dir_str = dir.to_str().unwrap();
    // Without `--quiet` (TINY's first flag), the plan says how to run it.
    let output = run(&["experiment", "plan", "--out", dir_str], &TINY[1..]);
    assert!(output.status.success(), "{}", stderr(&output));
    let said = String::from_utf8_lossy(&output.stdout);
    assert!(said.starts_with("2 jobs planned"), "{said}");
    // A plan is not written over another.
    let again = run(&["experiment", "plan", "--out", dir_str], TINY);
    assert!(!again.status.success());
    assert!(
        stderr(&again).contains("not a new or empty directory"),
        "{}",
        stderr(&again)
    );

    let status = run(&["experiment", "status", dir_str], &[]);
    assert!(status.status.success(), "{}", stderr(&status));
    let status = String::from_utf8_lossy(&status.stdout).into_owned();
    assert!(
        status.contains("\njobs 2\ndone 0\nmissing 0-1\n"),
        "{status}"
    );

    // Job 0 twice at the same time: both succeed and leave one whole result.
    let spawn = || {
        robot_client()
            .args(["experiment", "run-job", dir_str, "--job", "0", "--quiet"])
            .spawn()
            .expect("the binary runs")
    };
    let (mut first, mut second) = (spawn(), spawn());
    assert!(first.wait().unwrap().success());
    assert!(second.wait().unwrap().success());

    // Before job 1 runs the report is partial: it writes what it can and fails naming job 1.
    let partial = run(&["experiment", "report", dir_str], &[]);
    assert!(!partial.status.success());
    let message = stderr(&partial);
    assert!(message.contains("partial report: 1 of 2 jobs"), "{message}");
    assert!(message.contains("(jobs 1,"), "{message}");
    let results = std::fs::read_to_string(dir.join("results.md")).unwrap();
    assert!(results.starts_with("> **Partial report**"), "{results}");

    // Job 1 as a Slurm array task; then once more, which is skipped.
    for expected in ["done in", "was already done"] {
        let output = robot_client()
            .args(["experiment", "run-job", dir_str])
            .env("SLURM_ARRAY_TASK_ID", "1")
            .output()
            .unwrap();
        assert!(output.status.success(), "{}", stderr(&output));
        let said = String::from_utf8_lossy(&output.stdout);
        assert!(
            said.starts_with("job 1 of 2 (episodic random_search seed 1)"),
            "{said}"
        );
        assert!(said.contains(expected), "{said}");
    }
    for bad in [["--job", "2"], ["--job", "9999"]] {
        let output = run(&["experiment", "run-job", dir_str], &bad);
        assert!(!output.status.success());
        assert!(
            stderr(&output).contains("out of range: the plan has 2 jobs, 0 to 1"),
            "{}",
            stderr(&output)
        );
    }

    let report = run(&["experiment", "report", dir_str], &[]);
    assert!(report.status.success(), "{}", stderr(&report));
    let planned = files_where(&dir, |name| name != "timing.txt");
    for name in [
        "results.md",
        "generations.csv",
        "seeds.csv",
        "plan.json",
        "jobs/job-00001.json",
    ] {
        assert!(planned.contains_key(Path::new(name)), "{name} is written");
    }
    assert!(
        !planned.contains_key(Path::new("missing.txt")),
        "the partial report's list is gone"
    );
    assert!(planned.keys().any(|name| name.starts_with("figures/")));
    assert_eq!(
        planned,
        files_where(&single, |name| name != "timing.txt"),
        "the plan, its results, results.md, the CSV files and the figures are the one-command run's"
    );
    let _ = std::fs::remove_dir_all(&single);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_one_command_run_that_did_not_finish_resumes_and_other_settings_are_refused() {
    let dir = fresh_path("plan", "resume");
    let dir_str = dir.to_str().unwrap();
    // What a killed `experiment` leaves: its plan and some of its jobs' results.
    let output = run(&["experiment", "plan", "--out", dir_str], TINY);
    assert!(output.status.success(), "{}", stderr(&output));
    let output = run(
        &["experiment", "run-job", dir_str, "--job", "1", "--quiet"],
        &[],
    );
    assert!(output.status.success(), "{}", stderr(&output));
    // The same flags but the last, `--no-robustness`: another plan.
    let other = run(&["experiment", "--out", dir_str], &TINY[..TINY.len() - 1]);
    assert!(!other.status.success());
    assert!(
        stderr(&other).contains("holds the plan of other settings"),
        "{}",
        stderr(&other)
    );
    assert!(!dir.join("jobs/job-00000.json").exists(), "nothing ran");

    let resumed = run(&["experiment", "--out", dir_str], TINY);
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    let timing = std::fs::read_to_string(dir.join("timing.txt")).unwrap();
    assert!(
        timing.contains("(resumed: 1 of them were done before)"),
        "{timing}"
    );
    let single = fresh_path("plan", "resume-single");
    let output = run(&["experiment", "--out", single.to_str().unwrap()], TINY);
    assert!(output.status.success(), "{}", stderr(&output));
    assert_eq!(
        files_where(&dir, |name| name != "timing.txt"),
        files_where(&single, |name| name != "timing.txt")
    );
    // A finished run is not run again.
    let again = run(&["experiment", "--out", dir_str], TINY);
    assert!(!again.status.success());
    assert!(
        stderr(&again).contains("not a new or empty directory"),
        "{}",
        stderr(&again)
    );
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&single);
}

#[test]
fn an_edited_plan_is_refused_naming_its_file() {
    let dir = fresh_path("plan", "edited");
    let dir_str = dir.to_str().unwrap();
    let output = run(&["experiment", "plan", "--out", dir_str], TINY);
    assert!(output.status.success(), "{}", stderr(&output));
    let plan = dir.join("plan.json");
    let text = std::fs::read_to_string(&plan).unwrap();
    std::fs::write(&plan, text.replacen("\"seeds\": 1", "\"seeds\": 2", 1)).unwrap();
    for args in [
        &["experiment", "run-job", dir_str, "--job", "0"][..],
        &["experiment", "report", dir_str],
        &["experiment", "status", dir_str],
    ] {
        let output = run(args, &[]);
        assert!(!output.status.success());
        let message = stderr(&output);
        assert!(message.starts_with("error: plan "), "{message}");
        assert!(message.contains(plan.to_str().unwrap()), "{message}");
        assert!(message.contains("changed after"), "{message}");
        assert_eq!(message.lines().count(), 1, "{message}");
    }
    assert!(!dir.join("jobs/job-00000.json").exists(), "nothing ran");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_plan_refuses_threads_it_would_not_use_and_is_quiet_when_told() {
    let dir = fresh_path("plan", "flags");
    let refused = robot_client()
        .args([
            "experiment",
            "plan",
            "--out",
            dir.to_str().unwrap(),
            "--threads",
            "2",
        ])
        .output()
        .expect("the binary runs");
    assert!(!refused.status.success());
    assert!(
        stderr(&refused).contains("--threads"),
        "{}",
        stderr(&refused)
    );
    assert!(!dir.exists(), "nothing written");
    let quiet = robot_client()
        .args(["experiment", "plan", "--out", dir.to_str().unwrap()])
        .args(TINY)
        .output()
        .expect("the binary runs");
    assert!(quiet.status.success(), "{}", stderr(&quiet));
    assert!(quiet.stdout.is_empty(), "--quiet prints nothing");
    assert!(dir.join("plan.json").is_file());
}

/// `run-job --jobs-per-task 2` over a plan of three jobs: two array tasks, task 0 of jobs 0 and 2 and task 1 of
/// job 1; `status` names the tasks holding a missing job; a task runs its jobs in turn and skips those done, and
/// the report is the one-command run's. No jobs per task, a task beyond the last and a task index beside `--job`
/// are refused.
#[test]
fn array_tasks_of_several_jobs_cover_the_plan_and_give_the_one_command_experiments_files() {
    let three: Vec<&str> = TINY.iter().copied().chain(["--method", "ga"]).collect();
    let dir = fresh_path("plan", "tasks");
    let dir_str = dir.to_str().unwrap();
    let output = run(&["experiment", "plan", "--out", dir_str], &three);
    assert!(output.status.success(), "{}", stderr(&output));

    // Each refused with what is wrong: (the subcommand and its flags after DIR, a part of the message).
    let out_of_range = "task 2 is out of range: the plan's 3 jobs make tasks 0 to 1";
    for (flags, expected) in [
        (
            &["run-job", "--jobs-per-task", "0", "--task", "0"][..],
            "at least one job",
        ),
        (&["status", "--jobs-per-task", "0"], "`jobs-per-task`"),
        (
            &["run-job", "--jobs-per-task", "2", "--task", "2"],
            out_of_range,
        ),
        (
            &["run-job", "--job", "0", "--jobs-per-task", "2"],
            "cannot be used with",
        ),
        (&["run-job", "--task", "0"], "--jobs-per-task <K>"),
    ] {
        let (command, flags) = flags.split_first().unwrap();
        let output = run(&["experiment", command, dir_str], flags);
        assert!(!output.status.success(), "{command} {flags:?}");
        assert!(stderr(&output).contains(expected), "{}", stderr(&output));
    }
    assert_eq!(
        std::fs::read_dir(dir.join("jobs")).unwrap().count(),
        0,
        "nothing ran"
    );

    let status = |expected: &str| {
        let output = run(
            &["experiment", "status", dir_str, "--jobs-per-task", "2"],
            &[],
        );
        assert!(output.status.success(), "{}", stderr(&output));
        let said = String::from_utf8_lossy(&output.stdout).into_owned();
        assert!(said.ends_with(expected), "{said}");
    };
    status("\njobs 3\ndone 0\nmissing 0-2\ntasks 2\nmissing_tasks 0-1\n");

    let output = run(
        &[
            "experiment",
            "run-job",
            dir_str,
            "--jobs-per-task",
            "2",
            "--task",
            "1",
        ],
        &[],
    );
    assert!(output.status.success(), "{}", stderr(&output));
    let said = String::from_utf8_lossy(&output.stdout).into_owned();
    assert_eq!(said.lines().count(), 1, "{said}");
    assert!(
        said.starts_with("job 1 of 3 (episodic random_search seed 1) done in"),
        "{said}"
    );
    status("\ndone 1\nmissing 0, 2\ntasks 2\nmissing_tasks 0\n");

    // Task 0 as a Slurm array task: jobs 0 and 2; then once more, which skips both.
    for expected in ["done in", "was already done"] {
        let output = robot_client()
            .args(["experiment", "run-job", dir_str, "--jobs-per-task", "2"])
            .env("SLURM_ARRAY_TASK_ID", "0")
            .output()
            .unwrap();
        assert!(output.status.success(), "{}", stderr(&output));
        let said = String::from_utf8_lossy(&output.stdout).into_owned();
        let lines: Vec<&str> = said.lines().collect();
        assert_eq!(lines.len(), 2, "{said}");
        assert!(
            lines[0].starts_with("job 0 of 3 (episodic hand_written seed 1)"),
            "{said}"
        );
        assert!(
            lines[1].starts_with("job 2 of 3 (episodic ga seed 1)"),
            "{said}"
        );
        assert!(lines.iter().all(|line| line.contains(expected)), "{said}");
    }
    status("\ndone 3\nmissing \ntasks 2\nmissing_tasks \n");

    report_is_the_one_command_runs(
        &dir,
        &three,
        "tasks-single",
        "the tasks' results and the report",
    );
}

/// Three `run-job --worker` processes started at once over a plan of six jobs: each job is run by exactly one of
/// them, none is left with a claim file, and the report is the one-command run's; a worker over the finished plan
/// runs nothing. `--worker` beside `--job` or `--jobs-per-task` is refused.
#[test]
fn workers_started_at_once_divide_the_plan_and_give_the_one_command_experiments_files() {
    let mut six: Vec<&str> = TINY.iter().copied().chain(["--method", "ga"]).collect();
    assert_eq!(six[1..3], ["--seeds", "1"]);
    six[2] = "2";
    let dir = fresh_path("plan", "workers");
    let dir_str = dir.to_str().unwrap();
    let output = run(&["experiment", "plan", "--out", dir_str], &six);
    assert!(output.status.success(), "{}", stderr(&output));
    for other in [&["--job", "0"][..], &["--jobs-per-task", "2"]] {
        let output = run(&["experiment", "run-job", dir_str, "--worker"], other);
        assert!(!output.status.success(), "{other:?}");
        assert!(
            stderr(&output).contains("cannot be used with"),
            "{}",
            stderr(&output)
        );
    }

    let workers: Vec<_> = (0..3)
        .map(|_| {
            robot_client()
                .args(["experiment", "run-job", dir_str, "--worker"])
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .expect("the binary runs")
        })
        .collect();
    let mut ran = Vec::new();
    for worker in workers {
        let output = worker.wait_with_output().unwrap();
        assert!(output.status.success(), "{}", stderr(&output));
        let said = String::from_utf8_lossy(&output.stdout).into_owned();
        let last = said.lines().last().unwrap_or_default();
        assert!(last.starts_with("worker done: ran "), "{said}");
        for line in said.lines().filter(|line| line.contains(" done in ")) {
            let job: usize = line
                .strip_prefix("job ")
                .and_then(|rest| rest.split(' ').next())
                .and_then(|index| index.parse().ok())
                .unwrap_or_else(|| panic!("a job's line: {line}"));
            ran.push(job);
        }
    }
    ran.sort_unstable();
    assert_eq!(
        ran,
        [0, 1, 2, 3, 4, 5],
        "every job run by exactly one worker"
    );

    let again = run(&["experiment", "run-job", dir_str, "--worker"], &[]);
    assert!(again.status.success(), "{}", stderr(&again));
    assert_eq!(
        String::from_utf8_lossy(&again.stdout),
        "worker done: ran 0 of the plan's 6 jobs, 6 were done by others or before\n"
    );
    report_is_the_one_command_runs(
        &dir,
        &six,
        "workers-single",
        "the workers' results (and no claim file) and the report",
    );
}
