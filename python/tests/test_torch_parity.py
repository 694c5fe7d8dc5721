"""PyTorch model vs the C forward pass: export a fresh model, load it in C,
compare.  Skipped when PyTorch is not installed (run it with .venv-train:
  TRAV_LIBRARY=build/libtrav.so .venv-train/bin/python -m pytest python/tests/test_torch_parity.py)."""

import os

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from libtrav import model as M  # noqa: E402
from libtrav import weights as W  # noqa: E402

from test_weights import c_forward, lib  # noqa: E402,F401  (fixture)


@pytest.mark.parametrize("arch,fc,head_fc", [(W.ARCH, 256, 256), (W.ARCH_DENSE, 128, 64)])
def test_fresh_model_matches_c(lib, tmp_path, rng, arch, fc, head_fc):  # noqa: F811
    torch.manual_seed(7)
    net = M.TravNet(speed_mean=1.2, speed_std=0.7, speed_min=0.1, speed_max=2.5, arch=arch,
                    fc=fc, head_fc=head_fc).eval()
    with torch.no_grad():  # larger weights than the default init: less trivial outputs
        for p in net.parameters():
            p.mul_(2.0)
    path = str(tmp_path / "fresh.trvw")
    M.export(net, path, {"train.dataset": "none", "train.git_commit": "test"})
    P = (0.5 * rng.standard_normal((97, 64, 32))).astype(np.float32)
    V = rng.uniform(0.0, 3.0, 97).astype(np.float32)
    with torch.no_grad():
        ref = net(torch.from_numpy(P), torch.from_numpy(V)).numpy()
    with open(path, "rb") as f:
        data = f.read()
    st, out, msg = c_forward(lib, data, P, V)
    assert st == 0, msg
    assert np.max(np.abs(out - ref)) < 1e-5
    # The file reloads into an identical torch model.
    net2 = M.load(path)
    with torch.no_grad():
        ref2 = net2(torch.from_numpy(P), torch.from_numpy(V)).numpy()
    if arch == W.ARCH:
        assert np.array_equal(ref, ref2)
    else:  # the exported conv1 is zero-sum in float64, the model projects it again
        assert np.max(np.abs(ref - ref2)) < 1e-5
    meta, _ = W.read_weights(path)
    assert meta["speed.mean_mps"] == pytest.approx(1.2) and meta["train.git_commit"] == "test"
    assert W.widths(meta) == (fc, head_fc) and net2.widths == (fc, head_fc)


def test_dropout_only_in_training():
    torch.manual_seed(0)
    net = M.TravNet()
    x = torch.randn(8, 64, 32)
    v = torch.full((8,), 1.3)
    net.eval()
    with torch.no_grad():
        assert torch.equal(net(x, v), net(x, v))
    net.train()
    with torch.no_grad():
        assert not torch.equal(net(x, v), net(x, v))
