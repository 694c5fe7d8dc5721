#!/usr/bin/env bash
# CLI tests of `trav sweep --part I/N --resume` (tools/sweep_resume.c): a part
# already written and verified is skipped; a part of another sweep, another
# part number or a damaged file is computed again, with a warning saying why;
# the merged map stays bit-identical to the one-process sweep.
set -uo pipefail
cd "$(dirname "$0")/../.."
. tests/cli/lib.sh
W=tests/data/cnn/golden.trvw
H=tests/data/real/hawaii_w05.tif

S=(--terrain $H --weights $W --spacing 1 --headings 2 --tile-size 16 --threads 2)
$T sweep "${S[@]}" --quiet --dump-raw "$tmp/ref.raw" -o "$tmp/ref.tif" || bad "reference sweep"
for i in 0 1 2; do
    $T sweep "${S[@]}" --quiet --part $i/3 --resume -o "$tmp/p$i.tif" 2>"$tmp/e$i" || bad "part $i"
    has -- "already holds" "$tmp/e$i" && bad "part $i skipped before it existed"
done

# done: skipped, exit 0, the file untouched
before=$(stat -c '%Y %s %i' "$tmp/p1.tif")
sleep 1
$T sweep "${S[@]}" --part 1/3 --resume -o "$tmp/p1.tif" 2>"$tmp/err"; rc=$?
[ $rc = 0 ] && has -- "p1.tif already holds part 1/3 of this sweep" "$tmp/err" && has -- "its [0-9][0-9]* tiles read back" "$tmp/err" &&
    [ "$(stat -c '%Y %s %i' "$tmp/p1.tif")" = "$before" ] && ok "a finished part is verified and skipped" ||
    { bad "skip (exit $rc)"; cat "$tmp/err"; }

# another part number under that name: computed again
$T sweep "${S[@]}" --part 2/3 --resume -o "$tmp/p1.tif" 2>"$tmp/err"
has -- "is not this sweep's part 2/3: its PART is '1/3'" "$tmp/err" && ok "another part number: recomputed" ||
    { bad "other part"; cat "$tmp/err"; }
$T sweep "${S[@]}" --quiet --part 1/3 -o "$tmp/p1.tif"

# other options (a third heading): computed again
$T sweep "${S[@]}" --headings 3 --part 1/3 --resume -o "$tmp/x1.tif" 2>/dev/null
$T sweep "${S[@]}" --part 1/3 --resume -o "$tmp/x1.tif" 2>"$tmp/err"
has -- "its OPTIONS_FINGERPRINT is" "$tmp/err" && ok "other options: recomputed" || { bad "other options"; cat "$tmp/err"; }

# another tile size: computed again
$T sweep "${S[@]}" --tile-size 32 --part 1/3 --resume -o "$tmp/x1.tif" 2>"$tmp/err"
has -- "its TILE_SIZE is '16', this run's 32" "$tmp/err" && ok "another tile size: recomputed" || { bad "tile size"; cat "$tmp/err"; }

# a damaged part (truncated): computed again, and then merge is exact
truncate -s $(($(stat -c %s "$tmp/p2.tif") / 2)) "$tmp/p2.tif"
$T sweep "${S[@]}" --part 2/3 --resume -o "$tmp/p2.tif" 2>"$tmp/err"; rc=$?
[ $rc = 0 ] && has -- "is not this sweep's part 2/3" "$tmp/err" && ok "a truncated part: recomputed ($(grep -o 'cannot be read\|does not read back' "$tmp/err" | head -1))" ||
    { bad "truncated (exit $rc)"; cat "$tmp/err"; }
$T sweep merge --quiet --dump-raw "$tmp/m.raw" -o "$tmp/m.tif" "$tmp"/p{0,1,2}.tif || bad "merge"
cmp -s "$tmp/ref.raw" "$tmp/m.raw" && ok "merged after the resumed parts == one-process sweep" || bad "merged maps differ"

# --resume without --part is a command-line error
$T sweep "${S[@]}" --resume -o "$tmp/y.tif" 2>"$tmp/err"; rc=$?
[ $rc = 2 ] && has -- "--resume goes with --part" "$tmp/err" && ok "--resume without --part: exit 2" || bad "--resume alone (exit $rc)"

if ((fail)); then echo "test_sweep_resume_cli: failed"; exit 1; fi
echo "test_sweep_resume_cli: all ok"
