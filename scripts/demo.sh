#!/usr/bin/env bash
# make demo: the main job on a built-in default.
#   terrain (a real laser-scanned patch shipped in tests/data/real/)
#   -> traversability maps for 8 headings at 1.3 m/s (the shipped network)
#   -> optimal paths between two corners (paper cost, locomotion-only cost,
#      heading-aware planner with the forwarder's turning radius)
#   -> pictures (2D maps with colour bars, the 8-heading cost panel, a 3D render;
#      the std panel when the weights record their ensemble)
# into out/demo/.  Override: TERRAIN=DEM.tif WEIGHTS=W.trvw SPEED=1.3 SPACING=0.5 OUT=dir
set -euo pipefail
cd "$(dirname "$0")/.."
TERRAIN=${TERRAIN:-tests/data/real/hawaii_w01.tif}
WEIGHTS=${WEIGHTS:-weights/trav-default.trvw}
SPEED=${SPEED:-1.3}
SPACING=${SPACING:-0.5}
VEHICLE=${VEHICLE:-vehicles/forwarder.ini}
OUT=${OUT:-out/demo}
T=./bin/trav
mkdir -p "$OUT"
start_all=$(date +%s.%N)
step() { # name, command...
    local name=$1; shift
    local t0; t0=$(date +%s.%N)
    if ! "$@" > "$OUT/.step.log" 2>&1; then
        cat "$OUT/.step.log" >&2
        echo "demo: step '$name' failed" >&2
        exit 1
    fi
    printf '  %-34s %6.2f s\n' "$name" "$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN {print b - a}')"
}
echo "libtrav demo: $TERRAIN, weights $WEIGHTS, $SPEED m/s, 8 headings, ${SPACING} m spacing"

# Two corners of the map, 8 m inside the terrain so the 10 x 5 m patch fits at every heading.
read -r xmin xmax ymin ymax < <($T terrain info "$TERRAIN" | awk '/^extent_m:/ {print $2, $3, $4, $5}')
FROM=$(awk -v x="$xmin" -v y="$ymin" 'BEGIN {printf "%.2f,%.2f", x + 8, y + 8}')
TO=$(awk -v x="$xmax" -v y="$ymax" 'BEGIN {printf "%.2f,%.2f", x - 8, y - 8}')

# Weights that record a calibrated ensemble (docs/uncertainty.md) also give the
# maps' standard deviations (*_std bands after L, E, A; the planner skips them).
UNC=()
if $T sweep --info --weights "$WEIGHTS" 2>/dev/null | grep -q "^  ensemble.members = "; then
    UNC=(--uncertainty)
fi
step "sweep (maps.tif${UNC[*]:+, with std})" $T sweep --terrain "$TERRAIN" --weights "$WEIGHTS" \
    --speed "$SPEED" --spacing "$SPACING" "${UNC[@]}" --quiet -o "$OUT/maps.tif"
step "plan, paper cost (path_paper)" sh -c "$T plan --maps '$OUT/maps.tif' --from '$FROM' --to '$TO' \
    --cost paper --compare -o '$OUT/path_paper.geojson' > '$OUT/table3.txt'"
step "plan, locomotion (path_locomotion)" $T plan --maps "$OUT/maps.tif" --from "$FROM" --to "$TO" \
    --cost locomotion -o "$OUT/path_locomotion.geojson"
step "plan, turning radius (path_heading)" $T plan --maps "$OUT/maps.tif" --from "$FROM" --to "$TO" \
    --cost paper --vehicle "$VEHICLE" -o "$OUT/path_heading_aware.geojson"
step "cost panel, 8 headings" $T render panel "$OUT/maps.tif" --cost --hillshade "$TERRAIN" \
    --title "cost (E~/L~ + A) u, $SPEED m/s" -o "$OUT/cost_panel.png"
step "locomotion panel, 8 headings" $T render panel "$OUT/maps.tif" --select "L " \
    --hillshade "$TERRAIN" --title "locomotion L, $SPEED m/s" -o "$OUT/L_panel.png"
if ((${#UNC[@]})); then
    step "L std panel, 8 headings" $T render panel "$OUT/maps.tif" --select "L_std " \
        --hillshade "$TERRAIN" --title "std of L (calibrated ensemble), $SPEED m/s" -o "$OUT/L_std_panel.png"
fi
step "map with paths (L east)" $T render map "$OUT/maps.tif" --band-name "L h=0deg" \
    --hillshade "$TERRAIN" --path "$OUT/path_paper.geojson" --path "$OUT/path_heading_aware.geojson" \
    --start "$FROM" --goal "$TO" --heading 0 -o "$OUT/L_east_paths.png"
step "3D render with paths" $T render 3d "$TERRAIN" --values "$OUT/maps.tif" --band-name "L h=0deg" \
    --path "$OUT/path_paper.geojson" --path "$OUT/path_heading_aware.geojson" --heading 0 \
    --z-scale 1.5 -o "$OUT/render3d_L_east.png"
step "3D render of the terrain" $T render 3d "$TERRAIN" --z-scale 1.5 -o "$OUT/render3d_terrain.png"
rm -f "$OUT/.step.log"
echo
echo "paths (the paper's Table 3 columns: paper cost vs locomotion-only):"
sed 's/^/  /' "$OUT/table3.txt"
echo
echo "wrote:"
for f in "$OUT"/*; do printf '  %s\n' "$f"; done
printf 'total %.1f s\n' "$(awk -v a="$start_all" -v b="$(date +%s.%N)" 'BEGIN {print b - a}')"
