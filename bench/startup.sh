#!/usr/bin/env bash
# The fixed start-up cost of a trav command (issue 26): whole processes, the
# best of STARTUP_REPS runs (default 11; this VM's host is shared), with the
# shared libraries each program loads.  Lines: name n threads ns_per_op
# items_per_s, and a note:
#   startup_version       `trav --version`
#   startup_sweep_empty   `trav sweep` of a terrain too small for any pose (read,
#                         weights, write: everything but the network)
#   startup_render_help   `trav render map --help` (trav runs trav-render)
#   startup_floor_gdal    a program that does nothing but link libgdal: the
#                         floor every command that reads a raster pays here
#   startup_floor_none    the same without libgdal
set -uo pipefail
cd "$(dirname "$0")/.."
T=${TRAV:-bin/trav}
REPS=${STARTUP_REPS:-11}
[ -x "$T" ] || { echo "# startup: $T missing; skipped"; exit 0; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf 'int main(void) { return 0; }\n' >"$tmp/nop.c"
cc "$tmp/nop.c" -o "$tmp/floor_none" || exit 1
cc "$tmp/nop.c" -o "$tmp/floor_gdal" -Wl,--no-as-needed $(pkg-config --libs gdal) || exit 1
"$T" terrain synthetic flat --size 4 --cell 0.1 -o "$tmp/tiny.tif" >/dev/null 2>&1 || exit 1
best() { # NAME LIBS COMMAND...: the best wall time of REPS runs, in ns
    local name=$1 libs=$2; shift 2
    local b=""
    for _ in $(seq "$REPS"); do
        local t0 t1
        t0=$(date +%s%N)
        "$@" >/dev/null 2>&1
        t1=$(date +%s%N)
        local d=$((t1 - t0))
        { [ -z "$b" ] || [ "$d" -lt "$b" ]; } && b=$d
    done
    awk -v n="$name" -v b="$b" -v r="$REPS" -v l="$libs" \
        'BEGIN { printf "%s 1 1 %d %.1f # best of %d runs: %.1f ms; %s shared libraries\n", n, b, 1e9 / b, r, b / 1e6, l }'
}
nlibs() { ldd "$1" | wc -l; }
TR=$(dirname "$T")/trav-render
best startup_version "$(nlibs "$T")" "$T" --version
best startup_sweep_empty "$(nlibs "$T")" "$T" sweep --terrain "$tmp/tiny.tif" -q -o "$tmp/m.tif"
best startup_render_help "$(nlibs "$TR") (trav-render)" "$T" render map --help
best startup_floor_gdal "$(nlibs "$tmp/floor_gdal")" "$tmp/floor_gdal"
best startup_floor_none "$(nlibs "$tmp/floor_none")" "$tmp/floor_none"
