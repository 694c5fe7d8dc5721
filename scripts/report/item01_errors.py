"""Item 1: model errors, the paper's Table 2, plain and L-balanced."""

from __future__ import annotations

import numpy as np

from common import Section, differs, md_table, plt

TITLE = "Model errors (paper Table 2)"
PAPER = {  # loss, L, E, A (%)
    "training": (10.3, 12.3, 10.0, 8.4),
    "validation": (10.8, 13.7, 11.1, 7.5),
    "generalization": (7.7, 9.8, 5.4, 7.8),
}


def run(ctx) -> Section:
    import libtrav
    from libtrav.evaluate import evaluate_set
    from libtrav.train import TerrainSet

    max_rec = 3000 if ctx.quick else 0
    rows, nums, diff = [], {}, []
    per_bin = {}
    with libtrav.Network(str(ctx.weights)) as net:
        for g in ("training", "validation", "generalization"):
            files = ctx.datasets(g)
            if not files:
                continue
            tot, n_all = np.zeros(3), 0
            berr, bn = np.zeros((10, 3)), np.zeros(10)
            for f in files:
                ts = TerrainSet(f, None, max_rec)
                mae, n, be, b = evaluate_set(net, ts, threads=ctx.threads)
                ts.hm.close()
                tot += mae * n
                n_all += n
                berr += be
                bn += b
            mae = tot / max(n_all, 1)
            occ = bn > 0
            bal = (berr[occ] / bn[occ, None]).mean(0)
            per_bin[g] = np.where(occ[:, None], berr / np.maximum(bn, 1)[:, None], np.nan)
            p = PAPER[g]
            rows.append([f"{g} ({len(files)} sets)", f"{n_all:,}", f"{100 * mae.mean():.1f}",
                         *(f"{100 * v:.1f}" for v in mae), f"{100 * bal.mean():.1f}",
                         *(f"{100 * v:.1f}" for v in bal), " / ".join(str(v) for v in p)])
            nums[g] = {"records": n_all, "sets": len(files), "mae": mae.tolist(), "loss": float(mae.mean()),
                       "mae_balanced": bal.tolist(), "loss_balanced": float(bal.mean()),
                       "L_bin_counts": bn.astype(int).tolist(),
                       "L_bin_mae": per_bin[g].tolist()}
            for i, m in enumerate(("loss", "L", "E", "A")):
                ours = 100 * (mae.mean() if i == 0 else mae[i - 1])
                d = differs(f"{g} {m} error", ours, p[i], " %")
                if d:
                    diff.append(d)

    # the errors per tenth of the true L: what the balanced figure averages
    P = plt()
    fig, axs = P.subplots(1, 3, figsize=(10, 2.8), sharey=True)
    x = (np.arange(10) + 0.5) / 10
    for k, (ax, m) in enumerate(zip(axs, "LEA")):
        for g, c in zip(per_bin, ("tab:blue", "tab:orange", "tab:green")):
            ax.plot(x, 100 * per_bin[g][:, k], "o-", color=c, label=g, ms=3)
        ax.set_xlabel("true L (tenths)")
        ax.set_title(f"MAE of {m}")
        ax.grid(alpha=0.3)
    axs[0].set_ylabel("error (%)")
    axs[0].legend(fontsize=7)
    f1 = ctx.fig("errors_by_L.png")
    fig.savefig(f1)
    P.close(fig)

    body = (
        "Mean absolute error x 100 (the paper's \"error (%)\") of the shipped model on every record of each "
        "group (`libtrav.evaluate`, the C forward pass `trav sweep` uses). The loss is the mean of the three "
        "measures. The L-balanced columns average the error over the ten tenths of the true L, so poor "
        "ground counts as much as good. The training/validation split is the one the weights record.\n\n"
        + md_table(["", "records", "loss", "L", "E", "A", "L-balanced loss", "L", "E", "A",
                    "paper: loss / L / E / A"], rows)
        + "\n\n![errors per tenth of L](" + ctx.rel(f1) + ")\n\n"
        "The errors by tenth of the true L show where the model is weak. A plain mean weights each tenth by "
        "its share of the records; the balanced mean gives each tenth the same weight. The paper gives only "
        "the plain mean. Our generalization set is the 0.25 m real patches (effective resolution 0.6-1.3 m, "
        "mostly good ground). Most of its records are easy, so its plain error is low, and the balanced "
        "error is the fairer figure. The paper's generalization set is SCA Laxsjo at 0.1 m, which we do "
        "not have.")
    return Section(TITLE, body, nums, diff)
