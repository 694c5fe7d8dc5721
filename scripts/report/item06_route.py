"""Item 6: the paper's Fig. 9, a curved route driven with articulated steering
on a scanned terrain at 0.675 m/s, simulated vs predicted along it.

The route is a smooth curve through fixed control points on the 300 m Hawaii
area (local metres from its south-west corner): it starts across a bumpy
slope, turns north and descends, then turns north-east into one of the lava
scarps (a section we expect to be hard or impassable).  `trav sim drive`
follows it by pure pursuit on the waist angle; the model is evaluated at the
logged poses with the same target speed.
"""

from __future__ import annotations

import numpy as np

from common import Section, md_table, plt
from drive_common import drive, fmt, heightmap, judged, mae, predict

TITLE = "A curved route with articulated steering (Fig. 9)"
NEEDS_DATA = False  # reads no dataset: a partial report (--only) of such items makes none
DRIVES = True  # drives trav sim drive: recorded with the steered-drive fingerprint

SPEED = 0.675
HOLD, RAMP = 1.0, 2.0
TERRAIN = "hawaii_w_area300.tif"
# control points, local metres from the area's south-west corner
CTRL = [(142, 138), (134, 156), (126, 172), (116, 186), (100, 184), (86, 182), (77, 178),
        (72, 170), (73, 160), (77, 150), (83, 145), (93, 143), (103, 141), (113, 140)]
WINDOW = (50, 155, 125, 205)     # the map's extent (local metres)


def _curve(ctrl, step=1.0):
    """A Catmull-Rom spline through the control points, resampled every `step` m."""
    p = np.asarray(ctrl, float)
    p = np.vstack([2 * p[0] - p[1], p, 2 * p[-1] - p[-2]])
    out = []
    for i in range(1, len(p) - 2):
        t = np.linspace(0, 1, 40, endpoint=False)[:, None]
        p0, p1, p2, p3 = p[i - 1], p[i], p[i + 1], p[i + 2]
        out.append(0.5 * ((2 * p1) + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t ** 2
                          + (-p0 + 3 * p1 - 3 * p2 + p3) * t ** 3))
    out.append(p[-2][None])
    c = np.vstack(out)
    s = np.r_[0, np.cumsum(np.hypot(*np.diff(c, axis=0).T))]
    si = np.arange(0, s[-1], step)
    return np.column_stack([np.interp(si, s, c[:, 0]), np.interp(si, s, c[:, 1])])


def run(ctx) -> Section:
    import libtrav
    tif = ctx.real_dir / TERRAIN
    hm = heightmap(tif)
    xmin, xmax, ymin, ymax = hm.extent
    route = _curve(CTRL) + [xmin, ymin]
    length = float(np.sum(np.hypot(*np.diff(route, axis=0).T)))
    tmax = HOLD + RAMP + (15.0 if ctx.quick else length / SPEED * 1.3 + 20)
    log = drive(ctx, tif, route, SPEED, steer="pursuit", hold=HOLD, ramp=RAMP, max_time=tmax,
                name="route")
    # the drive ends where it comes closest to the route's end: a pursuit that misses the goal
    # tolerance (1.5 m) by a little circles back to it, which is no part of the route
    end_all = np.hypot(log["x"] - route[-1, 0], log["y"] - route[-1, 1])
    i_end = int(np.argmin(end_all))
    closest, t_closest = float(end_all[i_end]), float(log["t"][i_end])
    circled = bool(end_all[i_end:].max() > closest + 3)
    log = {k: v[:i_end + 1] for k, v in log.items()}
    reached = closest < 3.0
    m = judged(log, HOLD, RAMP)
    with libtrav.Network(str(ctx.weights)) as net:
        pred = predict(hm, net, log["x"], log["y"], log["heading"], SPEED)
    ok = m & np.isfinite(pred[:, 0])
    maes = [mae(pred[ok, j], log[q][ok]) for j, q in enumerate("LEA")]
    corr = [float(np.corrcoef(pred[ok, j], log[q][ok])[0, 1]) if ok.sum() > 2 else float("nan")
            for j, q in enumerate("LEA")]
    # how far the driven track strays from the route
    d = np.hypot(log["x"][:, None] - route[None, :, 0], log["y"][:, None] - route[None, :, 1]).min(1)
    waist = float(np.degrees(np.nanmax(np.abs(log["waist"]))))
    numbers = {"closest_to_end_m": closest, "circled_after": circled, "route_m": length, "driven_m": float(log["s"][-1]), "sim_s": float(log["t"][-1]),
               "reached": reached, "mae": maes, "pearson": corr, "max_offtrack_m": float(d.max()),
               "max_waist_deg": waist, "stuck": bool((log["stuck"] > 0).any()),
               "sim_L_min": float(np.nanmin(log["L"][m])) if m.any() else float("nan")}
    # where the simulated locomotion collapses, and what the model said there
    low = m & (log["L"] < 0.2)
    s_low = float(log["s"][low][0]) if low.any() else float("nan")
    numbers["s_first_L_below_0.2"] = s_low
    numbers["model_L_min"] = float(np.nanmin(pred[ok, 0])) if ok.any() else float("nan")
    last = ok & (log["s"] >= log["s"][-1] - 10.0)      # the last 10 m driven
    numbers["model_L_min_last10m"] = float(np.nanmin(pred[last, 0])) if last.any() else float("nan")
    numbers["sim_L_min_last10m"] = float(np.nanmin(log["L"][last])) if last.any() else float("nan")
    fig = _figure(ctx, hm, route, log, pred, m)
    rows = [[q, fmt(maes[j]), fmt(corr[j]), fmt(float(np.nanmean(log[q][m]))), fmt(float(np.nanmean(pred[ok, j])))]
            for j, q in enumerate("LEA")]
    body = [
        f"A {length:.0f} m curved route on the scanned Hawaii area ({TERRAIN}, 0.25 m grid), driven by "
        f"`trav sim drive --steer pursuit` (look-ahead 6 m) at {SPEED} m/s after {HOLD:g} s braked and a "
        f"{RAMP:g} s ramp, `--keep-going`. The vehicle drove {numbers['driven_m']:.0f} m in "
        f"{numbers['sim_s']:.0f} s of simulated time, "
        f"{f'reaching the end of the route (within {closest:.1f} m, at t = {t_closest:.0f} s)' if reached else f'not reaching the end (closest {closest:.1f} m, at t = {t_closest:.0f} s)'}"
        f"{'; it then missed the 1.5 m goal tolerance and circled back to the end point (pure pursuit), which is cut off here' if circled else ''}"
        f"{' (the stuck rule fired on the way)' if numbers['stuck'] else ''}; largest waist angle "
        f"{waist:.0f} deg, largest distance from the route {numbers['max_offtrack_m']:.1f} m. The model is "
        "evaluated at every logged pose (20 Hz), heading of the articulation joint, same target speed.",
        "",
        md_table(["measure", "MAE", "Pearson r", "mean simulated", "mean predicted"], rows),
        "",
        (f"The simulated L first drops below 0.2 at s = {s_low:.0f} m of the drive; the smallest predicted L "
         f"along the drive is {numbers['model_L_min']:.2f}, the smallest simulated {numbers['sim_L_min']:.2f}."
         if np.isfinite(s_low) else
         f"The simulated L never drops below 0.2 (smallest {numbers['sim_L_min']:.2f}; predicted "
         f"{numbers['model_L_min']:.2f})."),
        "",
        f"![route and measures along it]({ctx.rel(fig)})",
        "",
        (f"As in the paper, the route ends in a section the simulated vehicle does not pass (the stuck rule "
         f"fired, {numbers['closest_to_end_m']:.0f} m before the end); over the last 10 m driven the model's "
         f"L drops to {numbers['model_L_min_last10m']:.2f}, the simulated to {numbers['sim_L_min_last10m']:.2f}. "
         if numbers["stuck"] and not reached else "")
        + "The paper gives this comparison as a figure only (\"agrees well ... even when the vehicle is taking "
        "moderately sharp turns\"), so there is no number to set ours against; our route is a different "
        "terrain (ALS ground points, effective resolution about 0.6 m, instead of the paper's 0.1 m Laxsjo "
        "DEM) and the model was trained on straight driving only, like the paper's.",
    ]
    return Section(TITLE, "\n".join(body), numbers=numbers)


