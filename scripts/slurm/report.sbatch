#!/bin/bash
# The report of an experiment plan, submitted by submit.sh to run after every task of the array (afterany: also
# when some failed, so that a partial report is written and its failure names the missing jobs).
#SBATCH --job-name=robot-experiment-report
#SBATCH --cpus-per-task=1
#SBATCH --mem=2G
#SBATCH --time=00:30:00
# submit.sh puts the output into PLAN_DIR (--output=PLAN_DIR/robot-experiment-report-%j.out); submitted by hand,
# it goes where sbatch runs.
#SBATCH --output=robot-experiment-report-%j.out
set -euo pipefail

plan_dir=${1:?usage: sbatch report.sbatch PLAN_DIR}
exec "${ROBOT_CLIENT:-robot-client}" experiment report "$plan_dir"
