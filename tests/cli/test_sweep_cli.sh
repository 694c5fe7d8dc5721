#!/usr/bin/env bash
# CLI tests of `trav sweep`: a small map, band layout, nodata, bad input.
set -uo pipefail
cd "$(dirname "$0")/../.."
. tests/cli/lib.sh
W=tests/data/cnn/golden.trvw

check "help" 0 $T sweep --help
grep -q "usage: trav sweep" "$tmp/out" || { echo "FAIL help text"; fail=1; }
check "make terrain" 0 $T terrain synthetic hill --size 20 --cell 0.1 -o "$tmp/t.tif"
check "sweep" 0 $T sweep --terrain "$tmp/t.tif" --weights $W --spacing 0.5 --headings 4 \
    --speed 0.8,1.3 --threads 2 -o "$tmp/m.tif"
[ -s "$tmp/m.tif" ] || { echo "FAIL no output"; fail=1; }
grep -q "40 x 40 points x 4 headings x 2 speeds" "$tmp/err" || {
    echo "FAIL summary line"; cat "$tmp/err"; fail=1; }
# progress into a log (stderr not a terminal): lines with the rate and the time left, the last once
grep -Eq "^trav sweep: 100%, [0-9]+ points/s, ETA 0m00s$" "$tmp/err" && echo "ok   progress line in a log" || {
    echo "FAIL no progress line with rate and ETA"; cat "$tmp/err"; fail=1; }
[ "$(grep -c "^trav sweep: 100%" "$tmp/err")" = 1 ] || { echo "FAIL the last progress line twice"; fail=1; }
if command -v gdalinfo >/dev/null; then
    gdalinfo -stats "$tmp/m.tif" >"$tmp/info" 2>/dev/null
    nb=$(grep -c "^Band " "$tmp/info")
    [ "$nb" = 24 ] || { echo "FAIL band count $nb != 24"; fail=1; }
    grep -q "Description = L h=0deg v=0.80" "$tmp/info" &&
        grep -q "Description = A h=270deg v=1.30" "$tmp/info" &&
        grep -q "NoData Value=nan" "$tmp/info" || { echo "FAIL band descriptions / nodata"; fail=1; }
    grep -q "Size is 40, 40" "$tmp/info" || { echo "FAIL raster size"; fail=1; }
    echo "ok   gdalinfo checks"
fi
# Thread count does not change the maps.
check "sweep 1 thread" 0 $T sweep --terrain "$tmp/t.tif" --weights $W --spacing 0.5 --headings 4 \
    --speed 0.8,1.3 --threads 1 --quiet -o "$tmp/m1.tif"
if command -v gdalinfo >/dev/null; then
    gdalinfo -checksum "$tmp/m.tif" | grep Checksum >"$tmp/c2"
    gdalinfo -checksum "$tmp/m1.tif" | grep Checksum >"$tmp/c1"
    cmp -s "$tmp/c1" "$tmp/c2" && echo "ok   1 vs 2 threads identical" ||
        { echo "FAIL 1 vs 2 threads differ"; fail=1; }
fi
check "region" 0 $T sweep --terrain "$tmp/t.tif" --weights $W --region 6,14,6,14 --spacing 1 \
    --quiet -o "$tmp/r.tif"
check "info" 0 $T sweep --info --weights $W
grep -q "trav-cnn-1" "$tmp/out" || { echo "FAIL info output"; fail=1; }

# Bad input.
expect "speed outside trained range warns" 0 "outside the range" \
    $T sweep --terrain "$tmp/t.tif" --weights $W --spacing 2 --speed 4 -o "$tmp/w.tif"
