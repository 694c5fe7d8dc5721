#!/usr/bin/env bash
# Train the traversability network and export it to weights/ (`make train`).
#
#   scripts/train.sh [--setup-only] [-- TRAIN_ARGS...]
#
# Creates .venv-train (PyTorch, numpy, tqdm from python/requirements-train.txt)
# when it is missing or older than the requirements, then runs
#   python -m libtrav.train $TRAIN_ARGS
# With no arguments it runs the shipped model's recipe on $DATA/procedural
# (DATA=data; made by scripts/gen_data.sh when missing): weights/trav-default.trvw,
# its ensemble members .m2/.m3.trvw and their calibration, and the evaluation
# (training, validation and, on $DATA/real, generalization error) into
# weights/trav-default.report.json.  About 1.5 hours on 2 cores.
# Environment: PYTHON (interpreter used to create the venv, default python3),
# DATA, OUTW (the main weights' path), TRAV_TRAIN_ARGS (appended to each run).
set -euo pipefail
cd "$(dirname "$0")/.."

SETUP_ONLY=0
ARGS=()
while (($#)); do
    case "$1" in
        --setup-only) SETUP_ONLY=1; shift ;;
        -h|--help) sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        --) shift; ARGS+=("$@"); break ;;
        *) ARGS+=("$1"); shift ;;
    esac
done

REQ=python/requirements-train.txt
VENV=.venv-train
STAMP=$VENV/.libtrav-stamp
if [ ! -x $VENV/bin/python ] || [ ! -f "$STAMP" ] || [ "$REQ" -nt "$STAMP" ]; then
    PYTHON=${PYTHON:-python3}
    echo "train: preparing $VENV ($($PYTHON --version 2>&1)); PyTorch is a large download" >&2
    [ -x $VENV/bin/python ] || $PYTHON -m venv $VENV
    $VENV/bin/python -m pip install -q --disable-pip-version-check -r "$REQ" >&2
    touch "$STAMP"
fi
((SETUP_ONLY)) && { echo "train: $VENV ready" >&2; exit 0; }

if [ ! -e build/libtrav.so ]; then
    echo "train: build/libtrav.so missing; run 'make lib' first" >&2
    exit 1
fi

if ((${#ARGS[@]} == 0)); then
    # The default run (make train) is the shipped model's recipe (weights/README.md):
    # the datasets of scripts/gen_data.sh in $DATA (made first when missing),
    # seeds 1-30 training and 31-40 validation, the main network (5 epochs, the
    # rate dropped after 3), two ensemble members (seeds 2 and 3, 3 epochs, dropped
    # after 2), the ensemble's calibration, and the evaluation written next to
    # the weights.  Every run resumes (--resume): rerun after an interruption.
    DATA=${DATA:-data}
    shopt -s nullglob
    sets=("$DATA"/procedural/proc_*.trd)
    if ((${#sets[@]} == 0)); then
        echo "train: no datasets under $DATA/procedural: generating them (scripts/gen_data.sh)" >&2
        ./scripts/gen_data.sh "$DATA"
        sets=("$DATA"/procedural/proc_*.trd)
    fi
    tr=() va=()
    for f in "${sets[@]}"; do
        n=$(basename "$f" .trd); n=$((10#${n##*_}))
        if ((n <= 30)); then tr+=("$f"); else va+=("$f"); fi
    done
    if ((${#tr[@]} == 0 || ${#va[@]} == 0)); then
        echo "train: need training (seeds 1-30) and validation (31-40) sets under $DATA/procedural" >&2
        exit 1
    fi
    OUTW=${OUTW:-weights/trav-default.trvw}
    base=${OUTW%.trvw}
    common=(--data "${tr[@]}" --val-data "${va[@]}" --epoch-records 6000 --max-records 0
            --val-max-records 6000 --select balanced --mirror --threads 2 --resume)
    export PYTHONPATH=python${PYTHONPATH:+:$PYTHONPATH}
    # shellcheck disable=SC2206
    $VENV/bin/python -m libtrav.train "${common[@]}" --out "$OUTW" --workdir "runs/train-$(basename "$base")" \
        --epochs 5 --lr-drop 3 --seed 1 ${TRAV_TRAIN_ARGS:-}
    members=()
    for seed in 2 3; do
        # shellcheck disable=SC2206
        $VENV/bin/python -m libtrav.train "${common[@]}" --out "$base.m$seed.trvw" \
            --workdir "runs/train-$(basename "$base")-m$seed" --epochs 3 --lr-drop 2 --seed "$seed" \
            ${TRAV_TRAIN_ARGS:-}
        members+=("$base.m$seed.trvw")
    done
    $VENV/bin/python -m libtrav.ensemble --weights "$OUTW" --members "${members[@]}" --data "${va[@]}"
    real=("$DATA"/real/*.trd)
    exec $VENV/bin/python -m libtrav.evaluate --weights "$OUTW" --split-from-weights "${sets[@]}" \
        ${real[0]:+--group "generalization=$DATA/real/*.trd"} --json "$base.report.json"
fi
PYTHONPATH=python${PYTHONPATH:+:$PYTHONPATH} exec $VENV/bin/python -m libtrav.train "${ARGS[@]}"
