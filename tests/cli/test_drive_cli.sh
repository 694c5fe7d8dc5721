#!/usr/bin/env bash
# trav sim drive: the summary (--summary), the route energy (energy_J), the
# planned speed profile and its parsing errors, the adaptive follower.
set -u   # no pipefail: the checks below judge a pipeline by its last command
. tests/cli/lib.sh
PY=${PYTHON:-python3}
feature bullet || skip_suite "this trav was built without the simulator (WITH_BULLET=0)"
# jget FILE KEY: a value of the summary JSON
jget() { $PY -c 'import json,sys; v=json.load(open(sys.argv[1]))[sys.argv[2]]; print("null" if v is None else str(v).lower())' "$1" "$2"; }

$T terrain synthetic flat --size 40 --cell 0.1 -o "$tmp/flat.tif" >/dev/null 2>&1 || die "flat terrain"
$T terrain synthetic incline --deg 10 --size 40 --cell 0.1 -o "$tmp/inc.tif" >/dev/null 2>&1 || die "incline terrain"
$T terrain synthetic step --height 1 --size 30 --cell 0.1 -o "$tmp/step.tif" >/dev/null 2>&1 || die "step terrain"

# flat, straight: reached; the summary's energy is the log's last energy_J, at
# most the positive work, and close to the E column's energy (sum E E0 d)
printf 'x,y\n8,20\n32,20\n' >"$tmp/st.csv"
$T sim drive -t "$tmp/flat.tif" -p "$tmp/st.csv" -v 1.0 --hold 1 --ramp 2 -o "$tmp/st.log" --summary "$tmp/st.json" \
    2>"$tmp/st.err" || die "drive flat: $(cat "$tmp/st.err")"
head -1 "$tmp/st.log" | grep -q ",stuck,energy_J,target,offline$" || die "log header: $(head -1 "$tmp/st.log")"
grep -q "reached the end of the path (goal" "$tmp/st.err" || die "summary line: $(cat "$tmp/st.err")"
[ "$(jget "$tmp/st.json" reached)" = true ] && [ "$(jget "$tmp/st.json" stop)" = goal ] || die "flat: not reached: $(cat "$tmp/st.json")"
$PY - "$tmp/st.json" "$tmp/st.log" <<'EOF' || die "flat energy"
import json, sys, csv
s = json.load(open(sys.argv[1]))
rows = list(csv.DictReader(open(sys.argv[2])))
last = float(rows[-1]["energy_J"])
assert abs(s["energy_J"] - last) <= 0.1 + 1e-6 * last, (s["energy_J"], last)
assert 0 < s["energy_J"] <= s["positive_work_J"] + 1e-6, s
assert float(rows[0]["energy_J"]) == 0, rows[0]
assert s["distance_m"] > 22 and s["distance_m"] < 25, s["distance_m"]
assert abs(s["time_s"] - (s["t_s"] - 1.0)) < 1e-9, s
assert s["offline_max_m"] < 0.05, s["offline_max_m"]
assert abs(s["path_length_m"] - 24) < 1e-9 and s["s_m"] > 22, s
assert s["min_L"] > 0.9, s["min_L"]   # the start's ramp is excluded
assert s["first_stuck_t_s"] is None and s["mass_kg"] > 1e4, s
EOF
# the same energy from E: sum over the 1 s windows from the release of E * E0 * d_tau
# (d_tau ~ the speed over the window); the route energy within 10 %, kinetic
# energy of the start included
$PY - "$tmp/st.json" "$tmp/st.log" <<'EOF' || die "energy vs the E column"
import json, sys, csv
s = json.load(open(sys.argv[1]))
rows = list(csv.DictReader(open(sys.argv[2])))
t = [float(r["t"]) for r in rows]
tot = 0.0
for i, r in enumerate(rows):
    if t[i] >= 1.0 - 1e-9 and abs(round(t[i] - 1.0) - (t[i] - 1.0)) < 1e-6 and r["E"] != "nan":
        j = i + 20
        if j < len(rows):
            d = ((float(rows[j]["x"]) - float(r["x"]))**2 + (float(rows[j]["y"]) - float(r["y"]))**2) ** 0.5
            tot += float(r["E"]) * 700e3 * d
