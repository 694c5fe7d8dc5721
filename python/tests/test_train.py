"""End-to-end training on a tiny synthetic dataset (proxy labels): loss goes
down, the log and checkpoints are written, resuming reproduces a straight
run bit for bit, and the export runs in C exactly like in PyTorch.
Skipped when PyTorch is not installed."""

import csv
import os

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from libtrav import train as T  # noqa: E402
from libtrav import weights as W  # noqa: E402

from test_weights import c_forward, lib  # noqa: E402,F401


@pytest.fixture(scope="module")
def proxy(tmp_path_factory):
    d = tmp_path_factory.mktemp("proxy")
    return T.make_proxy(str(d), n_terrains=3, records=400, size_m=24.0, cell_m=0.2, seed=3)


def run(proxy, out, workdir, epochs, resume=False):
    args = ["--data", *proxy, "--out", str(out), "--workdir", str(workdir), "--epochs",
            str(epochs), "--batch", "64", "--threads", "1", "--seed", "5", "--quiet", "--mirror"]
    if resume:
        args.append("--resume")
    assert T.main(args) == 0


def test_train_resume_export(proxy, tmp_path, lib):  # noqa: F811
    out = tmp_path / "a.trvw"
    run(proxy, out, tmp_path / "a", 3)
    with open(tmp_path / "a" / "log.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 3
    assert float(rows[-1]["train_loss"]) < float(rows[0]["train_loss"])
    assert {"val_L", "val_E", "val_A", "train_L"} <= set(rows[0])
    meta, tensors = W.read_weights(str(out))
    assert meta["train.n_train"] == 800 and meta["train.n_val"] == 400  # split by terrain
    assert len(meta["train.val_mae"]) == 3 and meta["train.best_epoch"] >= 1
    assert 0.07 <= meta["speed.min_mps"] < meta["speed.max_mps"] <= 2.69
    # Interrupted after 2 epochs, resumed to 3: the same model as a straight run.
    out_b = tmp_path / "b.trvw"
    run(proxy, out_b, tmp_path / "b", 2)
    run(proxy, out_b, tmp_path / "b", 3, resume=True)
    _, tb = W.read_weights(str(out_b))
    for k in tensors:
        assert np.array_equal(tensors[k], tb[k]), k
    # The export runs in C as in PyTorch.
    from libtrav import model as M
    net = M.load(str(out))
    P = (0.3 * np.random.default_rng(0).standard_normal((40, 64, 32))).astype(np.float32)
    V = np.linspace(0.1, 2.6, 40).astype(np.float32)
    with torch.no_grad():
        ref = net(torch.from_numpy(P), torch.from_numpy(V)).numpy()
    st, outc, msg = c_forward(lib, out.read_bytes(), P, V)
    assert st == 0, msg
    assert np.max(np.abs(outc - ref)) < 1e-5


def test_bad_arguments(proxy, tmp_path):
    with pytest.raises(SystemExit):
        T.main(["--data", *proxy, "--epochs", "0", "--out", str(tmp_path / "x.trvw")])
    with pytest.raises(SystemExit):
        T.main(["--data", str(tmp_path / "missing.trd"), "--out", str(tmp_path / "x.trvw")])
