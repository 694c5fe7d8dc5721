#!/usr/bin/env bash
# Generate the training/validation/generalization datasets at the paper's
# scale ("Simulations and data collection"): 40 procedural terrains (seeds
# 1..40, 50 x 50 m at 0.05 m, difficulty by the training schedule; 1-30
# training, 31-40 validation), 20 vehicles x 500 s on each; and the real
# laser-scanned patches of ../shared/terrains/real, 10 vehicles x 500 s each
# (generalization).  `make dataset` runs it.
#
#   scripts/gen_data.sh [OUT_DIR]        (default data/)
#   DURATION=125 scripts/gen_data.sh     shorter runs (the paper: 500 s per vehicle)
#
# Resumable: a finished dataset has a .done marker and is skipped; an
# interrupted one is continued with `trav sim collect --resume` (each vehicle
# goes on after its last whole spawn, so a resumed set equals an uninterrupted
# one).  Both cores (THREADS=0: OpenMP default).  Progress: one line per
# dataset with the elapsed time and an ETA for the whole set.  At the end:
# OUT/SHA256SUMS (the checksums docs/dataset.md records), the difficulty mix
# of each set (`trav dataset mix`) and the wall time and core-hours.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-data}
DURATION=${DURATION:-500}
REAL_DURATION=${REAL_DURATION:-$DURATION}
NTERRAINS=${NTERRAINS:-40}
NTRAIN=${NTRAIN:-30}
THREADS=${THREADS:-0}
REAL_DIR=${REAL_DIR:-../shared/terrains/real}
mkdir -p "$OUT/terrains" "$OUT/procedural" "$OUT/real"
# A private copy of trav, so that rebuilding during a long run cannot mix
# simulator versions within one set of datasets.
[ -x "$OUT/trav" ] || cp "${TRAV:-bin/trav}" "$OUT/trav"
T=$OUT/trav
log() { echo "[$(date -u +%H:%M:%S)] $*" >&2; }
now() { date +%s; }
T0=$(now)

# the work list: terrain dataset vehicles seed duration
# Order: training and validation terrains interleaved (31, 1, 2, 3, 32, 4, ...),
# so that a run stopped early (it resumes) still holds both in proportion.
order=()
v=$((NTRAIN + 1)); per=$(( NTERRAINS > NTRAIN ? (NTRAIN + NTERRAINS - NTRAIN - 1) / (NTERRAINS - NTRAIN) : NTRAIN ))
for s in $(seq 1 "$NTRAIN"); do
    if [ $(( (s - 1) % per )) -eq 0 ] && [ "$v" -le "$NTERRAINS" ]; then order+=("$v"); v=$((v + 1)); fi
    order+=("$s")
done
while [ "$v" -le "$NTERRAINS" ]; do order+=("$v"); v=$((v + 1)); done
jobs=()
for s in "${order[@]}"; do
    jobs+=("$OUT/terrains/proc_$(printf %02d "$s").tif $OUT/procedural/proc_$(printf %02d "$s").trd 20 $s $DURATION")
done
if [ -d "$REAL_DIR" ]; then
    for t in "$REAL_DIR"/*.tif; do
        name=$(basename "$t" .tif)
        case "$name" in *area*) continue ;; esac   # the large areas are for maps, not data
        jobs+=("$t $OUT/real/$name.trd 10 1000 $REAL_DURATION")
    done
fi
# vehicle-seconds of the whole set and of what is done, for the ETA
total_vs=0
for j in "${jobs[@]}"; do set -- $j; total_vs=$((total_vs + $3 * $5)); done
done_vs=0 run_vs=0

for j in "${jobs[@]}"; do
    set -- $j
    terrain=$1 ds=$2 n=$3 seed=$4 dur=$5
    if [ -f "$ds.done" ]; then done_vs=$((done_vs + n * dur)); continue; fi
    case "$terrain" in
        "$OUT"/terrains/*) [ -f "$terrain" ] || $T terrain procedural --seed "$seed" -o "$terrain" >/dev/null ;;
    esac
    resume=()
    [ -f "$ds" ] && resume=(--resume)
    t1=$(now)
    $T sim collect --terrain "$terrain" -n "$n" -d "$dur" -s "$seed" -j "$THREADS" -q \
        "${resume[@]}" -o "$ds"
    touch "$ds.done"
    done_vs=$((done_vs + n * dur)); run_vs=$((run_vs + n * dur))
    el=$(( $(now) - T0 ))
    eta=$(( run_vs > 0 ? el * (total_vs - done_vs) / run_vs : 0 ))
    log "$(basename "$ds"): $((n * dur)) vehicle-s in $(( $(now) - t1 )) s; $done_vs / $total_vs vehicle-s done, elapsed ${el} s, ETA ${eta} s"
done

wall=$(( $(now) - T0 ))
(cd "$OUT" && sha256sum procedural/*.trd real/*.trd 2>/dev/null > SHA256SUMS.tmp && mv SHA256SUMS.tmp SHA256SUMS)
train=() val=()
for s in $(seq 1 "$NTERRAINS"); do
    f=$OUT/procedural/proc_$(printf %02d "$s").trd
    if [ "$s" -le "$NTRAIN" ]; then train+=("$f"); else val+=("$f"); fi
done
{
    echo "# datasets made by scripts/gen_data.sh ($(git rev-parse --short HEAD 2>/dev/null || echo unknown)), $(date -u +%Y-%m-%dT%H:%MZ)"
    echo "# DURATION=$DURATION REAL_DURATION=$REAL_DURATION NTERRAINS=$NTERRAINS, $(nproc) cores"
    echo "# this run: ${wall} s wall for ${run_vs} of ${total_vs} vehicle-s"
    echo "## training (seeds 1-$NTRAIN)"; $T dataset mix "${train[@]}" | tail -2
    echo "## validation (seeds $((NTRAIN + 1))-$NTERRAINS)"; [ ${#val[@]} -gt 0 ] && $T dataset mix "${val[@]}" | tail -2
    if ls "$OUT"/real/*.trd >/dev/null 2>&1; then echo "## generalization (real)"; $T dataset mix "$OUT"/real/*.trd | tail -2; fi
} > "$OUT/SUMMARY.txt"
cat "$OUT/SUMMARY.txt" >&2
log "all datasets done in $OUT (${wall} s wall this run, $(awk -v w="$wall" -v c="$(nproc)" 'BEGIN{printf "%.2f", w*c/3600}') core-hours)"
