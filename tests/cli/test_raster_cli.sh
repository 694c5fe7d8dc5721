#!/usr/bin/env bash
# Raster I/O of the tools (tools/raster.c, through trav terrain info/resample):
# ESRI ASCII grids, georeference and CRS round trips, nodata/NaN cells,
# truncated, corrupt, empty and missing files.  Run from the repository root.
set -uo pipefail
. tests/cli/lib.sh
field() { sed -n "s/^$2: //p" "$1"; }
info() { "$T" terrain info "$1" >"$tmp/info" 2>"$tmp/info.err"; }
err_has() { grep -q -- "$1" "$tmp/err" && ok "message mentions '$1'" || bad "message lacks '$1': $(cat "$tmp/err")"; }

# --- an ESRI ASCII grid with a CRS (.prj sidecar) ---------------------------
# 6 x 4 pixels of 0.5 m, lower-left corner (500000, 6400000), a plane z = x_idx + 10 y_idx
cat >"$tmp/g.asc" <<'ASC'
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
cat >"$tmp/g.prj" <<'PRJ'
PROJCS["WGS_1984_UTM_Zone_33N",GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,298.257223563]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],PARAMETER["False_Easting",500000.0],PARAMETER["False_Northing",0.0],PARAMETER["Central_Meridian",15.0],PARAMETER["Scale_Factor",0.9996],PARAMETER["Latitude_Of_Origin",0.0],UNIT["Meter",1.0]]
PRJ
check "info on an ESRI ASCII grid" 0 "$T" terrain info "$tmp/g.asc"
cp "$tmp/out" "$tmp/info.asc"
[ "$(field "$tmp/info.asc" nodes)" = "6 x 4" ] && ok "asc: 6 x 4 nodes" || bad "asc nodes: $(field "$tmp/info.asc" nodes)"
[ "$(field "$tmp/info.asc" cell_m)" = "0.5" ] && ok "asc: cell 0.5" || bad "asc cell: $(field "$tmp/info.asc" cell_m)"
# pixel centres are the nodes: x 500000.25 .. 500002.75, y 6400000.25 .. 6400001.75
[ "$(field "$tmp/info.asc" extent_m | cut -d' ' -f1-4)" = "500000.25 500002.75 6400000.25 6400001.75" ] \
    && ok "asc: node extent = pixel centres" || bad "asc extent: $(field "$tmp/info.asc" extent_m)"
[ "$(field "$tmp/info.asc" bounds_m | cut -d' ' -f1-4)" = "500000 500003 6400000 6400002" ] \
    && ok "asc: pixel bounds" || bad "asc bounds: $(field "$tmp/info.asc" bounds_m)"
field "$tmp/info.asc" crs | has -i "UTM zone 33N" && ok "asc: CRS from the .prj" || bad "asc crs: $(field "$tmp/info.asc" crs)"
field "$tmp/info.asc" height_m | has "^min 0.0000 max 35.0000" && ok "asc: heights, row 0 = north" \
    || bad "asc heights: $(field "$tmp/info.asc" height_m)"

# --- round trip of the georeference through GeoTIFF ---------------------------
check "resample the asc to 1 m (back onto its grid)" 0 "$T" terrain resample "$tmp/g.asc" --cell 1 -o "$tmp/g1.tif"
info "$tmp/g1.tif"
# (GeoTIFF stores a CRS by its EPSG code when GDAL recognises it, so only the
# name before " (EPSG:...)" is compared)
crsname() { field "$1" crs | sed 's/ (EPSG:[0-9]*)$//'; }
[ "$(crsname "$tmp/info")" = "$(crsname "$tmp/info.asc")" ] && ok "round trip keeps the CRS" \
    || bad "round trip changed the CRS: '$(crsname "$tmp/info")' vs '$(crsname "$tmp/info.asc")'"
for key in nodes cell_m extent_m bounds_m; do
    [ "$(field "$tmp/info" $key)" = "$(field "$tmp/info.asc" $key)" ] && ok "round trip keeps $key" \
        || bad "round trip changed $key: '$(field "$tmp/info" $key)' vs '$(field "$tmp/info.asc" $key)'"
