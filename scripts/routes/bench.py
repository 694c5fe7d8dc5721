"""Maps, start/goal pairs, planners and driven routes of the route benchmark
(docs/routes.md).  Everything goes through the CLI (`trav sweep`, `trav
plan`, `trav sim drive`) and is cached under ctx.cache, keyed by every input,
the weights and the simulator's fingerprint.
"""

from __future__ import annotations

import hashlib
import json
import re
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from common import ROOT, read_maps
from drive_common import drive, key, wtag
from item11_planning import _sim_stats

SPEED = 1.3                 # m/s: the maps' speed and the drive's target
SPEEDS = (0.5, 1.3, 2.0)    # the speed-choosing planner's maps
HEADINGS = 8
START_L = 0.5               # a start or goal needs L >= this in its best heading (maps)
PAIR_SEED = 2026            # + crc32 of the terrain's name
RISK_K, RISK_MIN_L = 2.0, 0.5
# The drive: no braked hold (the vehicle is relaxed anchored before the release; before the
# drive branch the stuck rule counted the slow windows of the start and ended some drives
# 0.25 s after a hold), a 2 s ramp.
HOLD, RAMP = 0.0, 2.0
REFUSED_RC = 3              # trav plan's exit status for a refusal (the floor leaves no route)


@dataclass
class Planner:
    name: str
    args: tuple               # trav plan options
    maps: str = "plain"       # plain | uncertainty | speeds


def _help(ctx, *cmd) -> str:
    rc, out, err = ctx.trav_try(*cmd, "--help")
    return out + err


def planners(ctx) -> list:
    """Every planner this trav has: the paper's cost, locomotion, the
    heading-aware planner, and (when `trav plan --help` offers them) the
    risk-aware and the speed-choosing planners."""
    vehicle = ROOT / "vehicles" / "forwarder.ini"
    out = [Planner("paper", ("--cost", "paper")),
           Planner("locomotion", ("--cost", "locomotion")),
           Planner("heading-aware", ("--vehicle", vehicle))]
    h = _help(ctx, "plan")
    if "--risk" in h and "--min-l" in h:
        out.append(Planner("risk-aware", ("--vehicle", vehicle, "--risk", RISK_K, "--min-l", RISK_MIN_L),
                           "uncertainty"))
    if re.search(r"--speed V\|auto", h) and "--speed-change" in h:
        # the weighted cost (time at each move's own speed + energy + wear, weights 1): the paper's
        # cost has no time term and would always pick the slowest speed
        out.append(Planner("speed-choosing", ("--vehicle", vehicle, "--cost", "weighted", "--speed", "auto",
                                              "--speed-change", "step"), "speeds"))
    return out


_DRIVE_FEATURES: dict = {}


def drive_features(ctx) -> dict:
    """What this trav's `sim drive` offers beyond the pursuit log: an
    adaptive follower, --summary, the path's speed profile."""
    if not _DRIVE_FEATURES:
        h = _help(ctx, "sim", "drive")
        _DRIVE_FEATURES.update(adaptive="adaptive" in h, summary="--summary" in h,
                               profile="speed_mps" in h or "profile" in h)
    return _DRIVE_FEATURES


def sweep(ctx, tif: Path, spacing: float, kind: str = "plain") -> Path:
    """The maps of a terrain: 8 headings at SPEED (kind plain), with the
    ensemble's std bands (uncertainty), or at SPEEDS (speeds)."""
    speeds = ",".join(f"{v:g}" for v in SPEEDS) if kind == "speeds" else f"{SPEED:g}"
    extra = ["--uncertainty"] if kind == "uncertainty" else []
    k = key(tif.name, tif.stat().st_size, spacing, speeds, kind)
    return ctx.cached(f"maps/{tif.stem}_{kind}_{spacing:g}_{wtag(ctx)}_{k}.tif",
                      lambda tmp: ctx.trav_run("sweep", "--no-tap", "--terrain", tif, "--spacing", spacing,
                                               "--headings", HEADINGS, "--speed", speeds, *extra,
                                               "--weights", ctx.weights, "--threads", ctx.threads,
                                               "-q", "-o", tmp))


