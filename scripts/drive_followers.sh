#!/usr/bin/env bash
# The route followers of `trav sim drive` on planned-like polylines
# (docs/driving.md, "The follower"): pure pursuit vs the adaptive follower,
# on flat and rough synthetic terrain; prints a markdown table of the largest
# distance off the line, the time and the stop.
#   scripts/drive_followers.sh [OUTDIR]      (TRAV=path/to/trav)
set -eu
T=${TRAV:-./bin/trav}
PY=${PYTHON:-python3}
D=${1:-$(mktemp -d)}
mkdir -p "$D"
$T terrain synthetic flat --size 60 --cell 0.1 -o "$D/flat.tif" >/dev/null 2>&1
$T terrain procedural --seed 7 --size 60 --cell 0.1 --difficulty 0.3 --only relief,rough,bumps \
    -o "$D/rough.tif" >/dev/null 2>&1
# lattice: 45-degree turns every 7-10 m; staircase: alternating 2 m east and
# 2.8 m north-east steps (a lattice path at 22 deg); corridor: a 3 m lane shift
# through a 45-degree jog, then a 90-degree corner made of two 45s 4.2 m apart
printf 'x,y\n8,8\n18,8\n25,15\n33,15\n40,22\n40,32\n47,39\n52,39\n' >"$D/lattice.csv"
{ echo "x,y"; x=8; y=10; echo "$x,$y"
  for i in $(seq 10); do x=$((x + 2)); echo "$x,$y"; x=$((x + 2)); y=$((y + 2)); echo "$x,$y"; done
  echo "$((x + 6)),$y"; } >"$D/staircase.csv"
printf 'x,y\n8,30\n22,30\n25,33\n38,33\n41,36\n41,52\n' >"$D/corridor.csv"

row() { # TERRAIN SPEED PATH
    local cells=""
    for m in "pursuit" "adaptive" "adaptive --lookahead-min 4"; do
        local tag=${m// /_}
        $T sim drive -t "$D/$1.tif" -p "$D/$3.csv" -v "$2" --hold 1 --ramp 2 --steer $m -q \
            -o "$D/$1_$2_$3_$tag.csv" --summary "$D/$1_$2_$3_$tag.json" 2>/dev/null
        cells+=$($PY -c 'import json,sys; s=json.load(open(sys.argv[1]))
print(" %.2f m, %.1f s%s |" % (s["offline_max_m"], s["time_s"], "" if s["reached"] else " (" + s["stop"] + ")"))' \
            "$D/$1_$2_$3_$tag.json")
    done
    echo "| $1 | $2 | $3 |$cells"
}
echo "| terrain | speed m/s | path | pursuit | adaptive | adaptive, --lookahead-min 4 |"
echo "|---|---|---|---|---|---|"
for tv in "flat 1.3" "flat 2.0" "rough 1.3"; do
    for p in lattice staircase corridor; do row $tv $p; done
done
