"""Item 2: traversability maps of a scanned terrain (paper Fig. 7) and the
8-heading cost panel (paper Fig. 11)."""

from __future__ import annotations

import numpy as np

from common import Section, md_table, read_maps

TITLE = "Traversability maps of a scanned terrain (paper Fig. 7 and 11)"
NEEDS_DATA = False  # reads no dataset: a partial report (--only) of such items makes none

# A 50 x 50 m window of the Hawaii area where a track crosses lava levees: the
# closest we have to the paper's Laxsjo terrain with its road and ditch.
AREA = "hawaii_w_area300.tif"
CENTRE = (202300.0, 2184845.0)


def run(ctx) -> Section:
    terrain = ctx.real_dir / AREA
    x, y = CENTRE
    if ctx.quick:   # the repo's copy of a real patch (tests/data/real)
        terrain = ctx.real_dir / "hawaii_w01.tif"
        x, y = 202305.0, 2184920.0
    half = 12.5 if ctx.quick else 25.0
    spacing = 1.0 if ctx.quick else 0.5
    region = f"{x - half},{x + half},{y - half},{y + half}"
    tag = f"{'q' if ctx.quick else 'f'}_{spacing:g}"

    def sweep(headings):
        def make(tmp):
            ctx.trav_run("sweep", "--no-tap", "--terrain", terrain, "--weights", ctx.weights, "--speed", "1.3",
                         "--heading-deg", headings, "--spacing", spacing, "--region", region,
                         "--threads", ctx.threads, "-q", "-o", tmp)
        return make

    maps4 = ctx.cached(f"maps_{tag}_h4.tif", sweep("0,90,180,270"))
    maps8 = ctx.cached(f"maps_{tag}_h8.tif", sweep("0,45,90,135,180,225,270,315"))
    figs = {}
    for m in "LEA":
        f = ctx.fig(f"maps4_{m}.png")
        ctx.trav_run("render", "panel", maps4, "--select", f"{m} ", "--cols", 4, "--hillshade", terrain,
                     "--title", f"{m} at 1.3 m/s, 4 headings (hawaii_w_area300, {2 * half:g} x {2 * half:g} m)", "-o", f)
        figs[m] = f
    fc = ctx.fig("cost8.png")
    ctx.trav_run("render", "panel", maps8, "--cost", "--cols", 4, "--hillshade", terrain,
                 "--title", "the paper's cost (E~/L~ + A) u, 8 headings", "-o", fc)

    # how directional the maps are: per point, the spread of L over the 8 headings
    a, desc, _, _ = read_maps(maps8)
    L = np.stack([a[i] for i, d in enumerate(desc) if d.startswith("L ")])
    E = np.stack([a[i] for i, d in enumerate(desc) if d.startswith("E ")])
    A = np.stack([a[i] for i, d in enumerate(desc) if d.startswith("A ")])
    ok = np.isfinite(L).all(0)
    spread = (L.max(0) - L.min(0))[ok]
    rows = []
    nums = {}
    for name, v in (("L", L), ("E", E), ("A", A)):
        vv = v[:, ok]
        rows.append([name, f"{np.mean(vv):.2f}", f"{np.mean(vv < 0.5):.0%}",
                     f"{np.mean(vv.max(0) - vv.min(0)):.2f}"])
        nums[name] = {"mean": float(np.mean(vv)), "below_half": float(np.mean(vv < 0.5)),
                      "mean_heading_spread": float(np.mean(vv.max(0) - vv.min(0)))}
    nums["points"] = int(ok.sum())
    hd = np.array([float(d.split("h=")[1].split("deg")[0]) for d in desc if d.startswith("L ")])
    lm = np.array([np.mean(L[i][ok]) for i in range(L.shape[0])])
    nums["mean_L_by_heading"] = dict(zip(map(str, hd.tolist()), lm.tolist()))
    nums["L_spread_gt_0.5"] = float(np.mean(spread > 0.5))
    body = (
        f"`trav sweep` over a {2 * half:g} x {2 * half:g} m window of the Hawaii area `{terrain.name}` (centre {x:.0f} E, {y:.0f} N, "
        f"EPSG:32605), {spacing:g} m spacing, at 1.3 m/s. A track (the straight linear feature of the "
        "terrain README) crosses lava levees there: the closest we have to the paper's Laxsjo terrain with "
        "a road and a ditch beside it. Hillshade under the maps; arrows give the driving direction.\n\n"
        f"![L, 4 headings]({ctx.rel(figs['L'])})\n\n![E, 4 headings]({ctx.rel(figs['E'])})\n\n"
        f"![A, 4 headings]({ctx.rel(figs['A'])})\n\n"
        f"![cost, 8 headings]({ctx.rel(fc)})\n\n"
        "How the maps depend on the heading, over the 8 headings at each point:\n\n"
        + md_table(["measure", "mean", "share < 0.5", "mean spread over headings (max - min)"], rows)
        + f"\n\nAt {nums['L_spread_gt_0.5']:.0%} of the points, L changes by more than 0.5 between headings. "
        f"Over the window, the mean L is lowest heading {hd[int(np.argmin(lm))]:g} deg ({lm.min():.2f}) and "
        f"highest heading {hd[int(np.argmax(lm))]:g} deg ({lm.max():.2f}). The paper's maps also depend "
        "strongly on the direction. It gives no numbers for this figure, so the comparison is qualitative: "
        "the pictures against its Fig. 7.")
    return Section(TITLE, body, nums, [])
