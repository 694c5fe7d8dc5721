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


def test_epoch_records(proxy, tmp_path):
    """--epoch-records K: K fresh records per terrain each epoch (every record
    loaded), recorded in the provenance; different epochs see different
    records; resume stays exact."""
    args = ["--data", *proxy, "--epochs", "2", "--batch", "64", "--threads", "1", "--seed", "5",
            "--quiet", "--epoch-records", "150"]
    assert T.main(args + ["--out", str(tmp_path / "e.trvw"), "--workdir", str(tmp_path / "e")]) == 0
    meta, te = W.read_weights(str(tmp_path / "e.trvw"))
    assert meta["train.n_train"] == 800 and meta["train.n_train_per_epoch"] == 300
    assert "epoch_records=150" in meta["train.hyper"]
    # the draw: K per terrain, without repeats within a terrain, new each epoch
    sets = [T.TerrainSet(p, None, 0) for p in proxy[:2]]
    b = T.Batches(sets, 64, epoch_records=150)
    seen = []
    for ep in range(2):
        idx = []
        rng = np.random.default_rng([5, ep])
        for P, V, Y in b.iterate(rng, 1):
            idx.append(Y[:, 0].copy())
        seen.append(np.sort(np.concatenate(idx)))
        assert len(seen[-1]) == 300
    assert not np.array_equal(seen[0], seen[1])
    # resumed = straight
    assert T.main(["--data", *proxy, "--epochs", "1", "--batch", "64", "--threads", "1", "--seed", "5",
                   "--quiet", "--epoch-records", "150", "--out", str(tmp_path / "r.trvw"),
                   "--workdir", str(tmp_path / "r")]) == 0
    assert T.main(args + ["--out", str(tmp_path / "r.trvw"), "--workdir", str(tmp_path / "r"),
                          "--resume"]) == 0
    _, tr = W.read_weights(str(tmp_path / "r.trvw"))
    for k in te:
        assert np.array_equal(te[k], tr[k]), k


def test_lr_drop_resumes_alike(proxy, tmp_path):
    """--lr-drop N: the epochs after the N-th run at lr x factor, also when
    the run is resumed across the drop, and the result equals a straight run."""
    base = ["--data", *proxy, "--batch", "64", "--threads", "1", "--seed", "5", "--quiet",
            "--lr-drop", "1", "--lr-drop-factor", "0.25"]
    assert T.main(base + ["--out", str(tmp_path / "s.trvw"), "--workdir", str(tmp_path / "s"),
                          "--epochs", "2"]) == 0
    ck = torch.load(tmp_path / "s" / "last.pt", weights_only=False)
    assert ck["opt"]["param_groups"][0]["lr"] == pytest.approx(0.25e-3)
    assert T.main(base + ["--out", str(tmp_path / "r.trvw"), "--workdir", str(tmp_path / "r"),
                          "--epochs", "1"]) == 0
    assert T.main(base + ["--out", str(tmp_path / "r.trvw"), "--workdir", str(tmp_path / "r"),
                          "--epochs", "2", "--resume"]) == 0
    _, a = W.read_weights(str(tmp_path / "s.trvw"))
    _, b = W.read_weights(str(tmp_path / "r.trvw"))
    for k in a:
        assert np.array_equal(a[k], b[k]), k
    with pytest.raises(SystemExit):
        T.main(base + ["--out", str(tmp_path / "x.trvw"), "--epochs", "1", "--lr-drop-factor", "0"])
