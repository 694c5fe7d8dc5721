#!/usr/bin/env bash
# One part of a trav-slurm run (an array task): trav sweep --part I/N --resume.
# Submitted by trav-slurm with the run directory as $1; the sbatch options
# (CPUs, memory, time) come from trav-slurm --sbatch.  A part that is already
# written and verified is skipped (--resume); a failed or interrupted part
# (Slurm's SIGTERM at the time limit) leaves no file, so resubmit redoes it.
#SBATCH --job-name=trav-sweep
set -euo pipefail
RUN=${1:?usage: part.sbatch RUN (submitted by trav-slurm)}
# shellcheck source=/dev/null
source "$RUN/run.conf"
I=${SLURM_ARRAY_TASK_ID:?not an array task}
echo "trav-slurm: part $I/$PARTS on $(uname -n), $(date -u +%FT%TZ)"
exec "$TRAV" sweep --threads "${SLURM_CPUS_PER_TASK:-0}" "${SWEEP_ARGS[@]}" \
    --part "$I/$PARTS" --resume -o "$RUN/parts/part_$I.tif"
