#!/usr/bin/env bash
# CLI tests of `trav dataset`: info, export, meta, append/resume and every kind
# of bad or damaged dataset. Run from the repository root.
set -uo pipefail
. tests/cli/lib.sh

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

D=$tmp/d.trd
expect -E "help" 0 "usage: trav dataset" $T dataset --help
expect -E "info help" 0 "usage: trav dataset" $T dataset info --help
expect -E "no subcommand" 2 "usage" $T dataset
expect -E "unknown subcommand" 2 "unknown subcommand" $T dataset frobnicate
expect -E "info without file" 2 "one dataset file" $T dataset info
expect -E "export without -o" 2 "needs -o" $T dataset export "$D"

expect -E "selftest-write" 0 "10000 records" $T dataset selftest-write "$D" 10000 --chunk 1000 \
    --set terrain=t.tif --set 'vehicle=[body]\nmass=16950\n'
expect -E "info counts" 0 "records +10000 recovered" $T dataset info "$D"
expect -E "info chunks" 0 "chunks +10 valid, 0 damaged, truncated: no" $T dataset info "$D"
expect -E "info spawns" 0 "spawns +100 \(vehicles: 20" $T dataset info "$D"
expect -E "info end reasons" 0 "stuck +1[0-9] +1[0-9]00" $T dataset info "$D"
expect -E "info columns" 0 "^L +[0-9.e-]+ +0\.2" $T dataset info "$D"
expect -E "info histogram" 0 "\[ +0\.9, +1\] #+" $T dataset info "$D"
expect -E "info header" 0 "terrain +t.tif" $T dataset info "$D"
expect -E "info json" 0 '"records": 10000' $T dataset info --json "$D"
if $T dataset info --json "$D" | python3 -c "import json,sys; j=json.load(sys.stdin); assert j['records']==10000 and j['header']['vehicle']=='[body]\nmass=16950\n' and 0<=j['columns']['L']['min']<=j['columns']['L']['q1']<=j['columns']['L']['max']<=1" 2>/dev/null
then ok "info json parses"; else bad "info json parses"; fi

# meta: the vehicle text comes back unescaped, byte for byte
$T dataset meta "$D" vehicle >"$tmp/v.ini"
if [ "$(printf '[body]\nmass=16950\n' | od -c)" = "$(od -c <"$tmp/v.ini")" ]; then ok "meta vehicle"; else bad "meta vehicle"; fi
expect -E "meta all" 0 "^seed=1$" $T dataset meta "$D"
expect -E "meta missing key" 1 "no header key 'nope'" $T dataset meta "$D" nope

# export
expect -E "export" 0 "" $T dataset export "$D" -o "$tmp/d.csv"
if [ "$(wc -l <"$tmp/d.csv")" = 10001 ] && head -1 "$tmp/d.csv" | has '^x,y,heading,speed,L,E,A,d_tau,work,a_peak,t,sim_time,vehicle_id,spawn_id,end_reason,flags$'
then ok "export rows"; else bad "export rows"; fi
expect -E "export columns" 0 "^L,speed$" $T dataset export "$D" -o - --columns L,speed
[ "$($T dataset export "$D" -o - --columns vehicle_id | sed -n 3p)" = 1 ] && ok "export ints" || bad "export ints"
expect -E "export bad column" 2 "unknown column 'bogus'" $T dataset export "$D" -o - --columns L,bogus
expect -E "export unwritable" 1 "cannot create" $T dataset export "$D" -o /nonexistent-dir/x.csv
ls "$tmp" | has '\.tmp\.' && bad "no temp files left" || ok "no temp files left"

# bad files, each with its own message
expect -E "missing file" 1 "cannot open" $T dataset info "$tmp/missing.trd"
expect -E "directory" 1 "is a directory" $T dataset info "$tmp"
echo "x,y,L" >"$tmp/csv.trd"
expect -E "wrong magic" 1 "wrong magic" $T dataset info "$tmp/csv.trd"
: >"$tmp/empty.trd"
expect -E "empty file" 1 "empty file" $T dataset info "$tmp/empty.trd"
cp "$D" "$tmp/ver.trd"; flip 4 "$tmp/ver.trd"
expect -E "bad version" 1 "unsupported dataset version 17" $T dataset info "$tmp/ver.trd"
cp "$D" "$tmp/hcrc.trd"; flip 14 "$tmp/hcrc.trd"
expect -E "header crc" 1 "header CRC mismatch" $T dataset info "$tmp/hcrc.trd"
head -c 30 "$D" >"$tmp/hshort.trd"
expect -E "truncated header" 1 "truncated header" $T dataset info "$tmp/hshort.trd"

size=$(stat -c %s "$D")
head -c $((size - 100)) "$D" >"$tmp/trunc.trd"
expect -E "truncated: warning" 0 "truncated inside a chunk.*recovered 9000 records" $T dataset info "$tmp/trunc.trd"
expect -E "truncated: counts" 0 "chunks +9 valid, 0 damaged, truncated: yes" $T dataset info "$tmp/trunc.trd"
expect -E "truncated: strict" 1 "truncated: the chunk at byte" $T dataset info --strict "$tmp/trunc.trd"
expect -E "truncated: export" 0 "" $T dataset export "$tmp/trunc.trd" -o "$tmp/trunc.csv"
[ "$(wc -l <"$tmp/trunc.csv")" = 9001 ] && ok "truncated: export rows" || bad "truncated: export rows"

