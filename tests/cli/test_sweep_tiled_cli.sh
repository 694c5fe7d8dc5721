#!/usr/bin/env bash
# CLI tests of tiled / split `trav sweep` (--tile-size, --part, merge): the
# maps must be bit-identical to the untiled sweep's, compared as raw float32
# (--dump-raw) and, where gdal_translate exists, as decoded GeoTIFF pixels.
set -uo pipefail
cd "$(dirname "$0")/../.."
. tests/cli/lib.sh
W=tests/data/cnn/golden.trvw
H=tests/data/real/hawaii_w05.tif
same() { # description, file a, file b
    if cmp -s "$2" "$3"; then echo "ok   $1"; else bad "$1 ($(cmp -l "$2" "$3" 2>/dev/null | wc -l) bytes differ)"; fi
}
have_gt=0
command -v gdal_translate >/dev/null && have_gt=1
pixels() { gdal_translate -q -of ENVI "$1" "$2" 2>/dev/null; } # decoded float32 pixels

# A terrain larger than one tile: 120 m at 0.1 m (1201 x 1201 nodes), spacing 1 -> 120 x 120 points.
check "make terrain" 0 $T terrain procedural --seed 3 --size 120 --cell 0.1 -o "$tmp/p.tif"
S=(--weights $W --spacing 1 --headings 2 --threads 2)
check "untiled" 0 $T sweep --terrain "$tmp/p.tif" "${S[@]}" --dump-raw "$tmp/a.raw" -o "$tmp/a.tif"
check "tiled 25" 0 $T sweep --terrain "$tmp/p.tif" "${S[@]}" --tile-size 25 --verbose \
    --dump-raw "$tmp/b.raw" -o "$tmp/b.tif"
grep -q "(25 tiles of 25 points)" "$tmp/err" || bad "tiled summary line"
grep -q "peak memory" "$tmp/err" || bad "verbose peak memory"
grep -q "inexact\|could not reproduce" "$tmp/err" && bad "tiles flagged inexact"
same "tiled 25 == untiled (raw floats)" "$tmp/a.raw" "$tmp/b.raw"
[ "$(stat -c %s "$tmp/a.raw")" = $((120 * 120 * 6 * 4)) ] || bad "raw dump size"
if ((have_gt)); then
    pixels "$tmp/a.tif" "$tmp/a.px" && pixels "$tmp/b.tif" "$tmp/b.px"
    same "tiled 25 == untiled (GeoTIFF pixels)" "$tmp/a.px" "$tmp/b.px"
    gdalinfo "$tmp/b.tif" >"$tmp/info" 2>/dev/null
    grep -q "Size is 120, 120" "$tmp/info" && grep -q "Description = L h=0deg v=1.30" "$tmp/info" &&
        grep -q "Description = A h=180deg v=1.30" "$tmp/info" && grep -q "NoData Value=nan" "$tmp/info" ||
        bad "tiled GeoTIFF size / descriptions / nodata"
fi
check "tiled 7, 1 thread" 0 $T sweep --terrain "$tmp/p.tif" "${S[@]}" --threads 1 --tile-size 7 --quiet \
    --dump-raw "$tmp/c.raw" -o "$tmp/c.tif"
same "tiled 7 == untiled" "$tmp/a.raw" "$tmp/c.raw"
check "automatic tiles (64 MB budget)" 0 $T sweep --terrain "$tmp/p.tif" "${S[@]}" --speed 0.8,1.3 \
    --headings 8 --max-memory-mb 64 --spacing 4 --quiet --dump-raw "$tmp/d.raw" -o "$tmp/d.tif"

# Spacings whose points a tile cannot lay from its own first point (0.3, 0.7 m: x0 + i0 * s + i * s
# is not x0 + (i0 + i) * s in doubles), on the 0.1 m terrain at local and at UTM-like coordinates,
# per patch and with --snap (rotated grids), tiles of 13 and 25 points (they cut the 16-point
# blocks): the library sweeps each tile as a rectangle of the full grid on a DEM window that
# samples in the raster's frame, so the maps are the untiled ones, with no warning.
awkward() { # label, terrain, spacing, region, extra options...
    local lab=$1 ter=$2 sp=$3 reg=$4; shift 4
    local A=(--weights $W --spacing "$sp" --headings 3 --threads 2 --region "$reg" "$@")
    check "$lab untiled" 0 $T sweep --terrain "$ter" "${A[@]}" --quiet --dump-raw "$tmp/w1.raw" -o "$tmp/w1.tif"
    for ts in 13 25; do
        check "$lab tiled $ts" 0 $T sweep --terrain "$ter" "${A[@]}" --tile-size $ts \
            --dump-raw "$tmp/w2.raw" -o "$tmp/w2.tif"
        has -i "differ\|inexact" "$tmp/err" && bad "$lab tiled $ts warned: $(head -2 "$tmp/err")"
        same "$lab tiled $ts == untiled" "$tmp/w1.raw" "$tmp/w2.raw"
    done
}
awkward "0.7 m" "$tmp/p.tif" 0.7 20,60,30,70
awkward "0.3 m --snap" "$tmp/p.tif" 0.3 30,50,40,60 --snap
# The same terrain at UTM coordinates (written with tifffile when the venv has it: no GDAL
# utilities needed), where X0 + i0 * 0.1 is nowhere exact.
if [ -x .venv/bin/python ] && .venv/bin/python -c "import tifffile" 2>/dev/null; then
    .venv/bin/python - "$tmp/p.tif" "$tmp/utm.tif" <<'PY'