expect "missing -o" 2 "required" $T sweep --terrain "$tmp/t.tif" --weights $W
expect "missing terrain flag" 2 "required" $T sweep --weights $W -o "$tmp/x.tif"
expect "bad speed" 2 "speed" $T sweep --terrain "$tmp/t.tif" --weights $W --speed fast -o "$tmp/x.tif"
expect "negative spacing" 2 "spacing" $T sweep --terrain "$tmp/t.tif" --weights $W --spacing -1 -o "$tmp/x.tif"
expect "unknown option" 2 "unknown option" $T sweep --bogus
expect "missing terrain file" 1 "nonexistent" $T sweep --terrain "$tmp/nonexistent.tif" --weights $W -o "$tmp/x.tif"
expect "missing weights" 1 "cannot open" $T sweep --terrain "$tmp/t.tif" --weights "$tmp/none.trvw" -o "$tmp/x.tif"
head -c 5000 $W >"$tmp/trunc.trvw"
expect "truncated weights" 1 "truncated" $T sweep --terrain "$tmp/t.tif" --weights "$tmp/trunc.trvw" -o "$tmp/x.tif"
cp $W "$tmp/flip.trvw"
printf '\x55' | dd of="$tmp/flip.trvw" bs=1 seek=1000000 conv=notrunc status=none
expect "corrupt weights" 1 "CRC mismatch" $T sweep --terrain "$tmp/t.tif" --weights "$tmp/flip.trvw" -o "$tmp/x.tif"
echo "not weights" >"$tmp/text.trvw"
expect "not a weights file" 1 "magic" $T sweep --terrain "$tmp/t.tif" --weights "$tmp/text.trvw" -o "$tmp/x.tif"
expect "region outside terrain" 1 "not inside the terrain" \
    $T sweep --terrain "$tmp/t.tif" --weights $W --region 100,110,100,110 -o "$tmp/x.tif"
expect "spacing larger than terrain" 1 "spacing" \
    $T sweep --terrain "$tmp/t.tif" --weights $W --spacing 50 -o "$tmp/x.tif"
[ ! -e "$tmp/x.tif" ] || { echo "FAIL a failed run left an output"; fail=1; }

# --- command line: -q, lists, repeated speeds and headings -----------------------
check "-q is --quiet" 0 $T sweep --terrain "$tmp/t.tif" --weights $W --spacing 2 --headings 2 -q -o "$tmp/q.tif"
grep -q "trav sweep:" "$tmp/err" && { echo "FAIL -q printed a summary"; fail=1; }
for v in 1,,2 ,1 1, ,; do
    expect "--speed '$v' refused" 2 "empty element" $T sweep --terrain "$tmp/t.tif" --weights $W --speed "$v" -o "$tmp/x.tif"
done
expect "--heading-deg 0,,90 refused" 2 "empty element" $T sweep --terrain "$tmp/t.tif" --weights $W --heading-deg 0,,90 -o "$tmp/x.tif"
expect "--region 1,,2,3 refused" 2 "empty element" $T sweep --terrain "$tmp/t.tif" --weights $W --region 1,,2,3 -o "$tmp/x.tif"
expect "repeated speed refused" 2 "1.3 and 1.3 are the same speed" $T sweep --terrain "$tmp/t.tif" --weights $W --speed 1.3,0.8,1.3 -o "$tmp/x.tif"
expect "speeds equal to 0.01 m/s refused" 2 "same speed to 0.01 m/s" $T sweep --terrain "$tmp/t.tif" --weights $W --speed 1.301,1.304 -o "$tmp/x.tif"
expect "repeated heading refused" 2 "0 and 360 are the same heading" $T sweep --terrain "$tmp/t.tif" --weights $W --heading-deg 0,90,360 -o "$tmp/x.tif"
expect "--nodata other" 2 "give refuse" $T sweep --terrain "$tmp/t.tif" --weights $W --nodata fill -o "$tmp/x.tif"
expect "--region with 3 numbers" 2 "4 numbers, got 3" $T sweep --terrain "$tmp/t.tif" --weights $W --region 1,2,3 -o "$tmp/x.tif"
expect "--region XMIN > XMAX" 2 "XMIN must be below XMAX" $T sweep --terrain "$tmp/t.tif" --weights $W --region 9,2,3,9 -o "$tmp/x.tif"
expect "--region and --region-edges" 2 "either --region or --region-edges" $T sweep --terrain "$tmp/t.tif" --weights $W --region 6,14,6,14 --region-edges 6,14,6,14 -o "$tmp/x.tif"
[ ! -e "$tmp/x.tif" ] || { echo "FAIL a refused command line left an output"; fail=1; }

