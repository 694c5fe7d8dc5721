#!/usr/bin/env bash
# make report QUICK=1: the whole report script on tiny data (so it cannot rot).
# Checks that every item ran, that report.md has all the sections with their
# figures, and that report.json records each item's numbers.
set -u   # no pipefail: the checks below judge a pipeline by its last command
. tests/cli/lib.sh
$T sim validate --only "flat 0.5 m/s" >/dev/null 2>&1 ||
    skip_suite "this trav was built without the simulator (WITH_BULLET=0)"
t0=$SECONDS
TRAV_LIBRARY=${TRAV_LIBRARY:-$PWD/${BUILD:-build}/libtrav.so} PYTHONPATH=python \
    .venv/bin/python scripts/report/report.py --quick --out "$tmp" >"$tmp/log" 2>&1 \
    || { tail -30 "$tmp/log"; die "report.py --quick failed"; }
ok "report.py --quick ran in $((SECONDS - t0)) s"
[ -s "$tmp/report.md" ] || die "no report.md"
n_items=$(ls scripts/report/item[0-9][0-9]_*.py | wc -l)
n_sec=$(grep -c '^## [0-9]*\. ' "$tmp/report.md")
[ "$n_sec" -eq "$n_items" ] || die "report.md has $n_sec item sections, there are $n_items items"
grep -c "Not produced in this run" "$tmp/report.md" >/dev/null && die "an item failed"
# every figure the report links exists
missing=0
for f in $(grep -o '](img/[^)]*)' "$tmp/report.md" | sed 's/^](//; s/)$//'); do
    [ -s "$tmp/$f" ] || { echo "missing figure $f"; missing=1; }
done
[ "$missing" = 0 ] || die "figures missing"
ok "$n_sec sections, every linked figure exists"
.venv/bin/python - "$tmp/report.json" <<'PY' || die "report.json"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["quick"] is True
fps = {it.get("fingerprint") for it in r["items"].values()}
for k, it in r["items"].items():
    assert it["numbers"], f"item {k} recorded no numbers"
assert fps == {r["fingerprint"]} and len(r["fingerprint"]) == 16, f"items of several simulators: {fps}"
print("ok   report.json: every item recorded its numbers, one simulator fingerprint")
PY
fp=$($T sim fingerprint | awk '{print $NF}')
grep -q "physics fingerprint \`$fp\` .* for every item" "$tmp/report.md" || die "report.md footer lacks the fingerprint $fp"
ok "the footer names the simulator's fingerprint"
# a partial run over items of another simulator is refused
.venv/bin/python - "$tmp/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); r["items"]["01"]["fingerprint"] = "0123456789abcdef"
json.dump(r, open(sys.argv[1], "w"))
PY
TRAV_LIBRARY=${TRAV_LIBRARY:-$PWD/${BUILD:-build}/libtrav.so} PYTHONPATH=python \
    .venv/bin/python scripts/report/report.py --quick --out "$tmp" --only 4 >"$tmp/log2" 2>&1 \
    && die "a partial report over an item of another simulator was accepted"
grep -q "never mixes simulators" "$tmp/log2" || { cat "$tmp/log2"; die "no message for mixed simulators"; }
ok "a partial run never mixes simulators"
ok "test_report_quick"
