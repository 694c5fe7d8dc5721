#!/usr/bin/env bash
# trav terrain: procedural, synthetic, resample, info and the usage errors.
# Run from the repository root after `make tools`.
set -uo pipefail
# grep -q under pipefail: grep quitting early kills the producer with SIGPIPE and
# fails the pipeline; has reads all its input.
has() { grep "$@" >/dev/null; }
TRAV=${TRAV:-./bin/trav}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fails=0
ok() { echo "ok   $*"; }
bad() { echo "FAIL $*"; fails=$((fails + 1)); }
# expect CODE DESCRIPTION command...: exit status must be CODE
expect() {
    local code=$1 what=$2; shift 2
    "$@" >"$T/out" 2>"$T/err"
    local rc=$?
    if [ "$rc" = "$code" ]; then ok "$what (exit $rc)"; else
        bad "$what: exit $rc, expected $code"; sed 's/^/     /' "$T/out" "$T/err"; fi
}
# field FILE KEY: the value of "KEY: value" in trav terrain info output
field() { sed -n "s/^$2: //p" "$1"; }
info() { "$TRAV" terrain info "$1" >"$T/info" 2>"$T/info.err"; }
# float comparisons in awk: near A B TOL
near() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t) }'; }

# --- procedural ---------------------------------------------------------
GOLDEN=191bc29b # seed 1, defaults (also in tests/test_terrain.c)
start=$(date +%s.%N)
expect 0 "procedural --seed 1" "$TRAV" terrain procedural --seed 1 -o "$T/p1.tif"
end=$(date +%s.%N)
grep -q "generated in" "$T/err" && ok "time printed on stderr" || bad "no time on stderr"
awk -v s="$start" -v e="$end" 'BEGIN { exit !(e - s < 10) }' && ok "seed 1 in under 10 s" \
    || bad "seed 1 took more than 10 s"
info "$T/p1.tif"
[ "$(field "$T/info" nodes)" = "1001 x 1001" ] && ok "1001 x 1001 nodes" || bad "nodes: $(field "$T/info" nodes)"
[ "$(field "$T/info" cell_m)" = "0.05" ] && ok "cell 0.05" || bad "cell: $(field "$T/info" cell_m)"
[ "$(field "$T/info" extent_m | cut -d' ' -f1-4)" = "0 50 0 50" ] && ok "extent 0..50" \
    || bad "extent: $(field "$T/info" extent_m)"
[ "$(field "$T/info" crc32)" = "$GOLDEN" ] && ok "golden crc32 $GOLDEN" \
    || bad "crc32 $(field "$T/info" crc32), golden $GOLDEN"
expect 0 "procedural --seed 1 --threads 1" "$TRAV" terrain procedural --seed 1 --threads 1 -o "$T/p1b.tif"
info "$T/p1b.tif"
[ "$(field "$T/info" crc32)" = "$GOLDEN" ] && ok "same terrain with 1 thread" || bad "thread count changed the terrain"
expect 0 "procedural small, difficulty 0.3" "$TRAV" terrain procedural --seed 9 --size 20 --cell 0.1 --difficulty 0.3 -o "$T/p9.tif"
grep -q "difficulty 0.300000" "$T/out" && ok "difficulty reported" || bad "difficulty not reported: $(cat "$T/out")"
expect 0 "procedural --only boulders" "$TRAV" terrain procedural --seed 2 --size 10 --cell 0.1 --difficulty 1 --only boulders -o "$T/b.tif"
info "$T/b.tif"
field "$T/info" height_m | has "^min 0.0000" && ok "boulders only: nothing below 0" || bad "boulders only: $(field "$T/info" height_m)"
expect 0 "procedural --disable all" "$TRAV" terrain procedural --seed 2 --size 10 --cell 0.1 --disable all -o "$T/f.tif"
info "$T/f.tif"
[ "$(field "$T/info" height_m)" = "min 0.0000 max 0.0000 mean 0.0000 std 0.0000" ] && ok "all disabled: flat" \
    || bad "all disabled: $(field "$T/info" height_m)"