# --- DEMs in UTM with holes (ESRI ASCII grids with a .prj) ------------------------
python3 - "$tmp" <<'PY'
import math, sys
d = sys.argv[1]
prj = ('PROJCS["WGS 84 / UTM zone %dN",GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257223563]],'
       'PRIMEM["Greenwich",0],UNIT["degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],'
       'PARAMETER["latitude_of_origin",0],PARAMETER["central_meridian",%d],PARAMETER["scale_factor",0.9996],'
       'PARAMETER["false_easting",500000],PARAMETER["false_northing",0],UNIT["metre",1]]')
n = 161  # 16 m at 0.1 m, lower-left corner (500000, 6400000)
def z(i, j, k):
    return 100.0 + 0.4 * math.sin(i * 0.05 + k) + 0.3 * math.cos(j * 0.04)
def hole(i, j):
    return 70 <= i <= 73 and 80 <= j <= 82 or (i, j) == (20, 140)
def asc(name, k=0, holes=False, zone=33):
    with open(d + "/" + name + ".asc", "w") as f:
        f.write("ncols %d\nnrows %d\nxllcorner 500000\nyllcorner 6400000\ncellsize 0.1\n" % (n, n))
        f.write("NODATA_value -9999\n")
        for j in range(n):
            f.write(" ".join("-9999" if holes and hole(i, j) else "%.5f" % z(i, j, k) for i in range(n)) + "\n")
    with open(d + "/" + name + ".prj", "w") as f:
        f.write(prj % (zone, 6 * zone - 183))
asc("full")
asc("holes", holes=True)
asc("other", k=1)
asc("zone34", zone=34)
PY
U=(--weights $W --headings 4 --spacing 0.5)
# the mask checks below place the holes on the nodes' grid (--no-tap: pixels from the nodes'
# north-west corner, 32 x 32); the default target-aligned grid is checked with --tap further down
M=(--no-tap)
expect "holes refused by default" 1 "or give --nodata mask" $T sweep --terrain "$tmp/holes.asc" "${U[@]}" "${M[@]}" -o "$tmp/x.tif"
check "--nodata mask" 0 $T sweep --terrain "$tmp/holes.asc" "${U[@]}" "${M[@]}" --nodata mask --dump-raw "$tmp/mask.raw" -o "$tmp/mask.tif"
grep -q "masked: patch touches a DEM hole" "$tmp/err" || { echo "FAIL mask summary"; cat "$tmp/err"; fail=1; }
check "the same DEM without holes" 0 $T sweep --terrain "$tmp/full.asc" "${U[@]}" "${M[@]}" -q --dump-raw "$tmp/full.raw" -o "$tmp/full.tif"
check "--nodata mask, tiled" 0 $T sweep --terrain "$tmp/holes.asc" "${U[@]}" "${M[@]}" --nodata mask --tile-size 9 -q --dump-raw "$tmp/maskt.raw" -o "$tmp/maskt.tif"
cmp -s "$tmp/mask.raw" "$tmp/maskt.raw" && echo "ok   masked maps: tiled = untiled, bit for bit" \
    || { echo "FAIL masked maps differ tiled vs untiled"; fail=1; }
python3 - "$tmp" <<'PY' && echo "ok   masked points: NaN near the holes, the unmasked ones equal the hole-free sweep" \
    || { echo "FAIL mask contents"; fail=1; }
