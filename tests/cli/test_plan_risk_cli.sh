#!/usr/bin/env bash
# trav plan --risk / --min-l / --speed auto: risk-aware planning on the ensemble's
# std bands, the L floor and its refusal (exit 3), the speed chosen per move and
# the GeoJSON's speed_mps; on maps made here with a known blocked passage, and
# on a real ensemble sweep of the shipped weights (trav sweep --uncertainty).
set -uo pipefail
. "$(dirname "$0")/lib.sh"
# Maps of 21 x 21 points at 1 m (point (i, j) at (i, 20 - j)), one speed: a
# corridor along y = 10 with good L (0.9) but a large std (0.3) between x = 3
# and 17, and a detour over y = 18 on ground a little worse (0.8) but certain
# (std 0.02); closed.vrt blocks the detour at (10, 18); nostd.vrt has no std;
# island.vrt has a point with data at (10, 0) that nothing connects to.
# A GDAL VRT over raw floats: the band descriptions are what the planner reads.
python3 - "$tmp" <<'PY' || { echo "FAIL making the maps"; exit 1; }
import struct, sys, math
def write_maps(path, bands, nx, ny, x0, y0, cell):
    """bands: list of (description, values[ny*nx]) -> raw + VRT (GDAL reads the descriptions)."""
    raw = path + ".raw"
    with open(raw, "wb") as f:
        for _, v in bands:
            f.write(struct.pack("<%df" % len(v), *v))
    gt = "%r, %r, 0, %r, 0, %r" % (x0 - cell / 2, cell, y0 + cell / 2, -cell)
    out = ['<VRTDataset rasterXSize="%d" rasterYSize="%d">' % (nx, ny), "  <GeoTransform>%s</GeoTransform>" % gt]
    for b, (d, _) in enumerate(bands):
        out.append('  <VRTRasterBand dataType="Float32" band="%d" subClass="VRTRawRasterBand">' % (b + 1))
        out.append("    <Description>%s</Description><NoDataValue>nan</NoDataValue>" % d)
        out.append('    <SourceFilename relativetoVRT="1">%s</SourceFilename>' % raw.split("/")[-1])
        out.append("    <ImageOffset>%d</ImageOffset><PixelOffset>4</PixelOffset><LineOffset>%d</LineOffset>"
                   "<ByteOrder>LSB</ByteOrder>" % (b * nx * ny * 4, nx * 4))
        out.append("  </VRTRasterBand>")
    out.append("</VRTDataset>")
    open(path, "w").write("\n".join(out) + "\n")

n = 21
nan = float("nan")
def corridor(closed, std, island=False):
    L, E, A, sL = ([nan] * n * n for _ in range(4))
    for j in range(n):
        for i in range(n):
            q = j * n + i
            cor = j == 10
            det = (j == 2 and 2 <= i <= 18) or (i in (2, 18) and 2 <= j <= 10) or (j == 10 and (i <= 2 or i >= 18))
            if closed and (i, j) == (10, 2):
                det = False
            if island and (i, j) == (10, 20):
                det = True
            if cor or det:
                L[q], E[q], A[q], sL[q] = 0.8, 0.2, 0.05, 0.02
            if cor and 2 < i < 18:
                L[q], sL[q] = 0.9, 0.3
    bands = []
    for k in range(8):
        bands += [("L h=%ddeg v=1.30" % (45 * k), L), ("E h=%ddeg v=1.30" % (45 * k), E),
                  ("A h=%ddeg v=1.30" % (45 * k), A)]
    if std:
        for k in range(8):
            bands += [("L_std h=%ddeg v=1.30" % (45 * k), sL),
                      ("E_std h=%ddeg v=1.30" % (45 * k), [0.02 if x == x else nan for x in E]),
                      ("A_std h=%ddeg v=1.30" % (45 * k), [0.0 if x == x else nan for x in A])]
    return bands
