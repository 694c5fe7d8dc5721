"""Item 7: the paper's Fig. 10, dependency on spatial resolution.

Every 50 m scanned patch is resampled to coarser cells (`trav terrain
resample`: block average, then bilinear back onto the original 0.25 m grid)
and swept (`trav sweep`, 8 headings at 1.3 m/s, 0.5 m spacing: 100 x 100
points); the error of a resolution is the mean |difference| to the sweep of
the original terrain, per measure, divided by the same error of the coarsest
(50 m: the patch becomes one flat block, all spatial information gone).
"""

from __future__ import annotations

import json

import numpy as np

from common import Section, md_table, pct, plt, read_maps
from drive_common import wtag

TITLE = "Dependency on spatial resolution (Fig. 10)"
NEEDS_DATA = False  # reads no dataset: a partial report (--only) of such items makes none

CELLS = (0.5, 1, 2, 5, 10, 20, 50)
SPEED = 1.3


def patches(ctx):
    """The 50 m scanned patches (not the large *_area* files)."""
    return sorted(p for p in ctx.real_dir.glob("*.tif") if "_area" not in p.stem)


def _sweep(ctx, tif, tag, spacing, headings):
    def make(tmp):
        ctx.trav_run("sweep", "--no-tap", "--terrain", tif, "--spacing", spacing, "--headings", headings,
                     "--speed", SPEED, "--threads", ctx.threads, "-q", "-o", tmp)
    return ctx.cached(f"resolution/{tag}_sw{spacing:g}_h{headings}_{wtag(ctx)}.tif", make)


