#!/usr/bin/env bash
# CLI tests of `trav render` (map, hillshade, panel): outputs are valid PNGs of
# the expected size, bad input exits 1 with a message, bad flags exit 2.
# Multi-band maps are built without GDAL's command-line tools: ESRI ASCII
# grids written with awk, stacked by a hand-written VRT with band descriptions
# as `trav sweep` writes them ("L h=0deg v=1.30").
set -uo pipefail
# grep -q under pipefail: grep quitting early kills the producer with SIGPIPE and
# fails the pipeline; has reads all its input.
has() { grep "$@" >/dev/null; }
cd "$(dirname "$0")/../.."
TRAV=${TRAV:-./bin/trav}
T=$(mktemp -d)
trap '[ -n "${KEEP:-}" ] || rm -rf "$T"' EXIT
fails=0
ok() { echo "ok   $*"; }
bad() { echo "FAIL $*"; fails=$((fails + 1)); }

# expect RC DESCRIPTION COMMAND... : run, compare the exit code.
expect() {
    local want=$1 what=$2; shift 2
    "$@" >"$T/out" 2>"$T/err"
    local rc=$?
    if [ "$rc" = "$want" ]; then ok "$what (exit $rc)"; else
        bad "$what: exit $rc, want $want"; sed 's/^/     /' "$T/err" | head -5; fi
}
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

if ! $TRAV terrain synthetic hill --size 40 --cell 0.5 -o "$T/hill.tif" >/dev/null 2>"$T/err"; then
    echo "cannot make a test terrain:"; cat "$T/err"; exit 1
fi

# --- hillshade ---------------------------------------------------------------
expect 0 "hillshade" $TRAV render hillshade "$T/hill.tif" -o "$T/hs.png"
check_png "$T/hs.png" "hillshade, one pixel per node" 81 81
expect 0 "hillshade --scale 2 --azimuth 90 --altitude 30" \
    $TRAV render hillshade "$T/hill.tif" --scale 2 --azimuth 90 --altitude 30 -o "$T/hs2.png"
check_png "$T/hs2.png" "hillshade at scale 2" 162 162
# Grey image: PNG colour type 0.
ct=$(od -An -tu1 -j25 -N1 "$T/hs.png" | tr -d ' ')
[ "$ct" = 0 ] && ok "hillshade is a grey PNG" || bad "hillshade colour type $ct, want 0"
expect 0 "hillshade with a title" $TRAV render hillshade "$T/hill.tif" --title "hill" -o "$T/hs3.png"
check_png "$T/hs3.png" "titled hillshade"

# --- map ---------------------------------------------------------------------
expect 0 "map of a DEM with hillshade" \
    $TRAV render map "$T/hill.tif" --hillshade "$T/hill.tif" --units m -o "$T/map.png"
check_png "$T/map.png" "map"
expect 0 "map --scale 3 --cmap gray --min 0 --max 2 --no-colorbar" \
    $TRAV render map "$T/hill.tif" --scale 3 --cmap gray --min 0 --max 2 --no-colorbar -o "$T/map3.png"
check_png "$T/map3.png" "map at scale 3"
w=$(png_size "$T/map3.png" | cut -d' ' -f1)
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
asc "$T/L.asc" '(i == 3 && j == 3) ? -9999 : 0.05 + 0.9 * i / (n - 1)'
asc "$T/E.asc" '0.2 + 0.6 * j / (n - 1)'
asc "$T/A.asc" '0.1 * (i + j) / (2 * n)'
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
} > "$T/maps.vrt"

expect 0 "map of band 1 (L, trav colours)" $TRAV render map "$T/maps.vrt" -o "$T/L.png"
check_png "$T/L.png" "L map"
expect 0 "map --band-name 'E h=90deg v=1.30' --heading 90" \
    $TRAV render map "$T/maps.vrt" --band-name "E h=90deg v=1.30" --heading 90 -o "$T/E.png"
check_png "$T/E.png" "E map"
expect 1 "map --band-name that does not exist" \
    $TRAV render map "$T/maps.vrt" --band-name "Q" -o "$T/x.png"
grep -q "no band named" "$T/err" && ok "message names the band" || bad "no band message"

# Paths: text and GeoJSON, with start/goal markers.
printf '# x,y\n5,5\n20,18\n35,35\n' > "$T/path.csv"
cat > "$T/path.geojson" <<'EOF'
{"type": "FeatureCollection", "features": [{"type": "Feature",
 "properties": {"cost": [1.0, 2.0]},
 "geometry": {"type": "LineString", "coordinates": [[5.0, 35.0], [20.5, 20.0], [35.0, 5.0]]}}]}
EOF
expect 0 "map with two paths and markers" \
    $TRAV render map "$T/maps.vrt" --path "$T/path.csv" --path "$T/path.geojson" \
    --start 5,5 --goal 35,35 -o "$T/paths.png"
