#!/usr/bin/env bash
# CLI tests of `trav dataset`: info, export, meta, append/resume and every kind
# of bad or damaged dataset. Run from the repository root.
set -uo pipefail
# grep -q under pipefail: grep quitting early kills the producer with SIGPIPE and
# fails the pipeline; has reads all its input.
has() { grep "$@" >/dev/null; }
TRAV=${TRAV:-./bin/trav}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fails=0
pass() { echo "ok   $1"; }
fail() { echo "FAIL $1" >&2; fails=$((fails + 1)); }

# expect NAME RC PATTERN cmd...: exit status RC and PATTERN (grep -E) in stdout+stderr
expect() {
    local name=$1 rc=$2 pat=$3; shift 3
    local out got
    out=$("$@" 2>&1); got=$?
    if [ "$got" != "$rc" ]; then fail "$name: exit $got, expected $rc: $out"; return; fi
    if [ -n "$pat" ] && ! grep -qE -- "$pat" <<<"$out"; then fail "$name: no /$pat/ in: $out"; return; fi
    pass "$name"
}

# flip BYTE_OFFSET FILE: xor one byte with 0x10
flip() { python3 -c "import sys;p=sys.argv[2];o=int(sys.argv[1]);b=bytearray(open(p,'rb').read());b[o]^=0x10;open(p,'wb').write(b)" "$1" "$2"; }
u32() { python3 -c "import sys,struct;print(struct.unpack_from('<I',open(sys.argv[2],'rb').read(),int(sys.argv[1]))[0])" "$1" "$2"; }
# offset of chunk K (0-based)
chunk_off() {
    local f=$1 k=$2 off
    off=$((12 + $(u32 8 "$f") + 4))
    for ((i = 0; i < k; i++)); do off=$((off + 32 + $(u32 $((off + 8)) "$f"))); done
    echo $off
}

D=$T/d.trd
expect "help" 0 "usage: trav dataset" $TRAV dataset --help
expect "info help" 0 "usage: trav dataset" $TRAV dataset info --help
expect "no subcommand" 2 "usage" $TRAV dataset
expect "unknown subcommand" 2 "unknown subcommand" $TRAV dataset frobnicate
expect "info without file" 2 "one dataset file" $TRAV dataset info
expect "export without -o" 2 "needs -o" $TRAV dataset export "$D"

expect "selftest-write" 0 "10000 records" $TRAV dataset selftest-write "$D" 10000 --chunk 1000 \
    --set terrain=t.tif --set 'vehicle=[body]\nmass=16950\n'
expect "info counts" 0 "records +10000 recovered" $TRAV dataset info "$D"
expect "info chunks" 0 "chunks +10 valid, 0 damaged, truncated: no" $TRAV dataset info "$D"
expect "info spawns" 0 "spawns +100 \(vehicles: 20" $TRAV dataset info "$D"
expect "info end reasons" 0 "stuck +1[0-9] +1[0-9]00" $TRAV dataset info "$D"
expect "info columns" 0 "^L +[0-9.e-]+ +0\.2" $TRAV dataset info "$D"
expect "info histogram" 0 "\[ +0\.9, +1\] #+" $TRAV dataset info "$D"
expect "info header" 0 "terrain +t.tif" $TRAV dataset info "$D"
expect "info json" 0 '"records": 10000' $TRAV dataset info --json "$D"
if $TRAV dataset info --json "$D" | python3 -c "import json,sys; j=json.load(sys.stdin); assert j['records']==10000 and j['header']['vehicle']=='[body]\nmass=16950\n' and 0<=j['columns']['L']['min']<=j['columns']['L']['q1']<=j['columns']['L']['max']<=1" 2>/dev/null
then pass "info json parses"; else fail "info json parses"; fi

# meta: the vehicle text comes back unescaped, byte for byte
$TRAV dataset meta "$D" vehicle >"$T/v.ini"
if [ "$(printf '[body]\nmass=16950\n' | od -c)" = "$(od -c <"$T/v.ini")" ]; then pass "meta vehicle"; else fail "meta vehicle"; fi
expect "meta all" 0 "^seed=1$" $TRAV dataset meta "$D"
expect "meta missing key" 1 "no header key 'nope'" $TRAV dataset meta "$D" nope

