#!/usr/bin/env bash
# trav plan: paths on sweep maps (GeoJSON, Table 3 comparison, A*, turning
# radius) and its failures.
set -uo pipefail
. "$(dirname "$0")/lib.sh"
W=tests/data/cnn/golden.trvw
$T terrain synthetic hill --size 40 --cell 0.2 -o "$tmp/t.tif" >/dev/null 2>&1 || { echo "FAIL terrain"; exit 1; }
$T sweep --terrain "$tmp/t.tif" --weights "$W" --spacing 1 --quiet -o "$tmp/maps.tif" 2>/dev/null \
    || { echo "FAIL sweep"; exit 1; }
check "plan paper cost" 0 $T plan --maps "$tmp/maps.tif" --from 7,7 --to 33,33 -o "$tmp/p.geojson"
python3 - "$tmp/p.geojson" <<'PY' && echo "ok   GeoJSON LineString with per-step properties" || { echo "FAIL geojson"; exit 1; }
import json, sys
d = json.load(open(sys.argv[1]))
f = d["features"][0]
assert f["geometry"]["type"] == "LineString"
c = f["geometry"]["coordinates"]
n = len(c)
assert n >= 27, n                       # at least the diagonal's 27 points
assert abs(c[0][0] - 7) <= 0.5 and abs(c[0][1] - 7) <= 0.5 and abs(c[-1][0] - 33) <= 0.5 and abs(c[-1][1] - 33) <= 0.5
p = f["properties"]
for k in ("L", "E", "A", "step_cost", "cum_cost", "heading_deg"):
    assert len(p[k]) == n, k
assert p["cost_kind"] == "paper" and abs(p["cum_cost"][-1] - p["total_cost"]) < 1e-3 * p["total_cost"]
assert all(0 <= v <= 1 for v in p["L"])
# the route energy: the maps' part plus the turns' (31 kJ per radian of heading change)
assert p["heading_change_rad"] >= 0 and abs(p["energy_turns_J"] - 31e3 * p["heading_change_rad"]) < 1e-3 * (1 + p["energy_turns_J"])
assert p["energy_J"] >= p["energy_turns_J"]
PY
[ -z "$(ls "$tmp" | grep '\.tmp')" ] && echo "ok   no temporary files left" || { echo "FAIL temp left"; fail=1; }
check "compare prints Table 3" 0 $T plan --maps "$tmp/maps.tif" --from 7,7 --to 33,33 --compare -o "$tmp/c.geojson"
grep -q "energy c.f. c_loc" "$tmp/out" && grep -q "time c.f. c_loc" "$tmp/out" && echo "ok   table rows" \
    || { echo "FAIL table"; cat "$tmp/out"; fail=1; }
python3 -c "import json,sys; d=json.load(open('$tmp/c.geojson')); assert len(d['features'])==2; assert d['features'][1]['properties']['cost_kind']=='locomotion'" \
    && echo "ok   both paths in the file" || { echo "FAIL two features"; fail=1; }