def run(ctx) -> Section:
    pats = patches(ctx)
    cells = CELLS
    spacing, headings = 0.5, 8
    if ctx.quick:
        pats, cells, spacing, headings = pats[:1], (1, 50), 2.0, 2
    errs = {c: np.zeros(3) for c in cells}     # sum of |diff| per measure
    cnt = {c: np.zeros(3) for c in cells}
    per_patch = {}
    eff = []
    for tif in pats:
        side = tif.with_suffix(".json")
        if side.exists():
            eff.append(float(json.loads(side.read_text()).get("effective_resolution_m", np.nan)))
        ref, _, _, _ = read_maps(str(_sweep(ctx, tif, tif.stem, spacing, headings)))
        per_patch[tif.stem] = {}
        for c in cells:
            res = ctx.cached(f"resolution/{tif.stem}_r{c:g}.tif",
                             lambda tmp: ctx.trav_run("terrain", "resample", tif, "--cell", c, "-o", tmp))
            a, _, _, _ = read_maps(str(_sweep(ctx, res, f"{tif.stem}_r{c:g}", spacing, headings)))
            d = np.abs(a - ref)                       # bands: (L, E, A) per heading
            row = []
            for m in range(3):
                dm = d[m::3]
                ok = np.isfinite(dm)
                errs[c][m] += dm[ok].sum()
                cnt[c][m] += ok.sum()
                row.append(float(dm[ok].mean()))
            per_patch[tif.stem][str(c)] = row
    mean = {c: errs[c] / np.maximum(cnt[c], 1) for c in cells}
    coarse = mean[cells[-1]]
    norm = {c: mean[c] / coarse for c in cells}
    numbers = {"cells": list(cells), "mean_abs": {str(c): mean[c].tolist() for c in cells},
               "normalized": {str(c): norm[c].tolist() for c in cells}, "per_patch": per_patch,
               "patches": [p.stem for p in pats], "effective_resolution_m": eff}
    # the coarsest cell with a normalized error below 10 % for every measure
    below = [c for c in cells if np.all(norm[c] < 0.10)]
    fine_ok = max(below) if below else None
    numbers["coarsest_below_10pct"] = fine_ok
    fig = _figure(ctx, cells, norm)
    rows = [[f"{c:g}", *[pct(norm[c][m]) for m in range(3)], *[f"{mean[c][m]:.3f}" for m in range(3)]]
            for c in cells]
    differs = []
    c0 = cells[0]
    if c0 == 0.5 and np.any(norm[c0] < 0.10):
        differs.append("resolution 0.5 m: ours below 10 % for " + ", ".join(
            q for q, v in zip("LEA", norm[c0]) if v < 0.10) + " (the paper needs <= 0.25 m for < 10 %)")
    # the same per group of patches with similar effective resolution (by site)
    effs = dict(zip([p.stem for p in pats], eff)) if len(eff) == len(pats) else {}
    groups = {}
    for stem in per_patch:
        groups.setdefault(stem.split("_")[0], []).append(stem)
    gl = []
    for gname, stems in sorted(groups.items()):
        def gnorm(c, m):
            return float(np.mean([per_patch[t][str(c)][m] for t in stems]) /
                         np.mean([per_patch[t][str(cells[-1])][m] for t in stems]))
        er = [effs[t] for t in stems if t in effs]
        gl.append(f"{gname} ({len(stems)} patches, effective resolution "
                  + (f"{min(er):.2f}-{max(er):.2f} m" if er else "?") + "): L "
                  + " / ".join(f"{100 * gnorm(c, 0):.1f}" for c in cells[:2]) + " % (the flat terrain's mean |L| "
                  f"error: {np.mean([per_patch[t][str(cells[-1])][0] for t in stems]):.3f})")
        numbers.setdefault("groups", {})[gname] = {str(c): [gnorm(c, m) for m in range(3)] for c in cells}
    order = sorted(range(3), key=lambda m: -float(np.mean([norm[c][m] for c in cells[:-1]])))
    eff_txt = (f"{min(eff):.2f}-{max(eff):.2f} m" if eff else "unknown")
    body = [
        f"{len(pats)} scanned 50 m patches ({', '.join(p.stem for p in pats)}; 0.25 m grid) resampled with "
        f"`trav terrain resample --cell C` (block average to C, bilinear back onto the 0.25 m grid) and swept "
        f"with `trav sweep` ({headings} headings, {SPEED} m/s, {spacing:g} m spacing) on the original and on "
        "each resampled terrain. Error = mean |difference| to the original's maps over every point, heading "
        "and patch (points whose patch leaves the terrain excluded), normalized by the error of the coarsest "
        f"resolution ({cells[-1]:g} m: flat).",
        "",
        md_table(["cell (m)", "L (% of flat)", "E (% of flat)", "A (% of flat)",
                  "mean abs L", "mean abs E", "mean abs A"], rows),
        "",
        f"![error vs resolution]({ctx.rel(fig)})",
        "",
        f"Most sensitive to resolution (mean normalized error over the resolutions): "
        f"{' > '.join('LEA'[m] for m in order)} (the paper: L and A need a finer resolution than E). "
        + (f"Every measure stays below 10 % up to {fine_ok:g} m cells; " if fine_ok is not None else
           "No resampled resolution keeps every measure below 10 %; ")
        + "the paper needs 0.25 m or finer for < 10 % (its DEM was 0.1 m). Normalized L error at "
        + " / ".join(f"{c:g}" for c in cells[:2]) + " m per site: " + "; ".join(gl) + ".",
        "",
        f"Where and why we differ: our terrains' own grid is 0.25 m, but their effective resolution is "
        f"{eff_txt} (ALS ground points, TIN-interpolated; the `effective_resolution_m` of the sidecars): "
        "details finer than that are not in the data, so block-averaging to 0.5 or 1 m removes little that the "
        "model could react to, and our errors at 0.5-1 m are probably lower than a 0.1 m DEM would give. The curve "
        "measures the sensitivity to the features these data do resolve; it cannot show what is lost between "
        "0.1 and 0.6 m. The finest resampling here is 0.5 m (the paper's starts at 0.1 m). The per-site "
        "numbers do not isolate the effective resolution: the gentler site's maps hardly change even on a flat "
        "terrain, so its normalized error is a ratio of small numbers, and the pooled curve is dominated by "
        "the rougher patches.",
    ]
    return Section(TITLE, "\n".join(body), numbers=numbers, differs=differs)


def _figure(ctx, cells, norm):
    p = plt()
    fig, ax = p.subplots(figsize=(5, 3.4))
    for m, (q, col) in enumerate(zip("LEA", ("tab:green", "tab:orange", "tab:purple"))):
        ax.plot(cells, [100 * norm[c][m] for c in cells], "o-", color=col, label=q)
    ax.axhline(10, color="grey", lw=0.6, ls="--")
    ax.set_xscale("log")
    ax.set_xlabel("resampled cell size (m)")
    ax.set_ylabel("mean |error| (% of the flat-terrain error)")
    ax.legend()
    ax.grid(True, which="both", lw=0.3)
    fig.tight_layout()
    path = ctx.fig("item07_resolution.png")
    fig.savefig(path, dpi=100)
    p.close(fig)
    return path