import array, math, sys
d = sys.argv[1]
a, b = array.array("f"), array.array("f")
a.frombytes(open(d + "/mask.raw", "rb").read())
b.frombytes(open(d + "/full.raw", "rb").read())
nx = ny = 32                       # 16 m at 0.5 m
assert len(a) == len(b) == 12 * nx * ny
masked = 0
for band in range(12):
    for j in range(ny):
        for i in range(nx):
            k = (band * ny + j) * nx + i
            x, y = 0.25 + 0.5 * i, 16.05 - 0.25 - 0.5 * j   # from the west / south edges of the nodes
            dist = math.hypot(x - 7.2, y - (16.1 - 8.15))  # the big hole, cols 70-73, rows 80-82
            if math.isnan(a[k]):
                if not math.isnan(b[k]):
                    masked += 1
                    assert dist < 6.0 or math.hypot(x - 2.05, y - 2.05) < 6.0, (band, i, j, dist)
            else:
                assert a[k] == b[k], (band, i, j, a[k], b[k])
            if dist < 0.5 and not math.isnan(b[k]):
                assert math.isnan(a[k]), ("not masked on the hole", band, i, j)
assert masked > 0
PY

# --- --region, --region-edges, --tap: full coordinates with the CRS -----------------
expect "pixel-edge bounds given as --region: refused with a hint" 1 "give them with --region-edges" \
    $T sweep --terrain "$tmp/full.asc" "${U[@]}" --region 500000,500016.1,6400000,6400016.1 -o "$tmp/x.tif"
grep -q "region \[500000.000, 500016.100\] x \[6400000.000, 6400016.100\] is not inside the terrain: its pixel centres cover \[500000.050, 500016.050\] x \[6400000.050, 6400016.050\], its pixel edges \[500000.000, 500016.100\] x \[6400000.000, 6400016.100\] (CRS: WGS 84 / UTM zone 33N" "$tmp/err" \
    && echo "ok   region message: coordinates in full, the CRS named" || { echo "FAIL region message"; cat "$tmp/err"; fail=1; }
check "--region-edges with gdalinfo's bounds" 0 $T sweep --terrain "$tmp/full.asc" "${U[@]}" "${M[@]}" \
    --region-edges 500000,500016.1,6400000,6400016.1 --dump-raw "$tmp/edges.raw" -o "$tmp/edges.tif"
cmp -s "$tmp/edges.raw" "$tmp/full.raw" && echo "ok   --region-edges of the whole raster = the whole terrain" \
    || { echo "FAIL --region-edges grid"; fail=1; }
expect "--region-edges outside the raster" 1 "is not inside the raster" \
    $T sweep --terrain "$tmp/full.asc" "${U[@]}" --region-edges 499999,500016,6400000,6400016 -o "$tmp/x.tif"
check "--tap" 0 $T sweep --terrain "$tmp/full.asc" --weights $W --spacing 1 --tap -o "$tmp/tap.tif"
grep -q "15 x 15 points x 8 headings" "$tmp/err" || { echo "FAIL --tap grid"; cat "$tmp/err"; fail=1; }
expect "--tap: the maps' pixel edges on whole metres" 1 "the maps cover \[500001.000, 500016.000\] x \[6400001.000, 6400016.000\] (pixel edges; CRS: WGS 84 / UTM zone 33N" \
    $T plan --maps "$tmp/tap.tif" --from 0,0 --to 500008,6400008 -o "$tmp/x.geojson"
check "the default grid is --tap's" 0 $T sweep --terrain "$tmp/full.asc" --weights $W --spacing 1 --dump-raw "$tmp/deftap.raw" -o "$tmp/deftap.tif"
grep -q "15 x 15 points x 8 headings" "$tmp/err" || { echo "FAIL default grid"; cat "$tmp/err"; fail=1; }
check "--tap, the same" 0 $T sweep --terrain "$tmp/full.asc" --weights $W --spacing 1 --tap -q --dump-raw "$tmp/tap.raw" -o "$tmp/tap2.tif"
cmp -s "$tmp/deftap.raw" "$tmp/tap.raw" && echo "ok   default = --tap, bit for bit" || { echo "FAIL default differs from --tap"; fail=1; }
check "--no-tap: the nodes' grid" 0 $T sweep --terrain "$tmp/full.asc" --weights $W --spacing 1 --no-tap -o "$tmp/notap.tif"
grep -q "16 x 16 points x 8 headings" "$tmp/err" || { echo "FAIL --no-tap grid"; cat "$tmp/err"; fail=1; }
expect "--no-tap: pixel edges from the nodes' north-west corner" 1 "the maps cover \[500000.050, 500016.050\] x \[6400000.050, 6400016.050\] (pixel edges" \
    $T plan --maps "$tmp/notap.tif" --from 0,0 --to 500008,6400008 -o "$tmp/x.geojson"
