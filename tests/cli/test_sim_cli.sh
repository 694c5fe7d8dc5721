#!/usr/bin/env bash
# trav sim collect | truth | drive: outputs, resume, bad input.
set -u
T=${TRAV:-./bin/trav}
D=$(mktemp -d)
trap 'rm -rf "$D"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
case " $($T --version | sed -n 's/^features://p') " in
    *" bullet "*) ;;
    *) echo "skip: this trav was built without the simulator (WITH_BULLET=0)"; exit 77 ;;
esac

$T sim --help >/dev/null || fail "sim --help"
$T sim collect --help >/dev/null || fail "collect --help"
$T terrain synthetic flat --size 24 --cell 0.1 -o "$D/flat.tif" >/dev/null 2>&1 || fail "terrain"
$T terrain synthetic flat --size 5 --cell 0.1 -o "$D/small.tif" >/dev/null 2>&1 || fail "terrain small"

# collect, deterministic for the thread count
$T sim collect -t "$D/flat.tif" -n 2 -d 6 -s 5 -j 1 -q -o "$D/a.trd" || fail "collect 1 thread"
$T sim collect -t "$D/flat.tif" -n 2 -d 6 -s 5 -j 2 -q -o "$D/b.trd" || fail "collect 2 threads"
# an existing dataset is not overwritten by a repeated command (issue 24 #6): --resume or --force
cp "$D/b.trd" "$D/b0.trd"
$T sim collect -t "$D/flat.tif" -n 2 -d 6 -s 9 -q -o "$D/b.trd" 2>"$D/exists.err" && fail "an existing dataset was overwritten"
grep -q "b.trd exists: --resume continues it, --force overwrites it" "$D/exists.err" || fail "exists message: $(cat "$D/exists.err")"
cmp -s "$D/b.trd" "$D/b0.trd" || fail "the refused run changed the dataset"
$T sim collect -t "$D/flat.tif" -n 2 -d 6 -s 5 -j 2 -q --force -o "$D/b.trd" || fail "--force"
cmp -s <($T dataset export "$D/b.trd" -o - 2>/dev/null) <($T dataset export "$D/b0.trd" -o - 2>/dev/null) \
    || fail "--force with the same command gave other records"
$T sim collect -t "$D/flat.tif" -n 2 -d 6 -q --force --resume -o "$D/b.trd" 2>/dev/null; test $? = 2 || fail "--force --resume accepted"
$T dataset info "$D/a.trd" >"$D/a.txt" 2>&1 || fail "dataset info"
$T dataset info "$D/b.trd" >"$D/b.txt" 2>&1 || fail "dataset info b"
grep -q "records" "$D/a.txt" || fail "no records line"
diff <(grep -v created "$D/a.txt" | grep -v "^file") <(grep -v created "$D/b.txt" | grep -v "^file") >/dev/null \
    || fail "datasets differ between 1 and 2 threads"
# resume a finished run: nothing to add, still valid
$T sim collect -t "$D/flat.tif" -n 2 -d 6 -s 5 -q --resume -o "$D/a.trd" || fail "resume"
# resume with a different header is refused
$T sim collect -t "$D/flat.tif" -n 3 -d 6 -s 5 -q --resume -o "$D/a.trd" 2>/dev/null && fail "resume with other params accepted"

