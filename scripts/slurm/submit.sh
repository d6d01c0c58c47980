#!/bin/bash
# Submits an experiment plan to Slurm: a job array with one task per job that has no result yet (all of them
# the first time, only the missing ones after a failure), then the report, dependent on the whole array.
#
#   robot-client experiment plan --out PLAN_DIR [the experiment's flags]
#   scripts/slurm/submit.sh PLAN_DIR [sbatch flags for both submissions: --partition=…, --account=…]
#
# PLAN_DIR must be on a filesystem shared by every node. ROBOT_CLIENT names the binary (default: robot-client
# on PATH; the path is resolved here, so the nodes must see the same path). MAX_RUNNING=K caps the tasks that
# run at once (--array=…%K). Slurm refuses array indices at or above its MaxArraySize (1001 by default):
# plans of more jobs need a larger MaxArraySize.
set -euo pipefail

if [ $# -lt 1 ]; then
    echo "usage: $0 PLAN_DIR [sbatch flags]" >&2
    exit 2
fi
plan_dir=$(realpath "$1")
shift
here=$(dirname "$(realpath "$0")")
robot_client=$(command -v "${ROBOT_CLIENT:-robot-client}") || {
    echo "$0: ${ROBOT_CLIENT:-robot-client} not found (set ROBOT_CLIENT to the binary's path)" >&2
    exit 1
}

# `status` checks the plan (version, fingerprint) and prints `jobs N`, `done K` and `missing 0-2, 5` lines.
status=$("$robot_client" experiment status "$plan_dir")
jobs=$(awk '$1 == "jobs" { print $2 }' <<<"$status")
missing=$(awk '$1 == "missing" { $1 = ""; gsub(/ /, ""); print }' <<<"$status")
echo "$plan_dir: $jobs jobs, missing: ${missing:-none}"

dependency=()
if [ -n "$missing" ]; then
    # The missing jobs' ranges are already Slurm's --array syntax once the spaces are gone: 0-2,5,7-9.
    array_id=$(sbatch --parsable --array="$missing${MAX_RUNNING:+%$MAX_RUNNING}" \
        --export="ALL,ROBOT_CLIENT=$robot_client" "$@" "$here/experiment.sbatch" "$plan_dir")
    # --parsable prints `id` or `id;cluster`.
    array_id=${array_id%%;*}
    echo "job array $array_id: run-job for jobs $missing"
    dependency=(--dependency="afterany:$array_id")
fi
report_id=$(sbatch --parsable "${dependency[@]}" --export="ALL,ROBOT_CLIENT=$robot_client" "$@" \
    "$here/report.sbatch" "$plan_dir")
echo "report job ${report_id%%;*}: writes $plan_dir/results.md when the array is done"
