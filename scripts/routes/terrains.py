"""The benchmark's terrains (docs/routes.md, "Terrains"): procedural validation
terrains, regions of the scanned areas, and synthetic obstacle courses
composed of `trav terrain synthetic` features; and the GeoTIFF crops the
diagnosis runs `trav sim truth` on.

Every terrain is a GeoTIFF made once under ctx.cache/terrains/ (ctx.cached).
GeoTIFFs are written with tifffile and the GeoTIFF tags (pixel scale, tie
point and, for the scanned areas, the source's GeoKeys, so the CRS is kept):
the build's GDAL reads them as it reads trav's own.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from common import ReportError, read_maps

GEO_TAGS = (34735, 34736, 34737)     # GeoKeyDirectory, GeoDoubleParams, GeoAsciiParams


@dataclass
class Terrain:
    name: str
    kind: str                 # procedural | scanned | synthetic
    what: str                 # one line for the docs
    make: object = None       # callable(ctx, tmp_path)
    d_range: tuple = (40.0, 100.0)     # straight start-goal distance of its pairs (m)
    n_pairs: int = 12


# --- GeoTIFF writing ---------------------------------------------------------

def _geotags(src) -> list:
    """The GeoKeys of a GeoTIFF as tifffile extratags (empty without a CRS)."""
    import tifffile
    out = []
    with tifffile.TiffFile(src) as tf:
        tags = tf.pages[0].tags
        for code in GEO_TAGS:
            if code in tags:
                t = tags[code]
                v = t.value
                if code == 34737:
                    out.append((code, "s", 0, v, True))
                elif code == 34736:
                    out.append((code, "d", len(v), tuple(v), True))
                else:
                    out.append((code, "H", len(v), tuple(v), True))
    return out


def write_geotiff(path, z, x_edge: float, y_edge: float, cell: float, geo=()) -> None:
    """A float32 heights GeoTIFF: pixel (0, 0)'s north-west edge at (x_edge,
    y_edge), square cells; geo: GeoKey extratags (_geotags)."""
    import tifffile
    tags = [(33550, "d", 3, (cell, cell, 0.0), True),
            (33922, "d", 6, (0.0, 0.0, 0.0, x_edge, y_edge, 0.0), True), *geo]
    tifffile.imwrite(str(path), np.ascontiguousarray(z, np.float32), extratags=tags,
                     compression="zlib", photometric="minisblack")


def crop(src, dst, xmin: float, xmax: float, ymin: float, ymax: float) -> tuple:
    """The cells of terrain src whose centres lie in [xmin, xmax] x [ymin, ymax]
    (clipped to the terrain) -> GeoTIFF dst, CRS kept.  Returns the crop's
    node extent (x0, x1, y0, y1)."""
    a, _, gt, _ = read_maps(str(src))
    if gt is None:
        raise ReportError(f"{src}: no georeference")
    z = a[0]
    cell = gt[1]
    cx = gt[0] + (np.arange(z.shape[1]) + 0.5) * cell
    cy = gt[3] - (np.arange(z.shape[0]) + 0.5) * cell
    cols = np.flatnonzero((cx >= xmin - 1e-6) & (cx <= xmax + 1e-6))
    rows = np.flatnonzero((cy >= ymin - 1e-6) & (cy <= ymax + 1e-6))
    if len(cols) < 2 or len(rows) < 2:
        raise ReportError(f"crop [{xmin}, {xmax}] x [{ymin}, {ymax}] holds no cells of {src}")
    c0, c1, r0, r1 = cols[0], cols[-1] + 1, rows[0], rows[-1] + 1
    write_geotiff(dst, z[r0:r1, c0:c1], gt[0] + c0 * cell, gt[3] - r0 * cell, cell, _geotags(src))
    return float(cx[c0]), float(cx[c1 - 1]), float(cy[r1 - 1]), float(cy[r0])


def node_extent(tif) -> tuple:
    """(x0, x1, y0, y1, cell) of a terrain's nodes (pixel centres)."""
    _, _, gt, _ = read_maps(str(tif))
    a = read_maps(str(tif))[0]
    cell = gt[1]
    ny, nx = a.shape[1:]
    return (gt[0] + cell / 2, gt[0] + (nx - 0.5) * cell, gt[3] - (ny - 0.5) * cell, gt[3] - cell / 2, cell)


# --- the kinds ---------------------------------------------------------------

def procedural(seed: int, size: float, cell: float):
    def make(ctx, tmp):
        ctx.trav_run("terrain", "procedural", "--seed", seed, "--size", size, "--cell", cell,
                     "--threads", 1, "-o", tmp)
    return make