check_png "$T/paths.png" "map with paths"
# The legend names the paths: GeoJSON "name", else trav plan's cost_kind (and
# the turning radius of a heading-aware path), else the file's stem.
grep -qF 'legend: "path.csv", "path.geojson", "start", "goal"' "$T/err" \
    && ok "legend: file names (equal stems)" || bad "legend names: $(cat "$T/err")"
cat > "$T/plan.geojson" <<'EOF'
{"type": "FeatureCollection",
 "crs": {"type": "name", "properties": {"name": "EPSG:32628"}},
 "features": [
  {"type": "Feature", "geometry": {"type": "LineString", "coordinates": [[5, 5], [35, 35]]},
   "properties": {"cost_kind": "paper", "planner": "dijkstra", "L": [1, 0.5]}},
  {"type": "Feature", "properties": {"cost_kind": "locomotion", "planner": "astar"},
   "geometry": {"type": "LineString", "coordinates": [[5, 6], [34, 35]]}}]}
EOF
cat > "$T/turn.geojson" <<'EOF'
{"type": "Feature", "properties": {"cost_kind": "paper", "planner": "heading-aware", "turn_radius_m": 6.72779},
 "geometry": {"type": "LineString", "coordinates": [[6, 5], [35, 34]]}}
EOF
cat > "$T/named.geojson" <<'EOF'
{"type": "FeatureCollection", "features": [{"type": "Feature",
 "properties": {"name": "ridge route, 45\u00b0 \"east\""},
 "geometry": {"type": "LineString", "coordinates": [[5, 30], [30, 5]]}}]}
EOF
expect 0 "map with paths from trav plan (legend)" \
    $TRAV render map "$T/maps.vrt" --path "$T/plan.geojson" --path "$T/turn.geojson" \
    --path "$T/named.geojson" --start 5,5 --goal 35,35 -o "$T/legend.png"
check_png "$T/legend.png" "map with a legend"
want='legend: "paper cost", "locomotion cost", "paper cost, turning radius 6.7 m", "ridge route, 45° "east"", "start", "goal"'
grep -qF "$want" "$T/err" && ok "legend: cost names, turning radius, GeoJSON name, markers" \
    || bad "legend names: $(cat "$T/err")"
expect 0 "the same with --no-legend" \
    $TRAV render map "$T/maps.vrt" --path "$T/plan.geojson" --path "$T/turn.geojson" \
    --path "$T/named.geojson" --start 5,5 --goal 35,35 --no-legend -o "$T/nolegend.png"
h1=$(png_size "$T/legend.png" | cut -d' ' -f2); h0=$(png_size "$T/nolegend.png" | cut -d' ' -f2)
[ "$h1" -gt "$h0" ] && ok "the legend adds rows under the map ($h0 -> $h1 px)" \
    || bad "legend: $h1 px tall, without it $h0"
grep -q legend "$T/err" && bad "--no-legend still reports a legend" || ok "--no-legend: none"
# plan.geojson holds two features: two paths, so a legend.
expect 0 "one file of two features" $TRAV render map "$T/maps.vrt" --path "$T/plan.geojson" -o "$T/x1.png"
grep -q 'legend: "paper cost", "locomotion cost"$' "$T/err" && ok "two features of one file: a legend" \
    || bad "two features: $(cat "$T/err")"
expect 0 "a single path" $TRAV render map "$T/maps.vrt" --path "$T/turn.geojson" -o "$T/x1.png"
grep -q legend "$T/err" && bad "a legend for one path" || ok "no legend for one path"
# Equal names get the file's stem.
cp "$T/turn.geojson" "$T/turn2.geojson"
expect 0 "two paths of the same cost" \
    $TRAV render map "$T/maps.vrt" --path "$T/turn.geojson" --path "$T/turn2.geojson" -o "$T/x1.png"
grep -qF '"paper cost, turning radius 6.7 m (turn)", "paper cost, turning radius 6.7 m (turn2)"' "$T/err" \
    && ok "equal names told apart by the file" || bad "equal names: $(cat "$T/err")"
rm -f "$T/x1.png"

# Scale bar and north arrow (on by default) take a strip under the map.
expect 0 "map --no-scale-bar --no-north" \
    $TRAV render map "$T/maps.vrt" --no-scale-bar --no-north -o "$T/bare.png"
hb=$(png_size "$T/bare.png" | cut -d' ' -f2); hd=$(png_size "$T/L.png" | cut -d' ' -f2)
[ "$hd" -gt "$hb" ] && ok "scale bar and north arrow under the map ($hb -> $hd px)" \
    || bad "scale bar strip: $hd px tall, without $hb"
