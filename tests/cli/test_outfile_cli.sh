#!/usr/bin/env bash
# Crash-safe outputs (trav/outfile.h, issue 24): a writer killed with SIGKILL
# leaves only its temporary PATH.tmp.PID.HOST.XXXXXX, never a partial file
# under the final name, and the next run that writes the same PATH removes
# it; temporaries of live processes are kept.  Checked for a sweep's GeoTIFF,
# a terrain GeoTIFF, a PNG and a text output (trav plan's GeoJSON).
set -uo pipefail
cd "$(dirname "$0")/../.."
. tests/cli/lib.sh
W=tests/data/cnn/golden.trvw
H=tests/data/real/hawaii_w05.tif
host=$(uname -n | cut -d. -f1 | cut -c1-32 | tr -c 'A-Za-z0-9\n-' '_')
[ -n "$host" ] || host=host
ok() { echo "ok   $*"; }
bad() { echo "FAIL $*"; fail=1; }
dead_pid() { sh -c 'exit 0' & local p=$!; wait $p; echo $p; }

# 1. kill -9 in the middle of a sweep: the temporary stays, no final name
# (tiled: the output is created first and filled tile by tile; about 20 s whole)
"$T" sweep --terrain $H --weights $W --spacing 0.1 --tile-size 64 -q -o "$tmp/k.tif" 2>/dev/null &
pid=$!
for _ in $(seq 400); do
    ls "$tmp"/k.tif.tmp.* >/dev/null 2>&1 && break
    sleep 0.05
done
sleep 0.2
kill -KILL $pid 2>/dev/null
wait $pid 2>/dev/null
left=$(cd "$tmp" && ls k.tif.tmp.* 2>/dev/null | head -1)
case "$left" in
    k.tif.tmp.$pid.$host.??????) ok "killed sweep left its temporary ($left)" ;;
    *) bad "killed sweep: wanted k.tif.tmp.$pid.$host.XXXXXX, found '$left'" ;;
esac
[ -e "$tmp/k.tif" ] && bad "a killed sweep left k.tif" || ok "no k.tif under the final name"
# the next run writing k.tif removes it
check "sweep again" 0 "$T" sweep --terrain $H --weights $W --spacing 2 -q -o "$tmp/k.tif"
ls "$tmp"/k.tif.tmp.* >/dev/null 2>&1 && bad "the rerun left $(ls "$tmp"/k.tif.tmp.*)" ||
    ok "the rerun removed the killed run's temporary"
[ -s "$tmp/k.tif" ] && ok "k.tif written" || bad "k.tif missing"

# 2. fabricated leftovers of a dead process (and a live one's) for each writer
d=$(dead_pid)
for f in t.tif h.png; do
    : > "$tmp/$f.tmp.$d.$host.Ab3xYz"
    : > "$tmp/$f.tmp.$d.$host.Ab3xYz.cog.ovr.tmp"   # GDAL's side file of a --cog step
    : > "$tmp/$f.tmp.$$.$host.Qw7eRt"               # this shell: alive
done
check "terrain procedural" 0 "$T" terrain procedural --seed 3 --size 30 -o "$tmp/t.tif"
check "render hillshade" 0 "$T" render hillshade "$tmp/t.tif" -o "$tmp/h.png"
for f in t.tif h.png; do
    [ -e "$tmp/$f.tmp.$d.$host.Ab3xYz" ] || [ -e "$tmp/$f.tmp.$d.$host.Ab3xYz.cog.ovr.tmp" ] &&
        bad "$f: a dead process's temporary is still there" || ok "$f: the dead process's temporaries removed"
    [ -e "$tmp/$f.tmp.$$.$host.Qw7eRt" ] && ok "$f: a live process's temporary kept" ||
        bad "$f: a live process's temporary was removed"
done

# 3. a text output: trav plan's GeoJSON
check "sweep for plan" 0 "$T" sweep --terrain "$tmp/t.tif" --weights $W --spacing 1 -q -o "$tmp/m.tif"
: > "$tmp/r.geojson.tmp.$d.$host.Zz9zZz"
check "plan" 0 "$T" plan --maps "$tmp/m.tif" --from 8,8 --to 22,22 -o "$tmp/r.geojson"
[ -e "$tmp/r.geojson.tmp.$d.$host.Zz9zZz" ] && bad "plan: the dead process's temporary is still there" ||
    ok "plan: the dead process's temporary removed"
[ -s "$tmp/r.geojson" ] && ok "route written" || bad "no route"
ls "$tmp"/*.tmp.* 2>/dev/null | grep -v "\.$$\.$host\." | grep . && bad "temporaries left" || ok "nothing else left"
exit $fail
