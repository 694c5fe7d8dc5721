#!/usr/bin/env bash
# Bad input to every trav subcommand: unknown flags and missing options exit 2,
# missing/truncated/corrupt files exit 1 with a message naming the file,
# NaN/inf/negative/huge numbers are refused, outputs in a missing directory
# exit 1 and leave nothing behind.  Never a crash (exit >= 128) or a hang.
set -u   # no pipefail: the checks below judge a pipeline by its last command
. tests/cli/lib.sh

# exits RC MSG_SUBSTRING -- command...: exit code RC (and, unless MSG is '',
# stderr containing MSG); 60 s limit against hangs.  Silent when it holds.
exits() {
    local want=$1 msg=$2
    shift 3
    local out rc
    out=$(timeout 60 "$@" 2>&1 >/dev/null); rc=$?
    if [ "$rc" -ne "$want" ]; then
        bad "exit $rc (want $want): $* :: $(echo "$out" | head -2)"
    elif [ -n "$msg" ] && ! grep -qF -- "$msg" <<<"$out"; then
        bad "message lacks '$msg': $* :: $(echo "$out" | head -2)"
    fi
}
# nothing under the final name or a temporary next to it
nothing_at() { ls "$1"* >/dev/null 2>&1 && bad "left behind: $(ls "$1"*)"; return 0; }

# ---- inputs built with trav itself and shell tools ----
$T terrain synthetic hill --size 12 --cell 0.2 -o "$tmp/hill.tif" >/dev/null 2>&1 || bad "make hill"
$T terrain synthetic flat --size 24 --cell 0.2 -o "$tmp/flat.tif" >/dev/null 2>&1 || bad "make flat"
$T dataset selftest-write "$tmp/d.trd" 3000 --chunk 500 >/dev/null 2>&1 || bad "make dataset"
sz=$(stat -c %s "$tmp/hill.tif")
head -c $((sz / 2)) "$tmp/hill.tif" >"$tmp/trunc.tif"
head -c 100 "$tmp/hill.tif" >"$tmp/t100.tif"
: >"$tmp/empty.tif"
python3 - "$tmp" <<'EOF'
import sys
d = sys.argv[1]
def flip(src, dst, every, start):
    b = bytearray(open(src, "rb").read())
    for i in range(start, len(b), every):
        b[i] ^= 0x5A
    open(dst, "wb").write(b)
flip(d + "/hill.tif", d + "/flip.tif", 97, 600)
b = bytearray(open(d + "/d.trd", "rb").read())
b[5000] ^= 0x10
open(d + "/dflip.trd", "wb").write(b)
b = bytearray(open(d + "/d.trd", "rb").read())
b[9] ^= 0x40  # header length
open(d + "/dhead.trd", "wb").write(b)
# ESRI ASCII grids: a NaN cell, a nodata cell, an absurd height
def asc(fn, special):
    with open(d + "/" + fn, "w") as f:
        f.write("ncols 30\nnrows 30\nxllcorner 0\nyllcorner 0\ncellsize 0.5\nNODATA_value -9999\n")
        for j in range(30):
            row = ["1.0"] * 30
            if j == 3:
                row[4] = special
            f.write(" ".join(row) + "\n")
asc("nan.asc", "nan")
asc("nodata.asc", "-9999")
asc("huge.asc", "1e39")
# plan maps: a VRT over raw floats with sweep-style band descriptions
def maps(fn, hfmt):
    nx = ny = 20
    names = []
    with open(d + "/" + fn + ".raw", "wb") as f:
        import struct
        for m in "LEA":
            for k in range(8):
                v = {"L": 0.8, "E": 0.3, "A": 0.1}[m]
                f.write(struct.pack("<%df" % (nx * ny), *([v] * (nx * ny))))
                names.append("%s h=%sdeg v=1.30" % (m, hfmt.format(h=k * 45)))
    with open(d + "/" + fn, "w") as f:
        f.write('<VRTDataset rasterXSize="%d" rasterYSize="%d">\n' % (nx, ny))
        f.write("<GeoTransform>0, 1, 0, %d, 0, -1</GeoTransform>\n" % ny)
        for b, n in enumerate(names):
            f.write('<VRTRasterBand dataType="Float32" band="%d" subClass="VRTRawRasterBand">'
                    "<Description>%s</Description>"
                    '<SourceFilename relativeToVRT="1">%s.raw</SourceFilename>'
                    "<ImageOffset>%d</ImageOffset><PixelOffset>4</PixelOffset>"
                    "<LineOffset>%d</LineOffset><ByteOrder>LSB</ByteOrder></VRTRasterBand>\n"
                    % (b + 1, n, fn, b * nx * ny * 4, nx * 4))
        f.write("</VRTDataset>\n")
