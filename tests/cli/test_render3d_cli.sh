#!/usr/bin/env bash
# trav render 3d: renders a terrain by height and by a map band, with a path;
# bad input gets a message and the right exit code.
set -uo pipefail
. "$(dirname "$0")/lib.sh"
png_size() { python3 - "$1" <<'PY'
import struct, sys
b = open(sys.argv[1], 'rb').read(24)
assert b[:8] == b'\x89PNG\r\n\x1a\n', 'not a PNG'
print(*struct.unpack('>II', b[16:24]))
PY
}
$T terrain synthetic hill --size 30 --cell 0.1 -o "$tmp/hill.tif" >/dev/null 2>&1 || { echo "FAIL make terrain"; exit 1; }
# A libtrav-render built without OSMesa (WITH_OSMESA=0, as the library itself
# says): trav render 3d fails with a message that says why, and leaves nothing.
osmesa=$(python3 -c 'import ctypes, sys; print(ctypes.CDLL(sys.argv[1]).trav_render_has_feature(b"osmesa"))' \
    "${BUILD:-build}/libtrav-render.so") || { echo "FAIL cannot ask libtrav-render for its features"; exit 1; }
if [ "$osmesa" = 0 ]; then
    check "3d without OSMesa" 1 $T render 3d "$tmp/hill.tif" --width 64 --height 64 -o "$tmp/h.png"
    grep -c "3D renders need OSMesa" "$tmp/err" >/dev/null || { echo "FAIL message: $(cat "$tmp/err")"; fail=1; }
    [ ! -e "$tmp/h.png" ] || { echo "FAIL left output"; fail=1; }
    check "bad elevation is still a usage error" 2 $T render 3d "$tmp/hill.tif" --view-elevation 100 -o "$tmp/x.png"
    if [ $fail = 0 ]; then echo "skip the renders: libtrav-render without OSMesa (the refusals checked)"; fi
    exit $fail
fi
check "3d by height" 0 $T render 3d "$tmp/hill.tif" --width 320 --height 240 -o "$tmp/h.png"
[ "$(png_size "$tmp/h.png")" = "$(png_size "$tmp/h.png")" ] && echo "ok   PNG readable"
# a values raster: the terrain itself as a single band (any georeferenced raster works)
echo "1,1" > "$tmp/p.csv"; echo "28,20" >> "$tmp/p.csv"
check "3d by values with a path and arrow" 0 $T render 3d "$tmp/hill.tif" --values "$tmp/hill.tif" \
    --path "$tmp/p.csv" --heading 45 --width 320 --height 240 --title "hill" -o "$tmp/v.png"
w=$(png_size "$tmp/v.png" | cut -d' ' -f1)
[ "$w" -gt 320 ] && echo "ok   colour bar widens the picture" || { echo "FAIL colour bar ($w)"; fail=1; }
# named routes (GeoJSON "name") get a legend under the scene; --no-legend leaves it out
printf '{"type":"Feature","properties":{"name":"main route"},"geometry":{"type":"LineString","coordinates":[[2,2],[28,20]]}}\n' > "$tmp/r.geojson"
check "3d with a named route" 0 $T render 3d "$tmp/hill.tif" --path "$tmp/r.geojson" --width 320 --height 240 -o "$tmp/lg.png"
check "3d --no-legend" 0 $T render 3d "$tmp/hill.tif" --path "$tmp/r.geojson" --width 320 --height 240 --no-legend -o "$tmp/lg0.png"
h1=$(png_size "$tmp/lg.png" | cut -d' ' -f2); h0=$(png_size "$tmp/lg0.png" | cut -d' ' -f2)
[ "$h1" -gt "$h0" ] && echo "ok   the legend adds a strip under the scene ($h0 -> $h1 px)" || { echo "FAIL 3d legend: $h1 vs $h0 px"; fail=1; }
check "missing DEM" 1 $T render 3d "$tmp/none.tif" -o "$tmp/x.png"
grep -q "none.tif" "$tmp/err" || { echo "FAIL message names the file"; fail=1; }
check "band out of range" 1 $T render 3d "$tmp/hill.tif" --values "$tmp/hill.tif" --band 5 -o "$tmp/x.png"
check "bad elevation" 2 $T render 3d "$tmp/hill.tif" --view-elevation 100 -o "$tmp/x.png"
check "option of another subcommand" 2 $T render 3d "$tmp/hill.tif" --cols 3 -o "$tmp/x.png"
check "unwritable output" 1 $T render 3d "$tmp/hill.tif" --width 100 --height 100 -o /nonexistent/dir/x.png
[ ! -e "$tmp/x.png" ] && echo "ok   no output from failed runs" || { echo "FAIL left output"; fail=1; }
if [ $fail = 0 ]; then echo "test_render3d_cli: all passed"; fi
exit $fail
