#!/usr/bin/env python3
"""Measure a vehicle's turning energy on level ground: the route energy's
turning term of `trav plan` (trav_plan_params.turn_j_per_rad, docs/planning.md
"The turns' energy").

    scripts/measure_turn_energy.py [--vehicle F.ini] [--drives N] [--seed S]

Random polylines of 45- and 90-degree turns between 5-15 m straights (about
70 m each) are driven on a flat 120 m terrain at 1.3 m/s by both followers
(`trav sim drive --steer adaptive|pursuit`, a 2 s ramp); for the drives that
reach their goal, the route energy (the drive's summary) minus the start's
kinetic energy 1/2 m v^2 is regressed on the polyline's heading change (the
total variation of the heading of 6 m chords, as trav plan measures it). On
level ground a straight drive costs nothing else (no rolling resistance), so
the slope is the energy per radian the turns cost. Prints the drives and the
coefficient (J/rad). The built-in forwarder gave 65.5 kJ/rad (seed 1: 13
drives reached their goal, about 10 s), the value trav plan uses, rounded
(TRAV_VEHICLE_TURN_J_PER_RAD).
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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--vehicle", help="vehicle description (default: the built-in forwarder)")
    ap.add_argument("--drives", type=int, default=12, help="polylines tried (12)")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args(argv)
    trav = os.environ.get("TRAV", str(ROOT / "bin" / "trav"))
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