# the windows E covers end a second before the stop: compare up to there
i_end = max(i for i in range(len(rows)) if rows[i]["E"] != "nan") + 20
ref = float(rows[min(i_end, len(rows) - 1)]["energy_J"])
assert abs(tot - ref) <= 0.1 * ref + 50, (tot, ref)
EOF

# climbing a 10 degree plane: the energy is at least m g h
printf 'x,y\n8,20\n32,20\n' >"$tmp/up.csv"
$T sim drive -t "$tmp/inc.tif" -p "$tmp/up.csv" -v 1.0 --hold 1 --ramp 2 -q -o "$tmp/up.log" --summary "$tmp/up.json" \
    || die "drive up the incline"
$PY - "$tmp/up.json" "$tmp/up.log" <<'EOF' || die "incline energy"
import json, sys, csv
s = json.load(open(sys.argv[1]))
rows = list(csv.DictReader(open(sys.argv[2])))
assert s["reached"], s
dz = float(rows[-1]["z"]) - float(rows[0]["z"])
assert dz > 3.5, dz
mgh = s["mass_kg"] * 9.81 * dz
assert s["energy_J"] >= mgh, (s["energy_J"], mgh)
assert s["energy_J"] < 1.5 * mgh, (s["energy_J"], mgh)
# never below m g h along the way (the joint's climb since the release, 1 kJ for the
# open window's rounding)
for r in rows[::20]:
    h = float(r["z"]) - float(rows[0]["z"])
    assert float(r["energy_J"]) >= s["mass_kg"] * 9.81 * h - 1e3, (r["t"], r["energy_J"], h)
EOF
# down the same plane: no regeneration, the route energy is never negative
printf 'x,y\n32,20\n8,20\n' >"$tmp/down.csv"
$T sim drive -t "$tmp/inc.tif" -p "$tmp/down.csv" -v 1.0 -q -o "$tmp/down.log" --summary "$tmp/down.json" || die "drive down"
$PY -c 'import json,sys; s=json.load(open(sys.argv[1])); assert s["reached"] and 0 <= s["energy_J"] <= s["positive_work_J"] + 1e-6, s' \
    "$tmp/down.json" || die "downhill energy"
awk -F, 'NR > 1 && $14 < 0 { exit 1 }' "$tmp/down.log" || die "negative energy_J"

# a 1 m step: stuck, with the stop pose before the step
printf 'x,y\n7,15\n26,15\n' >"$tmp/step.csv"
$T sim drive -t "$tmp/step.tif" -p "$tmp/step.csv" -v 1.0 -q -o "$tmp/stop.log" --summary "$tmp/stop.json" || die "drive into a step"
[ "$(jget "$tmp/stop.json" stop)" = stuck ] && [ "$(jget "$tmp/stop.json" reached)" = false ] || die "step: $(cat "$tmp/stop.json")"
$PY -c 'import json,sys; s=json.load(open(sys.argv[1])); assert s["x"] < 15 and s["s_m"] < 8 and 0 < s["first_stuck_t_s"] < s["t_s"], s' \
    "$tmp/stop.json" || die "step stop pose"
# --keep-going: the run goes on to the time limit, the summary says timeout and when it was first stuck
$T sim drive -t "$tmp/step.tif" -p "$tmp/step.csv" -v 1.0 --keep-going --time 12 -q -o "$tmp/keep.log" --summary "$tmp/keep.json" \
    || die "--keep-going"
[ "$(jget "$tmp/keep.json" stop)" = timeout ] && [ "$(jget "$tmp/keep.json" first_stuck_t_s)" != null ] || die "keep-going: $(cat "$tmp/keep.json")"

