#!/usr/bin/env bash
# Train the traversability network and export it to weights/ (`make train`).
#
#   scripts/train.sh [--setup-only] [-- TRAIN_ARGS...]
#
# Creates .venv-train (PyTorch, numpy, tqdm from python/requirements-train.txt)
# when it is missing or older than the requirements, then runs
#   python -m libtrav.train $TRAIN_ARGS
# With no arguments it runs the training recipe on $DATA/procedural
# (DATA=data; made by scripts/gen_data.sh when missing): weights/trav-default.trvw,
# its ensemble members .m2/.m3.trvw and their calibration, and the evaluation
# (training, validation and, on $DATA/real, generalization error) into
# weights/trav-default.report.json, and the main run's learning curve as a
# markdown table into weights/trav-default.curve.md (python -m libtrav.curve).
# Training runs until the validation loss stops falling (early stopping), at
# most MAX_TIME seconds for the main network (6 h) and MEMBER_MAX_TIME for each
# member (3 h).
# Environment: PYTHON (interpreter used to create the venv, default python3),
# DATA, OUTW (the main weights' path), TRAIN_THREADS (1), MAX_TIME,
# MEMBER_MAX_TIME, TRAV_TRAIN_ARGS (appended to each run).
set -euo pipefail
cd "$(dirname "$0")/.."

SETUP_ONLY=0
ARGS=()
while (($#)); do
    case "$1" in
        --setup-only) SETUP_ONLY=1; shift ;;
        -h|--help) sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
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
    # The default run (make train): the datasets of scripts/gen_data.sh in $DATA
    # (made first when missing), seeds 1-30 training and 31-40 validation, the
    # main network and two ensemble members (seeds 2 and 3), each trained in
    # full passes until the validation loss stops falling, the ensemble's
    # calibration, and the evaluation written next to the weights.  (The shipped
    # weights were made by the earlier recipe of 5 short epochs, recorded in
    # them: weights/README.md.)  Every run resumes (--resume): rerun after an
    # interruption.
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
    # Every epoch is a full pass over the training records; training stops when
    # the L-balanced validation loss has not fallen for 3 epochs, after one drop
    # of the rate (x 0.1) at the first such plateau, or at the time limit
    # (docs/model.md, *Early stopping*).  TRAIN_THREADS=1 (default): on a 2-core
    # machine shared with other work, 2 threads wait on each other at every
    # parallel region and run 3-7x slower (docs/model.md, *Throughput*); on an
    # idle machine TRAIN_THREADS=2 may be faster.
    common=(--data "${tr[@]}" --val-data "${va[@]}" --max-records 0
            --val-max-records 20000 --select balanced --mirror --threads "${TRAIN_THREADS:-1}"
            --patience 3 --plateau-drops 1 --lr-drop-factor 0.1 --epochs 60 --resume)
    export PYTHONPATH=python${PYTHONPATH:+:$PYTHONPATH}
    # shellcheck disable=SC2206
    $VENV/bin/python -m libtrav.train "${common[@]}" --out "$OUTW" --workdir "runs/train-$(basename "$base")" \
        --max-time "${MAX_TIME:-21600}" --seed 1 ${TRAV_TRAIN_ARGS:-}
    $VENV/bin/python -m libtrav.curve "runs/train-$(basename "$base")" > "$base.curve.md"
    members=()
    for seed in 2 3; do
        # shellcheck disable=SC2206
        $VENV/bin/python -m libtrav.train "${common[@]}" --out "$base.m$seed.trvw" \
            --workdir "runs/train-$(basename "$base")-m$seed" --max-time "${MEMBER_MAX_TIME:-10800}" \
            --seed "$seed" ${TRAV_TRAIN_ARGS:-}
        members+=("$base.m$seed.trvw")
    done
    $VENV/bin/python -m libtrav.ensemble --weights "$OUTW" --members "${members[@]}" --data "${va[@]}"
    real=("$DATA"/real/*.trd)
    exec $VENV/bin/python -m libtrav.evaluate --weights "$OUTW" --split-from-weights "${sets[@]}" \
        ${real[0]:+--group "generalization=$DATA/real/*.trd"} --json "$base.report.json"
fi
PYTHONPATH=python${PYTHONPATH:+:$PYTHONPATH} exec $VENV/bin/python -m libtrav.train "${ARGS[@]}"