def map_points(maps: Path):
    """(x, y) of the map's points (2-D arrays), the L maps (8, ny, nx) of the
    first speed, and the geotransform."""
    a, desc, gt, _ = read_maps(str(maps))
    li = [i for i, d in enumerate(desc) if d.startswith("L h=")][:HEADINGS]
    L = a[li]
    ny, nx = L.shape[1:]
    x = gt[0] + (np.arange(nx) + 0.5) * gt[1]
    y = gt[3] + (np.arange(ny) + 0.5) * gt[5]
    X, Y = np.meshgrid(x, y)
    return X, Y, L, gt


def pairs(name: str, maps: Path, n: int, d_range: tuple) -> list:
    """n start/goal pairs on a terrain (docs/routes.md, "Pairs"): seeded by
    the terrain's name; start and goal uniformly among the map points that
    have values in all 8 headings and L >= START_L in their best heading;
    the straight distance in d_range.  Nothing about the planners enters."""
    X, Y, L, _ = map_points(maps)
    ok = np.isfinite(L).all(0) & (np.where(np.isfinite(L), L, -1.0).max(0) >= START_L)
    cand = np.column_stack([X[ok], Y[ok]])
    rng = np.random.default_rng(PAIR_SEED + zlib.crc32(name.encode()))
    out = []
    for _ in range(200 * n):
        if len(out) == n or len(cand) < 2:
            break
        a, b = cand[rng.integers(len(cand))], cand[rng.integers(len(cand))]
        d = float(np.hypot(*(b - a)))
        if d_range[0] <= d <= d_range[1]:
            out.append((tuple(map(float, a)), tuple(map(float, b))))
    return out


_TRAV_SHA: dict = {}


def trav_sha(ctx) -> str:
    """A short hash of the trav executable: a rebuilt planner plans again
    (plans are cheap; drives are keyed by the route itself, so an unchanged
    route keeps its drive)."""
    if not _TRAV_SHA:
        _TRAV_SHA["sha"] = hashlib.sha1(Path(ctx.trav).read_bytes()).hexdigest()[:8]
    return _TRAV_SHA["sha"]


def plan(ctx, maps: Path, planner: Planner, a, b) -> dict:
    """One `trav plan`; cached as JSON: {"status": ok|refused|no route,
    "message", "feature" (the GeoJSON LineString feature of the route)}."""
    fa, fb = f"{a[0]:.3f},{a[1]:.3f}", f"{b[0]:.3f},{b[1]:.3f}"

    def make(tmp):
        g = tmp.with_name(tmp.stem + ".geojson")
        rc, out, err = ctx.trav_try("plan", "--maps", maps, "--from", fa, "--to", fb, *planner.args,
                                    "-o", g)
        rec = {"rc": rc, "message": err.strip()[:1000]}
        if rc == 0:
            rec["status"] = "ok"
            rec["feature"] = json.loads(g.read_text())["features"][0]
            g.unlink()
        else:
            rec["status"] = "refused" if rc == REFUSED_RC or "refus" in err.lower() else "no route"
        tmp.write_text(json.dumps(rec))
    k = key(maps.name, planner.name, [str(x) for x in planner.args], fa, fb, trav_sha(ctx))
    return json.loads(ctx.cached(f"plans/{maps.stem}_{planner.name}_{k}.json", make).read_text())


def drive_route(ctx, tif: Path, feature: dict, steer: str, max_time_s: float, name: str):
    """Drive a planned route (its speed profile when the feature has one and
    this trav drives profiles, else at SPEED): the log (drive_common.drive,
    cached; with the drive's summary when trav has --summary), the polyline
    and the time limit."""
    xy = np.asarray(feature["geometry"]["coordinates"], float)[:, :2]
    props = feature["properties"]
    length = float(props["length_m"])
    feats = drive_features(ctx)
    profile = "speed_mps" in props and feats["profile"]
    v_ref = float(np.min(props["speed_mps"][:-1])) if profile else SPEED
    tmax = HOLD + RAMP + min(max_time_s, 15.0 + 1.5 * length / v_ref)
    src = xy
    if profile:
        src = ctx.cache / "paths" / f"{name}_{key(json.dumps(feature['geometry']), props['speed_mps'])}.geojson"
        if not src.exists():
            src.parent.mkdir(parents=True, exist_ok=True)
            src.write_text(json.dumps({"type": "FeatureCollection",
                                       "features": [{"type": "Feature", "geometry": feature["geometry"],
                                                     "properties": {"speed_mps": props["speed_mps"]}}]}))
    log = drive(ctx, tif, src, None if profile else SPEED, steer=steer, hold=HOLD, ramp=RAMP, max_time=tmax,
                keep_going=False, name=name, summary=feats["summary"])
    log["profile"] = profile
    return log, xy, tmax


