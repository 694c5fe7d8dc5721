# Shared by the CLI tests (tests/cli/test_*.sh source it after `set -uo pipefail`;
# run from the repository root, as tests/run_all.sh does):
#   T, TA     the trav under test ($TRAV, else ./bin/trav) and its absolute path
#   tmp       a scratch directory, removed on exit
#   fail      set to 1 by a failed check
#   check DESCRIPTION EXPECTED_EXIT COMMAND...   stdout -> $tmp/out, stderr -> $tmp/err
#   expect [-E] DESCRIPTION EXPECTED_EXIT PATTERN COMMAND...   check, and PATTERN
#                      (grep; -E: extended) in the command's stdout or stderr ('': none)
#   ok MESSAGE         print "ok   MESSAGE"
#   bad MESSAGE        print "FAIL MESSAGE", set fail=1 (the suite goes on)
#   die MESSAGE        print "FAIL MESSAGE", exit 1 (what follows needs this to hold)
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
expect() {
    local ere=()
    [ "$1" = -E ] && { ere=(-E); shift; }
    local what=$1 want=$2 pat=$3; shift 3
    "$@" >"$tmp/out" 2>"$tmp/err"
    local rc=$?
    if [ "$rc" = "$want" ] && { [ -z "$pat" ] || grep -q "${ere[@]}" -- "$pat" "$tmp/err" "$tmp/out"; }; then echo "ok   $what"; else
        echo "FAIL $what (exit $rc, wanted $want; pattern '$pat')"; cat "$tmp/err"; fail=1; fi
}
ok() { echo "ok   $*"; }
bad() { echo "FAIL $*"; fail=1; }
die() { echo "FAIL $*"; exit 1; }
has() { grep "$@" >/dev/null; }
FEATURES=" $($T --version | sed -n 's/^features://p') "
feature() { case "$FEATURES" in *" $1 "*) return 0 ;; esac; return 1; }
skip_suite() { echo "skip: $*"; exit 77; }
