#!/usr/bin/env python3
"""`make routes`: the route benchmark (docs/routes.md, issue 22).

    python scripts/routes/routes.py            # the full benchmark -> docs/routes.md, docs/routes.json
    python scripts/routes/routes.py --quick    # a tiny one -> out/routes-quick/ (tests/cli/test_routes_quick.sh)

Terrains of several kinds (scripts/routes/terrains.py) are swept at 1.3 m/s in
8 headings; seeded start/goal pairs are planned by every planner trav has and
each route is driven by `trav sim drive`; every stop is diagnosed by
`trav sim truth` at the stop (scripts/routes/diagnose.py).  Every product is
cached in out/routes-cache/ (out/routes-quick/cache/), keyed by its inputs,
the weights and the simulator's fingerprint, so an interrupted run goes on
where it stopped.  A build without the simulator skips (exit 0, a message).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE), str(HERE.parent / "report")]
from common import ROOT, Ctx, md_table, drive_tag, plt, sim_tag, write_json  # noqa: E402

sys.path.insert(0, str(ROOT / "python"))

import numpy as np  # noqa: E402

import bench  # noqa: E402
import diagnose as dg  # noqa: E402
import terrains as tr  # noqa: E402

E_MIN_J = 50e3          # energy and time ratios over the routes predicted to need at least this


def has_simulator(trav) -> bool:
    r = subprocess.run([str(trav), "--version"], capture_output=True, text=True)
    feats = [ln for ln in r.stdout.splitlines() if ln.startswith("features:")]
    return bool(feats) and "bullet" in feats[0].split()


def run_terrain(ctx, t, tif, spacing, plist, followers, max_time_s, log):
    """Plan, drive and diagnose every pair of one terrain: a list of route records."""
    maps = {"plain": bench.sweep(ctx, tif, spacing)}
    for p in plist:
        if p.maps not in maps:
            maps[p.maps] = bench.sweep(ctx, tif, spacing, p.maps)
    prs = bench.pairs(t.name, maps["plain"], t.n_pairs, t.d_range)
    recs = []
    for k, (a, b) in enumerate(prs):
        for p in plist:
            pl = bench.plan(ctx, maps[p.maps], p, a, b)
            base = {"terrain": t.name, "kind": t.kind, "pair": k, "start": a, "goal": b,
                    "planner": p.name, "plan": pl["status"]}
            if pl["status"] != "ok":
                for f in followers:
                    recs.append({**base, "follower": f, "plan_message": pl["message"]})
                continue
            for f in followers:
                # cache names without the planner: planners that agree share the drive and the truth
                lg, xy, tmax = bench.drive_route(ctx, tif, pl["feature"], f, max_time_s, f"{t.name}_{f}")
                r = {**base, "follower": f, **bench.route_stats(lg, xy, pl["feature"]["properties"], tmax)}
                if not r["reached"]:
                    r["diagnosis"] = dg.diagnose(ctx, tif, maps["plain"], spacing, r, f"{t.name}_{f}")
                    # named by the route: planners that plan the same route share the picture
                    r["figure"] = figure(ctx, tif, maps["plain"], xy, lg, r,
                                         f"{t.name}_{k}_{f}_{bench.key(xy.round(3).tolist())}")
                recs.append(r)
        log(f"{t.name}: pair {k + 1}/{len(prs)} done")
    return recs, len(prs)


def figure(ctx, tif, maps, xy, lg, r, name) -> str:
    """The route, the driven track, the stop and the maps' L around it (the
    heading nearest the stop's), with the truth at the stop."""
    f = ctx.fig(f"{name}.png")
    if f.exists():
        return ctx.rel(f)
    X, Y, L, gt = bench.map_points(maps)
    k = int(round((r["stop_heading_deg"] % 360) / 45.0)) % 8
    p = plt()
    fig, axs = p.subplots(1, 2, figsize=(8.0, 3.7))
    ext = (gt[0], gt[0] + gt[1] * L.shape[2], gt[3] + gt[5] * L.shape[1], gt[3])
    d = r["diagnosis"]
    for ax, zoom in zip(axs, (False, True)):
        im = ax.imshow(L[k], extent=ext, origin="upper", cmap="RdYlGn", vmin=0, vmax=1,
                       interpolation="nearest")
        ax.plot(xy[:, 0], xy[:, 1], "-", color="tab:blue", lw=1.4, label="planned")
        ax.plot(lg["x"], lg["y"], "-", color="black", lw=0.8, label="driven")
        ax.plot([r["stop_x"]], [r["stop_y"]], "x", color="magenta", ms=10, mew=2, label="stop")
        ax.plot(xy[0, 0], xy[0, 1], "o", color="tab:blue", ms=5)
        ax.plot(xy[-1, 0], xy[-1, 1], "s", color="tab:blue", ms=5)
        if zoom:
            ax.set_xlim(r["stop_x"] - 12, r["stop_x"] + 12)
            ax.set_ylim(r["stop_y"] - 12, r["stop_y"] + 12)
            for (px, py), tv in zip(d["around_xy"], d["truth_L_around"]):
                ax.plot(px, py, ".", color="white", ms=6)
                ax.text(px, py, f" {tv:.2f}" if np.isfinite(tv) else " -", fontsize=6, color="white")
            ax.set_title(f"truth L at the stop {d['truth_L_stop']:.2f} ({d['truth_protocol']}), "
                         f"maps {d['map_L_stop']:.2f}: {d['class']}", fontsize=7)
        else:
            ax.legend(fontsize=6, loc="lower right")
            ax.set_title(f"{r['terrain']} pair {r['pair']}, {r['follower']}: {r['stop_reason']}", fontsize=7)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=6)
    p.colorbar(im, ax=axs, shrink=0.8, label=f"maps' L, heading {45 * k} deg, {bench.SPEED} m/s")
    fig.savefig(f, dpi=64)
    p.close(fig)
    return ctx.rel(f)


