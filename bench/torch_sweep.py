"""PyTorch and ONNX Runtime peers of bench/bench_sweep.c: the same 100 x 100
points x 8 headings (80,000 patches, 50 x 50 m region of a 62 x 62 m terrain
at 0.1 m), patches sampled with the library (libtrav.sample_patches), then
the network (python/libtrav/model.py TravNet, from --weights) in PyTorch:
eager, channels_last, torch.compile; and in ONNX Runtime (the same network
exported with torch.onnx.export, inputs patches (N, 64, 32) and speeds (N,)
float32 with a dynamic batch, run by the CPUExecutionProvider with
intra_op_num_threads = --threads and all graph optimisations); then the C
sweep in the same run, and the ratio.  Every peer runs the same batch loop
(--batch patches a call) and keeps the best of two passes, plus the sampling
time.  Lines: name n threads ns_per_op items_per_s, then "# best peer".  The
ONNX Runtime outputs are checked against the eager peer and the C forward
pass (libtrav.Network.predict on the same patches): max abs diff printed,
the script fails if it is >= 1e-4.

onnx and onnxruntime come from python/requirements-bench.txt, which
bench/run_all.sh (make bench) installs into .venv-train; without them the
ONNX Runtime peer is skipped with a "# onnxruntime peer skipped" line.

The C sweep: for a trav-cnn-1 model (the default, tests/data/cnn/golden.trvw)
build/bench/bench_sweep (next to $TRAV_LIBRARY) with the same weights, whose
sweep_100x100x8 (default sampling) and _snap lines are compared; for a
trav-cnn-2 model its dense_100x100x8_snap line (the weights as bench_sweep's
third argument).  bench_sweep runs in its own process: PyTorch's idle OpenMP
threads would slow a C sweep down by a third to a half, so it runs first.  With --n below 80,000,
libtrav.sweep in this process on the same points:
sampling="snap", trunk="auto" (the shared convolutions) for trav-cnn-2,
the default sampling="auto" for trav-cnn-1; the line names the mode.

--n N (tiny runs): k x k points x 8 headings with k = round(sqrt(N / 8))
(at most 100), the top-left corner of the same region.

    TRAV_LIBRARY=build/libtrav.so PYTHONPATH=python .venv-train/bin/python bench/torch_sweep.py
        [--threads 2] [--batch 2048] [--no-compile] [--no-onnx] [--weights W] [--n 80000]
"""
import argparse
import io
import math
import os
import re
import subprocess
import sys
import time
import warnings

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(REPO, "python"))

N_REF = 80000  # 100 x 100 points x 8 headings: bench_sweep's sweep_100x100x8
ONNX_TOL = 1e-4


