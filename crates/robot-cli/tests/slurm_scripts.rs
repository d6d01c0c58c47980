//! The Slurm scripts in `scripts/slurm/`: they parse (`bash -n`), and `submit.sh` run against a stand-in
//! `sbatch` (which runs each array task in turn with its `SLURM_ARRAY_TASK_ID`, then the dependent report) and a
//! stand-in `sinfo` (one CPU) takes a plan to its complete report with the binary's real commands and flags, in
//! array tasks of the default number of jobs, and later submissions run only the tasks holding a missing job, with
//! that default or one job per task. A real Slurm is not needed for that and is not used.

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

/// Stands in for `sinfo --noheader --format=%C`: records its flags and says the partition has one CPU (0
/// allocated, 1 idle, 0 other, 1 in all).
const FAKE_SINFO: &str = r#"#!/bin/bash
echo "$*" >> "$FAKE_SBATCH_DIR/sinfo-calls"
echo "0/1/0/1"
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
    let submit = |jobs_per_task: Option<&str>| {
        let mut command = Command::new("bash");
        command
            .arg(scripts().join("submit.sh"))
            .args([plan_str, "--partition=test"])
            .env_remove("JOBS_PER_TASK");
        if let Some(jobs_per_task) = jobs_per_task {
            command.env("JOBS_PER_TASK", jobs_per_task);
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
    // Six jobs on one CPU: ceil(6 / 4) = 2 jobs per task, three tasks.
    let said = submit(None);
    assert!(
        said.contains("6 jobs in 3 tasks of up to 2, missing jobs: 0-5"),
        "{said}"
    );
    assert!(
        said.contains("job array 1001: run-job --jobs-per-task 2 for tasks 0-2"),
        "{said}"
    );
    let sinfo = std::fs::read_to_string(root.join("sinfo-calls")).unwrap();
    assert_eq!(
        sinfo, "--noheader --format=%C --partition=test\n",
        "the CPUs of the partition given"
    );
    let calls = std::fs::read_to_string(root.join("calls")).unwrap();
    let calls: Vec<&str> = calls.lines().collect();
    assert_eq!(calls.len(), 2, "{calls:?}");
    assert!(
        calls[0].starts_with("--parsable --array=0-2 --export=ALL,ROBOT_CLIENT="),
        "{calls:?}"
    );
    assert!(
        calls[0].contains("--partition=test"),
        "the extra flags: {calls:?}"
    );
    assert!(
        calls[0].ends_with(&format!("experiment.sbatch {plan_str} 2")),
        "{calls:?}"
    );
    let tasks = std::fs::read_to_string(root.join("job-1.out")).unwrap();
    let ran: Vec<&str> = tasks
        .lines()
        .map(|line| line.split(" (").next().unwrap())
        .collect();
    assert_eq!(
        ran,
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
    assert!(
        calls[1].starts_with("--parsable --dependency=afterany:1001 "),
        "the report waits for the whole array: {calls:?}"
    );
    assert!(calls[1].contains("report.sbatch"), "{calls:?}");
    let report_output = std::fs::read_to_string(root.join("job-2.out")).unwrap();
    assert!(
        report_output.contains("the report of all 6 jobs"),
        "{report_output}"
    );
    assert!(plan.join("results.md").exists());

    // A lost result: the second submission runs task 1 only, which skips job 1 and runs job 4.
    std::fs::remove_file(plan.join("jobs/job-00004.json")).unwrap();
    let said = submit(None);
    assert!(
        said.contains("job array 1003: run-job --jobs-per-task 2 for tasks 1\n"),
        "{said}"
    );
    let tasks = std::fs::read_to_string(root.join("job-3.out")).unwrap();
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
    let said = submit(Some("1"));
    assert!(
        said.contains("6 jobs in 6 tasks of up to 1, missing jobs: 5\n"),
        "{said}"
    );
    assert!(
        said.contains("job array 1005: run-job --jobs-per-task 1 for tasks 5\n"),
        "{said}"
    );
    let tasks = std::fs::read_to_string(root.join("job-5.out")).unwrap();
    assert_eq!(tasks.lines().count(), 1, "{tasks}");
    assert!(tasks.starts_with("job 5 of 6"), "{tasks}");
    // No jobs per task is refused before anything is submitted.
    let refused = Command::new("bash")
        .arg(scripts().join("submit.sh"))
        .arg(plan_str)
        .env("PATH", &path)
        .env("ROBOT_CLIENT", robot_client)
        .env("FAKE_SBATCH_DIR", &root)
        .env("JOBS_PER_TASK", "0")
        .output()
        .unwrap();
    assert!(!refused.status.success());
    assert!(
        String::from_utf8_lossy(&refused.stderr).contains("at least one job"),
        "{}",
        String::from_utf8_lossy(&refused.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(root.join("calls"))
            .unwrap()
            .lines()
            .count(),
        6,
        "nothing more submitted"
    );
    // Nothing missing: only the report is submitted.
    let said = submit(None);
    assert!(said.contains("missing jobs: none"), "{said}");
    assert!(!said.contains("job array"), "{said}");
    let _ = std::fs::remove_dir_all(&root);
}
