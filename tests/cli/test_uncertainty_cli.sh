#!/usr/bin/env bash
# trav sweep --uncertainty: an ensemble calibrated by python -m libtrav.ensemble,
# the *_std bands it writes (= the calibrated sample std of the members' own
# maps), the readers that skip them (plan, compare) or show them (render), and
# what is refused.
set -uo pipefail
. "$(dirname "$0")/lib.sh"
export PYTHONPATH=python TRAV_LIBRARY=${TRAV_LIBRARY:-$PWD/${BUILD:-build}/libtrav.so}
cp weights/trav-default.trvw "$tmp/main.trvw"
# the shipped weights may record their own ensemble: start from the network alone
.venv/bin/python -m libtrav.ensemble --weights "$tmp/main.trvw" --remove 2>/dev/null \
    || { echo "FAIL ensemble --remove"; exit 1; }
# the member: the golden test model with its heads' output biases moved, so that
# it disagrees with the shipped network on every measure (both predict E near 0
# on the flat proxy terrains, which would leave no spread to calibrate there)
.venv/bin/python - "$tmp/m2.trvw" <<'PY' || { echo "FAIL member"; exit 1; }
import sys
from libtrav import weights as W
meta, t = W.read_weights("tests/data/cnn/golden.trvw")
for h, d in (("L", -0.1), ("E", 0.3), ("A", 0.05)):  # clear of the [0, 1] clip
    t[f"{h}.out.bias"] = t[f"{h}.out.bias"] + d
W.write_weights(sys.argv[1], t, meta)
PY
$T terrain synthetic hill --size 30 --cell 0.2 -o "$tmp/h.tif" >/dev/null 2>&1 || { echo "FAIL terrain"; exit 1; }
check "no ensemble recorded: refused with the way out" 1 $T sweep --terrain "$tmp/h.tif" --weights "$tmp/main.trvw" \
    --uncertainty --spacing 2 -q -o "$tmp/x.tif"
grep -c "records no ensemble" "$tmp/err" >/dev/null || { echo "FAIL message"; cat "$tmp/err"; fail=1; }
[ ! -e "$tmp/x.tif" ] || { echo "FAIL output left"; fail=1; }
# calibrate on small proxy datasets (no PyTorch needed)
.venv/bin/python - "$tmp" <<'PY' || { echo "FAIL proxy datasets"; exit 1; }
import sys
from libtrav import train as T
T.make_proxy(sys.argv[1], n_terrains=2, records=300, size_m=24.0, cell_m=0.2, seed=4)
PY
# the member is the golden test model (no sim.fingerprint) beside the shipped network (this
# simulator's): refused as a mix of simulators unless allowed, which this mechanics test does
check "mixed simulators refused" 2 .venv/bin/python -m libtrav.ensemble --weights "$tmp/main.trvw" --members "$tmp/m2.trvw" \
    --data "$tmp"/*.trd --dry-run
check "calibrate" 0 .venv/bin/python -m libtrav.ensemble --allow-mixed-fingerprints --weights "$tmp/main.trvw" --members "$tmp/m2.trvw" \
    --data "$tmp"/*.trd
check "sweep --uncertainty" 0 $T sweep --terrain "$tmp/h.tif" --weights "$tmp/main.trvw" --uncertainty \
    --headings 8 --speed 0.8,1.3 --spacing 2 -q -o "$tmp/u.tif"
check "the members' own maps" 0 $T sweep --terrain "$tmp/h.tif" --weights "$tmp/main.trvw" --headings 8 \
    --speed 0.8,1.3 --spacing 2 -q -o "$tmp/a.tif"
check "and the other network's" 0 $T sweep --terrain "$tmp/h.tif" --weights "$tmp/m2.trvw" --headings 8 --speed 0.8,1.3 --spacing 2 \
    -q -o "$tmp/b.tif"
.venv/bin/python - "$tmp" <<'PY' && echo "ok   *_std = calibrated |a - b| / sqrt 2; the maps are the main network's" || fail=1
import sys, numpy as np
sys.path.insert(0, "scripts/report")
from common import read_maps
from libtrav import weights as W
d = sys.argv[1]
u, du, _, _ = read_maps(d + "/u.tif")
a, da, _, _ = read_maps(d + "/a.tif")
b, _, _, _ = read_maps(d + "/b.tif")
n = a.shape[0]
assert u.shape[0] == 2 * n and du[:n] == da, (u.shape, du[:3])
assert all(x.replace("_std", "") == y for x, y in zip(du[n:], da)) and du[n].startswith("L_std ")
meta, _ = W.read_weights(d + "/main.trvw")
sc = np.array([meta["ensemble.std_scale_" + m] for m in "LEA"])
ok = np.isfinite(a)
assert np.array_equal(np.isfinite(u[:n]), ok) and np.array_equal(np.isfinite(u[n:]), ok)
assert np.array_equal(u[:n][ok], a[ok])
want = np.minimum(np.abs(a - b) / np.sqrt(2) * sc[np.arange(n) % 3][:, None, None], 0.5)
assert np.allclose(u[n:][ok], want[ok], atol=1e-5), np.abs(u[n:][ok] - want[ok]).max()
PY
$T sweep --info "$tmp/u.tif" >"$tmp/info"
grep -c "TRAV_ENSEMBLE=main.trvw,m2.trvw" "$tmp/info" >/dev/null && grep -c "TRAV_UNCERTAINTY=.*calibration scale" "$tmp/info" >/dev/null \
    && echo "ok   the maps record the ensemble and its calibration" || { echo "FAIL provenance"; fail=1; }
check "plan skips the std bands" 0 $T plan --maps "$tmp/u.tif" --speed 1.3 --from 8,8 --to 22,22 -o "$tmp/p.geojson"
check "compare skips them" 0 $T compare "$tmp/u.tif" "$tmp/a.tif"
grep -c "_std" "$tmp/out" >/dev/null && { echo "FAIL compare paired a std band"; fail=1; }
check "render panel shows them" 0 $T render panel "$tmp/u.tif" --select "L_std " -o "$tmp/std.png"
rm -f "$tmp/x.tif"
check "tiled sweeps refused" 1 $T sweep --terrain "$tmp/h.tif" --weights "$tmp/main.trvw" --uncertainty \
    --spacing 1 --tile-size 16 -q -o "$tmp/x.tif"
grep -c "in one piece" "$tmp/err" >/dev/null || { echo "FAIL tiled message"; cat "$tmp/err"; fail=1; }
rm -f "$tmp/x.tif"
check "a missing member" 1 $T sweep --terrain "$tmp/h.tif" --weights "$tmp/main.trvw" --ensemble "$tmp/none.trvw" \
    --spacing 2 -q -o "$tmp/x.tif"
[ ! -e "$tmp/x.tif" ] || { echo "FAIL output left"; fail=1; }
if [ $fail = 0 ]; then echo "test_uncertainty_cli: all passed"; fi
exit $fail