maps("maps.vrt", "{h}")
maps("maps_nan.vrt", "nan")
maps("maps_huge.vrt", "1e300")
EOF
V=vehicles/forwarder.ini
vsz=$(stat -c %s $V)
head -c $((vsz / 3)) $V >"$tmp/vtrunc.ini"
sed 's/^radius_m = 0.675/radius_m = 0*675/' $V >"$tmp/vflip.ini"
head -c 3000 /dev/urandom >"$tmp/vrandom.ini"
printf 'x,y\n6,6\n18,6\n' >"$tmp/p.csv"
printf 'x,y\n6,6\n1r,6\n18,6\n' >"$tmp/pbad.csv"
printf 'x,y\n6,6\nnan,6\n' >"$tmp/pnan.csv"
printf 'x,y\n6,6\n18,6,junk\n' >"$tmp/pjunk.csv"
printf '{"type":"LineString","coordinates":[[6,6],[nan,6]]}' >"$tmp/pnan.geojson"
printf '{"type":"LineString","coordinates":[[6,6],[1e999,6]]}' >"$tmp/pinf.geojson"
printf '{"type":"LineString","coordinates":[[6,6],[18,6' >"$tmp/ptrunc.geojson"
printf '{"type":"LineString","coordinates":[[6,6],[18,"6"]]}' >"$tmp/pstr.geojson"

# ---- every subcommand: unknown flag -> 2, one wording (tools/cli_opts.c) ----
for s in "terrain procedural" "terrain synthetic flat" "terrain resample $tmp/hill.tif" \
    "terrain info $tmp/hill.tif" "render map $tmp/hill.tif" "render hillshade $tmp/hill.tif" \
    "render panel $tmp/hill.tif" "render 3d $tmp/hill.tif" "sim collect" "sim truth" "sim drive" \
    "sim validate" "sim fingerprint" "dataset info $tmp/d.trd" "dataset export $tmp/d.trd" \
    "dataset meta $tmp/d.trd" "dataset mix $tmp/d.trd" "dataset repair $tmp/d.trd" \
    "dataset selftest-write $tmp/x.trd 5" "plan" "sweep" "sweep merge" \
    "maps summary $tmp/hill.tif" "compare $tmp/hill.tif $tmp/hill.tif"; do
    # shellcheck disable=SC2086
    exits 2 "unknown option '--bogus-flag'" -- $T $s --bogus-flag
done
# ---- a value missing at the end -> 2 ----
for s in "terrain procedural --seed" "render map $tmp/hill.tif --band" "sim collect --duration" \
    "sim truth --heading" "sim drive --speed" "sim validate --dt" "sim fingerprint --vehicle" \
    "dataset info $tmp/d.trd --bins" "plan --maps" "sweep --band" "sweep merge --co" \
    "maps summary $tmp/hill.tif --good" "compare --diff"; do
    # shellcheck disable=SC2086
    exits 2 "needs a value" -- $T $s
done
exits 2 "option '-o' needs a value" -- $T sim collect -o
for c in terrain render sim dataset; do exits 2 "" -- $T $c no-such-subcommand; done
exits 2 "" -- $T no-such-command

# ---- missing required options -> 2 ----
exits 2 "--seed" -- $T terrain procedural -o "$tmp/x.tif"
exits 2 "-o" -- $T terrain procedural --seed 1
exits 2 "KIND" -- $T terrain synthetic -o "$tmp/x.tif"
exits 2 "--cell" -- $T terrain resample "$tmp/hill.tif" -o "$tmp/x.tif"
exits 2 "" -- $T terrain info
exits 2 "-o" -- $T render map "$tmp/hill.tif"
exits 2 "input" -- $T render hillshade -o "$tmp/x.png"
exits 2 "-o" -- $T render 3d "$tmp/hill.tif"
exits 2 "--terrain" -- $T sim collect -o "$tmp/x.trd"
exits 2 "-o" -- $T sim collect -t "$tmp/flat.tif"
exits 2 "-o" -- $T sim truth -t "$tmp/flat.tif"
exits 2 "--path" -- $T sim drive -t "$tmp/flat.tif"
exits 2 "" -- $T dataset info
exits 2 "" -- $T dataset export "$tmp/d.trd"
exits 2 "--maps" -- $T plan --from 1,1 --to 5,5 -o "$tmp/x.geojson"
exits 2 "--from" -- $T plan --maps "$tmp/maps.vrt" -o "$tmp/x.geojson"
exits 2 "-o" -- $T plan --maps "$tmp/maps.vrt" --from 1,1 --to 5,5

