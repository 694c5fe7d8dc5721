#!/usr/bin/env bash
# Run every benchmark in build/bench/ (and the Python ones that need no extra
# installs).  Output lines: name n threads ns_per_op items_per_s [notes].
set -uo pipefail
cd "$(dirname "$0")/.."
echo "# machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(date -u +%F)"
status=0
for b in build/bench/bench_*; do
    [ -x "$b" ] || continue
    echo "## $(basename "$b")"
    "$b" || status=1
done
for b in bench/*.sh; do
    case "$b" in bench/run_all.sh) continue ;; esac
    [ -f "$b" ] || continue
    echo "## $(basename "$b")"
    bash "$b" || status=1
done
# The PyTorch peer of the sweep benchmark (issue: >= 2x faster than the best
# PyTorch configuration in the same run; and ONNX Runtime), when the training venv exists.
if [ -x .venv-train/bin/python ] && .venv-train/bin/python -c "import torch" 2>/dev/null; then
    echo "## torch_sweep.py"
    # Its ONNX Runtime peer needs onnx and onnxruntime (python/requirements-bench.txt):
    # installed here, quietly; without them the script skips that peer and says so.
    # (Nothing is fetched when they are there already.)
    if ! .venv-train/bin/python -m pip install -q --disable-pip-version-check \
        -r python/requirements-bench.txt >/dev/null 2>&1; then
        echo "# note: could not install python/requirements-bench.txt into .venv-train (offline?);" \
            "without onnx and onnxruntime torch_sweep.py skips its onnxruntime peer"
    fi
    # Twice: the paper's network (trav-cnn-1, per patch), and the fastest sweep
    # (weights/trav-fast.trvw, shared convolutions: issue 13's targets) --
    # unless TORCH_BENCH_ARGS says what to run.
    if [ -n "${TORCH_BENCH_ARGS:-}" ]; then
        runs=("$TORCH_BENCH_ARGS")
    else
        runs=("")
        [ -f weights/trav-fast.trvw ] && runs+=("--weights weights/trav-fast.trvw")
    fi
    for args in "${runs[@]}"; do
        echo "# torch_sweep.py ${args:-(golden trav-cnn-1 test model)}"
        # shellcheck disable=SC2086
        TRAV_LIBRARY="$PWD/build/libtrav.so" PYTHONPATH=python .venv-train/bin/python \
            bench/torch_sweep.py $args || status=1
    done
else
    echo "## torch_sweep.py skipped (no .venv-train with PyTorch; scripts/train.sh --setup-only makes it)"
fi
exit $status
