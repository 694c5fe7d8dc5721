#!/usr/bin/env bash
# Bad input to every trav subcommand: unknown flags and missing options exit 2,
# missing/truncated/corrupt files exit 1 with a message naming the file,
# NaN/inf/negative/huge numbers are refused, outputs in a missing directory
# exit 1 and leave nothing behind.  Never a crash (exit >= 128) or a hang.
set -u
T=${TRAV:-./bin/trav}
# whether this build has the simulator (trav --version: "features: bullet ...")
SIM=0
case " $($T --version | sed -n 's/^features://p') " in *" bullet "*) SIM=1 ;; esac
D=$(mktemp -d)
trap 'rm -rf "$D"' EXIT
nfail=0
fail() { echo "FAIL: $*"; nfail=$((nfail + 1)); }

# expect RC MSG_SUBSTRING -- command...: exit code RC (and, unless MSG is '',
# stderr containing MSG); 60 s limit against hangs.
expect() {
    local want=$1 msg=$2
    shift 3
    local out rc
    out=$(timeout 60 "$@" 2>&1 >/dev/null); rc=$?
    if [ "$rc" -ne "$want" ]; then
        fail "exit $rc (want $want): $* :: $(echo "$out" | head -2)"
    elif [ -n "$msg" ] && ! grep -qF -- "$msg" <<<"$out"; then
        fail "message lacks '$msg': $* :: $(echo "$out" | head -2)"
    fi
}
# nothing under the final name or a temporary next to it
nothing_at() { ls "$1"* >/dev/null 2>&1 && fail "left behind: $(ls "$1"*)"; return 0; }

# ---- inputs built with trav itself and shell tools ----
$T terrain synthetic hill --size 12 --cell 0.2 -o "$D/hill.tif" >/dev/null 2>&1 || fail "make hill"
$T terrain synthetic flat --size 24 --cell 0.2 -o "$D/flat.tif" >/dev/null 2>&1 || fail "make flat"
$T dataset selftest-write "$D/d.trd" 3000 --chunk 500 >/dev/null 2>&1 || fail "make dataset"
sz=$(stat -c %s "$D/hill.tif")
head -c $((sz / 2)) "$D/hill.tif" >"$D/trunc.tif"
head -c 100 "$D/hill.tif" >"$D/t100.tif"
: >"$D/empty.tif"
python3 - "$D" <<'EOF'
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
head -c $((vsz / 3)) $V >"$D/vtrunc.ini"
sed 's/^radius_m = 0.675/radius_m = 0*675/' $V >"$D/vflip.ini"
head -c 3000 /dev/urandom >"$D/vrandom.ini"
printf 'x,y\n6,6\n18,6\n' >"$D/p.csv"
printf 'x,y\n6,6\n1r,6\n18,6\n' >"$D/pbad.csv"
printf 'x,y\n6,6\nnan,6\n' >"$D/pnan.csv"
printf 'x,y\n6,6\n18,6,junk\n' >"$D/pjunk.csv"
printf '{"type":"LineString","coordinates":[[6,6],[nan,6]]}' >"$D/pnan.geojson"
printf '{"type":"LineString","coordinates":[[6,6],[1e999,6]]}' >"$D/pinf.geojson"
printf '{"type":"LineString","coordinates":[[6,6],[18,6' >"$D/ptrunc.geojson"
printf '{"type":"LineString","coordinates":[[6,6],[18,"6"]]}' >"$D/pstr.geojson"

# ---- every subcommand: unknown flag -> 2 ----
for s in "terrain procedural" "terrain synthetic flat" "terrain resample $D/hill.tif" \
    "terrain info $D/hill.tif" "render map $D/hill.tif" "render hillshade $D/hill.tif" \
    "render panel $D/hill.tif" "render 3d $D/hill.tif" "sim collect" "sim truth" "sim drive" \
    "dataset info $D/d.trd" "dataset export $D/d.trd" "dataset meta $D/d.trd" \
    "dataset selftest-write $D/x.trd 5" "plan"; do
    # shellcheck disable=SC2086
    expect 2 "bogus" -- $T $s --bogus-flag
done
for c in terrain render sim dataset; do expect 2 "" -- $T $c no-such-subcommand; done
expect 2 "" -- $T no-such-command

