"""Automatic diagnosis of a route that did not get through (docs/routes.md,
"Diagnosis").

For every stop, `trav sim truth` (run-up, the steady-driving protocol) is
simulated at the stop pose and heading, and at the four map points around
it, on small crops of the terrain laid so that the truth grid passes through
those points; the truth is compared with the maps there and the stop is
classified by classify() (pure: unit-tested on synthetic inputs in
python/tests/test_routes_classify.py).
"""

from __future__ import annotations

import math

import numpy as np

from common import read_maps, sim_tag
from drive_common import key

L_POOR = 0.5        # L below this is poor locomotion (maps and truth)
OFFLINE_M = 2.5     # off-line: the joint farther than this from the planned line (half the patch width)
TURN_DEG = 20.0     # turning: |articulation| at least this in the 4 s before the stall (limit 42 deg)
CROP_R = 5.8        # m of terrain kept around the point and its run-up start (the patch's half diagonal is 5.6 m)
RUNUP_M = 6.0       # trav sim truth's default run-up
VEHICLE_M = 9.3     # the forwarder's length: trav sim truth refuses a smaller terrain

CLASSES = ("model error", "between map points", "off-line", "turning", "planned on poor ground",
           "unexplained", "no truth")


def classify(d: dict) -> tuple[str, list]:
    """The class of one stop and every rule that holds (flags).

    d: map_L_stop (the maps' L at the stop pose and heading, interpolated),
    truth_L_stop (the truth's L there, NaN if none), truth_L_around (the
    truth's L at the map points around the stop, NaN where none),
    offline_m (largest distance off the planned line in the 10 s before the
    stall), steer_deg (largest |articulation| in the 4 s before the stall).

    Rules, the first that holds is the class:
      1. the truth at the stop is poor where the maps say good:
         between map points  if the truth is good at every surrounding map
                             point that has a value (at least one): the
                             maps' points were right, the ground between them
                             is not (the spacing);
         model error         otherwise;
      2. off-line            the follower left the line by more than OFFLINE_M;
      3. turning             it steered by TURN_DEG or more before the stall;
      4. planned on poor ground  the maps said poor at the stop (the planner
                             accepted it, the maps were right);
      5. no truth            the truth has no value at the stop;
      6. unexplained         the truth and the maps say good, on the line,
                             driving straight: the stop comes from the
                             drive's own history (speed lost before, the
                             approach), which a 1 s window does not see.
    """
    m, tr = d["map_L_stop"], d["truth_L_stop"]
    around = np.asarray(d.get("truth_L_around", []), float)
    around = around[np.isfinite(around)]
    flags = []
    map_good = np.isfinite(m) and m >= L_POOR
    truth_poor = np.isfinite(tr) and tr < L_POOR
    if truth_poor and map_good:
        flags.append("between map points" if len(around) and (around >= L_POOR).all() else "model error")
    if d["offline_m"] > OFFLINE_M:
        flags.append("off-line")
    if d["steer_deg"] >= TURN_DEG:
        flags.append("turning")
    if np.isfinite(m) and m < L_POOR:
        flags.append("planned on poor ground")
    if not np.isfinite(tr):
        flags.append("no truth")
    cls = flags[0] if flags else "unexplained"
    return cls, flags


def map_L_at(maps, x: float, y: float, heading_deg: float) -> tuple[float, list]:
    """The maps' L at (x, y) and a heading: bilinear between the 4 map points
    around it, linear between the two neighbouring 45-degree headings; and
    the 4 points [(x, y, L at the heading)]."""
    a, desc, gt, _ = read_maps(str(maps))
    L = np.stack([a[desc.index(f"L h={45 * k}deg v=1.30")] for k in range(8)])
    s = gt[1]
    fx = (x - gt[0]) / s - 0.5
    fy = (gt[3] - y) / s - 0.5
    i0, j0 = int(math.floor(fx)), int(math.floor(fy))
    u, v = fx - i0, fy - j0
    h = (heading_deg % 360) / 45.0
    k0 = int(math.floor(h)) % 8
    w = h - math.floor(h)
    pts, val, wsum = [], 0.0, 0.0
    for dj in (0, 1):
        for di in (0, 1):
            i, j = i0 + di, j0 + dj
            if 0 <= i < L.shape[2] and 0 <= j < L.shape[1]:
                lv = (1 - w) * L[k0, j, i] + w * L[(k0 + 1) % 8, j, i]
            else:
                lv = float("nan")
            pts.append((gt[0] + (i + 0.5) * s, gt[3] - (j + 0.5) * s, float(lv)))
            wt = (u if di else 1 - u) * (v if dj else 1 - v)
            if np.isfinite(lv):
                val += wt * lv
                wsum += wt
    return (val / wsum if wsum > 0 else float("nan")), pts


