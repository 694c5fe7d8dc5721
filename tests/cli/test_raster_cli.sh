#!/usr/bin/env bash
# Raster I/O of the tools (tools/raster.c, through trav terrain info/resample):
# ESRI ASCII grids, georeference and CRS round trips, nodata/NaN cells,
# truncated, corrupt, empty and missing files.  Run from the repository root.
set -uo pipefail
# grep -q under pipefail: grep quitting early kills the producer with SIGPIPE and
# fails the pipeline; has reads all its input.
has() { grep "$@" >/dev/null; }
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
field "$T/info.asc" crs | has -i "UTM zone 33N" && ok "asc: CRS from the .prj" || bad "asc crs: $(field "$T/info.asc" crs)"
field "$T/info.asc" height_m | has "^min 0.0000 max 35.0000" && ok "asc: heights, row 0 = north" \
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
ls "$T" | has '\.tmp\.' && bad "temporary files left behind" || ok "no temporary files left"
perm=$(stat -c %a "$T/h.tif")
[ "$perm" = "$(printf '%o' $((0666 & ~$(umask))))" ] && ok "output permissions follow umask ($perm)" || bad "permissions $perm"
# overwriting an existing file works (temp file + rename)
expect 0 "overwrite" "$TRAV" terrain synthetic step --size 10 --cell 0.1 -o "$T/h.tif"
info "$T/h.tif"
field "$T/info" height_m | has "max 1.0000" && ok "overwritten" || bad "not overwritten"

# --- refused inputs -------------------------------------------------------------
printf 'ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\nNODATA_value -9999\n1.5 2 3\n4 -9999 6\n' >"$T/nd.asc"
expect 1 "nodata cell in an asc" "$TRAV" terrain resample "$T/nd.asc" --cell 2 -o "$T/x.tif"
err_has "1 nodata/NaN cell"
err_has "row 1, col 1"
printf 'ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1.5 2 nan\n4 5 6\n' >"$T/nan.asc"
expect 1 "NaN cell in an asc" "$TRAV" terrain resample "$T/nan.asc" --cell 2 -o "$T/x.tif"
err_has "row 0, col 2"
err_has "NaN"
# terrain info only shows a DEM: it counts the holes (test_nodata_view_cli.sh)
expect 0 "terrain info shows a DEM with holes" "$TRAV" terrain info "$T/nan.asc"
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

# --- DEM input checks (tools/raster.c raster_dem_*, docs/inputs.md) -------------
# Test DEMs as GDAL VRTs over raw little-endian values (no gdal-bin needed):
# int16 heights, an RGB orthophoto, 8-bit data, -9999 holes without a nodata
# tag, a spike, heights in feet, CRS in degrees or feet, no CRS, a coarse cell,
# several bands.  Every command that reads a terrain applies the same checks:
# trav sweep, trav sim collect / truth / drive.
W=tests/data/cnn/golden.trvw
sweep() { "$TRAV" sweep --weights "$W" --spacing 1 --headings 2 -q "$@"; }
python3 - "$T" <<'PY'
import struct, math, sys, os
d = sys.argv[1]
FMT = {"Float32": ("f", 4), "Int16": ("h", 2), "UInt16": ("H", 2), "Byte": ("B", 1)}
def dem(name, nx, ny, cell, fn, dtype="Float32", bands=1, srs="EPSG:32633", nodata=None,
        scale=None, unit=None, interp=None, x0=500000.0, ytop=6400000.0, descs=None):
    code, size = FMT[dtype]
    with open(os.path.join(d, name + ".raw"), "wb") as f:
        for b in range(bands):
            for j in range(ny):
                f.write(struct.pack("<%d%s" % (nx, code), *[fn(i, j, b) for i in range(nx)]))
    with open(os.path.join(d, name), "w") as f:
        f.write('<VRTDataset rasterXSize="%d" rasterYSize="%d">\n' % (nx, ny))
        if srs:
            f.write("<SRS>%s</SRS>\n" % srs)
        f.write("<GeoTransform>%r, %r, 0, %r, 0, %r</GeoTransform>\n" % (x0, cell, ytop, -cell))
        for b in range(bands):
            f.write('<VRTRasterBand dataType="%s" band="%d" subClass="VRTRawRasterBand">' % (dtype, b + 1))
            if descs: f.write("<Description>%s</Description>" % descs[b])
            if nodata is not None: f.write("<NoDataValue>%r</NoDataValue>" % nodata)
            if scale is not None: f.write("<Scale>%r</Scale>" % scale)
            if unit: f.write("<UnitType>%s</UnitType>" % unit)
            if interp: f.write("<ColorInterp>%s</ColorInterp>" % interp[b])
            f.write('<SourceFilename relativeToVRT="1">%s.raw</SourceFilename>'
                    "<ImageOffset>%d</ImageOffset><PixelOffset>%d</PixelOffset>"
                    "<LineOffset>%d</LineOffset><ByteOrder>LSB</ByteOrder></VRTRasterBand>\n"
                    % (name, b * nx * ny * size, size, nx * size))
        f.write("</VRTDataset>\n")
