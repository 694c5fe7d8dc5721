#!/usr/bin/env bash
# trav sim collect | truth | drive: outputs, resume, bad input.
set -u   # no pipefail: the checks below judge a pipeline by its last command
. tests/cli/lib.sh
feature bullet || skip_suite "this trav was built without the simulator (WITH_BULLET=0)"

$T sim --help >/dev/null || die "sim --help"
$T sim collect --help >/dev/null || die "collect --help"
$T terrain synthetic flat --size 24 --cell 0.1 -o "$tmp/flat.tif" >/dev/null 2>&1 || die "terrain"
$T terrain synthetic flat --size 5 --cell 0.1 -o "$tmp/small.tif" >/dev/null 2>&1 || die "terrain small"

# collect, deterministic for the thread count
$T sim collect -t "$tmp/flat.tif" -n 2 -d 6 -s 5 -j 1 -q -o "$tmp/a.trd" || die "collect 1 thread"
$T sim collect -t "$tmp/flat.tif" -n 2 -d 6 -s 5 -j 2 -q -o "$tmp/b.trd" || die "collect 2 threads"
# an existing dataset is not overwritten by a repeated command (issue 24 #6): --resume or --force
cp "$tmp/b.trd" "$tmp/b0.trd"
$T sim collect -t "$tmp/flat.tif" -n 2 -d 6 -s 9 -q -o "$tmp/b.trd" 2>"$tmp/exists.err" && die "an existing dataset was overwritten"
grep -q "b.trd exists: --resume continues it, --force overwrites it" "$tmp/exists.err" || die "exists message: $(cat "$tmp/exists.err")"
cmp -s "$tmp/b.trd" "$tmp/b0.trd" || die "the refused run changed the dataset"
$T sim collect -t "$tmp/flat.tif" -n 2 -d 6 -s 5 -j 2 -q --force -o "$tmp/b.trd" || die "--force"
cmp -s <($T dataset export "$tmp/b.trd" -o - 2>/dev/null) <($T dataset export "$tmp/b0.trd" -o - 2>/dev/null) \
    || die "--force with the same command gave other records"
$T sim collect -t "$tmp/flat.tif" -n 2 -d 6 -q --force --resume -o "$tmp/b.trd" 2>/dev/null; test $? = 2 || die "--force --resume accepted"
$T dataset info "$tmp/a.trd" >"$tmp/a.txt" 2>&1 || die "dataset info"
$T dataset info "$tmp/b.trd" >"$tmp/b.txt" 2>&1 || die "dataset info b"
grep -q "records" "$tmp/a.txt" || die "no records line"
diff <(grep -v created "$tmp/a.txt" | grep -v "^file") <(grep -v created "$tmp/b.txt" | grep -v "^file") >/dev/null \
    || die "datasets differ between 1 and 2 threads"
# resume a finished run: nothing to add, still valid
$T sim collect -t "$tmp/flat.tif" -n 2 -d 6 -s 5 -q --resume -o "$tmp/a.trd" || die "resume"
# resume with a different header is refused
$T sim collect -t "$tmp/flat.tif" -n 3 -d 6 -s 5 -q --resume -o "$tmp/a.trd" 2>/dev/null && die "resume with other params accepted"