# ---- missing required options -> 2 ----
expect 2 "--seed" -- $T terrain procedural -o "$D/x.tif"
expect 2 "-o" -- $T terrain procedural --seed 1
expect 2 "KIND" -- $T terrain synthetic -o "$D/x.tif"
expect 2 "--cell" -- $T terrain resample "$D/hill.tif" -o "$D/x.tif"
expect 2 "" -- $T terrain info
expect 2 "-o" -- $T render map "$D/hill.tif"
expect 2 "input" -- $T render hillshade -o "$D/x.png"
expect 2 "-o" -- $T render 3d "$D/hill.tif"
expect 2 "--terrain" -- $T sim collect -o "$D/x.trd"
expect 2 "-o" -- $T sim collect -t "$D/flat.tif"
expect 2 "-o" -- $T sim truth -t "$D/flat.tif"
expect 2 "--path" -- $T sim drive -t "$D/flat.tif"
expect 2 "" -- $T dataset info
expect 2 "" -- $T dataset export "$D/d.trd"
expect 2 "--maps" -- $T plan --from 1,1 --to 5,5 -o "$D/x.geojson"
expect 2 "--from" -- $T plan --maps "$D/maps.vrt" -o "$D/x.geojson"
expect 2 "-o" -- $T plan --maps "$D/maps.vrt" --from 1,1 --to 5,5

# ---- missing input files -> 1, message names the file ----
M=$D/missing-file
expect 1 "$M.tif" -- $T terrain info "$M.tif"
expect 1 "$M.tif" -- $T terrain resample "$M.tif" --cell 1 -o "$D/x.tif"
expect 1 "$M.tif" -- $T render map "$M.tif" -o "$D/x.png"
expect 1 "$M.tif" -- $T render hillshade "$M.tif" -o "$D/x.png"
expect 1 "$M.tif" -- $T render panel "$M.tif" -o "$D/x.png"
expect 1 "$M.tif" -- $T render 3d "$M.tif" -o "$D/x.png"
expect 1 "$M.csv" -- $T render map "$D/hill.tif" --path "$M.csv" -o "$D/x.png"
expect 1 "$M.tif" -- $T sim collect -t "$M.tif" -d 1 -o "$D/x.trd"
expect 1 "$M.ini" -- $T sim truth -t "$D/flat.tif" -V "$M.ini" -o "$D/x.tif"
expect 1 "$M.csv" -- $T sim drive -t "$D/flat.tif" -p "$M.csv"
expect 1 "$M.trd" -- $T dataset info "$M.trd"
expect 1 "$M.trd" -- $T dataset export "$M.trd" -o "$D/x.csv"
expect 1 "$M.trd" -- $T dataset meta "$M.trd"
expect 1 "$M.tif" -- $T plan --maps "$M.tif" --from 1,1 --to 5,5 -o "$D/x.geojson"
expect 1 "directory" -- $T terrain info "$D"
expect 1 "directory" -- $T dataset info "$D"
expect 1 "directory" -- $T sim drive -t "$D/flat.tif" -p "$D/p.csv" -V "$D"
nothing_at "$D/x."

# ---- truncated and corrupt GeoTIFFs / rasters ----
for f in trunc.tif t100.tif empty.tif flip.tif; do
    expect 1 "$D/$f" -- $T terrain info "$D/$f"
    expect 1 "$D/$f" -- $T render hillshade "$D/$f" -o "$D/x.png"
    expect 1 "$D/$f" -- $T sim drive -t "$D/$f" -p "$D/p.csv"
done
expect 1 "NaN" -- $T terrain resample "$D/nan.asc" --cell 1 -o "$D/x.tif"
expect 1 "nodata" -- $T terrain resample "$D/nodata.asc" --cell 1 -o "$D/x.tif"
expect 0 "" -- $T terrain info "$D/nodata.asc"     # shown with its holes counted
expect 1 "beyond" -- $T terrain info "$D/huge.asc"
nothing_at "$D/x."