# export
expect "export" 0 "" $TRAV dataset export "$D" -o "$T/d.csv"
if [ "$(wc -l <"$T/d.csv")" = 10001 ] && head -1 "$T/d.csv" | has '^x,y,heading,speed,L,E,A,d_tau,work,a_peak,t,sim_time,vehicle_id,spawn_id,end_reason,flags$'
then pass "export rows"; else fail "export rows"; fi
expect "export columns" 0 "^L,speed$" $TRAV dataset export "$D" -o - --columns L,speed
[ "$($TRAV dataset export "$D" -o - --columns vehicle_id | sed -n 3p)" = 1 ] && pass "export ints" || fail "export ints"
expect "export bad column" 2 "unknown column 'bogus'" $TRAV dataset export "$D" -o - --columns L,bogus
expect "export unwritable" 1 "cannot create" $TRAV dataset export "$D" -o /nonexistent-dir/x.csv
ls "$T" | has '\.tmp\.' && fail "no temp files left" || pass "no temp files left"

# bad files, each with its own message
expect "missing file" 1 "cannot open" $TRAV dataset info "$T/missing.trd"
expect "directory" 1 "is a directory" $TRAV dataset info "$T"
echo "x,y,L" >"$T/csv.trd"
expect "wrong magic" 1 "wrong magic" $TRAV dataset info "$T/csv.trd"
: >"$T/empty.trd"
expect "empty file" 1 "empty file" $TRAV dataset info "$T/empty.trd"
cp "$D" "$T/ver.trd"; flip 4 "$T/ver.trd"
expect "bad version" 1 "unsupported dataset version 17" $TRAV dataset info "$T/ver.trd"
cp "$D" "$T/hcrc.trd"; flip 14 "$T/hcrc.trd"
expect "header crc" 1 "header CRC mismatch" $TRAV dataset info "$T/hcrc.trd"
head -c 30 "$D" >"$T/hshort.trd"
expect "truncated header" 1 "truncated header" $TRAV dataset info "$T/hshort.trd"

size=$(stat -c %s "$D")
head -c $((size - 100)) "$D" >"$T/trunc.trd"
expect "truncated: warning" 0 "truncated inside a chunk.*recovered 9000 records" $TRAV dataset info "$T/trunc.trd"
expect "truncated: counts" 0 "chunks +9 valid, 0 damaged, truncated: yes" $TRAV dataset info "$T/trunc.trd"
expect "truncated: strict" 1 "truncated: the chunk at byte" $TRAV dataset info --strict "$T/trunc.trd"
expect "truncated: export" 0 "" $TRAV dataset export "$T/trunc.trd" -o "$T/trunc.csv"
[ "$(wc -l <"$T/trunc.csv")" = 9001 ] && pass "truncated: export rows" || fail "truncated: export rows"

cp "$D" "$T/flip.trd"; flip $(($(chunk_off "$T/flip.trd" 4) + 200)) "$T/flip.trd"
expect "bit flip: warning" 0 "payload CRC mismatch, 1000 records.*recovered 9000" $TRAV dataset info "$T/flip.trd"
expect "bit flip: counts" 0 "chunks +9 valid, 1 damaged" $TRAV dataset info "$T/flip.trd"
expect "bit flip: strict" 1 "fails its payload CRC" $TRAV dataset info --strict "$T/flip.trd"
expect "bit flip: export strict" 1 "fails its payload CRC" $TRAV dataset export --strict "$T/flip.trd" -o "$T/x.csv"
cp "$D" "$T/hflip.trd"; flip $(($(chunk_off "$T/hflip.trd" 4) + 5)) "$T/hflip.trd"
expect "chunk header flip" 0 "corrupt chunk header at byte" $TRAV dataset info "$T/hflip.trd"
expect "chunk header flip: strict" 1 "chunk header CRC mismatch" $TRAV dataset info --strict "$T/hflip.trd"

# append / resume: an interrupted file resumed equals an uninterrupted one
cp "$T/trunc.trd" "$T/resume.trd"
expect "append: header differs" 1 "cannot append: header key 'seed'" \
    $TRAV dataset selftest-write "$T/resume.trd" 10 --append --seed 2 --set terrain=t.tif --set 'vehicle=[body]\nmass=16950\n'
expect "append: resumes" 0 "15000 records \(9000 resumed\)" \
    $TRAV dataset selftest-write "$T/resume.trd" 6000 --append --chunk 1000 --set terrain=t.tif --set 'vehicle=[body]\nmass=16950\n'
