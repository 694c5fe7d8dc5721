#!/usr/bin/env bash
# make routes QUICK=1: the route benchmark on two small terrains, 4 pairs, 2 m maps
# (scripts/routes/routes.py --quick, docs/routes.md): it runs, plans with every
# planner, drives every route, diagnoses every stop, and writes routes.md,
# routes.json and a figure per failure.  A build without the simulator skips.
set -u   # no pipefail: the checks below judge a pipeline by its last command
. tests/cli/lib.sh
if ! feature bullet; then
    out=$(TRAV=$T PYTHONPATH=python .venv/bin/python scripts/routes/routes.py --quick --out "$tmp" 2>&1) \
        || die "routes.py --quick failed in a build without the simulator: $out"
    echo "$out" | grep -q "skipped: this trav was built without the simulator" || die "no skip message: $out"
    skip_suite "this trav was built without the simulator (WITH_BULLET=0)"
fi
t0=$SECONDS
TRAV=$T TRAV_LIBRARY=${TRAV_LIBRARY:-$PWD/${BUILD:-build}/libtrav.so} PYTHONPATH=python \
    .venv/bin/python scripts/routes/routes.py --quick --out "$tmp" >"$tmp/log" 2>&1 \
    || { tail -30 "$tmp/log"; die "routes.py --quick failed"; }
ok "routes.py --quick ran in $((SECONDS - t0)) s"
grep -q "^routes: stops by class: model error [0-9]*, between map points [0-9]*, off-line [0-9]*, turning [0-9]*" \
    "$tmp/log" || die "no count of the stops by class"
[ -s "$tmp/routes.md" ] || die "no routes.md"
grep -q "^## Summary" "$tmp/routes.md" || die "routes.md has no summary"
missing=0
for f in $(grep -o '](img/[^)]*)' "$tmp/routes.md" | sed 's/^](//; s/)$//'); do
    [ -s "$tmp/$f" ] || { echo "missing figure $f"; missing=1; }
done
[ "$missing" = 0 ] || die "figures missing"
.venv/bin/python - "$tmp/routes.json" <<'PY' || die "routes.json"
import json, sys
r = json.load(open(sys.argv[1]))
m = r["meta"]
assert m["quick"] is True and len(m["simulator"]) == 16, m
assert {"paper", "locomotion", "heading-aware"} <= set(m["planners"]), m["planners"]
pairs = {(x["terrain"], x["pair"]) for x in r["routes"]}
assert len(pairs) == 4, pairs
for p in m["planners"]:      # every planner got every pair
    got = {(x["terrain"], x["pair"]) for x in r["routes"] if x["planner"] == p}
    assert got == pairs, (p, got)
fails = [x for x in r["routes"] if x["plan"] == "ok" and not x["reached"]]
for x in fails:              # every stop diagnosed, with a figure
    assert x["diagnosis"]["class"] and x["figure"], x
for x in r["routes"]:
    if x["plan"] == "ok":
        assert x["time_pred_s"] > 0 and x["max_offline_m"] >= 0, x
total = sum(s["failures"] for s in r["summary"])
assert total == len(fails) == sum(r["stops_by_class"].values()), (total, len(fails))
print(f"ok   routes.json: {len(r['routes'])} routes, {len(fails)} stops, every one classified")
PY
# a second run takes everything from the cache and gives the same routes
cp "$tmp/routes.json" "$tmp/first.json"
t1=$SECONDS
TRAV=$T TRAV_LIBRARY=${TRAV_LIBRARY:-$PWD/${BUILD:-build}/libtrav.so} PYTHONPATH=python \
    .venv/bin/python scripts/routes/routes.py --quick --out "$tmp" >"$tmp/log2" 2>&1 || die "second run failed"
.venv/bin/python - "$tmp/first.json" "$tmp/routes.json" <<'PY' || die "the cached run differs"
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:])
assert json.dumps(a["routes"]) == json.dumps(b["routes"])
PY
ok "the second run (cached) took $((SECONDS - t1)) s"
ok "test_routes_quick"
