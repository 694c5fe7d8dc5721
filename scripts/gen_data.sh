#!/usr/bin/env bash
# Generate the training/validation/generalization datasets (paper, "Simulations
# and data collection"): 40 procedural terrains (seeds 1..40, 50 x 50 m at
# 0.05 m, difficulty spread by the seed), 20 vehicles each; and the real
# laser-scanned patches of ../shared/terrains/real, 10 vehicles each.
#
#   scripts/gen_data.sh [OUT_DIR]        (default data/)
#   DURATION=500 scripts/gen_data.sh     the paper's 500 s per vehicle
#
# Resumable: a finished dataset has a .done marker and is skipped; an
# interrupted one is continued with `trav sim collect --resume`.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-data}
DURATION=${DURATION:-125}
REAL_DURATION=${REAL_DURATION:-$DURATION}
NTERRAINS=${NTERRAINS:-40}
THREADS=${THREADS:-0}
REAL_DIR=${REAL_DIR:-../shared/terrains/real}
mkdir -p "$OUT/terrains" "$OUT/procedural" "$OUT/real"
# A private copy of trav, so that rebuilding during a long run cannot mix
# simulator versions within one set of datasets.
[ -x "$OUT/trav" ] || cp bin/trav "$OUT/trav"
T=$OUT/trav
log() { echo "[$(date -u +%H:%M:%S)] $*" >&2; }

collect() { # terrain dataset vehicles seed
    local terrain=$1 ds=$2 n=$3 seed=$4
    if [ -f "$ds.done" ]; then return; fi
    local resume=()
    [ -f "$ds" ] && resume=(--resume)
    log "collect $ds (${n} vehicles x ${DURATION}s) ${resume[*]}"
    $T sim collect --terrain "$terrain" -n "$n" -d "$5" -s "$seed" -j "$THREADS" -q \
        "${resume[@]}" -o "$ds"
    touch "$ds.done"
}

for s in $(seq 1 "$NTERRAINS"); do
    t="$OUT/terrains/proc_$(printf %02d "$s").tif"
    [ -f "$t" ] || $T terrain procedural --seed "$s" -o "$t" >/dev/null
    collect "$t" "$OUT/procedural/proc_$(printf %02d "$s").trd" 20 "$s" "$DURATION"
done
if [ -d "$REAL_DIR" ]; then
    for t in "$REAL_DIR"/*.tif; do
        name=$(basename "$t" .tif)
        case "$name" in *area*) continue ;; esac   # the large areas are for maps, not data
        collect "$t" "$OUT/real/$name.trd" 10 1000 "$REAL_DURATION"
    done
fi
log "all datasets done in $OUT"