# ---- missing input files -> 1, message names the file ----
M=$tmp/missing-file
exits 1 "$M.tif" -- $T terrain info "$M.tif"
exits 1 "$M.tif" -- $T terrain resample "$M.tif" --cell 1 -o "$tmp/x.tif"
exits 1 "$M.tif" -- $T render map "$M.tif" -o "$tmp/x.png"
exits 1 "$M.tif" -- $T render hillshade "$M.tif" -o "$tmp/x.png"
exits 1 "$M.tif" -- $T render panel "$M.tif" -o "$tmp/x.png"
exits 1 "$M.tif" -- $T render 3d "$M.tif" -o "$tmp/x.png"
exits 1 "$M.csv" -- $T render map "$tmp/hill.tif" --path "$M.csv" -o "$tmp/x.png"
exits 1 "$M.tif" -- $T sim collect -t "$M.tif" -d 1 -o "$tmp/x.trd"
exits 1 "$M.ini" -- $T sim truth -t "$tmp/flat.tif" -V "$M.ini" -o "$tmp/x.tif"
exits 1 "$M.csv" -- $T sim drive -t "$tmp/flat.tif" -p "$M.csv"
exits 1 "$M.trd" -- $T dataset info "$M.trd"
exits 1 "$M.trd" -- $T dataset export "$M.trd" -o "$tmp/x.csv"
exits 1 "$M.trd" -- $T dataset meta "$M.trd"
exits 1 "$M.tif" -- $T plan --maps "$M.tif" --from 1,1 --to 5,5 -o "$tmp/x.geojson"
exits 1 "directory" -- $T terrain info "$tmp"
exits 1 "directory" -- $T dataset info "$tmp"
exits 1 "directory" -- $T sim drive -t "$tmp/flat.tif" -p "$tmp/p.csv" -V "$tmp"
nothing_at "$tmp/x."

# ---- truncated and corrupt GeoTIFFs / rasters ----
for f in trunc.tif t100.tif empty.tif flip.tif; do
    exits 1 "$tmp/$f" -- $T terrain info "$tmp/$f"
    exits 1 "$tmp/$f" -- $T render hillshade "$tmp/$f" -o "$tmp/x.png"
    exits 1 "$tmp/$f" -- $T sim drive -t "$tmp/$f" -p "$tmp/p.csv"
done
exits 1 "NaN" -- $T terrain resample "$tmp/nan.asc" --cell 1 -o "$tmp/x.tif"
exits 1 "nodata" -- $T terrain resample "$tmp/nodata.asc" --cell 1 -o "$tmp/x.tif"
exits 0 "" -- $T terrain info "$tmp/nodata.asc"     # shown with its holes counted
exits 1 "beyond" -- $T terrain info "$tmp/huge.asc"
nothing_at "$tmp/x."

# ---- truncated and bit-flipped datasets ----
dsz=$(stat -c %s "$tmp/d.trd")
head -c $((dsz - 1000)) "$tmp/d.trd" >"$tmp/dtrunc.trd"
head -c 20 "$tmp/d.trd" >"$tmp/dshort.trd"
exits 0 "truncated" -- $T dataset info "$tmp/dtrunc.trd"
exits 1 "truncated" -- $T dataset info --strict "$tmp/dtrunc.trd"
exits 1 "truncated header" -- $T dataset info "$tmp/dshort.trd"
exits 0 "CRC" -- $T dataset info "$tmp/dflip.trd"
exits 1 "CRC" -- $T dataset export --strict "$tmp/dflip.trd" -o "$tmp/x.csv"
nothing_at "$tmp/x.csv"
exits 1 "header" -- $T dataset info "$tmp/dhead.trd"
exits 1 "not a dataset" -- $T dataset info "$tmp/hill.tif"
n=$($T dataset export "$tmp/dflip.trd" -o - 2>/dev/null | wc -l)
test "$n" -eq 2501 || bad "damaged export: $n lines (want 2500 records + header)"

