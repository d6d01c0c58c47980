#!/bin/bash
# Runs a small experiment plan on a real (single-node, local) Slurm cluster through submit.sh, runs the same
# experiment as one command, and checks that the two give the same files byte for byte (all but timing.txt, the
# one-command run's wall time). Starts the cluster itself and stops it whatever happens. Used by CI:
#
#   scripts/slurm/check-on-local-cluster.sh [ROBOT_CLIENT]   # default target/debug/robot-client
set -euo pipefail

here=$(dirname "$(realpath "$0")")
robot_client=$(realpath "${1:-target/debug/robot-client}")
work=$(mktemp -d)
cluster="$work/cluster"
trap '"$here/local-cluster.sh" stop "$cluster"' EXIT

eval "$("$here/local-cluster.sh" start "$cluster")"
export SLURM_CONF

# Four jobs: two seeds of the GA and of random search, each a learning of one generation of two and its tests.
flags=(--quiet --seeds 2 --generations 1 --population 2 --max-run-time 2 --test-starts 2
    --schedule episodic --method ga --method random_search --no-robustness)

"$robot_client" experiment plan --out "$work/plan" "${flags[@]}"
mkdir "$work/slurm-output"
(cd "$work/slurm-output" && ROBOT_CLIENT="$robot_client" "$here/submit.sh" "$work/plan")

# Bounded wait for the array and its dependent report to leave the queue.
for _ in $(seq 1 3000); do
    if [ -z "$(squeue --noheader)" ]; then
        break
    fi
    sleep 0.2
done
if [ -n "$(squeue --noheader)" ]; then
    echo "the jobs are still queued after 10 minutes:" >&2
    squeue >&2
    exit 1
fi
echo "the Slurm tasks wrote:"
ls "$work/slurm-output"

"$robot_client" experiment --out "$work/single" "${flags[@]}"
if ! diff -r --exclude=timing.txt "$work/single" "$work/plan"; then
    echo "the plan run on Slurm differs from the one-command run" >&2
    cat "$work"/slurm-output/* >&2 || true
    exit 1
fi
echo "the plan run on Slurm ($(find "$work/plan/jobs" -name 'job-*.json' | wc -l) jobs) gives the one-command run's files byte for byte"