# resume after SIGKILL at random-ish times: each vehicle goes on with its last
# spawn in the file, simulated again with its random stream replayed, its
# stored windows dropped and its clock the uninterrupted run's step for step,
# so the resumed file is the uninterrupted one byte for byte (the header's
# creation time from SOURCE_DATE_EPOCH; docs/dataset.md); a resume of a
# complete file adds nothing
$T terrain procedural --seed 3 --size 30 --cell 0.1 -o "$tmp/proc.tif" >/dev/null 2>&1 || die "procedural terrain"
export SOURCE_DATE_EPOCH=1700000000
COL=(sim collect -t "$tmp/proc.tif" -n 2 -d 100 -s 7 -j 2 -q --checkpoint 5)
$T "${COL[@]}" -o "$tmp/u.trd" || die "uninterrupted collect"
count() {
    local n
    n=$($T dataset info "$1" --json 2>/dev/null | tr ',' '\n' | grep -m1 '"records"' | tr -dc 0-9)
    echo "${n:-0}"
}
records() { # sorted records without sim_time (the order and sim_time's last bits may differ)
    $T dataset export "$1" --columns x,y,heading,speed,L,E,A,d_tau,work,a_peak,t,vehicle_id,spawn_id,end_reason \
        -o - 2>/dev/null | sort
}
nu=$(count "$tmp/u.trd")
test "${nu:-0}" -gt 500 || die "uninterrupted run has only ${nu:-0} records"
kills=0
for k in 1 2 3 4; do
    c0=$(count "$tmp/r.trd")
    $T "${COL[@]}" --resume -o "$tmp/r.trd" 2>/dev/null &
    pid=$!
    # kill once the run has stored records of its own (whatever the
    # machine's speed), a random-ish while later
    for i in $(seq 400); do
        test "$(count "$tmp/r.trd")" -gt "${c0:-0}" && break
        kill -0 $pid 2>/dev/null || break
        sleep 0.05
    done
    sleep "0.$((RANDOM % 4))$((RANDOM % 10))"
    kill -KILL $pid 2>/dev/null && kills=$((kills + 1))
    wait $pid 2>/dev/null
    echo "  killed run $k: $(count "$tmp/r.trd") records"
done
$T "${COL[@]}" --resume -o "$tmp/r.trd" 2>"$tmp/resume.err" || die "final resume: $(cat "$tmp/resume.err")"
nr=$(count "$tmp/r.trd")
same=differ; cmp -s <(records "$tmp/u.trd") <(records "$tmp/r.trd") && same=identical
echo "  uninterrupted $nu records, after $kills kills and resumes $nr ($same records)"
cmp -s "$tmp/u.trd" "$tmp/r.trd" || die "the resumed file differs from the uninterrupted one ($nr vs $nu records, $same records)"
$T dataset export "$tmp/r.trd" --columns vehicle_id,sim_time,spawn_id -o "$tmp/r.csv" 2>/dev/null || die "export"
awk -F, 'NR > 1 { if ($2 > 100 || (($1) in last && $2 <= last[$1])) bad = 1; last[$1] = $2 }
         END { exit bad }' "$tmp/r.csv" || die "sim_time does not increase per vehicle over resumes"
test "$(awk -F, 'NR > 1 && $3 != prev { print $3; prev = $3 }' "$tmp/r.csv" | sort | uniq -d | wc -l)" -eq 0 \
    || die "a spawn's records are not together or spawn ids repeat"
$T "${COL[@]}" --resume -o "$tmp/r.trd" 2>/dev/null || die "resume of a complete file"
test "$(count "$tmp/r.trd")" = "$nr" || die "resume of a complete file added records"
# a torn tail is cut off with a warning, and what it held is simulated again
cp "$tmp/u.trd" "$tmp/t.trd"
truncate -s -200 "$tmp/t.trd"
$T sim collect -t "$tmp/proc.tif" -n 2 -d 100 -s 7 -j 1 --checkpoint 5 --resume -o "$tmp/t.trd" 2>"$tmp/torn.err" \
    || die "resume of a torn file"
grep -q "warning: .*torn tail" "$tmp/torn.err" || die "no torn-tail warning: $(cat "$tmp/torn.err")"
cmp -s "$tmp/u.trd" "$tmp/t.trd" || die "torn resume (one thread): the file differs from the uninterrupted one"
$T sim collect -t "$tmp/proc.tif" -n 2 -d 150 -s 7 -q --checkpoint -1 -o "$tmp/x.trd" 2>/dev/null; test $? -eq 2 || die "bad --checkpoint exit code"

