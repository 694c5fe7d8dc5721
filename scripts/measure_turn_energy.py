#!/usr/bin/env python3
"""Measure what a route's turns cost beyond the maps' straight windows: the
route energy's turning term of `trav plan` (trav_plan_params.turn_j_per_rad,
docs/planning.md "The turns' energy").

    scripts/measure_turn_energy.py [--vehicle F.ini] [--drives N] [--seed S]
    scripts/measure_turn_energy.py --terrains [--seeds 101-130] [--difficulty 0.05-0.35] [--pairs N]

The second form is how trav plan's default was set: on procedural terrains of
seeds that are neither the network's (1-40) nor the route benchmark's (whose
terrains are validation seeds, scanned areas and obstacle courses), of a
spread of difficulties (the training seeds' own difficulties leave almost no
route driveable: 6 of 240 got through), the route benchmark's protocol (docs/routes.md: seeded start/goal pairs with
L >= 0.5, 20-35 m apart; maps of the default weights at 1 m, 8 headings,
1.3 m/s; the paper-cost and the heading-aware planner; the adaptive follower,
a 2 s ramp, stopped by the stuck rule): for the routes that get through,
simulated energy minus the maps' energy (`--turn-energy 0`) regressed on the
route's heading change (heading_change_rad, 6 m chords). That folds in what
level ground does not show: on slopes a window's scrub can vanish under the
1 s window rule (a window with negative net work counts 0).

The first form: 
random polylines of 45- and 90-degree turns between 5-15 m straights (about
70 m each) are driven on a flat 120 m terrain at 1.3 m/s by both followers
(`trav sim drive --steer adaptive|pursuit`, a 2 s ramp); for the drives that
reach their goal, the route energy (the drive's summary) minus the start's
kinetic energy 1/2 m v^2 is regressed on the polyline's heading change (the
total variation of the heading of 6 m chords, as trav plan measures it). On
level ground a straight drive costs nothing else (no rolling resistance), so
the slope is the energy per radian the turns cost. Prints the drives and the
coefficient (J/rad). The built-in forwarder gave 65.5 kJ/rad (seed 1: 13
drives reached their goal, about 10 s): level ground's value. The second form
gave 30.6 kJ/rad (237 of 240 routes got through, about 2 minutes), the value
trav plan uses, rounded (TRAV_VEHICLE_TURN_J_PER_RAD).
Environment: TRAV (the trav binary, default bin/trav).
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
SPEED = 1.3
CHORD_M, STEP_M = 6.0, 1.0


def heading_change(xy: np.ndarray) -> float:
    """Total variation of the heading of CHORD_M chords along the polyline
    (resampled every STEP_M), as lib/plan.c's path_turning."""
    x, y = xy[:, 0], xy[:, 1]
    s = np.concatenate([[0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    if s[-1] < CHORD_M + STEP_M:
        return 0.0
    ss = np.arange(0, s[-1] - CHORD_M + 1e-9, STEP_M)
    ax, ay = np.interp(ss, s, x), np.interp(ss, s, y)
    bx, by = np.interp(ss + CHORD_M, s, x), np.interp(ss + CHORD_M, s, y)
    th = np.unwrap(np.arctan2(by - ay, bx - ax))
    return float(np.abs(np.diff(th)).sum())


def polyline(rng, n: int) -> np.ndarray:
    p, h, pts, length = np.array([20.0, 60.0]), 0.0, [np.array([20.0, 60.0])], 0.0
    while length < 70:
        seg = rng.uniform(5, 15)
        p = p + seg * np.array([np.cos(h), np.sin(h)])
        pts.append(p.copy())
        length += seg
        h += rng.choice([-1, 0, 1]) * np.pi / 4 * (1 if n % 3 else 2)
    return np.array(pts)


def calibration_terrains(trav: str, seeds, difficulty, n_pairs: int, vehicle) -> int:
    """The second form (module docstring)."""
    sys.path[:0] = [str(ROOT / "scripts" / "routes"), str(ROOT / "scripts" / "report")]
    from common import read_maps  # noqa: E402  (scripts/report/common.py)
    rows, tried = [], 0
    veh = vehicle or str(ROOT / "vehicles" / "forwarder.ini")
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        for i, seed in enumerate(seeds):
            t, m = d / f"t{seed}.tif", d / f"m{seed}.tif"
            dif = "auto"
            if difficulty:
                lo, hi = difficulty
                dif = "%.4f" % (lo + (hi - lo) * i / max(1, len(seeds) - 1))
            subprocess.run([trav, "terrain", "procedural", "--seed", str(seed), "--size", "50",
                            "--cell", "0.05", "--difficulty", dif, "-o", t], check=True, capture_output=True)
            subprocess.run([trav, "sweep", "--terrain", t, "--spacing", "1", "--headings", "8",
                            "--speed", str(SPEED), "-q", "-o", m], check=True, capture_output=True)
            a, desc, gt, _ = read_maps(str(m))
            L = a[[i for i, s in enumerate(desc) if s.startswith("L h=")][:8]]
            ny, nx = L.shape[1:]
            X, Y = np.meshgrid(gt[0] + (np.arange(nx) + 0.5) * gt[1], gt[3] + (np.arange(ny) + 0.5) * gt[5])
            ok = np.isfinite(L).all(0) & (np.where(np.isfinite(L), L, -1.0).max(0) >= 0.5)
            cand = np.column_stack([X[ok], Y[ok]])
            rng = np.random.default_rng(2026 + seed)
            pairs = []
            for _ in range(200 * n_pairs):
                if len(pairs) == n_pairs or len(cand) < 2:
                    break
                p0, p1 = cand[rng.integers(len(cand))], cand[rng.integers(len(cand))]
                if 20 <= np.hypot(*(p1 - p0)) <= 35:
                    pairs.append((p0, p1))
            for k, (p0, p1) in enumerate(pairs):
                for planner, extra in (("paper", []), ("heading-aware", ["--vehicle", veh])):
                    g = d / "route.geojson"
                    r = subprocess.run([trav, "plan", "--maps", m, "--from", "%.3f,%.3f" % tuple(p0),
                                        "--to", "%.3f,%.3f" % tuple(p1), *extra, "--turn-energy", "0",
                                        "-o", g], capture_output=True, text=True)
                    if r.returncode != 0:
                        continue
                    pr = json.loads(g.read_text())["features"][0]["properties"]
                    length = pr["length_m"]
                    r = subprocess.run([trav, "sim", "drive", "-t", t, "-p", g, "-v", str(SPEED), "--ramp", "2",
                                        *(["--vehicle", vehicle] if vehicle else []),
                                        "--max-time", "%.1f" % (2 + min(120, 15 + 1.5 * length / SPEED)),
                                        "-q", "-o", d / "log.csv", "--summary", d / "s.json"],
                                       capture_output=True, text=True)
                    if r.returncode != 0:
                        print(r.stderr, file=sys.stderr)
                        return 1
                    s = json.loads((d / "s.json").read_text())
                    tried += 1
                    if s["reached"]:
                        rows.append((seed, k, planner, pr["heading_change_rad"], pr["energy_J"], s["energy_J"],
                                     length))
    if len(rows) < 3:
        print(f"measure_turn_energy: {len(rows)} of {tried} routes got through: too few", file=sys.stderr)
        return 1
    turn = np.array([[r[3]] for r in rows])
    extra = np.array([r[5] - r[4] for r in rows])
    kfit = float(np.linalg.lstsq(turn, extra, rcond=None)[0][0])
    # the check: with a per-metre term beside it (a bias of the maps' E along the way), the
    # turning term should stay (and the per-metre one be small)
    both = np.linalg.lstsq(np.column_stack([turn[:, 0], [r[6] for r in rows]]), extra, rcond=None)[0]
    for seed, k, planner, t, e_maps, e_sim, _ in rows:
        print(f"seed {seed:2d} pair {k} {planner:13s} heading change {t:5.2f} rad  maps {e_maps / 1e3:6.0f} kJ"
              f"  simulated {e_sim / 1e3:6.0f} kJ")
    print(f"turning energy: {kfit:.0f} J/rad over the {len(rows)} of {tried} routes that got through on the "
          f"procedural terrains of seeds {seeds[0]}-{seeds[-1]}"
          + (f", difficulty {difficulty[0]:g}-{difficulty[1]:g}" if difficulty else ""))
    print(f"  with a per-metre term beside it: {both[0]:.0f} J/rad and {both[1]:.0f} J/m; simulated / maps "
          f"energy {np.mean([r[5] / r[4] for r in rows]):.2f} without the term, "
          f"{np.mean([r[5] / (r[4] + kfit * r[3]) for r in rows]):.2f} with it")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--vehicle", help="vehicle description (default: the built-in forwarder)")
    ap.add_argument("--drives", type=int, default=12, help="polylines tried (12)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--terrains", action="store_true",
                    help="routes planned on procedural terrains instead (how the default was set)")
    ap.add_argument("--seeds", default="101-130", help="terrain seeds, e.g. 101-130 or 2,5,9 (101-130)")
    ap.add_argument("--difficulty", default="0.05-0.35",
                    help="LO-HI spread over the seeds in order, or 'auto' (0.05-0.35)")
    ap.add_argument("--pairs", type=int, default=4, help="start/goal pairs per terrain (4)")
    a = ap.parse_args(argv)
    trav = os.environ.get("TRAV", str(ROOT / "bin" / "trav"))
    if a.terrains:
        seeds = []
        for part in a.seeds.split(","):
            lo, _, hi = part.partition("-")
            seeds += list(range(int(lo), int(hi or lo) + 1))
        dif = None
        if a.difficulty != "auto":
            lo, _, hi = a.difficulty.partition("-")
            dif = (float(lo), float(hi or lo))
        return calibration_terrains(trav, seeds, dif, a.pairs, a.vehicle)
    veh = ["--vehicle", a.vehicle] if a.vehicle else []
    rng = np.random.default_rng(a.seed)
    rows, mass = [], None
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        subprocess.run([trav, "terrain", "synthetic", "flat", "--size", "120", "--cell", "0.1", "-o",
                        d / "flat.tif"], check=True, capture_output=True)
        for n in range(a.drives):
            pts = polyline(rng, n)
            if pts.min() < 10 or pts.max() > 110:
                continue                                  # it would leave the terrain
            np.savetxt(d / "p.csv", pts, delimiter=",", header="x,y", comments="")
            for steer in ("adaptive", "pursuit"):
                r = subprocess.run([trav, "sim", "drive", "-t", d / "flat.tif", "-p", d / "p.csv", *veh,
                                    "-v", str(SPEED), "--ramp", "2", "--steer", steer, "-q",
                                    "-o", d / "log.csv", "--summary", d / "s.json"],
                                   capture_output=True, text=True)
                if r.returncode != 0:
                    print(r.stderr, file=sys.stderr)
                    return 1
                s = json.loads((d / "s.json").read_text())
                mass = s["mass_kg"]
                if s["reached"]:
                    rows.append((steer, heading_change(pts), s["energy_J"]))
    if len(rows) < 3:
        print("measure_turn_energy: fewer than 3 drives reached their goal", file=sys.stderr)
        return 1
    kinetic = 0.5 * mass * SPEED ** 2
    turn = np.array([[r[1]] for r in rows])
    extra = np.array([r[2] - kinetic for r in rows])
    k = float(np.linalg.lstsq(turn, extra, rcond=None)[0][0])
    for steer, t, e in rows:
        print(f"{steer:9s} heading change {t:5.2f} rad  energy {e / 1e3:6.0f} kJ  "
              f"predicted {(kinetic + k * t) / 1e3:6.0f} kJ")
    print(f"turning energy: {k:.0f} J/rad over {len(rows)} drives (mass {mass:.0f} kg, "
          f"start {kinetic / 1e3:.1f} kJ)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