import sys, numpy as np, tifffile
z = tifffile.imread(sys.argv[1]).astype(np.float32)
geokeys = (1, 1, 0, 3, 1024, 0, 1, 1, 1025, 0, 1, 1, 3072, 0, 1, 32633)  # projected, area, UTM 33N
tifffile.imwrite(sys.argv[2], z, extratags=[
    (33550, 12, 3, (0.1, 0.1, 0.0), False),                                 # pixel scale
    (33922, 12, 6, (0.0, 0.0, 0.0, 500123.45, 6400240.55, 0.0), False),     # north-west corner
    (34735, 3, len(geokeys), geokeys, False)])
PY
    awkward "UTM 0.3 m" "$tmp/utm.tif" 0.3 500140,500170,6400150,6400180
    awkward "UTM 0.7 m --snap" "$tmp/utm.tif" 0.7 500150,500190,6400160,6400200 --snap
else
    echo "skip UTM-shifted terrain (no .venv with tifffile)"
fi

# A region, on a real DEM with a CRS (UTM, 0.25 m cells).
R=(--weights $W --spacing 0.5 --headings 3 --region 202310,202345.3,2184600.2,2184640)
check "hawaii region untiled" 0 $T sweep --terrain $H "${R[@]}" --quiet --dump-raw "$tmp/h1.raw" -o "$tmp/h1.tif"
check "hawaii region tiled 16" 0 $T sweep --terrain $H "${R[@]}" --quiet --tile-size 16 \
    --dump-raw "$tmp/h2.raw" -o "$tmp/h2.tif"
same "hawaii tiled == untiled" "$tmp/h1.raw" "$tmp/h2.raw"
if ((have_gt)); then
    gdalinfo "$tmp/h2.tif" 2>/dev/null | has "UTM zone 5N" || bad "tiled output lost the CRS"
fi

# Cluster split: 3 parts, merged in any order == untiled.
for i in 0 1 2; do
    check "part $i/3" 0 $T sweep --terrain "$tmp/p.tif" "${S[@]}" --tile-size 25 --part $i/3 \
        --quiet -o "$tmp/part$i.tif"
done
check "merge" 0 $T sweep merge -o "$tmp/m.tif" --dump-raw "$tmp/m.raw" \
    "$tmp/part2.tif" "$tmp/part0.tif" "$tmp/part1.tif"
same "merged parts == untiled" "$tmp/a.raw" "$tmp/m.raw"
if ((have_gt)); then
    pixels "$tmp/m.tif" "$tmp/m.px" && same "merged GeoTIFF pixels == untiled" "$tmp/a.px" "$tmp/m.px"
fi
# --cog and --co: a tiled sweep writes the COG at the end; merge writes the final file.
check "tiled 25 --cog" 0 $T sweep --terrain "$tmp/p.tif" "${S[@]}" --tile-size 25 --cog --co BLOCKSIZE=128 -q \
    --dump-raw "$tmp/cg.raw" -o "$tmp/cg.tif"
same "tiled --cog: the same floats" "$tmp/a.raw" "$tmp/cg.raw"
$T sweep --info "$tmp/cg.tif" >"$tmp/info"
grep -q "^layout        COG (Cloud-Optimized GeoTIFF)$" "$tmp/info" && grep -q "^blocks        128 x 128$" "$tmp/info" &&
    grep -q "^overviews     0$" "$tmp/info" && grep -q "^  TRAV_SPACING_M=1$" "$tmp/info" || bad "tiled --cog layout: $(cat "$tmp/info")"
check "merge --cog --co BLOCKSIZE=128 --co COMPRESS=ZSTD" 0 $T sweep merge -q --cog --co BLOCKSIZE=128 --co COMPRESS=ZSTD \
    -o "$tmp/mc.tif" "$tmp/part1.tif" "$tmp/part0.tif" "$tmp/part2.tif"