done
check "resample --coarse 1 m" 0 "$T" terrain resample "$tmp/g.asc" --cell 1 --coarse -o "$tmp/gc.tif"
info "$tmp/gc.tif"
[ "$(field "$tmp/info" nodes)" = "3 x 2" ] && ok "coarse 3 x 2" || bad "coarse nodes: $(field "$tmp/info" nodes)"
[ "$(crsname "$tmp/info")" = "$(crsname "$tmp/info.asc")" ] && ok "coarse keeps the CRS" || bad "coarse crs: $(field "$tmp/info" crs)"
[ "$(field "$tmp/info" extent_m | cut -d' ' -f1-4)" = "500000.5 500002.5 6400000.5 6400001.5" ] \
    && ok "coarse pixel centres" || bad "coarse extent: $(field "$tmp/info" extent_m)"
# exact float round trip: the CRC of a written terrain is the generator's
check "synthetic hill" 0 "$T" terrain synthetic hill --size 10 --cell 0.1 -o "$tmp/h.tif"
crc=$(sed -n 's/.*crc32 \([0-9a-f]*\).*/\1/p' "$tmp/out")
info "$tmp/h.tif"
[ -n "$crc" ] && [ "$(field "$tmp/info" crc32)" = "$crc" ] && ok "GeoTIFF heights are bit-exact" \
    || bad "crc32 $(field "$tmp/info" crc32) after writing, $crc before"
ls "$tmp" | has '\.tmp\.' && bad "temporary files left behind" || ok "no temporary files left"
perm=$(stat -c %a "$tmp/h.tif")
[ "$perm" = "$(printf '%o' $((0666 & ~$(umask))))" ] && ok "output permissions follow umask ($perm)" || bad "permissions $perm"
# overwriting an existing file works (temp file + rename)
check "overwrite" 0 "$T" terrain synthetic step --size 10 --cell 0.1 -o "$tmp/h.tif"
info "$tmp/h.tif"
field "$tmp/info" height_m | has "max 1.0000" && ok "overwritten" || bad "not overwritten"

# --- refused inputs -------------------------------------------------------------
printf 'ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\nNODATA_value -9999\n1.5 2 3\n4 -9999 6\n' >"$tmp/nd.asc"
check "nodata cell in an asc" 1 "$T" terrain resample "$tmp/nd.asc" --cell 2 -o "$tmp/x.tif"
err_has "1 nodata/NaN cell"
err_has "row 1, col 1"
printf 'ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1.5 2 nan\n4 5 6\n' >"$tmp/nan.asc"
check "NaN cell in an asc" 1 "$T" terrain resample "$tmp/nan.asc" --cell 2 -o "$tmp/x.tif"
err_has "row 0, col 2"
err_has "NaN"
# terrain info only shows a DEM: it counts the holes (test_nodata_view_cli.sh)
check "terrain info shows a DEM with holes" 0 "$T" terrain info "$tmp/nan.asc"
printf 'ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ndx 1\ndy 0.5\n1 2 3\n4 5 6\n' >"$tmp/rect.asc"
check "non-square pixels" 1 "$T" terrain info "$tmp/rect.asc"
err_has "not square"
check "a terrain to damage" 0 "$T" terrain procedural --seed 3 --size 20 --cell 0.05 -o "$tmp/p.tif"
size=$(stat -c %s "$tmp/p.tif")
head -c $((size / 2)) "$tmp/p.tif" >"$tmp/trunc.tif"
check "truncated GeoTIFF" 1 "$T" terrain info "$tmp/trunc.tif"
err_has "trunc.tif"
head -c 200 "$tmp/p.tif" >"$tmp/trunc2.tif"
check "GeoTIFF cut inside the header" 1 "$T" terrain info "$tmp/trunc2.tif"
err_has "trunc2.tif"
{ head -c 8 "$tmp/p.tif"; head -c 5000 /dev/zero; } >"$tmp/zeros.tif"
check "GeoTIFF header followed by zeros" 1 "$T" terrain info "$tmp/zeros.tif"
printf 'this is not a raster at all\n' >"$tmp/junk.tif"
check "corrupt file" 1 "$T" terrain info "$tmp/junk.tif"
err_has "not a raster"
: >"$tmp/empty.tif"
check "empty file" 1 "$T" terrain info "$tmp/empty.tif"
err_has "empty"
check "missing file" 1 "$T" terrain info "$tmp/missing.tif"
err_has "No such file"
check "a directory" 1 "$T" terrain info "$tmp"
printf 'ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n' >"$tmp/short.asc"
check "asc with missing rows" 1 "$T" terrain info "$tmp/short.asc"
check "band that does not exist" 1 "$T" terrain info --band 2 "$tmp/p.tif"
err_has "band 2"
[ -z "$(cat "$tmp/err" | grep -v '^trav')" ] && ok "GDAL prints nothing of its own" || bad "stray GDAL output: $(cat "$tmp/err")"

