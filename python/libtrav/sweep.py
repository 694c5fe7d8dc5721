"""Traversability maps from Python: the C sweep (trav/sweep.h), numpy out.

    import libtrav as lt
    with lt.HeightMap.from_transform(z, gt) as hm, lt.Network("weights/trav-default.trvw") as net:
        r = lt.sweep(hm, net, speeds=1.3, headings=8, spacing=1.0)
    r.L[0, 2]            # locomotion at 1.3 m/s, heading 90 deg (north): (ny, nx), row 0 = north
    r.transform          # GDAL geotransform of the maps (pixel corners)
    r.descriptions[0]    # "L h=0deg v=1.30", as `trav sweep` names its bands

One call of trav_sweep_run, the function `trav sweep` runs, on the same point
grid (trav_hmap_sample_grid_tap, or with tap=False trav_hmap_sample_grid;
trav_hmap_region for a region): for the same terrain,
weights and options the maps are the CLI's floats bit for bit, for any
thread count.
"""

from __future__ import annotations

import math
import os
import threading
import warnings
from ctypes import byref, c_double

import numpy as np

from . import _lib
from .errors import TravInvalidError, TravNonFiniteError
from .hmap import Grid, HeightMap, _grid_struct, _grid_tuple, _number
from .network import Network
from .outfile import replacing

__all__ = ["sweep", "SweepResult", "SpeedOutsideWarning", "band_description",
           "MAX_HEADINGS", "MAX_SPEEDS", "MEASURES"]

#: trav/sweep.h limits
MAX_HEADINGS = 360
MAX_SPEEDS = 64
#: sampling modes (trav_sweep_sampling, trav/sweep.h)
SAMPLING = {"auto": 0, "exact": 1, "snap": 2}
#: where the convolutions run (trav_sweep_trunk, trav/sweep.h)
TRUNK = {"auto": 0, "patch": 1}
#: the measures of axis 2 of SweepResult.maps
MEASURES = ("L", "E", "A")


class SpeedOutsideWarning(UserWarning):
    """A sweep speed lies outside the range the network was trained on (the
    maps there are extrapolations; `trav sweep` prints the same warning)."""


def _fmt_g(v: float) -> str:
    return "%g" % v


def band_description(measure: str, heading_rad: float, speed_mps: float) -> str:
    """The band description `trav sweep` writes: ``"L h=45deg v=1.30"``
    (heading in degrees to 1e-6, %g; speed %.2f)."""
    deg = heading_rad * (180.0 / 3.14159265358979323846)
    x = deg * 1e6
    r = math.copysign(math.floor(abs(x) + 0.5), x) / 1e6  # C round(): half away from zero
    return f"{measure} h={_fmt_g(r)}deg v={speed_mps:.2f}"


