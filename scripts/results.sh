#!/usr/bin/env bash
# make results: regenerate the paper's Results on our own simulator and data
# (what exists so far; see docs/results.md):
#   Table 1  training / validation / generalization error of the shipped model (the paper's
#            Table 2 layout: scripts/table2.py updates weights/README.md and docs/results.md)
#   Fig. 9   ground truth (simulation) vs prediction on a validation terrain
#   Table 3  planned paths: paper cost vs locomotion-only (from make demo)
# Needs the datasets of scripts/gen_data.sh (data/, DATA=DIR for another) and .venv-train (scripts/train.sh --setup-only).
set -euo pipefail
cd "$(dirname "$0")/.."
WEIGHTS=${WEIGHTS:-weights/trav-default.trvw}
OUT=${OUT:-out/results}
DATA=${DATA:-data}   # the datasets of scripts/gen_data.sh (make dataset)
VAL_TERRAIN=${VAL_TERRAIN:-proc_40}
T=./bin/trav
mkdir -p "$OUT"
if [ ! -d "$DATA/procedural" ] || [ ! -x .venv-train/bin/python ]; then
    echo "results: needs $DATA/ (scripts/gen_data.sh) and .venv-train (scripts/train.sh --setup-only)" >&2
    exit 1
fi
echo "== Table 1: model performance ($WEIGHTS)"
PYTHONPATH=python .venv-train/bin/python -m libtrav.evaluate --weights "$WEIGHTS" \
    --split-from-weights "$DATA"/procedural/*.trd --group "generalization=$DATA/real/*.trd" \
    --json "$OUT/table1.json" | tee "$OUT/table1.txt"
# the paper's Table 2 layout, written into weights/README.md and docs/results.md
# (between their <!-- table2:begin/end --> markers) when WEIGHTS is the shipped model
if [ "$WEIGHTS" = weights/trav-default.trvw ]; then
    python3 scripts/table2.py "$OUT/table1.json" --update weights/README.md docs/results.md > "$OUT/table2.md"
else
    python3 scripts/table2.py "$OUT/table1.json" > "$OUT/table2.md"
fi

echo "== Ground truth vs model on $VAL_TERRAIN (heading 0, 1.3 m/s, 1 m spacing)"
tt="$DATA/terrains/$VAL_TERRAIN.tif"
[ -f "$OUT/${VAL_TERRAIN}_truth.tif" ] || \
    $T sim truth --terrain "$tt" --heading 0 --speed 1.3 --spacing 1 -q -o "$OUT/${VAL_TERRAIN}_truth.tif"
$T sweep --terrain "$tt" --weights "$WEIGHTS" --heading-deg 0 --speed 1.3 --spacing 1 --quiet \
    -o "$OUT/${VAL_TERRAIN}_pred.tif"
$T compare "$OUT/${VAL_TERRAIN}_truth.tif" "$OUT/${VAL_TERRAIN}_pred.tif" \
    --diff "$OUT/${VAL_TERRAIN}_diff.tif" | tee "$OUT/truth_vs_model.txt"
# the table of docs/results.md (between its <!-- fig9:begin/end --> markers)
fig9_table() {
    echo "| | MAE | RMSE | bias | correlation | paper (validation terrains) |"
    echo "|---|---|---|---|---|---|"
    awk '$1 ~ /^[LEA]$/ && NF == 8 {
            p = ($1 == "L") ? "0.130" : ($1 == "E") ? "0.124" : "0.120"
            printf "| %s | %.3f | %.3f | %+.3f | %.2f | %s |\n", $1, $5, $6, $7, $8, p
            n = $4
         }
         /^mean absolute error/ { m = $0 }
         END { printf "\n%s points where the patch fits; %s.\n", n, m }' "$OUT/truth_vs_model.txt"
}
for m in 1 2 3; do
    n=$(echo L E A | cut -d' ' -f$m)
    $T render map "$OUT/${VAL_TERRAIN}_truth.tif" --band $m --hillshade "$tt" --heading 0 \
        --title "$n simulated" -o "$OUT/${VAL_TERRAIN}_truth_$n.png"
    $T render map "$OUT/${VAL_TERRAIN}_pred.tif" --band $m --hillshade "$tt" --heading 0 \
        --title "$n predicted" -o "$OUT/${VAL_TERRAIN}_pred_$n.png"
done
$T render map "$OUT/${VAL_TERRAIN}_diff.tif" --band 1 --cmap diverging --min -1 --max 1 \
    --hillshade "$tt" --title "L predicted - simulated" -o "$OUT/${VAL_TERRAIN}_diff_L.png"

echo "== Table 3: paths (make demo)"
WEIGHTS="$WEIGHTS" OUT="$OUT/demo" ./scripts/demo.sh > "$OUT/demo.log"
cp "$OUT/demo/table3.txt" "$OUT/table3.txt"
cat "$OUT/table3.txt"
if [ "$WEIGHTS" = weights/trav-default.trvw ]; then
    # the figures docs/results.md and the README show
    if [ "$VAL_TERRAIN" = proc_40 ]; then
        cp "$OUT/proc_40_truth_L.png" "$OUT/proc_40_pred_L.png" docs/img/
    fi
    cp "$OUT/demo/L_east_paths.png" docs/img/demo_L_east_paths.png
    cp "$OUT/demo/cost_panel.png" docs/img/demo_cost_panel.png
    cp "$OUT/demo/render3d_L_east.png" docs/img/demo_render3d_L_east.png
    fig9_table | python3 scripts/md_block.py docs/results.md fig9
    { echo '```'; cat "$OUT/table3.txt"; echo '```'; } | python3 scripts/md_block.py docs/results.md table3
fi
echo "results in $OUT/"
