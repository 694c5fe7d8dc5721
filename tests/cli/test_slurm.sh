#!/usr/bin/env bash
# The Slurm recipe (scripts/slurm/, docs/cluster.md) on a real Slurm: a
# one-machine cluster (scripts/slurm/local-cluster.sh: munged, slurmctld and
# slurmd started by this test in a temporary directory, no systemd, no
# cgroups; stopped at the end) sweeps the real 300 m DEM
# tests/data/real/hawaii_w_area300.tif, given as a GDAL VRT mosaic of 16
# GeoTIFF tiles (made with libgdal: python/tests/gdal_ctypes.py), in 4 parts through sbatch (a job array and a dependent merge
# writing a COG), and the merged map must be bit-identical to a one-process
# sweep of the original GeoTIFF.  Then one part fails for real, the merge is
# cancelled, `trav-slurm resubmit` resubmits that part alone, and the merged
# map is identical again.  Skips (exit 77, "skip: ...") where Slurm cannot start:
# not root, slurm-wlm or munge not installed, a daemon that does not come up.
set -uo pipefail
cd "$(dirname "$0")/../.."
. tests/cli/lib.sh   # TA, the trav's absolute path, is the one the jobs run
DEM=$(pwd)/tests/data/real/hawaii_w_area300.tif
SL=$(pwd)/scripts/slurm
CL=$tmp/cluster
cleanup() { "$SL/local-cluster.sh" stop "$CL" >/dev/null 2>&1; rm -rf "$tmp"; }
trap cleanup EXIT
same() { if cmp -s "$2" "$3"; then ok "$1"; else bad "$1 ($(cmp -l "$2" "$3" 2>/dev/null | wc -l) bytes differ)"; fi; }
t_start=$(date +%s)

[ -x "$TA" ] || die "$TA not built"
chmod 755 "$tmp" # munged wants every directory above its socket open to all
out=$("$SL/local-cluster.sh" start "$CL" 2>"$tmp/cl.err")
rc=$?
if [ "$rc" != 0 ]; then
    if [ "$rc" = 3 ]; then
        sed -n '2,$p' "$tmp/cl.err" | head -20
        skip_suite "$(grep -m1 'cannot start' "$tmp/cl.err")"
    fi
    echo "FAIL local-cluster.sh start (exit $rc)"; cat "$tmp/cl.err"; exit 1
fi
export SLURM_CONF=$out
ok "one-machine Slurm up ($(sinfo -h -N -o '%N %c CPUs %T'), $(($(date +%s) - t_start)) s)"