check "--tap with a region" 0 $T sweep --terrain "$tmp/full.asc" --weights $W --spacing 2 --headings 2 --tap --region 500000.3,500011.9,6400000.3,6400011.9 -o "$tmp/tapr.tif"
grep -q "4 x 4 points" "$tmp/err" || { echo "FAIL --tap region grid"; cat "$tmp/err"; fail=1; }
expect "--tap leaving no whole pixel" 1 "holds no whole pixel of 2 m at multiples of the spacing" \
    $T sweep --terrain "$tmp/full.asc" --weights $W --spacing 2 --tap --region 500000.3,500001.9,6400000.3,6400011.9 -o "$tmp/x.tif"

# --- compare: the CRS of both maps -------------------------------------------------
check "maps in UTM zone 34N" 0 $T sweep --terrain "$tmp/zone34.asc" "${U[@]}" "${M[@]}" -q -o "$tmp/z34.tif"
expect "compare refuses maps in other CRS" 1 "are in different coordinate systems" $T compare "$tmp/full.tif" "$tmp/z34.tif"
grep -q "UTM zone 33N" "$tmp/err" && grep -q "UTM zone 34N" "$tmp/err" || { echo "FAIL compare CRS names"; fail=1; }
cp "$tmp/full.asc" "$tmp/nocrs.asc"
check "maps without a CRS" 0 $T sweep --terrain "$tmp/nocrs.asc" "${U[@]}" "${M[@]}" -q -o "$tmp/nocrs.tif"
expect "compare warns when one map has no CRS" 0 "compared on the grid alone" $T compare "$tmp/full.tif" "$tmp/nocrs.tif"

# --- parts: terrain and options fingerprints -------------------------------------------
P=(--weights $W --headings 2 --spacing 1 --tile-size 8 -q)
check "part 0/2" 0 $T sweep --terrain "$tmp/full.asc" "${P[@]}" --part 0/2 -o "$tmp/p0.tif"
check "part 1/2" 0 $T sweep --terrain "$tmp/full.asc" "${P[@]}" --part 1/2 -o "$tmp/p1.tif"
check "part 1/2 of another terrain on the same grid" 0 $T sweep --terrain "$tmp/other.asc" "${P[@]}" --part 1/2 -o "$tmp/p1o.tif"
check "part 1/2 with other options" 0 $T sweep --terrain "$tmp/full.asc" "${P[@]}" --raw --part 1/2 -o "$tmp/p1r.tif"
cp "$tmp/full.asc" "$tmp/copy.asc"; cp "$tmp/full.prj" "$tmp/copy.prj"
check "part 1/2 from a copy of the terrain" 0 $T sweep --terrain "$tmp/copy.asc" "${P[@]}" --part 1/2 -o "$tmp/p1c.tif"
check "merge" 0 $T sweep merge -q -o "$tmp/merged.tif" "$tmp/p0.tif" "$tmp/p1.tif"
check "merge with a part from a copy of the terrain" 0 $T sweep merge -q -o "$tmp/merged2.tif" "$tmp/p0.tif" "$tmp/p1c.tif"
expect "merge refuses a part of another terrain" 1 "was computed on another terrain than" \
    $T sweep merge -o "$tmp/x.tif" "$tmp/p0.tif" "$tmp/p1o.tif"
grep -q "other.asc" "$tmp/err" || { echo "FAIL merge names the terrain"; fail=1; }
expect "merge refuses a part with other options" 1 "was computed with other options than" \
    $T sweep merge -o "$tmp/x.tif" "$tmp/p0.tif" "$tmp/p1r.tif"
