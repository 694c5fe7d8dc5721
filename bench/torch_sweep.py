"""PyTorch peer of bench/bench_sweep.c: the same 100 x 100 points x 8 headings
(80,000 patches, 50 x 50 m region of a 62 x 62 m terrain at 0.1 m), patches
sampled with the library (libtrav.sample_patches), then the network in
PyTorch: eager, channels_last, torch.compile; then the C sweep in the same
run, and the ratio.  Lines: name n threads ns_per_op items_per_s.

    TRAV_LIBRARY=build/libtrav.so PYTHONPATH=python .venv-train/bin/python bench/torch_sweep.py
        [--threads 2] [--batch 2048] [--no-compile] [--weights W]
"""
import argparse
import os
import re
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(REPO, "python"))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    ap.add_argument("--batch", type=int, default=2048)
    ap.add_argument("--no-compile", action="store_true")
    ap.add_argument("--weights", default=os.path.join(REPO, "tests/data/cnn/golden.trvw"))
    a = ap.parse_args()
    try:
        import torch
    except ImportError:
        print("# torch_sweep: PyTorch not installed (scripts/train.sh --setup-only); skipped")
        return 0
    import libtrav
    from libtrav import model as M
    torch.set_num_threads(a.threads)
    size, cell = 62.0, 0.1
    n = int(round(size / cell)) + 1
    j, i = np.mgrid[0:n, 0:n]
    x, y = i * cell, size - j * cell
    z = (1.5 * np.sin(0.21 * x) * np.cos(0.17 * y) + 0.3 * np.sin(1.3 * x + 0.7 * y) + 0.05 * x)
    hm = libtrav.HeightMap(z.astype(np.float32), cell=cell, x0=0.0, y0=size)
    xs = 6.25 + 0.5 * np.arange(100)
    ys = 55.75 - 0.5 * np.arange(100)
    poses = np.array([(px, py, h * np.pi / 4) for h in range(8) for py in ys for px in xs])
    N = len(poses)
    net = M.load(a.weights).eval()
    V = torch.full((N,), 1.3)

    t0 = time.perf_counter()
    P, valid = libtrav.sample_patches(hm, poses, threads=a.threads)
    t_sample = time.perf_counter() - t0
    assert np.all(valid)
    P = torch.from_numpy(np.ascontiguousarray(P, np.float32))
    print(f"torch_sample_80000 {N} {a.threads} {t_sample / N * 1e9:.1f} {N / t_sample:.0f}")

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
    best_name = min(results, key=results.get)
    exe = os.path.join(REPO, "build", "bench", "bench_sweep")
    if os.path.exists(exe):
        r = subprocess.run([exe, a.weights, str(a.threads)], capture_output=True, text=True,
                           cwd=REPO)
        sys.stdout.write(r.stdout)
        m = re.search(r"^sweep_100x100x8 (\d+) \d+ ([\d.]+)", r.stdout, re.M)
        if m:
            c_s = float(m.group(2)) * int(m.group(1)) * 1e-9
            print(f"# C sweep {c_s:.3f} s vs best PyTorch ({best_name}) {results[best_name]:.3f} s:"
                  f" {results[best_name] / c_s:.2f}x faster (patch sampling included in both)")
        m = re.search(r"^sweep_100x100x8_snap (\d+) \d+ ([\d.]+)", r.stdout, re.M)
        if m:
            c_s = float(m.group(2)) * int(m.group(1)) * 1e-9
            print(f"# C sweep --snap {c_s:.3f} s vs best PyTorch ({best_name}): "
                  f"{results[best_name] / c_s:.2f}x faster")
    return 0


if __name__ == "__main__":
    sys.exit(main())