# speed profile: CSV x,y,speed; the log's target follows it, slowing before the slow segment
printf 'x,y,speed\n9,20,1.6\n19,20,0.5\n24,20,1.6\n35,20,1.6\n' >"$tmp/prof.csv"
$T sim drive -t "$tmp/flat.tif" -p "$tmp/prof.csv" --steer fixed -q -o "$tmp/prof.log" --summary "$tmp/prof.json" || die "profile drive"
[ "$(jget "$tmp/prof.json" speed)" = profile ] || die "summary speed: $(cat "$tmp/prof.json")"
$PY - "$tmp/prof.log" <<'EOF' || die "profile targets"
import csv, sys
rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(sys.argv[1]))]
seg = lambda a, b: [r for r in rows if a <= r["x"] < b]
# before the slow segment the target is 1.6 (after the start's ramp-up), 0.5 on it, back up after
assert max(r["target"] for r in seg(13.5, 15)) > 1.55, "no 1.6 before the slow segment"
assert all(r["target"] <= 0.5 + 1e-6 for r in seg(19.3, 23.7)), "faster than 0.5 on the slow segment"
# the slowdown starts before x = 19 (decelerating at 0.3 m/s^2: (1.6^2 - 0.5^2) / 0.6 = 3.85 m)
before = [r["target"] for r in seg(16.5, 18.5)]
assert 0.5 < min(before) < 1.55, before
assert max(r["target"] for r in rows if r["x"] > 29) > 1.3, "no speed-up after the slow segment"
# the target rises at most at 0.3 m/s^2 (20 Hz rows)
for a, b in zip(rows, rows[1:]):
    assert b["target"] - a["target"] <= 0.3 * 0.05 + 1e-3, (a["t"], a["target"], b["target"])
EOF
# the GeoJSON profile (properties.speed_mps, as trav plan writes it) gives the same drive
printf '{"type":"FeatureCollection","properties":{"speed_mps":[9,9]},"features":[{"type":"Feature","geometry":{"type":"LineString","coordinates":[[9,20],[19,20],[24,20],[35,20]]},"properties":{"planner":"x","speed_mps":[1.6,0.5,1.6,1.6]}}]}' >"$tmp/prof.geojson"
$T sim drive -t "$tmp/flat.tif" -p "$tmp/prof.geojson" --steer fixed -q -o "$tmp/profg.log" || die "geojson profile"
cmp -s "$tmp/prof.log" "$tmp/profg.log" || die "the GeoJSON and CSV profiles drive differently"
# --speed overrides the profile (and says so)
$T sim drive -t "$tmp/flat.tif" -p "$tmp/prof.csv" -v 1.0 --steer fixed --time 6 -o "$tmp/ovr.log" 2>"$tmp/ovr.err" || die "--speed with a profile"
grep -q "overrides the path's speed profile" "$tmp/ovr.err" || die "no override note: $(cat "$tmp/ovr.err")"
awk -F, 'NR > 1 && $15 != 1.0000 { exit 1 }' "$tmp/ovr.log" || die "--speed did not override the profile"
# a header without a speed column: the third column is not a speed
printf 'x,y,z\n9,20,300\n30,20,301\n' >"$tmp/xyz.csv"
$T sim drive -t "$tmp/flat.tif" -p "$tmp/xyz.csv" --time 3 -q -o "$tmp/xyz.log" || die "x,y,z header"

# profile errors: exit 1, a message naming the problem, no outputs
bad_case() { # NAME TEXT EXPECTED-MESSAGE
    printf "$2" >"$tmp/$1"
    out=$($T sim drive -t "$tmp/flat.tif" -p "$tmp/$1" -q -o "$tmp/bad.log" --summary "$tmp/bad.json" 2>&1); rc=$?
    [ $rc = 1 ] || die "$1: exit $rc: $out"
    grep -q -- "$3" <<<"$out" || die "$1: message '$out', expected '$3'"
    test -e "$tmp/bad.log" -o -e "$tmp/bad.json" && die "$1: a refused drive left an output"
}
bad_case zero.csv 'x,y,speed\n9,20,0\n20,20,1\n' "speed 0 m/s is not in \[0.05, 20\]"
bad_case fast.csv '9,20,1\n20,20,25\n' ":2: speed 25 m/s is not in \[0.05, 20\]"
bad_case nan.csv '9,20,1\n20,20,nan\n' "speed nan m/s"
bad_case missing.csv '9,20,1\n20,20\n' ":2: no speed in the third column"
bad_case count.geojson '{"type":"Feature","geometry":{"type":"LineString","coordinates":[[9,20],[20,20]]},"properties":{"speed_mps":[1]}}' \
    "speed_mps has 1 values for 2 coordinates"