check "A*" 0 $T plan --maps "$tmp/maps.tif" --from 7,7 --to 33,33 --astar -o "$tmp/a.geojson"
python3 - "$tmp/p.geojson" "$tmp/a.geojson" <<'PY' && echo "ok   A* cost equals Dijkstra cost" || { echo "FAIL A* cost"; fail=1; }
import json, sys
d, a = (json.load(open(f))["features"][0]["properties"] for f in sys.argv[1:3])
assert abs(d["total_cost"] - a["total_cost"]) <= 1e-6 * d["total_cost"], (d["total_cost"], a["total_cost"])
assert a["expanded"] <= d["expanded"]
PY
check "heading-aware" 0 $T plan --maps "$tmp/maps.tif" --from 7,7 --to 33,7 --turn-radius 5 -o "$tmp/h.geojson"
check "heading-aware from the vehicle file" 0 $T plan --maps "$tmp/maps.tif" --from 7,7 --to 33,7 --vehicle vehicles/forwarder.ini -o "$tmp/hv.geojson"
grep -q "6.73 m" "$tmp/err" && echo "ok   turning radius from the vehicle" || { echo "FAIL radius"; fail=1; }
check "bad vehicle file" 1 $T plan --maps "$tmp/maps.tif" --from 7,7 --to 33,7 --vehicle "$tmp/none.ini" -o "$tmp/x.geojson"
check "weighted cost" 0 $T plan --maps "$tmp/maps.tif" --from 7,7 --to 33,7 --cost weighted --w-time 1 --w-energy 0 --w-wear 5 -o "$tmp/w.geojson"
check "start outside the maps" 1 $T plan --maps "$tmp/maps.tif" --from -50,7 --to 33,33 -o "$tmp/x.geojson"
grep -q "start" "$tmp/err" || { echo "FAIL message"; fail=1; }
check "start on nodata (edge)" 1 $T plan --maps "$tmp/maps.tif" --from 0.5,0.5 --to 33,33 -o "$tmp/x.geojson"
grep -q "without map data" "$tmp/err" || { echo "FAIL nodata message"; cat "$tmp/err"; fail=1; }
check "not a sweep" 1 $T plan --maps "$tmp/t.tif" --from 7,7 --to 33,33 -o "$tmp/x.geojson"
grep -q "trav sweep" "$tmp/err" || { echo "FAIL not-a-sweep message"; fail=1; }
check "missing maps" 1 $T plan --maps "$tmp/none.tif" --from 7,7 --to 33,33 -o "$tmp/x.geojson"
check "unknown cost" 2 $T plan --maps "$tmp/maps.tif" --from 7,7 --to 33,33 --cost fastest -o "$tmp/x.geojson"
check "missing --to" 2 $T plan --maps "$tmp/maps.tif" --from 7,7 -o "$tmp/x.geojson"
check "bad --from" 2 $T plan --maps "$tmp/maps.tif" --from 7 --to 33,33 -o "$tmp/x.geojson"
check "NaN --w-time" 2 $T plan --maps "$tmp/maps.tif" --from 7,7 --to 33,33 --cost weighted --w-time nan -o "$tmp/x.geojson"
check "turning energy 0: the maps' energy alone" 0 $T plan --maps "$tmp/maps.tif" --from 7,7 --to 33,33 --turn-energy 0 -o "$tmp/t0.geojson"
python3 -c 'import json,sys; a,b=(json.load(open(f))["features"][0]["properties"] for f in sys.argv[1:]); assert b["energy_turns_J"] == 0 and abs(a["energy_J"] - a["energy_turns_J"] - b["energy_J"]) < 1e-3 * a["energy_J"], (a["energy_J"], b["energy_J"])' \
    "$tmp/p.geojson" "$tmp/t0.geojson" && echo "ok   --turn-energy 0" || { echo "FAIL --turn-energy 0"; fail=1; }
check "negative turning energy" 2 $T plan --maps "$tmp/maps.tif" --from 7,7 --to 33,33 --turn-energy -5 -o "$tmp/x.geojson"
check "unknown flag" 2 $T plan --maps "$tmp/maps.tif" --from 7,7 --to 33,33 --fast -o "$tmp/x.geojson"
check "unwritable output" 1 $T plan --maps "$tmp/maps.tif" --from 7,7 --to 33,33 -o /nonexistent/x.geojson
[ ! -e "$tmp/x.geojson" ] && echo "ok   failed runs leave no output" || { echo "FAIL output left"; fail=1; }
# --- messages a GIS user can act on: the maps' extent, the nearest point with data ----
check "start on nodata: the nearest point with data" 1 $T plan --maps "$tmp/maps.tif" --from 0.5,0.5 --to 33,33 -o "$tmp/x.geojson"
grep -q "start --from (0.500, 0.500) lies on a point without map data" "$tmp/err" \
    && grep -q "the nearest point with map data is (2.500, 5.500), 5.4 m away" "$tmp/err" \
    && grep -q "the maps cover \[0.000, 40.000\] x \[0.000, 40.000\] (pixel edges; CRS: none)" "$tmp/err" \
    && echo "ok   nodata start: nearest valid point and extent" || { echo "FAIL nodata message"; cat "$tmp/err"; fail=1; }
