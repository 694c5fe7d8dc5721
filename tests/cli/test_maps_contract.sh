#!/usr/bin/env bash
# The maps band contract (docs/maps.md): the output of every writer (trav
# sweep, trav sim truth, Python libtrav.sweep) is read by every reader (trav
# plan, trav compare, trav render map / panel / --cost), and the band
# descriptions of the C and the Python writers are the same strings.
set -uo pipefail
. "$(dirname "$0")/lib.sh"
W=tests/data/cnn/golden.trvw
$T terrain synthetic hill --size 30 --cell 0.2 -o "$tmp/hill.tif" >/dev/null 2>&1 || { echo "FAIL terrain"; exit 1; }
# writers: sweep (8 headings, 2 speeds, one of them 0.675 m/s, printed 0.68 or 0.67), truth
check "sweep writes" 0 $T sweep --terrain "$tmp/hill.tif" --weights $W --headings 8 --speed 0.675,1.3 \
    --spacing 3 --quiet -o "$tmp/sweep.tif"
sim=0
if feature bullet; then
    sim=1
    check "truth writes" 0 $T sim truth --terrain "$tmp/hill.tif" --heading 45 --speed 1.3 --spacing 3 -q \
        -o "$tmp/truth.tif"
else
    echo "skip: no simulator in this build (truth maps)"
fi
# readers of the sweep: plan at both speeds, render, compare with itself
check "plan reads the sweep (1.3 m/s)" 0 $T plan --maps "$tmp/sweep.tif" --speed 1.3 --from 9,9 --to 21,21 \
    -o "$tmp/p13.geojson"
check "plan reads the sweep (0.675 m/s, band printed to 2 decimals)" 0 $T plan --maps "$tmp/sweep.tif" \
    --speed 0.675 --from 9,9 --to 21,21 -o "$tmp/p0675.geojson"
check "render map reads a band by name" 0 $T render map "$tmp/sweep.tif" --band-name "L h=45deg v=1.30" \
    -o "$tmp/m.png"
check "render panel selects the L bands" 0 $T render panel "$tmp/sweep.tif" --select "L " -o "$tmp/panel.png"
check "render panel computes the cost" 0 $T render panel "$tmp/sweep.tif" --cost -o "$tmp/cost.png"
check "compare reads the sweep twice" 0 $T compare "$tmp/sweep.tif" "$tmp/sweep.tif"
if [ $sim = 1 ]; then
    check "compare pairs truth and sweep" 0 $T compare "$tmp/truth.tif" "$tmp/sweep.tif" --json
    python3 - "$tmp/out" <<'PY' && echo "ok   truth's 3 bands paired with the sweep's heading 45, 1.3 m/s" || fail=1
import json, sys
d = json.load(open(sys.argv[1]))
names = sorted(b["band"] for b in d["bands"])
assert names == ["A h=45deg v=1.30", "E h=45deg v=1.30", "L h=45deg v=1.30"], names
PY
    check "render map reads the truth" 0 $T render map "$tmp/truth.tif" --band 1 -o "$tmp/t.png"
    $T sweep --info "$tmp/truth.tif" >"$tmp/tinfo" 2>&1
    has "^  TRAV_SPACING_M=3$" "$tmp/tinfo" && has "^  TRAV_HEADINGS_DEG=45$" "$tmp/tinfo" \
        && has "^  TRAV_SPEEDS=1.3$" "$tmp/tinfo" && has "^  TRAV_PRODUCT=ground truth" "$tmp/tinfo" \
        && echo "ok   the truth map records its spacing, heading and speed" || { echo "FAIL truth metadata"; fail=1; }
fi
# Python's descriptions are the C writer's strings
if [ -x .venv/bin/python ]; then
    TRAV_LIBRARY=${TRAV_LIBRARY:-$PWD/${BUILD:-build}/libtrav.so} PYTHONPATH=python .venv/bin/python - "$tmp/sweep.tif" <<'PY' \
        && echo "ok   libtrav.band_description == trav sweep's descriptions" || fail=1
import math, os, subprocess, sys
from libtrav.sweep import band_description
info = subprocess.run([os.environ.get("TRAV", "./bin/trav"), "sweep", "--info", sys.argv[1]], capture_output=True, text=True).stdout
want = [band_description(m, math.radians(k * 45), v) for v in (0.675, 1.3) for k in range(8) for m in "LEA"]
missing = [d for d in want if d not in info]
assert not missing, missing[:3]
PY
fi
if [ $fail = 0 ]; then echo "test_maps_contract: all passed"; fi
exit $fail
