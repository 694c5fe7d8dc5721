"""Item 11: the paper's Table 3 and Figs. 11/12, planning on the maps, and
then driving the planned paths in the simulator.

A 100 x 100 m part of the scanned Hawaii area (lava ridges cut by a smooth
road-like band) is swept at 1.3 m/s in 8 headings (1 m spacing); four
start/goal pairs are planned with `trav plan --compare` (the paper's cost and
the locomotion-only c_loc) and with the heading-aware planner (the
forwarder's turning radius); each path is then driven by `trav sim drive`
(pure pursuit, 1.3 m/s) to see what the simulator says about the energy,
time and locomotion the maps promised.
"""

from __future__ import annotations

import json

import numpy as np

from common import Section, md_table, plt, read_maps, trav_tag
from drive_common import drive, fmt, judged, key, wtag

TITLE = "Planning with the multiobjective cost (Table 3, Figs. 11-12)"
NEEDS_DATA = False  # reads no dataset: a partial report (--only) of such items makes none
DRIVES = True  # drives trav sim drive: recorded with the steered-drive fingerprint

TERRAIN = "hawaii_w_area300.tif"
REGION = (40, 140, 120, 220)      # local metres from the area's south-west corner
SPEED = 1.3
HOLD, RAMP = 1.0, 2.0
CLIP = 0.1
E0 = 700e3                        # J/m, the energy normalization (docs/measures.md)
# start, goal (local metres)
PAIRS = [((45, 181), (128, 194)),   # 1: along the smooth band
         ((48, 150), (132, 150)),   # 2: west to east across the ridges
         ((135, 125), (95, 215)),   # 3: south to north, downhill, past the ridges
         ((50, 130), (130, 210))]   # 4: the diagonal
PAPER = {"max_cost": [0.25, 0.61, 0.89, 0.90], "min_L": [0.98, 0.79, 0.70, 0.70],
         "energy": [1.00, 0.95, 0.99, 0.95], "time": [1.00, 1.03, 1.01, 1.19]}
KINDS = ("paper", "locomotion", "heading-aware")


def paper_cost(props):
    """The paper's per-point cost E~/L~ + A along a path (its own headings)."""
    L = np.clip(np.asarray(props["L"], float), CLIP, 1)
    E = np.clip(np.asarray(props["E"], float), CLIP, 1)
    return E / L + np.asarray(props["A"], float)