# truth: 3-band raster on the sweep grid
$T sim truth -t "$tmp/flat.tif" --heading 30 --speed 1.3 --spacing 6 -q -o "$tmp/truth.tif" || die "truth"
test -s "$tmp/truth.tif" || die "truth output missing"
# by default truth lays the sweep's target-aligned grid, also on a DEM whose origin is not a
# multiple of the spacing (trav compare refuses maps on different grids); --no-tap the nodes' grid
python3 -c '
n = 241
print("ncols %d\nnrows %d\nxllcorner 1000.13\nyllcorner 5000.37\ncellsize 0.1" % (n, n))
for j in range(n): print(" ".join("0.0" for i in range(n)))' >"$tmp/shift.asc"
$T sim truth -t "$tmp/shift.asc" --spacing 6 -q -o "$tmp/trs.tif" 2>/dev/null || die "truth on a shifted DEM"
$T sweep --terrain "$tmp/shift.asc" --spacing 6 --heading-deg 0 -q -o "$tmp/sws.tif" 2>/dev/null || die "sweep on a shifted DEM"
$T compare "$tmp/trs.tif" "$tmp/sws.tif" >/dev/null 2>&1 || die "truth and sweep are not on one grid by default"
$T sim truth -t "$tmp/shift.asc" --spacing 6 --no-tap -q -o "$tmp/trn.tif" 2>/dev/null || die "truth --no-tap"
$T sweep --terrain "$tmp/shift.asc" --spacing 6 --heading-deg 0 --no-tap -q -o "$tmp/swn.tif" 2>/dev/null || die "sweep --no-tap"
$T compare "$tmp/trn.tif" "$tmp/swn.tif" >/dev/null 2>&1 || die "truth and sweep --no-tap are not on one grid"
$T compare "$tmp/trn.tif" "$tmp/sws.tif" 2>&1 | grep -q "are not on the same grid" || die "--no-tap truth vs tap sweep: no grid message"
# truth protocols: the run-up default prints its counts by reason and the cost,
# and records them in the metadata; each --start gives L ~ 1 on flat ground
$T sim truth -t "$tmp/flat.tif" --heading 0 --spacing 3 -o "$tmp/tr.tif" 2>"$tmp/tr.err" || die "truth run-up"
grep -q "(run-up)" "$tmp/tr.err" || die "run-up is not the default: $(cat "$tmp/tr.err")"
grep -q "NaN runs by reason: nofit [0-9]*, runup-off [0-9]*" "$tmp/tr.err" || die "no counts by reason: $(cat "$tmp/tr.err")"
grep -q "vehicle-s simulated" "$tmp/tr.err" || die "no cost line"
$T sweep --info "$tmp/tr.tif" >"$tmp/tr.info" 2>&1
grep -q "TRAV_TRUTH_START=run-up" "$tmp/tr.info" && grep -q "TRAV_TRUTH_RUNUP_M=6" "$tmp/tr.info" \
    && grep -q "TRAV_TRUTH_NAN=nofit [0-9]*, runup-off" "$tmp/tr.info" && grep -q "TRAV_TRUTH_POINTS=" "$tmp/tr.info" \
    || die "truth metadata: $(cat "$tmp/tr.info")"
for m in rest kick; do
    $T sim truth -t "$tmp/flat.tif" --start $m --spacing 3 -q -o "$tmp/t_$m.tif" || die "truth --start $m"
    $T sweep --info "$tmp/t_$m.tif" 2>&1 | grep -q "TRAV_TRUTH_START=$m" || die "--start $m metadata"
done
$T sim truth -t "$tmp/flat.tif" --start run-up --per-point --runup 5 --spacing 3 -q -o "$tmp/tp.tif" || die "--per-point"
# repeats: the _std bands after L, E, A, as trav sweep --uncertainty names them
$T sim truth -t "$tmp/flat.tif" --start kick --repeats 2 --jitter 0.05 --seed 3 --spacing 6 -q -o "$tmp/trep.tif" \
    || die "truth --repeats"
$T sweep --info "$tmp/trep.tif" >"$tmp/trep.info" 2>&1
grep -q "L_std h=0deg v=1.30" "$tmp/trep.info" && grep -q "A_std h=0deg v=1.30" "$tmp/trep.info" \
    && grep -q "TRAV_TRUTH_REPEATS=2 jitter 0.05 m seed 3" "$tmp/trep.info" || die "repeat bands: $(cat "$tmp/trep.info")"
$T sweep --info "$tmp/tr.tif" 2>&1 | grep -q "L_std" && die "std bands without --repeats"
# bad truth options: a message naming the option, exit 2
for bad in "--start sideways" "--runup 0.2" "--runup 500" "--repeats 0" "--jitter -1" "--jitter 4"; do
    out=$($T sim truth -t "$tmp/flat.tif" $bad -q -o "$tmp/x.tif" 2>&1); rc=$?
    [ $rc = 2 ] || die "truth $bad: exit $rc: $out"
    grep -qiE "start|runup|run-up|repeats|jitter" <<<"$out" || die "truth $bad: message: $out"
