#!/usr/bin/env bash
# CLI tests of `trav sweep`: a small map, band layout, nodata, bad input.
set -uo pipefail
cd "$(dirname "$0")/../.."
T=./bin/trav
W=tests/data/cnn/golden.trvw
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
check() { # description, then a command that must succeed
    local what=$1; shift
    if "$@" >"$tmp/out" 2>"$tmp/err"; then echo "ok   $what"; else
        echo "FAIL $what"; sed 's/^/     /' "$tmp/err" | head -5; fails=$((fails + 1)); fi
}
expect() { # description, expected exit code, stderr pattern, command...
    local what=$1 code=$2 pat=$3; shift 3
    "$@" >"$tmp/out" 2>"$tmp/err"; local rc=$?
    if [ "$rc" = "$code" ] && grep -q -- "$pat" "$tmp/err" "$tmp/out"; then echo "ok   $what"; else
        echo "FAIL $what (exit $rc, want $code; pattern '$pat')"; sed 's/^/     /' "$tmp/err" | head -5
        fails=$((fails + 1)); fi
}

check "help" $T sweep --help
grep -q "usage: trav sweep" "$tmp/out" || { echo "FAIL help text"; fails=$((fails + 1)); }
check "make terrain" $T terrain synthetic hill --size 20 --cell 0.1 -o "$tmp/t.tif"
check "sweep" $T sweep --terrain "$tmp/t.tif" --weights $W --spacing 0.5 --headings 4 \
    --speed 0.8,1.3 --threads 2 -o "$tmp/m.tif"
[ -s "$tmp/m.tif" ] || { echo "FAIL no output"; fails=$((fails + 1)); }
grep -q "40 x 40 points x 4 headings x 2 speeds" "$tmp/err" || {
    echo "FAIL summary line"; cat "$tmp/err"; fails=$((fails + 1)); }
if command -v gdalinfo >/dev/null; then
    gdalinfo -stats "$tmp/m.tif" >"$tmp/info" 2>/dev/null
    nb=$(grep -c "^Band " "$tmp/info")
    [ "$nb" = 24 ] || { echo "FAIL band count $nb != 24"; fails=$((fails + 1)); }
    grep -q "Description = L h=0deg v=0.80" "$tmp/info" &&
        grep -q "Description = A h=270deg v=1.30" "$tmp/info" &&
        grep -q "NoData Value=nan" "$tmp/info" || { echo "FAIL band descriptions / nodata"; fails=$((fails + 1)); }
    grep -q "Size is 40, 40" "$tmp/info" || { echo "FAIL raster size"; fails=$((fails + 1)); }
    echo "ok   gdalinfo checks"
fi
# Thread count does not change the maps.
check "sweep 1 thread" $T sweep --terrain "$tmp/t.tif" --weights $W --spacing 0.5 --headings 4 \
    --speed 0.8,1.3 --threads 1 --quiet -o "$tmp/m1.tif"
if command -v gdalinfo >/dev/null; then
    gdalinfo -checksum "$tmp/m.tif" | grep Checksum >"$tmp/c2"
    gdalinfo -checksum "$tmp/m1.tif" | grep Checksum >"$tmp/c1"
    cmp -s "$tmp/c1" "$tmp/c2" && echo "ok   1 vs 2 threads identical" ||
        { echo "FAIL 1 vs 2 threads differ"; fails=$((fails + 1)); }
fi
check "region" $T sweep --terrain "$tmp/t.tif" --weights $W --region 6,14,6,14 --spacing 1 \
    --quiet -o "$tmp/r.tif"
check "info" $T sweep --info --weights $W
grep -q "trav-cnn-1" "$tmp/out" || { echo "FAIL info output"; fails=$((fails + 1)); }

# Bad input.
expect "speed outside trained range warns" 0 "outside the range" \
    $T sweep --terrain "$tmp/t.tif" --weights $W --spacing 2 --speed 4 -o "$tmp/w.tif"
expect "missing -o" 2 "required" $T sweep --terrain "$tmp/t.tif" --weights $W
expect "missing terrain flag" 2 "required" $T sweep --weights $W -o "$tmp/x.tif"
expect "bad speed" 2 "speed" $T sweep --terrain "$tmp/t.tif" --weights $W --speed fast -o "$tmp/x.tif"
expect "negative spacing" 2 "spacing" $T sweep --terrain "$tmp/t.tif" --weights $W --spacing -1 -o "$tmp/x.tif"
expect "unknown option" 2 "unknown option" $T sweep --bogus
expect "missing terrain file" 1 "nonexistent" $T sweep --terrain "$tmp/nonexistent.tif" --weights $W -o "$tmp/x.tif"
expect "missing weights" 1 "cannot open" $T sweep --terrain "$tmp/t.tif" --weights "$tmp/none.trvw" -o "$tmp/x.tif"
head -c 5000 $W >"$tmp/trunc.trvw"
expect "truncated weights" 1 "truncated" $T sweep --terrain "$tmp/t.tif" --weights "$tmp/trunc.trvw" -o "$tmp/x.tif"
cp $W "$tmp/flip.trvw"
printf '\x55' | dd of="$tmp/flip.trvw" bs=1 seek=1000000 conv=notrunc status=none
expect "corrupt weights" 1 "CRC mismatch" $T sweep --terrain "$tmp/t.tif" --weights "$tmp/flip.trvw" -o "$tmp/x.tif"
echo "not weights" >"$tmp/text.trvw"
expect "not a weights file" 1 "magic" $T sweep --terrain "$tmp/t.tif" --weights "$tmp/text.trvw" -o "$tmp/x.tif"
expect "region outside terrain" 1 "not inside the terrain" \
    $T sweep --terrain "$tmp/t.tif" --weights $W --region 100,110,100,110 -o "$tmp/x.tif"
expect "spacing larger than terrain" 1 "spacing" \
    $T sweep --terrain "$tmp/t.tif" --weights $W --spacing 50 -o "$tmp/x.tif"
[ ! -e "$tmp/x.tif" ] || { echo "FAIL a failed run left an output"; fails=$((fails + 1)); }

echo "test_sweep_cli: $fails failure(s)"
((fails == 0))
