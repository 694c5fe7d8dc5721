"""Several networks against the same simulated ground truth (the truth maps
of `make report`, item 3), each in the sweep modes that matter for it: the
per-patch reference (--exact) and, for a trav-cnn-2 model, the fast path
(--snap, shared convolutions).  Reports the mean absolute error per measure
and the L-balanced error (the mean over ten bands of the simulated L of the
per-band error, so poor ground counts as much as good), per group
(validation terrains, scanned terrains), and the wall time of the sweeps.

    .venv/bin/python scripts/compare_models.py --weights A.trvw B.trvw \
        [--truth-dir out/report-cache] [--terrains data/terrains ../shared/terrains/real] \
        [--json OUT.json] [--md OUT.md]

Truth maps are found as truth_<terrain>_h<deg>_s<spacing>_v1.3[_<tag>].tif (the
report's cache, made by `make report` or `scripts/report/report.py
--prepare`; the tag names the simulator, `--sim-tag current` takes this
checkout's); terrains proc_* are the validation group, the rest scanned.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "scripts" / "report"))
sys.path.insert(0, str(REPO / "python"))
from common import read_maps  # noqa: E402
from libtrav import weights as W  # noqa: E402

# truth_<terrain>_h<deg>_s<spacing>_v1.3[_<simulator tag>].tif (the report's cache; the tag,
# scripts/report/common.py sim_tag, names the simulator that made it)
NAME = re.compile(r"truth_(?P<t>.+)_h(?P<h>[-\d.]+)_s(?P<s>[\d.]+)_v1\.3(?:_(?P<tag>[0-9a-f]{8}))?\.tif$")


def balanced(err, truth_l, bands=10):
    """Mean over the bands of simulated L (equal width on [0, 1]) of the
    per-band mean error; empty bands are skipped."""
    b = np.clip((truth_l * bands).astype(int), 0, bands - 1)
    per = [err[:, b == k].mean(1) for k in range(bands) if np.any(b == k)]
    return np.mean(per, 0)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--weights", nargs="+", required=True)
    ap.add_argument("--truth-dir", default=str(REPO / "out" / "report-cache"))
    ap.add_argument("--terrains", nargs="+",
                    default=[str(REPO / "data-500" / "terrains"), str(REPO / "data" / "terrains"),
                             str(REPO.parent / "shared" / "terrains" / "real")])
    ap.add_argument("--spacing", type=float, default=2.0, help="truth grid to use (m)")
    ap.add_argument("--sim-tag", default="",
                    help="use the truth maps of this simulator (scripts/report/common.py sim_tag; "
                         "'current': this checkout's; default: the untagged maps of older caches)")
    ap.add_argument("--trav", default=str(REPO / "bin" / "trav"))
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--json")
    ap.add_argument("--md")
    a = ap.parse_args(argv)

    want_tag = a.sim_tag
    if want_tag == "current":
        from common import sim_tag
        want_tag = sim_tag()
    truths = []
    for p in sorted(Path(a.truth_dir).glob("truth_*.tif")):
        m = NAME.match(p.name)
        if not m or float(m["s"]) != a.spacing or (m["tag"] or "") != want_tag:
            continue
        terr = next((Path(d) / f"{m['t']}.tif" for d in a.terrains
                     if (Path(d) / f"{m['t']}.tif").exists()), None)
        if terr is None:
            print(f"compare_models: no terrain for {p.name}; skipped", file=sys.stderr)
            continue
        truths.append((p, terr, float(m["h"]), "validation" if m["t"].startswith("proc_")
                       else "scanned"))
    if not truths:
        print(f"compare_models: no truth maps at {a.spacing} m in {a.truth_dir}", file=sys.stderr)
        return 1

    runs = []
    for w in a.weights:
        meta, _ = W.read_weights(w)
        modes = [("exact", ["--exact"])]
        if meta.get("arch") == W.ARCH_DENSE:
            modes.append(("snap", ["--snap"]))
        for mode, flags in modes:
            runs.append((w, meta.get("arch"), mode, flags))

    res = {}
    with tempfile.TemporaryDirectory() as tmp:
        for w, arch, mode, flags in runs:
            key = f"{Path(w).name} {mode}"
            acc = {"validation": [], "scanned": []}
            secs = 0.0
            for tp, terr, h, group in truths:
                t, _, _, _ = read_maps(tp)
                out = Path(tmp) / "p.tif"
                t0 = time.time()
                subprocess.run([a.trav, "sweep", "--terrain", str(terr), "--weights", w,
                                "--speed", "1.3", "--heading-deg", f"{h:g}", "--spacing",
                                f"{a.spacing:g}", "--threads", str(a.threads), "-q", *flags,
                                "-o", str(out)], check=True, stderr=subprocess.PIPE)
                secs += time.time() - t0
                p, _, _, _ = read_maps(out)
                p = p[:3]
                ok = np.isfinite(t).all(0) & np.isfinite(p).all(0)
                acc[group].append((t[:, ok], p[:, ok]))
            r = {"weights": w, "arch": arch, "mode": mode, "seconds": secs}
            for group, pairs in acc.items():
                if not pairs:
                    continue
                tt = np.concatenate([x for x, _ in pairs], 1)
                pp = np.concatenate([y for _, y in pairs], 1)
                err = np.abs(pp - tt)
                r[group] = {"points": int(tt.shape[1]), "mae": err.mean(1).tolist(),
                            "mae_balanced": balanced(err, tt[0]).tolist(),
                            "bias": (pp - tt).mean(1).tolist()}
            res[key] = r
            print(f"compare_models: {key}: " + "; ".join(
                f"{g} MAE L/E/A " + "/".join(f"{100 * v:.1f}" for v in r[g]["mae"]) +
                " balanced " + "/".join(f"{100 * v:.1f}" for v in r[g]["mae_balanced"])
                for g in ("validation", "scanned") if g in r), file=sys.stderr)

    rows = ["| weights | arch | sweep | validation MAE L / E / A (%) | L-balanced | "
            "scanned MAE | L-balanced |", "|---|---|---|---|---|---|---|"]
    for r in res.values():
        def f(g, k):
            return " / ".join(f"{100 * v:.1f}" for v in r[g][k]) if g in r else "-"
        rows.append(f"| {Path(r['weights']).name} | {r['arch']} | --{r['mode']} | "
                    f"{f('validation', 'mae')} | {f('validation', 'mae_balanced')} | "
                    f"{f('scanned', 'mae')} | {f('scanned', 'mae_balanced')} |")
    n = {g: sum(1 for *_, gg in truths if gg == g) for g in ("validation", "scanned")}
    table = "\n".join(rows) + (f"\n\n({n['validation']} validation and {n['scanned']} scanned truth "
                               f"maps at {a.spacing:g} m, 1.3 m/s; `scripts/compare_models.py`.)\n")
    print(table)
    if a.md:
        Path(a.md).write_text(table)
    if a.json:
        tmpj = a.json + ".tmp"
        with open(tmpj, "w") as fh:
            json.dump(res, fh, indent=1)
        os.replace(tmpj, a.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
