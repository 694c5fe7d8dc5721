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


# ---- the simulator's fingerprint (sim.fingerprint) -------------------------

def _proxy_fp(tmp_path, name, fps, n=150):
    """Proxy datasets, one per entry of fps (its sim.fingerprint, None = no key)."""
    paths = []
    for i, fp in enumerate(fps):
        d = tmp_path / f"{name}{i}"
        paths += T.make_proxy(str(d), n_terrains=1, records=n, size_m=24.0, cell_m=0.2,
                              seed=10 + i, fingerprint=fp)
    return paths


def _train_fp(paths, tmp_path, name, *extra):
    out = tmp_path / f"{name}.trvw"
    args = ["--data", *paths, "--out", str(out), "--workdir", str(tmp_path / name), "--epochs", "1",
            "--batch", "64", "--threads", "1", "--seed", "1", "--quiet", *extra]
    assert T.main(args) == 0
    return W.read_weights(str(out))[0]


def test_fingerprint_agreement_written(tmp_path):
    """Datasets of one simulator: its fingerprint goes into the weights, and
    the datasets' headers carry it (the Python writer's metadata)."""
    from libtrav.dataset import read_header
    paths = _proxy_fp(tmp_path, "a", ["9f3c2a71d0e4b8aa"] * 2)
    assert read_header(paths[0])["sim.fingerprint"] == "9f3c2a71d0e4b8aa"
    assert T.common_fingerprint(T.dataset_fingerprints(paths)) == "9f3c2a71d0e4b8aa"
    meta = _train_fp(paths, tmp_path, "agree")
    assert meta["sim.fingerprint"] == "9f3c2a71d0e4b8aa"
    # the C loader reads the file with the key
    import libtrav
    with libtrav.Network(str(tmp_path / "agree.trvw")) as net:
        assert net.info["arch"] == "trav-cnn-1"


def test_fingerprint_disagreement_refused(tmp_path, capsys):
    """Datasets of different simulators (or some without the key) are refused,
    naming the files and their fingerprints, unless --allow-mixed-fingerprints."""
    paths = _proxy_fp(tmp_path, "d", ["aaaa1111", "bbbb2222"])
    with pytest.raises(SystemExit) as e:
        T.main(["--data", *paths, "--out", str(tmp_path / "x.trvw"), "--workdir",
                str(tmp_path / "x"), "--epochs", "1", "--quiet"])
    msg = str(e.value)
    assert "aaaa1111" in msg and "bbbb2222" in msg and "--allow-mixed-fingerprints" in msg
    assert os.path.basename(paths[0]) in msg and os.path.basename(paths[1]) in msg
    assert not (tmp_path / "x.trvw").exists()
    # a dataset without the key next to one with it: refused too
    none = _proxy_fp(tmp_path, "n", [None])
    with pytest.raises(SystemExit) as e:
        T.main(["--data", paths[0], "--val-data", none[0], "--out", str(tmp_path / "y.trvw"),
                "--epochs", "1", "--quiet"])
    assert "no sim.fingerprint" in str(e.value)
    # allowed: the weights say "mixed" and list each dataset's
    meta = _train_fp(paths, tmp_path, "mixed", "--allow-mixed-fingerprints")
    assert meta["sim.fingerprint"] == "mixed"
    assert "aaaa1111" in meta["train.fingerprints"] and "bbbb2222" in meta["train.fingerprints"]


def test_fingerprint_missing_unknown(tmp_path):
    """Datasets without sim.fingerprint (older simulators): "unknown"."""
    paths = _proxy_fp(tmp_path, "m", [None, None])
    from libtrav.dataset import read_header
    assert "sim.fingerprint" not in read_header(paths[0])
    meta = _train_fp(paths, tmp_path, "missing")
    assert meta["sim.fingerprint"] == "unknown"


def test_fingerprint_resume_refused(tmp_path):
    """A checkpoint trained on one simulator's data does not resume on another's."""
    a = _proxy_fp(tmp_path, "ra", ["aaaa1111"] * 2)
    b = _proxy_fp(tmp_path, "rb", ["cccc3333"] * 2)
    _train_fp(a, tmp_path, "res")
    with pytest.raises(SystemExit) as e:
        T.main(["--data", *b, "--out", str(tmp_path / "res.trvw"), "--workdir",
                str(tmp_path / "res"), "--epochs", "2", "--quiet", "--resume"])
    assert "aaaa1111" in str(e.value) and "cccc3333" in str(e.value)


