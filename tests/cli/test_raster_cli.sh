#!/usr/bin/env bash
# Raster I/O of the tools (tools/raster.c, through trav terrain info/resample):
# ESRI ASCII grids, georeference and CRS round trips, nodata/NaN cells,
# truncated, corrupt, empty and missing files.  Run from the repository root.
set -uo pipefail
TRAV=${TRAV:-./bin/trav}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fails=0
ok() { echo "ok   $*"; }
bad() { echo "FAIL $*"; fails=$((fails + 1)); }
expect() {
    local code=$1 what=$2; shift 2
    "$@" >"$T/out" 2>"$T/err"
    local rc=$?
    if [ "$rc" = "$code" ]; then ok "$what (exit $rc)"; else
        bad "$what: exit $rc, expected $code"; sed 's/^/     /' "$T/out" "$T/err"; fi
}
field() { sed -n "s/^$2: //p" "$1"; }
info() { "$TRAV" terrain info "$1" >"$T/info" 2>"$T/info.err"; }
err_has() { grep -q -- "$1" "$T/err" && ok "message mentions '$1'" || bad "message lacks '$1': $(cat "$T/err")"; }

# --- an ESRI ASCII grid with a CRS (.prj sidecar) ---------------------------
# 6 x 4 pixels of 0.5 m, lower-left corner (500000, 6400000), a plane z = x_idx + 10 y_idx
cat >"$T/g.asc" <<'ASC'
ncols 6
nrows 4
xllcorner 500000
yllcorner 6400000
cellsize 0.5
30.5 31 32 33 34 35
20 21 22 23 24 25
10 11 12 13 14 15
0 1 2 3 4 5
ASC
cat >"$T/g.prj" <<'PRJ'
PROJCS["WGS_1984_UTM_Zone_33N",GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,298.257223563]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],PARAMETER["False_Easting",500000.0],PARAMETER["False_Northing",0.0],PARAMETER["Central_Meridian",15.0],PARAMETER["Scale_Factor",0.9996],PARAMETER["Latitude_Of_Origin",0.0],UNIT["Meter",1.0]]
PRJ
expect 0 "info on an ESRI ASCII grid" "$TRAV" terrain info "$T/g.asc"
cp "$T/out" "$T/info.asc"
[ "$(field "$T/info.asc" nodes)" = "6 x 4" ] && ok "asc: 6 x 4 nodes" || bad "asc nodes: $(field "$T/info.asc" nodes)"
[ "$(field "$T/info.asc" cell_m)" = "0.5" ] && ok "asc: cell 0.5" || bad "asc cell: $(field "$T/info.asc" cell_m)"
# pixel centres are the nodes: x 500000.25 .. 500002.75, y 6400000.25 .. 6400001.75
[ "$(field "$T/info.asc" extent_m | cut -d' ' -f1-4)" = "500000.25 500002.75 6400000.25 6400001.75" ] \
    && ok "asc: node extent = pixel centres" || bad "asc extent: $(field "$T/info.asc" extent_m)"
[ "$(field "$T/info.asc" bounds_m | cut -d' ' -f1-4)" = "500000 500003 6400000 6400002" ] \
    && ok "asc: pixel bounds" || bad "asc bounds: $(field "$T/info.asc" bounds_m)"
field "$T/info.asc" crs | grep -qi "UTM zone 33N" && ok "asc: CRS from the .prj" || bad "asc crs: $(field "$T/info.asc" crs)"
field "$T/info.asc" height_m | grep -q "^min 0.0000 max 35.0000" && ok "asc: heights, row 0 = north" \
    || bad "asc heights: $(field "$T/info.asc" height_m)"

# --- round trip of the georeference through GeoTIFF ---------------------------
expect 0 "resample the asc to 1 m (back onto its grid)" "$TRAV" terrain resample "$T/g.asc" --cell 1 -o "$T/g1.tif"
info "$T/g1.tif"
# (GeoTIFF stores a CRS by its EPSG code when GDAL recognises it, so only the
# name before " (EPSG:...)" is compared)
crsname() { field "$1" crs | sed 's/ (EPSG:[0-9]*)$//'; }
[ "$(crsname "$T/info")" = "$(crsname "$T/info.asc")" ] && ok "round trip keeps the CRS" \
    || bad "round trip changed the CRS: '$(crsname "$T/info")' vs '$(crsname "$T/info.asc")'"
for key in nodes cell_m extent_m bounds_m; do
    [ "$(field "$T/info" $key)" = "$(field "$T/info.asc" $key)" ] && ok "round trip keeps $key" \
        || bad "round trip changed $key: '$(field "$T/info" $key)' vs '$(field "$T/info.asc" $key)'"
