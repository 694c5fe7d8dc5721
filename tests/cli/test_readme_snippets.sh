#!/usr/bin/env bash
# The README's quick start (shell) and Python snippet run as they stand in a
# fresh clone (issue 23, "a quick start whose every snippet runs"): the blocks
# between their <!-- ...:begin/end --> markers are extracted and run, with the
# outputs redirected to a scratch directory and bin/trav to the trav under test.
set -uo pipefail
cd "$(dirname "$0")/../.."
. tests/cli/lib.sh
block() { # NAME: the fenced block between <!-- NAME:begin --> and <!-- NAME:end -->
    sed -n "/<!-- $1:begin -->/,/<!-- $1:end -->/p" README.md | sed '1,2d;$d' | sed '$d'
}
block quickstart > "$tmp/quickstart.sh"
block python-snippet > "$tmp/snippet.py"
[ -s "$tmp/quickstart.sh" ] && [ -s "$tmp/snippet.py" ] || { echo "FAIL README markers not found"; exit 1; }
grep -q "^bin/trav sweep" "$tmp/quickstart.sh" || { echo "FAIL the quick start is not the block expected"; exit 1; }

# the quick start: bin/trav is the trav under test, out/mydem a scratch directory
sed -e "s|^bin/trav |\"$TA\" |" -e "s|^OUT=out/mydem|OUT=$tmp/mydem|" "$tmp/quickstart.sh" > "$tmp/qs.sh"
if ! feature bullet; then
    sed -i '/^"[^"]*" sim drive/,/drive it in the simulator/d' "$tmp/qs.sh"
    echo "skip the quick start's last step (sim drive): no simulator in this build"
fi
check "the README's quick start runs" 0 bash -e "$tmp/qs.sh"
for f in maps.tif summary_class.tif summary_class.qml route.geojson route.gpkg route.gpx route.png; do
    [ -s "$tmp/mydem/$f" ] || { echo "FAIL the quick start made no $f"; fail=1; }
done
if feature bullet; then
    grep -q '"reached": true' "$tmp/mydem/drive.json" && echo "ok   the quick start's route is driven through" \
        || { echo "FAIL the quick start's route was not driven through: $(cat "$tmp/mydem/drive.json")"; fail=1; }
fi

# the Python snippet, from the repository root (it reads tests/data and weights/), out/ redirected
sed "s|\"out/py_maps.tif\"|\"$tmp/py_maps.tif\"|" "$tmp/snippet.py" > "$tmp/snip.py"
check "the README's Python snippet runs" 0 env PYTHONPATH=python TRAV_LIBRARY="$PWD/${BUILD:-build}/libtrav.so" \
    .venv/bin/python "$tmp/snip.py"
[ -s "$tmp/py_maps.tif" ] || { echo "FAIL the snippet wrote no maps"; fail=1; }
check "trav plan reads the snippet's maps" 0 "$T" plan --maps "$tmp/py_maps.tif" --from 202312,2184602 \
    --to 202348,2184638 -o "$tmp/py_route.geojson"
[ "$fail" = 0 ] && echo "test_readme_snippets: all ok"
exit "$fail"