N = 121  # 12 m at 0.1 m
smooth = lambda i, j, b=0: 100.0 + 0.4 * math.sin(i * 0.05) + 0.3 * math.cos(j * 0.04)
dem("ok.vrt", N, N, 0.1, smooth)
dem("int16.vrt", N, N, 0.1, lambda i, j, b: int(round(smooth(i, j))), "Int16")
dem("int16cm.vrt", N, N, 0.1, lambda i, j, b: int(round(smooth(i, j) * 100)), "Int16", scale=0.01)
dem("rgb.vrt", N, N, 0.1, lambda i, j, b: (i * 3 + j + 40 * b) % 256, "Byte", bands=3, interp=["Red", "Green", "Blue"])
dem("byte.vrt", N, N, 0.1, lambda i, j, b: 100 + (i // 20), "Byte")
dem("hole9999.vrt", N, N, 0.1, lambda i, j, b: -9999.0 if (i, j) == (40, 30) else smooth(i, j))
dem("holes.vrt", N, N, 0.1, lambda i, j, b: -9999.0 if 58 <= i <= 61 and 60 <= j <= 62 else smooth(i, j), nodata=-9999)
dem("spike.vrt", N, N, 0.1, lambda i, j, b: smooth(i, j) + (150.0 if (i, j) == (70, 50) else 0.0))
dem("high.vrt", N, N, 0.1, lambda i, j, b: smooth(i, j) + 9500.0)
dem("geo.vrt", N, N, 1e-6, smooth, srs="EPSG:4326", x0=15.2, ytop=58.4)
dem("feet.vrt", N, N, 0.1, smooth, unit="ft")
dem("ftcrs.vrt", N, N, 0.3, smooth, srs="EPSG:2263", x0=980000.0, ytop=200000.0)
dem("local.vrt", N, N, 0.1, smooth, srs=None)
dem("coarse.vrt", 15, 15, 2.0, lambda i, j, b: 100.0 + 0.1 * i)
dem("bands2.vrt", N, N, 0.1, lambda i, j, b: smooth(i, j) + 10 * b, bands=2, descs=["dtm", "dsm"])
PY
expect 0 "a float32 DEM in UTM" sweep --terrain "$T/ok.vrt" -o "$T/m.tif"
[ ! -s "$T/err" ] && ok "no warning for a good DEM" || bad "unexpected warning: $(cat "$T/err")"
expect 0 "int16 heights: warned" sweep --terrain "$T/int16.vrt" -o "$T/m.tif"
err_has "warning: .*Int16 integers without a scale, quantised in steps of 1 m"
expect 0 "int16 heights in cm (scale 0.01): no warning" sweep --terrain "$T/int16cm.vrt" -o "$T/m2.tif"
[ ! -s "$T/err" ] && ok "no warning for centimetre steps" || bad "unexpected warning: $(cat "$T/err")"
expect 0 "the same DEM in float32" sweep --terrain "$T/ok.vrt" -o "$T/m1.tif"
"$TRAV" compare "$T/m1.tif" "$T/m2.tif" >"$T/cmp" 2>&1
grep -q "(0.0%)" "$T/cmp" && ok "the scale is applied (cm integers give the float32 maps)" \
    || bad "scaled heights: $(tail -1 "$T/cmp")"
expect 1 "RGB orthophoto refused" sweep --terrain "$T/rgb.vrt" -o "$T/x.tif"
err_has "is an image, not a DEM: 3 bands of Byte, band 1 is Red"
err_has "orthophoto"
expect 1 "RGB refused with --band too" sweep --terrain "$T/rgb.vrt" --band 2 -o "$T/x.tif"
err_has "not a DEM"
expect 1 "8-bit heights refused" sweep --terrain "$T/byte.vrt" -o "$T/x.tif"
err_has "band 1 holds 8-bit values (Byte)"
expect 1 "-9999 without a nodata tag refused" sweep --terrain "$T/hole9999.vrt" -o "$T/x.tif"
err_has "height -9999 m at row 30, col 40 (x 500004.050, y 6399996.950) is outside the plausible range \[-500, 9000\] m"
err_has "gdal_edit.py -a_nodata -9999"
expect 1 "... also with --nodata mask (untagged values are no holes)" sweep --terrain "$T/hole9999.vrt" --nodata mask -o "$T/x.tif"
err_has "plausible range"
expect 1 "heights above 9000 m refused" sweep --terrain "$T/high.vrt" -o "$T/x.tif"
err_has "height 9600.3 m at row 0, col 0"
expect 1 "a 150 m spike refused" sweep --terrain "$T/spike.vrt" -o "$T/x.tif"
err_has "the height jumps by 149.99 m between row 49, col 70 (x 500007.050, y 6399995.050, 99.75 m) and row 50, col 70"
expect 1 "tagged nodata refused by default" sweep --terrain "$T/holes.vrt" -o "$T/x.tif"
err_has "12 nodata/NaN cells (first at row 60, col 58, x 500005.850, y 6399993.950: nodata)"
err_has "or give --nodata mask"
expect 0 "tagged nodata with --nodata mask" sweep --terrain "$T/holes.vrt" --nodata mask -o "$T/okmask.tif"
expect 1 "EPSG:4326 refused" sweep --terrain "$T/geo.vrt" -o "$T/x.tif"
err_has "the CRS WGS 84 (EPSG:4326) is geographic"
err_has "gdalwarp -t_srs EPSG:32633 "
err_has "UTM zone 33N"
expect 0 "heights in feet: converted, with a warning" sweep --terrain "$T/feet.vrt" -o "$T/mft.tif"
err_has "band 1 holds heights in ft (unit 'ft'): converted to metres (x 0.3048)"
expect 1 "a CRS in US feet refused" sweep --terrain "$T/ftcrs.vrt" -o "$T/x.tif"
err_has "(EPSG:2263) measures in US survey foot"
expect 0 "no CRS: warned" sweep --terrain "$T/local.vrt" -o "$T/oklocal.tif"
err_has "warning: .*local.vrt has no CRS: .*the outputs will carry no CRS"
expect 0 "a 2 m cell: warned" sweep --terrain "$T/coarse.vrt" --spacing 2 -o "$T/okcoarse.tif"
err_has "warning: .*the cell of 2 m is much coarser than the 0.156 m spacing"
err_has "0.25 m or finer"
expect 1 "two bands without --band refused" sweep --terrain "$T/bands2.vrt" -o "$T/x.tif"
err_has "has 2 bands (1 'dtm', 2 'dsm'): say which one holds the heights with --band N"
expect 0 "two bands with --band 2" sweep --terrain "$T/bands2.vrt" --band 2 -o "$T/okb2.tif"
expect 1 "a band that does not exist" sweep --terrain "$T/bands2.vrt" --band 3 -o "$T/x.tif"
err_has "band 3 does not exist (the file has 2)"
# the simulation reads terrains through the same checks
expect 1 "sim truth refuses EPSG:4326" "$TRAV" sim truth -t "$T/geo.vrt" --spacing 4 -q -o "$T/x.tif"
err_has "is geographic"
expect 1 "sim collect refuses an orthophoto" "$TRAV" sim collect -t "$T/rgb.vrt" -d 1 -q -o "$T/x.trd"
err_has "not a DEM"
expect 1 "sim collect refuses several bands (no --band there)" "$TRAV" sim collect -t "$T/bands2.vrt" -d 1 -q -o "$T/x.trd"
err_has "extract it first, e.g. gdal_translate -b N"
expect 1 "sim truth refuses -9999 without a tag" "$TRAV" sim truth -t "$T/hole9999.vrt" --spacing 4 -q -o "$T/x.tif"
err_has "plausible range"
printf 'x,y\n6,6\n8,6\n' >"$T/p.csv"
expect 1 "sim drive refuses a spike" "$TRAV" sim drive -t "$T/spike.vrt" -p "$T/p.csv" -q -o "$T/x.csv"
err_has "jumps by"
expect 1 "sim truth refuses holes (no mask there)" "$TRAV" sim truth -t "$T/holes.vrt" --spacing 4 -q -o "$T/x.tif"
err_has "nodata/NaN cells"
if case " $("$TRAV" --version | sed -n 's/^features://p') " in *" bullet "*) true ;; *) false ;; esac; then
    expect 0 "sim truth warns about int16 heights" "$TRAV" sim truth -t "$T/int16.vrt" --spacing 6 -q -o "$T/t16.tif"
    err_has "quantised in steps of 1 m"