def run(ctx) -> Section:
    dem = ctx.real_dir / TERRAIN
    info = json.loads(dem.with_suffix(".json").read_text())
    w = info["origin"]["x_west_edge"]
    s = info["origin"]["y_north_edge"] - info["shape_rows_cols"][0] * info["cell_size_m"]
    region, spacing, pairs = REGION, 1.0, PAIRS
    if ctx.quick:
        region, spacing, pairs = (40, 90, 140, 190), 2.0, PAIRS[:1]
        pairs = [((45, 181), (85, 186))]
    reg = (w + region[0], w + region[1], s + region[2], s + region[3])
    maps = ctx.cached(f"planning/maps_{'_'.join(map(str, region))}_{spacing:g}_{wtag(ctx)}.tif",
                      lambda tmp: ctx.trav_run("sweep", "--no-tap", "--terrain", dem, "--region", ",".join(f"{v:.3f}" for v in reg),
                                               "--spacing", spacing, "--headings", 8, "--speed", SPEED,
                                               "--threads", ctx.threads, "-q", "-o", tmp))
    res = []      # per pair: {kind: {"props", "xy", "log", ...}}
    for k, (a, b) in enumerate(pairs):
        fa, fb = f"{w + a[0]:.2f},{s + a[1]:.2f}", f"{w + b[0]:.2f},{s + b[1]:.2f}"
        cmp_ = ctx.cached(f"planning/{maps.stem}_pair{k}_{key(fa, fb, trav_tag())}.geojson",
                          lambda tmp: ctx.trav_run("plan", "--maps", maps, "--from", fa, "--to", fb,
                                                   "--compare", "-o", tmp))
        ha = ctx.cached(f"planning/{maps.stem}_pair{k}_ha_{key(fa, fb, trav_tag())}.geojson",
                        lambda tmp: ctx.trav_run("plan", "--maps", maps, "--from", fa, "--to", fb,
                                                 "--vehicle", ctx.trav.parent.parent / "vehicles" / "forwarder.ini",
                                                 "-o", tmp))
        feats = json.loads(cmp_.read_text())["features"] + json.loads(ha.read_text())["features"][:1]
        r = {}
        for kind, f in zip(KINDS, feats):
            xy = np.asarray(f["geometry"]["coordinates"], float)[:, :2]
            p = f["properties"]
            length = float(p["length_m"])
            tmax = HOLD + RAMP + (12.0 if ctx.quick else 30 + 2 * length / SPEED)
            log = drive(ctx, dem, xy, SPEED, steer="pursuit", hold=HOLD, ramp=RAMP, max_time=tmax,
                        keep_going=False, name=f"plan{k}_{kind}")
            r[kind] = {"props": p, "xy": xy, "log": log, **_sim_stats(log, xy),
                       "max_paper_cost": float(np.max(paper_cost(p))),
                       "e_pred": float(p["energy_J"]), "t_pred": float(p["time_s"])}
        res.append(r)
    figs = _figures(ctx, maps, dem, res, w, s, region)
    # --- the paper's Table 3 for the paper-cost path, plus what the simulator says
    def rel(k, kind, key):
        return res[k][kind][key] / res[k]["locomotion"][key]
    head = ["", *[f"path {k + 1}" for k in range(len(res))]]
    rows = [
        ["max cost (paper cost)", *[f"{r['paper']['max_paper_cost']:.2f}" for r in res]],
        ["min locomotion", *[f"{r['paper']['props']['min_L']:.2f}" for r in res]],
        ["energy c.f. c_loc (maps)", *[f"{100 * rel(k, 'paper', 'e_pred'):.0f} %" for k, _ in enumerate(res)]],
        ["time c.f. c_loc (maps)", *[f"{100 * rel(k, 'paper', 't_pred'):.0f} %" for k, _ in enumerate(res)]],
        ["*the paper: max cost*", *[f"*{v:.2f}*" for v in PAPER["max_cost"][:len(res)]]],
        ["*the paper: min locomotion*", *[f"*{v:.2f}*" for v in PAPER["min_L"][:len(res)]]],
        ["*the paper: energy c.f. c_loc*", *[f"*{100 * v:.0f} %*" for v in PAPER["energy"][:len(res)]]],
        ["*the paper: time c.f. c_loc*", *[f"*{100 * v:.0f} %*" for v in PAPER["time"][:len(res)]]],
        ["simulated: energy c.f. c_loc", *[_pc(rel(k, 'paper', 'e_sim'), r) for k, r in enumerate(res)]],
        ["simulated: time c.f. c_loc", *[_pc(rel(k, 'paper', 't_sim'), r) for k, r in enumerate(res)]],
    ]
    rows2 = []
    for k, r in enumerate(res):
        for kind in KINDS:
            q = r[kind]
            p = q["props"]
            rows2.append([f"{k + 1}", kind, f"{p['length_m']:.0f}", str(p["turns"]),
                          f"{q['e_pred'] / 1e3:.0f}", fmt(q['e_sim'] / 1e3, 0),
                          f"{q['t_pred']:.0f}", fmt(q["t_sim"], 0), f"{p['min_L']:.2f}", fmt(q["L_min_sim"]),
                          f"{q['offtrack']:.1f}", "yes" if q["reached"] else f"no ({q['why']})"])
    numbers = {"pairs_local_m": [list(map(list, pr)) for pr in pairs], "paths": [
        {kind: {"length_m": r[kind]["props"]["length_m"], "turns": r[kind]["props"]["turns"],
                "max_paper_cost": r[kind]["max_paper_cost"], "min_L": r[kind]["props"]["min_L"],
                "energy_pred_J": r[kind]["e_pred"], "energy_sim_J": r[kind]["e_sim"],
                "energy_sim_positive_power_J": r[kind]["e_sim_pos"],
                "time_pred_s": r[kind]["t_pred"], "time_sim_s": r[kind]["t_sim"],
                "L_min_sim": r[kind]["L_min_sim"], "reached": r[kind]["reached"],
                "max_offtrack_m": r[kind]["offtrack"]} for kind in KINDS} for r in res]}
    e_pred = np.array([rel(k, "paper", "e_pred") for k in range(len(res))])
    t_pred = np.array([rel(k, "paper", "t_pred") for k in range(len(res))])
    e_sim = np.array([rel(k, "paper", "e_sim") for k in range(len(res))])
    t_sim = np.array([rel(k, "paper", "t_sim") for k in range(len(res))])
    ratio = np.array([r[kd]["e_sim"] / r[kd]["e_pred"] for r in res for kd in KINDS if r[kd]["reached"]])
    numbers.update(energy_cf_maps=e_pred.tolist(), time_cf_maps=t_pred.tolist(),
                   energy_cf_sim=e_sim.tolist(), time_cf_sim=t_sim.tolist(),
                   energy_sim_over_pred=ratio.tolist())
    differs = [d for d in (
        __import__("common").differs("mean energy of the paper-cost path c.f. c_loc (maps)",
                                     float(np.mean(e_pred)), float(np.mean(PAPER["energy"]))),
        __import__("common").differs("mean time of the paper-cost path c.f. c_loc (maps)",
                                     float(np.mean(t_pred)), float(np.mean(PAPER["time"])))) if d]
    n_reached = sum(r[kd]["reached"] for r in res for kd in KINDS)
    d = __import__("common").differs("mean max cost of the paper-cost paths (another terrain and pairs)",
                                     float(np.mean([r["paper"]["max_paper_cost"] for r in res])),
                                     float(np.mean(PAPER["max_cost"][:len(res)])))
    if d:
        differs.append(d)
    if n_reached < len(res) * len(KINDS):
        differs.append(f"planned paths driven in the simulator: {len(res) * len(KINDS) - n_reached} of "
                       f"{len(res) * len(KINDS)} do not get through (the paper calls its paths navigable, "
                       "without driving them)")
    stuck_L = [r[kd]["props"]["min_L"] for r in res for kd in KINDS if not r[kd]["reached"]]
    sim_saves = int(np.sum(e_sim < 1))
    both = np.isfinite(e_sim)
    n_both = int(both.sum())
    agree = int(np.sum((e_sim[both] < 1) == (e_pred[both] < 1)))
    body = [
        f"`trav sweep` of a {region[1] - region[0]} x {region[3] - region[2]} m part of {TERRAIN} "
        f"(local {region[0]}-{region[1]} m east, {region[2]}-{region[3]} m north of its south-west corner; "
        f"lava ridges cut by a smooth road-like band) at {spacing:g} m spacing, 8 headings, {SPEED} m/s. "
        f"{len(pairs)} start/goal pairs planned with `trav plan --compare` (Dijkstra, the paper's cost "
        "E~/L~ + A and the locomotion-only c_loc = 1/L~) and with `--vehicle forwarder.ini` (heading-aware, "
        "turning radius 6.7 m, paper cost). Every path is then driven with `trav sim drive --steer pursuit` "
        f"at {SPEED} m/s ({HOLD:g} s braked, {RAMP:g} s ramp; stopped when the stuck rule fires). Maps' "
        "energy = sum E E0 l and time = sum l / (v L~) along the path (trav plan); simulated energy = the "
        "motor work counted the way E counts it (net work per 1 s window, negative windows as 0: no "
        "regeneration), simulated time from the release of the brakes to the end of the path (including the "
        "ramp, which costs about 1 s).",
        "",
        "The paper's Table 3 (the paper-cost path; ours first, the paper's in italics, then what the "
        "simulator gives for the same ratio):",
        "",
        md_table(head, rows),
        "",
        "Every path, predicted (maps) and simulated:",
        "",
        md_table(["pair", "cost", "length (m)", "turns", "energy maps (kJ)", "energy sim (kJ)",
                  "time maps (s)", "time sim (s)", "min L maps", "min L sim", "max off path (m)",
                  "got through"], rows2),
        "",
        f"![cost maps in 8 headings (trav render panel --cost)]({ctx.rel(figs[0])})",
        "",
        f"![paths on the locomotion map (trav render map)]({ctx.rel(figs[1])})",
        "",
        f"![paths and driven tracks on the paper cost (mean over the headings)]({ctx.rel(figs[2])})",
        "",
        f"{n_reached} of {len(res) * len(KINDS)} paths were driven to the end. On the maps the paper-cost "
        f"path takes {', '.join(f'{100 * v:.0f} %' for v in e_pred)} of the c_loc path's energy (the paper: "
        f"95-100 %) and {', '.join(f'{100 * v:.0f} %' for v in t_pred)} of its time (the paper: 100-119 %). "
        f"Got through, per planner: " + ", ".join(
            f"{kd} {sum(r[kd]['reached'] for r in res)} of {len(res)}" for kd in KINDS) + ". "
        f"In the simulator the paper-cost path used less energy than the c_loc path for {sim_saves} of the "
        f"{n_both} pairs where both got through ({', '.join(_pc(v, None) for v in e_sim)}; '-': one of the "
        f"two did not get through); the maps and the simulator rank the two paths' energies the same way "
        f"for {agree} of these {n_both}. Simulated / "
        f"predicted energy over the paths driven through: "
        + (f"mean {ratio.mean():.2f} (range {ratio.min():.2f}-{ratio.max():.2f})." if len(ratio) else "none.")
        + (f" The {len(stuck_L)} paths the simulator did not get through had a smallest L of "
           f"{min(stuck_L):.2f}-{max(stuck_L):.2f} on the maps: the maps (and so the planner) did not see "
           "them as blocked, the largest gap between the model and the simulator in this item."
           if stuck_L else ""),
        "",
        "Simulated / predicted energy per planner (paths driven through): " + ", ".join(
            f"{kd} {_ratio(res, kd)}" for kd in KINDS)
        + (". The planners that minimise the predicted energy (paper cost, heading-aware) prefer the places "
           "where the network's E is low, and so also where it is too low: a path chosen for its predicted "
           "energy tends to need more than predicted (the optimizer's curse), while the c_loc path is not "
           "selected on E; these few paths are consistent with that. "
           if _rv(res, "paper") > _rv(res, "locomotion") else ". ")
        + "Why the energies can differ otherwise: the maps' energy is a sum over the path of the network's E, the motor work "
        "of a 1 s straight window with negative work clipped to 0 and normalised by E0 = 700 kJ/m, "
        "multiplied back by E0 and the step length, plus the turns' scrub, 31 kJ per radian of the path's "
        "heading change measured on 6 m chords (docs/planning.md); it inherits the network's error on E, and "
        "a sum of per-window predictions does not know the momentum carried from one window to the next. The "
        "driven vehicle follows the lattice path by pure pursuit (6 m look-ahead), so it cuts the 45-degree "
        "corners and drives a somewhat different line (the 'max off path' column): it turns less than the "
        "6 m chords count on these zig-zag paths, which is why the turn term over-predicts here, and it turns, "
        "which the network never saw in training (straight drives only). Only the positive motor "
        "work is counted in the simulation (per 1 s window, as E clips negative work); counting every "
        "positive power burst instead (bumps climbed and braked within a window) would give "
        + ", ".join(f"{r[kd]['e_sim_pos'] / r[kd]['e_sim']:.1f}" for r in res for kd in KINDS if r[kd]["reached"])
        + " times the windowed energy on the paths driven through.",
    ]
    return Section(TITLE, "\n".join(body), numbers=numbers, differs=differs)