# --- synthetic ------------------------------------------------------------
for k in flat incline hill ditch step; do
    expect 0 "synthetic $k" "$TRAV" terrain synthetic "$k" --size 30 --cell 0.1 -o "$T/s_$k.tif"
done
info "$T/s_hill.tif"
field "$T/info" height_m | has "max 2.5000" && ok "hill peak 2.5 m" || bad "hill: $(field "$T/info" height_m)"
info "$T/s_step.tif"
field "$T/info" height_m | has "^min 0.0000 max 1.0000" && ok "step 0..1 m" || bad "step: $(field "$T/info" height_m)"
info "$T/s_ditch.tif"
field "$T/info" height_m | has "^min -1.0000 max -\?0.0000" && ok "ditch 1 m deep" || bad "ditch: $(field "$T/info" height_m)"
expect 0 "synthetic incline --deg 20 --angle 90" "$TRAV" terrain synthetic incline --deg 20 --angle 90 --size 10 --cell 0.5 -o "$T/inc.tif"
info "$T/inc.tif"
field "$T/info" slope_deg | has "^mean 20.00 max 20.00" && ok "incline 20 deg" || bad "incline: $(field "$T/info" slope_deg)"
expect 0 "synthetic hill overrides" "$TRAV" terrain synthetic hill --height 1 --width 4 --center 5,5 --size 20 --cell 0.1 -o "$T/h2.tif"
info "$T/h2.tif"
field "$T/info" height_m | has "max 1.0000" && ok "hill --height 1" || bad "hill override: $(field "$T/info" height_m)"
expect 2 "synthetic hill --radius (not a hill option)" "$TRAV" terrain synthetic hill --radius 3 -o "$T/x.tif"
expect 2 "synthetic unknown kind" "$TRAV" terrain synthetic volcano -o "$T/x.tif"
expect 2 "synthetic without kind" "$TRAV" terrain synthetic -o "$T/x.tif"
expect 2 "synthetic incline --deg 95" "$TRAV" terrain synthetic incline --deg 95 -o "$T/x.tif"
expect 2 "synthetic ditch --width 0" "$TRAV" terrain synthetic ditch --width 0 -o "$T/x.tif"

# --- resample -------------------------------------------------------------
expect 0 "resample back onto the grid" "$TRAV" terrain resample "$T/s_hill.tif" --cell 1 -o "$T/r.tif"
info "$T/s_hill.tif"; cp "$T/info" "$T/info.src"
info "$T/r.tif"
for key in nodes cell_m extent_m crs; do
    [ "$(field "$T/info" $key)" = "$(field "$T/info.src" $key)" ] && ok "resample keeps $key" \
        || bad "resample changed $key: $(field "$T/info" $key) vs $(field "$T/info.src" $key)"
done
expect 0 "resample --coarse" "$TRAV" terrain resample "$T/s_hill.tif" --cell 1 --coarse -o "$T/rc.tif"
info "$T/rc.tif"
[ "$(field "$T/info" nodes)" = "30 x 30" ] && ok "coarse 30 x 30" || bad "coarse nodes: $(field "$T/info" nodes)"
[ "$(field "$T/info" bounds_m | cut -d' ' -f1-4)" = "$(field "$T/info.src" extent_m | cut -d' ' -f1-4)" ] \
    && ok "coarse pixels cover the terrain's extent" || bad "coarse bounds $(field "$T/info" bounds_m)"
