#!/usr/bin/env bash
# Run every benchmark in build/bench/ (and the Python ones that need no extra
# installs).  Output lines: name n threads ns_per_op items_per_s [notes].
set -uo pipefail
cd "$(dirname "$0")/.."
echo "# machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(date -u +%F)"
status=0
for b in build/bench/bench_*; do
    [ -x "$b" ] || continue
    echo "## $(basename "$b")"
    "$b" || status=1
done
for b in bench/*.sh; do
    case "$b" in bench/run_all.sh) continue ;; esac
    [ -f "$b" ] || continue
    echo "## $(basename "$b")"
    bash "$b" || status=1
done
exit $status