# ---- vehicle descriptions ----
exits 1 "0*675" -- $T sim truth -t "$tmp/flat.tif" -V "$tmp/vflip.ini" -o "$tmp/x.tif"
exits 1 "vrandom.ini" -- $T sim truth -t "$tmp/flat.tif" -V "$tmp/vrandom.ini" -o "$tmp/x.tif"
# a file cut after a complete line is still a valid description (missing keys
# take their defaults); cut inside a value it must fail or parse cleanly
timeout 60 $T sim drive -t "$tmp/flat.tif" -p "$tmp/p.csv" -V "$tmp/vtrunc.ini" -q -T 1 -o "$tmp/x.csv" 2>/dev/null
rc=$?; test $rc -le 1 || bad "truncated vehicle: exit $rc"
rm -f "$tmp/x.csv"
# an empty description is no vehicle (not the built-in forwarder), in every command that takes one
exits 1 "no vehicle keys" -- $T sim truth -t "$tmp/flat.tif" -V /dev/null -o "$tmp/x.tif"
exits 1 "no vehicle keys" -- $T plan --maps "$tmp/maps.vrt" --from 6,6 --to 12,12 -V /dev/null -o "$tmp/x.geojson"

# ---- paths for sim drive and render map / 3d ----
for p in pbad.csv pnan.csv pjunk.csv pnan.geojson pinf.geojson ptrunc.geojson pstr.geojson; do
    exits 1 "" -- $T sim drive -t "$tmp/flat.tif" -p "$tmp/$p" -q -o "$tmp/x.csv"
    exits 1 "$tmp/$p" -- $T render map "$tmp/hill.tif" --path "$tmp/$p" -o "$tmp/x.png"
    exits 1 "$tmp/$p" -- $T render 3d "$tmp/hill.tif" --width 64 --height 64 --path "$tmp/$p" -o "$tmp/x.png"
done
exits 1 "pbad.csv:3" -- $T render map "$tmp/hill.tif" --path "$tmp/pbad.csv" -o "$tmp/x.png"
exits 0 "" -- $T render map "$tmp/hill.tif" --path "$tmp/p.csv" -o "$tmp/ok.png"
# a UTF-8 byte-order mark, and RFC 7946's structure: a LineString inside a Feature's properties (or
# any foreign member) is not the path (issue 24 #5)
printf '\xef\xbb\xbfx,y\n6,6\n18,6\n' >"$tmp/pbom.csv"
exits 0 "" -- $T render map "$tmp/hill.tif" --path "$tmp/pbom.csv" -o "$tmp/ok.png"
if feature bullet; then
    printf '\xef\xbb\xbf{"type":"Feature","properties":{"alt":{"type":"LineString","coordinates":[[3,3],[4,4]]}},"geometry":{"type":"LineString","coordinates":[[6,6],[18,6]]}}\n' >"$tmp/pnest.geojson"
    exits 0 "" -- $T sim drive -t "$tmp/flat.tif" -p "$tmp/pnest.geojson" -q -T 1 -o "$tmp/nest.csv"
    x0=$(awk -F, 'NR == 2 { print int($2 + 0.5) }' "$tmp/nest.csv")
    [ "$x0" = 6 ] || bad "the nested LineString won: the drive starts at x $x0, not 6"
    rm -f "$tmp/nest.csv"
fi
nothing_at "$tmp/x."

# ---- NaN, inf, negative, huge and junk numbers -> 2 ----
for v in nan inf -inf 1e999 -5 0 1e300 12abc ""; do
    exits 2 "" -- $T terrain procedural --seed 1 --size "$v" -o "$tmp/x.tif"
    exits 2 "" -- $T terrain synthetic hill --width "$v" -o "$tmp/x.tif"
    exits 2 "" -- $T terrain resample "$tmp/hill.tif" --cell "$v" -o "$tmp/x.tif"
    exits 2 "" -- $T render map "$tmp/hill.tif" --scale "$v" -o "$tmp/x.png"
    exits 2 "" -- $T render hillshade "$tmp/hill.tif" --altitude "$v" -o "$tmp/x.png"
    exits 2 "" -- $T render 3d "$tmp/hill.tif" --z-scale "$v" -o "$tmp/x.png"
    exits 2 "" -- $T sim collect -t "$tmp/flat.tif" -d "$v" -o "$tmp/x.trd"
    exits 2 "" -- $T sim truth -t "$tmp/flat.tif" --spacing "$v" -o "$tmp/x.tif"
    [ "$v" = 0 ] || exits 2 "" -- $T sim drive -t "$tmp/flat.tif" -p "$tmp/p.csv" --speed "$v" # 0 = braked hold
    exits 2 "" -- $T dataset info "$tmp/d.trd" --bins "$v"
    exits 2 "" -- $T plan --maps "$tmp/maps.vrt" --from 1,1 --to 5,5 --clip "$v" -o "$tmp/x.geojson"
