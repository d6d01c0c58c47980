//! The Slurm scripts in `scripts/slurm/`: they parse (`bash -n`), and `submit.sh` run against a stand-in
//! `sbatch` (which runs each array task in turn with its `SLURM_ARRAY_TASK_ID`, then the dependent report) takes
//! a plan to its complete report with the binary's real commands and flags, and a second submission runs only
//! the jobs that are missing. A real Slurm is not needed for that and is not used.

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
    let sbatch = bin.join("sbatch");
    std::fs::write(&sbatch, FAKE_SBATCH).unwrap();
    let chmod = Command::new("chmod")
        .arg("+x")
        .arg(&sbatch)
        .status()
        .unwrap();
    assert!(chmod.success());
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
            "2",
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
    let submit = || {
        let output = Command::new("bash")
            .arg(scripts().join("submit.sh"))
            .args([plan_str, "--partition=test"])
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
    let said = submit();
    assert!(said.contains("2 jobs, missing: 0-1"), "{said}");
    assert!(
        said.contains("job array 1001: run-job for jobs 0-1"),
        "{said}"
    );
    let calls = std::fs::read_to_string(root.join("calls")).unwrap();
    let calls: Vec<&str> = calls.lines().collect();
    assert_eq!(calls.len(), 2, "{calls:?}");
    assert!(
        calls[0].starts_with("--parsable --array=0-1 --export=ALL,ROBOT_CLIENT="),
        "{calls:?}"
    );
    assert!(
        calls[0].contains("--partition=test"),
        "the extra flags: {calls:?}"
    );
    assert!(calls[0].contains("experiment.sbatch"), "{calls:?}");
    assert!(
        calls[1].starts_with("--parsable --dependency=afterany:1001 "),
        "the report waits for the whole array: {calls:?}"
    );
    assert!(calls[1].contains("report.sbatch"), "{calls:?}");
    let report_output = std::fs::read_to_string(root.join("job-2.out")).unwrap();
    assert!(
        report_output.contains("the report of all 2 jobs"),
        "{report_output}"
    );
    assert!(plan.join("results.md").exists());

    // A lost result: the second submission runs job 1 only.
    std::fs::remove_file(plan.join("jobs/job-00001.json")).unwrap();
    let said = submit();
    assert!(
        said.contains("job array 1003: run-job for jobs 1\n"),
        "{said}"
    );
    let tasks = std::fs::read_to_string(root.join("job-3.out")).unwrap();
    assert_eq!(tasks.lines().count(), 1, "{tasks}");
    assert!(tasks.starts_with("job 1 of 2"), "{tasks}");
    // Nothing missing: only the report is submitted.
    let said = submit();
    assert!(said.contains("missing: none"), "{said}");
    assert!(!said.contains("job array"), "{said}");
    let _ = std::fs::remove_dir_all(&root);
}
