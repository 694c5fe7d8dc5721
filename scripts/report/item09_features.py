"""Item 9: the paper's Fig. 13, feature sensitivity.

At random points x of every scanned terrain, a random heading t and its
mirror t' about the downhill direction of a Gaussian-smoothed (sigma 3 m)
height field have the same slope along the driving direction.  A model that
only knew slope and roughness would give L(x, t) = L(x, t'); the spread of
eps_L = L(x, t) - L(x, t') per roughness interval says how much the network
reacts to direction-dependent features.  Roughness: the surface area within
3 m over the area of the plane tilted by the mean slope there.
"""

from __future__ import annotations

import json

import numpy as np

from common import load_terrain, Section, md_table, plt, spearman
from drive_common import fmt, predict, wtag

TITLE = "Feature sensitivity (Fig. 13)"
NEEDS_DATA = False  # reads no dataset: a partial report (--only) of such items makes none

SIGMA = 3.0        # m, the Gaussian smoothing of the normals (the paper: about the wheelbase)
RADIUS = 3.0       # m, the roughness disc
SPEED = 1.3
PER_PATCH = 1000   # points per 50 x 50 m (the paper: 1000 per patch)
MIN_BIN = 20
MARGIN = 6.0       # m from the edges: the 10 x 5 m patch stays on the terrain in every heading


def smooth(z, sigma_cells):
    """Gaussian smoothing, separable, by FFT along each axis (numpy only:
    there is no scipy here).  The least-squares plane is taken out first and
    the residual mirrored at the edges, so a plane is kept exactly and the
    edges do not bend the slope."""
    z = np.asarray(z, np.float64)
    jj, ii = np.mgrid[0:z.shape[0], 0:z.shape[1]]
    A = np.column_stack([np.ones(z.size), jj.ravel(), ii.ravel()])
    coef = np.linalg.lstsq(A, z.ravel(), rcond=None)[0]
    plane = (A @ coef).reshape(z.shape)
    r = int(np.ceil(4 * sigma_cells))
    k = np.exp(-0.5 * (np.arange(-r, r + 1) / sigma_cells) ** 2)
    k /= k.sum()
    out = z - plane
    for ax in (0, 1):
        a = np.moveaxis(out, ax, -1)
        pad = np.pad(a, [(0, 0), (r, r)], mode="symmetric")
        n = pad.shape[-1] + len(k) - 1
        f = np.fft.irfft(np.fft.rfft(pad, n) * np.fft.rfft(k, n), n)
        a = f[..., 2 * r: 2 * r + a.shape[-1]]     # the 'same' part of the full convolution
        out = np.moveaxis(a, -1, ax)
    return out + plane


def roughness(z, cell, jj, ii, radius):
    """Surface-area ratio in a disc around nodes (jj, ii): the mean area
    element sqrt(1 + zx^2 + zy^2) over that of the plane with the disc's mean
    gradient (>= 1, = 1 on any plane)."""
    zy, zx = np.gradient(np.asarray(z, np.float64), cell)
    el = np.sqrt(1 + zx * zx + zy * zy)
    rc = int(radius / cell)
    dj, di = np.mgrid[-rc:rc + 1, -rc:rc + 1]
    disc = dj * dj + di * di <= (radius / cell) ** 2
    dj, di = dj[disc], di[disc]
    out = np.empty(len(jj))
    for a in range(0, len(jj), 2000):          # in blocks: points x disc cells
        J = jj[a:a + 2000, None] + dj[None]
        I = ii[a:a + 2000, None] + di[None]
        gx, gy = zx[J, I].mean(1), zy[J, I].mean(1)
        out[a:a + 2000] = el[J, I].mean(1) / np.sqrt(1 + gx * gx + gy * gy)
    return out


def edges(rmax):
    """The paper's intervals: four from 1 to 1.01, two from 1.01 to 1.02,
    then 0.01 steps."""
    e = [1.0, 1.0025, 1.005, 1.0075, 1.01, 1.015, 1.02]
    while e[-1] < rmax:
        e.append(round(e[-1] + 0.01, 4))
    return np.array(e)