check "goal outside: extent and nearest point" 1 $T plan --maps "$tmp/maps.tif" --from 7,7 --to 20,100 -o "$tmp/x.geojson"
grep -q "goal --to (20.000, 100.000) is outside the maps: the maps cover \[0.000, 40.000\] x \[0.000, 40.000\]" "$tmp/err" \
    && grep -q "nearest point with map data is (19.500, 37.500), 62.5 m away" "$tmp/err" \
    && echo "ok   outside goal: extent and nearest valid point" || { echo "FAIL outside message"; cat "$tmp/err"; fail=1; }
# a DEM with a row of holes across: no way from south to north
python3 - "$tmp" <<'PY'
import math, sys
n = 201  # 40 m at 0.2 m
with open(sys.argv[1] + "/wall.asc", "w") as f:
    f.write("ncols %d\nnrows %d\nxllcorner 300000\nyllcorner 7000000\ncellsize 0.2\nNODATA_value -1\n" % (n, n))
    for j in range(n):
        f.write(" ".join("-1" if j == 100 else "%.4f" % (0.2 * math.sin(i * 0.1)) for i in range(n)) + "\n")
PY
$T sweep --terrain "$tmp/wall.asc" --weights "$W" --spacing 1 --nodata mask --quiet -o "$tmp/wall.tif" 2>/dev/null \
    || { echo "FAIL sweep wall"; fail=1; }
check "unreachable goal" 1 $T plan --maps "$tmp/wall.tif" --from 300020,7000010 --to 300020,7000030 -o "$tmp/x.geojson"
grep -q "no path from (300020.000, 7000010.000) to (300020.000, 7000030.000): the points with map data do not connect them" "$tmp/err" \
    && grep -q "the maps cover \[300001.000, 300040.000\] x \[7000001.000, 7000040.000\]" "$tmp/err" \
    && echo "ok   unreachable: coordinates in full and the extent" || { echo "FAIL unreachable message"; cat "$tmp/err"; fail=1; }
# --vehicle NAME: vehicles/NAME.ini in ./, next to the executable, in the share directory
check "--vehicle forwarder (a bare name)" 0 $T plan --maps "$tmp/maps.tif" --from 7,7 --to 33,7 --vehicle forwarder -o "$tmp/hn.geojson"
grep -q "6.73 m" "$tmp/err" && echo "ok   bare vehicle name found" || { echo "FAIL bare vehicle"; fail=1; }
R=$PWD
(cd "$tmp" && "$TA" plan --maps maps.tif --from 7,7 --to 33,7 --vehicle forwarder -o hn2.geojson) >"$tmp/out" 2>"$tmp/err" \
    && echo "ok   bare vehicle name from another directory" || { echo "FAIL vehicle from elsewhere"; cat "$tmp/err"; fail=1; }
check "--vehicle NAME not found" 1 $T plan --maps "$tmp/maps.tif" --from 7,7 --to 33,7 --vehicle harvester -o "$tmp/x.geojson"
grep -q "cannot find the vehicle description 'harvester'" "$tmp/err" && grep -q "./vehicles/harvester.ini" "$tmp/err" \
    && echo "ok   vehicle search listed" || { echo "FAIL vehicle search message"; cat "$tmp/err"; fail=1; }
[ ! -e "$tmp/x.geojson" ] && echo "ok   failed runs leave no output" || { echo "FAIL output left"; fail=1; }

# --- provenance and RFC 7946 --------------------------------------------------------
python3 - "$tmp/p.geojson" "$tmp/maps.tif" "$(sha256sum "$tmp/maps.tif" | cut -d' ' -f1)" "$($T version | sed -n 1p)" "$W" <<'PY' \
    && echo "ok   GeoJSON provenance: version, command, maps and their metadata" || { echo "FAIL provenance"; fail=1; }
