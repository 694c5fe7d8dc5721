#!/usr/bin/env bash
# `trav sweep` over the 300 m real area (../shared/terrains/real/hawaii_w_area300.tif,
# 1200 x 1200 cells at 0.25 m, UTM) with the shipped weights, 8 headings, 2 threads,
# per-patch (--exact) and rotated-grid (--snap) sampling, at the spacings in
# SWEEP_REAL_SPACINGS (default "1 0.5 0.25"); then the trav-cnn-2 models with --snap, their
# shared convolutions: weights/trav-dense.trvw (dense_snap) and the narrow-headed
# weights/trav-fast.trvw (fast_snap).  SWEEP_REAL_MODES picks among "exact snap dense fast",
# SWEEP_REAL_REPS runs each that many times and reports the best wall and CPU time.  Lines: name n threads ns_per_op
# items_per_s; CPU-s (both threads) in the note, for core-hour extrapolations.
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
    for mode in ${SWEEP_REAL_MODES:-exact snap dense fast}; do
        w=() flag=--$mode name=$mode
        if [ $mode = dense ] || [ $mode = fast ]; then
            [ -f weights/trav-$mode.trvw ] || continue
            w=(--weights weights/trav-$mode.trvw) flag=--snap name=${mode}_snap
        fi
        # Each run: the child's wall and CPU seconds (both threads, through
        # getrusage: no GNU time needed); the best of SWEEP_REAL_REPS runs (default 1;
        # this VM's host is shared, and the same run varies by 20 %).
        python3 -c 'import resource, subprocess, sys, time
reps, out, cmd = int(sys.argv[1]), sys.argv[2], sys.argv[3:]
best = (float("inf"), float("inf"))
for _ in range(reps):
    u0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    r = subprocess.run(cmd).returncode
    dt = time.monotonic() - t0
    u = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r:
        sys.exit(r)
    cpu = u.ru_utime + u.ru_stime - u0.ru_utime - u0.ru_stime
    best = (min(best[0], dt), min(best[1], cpu))
open(out, "w").write(f"{best[0]} {best[1]}")' "${SWEEP_REAL_REPS:-1}" "$tmp/t" \
            bin/trav sweep --terrain "$DEM" "${w[@]}" --spacing "$s" --threads 2 $flag -q \
            -o "$tmp/m.tif" || exit 1
        # poses: points x 8 headings (the grid is floor(300 / s) per side)
        python3 - "$s" "$name" "$tmp/t" "${SWEEP_REAL_REPS:-1}" <<'PY'
import sys, math
s, mode = float(sys.argv[1]), sys.argv[2]
dt, cpu = (float(v) for v in open(sys.argv[3]).read().split())
n = int(math.floor(300.0 / s + 1e-9)) ** 2 * 8
reps = int(sys.argv[4])
print(f"sweep_real300_{sys.argv[1]}m_{mode} {n} 2 {dt / n * 1e9:.1f} {n / dt:.0f}  # {dt:.1f} s wall, "
      f"{cpu:.1f} CPU-s ({cpu / n * 1e6:.1f} core-us per pose), GeoTIFF write included"
      + (f", best of {reps}" if reps > 1 else ""))
PY
    done
done
