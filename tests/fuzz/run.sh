#!/usr/bin/env bash
# Run the libFuzzer harnesses built by `make fuzz` (docs/fuzzing.md).
#   tests/fuzz/run.sh [NAME...]     every harness of $BUILD/fuzz/ when none is named
# Environment: BUILD (build-fuzz), FUZZ_S (seconds per harness, 60),
# FUZZ_JOBS (harnesses run at once, one per core by default: each harness is
# one process, so on N cores N of them take the time of one).
# Each harness runs FUZZ_S seconds on a fresh working corpus
# ($BUILD/corpus/NAME/, new inputs go there) plus its committed seeds
# (tests/fuzz/corpus/NAME/, only read), with tests/fuzz/NAME.dict.  Prints per
# harness the executions, the rate and libFuzzer's final coverage (cov: edges,
# ft: features); fails when any harness finds a crash, a leak, undefined
# behaviour, a timeout (-timeout=10 s per input) or runs out of memory
# (-rss_limit_mb=2048): the input is kept in $BUILD/crashes/NAME/ (until
# the next run of that harness), and
# `$BUILD/fuzz/fuzz_NAME FILE` replays it.  Then, replaying the corpus the
# run ended with (FUZZ_FILES=0 skips it), the edges reached in each file of
# lib/ and tools/ that the harness reaches at all (covered / instrumented).
set -uo pipefail
cd "$(dirname "$0")/../.."
BUILD=${BUILD:-build-fuzz}
FUZZ_S=${FUZZ_S:-60}
FUZZ_JOBS=${FUZZ_JOBS:-$(nproc)}
if [ $# -eq 0 ]; then
    set -- $(ls "$BUILD"/fuzz/ 2>/dev/null | sed -n 's/^fuzz_\([a-z0-9_]*\)$/\1/p')
fi
[ $# -gt 0 ] || { echo "fuzz: no harness in $BUILD/fuzz/ (make fuzz builds them)" >&2; exit 1; }

# the largest input of each harness (bytes): about twice its largest seed
max_len() {
    case $1 in
        weights) echo 131072 ;;
        dataset) echo 16384 ;;
        dem) echo 16384 ;;
        geojson) echo 4096 ;;
        *) echo 8192 ;;
    esac
}

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:allocator_may_return_null=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
printf 'fuzz: %s s per harness, %s at once, %s\n' "$FUZZ_S" "$FUZZ_JOBS" "$(clang --version 2>/dev/null | head -1)"
run_one() { # NAME: fuzz one harness; prints its report, returns non-zero when it failed
    local name=$1 bin seeds work crashes log dict rc execs rate cov corp
    bin=$BUILD/fuzz/fuzz_$name
    seeds=tests/fuzz/corpus/$name
    work=$BUILD/corpus/$name
    crashes=$BUILD/crashes/$name
    log=$BUILD/fuzz/$name.log
    [ -x "$bin" ] || { echo "fuzz: $bin is missing"; return 1; }
    rm -rf "$work" "$crashes" "$BUILD/fuzz/$name.files" && mkdir -p "$work" "$crashes"
    dict=()
    [ -f "tests/fuzz/$name.dict" ] && dict=(-dict="tests/fuzz/$name.dict")
    # -close_fd_mask=3: the code under test prints its error messages to
    # stderr for every bad input; libFuzzer's and the sanitizers' reports
    # still reach the log
    "$bin" -max_total_time="$FUZZ_S" -timeout=10 -rss_limit_mb=2048 -max_len="$(max_len "$name")" \
        -print_final_stats=1 -close_fd_mask=3 -artifact_prefix="$crashes/" "${dict[@]}" \
        "$work" "$seeds" >"$log" 2>&1
    rc=$?
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
    cov=$(grep -aE '^#[0-9]+[[:space:]].*cov: ' "$log" | tail -1 | sed -n 's/.* cov: \([0-9]*\) ft: \([0-9]*\).*/cov: \1 ft: \2/p')
    corp=$(grep -aE '^#[0-9]+[[:space:]].*corp: ' "$log" | tail -1 | sed -n 's/.* corp: \([0-9]*\)\/\([0-9a-zA-Z]*\).*/corpus \1 inputs (\2)/p')
    printf 'fuzz: %-8s %s execs (%s/s), %s, %s' "$name" "${execs:-?}" "${rate:-?}" "${cov:-cov: ?}" "${corp:-corpus ?}"
    # the edges reached in each source file of the project (covered / all
    # the file's instrumented edges), replaying the corpus the run ended with
    if [ "$rc" -eq 0 ] && [ "${FUZZ_FILES:-1}" = 1 ]; then
        "$bin" -runs=0 -print_coverage=1 -close_fd_mask=3 "$work" "$seeds" 2>&1 |
            awk -v root="$PWD/" '/^(UN)?COVERED_FUNC: / {
                    split($5, e, "/"); f = $NF; sub(/:[0-9]+$/, "", f)
                    if (index(f, root) == 1) f = substr(f, length(root) + 1)
                    if (f !~ /^(lib|tools)\//) next
                    cov[f] += e[1]; all[f] += e[2] }
                END { for (f in cov) if (cov[f] > 0) printf "%s %d/%d\n", f, cov[f], all[f] }' |
            sort >"$BUILD/fuzz/$name.files"
    fi
    if [ "$rc" -ne 0 ] || ls "$crashes"/* >/dev/null 2>&1; then
        echo ": FAILED (exit $rc)"
        grep -aE 'ERROR: |SUMMARY: |^fuzz: .*check failed|runtime error' "$log" | head -5 | sed 's/^/    /'
        ls "$crashes"/* 2>/dev/null | sed 's/^/    input: /'
        echo "    log: $log"
        return 1
    else
        echo ": ok"
        [ -s "$BUILD/fuzz/$name.files" ] &&
            echo "    edges: $(awk '{ printf "%s%s %s", (NR > 1 ? ", " : ""), $1, $2 }' "$BUILD/fuzz/$name.files")"
    fi
    return 0
}

# FUZZ_JOBS at a time; each report is printed whole, in the harnesses' order
mkdir -p "$BUILD/fuzz"
pids=()
for i in $(seq 1 $#); do
    name=${!i}
    while [ "$(jobs -rp | wc -l)" -ge "$FUZZ_JOBS" ]; do wait -n; done
    run_one "$name" >"$BUILD/fuzz/$name.report" 2>&1 &
    pids[$i]=$!
done
failed=()
for i in $(seq 1 $#); do
    name=${!i}
    wait "${pids[$i]}" || failed+=("$name")
    cat "$BUILD/fuzz/$name.report"
done
if ((${#failed[@]})); then
    echo "fuzz: ${#failed[@]} of $# harnesses failed: ${failed[*]}"
    exit 1
fi
echo "fuzz: $# harnesses, no crash, leak, UB or timeout"
