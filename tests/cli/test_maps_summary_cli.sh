#!/usr/bin/env bash
# trav maps summary (issue 23, "a GIS product"): one-band layers with units,
# provenance and a QGIS style each, computed as documented (docs/maps.md),
# checked against the sweep's own bands; and the band metadata every maps band
# carries (TRAV_MEASURE, TRAV_HEADING_DEG, TRAV_SPEED_MPS, TRAV_STATISTIC).
set -uo pipefail
cd "$(dirname "$0")/../.."
. tests/cli/lib.sh
W=tests/data/cnn/golden.trvw
PY=.venv/bin/python
"$T" terrain synthetic hill --size 30 --cell 0.1 -o "$tmp/t.tif" >/dev/null 2>&1
"$T" sweep --terrain "$tmp/t.tif" --weights "$W" --spacing 1 --speed 0.8,1.3 -q -o "$tmp/m.tif" 2>/dev/null \
    || { echo "FAIL sweep"; exit 1; }

check "summary" 0 "$T" maps summary "$tmp/m.tif" --speed 1.3 -o "$tmp/s"
for l in l_worst l_mean cost class energy accel; do
    [ -s "$tmp/s_$l.tif" ] && [ -s "$tmp/s_$l.qml" ] || { echo "FAIL no $l layer or style"; fail=1; }
done
ls "$tmp" | has '\.tmp\.' && { echo "FAIL temporaries left"; fail=1; }
check "a .tif prefix is the same prefix" 0 "$T" maps summary "$tmp/m.tif" -o "$tmp/u.tif"
[ -s "$tmp/u_class.tif" ] && echo "ok   u_class.tif" || { echo "FAIL -o u.tif"; fail=1; }

if "$PY" -c "import rasterio" 2>/dev/null; then
    "$PY" - "$tmp" <<'PY' && echo "ok   the layers are the documented functions of the sweep's bands" \
        || { echo "FAIL layer values"; fail=1; }
import sys, hashlib, xml.etree.ElementTree as ET
import numpy as np, rasterio
d = sys.argv[1]
with rasterio.open(d + "/m.tif") as m:
    desc, bands = m.descriptions, m.read()
    assert m.tags(1)["TRAV_MEASURE"] == "L" and m.tags(1)["TRAV_STATISTIC"] == "value"
    assert float(m.tags(1)["TRAV_HEADING_DEG"]) == 0 and float(m.tags(1)["TRAV_SPEED_MPS"]) == 0.8
sel = lambda q: np.stack([bands[k] for k, s in enumerate(desc) if s.startswith(q + " ") and s.endswith("v=1.30")])
L, E, A = sel("L"), sel("E"), sel("A")
assert L.shape[0] == 8
lay = {}
for n in ("l_worst", "l_mean", "cost", "class", "energy", "accel"):
    with rasterio.open(f"{d}/s_{n}.tif") as s:
        assert s.count == 1 and s.descriptions[0].endswith("v=1.30"), s.descriptions
        lay[n], tags, unit = s.read(1), s.tags(), s.units[0]
    assert tags["TRAV_SUMMARY_OF"] == d + "/m.tif"
    assert tags["TRAV_SUMMARY_OF_SHA256"] == hashlib.sha256(open(d + "/m.tif", "rb").read()).hexdigest()
    assert unit == {"energy": "kJ/m", "accel": "m/s2"}.get(n, None) or (unit in (None, "") and n not in ("energy", "accel"))
    ET.parse(f"{d}/s_{n}.qml")                       # a well-formed QGIS style
ok = np.isfinite(L).all(0) & np.isfinite(E).all(0) & np.isfinite(A).all(0)
none = ~(np.isfinite(L) & np.isfinite(E) & np.isfinite(A)).any(0)
assert ok.any() and none.any()
for n in lay:
    assert np.isnan(lay[n][none]).all()             # no heading with data: nodata
c = lambda x: np.clip(x, 0.1, 1)
close = lambda a, b: np.allclose(a[ok], b[ok], rtol=1e-5, atol=1e-6)
assert close(lay["l_worst"], L.min(0)) and close(lay["l_mean"], L.mean(0))
assert close(lay["cost"], (c(E) / c(L) + A).mean(0))
assert close(lay["energy"], 700 * E.mean(0)) and close(lay["accel"], 100 * A.max(0))
cls = np.where(L.min(0) >= 0.8, 1, np.where(L.max(0) < 0.3, 3, 2))
assert (lay["class"][ok] == cls[ok]).all()
root = ET.parse(d + "/s_class.qml").getroot()
assert [e.get("value") for e in root.iter("paletteEntry")] == ["1", "2", "3"]
PY
    # the class thresholds are options: with --good 0 every point with data is good
    check "--good 0 --impassable 0" 0 "$T" maps summary "$tmp/m.tif" --good 0 --impassable 0 -o "$tmp/g"
    "$PY" -c "
import rasterio, numpy as np, sys
a = rasterio.open('$tmp/g_class.tif').read(1)
sys.exit(0 if (a[np.isfinite(a)] == 1).all() else 1)" && echo "ok   thresholds honoured" || { echo "FAIL --good"; fail=1; }
else
    echo "skip layer values: no rasterio in $PY"
fi

check "a missing speed names the ones there" 1 "$T" maps summary "$tmp/m.tif" --speed 2 -o "$tmp/x"
has "the file has 0.80, 1.30 m/s" "$tmp/err" && echo "ok   and lists them" || { echo "FAIL $(cat "$tmp/err")"; fail=1; }
check "not a maps file" 1 "$T" maps summary "$tmp/t.tif" -o "$tmp/x"
has "trav sweep" "$tmp/err" && echo "ok   says what it wants" || { echo "FAIL $(cat "$tmp/err")"; fail=1; }
check "impassable above good" 2 "$T" maps summary "$tmp/m.tif" --good 0.3 --impassable 0.5 -o "$tmp/x"
check "a missing directory" 1 "$T" maps summary "$tmp/m.tif" -o "$tmp/no/dir/x"
check "a missing file" 1 "$T" maps summary "$tmp/none.tif" -o "$tmp/x"
check "no -o" 2 "$T" maps summary "$tmp/m.tif"
check "an unknown option" 2 "$T" maps summary "$tmp/m.tif" --bogus -o "$tmp/x"
ls "$tmp" | has '^x_' && { echo "FAIL a refused summary left files: $(ls "$tmp" | grep '^x_')"; fail=1; }
[ "$fail" = 0 ] && echo "test_maps_summary_cli: all ok"
exit "$fail"
