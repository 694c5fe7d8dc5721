#!/usr/bin/env bash
# The physics fingerprint (docs/validation.md, Fingerprint): trav sim
# fingerprint, datasets record it, trav sweep --info shows it, and the shipped
# weights are current or their regeneration is recorded.
set -uo pipefail
. tests/cli/lib.sh
if ! feature bullet; then
    skip_suite "this trav was built without the simulator (WITH_BULLET=0)"
fi
check "fingerprint" 0 "$T" sim fingerprint
fp=$(awk '{print $NF}' "$tmp/out")
case $fp in [0-9a-f]??????????????? ) echo "ok   16 hex digits ($fp)" ;;
    *) echo "FAIL fingerprint '$fp' is not 16 hex digits"; fail=1 ;; esac
check "fingerprint again" 0 "$T" sim fingerprint -v
[ "$(tail -1 "$tmp/out" | awk '{print $NF}')" = "$fp" ] && echo "ok   deterministic" ||
    { echo "FAIL fingerprint not deterministic"; fail=1; }
has -c "step 1.0 m:" "$tmp/out" && echo "ok   -v lists the scenarios" || { echo "FAIL -v"; fail=1; }
# the steered drive's id: the same scenarios and two steady turns
check "drive fingerprint" 0 "$T" sim fingerprint --drive -v
dfp=$(tail -1 "$tmp/out" | awk '{print $NF}')
case $dfp in [0-9a-f]??????????????? ) [ "$dfp" != "$fp" ] && echo "ok   --drive: another id ($dfp)" ||
    { echo "FAIL --drive gives the physics fingerprint"; fail=1; } ;;
    *) echo "FAIL drive fingerprint '$dfp' is not 16 hex digits"; fail=1 ;; esac
has -c "turn at the lock:" "$tmp/out" && has -c "step 1.0 m:" "$tmp/out" && has -c "drive missed goal: missed" "$tmp/out" &&
    echo "ok   --drive -v lists the turns and the physics scenarios" || { echo "FAIL --drive -v"; fail=1; }
# another vehicle is another physics
printf '[wheel]\nfriction = 0.8\n' >"$tmp/mu08.ini"
if "$T" sim fingerprint --vehicle "$tmp/mu08.ini" >"$tmp/out" 2>"$tmp/err"; then
    [ "$(awk '{print $NF}' "$tmp/out")" != "$fp" ] && echo "ok   friction 0.8 changes it" ||
        { echo "FAIL friction 0.8 gives the same fingerprint"; fail=1; }
else
    echo "FAIL fingerprint --vehicle: $(cat "$tmp/err")"; fail=1
fi
check "bad option" 2 "$T" sim fingerprint --bogus
check "missing vehicle" 1 "$T" sim fingerprint --vehicle "$tmp/none.ini"
# a dataset records it
"$T" terrain synthetic flat --size 24 --cell 0.1 -o "$tmp/flat.tif" >/dev/null 2>&1
check "collect" 0 "$T" sim collect -t "$tmp/flat.tif" -n 1 -d 3 -s 2 -q -o "$tmp/a.trd"
check "dataset info" 0 "$T" dataset info "$tmp/a.trd"
has "sim.fingerprint.*$fp" "$tmp/out" && echo "ok   dataset records sim.fingerprint" ||
    { echo "FAIL dataset lacks sim.fingerprint=$fp"; cat "$tmp/out"; fail=1; }
# sweep --info names it, with this simulator's state
check "sweep --info" 0 "$T" sweep --info
has -i "fingerprint" "$tmp/out" && has "this simulator  fingerprint $fp" "$tmp/out" &&
    echo "ok   sweep --info prints the fingerprints" || { echo "FAIL sweep --info"; fail=1; }
# the checker: stale weights without a record fail, with the record pass
mkdir -p "$tmp/w"
cp tests/data/cnn/golden.trvw "$tmp/w/"   # no sim.fingerprint: of no known simulator
check "checker: stale, no record" 1 ./scripts/weights_fingerprint.sh "$tmp/w"
has "FAIL.*another simulator" "$tmp/out" && echo "ok   names the problem" || { echo "FAIL message"; cat "$tmp/out"; fail=1; }
printf 'fingerprint=0123456789abcdef\nwhy=old\n' >"$tmp/w/REGENERATING"
check "checker: record for another simulator" 1 ./scripts/weights_fingerprint.sh "$tmp/w"
printf 'fingerprint=%s\nwhy=test\n' "$fp" >"$tmp/w/REGENERATING"
check "checker: regeneration recorded" 0 ./scripts/weights_fingerprint.sh "$tmp/w"
has "REGENERATION UNDER WAY" "$tmp/out" && echo "ok   says so" || { echo "FAIL state line"; fail=1; }
# the shipped weights: current, or their regeneration recorded
./scripts/weights_fingerprint.sh weights
rc=$?
[ "$rc" = 0 ] && echo "ok   shipped weights (above)" || { echo "FAIL shipped weights: see above"; fail=1; }
exit $fail