def _mean(v):
    v = [x for x in v if x is not None and np.isfinite(x)]
    return (float(np.mean(v)), len(v)) if v else (float("nan"), 0)


def summary(recs, plist, followers) -> list:
    """One row per planner and follower (docs/routes.md's table)."""
    rows = []
    for p in plist:
        for f in followers:
            rs = [r for r in recs if r["planner"] == p.name and r["follower"] == f]
            driven = [r for r in rs if r["plan"] == "ok"]
            ok = [r for r in driven if r["reached"]]
            big = [r for r in ok if r["energy_pred_J"] >= E_MIN_J]
            er = _mean([r["energy_sim_J"] / r["energy_pred_J"] for r in big])
            trt = _mean([r["time_sim_s"] / r["time_pred_s"] for r in big])
            cls = {c: sum(1 for r in driven if not r["reached"] and r["diagnosis"]["class"] == c)
                   for c in dg.CLASSES}
            rows.append({"planner": p.name, "follower": f, "pairs": len(rs), "routes": len(driven),
                         "got_through": len(ok),
                         "got_through_pct": 100.0 * len(ok) / len(driven) if driven else float("nan"),
                         "refused": sum(r["plan"] == "refused" for r in rs),
                         "no_route": sum(r["plan"] == "no route" for r in rs),
                         "failures": len(driven) - len(ok), "by_class": cls,
                         "energy_ratio_mean": er[0], "time_ratio_mean": trt[0], "ratio_routes": er[1],
                         "max_offline_m": max((r["max_offline_m"] for r in driven), default=float("nan"))})
    return rows


