"""Helpers shared by the report items that drive the simulator along a path
and compare with the model along the same poses (items 5, 6, 11), and that
read terrains into the Python package (items 7, 9).

Additive only: common.py stays the lead's.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np

from common import ReportError, drive_tag, read_maps, sim_tag

LOG_COLS = ("t", "x", "y", "z", "heading", "speed", "waist", "s", "L", "E", "A", "power", "stuck")


def heightmap(tif: str | Path):
    """A GeoTIFF terrain (trav's, or a real one) as a libtrav.HeightMap on the
    grid trav itself uses (heights at the pixel centres)."""
    import libtrav
    a, _, gt, _ = read_maps(str(tif))
    if gt is None:
        raise ReportError(f"{tif}: no georeference")
    return libtrav.HeightMap.from_transform(np.ascontiguousarray(a[0], np.float32), gt)


def key(*parts) -> str:
    """A short stable hash of the inputs, for cache file names."""
    return hashlib.sha1(repr(parts).encode()).hexdigest()[:10]


def drive(ctx, terrain, pts, speed: float | None, steer: str = "pursuit", hold: float = 1.0,
          ramp: float = 2.0, max_time: float = 0.0, keep_going: bool = True, name: str = "drive",
          summary: bool = False):
    """`trav sim drive` along the polyline pts ((n, 2) map metres) or a path
    file; the CSV log is cached under ctx.cache/drives/, keyed by every input.
    speed None: no --speed (the path file's speed profile is driven).
    summary: also `--summary` (a trav that has it), cached beside the log
    and returned as the log's "summary" entry (a dict)."""
    if isinstance(pts, (str, Path)):
        src = Path(pts).read_bytes()
    else:
        src = "\n".join(f"{x:.4f},{y:.4f}" for x, y in np.asarray(pts, float)).encode()
    parts = (str(terrain), Path(terrain).stat().st_size, hashlib.sha1(src).hexdigest(), speed, steer,
             hold, ramp, max_time, keep_going, drive_tag())
    k = key(*parts, "summary") if summary else key(*parts)

    def make(tmp):
        pfile = tmp.with_name(tmp.stem + ".path" + (".geojson" if src.lstrip()[:1] == b"{" else ".csv"))
        pfile.write_bytes(src)
        args = ["sim", "drive", "--terrain", terrain, "--path", pfile, *(["--speed", speed] if speed else []),
                "--steer", steer, "--hold", hold, "--ramp", ramp, "-o", tmp, "-q"]
        if max_time > 0:
            args += ["--max-time", max_time]
        if keep_going:
            args.append("--keep-going")
        if summary:
            args += ["--summary", tmp.with_name(tmp.name + ".summary.json")]
        ctx.trav_run(*args)
        pfile.unlink()
        if summary:
            os.replace(tmp.with_name(tmp.name + ".summary.json"),
                       tmp.with_name(tmp.name.replace(".part", "") + ".summary.json"))
    p = ctx.cached(f"drives/{name}_{k}.csv", make)
    log = read_log(p)
    if summary:
        log["summary"] = json.loads(p.with_name(p.name + ".summary.json").read_text())
    return log


def read_log(path) -> dict:
    """A `trav sim drive` log as a dict of float arrays (LOG_COLS, and any
    further column a newer log has, e.g. energy_J)."""
    a = np.genfromtxt(path, delimiter=",", names=True)
    a = np.atleast_1d(a)
    return {c: np.asarray(a[c], float) for c in (*LOG_COLS, *(n for n in a.dtype.names if n not in LOG_COLS))}


def predict(hm, net, x, y, heading, speed, batch: int = 4096, threads: int = 0) -> np.ndarray:
    """Model L, E, A (n, 3) at the poses, clamped to [0, 1] as trav sweep does;
    NaN where the 10 x 5 m patch leaves the terrain."""
    import libtrav
    poses = np.column_stack([x, y, heading]).astype(np.float64)
    sp = np.broadcast_to(np.asarray(speed, np.float32), (len(poses),))
    out = np.full((len(poses), 3), np.nan, np.float32)
    buf = np.empty((min(batch, max(len(poses), 1)), 64, 32), np.float32)
    for a in range(0, len(poses), batch):
        b = min(a + batch, len(poses))
        p, ok = libtrav.sample_patches(hm, poses[a:b], out=buf[:b - a], threads=threads)
        if ok.any():
            y_ = net.predict(p[ok], np.ascontiguousarray(sp[a:b][ok]), threads=threads)
            out[a:b][ok] = np.clip(y_, 0.0, 1.0)
    return out


def judged(log: dict, hold: float, ramp: float) -> np.ndarray:
    """Rows whose window starts after the hold and the speed ramp (the target
    is constant over the window) and that have L, E, A."""
    t0 = hold + ramp
    return (log["t"] >= t0 - 1e-9) & np.isfinite(log["L"]) & np.isfinite(log["E"]) & np.isfinite(log["A"])


def mae(a, b) -> float:
    m = np.isfinite(a) & np.isfinite(b)
    return float(np.mean(np.abs(a[m] - b[m]))) if m.any() else float("nan")


def fmt(x, nd=2) -> str:
    return "-" if x is None or not np.isfinite(x) else f"{x:.{nd}f}"


def wtag(ctx) -> str:
    """A short hash of the weights file, for the names of cached sweeps."""
    h = hashlib.sha1()
    with open(ctx.weights, "rb") as fh:
        for b in iter(lambda: fh.read(1 << 20), b""):
            h.update(b)
    return h.hexdigest()[:8]