done
for v in nan,1 1,inf 1e999,2 1 ',' 1,2,3; do
    exits 2 "" -- $T plan --maps "$tmp/maps.vrt" --from "$v" --to 5,5 -o "$tmp/x.geojson"
    exits 2 "" -- $T terrain synthetic hill --center "$v" -o "$tmp/x.tif"
done
exits 2 "" -- $T terrain procedural --seed -1 -o "$tmp/x.tif"
exits 2 "" -- $T terrain procedural --seed 99999999999999999999999 -o "$tmp/x.tif"
exits 2 "" -- $T terrain procedural --seed 1 --threads 100000 -o "$tmp/x.tif"
exits 2 "" -- $T terrain procedural --seed 1 --size 1e9 -o "$tmp/x.tif"
exits 2 "" -- $T sim collect -t "$tmp/flat.tif" -n 0 -o "$tmp/x.trd"
exits 2 "" -- $T sim collect -t "$tmp/flat.tif" --seed 1x -o "$tmp/x.trd"
exits 2 "" -- $T dataset selftest-write "$tmp/x.trd" 5 --chunk 0
exits 2 "" -- $T plan --maps "$tmp/maps.vrt" --from 1,1 --to 5,5 --cost weighted \
    --w-time 0 --w-energy 0 --w-wear 0 -o "$tmp/x.geojson"
exits 2 "" -- $T plan --maps "$tmp/maps.vrt" --from 1,1 --to 5,5 --turn-radius 1e9 -o "$tmp/x.geojson"
feature bullet && exits 2 "2 x 2" -- $T sim truth -t "$tmp/flat.tif" --spacing 16 -q -o "$tmp/x.tif"  # needs the simulator
nothing_at "$tmp/x."
# a seed is decimal (010 is ten, not octal eight)
a=$($T terrain procedural --seed 010 --size 4 --cell 0.5 -o "$tmp/s1.tif" 2>/dev/null)
b=$($T terrain procedural --seed 10 --size 4 --cell 0.5 -o "$tmp/s2.tif" 2>/dev/null)
test "${a#*:}" = "${b#*:}" || bad "--seed 010 is not seed 10: $a / $b"

# ---- plan: band descriptions with NaN or absurd headings, one-point paths ----
exits 1 "maps_nan.vrt" -- $T plan --maps "$tmp/maps_nan.vrt" --from 1,1 --to 5,5 -o "$tmp/x.geojson"
exits 1 "maps_huge.vrt" -- $T plan --maps "$tmp/maps_huge.vrt" --from 1,1 --to 5,5 -o "$tmp/x.geojson"
exits 1 "outside" -- $T plan --maps "$tmp/maps.vrt" --from 1,1 --to 500,5 -o "$tmp/x.geojson"
nothing_at "$tmp/x."
out=$($T plan --maps "$tmp/maps.vrt" --from 2,2 --to 2,2 --compare -o "$tmp/one.geojson" 2>/dev/null)
grep -qi nan <<<"$out" && bad "plan --compare on a one-point path prints NaN: $out"

