#!/bin/bash
# Runs a small experiment plan on a real (single-node, local) Slurm cluster through submit.sh: first with its
# default, an array of workers (one per CPU) that divide the jobs between them, each job run by exactly one; then
# loses two results and resubmits in fixed tasks of two jobs (JOBS_PER_TASK=2), then loses one more and resubmits
# it one job per task. Runs the same experiment as one command, and checks that the plan gives the same files
# byte for byte after each submission (all but timing.txt, the one-command run's wall time). Starts the cluster
# itself, and stops it and removes its temporary directory whatever happens. Used by CI:
#
#   scripts/slurm/check-on-local-cluster.sh [ROBOT_CLIENT]   # default target/debug/robot-client
set -euo pipefail

here=$(dirname "$(realpath "$0")")
robot_client=$(realpath "${1:-target/debug/robot-client}")
work=$(mktemp -d)
cluster="$work/cluster"
trap '"$here/local-cluster.sh" stop "$cluster"; rm -rf "$work"' EXIT

eval "$("$here/local-cluster.sh" start "$cluster")"
export SLURM_CONF

# Four jobs: two seeds of the GA and of random search, each a learning of one generation of two and its tests.
flags=(--quiet --seeds 2 --generations 1 --population 2 --max-run-time 2 --test-starts 2
    --schedule episodic --method ga --method random_search --no-robustness)

"$robot_client" experiment plan --out "$work/plan" "${flags[@]}"
mkdir "$work/slurm-output"
"$robot_client" experiment --out "$work/single" "${flags[@]}" >/dev/null

# Submits the plan (with the environment given as arguments) and waits, bounded, for the array and its
# dependent report to leave the queue.
submit_and_wait() {
    (cd "$work/slurm-output" && env "$@" ROBOT_CLIENT="$robot_client" "$here/submit.sh" "$work/plan")
    for _ in $(seq 1 3000); do
        if [ -z "$(squeue --noheader)" ]; then
            return 0
        fi
        sleep 0.2
    done
    echo "the jobs are still queued after 10 minutes:" >&2
    squeue >&2
    exit 1
}

# Checks the plan's files against the one-command run's (the argument says which submission made them), all but
# the Slurm tasks' output, which submit.sh puts into the plan directory.
compare() {
    if ! diff -r --exclude=timing.txt --exclude='robot-experiment-*.out' "$work/single" "$work/plan"; then
        echo "the plan run on Slurm ($1) differs from the one-command run" >&2
        cat "$work"/plan/*.out >&2 || true
        exit 1
    fi
    echo "the plan run on Slurm ($1) gives the one-command run's files byte for byte"
}

submit_and_wait -u JOBS_PER_TASK -u WORKERS
compare "4 jobs by submit.sh's default, workers"
ran=$(cat "$work"/plan/robot-experiment-*_*.out | grep -c ' done in ' || true)
if [ "$ran" -ne 4 ] || ls "$work"/plan/jobs/*.claim >/dev/null 2>&1; then
    echo "the workers ran $ran jobs, not each of the 4 once, or left a claim file:" >&2
    cat "$work"/plan/*.out >&2
    exit 1
fi
rm "$work/plan/jobs/job-00001.json" "$work/plan/jobs/job-00002.json"
submit_and_wait -u WORKERS JOBS_PER_TASK=2
compare "jobs 1 and 2 resubmitted in fixed tasks of 2"
rm "$work/plan/jobs/job-00003.json"
submit_and_wait -u WORKERS JOBS_PER_TASK=1
compare "job 3 resubmitted one job per task"
echo "the Slurm tasks wrote:"
ls "$work"/plan/*.out
if [ -n "$(ls -A "$work/slurm-output")" ]; then
    echo "the Slurm tasks wrote into the directory submit.sh ran in, not the plan's:" >&2
    ls -A "$work/slurm-output" >&2
    exit 1
fi