grep -q "raw=1" "$tmp/err" || { echo "FAIL merge shows the options"; fail=1; }
[ ! -e "$tmp/x.tif" ] || { echo "FAIL a refused merge left an output"; fail=1; }

# --- provenance metadata, --info MAPS.tif, --cog, --co ----------------------------------------
meta() { sed -n "s/^  $1=//p" "$2"; } # KEY, an --info output
check "--info MAPS.tif" 0 $T sweep --info "$tmp/m.tif"
cp "$tmp/out" "$tmp/minfo"
ver=$($T version | sed -n 's/.*(libtrav \(.*\))$/\1/p')
[ -n "$ver" ] && [ "$(meta TRAV_VERSION "$tmp/minfo")" = "$ver" ] && echo "ok   TRAV_VERSION = libtrav $ver" \
    || { echo "FAIL TRAV_VERSION '$(meta TRAV_VERSION "$tmp/minfo")' vs '$ver'"; fail=1; }
[ "$(meta TRAV_WEIGHTS_SHA256 "$tmp/minfo")" = "$(sha256sum $W | cut -d' ' -f1)" ] && echo "ok   TRAV_WEIGHTS_SHA256 = sha256sum of the weights" \
    || { echo "FAIL TRAV_WEIGHTS_SHA256 $(meta TRAV_WEIGHTS_SHA256 "$tmp/minfo")"; fail=1; }
pm_ok=1
for kv in "TRAV_WEIGHTS=$W" "TRAV_SPEEDS=0.8,1.3" "TRAV_SPEED_UNIT=m/s" "TRAV_HEADINGS_DEG=0,90,180,270" \
    "TRAV_SPACING_M=0.5" "TRAV_TERRAIN=$tmp/t.tif" "TRAV_TERRAIN_BAND=1" "TRAV_NODATA_MODE=refuse" "TRAV_CLAMPED=yes" \
    "TRAV_WEIGHTS_TRAIN_GIT_COMMIT=none" "TRAV_WEIGHTS_TRAIN_DATASET=none (golden test model: random weights)" \
    "TRAV_WEIGHTS_TRAIN_DATE=2024-01-01T00:00:00Z" "TRAV_WEIGHTS_TRAIN_VAL_MAE=0.4,0.5,0.6" "TRAV_WEIGHTS_ARCH=trav-cnn-1"; do
    [ "$(meta "${kv%%=*}" "$tmp/minfo")" = "${kv#*=}" ] || { echo "FAIL metadata $kv: '$(meta "${kv%%=*}" "$tmp/minfo")'"; pm_ok=0; }
done
meta TRAV_COMMAND "$tmp/minfo" | has "trav sweep --terrain $tmp/t.tif --weights $W --spacing 0.5 --headings 4 --speed 0.8,1.3 --threads 2 -o $tmp/m.tif$" \
    || { echo "FAIL TRAV_COMMAND: $(meta TRAV_COMMAND "$tmp/minfo")"; pm_ok=0; }
meta TRAV_TERRAIN_FINGERPRINT "$tmp/minfo" | has '^[0-9a-f]\{8\}$' || { echo "FAIL TRAV_TERRAIN_FINGERPRINT"; pm_ok=0; }
grep -q "^layout        -$" "$tmp/minfo" && grep -q "^overviews     0$" "$tmp/minfo" && grep -q "^compression   DEFLATE$" "$tmp/minfo" \
    && grep -q "^  24  A h=270deg v=1.30$" "$tmp/minfo" || { echo "FAIL --info layout / bands"; cat "$tmp/minfo"; pm_ok=0; }
