#!/usr/bin/env bash
# trav sim collect | truth | drive: outputs, resume, bad input.
set -u
T=./bin/trav
D=$(mktemp -d)
trap 'rm -rf "$D"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

$T sim --help >/dev/null || fail "sim --help"
$T sim collect --help >/dev/null || fail "collect --help"
$T terrain synthetic flat --size 24 --cell 0.1 -o "$D/flat.tif" >/dev/null 2>&1 || fail "terrain"
$T terrain synthetic flat --size 5 --cell 0.1 -o "$D/small.tif" >/dev/null 2>&1 || fail "terrain small"

# collect, deterministic for the thread count
$T sim collect -t "$D/flat.tif" -n 2 -d 6 -s 5 -j 1 -q -o "$D/a.trd" || fail "collect 1 thread"
$T sim collect -t "$D/flat.tif" -n 2 -d 6 -s 5 -j 2 -q -o "$D/b.trd" || fail "collect 2 threads"
$T dataset info "$D/a.trd" >"$D/a.txt" 2>&1 || fail "dataset info"
$T dataset info "$D/b.trd" >"$D/b.txt" 2>&1 || fail "dataset info b"
grep -q "records" "$D/a.txt" || fail "no records line"
diff <(grep -v created "$D/a.txt" | grep -v "^file") <(grep -v created "$D/b.txt" | grep -v "^file") >/dev/null \
    || fail "datasets differ between 1 and 2 threads"
# resume a finished run: nothing to add, still valid
$T sim collect -t "$D/flat.tif" -n 2 -d 6 -s 5 -q --resume -o "$D/a.trd" || fail "resume"
# resume with a different header is refused
$T sim collect -t "$D/flat.tif" -n 3 -d 6 -s 5 -q --resume -o "$D/a.trd" 2>/dev/null && fail "resume with other params accepted"

# truth: 3-band raster on the sweep grid
$T sim truth -t "$D/flat.tif" --heading 30 --speed 1.3 --spacing 6 -q -o "$D/truth.tif" || fail "truth"
test -s "$D/truth.tif" || fail "truth output missing"

# drive: CSV path
printf 'x,y\n6,6\n18,6\n18,18\n' >"$D/path.csv"
$T sim drive -t "$D/flat.tif" -p "$D/path.csv" -v 1.5 -q -o "$D/log.csv" || fail "drive"
head -1 "$D/log.csv" | grep -q "^t,x,y,z,heading,speed,waist,s,L,E,A,power" || fail "drive log header"
test "$(wc -l <"$D/log.csv")" -gt 50 || fail "drive log too short"
printf '{"type":"LineString","coordinates":[[6,12],[18,12]]}' >"$D/path.geojson"
$T sim drive -t "$D/flat.tif" -p "$D/path.geojson" -v 1.0 -q -o "$D/log2.csv" || fail "drive geojson"

# bad input: clear errors, non-zero exit, no crash
printf '[wheel]\nradius_m = 0.7\ncolour = red\n' >"$D/bad.ini"
out=$($T sim collect -t "$D/flat.tif" -V "$D/bad.ini" -d 1 -o "$D/x.trd" 2>&1); rc=$?
test $rc -ne 0 || fail "bad vehicle accepted"
echo "$out" | grep -q "bad.ini:3: unknown key 'wheel.colour'" || fail "bad vehicle message: $out"
printf '[front_frame]\nmass_kg = -1\n' >"$D/neg.ini"
$T sim truth -t "$D/flat.tif" -V "$D/neg.ini" -o "$D/x.tif" 2>&1 | grep -q "mass_kg" || fail "negative mass message"
out=$($T sim collect -t "$D/small.tif" -d 1 -o "$D/x.trd" 2>&1) && fail "small terrain accepted"
echo "$out" | grep -qi "small" || fail "small terrain message: $out"
$T sim collect -t "$D/missing.tif" -d 1 -o "$D/x.trd" 2>/dev/null && fail "missing terrain accepted"
$T sim collect -t "$D/flat.tif" -d 1 -o "$D/nodir/x.trd" 2>/dev/null && fail "unwritable output accepted"
$T sim collect -t "$D/flat.tif" -d -3 -o "$D/x.trd" 2>/dev/null; test $? -eq 2 || fail "bad duration exit code"
$T sim drive -t "$D/flat.tif" -p "$D/missing.csv" 2>/dev/null && fail "missing path accepted"
printf 'x,y\n1,1\n' >"$D/one.csv"
$T sim drive -t "$D/flat.tif" -p "$D/one.csv" 2>/dev/null && fail "one-point path accepted"
$T sim bogus 2>/dev/null; test $? -eq 2 || fail "unknown subcommand exit code"
echo "test_sim_cli: ok"