def dist_to_line(px, py, xy) -> np.ndarray:
    """Distance of each point (px, py) to the polyline xy (segments)."""
    p = np.column_stack([np.atleast_1d(px), np.atleast_1d(py)])
    a, b = xy[:-1], xy[1:]
    ab = b - a
    L2 = np.maximum((ab * ab).sum(1), 1e-12)
    t = np.clip(((p[:, None, :] - a[None]) * ab[None]).sum(2) / L2[None], 0, 1)
    q = a[None] + t[..., None] * ab[None]
    return np.sqrt(((p[:, None, :] - q) ** 2).sum(2)).min(1)


def route_stats(log: dict, xy: np.ndarray, props: dict, tmax: float) -> dict:
    """Per route: got through, why it stopped, predicted vs simulated time,
    energy and smallest L, largest distance off the planned line; the stop
    pose and the stall (docs/routes.md, "Per route")."""
    s = _sim_stats(log, xy, HOLD, RAMP)
    off = dist_to_line(log["x"], log["y"], xy)
    t = log["t"]
    sm = log.get("summary")
    if sm:                      # the drive's own verdict and its one definition of the route energy
        s["reached"] = bool(sm["reached"])
        why = "reached" if sm["reached"] else sm["stop"]
        if s["reached"]:
            s["e_sim"], s["t_sim"] = float(sm["energy_J"]), float(sm["time_s"])
        s["L_min_sim"] = float("nan") if sm.get("min_L") is None else float(sm["min_L"])
    elif s["reached"]:
        why = "reached"
    elif (log["stuck"] > 0).any():
        why = "stuck"
    elif t[-1] >= tmax - 0.051:
        why = "timeout"
    else:
        why = "ended (overturn or terrain edge)"
    # the stall: the last time the vehicle drove at half the target speed or more
    fast = np.flatnonzero(log["speed"] >= 0.5 * SPEED)
    i_stall = int(fast[-1]) if len(fast) else 0
    t_stall = float(t[i_stall])
    before = (t >= t_stall - 4.0) & (t <= t_stall)
    e_pred, t_pred = float(props["energy_J"]), float(props["time_s"])
    out = {"reached": bool(s["reached"]), "stop_reason": why,
           "time_pred_s": t_pred, "time_sim_s": s["t_sim"],
           "energy_pred_J": e_pred, "energy_sim_J": s["e_sim"],
           "energy_sim_positive_power_J": s["e_sim_pos"],
           "min_L_pred": float(props["min_L"]), "min_L_sim": s["L_min_sim"],
           "max_offline_m": float(off.max()), "length_m": float(props["length_m"]),
           "turns": int(props.get("turns", 0)),
           "driven_s": float(t[-1] - HOLD), "speed_profile_driven": bool(log.get("profile", False))}
    if sm:
        out["summary"] = {k: sm.get(k) for k in ("stop", "t_s", "distance_m", "energy_J", "positive_work_J",
                                                  "min_L", "offline_max_m", "waist_max_last5s_rad",
                                                  "steer_rate_last5s_rad_s", "first_stuck_t_s")}
    if not s["reached"]:
        out.update(stop_x=float(log["x"][-1]), stop_y=float(log["y"][-1]),
                   stop_heading_deg=float(np.degrees(log["heading"][i_stall])),
                   stall_t=t_stall,
                   steer_before_deg=float(np.degrees(np.max(np.abs(log["waist"][before])))),
                   offline_before_m=float(off[(t >= t_stall - 10.0)].max()),
                   offline_stop_m=float(off[-1]))
    return out
