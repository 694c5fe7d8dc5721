"""Item 5: the paper's Fig. 8, "Model performance along example paths".

Three synthetic terrains of `trav terrain synthetic` with the paper's
parameters (Gaussian hill 2.5 m / FWHM 12 m, ring ditch 1 m deep / FWHM 2.3 m /
radius 5 m, step 1 m / 0.5 m smoothing), three straight trajectories each
(head-on and two at an offset or angle), driven by `trav sim drive` and
predicted by the network at the very poses of the drive log (each row's L, E,
A is the window starting at that pose).
"""

from __future__ import annotations

import numpy as np

from common import Section, md_table
from drive_common import drive, fmt, heightmap, judged, mae, predict

TITLE = "Model performance along example paths (Fig. 8)"
NEEDS_DATA = False  # reads no dataset: a partial report (--only) of such items makes none
DRIVES = True  # drives trav sim drive: recorded with the steered-drive fingerprint

SPEED = 1.0          # m/s, as the validation suite's feature crossings (the paper gives none)
HOLD, RAMP = 1.0, 2.0
HALF = 17.0          # start this far before the feature centre, end as far past it
PAST = 6.0           # "crossed": the joint got this far past the centre (every wheel off it)

# terrain -> (synthetic args, the paper's verdict, trajectories)
# a trajectory: (label, heading deg, lateral offset m, steering)
TERRAINS = {
    "hill": (["hill", "--height", 2.5, "--width", 12], "traversable",
             [("head-on", 0, 0.0, "fixed"), ("offset 3 m", 0, 3.0, "pursuit"),
              ("offset 6 m", 0, 6.0, "pursuit")]),
    "ditch": (["ditch", "--depth", 1, "--width", 2.3, "--radius", 5], "not head-on; at an offset or angle with struggle",
              [("head-on", 0, 0.0, "fixed"), ("offset 2.5 m (30 deg to the ring)", 0, 2.5, "pursuit"),
               ("offset 3.5 m (44 deg to the ring)", 0, 3.5, "pursuit")]),
    "step": (["step", "--height", 1, "--smooth", 0.5], "not head-on; at an angle with struggle",
             [("head-on", 0, 0.0, "fixed"), ("at 30 deg", 30, 0.0, "pursuit"),
              ("at 45 deg", 45, 0.0, "pursuit")]),
}
COLORS = ("tab:green", "tab:orange", "tab:blue")


def _line(c, hdeg, off):
    """Start and end of a straight trajectory through the point `off` metres
    to the left of the feature centre c, heading hdeg."""
    h = np.radians(hdeg)
    u, n = np.array([np.cos(h), np.sin(h)]), np.array([-np.sin(h), np.cos(h)])
    p = np.asarray(c) + off * n
    return np.array([p - HALF * u, p + HALF * u]), u


