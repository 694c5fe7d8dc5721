#!/usr/bin/env bash
# trav compare: simulated ground truth against predicted maps on the same grid.
set -uo pipefail
. "$(dirname "$0")/lib.sh"
$T terrain synthetic flat --size 30 --cell 0.1 -o "$tmp/flat.tif" >/dev/null 2>&1 || { echo "FAIL terrain"; exit 1; }
case "$FEATURES" in
    *" bullet "*)
        check "truth on flat ground" 0 $T sim truth --terrain "$tmp/flat.tif" --heading 0 --speed 1.3 \
            --start kick --spacing 5 -q -o "$tmp/truth.tif" ;;   # kick: every point that fits has a value
    *)  # no simulator in this build: another network's map stands in for the truth
        echo "note: no simulator (WITH_BULLET=0): comparing two networks' maps instead"
        check "reference map on flat ground" 0 $T sweep --terrain "$tmp/flat.tif" --weights weights/trav-default.trvw \
            --heading-deg 0 --speed 1.3 --spacing 5 --quiet -o "$tmp/truth.tif" ;;
esac
check "sweep on the same grid" 0 $T sweep --terrain "$tmp/flat.tif" --weights tests/data/cnn/golden.trvw \
    --heading-deg 0,90 --speed 1.3 --spacing 5 --quiet -o "$tmp/maps.tif"
check "compare" 0 $T compare "$tmp/truth.tif" "$tmp/maps.tif" --diff "$tmp/diff.tif"
grep -q "^L h=0deg v=1.30 *24 " "$tmp/out" && echo "ok   the 24 valid cells of heading 0 paired" \
    || { echo "FAIL pairing"; cat "$tmp/out"; fail=1; }
grep -q "mean absolute error over 3 bands" "$tmp/out" && echo "ok   3 measures compared" || { echo "FAIL summary"; fail=1; }
python3 -c "import sys; sys.exit(open('$tmp/diff.tif','rb').read(4) not in (b'II*\\x00', b'MM\\x00*'))" \
    && echo "ok   diff raster written" || { echo "FAIL diff raster"; fail=1; }
check "json" 0 $T compare "$tmp/truth.tif" "$tmp/maps.tif" --json
python3 -c "import json,sys; d=json.load(open('$tmp/out')); assert len(d['bands'])==3 and d['bands'][0]['cells']==24" \
    && echo "ok   JSON parses" || { echo "FAIL json"; fail=1; }
check "self comparison is exact" 0 $T compare "$tmp/maps.tif" "$tmp/maps.tif"
grep -q "(0.0%)" "$tmp/out" && echo "ok   zero error against itself" || { echo "FAIL self"; fail=1; }
$T sweep --terrain "$tmp/flat.tif" --weights tests/data/cnn/golden.trvw --headings 8 --spacing 3 --quiet -o "$tmp/other.tif" 2>/dev/null
check "different grids refused" 1 $T compare "$tmp/truth.tif" "$tmp/other.tif"
grep -q "same grid" "$tmp/err" || { echo "FAIL grid message"; fail=1; }
check "no matching bands" 1 $T compare "$tmp/truth.tif" "$tmp/flat.tif"
check "missing file" 1 $T compare "$tmp/truth.tif" "$tmp/none.tif"
check "one file only" 2 $T compare "$tmp/truth.tif"
check "unknown flag" 2 $T compare "$tmp/truth.tif" "$tmp/maps.tif" --fast
check "unwritable diff" 1 $T compare "$tmp/truth.tif" "$tmp/maps.tif" --diff /nonexistent/d.tif
if [ $fail = 0 ]; then echo "test_compare_cli: all passed"; fi
exit $fail