# --- DEM input checks (tools/raster.c raster_dem_*, docs/inputs.md) -------------
# Test DEMs as GDAL VRTs over raw little-endian values (no gdal-bin needed):
# int16 heights, an RGB orthophoto, 8-bit data, -9999 holes without a nodata
# tag, a spike, heights in feet, CRS in degrees or feet, no CRS, a coarse cell,
# several bands.  Every command that reads a terrain applies the same checks:
# trav sweep, trav sim collect / truth / drive.
W=tests/data/cnn/golden.trvw
sweep() { "$T" sweep --weights "$W" --spacing 1 --headings 2 -q "$@"; }
python3 - "$tmp" <<'PY'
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
check "a float32 DEM in UTM" 0 sweep --terrain "$tmp/ok.vrt" -o "$tmp/m.tif"
[ ! -s "$tmp/err" ] && ok "no warning for a good DEM" || bad "unexpected warning: $(cat "$tmp/err")"
check "int16 heights: warned" 0 sweep --terrain "$tmp/int16.vrt" -o "$tmp/m.tif"
err_has "warning: .*Int16 integers without a scale, quantised in steps of 1 m"
check "int16 heights in cm (scale 0.01): no warning" 0 sweep --terrain "$tmp/int16cm.vrt" -o "$tmp/m2.tif"
[ ! -s "$tmp/err" ] && ok "no warning for centimetre steps" || bad "unexpected warning: $(cat "$tmp/err")"
check "the same DEM in float32" 0 sweep --terrain "$tmp/ok.vrt" -o "$tmp/m1.tif"
"$T" compare "$tmp/m1.tif" "$tmp/m2.tif" >"$tmp/cmp" 2>&1
grep -q "(0.0%)" "$tmp/cmp" && ok "the scale is applied (cm integers give the float32 maps)" \
    || bad "scaled heights: $(tail -1 "$tmp/cmp")"