expect 0 "resample to a cell larger than the terrain" "$TRAV" terrain resample "$T/s_hill.tif" --cell 100 -o "$T/rf.tif"
info "$T/rf.tif"
field "$T/info" slope_deg | has "^mean 0.00 max 0.00" && ok "flat at the mean" || bad "cell 100: $(field "$T/info" slope_deg)"
expect 2 "resample --cell finer than the terrain" "$TRAV" terrain resample "$T/s_hill.tif" --cell 0.01 -o "$T/x.tif"
expect 2 "resample without --cell" "$TRAV" terrain resample "$T/s_hill.tif" -o "$T/x.tif"
expect 2 "resample without input" "$TRAV" terrain resample --cell 1 -o "$T/x.tif"
expect 1 "resample missing file" "$TRAV" terrain resample "$T/nope.tif" --cell 1 -o "$T/x.tif"

# --- usage errors -----------------------------------------------------------
expect 0 "terrain --help" "$TRAV" terrain --help
grep -q "procedural" "$T/out" && ok "help on stdout" || bad "help not on stdout"
expect 0 "terrain procedural --help" "$TRAV" terrain procedural --help
expect 2 "no subcommand" "$TRAV" terrain
expect 2 "unknown subcommand" "$TRAV" terrain bake -o "$T/x.tif"
expect 2 "unknown flag" "$TRAV" terrain procedural --seed 1 --bogus -o "$T/x.tif"
expect 2 "unknown short flag" "$TRAV" terrain procedural --seed 1 -z -o "$T/x.tif"
expect 2 "missing -o" "$TRAV" terrain procedural --seed 1
expect 2 "missing --seed" "$TRAV" terrain procedural -o "$T/x.tif"
expect 2 "flag without value" "$TRAV" terrain procedural -o "$T/x.tif" --seed
expect 2 "--seed -1" "$TRAV" terrain procedural --seed -1 -o "$T/x.tif"
expect 2 "--seed junk" "$TRAV" terrain procedural --seed 12abc -o "$T/x.tif"
expect 2 "--cell -1" "$TRAV" terrain procedural --seed 1 --cell -1 -o "$T/x.tif"
expect 2 "--cell nan" "$TRAV" terrain procedural --seed 1 --cell nan -o "$T/x.tif"
expect 2 "--size 0" "$TRAV" terrain procedural --seed 1 --size 0 -o "$T/x.tif"
expect 2 "--size smaller than 2 cells" "$TRAV" terrain procedural --seed 1 --size 0.06 -o "$T/x.tif"
expect 2 "--difficulty 2" "$TRAV" terrain procedural --seed 1 --difficulty 2 -o "$T/x.tif"
expect 2 "--difficulty hard" "$TRAV" terrain procedural --seed 1 --difficulty hard -o "$T/x.tif"
expect 2 "--only unknown feature" "$TRAV" terrain procedural --seed 1 --only lakes -o "$T/x.tif"
# huge sizes are refused before allocating: fast, and with a message
start=$(date +%s.%N)
expect 2 "--size 1e7 (huge)" "$TRAV" terrain procedural --seed 1 --size 1e7 -o "$T/x.tif"
expect 2 "--size 5000 (too many nodes)" "$TRAV" terrain procedural --seed 1 --size 5000 -o "$T/x.tif"
grep -q "limit" "$T/err" && ok "huge size message" || bad "huge size message: $(cat "$T/err")"
expect 2 "synthetic --size 1e7" "$TRAV" terrain synthetic flat --size 1e7 -o "$T/x.tif"
end=$(date +%s.%N)
awk -v s="$start" -v e="$end" 'BEGIN { exit !(e - s < 2) }' && ok "refused without allocating" || bad "huge sizes were slow"
[ ! -e "$T/x.tif" ] && ok "no output from failed runs" || bad "a failed run left $T/x.tif"
expect 1 "output in a missing directory" "$TRAV" terrain synthetic flat --size 2 --cell 0.5 -o "$T/no/such/dir/x.tif"
grep -q "no/such/dir" "$T/err" && ok "write error names the file" || bad "write error: $(cat "$T/err")"
expect 2 "info without a file" "$TRAV" terrain info
expect 2 "info two files" "$TRAV" terrain info a.tif b.tif

if ((fails)); then echo "$fails check(s) failed"; exit 1; fi
echo "all terrain CLI checks passed"