class SweepResult:
    """The maps of one sweep and their georeference.

    Attributes:
        maps:      (n_speeds, n_headings, 3, ny, nx) float32, the C sweep's own
                   layout, which is also `trav sweep`'s band order: ``maps[s, h, m]``
                   is measure m (0 L, 1 E, 2 A) at speed s and heading h, a
                   north-up raster (row 0 = north, column 0 = west); NaN where the
                   10 x 5 m patch leaves the terrain
        L, E, A:   views of `maps`, (n_speeds, n_headings, ny, nx) each
        bands:     view (n_speeds * n_headings * 3, ny, nx): band k of the GeoTIFF
                   `trav sweep` writes is ``bands[k]``, described ``descriptions[k]``
        descriptions: list of band descriptions, ``"L h=45deg v=1.30"``
        speeds:    (n_speeds,) float64, m/s
        headings:  (n_headings,) float64, radians (0 = east, counter-clockwise)
        headings_deg: the same in degrees
        grid:      Grid of the sweep points (the maps' pixel centres)
        transform: GDAL geotransform (west edge, spacing, 0, north edge, 0, -spacing)
        affine:    the same as affine.Affine coefficients (a, b, c, d, e, f)
        crs:       the terrain's CRS string, or None
        stats:     dict n_points, n_poses, n_invalid, n_speed_outside, seconds,
                   n_grid (poses from a rotated grid), n_snapped (of those, moved
                   onto it), n_dense (of those, with shared convolutions)
        nodata:    NaN
    """

    nodata = float("nan")

    def __init__(self, maps: np.ndarray, speeds, headings, grid: Grid, crs=None, stats=None,
                 metadata=None):
        if not isinstance(maps, np.ndarray):  # keep an np.memmap given as out=
            maps = np.asarray(maps)
        S, H = len(speeds), len(headings)
        if maps.shape != (S, H, 3, grid.ny, grid.nx):
            raise TravInvalidError(
                -1, f"SweepResult: maps of shape {maps.shape}, expected "
                f"{(S, H, 3, grid.ny, grid.nx)} (speeds, headings, L/E/A, ny, nx)")
        self.maps = maps
        self.speeds = np.asarray(speeds, dtype=np.float64).copy()
        self.headings = np.asarray(headings, dtype=np.float64).copy()
        self.grid = grid
        self.crs = crs
        self.stats = dict(stats or {})
        # provenance: the TRAV_* keys `trav sweep` writes into its maps (docs/sweeps.md)
        self.metadata = dict(metadata or {})

    # ---- views ------------------------------------------------------------

    @property
    def L(self) -> np.ndarray:
        return self.maps[:, :, 0]

    @property
    def E(self) -> np.ndarray:
        return self.maps[:, :, 1]

    @property
    def A(self) -> np.ndarray:
        return self.maps[:, :, 2]

    @property
    def bands(self) -> np.ndarray:
        g = self.grid
        return self.maps.reshape(-1, g.ny, g.nx)

    @property
    def shape(self) -> tuple:
        """(ny, nx) of each map."""
        return (self.grid.ny, self.grid.nx)

    @property
    def headings_deg(self) -> np.ndarray:
        return self.headings * (180.0 / 3.14159265358979323846)

    @property
    def descriptions(self) -> list:
        return [band_description(m, h, v) for v in self.speeds for h in self.headings
                for m in MEASURES]

    @property
    def transform(self) -> tuple:
        return self.grid.transform

    @property
    def affine(self) -> tuple:
        return self.grid.affine

    @property
    def spacing(self) -> float:
        return self.grid.cell_m

    def coords(self) -> tuple:
        """(x (nx,), y (ny,)): map coordinates of the pixel centres (the sweep points)."""
        return self.grid.coords()

    def speed_index(self, speed=None) -> int:
        """Index of `speed` in :attr:`speeds` (within 1e-3 m/s; None: 0)."""
        if speed is None:
            return 0
        v = _number(speed, "speed")
        for s, w in enumerate(self.speeds):
            if abs(w - v) < 1e-3:
                return s
        raise TravInvalidError(-1, f"no maps at {v:g} m/s (the sweep has "
                               f"{', '.join('%g' % w for w in self.speeds)} m/s)")

    def heading_index(self, heading_deg: float) -> int:
        """Index of the heading `heading_deg` (degrees, modulo 360, within 1e-3 deg)."""
        d = np.mod(self.headings_deg - float(heading_deg) + 180.0, 360.0) - 180.0
        k = int(np.argmin(np.abs(d)))
        if abs(d[k]) > 1e-3:
            raise TravInvalidError(-1, f"no maps for heading {heading_deg:g} deg (the sweep "
                                   f"has {', '.join('%g' % h for h in self.headings_deg)})")
        return k

    def to_rasterio(self, path, **profile) -> None:
        """Write the maps as one float32 GeoTIFF with `trav sweep`'s bands,
        descriptions, georeference, NaN nodata and provenance (the TRAV_*
        metadata of :attr:`metadata`), compressed as `trav sweep` compresses
        (deflate, floating-point predictor, 256 x 256 tiles); needs rasterio.
        `trav plan`, `trav render` and `trav compare` read the file.  Extra
        `profile` items (e.g. compress="lzw") go to rasterio.open and win.
        Written to a temporary name beside `path`, then renamed."""
        try:
            import rasterio
        except ImportError as e:
            from .errors import TravUnsupportedError
            raise TravUnsupportedError(-11, "SweepResult.to_rasterio needs the rasterio "
                                       "package (pip install rasterio)") from e
        from affine import Affine
        b = self.bands
        prof = dict(driver="GTiff", width=self.grid.nx, height=self.grid.ny, count=b.shape[0],
                    dtype="float32", nodata=float("nan"),
                    transform=Affine.from_gdal(*self.transform),
                    compress="deflate", predictor=3, tiled=True, blockxsize=256,
                    blockysize=256, interleave="band")
        if self.crs:
            prof["crs"] = self.crs
        prof.update(profile)
        path = os.fspath(path)
        with replacing(path) as tmp, rasterio.open(tmp, "w", **prof) as ds:
            ds.write(b)
            for k, d in enumerate(self.descriptions):
                ds.set_band_description(k + 1, d)
            ds.update_tags(**{k: str(v) for k, v in self.metadata.items()})

    def __repr__(self) -> str:
        g = self.grid
        ns, nh = len(self.speeds), len(self.headings)
        return (f"SweepResult({ns} speed{'s' * (ns != 1)} x {nh} heading{'s' * (nh != 1)} x "
                f"L/E/A on {g.ny} x {g.nx} points at {g.cell_m:g} m, "
                f"x0={g.x0_m:.10g}, y0={g.y0_m:.10g})")