bad_case neg.geojson '{"type":"Feature","geometry":{"type":"LineString","coordinates":[[9,20],[20,20]]},"properties":{"speed_mps":[1,-2]}}' \
    "speed_mps\[1\] = -2 m/s is not in"
bad_case str.geojson '{"type":"Feature","geometry":{"type":"LineString","coordinates":[[9,20],[20,20]]},"properties":{"speed_mps":["fast",1]}}' \
    "speed_mps is not an array of numbers"
# bad follower options: exit 2
for bad in "--accel 0" "--lookahead-min 0.1" "--lat-accel -1" "--steer sideways"; do
    out=$($T sim drive -t "$tmp/flat.tif" -p "$tmp/st.csv" $bad -q -o "$tmp/x.log" 2>&1); rc=$?
    [ $rc = 2 ] && grep -q -- "${bad%% *}" <<<"$out" || die "drive $bad: exit $rc: $out"
done
# --summary onto an input is refused before any work
$T sim drive -t "$tmp/flat.tif" -p "$tmp/st.csv" -q -o "$tmp/x.log" --summary "$tmp/st.csv" 2>/dev/null && die "--summary over the path"

# a goal the forwarder cannot turn into (a 146-degree turn 3.6 m before it): the drive
# ends as "missed" once it moves away from the goal past the path's end, not after
# wandering until the time limit
printf 'x,y\n10,12\n30,12\n28,15\n' >"$tmp/miss.csv"
$T sim drive -t "$tmp/flat.tif" -p "$tmp/miss.csv" -v 1.3 -q -o "$tmp/miss.log" --summary "$tmp/miss.json" || die "missed goal drive"
[ "$(jget "$tmp/miss.json" stop)" = missed ] && [ "$(jget "$tmp/miss.json" reached)" = false ] ||
    die "missed goal: $(cat "$tmp/miss.json")"
$PY -c 'import json,sys; s=json.load(open(sys.argv[1])); assert s["t_s"] < 40 and s["offline_max_m"] < 10, s' "$tmp/miss.json" ||
    die "missed goal: drove on"

# the follower on a lattice path with 45-degree turns (docs/driving.md): the
# adaptive follower (the default) reaches the goal and keeps closer to the line
# than pure pursuit; at 2 m/s it slows down for the turns
printf 'x,y\n7,8\n15,8\n22,15\n29,15\n34,20\n' >"$tmp/zig.csv"
for m in pursuit adaptive; do
    $T sim drive -t "$tmp/flat.tif" -p "$tmp/zig.csv" -v 2.0 --steer $m -q -o "$tmp/zig_$m.log" --summary "$tmp/zig_$m.json" \
        || die "lattice path $m"
    [ "$(jget "$tmp/zig_$m.json" steer)" = $m ] || die "summary steer $m"
done
[ "$(jget "$tmp/zig_adaptive.json" reached)" = true ] || die "adaptive: not reached: $(cat "$tmp/zig_adaptive.json")"
$PY -c 'import json,sys; p,a=(json.load(open(f))["offline_max_m"] for f in sys.argv[1:]); assert a < p and a < 1.5, (a, p)' \
    "$tmp/zig_pursuit.json" "$tmp/zig_adaptive.json" || die "adaptive does not hold the line better"
awk -F, 'NR > 1 && $15 < 1.9 && $1 > 2 { slow = 1 } END { exit !slow }' "$tmp/zig_adaptive.log" || die "adaptive: no slowdown in the turns"
awk -F, 'NR > 1 && $15 != 2.0000 { exit 1 }' "$tmp/zig_pursuit.log" || die "pursuit changed its target"
$T sim drive -t "$tmp/flat.tif" -p "$tmp/zig.csv" -v 1.3 --time 3 -q -o "$tmp/def.log" --summary "$tmp/def.json" || die "default steer"
[ "$(jget "$tmp/def.json" steer)" = adaptive ] || die "the default follower is not adaptive"
echo "test_drive_cli: ok"
