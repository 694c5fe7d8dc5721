#!/usr/bin/env bash
# Run every test suite and print one summary line:
#   "suites: N passed, N failed, N skipped (M checks skipped inside suites)".
#   tests/run_all.sh              unit (cmocka), CLI, install and Python tests
#   tests/run_all.sh --unit-only  cmocka unit tests only (used by make asan)
# BUILD selects the build directory (default build).
# A suite that this build or machine cannot run at all (no simulator, no
# Slurm) exits 77 after a line "skip: REASON" (tests/cli/lib.sh skip_suite); it
# is counted as skipped, not passed.  Checks skipped inside a passing suite
# (lines "skip ...", cmocka's "[  SKIPPED ]", pytest's "SKIPPED [n] ...")
# are listed with their reasons and counted.
set -uo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
# the trav of this build (the Makefile's TRAV): bin/trav for the default build
if [ "$BUILD" = build ]; then TRAV=${TRAV:-$PWD/bin/trav}; else TRAV=${TRAV:-$PWD/$BUILD/trav}; fi
export TRAV
UNIT_ONLY=0 CHECK=0
[ "${1:-}" = "--unit-only" ] && UNIT_ONLY=1
# --check (make check): the edit-compile-test loop, a few minutes: the unit
# tests, the command-line suites below (inputs, outputs, maps, plan, drive,
# sweep, pictures), and pytest; make test runs everything
[ "${1:-}" = "--check" ] && CHECK=1
CHECK_SUITES=" test_badinput_cli.sh test_dem_checks_cli.sh test_output_check_cli.sh test_maps_contract.sh
    test_plan_cli.sh test_drive_cli.sh test_sweep_cli.sh test_render_cli.sh test_fingerprint_cli.sh "

pass=0; fail=0; skip=0; failed=(); skipped=(); inner=(); times=()
log=$(mktemp)
trap 'rm -f "$log"' EXIT
run() { # name command...
    local name=$1; shift
    echo "=== $name"
    local t0=$SECONDS
    "$@" 2>&1 | tee "$log"
    local rc=${PIPESTATUS[0]} line
    times+=("$((SECONDS - t0)) $name")
    if [ "$rc" = 0 ]; then
        pass=$((pass + 1))
        while IFS= read -r line; do inner+=("$name: $line"); done < <(
            grep -E '^(skip|SKIP)[ :]|^\[  SKIPPED \] |^SKIPPED \[' "$log")
    elif [ "$rc" = 77 ]; then
        skip=$((skip + 1))
        skipped+=("$name: $(grep -E '^skip: ' "$log" | tail -1 | sed 's/^skip: //')")
    else
        fail=$((fail + 1)); failed+=("$name")
    fi
}

for t in "$BUILD"/tests/test_*; do
    [ -x "$t" ] || continue
    run "unit:$(basename "$t")" "$t"
done

if [ "$UNIT_ONLY" = 0 ]; then
    for t in tests/cli/test_*.sh; do
        [ -f "$t" ] || continue
        if ((CHECK)); then case "$CHECK_SUITES" in *" $(basename "$t") "*) ;; *) continue ;; esac; fi
        run "cli:$(basename "$t")" bash "$t"
    done
    if [ -x .venv/bin/python ]; then
        run "python:pytest" env TRAV_LIBRARY="$PWD/$BUILD/libtrav.so" .venv/bin/python -m pytest -q -rs python/tests
    else
        echo "no .venv: run make deps" >&2; fail=$((fail + 1)); failed+=("python:venv")
    fi
fi

echo
if [ "$UNIT_ONLY" = 0 ]; then
    # the shipped weights against this simulator (cli:test_fingerprint_cli.sh
    # judges it; here its state is the last thing a user reads)
    TRAV=$TRAV ./scripts/weights_fingerprint.sh weights 2>/dev/null | tail -1
fi
echo "slowest suites (s):"
printf '%s\n' "${times[@]}" | sort -rn | head -8 | sed 's/^/    /'
if ((skip)); then
    echo "skipped suites (what this build or machine cannot run):"
    printf '    %s\n' "${skipped[@]}"
fi
if ((${#inner[@]})); then
    echo "checks skipped inside passing suites:"
    printf '    %s\n' "${inner[@]}"
fi
if ((fail)); then echo "failed suites: ${failed[*]}"; fi
echo "suites: $pass passed, $fail failed, $skip skipped (${#inner[@]} checks skipped inside suites)"
((fail == 0))
