"""Item 12: the compute this report stands on: datasets, training, ground
truth and the report itself, on this machine."""

from __future__ import annotations

import csv
import json
import os
import re

from common import ROOT, Section, md_table, sim_tag

TITLE = "Compute used"


def dataset_cost(ctx):
    """(wall s, vehicle-s, cores, line) from the datasets' SUMMARY.txt."""
    p = ctx.data / "SUMMARY.txt"
    if not p.exists():
        return None
    txt = p.read_text()
    m = re.search(r"this run: (\d+) s wall for (\d+) of (\d+) vehicle-s", txt)
    c = re.search(r", (\d+) cores", txt)
    d = re.search(r"DURATION=(\d+)", txt)
    if not m:
        return None
    return {"wall_s": int(m.group(1)), "vehicle_s": int(m.group(2)), "total_vehicle_s": int(m.group(3)),
            "cores": int(c.group(1)) if c else None, "duration": int(d.group(1)) if d else None}


def training_cost():
    """Seconds per epoch of the run that made the shipped weights (runs/*/log.csv)."""
    p = ROOT / "runs" / "train-default" / "log.csv"
    if not p.exists():
        return None
    with open(p) as fh:
        rows = list(csv.DictReader(fh))
    return {"epochs": len(rows), "seconds": sum(float(r["seconds"]) for r in rows)}


def truth_cost(ctx):
    tot, n = 0.0, 0
    for q in ctx.cache.glob(f"truth_*_{sim_tag()}.tif.time.json"):
        try:
            tot += float(json.loads(q.read_text())["seconds"])
            n += 1
        except (OSError, ValueError, KeyError):
            pass
    return {"maps": n, "seconds": tot}


def run(ctx) -> Section:
    cores = os.cpu_count()
    ds, tr, tt = dataset_cost(ctx), training_cost(), truth_cost(ctx)
    rows, nums = [], {"cores": cores}
    if ds:
        ch = ds["wall_s"] * (ds["cores"] or cores) / 3600
        rows.append(["datasets (`make dataset`)", f"{ds['vehicle_s']:,} simulated vehicle-s "
                     f"({ds['duration']} s per vehicle)", f"{ds['wall_s'] / 3600:.2f} h", f"{ch:.2f}"])
        nums["datasets"] = dict(ds, core_hours=ch)
    if tr:
        ch = tr["seconds"] * cores / 3600
        rows.append(["training (`make train`, the shipped weights)", f"{tr['epochs']} epochs",
                     f"{tr['seconds'] / 3600:.2f} h", f"{ch:.2f}"])
        nums["training"] = dict(tr, core_hours=ch)
    if tt["maps"]:
        ch = tt["seconds"] * cores / 3600
        rows.append(["ground-truth maps (item 3, cached)", f"{tt['maps']} maps", f"{tt['seconds'] / 3600:.2f} h",
                     f"{ch:.2f}"])
        nums["truth"] = dict(tt, core_hours=ch)
    rows.append(["this report run (items 1-11 as run now)", "see each item's time", "(below)", ""])
    body = (
        f"Wall time and core-hours on this machine ({cores} cores; core-hours = wall x cores, since every "
        "stage uses all cores). The paper does not state its compute for data or training; for the "
        "country-scale sweep it quotes 2500 CPU hours (our extrapolation is in docs/benchmarks.md).\n\n"
        + md_table(["stage", "work", "wall", "core-hours"], rows)
        + "\n\nThe report's own run time is at the end of the page. Each item states its time, and cached "
        "products (ground truth, drives) are counted only once, in the run that made them.")
    return Section(TITLE, body, nums, [])
