#!/bin/bash
# One task of a Slurm job array per job of an experiment plan: task N runs job N
# (`robot-client experiment run-job` takes N from SLURM_ARRAY_TASK_ID). A job already done is skipped, so a
# resubmitted array only does what is missing. Submit it with submit.sh, which sizes --array from the plan:
#
#   scripts/slurm/submit.sh PLAN_DIR [sbatch flags: --partition, --account, …]
#
# PLAN_DIR must be on a filesystem every node sees (each task reads plan.json and writes PLAN_DIR/jobs/).
# One job is one learning and its tests on one core: the default experiment's jobs take a few seconds each, the
# larger-budget ones a few minutes; the limit below is generous, lower it on a busy cluster.
#SBATCH --job-name=robot-experiment
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=01:00:00
#SBATCH --output=robot-experiment-%A_%a.out
set -euo pipefail

plan_dir=${1:?usage: sbatch --array=0-<jobs - 1> experiment.sbatch PLAN_DIR}
: "${SLURM_ARRAY_TASK_ID:?not an array task: submit with --array (submit.sh does)}"
exec "${ROBOT_CLIENT:-robot-client}" experiment run-job "$plan_dir"
