//! The Slurm scripts in `scripts/slurm/`: they parse (`bash -n`), and `submit.sh` run against a stand-in
//! `sbatch` (which runs each array task in turn with its `SLURM_ARRAY_TASK_ID`, then the dependent report) and a
//! stand-in `sinfo` (one CPU) takes a plan to its complete report with the binary's real commands and flags: by
//! default with one worker per CPU, with `WORKERS` as many as asked (never more than the jobs to do), and with
//! `JOBS_PER_TASK` in fixed array tasks, a later submission running only the tasks holding a missing job; every
//! submission sends its output into the plan directory. A real Slurm is not needed for that and is not used.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Stands in for `sbatch --parsable`: records its flags, runs the script (each index of `--array` in turn, with
/// `SLURM_ARRAY_TASK_ID`), writes the script's output to a file and prints a job id.
const FAKE_SBATCH: &str = r#"#!/bin/bash
set -euo pipefail
log="$FAKE_SBATCH_DIR/calls"
count=$(( $(wc -l < "$log" 2>/dev/null || echo 0) + 1 ))
echo "$*" >> "$log"
array=""
while [ $# -gt 0 ]; do
    case "$1" in
        --array=*) array=${1#--array=} ;;
        --*) ;;
        *) break ;;
    esac
    shift