expect 0 "map --no-scale-bar" $TRAV render map "$T/maps.vrt" --no-scale-bar -o "$T/nosb.png"
expect 0 "map --no-north" $TRAV render map "$T/maps.vrt" --no-north -o "$T/non.png"
check_png "$T/nosb.png" "map without scale bar"
check_png "$T/non.png" "map without north arrow"
for f in nosb non; do
    h=$(png_size "$T/$f.png" | cut -d' ' -f2)
    [ "$h" -le "$hd" ] && [ "$h" -gt "$hb" ] && ok "$f: $h px tall, between $hb and $hd" \
        || bad "$f: $h px tall, want $hb < h <= $hd"
done
cmp -s "$T/nosb.png" "$T/L.png" && bad "--no-scale-bar changed nothing" || ok "--no-scale-bar changes the picture"
cmp -s "$T/non.png" "$T/L.png" && bad "--no-north changed nothing" || ok "--no-north changes the picture"
expect 0 "titled hillshade --no-scale-bar --no-north" \
    $TRAV render hillshade "$T/hill.tif" --title "hill" --no-scale-bar --no-north -o "$T/hs4.png"
h4=$(png_size "$T/hs4.png" | cut -d' ' -f2); h3=$(png_size "$T/hs3.png" | cut -d' ' -f2)
[ "$h3" -gt "$h4" ] && ok "titled hillshade has a scale bar by default" || bad "hillshade: $h3 vs $h4 px"

# Units on the colour bar from the measure letter; --units '' for none.
expect 0 "E map without a caption" \
    $TRAV render map "$T/maps.vrt" --band-name "E h=90deg v=1.30" --heading 90 --units "" -o "$T/E0.png"
we=$(png_size "$T/E.png" | cut -d' ' -f1); w0=$(png_size "$T/E0.png" | cut -d' ' -f1)
[ "$we" -gt "$w0" ] && ok "E map: units along the colour bar ($w0 -> $we px wide)" \
    || bad "E units: $we px wide, without $w0"
expect 0 "map --units m (short: above the bar)" $TRAV render map "$T/maps.vrt" --units m -o "$T/Lm.png"
wm=$(png_size "$T/Lm.png" | cut -d' ' -f1); wl=$(png_size "$T/L.png" | cut -d' ' -f1)
[ "$wl" -gt "$wm" ] && ok "L map: the L caption along the bar is wider than 'm' above it" \
    || bad "L units: $wl px wide, with 'm' $wm"

expect 1 "missing path file" $TRAV render map "$T/maps.vrt" --path "$T/nope.csv" -o "$T/x.png"
printf 'nothing here\n' > "$T/empty.csv"
expect 1 "path file without points" $TRAV render map "$T/maps.vrt" --path "$T/empty.csv" -o "$T/x.png"

# Panels.
expect 0 "panel --select 'L ' (8 headings, arrows from descriptions)" \
    $TRAV render panel "$T/maps.vrt" --select "L " --cols 4 -o "$T/panel.png"
check_png "$T/panel.png" "L panel"
expect 0 "panel --cost (paper cost per heading) with hillshade" \
    $TRAV render panel "$T/maps.vrt" --cost --hillshade "$T/hill.tif" -o "$T/cost.png"
check_png "$T/cost.png" "cost panel"
expect 0 "panel --bands 1,9,17 --headings 0,0,0 --cmap viridis" \
    $TRAV render panel "$T/maps.vrt" --bands 1,9,17 --headings 0,0,0 --cmap viridis -o "$T/p3.png"
check_png "$T/p3.png" "3-band panel"
expect 0 "panel --cost --no-scale-bar --no-north" \
    $TRAV render panel "$T/maps.vrt" --cost --hillshade "$T/hill.tif" --no-scale-bar --no-north -o "$T/cost0.png"
hc=$(png_size "$T/cost.png" | cut -d' ' -f2); hc0=$(png_size "$T/cost0.png" | cut -d' ' -f2)
[ "$hc" -gt "$hc0" ] && ok "panel: one scale bar strip under the grid ($hc0 -> $hc px)" \
    || bad "panel scale bar: $hc vs $hc0 px"
expect 0 "panel --cost --units ''" \
    $TRAV render panel "$T/maps.vrt" --cost --hillshade "$T/hill.tif" --units "" -o "$T/cost1.png"
wc=$(png_size "$T/cost.png" | cut -d' ' -f1); wc1=$(png_size "$T/cost1.png" | cut -d' ' -f1)
[ "$wc" -gt "$wc1" ] && ok "panel: the cost caption on the shared colour bar" \
    || bad "panel units: $wc vs $wc1 px"
expect 0 "panel of mixed measures" \
    $TRAV render panel "$T/maps.vrt" --bands 1,9 --units "" -o "$T/mix0.png"