import json, sys
d = json.load(open(sys.argv[1]))
p = d["properties"]
assert sys.argv[4].endswith("(libtrav %s)" % p["trav_version"]), (p["trav_version"], sys.argv[4])
assert p["command"].endswith("trav plan --maps %s --from 7,7 --to 33,33 -o %s" % (sys.argv[2], sys.argv[1])), p["command"]
assert p["maps"] == sys.argv[2] and p["maps_sha256"] == sys.argv[3] and p["maps_crs"] == "none"
assert p["cost"] == "paper" and p["maps_speed_mps"] == 1.3 and "maps' CRS" in p["coordinate_system"]
m = p["maps_provenance"]
assert m["TRAV_WEIGHTS"] == sys.argv[5] and len(m["TRAV_WEIGHTS_SHA256"]) == 64 and m["TRAV_SPEED_UNIT"] == "m/s"
assert m["TRAV_SPACING_M"] == "1" and m["TRAV_HEADINGS_DEG"] == "0,45,90,135,180,225,270,315"
assert "trav sweep --terrain" in m["TRAV_COMMAND"] and m["TRAV_VERSION"] == p["trav_version"]
assert "crs" not in d   # the maps have no CRS
PY
check "--rfc7946 refused without a CRS" 1 $T plan --maps "$tmp/maps.tif" --from 7,7 --to 33,33 --rfc7946 -o "$tmp/x.geojson"
grep -q "maps.tif has no CRS: --rfc7946 writes WGS 84 longitude, latitude" "$tmp/err" \
    && echo "ok   the message says why and what to do" || { echo "FAIL no-CRS message"; cat "$tmp/err"; fail=1; }
# maps in UTM zone 33N, far from the central meridian (15 E): x 300000, y 7000000 (63 N, 11 E)
python3 - "$tmp" <<'PY'
import math, sys
n = 201
with open(sys.argv[1] + "/utm.asc", "w") as f:
    f.write("ncols %d\nnrows %d\nxllcorner 300000\nyllcorner 7000000\ncellsize 0.2\n" % (n, n))
    for j in range(n):
        f.write(" ".join("%.4f" % (0.2 * math.sin(i * 0.1) + 0.1 * math.cos(j * 0.07)) for i in range(n)) + "\n")
open(sys.argv[1] + "/utm.prj", "w").write(
    'PROJCS["WGS 84 / UTM zone 33N",GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257223563]],'
    'PRIMEM["Greenwich",0],UNIT["degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],'
    'PARAMETER["latitude_of_origin",0],PARAMETER["central_meridian",15],PARAMETER["scale_factor",0.9996],'
    'PARAMETER["false_easting",500000],PARAMETER["false_northing",0],UNIT["metre",1]]')
PY
$T sweep --terrain "$tmp/utm.asc" --weights "$W" --spacing 1 --quiet -o "$tmp/utm.tif" 2>/dev/null || { echo "FAIL sweep utm"; fail=1; }
U=(--maps "$tmp/utm.tif" --from 300007,7000007 --to 300033,7000021 --compare)
check "plan on UTM maps (the maps' CRS)" 0 $T plan "${U[@]}" -o "$tmp/u.geojson"
check "plan --rfc7946" 0 $T plan "${U[@]}" --rfc7946 -o "$tmp/r.geojson"
python3 - "$tmp/u.geojson" "$tmp/r.geojson" <<'PY' && echo "ok   RFC 7946: lon/lat, 7 decimals, no crs; back in UTM within 1 cm of the maps' points" \
    || { echo "FAIL RFC 7946 output"; fail=1; }
