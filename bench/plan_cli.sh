#!/usr/bin/env bash
# `trav plan` end to end (issue 22's target: <= 3 s on 2 cores) on maps of
# 1001 x 1001 points at 1 m, 8 headings and 3 speeds (0.5, 1.3, 2.0 m/s): 72
# bands in a GeoTIFF written the way `trav sweep` writes them (tiled, DEFLATE
# with the floating-point predictor; 96 with std bands for --risk), synthetic
# smooth fields (bench_plan's), corner to corner.  Lines: name n threads
# ns_per_op items_per_s; the note gives the wall and CPU seconds (best of
# PLAN_CLI_REPS runs, default 3: this VM's host is shared) and the planner's own
# time as trav plan prints it.  Needs tifffile + imagecodecs (.venv) to write the maps.
set -uo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}
if [ ! -x bin/trav ] || ! "$PY" -c "import tifffile, imagecodecs" 2>/dev/null; then
    echo "# plan_cli: bin/trav or $PY with tifffile + imagecodecs missing; skipped"
    exit 0
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$PY" - "$tmp/maps.tif" "$tmp/risk.tif" <<'PY' || { echo "# plan_cli: making the maps failed"; exit 1; }
import sys
import numpy as np
import tifffile
n, speeds = 1001, (0.5, 1.3, 2.0)
i = np.arange(n, dtype=np.float64)[None, :]
j = np.arange(n, dtype=np.float64)[:, None]
def fields(k, s):
    a = np.sin(i * 0.021 + k) * np.cos(j * 0.017 - k) + 0.3 * np.sin((i + j) * 0.11)
    L = np.minimum(1.0, (0.55 + 0.45 * a) * (1.15 - 0.15 * s))
    E = (0.3 - 0.25 * a * np.cos(k)) * (0.8 + 0.2 * s)
    A = (0.1 + 0.05 * np.sin(i * 0.3 + j * 0.2)) * (0.8 + 0.2 * s)
    return [x.astype(np.float32) for x in (L, E, A)]
def write(path, std):
    bands, desc = [], []
    for s, v in enumerate(speeds):
        for k in range(8):
            for m, x in zip("LEA", fields(k, s)):
                bands.append(x)
                desc.append("%s h=%ddeg v=%.2f" % (m, 45 * k, v))
        if std:
            for k in range(8):
                for m in "LEA":
                    bands.append(np.full((n, n), 0.03, np.float32))
                    desc.append("%s_std h=%ddeg v=%.2f" % (m, 45 * k, v))
    xml = "<GDALMetadata>" + "".join(
        '<Item name="DESCRIPTION" sample="%d" role="description">%s</Item>' % (b, d)
        for b, d in enumerate(desc)) + "</GDALMetadata>"
    tags = [(33550, "d", 3, (1.0, 1.0, 0.0), True),                  # ModelPixelScale
            (33922, "d", 6, (0, 0, 0, -0.5, n - 0.5, 0), True),       # ModelTiepoint
            (34735, "H", 8, (1, 1, 0, 1, 1025, 0, 1, 1), True),       # PixelIsArea
            (42112, "s", 0, xml, True), (42113, "s", 0, "nan", True)]  # GDAL metadata, nodata
    tifffile.imwrite(path, np.stack(bands), planarconfig="separate", tile=(256, 256),
                     compression="zlib", predictor=3, extratags=tags)
write(sys.argv[1], False)
write(sys.argv[2], True)
PY
run() {  # NAME NOTE MAPS ARGS...: the best wall and CPU time of PLAN_CLI_REPS runs
    local name=$1 note=$2 maps=$3; shift 3
    python3 -c 'import resource, subprocess, sys, time
reps, cmd = int(sys.argv[1]), sys.argv[2:]
best = None
for _ in range(reps):
    t0 = time.monotonic(); c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    p = subprocess.run(cmd, capture_output=True, text=True)
    t1 = time.monotonic(); c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode:
        sys.exit("plan failed: " + p.stderr)
    cpu = (c1.ru_utime - c0.ru_utime) + (c1.ru_stime - c0.ru_stime)
    line = [l for l in p.stderr.splitlines() if " cost: " in l][0]
    if best is None or t1 - t0 < best[0]:
        best = (t1 - t0, cpu, line.split("(")[-1].rstrip(")"))
print("%.3f %.3f %s" % best)' "${PLAN_CLI_REPS:-3}" bin/trav plan --maps "$maps" --from 0,0 --to 1000,1000 \
        "$@" -o "$tmp/p.geojson" >"$tmp/t" || { echo "# $name failed"; cat "$tmp/t"; return 1; }
    read -r wall cpu planner <"$tmp/t"
    awk -v n="$name" -v w="$wall" -v c="$cpu" -v p="$planner" -v note="$note" 'BEGIN { printf "%s 1 1 %.0f %.2f   (wall %.2f s, CPU %.2f s, of which planning %s wall; 1001x1001 x 8 headings, %s)\n", n, w * 1e9, 1 / w, w, c, p, note }'
}
run plan_cli_3speeds_step "3 speeds, --speed auto" "$tmp/maps.tif" --speed auto
run plan_cli_3speeds_weighted "3 speeds, --cost weighted" "$tmp/maps.tif" --speed auto --cost weighted
run plan_cli_3speeds_risk2_floor "3 speeds with std bands, --risk 2 --min-l 0.2" "$tmp/risk.tif" --speed auto --risk 2 --min-l 0.2
run plan_cli_1speed "--speed 1.3 of the 3" "$tmp/maps.tif" --speed 1.3
