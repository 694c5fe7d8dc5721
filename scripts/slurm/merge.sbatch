#!/usr/bin/env bash
# The merge of a trav-slurm run: trav sweep merge of all parts into OUTPUT.
# Submitted by trav-slurm with the run directory as $1, dependent (afterok)
# on the array of parts.  Every part is named, so a missing one is reported.
#SBATCH --job-name=trav-merge
set -euo pipefail
RUN=${1:?usage: merge.sbatch RUN (submitted by trav-slurm)}
# shellcheck source=/dev/null
source "$RUN/run.conf"
parts=()
for ((i = 0; i < PARTS; i++)); do parts+=("$RUN/parts/part_$i.tif"); done
echo "trav-slurm: merge of $PARTS parts on $(uname -n), $(date -u +%FT%TZ)"
exec "$TRAV" sweep merge "${MERGE_ARGS[@]}" -o "$OUTPUT" "${parts[@]}"