fi
ls "$T"/x.* >/dev/null 2>&1 && bad "refused inputs left outputs: $(ls "$T"/x.*)" || ok "refused inputs leave no output"

# --- provenance: every raster trav writes records the version and the command ----------
ver=$("$TRAV" version | sed -n 's/.*(libtrav \(.*\))$/\1/p')
"$TRAV" sweep --info "$T/g1.tif" >"$T/pinfo" 2>&1
grep -q "^  TRAV_VERSION=$ver$" "$T/pinfo" && grep -q "^  TRAV_COMMAND=.*trav terrain resample $T/g.asc --cell 1 -o $T/g1.tif$" "$T/pinfo" \
    && ok "terrain resample: TRAV_VERSION and TRAV_COMMAND" || bad "terrain provenance: $(cat "$T/pinfo")"
if [ -e "$T/t16.tif" ]; then
    "$TRAV" sweep --info "$T/t16.tif" >"$T/pinfo" 2>&1
    grep -q "^  TRAV_VERSION=$ver$" "$T/pinfo" && grep -q "^  TRAV_COMMAND=.*trav sim truth -t $T/int16.vrt --spacing 6 -q -o $T/t16.tif$" "$T/pinfo" \
        && ok "sim truth: TRAV_VERSION and TRAV_COMMAND" || bad "sim truth provenance: $(cat "$T/pinfo")"
fi

if ((fails)); then echo "$fails check(s) failed"; exit 1; fi
echo "all raster CLI checks passed"