((pm_ok)) && echo "ok   provenance: speeds, unit, headings, spacing, terrain, weights and their training, command" || fail=1
check "a quoted argument in TRAV_COMMAND" 0 $T sweep --terrain "$tmp/t.tif" --weights $W --spacing 2 --headings 2 -q --heading-deg "0, 90" -o "$tmp/q2.tif"
$T sweep --info "$tmp/q2.tif" | has "^  TRAV_COMMAND=.* --heading-deg '0, 90' -o $tmp/q2.tif$" && echo "ok   TRAV_COMMAND quotes like a shell" \
    || { echo "FAIL TRAV_COMMAND quoting: $($T sweep --info "$tmp/q2.tif" | grep TRAV_COMMAND)"; fail=1; }
if command -v gdalinfo >/dev/null; then
    gdalinfo "$tmp/m.tif" | has "TRAV_SPEED_UNIT=m/s" && echo "ok   gdalinfo shows the provenance" \
        || { echo "FAIL gdalinfo metadata"; fail=1; }
fi
# A COG: 40 m at 0.25 m = 160 x 160 points, blocks of 128 -> one overview of 80 x 80.
check "terrain for the COG" 0 $T terrain procedural --seed 5 --size 40 --cell 0.1 -o "$tmp/c40.tif"
C=(--weights $W --spacing 0.25 --headings 2 -q)
check "sweep, plain GeoTIFF" 0 $T sweep --terrain "$tmp/c40.tif" "${C[@]}" -o "$tmp/plain.tif"
check "sweep --cog --co BLOCKSIZE=128" 0 $T sweep --terrain "$tmp/c40.tif" "${C[@]}" --cog --co BLOCKSIZE=128 -o "$tmp/cog.tif"
check "--info of the COG" 0 $T sweep --info "$tmp/cog.tif"
grep -q "^layout        COG (Cloud-Optimized GeoTIFF)$" "$tmp/out" && grep -q "^overviews     1: 80 x 80$" "$tmp/out" \
    && grep -q "^blocks        128 x 128$" "$tmp/out" && grep -q "^compression   DEFLATE$" "$tmp/out" \
    && grep -q "^  TRAV_SPEED_UNIT=m/s$" "$tmp/out" && grep -q "^  6  A h=180deg v=1.30$" "$tmp/out" \
    && echo "ok   COG layout, overviews, tiling, metadata and bands kept" || { echo "FAIL COG info"; cat "$tmp/out"; fail=1; }
ls "$tmp" | has '\.tmp' && { echo "FAIL the COG left a temporary: $(ls "$tmp" | grep '\.tmp')"; fail=1; }
$T compare "$tmp/plain.tif" "$tmp/plain.tif" --json >"$tmp/c1.json" 2>/dev/null
$T compare "$tmp/plain.tif" "$tmp/cog.tif" --json >"$tmp/c2.json" 2>/dev/null
python3 - "$tmp/c1.json" "$tmp/c2.json" <<'PY' && echo "ok   the COG holds the same values and nodata" || { echo "FAIL COG values"; fail=1; }
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
assert len(b["bands"]) == 6
for x, y in zip(a["bands"], b["bands"]):
    assert x["cells"] == y["cells"] > 0 and y["mae"] == 0 and y["rmse"] == 0, (x, y)
PY
check "sweep --cog, default blocks of 512" 0 $T sweep --terrain "$tmp/c40.tif" "${C[@]}" --cog -o "$tmp/cog512.tif"
$T sweep --info "$tmp/cog512.tif" >"$tmp/out"
grep -q "^layout        COG" "$tmp/out" && grep -q "^blocks        512 x 512$" "$tmp/out" && grep -q "^overviews     0$" "$tmp/out" \
    && echo "ok   a COG smaller than one block needs no overview" || { echo "FAIL COG 512"; cat "$tmp/out"; fail=1; }
check "--co COMPRESS=ZSTD --co PREDICTOR=2" 0 $T sweep --terrain "$tmp/c40.tif" "${C[@]}" --co COMPRESS=ZSTD --co PREDICTOR=2 -o "$tmp/zstd.tif"
$T sweep --info "$tmp/zstd.tif" >"$tmp/out"
grep -q "^compression   ZSTD$" "$tmp/out" && grep -q "^predictor     2$" "$tmp/out" && grep -q "^layout        -$" "$tmp/out" \
    && echo "ok   --co reaches the GTiff driver" || { echo "FAIL --co"; cat "$tmp/out"; fail=1; }