done
test -e "$tmp/x.tif" && die "a refused truth left an output"

# drive: CSV path
printf 'x,y\n6,6\n18,6\n18,18\n' >"$tmp/path.csv"
$T sim drive -t "$tmp/flat.tif" -p "$tmp/path.csv" -v 1.5 -q -o "$tmp/log.csv" || die "drive"
head -1 "$tmp/log.csv" | grep -q "^t,x,y,z,heading,speed,waist,s,L,E,A,power,stuck,energy_J,target,offline$" || die "drive log header"
test "$(wc -l <"$tmp/log.csv")" -gt 50 || die "drive log too short"
printf '{"type":"LineString","coordinates":[[6,12],[18,12]]}' >"$tmp/path.geojson"
$T sim drive -t "$tmp/flat.tif" -p "$tmp/path.geojson" -v 1.0 -q -o "$tmp/log2.csv" || die "drive geojson"
# a FeatureCollection whose first feature is a MultiPoint: the LineString is driven
printf '{"type":"FeatureCollection","features":[{"type":"Feature","properties":{},"geometry":{"type":"MultiPoint","coordinates":[[1,1],[2,2]]}},{"type":"Feature","properties":{},"geometry":{"type":"LineString","coordinates":[[6,12],[18,12]]}}]}' >"$tmp/fc.geojson"
$T sim drive -t "$tmp/flat.tif" -p "$tmp/fc.geojson" -v 1.0 -q -o "$tmp/log3.csv" || die "drive geojson collection"
awk -F, 'NR == 2 { if ($2 < 5 || $2 > 7 || $3 < 11 || $3 > 13) exit 1 }' "$tmp/log3.csv" || die "drive geojson collection: starts at the LineString"
printf '{"type":"MultiPoint","coordinates":[[1,1],[2,2]]}' >"$tmp/mp.geojson"
out=$($T sim drive -t "$tmp/flat.tif" -p "$tmp/mp.geojson" -v 1.0 -q -o "$tmp/log4.csv" 2>&1); rc=$?
[ $rc = 1 ] && grep -q "no LineString" <<<"$out" || die "drive geojson without LineString: exit $rc: $out"
# --speed 0: a braked hold for --time s; L, E undefined (nan), A measured
$T sim drive -t "$tmp/flat.tif" -p "$tmp/path.csv" -v 0 --time 3 -q -o "$tmp/hold.csv" || die "drive --speed 0"
test "$(wc -l <"$tmp/hold.csv")" -eq 62 || die "drive --speed 0 --time 3: $(wc -l <"$tmp/hold.csv") lines, expected 1 + 61"
awk -F, 'NR > 1 && ($9 != "nan" || $10 != "nan") { exit 1 }' "$tmp/hold.csv" || die "L/E not nan at speed 0"
awk -F, 'NR > 1 && NR < 40 && $11 == "nan" { exit 1 }' "$tmp/hold.csv" || die "A not measured at speed 0"
awk -F, 'NR > 1 && $6 > 0.02 { exit 1 }' "$tmp/hold.csv" || die "the braked vehicle moves"
# --hold, --ramp, --steer fixed: still for 1 s, then straight along the first
# segment (the path turns at x = 18, the vehicle does not); L, E nan only for
# windows that end before the ramp starts
$T sim drive -t "$tmp/flat.tif" -p "$tmp/path.csv" -v 1.0 --hold 1 --ramp 2 --steer fixed --time 8 -q \
    -o "$tmp/ramp.csv" || die "drive --hold --ramp --steer fixed"
awk -F, 'NR > 1 && $1 < 0.95 && $6 > 0.02 { exit 1 }' "$tmp/ramp.csv" || die "moves during --hold"
awk -F, 'NR > 1 && $1 < 0.0001 + 0.0 && $9 != "nan" { exit 1 }
         NR > 1 && $1 > 0.5 && $1 < 6.5 && $9 == "nan" { exit 1 }' "$tmp/ramp.csv" || die "L nan pattern with --hold"
awk -F, 'NR > 1 && ($7 > 0.01 || $7 < -0.01 || $3 > 6.3 || $3 < 5.7) { exit 1 }' "$tmp/ramp.csv" \
    || die "--steer fixed turned"