# resume after SIGKILL at random-ish times: each vehicle goes on with its last
# spawn in the file, simulated again with its random stream replayed, its
# stored windows dropped and its clock the uninterrupted run's step for step,
# so the resumed file is the uninterrupted one byte for byte (the header's
# creation time from SOURCE_DATE_EPOCH; docs/dataset.md); a resume of a
# complete file adds nothing
$T terrain procedural --seed 3 --size 30 --cell 0.1 -o "$D/proc.tif" >/dev/null 2>&1 || fail "procedural terrain"
export SOURCE_DATE_EPOCH=1700000000
COL=(sim collect -t "$D/proc.tif" -n 2 -d 100 -s 7 -j 2 -q --checkpoint 5)
$T "${COL[@]}" -o "$D/u.trd" || fail "uninterrupted collect"
count() {
    local n
    n=$($T dataset info "$1" --json 2>/dev/null | tr ',' '\n' | grep -m1 '"records"' | tr -dc 0-9)
    echo "${n:-0}"
}
records() { # sorted records without sim_time (the order and sim_time's last bits may differ)
    $T dataset export "$1" --columns x,y,heading,speed,L,E,A,d_tau,work,a_peak,t,vehicle_id,spawn_id,end_reason \
        -o - 2>/dev/null | sort
}
nu=$(count "$D/u.trd")
test "${nu:-0}" -gt 500 || fail "uninterrupted run has only ${nu:-0} records"
kills=0
for k in 1 2 3 4; do
    c0=$(count "$D/r.trd")
    $T "${COL[@]}" --resume -o "$D/r.trd" 2>/dev/null &
    pid=$!
    # kill once the run has stored records of its own (whatever the
    # machine's speed), a random-ish while later
    for i in $(seq 400); do
        test "$(count "$D/r.trd")" -gt "${c0:-0}" && break
        kill -0 $pid 2>/dev/null || break
        sleep 0.05
    done
    sleep "0.$((RANDOM % 4))$((RANDOM % 10))"
    kill -KILL $pid 2>/dev/null && kills=$((kills + 1))
    wait $pid 2>/dev/null
    echo "  killed run $k: $(count "$D/r.trd") records"
done
$T "${COL[@]}" --resume -o "$D/r.trd" 2>"$D/resume.err" || fail "final resume: $(cat "$D/resume.err")"
nr=$(count "$D/r.trd")
same=differ; cmp -s <(records "$D/u.trd") <(records "$D/r.trd") && same=identical
echo "  uninterrupted $nu records, after $kills kills and resumes $nr ($same records)"
cmp -s "$D/u.trd" "$D/r.trd" || fail "the resumed file differs from the uninterrupted one ($nr vs $nu records, $same records)"
$T dataset export "$D/r.trd" --columns vehicle_id,sim_time,spawn_id -o "$D/r.csv" 2>/dev/null || fail "export"
awk -F, 'NR > 1 { if ($2 > 100 || (($1) in last && $2 <= last[$1])) bad = 1; last[$1] = $2 }
         END { exit bad }' "$D/r.csv" || fail "sim_time does not increase per vehicle over resumes"
test "$(awk -F, 'NR > 1 && $3 != prev { print $3; prev = $3 }' "$D/r.csv" | sort | uniq -d | wc -l)" -eq 0 \
    || fail "a spawn's records are not together or spawn ids repeat"
$T "${COL[@]}" --resume -o "$D/r.trd" 2>/dev/null || fail "resume of a complete file"
test "$(count "$D/r.trd")" = "$nr" || fail "resume of a complete file added records"
# a torn tail is cut off with a warning, and what it held is simulated again
cp "$D/u.trd" "$D/t.trd"
truncate -s -200 "$D/t.trd"
$T sim collect -t "$D/proc.tif" -n 2 -d 100 -s 7 -j 1 --checkpoint 5 --resume -o "$D/t.trd" 2>"$D/torn.err" \
    || fail "resume of a torn file"
grep -q "warning: .*torn tail" "$D/torn.err" || fail "no torn-tail warning: $(cat "$D/torn.err")"
cmp -s "$D/u.trd" "$D/t.trd" || fail "torn resume (one thread): the file differs from the uninterrupted one"
$T sim collect -t "$D/proc.tif" -n 2 -d 150 -s 7 -q --checkpoint -1 -o "$D/x.trd" 2>/dev/null; test $? -eq 2 || fail "bad --checkpoint exit code"

# truth: 3-band raster on the sweep grid
$T sim truth -t "$D/flat.tif" --heading 30 --speed 1.3 --spacing 6 -q -o "$D/truth.tif" || fail "truth"
test -s "$D/truth.tif" || fail "truth output missing"
# truth protocols: the run-up default prints its counts by reason and the cost,
# and records them in the metadata; each --start gives L ~ 1 on flat ground
$T sim truth -t "$D/flat.tif" --heading 0 --spacing 3 -o "$D/tr.tif" 2>"$D/tr.err" || fail "truth run-up"
grep -q "(run-up)" "$D/tr.err" || fail "run-up is not the default: $(cat "$D/tr.err")"
grep -q "NaN runs by reason: nofit [0-9]*, runup-off [0-9]*" "$D/tr.err" || fail "no counts by reason: $(cat "$D/tr.err")"
grep -q "vehicle-s simulated" "$D/tr.err" || fail "no cost line"
$T sweep --info "$D/tr.tif" >"$D/tr.info" 2>&1
grep -q "TRAV_TRUTH_START=run-up" "$D/tr.info" && grep -q "TRAV_TRUTH_RUNUP_M=6" "$D/tr.info" \
    && grep -q "TRAV_TRUTH_NAN=nofit [0-9]*, runup-off" "$D/tr.info" && grep -q "TRAV_TRUTH_POINTS=" "$D/tr.info" \
    || fail "truth metadata: $(cat "$D/tr.info")"