check "RGB orthophoto refused" 1 sweep --terrain "$tmp/rgb.vrt" -o "$tmp/x.tif"
err_has "is an image, not a DEM: 3 bands of Byte, band 1 is Red"
err_has "orthophoto"
check "RGB refused with --band too" 1 sweep --terrain "$tmp/rgb.vrt" --band 2 -o "$tmp/x.tif"
err_has "not a DEM"
check "8-bit heights refused" 1 sweep --terrain "$tmp/byte.vrt" -o "$tmp/x.tif"
err_has "band 1 holds 8-bit values (Byte)"
check "-9999 without a nodata tag refused" 1 sweep --terrain "$tmp/hole9999.vrt" -o "$tmp/x.tif"
err_has "height -9999 m at row 30, col 40 (x 500004.050, y 6399996.950) is outside the plausible range \[-500, 9000\] m"
err_has "gdal_edit.py -a_nodata -9999"
check "... also with --nodata mask (untagged values are no holes)" 1 sweep --terrain "$tmp/hole9999.vrt" --nodata mask -o "$tmp/x.tif"
err_has "plausible range"
check "heights above 9000 m refused" 1 sweep --terrain "$tmp/high.vrt" -o "$tmp/x.tif"
err_has "height 9600.3 m at row 0, col 0"
check "a 150 m spike refused" 1 sweep --terrain "$tmp/spike.vrt" -o "$tmp/x.tif"
err_has "the height jumps by 149.99 m between row 49, col 70 (x 500007.050, y 6399995.050, 99.75 m) and row 50, col 70"
check "tagged nodata refused by default" 1 sweep --terrain "$tmp/holes.vrt" -o "$tmp/x.tif"
err_has "12 nodata/NaN cells (first at row 60, col 58, x 500005.850, y 6399993.950: nodata)"
err_has "or give --nodata mask"
check "tagged nodata with --nodata mask" 0 sweep --terrain "$tmp/holes.vrt" --nodata mask -o "$tmp/okmask.tif"
check "EPSG:4326 refused" 1 sweep --terrain "$tmp/geo.vrt" -o "$tmp/x.tif"
err_has "the CRS WGS 84 (EPSG:4326) is geographic"
err_has "gdalwarp -t_srs EPSG:32633 "
err_has "UTM zone 33N"
check "heights in feet: converted, with a warning" 0 sweep --terrain "$tmp/feet.vrt" -o "$tmp/mft.tif"
err_has "band 1 holds heights in ft (unit 'ft'): converted to metres (x 0.3048)"
check "a CRS in US feet refused" 1 sweep --terrain "$tmp/ftcrs.vrt" -o "$tmp/x.tif"
err_has "(EPSG:2263) measures in US survey foot"
check "no CRS: warned" 0 sweep --terrain "$tmp/local.vrt" -o "$tmp/oklocal.tif"
err_has "warning: .*local.vrt has no CRS: .*the outputs will carry no CRS"
check "a 2 m cell: warned" 0 sweep --terrain "$tmp/coarse.vrt" --spacing 2 -o "$tmp/okcoarse.tif"
err_has "warning: .*the cell of 2 m is much coarser than the 0.156 m spacing"
err_has "0.25 m or finer"
check "two bands without --band refused" 1 sweep --terrain "$tmp/bands2.vrt" -o "$tmp/x.tif"
err_has "has 2 bands (1 'dtm', 2 'dsm'): say which one holds the heights with --band N"
check "two bands with --band 2" 0 sweep --terrain "$tmp/bands2.vrt" --band 2 -o "$tmp/okb2.tif"
check "a band that does not exist" 1 sweep --terrain "$tmp/bands2.vrt" --band 3 -o "$tmp/x.tif"
err_has "band 3 does not exist (the file has 2)"
# the simulation reads terrains through the same checks
check "sim truth refuses EPSG:4326" 1 "$T" sim truth -t "$tmp/geo.vrt" --spacing 4 -q -o "$tmp/x.tif"
err_has "is geographic"
check "sim collect refuses an orthophoto" 1 "$T" sim collect -t "$tmp/rgb.vrt" -d 1 -q -o "$tmp/x.trd"
err_has "not a DEM"
check "sim collect refuses several bands (no --band there)" 1 "$T" sim collect -t "$tmp/bands2.vrt" -d 1 -q -o "$tmp/x.trd"
err_has "extract it first, e.g. gdal_translate -b N"
check "sim truth refuses -9999 without a tag" 1 "$T" sim truth -t "$tmp/hole9999.vrt" --spacing 4 -q -o "$tmp/x.tif"
err_has "plausible range"
printf 'x,y\n6,6\n8,6\n' >"$tmp/p.csv"
check "sim drive refuses a spike" 1 "$T" sim drive -t "$tmp/spike.vrt" -p "$tmp/p.csv" -q -o "$tmp/x.csv"
err_has "jumps by"
check "sim truth refuses holes (no mask there)" 1 "$T" sim truth -t "$tmp/holes.vrt" --spacing 4 -q -o "$tmp/x.tif"
err_has "nodata/NaN cells"
if feature bullet; then
    check "sim truth warns about int16 heights" 0 "$T" sim truth -t "$tmp/int16.vrt" --spacing 4 -q -o "$tmp/t16.tif"
    err_has "quantised in steps of 1 m"
fi
ls "$tmp"/x.* >/dev/null 2>&1 && bad "refused inputs left outputs: $(ls "$tmp"/x.*)" || ok "refused inputs leave no output"

# --- provenance: every raster trav writes records the version and the command ----------
ver=$("$T" version | sed -n 's/.*(libtrav \(.*\))$/\1/p')
"$T" sweep --info "$tmp/g1.tif" >"$tmp/pinfo" 2>&1
grep -q "^  TRAV_VERSION=$ver$" "$tmp/pinfo" && grep -q "^  TRAV_COMMAND=.*trav terrain resample $tmp/g.asc --cell 1 -o $tmp/g1.tif$" "$tmp/pinfo" \
    && ok "terrain resample: TRAV_VERSION and TRAV_COMMAND" || bad "terrain provenance: $(cat "$tmp/pinfo")"
if [ -e "$tmp/t16.tif" ]; then
    "$T" sweep --info "$tmp/t16.tif" >"$tmp/pinfo" 2>&1
    grep -q "^  TRAV_VERSION=$ver$" "$tmp/pinfo" && grep -q "^  TRAV_COMMAND=.*trav sim truth -t $tmp/int16.vrt --spacing 4 -q -o $tmp/t16.tif$" "$tmp/pinfo" \
        && ok "sim truth: TRAV_VERSION and TRAV_COMMAND" || bad "sim truth provenance: $(cat "$tmp/pinfo")"
fi

if ((fail)); then echo "some raster CLI checks failed"; exit 1; fi
echo "all raster CLI checks passed"