# ---- outputs in a missing directory -> 1, nothing left behind ----
N=$tmp/no/such/dir
exits 1 "$N/x.tif" -- $T terrain procedural --seed 1 --size 4 --cell 0.5 -o "$N/x.tif"
exits 1 "$N/x.tif" -- $T terrain synthetic flat --size 4 --cell 0.5 -o "$N/x.tif"
exits 1 "$N/x.tif" -- $T terrain resample "$tmp/hill.tif" --cell 1 -o "$N/x.tif"
exits 1 "$N/x.png" -- $T render map "$tmp/hill.tif" -o "$N/x.png"
exits 1 "$N/x.png" -- $T render hillshade "$tmp/hill.tif" -o "$N/x.png"
# the output is checked with the options, before the inputs are read, so a
# build without OSMesa names the missing directory too
exits 1 "$N/x.png" -- $T render 3d "$tmp/hill.tif" --width 64 --height 64 -o "$N/x.png"
exits 1 "$N/x.trd" -- $T sim collect -t "$tmp/flat.tif" -d 1 -o "$N/x.trd"
exits 1 "$N/x.csv" -- $T sim drive -t "$tmp/flat.tif" -p "$tmp/p.csv" -o "$N/x.csv"
exits 1 "$N/x.csv" -- $T dataset export "$tmp/d.trd" -o "$N/x.csv"
exits 1 "$N/x.trd" -- $T dataset selftest-write "$N/x.trd" 5
exits 1 "$N/x.geojson" -- $T plan --maps "$tmp/maps.vrt" --from 1,1 --to 5,5 -o "$N/x.geojson"
test -e "$tmp/no" && bad "a missing output directory was created"
# a failed run leaves neither the output nor a temporary beside it
$T terrain synthetic flat --size 5 --cell 0.1 -o "$tmp/small.tif" >/dev/null 2>&1
exits 1 "small" -- $T sim collect -t "$tmp/small.tif" -d 1 -q -o "$tmp/x.trd"
nothing_at "$tmp/x.trd"
ls "$tmp" | grep -q '\.tmp\.' && bad "temporary files left: $(ls "$tmp" | grep '\.tmp\.')"

# ---- trav sweep: command line and DEMs (see also test_sweep_cli, test_raster_cli) ----
W=tests/data/cnn/golden.trvw
exits 2 "bogus" -- $T sweep --bogus-flag
exits 2 "bogus" -- $T sweep merge --bogus-flag
exits 1 "not a partial map" -- $T sweep merge -q -o "$tmp/x.tif" "$tmp/hill.tif"
for v in 1,,2 ,1 1, "" nan 1,nan -1 1,1; do
    exits 2 "" -- $T sweep --terrain "$tmp/flat.tif" --weights $W --speed "$v" -q -o "$tmp/x.tif"
done
for v in 0,,90 0,360 nan 1e999; do
    exits 2 "" -- $T sweep --terrain "$tmp/flat.tif" --weights $W --heading-deg "$v" -q -o "$tmp/x.tif"
done
for v in 1,2,3 1,2,3,4,5 2,1,3,4 1,2,4,3 1,,2,3 nan,1,2,3; do
    exits 2 "" -- $T sweep --terrain "$tmp/flat.tif" --weights $W --region "$v" -q -o "$tmp/x.tif"
    exits 2 "" -- $T sweep --terrain "$tmp/flat.tif" --weights $W --region-edges "$v" -q -o "$tmp/x.tif"
done
exits 2 "--nodata" -- $T sweep --terrain "$tmp/flat.tif" --weights $W --nodata 0 -q -o "$tmp/x.tif"
exits 1 "NaN" -- $T sweep --terrain "$tmp/nan.asc" --weights $W -q -o "$tmp/x.tif"
exits 1 "--nodata mask" -- $T sweep --terrain "$tmp/nodata.asc" --weights $W -q -o "$tmp/x.tif"
exits 1 "plausible range" -- $T sweep --terrain "$tmp/huge.asc" --weights $W -q -o "$tmp/x.tif"
exits 1 "plausible range" -- $T sim truth -t "$tmp/huge.asc" --spacing 4 -q -o "$tmp/x.tif"
exits 1 "$tmp/trunc.tif" -- $T sweep --terrain "$tmp/trunc.tif" --weights $W -q -o "$tmp/x.tif"
exits 1 "cannot find the network weights 'nosuch'" -- $T sweep --terrain "$tmp/flat.tif" --weights nosuch -q -o "$tmp/x.tif"
exits 1 "cannot find the vehicle description 'nosuch'" -- $T sim truth -t "$tmp/flat.tif" -V nosuch -q -o "$tmp/x.tif"
exits 1 "cannot find the vehicle description 'nosuch'" -- $T plan --maps "$tmp/maps.vrt" --from 6,6 --to 12,12 -V nosuch -o "$tmp/x.geojson"
exits 0 "" -- $T sweep --terrain "$tmp/flat.tif" --weights $W --spacing 4 --headings 2 -q -o "$tmp/okq.tif"
nothing_at "$tmp/x."

if [ "$fail" -ne 0 ]; then
    echo "test_badinput_cli: failed"
    exit 1
fi
echo "test_badinput_cli: ok"
