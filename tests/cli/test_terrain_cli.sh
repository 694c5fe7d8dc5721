#!/usr/bin/env bash
# trav terrain: procedural, synthetic, resample, info and the usage errors.
# Run from the repository root after `make tools`.
set -uo pipefail
. tests/cli/lib.sh
# field FILE KEY: the value of "KEY: value" in trav terrain info output
field() { sed -n "s/^$2: //p" "$1"; }
info() { "$T" terrain info "$1" >"$tmp/info" 2>"$tmp/info.err"; }
# float comparisons in awk: near A B TOL
near() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t) }'; }

# --- procedural ---------------------------------------------------------
GOLDEN=191bc29b # seed 1, defaults (also in tests/test_terrain.c)
start=$(date +%s.%N)
check "procedural --seed 1" 0 "$T" terrain procedural --seed 1 -o "$tmp/p1.tif"
end=$(date +%s.%N)
grep -q "generated in" "$tmp/err" && ok "time printed on stderr" || bad "no time on stderr"
awk -v s="$start" -v e="$end" 'BEGIN { exit !(e - s < 10) }' && ok "seed 1 in under 10 s" \
    || bad "seed 1 took more than 10 s"
info "$tmp/p1.tif"
[ "$(field "$tmp/info" nodes)" = "1001 x 1001" ] && ok "1001 x 1001 nodes" || bad "nodes: $(field "$tmp/info" nodes)"
[ "$(field "$tmp/info" cell_m)" = "0.05" ] && ok "cell 0.05" || bad "cell: $(field "$tmp/info" cell_m)"
[ "$(field "$tmp/info" extent_m | cut -d' ' -f1-4)" = "0 50 0 50" ] && ok "extent 0..50" \
    || bad "extent: $(field "$tmp/info" extent_m)"
[ "$(field "$tmp/info" crc32)" = "$GOLDEN" ] && ok "golden crc32 $GOLDEN" \
    || bad "crc32 $(field "$tmp/info" crc32), golden $GOLDEN"
check "procedural --seed 1 --threads 1" 0 "$T" terrain procedural --seed 1 --threads 1 -o "$tmp/p1b.tif"
info "$tmp/p1b.tif"
[ "$(field "$tmp/info" crc32)" = "$GOLDEN" ] && ok "same terrain with 1 thread" || bad "thread count changed the terrain"
check "procedural small, difficulty 0.3" 0 "$T" terrain procedural --seed 9 --size 20 --cell 0.1 --difficulty 0.3 -o "$tmp/p9.tif"
grep -q "difficulty 0.300000" "$tmp/out" && ok "difficulty reported" || bad "difficulty not reported: $(cat "$tmp/out")"
check "procedural --only boulders" 0 "$T" terrain procedural --seed 2 --size 10 --cell 0.1 --difficulty 1 --only boulders -o "$tmp/b.tif"
info "$tmp/b.tif"
field "$tmp/info" height_m | has "^min 0.0000" && ok "boulders only: nothing below 0" || bad "boulders only: $(field "$tmp/info" height_m)"
check "procedural --disable all" 0 "$T" terrain procedural --seed 2 --size 10 --cell 0.1 --disable all -o "$tmp/f.tif"
info "$tmp/f.tif"
[ "$(field "$tmp/info" height_m)" = "min 0.0000 max 0.0000 mean 0.0000 std 0.0000" ] && ok "all disabled: flat" \
    || bad "all disabled: $(field "$tmp/info" height_m)"

# --- synthetic ------------------------------------------------------------
for k in flat incline hill ditch step; do
    check "synthetic $k" 0 "$T" terrain synthetic "$k" --size 30 --cell 0.1 -o "$tmp/s_$k.tif"
done
info "$tmp/s_hill.tif"
field "$tmp/info" height_m | has "max 2.5000" && ok "hill peak 2.5 m" || bad "hill: $(field "$tmp/info" height_m)"
info "$tmp/s_step.tif"
field "$tmp/info" height_m | has "^min 0.0000 max 1.0000" && ok "step 0..1 m" || bad "step: $(field "$tmp/info" height_m)"
info "$tmp/s_ditch.tif"
field "$tmp/info" height_m | has "^min -1.0000 max -\?0.0000" && ok "ditch 1 m deep" || bad "ditch: $(field "$tmp/info" height_m)"
check "synthetic incline --deg 20 --angle 90" 0 "$T" terrain synthetic incline --deg 20 --angle 90 --size 10 --cell 0.5 -o "$tmp/inc.tif"
info "$tmp/inc.tif"
field "$tmp/info" slope_deg | has "^mean 20.00 max 20.00" && ok "incline 20 deg" || bad "incline: $(field "$tmp/info" slope_deg)"
check "synthetic hill overrides" 0 "$T" terrain synthetic hill --height 1 --width 4 --center 5,5 --size 20 --cell 0.1 -o "$tmp/h2.tif"
info "$tmp/h2.tif"
field "$tmp/info" height_m | has "max 1.0000" && ok "hill --height 1" || bad "hill override: $(field "$tmp/info" height_m)"
check "synthetic hill --radius (not a hill option)" 2 "$T" terrain synthetic hill --radius 3 -o "$tmp/x.tif"
check "synthetic unknown kind" 2 "$T" terrain synthetic volcano -o "$tmp/x.tif"
check "synthetic without kind" 2 "$T" terrain synthetic -o "$tmp/x.tif"
check "synthetic incline --deg 95" 2 "$T" terrain synthetic incline --deg 95 -o "$tmp/x.tif"
check "synthetic ditch --width 0" 2 "$T" terrain synthetic ditch --width 0 -o "$tmp/x.tif"

