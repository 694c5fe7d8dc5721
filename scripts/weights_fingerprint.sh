#!/usr/bin/env bash
# The shipped weights against this simulator (docs/validation.md, Fingerprint).
#   scripts/weights_fingerprint.sh [WEIGHTS_DIR]     (default weights/)
# For every WEIGHTS_DIR/*.trvw: its sim.fingerprint (the simulator that made
# its training data) against `trav sim fingerprint`.  Prints one line a file
# and a closing "weights fingerprint:" line, and exits
#   0  every file is current, or their regeneration is recorded in
#      WEIGHTS_DIR/REGENERATING (fingerprint=<this simulator's>, why=...),
#   1  a file is stale and nothing records its regeneration,
#   2  no simulator in this build (WITH_BULLET=0): nothing compared.
set -uo pipefail
cd "$(dirname "$0")/.."
T=${TRAV:-./bin/trav}
DIR=${1:-weights}
if ! cur=$("$T" sim fingerprint 2>/dev/null | awk '{print $NF}'); then
    echo "weights fingerprint: skipped, this trav has no simulator (built WITH_BULLET=0)"
    exit 2
fi
case $cur in [0-9a-f]??????????????? ) ;; *)
    echo "weights fingerprint: skipped, no simulator fingerprint ('$cur')"; exit 2 ;; esac
rec=$DIR/REGENERATING
recorded=""
[ -f "$rec" ] && recorded=$(sed -n 's/^fingerprint=//p' "$rec" | head -1)
n=0; stale=0
for w in "$DIR"/*.trvw; do
    [ -f "$w" ] || continue
    n=$((n + 1))
    fp=$("$T" sweep --info --weights "$w" 2>/dev/null | sed -n 's/^  sim\.fingerprint = //p')
    if [ "$fp" = "$cur" ]; then
        echo "  $w: $fp, current"
    else
        echo "  $w: ${fp:-unknown (no sim.fingerprint)}, made with another simulator"
        stale=$((stale + 1))
    fi
done
if [ "$stale" = 0 ]; then
    echo "weights fingerprint: all $n shipped weights files current ($cur)"
    exit 0
fi
if [ -n "$recorded" ] && [ "$recorded" = "$cur" ]; then
    why=$(sed -n 's/^why=//p' "$rec" | head -1)
    echo "weights fingerprint: $stale of $n shipped weights files stale; REGENERATION UNDER WAY for simulator $cur ($rec: $why)"
    exit 0
fi
if [ -n "$recorded" ]; then
    echo "weights fingerprint: FAIL: $stale of $n shipped weights files were made with another simulator than this one ($cur), and $rec names $recorded, not this simulator: retrain (make dataset, make train) or update $rec (fingerprint=$cur, why=...)"
else
    echo "weights fingerprint: FAIL: $stale of $n shipped weights files were made with another simulator than this one ($cur): retrain them (make dataset, make train), or record that their regeneration is under way in $rec (lines fingerprint=$cur and why=...)"
fi
exit 1