d = sys.argv[1]
write_maps(d + "/open.vrt", corridor(False, True), n, n, 0.0, 20.0, 1.0)
write_maps(d + "/closed.vrt", corridor(True, True), n, n, 0.0, 20.0, 1.0)
write_maps(d + "/nostd.vrt", corridor(False, False), n, n, 0.0, 20.0, 1.0)
write_maps(d + "/island.vrt", corridor(False, True, True), n, n, 0.0, 20.0, 1.0)  # + a point at (10, 0)
PY
P=(--from 0,10 --to 20,10)
maxy() { python3 -c "import json,sys; print(max(c[1] for c in json.load(open(sys.argv[1]))['features'][0]['geometry']['coordinates']))" "$1"; }
check "risk-neutral plan" 0 $T plan --maps "$tmp/open.vrt" "${P[@]}" -o "$tmp/n.geojson"
[ "$(maxy "$tmp/n.geojson")" = "10.0" ] && echo "ok   risk-neutral: through the corridor" || { echo "FAIL neutral route"; fail=1; }
check "--risk 2" 0 $T plan --maps "$tmp/open.vrt" "${P[@]}" --risk 2 -o "$tmp/r.geojson"
[ "$(maxy "$tmp/r.geojson")" = "18.0" ] && echo "ok   --risk 2: round the uncertain corridor" || { echo "FAIL risk route"; fail=1; }
grep -q "min L bound 0.760" "$tmp/err" && echo "ok   the lowest L bound is printed" || { echo "FAIL bound printed"; cat "$tmp/err"; fail=1; }
check "--risk 2 --min-l 0.7 (the detour passes)" 0 $T plan --maps "$tmp/open.vrt" "${P[@]}" --risk 2 --min-l 0.7 -o "$tmp/f.geojson"
python3 - "$tmp/f.geojson" <<'PY' && echo "ok   GeoJSON: risk_k, min_l, min_L_bound, L_bound per point" || { echo "FAIL risk properties"; fail=1; }
import json, sys
p = json.load(open(sys.argv[1]))["features"][0]["properties"]
assert p["risk_k"] == 2 and p["min_l"] == 0.7 and abs(p["min_L_bound"] - 0.76) < 1e-6, p
assert len(p["L_bound"]) == len(p["L"]) and min(p["L_bound"]) >= 0.7
assert all(abs(b - (l - 0.04)) < 1e-5 for b, l in zip(p["L_bound"], p["L"]))
PY
rm -f "$tmp/x.geojson"
check "refused: the corridor is the only way (exit 3)" 3 $T plan --maps "$tmp/closed.vrt" "${P[@]}" --risk 2 --min-l 0.5 -o "$tmp/x.geojson"
grep -q "refused: no route from (0.000, 10.000) to (20.000, 10.000) keeps its L bound (L - 2 sL) at or above the floor 0.5" "$tmp/err" \
    && grep -q "the best route without the floor has its lowest L bound (L - 2 sL), 0.300, at (3.000, 10.000) heading 0 deg at 1.30 m/s" "$tmp/err" \
    && grep -q "a floor of at most 0.299 lets it through" "$tmp/err" \
    && echo "ok   the refusal names the floor and what the best route needs, and where" || { echo "FAIL refusal message"; cat "$tmp/err"; fail=1; }
[ ! -e "$tmp/x.geojson" ] && echo "ok   a refusal writes no route" || { echo "FAIL output left"; fail=1; }
check "without the floor it goes" 0 $T plan --maps "$tmp/closed.vrt" "${P[@]}" --risk 2 -o "$tmp/c.geojson"
check "at the floor the route needs it goes" 0 $T plan --maps "$tmp/closed.vrt" "${P[@]}" --risk 2 --min-l 0.299 -o "$tmp/c.geojson"
check "--min-l without --risk: on L (refused at 0.85)" 3 $T plan --maps "$tmp/closed.vrt" "${P[@]}" --min-l 0.85 -o "$tmp/x.geojson"
grep -q "keeps its L at or above the floor 0.85" "$tmp/err" || { echo "FAIL L floor message"; cat "$tmp/err"; fail=1; }
check "--min-l without --risk: 0.8 passes" 0 $T plan --maps "$tmp/closed.vrt" "${P[@]}" --min-l 0.8 -o "$tmp/c.geojson"
check "--min-l refuses the heading-aware planner too" 3 $T plan --maps "$tmp/closed.vrt" "${P[@]}" --min-l 0.85 --turn-radius 2 -o "$tmp/x.geojson"
check "no route at all is a failure (1), not a refusal" 1 $T plan --maps "$tmp/island.vrt" --from 0,10 --to 10,0 --min-l 0.5 -o "$tmp/x.geojson"
grep -q "no path from (0.000, 10.000) to (10.000, 0.000), even without the L floor --min-l: the points with map data do not connect them" "$tmp/err" && echo "ok   the message says the floor is not the reason" || { echo "FAIL unreachable message"; cat "$tmp/err"; fail=1; }
check "--risk without std bands" 1 $T plan --maps "$tmp/nostd.vrt" "${P[@]}" --risk 2 -o "$tmp/x.geojson"
grep -q "no standard-deviation bands.*make them with trav sweep --uncertainty" "$tmp/err" \
    && echo "ok   the message names the fix" || { echo "FAIL no-std message"; cat "$tmp/err"; fail=1; }