def _rv(res, kd):
    v = [r[kd]["e_sim"] / r[kd]["e_pred"] for r in res if r[kd]["reached"] and r[kd]["e_pred"] > 0]
    return float(np.mean(v)) if v else float("nan")


def _ratio(res, kd):
    v = [r[kd]["e_sim"] / r[kd]["e_pred"] for r in res if r[kd]["reached"] and r[kd]["e_pred"] > 0]
    return f"{np.mean(v):.2f} ({len(v)} paths)" if v else "-"


def _pc(v, _r=None):
    return "-" if not np.isfinite(v) else f"{100 * v:.0f} %"


def _sim_stats(log, xy, hold=HOLD, ramp=RAMP):
    """What the simulator says about one drive along the planned polyline xy
    (driven with --hold hold --ramp ramp; the route benchmark shares it)."""
    m = judged(log, hold, ramp)
    t = log["t"]
    dt = np.diff(t, prepend=t[0])
    # the motor work counted like E counts it: per 1 s window, net, negative clipped to 0
    # (consecutive windows from the release of the brakes); and every positive power burst
    w = log["power"] * dt
    moving = t >= hold
    wm = w[moving]
    n = int(round(1.0 / np.median(np.diff(t)))) if len(t) > 2 else 20
    wins = wm[: len(wm) // n * n].reshape(-1, n).sum(1)
    e = float(np.sum(np.maximum(wins, 0)) + max(wm[len(wm) // n * n:].sum(), 0))
    e_pos = float(np.sum(np.maximum(w[moving], 0)))
    end = float(np.hypot(log["x"][-1] - xy[-1, 0], log["y"][-1] - xy[-1, 1]))
    reached = end < 2.0
    why = ""
    if not reached:
        why = "stuck" if (log["stuck"] > 0).any() else f"{end:.0f} m short"
    d = np.hypot(log["x"][:, None] - xy[None, :, 0], log["y"][:, None] - xy[None, :, 1]).min(1)
    return {"e_sim": e if reached else float("nan"), "e_sim_pos": e_pos if reached else float("nan"), "t_sim": float(t[-1] - hold) if reached else float("nan"),
            "L_min_sim": float(np.nanmin(log["L"][m])) if m.any() else float("nan"),
            "reached": reached, "why": why, "offtrack": float(d.max())}


def _figures(ctx, maps, dem, res, w, s, region):
    # trav's own renders: the 8 cost maps, and the paths on one locomotion map
    panel = ctx.fig("item11_cost_panel.png")
    ctx.trav_run("render", "panel", maps, "--cost", "--cols", 4, "-o", panel)
    pfiles = []
    for k, r in enumerate(res):
        f = ctx.cache / "planning" / f"render_path{k}.csv"
        f.write_text("\n".join(f"{x:.3f},{y:.3f}" for x, y in r["paper"]["xy"]) + "\n")
        pfiles += ["--path", f]
    mp = ctx.fig("item11_paths_map.png")
    ctx.trav_run("render", "map", maps, "--band-name", "L h=0deg v=1.30", "--hillshade", dem,
                 *pfiles, "-o", mp)
    # ours: every path and its driven track on the lowest paper cost over the headings
    a, desc, gt, _ = read_maps(str(maps))
    L = np.clip(a[0::3], CLIP, 1)
    E = np.clip(a[1::3], CLIP, 1)
    c = np.nanmean(E / L + a[2::3], axis=0)
    p = plt()
    fig, ax = p.subplots(figsize=(6.2, 5.6))
    ext = (gt[0], gt[0] + gt[1] * c.shape[1], gt[3] + gt[5] * c.shape[0], gt[3])
    im = ax.imshow(np.log10(c), extent=(ext[0] - w, ext[1] - w, ext[2] - s, ext[3] - s), cmap="magma_r",
                   vmin=-1, vmax=np.log10(11))
    p.colorbar(im, ax=ax, label="log10 of the paper cost, mean over the 8 headings", shrink=0.8)
    cols = ("tab:cyan", "tab:green", "tab:orange", "tab:blue")
    sty = {"paper": "-", "locomotion": "--", "heading-aware": ":"}
    for k, r in enumerate(res):
        for kind in KINDS:
            xy = r[kind]["xy"]
            ax.plot(xy[:, 0] - w, xy[:, 1] - s, sty[kind], color=cols[k % 4], lw=1.4,
                    label=f"{k + 1} {kind}")
            lg = r[kind]["log"]
            ax.plot(lg["x"] - w, lg["y"] - s, "-", color="black", lw=0.6, alpha=0.7)
        ax.text(xy[0, 0] - w, xy[0, 1] - s, f" {k + 1}", color=cols[k % 4], fontsize=9, weight="bold")
    ax.legend(fontsize=6, ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.12))
    ax.set_xlabel("x from the area's west edge (m)")
    ax.set_ylabel("y from its south edge (m)")
    ax.set_title("planned paths (solid: paper cost, dashed: c_loc, dotted: heading-aware); black: driven",
                 fontsize=7)
    fig.tight_layout()
    own = ctx.fig("item11_paths_driven.png")
    fig.savefig(own, dpi=90)
    p.close(fig)
    return panel, mp, own