import json, math, re, sys
u, r = (json.load(open(f)) for f in sys.argv[1:3])
text = open(sys.argv[2]).read()
assert u["crs"]["properties"]["name"] == "EPSG:32633"          # the default: the maps' CRS
assert "crs" not in r and "RFC 7946" in r["properties"]["coordinate_system"]
assert r["properties"]["maps_crs"].endswith("(EPSG:32633)")
def utm(lon, lat, lon0=15.0):   # WGS 84 -> UTM (Krueger series to n^4, sub-mm)
    a, f, k0 = 6378137.0, 1 / 298.257223563, 0.9996
    n = f / (2 - f)
    A = a / (1 + n) * (1 + n * n / 4 + n ** 4 / 64)
    al = [n / 2 - 2 * n * n / 3 + 5 * n ** 3 / 16 + 41 * n ** 4 / 180,
          13 * n * n / 48 - 3 * n ** 3 / 5 + 557 * n ** 4 / 1440,
          61 * n ** 3 / 240 - 103 * n ** 4 / 140, 49561 * n ** 4 / 161280]
    e = math.sqrt(f * (2 - f))
    phi, lam = math.radians(lat), math.radians(lon - lon0)
    t = math.sinh(math.atanh(math.sin(phi)) - e * math.atanh(e * math.sin(phi)))
    xi, eta = math.atan2(t, math.cos(lam)), math.atanh(math.sin(lam) / math.sqrt(1 + t * t))
    E = 500000 + k0 * A * (eta + sum(al[j] * math.cos(2 * (j + 1) * xi) * math.sinh(2 * (j + 1) * eta) for j in range(4)))
    N = k0 * A * (xi + sum(al[j] * math.sin(2 * (j + 1) * xi) * math.cosh(2 * (j + 1) * eta) for j in range(4)))
    return E, N
assert len(u["features"]) == len(r["features"]) == 2
for fu, fr in zip(u["features"], r["features"]):
    cu, cr = fu["geometry"]["coordinates"], fr["geometry"]["coordinates"]
    assert len(cu) == len(cr) > 10
    for (x, y), (lon, lat) in zip(cu, cr):
        assert 10.9 < lon < 11.2 and 63.0 < lat < 63.2, (lon, lat)   # WGS 84 lon, lat in this order
        E, N = utm(lon, lat)
        assert 300000 <= E <= 300040.2 and 7000000 <= N <= 7000040.2   # inside the maps
        assert math.hypot(E - x, N - y) < 0.01, (x, y, E, N)
    assert fu["properties"]["total_cost"] == fr["properties"]["total_cost"]
nums = re.findall(r"\[(-?\d+\.\d+), (-?\d+\.\d+)\]", text)
assert nums and all(len(a.split(".")[1]) == 7 and len(b.split(".")[1]) == 7 for a, b in nums)
PY

# issue 23 defect 5: trav render --path with an RFC 7946 (lon/lat) path draws it, reprojected to the
# maps' CRS, where the maps-CRS path is; a path that misses the map is refused, not silently dropped
R=(render map "$tmp/utm.tif" --band 1 --no-legend)
check "render the maps-CRS path" 0 $T "${R[@]}" --path "$tmp/u.geojson" -o "$tmp/pu.png"
check "render the RFC 7946 path" 0 $T "${R[@]}" --path "$tmp/r.geojson" -o "$tmp/pr.png"
check "render without a path" 0 $T "${R[@]}" -o "$tmp/p0.png"
# pixels differing by more than 40 levels: the path's own (no path against it), and the 1 cm of
# the lon/lat file's 7 decimals (its anti-aliased edge only)
n0=$(python3 tests/cli/pngdiff.py "$tmp/p0.png" "$tmp/pu.png" 40 | cut -d' ' -f1)
nr=$(python3 tests/cli/pngdiff.py "$tmp/pu.png" "$tmp/pr.png" 40 | cut -d' ' -f1)
[ "$n0" -gt 50 ] && [ "$nr" -le $((n0 / 50)) ] && echo "ok   the lon/lat path is drawn where the maps-CRS path is" \
    || { echo "FAIL RFC 7946 path: $nr pixels differ from the maps-CRS render ($n0 from no path)"; fail=1; }
printf '10,10\n20,20\n' > "$tmp/off.csv"
check "a path off the map is refused" 1 $T "${R[@]}" --path "$tmp/off.csv" -o "$tmp/x.png"
grep -q "lies entirely outside the map" "$tmp/err" && echo "ok   and says so" \
    || { echo "FAIL off-map message: $(cat "$tmp/err")"; fail=1; }
test -e "$tmp/x.png" && { echo "FAIL a refused render left $tmp/x.png"; fail=1; }

if [ $fail = 0 ]; then echo "test_plan_cli: all passed"; fi
exit $fail