$TRAV dataset selftest-write "$T/full.trd" 15000 --chunk 1000 --set terrain=t.tif --set 'vehicle=[body]\nmass=16950\n' 2>/dev/null
if cmp -s <($TRAV dataset export "$T/resume.trd" -o -) <($TRAV dataset export "$T/full.trd" -o -); then
    pass "append: same records as uninterrupted"; else fail "append: same records as uninterrupted"; fi
expect "append: intact" 0 "chunks +15 valid, 0 damaged, truncated: no" $TRAV dataset info --strict "$T/resume.trd"
expect "append: refuses non-dataset" 1 "wrong magic" $TRAV dataset selftest-write "$T/csv.trd" 10 --append
[ "$(cat "$T/csv.trd")" = "x,y,L" ] && pass "append: non-dataset untouched" || fail "append: non-dataset untouched"
expect "write: unwritable" 1 "cannot create" $TRAV dataset selftest-write /nonexistent-dir/d.trd 10

# the difficulty mix: per file in info, pooled by mix; shares add up to 100 %
expect "info: mix line" 0 "mix +L < 0.5: [0-9.]+ % of 15000 records" $TRAV dataset info "$T/full.trd"
expect "mix: pooled" 0 "pooled over 2 files" $TRAV dataset mix "$T/full.trd" "$T/resume.trd"
expect "mix: no files" 2 "one or more dataset files" $TRAV dataset mix
expect "mix: missing file" 1 "cannot open|No such file" $TRAV dataset mix "$T/full.trd" "$T/nonexistent.trd"
if $TRAV dataset mix --json "$T/full.trd" | python3 -c "
import sys, json
m = json.load(sys.stdin)
assert m['records'] == 15000, m
assert abs(sum(m['tenths']) - 1) < 1e-4, m
low = sum(m['tenths'][:5])
assert abs(low - m['share_L_below_0.5']) < 1e-4, m
"; then pass "mix: json consistent"; else fail "mix: json consistent"; fi

# repair: a clean copy keeping every recovered record, the header unchanged
R=$T/rep.trd
$TRAV dataset selftest-write "$R" 5000 --chunk 1000 >/dev/null 2>&1
cp "$R" "$T/rep_bad.trd"
flip $(($(chunk_off "$T/rep_bad.trd" 2) + 100)) "$T/rep_bad.trd"  # chunk 2's payload
head -c -50 "$T/rep_bad.trd" > "$T/rep_torn.trd"                  # and a torn tail
expect "repair: damaged -> clean" 0 "3000 records kept, 2000 known lost" \
    $TRAV dataset repair "$T/rep_torn.trd" -o "$T/fixed.trd"
expect "repair: the copy passes --strict" 0 "3000 recovered" $TRAV dataset info --strict "$T/fixed.trd"
diff <($TRAV dataset export "$T/rep_torn.trd" -o - 2>/dev/null) <($TRAV dataset export "$T/fixed.trd" -o -) >/dev/null &&
    pass "repair: the recovered records, in order" || fail "repair: records differ"
diff <($TRAV dataset meta "$R") <($TRAV dataset meta "$T/fixed.trd") >/dev/null &&
    pass "repair: the same header" || fail "repair: header differs"
expect "repair: clean input" 0 "5000 records kept; .* had no damage" $TRAV dataset repair "$R" -o "$T/copy.trd"
cmp -s <($TRAV dataset export "$R" -o -) <($TRAV dataset export "$T/copy.trd" -o -) &&
    pass "repair: a clean dataset is copied exactly" || fail "repair: clean copy differs"
expect "repair: -o the input" 1 "is the input" $TRAV dataset repair "$R" -o "$R"
expect "repair: no -o" 2 "needs -o" $TRAV dataset repair "$R"
expect "repair: not a dataset" 1 "wrong magic" $TRAV dataset repair "$T/csv.trd" -o "$T/x.trd"
[ -e "$T/x.trd" ] && fail "repair: a failed repair left its output" || pass "repair: a failed repair leaves no output"
ls "$T" | has '\.tmp\.' && fail "repair: temporaries left" || pass "repair: no temporaries left"

if ((fails)); then echo "test_dataset_cli: $fails failed" >&2; exit 1; fi
echo "test_dataset_cli: all passed"