done
script=$1
shift
out="$FAKE_SBATCH_DIR/job-$count.out"
if [ -n "$array" ]; then
    IFS=, read -ra parts <<<"${array%%\%*}"
    for part in "${parts[@]}"; do
        for ((i = ${part%-*}; i <= ${part#*-}; i++)); do
            SLURM_ARRAY_TASK_ID=$i bash "$script" "$@" >>"$out" 2>&1
        done
    done
else
    bash "$script" "$@" >>"$out" 2>&1 || echo "exit $?" >>"$out"
fi
echo "$((1000 + count));cluster"
"#;

/// Stands in for `sinfo --noheader --Node --format="%N %C"`: records its flags and lists one node of one CPU (0
/// allocated, 1 idle, 0 other, 1 in all) in two partitions, so twice: one CPU, counted once.
const FAKE_SINFO: &str = r#"#!/bin/bash
echo "$*" >> "$FAKE_SBATCH_DIR/sinfo-calls"
echo "node1 0/1/0/1"
echo "node1 0/1/0/1"
"#;

fn scripts() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scripts/slurm")
}

#[test]
fn the_scripts_parse() {
    for name in ["experiment.sbatch", "report.sbatch", "submit.sh"] {
        let status = Command::new("bash")
            .arg("-n")
            .arg(scripts().join(name))
            .status()
            .expect("bash runs");
        assert!(status.success(), "{name} parses");
    }
}

#[test]
fn submit_runs_every_job_then_the_report_and_resubmits_only_the_missing() {
    let root = std::env::temp_dir().join(format!("robot-cli-slurm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let bin = root.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    for (name, script) in [("sbatch", FAKE_SBATCH), ("sinfo", FAKE_SINFO)] {
        let path = bin.join(name);
        std::fs::write(&path, script).unwrap();
        let chmod = Command::new("chmod").arg("+x").arg(&path).status().unwrap();
        assert!(chmod.success());
    }
    let plan = root.join("plan");
    let plan_str = plan.to_str().unwrap();
    let robot_client = env!("CARGO_BIN_EXE_robot-client");
    let output = Command::new(robot_client)
        .args([
            "experiment",
            "plan",
            "--out",
            plan_str,
            "--seeds",
            "6",
            "--generations",
            "1",
        ])
        .args([
            "--population",
            "2",
            "--max-run-time",
            "2",
            "--test-starts",
            "1",
        ])
        .args([
            "--schedule",
            "episodic",
            "--method",
            "hand_written",
            "--no-robustness",
        ])
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let submit = |env: &[(&str, &str)]| {
        let mut command = Command::new("bash");
        command
            .arg(scripts().join("submit.sh"))
            .args([plan_str, "--partition=test"])
            .env_remove("JOBS_PER_TASK")
            .env_remove("WORKERS");
        for (name, value) in env {
            command.env(name, value);
        }
        let output = command
            .env("PATH", &path)
            .env("ROBOT_CLIENT", robot_client)
            .env("FAKE_SBATCH_DIR", &root)
            .env_remove("SLURM_ARRAY_TASK_ID")
            .output()
            .unwrap();
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        String::from_utf8_lossy(&output.stdout).into_owned()
    };
    let calls = || -> Vec<String> {
        std::fs::read_to_string(root.join("calls"))
            .unwrap()
            .lines()
            .map(str::to_owned)
            .collect()
    };
    let output_of =
        |call: usize| std::fs::read_to_string(root.join(format!("job-{call}.out"))).unwrap();
    // The jobs a task's output says it ran.
    let ran = |output: &str| -> Vec<String> {
        output
            .lines()
            .filter(|line| line.contains(" done in "))
            .map(|line| line.split(" (").next().unwrap().to_owned())
            .collect()
    };

    // The default: one worker per CPU of the partition (one here, on a node listed twice), which runs every job.
    let said = submit(&[]);
    assert!(said.contains("6 jobs, missing jobs: 0-5\n"), "{said}");
    assert!(
        said.contains("job array 1001: 1 worker (run-job --worker) for 6 jobs\n"),
        "{said}"
    );
    let sinfo = std::fs::read_to_string(root.join("sinfo-calls")).unwrap();
    assert_eq!(
        sinfo, "--noheader --Node --format=%N %C --partition=test\n",
        "the CPUs of the partition given"
    );
    let calls_now = calls();
    assert_eq!(calls_now.len(), 2, "{calls_now:?}");
    assert!(
        calls_now[0].starts_with("--parsable --array=0-0 --export=ALL,ROBOT_CLIENT="),
        "{calls_now:?}"
    );
    assert!(
        calls_now[0].contains("--partition=test"),
        "the extra flags: {calls_now:?}"
    );
    assert!(
        calls_now[0].ends_with(&format!("experiment.sbatch {plan_str} worker")),
        "{calls_now:?}"
    );
    assert!(
        calls_now[0].contains(&format!("--output={plan_str}/robot-experiment-%A_%a.out ")),
        "the tasks' output goes into the plan directory: {calls_now:?}"
    );
    assert!(
        calls_now[1].contains(&format!(
            "--output={plan_str}/robot-experiment-report-%j.out "
        )),
        "the report's output goes into the plan directory: {calls_now:?}"
    );
    let worker = output_of(1);
    assert_eq!(
        ran(&worker),
        [
            "job 0 of 6",
            "job 1 of 6",
            "job 2 of 6",
            "job 3 of 6",
            "job 4 of 6",
            "job 5 of 6"
        ],
        "{worker}"
    );
    assert!(
        worker
            .contains("worker done: ran 6 of the plan's 6 jobs, 0 were done by others or before\n"),
        "{worker}"
    );
    assert!(
        calls_now[1].starts_with("--parsable --dependency=afterany:1001 "),
        "the report waits for the whole array: {calls_now:?}"
    );
    assert!(calls_now[1].contains("report.sbatch"), "{calls_now:?}");
    let report_output = output_of(2);
    assert!(
        report_output.contains("the report of all 6 jobs"),
        "{report_output}"
    );
    assert!(plan.join("results.md").exists());

    // Three results lost, three workers asked: the first (run first by the stand-in) takes all three jobs, the
    // others find nothing left.
    for job in [1, 3, 4] {
        std::fs::remove_file(plan.join(format!("jobs/job-0000{job}.json"))).unwrap();
    }
    let said = submit(&[("WORKERS", "3")]);
    assert!(
        said.contains("job array 1003: 3 workers (run-job --worker) for 3 jobs\n"),
        "{said}"
    );
    assert!(calls()[2].contains("--array=0-2 "), "{:?}", calls());
    let workers = output_of(3);
    assert_eq!(
        ran(&workers),
        ["job 1 of 6", "job 3 of 6", "job 4 of 6"],
        "{workers}"
    );
    assert_eq!(
        workers
            .matches("worker done: ran 0 of the plan's 6 jobs, 6 were done")
            .count(),
        2,
        "{workers}"
    );
    // No more workers than jobs to do.
    std::fs::remove_file(plan.join("jobs/job-00002.json")).unwrap();
    let said = submit(&[("WORKERS", "3")]);
    assert!(
        said.contains("1 worker (run-job --worker) for 1 jobs"),
        "{said}"
    );
    assert!(calls()[4].contains("--array=0-0 "), "{:?}", calls());

    // Fixed tasks of two jobs: six jobs make three tasks, task T runs jobs T and T + 3.
    for job in 0..6 {
        std::fs::remove_file(plan.join(format!("jobs/job-0000{job}.json"))).unwrap();
    }
    let said = submit(&[("JOBS_PER_TASK", "2")]);
    assert!(
        said.contains("6 jobs in 3 tasks of up to 2, missing jobs: 0-5"),
        "{said}"
    );
    assert!(
        said.contains("job array 1007: run-job --jobs-per-task 2 for tasks 0-2"),
        "{said}"
    );
    assert!(
        calls()[6].ends_with(&format!("experiment.sbatch {plan_str} 2")),
        "{:?}",
        calls()
    );
    assert!(
        calls()[6].contains(&format!("--output={plan_str}/robot-experiment-%A_%a.out ")),
        "{:?}",
        calls()
    );
    let tasks = output_of(7);
    assert_eq!(
        ran(&tasks),
        [
            "job 0 of 6",
            "job 3 of 6",
            "job 1 of 6",
            "job 4 of 6",
            "job 2 of 6",
            "job 5 of 6"
        ],
        "task T runs jobs T and T + 3: {tasks}"
    );

    // A lost result: the next submission in tasks of two runs task 1 only, which skips job 1 and runs job 4.
    std::fs::remove_file(plan.join("jobs/job-00004.json")).unwrap();
    let said = submit(&[("JOBS_PER_TASK", "2")]);
    assert!(
        said.contains("job array 1009: run-job --jobs-per-task 2 for tasks 1\n"),
        "{said}"
    );
    let tasks = output_of(9);
    let lines: Vec<&str> = tasks.lines().collect();
    assert_eq!(lines.len(), 2, "{tasks}");
    assert!(
        lines[0].starts_with("job 1 of 6") && lines[0].contains("was already done"),
        "{tasks}"
    );
    assert!(
        lines[1].starts_with("job 4 of 6") && lines[1].contains("done in"),
        "{tasks}"
    );
    // One job per task, as asked: task 5 is job 5.
    std::fs::remove_file(plan.join("jobs/job-00005.json")).unwrap();
    let said = submit(&[("JOBS_PER_TASK", "1")]);
    assert!(
        said.contains("6 jobs in 6 tasks of up to 1, missing jobs: 5\n"),
        "{said}"
    );
    assert!(
        said.contains("job array 1011: run-job --jobs-per-task 1 for tasks 5\n"),
        "{said}"
    );
    let tasks = output_of(11);
    assert_eq!(tasks.lines().count(), 1, "{tasks}");
    assert!(tasks.starts_with("job 5 of 6"), "{tasks}");
    // No jobs per task, and no workers, are refused before anything is submitted.
    for (name, value, says) in [
        ("JOBS_PER_TASK", "0", "at least one job"),
        ("WORKERS", "0", "at least 1"),
        ("WORKERS", "two", "a whole number of workers"),
    ] {
        let refused = Command::new("bash")
            .arg(scripts().join("submit.sh"))
            .arg(plan_str)
            .env("PATH", &path)
            .env("ROBOT_CLIENT", robot_client)
            .env("FAKE_SBATCH_DIR", &root)
            .env_remove("JOBS_PER_TASK")
            .env_remove("WORKERS")
            .env(name, value)
            .output()
            .unwrap();
        assert!(!refused.status.success(), "{name}={value}");
        assert!(
            String::from_utf8_lossy(&refused.stderr).contains(says),
            "{name}={value}: {}",
            String::from_utf8_lossy(&refused.stderr)
        );
    }
    assert_eq!(calls().len(), 12, "nothing more submitted");
    // Nothing missing: only the report is submitted.
    let said = submit(&[]);
    assert!(said.contains("missing jobs: none"), "{said}");
    assert!(!said.contains("job array"), "{said}");
    let _ = std::fs::remove_dir_all(&root);
}
