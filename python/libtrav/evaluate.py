"""Evaluate a trained network on datasets: the paper's Table 1 errors.

    python -m libtrav.evaluate --weights weights/trav-default.trvw \
        --group generalization=data/real/*.trd [--split-from-weights data/procedural/*.trd] \
        [--json report.json]

The L-balanced columns average the error over 10 bins of the true L, so
poor and good traversability count equally (the simulated data are ~90%
L > 0.9, where predicting "good" everywhere already scores well).

For every dataset, the patches are sampled from its terrain with the
library's sampler and run through the C forward pass (libtrav.Network, the
one `trav sweep` uses); the error of a measure is its mean absolute error
over the records (x 100 = the paper's "error (%)"), the loss the mean of the
three.  --split-from-weights groups the given datasets into "training" and
"validation" exactly as the weights' provenance (train.dataset) records, so
Table 1's first two rows come out of the same split training used.
Outputs are clamped to [0, 1] as the sweeps do (--raw to not).

Needs what training needs to read terrains (tifffile for GeoTIFFs, from
python/requirements-train.txt) but not PyTorch.
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import sys

import numpy as np

from .outfile import replacing


def _sets_of(meta_dataset: str):
    train, val = set(), set()
    for part in meta_dataset.split(";"):
        part = part.strip()
        if part.startswith("train:"):
            train = {s.strip() for s in part[6:].split(",") if s.strip()}
        elif part.startswith("validation:"):
            val = {s.strip() for s in part[11:].split(",") if s.strip()}
    return train, val


def evaluate_set(net, ts, raw=False, batch=8192, threads=0):
    """MAE of L, E, A over one TerrainSet, the record count, and the summed
    absolute errors and counts per L bin (10 bins of the target L)."""
    import libtrav
    n = len(ts)
    err = np.zeros(3)
    berr, bn = np.zeros((10, 3)), np.zeros(10)
    buf = np.empty((batch, 64, 32), np.float32)
    for a in range(0, n, batch):
        b = min(a + batch, n)
        p, ok = libtrav.sample_patches(ts.hm, ts.poses[a:b], out=buf[:b - a], threads=threads)
        assert ok.all()
        out = net.predict(p, ts.v[a:b], threads=threads)
        if not raw:
            out = np.clip(out, 0.0, 1.0)
        e = np.abs(out - ts.y[a:b])
        err += e.sum(0)
        k = np.clip((ts.y[a:b, 0] * 10).astype(int), 0, 9)
        np.add.at(berr, k, e)
        bn += np.bincount(k, minlength=10)
    return err / max(n, 1), n, berr, bn


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m libtrav.evaluate", description=__doc__.split("\n")[0])
    ap.add_argument("--weights", required=True)
    ap.add_argument("--group", action="append", default=[], metavar="NAME=GLOB",
                    help="a named group of datasets (repeatable; GLOB may hold several patterns "
                         "separated by spaces)")
    ap.add_argument("--split-from-weights", nargs="+", default=[], metavar="TRD",
                    help="datasets to group as training/validation by the weights' provenance")
    ap.add_argument("--terrain-dir")
    ap.add_argument("--max-records", type=int, default=0, help="subsample each dataset (0 = all)")
    ap.add_argument("--raw", action="store_true")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--json", help="write the report as JSON here")
    a = ap.parse_args(argv)

    import libtrav
    from libtrav.train import TerrainSet

    net = libtrav.Network(a.weights)
    groups = {}
    if a.split_from_weights:
        tr, va = _sets_of(net.info["dataset"])
        for p in a.split_from_weights:
            b = os.path.basename(p)
            if b in tr:
                groups.setdefault("training", []).append(p)
            elif b in va:
                groups.setdefault("validation", []).append(p)
    for g in a.group:
        if "=" not in g:
            ap.error(f"--group {g!r}: expected NAME=GLOB")
        name, pats = g.split("=", 1)
        files = sorted({f for pat in pats.split() for f in glob.glob(pat)})
        if not files:
            print(f"evaluate: warning: group {name}: no files match {pats!r}", file=sys.stderr)
        groups.setdefault(name, []).extend(files)
    if not groups:
        ap.error("nothing to evaluate (give --group or --split-from-weights)")

    # the simulator behind the weights and behind each dataset (sim.fingerprint;
    # "unknown" where absent): recorded, and a mismatch is warned about, since
    # the errors then compare two different physics
    from libtrav import weights as W
    from libtrav.train import dataset_fingerprints
    w_fp = str(W.read_weights(a.weights)[0].get("sim.fingerprint", "unknown"))
    d_fps = {p: fp or "unknown"
             for p, fp in dataset_fingerprints([f for fs in groups.values() for f in fs]).items()}
    other = sorted({os.path.basename(p) for p, fp in d_fps.items() if fp != w_fp})
    if other:
        print(f"evaluate: warning: the weights' sim.fingerprint is {w_fp}, {len(other)} dataset(s) "
              f"have another ({', '.join(other[:5])}{' ...' if len(other) > 5 else ''})",
              file=sys.stderr)
    report = {"weights": a.weights, "dataset": net.info["dataset"], "sim.fingerprint": w_fp,
              "groups": {}}
    print(f"{'':16s} {'records':>9s} {'loss %':>7s} {'L %':>6s} {'E %':>6s} {'A %':>6s}"
          f"   L-balanced: {'loss %':>6s} {'L %':>6s} {'E %':>6s} {'A %':>6s}")
    for name, files in groups.items():
        tot, ntot, per = np.zeros(3), 0, {}
        btot, bcnt = np.zeros((10, 3)), np.zeros(10)
        for f in files:
            ts = TerrainSet(f, a.terrain_dir, a.max_records)
            mae, n, berr, bn = evaluate_set(net, ts, a.raw, threads=a.threads)
            per[os.path.basename(f)] = {"n": n, "mae": mae.tolist()}
            tot += mae * n
            ntot += n
            btot += berr
            bcnt += bn
            ts.hm.close()
        mae = tot / max(ntot, 1)
        occ = bcnt > 0
        bal = (btot[occ] / bcnt[occ, None]).mean(0) if occ.any() else np.full(3, np.nan)
        report["groups"][name] = {"sim.fingerprint": sorted({d_fps[f] for f in files}),
                                  "n": ntot, "mae": mae.tolist(), "loss": float(mae.mean()),
                                  "mae_balanced": bal.tolist(), "loss_balanced": float(bal.mean()),
                                  "L_bin_counts": bcnt.astype(int).tolist(), "datasets": per}
        print(f"{name:16s} {ntot:9d} {100 * mae.mean():7.1f} {100 * mae[0]:6.1f} "
              f"{100 * mae[1]:6.1f} {100 * mae[2]:6.1f}   {'':11s} {100 * bal.mean():6.1f} "
              f"{100 * bal[0]:6.1f} {100 * bal[1]:6.1f} {100 * bal[2]:6.1f}")
    if a.json:
        with replacing(a.json) as tmp, open(tmp, "w") as fh:
            json.dump(report, fh, indent=1)
    net.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
