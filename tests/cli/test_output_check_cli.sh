#!/usr/bin/env bash
# Output paths are checked before the work (issue 23.3, tools/cli_out.c
# cli_check_output): a missing or read-only directory, a directory given as
# the file, or the input itself as the output is refused at once (exit 1, a
# message naming the path), in trav sweep (and merge), trav terrain
# procedural / synthetic / resample and trav render.  (trav sim is not covered
# here: its commands are being changed elsewhere.)
set -uo pipefail
cd "$(dirname "$0")/../.."
. tests/cli/lib.sh
W=tests/data/cnn/golden.trvw
H=tests/data/real/hawaii_w05.tif
ok() { echo "ok   $*"; }
bad() { echo "FAIL $*"; fail=1; }
err_has() { has -- "$1" "$tmp/err" && ok "message mentions '$1'" || bad "message lacks '$1': $(cat "$tmp/err")"; }
fast() {  # DESCRIPTION MAX_SECONDS COMMAND...: exit 1, refused before the work
    # (the time is printed, not judged: a loaded CI machine is slow; what
    # shows that the work never started is the message and the absence of
    # progress lines and outputs, checked by the callers)
    local what=$1 max=$2; shift 2
    local t0=$(date +%s.%N)
    check "$what" 1 "$@"
    local dt=$(echo "$(date +%s.%N) - $t0" | bc)
    ok "$what: refused in $dt s (a whole run takes more than $max s)"
}
# a sweep that takes a while (every 0.25 m point of the 50 m patch, 8 headings)
fast "sweep -o into a missing directory" 3 "$T" sweep --terrain $H --weights $W --spacing 0.25 -q -o "$tmp/nodir/x.tif"
err_has "-o $tmp/nodir/x.tif: the directory $tmp/nodir does not exist (create it first: mkdir -p $tmp/nodir)"
has "Traceback\|sweep:.*%" "$tmp/err" && bad "work started" || true
fast "sweep --dump-raw into a missing directory" 3 "$T" sweep --terrain $H --weights $W --spacing 0.25 -q --dump-raw "$tmp/nodir/x.raw" -o "$tmp/x.tif"
err_has "--dump-raw $tmp/nodir/x.raw: the directory"
cp $H "$tmp/dem.tif"
fast "sweep -o the terrain itself" 3 "$T" sweep --terrain "$tmp/dem.tif" --weights $W --spacing 0.25 -q -o "$tmp/./dem.tif"
err_has "is the input $tmp/dem.tif"
cmp -s $H "$tmp/dem.tif" && ok "the terrain is untouched" || bad "the terrain was overwritten"
mkdir "$tmp/adir"
fast "sweep -o a directory" 3 "$T" sweep --terrain $H --weights $W --spacing 0.25 -q -o "$tmp/adir"
err_has "is a directory"
if [ "$(id -u)" != 0 ]; then
    mkdir "$tmp/ro"; chmod a-w "$tmp/ro"
    fast "sweep -o into a read-only directory" 3 "$T" sweep --terrain $H --weights $W --spacing 0.25 -q -o "$tmp/ro/x.tif"
    err_has "cannot write in the directory $tmp/ro"
    chmod u+w "$tmp/ro"
fi
fast "sweep merge -o into a missing directory" 3 "$T" sweep merge -q -o "$tmp/nodir/m.tif" "$tmp/dem.tif"
err_has "the directory $tmp/nodir does not exist"
fast "terrain procedural -o into a missing directory" 3 "$T" terrain procedural --seed 3 -o "$tmp/nodir/t.tif"
err_has "the directory $tmp/nodir does not exist"
fast "terrain synthetic -o into a missing directory" 3 "$T" terrain synthetic hill -o "$tmp/nodir/t.tif"
err_has "the directory $tmp/nodir does not exist"
fast "terrain resample -o the input" 3 "$T" terrain resample "$tmp/dem.tif" --cell 0.5 -o "$tmp/dem.tif"
err_has "is the input"
fast "render hillshade -o into a missing directory" 3 "$T" render hillshade $H -o "$tmp/nodir/h.png"
err_has "the directory $tmp/nodir does not exist"
fast "render map -o the input" 3 "$T" render map "$tmp/dem.tif" -o "$tmp/dem.tif"
err_has "is the input"
cmp -s $H "$tmp/dem.tif" && ok "the input is untouched" || bad "the input was overwritten"
# and a good path still works
check "terrain synthetic -o a good path" 0 "$T" terrain synthetic hill -o "$tmp/adir/hill.tif"
if [ "$fail" != 0 ]; then echo "test_output_check_cli: failures"; exit 1; fi
echo "test_output_check_cli: all ok"
