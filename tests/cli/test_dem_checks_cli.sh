#!/usr/bin/env bash
# The DEM checks of issues 23 and 24 (lib/dem.c trav_dem_*, docs/inputs.md):
# band length units (converted with a warning, or warned about when unknown),
# projected CRSs that do not keep ground distances (Web Mercator: refused far
# from the equator, warned near it), and the slope plausibility check (heights
# in cm refused, in ft warned about), for trav sweep and trav sim; the slope
# line of trav terrain info.
set -uo pipefail
cd "$(dirname "$0")/../.."
. tests/cli/lib.sh
W=tests/data/cnn/golden.trvw
ok() { echo "ok   $*"; }
bad() { echo "FAIL $*"; fail=1; }
err_has() { has -- "$1" "$tmp/err" && ok "message mentions '$1'" || bad "message lacks '$1': $(cat "$tmp/err")"; }
err_lacks() { has -- "$1" "$tmp/err" && bad "unexpected '$1': $(cat "$tmp/err")" || ok "no '$1'"; }
sweep() { "$T" sweep --weights "$W" --spacing 1 --headings 2 -q "$@"; }
python3 - "$tmp" "$PWD" <<'PY'
import math, sys
sys.path.insert(0, "tests/cli")
from mkdem import dem
d, root = sys.argv[1], sys.argv[2]
N = 121
smooth = lambda i, j, b=0: 100.0 + 0.4 * math.sin(i * 0.05) + 0.3 * math.cos(j * 0.04)
for name, unit, k in (("metre", "metre", 1), ("meters", "Meters", 1), ("masl", "m a.s.l.", 1),
                      ("cm", "cm", 100), ("centimetre", "centimetre", 100), ("mm", "mm", 1000),
                      ("dm", "dm", 10), ("ftus", "ftUS", 1 / 0.3048006096),
                      ("ussurvey", "US survey foot", 1 / 0.3048006096), ("feet", "feet", 1 / 0.3048),
                      ("degc", "degC", 1)):
    dem("%s/u_%s.vrt" % (d, name), N, N, 0.1, lambda i, j, b: smooth(i, j) * k, unit=unit)
# Web Mercator: the same 12 m patch at 60 N (scale factor 2) and at 2 N (1.0006 east,
# 1.0073 north: the sphere on the ellipsoid)
R = 6378137.0
ymerc = lambda lat: R * math.log(math.tan(math.pi / 4 + math.radians(lat) / 2))
dem(d + "/merc60.vrt", N, N, 0.1, smooth, srs="EPSG:3857", x0=1669792.0, ytop=ymerc(60.0))
dem(d + "/merc2.vrt", N, N, 0.1, smooth, srs="EPSG:3857", x0=1669792.0, ytop=ymerc(2.0))
dem(d + "/utm.vrt", N, N, 0.1, smooth, srs="EPSG:32633", x0=500000.0, ytop=6650000.0)
# a real scanned DEM with its heights in cm and in ft, without a unit tag
def scaled(name, src, ratio, offset=0.0):
    with open("%s/%s" % (d, name), "w") as f:
        f.write('<VRTDataset rasterXSize="200" rasterYSize="200"><SRS>EPSG:32605</SRS>'
                '<GeoTransform>0, 0.25, 0, 200000, 0, -0.25</GeoTransform>'
                '<VRTRasterBand dataType="Float32" band="1"><ComplexSource>'
                '<SourceFilename relativeToVRT="0">%s/tests/data/real/%s</SourceFilename>'
                '<SourceBand>1</SourceBand><ScaleOffset>%r</ScaleOffset><ScaleRatio>%r</ScaleRatio>'
                '</ComplexSource></VRTRasterBand></VRTDataset>\n' % (root, src, offset, ratio))
# (less 1300 m: the cm within the plausible range, a low-lying DEM)
scaled("w05_cm.vrt", "hawaii_w05.tif", 100.0, -130000.0)
scaled("w01_ft.vrt", "hawaii_w01.tif", 1 / 0.3048)
scaled("w01_m.vrt", "hawaii_w01.tif", 1.0)
PY

# --- band units --------------------------------------------------------------
for u in metre meters masl; do
    check "unit '$u': metres" 0 sweep --terrain "$tmp/u_$u.vrt" -o "$tmp/m_$u.tif"
    err_lacks "converted"
done
for u in cm centimetre mm dm ftus ussurvey feet; do
    check "unit '$u': converted" 0 sweep --terrain "$tmp/u_$u.vrt" -o "$tmp/m_$u.tif"
    err_has "converted to metres"