# ---- early stopping and the learning curve ---------------------------------

def test_early_stopping_curve_resume(proxy, tmp_path):
    """--patience stops when the selection loss stops falling; the curve
    (log.csv, curve.json) has training and validation, plain and L-balanced,
    per measure; a run interrupted and resumed stops at the same epoch with
    the same weights; the markdown table renders every epoch."""
    import json
    from libtrav import curve as C
    base = ["--data", *proxy, "--batch", "64", "--threads", "1", "--seed", "5", "--quiet",
            "--patience", "1", "--min-delta", "1.0", "--epochs", "6", "--fit-records", "100"]
    # min-delta 1.0: no epoch after the first counts as better -> stops after epoch 2
    # (the export is still the epoch of the lowest loss)
    assert T.main(base + ["--out", str(tmp_path / "s.trvw"), "--workdir", str(tmp_path / "s")]) == 0
    meta, ts = W.read_weights(str(tmp_path / "s.trvw"))
    assert meta["train.stop_reason"] == "patience" and meta["train.epochs_run"] == 2
    run = json.load(open(tmp_path / "s" / "curve.json"))
    best = 1 + int(np.argmin([r["sel_loss"] for r in run["rows"]]))  # export: the lowest loss
    assert meta["train.best_epoch"] == best
    assert run["stop_reason"] == "patience" and run["best_epoch"] == best
    assert "full pass" in run["epoch_definition"]
    r = run["rows"][0]
    for p in ("train", "fit", "val"):
        for k in ("loss", "L", "E", "A", "bal_loss", "bal_L", "bal_E", "bal_A"):
            assert np.isfinite(r[f"{p}_{k}"]), (p, k)
    assert r["passes"] == pytest.approx(1.0) and run["rows"][1]["passes"] == pytest.approx(2.0)
    assert r["samples_per_s"] > 0
    with open(tmp_path / "s" / "log.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 2 and "val_bal_L" in rows[0] and "fit_bal_A" in rows[0]
    # resumed after one epoch: the same stop and the same weights
    assert T.main(base[:-6] + ["--patience", "1", "--min-delta", "1.0", "--epochs", "1",
                               "--fit-records", "100", "--out", str(tmp_path / "r.trvw"),
                               "--workdir", str(tmp_path / "r")]) == 0
    assert T.main(base + ["--out", str(tmp_path / "r.trvw"), "--workdir", str(tmp_path / "r"),
                          "--resume"]) == 0
    meta_r, tr = W.read_weights(str(tmp_path / "r.trvw"))
    assert meta_r["train.stop_reason"] == "patience" and meta_r["train.epochs_run"] == 2
    for k in ts:
        assert np.array_equal(ts[k], tr[k]), k
    # the markdown table
    md = C.markdown(C.load_run(str(tmp_path / "s")))
    lines = [ln for ln in md.splitlines() if ln.startswith("| ")]
    assert len(lines) == 3 and f"**{best}**" in lines[best] and "L-balanced" in lines[0]
    assert "eval mode" in lines[0]
    assert C.markdown(C.load_run(str(tmp_path / "s" / "log.csv"))).count("\n| ") == 2
    doc = tmp_path / "README.md"
    doc.write_text("a\n<!-- curve:begin -->\nOLDTEXT\n<!-- curve:end -->\nb\n")
    assert C.main([str(tmp_path / "s"), "--update", str(doc)]) == 0
    t = doc.read_text()
    assert "OLDTEXT" not in t and t.count("| ") > 2 and t.startswith("a\n") and t.endswith("b\n")


def test_plateau_drop_and_max_time(proxy, tmp_path):
    """--plateau-drops: the rate drops when patience runs out, then training
    goes on; --max-time stops before an epoch that would pass the limit."""
    base = ["--data", *proxy, "--batch", "64", "--threads", "1", "--seed", "5", "--quiet",
            "--fit-records", "0"]
    assert T.main(base + ["--patience", "1", "--min-delta", "1.0", "--plateau-drops", "1",
                          "--lr-drop-factor", "0.5", "--epochs", "6",
                          "--out", str(tmp_path / "p.trvw"), "--workdir", str(tmp_path / "p")]) == 0
    with open(tmp_path / "p" / "log.csv") as f:
        rows = list(csv.DictReader(f))
    # epoch 2 exhausts patience -> drop; epoch 3 at half the rate exhausts it again -> stop
    assert [int(r["plateau_drop"]) for r in rows] == [0, 1, 0]
    assert [float(r["lr"]) for r in rows] == pytest.approx([1e-3, 1e-3, 5e-4])
    assert "fit_loss" not in rows[0]
    assert T.main(base + ["--epochs", "5", "--max-time", "1e-6", "--out", str(tmp_path / "t.trvw"),
                          "--workdir", str(tmp_path / "t")]) == 0
    meta, _ = W.read_weights(str(tmp_path / "t.trvw"))
    assert meta["train.stop_reason"] == "max-time" and meta["train.epochs_run"] == 1


def test_patch_valid_matches_library(proxy):
    """The vectorised patch test equals the library's, also at the edges."""
    import libtrav
    ts = T.TerrainSet(proxy[0], None, 0)
    rng = np.random.default_rng(4)
    n = 20000
    P = np.column_stack([rng.uniform(-2, 26, n), rng.uniform(-2, 26, n), rng.uniform(-7, 7, n)])
    P[:2000, 2] = np.round(P[:2000, 2] / (np.pi / 2)) * (np.pi / 2)
    P[:200, 0] = 4.921875  # the rear corners exactly on the west edge (heading 0)
    P[:200, 2] = 0.0
    P[5, 1] = np.nan
    _, ref = libtrav.sample_patches(ts.hm, P)
    assert np.array_equal(T.patch_valid(ts.hm, P), ref)
    assert 0 < ref.sum() < n


@pytest.mark.parametrize("arch,widths", [("trav-cnn-2", ["--fc", "64", "--head-fc", "32"])])
def test_dense_arch_trains_and_matches_c(proxy, tmp_path, lib, arch, widths):  # noqa: F811
    """trav-cnn-2 (zero-sum first kernels, channels-last convolutions in
    training) exports weights whose C forward pass equals PyTorch's."""
    out = tmp_path / "d.trvw"
    assert T.main(["--data", *proxy, "--out", str(out), "--workdir", str(tmp_path / "d"),
                   "--epochs", "1", "--batch", "64", "--threads", "1", "--seed", "2", "--quiet",
                   "--arch", arch, *widths]) == 0
    from libtrav import model as M
    net = M.load(str(out))
    meta, tensors = W.read_weights(str(out))
    assert abs(float(tensors["conv1.weight"].astype(np.float64).sum(axis=(1, 2, 3)).max())) < 1e-6
    P = (0.3 * np.random.default_rng(1).standard_normal((24, 64, 32))).astype(np.float32)
    V = np.linspace(0.1, 2.6, 24).astype(np.float32)
    with torch.no_grad():
        ref = net(torch.from_numpy(P), torch.from_numpy(V)).numpy()
    st, outc, msg = c_forward(lib, out.read_bytes(), P, V)
    assert st == 0, msg
    assert np.max(np.abs(outc - ref)) < 1e-5


def test_evaluate_records_fingerprints(tmp_path, capsys):
    """python -m libtrav.evaluate records the weights' and datasets'
    sim.fingerprint and warns when they differ."""
    import json
    from libtrav import evaluate as EV
    a = _proxy_fp(tmp_path, "ea", ["aaaa1111"] * 2)
    b = _proxy_fp(tmp_path, "eb", ["bbbb2222"])
    _train_fp(a, tmp_path, "ev")
    js = tmp_path / "r.json"
    assert EV.main(["--weights", str(tmp_path / "ev.trvw"), "--group", f"same={a[0]}",
                    "--group", f"other={b[0]}", "--json", str(js)]) == 0
    r = json.load(open(js))
    assert r["sim.fingerprint"] == "aaaa1111"
    assert r["groups"]["same"]["sim.fingerprint"] == ["aaaa1111"]
    assert r["groups"]["other"]["sim.fingerprint"] == ["bbbb2222"]
    err = capsys.readouterr().err
    assert "warning" in err and "aaaa1111" in err and os.path.basename(b[0]) in err