def _figure(ctx, hm, route, log, pred, m):
    p = plt()
    xmin, _, ymin, _ = hm.extent
    x0, x1, y0, y1 = (WINDOW[0] + xmin, WINDOW[1] + xmin, WINDOW[2] + ymin, WINDOW[3] + ymin)
    z = hm.heights
    ny, nx = z.shape
    c = hm.cell
    i0, i1 = int((x0 - xmin) / c), int((x1 - xmin) / c)
    j0, j1 = int((hm.extent[3] - y1) / c), int((hm.extent[3] - y0) / c)
    sub = z[max(j0, 0):min(j1, ny), max(i0, 0):min(i1, nx)]
    gy, gx = np.gradient(sub, c)
    slope = np.degrees(np.arctan(np.hypot(gx, gy)))
    fig, axs = p.subplots(1, 2, figsize=(11, 4.3), gridspec_kw={"width_ratios": [1, 1.5]})
    ax = axs[0]
    im = ax.imshow(slope[::2, ::2], extent=(x0 - xmin, x1 - xmin, y0 - ymin, y1 - ymin), cmap="Greys",
                   vmin=0, vmax=40)
    ax.contour(np.linspace(x0 - xmin, x1 - xmin, sub.shape[1])[::4], np.linspace(y1 - ymin, y0 - ymin, sub.shape[0])[::4],
               sub[::4, ::4], levels=12, colors="tab:brown", linewidths=0.4)
    ax.plot(route[:, 0] - xmin, route[:, 1] - ymin, "--", color="tab:blue", lw=1, label="route")
    ax.plot(log["x"] - xmin, log["y"] - ymin, "-", color="tab:red", lw=1.5, label="driven")
    ax.plot(*(route[0] - [xmin, ymin]), "o", color="tab:blue")
    ax.legend(fontsize=7, loc="upper left")
    ax.set_xlabel("x from the area's west edge (m)")
    ax.set_ylabel("y from the south edge (m)")
    p.colorbar(im, ax=ax, label="slope (deg)", shrink=0.8)
    ax = axs[1]
    cols = {"L": "tab:green", "E": "tab:orange", "A": "tab:purple"}
    for j, q in enumerate("LEA"):
        ax.plot(log["s"][m], log[q][m], "-", color=cols[q], lw=1.1, label=f"{q} simulated")
        ax.plot(log["s"][m], pred[m, j], ":", color=cols[q], lw=1.5, label=f"{q} model")
    ax.set_xlabel("distance driven s (m)")
    ax.set_ylim(-0.03, 1.03)
    ax.legend(fontsize=7, ncol=3, loc="upper center")
    fig.tight_layout()
    path = ctx.fig("item06_route.png")
    fig.savefig(path, dpi=80)
    p.close(fig)
    return path