for m in rest kick; do
    $T sim truth -t "$D/flat.tif" --start $m --spacing 3 -q -o "$D/t_$m.tif" || fail "truth --start $m"
    $T sweep --info "$D/t_$m.tif" 2>&1 | grep -q "TRAV_TRUTH_START=$m" || fail "--start $m metadata"
done
$T sim truth -t "$D/flat.tif" --start run-up --per-point --runup 5 --spacing 3 -q -o "$D/tp.tif" || fail "--per-point"
# repeats: the _std bands after L, E, A, as trav sweep --uncertainty names them
$T sim truth -t "$D/flat.tif" --start kick --repeats 2 --jitter 0.05 --seed 3 --spacing 6 -q -o "$D/trep.tif" \
    || fail "truth --repeats"
$T sweep --info "$D/trep.tif" >"$D/trep.info" 2>&1
grep -q "L_std h=0deg v=1.30" "$D/trep.info" && grep -q "A_std h=0deg v=1.30" "$D/trep.info" \
    && grep -q "TRAV_TRUTH_REPEATS=2 jitter 0.05 m seed 3" "$D/trep.info" || fail "repeat bands: $(cat "$D/trep.info")"
$T sweep --info "$D/tr.tif" 2>&1 | grep -q "L_std" && fail "std bands without --repeats"
# bad truth options: a message naming the option, exit 2
for bad in "--start sideways" "--runup 0.2" "--runup 500" "--repeats 0" "--jitter -1" "--jitter 4"; do
    out=$($T sim truth -t "$D/flat.tif" $bad -q -o "$D/x.tif" 2>&1); rc=$?
    [ $rc = 2 ] || fail "truth $bad: exit $rc: $out"
    grep -qiE "start|runup|run-up|repeats|jitter" <<<"$out" || fail "truth $bad: message: $out"
done
test -e "$D/x.tif" && fail "a refused truth left an output"

# drive: CSV path
printf 'x,y\n6,6\n18,6\n18,18\n' >"$D/path.csv"
$T sim drive -t "$D/flat.tif" -p "$D/path.csv" -v 1.5 -q -o "$D/log.csv" || fail "drive"
head -1 "$D/log.csv" | grep -q "^t,x,y,z,heading,speed,waist,s,L,E,A,power,stuck,energy_J,target,offline$" || fail "drive log header"
test "$(wc -l <"$D/log.csv")" -gt 50 || fail "drive log too short"
printf '{"type":"LineString","coordinates":[[6,12],[18,12]]}' >"$D/path.geojson"
$T sim drive -t "$D/flat.tif" -p "$D/path.geojson" -v 1.0 -q -o "$D/log2.csv" || fail "drive geojson"
# a FeatureCollection whose first feature is a MultiPoint: the LineString is driven
printf '{"type":"FeatureCollection","features":[{"type":"Feature","properties":{},"geometry":{"type":"MultiPoint","coordinates":[[1,1],[2,2]]}},{"type":"Feature","properties":{},"geometry":{"type":"LineString","coordinates":[[6,12],[18,12]]}}]}' >"$D/fc.geojson"
$T sim drive -t "$D/flat.tif" -p "$D/fc.geojson" -v 1.0 -q -o "$D/log3.csv" || fail "drive geojson collection"
awk -F, 'NR == 2 { if ($2 < 5 || $2 > 7 || $3 < 11 || $3 > 13) exit 1 }' "$D/log3.csv" || fail "drive geojson collection: starts at the LineString"
printf '{"type":"MultiPoint","coordinates":[[1,1],[2,2]]}' >"$D/mp.geojson"
out=$($T sim drive -t "$D/flat.tif" -p "$D/mp.geojson" -v 1.0 -q -o "$D/log4.csv" 2>&1); rc=$?
[ $rc = 1 ] && grep -q "no LineString" <<<"$out" || fail "drive geojson without LineString: exit $rc: $out"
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