$T sweep --info "$tmp/mc.tif" >"$tmp/info"
grep -q "^layout        COG (Cloud-Optimized GeoTIFF)$" "$tmp/info" && grep -q "^compression   ZSTD$" "$tmp/info" &&
    grep -q "^blocks        128 x 128$" "$tmp/info" && echo "ok   merge --cog --co: a COG compressed with ZSTD" ||
    bad "merge --cog: $(cat "$tmp/info")"
grep -q "^  TRAV_COMMAND=.*trav sweep merge -q --cog .* -o $tmp/mc.tif" "$tmp/info" &&
    grep -q "^  TRAV_SWEEP_COMMAND=.*trav sweep --terrain $tmp/p.tif .* --part 0/3 --quiet -o $tmp/part0.tif$" "$tmp/info" &&
    grep -q "^  TRAV_PARTS=3$" "$tmp/info" && grep -q "^  TRAV_HEADINGS_DEG=0,180$" "$tmp/info" &&
    grep -q "^  TRAV_WEIGHTS_SHA256=$(sha256sum $W | cut -d' ' -f1)$" "$tmp/info" &&
    echo "ok   merged map: part 0's provenance, the merge's command" || bad "merge provenance: $(cat "$tmp/info")"
$T compare "$tmp/a.tif" "$tmp/a.tif" --json >"$tmp/c1.json" 2>/dev/null
$T compare "$tmp/a.tif" "$tmp/mc.tif" --json >"$tmp/c2.json" 2>/dev/null
python3 - "$tmp/c1.json" "$tmp/c2.json" <<'PY' && echo "ok   merged COG == untiled (values and nodata)" || bad "merged COG values"
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
assert len(b["bands"]) == 6
for x, y in zip(a["bands"], b["bands"]):
    assert x["cells"] == y["cells"] > 0 and y["mae"] == 0 and y["rmse"] == 0, (x, y)
PY
check "merge --co COMPRESS=ZSTD (GeoTIFF)" 0 $T sweep merge -q --co COMPRESS=ZSTD -o "$tmp/mz.tif" "$tmp/part0.tif" "$tmp/part1.tif" "$tmp/part2.tif"
$T sweep --info "$tmp/mz.tif" | has "^compression   ZSTD$" || bad "merge --co COMPRESS=ZSTD"
check "parts with --co COMPRESS=ZSTD" 0 $T sweep --terrain "$tmp/p.tif" "${S[@]}" --tile-size 25 --part 0/3 --co COMPRESS=ZSTD -q -o "$tmp/pz0.tif"
$T sweep --info "$tmp/pz0.tif" | has "^compression   ZSTD$" || bad "part --co COMPRESS=ZSTD"
expect "merge --co junk" 2 "give a creation option as NAME=VALUE" $T sweep merge --co ZSTD -o "$tmp/x.tif" "$tmp/part0.tif"
expect "merge --cog --co of the GTiff driver" 2 "driver COG does not support creation option TILED" \
    $T sweep merge --cog --co TILED=YES -o "$tmp/x.tif" "$tmp/part0.tif" "$tmp/part1.tif" "$tmp/part2.tif"
ls "$tmp" | has '\.tmp' && bad "a COG left a temporary: $(ls "$tmp" | grep '\.tmp')"
check "merge --help" 0 $T sweep merge --help
expect "merge: a part missing" 1 "all 3 are needed" $T sweep merge -o "$tmp/x.tif" "$tmp/part0.tif" "$tmp/part1.tif"
expect "merge: a part twice" 1 "given twice" $T sweep merge -o "$tmp/x.tif" "$tmp/part0.tif" "$tmp/part0.tif" "$tmp/part2.tif"
expect "merge: not a part" 1 "not a partial map" $T sweep merge -o "$tmp/x.tif" "$tmp/part0.tif" "$tmp/a.tif" "$tmp/part2.tif"
check "part 1/3 with tile 30" 0 $T sweep --terrain "$tmp/p.tif" "${S[@]}" --tile-size 30 --part 1/3 --quiet -o "$tmp/q1.tif"
expect "merge: another tile size" 1 "same sweep" $T sweep merge -o "$tmp/x.tif" "$tmp/part0.tif" "$tmp/q1.tif" "$tmp/part2.tif"
expect "merge: no -o" 2 "required" $T sweep merge "$tmp/part0.tif"
expect "merge: no parts" 2 "no part files" $T sweep merge -o "$tmp/x.tif"
expect "merge: missing file" 1 "nonexistent" $T sweep merge -o "$tmp/x.tif" "$tmp/nonexistent.tif"