check "--cog --co COMPRESS=ZSTD" 0 $T sweep --terrain "$tmp/c40.tif" "${C[@]}" --cog --co COMPRESS=ZSTD --co BLOCKSIZE=128 -o "$tmp/cogz.tif"
$T sweep --info "$tmp/cogz.tif" | has "^compression   ZSTD$" && echo "ok   --co reaches the COG driver" \
    || { echo "FAIL --cog --co"; fail=1; }
if command -v gdalinfo >/dev/null; then
    gdalinfo "$tmp/cog.tif" | has "LAYOUT=COG" && echo "ok   gdalinfo: LAYOUT=COG" || { echo "FAIL gdalinfo COG"; fail=1; }
fi
expect "--co without =" 2 "give a creation option as NAME=VALUE" $T sweep --terrain "$tmp/c40.tif" "${C[@]}" --co ZSTD -o "$tmp/x.tif"
expect "--co unknown value" 2 "'FOO' is an unexpected value for COMPRESS" $T sweep --terrain "$tmp/c40.tif" "${C[@]}" --co COMPRESS=FOO -o "$tmp/x.tif"
expect "--co of the COG driver without --cog" 2 "driver GTiff does not support creation option BLOCKSIZE" \
    $T sweep --terrain "$tmp/c40.tif" "${C[@]}" --co BLOCKSIZE=256 -o "$tmp/x.tif"
expect "--cog --co of the GTiff driver" 2 "driver COG does not support creation option TILED" \
    $T sweep --terrain "$tmp/c40.tif" "${C[@]}" --cog --co TILED=YES -o "$tmp/x.tif"
expect "--cog with --part" 2 "give --cog to .trav sweep merge." $T sweep --terrain "$tmp/c40.tif" "${C[@]}" --cog --part 0/2 -o "$tmp/x.tif"
expect "--info of a missing map" 1 "nonexistent" $T sweep --info "$tmp/nonexistent.tif"
expect "--info with two files" 2 "unexpected argument" $T sweep --info "$tmp/m.tif" "$tmp/m.tif"
[ ! -e "$tmp/x.tif" ] || { echo "FAIL a refused --co left an output"; fail=1; }

# --- where the weights are found ----------------------------------------------------------
R=$PWD
mkdir -p "$tmp/elsewhere"
(cd "$tmp/elsewhere" && env -u TRAV_WEIGHTS "$TA" sweep --info) >"$tmp/out" 2>"$tmp/err" \
    && grep -q "^file  *$R/weights/trav-default.trvw" "$tmp/out" \
    && echo "ok   from another directory: the source tree's weights next to bin/" \
    || { echo "FAIL weights next to the executable"; cat "$tmp/out" "$tmp/err"; fail=1; }
check "--weights NAME: weights/NAME.trvw" 0 env -u TRAV_WEIGHTS $T sweep --info --weights trav-default
grep -q "^file  *./weights/trav-default.trvw" "$tmp/out" || { echo "FAIL bare weights name"; cat "$tmp/out"; fail=1; }
expect "--weights NAME not found: the places searched" 1 "cannot find the network weights 'no-such-net'" \
    $T sweep --terrain "$tmp/t.tif" --weights no-such-net -o "$tmp/x.tif"
grep -q "./weights/no-such-net.trvw" "$tmp/err" && grep -q "share/libtrav/weights/no-such-net.trvw" "$tmp/err" \
    || { echo "FAIL search list"; cat "$tmp/err"; fail=1; }
expect "TRAV_WEIGHTS is used" 1 "$tmp/env.trvw" env TRAV_WEIGHTS="$tmp/env.trvw" $T sweep --terrain "$tmp/t.tif" -o "$tmp/x.tif"

if ((fail)); then echo "test_sweep_cli: failed"; exit 1; fi
echo "test_sweep_cli: all ok"
