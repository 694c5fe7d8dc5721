"""Deep-ensemble uncertainty: calibrate the spread of an ensemble of trained
networks and record it in the main weights file, where `trav sweep
--uncertainty` finds it.

    python -m libtrav.ensemble --weights weights/trav-default.trvw \
        --members weights/trav-default.m2.trvw weights/trav-default.m3.trvw ... \
        --data data/procedural/proc_3*.trd data/procedural/proc_40.trd

The members are networks of the same architecture trained alike from other
seeds (`python -m libtrav.train --seed N`).  On the given (validation) records
the prediction is the main network's, the uncertainty the sample standard
deviation s of all the networks (main included, as trav_sweep_run_spread
computes it).  For each measure the script finds the scale c for which
|y - prediction| <= 2 c s holds for COVERAGE (0.9) of the records, so that
"+-2 std" covers the truth as often as a user reads it to.  It writes, into
the main file (tensors unchanged, written atomically):

    ensemble.members         the members' file names, comma-separated, next
                             to the main file
    ensemble.std_scale_L/E/A the scales c
    ensemble.coverage_raw_L/E/A  the coverage of +-2 s before scaling
    ensemble.coverage_L/E/A  and after, over all the records
    ensemble.zero_spread_L/E/A   the share with no spread (left out of the fit)
    ensemble.calibration     what the scales were fitted on

The members must carry the main network's sim.fingerprint (the simulator
behind their training data; libtrav.train writes it), else the calibration is
refused unless --allow-mixed-fingerprints.

A file that already has ensemble.* keys has them replaced; `--remove` takes
them out (the network alone again, tensors unchanged).
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np


def spread(nets, ts, threads=0, batch=8192):
    """Main prediction (n, 3), members' sample std (n, 3), targets (n, 3) of
    one TerrainSet (the C forward pass, patches from the library sampler)."""
    import libtrav
    n = len(ts)
    pred, std, y = np.empty((n, 3)), np.empty((n, 3)), ts.y.astype(np.float64)
    buf = np.empty((batch, 64, 32), np.float32)
    for a in range(0, n, batch):
        b = min(a + batch, n)
        p, ok = libtrav.sample_patches(ts.hm, ts.poses[a:b], out=buf[:b - a], threads=threads)
        outs = np.stack([np.clip(net.predict(p, ts.v[a:b], threads=threads), 0, 1) for net in nets])
        pred[a:b] = outs[0]
        std[a:b] = outs.std(0, ddof=1)
    return pred, std, y


def fit_scale(err, std, coverage):
    """Smallest c with mean(|err| <= 2 c std) >= coverage over the records
    whose members disagree at all (std > 0).  Where every member gives the
    same value (typically all clamped to 0 or 1) no scale helps: those records
    are left out of the fit and reported (zero_spread in main())."""
    m = std > 0
    if not m.any():
        return float("nan")
    c = np.quantile(err[m] / std[m], coverage, method="higher") / 2.0  # covers at least that share
    return float(c) if np.isfinite(c) and c > 0 else float("nan")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m libtrav.ensemble", description=__doc__.split("\n")[0])
    ap.add_argument("--weights", required=True, help="the main network (gets the ensemble keys)")
    ap.add_argument("--members", nargs="+", help="the other networks of the ensemble")
    ap.add_argument("--data", nargs="+", help="validation datasets (.trd)")
    ap.add_argument("--remove", action="store_true",
                    help="take the ensemble.* keys out of --weights and stop")
    ap.add_argument("--coverage", type=float, default=0.9)
    ap.add_argument("--max-records", type=int, default=20000, help="per dataset (0 = all)")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--dry-run", action="store_true", help="print the scales, write nothing")
    ap.add_argument("--allow-mixed-fingerprints", action="store_true",
                    help="calibrate even when the networks' sim.fingerprint differ")
    a = ap.parse_args(argv)
    from libtrav import weights as W
    if a.remove:
        if a.members or a.data:
            ap.error("--remove takes no --members or --data")
        meta, tensors = W.read_weights(a.weights)
        gone = [k for k in meta if k.startswith("ensemble.")]
        W.write_weights(a.weights, tensors, {k: v for k, v in meta.items() if k not in gone})
        print(f"ensemble: {a.weights}: {len(gone)} ensemble keys removed", file=sys.stderr)
        return 0
    if not a.members or not a.data:
        ap.error("--members and --data are needed (or --remove)")
    if not 0.5 <= a.coverage < 1:
        ap.error("--coverage must be in [0.5, 1)")
    import libtrav
    from libtrav.train import TerrainSet

    main_dir = os.path.dirname(os.path.abspath(a.weights))
    for m in a.members:
        if os.path.dirname(os.path.abspath(m)) != main_dir:
            ap.error(f"{m}: members must lie next to the main weights ({main_dir}), "
                     "where trav sweep --uncertainty looks for them")
    # one simulator behind the whole ensemble: the members' sim.fingerprint
    # (written by libtrav.train; "unknown" for files without it) must be the
    # main network's, which keeps its own (the rewrite below keeps its keys)
    fps = {p: str(W.read_weights(p)[0].get("sim.fingerprint", "unknown"))
           for p in [a.weights] + a.members}
    if len(set(fps.values())) > 1 and not a.allow_mixed_fingerprints:
        ap.error("the networks were trained on data of different simulators (sim.fingerprint): "
                 + "; ".join(f"{os.path.basename(p)}: {fp}" for p, fp in fps.items())
                 + " (retrain the members on the main network's data, or pass "
                 "--allow-mixed-fingerprints)")
    nets = [libtrav.Network(p) for p in [a.weights] + a.members]
    errs, stds = [], []
    for f in a.data:
        ts = TerrainSet(f, None, a.max_records)
        pred, std, y = spread(nets, ts, a.threads)
        ts.hm.close()
        errs.append(np.abs(y - pred))
        stds.append(std)
    for n in nets:
        n.close()
    err, std = np.concatenate(errs), np.concatenate(stds)
    raw = (err <= 2 * std).mean(0)
    zero = (std == 0).mean(0)
    scale = [fit_scale(err[:, k], std[:, k], a.coverage) for k in range(3)]
    final = [(err[:, k] <= 2 * scale[k] * std[:, k]).mean() if np.isfinite(scale[k]) else float("nan")
             for k in range(3)]
    for k, m in enumerate("LEA"):
        print(f"{m}: mean std {std[:, k].mean():.4f}, +-2 std covers {100 * raw[k]:.1f} % of the "
              f"records; scale {scale[k]:.3f} for {100 * a.coverage:.0f} % of those with any spread "
              f"({100 * zero[k]:.1f} % have none); scaled it covers {100 * final[k]:.1f} % of all",
              file=sys.stderr)
    if not all(np.isfinite(scale)):
        print("ensemble: a scale could not be fitted (no spread?)", file=sys.stderr)
        return 1
    if a.dry_run:
        return 0
    meta, tensors = W.read_weights(a.weights)
    meta = {k: v for k, v in meta.items() if not k.startswith("ensemble.")}
    meta["ensemble.members"] = ",".join(os.path.basename(m) for m in a.members)
    for k, m in enumerate("LEA"):
        meta[f"ensemble.std_scale_{m}"] = scale[k]
        meta[f"ensemble.coverage_raw_{m}"] = float(raw[k])
        meta[f"ensemble.coverage_{m}"] = float(final[k])
        meta[f"ensemble.zero_spread_{m}"] = float(zero[k])
    meta["ensemble.calibration"] = (f"{len(err)} records of {len(a.data)} datasets "
                                    f"({', '.join(os.path.basename(f) for f in a.data)[:1500]}); "
                                    f"target coverage of +-2 std {a.coverage}")
    W.write_weights(a.weights, tensors, meta)
    print(f"ensemble: {a.weights}: {len(a.members) + 1} networks, scales L {scale[0]:.3f} "
          f"E {scale[1]:.3f} A {scale[2]:.3f}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