done
check "unit 'ftUS'" 0 sweep --terrain "$tmp/u_ftus.vrt" -o "$tmp/m_ftus.tif"
err_has "band 1 holds heights in US survey ft (unit 'ftUS'): converted to metres (x 0.3048006096)"
check "unit 'cm'" 0 sweep --terrain "$tmp/u_cm.vrt" -o "$tmp/m_cm.tif"
err_has "band 1 holds heights in cm (unit 'cm'): converted to metres (x 0.01)"
# converted heights are the metres: the maps equal the metre DEM's
"$T" sweep --weights "$W" --spacing 1 --headings 2 -q --dump-raw "$tmp/a.raw" --terrain "$tmp/u_metre.vrt" -o "$tmp/a.tif"
"$T" sweep --weights "$W" --spacing 1 --headings 2 -q --dump-raw "$tmp/b.raw" --terrain "$tmp/u_dm.vrt" -o "$tmp/b.tif" 2>/dev/null
python3 - "$tmp/a.raw" "$tmp/b.raw" <<'PY' && ok "maps of the dm DEM == maps of the metre DEM (to 1e-4)" || bad "dm maps differ"
import struct, sys
a, b = (open(p, "rb").read() for p in sys.argv[1:])
n = len(a) // 4
fa, fb = struct.unpack("<%df" % n, a), struct.unpack("<%df" % n, b)
sys.exit(0 if len(a) == len(b) and max(abs(x - y) for x, y in zip(fa, fb) if x == x) < 1e-4 else 1)
PY
check "unit 'degC': warned, taken as metres" 0 sweep --terrain "$tmp/u_degc.vrt" -o "$tmp/m_degc.tif"
err_has "has the unit 'degC', which is no length unit trav knows"

# --- projections ---------------------------------------------------------------
check "EPSG:3857 at 60 N refused" 1 sweep --terrain "$tmp/merc60.vrt" -o "$tmp/x.tif"
err_has "does not keep ground distances at the terrain"
err_has "scale factor at the DEM's centre (longitude 15.000"
err_has "is 1.995"
err_has "gdalwarp -t_srs EPSG:32633"
err_has "UTM zone 33N"
check "EPSG:3857 at 2 N: warned" 0 sweep --terrain "$tmp/merc2.vrt" -o "$tmp/m_merc2.tif"
err_has "distorts ground distances at the terrain by 0.7"
check "UTM: no word" 0 sweep --terrain "$tmp/utm.vrt" -o "$tmp/m_utm.tif"
err_lacks "distort"
if feature bullet; then
    check "sim truth refuses EPSG:3857 at 60 N" 1 "$T" sim truth -t "$tmp/merc60.vrt" --spacing 4 -q -o "$tmp/x.tif"
    err_has "does not keep ground distances"
fi

# --- slopes: heights in cm or ft ----------------------------------------------
check "a real DEM in cm (no unit) refused" 1 sweep --terrain "$tmp/w05_cm.vrt" -o "$tmp/x.tif"
err_has "half of the DEM's cells are steeper than 87"
err_has "heights in cm or ft?"
check "the same DEM in ft (no unit): warned" 0 sweep --terrain "$tmp/w01_ft.vrt" -o "$tmp/m_ft.tif"
err_has "heights in ft?"
check "the same DEM in metres: no word" 0 sweep --terrain "$tmp/w01_m.vrt" -o "$tmp/m_m.tif"
err_lacks "steeper than"
check "tiled: refused the same" 1 sweep --terrain "$tmp/w05_cm.vrt" --tile-size 16 -o "$tmp/x.tif"
err_has "heights in cm or ft?"
if feature bullet; then
    check "sim truth refuses the cm DEM" 1 "$T" sim truth -t "$tmp/w05_cm.vrt" --spacing 8 -q -o "$tmp/x.tif"
    err_has "heights in cm or ft?"
fi
check "terrain info: the slope check line" 0 "$T" terrain info "$tmp/w05_cm.vrt"
has "slope_check: median 8[0-9].* refused by sweep and sim" "$tmp/out" && ok "info shows the refusal" ||
    bad "info: $(cat "$tmp/out")"
check "terrain info of the metre DEM" 0 "$T" terrain info tests/data/real/hawaii_w05.tif
has "slope_check: median 12.* ok" "$tmp/out" && ok "info: ok" || bad "info: $(cat "$tmp/out")"
ls "$tmp"/x.* >/dev/null 2>&1 && bad "refused inputs left outputs: $(ls "$tmp"/x.*)" || ok "refused inputs leave no output"
if [ "$fail" != 0 ]; then echo "test_dem_checks_cli: failures"; exit 1; fi
echo "test_dem_checks_cli: all ok"