# ---- truncated and bit-flipped datasets ----
dsz=$(stat -c %s "$D/d.trd")
head -c $((dsz - 1000)) "$D/d.trd" >"$D/dtrunc.trd"
head -c 20 "$D/d.trd" >"$D/dshort.trd"
expect 0 "truncated" -- $T dataset info "$D/dtrunc.trd"
expect 1 "truncated" -- $T dataset info --strict "$D/dtrunc.trd"
expect 1 "truncated header" -- $T dataset info "$D/dshort.trd"
expect 0 "CRC" -- $T dataset info "$D/dflip.trd"
expect 1 "CRC" -- $T dataset export --strict "$D/dflip.trd" -o "$D/x.csv"
nothing_at "$D/x.csv"
expect 1 "header" -- $T dataset info "$D/dhead.trd"
expect 1 "not a dataset" -- $T dataset info "$D/hill.tif"
n=$($T dataset export "$D/dflip.trd" -o - 2>/dev/null | wc -l)
test "$n" -eq 2501 || fail "damaged export: $n lines (want 2500 records + header)"

# ---- vehicle descriptions ----
expect 1 "0*675" -- $T sim truth -t "$D/flat.tif" -V "$D/vflip.ini" -o "$D/x.tif"
expect 1 "vrandom.ini" -- $T sim truth -t "$D/flat.tif" -V "$D/vrandom.ini" -o "$D/x.tif"
# a file cut after a complete line is still a valid description (missing keys
# take their defaults); cut inside a value it must fail or parse cleanly
timeout 60 $T sim drive -t "$D/flat.tif" -p "$D/p.csv" -V "$D/vtrunc.ini" -q -T 1 -o "$D/x.csv" 2>/dev/null
rc=$?; test $rc -le 1 || fail "truncated vehicle: exit $rc"
rm -f "$D/x.csv"
# an empty description is no vehicle (not the built-in forwarder), in every command that takes one
expect 1 "no vehicle keys" -- $T sim truth -t "$D/flat.tif" -V /dev/null -o "$D/x.tif"
expect 1 "no vehicle keys" -- $T plan --maps "$D/maps.vrt" --from 6,6 --to 12,12 -V /dev/null -o "$D/x.geojson"

# ---- paths for sim drive and render map / 3d ----
for p in pbad.csv pnan.csv pjunk.csv pnan.geojson pinf.geojson ptrunc.geojson pstr.geojson; do
    expect 1 "" -- $T sim drive -t "$D/flat.tif" -p "$D/$p" -q -o "$D/x.csv"
    expect 1 "$D/$p" -- $T render map "$D/hill.tif" --path "$D/$p" -o "$D/x.png"
    expect 1 "$D/$p" -- $T render 3d "$D/hill.tif" --width 64 --height 64 --path "$D/$p" -o "$D/x.png"
done
expect 1 "pbad.csv:3" -- $T render map "$D/hill.tif" --path "$D/pbad.csv" -o "$D/x.png"
expect 0 "" -- $T render map "$D/hill.tif" --path "$D/p.csv" -o "$D/ok.png"
# a UTF-8 byte-order mark, and RFC 7946's structure: a LineString inside a Feature's properties (or
# any foreign member) is not the path (issue 24 #5)
printf '\xef\xbb\xbfx,y\n6,6\n18,6\n' >"$D/pbom.csv"
expect 0 "" -- $T render map "$D/hill.tif" --path "$D/pbom.csv" -o "$D/ok.png"
if [ "$SIM" = 1 ]; then
    printf '\xef\xbb\xbf{"type":"Feature","properties":{"alt":{"type":"LineString","coordinates":[[3,3],[4,4]]}},"geometry":{"type":"LineString","coordinates":[[6,6],[18,6]]}}\n' >"$D/pnest.geojson"
    expect 0 "" -- $T sim drive -t "$D/flat.tif" -p "$D/pnest.geojson" -q -T 1 -o "$D/nest.csv"
    x0=$(awk -F, 'NR == 2 { print int($2 + 0.5) }' "$D/nest.csv")
    [ "$x0" = 6 ] || fail "the nested LineString won: the drive starts at x $x0, not 6"
    rm -f "$D/nest.csv"
fi
nothing_at "$D/x."

