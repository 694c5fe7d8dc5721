#!/usr/bin/env bash
# The terrain fingerprint covers every value (issue 24.1, tools/raster_dem.c
# raster_dem_scan, docs/sweeps.md): a 1 m bump on 11 x 11 cells between the
# points of the old 17 x 17 sample lattice changes it, so `trav sweep merge`
# refuses to join a part of the old DEM with a part of the edited one, and
# `--part I/N --resume` recomputes the parts of the old DEM; a copy of the DEM
# keeps it.
set -uo pipefail
cd "$(dirname "$0")/../.."
. tests/cli/lib.sh
W=tests/data/cnn/golden.trvw
ok() { echo "ok   $*"; }
bad() { echo "FAIL $*"; fail=1; }
# 209 x 209 cells of 0.25 m: the old lattice sampled columns and rows 0, 13,
# 26, ...; the bump covers columns and rows 14..24, between them
python3 - "$tmp" <<'PY'
import math, sys
sys.path.insert(0, "tests/cli")
from mkdem import dem
d = sys.argv[1]
N = 209
smooth = lambda i, j: 100.0 + 0.8 * math.sin(i * 0.03) + 0.6 * math.cos(j * 0.025)
bump = lambda i, j: 1.0 if 14 <= i <= 24 and 14 <= j <= 24 else 0.0
assert all(not (14 <= round(a * (N - 1) / 16) <= 24) for a in range(17))
dem(d + "/old.vrt", N, N, 0.25, lambda i, j, b: smooth(i, j))
dem(d + "/new.vrt", N, N, 0.25, lambda i, j, b: smooth(i, j) + bump(i, j))
PY
S=(--weights "$W" --spacing 2 --headings 2 --tile-size 8 --threads 2)
fp() { "$T" sweep --info "$1" | sed -n 's/.*TRAV_TERRAIN_FINGERPRINT[=: ]*\([0-9a-f]*\).*/\1/p' | head -1; }

# the DEM as given, then edited under the same name
cp "$tmp/old.vrt.raw" "$tmp/dem.vrt.raw"; sed 's/old.vrt.raw/dem.vrt.raw/' "$tmp/old.vrt" >"$tmp/dem.vrt"
check "part 0/2 on the old DEM" 0 "$T" sweep --terrain "$tmp/dem.vrt" "${S[@]}" -q --part 0/2 -o "$tmp/p0.tif"
check "part 1/2 on the old DEM" 0 "$T" sweep --terrain "$tmp/dem.vrt" "${S[@]}" -q --part 1/2 -o "$tmp/p1.tif"
fold=$(fp "$tmp/p0.tif")
mkdir -p "$tmp/copy"; cp "$tmp/dem.vrt" "$tmp/dem.vrt.raw" "$tmp/copy/"
check "a copy of the DEM" 0 "$T" sweep --terrain "$tmp/copy/dem.vrt" "${S[@]}" -q --part 1/2 -o "$tmp/c1.tif"
[ -n "$fold" ] && [ "$(fp "$tmp/c1.tif")" = "$fold" ] && ok "a copy keeps the fingerprint ($fold)" ||
    bad "copy: '$(fp "$tmp/c1.tif")' vs '$fold'"
cp "$tmp/new.vrt.raw" "$tmp/dem.vrt.raw"   # the edit: 1 m on 11 x 11 cells
check "part 1/2 on the edited DEM" 0 "$T" sweep --terrain "$tmp/dem.vrt" "${S[@]}" -q --part 1/2 -o "$tmp/q1.tif"
fnew=$(fp "$tmp/q1.tif")
[ -n "$fnew" ] && [ "$fnew" != "$fold" ] && ok "the bump changes the fingerprint ($fold -> $fnew)" ||
    bad "the fingerprint did not change: '$fold' vs '$fnew'"
check "merge refuses old part 0 + edited part 1" 1 "$T" sweep merge -q -o "$tmp/m.tif" "$tmp/p0.tif" "$tmp/q1.tif"
has "computed on another terrain" "$tmp/err" && ok "merge names the terrain" || bad "merge: $(cat "$tmp/err")"
[ -e "$tmp/m.tif" ] && bad "a refused merge left m.tif" || ok "a refused merge leaves no map"
# resume after the edit: the old parts are computed again, not skipped
check "resume part 0/2 after the edit" 0 "$T" sweep --terrain "$tmp/dem.vrt" "${S[@]}" --part 0/2 --resume -o "$tmp/p0.tif"
has "already holds" "$tmp/err" && bad "resume skipped the old part: $(cat "$tmp/err")" ||
    ok "resume recomputes the part of the old DEM"
has "TERRAIN_FINGERPRINT" "$tmp/err" && ok "resume says the terrain differs" || bad "resume: $(cat "$tmp/err")"
check "merge of the two edited parts" 0 "$T" sweep merge -q -o "$tmp/m.tif" "$tmp/p0.tif" "$tmp/q1.tif"
# the untiled sweep records the same fingerprint as the parts
check "untiled sweep of the edited DEM" 0 "$T" sweep --terrain "$tmp/dem.vrt" --weights "$W" --spacing 2 --headings 2 -q -o "$tmp/u.tif"
[ "$(fp "$tmp/u.tif")" = "$fnew" ] && ok "untiled and parts agree on the fingerprint" || bad "untiled: $(fp "$tmp/u.tif") vs $fnew"
if [ "$fail" != 0 ]; then echo "test_terrain_fingerprint_cli: failures"; exit 1; fi
echo "test_terrain_fingerprint_cli: all ok"
