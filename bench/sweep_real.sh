#!/usr/bin/env bash
# `trav sweep` over the 300 m real area (../shared/terrains/real/hawaii_w_area300.tif,
# 1200 x 1200 cells at 0.25 m, UTM) with the shipped weights, 8 headings, 2 threads,
# per-patch (--exact) and rotated-grid (--snap) sampling, at the spacings in
# SWEEP_REAL_SPACINGS (default "1 0.5 0.25").  Lines: name n threads ns_per_op items_per_s.
set -uo pipefail
cd "$(dirname "$0")/.."
DEM=${SWEEP_REAL_DEM:-../shared/terrains/real/hawaii_w_area300.tif}
if [ ! -f "$DEM" ] || [ ! -x bin/trav ]; then
    echo "# sweep_real: $DEM or bin/trav missing; skipped"
    exit 0
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for s in ${SWEEP_REAL_SPACINGS:-1 0.5 0.25}; do
    for mode in exact snap; do
        t0=$(date +%s.%N)
        bin/trav sweep --terrain "$DEM" --spacing "$s" --threads 2 --"$mode" -q -o "$tmp/m.tif" ||
            exit 1
        t1=$(date +%s.%N)
        # poses: points x 8 headings (the grid is floor(300 / s) per side)
        python3 - "$s" "$mode" "$t0" "$t1" <<'PY'
import sys, math
s, mode, t0, t1 = float(sys.argv[1]), sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
n = int(math.floor(300.0 / s + 1e-9)) ** 2 * 8
dt = t1 - t0
print(f"sweep_real300_{sys.argv[1]}m_{mode} {n} 2 {dt / n * 1e9:.1f} {n / dt:.0f}  # {dt:.1f} s wall, GeoTIFF write included")
PY
    done
done