done
expect 0 "resample --coarse 1 m" "$TRAV" terrain resample "$T/g.asc" --cell 1 --coarse -o "$T/gc.tif"
info "$T/gc.tif"
[ "$(field "$T/info" nodes)" = "3 x 2" ] && ok "coarse 3 x 2" || bad "coarse nodes: $(field "$T/info" nodes)"
[ "$(crsname "$T/info")" = "$(crsname "$T/info.asc")" ] && ok "coarse keeps the CRS" || bad "coarse crs: $(field "$T/info" crs)"
[ "$(field "$T/info" extent_m | cut -d' ' -f1-4)" = "500000.5 500002.5 6400000.5 6400001.5" ] \
    && ok "coarse pixel centres" || bad "coarse extent: $(field "$T/info" extent_m)"
# exact float round trip: the CRC of a written terrain is the generator's
expect 0 "synthetic hill" "$TRAV" terrain synthetic hill --size 10 --cell 0.1 -o "$T/h.tif"
crc=$(sed -n 's/.*crc32 \([0-9a-f]*\).*/\1/p' "$T/out")
info "$T/h.tif"
[ -n "$crc" ] && [ "$(field "$T/info" crc32)" = "$crc" ] && ok "GeoTIFF heights are bit-exact" \
    || bad "crc32 $(field "$T/info" crc32) after writing, $crc before"
ls "$T" | grep -q '\.tmp\.' && bad "temporary files left behind" || ok "no temporary files left"
perm=$(stat -c %a "$T/h.tif")
[ "$perm" = "$(printf '%o' $((0666 & ~$(umask))))" ] && ok "output permissions follow umask ($perm)" || bad "permissions $perm"
# overwriting an existing file works (temp file + rename)
expect 0 "overwrite" "$TRAV" terrain synthetic step --size 10 --cell 0.1 -o "$T/h.tif"
info "$T/h.tif"
field "$T/info" height_m | grep -q "max 1.0000" && ok "overwritten" || bad "not overwritten"

# --- refused inputs -------------------------------------------------------------
printf 'ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\nNODATA_value -9999\n1.5 2 3\n4 -9999 6\n' >"$T/nd.asc"
expect 1 "nodata cell in an asc" "$TRAV" terrain info "$T/nd.asc"
err_has "1 nodata/NaN cell"
err_has "row 1, col 1"
printf 'ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1.5 2 nan\n4 5 6\n' >"$T/nan.asc"
expect 1 "NaN cell in an asc" "$TRAV" terrain info "$T/nan.asc"
err_has "row 0, col 2"
err_has "NaN"
expect 1 "resample refuses it too" "$TRAV" terrain resample "$T/nan.asc" --cell 2 -o "$T/x.tif"
printf 'ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ndx 1\ndy 0.5\n1 2 3\n4 5 6\n' >"$T/rect.asc"
expect 1 "non-square pixels" "$TRAV" terrain info "$T/rect.asc"
err_has "not square"
expect 0 "a terrain to damage" "$TRAV" terrain procedural --seed 3 --size 20 --cell 0.05 -o "$T/p.tif"
size=$(stat -c %s "$T/p.tif")
head -c $((size / 2)) "$T/p.tif" >"$T/trunc.tif"
expect 1 "truncated GeoTIFF" "$TRAV" terrain info "$T/trunc.tif"
err_has "trunc.tif"
head -c 200 "$T/p.tif" >"$T/trunc2.tif"
expect 1 "GeoTIFF cut inside the header" "$TRAV" terrain info "$T/trunc2.tif"
err_has "trunc2.tif"
{ head -c 8 "$T/p.tif"; head -c 5000 /dev/zero; } >"$T/zeros.tif"
expect 1 "GeoTIFF header followed by zeros" "$TRAV" terrain info "$T/zeros.tif"
printf 'this is not a raster at all\n' >"$T/junk.tif"
expect 1 "corrupt file" "$TRAV" terrain info "$T/junk.tif"
err_has "not a raster"
: >"$T/empty.tif"
expect 1 "empty file" "$TRAV" terrain info "$T/empty.tif"
err_has "empty"
expect 1 "missing file" "$TRAV" terrain info "$T/missing.tif"
err_has "No such file"
expect 1 "a directory" "$TRAV" terrain info "$T"
printf 'ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n' >"$T/short.asc"
expect 1 "asc with missing rows" "$TRAV" terrain info "$T/short.asc"
expect 1 "band that does not exist" "$TRAV" terrain info --band 2 "$T/p.tif"
err_has "band 2"
[ -z "$(cat "$T/err" | grep -v '^trav')" ] && ok "GDAL prints nothing of its own" || bad "stray GDAL output: $(cat "$T/err")"

if ((fails)); then echo "$fails check(s) failed"; exit 1; fi
echo "all raster CLI checks passed"
