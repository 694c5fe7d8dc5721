"""Item 4: inference speed, and the speed-up of a sweep over the ground-truth
simulation of the same points (paper: 0.55 ms per inference, 44 s for
100 x 100 points x 8 headings, about 3000 x faster than simulating)."""

from __future__ import annotations

import os
import re
import subprocess
import time

import numpy as np

from common import ReportError, Section, differs, md_table, read_maps

TITLE = "Inference speed and the speed-up over simulation"
PAPER_MS, PAPER_SWEEP_S, PAPER_SPEEDUP = 0.55, 44.0, 3000.0


def timed(ctx, *args) -> float:
    t0 = time.perf_counter()
    ctx.trav_run(*args)
    return time.perf_counter() - t0


def sweep_compute_s(ctx, *args) -> tuple:
    """(wall of the whole command, the sweep's own time from its summary line
    'trav sweep: ... in X s')."""
    cmd = [str(ctx.trav), "sweep", *map(str, args)]
    t0 = time.perf_counter()
    r = subprocess.run(cmd, text=True, capture_output=True)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise ReportError(f"{' '.join(cmd)}: {r.stderr.strip()}")
    m = re.search(r" in ([0-9.]+) s", r.stderr)
    return wall, float(m.group(1)) if m else wall


def run(ctx) -> Section:
    val = ctx.datasets("validation")
    terrain = ctx.terrain_of(val[0])
    load0 = os.getloadavg()[0]
    tmp = ctx.cache / "speed"
    tmp.mkdir(parents=True, exist_ok=True)
    # 1. the paper's sweep: 100 x 100 points x 8 headings (0.5 m on a 50 m terrain)
    sp_full = 2.5 if ctx.quick else 0.5
    wall_sweep, t_sweep = sweep_compute_s(ctx, "--terrain", terrain, "--weights", ctx.weights,
                                          "--headings", 8, "--speed", 1.3, "--spacing", sp_full,
                                          "--threads", ctx.threads, "-o", tmp / "sweep8.tif")
    a, desc, _, _ = read_maps(tmp / "sweep8.tif")
    n_inf = int(np.isfinite(a[0::3]).sum())          # the L bands: one inference per finite value
    grid_pts = a.shape[1] * a.shape[2]
    # 2. truth and sweep of the same points, one heading, in this run
    sp_truth = 5.0 if ctx.quick else 2.5
    t_truth = timed(ctx, "sim", "truth", "--terrain", terrain, "--heading", 0, "--speed", 1.3,
                    "--spacing", sp_truth, "--threads", ctx.threads, "-q", "-o", tmp / "truth.tif")
    t_pred = timed(ctx, "sweep", "--terrain", terrain, "--weights", ctx.weights, "--heading-deg", 0,
                   "--speed", 1.3, "--spacing", sp_truth, "--threads", ctx.threads, "-q",
                   "-o", tmp / "pred.tif")
    b, _, _, _ = read_maps(tmp / "truth.tif")
    n_truth = int(np.isfinite(b[0]).sum())
    load1 = os.getloadavg()[0]
    ms = 1000 * t_sweep / max(n_inf, 1)
    per_truth = t_truth / max(n_truth, 1)
    speedup = per_truth / (t_pred / max(n_truth, 1))
    speedup_batch = per_truth / (t_sweep / max(n_inf, 1))
    cores = os.cpu_count()
    nums = {"sweep_s": t_sweep, "sweep_wall_s": wall_sweep, "inferences": n_inf, "grid_points": grid_pts, "ms_per_inference": ms,
            "truth_s": t_truth, "truth_points": n_truth, "truth_s_per_point": per_truth,
            "pred_same_points_s": t_pred, "speedup_same_points": speedup,
            "speedup_vs_batch_rate": speedup_batch, "cores": cores, "loadavg": [load0, load1]}
    rows = [
        ["sweep, 8 headings", f"{a.shape[2]} x {a.shape[1]} points at {sp_full:g} m, {n_inf:,} inferences",
         f"{t_sweep:.2f} s ({wall_sweep:.2f} s with start-up and I/O)", f"{PAPER_SWEEP_S:g} s (100 x 100 x 8)"],
        ["per inference (sweep time / inferences)", "", f"{ms:.3f} ms", f"{PAPER_MS} ms"],
        ["ground truth, 1 heading", f"{n_truth:,} points at {sp_truth:g} m", f"{t_truth:.1f} s "
         f"({1000 * per_truth:.0f} ms per point)", ""],
        ["sweep of the same points", "", f"{t_pred:.2f} s (a process, a terrain read and a write)", ""],
        ["speed-up, same small grid", "", f"{speedup:,.0f} x", ""],
        ["speed-up, per point at the full sweep's rate", "", f"{speedup_batch:,.0f} x",
         f"~{PAPER_SPEEDUP:g} x"],
    ]
    diff = [d for d in (differs("ms per inference", ms, PAPER_MS, " ms"),
                        differs("speed-up over simulation", speedup_batch, PAPER_SPEEDUP, " x")) if d]
    body = (
        f"Measured in this run on this machine ({cores} cores, all threads; load average {load0:.1f} "
        f"before, {load1:.1f} after; other jobs on the machine slow both sides). The terrain is "
        f"{os.path.basename(terrain)}, at 1.3 m/s.\n\n"
        + md_table(["what", "size", "ours", "paper (i7-8700, 6 cores)"], rows)
        + "\n\nThe sweep is the C forward pass with OpenMP (docs/sweeps.md). The ground truth runs one "
        "anchored drop, a relaxation of up to 4 s and one 1 s window per point, each a full Bullet simulation "
        "of the 8-wheel vehicle. The small-grid ratio includes the sweep's fixed costs (process start, "
        "reading the terrain, writing the maps). The full-rate ratio is the marginal cost per point. That "
        "is the figure that matters for large areas, and it is how the paper's ~3000 x reads. "
        "Benchmarks under `make bench` (docs/benchmarks.md) time the sweep alone on an idle machine.")
    return Section(TITLE, body, nums, diff)