# wait_job JOBID...: until none is pending or running (90 s at most)
wait_jobs() {
    local n left
    for ((n = 0; n < 450; n++)); do
        left=$(squeue -h -j "$(IFS=,; echo "$*")" -o %i 2>/dev/null | wc -l)
        [ "$left" = 0 ] && return 0
        sleep 0.2
    done
    echo "     jobs $* still queued after 90 s:"; squeue | sed 's/^/     /'
    return 1
}
job_state() { scontrol -o show job "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | head -1 | cut -d= -f2; }

# The terrain as national DEMs come: a VRT mosaic of GeoTIFF tiles (4 x 4 of
# 300 x 300 cells), read window by window through the halo by every part.
# (gdal_translate / gdalbuildvrt through libgdal's C API: python/tests/gdal_ctypes.py)
GT=(python3 python/tests/gdal_ctypes.py)
mkdir -p "$tmp/tiles"
tiles=()
for ((r = 0; r < 4; r++)); do for ((c = 0; c < 4; c++)); do
    "${GT[@]}" translate "$DEM" "$tmp/tiles/t_${r}_${c}.tif" -srcwin $((c * 300)) $((r * 300)) 300 300 \
        -co TILED=YES -co BLOCKXSIZE=128 -co BLOCKYSIZE=128 -co COMPRESS=DEFLATE || bad "tile $r $c"
    tiles+=("$tmp/tiles/t_${r}_${c}.tif")
done; done
"${GT[@]}" buildvrt "$tmp/mosaic.vrt" "${tiles[@]}" || bad "buildvrt"
VRT=$tmp/mosaic.vrt
n=$(grep -c '<SourceFilename' "$VRT")
[ "$n" = 16 ] && ok "VRT mosaic of $n GeoTIFF tiles" || bad "VRT mosaic has $n sources, want 16"
h1=$("$TA" terrain info "$DEM" | grep -i crc); h2=$("$TA" terrain info "$VRT" | grep -i crc)
[ -n "$h1" ] && [ "$h1" = "$h2" ] && ok "mosaic holds the DEM's heights ($h1)" || bad "mosaic heights: '$h1' vs '$h2'"

S=(--weights weights/trav-default.trvw --spacing 2 --headings 2 --speed 1.3)
S[1]=$(pwd)/${S[1]}
# The reference: one process, the whole terrain in memory (no tiles).
"$TA" sweep --terrain "$DEM" "${S[@]}" --threads 2 --quiet --dump-raw "$tmp/ref.raw" -o "$tmp/ref.tif" \
    2>"$tmp/ref.err" && ok "one-process sweep" || { bad "one-process sweep"; cat "$tmp/ref.err"; }

RUN=$tmp/run
"$SL/trav-slurm" submit -d "$RUN" -n 4 -o "$tmp/maps.tif" --cog --trav "$TA" \
    --sbatch "--cpus-per-task=1 --mem=400M --time=10" --merge-sbatch "--mem=400M --time=10" \
    --merge-arg --dump-raw --merge-arg "$tmp/maps.raw" \
    -- --terrain "$VRT" "${S[@]}" --tile-size 32 >"$tmp/sub.out" 2>"$tmp/sub.err" ||
    { bad "trav-slurm submit"; cat "$tmp/sub.err"; }
read -r _ pj plist <"$tmp/sub.out"
mj=$(awk '$1 == "merge" { print $2 }' "$tmp/sub.out")
[ "$plist" = "0-3" ] && ok "submitted an array of parts 0-3 (job $pj) and the merge (job $mj)" ||
    bad "submit printed: $(cat "$tmp/sub.out")"
scontrol -o show job "$mj" | grep -o 'Dependency=[^ ]*' | has "afterok:${pj}_\*" &&
    ok "merge depends on the whole array (afterok)" || bad "merge dependency: $(scontrol -o show job "$mj" | grep -o 'Dependency=[^ ]*')"
wait_jobs "$pj" "$mj" || bad "jobs did not finish"
[ "$(job_state "$mj")" = COMPLETED ] && ok "merge job completed" ||
    { bad "merge job state $(job_state "$mj")"; cat "$RUN"/logs/*.log | tail -20; }
for i in 0 1 2 3; do
    has "part $i/4 on" "$RUN/logs/part_$i.log" || bad "log of part $i"
done
same "Slurm: 4 parts on the VRT, merged == one-process sweep (raw floats)" "$tmp/ref.raw" "$tmp/maps.raw"
"$TA" sweep --info "$tmp/maps.tif" >"$tmp/info" 2>&1
has -i "cloud-optimized\|COG" "$tmp/info" && has -i "overview" "$tmp/info" &&
    ok "merged map is a COG with overviews" || { bad "merged map layout"; head -30 "$tmp/info"; }
"${GT[@]}" translate "$tmp/ref.tif" "$tmp/ref.px" -of ENVI -co INTERLEAVE=BSQ &&
    "${GT[@]}" translate "$tmp/maps.tif" "$tmp/maps.px" -of ENVI -co INTERLEAVE=BSQ
same "merged COG pixels == one-process GeoTIFF pixels (decoded by GDAL)" "$tmp/ref.px" "$tmp/maps.px"
"$SL/trav-slurm" status -d "$RUN" >"$tmp/st" && has "4 of 4 parts done" "$tmp/st" &&
    ok "status: 4 of 4 parts" || bad "status: $(cat "$tmp/st")"

# A part that fails for real: part 2's file name is taken by a directory, so its
# rename fails; afterok is never satisfied and the merge is cancelled.  The
# resubmission sends part 2 alone (the others are done) and a new merge.
rm -f "$RUN/parts/part_2.tif" "$tmp/maps.tif" "$tmp/maps.raw"
mkdir "$RUN/parts/part_2.tif"   # not a part file: resubmit counts it missing, trav cannot rename onto it
"$SL/trav-slurm" resubmit -d "$RUN" >"$tmp/re1.out" 2>&1
read -r _ pj plist <"$tmp/re1.out"
mj=$(awk '$1 == "merge" { print $2 }' "$tmp/re1.out")
[ "$plist" = 2 ] && ok "resubmit: part 2 alone" || bad "resubmit printed: $(cat "$tmp/re1.out")"
wait_jobs "$pj" "$mj" || bad "jobs did not finish"
[ "$(job_state "$pj")" = FAILED ] && ok "part 2 failed ($(grep -m1 -o 'error.*' "$RUN/logs/part_2.log" | cut -c1-80))" ||
    bad "part 2 state $(job_state "$pj")"
st=$(job_state "$mj")
case $st in CANCELLED|"") ok "merge not run (${st:-gone}: dependency never satisfied)" ;; *) bad "merge state $st" ;; esac
[ -e "$tmp/maps.tif" ] && bad "a merged map appeared with a failed part"
"$SL/trav-slurm" status -d "$RUN" | has "missing: 2" && ok "status: part 2 missing" || bad "status after the failure"
rmdir "$RUN/parts/part_2.tif"
: >"$RUN/logs/part_0.log"
"$SL/trav-slurm" resubmit -d "$RUN" >"$tmp/re2.out" 2>&1
read -r _ pj plist <"$tmp/re2.out"
mj=$(awk '$1 == "merge" { print $2 }' "$tmp/re2.out")
[ "$plist" = 2 ] && ok "resubmit: only the failed part 2" || bad "resubmit printed: $(cat "$tmp/re2.out")"
wait_jobs "$pj" "$mj" || bad "jobs did not finish"
[ -s "$RUN/logs/part_0.log" ] && bad "part 0 ran again"
same "after the resubmission: merged == one-process sweep" "$tmp/ref.raw" "$tmp/maps.raw"

# --all: every task runs, the finished parts verify and skip (--resume).
"$SL/trav-slurm" resubmit -d "$RUN" --all >"$tmp/re3.out" 2>&1
read -r _ pj plist <"$tmp/re3.out"
mj=$(awk '$1 == "merge" { print $2 }' "$tmp/re3.out")
wait_jobs "$pj" "$mj" || bad "jobs did not finish"
n=$(cat "$RUN"/logs/part_*.log | grep -c "already holds part .* of this sweep")
[ "$plist" = 0-3 ] && [ "$n" = 4 ] && ok "resubmit --all: 4 parts verified and skipped" ||
    bad "resubmit --all: array '$plist', $n parts skipped"
same "after --all: merged == one-process sweep" "$tmp/ref.raw" "$tmp/maps.raw"

"$SL/local-cluster.sh" stop "$CL"
[ -f "$CL/run/slurmd.pid" ] && bad "daemons not stopped"
echo "test_slurm: $(($(date +%s) - t_start)) s"
if ((fail)); then echo "test_slurm: failed"; exit 1; fi
echo "test_slurm: all ok"
