#!/bin/bash
# Submits an experiment plan to Slurm: a job array whose tasks each run up to K of the plan's jobs (only the
# tasks holding a job without a result: all of them the first time, only the missing ones after a failure),
# then the report, dependent on the whole array.
#
#   robot-client experiment plan --out PLAN_DIR [the experiment's flags]
#   scripts/slurm/submit.sh PLAN_DIR [sbatch flags for both submissions: --partition=…, --account=…, --time=…]
#
# JOBS_PER_TASK=K runs up to K jobs per array task: the plan's N jobs make ceil(N / K) tasks, task T running jobs
# T, T + M, T + 2M, … (M tasks). K = 1 is one job per task. By default K = ceil(N / (4 × C)), at least 1, where C
# is the partition's CPUs as sinfo reports them (the partition of --partition/-p if given, else every
# partition; 1 when sinfo says nothing): about four tasks per CPU, so that a slow task or other users' jobs do
# not leave CPUs idle at the end, and no more tasks than that, since each task pays the scheduler's start-up
# (1–3 s here). A cluster with more CPUs than a quarter of the jobs gets one job per task. The sbatch script's
# --time is a task's: give --time for tasks of many long jobs.
#
# PLAN_DIR must be on a filesystem shared by every node. ROBOT_CLIENT names the binary (default: robot-client
# on PATH; the path is resolved here, so the nodes must see the same path). MAX_RUNNING=R caps the tasks that
# run at once (--array=…%R). Slurm refuses array indices at or above its MaxArraySize (1001 by default): plans of
# more tasks need a larger K or MaxArraySize.
set -euo pipefail

if [ $# -lt 1 ]; then
    echo "usage: [JOBS_PER_TASK=K] [MAX_RUNNING=R] $0 PLAN_DIR [sbatch flags]" >&2
    exit 2
fi
plan_dir=$(realpath "$1")
shift
here=$(dirname "$(realpath "$0")")
robot_client=$(command -v "${ROBOT_CLIENT:-robot-client}") || {
    echo "$0: ${ROBOT_CLIENT:-robot-client} not found (set ROBOT_CLIENT to the binary's path)" >&2
    exit 1
}

# `status` checks the plan (version, fingerprint) and prints `jobs N`, `done D` and `missing 0-2, 5` lines, and
# with --jobs-per-task also `tasks M` and `missing_tasks 0-1, 3` (the tasks holding a missing job).
field() { awk -v name="$1" '$1 == name { $1 = ""; gsub(/ /, ""); print }' <<<"$2"; }
jobs=$(field jobs "$("$robot_client" experiment status "$plan_dir")")

if [ -n "${JOBS_PER_TASK:-}" ]; then
    jobs_per_task=$JOBS_PER_TASK
else
    partition=()
    previous=""
    for arg in "$@"; do
        case "$previous:$arg" in
            --partition:* | -p:*) partition=(--partition="$arg") ;;
        esac
        case "$arg" in
            --partition=*) partition=(--partition="${arg#--partition=}") ;;
            -p?*) partition=(--partition="${arg#-p}") ;;
        esac
        previous=$arg
    done
    # %C is allocated/idle/other/total CPUs, one line per partition.
    cpus=$(sinfo --noheader --format=%C "${partition[@]}" 2>/dev/null | awk -F/ '{ total += $4 } END { print total + 0 }') || cpus=0
    [ "$cpus" -gt 0 ] || cpus=1
    jobs_per_task=$(( (jobs + 4 * cpus - 1) / (4 * cpus) ))
    [ "$jobs_per_task" -ge 1 ] || jobs_per_task=1
fi

status=$("$robot_client" experiment status "$plan_dir" --jobs-per-task "$jobs_per_task")
tasks=$(field tasks "$status")
missing=$(field missing "$status")
missing_tasks=$(field missing_tasks "$status")
echo "$plan_dir: $jobs jobs in $tasks tasks of up to $jobs_per_task, missing jobs: ${missing:-none}"

dependency=()
if [ -n "$missing_tasks" ]; then
    # The ranges are already Slurm's --array syntax once the spaces are gone: 0-2,5,7-9.
    array_id=$(sbatch --parsable --array="$missing_tasks${MAX_RUNNING:+%$MAX_RUNNING}" \
        --export="ALL,ROBOT_CLIENT=$robot_client" "$@" "$here/experiment.sbatch" "$plan_dir" "$jobs_per_task")
    # --parsable prints `id` or `id;cluster`.
    array_id=${array_id%%;*}
    echo "job array $array_id: run-job --jobs-per-task $jobs_per_task for tasks $missing_tasks"
    dependency=(--dependency="afterany:$array_id")
fi
report_id=$(sbatch --parsable "${dependency[@]}" --export="ALL,ROBOT_CLIENT=$robot_client" "$@" \
    "$here/report.sbatch" "$plan_dir")
echo "report job ${report_id%%;*}: writes $plan_dir/results.md when the array is done"