def by_kind(recs, plist, followers) -> tuple:
    """Got through / routes per planner, follower and terrain kind."""
    kinds = sorted({r["kind"] for r in recs})
    rows = []
    for p in plist:
        for f in followers:
            row = [p.name, f]
            for k in kinds:
                d = [r for r in recs if r["planner"] == p.name and r["follower"] == f and r["kind"] == k
                     and r["plan"] == "ok"]
                row.append(f"{sum(r['reached'] for r in d)} / {len(d)}")
            rows.append(row)
    return kinds, rows


def cost_of_safety(recs, followers, safe="risk-aware", base="heading-aware") -> list:
    """On the pairs both planners' routes got through: the safe route's
    simulated time and energy over the base route's."""
    out = []
    for f in followers:
        idx = {(r["terrain"], r["pair"]): r for r in recs if r["planner"] == base and r["follower"] == f}
        t, e = [], []
        for r in recs:
            if r["planner"] != safe or r["follower"] != f or r["plan"] != "ok" or not r["reached"]:
                continue
            b = idx.get((r["terrain"], r["pair"]))
            if b and b["plan"] == "ok" and b["reached"]:
                t.append(r["time_sim_s"] / b["time_sim_s"])
                if b["energy_sim_J"] > 0:
                    e.append(r["energy_sim_J"] / b["energy_sim_J"])
        out.append({"follower": f, "pairs": len(t), "time_ratio_mean": _mean(t)[0],
                    "time_ratio_max": max(t) if t else float("nan"), "energy_ratio_mean": _mean(e)[0]})
    return out


def fmt(x, nd=2):
    return "-" if x is None or not np.isfinite(x) else f"{x:.{nd}f}"