def _crop_box(points, heading_deg):
    """The terrain kept for the truth at points: discs of CROP_R around each
    point and around its run-up start."""
    h = math.radians(heading_deg)
    xs, ys = [], []
    for x, y in points:
        for r in (0.0, RUNUP_M):
            xs += [x - r * math.cos(h)]
            ys += [y - r * math.sin(h)]
    return min(xs) - CROP_R, max(xs) + CROP_R, min(ys) - CROP_R, max(ys) + CROP_R


def truth_at(ctx, tif, points, anchor, spacing: float, heading_deg: float, start: str, name: str):
    """`trav sim truth` on a crop of tif laid so that its grid (spacing)
    passes through anchor; the truth's L at each of points (NaN where none)."""
    from terrains import crop, node_extent
    x0, x1, y0, y1, cell = node_extent(tif)
    # snap the anchor to a node, then lay the crop's first node (k + 1/2) spacings west / north of it
    ax = x0 + round((anchor[0] - x0) / cell) * cell
    ay = y1 - round((y1 - anchor[1]) / cell) * cell
    bx0, bx1, by0, by1 = _crop_box(points, heading_deg)
    kx = math.ceil((ax - bx0) / spacing - 0.5)
    ky = math.ceil((by1 - ay) / spacing - 0.5)
    kx = min(kx, math.floor((ax - x0) / spacing - 0.5 + 1e-9))      # the crop starts on the terrain
    ky = min(ky, math.floor((y1 - ay) / spacing - 0.5 + 1e-9))
    if kx < 0 or ky < 0:
        return [float("nan")] * len(points)
    cx0, cy1 = ax - (kx + 0.5) * spacing, ay + (ky + 0.5) * spacing
    if min(min(bx1, x1) - cx0, cy1 - max(by0, y0)) < VEHICLE_M + 0.5:
        return [float("nan")] * len(points)      # at the terrain's edge: the vehicle does not fit
    k = key(tif.name, tif.stat().st_size, round(ax, 3), round(ay, 3), round(heading_deg, 1), spacing, start, CROP_R,
            [tuple(round(c, 2) for c in p) for p in points], sim_tag())

    def make(tmp):
        c = tmp.with_name(tmp.stem + ".terrain.tif")
        crop(tif, c, cx0 - cell / 4, bx1, by0, cy1 + cell / 4)
        ctx.trav_run("sim", "truth", "--no-tap", "--terrain", c, "--heading", f"{heading_deg:.2f}", "--speed", 1.3,
                     "--spacing", spacing, "--start", start, "--threads", 1, "-q", "-o", tmp)
        c.unlink()
    tr = ctx.cached(f"truth/{name}_{k}.tif", make)
    a, desc, gt, _ = read_maps(str(tr))
    Lt = a[desc.index("L")] if "L" in desc else a[0]
    out = []
    for x, y in points:
        i = int(math.floor((x - gt[0]) / gt[1]))
        j = int(math.floor((gt[3] - y) / -gt[5]))
        ok = 0 <= i < Lt.shape[1] and 0 <= j < Lt.shape[0]
        out.append(float(Lt[j, i]) if ok else float("nan"))
    return out


def diagnose(ctx, tif, maps, spacing: float, r: dict, name: str) -> dict:
    """The diagnosis of one stop (r: bench.route_stats of a route that did
    not get through): the truth and the maps at the stop and around it, and
    the class.  The truth is run-up's, or rest's (a start from standstill at
    the pose) where run-up has no value at the stop (its straight run-up got
    stuck or drifted before the point); the map points around take the
    stop's protocol."""
    x, y, h = r["stop_x"], r["stop_y"], r["stop_heading_deg"]
    m_stop, around = map_L_at(maps, x, y, h)
    protocol = "run-up"
    t_stop = truth_at(ctx, tif, [(x, y)], (x, y), spacing, h, "run-up", name + "_stop")[0]
    if not np.isfinite(t_stop):      # no run-up value (its straight run-up failed before): from rest
        protocol = "rest"
        t_stop = truth_at(ctx, tif, [(x, y)], (x, y), spacing, h, "rest", name + "_stop")[0]
    pts = [(px, py) for px, py, _ in around]
    t_around = truth_at(ctx, tif, pts, pts[0], spacing, h, protocol, name + "_around")   # the stop's protocol
    d = {"map_L_stop": m_stop, "truth_L_stop": t_stop, "truth_protocol": protocol,
         "map_L_around": [p[2] for p in around], "truth_L_around": t_around,
         "around_xy": pts, "offline_m": r["offline_before_m"], "steer_deg": r["steer_before_deg"]}
    d["class"], d["flags"] = classify(d)
    return d