def onnx_session(net, threads, batch):
    """(run(p, v) -> (n, 3) tensor, description) for `net` exported to ONNX and
    loaded in ONNX Runtime, or (None, reason) when onnx or onnxruntime is missing
    or the export fails."""
    import torch
    try:
        import onnx  # noqa: F401 (torch.onnx.export needs it)
        import onnxruntime as ort
    except ImportError as e:
        return None, f"{e.name or 'onnx/onnxruntime'} not importable: pip install -r " \
            "python/requirements-bench.txt"
    buf = io.BytesIO()
    args = (torch.zeros(min(batch, 8), 64, 32), torch.full((min(batch, 8),), 1.3))
    kw = dict(input_names=["patches", "speeds"], output_names=["out"], opset_version=17,
              dynamic_axes={"patches": {0: "n"}, "speeds": {0: "n"}, "out": {0: "n"}},
              do_constant_folding=True)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:  # the TorchScript exporter (no onnxscript needed); torch < 2.5 has no dynamo=
                torch.onnx.export(net, args, buf, dynamo=False, **kw)
            except TypeError:
                torch.onnx.export(net, args, buf, **kw)
    except Exception as e:  # noqa: BLE001 (report, go on)
        return None, f"torch.onnx.export failed: {type(e).__name__}: {str(e)[:200]}"
    so = ort.SessionOptions()
    so.intra_op_num_threads = threads
    so.inter_op_num_threads = 1
    so.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    so.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
    try:
        sess = ort.InferenceSession(buf.getvalue(), so, providers=["CPUExecutionProvider"])
    except Exception as e:  # noqa: BLE001
        return None, f"onnxruntime could not load the model: {type(e).__name__}: {str(e)[:200]}"

    def run(p, v):
        return torch.from_numpy(sess.run(["out"], {"patches": p.numpy(), "speeds": v.numpy()})[0])

    return run, f"onnxruntime {ort.__version__}, onnx {onnx.__version__}, CPUExecutionProvider"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    ap.add_argument("--batch", type=int, default=2048)
    ap.add_argument("--no-compile", action="store_true")
    ap.add_argument("--no-onnx", action="store_true", help="leave out the ONNX Runtime peer")
    ap.add_argument("--weights", default=os.path.join(REPO, "tests/data/cnn/golden.trvw"))
    ap.add_argument("--n", type=int, default=N_REF,
                    help="poses: k x k points x 8 headings, k = round(sqrt(n / 8)) <= 100 "
                    "(default 80000, the reference sweep; small values for tiny runs)")
    a = ap.parse_args()
    # The C sweep of the reference case first, in its own process, before any
    # PyTorch or ONNX Runtime thread pool exists: their idle threads slow a C
    # sweep down by a third to a half (measured).
    from libtrav import weights as W0
    arch0 = W0.read_weights(a.weights)[0].get("arch")
    lib = os.environ.get("TRAV_LIBRARY")
    build = os.path.dirname(os.path.abspath(lib)) if lib else os.path.join(REPO, "build")
    exe = os.path.join(build, "bench", "bench_sweep")
    c_out = None
    k0 = max(1, min(100, int(round(math.sqrt(a.n / 8)))))
    if 8 * k0 * k0 == N_REF and os.path.exists(exe):
        cmd = ([exe, os.path.join(REPO, "tests", "data", "cnn", "golden.trvw"), str(a.threads),
                a.weights] if arch0 == W0.ARCH_DENSE else [exe, a.weights, str(a.threads)])
        c_out = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO).stdout
    try:
        import torch
    except ImportError:
        print("# torch_sweep: PyTorch not installed (scripts/train.sh --setup-only); skipped")
        return 0
    import libtrav
    from libtrav import model as M
    from libtrav import weights as W
    torch.set_num_threads(a.threads)
    size, cell = 62.0, 0.1
    n = int(round(size / cell)) + 1
    j, i = np.mgrid[0:n, 0:n]
    x, y = i * cell, size - j * cell
    z = (1.5 * np.sin(0.21 * x) * np.cos(0.17 * y) + 0.3 * np.sin(1.3 * x + 0.7 * y) + 0.05 * x)
    hm = libtrav.HeightMap(z.astype(np.float32), cell=cell, x0=0.0, y0=size)
    k = max(1, min(100, int(round(math.sqrt(a.n / 8)))))
    xs = 6.25 + 0.5 * np.arange(k)
    ys = 55.75 - 0.5 * np.arange(k)
    poses = np.array([(px, py, h * np.pi / 4) for h in range(8) for py in ys for px in xs])
    N = len(poses)
    net = M.load(a.weights).eval()
    dense = net.arch == W.ARCH_DENSE
    V = torch.full((N,), 1.3)

    t0 = time.perf_counter()
    P, valid = libtrav.sample_patches(hm, poses, threads=a.threads)
    t_sample = time.perf_counter() - t0
    assert np.all(valid)
    P = torch.from_numpy(np.ascontiguousarray(P, np.float32))
    print(f"torch_sample_{N} {N} {a.threads} {t_sample / N * 1e9:.1f} {N / t_sample:.0f}")
    outs = {}

    def run(f, name, reps=2):
        best = 1e30
        out = torch.empty(N, 3)
        for _ in range(reps):
            t0 = time.perf_counter()
            with torch.inference_mode():
                for s in range(0, N, a.batch):
                    out[s:s + a.batch] = f(P[s:s + a.batch], V[s:s + a.batch])
            best = min(best, time.perf_counter() - t0)
        tot = best + t_sample
        print(f"torch_sweep_{name} {N} {a.threads} {tot / N * 1e9:.1f} {N / tot:.0f}")
        outs[name] = out
        return tot

    results = {"eager": run(net, "eager")}
    net_cl = net.to(memory_format=torch.channels_last)
    results["channels_last"] = run(
        lambda p, v: net_cl(p.reshape(-1, 1, 64, 32).contiguous(memory_format=torch.channels_last), v),
        "channels_last")
    if not a.no_compile:
        try:
            cnet = torch.compile(net)
            with torch.inference_mode():
                cnet(P[:a.batch], V[:a.batch])  # compile outside the timing
            results["compile"] = run(cnet, "compile")
        except Exception as e:  # noqa: BLE001 (any backend failure: report, go on)
            print(f"# torch.compile failed: {type(e).__name__}: {str(e)[:200]}")
    status = 0
    if a.no_onnx:
        print("# onnxruntime peer skipped (--no-onnx)")
    else:
        f, what = onnx_session(net.to(memory_format=torch.contiguous_format), a.threads, a.batch)
        if f is None:
            print(f"# onnxruntime peer skipped ({what})")
        else:
            f(P[:a.batch], V[:a.batch])  # session warm-up outside the timing
            results["onnxruntime"] = run(f, "onnxruntime")
            o = outs["onnxruntime"].numpy()
            with libtrav.Network(a.weights) as cnet_c:
                ref_c = cnet_c.predict(P.numpy(), V.numpy(), threads=a.threads)
            d_eager = float(np.max(np.abs(o - outs["eager"].numpy())))
            d_c = float(np.max(np.abs(o - ref_c)))
            ok = d_eager < ONNX_TOL and d_c < ONNX_TOL
            print(f"# onnxruntime ({what}): max abs diff {d_eager:.2e} vs eager, {d_c:.2e} vs "
                  f"the C forward pass over {N} patches: {'ok' if ok else 'FAILED'} "
                  f"(< {ONNX_TOL:g})")
            if not ok:
                status = 1
    best_name = min(results, key=results.get)
    print(f"# best peer: {best_name} {results[best_name]:.3f} s for {N} poses "
          f"(patch sampling included)")

    if dense and c_out is not None:
        sys.stdout.write(c_out)
        m = re.search(r"^dense_100x100x8_snap (\d+) \d+ ([\d.]+)", c_out, re.M)
        if m:
            c_s = float(m.group(2)) * int(m.group(1)) * 1e-9
            print(f"# C sweep (trav-cnn-2, --snap, shared convolutions; bench_sweep) {c_s:.3f} s "
                  f"vs best peer ({best_name}) {results[best_name]:.3f} s: "
                  f"{results[best_name] / c_s:.2f}x faster (patch sampling included in both)")
    elif not dense and c_out is not None:
        sys.stdout.write(c_out)
        m = re.search(r"^sweep_100x100x8 (\d+) \d+ ([\d.]+)", c_out, re.M)
        if m:
            c_s = float(m.group(2)) * int(m.group(1)) * 1e-9
            print(f"# C sweep {c_s:.3f} s vs best peer ({best_name}) {results[best_name]:.3f} s:"
                  f" {results[best_name] / c_s:.2f}x faster (patch sampling included in both)")
        m = re.search(r"^sweep_100x100x8_snap (\d+) \d+ ([\d.]+)", c_out, re.M)
        if m:
            c_s = float(m.group(2)) * int(m.group(1)) * 1e-9
            print(f"# C sweep --snap {c_s:.3f} s vs best peer ({best_name}): "
                  f"{results[best_name] / c_s:.2f}x faster")
    else:
        # libtrav.sweep on the same k x k points (pixel centres 6.25 + 0.5 i, 55.75 - 0.5 j)
        sampling, trunk = ("snap", "auto") if dense else ("auto", "auto")
        region = (6.0, 6.0 + 0.5 * k, 56.0 - 0.5 * k, 56.0)
        best, st = 1e30, None
        with libtrav.Network(a.weights) as cn:
            for _ in range(2):
                t0 = time.perf_counter()
                r = libtrav.sweep(hm, cn, speeds=1.3, headings=8, spacing=0.5, region=region,
                                  threads=a.threads, sampling=sampling, trunk=trunk)
                best = min(best, time.perf_counter() - t0)
                st = r.stats
        cx, cy = r.coords()
        assert r.shape == (k, k) and st["n_poses"] == N and np.allclose(cx, xs) \
            and np.allclose(cy, ys), (r.shape, st, cx[:2], cy[:2])
        name = f"c_{'dense' if dense else 'sweep'}_{k}x{k}x8_{sampling}"
        print(f"{name} {N} {a.threads} {best / N * 1e9:.1f} {N / best:.0f}")
        print(f"# C sweep ({net.arch}: libtrav.sweep sampling={sampling!r} trunk={trunk!r}; "
              f"{st['n_grid']} of {N} poses through the rotated grid, {st['n_dense']} with shared "
              f"convolutions) {best:.3f} s vs best peer ({best_name}) "
              f"{results[best_name]:.3f} s: {results[best_name] / best:.2f}x faster "
              f"(patch sampling included in both)")
    return status


if __name__ == "__main__":
    sys.exit(main())