# Bad input.
expect "tile size 0" 2 "tile-size" $T sweep --terrain "$tmp/p.tif" --weights $W --tile-size 0 -o "$tmp/x.tif"
expect "tile size absurd" 2 "tile-size" $T sweep --terrain "$tmp/p.tif" --weights $W --tile-size 1e12 -o "$tmp/x.tif"
expect "tile size junk" 2 "tile-size" $T sweep --terrain "$tmp/p.tif" --weights $W --tile-size 12x -o "$tmp/x.tif"
expect "part 3/2" 2 "0 <= I < N" $T sweep --terrain "$tmp/p.tif" --weights $W --part 3/2 -o "$tmp/x.tif"
expect "part 1" 2 "expected I/N" $T sweep --terrain "$tmp/p.tif" --weights $W --part 1 -o "$tmp/x.tif"
expect "part -1/2" 2 "expected I/N" $T sweep --terrain "$tmp/p.tif" --weights $W --part -1/2 -o "$tmp/x.tif"
expect "part 0/0" 2 "0 <= I < N" $T sweep --terrain "$tmp/p.tif" --weights $W --part 0/0 -o "$tmp/x.tif"
# 64 speeds x 360 headings x 3 = 69120 bands: even a 16 x 16 tile is 70 MB.
expect "memory budget too small" 1 "too small" $T sweep --terrain "$tmp/p.tif" --weights $W \
    --speed "$(seq -s, 0.5 0.02 1.76)" --headings 360 --max-memory-mb 64 -o "$tmp/x.tif"
expect "memory budget junk" 2 "max-memory-mb" $T sweep --terrain "$tmp/p.tif" --weights $W --max-memory-mb lots -o "$tmp/x.tif"
expect "dump-raw = output" 2 "same file" $T sweep --terrain "$tmp/p.tif" --weights $W --dump-raw "$tmp/x.tif" -o "$tmp/x.tif"
# A DEM whose far part is unreadable: truncate the GeoTIFF (blocks missing) -> a window read error.
head -c 2000000 "$tmp/p.tif" >"$tmp/trunc.tif"
expect "DEM window read error" 1 "cannot read band\|nodata" $T sweep --terrain "$tmp/trunc.tif" "${S[@]}" \
    --tile-size 25 -o "$tmp/x.tif"
[ ! -e "$tmp/x.tif" ] || bad "a failed run left an output"
ls "$tmp"/x.tif.tmp.* >/dev/null 2>&1 && bad "a failed run left a temporary file"

# A single row and a single column of points: written whole (the untiled sweep), tile by
# tile and as merged parts, the same maps.
for R in 10,40,20,21 20,21,10,40; do
    check "untiled, region $R" 0 $T sweep --terrain "$tmp/p.tif" "${S[@]}" --region $R --quiet \
        --dump-raw "$tmp/r1.raw" -o "$tmp/r1.tif"
    check "tiled 7, region $R" 0 $T sweep --terrain "$tmp/p.tif" "${S[@]}" --region $R --tile-size 7 \
        --quiet --dump-raw "$tmp/r2.raw" -o "$tmp/r2.tif"
    same "region $R: tiled == untiled" "$tmp/r1.raw" "$tmp/r2.raw"
    for I in 0 1; do
        check "part $I/2, region $R" 0 $T sweep --terrain "$tmp/p.tif" "${S[@]}" --region $R \
            --tile-size 7 --part $I/2 --quiet -o "$tmp/rp$I.tif"
    done
    check "merge, region $R" 0 $T sweep merge --quiet --dump-raw "$tmp/r3.raw" -o "$tmp/r3.tif" \
        "$tmp/rp0.tif" "$tmp/rp1.tif"
    same "region $R: merged == untiled" "$tmp/r1.raw" "$tmp/r3.raw"
    if ((have_gt)); then
        pixels "$tmp/r1.tif" "$tmp/r1.px" && pixels "$tmp/r3.tif" "$tmp/r3.px"
        same "region $R: merged == untiled (GeoTIFF pixels)" "$tmp/r1.px" "$tmp/r3.px"
    fi
done

# Ctrl-C: no output under the final name, no temporary left behind.
$T sweep --terrain "$tmp/p.tif" --weights $W --spacing 0.5 --headings 8 --tile-size 40 --quiet \
    -o "$tmp/int.tif" --dump-raw "$tmp/int.raw" 2>"$tmp/err" &
pid=$!
sleep 1
kill -INT $pid
wait $pid
rc=$?
if [ "$rc" = 1 ] && grep -q "interrupted" "$tmp/err" && [ ! -e "$tmp/int.tif" ] && [ ! -e "$tmp/int.raw" ] &&
    ! ls "$tmp"/int.*.tmp.* >/dev/null 2>&1; then echo "ok   SIGINT leaves no output"; else
    bad "SIGINT (exit $rc, $(ls "$tmp" | grep int | tr '\n' ' '))"; fi

if ((fail)); then echo "test_sweep_tiled_cli: failed"; exit 1; fi
echo "test_sweep_tiled_cli: all ok"