check "--risk -1" 2 $T plan --maps "$tmp/open.vrt" "${P[@]}" --risk -1 -o "$tmp/x.geojson"
check "--min-l 1.5" 2 $T plan --maps "$tmp/open.vrt" "${P[@]}" --min-l 1.5 -o "$tmp/x.geojson"
check "--speed-change without --speed auto" 2 $T plan --maps "$tmp/open.vrt" "${P[@]}" --speed-change free -o "$tmp/x.geojson"
check "--speed-change bogus" 2 $T plan --maps "$tmp/open.vrt" "${P[@]}" --speed auto --speed-change sometimes -o "$tmp/x.geojson"
check "--help documents exit 3" 0 $T plan --help
grep -q "3 refused" "$tmp/out" && echo "ok   exit status 3 in --help" || { echo "FAIL help"; fail=1; }

# --- a real ensemble sweep at three speeds: risk and speed choice together ----------
$T terrain synthetic hill --size 40 --cell 0.2 -o "$tmp/h.tif" >/dev/null 2>&1 || { echo "FAIL terrain"; exit 1; }
$T sweep --terrain "$tmp/h.tif" --weights weights/trav-default.trvw --uncertainty --speed 0.5,1.3,2.0 \
    --spacing 2 -q -o "$tmp/u.tif" 2>/dev/null || { echo "FAIL sweep --uncertainty"; exit 1; }
Q=(--maps "$tmp/u.tif" --from 7,7 --to 33,21)
check "--speed auto --risk 2 (std bands of every speed)" 0 $T plan "${Q[@]}" --speed auto --risk 2 --cost weighted -o "$tmp/a.geojson"
python3 - "$tmp/a.geojson" <<'PY' && echo "ok   speed_mps: one planned speed per coordinate, of the maps' speeds" || { echo "FAIL speed_mps"; fail=1; }
import json, sys
d = json.load(open(sys.argv[1]))
f = d["features"][0]
c, p = f["geometry"]["coordinates"], f["properties"]
assert len(p["speed_mps"]) == len(c) and set(p["speed_mps"]) <= {0.5, 1.3, 2.0}, p["speed_mps"]
assert p["speed_mps"][-1] == p["speed_mps"][-2]          # the last repeats
assert p["speed_choice"] == "step" and p["risk_k"] == 2
assert d["properties"]["maps_speeds_mps"] == [0.5, 1.3, 2] and "maps_speed_mps" not in d["properties"]
PY
check "--speed-change fixed: one speed" 0 $T plan "${Q[@]}" --speed auto --speed-change fixed --cost weighted -o "$tmp/fx.geojson"
python3 -c "import json,sys; s=json.load(open(sys.argv[1]))['features'][0]['properties']['speed_mps']; assert len(set(s)) == 1, s" "$tmp/fx.geojson" \
    && echo "ok   fixed: the same speed along the route" || { echo "FAIL fixed"; fail=1; }
# the locomotion cost is the route's time (r / L~ = v_max x time per metre): with the
# speed chosen per move it is never slower than the fastest single-speed route
$T plan "${Q[@]}" --speed auto --speed-change free --cost locomotion -o "$tmp/tauto.geojson" 2>/dev/null || { echo "FAIL plan auto"; fail=1; }
for v in 0.5 1.3 2.0; do
    $T plan "${Q[@]}" --speed $v --cost locomotion -o "$tmp/t$v.geojson" 2>/dev/null || { echo "FAIL plan at $v"; fail=1; }
done
python3 - "$tmp" <<'PY' && echo "ok   speed auto: no slower than any one speed (locomotion cost)" || { echo "FAIL auto time"; fail=1; }
import json, sys
t = {v: json.load(open("%s/t%s.geojson" % (sys.argv[1], v)))["features"][0]["properties"]["time_s"]
     for v in ("auto", "0.5", "1.3", "2.0")}
assert t["auto"] <= min(t["0.5"], t["1.3"], t["2.0"]) * (1 + 1e-5), t
PY
check "--speed not in the maps" 1 $T plan "${Q[@]}" --speed 0.8 -o "$tmp/x.geojson"
grep -q "no maps at 0.80 m/s (the maps have 0.50, 1.30, 2.00 m/s)" "$tmp/err" \
    && echo "ok   the message lists the maps' speeds" || { echo "FAIL speed message"; cat "$tmp/err"; fail=1; }
check "one speed: a constant speed_mps" 0 $T plan "${Q[@]}" --speed 1.3 -o "$tmp/one.geojson"
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); s=d['features'][0]['properties']['speed_mps']; assert set(s) == {1.3} and d['properties']['maps_speed_mps'] == 1.3, s" "$tmp/one.geojson" \
    && echo "ok   one speed: speed_mps is the maps' speed" || { echo "FAIL one speed"; fail=1; }

if [ $fail = 0 ]; then echo "test_plan_risk_cli: all passed"; fi
exit $fail