cp "$D" "$tmp/flip.trd"; flip $(($(chunk_off "$tmp/flip.trd" 4) + 200)) "$tmp/flip.trd"
expect -E "bit flip: warning" 0 "payload CRC mismatch, 1000 records.*recovered 9000" $T dataset info "$tmp/flip.trd"
expect -E "bit flip: counts" 0 "chunks +9 valid, 1 damaged" $T dataset info "$tmp/flip.trd"
expect -E "bit flip: strict" 1 "fails its payload CRC" $T dataset info --strict "$tmp/flip.trd"
expect -E "bit flip: export strict" 1 "fails its payload CRC" $T dataset export --strict "$tmp/flip.trd" -o "$tmp/x.csv"
cp "$D" "$tmp/hflip.trd"; flip $(($(chunk_off "$tmp/hflip.trd" 4) + 5)) "$tmp/hflip.trd"
expect -E "chunk header flip" 0 "corrupt chunk header at byte" $T dataset info "$tmp/hflip.trd"
expect -E "chunk header flip: strict" 1 "chunk header CRC mismatch" $T dataset info --strict "$tmp/hflip.trd"

# append / resume: an interrupted file resumed equals an uninterrupted one
cp "$tmp/trunc.trd" "$tmp/resume.trd"
expect -E "append: header differs" 1 "cannot append: header key 'seed'" \
    $T dataset selftest-write "$tmp/resume.trd" 10 --append --seed 2 --set terrain=t.tif --set 'vehicle=[body]\nmass=16950\n'
expect -E "append: resumes" 0 "15000 records \(9000 resumed\)" \
    $T dataset selftest-write "$tmp/resume.trd" 6000 --append --chunk 1000 --set terrain=t.tif --set 'vehicle=[body]\nmass=16950\n'
$T dataset selftest-write "$tmp/full.trd" 15000 --chunk 1000 --set terrain=t.tif --set 'vehicle=[body]\nmass=16950\n' 2>/dev/null
if cmp -s <($T dataset export "$tmp/resume.trd" -o -) <($T dataset export "$tmp/full.trd" -o -); then
    ok "append: same records as uninterrupted"; else bad "append: same records as uninterrupted"; fi
expect -E "append: intact" 0 "chunks +15 valid, 0 damaged, truncated: no" $T dataset info --strict "$tmp/resume.trd"
expect -E "append: refuses non-dataset" 1 "wrong magic" $T dataset selftest-write "$tmp/csv.trd" 10 --append
[ "$(cat "$tmp/csv.trd")" = "x,y,L" ] && ok "append: non-dataset untouched" || bad "append: non-dataset untouched"
expect -E "write: unwritable" 1 "cannot create" $T dataset selftest-write /nonexistent-dir/d.trd 10

# the difficulty mix: per file in info, pooled by mix; shares add up to 100 %
expect -E "info: mix line" 0 "mix +L < 0.5: [0-9.]+ % of 15000 records" $T dataset info "$tmp/full.trd"
expect -E "mix: pooled" 0 "pooled over 2 files" $T dataset mix "$tmp/full.trd" "$tmp/resume.trd"
expect -E "mix: no files" 2 "one or more dataset files" $T dataset mix
expect -E "mix: missing file" 1 "cannot open|No such file" $T dataset mix "$tmp/full.trd" "$tmp/nonexistent.trd"
if $T dataset mix --json "$tmp/full.trd" | python3 -c "
import sys, json
m = json.load(sys.stdin)
assert m['records'] == 15000, m
assert abs(sum(m['tenths']) - 1) < 1e-4, m
low = sum(m['tenths'][:5])
assert abs(low - m['share_L_below_0.5']) < 1e-4, m
"; then ok "mix: json consistent"; else bad "mix: json consistent"; fi

# repair: a clean copy keeping every recovered record, the header unchanged
R=$tmp/rep.trd
$T dataset selftest-write "$R" 5000 --chunk 1000 >/dev/null 2>&1
cp "$R" "$tmp/rep_bad.trd"
flip $(($(chunk_off "$tmp/rep_bad.trd" 2) + 100)) "$tmp/rep_bad.trd"  # chunk 2's payload
head -c -50 "$tmp/rep_bad.trd" > "$tmp/rep_torn.trd"                  # and a torn tail
expect -E "repair: damaged -> clean" 0 "3000 records kept, 2000 known lost" \
    $T dataset repair "$tmp/rep_torn.trd" -o "$tmp/fixed.trd"
expect -E "repair: the copy passes --strict" 0 "3000 recovered" $T dataset info --strict "$tmp/fixed.trd"
diff <($T dataset export "$tmp/rep_torn.trd" -o - 2>/dev/null) <($T dataset export "$tmp/fixed.trd" -o -) >/dev/null &&
    ok "repair: the recovered records, in order" || bad "repair: records differ"
diff <($T dataset meta "$R") <($T dataset meta "$tmp/fixed.trd") >/dev/null &&
    ok "repair: the same header" || bad "repair: header differs"
expect -E "repair: clean input" 0 "5000 records kept; .* had no damage" $T dataset repair "$R" -o "$tmp/copy.trd"
cmp -s <($T dataset export "$R" -o -) <($T dataset export "$tmp/copy.trd" -o -) &&
    ok "repair: a clean dataset is copied exactly" || bad "repair: clean copy differs"
expect -E "repair: -o the input" 1 "is the input" $T dataset repair "$R" -o "$R"
expect -E "repair: no -o" 2 "needs -o" $T dataset repair "$R"
expect -E "repair: not a dataset" 1 "wrong magic" $T dataset repair "$tmp/csv.trd" -o "$tmp/x.trd"
[ -e "$tmp/x.trd" ] && bad "repair: a failed repair left its output" || ok "repair: a failed repair leaves no output"
ls "$tmp" | has '\.tmp\.' && bad "repair: temporaries left" || ok "repair: no temporaries left"

if ((fail)); then echo "test_dataset_cli: failed" >&2; exit 1; fi
echo "test_dataset_cli: all passed"