def terrains(ctx):
    p = sorted(q for q in ctx.real_dir.glob("*.json") if q.with_suffix(".tif").exists())
    return p[:1] if ctx.quick else p


def _compute(ctx, per, out):
    """eps_L and roughness at random points of every terrain -> out (.npz)."""
    import libtrav
    rng = np.random.default_rng(2024)
    eps, rough, used = [], [], []
    with libtrav.Network(str(ctx.weights)) as net:
        for side in terrains(ctx):
            meta = json.loads(side.read_text())
            hm = load_terrain(side.with_suffix(".tif"))   # the GeoTIFF (the repo's copies have no .npy)
            z = hm.heights.astype(np.float64)
            cell = hm.cell
            g = hm.grid
            ny, nx = z.shape
            m = int(np.ceil(MARGIN / cell))
            n = max(1, int(round(per * (nx - 1) * (ny - 1) * cell * cell / 2500.0)))
            jj = rng.integers(m, ny - m, n)
            ii = rng.integers(m, nx - m, n)
            zs = smooth(z, SIGMA / cell)
            sy, sx = np.gradient(zs, cell)        # d/drow (southward), d/dcol (east)
            gx, gy = sx[jj, ii], -sy[jj, ii]      # gradient with y pointing north
            down = np.arctan2(-gy, -gx)           # the downhill direction
            t = rng.uniform(-np.pi, np.pi, n)
            tm = 2 * down - t                     # the mirror heading: same slope along it
            x = g.x0_m + ii * cell
            y = g.y0_m - jj * cell
            L1 = predict(hm, net, x, y, t, SPEED)[:, 0]
            L2 = predict(hm, net, x, y, tm, SPEED)[:, 0]
            ok = np.isfinite(L1) & np.isfinite(L2)
            eps.append((L1 - L2)[ok])
            rough.append(roughness(z, cell, jj[ok], ii[ok], RADIUS))
            used.append((side.stem, int(ok.sum()), meta.get("effective_resolution_m")))
            hm.close()
    np.savez(out, eps=np.concatenate(eps), rough=np.concatenate(rough),
             names=np.array([u[0] for u in used]), counts=np.array([u[1] for u in used]),
             eff=np.array([np.nan if u[2] is None else u[2] for u in used], float))