def write_markdown(ctx, path, terr, recs, rows, meta):
    L = ["# Route benchmark (`make routes`)", "",
         "Generated by `scripts/routes/routes.py`" + (" (QUICK: numbers mean nothing)" if ctx.quick else "")
         + f" on {meta['made']}, commit `{meta['commit']}`, simulator fingerprint `{meta['simulator']}` "
         + f"(steered drive `{meta.get('drive_fingerprint', '?')}`), "
         f"weights `{meta['weights_file']}` (sha1 {meta['weights']}). Nothing here is written by hand; the "
         "rules are in the scripts' docstrings and summarised below. Per-route records: "
         f"[{os.path.basename(meta['json'])}]({os.path.basename(meta['json'])}).", "",
         "## Terrains", "",
         md_table(["terrain", "kind", "what", "pairs", "straight distance (m)"],
                  [[t.name, t.kind, t.what, n, f"{t.d_range[0]:g}-{t.d_range[1]:g}"] for t, n in terr]), "",
         f"Maps: `trav sweep` with the default weights, {bench.HEADINGS} headings, {bench.SPEED} m/s, spacing "
         f"{meta['spacing']:g} m over the whole terrain" + (", and the ensemble's std bands for the risk-aware "
         "planner" if any(p == "risk-aware" for p in meta["planners"]) else "") + ".", "",
         "## Pairs", "",
         f"Per terrain, seeded by {bench.PAIR_SEED} + CRC-32 of its name: start and goal drawn uniformly among "
         f"the map points that have values in all {bench.HEADINGS} headings and L >= {bench.START_L} in their best "
         "heading, kept when the straight distance lies in the terrain's range (the table; the 50 m terrains "
         "cannot hold 40 m pairs inside their maps), until the terrain's number of pairs. The rule reads the "
         "maps only, never a planner's output; every planner gets the same pairs.", "",
         "## Planners and drives", "",
         "Planners: " + ", ".join(f"{p} (`trav plan {' '.join(str(a) for a in meta['planner_args'][p])}`)"
                                  .replace(str(ROOT) + "/", "") for p in meta["planners"]) + ". "
         "A planner that exits with the refusal status (or says it refuses) *refused* the pair; any other "
         "error is *no route*; neither is a driven route. Followers: " + ", ".join(meta["followers"]) +
         f". Each route is driven by `trav sim drive --steer FOLLOWER` at {bench.SPEED} m/s ("
         + ("the planned speed profile where the route has one: `properties.speed_mps`, no `--speed`"
            if meta["drive"]["profile"] else "also the speed-choosing planner's routes: this trav's drive has "
            "no speed profile") + f"), no braked hold, a {bench.RAMP:g} s ramp, stopped by the stuck rule; "
         f"time limit {bench.HOLD + bench.RAMP:g} s + min({meta['max_time_s']:g}, 15 + 1.5 length / v) s (v the "
         "slowest planned speed). "
         + ("Got through, the stop and its reason, the simulated time, energy and smallest L are the drive's "
            "`--summary` ([driving.md](driving.md)): got through = the goal reached; energy = the route energy "
            "of driving.md's one definition (the motor work per 1 s window from the brake release, negative "
            "windows 0), the quantity `trav plan` predicts as sum E E0 l plus the turns (31 kJ per radian of heading change, planning.md). "
            if meta["drive"]["summary"] else
            "Got through: the drive ended within 2 m of the goal; simulated energy: the motor work per 1 s "
            "window, negative windows as 0 (as E counts it; report item 11). ")
         + "Predicted: `trav plan`'s time_s and energy_J. Ratios over the routes got through with a predicted "
         f"energy of at least {E_MIN_J / 1e3:.0f} kJ. Off-line: the largest distance of the logged joint "
         "position from the planned polyline (segments).", "",
         "## Summary", "",
         md_table(["planner", "follower", "pairs", "routes", "got through", "refused", "no route", "failures",
                   *[f"… {c}" for c in dg.CLASSES], "energy sim/pred", "time sim/pred", "(routes)",
                   "max off-line (m)"],
                  [[r["planner"], r["follower"], r["pairs"], r["routes"],
                    f"{r['got_through']} ({fmt(r['got_through_pct'], 0)} %)", r["refused"], r["no_route"],
                    r["failures"], *[r["by_class"][c] for c in dg.CLASSES], fmt(r["energy_ratio_mean"]),
                    fmt(r["time_ratio_mean"]), r["ratio_routes"], fmt(r["max_offline_m"], 1)] for r in rows]), ""]
    counts = {c: sum(r["by_class"][c] for r in rows) for c in dg.CLASSES}
    kinds, krows = by_kind(recs, meta["plist"], meta["followers"])
    L += ["Stops by class, all planners: " + ", ".join(f"{c} {n}" for c, n in counts.items()) + ".", "",
          "Got through / routes by terrain kind:", "",
          md_table(["planner", "follower", *kinds], krows), ""]
    if "risk-aware" in meta["planners"]:
        L += ["The cost of safety: on the pairs where both the risk-aware and the heading-aware (risk-neutral, "
              "the same turning radius) routes got through, the risk-aware route's simulated time and energy "
              "over the heading-aware one's: " + "; ".join(
                  f"{c['follower']}: {c['pairs']} pairs, time x{fmt(c['time_ratio_mean'])} (largest "
                  f"x{fmt(c['time_ratio_max'])}), energy x{fmt(c['energy_ratio_mean'])}"
                  for c in meta["safety"]) + ".", ""]
    ok = [r["max_offline_m"] for r in recs if r.get("plan") == "ok" and r["reached"]]
    if ok:
        L += [f"Largest off-line distance on the routes that got through: median {np.median(ok):.1f} m, 95th "
              f"percentile {np.percentile(ok, 95):.1f} m, largest {max(ok):.1f} m (the off-line class's "
              f"threshold is {dg.OFFLINE_M} m, half the 10 x 5 m patch's width).", ""]
    L += ["## Diagnosis", "",
          "For every stop, `trav sim truth` (run-up, the steady-driving protocol; `rest` where the run-up "
          "gives no value at the stop) at the stop pose (the last logged position, snapped to the terrain's "
          "cell) and its heading at the stall (the last time the vehicle drove at half the target speed), "
          "on a crop of the terrain laid so that the truth grid passes through the stop; and at the four map "
          "points around the stop, at the same heading. The maps' L at the stop: bilinear between the four "
          "points, linear between the two neighbouring headings. Rules, the first that holds is the class "
          f"(thresholds: poor = L < {dg.L_POOR}, off-line = more than {dg.OFFLINE_M} m from the planned line in "
          f"the 10 s before the stall, turning = |articulation| >= {dg.TURN_DEG:g} deg in the 4 s before it; the "
          "forwarder's limit is 42 deg):", "",
          "1. the truth at the stop is poor where the maps say good: **between map points** when the truth is "
          "good at every surrounding map point with a value (the spacing), else **model error**;",
          "2. **off-line**: the follower left the planned line;",
          "3. **turning**: the vehicle was steering hard (the network's windows are straight drives);",
          "4. **planned on poor ground**: the maps said poor at the stop and the planner went there;",
          "5. **no truth**: no truth value at the stop (neither protocol);",
          "6. **unexplained**: truth and maps say good, on the line, straight: the drive's history (speed lost "
          "before the stop), which one 1 s window does not see.", "",
          "## Failures", ""]
    fails = [r for r in recs if r.get("plan") == "ok" and not r["reached"]]
    # one picture of each class first, then every stop in a table with its picture
    shown = {}
    for r in fails:
        shown.setdefault(r["diagnosis"]["class"], r)
    for c, r in shown.items():
        L += [f"**{c}** ({r['terrain']} pair {r['pair']}, {r['planner']} / {r['follower']}):", "",
              f"![{c}: {r['terrain']} pair {r['pair']} {r['planner']} {r['follower']}]({r['figure']})", ""]
    L.append(md_table(["terrain", "pair", "planner", "follower", "stop", "maps L", "truth L", "truth around",
                       "off-line (m)", "steer (deg)", "class", "also", "picture"],
                      [[r["terrain"], r["pair"], r["planner"], r["follower"], r["stop_reason"],
                        fmt(r["diagnosis"]["map_L_stop"]), fmt(r["diagnosis"]["truth_L_stop"]) +
                        ("" if r["diagnosis"]["truth_protocol"] == "run-up" else " (rest)"),
                        " ".join(fmt(v) for v in r["diagnosis"]["truth_L_around"]),
                        fmt(r["offline_before_m"], 1), fmt(r["steer_before_deg"], 0), r["diagnosis"]["class"],
                        ", ".join(r["diagnosis"]["flags"][1:]), f"[png]({r['figure']})"] for r in fails])
             if fails else "None.")
    L += ["", "Every route's record (the plan, the drive's summary, the stats above, the diagnosis): "
          f"[{os.path.basename(meta['json'])}]({os.path.basename(meta['json'])}).", "",
          f"Run time: {meta['seconds']:.0f} s ({meta['threads']} thread(s)) with the cache as it was; making "
          f"every product in the cache took {meta['made_s']:.0f} s ({meta['made_s'] / 60:.1f} min, one thread).", ""]
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text("\n".join(L))
    os.replace(tmp, path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="the tiny version (out/routes-quick/)")
    ap.add_argument("--out", help="directory of routes.md (docs/, or out/routes-quick/ with --quick)")
    ap.add_argument("--threads", type=int, default=1, help="threads of the sweeps (1)")
    ap.add_argument("--spacing", type=float, help="map spacing (1 m; 2 m with --quick)")
    ap.add_argument("--max-time", type=float, default=120.0, help="largest drive time after the ramp, s")
    a = ap.parse_args(argv)
    quick = a.quick or os.environ.get("QUICK", "0") not in ("", "0")
    weights = Path(os.environ.get("WEIGHTS", ROOT / "weights" / "trav-default.trvw"))
    if quick:
        out = Path(a.out or ROOT / "out" / "routes-quick")
        ctx = Ctx(out=out, img=out / "img", cache=out / "cache", data=out, weights=weights, quick=True,
                  threads=a.threads)
    else:
        out = Path(a.out or ROOT / "docs")
        ctx = Ctx(out=out, img=out / "img" / "routes", cache=ROOT / "out" / "routes-cache", data=out,
                  weights=weights, quick=False, threads=a.threads)
    if not ctx.trav.exists():
        print(f"routes: {ctx.trav} is missing (run make first)", file=sys.stderr)
        return 1
    if not has_simulator(ctx.trav):
        print("routes: skipped: this trav was built without the simulator (WITH_BULLET=0; "
              "`trav --version` lists no bullet): routes are judged by driving them", file=sys.stderr)
        return 0
    for d in (ctx.out, ctx.img, ctx.cache):
        d.mkdir(parents=True, exist_ok=True)
    spacing = a.spacing or (2.0 if quick else 1.0)
    max_time = 20.0 if quick else a.max_time
    t0 = time.perf_counter()

    def log(msg):
        print(f"[routes {time.perf_counter() - t0:6.0f} s] {msg}", file=sys.stderr, flush=True)

    plist = bench.planners(ctx)
    feats = bench.drive_features(ctx)
    followers = ["pursuit"] + (["adaptive"] if feats["adaptive"] else [])
    log(f"planners: {', '.join(p.name for p in plist)}; followers: {', '.join(followers)}")
    recs, terr = [], []
    for t, tif in tr.make_all(ctx, quick):
        rs, n = run_terrain(ctx, t, tif, spacing, plist, followers, max_time, log)
        recs += rs
        terr.append((t, n))
    rows = summary(recs, plist, followers)
    for r in rows:
        log(f"{r['planner']:>15} / {r['follower']}: {r['got_through']} of {r['routes']} routes got through, "
            f"{r['refused']} refused, {r['no_route']} no route; stops: "
            + ", ".join(f"{c} {n}" for c, n in r["by_class"].items() if n))
    counts = {c: sum(r["by_class"][c] for r in rows) for c in dg.CLASSES}
    print("routes: stops by class: " + ", ".join(f"{c} {n}" for c, n in counts.items()))
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                            text=True).stdout.strip() or "?"
    jpath = ctx.out / "routes.json"
    meta = {"made": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "commit": commit,
            "simulator": sim_tag(), "drive_fingerprint": drive_tag(), "weights": bench.wtag(ctx), "weights_file": os.path.relpath(weights, ROOT),
            "spacing": spacing, "max_time_s": max_time, "quick": quick,
            "planners": [p.name for p in plist], "followers": followers, "drive": feats,
            "planner_args": {p.name: [str(x) for x in p.args] for p in plist},
            "thresholds": {"L_poor": dg.L_POOR, "offline_m": dg.OFFLINE_M, "turn_deg": dg.TURN_DEG,
                           "energy_ratio_min_J": E_MIN_J},
            "seconds": time.perf_counter() - t0, "threads": ctx.threads, "json": str(jpath),
            "made_s": sum(ctx.made_in(q.with_name(q.name[:-len(".time.json")])) or 0.0
                          for q in ctx.cache.rglob("*.time.json"))}
    meta["safety"] = cost_of_safety(recs, followers)
    write_json(jpath, {"meta": meta, "summary": rows, "stops_by_class": counts,
                       "terrains": [{"name": t.name, "kind": t.kind, "what": t.what, "pairs": n,
                                     "distance_m": list(t.d_range)} for t, n in terr],
                       "routes": recs})
    write_markdown(ctx, ctx.out / "routes.md", terr, recs, rows, {**meta, "plist": plist})
    used = {(ctx.out / r["figure"]).resolve() for r in recs if r.get("figure")}
    for f in ctx.img.glob("*.png"):          # pictures of routes this run no longer has
        if f.resolve() not in used:
            f.unlink()
    log(f"wrote {ctx.out / 'routes.md'} and {jpath}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
