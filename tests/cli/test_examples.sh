#!/usr/bin/env bash
# examples/ (issue 23, a quick start): the C program and the Python script,
# built and run as a user would, give the route trav plan gives on the same
# maps, point for point.
set -uo pipefail
cd "$(dirname "$0")/../.."
. tests/cli/lib.sh
B=${BUILD:-build}
DEM=tests/data/real/hawaii_w05.tif
W=weights/trav-default.trvw
A=202312,2184602; Z=202348,2184638
# shellcheck disable=SC2046
check "the C example builds" 0 cc -Wall -Wextra -Werror -Iinclude examples/dem_to_route.c -o "$tmp/dtr" \
    $(pkg-config --cflags --libs gdal) -L"$B" -ltrav -Wl,-rpath,"$PWD/$B"
check "the C example runs" 0 "$tmp/dtr" "$DEM" "$W" "$A" "$Z"
cp "$tmp/out" "$tmp/c.txt"
check "the Python example runs" 0 env PYTHONPATH=python TRAV_LIBRARY="$PWD/$B/libtrav.so" .venv/bin/python \
    examples/dem_to_route.py "$DEM" "$W" "$A" "$Z" "$tmp/py"
cp "$tmp/out" "$tmp/py.txt"
has -E "^route: [0-9]+ points" "$tmp/c.txt" || { echo "FAIL no route printed: $(cat "$tmp/c.txt")"; fail=1; }
cmp -s <(grep -v '^maps\|^ground' "$tmp/c.txt") <(grep -v '^maps\|^ground' "$tmp/py.txt") \
    && echo "ok   C and Python give the same route" || { echo "FAIL C and Python routes differ"; fail=1; }
# the route trav plan finds on the Python example's maps
check "trav plan on the example's maps" 0 "$T" plan --maps "$tmp/py/maps.tif" --from "$A" --to "$Z" \
    -o "$tmp/plan.geojson"
.venv/bin/python - "$tmp/plan.geojson" "$tmp/c.txt" <<'PY' && echo "ok   trav plan gives the examples' route" \
    || { echo "FAIL trav plan's route differs from the examples'"; fail=1; }
import json, sys
pts = json.load(open(sys.argv[1]))["features"][0]["geometry"]["coordinates"]
ex = [tuple(map(float, l.split(","))) for l in open(sys.argv[2]) if l[0].isdigit()]
assert len(pts) == len(ex) and all(abs(a[0] - b[0]) < 0.006 and abs(a[1] - b[1]) < 0.006
                                   for a, b in zip(pts, ex)), (len(pts), len(ex))
PY
check "trav render reads the example's route" 0 "$T" render map "$tmp/py/maps.tif" --band 1 \
    --path "$tmp/py/route.geojson" -o "$tmp/r.png"
[ "$fail" = 0 ] && echo "test_examples: all ok"
exit "$fail"