def scanned(area: str, local: tuple):
    """A region (local metres from the area's south-west corner: x0, x1, y0,
    y1) of a scanned area of ctx.real_dir, cropped with a 6 m rim so that
    the maps cover the whole region."""
    def make(ctx, tmp):
        dem = ctx.real_dir / f"{area}.tif"
        info = json.loads(dem.with_suffix(".json").read_text())
        w = info["origin"]["x_west_edge"]
        s = info["origin"]["y_north_edge"] - info["shape_rows_cols"][0] * info["cell_size_m"]
        crop(dem, tmp, w + local[0] - 6, w + local[1] + 6, s + local[2] - 6, s + local[3] + 6)
    return make


def course(size: float, cell: float, features: list):
    """A synthetic obstacle course: the sum of the heights of several
    `trav terrain synthetic KIND ... --center X,Y` terrains on one grid
    (features: lists of their arguments)."""
    def make(ctx, tmp):
        total, gt = None, None
        for k, f in enumerate(features):
            part = tmp.with_name(f"{tmp.stem}.f{k}.tif")
            ctx.trav_run("terrain", "synthetic", *f, "--size", size, "--cell", cell, "-o", part)
            a, _, gt, _ = read_maps(str(part))
            total = a[0].astype(np.float64) if total is None else total + a[0]
            part.unlink()
        write_geotiff(tmp, total, gt[0], gt[3], gt[1])
    return make


def terrains(quick: bool) -> list:
    """The benchmark's terrains; quick: two small ones."""
    if quick:
        return [Terrain("proc34_30m", "procedural", "procedural seed 34 (difficulty 0.01), 30 m",
                        procedural(34, 30, 0.1), (12.0, 18.0), 2),
                Terrain("course_steps_q", "synthetic", "a 0.5 m step on a 6 deg incline, 30 m",
                        course(30, 0.1, [["incline", "--deg", 6, "--angle", 90],
                                         ["step", "--height", 0.5, "--smooth", 0.3, "--angle", 0]]),
                        (12.0, 18.0), 2)]
    proc = [Terrain(f"proc{s}", "procedural",
                    f"procedural validation terrain seed {s} (difficulty {d}), 50 x 50 m, 0.05 m cells",
                    procedural(s, 50, 0.05), (20.0, 35.0), 8)
            for s, d in ((34, "0.01"), (38, "0.49"), (31, "0.64"))]
    real = [Terrain("hawaii_ridges", "scanned",
                    "hawaii_w_area300, local 40-160 m E x 110-230 m N: lava ridges cut by a smooth band",
                    scanned("hawaii_w_area300", (40, 160, 110, 230))),
            Terrain("hawaii_south", "scanned",
                    "hawaii_w_area300, local 160-280 m E x 20-140 m N: lava flow surface",
                    scanned("hawaii_w_area300", (160, 280, 20, 140))),
            Terrain("bcts_forest", "scanned",
                    "bcts_s_area, local 10-140 m E x 160-290 m N: forest floor with hummocks, knolls and gullies",
                    scanned("bcts_s_area", (10, 140, 160, 290)))]
    syn = [Terrain("course_slopes_ditches", "synthetic",
                   "80 m: 8 deg incline, a 2.5 m hill, two ring ditches (1 m, 0.7 m deep), a 0.4 m step",
                   course(80, 0.1, [["incline", "--deg", 8, "--angle", 45],
                                    ["hill", "--height", 2.5, "--width", 14, "--center", "20,58"],
                                    ["ditch", "--depth", 1.0, "--width", 2.3, "--radius", 7, "--center", "52,28"],
                                    ["ditch", "--depth", 0.7, "--width", 2.0, "--radius", 5, "--center", "26,24"],
                                    ["step", "--height", 0.4, "--smooth", 0.3, "--angle", 120,
                                     "--center", "56,56"]]),
                   (40.0, 70.0), 10),
           Terrain("course_steps", "synthetic",
                   "80 m: terraces of 0.3, 0.6 and 0.9 m steps on a 5 deg cross slope, a 1.2 m deep ring ditch",
                   course(80, 0.1, [["incline", "--deg", 5, "--angle", 90],
                                    ["step", "--height", 0.3, "--smooth", 0.3, "--angle", 0, "--center", "22,40"],
                                    ["step", "--height", 0.6, "--smooth", 0.4, "--angle", 0, "--center", "40,40"],
                                    ["step", "--height", 0.9, "--smooth", 0.5, "--angle", 0, "--center", "58,40"],
                                    ["ditch", "--depth", 1.2, "--width", 2.3, "--radius", 6, "--center", "40,62"]]),
                   (40.0, 70.0), 10)]
    return proc + real + syn


def make_all(ctx, quick: bool) -> list:
    """[(Terrain, tif path)] made (cached) under ctx.cache/terrains/."""
    out = []
    for t in terrains(quick):
        p = ctx.cached(f"terrains/{t.name}.tif", lambda tmp, t=t: t.make(ctx, tmp))
        out.append((t, p))
    return out