def _as_network(net):
    if isinstance(net, Network):
        return net, False
    if isinstance(net, (str, bytes, os.PathLike)):
        return Network(os.fsdecode(net)), True
    raise TravInvalidError(-1, f"sweep: net must be a Network or a .trvw path, "
                           f"not {type(net).__name__}")


def _headings(headings):
    """(n, radians array or None for the library's k * 2 pi / n)."""
    if isinstance(headings, (int, np.integer)) and not isinstance(headings, bool):
        n = int(headings)
        if not 1 <= n <= MAX_HEADINGS:
            raise TravInvalidError(-1, f"sweep: headings={n}: the number of headings must be "
                                   f"in 1..{MAX_HEADINGS}")
        return n, None
    try:
        h = np.array(headings, dtype=np.float64).reshape(-1) if np.ndim(headings) <= 1 \
            else None
    except (TypeError, ValueError) as e:
        raise TravInvalidError(-1, f"sweep: headings must be a count or a sequence of "
                               f"radians, not {headings!r}") from e
    if h is None:
        raise TravInvalidError(-1, f"sweep: headings must be 1-D, got shape "
                               f"{np.shape(headings)}")
    if not 1 <= h.size <= MAX_HEADINGS:
        raise TravInvalidError(-1, f"sweep: {h.size} headings (1..{MAX_HEADINGS})")
    if not np.all(np.isfinite(h)):
        k = int(np.argmin(np.isfinite(h)))
        raise TravNonFiniteError(-4, f"sweep: heading {k} is not finite ({h[k]})")
    deg = h * (180.0 / 3.14159265358979323846)
    for a in range(h.size):
        for b in range(a + 1, h.size):
            d = math.fmod(abs(deg[a] - deg[b]), 360.0)
            if min(d, 360.0 - d) < 1e-6:
                raise TravInvalidError(
                    -1, f"sweep: headings {a} and {b} ({deg[a]:g} and {deg[b]:g} deg) are the "
                    "same heading: the maps would have two bands of the same name")
    return h.size, np.ascontiguousarray(h)


