"""Item 3: ground truth against the model (paper Fig. 9 and 10): `trav sim
truth` on a grid of every validation terrain and of the scanned terrains,
the same grid swept by the model."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from common import Section, differs, load_terrain, md_table, pitch_along, plt, read_maps, sim_tag

TITLE = "Ground truth against the model (paper Fig. 9 and 10)"
PAPER_VAL = (13.0, 12.4, 12.0)      # L, E, A mean error (%), validation terrains
PAPER_SCAN = (9.1, 3.1, 8.4)        # the 11 scanned terrains
SPEED = 1.3


def spacing(ctx) -> float:
    """The truth grid: TRUTH_SPACING (m), default 2 m (49 maps in about half an
    hour of simulation on 2 cores, made once and cached, so that `make report`
    stays within its half hour); 0.5 is the paper's 100 x 100 points on a 50 m
    terrain, 16 times the simulation."""
    import os
    return 5.0 if ctx.quick else float(os.environ.get("TRUTH_SPACING", "2"))


def plan(ctx):
    """(group, terrain, heading_deg, spacing) of every truth map the item uses."""
    val = ctx.validation_terrains()
    scan = sorted(str(p) for p in ctx.real_dir.glob("*.tif") if "area" not in p.name)
    s = spacing(ctx)
    if ctx.quick:
        return [("validation", val[0], 0, s), ("scanned", scan[0], 0, s)]
    jobs = [("validation", t, h, s) for t in val for h in (0, 90, 180, 270)]
    jobs += [("scanned", t, 0, s) for t in scan]
    return jobs


REPEATS, JITTER = 3, 0.05  # the noise floor: each run-up point 3 times, spawns offset by up to 5 cm


def protocol_plan(ctx):
    """(terrain, heading, spacing) of the maps that compare the protocols and
    measure the labels' noise floor: the validation terrains at headings 0 and
    180 (a quarter of the run-up maps' cost each), 1 terrain in a QUICK run."""
    val = ctx.validation_terrains()
    s = spacing(ctx)
    if ctx.quick:
        return [(val[0], 0, s)]
    return [(t, h, s) for t in val for h in (0, 180)]


# the truth maps and the sweeps need the terrains alone, no dataset
# (ctx.validation_terrains makes them where no dataset was made)
NEEDS_DATA = False


def prepare(ctx) -> None:
    """Make the (model-independent) truth maps only: `report.py --prepare`."""
    jobs = plan(ctx)
    for i, (_, terrain, h, s) in enumerate(jobs):
        print(f"report: truth {i + 1}/{len(jobs)}: {Path(terrain).stem} heading {h}", flush=True)
        truth_map(ctx, terrain, h, s)
    pj = protocol_plan(ctx)
    for i, (terrain, h, s) in enumerate(pj):
        print(f"report: protocols {i + 1}/{len(pj)}: {Path(terrain).stem} heading {h}", flush=True)
        for mode in ("rest", "kick"):
            truth_map(ctx, terrain, h, s, start=mode)
        truth_map(ctx, terrain, h, s, start="run-up", repeats=REPEATS)


def start_mode() -> str:
    """The truth protocol (`trav sim truth --start`, docs/truth.md): TRUTH_START,
    default run-up (the vehicle drives through the point at the target speed,
    what a map value claims); rest is the paper's, kick the one before run-up."""
    import os
    mode = os.environ.get("TRUTH_START", "run-up")
    if mode not in ("run-up", "rest", "kick"):
        raise SystemExit(f"report: TRUTH_START={mode!r}: expected run-up, rest or kick")
    return mode


def truth_map(ctx, terrain, heading, spacing, start=None, repeats=1) -> Path:
    start = start or start_mode()
    # the protocol is part of the name: maps of different protocols never mix in the cache
    rep = f"_k{repeats}j{JITTER:g}" if repeats > 1 else ""
    name = f"truth_{Path(terrain).stem}_h{heading:g}_s{spacing:g}_v{SPEED:g}_{start}{rep}_{sim_tag()}.tif"

    def make(tmp):
        extra = ("--repeats", repeats, "--jitter", JITTER, "--seed", 1) if repeats > 1 else ()
        ctx.trav_run("sim", "truth", "--no-tap", "--terrain", terrain, "--heading", heading, "--speed", SPEED,
                     "--spacing", spacing, "--start", start, *extra, "--threads", ctx.threads, "-q",
                     "-o", tmp)
    return ctx.cached(name, make)


def protocols_section(ctx, nums) -> str:
    """The model against every protocol on the same maps, and the labels' own
    noise floor: the spread of K run-ups of one point from spawns 5 cm apart."""
    pj = protocol_plan(ctx)
    acc = {m: {"d": [], "n": 0, "fit": 0} for m in ("run-up", "rest", "kick")}
    noise, err_rep = [], []
    for terrain, h, s in pj:
        p, _, _, _ = read_maps(pred_map(ctx, terrain, h, s))
        p = p[:3]
        for mode in acc:
            t, _, _, _ = read_maps(truth_map(ctx, terrain, h, s, start=mode))
            fit = np.isfinite(p).all(0)
            ok = np.isfinite(t).all(0) & fit
            acc[mode]["fit"] += int(fit.sum())
            acc[mode]["n"] += int(ok.sum())
            acc[mode]["d"].append(p[:, ok] - t[:, ok])
        tr, _, _, _ = read_maps(truth_map(ctx, terrain, h, s, start="run-up", repeats=REPEATS))
        ok = np.isfinite(tr).all(0) & np.isfinite(p).all(0)
        noise.append(tr[3:6][:, ok])
        err_rep.append(np.abs(p[:, ok] - tr[:3][:, ok]))
    rows, out = [], {}
    for mode, a in acc.items():
        d = np.concatenate(a["d"], 1) if a["d"] else np.zeros((3, 0))
        mae = np.abs(d).mean(1) if d.shape[1] else np.full(3, np.nan)
        bias = d.mean(1) if d.shape[1] else np.full(3, np.nan)
        out[mode] = {"points": a["n"], "fit": a["fit"], "mae": mae.tolist(), "bias": bias.tolist()}
        rows.append([f"`--start {mode}`", f"{a['n']:,} of {a['fit']:,}",
                     *(f"{100 * v:.1f}" for v in mae), *(f"{v:+.3f}" for v in bias)])
    sd = np.concatenate(noise, 1) if noise else np.zeros((3, 0))
    er = np.concatenate(err_rep, 1) if err_rep else np.zeros((3, 0))
    # one label's expected absolute deviation from the point's mean outcome,
    # sqrt(2 / pi) std for a normal spread: what a perfect model would score
    floor = np.sqrt(2 / np.pi) * sd.mean(1) if sd.shape[1] else np.full(3, np.nan)
    mae_rep = er.mean(1) if er.shape[1] else np.full(3, np.nan)
    out["noise_floor"] = {"points": int(sd.shape[1]), "repeats": REPEATS, "jitter_m": JITTER,
                          "mean_std": (sd.mean(1) if sd.shape[1] else floor).tolist(),
                          "floor_mae": floor.tolist(), "model_mae_vs_mean": mae_rep.tolist(),
                          "ratio": (mae_rep / floor).tolist()}
    nums["protocols"] = out
    ratio = mae_rep / floor
    return ("\n\n**The model against every protocol, and the labels' noise floor** (the validation terrains "
            f"at headings 0 and 180, {len(pj)} maps; each protocol on the points where it has a "
            "value; MAE x 100 and bias predicted - simulated):\n\n"
            + md_table(["truth protocol", "points with a value", "L %", "E %", "A %", "bias L", "bias E",
                        "bias A"], rows)
            + f"\n\nNoise floor: each run-up point simulated {REPEATS} times from spawns up to {100 * JITTER:g} cm "
            f"apart (`--repeats {REPEATS} --jitter {JITTER:g}`, {sd.shape[1]:,} points). Their mean std is "
            + ", ".join(f"{n} {v:.3f}" for n, v in zip("LEA", sd.mean(1) if sd.shape[1] else floor))
            + "; a perfect model scored against one such label would err by about sqrt(2/pi) std: "
            + ", ".join(f"{n} {100 * v:.1f} %" for n, v in zip("LEA", floor))
            + ". The model against the repeats' mean: "
            + ", ".join(f"{n} {100 * v:.1f} %" for n, v in zip("LEA", mae_rep))
            + ", that is " + ", ".join(f"{n} {v:.1f}x" for n, v in zip("LEA", ratio))
            + " the floor (target within 1.5x).")


PROTOCOL = {
    "run-up": ("`trav sim truth --start run-up` spawns the forwarder 6 m before every point of a grid, lets "
               "it settle free and drives it on at the target speed (1.3 m/s) as the data collection does; "
               "the 1 s window starts when its articulation joint reaches the point, one drive serving "
               "every point of a grid line. Points whose run-up gets stuck, overturns, drifts or does not "
               "settle have no value (docs/truth.md)."),
    "rest": ("`trav sim truth --start rest` spawns the forwarder at every point of a grid, anchored (vertical "
             "motion only, yaw fixed). It settles, is released with the target speed (1.3 m/s) set and runs "
             "one 1 s window from rest, as in the paper."),
    "kick": ("`trav sim truth --start kick` spawns the forwarder at every point of a grid, anchored (vertical "
             "motion only, yaw fixed). It relaxes, is released moving at the target speed (1.3 m/s) and runs "
             "one 1 s window."),
}


def has_ensemble(ctx) -> bool:
    """Whether the weights record a calibrated ensemble (docs/uncertainty.md)."""
    from libtrav import weights as W
    meta, _ = W.read_weights(str(ctx.weights))
    return bool(str(meta.get("ensemble.members", "")).strip())


def pred_map(ctx, terrain, heading, spacing, uncertainty=False) -> Path:
    """The model's maps on the truth grid; with the ensemble's _std bands
    after L, E, A when `uncertainty`."""
    out = ctx.cache / "pred" / f"pred_{Path(terrain).stem}_h{heading:g}_s{spacing:g}.tif"
    out.parent.mkdir(parents=True, exist_ok=True)
    ctx.trav_run("sweep", "--no-tap", "--terrain", terrain, "--weights", ctx.weights, "--speed", SPEED,
                 "--heading-deg", heading, "--spacing", spacing, "--threads", ctx.threads, "-q",
                 *(("--uncertainty",) if uncertainty else ()), "-o", out)
    return out


def coverage_text(cov) -> str:
    """The ensemble's calibration checked on the truth maps, in words."""
    if not cov:
        return ("\n\n**Uncertainty.** The weights record no ensemble, so there is no calibration to check "
                "here (docs/uncertainty.md).")
    rows = [[f"{g} ({c['points']:,} points)", *(f"{100 * v:.1f}" for v in c["within_2std"]),
             *(f"{v:.3f}" for v in c["mean_std"])] for g, c in cov.items()]
    return ("\n\n**Uncertainty.** `trav sweep --uncertainty` on the same grids: the share of simulated values "
            "within +-2 std of the prediction (target >= 90 %; the scales were fitted on the validation "
            "records, not on these maps) and the mean std:\n\n"
            + md_table(["", "L within %", "E within %", "A within %", "mean std L", "E", "A"], rows))


def discussion(nums, sl) -> str:
    """Where and why ours differs, in words, from the numbers."""
    out = []
    v = nums.get("validation")
    if v:
        m = np.array(v["mae_mean_of_maps"])
        worst = "LEA"[int(np.argmax(m))]
        bias = np.mean([r["bias"] for r in nums["maps"] if r["group"] == "validation"], 0)
        out.append(f"On the validation terrains the largest error is in {worst} ({100 * m.max():.1f} %), "
                   f"the biases (predicted - simulated) are L {bias[0]:+.2f}, E {bias[1]:+.2f}, "
                   f"A {bias[2]:+.2f}.")
    if start_mode() == "run-up":
        out.append("The truth protocol drives through each point as the training records' vehicles drive, so "
                   "truth and model see the same kind of window; the points the run-up cannot reach (stuck "
                   "before them) have no value, so the comparison leaves out the hardest ground.")
    else:
        out.append("The truth protocol is a release from an anchored drop into one window. The training "
                   "records come from vehicles driving on from rest and spawned anew when stuck, so the model "
                   "never saw such a release; the drop and the release give impacts steady driving does not.")
    down = [r for r in sl if r["to_deg"] <= -15]
    if down:
        b = np.average([r["bias"] for r in down], weights=[r["n"] for r in down])
        out.append(f"On downhills steeper than 15 deg the L bias is {b:+.3f}: "
                   + ("the model predicts lower L than the simulation, the paper's observation."
                      if b < -0.02 else "the paper's underestimate on steep downhills does not appear here."))
    return " ".join(out)


def run(ctx) -> Section:
    jobs = plan(ctx)
    unc = has_ensemble(ctx)
    per, pairs = [], {"validation": [], "scanned": []}
    within = {"validation": [], "scanned": []}
    for i, (group, terrain, h, s) in enumerate(jobs):
        print(f"report: truth {i + 1}/{len(jobs)}: {Path(terrain).stem} heading {h}", flush=True)
        tpath = truth_map(ctx, terrain, h, s)
        ppath = pred_map(ctx, terrain, h, s, unc)
        t, _, gt, _ = read_maps(tpath)
        p, _, _, _ = read_maps(ppath)
        sd = p[3:6] if unc else None     # the _std bands follow L, E, A
        p = p[:3]
        ok = np.isfinite(t).all(0) & np.isfinite(p).all(0)
        if not ok.any():   # e.g. run-up truth on ground where no run-up reaches a point
            print(f"report: truth {Path(terrain).stem} heading {h}: no point with a value, left out", flush=True)
            continue
        if unc:
            within[group].append((np.abs(p[:, ok] - t[:, ok]) <= 2 * sd[:, ok], sd[:, ok]))
        with load_terrain(terrain) as hm:
            from common import grid_points
            X, Y = grid_points(gt, t.shape[1:])
            slope = pitch_along(hm, X, Y, np.radians(h), ctx.threads)
        mae = np.abs(p[:, ok] - t[:, ok]).mean(1)
        per.append({"group": group, "terrain": Path(terrain).stem, "heading": h, "points": int(ok.sum()),
                    "mae": mae.tolist(), "bias": (p[:, ok] - t[:, ok]).mean(1).tolist(),
                    "truth_s": ctx.made_in(tpath)})
        pairs[group].append((t[:, ok], p[:, ok], slope[ok], tpath, ppath, terrain, h))

    nums, rows, diff = {"maps": per}, [], []
    cov = {}
    for group, w in within.items():
        if w:
            inside = np.concatenate([q[0] for q in w], 1)
            cov[group] = {"points": int(inside.shape[1]), "within_2std": inside.mean(1).tolist(),
                          "mean_std": np.concatenate([q[1] for q in w], 1).mean(1).tolist()}
    nums["uncertainty"] = cov
    for group, paper in (("validation", PAPER_VAL), ("scanned", PAPER_SCAN)):
        g = [r for r in per if r["group"] == group]
        if not g:
            continue
        w = np.array([r["points"] for r in g], float)
        m = np.array([r["mae"] for r in g])
        mean_maps = m.mean(0)                        # the paper: the average over the terrains
        pooled = (m * w[:, None]).sum(0) / w.sum()
        nums[group] = {"maps": len(g), "points": int(w.sum()), "mae_mean_of_maps": mean_maps.tolist(),
                       "mae_pooled": pooled.tolist()}
        rows.append([f"{group} ({len(g)} maps, {int(w.sum()):,} points)",
                     *(f"{100 * v:.1f}" for v in mean_maps), " / ".join(map(str, paper))])
        for k, n in enumerate("LEA"):
            d = differs(f"truth vs model, {group}, {n}", 100 * mean_maps[k], paper[k], " %")
            if d:
                diff.append(d)

    # per-map table
    maprows = [[r["terrain"], f"{r['heading']:g}", f"{r['points']:,}",
                *(f"{100 * v:.1f}" for v in r["mae"]), *(f"{v:+.2f}" for v in r["bias"])] for r in per]

    # figures: one representative validation map (the median L error) and the scatter plots
    P = plt()
    figs = []
    for group in ("validation", "scanned"):
        if not pairs[group]:
            continue
        T = np.concatenate([q[0] for q in pairs[group]], 1)
        Pp = np.concatenate([q[1] for q in pairs[group]], 1)
        fig, axs = P.subplots(1, 3, figsize=(10, 3.2))
        for k, (ax, n) in enumerate(zip(axs, "LEA")):
            hist, xe, ye = np.histogram2d(T[k], Pp[k], bins=40, range=[[0, 1], [0, 1]])
            ax.imshow(np.log1p(hist.T), origin="lower", extent=[0, 1, 0, 1], cmap="viridis", aspect="equal")
            ax.plot([0, 1], [0, 1], "w--", lw=0.8)
            ax.set_xlabel(f"{n} simulated")
            ax.set_ylabel(f"{n} predicted")
            ax.set_title(f"{n}: MAE {100 * np.abs(Pp[k] - T[k]).mean():.1f} %")
        fig.suptitle(f"{group} terrains: every truth point (log counts)")
        f = ctx.fig(f"truth_scatter_{group}.png")
        fig.savefig(f)
        P.close(fig)
        figs.append(f)

    # the paper's steep-downhill remark: the L error against the slope along the heading
    T = np.concatenate([q[0][0] for q in pairs["validation"] + pairs["scanned"]])
    Pp = np.concatenate([q[1][0] for q in pairs["validation"] + pairs["scanned"]])
    S = np.degrees(np.arctan(np.concatenate([q[2] for q in pairs["validation"] + pairs["scanned"]])))
    edges = np.array([-40, -25, -15, -5, 5, 15, 25, 40])
    srows, sl = [], []
    for a, b in zip(edges[:-1], edges[1:]):
        m = (S >= a) & (S < b) & np.isfinite(S)
        if m.sum() < 20:
            continue
        bias = float((Pp[m] - T[m]).mean())
        srows.append([f"{a:+d} to {b:+d}", f"{int(m.sum()):,}", f"{T[m].mean():.2f}", f"{Pp[m].mean():.2f}",
                      f"{bias:+.3f}", f"{100 * np.abs(Pp[m] - T[m]).mean():.1f}"])
        sl.append({"from_deg": int(a), "to_deg": int(b), "n": int(m.sum()), "truth_L": float(T[m].mean()),
                   "pred_L": float(Pp[m].mean()), "bias": bias})
    nums["L_by_slope"] = sl

    # a 3-D view and maps of the validation map with the median L error
    v = sorted(pairs["validation"], key=lambda q: np.abs(q[1][0] - q[0][0]).mean())
    rep = v[len(v) // 2]
    tpath, ppath, terrain, h = rep[3], rep[4], rep[5], rep[6]
    band = f"L h={h:g}deg v={SPEED:.2f}"
    f3 = ctx.fig("truth_3d_pred_L.png")
    ctx.trav_run("render", "3d", terrain, "--values", ppath, "--band-name", band, "--heading", h,
                 "--width", 800, "--height", 600, "-o", f3)
    ft = ctx.fig("truth_map_L.png")
    ctx.trav_run("render", "map", tpath, "--band", 1, "--hillshade", terrain, "--heading", h,
                 "--title", f"L simulated ({Path(terrain).stem})", "-o", ft)
    fp = ctx.fig("pred_map_L.png")
    ctx.trav_run("render", "map", ppath, "--band-name", band, "--hillshade", terrain, "--heading", h,
                 "--title", f"L predicted ({Path(terrain).stem})", "-o", fp)

    nv = nums.get("validation", {}).get("maps", 0)
    body = (
        PROTOCOL[start_mode()] + " `trav sweep` predicts the same grid. The validation terrains are the 10 "
        "procedural ones held out of training, 4 headings each. The scanned terrains are the real 50 x 50 m patches, "
        f"heading east. The grid spacing is {jobs[0][3]:g} m on our 50 m terrains, less the 5.6 m rim "
        "where the 10 x 5 m patch leaves the terrain. 0.5 m would be the paper's 100 x 100 points "
        "(`TRUTH_SPACING`).\n\n"
        "Mean absolute error x 100, the average over the maps (the paper's figure):\n\n"
        + md_table(["", "L", "E", "A", "paper L / E / A"], rows)
        + "\n\n" + "\n\n".join(f"![scatter]({ctx.rel(f)})" for f in figs)
        + f"\n\n![3-D view]({ctx.rel(f3)}) ![L simulated]({ctx.rel(ft)}) ![L predicted]({ctx.rel(fp)})\n\n"
        f"(The map with the median L error of the {nv} validation maps: {Path(terrain).stem}, heading {h:g} deg.)"
        "\n\n**The paper's steep-downhill remark.** The paper finds the model predicts low L on steep "
        "downhills where the simulation does not. Its explanation: one 1 s window leaves no time for "
        "overspeeding. Our L by slope along the driving direction (the patch's least-squares gradient, "
        "+ = uphill), all truth points:\n\n"
        + md_table(["slope (deg)", "points", "L simulated", "L predicted", "bias", "MAE %"], srows)
        + "\n\n<details><summary>Every map</summary>\n\n"
        + md_table(["terrain", "heading", "points", "L %", "E %", "A %", "bias L", "bias E", "bias A"], maprows)
        + "\n\n</details>\n\n"
        + discussion(nums, sl)
        + protocols_section(ctx, nums)
        + coverage_text(cov))
    return Section(TITLE, body, nums, diff)