# ---- NaN, inf, negative, huge and junk numbers -> 2 ----
for v in nan inf -inf 1e999 -5 0 1e300 12abc ""; do
    expect 2 "" -- $T terrain procedural --seed 1 --size "$v" -o "$D/x.tif"
    expect 2 "" -- $T terrain synthetic hill --width "$v" -o "$D/x.tif"
    expect 2 "" -- $T terrain resample "$D/hill.tif" --cell "$v" -o "$D/x.tif"
    expect 2 "" -- $T render map "$D/hill.tif" --scale "$v" -o "$D/x.png"
    expect 2 "" -- $T render hillshade "$D/hill.tif" --altitude "$v" -o "$D/x.png"
    expect 2 "" -- $T render 3d "$D/hill.tif" --z-scale "$v" -o "$D/x.png"
    expect 2 "" -- $T sim collect -t "$D/flat.tif" -d "$v" -o "$D/x.trd"
    expect 2 "" -- $T sim truth -t "$D/flat.tif" --spacing "$v" -o "$D/x.tif"
    [ "$v" = 0 ] || expect 2 "" -- $T sim drive -t "$D/flat.tif" -p "$D/p.csv" --speed "$v" # 0 = braked hold
    expect 2 "" -- $T dataset info "$D/d.trd" --bins "$v"
    expect 2 "" -- $T plan --maps "$D/maps.vrt" --from 1,1 --to 5,5 --clip "$v" -o "$D/x.geojson"
done
for v in nan,1 1,inf 1e999,2 1 ',' 1,2,3; do
    expect 2 "" -- $T plan --maps "$D/maps.vrt" --from "$v" --to 5,5 -o "$D/x.geojson"
    expect 2 "" -- $T terrain synthetic hill --center "$v" -o "$D/x.tif"
done
expect 2 "" -- $T terrain procedural --seed -1 -o "$D/x.tif"
expect 2 "" -- $T terrain procedural --seed 99999999999999999999999 -o "$D/x.tif"
expect 2 "" -- $T terrain procedural --seed 1 --threads 100000 -o "$D/x.tif"
expect 2 "" -- $T terrain procedural --seed 1 --size 1e9 -o "$D/x.tif"
expect 2 "" -- $T sim collect -t "$D/flat.tif" -n 0 -o "$D/x.trd"
expect 2 "" -- $T sim collect -t "$D/flat.tif" --seed 1x -o "$D/x.trd"
expect 2 "" -- $T dataset selftest-write "$D/x.trd" 5 --chunk 0
expect 2 "" -- $T plan --maps "$D/maps.vrt" --from 1,1 --to 5,5 --cost weighted \
    --w-time 0 --w-energy 0 --w-wear 0 -o "$D/x.geojson"
expect 2 "" -- $T plan --maps "$D/maps.vrt" --from 1,1 --to 5,5 --turn-radius 1e9 -o "$D/x.geojson"
[ "$SIM" = 1 ] && expect 2 "2 x 2" -- $T sim truth -t "$D/flat.tif" --spacing 16 -q -o "$D/x.tif"  # needs the simulator
nothing_at "$D/x."
# a seed is decimal (010 is ten, not octal eight)
a=$($T terrain procedural --seed 010 --size 4 --cell 0.5 -o "$D/s1.tif" 2>/dev/null)
b=$($T terrain procedural --seed 10 --size 4 --cell 0.5 -o "$D/s2.tif" 2>/dev/null)
test "${a#*:}" = "${b#*:}" || fail "--seed 010 is not seed 10: $a / $b"

# ---- plan: band descriptions with NaN or absurd headings, one-point paths ----
expect 1 "maps_nan.vrt" -- $T plan --maps "$D/maps_nan.vrt" --from 1,1 --to 5,5 -o "$D/x.geojson"
expect 1 "maps_huge.vrt" -- $T plan --maps "$D/maps_huge.vrt" --from 1,1 --to 5,5 -o "$D/x.geojson"
expect 1 "outside" -- $T plan --maps "$D/maps.vrt" --from 1,1 --to 500,5 -o "$D/x.geojson"
nothing_at "$D/x."
out=$($T plan --maps "$D/maps.vrt" --from 2,2 --to 2,2 --compare -o "$D/one.geojson" 2>/dev/null)
grep -qi nan <<<"$out" && fail "plan --compare on a one-point path prints NaN: $out"