# --- resample -------------------------------------------------------------
check "resample back onto the grid" 0 "$T" terrain resample "$tmp/s_hill.tif" --cell 1 -o "$tmp/r.tif"
info "$tmp/s_hill.tif"; cp "$tmp/info" "$tmp/info.src"
info "$tmp/r.tif"
for key in nodes cell_m extent_m crs; do
    [ "$(field "$tmp/info" $key)" = "$(field "$tmp/info.src" $key)" ] && ok "resample keeps $key" \
        || bad "resample changed $key: $(field "$tmp/info" $key) vs $(field "$tmp/info.src" $key)"
done
check "resample --coarse" 0 "$T" terrain resample "$tmp/s_hill.tif" --cell 1 --coarse -o "$tmp/rc.tif"
info "$tmp/rc.tif"
[ "$(field "$tmp/info" nodes)" = "30 x 30" ] && ok "coarse 30 x 30" || bad "coarse nodes: $(field "$tmp/info" nodes)"
[ "$(field "$tmp/info" bounds_m | cut -d' ' -f1-4)" = "$(field "$tmp/info.src" extent_m | cut -d' ' -f1-4)" ] \
    && ok "coarse pixels cover the terrain's extent" || bad "coarse bounds $(field "$tmp/info" bounds_m)"
check "resample to a cell larger than the terrain" 0 "$T" terrain resample "$tmp/s_hill.tif" --cell 100 -o "$tmp/rf.tif"
info "$tmp/rf.tif"
field "$tmp/info" slope_deg | has "^mean 0.00 max 0.00" && ok "flat at the mean" || bad "cell 100: $(field "$tmp/info" slope_deg)"
check "resample --cell finer than the terrain" 2 "$T" terrain resample "$tmp/s_hill.tif" --cell 0.01 -o "$tmp/x.tif"
check "resample without --cell" 2 "$T" terrain resample "$tmp/s_hill.tif" -o "$tmp/x.tif"
check "resample without input" 2 "$T" terrain resample --cell 1 -o "$tmp/x.tif"
check "resample missing file" 1 "$T" terrain resample "$tmp/nope.tif" --cell 1 -o "$tmp/x.tif"

# --- usage errors -----------------------------------------------------------
check "terrain --help" 0 "$T" terrain --help
grep -q "procedural" "$tmp/out" && ok "help on stdout" || bad "help not on stdout"
check "terrain procedural --help" 0 "$T" terrain procedural --help
check "no subcommand" 2 "$T" terrain
check "unknown subcommand" 2 "$T" terrain bake -o "$tmp/x.tif"
check "unknown flag" 2 "$T" terrain procedural --seed 1 --bogus -o "$tmp/x.tif"
check "unknown short flag" 2 "$T" terrain procedural --seed 1 -z -o "$tmp/x.tif"
check "missing -o" 2 "$T" terrain procedural --seed 1
check "missing --seed" 2 "$T" terrain procedural -o "$tmp/x.tif"
check "flag without value" 2 "$T" terrain procedural -o "$tmp/x.tif" --seed
check "--seed -1" 2 "$T" terrain procedural --seed -1 -o "$tmp/x.tif"
check "--seed junk" 2 "$T" terrain procedural --seed 12abc -o "$tmp/x.tif"
check "--cell -1" 2 "$T" terrain procedural --seed 1 --cell -1 -o "$tmp/x.tif"
check "--cell nan" 2 "$T" terrain procedural --seed 1 --cell nan -o "$tmp/x.tif"
check "--size 0" 2 "$T" terrain procedural --seed 1 --size 0 -o "$tmp/x.tif"
check "--size smaller than 2 cells" 2 "$T" terrain procedural --seed 1 --size 0.06 -o "$tmp/x.tif"
check "--difficulty 2" 2 "$T" terrain procedural --seed 1 --difficulty 2 -o "$tmp/x.tif"
check "--difficulty hard" 2 "$T" terrain procedural --seed 1 --difficulty hard -o "$tmp/x.tif"
check "--only unknown feature" 2 "$T" terrain procedural --seed 1 --only lakes -o "$tmp/x.tif"
# huge sizes are refused before allocating: fast, and with a message
start=$(date +%s.%N)
check "--size 1e7 (huge)" 2 "$T" terrain procedural --seed 1 --size 1e7 -o "$tmp/x.tif"
check "--size 5000 (too many nodes)" 2 "$T" terrain procedural --seed 1 --size 5000 -o "$tmp/x.tif"
grep -q "limit" "$tmp/err" && ok "huge size message" || bad "huge size message: $(cat "$tmp/err")"
check "synthetic --size 1e7" 2 "$T" terrain synthetic flat --size 1e7 -o "$tmp/x.tif"
end=$(date +%s.%N)
awk -v s="$start" -v e="$end" 'BEGIN { exit !(e - s < 2) }' && ok "refused without allocating" || bad "huge sizes were slow"
[ ! -e "$tmp/x.tif" ] && ok "no output from failed runs" || bad "a failed run left $tmp/x.tif"
check "output in a missing directory" 1 "$T" terrain synthetic flat --size 2 --cell 0.5 -o "$tmp/no/such/dir/x.tif"
grep -q "no/such/dir" "$tmp/err" && ok "write error names the file" || bad "write error: $(cat "$tmp/err")"
check "info without a file" 2 "$T" terrain info
check "info two files" 2 "$T" terrain info a.tif b.tif

if ((fail)); then echo "some terrain CLI checks failed"; exit 1; fi
echo "all terrain CLI checks passed"