def run(ctx) -> Section:
    import libtrav
    cell = 0.2 if ctx.quick else 0.05
    net = libtrav.Network(str(ctx.weights))
    rows, numbers, differs, results = [], {}, [], {}
    a_bias, disagree, a_pairs = [], [], []
    for tname, (targs, verdict, trajs) in TERRAINS.items():
        if ctx.quick:
            trajs = trajs[:1]
        tif = ctx.cached(f"terrains/synth_{tname}_{cell:g}.tif",
                         lambda tmp: ctx.trav_run("terrain", "synthetic", *targs, "--cell", cell,
                                                  "--size", 50, "-o", tmp))
        hm = heightmap(tif)
        xmin, xmax, ymin, ymax = hm.extent
        c = ((xmin + xmax) / 2, (ymin + ymax) / 2)
        results[tname] = []
        for k, (label, hdeg, off, steer) in enumerate(trajs):
            pts, u = _line(c, hdeg, off)
            tmax = HOLD + RAMP + (8.0 if ctx.quick else 2 * HALF / SPEED + 10)
            log = drive(ctx, tif, pts, SPEED, steer=steer, hold=HOLD, ramp=RAMP, max_time=tmax,
                        name=f"synth_{tname}_{k}")
            m = judged(log, HOLD, RAMP)
            # progress along the line, relative to the feature centre
            prog = (log["x"] - c[0]) * u[0] + (log["y"] - c[1]) * u[1]
            crossed = bool(prog.max() >= PAST)
            stuck = bool((log["stuck"] > 0).any())
            if stuck and not crossed:     # compare up to 3 s after the stuck rule fired,
                t_st = log["t"][np.argmax(log["stuck"] > 0)]   # not the whole time spent stuck
                m &= log["t"] <= t_st + 3.0
            pred = predict(hm, net, log["x"], log["y"], log["heading"], SPEED)
            # the model along the whole intended line (every 0.25 m), where the sim may not get
            s_line = np.arange(0, 2 * HALF + 1e-9, 0.25)
            xl, yl = pts[0, 0] + s_line * u[0], pts[0, 1] + s_line * u[1]
            pl = predict(hm, net, xl, yl, np.full_like(xl, np.radians(hdeg)), SPEED)
            r = {"label": label, "crossed": crossed, "stuck": stuck,
                 "sim_L_min": float(np.nanmin(log["L"][m])) if m.any() else float("nan"),
                 "model_L_min_line": float(np.nanmin(pl[:, 0])),
                 "mae": [mae(pred[m, j], log[q][m]) for j, q in enumerate("LEA")],
                 "A_bias": float(np.nanmean(pred[m, 2] - log["A"][m])) if m.any() else float("nan")}
            a_bias.append(r["A_bias"])
            a_pairs.append(np.column_stack([log["A"][m], pred[m, 2]]))
            results[tname].append((r, log, pred, m, pts))
            numbers[f"{tname}/{label}"] = r
            blocked = r["model_L_min_line"] < 0.1
            r["model_blocked"] = bool(blocked)
            if tname != "hill" and k == 0 and not blocked:
                differs.append(f"{tname} head-on: the paper's model predicts it not traversable, ours "
                               f"passable (L min {r['model_L_min_line']:.2f} along the line)")
            if (not blocked) != crossed:
                disagree.append(f"{tname} {label} (model {'blocked' if blocked else 'passable'}, "
                                f"simulator {'crossed' if crossed else 'not crossed'})")
            rows.append([tname, label, "yes" if crossed else "no" + (" (stuck)" if stuck else ""),
                         fmt(r["sim_L_min"]), fmt(r["model_L_min_line"]),
                         "blocked" if blocked else "passable",
                         *[fmt(x) for x in r["mae"]], fmt(r["A_bias"], 3), verdict if k == 0 else ""])
    figpath = _figure(ctx, results)
    # the paper's verdicts, checked: the hill is crossed on every trajectory; the ditch
    # and the step not head-on, and on at least one offset or angled trajectory
    checks = []
    step_angled_fails = False
    for tname, res in results.items():
        head = res[0][0]
        others = [r for r, *_ in res[1:]]
        if tname == "hill":
            ok = all(r["crossed"] for r, *_ in res)
            checks.append(f"hill traversable on every trajectory: **{'yes' if ok else 'no'}** in the simulator")
        else:
            ok_head = not head["crossed"]
            ok_other = any(r["crossed"] for r in others) if others else None
            checks.append(f"{tname} not traversable head-on: **{'yes' if ok_head else 'no'}**"
                          + ("" if ok_other is None else
                             f"; crossed at an offset or angle: **{'yes' if ok_other else 'no'}** "
                             f"({', '.join(r['label'] + (' crossed' if r['crossed'] else ' not crossed') for r in others)})"))
            if not ok_head:
                differs.append(f"{tname} head-on: paper not traversable, ours crossed")
            if ok_other is False and tname == "step":
                step_angled_fails = True
            if ok_other is False:
                differs.append(f"{tname} at an offset/angle: paper crossed with struggle, ours not crossed")
    mean_bias = float(np.nanmean(a_bias))
    numbers["A_bias_mean"] = mean_bias
    ap = np.vstack(a_pairs)
    ap = ap[np.all(np.isfinite(ap), axis=1)]
    peak = ap[:, 0] >= 0.1            # windows with a marked acceleration peak in the simulation
    peak_bias = float(np.mean(ap[peak, 1] - ap[peak, 0])) if peak.any() else float("nan")
    numbers["A_bias_peaks"] = peak_bias
    numbers["n_A_peaks"] = int(peak.sum())
    all_mae = np.array([r["mae"] for res in results.values() for r, *_ in res])
    numbers["mae_mean"] = [float(x) for x in np.nanmean(all_mae, axis=0)]
    body = [
        f"Synthetic terrains of `trav terrain synthetic` (50 m, {cell:g} m cells) with the paper's "
        f"parameters; straight trajectories from {HALF:g} m before to {HALF:g} m past the feature centre, "
        f"driven by `trav sim drive` at {SPEED:g} m/s ({HOLD:g} s braked, {RAMP:g} s ramp, `--keep-going`; "
        "head-on with the waist locked, the others with pure pursuit holding the line). The model is "
        "evaluated at every logged pose (20 Hz) and along the whole intended line (every 0.25 m, "
        "also where the simulated vehicle never got). *crossed*: the articulation joint got "
        f"{PAST:g} m past the centre; *model* says blocked where its L along the line drops below 0.1. "
        "MAE over the windows after the ramp (up to 3 s after the stuck rule fired, for a drive that got "
        "stuck and never crossed).",
        "",
        md_table(["terrain", "trajectory", "sim crossed", "sim L min", "model L min (line)", "model",
                  "MAE L", "MAE E", "MAE A", "A bias (model - sim)", "paper's verdict"], rows),
        "",
        "Checked on ours: " + "; ".join(checks) + ".",
        "",
        f"Mean MAE over all trajectories: L {fmt(numbers['mae_mean'][0])}, E {fmt(numbers['mae_mean'][1])}, "
        f"A {fmt(numbers['mae_mean'][2])}. The paper notes that A is generally underestimated: the mean "
        f"bias of our predicted A (model - simulation, mean of the trajectories) is {mean_bias:+.3f}"
        f"{' (no systematic bias)' if abs(mean_bias) < 0.01 else (' (underestimated)' if mean_bias < 0 else ' (overestimated)')}"
        f", and over the {int(peak.sum())} windows with a simulated A >= 0.1 (the peaks) it is "
        f"{fmt(peak_bias, 3)}"
        f"{' (the peaks are underestimated, as in the paper)' if np.isfinite(peak_bias) and peak_bias < -0.01 else ''}.",
        "",
        f"![simulated vs predicted along the trajectories]({ctx.rel(figpath)})",
        "",
        "Where we differ: the paper's figure has no numbers to compare beyond the verdicts. "
        + ("Our simulator does not get the 1 m step crossed at an angle either (the known verdict difference "
           "of docs/validation.md: with this chassis geometry the head-on and the angled step verdicts go "
           "together), so the paper's \"passable with struggle at an angle\" for the step is not reproduced "
           "by the ground truth. " if step_angled_fails else "")
        + "Model and simulator "
        "disagree on the verdict for: " + ("; ".join(disagree) if disagree else "none") + ".",
    ]
    net.close()
    return Section(TITLE, "\n".join(body), numbers=numbers, differs=differs)


