"""How far a convolution trunk shared between sweep points (issue 13's
"dense trunk") would be from the network, on a real terrain.

trav-cnn-1 sees each patch as heights minus the height at its own pose, and
zero-pads every conv layer at the patch border; a trunk evaluated once over
the rotated grid cannot do either per point.  For N random poses this
evaluates the shipped network exactly (per-patch, as the library does) and
the two dense approximations, emulated per point on an 80 x 48 patch
(8 cells more on every side, so the border cells see real neighbours):

  padding   heights minus the pose's own height, real neighbours instead of
            the zero padding, the 8 x 4 central pooled cells (only the padding
            differs from the network)
  shared    heights minus one reference per 16 m tile (its centre's height),
            real neighbours: what a trunk shared by the points of a tile sees

and prints max / mean / 99th percentile |diff| of the clamped L, E, A.

  PYTHONPATH=python TRAV_LIBRARY=build/libtrav.so .venv-train/bin/python bench/dense_trunk_error.py
"""
import os
import sys

import numpy as np
import torch

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(REPO, "python"))
import libtrav  # noqa: E402
from libtrav import model as M  # noqa: E402

DS = 10.0 / 64


def main():
    dem = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
        REPO, "..", "shared", "terrains", "real", "hawaii_w_area300.json")
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 4000
    hm = libtrav.HeightMap.from_sidecar(dem)
    x0, x1, y0, y1 = hm.extent
    net = M.load(os.path.join(REPO, "weights", "trav-default.trvw")).eval()
    rng = np.random.default_rng(13)
    m = 12.0
    px = rng.uniform(x0 + m, x1 - m, n)
    py = rng.uniform(y0 + m, y1 - m, n)
    hd = rng.integers(0, 8, n) * np.pi / 4
    poses = np.stack([px, py, hd], 1)
    P, ok = libtrav.sample_patches(hm, poses)
    assert ok.all()
    zc = np.asarray(hm.height(px, py), dtype=np.float64)
    # 80 x 48 patch: four 64 x 32 patches at poses shifted by 8 cells, stitched.
    f = np.stack([np.cos(hd), np.sin(hd)], 1)
    l = np.stack([-np.sin(hd), np.cos(hd)], 1)
    big = np.empty((n, 80, 48))
    for sa, ra in ((8, 0), (-8, 16)):      # forward shift (cells) -> first row in big
        for sb, cb in ((8, 0), (-8, 16)):  # left shift -> first col
            q = poses.copy()
            q[:, :2] += (sa * DS) * f + (sb * DS) * l
            Q, okq = libtrav.sample_patches(hm, q)
            assert okq.all()
            zq = np.asarray(hm.height(q[:, 0], q[:, 1]), dtype=np.float64)
            big[:, ra:ra + 64, cb:cb + 32] = Q.reshape(n, 64, 32) + zq[:, None, None]
    # the tile reference: height at the centre of the point's 16 m tile
    tx = x0 + (np.floor((px - x0) / 16) + 0.5) * 16
    ty = y0 + (np.floor((py - y0) / 16) + 0.5) * 16
    zt = np.asarray(hm.height(np.clip(tx, x0, x1), np.clip(ty, y0, y1)), dtype=np.float64)

    def heads(feat, v):
        with torch.inference_mode():
            f = torch.relu(net.fc(feat.flatten(1)))
            vn = (torch.full((f.shape[0], 1), v) - net.speed_mean) / net.speed_std
            h = torch.cat([f, vn], 1)
            return torch.cat([net.L(h), net.E(h), net.A(h)], 1).clamp(0, 1).numpy()

    def dense(x):
        with torch.inference_mode():
            x = torch.from_numpy(x.astype(np.float32)).reshape(-1, 1, 80, 48)
            for c in (net.conv1, net.conv2, net.conv3):
                x = net.pool(torch.relu(c(x)))
            return x[:, :, 1:9, 1:5]  # the 8 x 4 cells of the 64 x 32 window

    with torch.inference_mode():
        exact = net(torch.from_numpy(P.reshape(n, 64, 32)), torch.full((n,), 1.3)).clamp(0, 1).numpy()
    # sanity: the stitched patch's centre is the sampled patch
    assert np.abs(big[:, 8:72, 8:40] - zc[:, None, None] - P.reshape(n, 64, 32)).max() < 1e-3
    res = {
        "padding": heads(dense(big - zc[:, None, None]), 1.3),
        "shared": heads(dense(big - zt[:, None, None]), 1.3),
    }
    print(f"# {os.path.basename(dem)}: {n} random poses (8 headings), shipped weights, 1.3 m/s")
    for k, o in res.items():
        d = np.abs(o - exact)
        print(f"dense_trunk_{k}: " + ", ".join(
            f"{'LEA'[j]} max {d[:, j].max():.3f} mean {d[:, j].mean():.4f} p99 {np.percentile(d[:, j], 99):.3f}"
            for j in range(3)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
