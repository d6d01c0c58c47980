#!/bin/bash
# Submits an experiment plan to Slurm: a job array over the plan's jobs without a result (all of them the first
# time, only the missing ones after a failure), then the report, dependent on the whole array.
#
#   robot-client experiment plan --out PLAN_DIR [the experiment's flags]
#   scripts/slurm/submit.sh PLAN_DIR [sbatch flags for both submissions: --partition=…, --account=…, --time=…]
#
# By default the array's tasks are workers (`run-job --worker`): each takes the next job that has no result and
# that no other worker holds, so the tasks divide the jobs as they go and none waits on a slow one's fixed share.
# WORKERS=W sets their number; by default W = min(J, C), J being the jobs without a result and C the CPUs of the
# nodes sinfo lists (those of the partition of --partition/-p if given, else of every partition, each node once;
# 1 when sinfo says nothing): one worker per CPU, since a worker started when the others have taken every job
# only finds nothing to do. Workers hold a job by a lock on a file in PLAN_DIR/jobs/, so the shared filesystem
# must support file locks (NFS, GPFS and BeeGFS do; Lustre mounted with `flock`); without them they say so and
# stop.
#
# JOBS_PER_TASK=K instead runs fixed array tasks of up to K jobs each, for a filesystem without locks: the plan's
# N jobs make ceil(N / K) tasks, task T running jobs T, T + M, T + 2M, … (M tasks), and only the tasks holding a
# missing job are submitted. K = 1 is one job per task.
#
# Every task's output, and the report's, goes into PLAN_DIR (robot-experiment-<array>_<task>.out,
# robot-experiment-report-<job>.out), wherever submit.sh is run from.
#
# PLAN_DIR must be on a filesystem shared by every node. ROBOT_CLIENT names the binary (default: robot-client
# on PATH; the path is resolved here, so the nodes must see the same path). MAX_RUNNING=R caps the tasks that
# run at once (--array=…%R). The sbatch script's --time is a task's, which covers every job it runs: give --time
# for long jobs. Slurm refuses array indices at or above its MaxArraySize (1001 by default).
set -euo pipefail

if [ $# -lt 1 ]; then
    echo "usage: [WORKERS=W | JOBS_PER_TASK=K] [MAX_RUNNING=R] $0 PLAN_DIR [sbatch flags]" >&2
    exit 2
fi
plan_dir=$(realpath "$1")
shift
here=$(dirname "$(realpath "$0")")
robot_client=$(command -v "${ROBOT_CLIENT:-robot-client}") || {
    echo "$0: ${ROBOT_CLIENT:-robot-client} not found (set ROBOT_CLIENT to the binary's path)" >&2
    exit 1
}

if [ -n "${WORKERS:-}" ]; then
    if ! [[ "$WORKERS" =~ ^[0-9]+$ ]] || [ "$WORKERS" -lt 1 ]; then
        echo "$0: WORKERS is \`$WORKERS\`: give a whole number of workers, at least 1" >&2
        exit 2
    fi
    if [ -n "${JOBS_PER_TASK:-}" ]; then
        echo "$0: give WORKERS or JOBS_PER_TASK, not both" >&2
        exit 2
    fi
fi

# `status` checks the plan (version, fingerprint) and prints `jobs N`, `done D` and `missing 0-2, 5` lines, and
# with --jobs-per-task also `tasks M` and `missing_tasks 0-1, 3` (the tasks holding a missing job).
field() { awk -v name="$1" '$1 == name { $1 = ""; gsub(/ /, ""); print }' <<<"$2"; }
status=$("$robot_client" experiment status "$plan_dir" ${JOBS_PER_TASK:+--jobs-per-task "$JOBS_PER_TASK"})
jobs=$(field jobs "$status")
missing=$(field missing "$status")

# The CPUs of the partition given (of every partition without one): one line per node and partition, `name
# allocated/idle/other/total`, each node counted once (a node in several partitions has a line in each).
partition_cpus() {
    local partition=() previous="" arg cpus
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
    cpus=$(sinfo --noheader --Node --format="%N %C" "${partition[@]}" 2>/dev/null |
        awk '!seen[$1]++ { split($2, count, "/"); total += count[4] } END { print total + 0 }') || cpus=0
    [ "$cpus" -gt 0 ] || cpus=1
    echo "$cpus"
}

# Into the plan directory, not the directory submit.sh runs in (sbatch's own default for a relative path).
task_output="$plan_dir/robot-experiment-%A_%a.out"
dependency=()
if [ -n "${JOBS_PER_TASK:-}" ]; then
    jobs_per_task=$JOBS_PER_TASK
    tasks=$(field tasks "$status")
    missing_tasks=$(field missing_tasks "$status")
    echo "$plan_dir: $jobs jobs in $tasks tasks of up to $jobs_per_task, missing jobs: ${missing:-none}"
    if [ -n "$missing_tasks" ]; then
        # The ranges are already Slurm's --array syntax once the spaces are gone: 0-2,5,7-9.
        array_id=$(sbatch --parsable --array="$missing_tasks${MAX_RUNNING:+%$MAX_RUNNING}" \
            --export="ALL,ROBOT_CLIENT=$robot_client" --output="$task_output" "$@" \
            "$here/experiment.sbatch" "$plan_dir" "$jobs_per_task")
        # --parsable prints `id` or `id;cluster`.
        array_id=${array_id%%;*}
        echo "job array $array_id: run-job --jobs-per-task $jobs_per_task for tasks $missing_tasks"
        dependency=(--dependency="afterany:$array_id")
    fi
else
    missing_count=$((jobs - $(field done "$status")))
    echo "$plan_dir: $jobs jobs, missing jobs: ${missing:-none}"
    if [ "$missing_count" -gt 0 ]; then
        if [ -n "${WORKERS:-}" ]; then
            workers=$WORKERS
        else
            workers=$(partition_cpus "$@")
        fi
        [ "$workers" -le "$missing_count" ] || workers=$missing_count
        array_id=$(sbatch --parsable --array="0-$((workers - 1))${MAX_RUNNING:+%$MAX_RUNNING}" \
            --export="ALL,ROBOT_CLIENT=$robot_client" --output="$task_output" "$@" \
            "$here/experiment.sbatch" "$plan_dir" worker)
        array_id=${array_id%%;*}
        noun=workers
        [ "$workers" -ne 1 ] || noun=worker
        echo "job array $array_id: $workers $noun (run-job --worker) for $missing_count jobs"
        dependency=(--dependency="afterany:$array_id")
    fi
fi
report_id=$(sbatch --parsable "${dependency[@]}" --export="ALL,ROBOT_CLIENT=$robot_client" \
    --output="$plan_dir/robot-experiment-report-%j.out" "$@" "$here/report.sbatch" "$plan_dir")
echo "report job ${report_id%%;*}: writes $plan_dir/results.md when the array is done"
