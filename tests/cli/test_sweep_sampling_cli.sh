#!/usr/bin/env bash
# CLI tests of the sweep's sampling modes (docs/sweeps.md, "Sampling"):
# the default (rotated grid only where exact) equals --exact bit for bit at
# a spacing the grid cannot serve, stays within 1e-5 of it where it can;
# --snap and the default give the same floats tiled and untiled; option errors.
set -uo pipefail
cd "$(dirname "$0")/../.."
. tests/cli/lib.sh
W=tests/data/cnn/golden.trvw
H=tests/data/real/hawaii_w05.tif
same() { # description, file a, file b
    if cmp -s "$2" "$3"; then echo "ok   $1"; else bad "$1 ($(cmp -l "$2" "$3" 2>/dev/null | wc -l) bytes differ)"; fi
}
maxdiff() { # raw a, raw b -> max |a - b| over the finite values, or "nanmask" when NaNs differ
    python3 - "$1" "$2" <<'PY'
import struct, sys, math
a = open(sys.argv[1], "rb").read(); b = open(sys.argv[2], "rb").read()
n = len(a) // 4
fa = struct.unpack("%df" % n, a); fb = struct.unpack("%df" % n, b)
m = 0.0
for x, y in zip(fa, fb):
    if math.isnan(x) != math.isnan(y):
        print("nanmask"); sys.exit(0)
    if not math.isnan(x):
        m = max(m, abs(x - y))
print("%.3g" % m)
PY
}

S=(--terrain $H --weights $W --threads 2 --quiet)
# 0.5 m is not a whole number of patch cells (0.15625 m): the default samples per patch.
check "default 0.5 m" 0 $T sweep "${S[@]}" --spacing 0.5 --headings 4 --dump-raw "$tmp/a.raw" -o "$tmp/a.tif"
check "--exact 0.5 m" 0 $T sweep "${S[@]}" --spacing 0.5 --headings 4 --exact --dump-raw "$tmp/b.raw" -o "$tmp/b.tif"
same "default == --exact at 0.5 m" "$tmp/a.raw" "$tmp/b.raw"
# 0.625 m = 4 cells: the axis headings go through the rotated grid.
check "default 0.625 m" 0 $T sweep "${S[@]}" --spacing 0.625 --headings 8 --dump-raw "$tmp/c.raw" -o "$tmp/c.tif"
check "--exact 0.625 m" 0 $T sweep "${S[@]}" --spacing 0.625 --headings 8 --exact --dump-raw "$tmp/d.raw" -o "$tmp/d.tif"
d=$(maxdiff "$tmp/c.raw" "$tmp/d.raw")
echo "     default vs --exact at 0.625 m: max |diff| $d"
python3 -c "import sys; sys.exit(0 if '$d' != 'nanmask' and float('$d') <= 1e-5 else 1)" ||
    bad "default within 1e-5 of --exact at 0.625 m ($d)"
# (a 0.25 m DEM and 0.625 m points: both paths find the same dyadic coordinates, same bits)
same "default == --exact at 0.625 m on a 0.25 m DEM, bit for bit" "$tmp/c.raw" "$tmp/d.raw"
check "default 0.625 m, tiles of 16" 0 $T sweep "${S[@]}" --spacing 0.625 --headings 8 --tile-size 16 \
    --dump-raw "$tmp/e.raw" -o "$tmp/e.tif"
same "default 0.625 m: tiled 16 == untiled" "$tmp/c.raw" "$tmp/e.raw"
# --snap: every heading through the grid; tiles of 32 and 25 give the same floats.
check "--snap 0.5 m" 0 $T sweep "${S[@]}" --spacing 0.5 --headings 4 --snap --dump-raw "$tmp/f.raw" -o "$tmp/f.tif"
check "--snap 0.5 m, tiles of 32" 0 $T sweep "${S[@]}" --spacing 0.5 --headings 4 --snap --tile-size 32 \
    --dump-raw "$tmp/g.raw" -o "$tmp/g.tif"
same "--snap: tiled 32 == untiled" "$tmp/f.raw" "$tmp/g.raw"
d=$(maxdiff "$tmp/a.raw" "$tmp/f.raw")
echo "     --snap vs --exact at 0.5 m (golden model): max |diff| $d"
[ "$d" != nanmask ] || bad "--snap changes the nodata mask"
if command -v gdalinfo >/dev/null; then
    gdalinfo "$tmp/f.tif" 2>/dev/null | grep -c "TRAV_SAMPLING=snap" >/dev/null || bad "TRAV_SAMPLING metadata"
fi
expect "--snap with --exact" 2 "at most one" $T sweep "${S[@]}" --snap --exact -o "$tmp/x.tif"
# tiles that cut the 16-point blocks: the library lays the whole grid's blocks in every tile
check "--snap 0.5 m, tiles of 25" 0 $T sweep "${S[@]}" --spacing 0.5 --headings 4 --snap --tile-size 25 \
    --dump-raw "$tmp/g25.raw" -o "$tmp/g25.tif"
same "--snap: tiled 25 == untiled" "$tmp/f.raw" "$tmp/g25.raw"
$T sweep --help 2>&1 | grep -c -- "--snap" >/dev/null || bad "--help names --snap"
# A trav-cnn-2 (dense) model shares its convolutions over the rotated grids:
# within 1e-5 of its per-patch trunk on the same poses (the default at 0.625 m
# against --exact), tiled == untiled, and the summary says so.
D=(--terrain $H --weights tests/data/cnn/golden_dense.trvw --threads 2)
check "dense model, default 0.625 m" 0 $T sweep "${D[@]}" --spacing 0.625 --headings 8 \
    --dump-raw "$tmp/h.raw" -o "$tmp/h.tif"
grep -c "with shared convolutions" "$tmp/err" >/dev/null || bad "summary names the shared convolutions"
check "dense model, --exact 0.625 m" 0 $T sweep "${D[@]}" --quiet --spacing 0.625 --headings 8 --exact \
    --dump-raw "$tmp/i.raw" -o "$tmp/i.tif"
d=$(maxdiff "$tmp/h.raw" "$tmp/i.raw")
echo "     dense model: shared vs per-patch convolutions at 0.625 m: max |diff| $d"
python3 -c "import sys; sys.exit(0 if '$d' != 'nanmask' and float('$d') <= 1e-5 else 1)" ||
    bad "dense model within 1e-5 of --exact at 0.625 m ($d)"
check "dense model, --snap 0.5 m" 0 $T sweep "${D[@]}" --quiet --spacing 0.5 --headings 4 --snap \
    --dump-raw "$tmp/j.raw" -o "$tmp/j.tif"
check "dense model, --snap 0.5 m, tiles of 32" 0 $T sweep "${D[@]}" --quiet --spacing 0.5 --headings 4 \
    --snap --tile-size 32 --dump-raw "$tmp/k.raw" -o "$tmp/k.tif"
same "dense model --snap: tiled 32 == untiled" "$tmp/j.raw" "$tmp/k.raw"
if ((fail)); then echo "test_sweep_sampling_cli: failed"; exit 1; fi
echo "test_sweep_sampling_cli: all ok"
