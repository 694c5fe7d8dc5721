#!/usr/bin/env bash
# trav plan --points / --gpx / --dem (issue 23, field-ready routes): the
# route's vertices as a CSV or GeoPackage point layer with the maps' values and
# the DEM's heights, a GPX track in WGS 84, the snapping of start and goal
# reported, and the outputs checked before the planning.
set -uo pipefail
cd "$(dirname "$0")/../.."
. tests/cli/lib.sh
W=tests/data/cnn/golden.trvw
DEM=tests/data/real/hawaii_w05.tif
"$T" sweep --terrain "$DEM" --weights "$W" --spacing 2 -q -o "$tmp/maps.tif" 2>/dev/null || { echo "FAIL sweep"; exit 1; }
P=(plan --maps "$tmp/maps.tif" --from 202312.3,2184602.2 --to 202348,2184638)

check "plan with every layer" 0 "$T" "${P[@]}" --points "$tmp/p.csv" --gpx "$tmp/r.gpx" --dem "$DEM" -o "$tmp/r.geojson"
has "start (202312.300, 2184602.200) snapped to the sweep point" "$tmp/err" && echo "ok   the start's snapping is reported" \
    || { echo "FAIL no snapping line: $(cat "$tmp/err")"; fail=1; }
check "a GeoPackage point layer" 0 "$T" "${P[@]}" --points "$tmp/p.gpkg" -o "$tmp/r2.geojson"
python3 - "$tmp" <<'PY' && echo "ok   the layers hold the route's vertices, values and heights" || { echo "FAIL layer contents"; fail=1; }
import csv, json, math, sqlite3, sys, xml.etree.ElementTree as ET
d = sys.argv[1]
f = json.load(open(d + "/r.geojson"))["features"][0]
xy, props = f["geometry"]["coordinates"], f["properties"]
rows = list(csv.DictReader(open(d + "/p.csv")))
assert len(rows) == len(xy) >= 2
for r, (x, y), L in zip(rows, xy, props["L"]):
    assert abs(float(r["x"]) - x) < 1e-3 and abs(float(r["y"]) - y) < 1e-3
    assert abs(float(r["L"]) - L) < 1e-5
    assert 1300 < float(r["z_m"]) < 1320            # the patch's heights (1304-1316 m)
s = [float(r["s_m"]) for r in rows]
assert s[0] == 0 and all(b > a for a, b in zip(s, s[1:])) and abs(s[-1] - props["length_m"]) < 0.01
db = sqlite3.connect(d + "/p.gpkg")
assert db.execute("select count(*) from route_points").fetchone()[0] == len(xy)
assert db.execute("select srs_id from gpkg_geometry_columns where table_name = 'route_points'").fetchone()[0] == 32605
g = ET.parse(d + "/r.gpx").getroot()
ns = {"g": "http://www.topografix.com/GPX/1/1"}
pts = g.findall(".//g:trkpt", ns)
assert len(pts) == len(xy)
for p, r in zip(pts, rows):
    lat, lon = float(p.get("lat")), float(p.get("lon"))
    assert 19.7 < lat < 19.8 and -155.9 < lon < -155.8          # Hawaii, UTM 5N
    assert abs(float(p.find("g:ele", ns).text) - float(r["z_m"])) < 1e-3
PY
# without --dem the heights are empty, not made up
check "points without a DEM" 0 "$T" "${P[@]}" --points "$tmp/nz.csv" -o "$tmp/r3.geojson"
awk -F, 'NR > 1 && $5 != "" { bad = 1 } END { exit bad }' "$tmp/nz.csv" && echo "ok   z_m empty without --dem" \
    || { echo "FAIL z_m without a DEM"; fail=1; }
# refusals: before any planning, leaving nothing
check "--points of another format" 2 "$T" "${P[@]}" --points "$tmp/x.txt" -o "$tmp/x.geojson"
check "--dem alone" 2 "$T" "${P[@]}" --dem "$DEM" -o "$tmp/x.geojson"
check "--points in a missing directory" 1 "$T" "${P[@]}" --points "$tmp/no/dir/x.csv" -o "$tmp/x.geojson"
check "-o in a missing directory" 1 "$T" "${P[@]}" -o "$tmp/no/dir/x.geojson"
"$T" terrain synthetic hill --size 20 --cell 0.1 -o "$tmp/h.tif" >/dev/null 2>&1
check "--dem of another area" 1 "$T" "${P[@]}" --points "$tmp/x.csv" --dem "$tmp/h.tif" -o "$tmp/x.geojson"
has "no point of the route lies on it" "$tmp/err" && echo "ok   says so" || { echo "FAIL $(cat "$tmp/err")"; fail=1; }
"$T" sweep --terrain "$tmp/h.tif" --weights "$W" --spacing 1 -q -o "$tmp/nocrs.tif" 2>/dev/null
check "--gpx of maps without a CRS" 1 "$T" plan --maps "$tmp/nocrs.tif" --from 7,7 --to 13,13 --gpx "$tmp/x.gpx" -o "$tmp/x.geojson"
has "GPX holds WGS 84" "$tmp/err" && echo "ok   says why" || { echo "FAIL $(cat "$tmp/err")"; fail=1; }
ls "$tmp" | has '^x\.\|\.tmp\.' && { echo "FAIL left behind: $(ls "$tmp" | grep '^x\.\|\.tmp\.')"; fail=1; }
[ "$fail" = 0 ] && echo "test_plan_layers_cli: all ok"
exit "$fail"
