"""Item 10: complementarity of the measures (paper Fig. 15): Spearman rank
correlations between L, E, A on the validation set, their 2-D histograms,
and L against slope and roughness on the scanned terrains."""

from __future__ import annotations

import numpy as np

from common import Section, differs, load_terrain, md_table, pitch_along, plt, read_maps, spearman

TITLE = "Complementarity of the measures (paper Fig. 15)"
PAPER = {"L-E": -0.77, "L-A": -0.07, "E-A": -0.01}


def verdict(rho) -> str:
    """The comparison with the paper, in words, from the numbers."""
    le, la, ea = rho["L-E"], rho["L-A"], rho["E-A"]
    out = []
    if le < -0.5:
        out.append(f"As in the paper, L and E are strongly negatively correlated ({le:+.2f} against "
                   "-0.77): high energy per metre goes with spinning wheels or a slope too steep to climb.")
    else:
        out.append(f"L and E are less correlated than in the paper ({le:+.2f} against -0.77).")
    if max(abs(la), abs(ea)) < 0.2:
        out.append("A is nearly independent of both, as in the paper, so the three measures carry "
                   "complementary information.")
    else:
        out.append(f"A is more tied to L and E than in the paper (L-A {la:+.2f}, E-A {ea:+.2f}).")
    return " ".join(out)


def run(ctx) -> Section:
    from item08_velocity import load
    from item09_features import RADIUS, roughness
    files = ctx.datasets("validation")
    _, y, _ = load(ctx, files, 3000 if ctx.quick else 0)
    rho = {"L-E": spearman(y[:, 0], y[:, 1]), "L-A": spearman(y[:, 0], y[:, 2]),
           "E-A": spearman(y[:, 1], y[:, 2])}
    mid = (y[:, 0] > 0.1) & (y[:, 0] < 0.9) & (y[:, 1] > 0.1) & (y[:, 1] < 0.9)
    rho_mid = spearman(y[mid, 0], y[mid, 1]) if mid.sum() > 10 else float("nan")
    P = plt()
    fig, axs = P.subplots(1, 3, figsize=(10, 3.2))
    for ax, (i, j) in zip(axs, ((0, 1), (0, 2), (1, 2))):
        h, _, _ = np.histogram2d(y[:, i], y[:, j], bins=30, range=[[0, 1], [0, 1]])
        ax.imshow(np.log1p(h.T), origin="lower", extent=[0, 1, 0, 1], cmap="viridis")
        k = "LEA"[i] + "-" + "LEA"[j]
        ax.set_xlabel("LEA"[i])
        ax.set_ylabel("LEA"[j])
        ax.set_title(f"Spearman {rho[k]:+.2f} (paper {PAPER[k]:+.2f})")
    fig.suptitle("validation records (log counts)")
    f1 = ctx.fig("correlations.png")
    fig.savefig(f1)
    P.close(fig)

    # L against slope along the heading and roughness, scanned terrains (model, 8 headings)
    scan = sorted(p for p in ctx.real_dir.glob("*.tif") if "area" not in p.name)
    if ctx.quick:
        scan = scan[:1]
    sp = 2.0 if ctx.quick else 1.0
    Ls, Ss, Rs = [], [], []
    for t in scan:
        out = ctx.cache / "pred" / f"sweep8_{t.stem}_s{sp:g}.tif"
        out.parent.mkdir(parents=True, exist_ok=True)
        ctx.trav_run("sweep", "--no-tap", "--terrain", t, "--weights", ctx.weights, "--headings", 8, "--speed", 1.3,
                     "--spacing", sp, "--threads", ctx.threads, "-q", "-o", out)
        a, desc, gt, _ = read_maps(out)
        z, _, zgt, _ = read_maps(t)
        from common import grid_points
        X, Y = grid_points(gt, a.shape[1:])
        # roughness (item 9's definition) at the nearest node of each point
        # with map data whose 3 m disc lies on the terrain
        ci = np.clip(((X - zgt[0]) / zgt[1]).astype(int), 0, z.shape[2] - 1)
        ri = np.clip(((Y - zgt[3]) / zgt[5]).astype(int), 0, z.shape[1] - 1)
        m = int(np.ceil(RADIUS / zgt[1])) + 1
        inner = ((ri >= m) & (ri < z.shape[1] - m) & (ci >= m) & (ci < z.shape[2] - m)
                 & np.isfinite(a[0::3]).any(0))
        R = np.full(X.shape, np.nan)
        R[inner] = roughness(z[0], zgt[1], ri[inner], ci[inner], RADIUS)
        with load_terrain(t) as hm:
            for i, d in enumerate(desc):
                if not d.startswith("L "):
                    continue
                h = float(d.split("h=")[1].split("deg")[0])
                S = np.degrees(np.arctan(pitch_along(hm, X, Y, np.radians(h), ctx.threads)))
                ok = np.isfinite(a[i]) & np.isfinite(S) & np.isfinite(R)
                Ls.append(a[i][ok])
                Ss.append(S[ok])
                Rs.append(R[ok])
    L, S, R = np.concatenate(Ls), np.concatenate(Ss), np.concatenate(Rs)
    rho_s = spearman(L, np.abs(S))
    rho_r = spearman(L, R)
    fig, axs = P.subplots(1, 2, figsize=(8, 3.2))
    for ax, x, lab, rg in ((axs[0], S, "slope along the heading (deg, + uphill)", (-35, 35)),
                           (axs[1], R, "roughness (surface-area ratio, 3 m)", (1.0, np.percentile(R, 99.5)))):
        h, _, _ = np.histogram2d(x, L, bins=[30, 20], range=[rg, [0, 1]])
        ax.imshow(np.log1p(h.T), origin="lower", aspect="auto", extent=[rg[0], rg[1], 0, 1], cmap="viridis")
        ax.set_xlabel(lab)
        ax.set_ylabel("L predicted")
    fig.suptitle(f"scanned terrains, 8 headings, 1.3 m/s: Spearman L-|slope| {rho_s:+.2f}, "
                 f"L-roughness {rho_r:+.2f}")
    f2 = ctx.fig("L_slope_roughness.png")
    fig.savefig(f2)
    P.close(fig)

    nums = {"spearman": rho, "spearman_L_E_intermediate": rho_mid, "records": int(len(y)),
            "scanned_L_abs_slope": rho_s, "scanned_L_roughness": rho_r, "scanned_points": int(len(L))}
    diff = [d for k in PAPER for d in [differs(f"Spearman {k}", rho[k], PAPER[k])] if d and abs(PAPER[k]) > 0.1]
    rows = [[k, f"{rho[k]:+.2f}", f"{PAPER[k]:+.2f}"] for k in PAPER]
    rows.append(["L-E where both in [0.1, 0.9]", f"{rho_mid:+.2f}", "weak, negative"])
    body = (
        f"Spearman's rank correlation between the simulated measures of the {len(y):,} validation records:\n\n"
        + md_table(["pair", "ours", "paper"], rows)
        + f"\n\n![correlations]({ctx.rel(f1)})\n\n"
        f"On the scanned terrains ({len(scan)} patches, {sp:g} m, 8 headings, the model's L): Spearman of L "
        f"with the absolute slope along the heading {rho_s:+.2f}, with the roughness (surface-area ratio "
        f"within 3 m, as in item 9) {rho_r:+.2f}.\n\n![L against slope and roughness]({ctx.rel(f2)})\n\n"
        + verdict(rho))
    return Section(TITLE, body, nums, diff)
