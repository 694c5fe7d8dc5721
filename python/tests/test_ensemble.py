"""libtrav.ensemble: the calibration of an ensemble's spread is recorded in the
main weights (tensors unchanged), reaches the asked coverage on the data it
was fitted on, and bad set-ups are refused.  No PyTorch needed."""

import os
import shutil

import numpy as np
import pytest

from libtrav import ensemble as EN
from libtrav import train as T
from libtrav import weights as W

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture(scope="module")
def proxy(tmp_path_factory):
    d = tmp_path_factory.mktemp("proxy")
    return T.make_proxy(str(d), n_terrains=2, records=300, size_m=24.0, cell_m=0.2, seed=4)


def test_calibrate_writes_the_keys(proxy, tmp_path):
    main = tmp_path / "main.trvw"
    shutil.copy(os.path.join(REPO, "weights", "trav-default.trvw"), main)
    shutil.copy(os.path.join(REPO, "tests", "data", "cnn", "golden.trvw"), tmp_path / "m2.trvw")
    before_meta, before_t = W.read_weights(str(main))
    # the golden test model (no sim.fingerprint) beside the shipped network: a
    # mix of simulators, allowed here (refusing it is tested below)
    assert EN.main(["--weights", str(main), "--members", str(tmp_path / "m2.trvw"),
                    "--allow-mixed-fingerprints", "--data", *proxy, "--coverage", "0.9"]) == 0
    meta, tensors = W.read_weights(str(main))
    for k in before_t:
        assert np.array_equal(before_t[k], tensors[k])
    assert meta["ensemble.members"] == "m2.trvw"
    for m in "LEA":
        assert meta[f"ensemble.std_scale_{m}"] > 0
        assert 0 <= meta[f"ensemble.coverage_raw_{m}"] <= 1
    assert meta["train.val_loss"] == before_meta["train.val_loss"]
    # the scaled +-2 std covers 90 % of the records it was fitted on (of those
    # with any spread: the proxy labels are far from what the networks learnt)
    import libtrav
    nets = [libtrav.Network(str(main)), libtrav.Network(str(tmp_path / "m2.trvw"))]
    errs, stds = [], []
    for f in proxy:
        ts = T.TerrainSet(f, None, 0)
        pred, std, y = EN.spread(nets, ts)
        errs.append(np.abs(y - pred))
        stds.append(std)
    err, std = np.concatenate(errs), np.concatenate(stds)
    for k, m in enumerate("LEA"):
        s = std[:, k] > 0
        cov = np.mean(err[s, k] <= 2 * meta[f"ensemble.std_scale_{m}"] * std[s, k] * (1 + 1e-9))
        assert cov >= 0.9 - 1e-9, (m, cov)
        assert abs(meta[f"ensemble.zero_spread_{m}"] - np.mean(~s)) < 1e-12
    # calibrating again replaces the keys, it does not pile them up
    assert EN.main(["--weights", str(main), "--members", str(tmp_path / "m2.trvw"),
                    "--allow-mixed-fingerprints", "--data", *proxy]) == 0
    meta2, _ = W.read_weights(str(main))
    assert sorted(k for k in meta2 if k.startswith("ensemble.")) == \
        sorted(k for k in meta if k.startswith("ensemble."))


def test_members_must_lie_next_to_the_main(proxy, tmp_path):
    main = tmp_path / "main.trvw"
    shutil.copy(os.path.join(REPO, "weights", "trav-default.trvw"), main)
    with pytest.raises(SystemExit):
        EN.main(["--weights", str(main), "--members", os.path.join(REPO, "tests", "data", "cnn",
                                                                   "golden.trvw"),
                 "--data", *proxy])


def test_fit_scale():
    err = np.array([0.0, 0.1, 0.2, 0.3])
    std = np.array([0.1, 0.1, 0.1, 0.1])
    c = EN.fit_scale(err, std, 0.75)
    assert np.mean(err <= 2 * c * std + 1e-12) >= 0.75
    assert np.isnan(EN.fit_scale(np.ones(4), np.zeros(4), 0.9))


def test_remove_takes_the_keys_out(proxy, tmp_path):
    main = tmp_path / "main.trvw"
    shutil.copy(os.path.join(REPO, "weights", "trav-default.trvw"), main)
    shutil.copy(os.path.join(REPO, "tests", "data", "cnn", "golden.trvw"), tmp_path / "m2.trvw")
    assert EN.main(["--weights", str(main), "--members", str(tmp_path / "m2.trvw"),
                    "--allow-mixed-fingerprints", "--data", *proxy]) == 0
    meta, tensors = W.read_weights(str(main))
    assert any(k.startswith("ensemble.") for k in meta)
    assert EN.main(["--weights", str(main), "--remove"]) == 0
    meta2, tensors2 = W.read_weights(str(main))
    assert not any(k.startswith("ensemble.") for k in meta2)
    assert {k: v for k, v in meta.items() if not k.startswith("ensemble.")} == meta2
    for k in tensors:
        assert np.array_equal(tensors[k], tensors2[k])
    with pytest.raises(SystemExit):
        EN.main(["--weights", str(main), "--remove", "--data", *proxy])


def test_members_of_another_simulator_refused(proxy, tmp_path):
    """Members trained on another simulator's data (sim.fingerprint) are refused."""
    main = tmp_path / "main.trvw"
    shutil.copy(os.path.join(REPO, "weights", "trav-default.trvw"), main)
    meta, tensors = W.read_weights(str(main))
    meta = {k: v for k, v in meta.items() if not k.startswith("ensemble.")}
    W.write_weights(str(main), tensors, {**meta, "sim.fingerprint": "aaaa1111"})
    m2 = tmp_path / "m2.trvw"
    gmeta, gt = W.read_weights(os.path.join(REPO, "tests", "data", "cnn", "golden.trvw"))
    W.write_weights(str(m2), gt, {**gmeta, "sim.fingerprint": "bbbb2222"})
    with pytest.raises(SystemExit):
        EN.main(["--weights", str(main), "--members", str(m2), "--data", *proxy])
    assert not any(k.startswith("ensemble.") for k in W.read_weights(str(main))[0])
    W.write_weights(str(m2), gt, {**gmeta, "sim.fingerprint": "aaaa1111"})
    assert EN.main(["--weights", str(main), "--members", str(m2), "--data", *proxy]) == 0
    assert W.read_weights(str(main))[0]["sim.fingerprint"] == "aaaa1111"