expect 0 "panel of mixed measures, default caption" \
    $TRAV render panel "$T/maps.vrt" --bands 1,9 -o "$T/mix.png"
cmp -s "$T/mix.png" "$T/mix0.png" && ok "mixed measures: no units on the shared bar" \
    || bad "mixed measures got a caption"
expect 1 "panel --bands out of range" $TRAV render panel "$T/maps.vrt" --bands 1,99 -o "$T/x.png"
grep -q "out of range" "$T/err" && ok "message says out of range" || bad "no range message"
expect 2 "panel --headings count mismatch" \
    $TRAV render panel "$T/maps.vrt" --bands 1,2 --headings 0 -o "$T/x.png"
expect 1 "panel --select with no match" $TRAV render panel "$T/maps.vrt" --select "Z" -o "$T/x.png"
expect 1 "panel --cost on a DEM" $TRAV render panel "$T/hill.tif" --cost -o "$T/x.png"

# --- bad input: exit 1 -------------------------------------------------------
expect 1 "missing raster" $TRAV render map "$T/none.tif" -o "$T/x.png"
expect 1 "band out of range" $TRAV render map "$T/hill.tif" --band 2 -o "$T/x.png"
grep -q "out of range" "$T/err" && ok "message says out of range" || bad "no range message"
printf 'this is not a raster' > "$T/junk.tif"
expect 1 "corrupt raster" $TRAV render map "$T/junk.tif" -o "$T/x.png"
expect 1 "hillshade of a corrupt raster" $TRAV render hillshade "$T/junk.tif" -o "$T/x.png"
expect 1 "unwritable output" $TRAV render map "$T/hill.tif" -o "$T/no/such/dir/x.png"
grep -q "x.png" "$T/err" && ok "message names the output" || bad "no output name in message"
expect 1 "missing hillshade DEM" $TRAV render map "$T/hill.tif" --hillshade "$T/none.tif" -o "$T/x.png"
[ ! -e "$T/x.png" ] && ok "no output after failures" || bad "an output was left behind"
ls "$T" | has '\.tmp\.' && bad "temporary file left behind" || ok "no temporary files"

# --- bad flags: exit 2 -------------------------------------------------------
expect 2 "no subcommand" $TRAV render
expect 2 "unknown subcommand" $TRAV render plot "$T/hill.tif" -o "$T/x.png"
expect 2 "unknown option" $TRAV render map "$T/hill.tif" --bogus -o "$T/x.png"
expect 2 "missing -o" $TRAV render map "$T/hill.tif"
expect 2 "missing input" $TRAV render map -o "$T/x.png"
expect 2 "two inputs" $TRAV render map "$T/hill.tif" "$T/hill.tif" -o "$T/x.png"
expect 2 "unknown colour map" $TRAV render map "$T/hill.tif" --cmap jet -o "$T/x.png"
grep -q "jet" "$T/err" && ok "message names the map" || bad "no cmap name in message"
expect 2 "--scale 0" $TRAV render map "$T/hill.tif" --scale 0 -o "$T/x.png"
expect 2 "--min >= --max" $TRAV render map "$T/hill.tif" --min 1 --max 0 -o "$T/x.png"
expect 2 "--max nan" $TRAV render map "$T/hill.tif" --max nan -o "$T/x.png"
expect 2 "--log with --min 0" $TRAV render map "$T/hill.tif" --log --min 0 -o "$T/x.png"
expect 2 "--altitude 0" $TRAV render hillshade "$T/hill.tif" --altitude 0 -o "$T/x.png"
expect 2 "--band and --band-name" $TRAV render map "$T/hill.tif" --band 1 --band-name x -o "$T/x.png"
expect 2 "--bands on map" $TRAV render map "$T/hill.tif" --bands 1 -o "$T/x.png"
expect 2 "--cmap on hillshade" $TRAV render hillshade "$T/hill.tif" --cmap gray -o "$T/x.png"
expect 2 "--shade-mode bogus" $TRAV render map "$T/hill.tif" --shade-mode screen -o "$T/x.png"
expect 2 "--no-legend on panel" $TRAV render panel "$T/hill.tif" --no-legend -o "$T/x.png"
expect 2 "--no-legend on hillshade" $TRAV render hillshade "$T/hill.tif" --no-legend -o "$T/x.png"
expect 2 "--no-north on 3d" $TRAV render 3d "$T/hill.tif" --no-north -o "$T/x.png"
expect 2 "--band with no value" $TRAV render map "$T/hill.tif" -o "$T/x.png" --band
expect 0 "--help" $TRAV render --help
grep -q "usage: trav render" "$T/out" && ok "--help on stdout" || bad "no usage on stdout"
expect 0 "map --help" $TRAV render map --help

echo
if ((fails)); then echo "test_render_cli: $fails failure(s)"; exit 1; fi
echo "test_render_cli: all passed"