awk -F, 'NR > 1 && $1 > 1.0 && $1 < 3.0 && $6 > 1.0 * ($1 - 1.0) / 2.0 + 0.15 { exit 1 }' "$tmp/ramp.csv" \
    || die "speed runs ahead of the --ramp target"
tail -1 "$tmp/ramp.csv" | awk -F, '{ exit !($1 > 7.9 && $2 > 8.5) }' || die "--time 8 / distance: $(tail -1 "$tmp/ramp.csv")"
# --keep-going: a 1 m step stops the vehicle; the stuck column says so, the run goes on
$T terrain synthetic step --height 1 --size 30 --cell 0.1 -o "$tmp/step.tif" >/dev/null 2>&1 || die "step terrain"
printf 'x,y\n7,15\n26,15\n' >"$tmp/step.csv"
$T sim drive -t "$tmp/step.tif" -p "$tmp/step.csv" -v 1.0 -q -o "$tmp/stop.csv" || die "drive into a step"
test "$(awk -F, '$13 == 1' "$tmp/stop.csv" | wc -l)" -eq 1 || die "the run does not stop at the first stuck row"
$T sim drive -t "$tmp/step.tif" -p "$tmp/step.csv" -v 1.0 --keep-going --time 25 -q -o "$tmp/keep.csv" || die "--keep-going"
test "$(awk -F, '$13 == 1' "$tmp/keep.csv" | wc -l)" -gt 5 || die "--keep-going: stuck not logged"
tail -1 "$tmp/keep.csv" | awk -F, '{ exit !($1 > 24.9) }' || die "--keep-going stopped early"
# bad protocol values: exit 2 with a message
for bad in "--speed -1" "--speed 21" "--hold -1" "--hold x" "--ramp nan" "--ramp -2" "--steer bogus" \
           "--time 0" "--time -3"; do
    out=$($T sim drive -t "$tmp/flat.tif" -p "$tmp/path.csv" $bad -q -o "$tmp/x.csv" 2>&1); rc=$?
    test $rc -eq 2 || die "drive $bad: exit $rc"
    echo "$out" | grep -q -- "${bad%% *}" || die "drive $bad: message '$out'"
done
$T sim drive --help | grep -q -- "--keep-going" || die "drive --help lacks --keep-going"

# bad input: clear errors, non-zero exit, no crash
printf '[wheel]\nradius_m = 0.7\ncolour = red\n' >"$tmp/bad.ini"
out=$($T sim collect -t "$tmp/flat.tif" -V "$tmp/bad.ini" -d 1 -o "$tmp/x.trd" 2>&1); rc=$?
test $rc -ne 0 || die "bad vehicle accepted"
echo "$out" | grep -q "bad.ini:3: unknown key 'wheel.colour'" || die "bad vehicle message: $out"
printf '[front_frame]\nmass_kg = -1\n' >"$tmp/neg.ini"
$T sim truth -t "$tmp/flat.tif" -V "$tmp/neg.ini" -o "$tmp/x.tif" 2>&1 | grep -q "mass_kg" || die "negative mass message"
out=$($T sim collect -t "$tmp/small.tif" -d 1 -o "$tmp/x.trd" 2>&1) && die "small terrain accepted"
echo "$out" | grep -qi "small" || die "small terrain message: $out"
$T sim collect -t "$tmp/missing.tif" -d 1 -o "$tmp/x.trd" 2>/dev/null && die "missing terrain accepted"
$T sim collect -t "$tmp/flat.tif" -d 1 -o "$tmp/nodir/x.trd" 2>/dev/null && die "unwritable output accepted"
$T sim collect -t "$tmp/flat.tif" -d -3 -o "$tmp/x.trd" 2>/dev/null; test $? -eq 2 || die "bad duration exit code"
$T sim drive -t "$tmp/flat.tif" -p "$tmp/missing.csv" 2>/dev/null && die "missing path accepted"
printf 'x,y\n1,1\n' >"$tmp/one.csv"
$T sim drive -t "$tmp/flat.tif" -p "$tmp/one.csv" 2>/dev/null && die "one-point path accepted"
$T sim bogus 2>/dev/null; test $? -eq 2 || die "unknown subcommand exit code"
echo "test_sim_cli: ok"