def _figure(ctx, results):
    plt = __import__("common").plt()
    n = len(results)
    fig, axs = plt.subplots(n, 4, figsize=(13, 2.6 * n), squeeze=False,
                            gridspec_kw={"width_ratios": [1, 1.3, 1.3, 1.3]})
    for i, (tname, res) in enumerate(results.items()):
        tif = ctx.cache / "terrains" / f"synth_{tname}_{0.2 if ctx.quick else 0.05:g}.tif"
        hm = heightmap(tif)
        z = hm.heights
        ax = axs[i, 0]
        ext = hm.extent
        ax.imshow(z[::4, ::4], extent=(ext[0], ext[1], ext[2], ext[3]), cmap="terrain", origin="upper")
        ax.set_title(tname, fontsize=9)
        for k, (r, log, pred, m, pts) in enumerate(res):
            col = COLORS[k]
            ax.plot(pts[:, 0], pts[:, 1], "--", color=col, lw=0.8)
            ax.plot(log["x"], log["y"], "-", color=col, lw=1.6)
            s = log["s"]
            for j, q in enumerate("LEA"):
                a = axs[i, 1 + j]
                a.plot(s[m], log[q][m], "-", color=col, lw=1.2, label=f"{r['label']} sim" if j == 0 else None)
                a.plot(s[m], pred[m, j], ":", color=col, lw=1.4, label="model" if (j == 0 and k == 0) else None)
                a.set_ylim(-0.03, 1.03)
                a.set_title(f"{q} along the drive", fontsize=8)
                if i == n - 1:
                    a.set_xlabel("distance driven s (m)")
        axs[i, 1].legend(fontsize=6, loc="lower left")
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle("solid: simulated, dotted: model at the same poses; map: intended line dashed, driven track solid",
                 fontsize=8)
    fig.tight_layout()
    p = ctx.fig("item05_synthetic.png")
    fig.savefig(p, dpi=80)
    plt.close(fig)
    return p