def _speeds(speeds):
    try:
        v = np.array(speeds, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise TravInvalidError(-1, f"sweep: speeds must be m/s numbers, not {speeds!r}") from e
    if v.ndim > 1:
        raise TravInvalidError(-1, f"sweep: speeds must be a number or 1-D, got shape {v.shape}")
    v = np.ascontiguousarray(v.reshape(-1))
    if not 1 <= v.size <= MAX_SPEEDS:
        raise TravInvalidError(-1, f"sweep: {v.size} speeds (1..{MAX_SPEEDS})")
    bad = ~(np.isfinite(v) & (v > 0))
    if bad.any():
        k = int(np.argmax(bad))
        raise TravInvalidError(-1, f"sweep: speed {k} = {v[k]:g} m/s must be finite and > 0")
    cents = np.floor(v * 100.0 + 0.5)  # the descriptions' "v=%.2f" (llround, v > 0)
    for a in range(v.size):
        for b in range(a + 1, v.size):
            if cents[a] == cents[b]:
                raise TravInvalidError(
                    -1, f"sweep: speeds {a} and {b} ({v[a]:g} and {v[b]:g} m/s) are the same "
                    "to 0.01 m/s: the maps would have two bands of the same name")
    return v


def _point_grid(hm: HeightMap, spacing: float, region, tap: bool = True) -> Grid:
    out = _lib.GridStruct()
    err = _lib.new_error()
    if region is None:
        f = _lib.trav_hmap_sample_grid_tap if tap else _lib.trav_hmap_sample_grid
        st = f(hm._handle(), spacing, byref(out), byref(err))
        _lib.check(st, err, "sweep: sample grid")
    else:
        try:
            xmin, xmax, ymin, ymax = (float(v) for v in region)
        except (TypeError, ValueError) as e:
            raise TravInvalidError(-1, f"sweep: region must be (xmin, xmax, ymin, ymax) in "
                                   f"metres, not {region!r}") from e
        if tap:  # the edges inward to multiples of the spacing, as trav sweep --region
            b = (c_double * 4)(xmin, xmax, ymin, ymax)
            _lib.trav_grid_tap_bounds(b, spacing)
            xmin, xmax, ymin, ymax = b
        st = _lib.trav_hmap_region(hm._handle(), xmin, xmax, ymin, ymax, spacing, byref(out),
                                    byref(err))
        _lib.check(st, err, "sweep: region")
    return _grid_tuple(out)


def sweep(hm: HeightMap, net, speeds=1.3, headings=8, spacing: float = 1.0, region=None,
          threads: int = 0, *, clamp: bool = True, progress=None,
          out: np.ndarray | None = None, sampling: str = "auto",
          trunk: str = "auto", tap: bool = True) -> SweepResult:
    """L, E, A maps of the network `net` over the terrain `hm`, for every
    heading and speed, through the C sweep (trav_sweep_run) -- the maps
    `trav sweep` computes, bit for bit, on the same inputs.

    hm:       a HeightMap
    net:      a Network, or the path of a .trvw weights file (loaded and closed)
    speeds:   target speed(s) in m/s (a number or a sequence, at most 64);
              speeds outside the network's trained range are evaluated anyway
              with a SpeedOutsideWarning
    headings: a count n -> the headings k * 360/n deg (the CLI's --headings n),
              or a sequence of headings in RADIANS (0 = east, counter-
              clockwise; np.radians(deg) gives the CLI's --heading-deg values)
    spacing:  point spacing in metres: the pixel centres of a `spacing` raster
              whose pixel edges lie on multiples of the spacing, inside the
              terrain's extent (tap=True, the grid of `trav sweep` and
              `trav sim truth`), or laid from the extent's north-west corner
              (tap=False: the CLI's --no-tap)
    region:   None, or (xmin, xmax, ymin, ymax) in map metres (the CLI's
              --region; with tap its edges move inward to multiples of the spacing)
    tap:      target-aligned pixels, like gdalwarp -tap (True, the CLI's default)
    threads:  OpenMP threads, 0 = the OpenMP default (results do not depend on it)
    clamp:    clamp the outputs to [0, 1] (False: the CLI's --raw)
    sampling: "auto" (rotated-grid sampling where it is exact, else per
              patch), "exact" (per patch everywhere: the CLI's --exact) or
              "snap" (rotated grid everywhere, points moved <= 0.078 m: --snap);
              docs/sweeps.md
    trunk:    "auto" (a trav-cnn-2 network shares its convolutions over the
              rotated grids: the same outputs within 1e-5, faster) or "patch"
              (the convolutions per patch always)
    progress: None or callable(done, total) -> truthy to cancel (then
              TravCancelledError); called after each task (a heading x 1024
              points) from the thread that runs the C sweep, not the caller's.
              Ctrl-C stops the sweep within a task and raises KeyboardInterrupt
    out:      None, or a writable C-contiguous float32 array of shape
              (n_speeds, n_headings, 3, ny, nx) to fill (e.g. an np.memmap for
              maps larger than memory); it becomes the result's `maps`

    Memory: the maps (4 bytes x 3 x speeds x headings x points, the result
    itself) plus about 1.5 MB per thread; no patch array is ever built (each
    thread samples 64 patches at a time), so a large terrain costs nothing
    beyond the HeightMap already held.

    Returns a SweepResult.  Errors: TravRangeError (region off the terrain),
    TravInvalidError (bad spacing, speeds, headings, out), TravNonFiniteError
    (a non-finite heading).
    """
    if not isinstance(hm, HeightMap):
        raise TravInvalidError(-1, f"sweep: hm must be a HeightMap, not {type(hm).__name__}")
    spacing = _number(spacing, "spacing")
    threads = int(threads)
    if threads < 0:
        raise TravInvalidError(-1, f"sweep: threads must be >= 0, got {threads}")
    v = _speeds(speeds)
    nh, hrad = _headings(headings)
    grid = _point_grid(hm, spacing, region, bool(tap))

    p = _lib.trav_sweep_params_default()
    p.n_headings = nh
    p.headings_rad = hrad.ctypes.data_as(_lib.c_double_p) if hrad is not None else None
    p.n_speeds = v.size
    p.speeds_mps = v.ctypes.data_as(_lib.c_double_p)
    p.clamp = 1 if clamp else 0
    if sampling not in SAMPLING:
        raise TravInvalidError(-1, f"sweep: sampling must be one of {', '.join(SAMPLING)}, "
                               f"not {sampling!r}")
    p.sampling = SAMPLING[sampling]
    if trunk not in TRUNK:
        raise TravInvalidError(-1, f"sweep: trunk must be one of {', '.join(TRUNK)}, "
                               f"not {trunk!r}")
    p.trunk = TRUNK[trunk]
    p.n_threads = threads
    headings_rad = np.array([_lib.trav_sweep_heading(byref(p), k) for k in range(nh)])

    gs = _grid_struct(grid)
    n = int(_lib.trav_sweep_out_size(byref(gs), byref(p)))
    shape = (v.size, nh, 3, grid.ny, grid.nx)
    if n == 0:
        raise TravInvalidError(-1, f"sweep: {grid.nx} x {grid.ny} points x {nh} headings x "
                               f"{v.size} speeds is too large to address")
    if out is None:
        maps = np.empty(shape, dtype=np.float32)
    else:
        if (not isinstance(out, np.ndarray) or out.dtype != np.float32
                or out.shape != shape or not out.flags.c_contiguous
                or not out.flags.writeable):
            raise TravInvalidError(
                -1, f"sweep: out must be a writable C-contiguous float32 array of shape "
                f"{shape} (speeds, headings, L/E/A, ny, nx)")
        maps = out

    net, own = _as_network(net)
    try:  # an own network is closed here on error, else by the sweep's thread
        if net.closed:
            raise TravInvalidError(-1, "sweep: the network is closed")
        lo, hi = net.info["speed_min_mps"], net.info["speed_max_mps"]
        for w in v:
            if w < lo or w > hi:
                warnings.warn(f"speed {w:.2f} m/s is outside the range the network was trained "
                              f"on ({lo:.2f} .. {hi:.2f} m/s): its predictions there are "
                              f"extrapolations", SpeedOutsideWarning, stacklevel=2)
    except BaseException:
        if own:
            net.close()
        raise
    meta = _provenance(net, hm, v, headings_rad, spacing, clamp, sampling)
    stats = _run_cancellable(net, own, hm, gs, p, maps, progress, keep=(v, hrad))
    return SweepResult(maps, v, headings_rad, grid, crs=hm.crs, metadata=meta, stats={
        "n_points": int(stats.n_points), "n_poses": int(stats.n_poses),
        "n_invalid": int(stats.n_invalid), "n_speed_outside": int(stats.n_speed_outside),
        "seconds": float(stats.seconds), "n_grid": int(stats.n_grid),
        "n_snapped": int(stats.n_snapped), "n_dense": int(stats.n_dense)})


def _provenance(net, hm, speeds, headings_rad, spacing, clamp, sampling) -> dict:
    """The TRAV_* provenance keys of `trav sweep` (tools/sweep_meta.c) that a
    Python sweep knows: the library, the network file and its SHA-256, the
    speeds, headings, spacing and the terrain's CRC-32."""
    import hashlib
    m = {"TRAV_VERSION": _lib.trav_version().decode("ascii"),
         "TRAV_PRODUCT": "traversability maps (libtrav.sweep, Python)",
         "TRAV_BANDS": "for each speed, for each heading: L, E, A (band descriptions "
                       "'L h=DEGdeg v=SPEED')",
         "TRAV_SPEEDS": ",".join("%g" % w for w in speeds), "TRAV_SPEED_UNIT": "m/s",
         "TRAV_HEADINGS_DEG": ",".join("%g" % (h * 180.0 / math.pi) for h in headings_rad),
         "TRAV_HEADING_CONVENTION": "degrees, 0 = east (+x), counter-clockwise, "
                                    "90 = north (+y)",
         "TRAV_SPACING_M": "%.17g" % spacing, "TRAV_CLAMPED": "yes" if clamp else "no",
         "TRAV_SAMPLING": sampling, "TRAV_TERRAIN_CRC32": "%08x" % hm.crc32}
    path = getattr(net, "path", None)
    if path and os.path.isfile(path):
        h = hashlib.sha256()
        with open(path, "rb") as f:
            for chunk in iter(lambda: f.read(1 << 20), b""):
                h.update(chunk)
        m["TRAV_WEIGHTS"] = path
        m["TRAV_WEIGHTS_SHA256"] = h.hexdigest()
    return m


def _run_cancellable(net, own, hm, gs, p, maps, progress, keep=()):
    """trav_sweep_run in a worker thread, so that the calling thread stays in
    Python and gets Ctrl-C (KeyboardInterrupt) at once; the C sweep then stops
    at its next task through the progress callback, and the exception is
    re-raised once it has returned (the buffers are never freed under it).
    Returns the stats, or raises the progress callback's exception or the
    library's error.  `own`: close `net` when the sweep has returned."""
    cancel = threading.Event()
    state = {"exc": None, "st": None}
    stats = _lib.SweepStatsStruct()
    err = _lib.new_error()

    def cb(done, total, _ud):
        if cancel.is_set():
            return 1
        if progress is None:
            return 0
        try:
            return 1 if progress(done, total) else 0
        except BaseException as e:  # the callback's own error: stop, re-raise later
            state["exc"] = e
            return 1

    c_cb = _lib.PROGRESS_FN(cb)
    p.progress = c_cb
    hmh = hm._handle()

    finished = threading.Event()

    def work(held=(hm, net, maps, gs, p, c_cb, keep)):
        try:
            state["st"] = _lib.trav_sweep_run(net._h, hmh, byref(gs), byref(p),
                                              maps.ctypes.data_as(_lib.c_float_p), maps.size,
                                              byref(stats), byref(err))
        finally:
            if own:
                net.close()
            finished.set()

    # (An Event, not Thread.join: in Python 3.11 a join interrupted by Ctrl-C
    # can mark a still running thread as finished.)
    threading.Thread(target=work, name="libtrav-sweep", daemon=True).start()
    try:
        while not finished.wait(0.25):
            pass
    except BaseException:  # KeyboardInterrupt (or another async exception): cancel, wait
        cancel.set()
        finished.wait()
        raise
    if state["exc"] is not None:
        raise state["exc"]
    _lib.check(state["st"], err, "sweep")
    return stats
