"""Item 8: velocity dependency (paper Fig. 13): 2-D histograms of L, E, A
against the target speed on the validation set, normalized per speed column."""

from __future__ import annotations

import numpy as np

from common import Section, md_table, plt

TITLE = "Velocity dependency (paper Fig. 13)"


def load(ctx, files, max_rec):
    """Target speed, simulated [L, E, A] and predicted [L, E, A] of the records."""
    import libtrav
    from libtrav.evaluate import evaluate_set  # noqa: F401  (same sampler and network path)
    from libtrav.train import TerrainSet
    v, y, p = [], [], []
    with libtrav.Network(str(ctx.weights)) as net:
        for f in files:
            ts = TerrainSet(f, None, max_rec)
            buf = np.empty((8192, 64, 32), np.float32)
            for a in range(0, len(ts), 8192):
                b = min(a + 8192, len(ts))
                pt, ok = libtrav.sample_patches(ts.hm, ts.poses[a:b], out=buf[:b - a], threads=ctx.threads)
                out = np.clip(net.predict(pt, ts.v[a:b], threads=ctx.threads), 0, 1)
                p.append(out[ok])
                y.append(ts.y[a:b][ok])
                v.append(ts.v[a:b][ok])
            ts.hm.close()
    return np.concatenate(v), np.concatenate(y), np.concatenate(p)


def verdict(slope) -> str:
    """The paper's findings checked against the trends, in words."""
    a = "rises" if slope["A"] > 0.02 else "does not rise clearly"
    le = ("L falls and E rises" if slope["L"] < 0 and slope["E"] > 0 else
          f"L {'falls' if slope['L'] < 0 else 'rises'} and E {'rises' if slope['E'] > 0 else 'falls'}")
    return (f"The paper finds that A rises clearly with the speed, and that L tends to fall and E to rise. "
            f"Here A {a} with the speed, and {le}. The paper puts part of the L and E trend down to the "
            "data generation: stuck vehicles leave a fixed amount of data, and a fast vehicle gets stuck "
            "more often. Our collection uses the same rule (5 stuck windows, then a respawn).")


def run(ctx) -> Section:
    files = ctx.datasets("validation")
    v, y, p = load(ctx, files, 3000 if ctx.quick else 0)
    P = plt()
    vb = np.linspace(0.07, 2.69, 14)
    fig, axs = P.subplots(2, 3, figsize=(11, 6), sharex=True)
    rows, nums = [], {}
    for row, (src, data) in enumerate((("simulated", y), ("predicted", p))):
        for k, n in enumerate("LEA"):
            h, _, _ = np.histogram2d(v, data[:, k], bins=[vb, np.linspace(0, 1, 21)])
            col = h.sum(1, keepdims=True)
            hn = np.where(col > 0, h / np.maximum(col, 1), np.nan)
            ax = axs[row, k]
            ax.imshow(hn.T, origin="lower", aspect="auto", extent=[vb[0], vb[-1], 0, 1], cmap="magma",
                      vmin=0, vmax=np.nanpercentile(hn, 98))
            mids = 0.5 * (vb[1:] + vb[:-1])
            means = [data[(v >= a) & (v < b), k].mean() if ((v >= a) & (v < b)).any() else np.nan
                     for a, b in zip(vb[:-1], vb[1:])]
            ax.plot(mids, means, "c.-", lw=1, label="column mean")
            ax.set_title(f"{n} {src}")
            if row == 1:
                ax.set_xlabel("target speed (m/s)")
            if k == 0:
                ax.set_ylabel("value")
            nums[f"{n}_{src}_mean_by_speed"] = [None if not np.isfinite(m) else float(m) for m in means]
    axs[0, 0].legend(fontsize=7, loc="lower left")
    fig.suptitle("validation records: each speed column normalized to 1")
    f = ctx.fig("velocity.png")
    fig.savefig(f)
    P.close(fig)
    thirds = [(0.07, 0.94), (0.94, 1.82), (1.82, 2.70)]
    for a, b in thirds:
        m = (v >= a) & (v < b)
        rows.append([f"{a:.2f}-{b:.2f}", f"{int(m.sum()):,}",
                     *(f"{y[m, k].mean():.2f} / {p[m, k].mean():.2f}" for k in range(3)),
                     f"{np.mean(y[m, 0] < 0.5):.0%}"])
    slope = {n: float(np.polyfit(v, y[:, k], 1)[0]) for k, n in enumerate("LEA")}
    nums["slope_per_mps_simulated"] = slope
    nums["records"] = int(len(v))
    body = (
        f"All {len(v):,} records of the {len(files)} validation datasets (target speed U[0.07, 2.69] m/s), "
        "simulated and as the model predicts them for the same patches and speeds. Each speed column of a "
        "histogram is normalized to sum to 1.\n\n"
        f"![velocity]({ctx.rel(f)})\n\n"
        + md_table(["target speed (m/s)", "records", "mean L sim / pred", "mean E sim / pred",
                    "mean A sim / pred", "share stuck-like (L < 0.5)"], rows)
        + f"\n\nLinear trend of the simulated measures per m/s: L {slope['L']:+.3f}, E {slope['E']:+.3f}, "
        f"A {slope['A']:+.3f}. " + verdict(slope))
    return Section(TITLE, body, nums, [])
