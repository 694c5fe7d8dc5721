#!/usr/bin/env bash
# Issue 23 defect 8: the commands that only show a DEM (trav terrain info,
# trav render hillshade, a --hillshade underlay) accept declared nodata: they
# count the holes, leave them out of the figures and draw them transparent;
# the commands that compute (sweep, sim) still refuse them (docs/inputs.md).
set -uo pipefail
cd "$(dirname "$0")/../.."
. tests/cli/lib.sh
python3 - "$tmp" <<'PY'
import sys
sys.path.insert(0, "tests/cli")
from mkdem import dem
d = sys.argv[1]
hole = lambda i, j: 5 <= j < 8 and 5 <= i < 9          # 12 cells
z = lambda i, j, b: -9999.0 if hole(i, j) else 100.0 + 0.1 * i + 0.05 * j
dem(d + "/holes.vrt", 50, 40, 1.0, z, nodata=-9999.0)
dem(d + "/whole.vrt", 50, 40, 1.0, lambda i, j, b: 100.0 + 0.1 * i + 0.05 * j, nodata=-9999.0)
dem(d + "/empty.vrt", 50, 40, 1.0, lambda i, j, b: -9999.0, nodata=-9999.0)
PY
W=tests/data/cnn/golden.trvw

check "terrain info accepts declared nodata" 0 "$T" terrain info "$tmp/holes.vrt"
has -x "nodata: 12 cells (0.60 %); left out.*" "$tmp/out" && echo "ok   the holes are counted" ||
    { echo "FAIL no nodata line: $(cat "$tmp/out")"; fail=1; }
has "^height_m: min 100.0000 " "$tmp/out" && echo "ok   the holes are not heights" ||
    { echo "FAIL -9999 counted as a height: $(grep height_m "$tmp/out")"; fail=1; }
has "^slope_deg: mean 6.38 max 6.38" "$tmp/out" && echo "ok   no slope across a hole" ||
    { echo "FAIL slopes include the holes: $(grep slope_deg "$tmp/out")"; fail=1; }
check "terrain info of a whole DEM" 0 "$T" terrain info "$tmp/whole.vrt"
has -x "nodata: 0 cells (0.00 %)" "$tmp/out" && echo "ok   no holes: 0" ||
    { echo "FAIL $(grep nodata "$tmp/out")"; fail=1; }
check "a DEM with no data at all is refused" 1 "$T" terrain info "$tmp/empty.vrt"
has "no data" "$tmp/err" && echo "ok   and says so" || { echo "FAIL $(cat "$tmp/err")"; fail=1; }

# PNG byte 25 is the colour type: 0 grey, 4 grey + alpha (the holes transparent)
ctype() { od -An -tu1 -j25 -N1 "$1" | tr -d ' '; }
check "hillshade of a DEM with holes" 0 "$T" render hillshade "$tmp/holes.vrt" -o "$tmp/h.png"
[ "$(ctype "$tmp/h.png")" = 4 ] && echo "ok   its holes are transparent" ||
    { echo "FAIL colour type $(ctype "$tmp/h.png"), wanted 4 (grey + alpha)"; fail=1; }
check "hillshade of a whole DEM" 0 "$T" render hillshade "$tmp/whole.vrt" -o "$tmp/w.png"
[ "$(ctype "$tmp/w.png")" = 0 ] && echo "ok   is opaque grey" ||
    { echo "FAIL colour type $(ctype "$tmp/w.png"), wanted 0"; fail=1; }
check "a hillshade underlay with holes" 0 "$T" render map "$tmp/whole.vrt" --hillshade "$tmp/holes.vrt" -o "$tmp/m.png"

check "sweep still refuses the holes" 1 "$T" sweep --terrain "$tmp/holes.vrt" --weights "$W" --spacing 4 --headings 2 -q -o "$tmp/x.tif"
has "nodata" "$tmp/err" && echo "ok   naming them" || { echo "FAIL $(cat "$tmp/err")"; fail=1; }
[ "$fail" = 0 ] && echo "test_nodata_view_cli: all ok"
exit "$fail"