# ---- outputs in a missing directory -> 1, nothing left behind ----
N=$D/no/such/dir
expect 1 "$N/x.tif" -- $T terrain procedural --seed 1 --size 4 --cell 0.5 -o "$N/x.tif"
expect 1 "$N/x.tif" -- $T terrain synthetic flat --size 4 --cell 0.5 -o "$N/x.tif"
expect 1 "$N/x.tif" -- $T terrain resample "$D/hill.tif" --cell 1 -o "$N/x.tif"
expect 1 "$N/x.png" -- $T render map "$D/hill.tif" -o "$N/x.png"
expect 1 "$N/x.png" -- $T render hillshade "$D/hill.tif" -o "$N/x.png"
# the output is checked with the options, before the inputs are read, so a
# build without OSMesa names the missing directory too
expect 1 "$N/x.png" -- $T render 3d "$D/hill.tif" --width 64 --height 64 -o "$N/x.png"
expect 1 "$N/x.trd" -- $T sim collect -t "$D/flat.tif" -d 1 -o "$N/x.trd"
expect 1 "$N/x.csv" -- $T sim drive -t "$D/flat.tif" -p "$D/p.csv" -o "$N/x.csv"
expect 1 "$N/x.csv" -- $T dataset export "$D/d.trd" -o "$N/x.csv"
expect 1 "$N/x.trd" -- $T dataset selftest-write "$N/x.trd" 5
expect 1 "$N/x.geojson" -- $T plan --maps "$D/maps.vrt" --from 1,1 --to 5,5 -o "$N/x.geojson"
test -e "$D/no" && fail "a missing output directory was created"
# a failed run leaves neither the output nor a temporary beside it
$T terrain synthetic flat --size 5 --cell 0.1 -o "$D/small.tif" >/dev/null 2>&1
expect 1 "small" -- $T sim collect -t "$D/small.tif" -d 1 -q -o "$D/x.trd"
nothing_at "$D/x.trd"
ls "$D" | grep -q '\.tmp\.' && fail "temporary files left: $(ls "$D" | grep '\.tmp\.')"

# ---- trav sweep: command line and DEMs (see also test_sweep_cli, test_raster_cli) ----
W=tests/data/cnn/golden.trvw
expect 2 "bogus" -- $T sweep --bogus-flag
expect 2 "bogus" -- $T sweep merge --bogus-flag
expect 1 "not a partial map" -- $T sweep merge -q -o "$D/x.tif" "$D/hill.tif"
for v in 1,,2 ,1 1, "" nan 1,nan -1 1,1; do
    expect 2 "" -- $T sweep --terrain "$D/flat.tif" --weights $W --speed "$v" -q -o "$D/x.tif"
done
for v in 0,,90 0,360 nan 1e999; do
    expect 2 "" -- $T sweep --terrain "$D/flat.tif" --weights $W --heading-deg "$v" -q -o "$D/x.tif"
done
for v in 1,2,3 1,2,3,4,5 2,1,3,4 1,2,4,3 1,,2,3 nan,1,2,3; do
    expect 2 "" -- $T sweep --terrain "$D/flat.tif" --weights $W --region "$v" -q -o "$D/x.tif"
    expect 2 "" -- $T sweep --terrain "$D/flat.tif" --weights $W --region-edges "$v" -q -o "$D/x.tif"
done
expect 2 "--nodata" -- $T sweep --terrain "$D/flat.tif" --weights $W --nodata 0 -q -o "$D/x.tif"
expect 1 "NaN" -- $T sweep --terrain "$D/nan.asc" --weights $W -q -o "$D/x.tif"
expect 1 "--nodata mask" -- $T sweep --terrain "$D/nodata.asc" --weights $W -q -o "$D/x.tif"
expect 1 "plausible range" -- $T sweep --terrain "$D/huge.asc" --weights $W -q -o "$D/x.tif"
expect 1 "plausible range" -- $T sim truth -t "$D/huge.asc" --spacing 4 -q -o "$D/x.tif"
expect 1 "$D/trunc.tif" -- $T sweep --terrain "$D/trunc.tif" --weights $W -q -o "$D/x.tif"
expect 1 "cannot find the network weights 'nosuch'" -- $T sweep --terrain "$D/flat.tif" --weights nosuch -q -o "$D/x.tif"
expect 1 "cannot find the vehicle description 'nosuch'" -- $T sim truth -t "$D/flat.tif" -V nosuch -q -o "$D/x.tif"
expect 1 "cannot find the vehicle description 'nosuch'" -- $T plan --maps "$D/maps.vrt" --from 6,6 --to 12,12 -V nosuch -o "$D/x.geojson"
expect 0 "" -- $T sweep --terrain "$D/flat.tif" --weights $W --spacing 4 --headings 2 -q -o "$D/okq.tif"
nothing_at "$D/x."

if [ "$nfail" -ne 0 ]; then
    echo "test_badinput_cli: $nfail failure(s)"
    exit 1
fi
echo "test_badinput_cli: ok"
