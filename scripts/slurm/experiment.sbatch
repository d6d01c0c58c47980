#!/bin/bash
# One task of a Slurm job array over an experiment plan, in one of two ways (the second argument):
# - `worker` (what submit.sh submits by default): the task is one of the array's workers; it takes the next job
#   that has no result and that no other worker holds, runs it, and goes on until none is left
#   (`robot-client experiment run-job --worker`), so the tasks divide the jobs between them as they go;
# - a number K: with K jobs per task the plan's N jobs make M = ceil(N / K) tasks and task T runs jobs T, T + M,
#   T + 2M, … one after the other (`run-job --jobs-per-task K` takes T from SLURM_ARRAY_TASK_ID); with K = 1
#   task N runs job N. For a filesystem without file locks, which workers need.
# A job already done is skipped, so a resubmitted array only does what is missing. Submit it with submit.sh,
# which chooses the way and sizes --array from the plan:
#
#   scripts/slurm/submit.sh PLAN_DIR [sbatch flags: --partition, --account, --time, …]
#
# PLAN_DIR must be on a filesystem every node sees (each task reads plan.json and writes PLAN_DIR/jobs/).
# A job is one learning and its tests on one core: the default experiment's jobs take a few seconds each, the
# larger-budget ones a few minutes. The limit below is a task's, so it covers every job the task runs: generous
# for the default experiment; pass --time to submit.sh for long jobs, or lower it on a busy cluster.
#SBATCH --job-name=robot-experiment
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=01:00:00
# submit.sh puts the output into PLAN_DIR (--output=PLAN_DIR/robot-experiment-%A_%a.out); submitted by hand, it goes
# where sbatch runs.
#SBATCH --output=robot-experiment-%A_%a.out
set -euo pipefail

plan_dir=${1:?usage: sbatch --array=0-<tasks - 1> experiment.sbatch PLAN_DIR [worker | JOBS_PER_TASK]}
way=${2:-worker}
: "${SLURM_ARRAY_TASK_ID:?not an array task: submit with --array (submit.sh does)}"
if [ "$way" = worker ]; then
    exec "${ROBOT_CLIENT:-robot-client}" experiment run-job "$plan_dir" --worker
fi
exec "${ROBOT_CLIENT:-robot-client}" experiment run-job "$plan_dir" --jobs-per-task "$way"