def run(ctx) -> Section:
    per = 150 if ctx.quick else PER_PATCH
    # the points, eps_L and roughness are cached (keyed by the weights and the terrains)
    names = [p.stem for p in terrains(ctx)]
    cache = ctx.cached(f"features/eps_{wtag(ctx)}_{per}_{len(names)}.npz", lambda tmp: _compute(ctx, per, tmp))
    z = np.load(cache, allow_pickle=False)
    eps, rough = z["eps"], z["rough"]
    used = [(str(n), int(k), float(e)) for n, k, e in zip(z["names"], z["counts"], z["eff"])]
    e = edges(float(rough.max()))
    idx = np.digitize(rough, e) - 1
    rows, bins = [], []
    for b in range(len(e) - 1):
        sel = idx == b
        k = int(sel.sum())
        if k < MIN_BIN:
            continue
        rmsd, sd = float(np.sqrt(np.mean(eps[sel] ** 2))), float(np.std(eps[sel]))
        bins.append({"lo": float(e[b]), "hi": float(e[b + 1]), "n": k, "rmsd": rmsd, "std": sd,
                     "mean": float(eps[sel].mean())})
        rows.append([f"{e[b]:.4f}-{e[b + 1]:.4f}", k, fmt(rmsd, 3), fmt(sd, 3)])
    mid = [(b["lo"] + b["hi"]) / 2 for b in bins]
    trend = spearman(mid, [b["rmsd"] for b in bins]) if len(bins) > 2 else float("nan")
    rms_all = float(np.sqrt(np.mean(eps ** 2)))
    numbers = {"n_points": int(len(eps)), "terrains": used, "bins": bins, "rmsd_all": rms_all,
               "spearman_rmsd_vs_roughness": trend,
               "roughness_quantiles": [float(q) for q in np.quantile(rough, [0.05, 0.5, 0.95])],
               "n_omitted": int(len(eps) - sum(b["n"] for b in bins))}
    fig = _figure(ctx, bins)
    differs = []
    if np.isfinite(trend) and trend < 0.5:
        differs.append(f"RMSD of eps_L vs roughness: ours rank correlation {trend:.2f}, "
                       "the paper: a general rising trend")
    q = numbers["roughness_quantiles"]
    first = bins[0] if bins else None
    body = [
        f"{len(eps)} random points (about {per} per 50 x 50 m) on {len(used)} scanned terrains "
        f"({', '.join(u[0] for u in used)}; the large *_area* files overlap some of the patches), at "
        f"least {MARGIN:g} m from the edges; a random heading t and its mirror t' about the downhill "
        f"direction of the heights smoothed with a Gaussian of sigma {SIGMA:g} m (numpy FFT convolution); "
        f"eps_L = L(x, t) - L(x, t') from `sample_patches` + `Network.predict` at {SPEED} m/s; roughness = "
        f"surface area within {RADIUS:g} m / area of the plane tilted by the mean slope there (0.25 m "
        f"grid). Intervals as the paper's, those with fewer than {MIN_BIN} points omitted "
        f"({numbers['n_omitted']} points).",
        "",
        md_table(["roughness", "points", "RMSD eps_L", "std eps_L"], rows),
        "",
        f"![RMSD and std of eps_L per roughness interval]({ctx.rel(fig)})",
        "",
        f"Overall RMSD of eps_L {rms_all:.3f}; rank correlation of the RMSD with the interval's roughness "
        f"{fmt(trend)} (the paper: RMSD rises with roughness, goes to zero as roughness approaches 1 and "
        "plateaus above 1.15; it gives the figure only, no numbers). "
        + (f"In the smoothest interval ({first['lo']:.4f}-{first['hi']:.4f}) the RMSD is {first['rmsd']:.3f}. "
           if first else "")
        + f"Our roughness: 5 / 50 / 95 % quantiles {q[0]:.3f} / {q[1]:.3f} / {q[2]:.3f}.",
        "",
        "Where and why we differ: the paper's shape (zero at roughness 1, rising with roughness) is "
        + ("reproduced" if np.isfinite(trend) and trend >= 0.5 else "not reproduced")
        + f" here. Our intervals with at least {MIN_BIN} points end at roughness "
        + (f"{bins[-1]['hi']:.2f}" if bins else "-")
        + (", so the paper's plateau above 1.15 cannot be checked on these terrains"
           if not bins or bins[-1]["hi"] <= 1.15 else "")
        + ". Our terrains are ALS ground models TIN-interpolated at 0.25 m with an effective resolution of "
        "0.6-1.3 m: the small stones and stumps of the paper's 0.1 m DEM are not in them, the roughness "
        "here comes from lava ridges, scarps and TIN facets.",
    ]
    return Section(TITLE, "\n".join(body), numbers=numbers, differs=differs)


def _figure(ctx, bins):
    p = plt()
    fig, ax = p.subplots(figsize=(6, 3.4))
    x = np.arange(len(bins))
    ax.plot(x, [b["rmsd"] for b in bins], "o-", label="RMSD of eps_L")
    ax.plot(x, [b["std"] for b in bins], "s--", label="std of eps_L")
    ax.set_xticks(x)
    ax.set_xticklabels([f"{b['lo']:.3f}" for b in bins], rotation=60, fontsize=7)
    ax.set_xlabel("roughness interval (lower edge)")
    ax.set_ylabel("eps_L = L(t) - L(t')")
    ax2 = ax.twinx()
    ax2.bar(x, [b["n"] for b in bins], color="grey", alpha=0.2)
    ax2.set_ylabel("points", color="grey")
    ax.legend(fontsize=7)
    fig.tight_layout()
    path = ctx.fig("item09_features.png")
    fig.savefig(path, dpi=100)
    p.close(fig)
    return path
