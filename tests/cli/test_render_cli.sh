#!/usr/bin/env bash
# CLI tests of `trav render` (map, hillshade, panel): outputs are valid PNGs of
# the expected size, bad input exits 1 with a message, bad flags exit 2.
# Multi-band maps are built without GDAL's command-line tools: ESRI ASCII
# grids written with awk, stacked by a hand-written VRT with band descriptions
# as `trav sweep` writes them ("L h=0deg v=1.30").
set -uo pipefail
cd "$(dirname "$0")/../.."
. tests/cli/lib.sh
trap '[ -n "${KEEP:-}" ] || rm -rf "$tmp"' EXIT   # KEEP=1: keep the pictures
# A PNG's width and height from its IHDR.
png_size() {
    local b
    b=($(od -An -tu1 -j16 -N8 "$1"))
    echo "$(( (b[0] << 24) | (b[1] << 16) | (b[2] << 8) | b[3] )) $(( (b[4] << 24) | (b[5] << 16) | (b[6] << 8) | b[7] ))"
}
is_png() { [ "$(od -An -tx1 -N8 "$1" | tr -d ' \n')" = "89504e470d0a1a0a" ]; }
check_png() { # file description [W H]
    if [ -f "$1" ] && is_png "$1"; then
        if [ $# -ge 4 ]; then
            local s; s=$(png_size "$1")
            if [ "$s" = "$3 $4" ]; then ok "$2: PNG $s"; else bad "$2: PNG is $s, want $3 $4"; fi
        else ok "$2: PNG $(png_size "$1")"; fi
    else bad "$2: no PNG written"; fi
}

if ! $T terrain synthetic hill --size 40 --cell 0.5 -o "$tmp/hill.tif" >/dev/null 2>"$tmp/err"; then
    echo "cannot make a test terrain:"; cat "$tmp/err"; exit 1
fi

# --- hillshade ---------------------------------------------------------------
check "hillshade" 0 $T render hillshade "$tmp/hill.tif" -o "$tmp/hs.png"
check_png "$tmp/hs.png" "hillshade, one pixel per node" 81 81
check "hillshade --scale 2 --azimuth 90 --altitude 30" 0 \
    $T render hillshade "$tmp/hill.tif" --scale 2 --azimuth 90 --altitude 30 -o "$tmp/hs2.png"
check_png "$tmp/hs2.png" "hillshade at scale 2" 162 162
# Grey image: PNG colour type 0.
ct=$(od -An -tu1 -j25 -N1 "$tmp/hs.png" | tr -d ' ')
[ "$ct" = 0 ] && ok "hillshade is a grey PNG" || bad "hillshade colour type $ct, want 0"
check "hillshade with a title" 0 $T render hillshade "$tmp/hill.tif" --title "hill" -o "$tmp/hs3.png"
check_png "$tmp/hs3.png" "titled hillshade"

# --- map ---------------------------------------------------------------------
check "map of a DEM with hillshade" 0 \
    $T render map "$tmp/hill.tif" --hillshade "$tmp/hill.tif" --units m -o "$tmp/map.png"
check_png "$tmp/map.png" "map"
check "map --scale 3 --cmap gray --min 0 --max 2 --no-colorbar" 0 \
    $T render map "$tmp/hill.tif" --scale 3 --cmap gray --min 0 --max 2 --no-colorbar -o "$tmp/map3.png"
check_png "$tmp/map3.png" "map at scale 3"
w=$(png_size "$tmp/map3.png" | cut -d' ' -f1)
[ "$w" -ge 243 ] && [ "$w" -le 300 ] && ok "scale 3 map is $w px wide (243 px of map + margins)" \
    || bad "scale 3 map is $w px wide"

# --- multi-band maps (VRT of ASCII grids) ------------------------------------
N=40
asc() { # file awk-expression-of(i,j)
    { echo "ncols $N"; echo "nrows $N"; echo "xllcorner 0"; echo "yllcorner 0"
      echo "cellsize 1"; echo "NODATA_value -9999"
      awk -v n=$N "BEGIN { for (j = 0; j < n; j++) { s = \"\"; for (i = 0; i < n; i++) \
          s = s sprintf(\"%.4f \", $2); print s } }"; } > "$1"
}
asc "$tmp/L.asc" '(i == 3 && j == 3) ? -9999 : 0.05 + 0.9 * i / (n - 1)'
asc "$tmp/E.asc" '0.2 + 0.6 * j / (n - 1)'
asc "$tmp/A.asc" '0.1 * (i + j) / (2 * n)'
{
    echo "<VRTDataset rasterXSize=\"$N\" rasterYSize=\"$N\">"
    echo "  <GeoTransform>0, 1, 0, $N, 0, -1</GeoTransform>"
    b=0
    for m in L E A; do for h in 0 45 90 135 180 225 270 315; do
        b=$((b + 1))
        echo "  <VRTRasterBand dataType=\"Float32\" band=\"$b\">"
        echo "    <Description>$m h=${h}deg v=1.30</Description>"
        echo "    <NoDataValue>-9999</NoDataValue>"
        echo "    <SimpleSource><SourceFilename relativeToVRT=\"1\">$m.asc</SourceFilename>"
        echo "      <SourceBand>1</SourceBand></SimpleSource>"
        echo "  </VRTRasterBand>"
    done; done
    echo "</VRTDataset>"
} > "$tmp/maps.vrt"

check "map of band 1 (L, trav colours)" 0 $T render map "$tmp/maps.vrt" -o "$tmp/L.png"
check_png "$tmp/L.png" "L map"
check "map --band-name 'E h=90deg v=1.30' --heading 90" 0 \
    $T render map "$tmp/maps.vrt" --band-name "E h=90deg v=1.30" --heading 90 -o "$tmp/E.png"
check_png "$tmp/E.png" "E map"
check "map --band-name that does not exist" 1 \
    $T render map "$tmp/maps.vrt" --band-name "Q" -o "$tmp/x.png"
grep -q "no band named" "$tmp/err" && ok "message names the band" || bad "no band message"

# Paths: text and GeoJSON, with start/goal markers.
printf '# x,y\n5,5\n20,18\n35,35\n' > "$tmp/path.csv"
cat > "$tmp/path.geojson" <<'EOF'
{"type": "FeatureCollection", "features": [{"type": "Feature",
 "properties": {"cost": [1.0, 2.0]},
 "geometry": {"type": "LineString", "coordinates": [[5.0, 35.0], [20.5, 20.0], [35.0, 5.0]]}}]}
EOF
check "map with two paths and markers" 0 \
    $T render map "$tmp/maps.vrt" --path "$tmp/path.csv" --path "$tmp/path.geojson" \
    --start 5,5 --goal 35,35 -o "$tmp/paths.png"
check_png "$tmp/paths.png" "map with paths"
# The legend names the paths: GeoJSON "name", else trav plan's cost_kind (and
# the turning radius of a heading-aware path), else the file's stem.
grep -qF 'legend: "path.csv", "path.geojson", "start", "goal"' "$tmp/err" \
    && ok "legend: file names (equal stems)" || bad "legend names: $(cat "$tmp/err")"
cat > "$tmp/plan.geojson" <<'EOF'
{"type": "FeatureCollection",
 "crs": {"type": "name", "properties": {"name": "EPSG:32628"}},
 "features": [
  {"type": "Feature", "geometry": {"type": "LineString", "coordinates": [[5, 5], [35, 35]]},
   "properties": {"cost_kind": "paper", "planner": "dijkstra", "L": [1, 0.5]}},
  {"type": "Feature", "properties": {"cost_kind": "locomotion", "planner": "astar"},
   "geometry": {"type": "LineString", "coordinates": [[5, 6], [34, 35]]}}]}
EOF
cat > "$tmp/turn.geojson" <<'EOF'
{"type": "Feature", "properties": {"cost_kind": "paper", "planner": "heading-aware", "turn_radius_m": 6.72779},
 "geometry": {"type": "LineString", "coordinates": [[6, 5], [35, 34]]}}
EOF
cat > "$tmp/named.geojson" <<'EOF'
{"type": "FeatureCollection", "features": [{"type": "Feature",
 "properties": {"name": "ridge route, 45\u00b0 \"east\""},
 "geometry": {"type": "LineString", "coordinates": [[5, 30], [30, 5]]}}]}
EOF
check "map with paths from trav plan (legend)" 0 \
    $T render map "$tmp/maps.vrt" --path "$tmp/plan.geojson" --path "$tmp/turn.geojson" \
    --path "$tmp/named.geojson" --start 5,5 --goal 35,35 -o "$tmp/legend.png"
check_png "$tmp/legend.png" "map with a legend"
want='legend: "paper cost", "locomotion cost", "paper cost, turning radius 6.7 m", "ridge route, 45° "east"", "start", "goal"'
grep -qF "$want" "$tmp/err" && ok "legend: cost names, turning radius, GeoJSON name, markers" \
    || bad "legend names: $(cat "$tmp/err")"
check "the same with --no-legend" 0 \
    $T render map "$tmp/maps.vrt" --path "$tmp/plan.geojson" --path "$tmp/turn.geojson" \
    --path "$tmp/named.geojson" --start 5,5 --goal 35,35 --no-legend -o "$tmp/nolegend.png"
h1=$(png_size "$tmp/legend.png" | cut -d' ' -f2); h0=$(png_size "$tmp/nolegend.png" | cut -d' ' -f2)
[ "$h1" -gt "$h0" ] && ok "the legend adds rows under the map ($h0 -> $h1 px)" \
    || bad "legend: $h1 px tall, without it $h0"
grep -q legend "$tmp/err" && bad "--no-legend still reports a legend" || ok "--no-legend: none"
# plan.geojson holds two features: two paths, so a legend.
check "one file of two features" 0 $T render map "$tmp/maps.vrt" --path "$tmp/plan.geojson" -o "$tmp/x1.png"
grep -q 'legend: "paper cost", "locomotion cost"$' "$tmp/err" && ok "two features of one file: a legend" \
    || bad "two features: $(cat "$tmp/err")"
check "a single path" 0 $T render map "$tmp/maps.vrt" --path "$tmp/turn.geojson" -o "$tmp/x1.png"
grep -q legend "$tmp/err" && bad "a legend for one path" || ok "no legend for one path"
# Equal names get the file's stem.
cp "$tmp/turn.geojson" "$tmp/turn2.geojson"
check "two paths of the same cost" 0 \
    $T render map "$tmp/maps.vrt" --path "$tmp/turn.geojson" --path "$tmp/turn2.geojson" -o "$tmp/x1.png"
grep -qF '"paper cost, turning radius 6.7 m (turn)", "paper cost, turning radius 6.7 m (turn2)"' "$tmp/err" \
    && ok "equal names told apart by the file" || bad "equal names: $(cat "$tmp/err")"
rm -f "$tmp/x1.png"

# Scale bar and north arrow (on by default) take a strip under the map.
check "map --no-scale-bar --no-north" 0 \
    $T render map "$tmp/maps.vrt" --no-scale-bar --no-north -o "$tmp/bare.png"
hb=$(png_size "$tmp/bare.png" | cut -d' ' -f2); hd=$(png_size "$tmp/L.png" | cut -d' ' -f2)
[ "$hd" -gt "$hb" ] && ok "scale bar and north arrow under the map ($hb -> $hd px)" \
    || bad "scale bar strip: $hd px tall, without $hb"
check "map --no-scale-bar" 0 $T render map "$tmp/maps.vrt" --no-scale-bar -o "$tmp/nosb.png"
check "map --no-north" 0 $T render map "$tmp/maps.vrt" --no-north -o "$tmp/non.png"
check_png "$tmp/nosb.png" "map without scale bar"
check_png "$tmp/non.png" "map without north arrow"
for f in nosb non; do
    h=$(png_size "$tmp/$f.png" | cut -d' ' -f2)
    [ "$h" -le "$hd" ] && [ "$h" -gt "$hb" ] && ok "$f: $h px tall, between $hb and $hd" \
        || bad "$f: $h px tall, want $hb < h <= $hd"
done
cmp -s "$tmp/nosb.png" "$tmp/L.png" && bad "--no-scale-bar changed nothing" || ok "--no-scale-bar changes the picture"
cmp -s "$tmp/non.png" "$tmp/L.png" && bad "--no-north changed nothing" || ok "--no-north changes the picture"
check "titled hillshade --no-scale-bar --no-north" 0 \
    $T render hillshade "$tmp/hill.tif" --title "hill" --no-scale-bar --no-north -o "$tmp/hs4.png"
h4=$(png_size "$tmp/hs4.png" | cut -d' ' -f2); h3=$(png_size "$tmp/hs3.png" | cut -d' ' -f2)
[ "$h3" -gt "$h4" ] && ok "titled hillshade has a scale bar by default" || bad "hillshade: $h3 vs $h4 px"

# Units on the colour bar from the measure letter; --units '' for none.
check "E map without a caption" 0 \
    $T render map "$tmp/maps.vrt" --band-name "E h=90deg v=1.30" --heading 90 --units "" -o "$tmp/E0.png"
we=$(png_size "$tmp/E.png" | cut -d' ' -f1); w0=$(png_size "$tmp/E0.png" | cut -d' ' -f1)
[ "$we" -gt "$w0" ] && ok "E map: units along the colour bar ($w0 -> $we px wide)" \
    || bad "E units: $we px wide, without $w0"
check "map --units m (short: above the bar)" 0 $T render map "$tmp/maps.vrt" --units m -o "$tmp/Lm.png"
wm=$(png_size "$tmp/Lm.png" | cut -d' ' -f1); wl=$(png_size "$tmp/L.png" | cut -d' ' -f1)
[ "$wl" -gt "$wm" ] && ok "L map: the L caption along the bar is wider than 'm' above it" \
    || bad "L units: $wl px wide, with 'm' $wm"

check "missing path file" 1 $T render map "$tmp/maps.vrt" --path "$tmp/nope.csv" -o "$tmp/x.png"
printf 'nothing here\n' > "$tmp/empty.csv"
check "path file without points" 1 $T render map "$tmp/maps.vrt" --path "$tmp/empty.csv" -o "$tmp/x.png"

# Panels.
check "panel --select 'L ' (8 headings, arrows from descriptions)" 0 \
    $T render panel "$tmp/maps.vrt" --select "L " --cols 4 -o "$tmp/panel.png"
check_png "$tmp/panel.png" "L panel"
check "panel --cost (paper cost per heading) with hillshade" 0 \
    $T render panel "$tmp/maps.vrt" --cost --hillshade "$tmp/hill.tif" -o "$tmp/cost.png"
check_png "$tmp/cost.png" "cost panel"
check "panel --bands 1,9,17 --headings 0,0,0 --cmap viridis" 0 \
    $T render panel "$tmp/maps.vrt" --bands 1,9,17 --headings 0,0,0 --cmap viridis -o "$tmp/p3.png"
check_png "$tmp/p3.png" "3-band panel"
check "panel --cost --no-scale-bar --no-north" 0 \
    $T render panel "$tmp/maps.vrt" --cost --hillshade "$tmp/hill.tif" --no-scale-bar --no-north -o "$tmp/cost0.png"
hc=$(png_size "$tmp/cost.png" | cut -d' ' -f2); hc0=$(png_size "$tmp/cost0.png" | cut -d' ' -f2)
[ "$hc" -gt "$hc0" ] && ok "panel: one scale bar strip under the grid ($hc0 -> $hc px)" \
    || bad "panel scale bar: $hc vs $hc0 px"
check "panel --cost --units ''" 0 \
    $T render panel "$tmp/maps.vrt" --cost --hillshade "$tmp/hill.tif" --units "" -o "$tmp/cost1.png"
wc=$(png_size "$tmp/cost.png" | cut -d' ' -f1); wc1=$(png_size "$tmp/cost1.png" | cut -d' ' -f1)
[ "$wc" -gt "$wc1" ] && ok "panel: the cost caption on the shared colour bar" \
    || bad "panel units: $wc vs $wc1 px"
check "panel of mixed measures" 0 \
    $T render panel "$tmp/maps.vrt" --bands 1,9 --units "" -o "$tmp/mix0.png"
check "panel of mixed measures, default caption" 0 \
    $T render panel "$tmp/maps.vrt" --bands 1,9 -o "$tmp/mix.png"
cmp -s "$tmp/mix.png" "$tmp/mix0.png" && ok "mixed measures: no units on the shared bar" \
    || bad "mixed measures got a caption"
check "panel --bands out of range" 1 $T render panel "$tmp/maps.vrt" --bands 1,99 -o "$tmp/x.png"
grep -q "out of range" "$tmp/err" && ok "message says out of range" || bad "no range message"
check "panel --headings count mismatch" 2 \
    $T render panel "$tmp/maps.vrt" --bands 1,2 --headings 0 -o "$tmp/x.png"
check "panel --select with no match" 1 $T render panel "$tmp/maps.vrt" --select "Z" -o "$tmp/x.png"
check "panel --cost on a DEM" 1 $T render panel "$tmp/hill.tif" --cost -o "$tmp/x.png"

# --- bad input: exit 1 -------------------------------------------------------
check "missing raster" 1 $T render map "$tmp/none.tif" -o "$tmp/x.png"
check "band out of range" 1 $T render map "$tmp/hill.tif" --band 2 -o "$tmp/x.png"
grep -q "out of range" "$tmp/err" && ok "message says out of range" || bad "no range message"
printf 'this is not a raster' > "$tmp/junk.tif"
check "corrupt raster" 1 $T render map "$tmp/junk.tif" -o "$tmp/x.png"
check "hillshade of a corrupt raster" 1 $T render hillshade "$tmp/junk.tif" -o "$tmp/x.png"
check "unwritable output" 1 $T render map "$tmp/hill.tif" -o "$tmp/no/such/dir/x.png"
grep -q "x.png" "$tmp/err" && ok "message names the output" || bad "no output name in message"
check "missing hillshade DEM" 1 $T render map "$tmp/hill.tif" --hillshade "$tmp/none.tif" -o "$tmp/x.png"
[ ! -e "$tmp/x.png" ] && ok "no output after failures" || bad "an output was left behind"
ls "$tmp" | has '\.tmp\.' && bad "temporary file left behind" || ok "no temporary files"

# --- bad flags: exit 2 -------------------------------------------------------
check "no subcommand" 2 $T render
check "unknown subcommand" 2 $T render plot "$tmp/hill.tif" -o "$tmp/x.png"
check "unknown option" 2 $T render map "$tmp/hill.tif" --bogus -o "$tmp/x.png"
check "missing -o" 2 $T render map "$tmp/hill.tif"
check "missing input" 2 $T render map -o "$tmp/x.png"
check "two inputs" 2 $T render map "$tmp/hill.tif" "$tmp/hill.tif" -o "$tmp/x.png"
check "unknown colour map" 2 $T render map "$tmp/hill.tif" --cmap jet -o "$tmp/x.png"
grep -q "jet" "$tmp/err" && ok "message names the map" || bad "no cmap name in message"
check "--scale 0" 2 $T render map "$tmp/hill.tif" --scale 0 -o "$tmp/x.png"
check "--min >= --max" 2 $T render map "$tmp/hill.tif" --min 1 --max 0 -o "$tmp/x.png"
check "--max nan" 2 $T render map "$tmp/hill.tif" --max nan -o "$tmp/x.png"
check "--log with --min 0" 2 $T render map "$tmp/hill.tif" --log --min 0 -o "$tmp/x.png"
check "--altitude 0" 2 $T render hillshade "$tmp/hill.tif" --altitude 0 -o "$tmp/x.png"
check "--band and --band-name" 2 $T render map "$tmp/hill.tif" --band 1 --band-name x -o "$tmp/x.png"
check "--bands on map" 2 $T render map "$tmp/hill.tif" --bands 1 -o "$tmp/x.png"
check "--cmap on hillshade" 2 $T render hillshade "$tmp/hill.tif" --cmap gray -o "$tmp/x.png"
check "--shade-mode bogus" 2 $T render map "$tmp/hill.tif" --shade-mode screen -o "$tmp/x.png"
check "--no-legend on panel" 2 $T render panel "$tmp/hill.tif" --no-legend -o "$tmp/x.png"
check "--no-legend on hillshade" 2 $T render hillshade "$tmp/hill.tif" --no-legend -o "$tmp/x.png"
check "--no-north on 3d" 2 $T render 3d "$tmp/hill.tif" --no-north -o "$tmp/x.png"
check "--band with no value" 2 $T render map "$tmp/hill.tif" -o "$tmp/x.png" --band
check "--help" 0 $T render --help
grep -q "usage: trav render" "$tmp/out" && ok "--help on stdout" || bad "no usage on stdout"
check "map --help" 0 $T render map --help

echo
if ((fail)); then echo "test_render_cli: failed"; exit 1; fi
echo "test_render_cli: all passed"
