# Shared by the CLI tests (tests/cli/test_*.sh source it after `set -uo pipefail`;
# run from the repository root, as tests/run_all.sh does):
#   T, TA     the trav under test ($TRAV, else ./bin/trav) and its absolute path
#   tmp       a scratch directory, removed on exit
#   fail      set to 1 by a failed check
#   check DESCRIPTION EXPECTED_EXIT COMMAND...   stdout -> $tmp/out, stderr -> $tmp/err
#   has ARGS...        grep ARGS, quietly, reading all its input (grep -q at the end
#                      of a pipeline under pipefail kills the producer with SIGPIPE)
#   feature NAME       true when this trav was built with NAME (bullet, openmp, osmesa)
#   skip_suite REASON  end a suite this build cannot run: "skip: REASON", exit 77
#                      (tests/run_all.sh counts it as skipped, not passed)
T=${TRAV:-./bin/trav}
TA=$(readlink -f "$T")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() {
    local what=$1 want=$2; shift 2
    "$@" >"$tmp/out" 2>"$tmp/err"
    local rc=$?
    if [ "$rc" = "$want" ]; then echo "ok   $what"; else
        echo "FAIL $what (exit $rc, wanted $want)"; cat "$tmp/err"; fail=1; fi
}
has() { grep "$@" >/dev/null; }
FEATURES=" $($T --version | sed -n 's/^features://p') "
feature() { case "$FEATURES" in *" $1 "*) return 0 ;; esac; return 1; }
skip_suite() { echo "skip: $*"; exit 77; }
