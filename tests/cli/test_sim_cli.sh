#!/usr/bin/env bash
# trav sim collect | truth | drive: outputs, resume, bad input.
set -u
T=${TRAV:-./bin/trav}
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
head -1 "$D/log.csv" | grep -q "^t,x,y,z,heading,speed,waist,s,L,E,A,power,stuck$" || fail "drive log header"
test "$(wc -l <"$D/log.csv")" -gt 50 || fail "drive log too short"
printf '{"type":"LineString","coordinates":[[6,12],[18,12]]}' >"$D/path.geojson"
$T sim drive -t "$D/flat.tif" -p "$D/path.geojson" -v 1.0 -q -o "$D/log2.csv" || fail "drive geojson"
# --speed 0: a braked hold for --time s; L, E undefined (nan), A measured
$T sim drive -t "$D/flat.tif" -p "$D/path.csv" -v 0 --time 3 -q -o "$D/hold.csv" || fail "drive --speed 0"
test "$(wc -l <"$D/hold.csv")" -eq 62 || fail "drive --speed 0 --time 3: $(wc -l <"$D/hold.csv") lines, expected 1 + 61"
awk -F, 'NR > 1 && ($9 != "nan" || $10 != "nan") { exit 1 }' "$D/hold.csv" || fail "L/E not nan at speed 0"
awk -F, 'NR > 1 && NR < 40 && $11 == "nan" { exit 1 }' "$D/hold.csv" || fail "A not measured at speed 0"
awk -F, 'NR > 1 && $6 > 0.02 { exit 1 }' "$D/hold.csv" || fail "the braked vehicle moves"
# --hold, --ramp, --steer fixed: still for 1 s, then straight along the first
# segment (the path turns at x = 18, the vehicle does not); L, E nan only for
# windows that end before the ramp starts
$T sim drive -t "$D/flat.tif" -p "$D/path.csv" -v 1.0 --hold 1 --ramp 2 --steer fixed --time 8 -q \
    -o "$D/ramp.csv" || fail "drive --hold --ramp --steer fixed"
awk -F, 'NR > 1 && $1 < 0.95 && $6 > 0.02 { exit 1 }' "$D/ramp.csv" || fail "moves during --hold"
awk -F, 'NR > 1 && $1 < 0.0001 + 0.0 && $9 != "nan" { exit 1 }
         NR > 1 && $1 > 0.5 && $1 < 6.5 && $9 == "nan" { exit 1 }' "$D/ramp.csv" || fail "L nan pattern with --hold"
awk -F, 'NR > 1 && ($7 > 0.01 || $7 < -0.01 || $3 > 6.3 || $3 < 5.7) { exit 1 }' "$D/ramp.csv" \
    || fail "--steer fixed turned"
awk -F, 'NR > 1 && $1 > 1.0 && $1 < 3.0 && $6 > 1.0 * ($1 - 1.0) / 2.0 + 0.15 { exit 1 }' "$D/ramp.csv" \
    || fail "speed runs ahead of the --ramp target"
tail -1 "$D/ramp.csv" | awk -F, '{ exit !($1 > 7.9 && $2 > 8.5) }' || fail "--time 8 / distance: $(tail -1 "$D/ramp.csv")"
# --keep-going: a 1 m step stops the vehicle; the stuck column says so, the run goes on
$T terrain synthetic step --height 1 --size 30 --cell 0.1 -o "$D/step.tif" >/dev/null 2>&1 || fail "step terrain"
printf 'x,y\n7,15\n26,15\n' >"$D/step.csv"
$T sim drive -t "$D/step.tif" -p "$D/step.csv" -v 1.0 -q -o "$D/stop.csv" || fail "drive into a step"
test "$(awk -F, '$13 == 1' "$D/stop.csv" | wc -l)" -eq 1 || fail "the run does not stop at the first stuck row"
$T sim drive -t "$D/step.tif" -p "$D/step.csv" -v 1.0 --keep-going --time 25 -q -o "$D/keep.csv" || fail "--keep-going"
test "$(awk -F, '$13 == 1' "$D/keep.csv" | wc -l)" -gt 5 || fail "--keep-going: stuck not logged"
tail -1 "$D/keep.csv" | awk -F, '{ exit !($1 > 24.9) }' || fail "--keep-going stopped early"
# bad protocol values: exit 2 with a message
for bad in "--speed -1" "--speed 21" "--hold -1" "--hold x" "--ramp nan" "--ramp -2" "--steer bogus" \
           "--time 0" "--time -3"; do
    out=$($T sim drive -t "$D/flat.tif" -p "$D/path.csv" $bad -q -o "$D/x.csv" 2>&1); rc=$?
    test $rc -eq 2 || fail "drive $bad: exit $rc"
    echo "$out" | grep -q -- "${bad%% *}" || fail "drive $bad: message '$out'"
done
$T sim drive --help | grep -q -- "--keep-going" || fail "drive --help lacks --keep-going"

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
