#!/usr/bin/env bash
# Train the traversability network and export it to weights/ (`make train`).
#
#   scripts/train.sh [--setup-only] [-- TRAIN_ARGS...]
#
# Creates .venv-train (PyTorch, numpy, tqdm from python/requirements-train.txt)
# when it is missing or older than the requirements, then runs
#   python -m libtrav.train $TRAIN_ARGS
# With no arguments it trains on data/procedural/*.trd (made by
# scripts/gen_data.sh when missing), exports weights/trav-default.trvw and
# evaluates it (training, validation and, on data/real/*.trd, generalization
# error) into weights/trav-default.report.json.
# Environment: PYTHON (interpreter used to create the venv, default python3),
# TRAV_TRAIN_ARGS (default training arguments when none are given).
set -euo pipefail
cd "$(dirname "$0")/.."

SETUP_ONLY=0
ARGS=()
while (($#)); do
    case "$1" in
        --setup-only) SETUP_ONLY=1; shift ;;
        -h|--help) sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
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
    # The default run (make train): the datasets of scripts/gen_data.sh (made
    # first when missing), 30/10 terrain split, then the generalization error
    # on the real laser-scanned patches, written next to the weights.
    shopt -s nullglob
    sets=(data/procedural/*.trd)
    if ((${#sets[@]} == 0)); then
        echo "train: no datasets under data/procedural: generating them (scripts/gen_data.sh)" >&2
        ./scripts/gen_data.sh data
        sets=(data/procedural/*.trd)
    fi
    OUTW=${OUTW:-weights/trav-default.trvw}
    # shellcheck disable=SC2206
    ARGS=(--data "${sets[@]}" --out "$OUTW" --epochs 10 --max-records 12000 --balance 20 --select balanced --mirror
          --seed 1 --threads 2
          --dataset-note "libtrav sim collect: ${#sets[@]} procedural terrains (scripts/gen_data.sh), subsampled to 12000 records per terrain"
          ${TRAV_TRAIN_ARGS:-})
    PYTHONPATH=python${PYTHONPATH:+:$PYTHONPATH} $VENV/bin/python -m libtrav.train "${ARGS[@]}"
    real=(data/real/*.trd)
    PYTHONPATH=python${PYTHONPATH:+:$PYTHONPATH} exec $VENV/bin/python -m libtrav.evaluate \
        --weights "$OUTW" --split-from-weights "${sets[@]}" \
        ${real[0]:+--group "generalization=data/real/*.trd"} --json "${OUTW%.trvw}.report.json"
fi
PYTHONPATH=python${PYTHONPATH:+:$PYTHONPATH} exec $VENV/bin/python -m libtrav.train "${ARGS[@]}"
