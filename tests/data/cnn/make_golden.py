"""Regenerate the golden vectors of tests/test_cnn.c (run from the repo root):

    .venv-train/bin/python tests/data/cnn/make_golden.py      # PyTorch outputs
    .venv/bin/python tests/data/cnn/make_golden.py --numpy    # numpy reference
    .venv-train/bin/python tests/data/cnn/make_golden.py --dense  # trav-cnn-2 files
    .venv-train/bin/python tests/data/cnn/make_golden.py --narrow # narrow trav-cnn-2

Writes, next to this script:
  golden.trvw          a fixed small-random model (seed 4, 2x PyTorch's init
                       scale so that activations vary), trained on nothing
  golden_patches.bin   N x 64 x 32 float32 LE patches (smooth random terrain
                       shapes, a flat one, a steep ramp, a spike field)
  golden_speeds.bin    N float32 LE speeds (m/s), two outside the trained range
  golden_out.bin       N x 3 float32 LE outputs L, E, A of the reference
  golden.txt           N and which reference produced golden_out.bin
With --dense, the same for the dense architecture trav-cnn-2 (same patches and
speeds): golden_dense.trvw, golden_dense_out.bin, golden_dense.txt.
With --narrow, a trav-cnn-2 file of other widths (fc 40, heads 24: multiples
of 8 that are not multiples of 16 or 32, so no kernel may assume those):
golden_narrow.trvw, golden_narrow_out.bin, golden_narrow.txt.
"""
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "..", "python"))
from libtrav import weights as W  # noqa: E402

N = 21


def patches(rng):
    r, c = np.mgrid[0:64, 0:32].astype(np.float64)
    out = []
    for k in range(N):
        if k == 0:
            z = np.zeros((64, 32))
        elif k == 1:
            z = 0.3 * (31.5 - r) * 0.15625  # 30 % uphill ramp
        elif k == 2:
            z = np.where(rng.random((64, 32)) < 0.05, 0.8, 0.0)
        else:
            z = 0.05 * rng.standard_normal((64, 32))
            for _ in range(3):
                kr, kc = rng.uniform(0.05, 0.6, 2)
                z += rng.uniform(0.1, 1.0) * np.sin(kr * r + kc * c + rng.uniform(0, 6.3))
        z = z - 0.25 * (z[31, 15] + z[31, 16] + z[32, 15] + z[32, 16])
        out.append(z)
    return np.asarray(out, np.float32)


def main():
    use_numpy = "--numpy" in sys.argv
    narrow = "--narrow" in sys.argv
    dense = "--dense" in sys.argv or narrow
    arch = W.ARCH_DENSE if dense else W.ARCH
    stem = "golden_narrow" if narrow else "golden_dense" if dense else "golden"
    widths = (40, 24) if narrow else (256, 256)
    rng = np.random.default_rng(20240917)
    t = W.random_tensors(seed=4, scale=2.0, arch=arch, fc=widths[0], head_fc=widths[1])
    meta = {"arch": arch, "arch.fc": widths[0], "arch.head_fc": widths[1],
            **W.default_speed_meta(0.07, 2.69),
            "train.dataset": "none (golden test model: random weights)",
            "train.git_commit": "none", "train.date": "2024-01-01T00:00:00Z",
            "train.val_loss": 0.5, "train.val_mae": [0.4, 0.5, 0.6]}
    P = patches(rng)
    V = np.linspace(0.0, 3.0, N).astype(np.float32)  # 0.0 and 3.0 outside [0.07, 2.69]
    path = os.path.join(HERE, stem + ".trvw")
    W.write_weights(path, t, meta)
    meta, t = W.read_weights(path)
    ref = W.forward(t, meta, P, V)
    if use_numpy:
        out, src = ref, "numpy reference forward pass (libtrav.weights.forward)"
    else:
        import torch
        from libtrav import model
        torch.use_deterministic_algorithms(True)
        net = model.load(path).double()  # float64: the exact function, rounded once
        with torch.no_grad():
            out = net(torch.from_numpy(P.astype(np.float64)),
                      torch.from_numpy(V.astype(np.float64))).numpy().astype(np.float32)
        src = f"PyTorch {torch.__version__} (float64 evaluation, rounded to float32)"
        print("max |torch - numpy| =", float(np.max(np.abs(out - ref))))
    if dense:  # the shared inputs must be the ones on disk
        assert np.array_equal(P, np.fromfile(os.path.join(HERE, "golden_patches.bin"),
                                             "<f4").reshape(P.shape))
    else:
        P.tofile(os.path.join(HERE, "golden_patches.bin"))
        V.tofile(os.path.join(HERE, "golden_speeds.bin"))
    out.astype("<f4").tofile(os.path.join(HERE, stem + "_out.bin"))
    with open(os.path.join(HERE, stem + ".txt"), "w") as f:
        f.write(f"n={N}\nsource={src}\n")
    print(src, "; outputs range", float(out.min()), float(out.max()))


if __name__ == "__main__":
    main()
