"""Heightmaps and heading-aligned patch sampling (trav/hmap.h, trav/patch.h).

Grid convention (the same as a north-up GeoTIFF and as the numpy array read
from one, so nothing is ever flipped): ``heights[j, i]`` with row ``j = 0``
the NORTH edge and rows going south, column ``i = 0`` the WEST edge; node
``(i, j)`` lies at ``x = x0 + i * cell``, ``y = y0 - j * cell``; the surface
between nodes is bilinear and covers ``[x0, x0 + (nx-1) cell] x
[y0 - (ny-1) cell, y0]``.  For a raster whose pixels are areas the node is
the pixel centre: ``x0 = west_edge + cell/2``, ``y0 = north_edge - cell/2``
(:meth:`HeightMap.from_sidecar` does this).

Patch geometry (trav/patch.h): 64 x 32 points at 0.15625 m covering 10 m
along the heading by 5 m across, centred on the pose; row 0 is the FRONT,
column 0 the LEFT; values are bilinear heights minus the height at the pose.
"""

from __future__ import annotations

import ctypes
import json
import math
import os
from ctypes import byref, c_double, c_float, c_size_t
from typing import NamedTuple

import numpy as np

from . import _lib
from .errors import TravInvalidError, TravNonFiniteError, TravRangeError

__all__ = [
    "Grid",
    "HeightMap",
    "sample_patches",
    "patch_offsets",
    "PATCH_ROWS",
    "PATCH_COLS",
    "PATCH_SIZE",
    "PATCH_LENGTH_M",
    "PATCH_WIDTH_M",
    "PATCH_SPACING_M",
    "PATCH_HALF_DIAG_M",
]

# trav/patch.h
PATCH_ROWS = 64
PATCH_COLS = 32
PATCH_SIZE = PATCH_ROWS * PATCH_COLS
PATCH_LENGTH_M = 10.0
PATCH_WIDTH_M = 5.0
PATCH_SPACING_M = PATCH_LENGTH_M / PATCH_ROWS
PATCH_HALF_DIAG_M = 5.4854


class Grid(NamedTuple):
    """A grid descriptor (trav_grid): nodes, spacing and the north-west node.

    The nodes are the pixel centres of a north-up raster of square
    ``cell_m`` pixels: node ``(i, j)`` (column i from the west, row j from
    the north) is at ``x = x0_m + i cell_m``, ``y = y0_m - j cell_m``.
    :attr:`transform` / :attr:`affine` give that raster's georeference
    (pixel corners, as GDAL and rasterio use them) and
    :meth:`from_transform` goes back."""
    nx: int
    ny: int
    cell_m: float
    x0_m: float
    y0_m: float

    @property
    def shape(self) -> tuple:
        """(ny, nx): the shape of an array on this grid (row 0 = north)."""
        return (self.ny, self.nx)

    @property
    def transform(self) -> tuple:
        """GDAL geotransform of the raster whose pixel centres are the nodes:
        ``(west_edge, cell, 0.0, north_edge, 0.0, -cell)`` with
        ``west_edge = x0 - cell/2``, ``north_edge = y0 + cell/2`` -- what
        `trav` writes into its GeoTIFFs.  ``affine.Affine.from_gdal(*t)``
        makes a rasterio transform of it."""
        c = self.cell_m
        return (self.x0_m - 0.5 * c, c, 0.0, self.y0_m + 0.5 * c, 0.0, -c)

    @property
    def affine(self) -> tuple:
        """The same georeference as the six coefficients ``(a, b, c, d, e, f)``
        of an ``affine.Affine`` (rasterio's ``dataset.transform``):
        ``(cell, 0, west_edge, 0, -cell, north_edge)``; ``Affine(*g.affine)``."""
        t = self.transform
        return (t[1], t[2], t[0], t[4], t[5], t[3])

    def coords(self) -> tuple:
        """``(x, y)``: the nodes' x of every column (nx,) and y of every row (ny,),
        float64, computed as the library does (``x0 + i * cell``, ``y0 - j * cell``)."""
        x = self.x0_m + np.arange(self.nx, dtype=np.float64) * self.cell_m
        y = self.y0_m - np.arange(self.ny, dtype=np.float64) * self.cell_m
        return x, y

    @classmethod
    def from_transform(cls, transform, shape) -> "Grid":
        """The node grid of a raster of `shape` (ny, nx) georeferenced by
        `transform` (a GDAL geotransform 6-tuple, or an ``affine.Affine``):
        nodes at the pixel centres.  Rotated or sheared transforms, rasters
        that are not north-up and non-square pixels raise TravInvalidError."""
        if len(tuple(shape)) != 2:
            raise TravInvalidError(-1, f"shape must be (ny, nx), got {tuple(shape)!r}")
        ny, nx = (int(v) for v in shape)
        cell, x0, y0 = _nodes_from_transform(transform)
        return cls(nx, ny, cell, x0, y0)


def _grid_struct(g: Grid) -> _lib.GridStruct:
    return _lib.GridStruct(int(g.nx), int(g.ny), float(g.cell_m), float(g.x0_m),
                           float(g.y0_m))


def _grid_tuple(s: _lib.GridStruct) -> Grid:
    return Grid(int(s.nx), int(s.ny), float(s.cell_m), float(s.x0_m), float(s.y0_m))


def _transform_coeffs(t):
    """(a, b, c, d, e, f) -- x = a col + b row + c, y = d col + e row + f --
    of a GDAL geotransform 6-sequence or an affine.Affine-like object."""
    if all(hasattr(t, k) for k in "abcdef") and not isinstance(t, (str, bytes)):
        try:
            co = tuple(float(getattr(t, k)) for k in "abcdef")
        except (TypeError, ValueError) as e:
            raise TravInvalidError(-1, f"transform {t!r}: coefficients a..f are not numbers") \
                from e
        return co
    try:
        v = tuple(float(x) for x in t)
    except (TypeError, ValueError) as e:
        raise TravInvalidError(
            -1, f"transform must be a GDAL geotransform (c, a, b, f, d, e) of 6 numbers "
            f"or an affine.Affine, not {t!r}") from e
    if len(v) == 9:  # the 3 x 3 matrix of an Affine given as a plain sequence
        if v[6:] != (0.0, 0.0, 1.0):
            raise TravInvalidError(-1, f"transform {v!r}: not an affine matrix "
                                   "(last row must be 0, 0, 1)")
        return v[:6]
    if len(v) != 6:
        raise TravInvalidError(
            -1, f"transform must have 6 terms (a GDAL geotransform), got {len(v)}: {v!r}")
    if v[1] == 0.0 and v[3] == 0.0 and v[0] > 0.0 and v[4] < 0.0:
        raise TravInvalidError(
            -1, f"transform {v!r} has pixel width 0 read as a GDAL geotransform (c, a, b, f, "
            "d, e); it looks like affine.Affine coefficients (a, b, c, d, e, f): pass the "
            "Affine object itself, or Affine.to_gdal()")
    c, a, b, f, d, e = v
    return (a, b, c, d, e, f)


def _nodes_from_transform(t) -> tuple:
    """(cell, x0, y0) of the nodes (pixel centres) of a north-up raster with
    square pixels, as the C raster reader computes them (tools/raster.c):
    x0 = c + a/2, y0 = f - a/2."""
    a, b, c, d, e, f = _transform_coeffs(t)
    if not all(math.isfinite(v) for v in (a, b, c, d, e, f)):
        raise TravNonFiniteError(-4, f"transform has a non-finite term: affine coefficients "
                                 f"(a, b, c, d, e, f) = {(a, b, c, d, e, f)}")
    if b != 0.0 or d != 0.0:
        raise TravInvalidError(
            -1, f"rotated or sheared transform (rotation/shear terms b={b:g}, d={d:g}); "
            "libtrav needs a north-up raster: warp it first (gdalwarp)")
    if not a > 0.0:
        raise TravInvalidError(-1, f"transform pixel width a={a:g} must be > 0 (columns "
                               "must run west to east)")
    if e > 0.0:
        raise TravInvalidError(
            -1, f"transform pixel height e={e:g} > 0: row 0 is the SOUTH edge (south-up "
            "raster); libtrav's row 0 is north: flip the rows (z[::-1]) and give the "
            "north-up transform")
    if not e < 0.0:
        raise TravInvalidError(-1, f"transform pixel height e={e:g} must be < 0")
    if abs(a + e) > 1e-9 * a:
        raise TravInvalidError(
            -1, f"pixels are not square ({a:g} x {-e:g} m); libtrav needs one cell size: "
            "resample first (gdalwarp -tr)")
    return a, c + 0.5 * a, f - 0.5 * a


def _number(value, what: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError) as e:
        raise TravInvalidError(-1, f"{what} must be a number, not {value!r}") from e
    return v


class HeightMap(_lib.Owned):
    """A terrain heightmap owned by libtrav (a ``trav_hmap``).

    ``HeightMap(heights, cell, x0=0.0, y0=None)``: `heights` is any
    (ny, nx) array convertible to float32 (row 0 = north); the library keeps
    its own copy.  `cell` is the node spacing in metres; (x0, y0) the map
    coordinates of the north-west node ``heights[0, 0]``.  By default
    ``x0 = 0`` and ``y0 = (ny - 1) * cell``, i.e. the south-west node sits at
    the origin and the terrain covers ``[0, W] x [0, H]``.

    Refused with the library's message: NaN or infinite heights
    (TravNonFiniteError, naming the first bad cell), fewer than 2 x 2 nodes,
    a cell that is not finite or outside [1e-4, 1e4] m, a non-finite origin
    (TravInvalidError).

    A HeightMap is immutable.  Release it with :meth:`close` or a ``with``
    block (it is also released when garbage-collected); any use after close
    raises TravInvalidError.  Concurrent reads from several threads are fine
    (the C calls release the GIL); closing while another thread samples is
    not.  HeightMaps pickle (by value), so they can be sent to worker
    processes.
    """

    def __init__(self, heights, cell, x0: float = 0.0, y0: float | None = None, *,
                 crs: str | None = None):
        self._h = None
        z = np.asarray(heights)
        if z.ndim != 2:
            raise TravInvalidError(
                -1, f"heights must be a 2-D (ny, nx) array, got shape {z.shape}")
        with np.errstate(over="ignore", invalid="ignore"):
            z = np.ascontiguousarray(z, dtype=np.float32)
        ny, nx = z.shape
        cell = _number(cell, "cell")
        x0 = _number(x0, "x0")
        y0 = (ny - 1) * cell if y0 is None else _number(y0, "y0")
        g = _lib.GridStruct(nx, ny, cell, x0, y0)
        err = _lib.new_error()
        h = _lib.HMAP_P()
        st = _lib.trav_hmap_create(byref(g), z.ctypes.data_as(_lib.c_float_p) if z.size
                                   else None, byref(h), byref(err))
        _lib.check(st, err, "HeightMap")
        self._h = h
        self._init_cached()
        #: coordinate reference system (e.g. "EPSG:32605") when known; metadata only
        self.crs = crs

    @classmethod
    def _from_handle(cls, h, crs=None) -> "HeightMap":
        self = cls.__new__(cls)
        self._h = h
        self._init_cached()
        self.crs = crs
        return self

    def _init_cached(self) -> None:
        self._grid = _grid_tuple(_lib.trav_hmap_grid(self._h).contents)
        lo, hi = c_float(), c_float()
        _lib.trav_hmap_minmax(self._h, byref(lo), byref(hi))
        self._minmax = (float(lo.value), float(hi.value))

    # ---- constructors ---------------------------------------------------

    @classmethod
    def from_npy(cls, path, cell, x0: float = 0.0, y0: float | None = None, *,
                 crs: str | None = None) -> "HeightMap":
        """Load a 2-D .npy array (row 0 = north) and build a HeightMap from it."""
        try:
            z = np.load(os.fspath(path), allow_pickle=False)
        except OSError as e:
            raise _io_error(f"{path}: cannot read .npy heightmap: {e.strerror or e}") from e
        except (ValueError, EOFError) as e:  # truncated, not .npy, object array
            raise _format_error(f"{path}: not a valid .npy heightmap: {e}") from e
        if not isinstance(z, np.ndarray):
            z.close()
            raise _format_error(f"{path}: not a .npy array (an .npz archive?)")
        if z.ndim != 2:
            raise TravInvalidError(-1, f"{path}: expected a 2-D array, got shape {z.shape}")
        return cls(z, cell, x0, y0, crs=crs)

    @classmethod
    def from_sidecar(cls, json_path) -> "HeightMap":
        """Load a terrain described by a sidecar JSON as in shared/terrains/real/.

        Keys used: ``file`` (the .npy, relative to the JSON), ``cell_size_m``,
        ``origin.x_west_edge``, ``origin.y_north_edge`` (pixel edges: the nodes
        are the pixel centres, x0 = west + cell/2, y0 = north - cell/2),
        optionally ``shape_rows_cols`` (checked) and ``crs`` (kept as .crs)."""
        json_path = os.fspath(json_path)
        try:
            with open(json_path, encoding="utf-8") as f:
                meta = json.load(f)
        except OSError as e:
            raise _io_error(f"{json_path}: {e.strerror or e}") from e
        except ValueError as e:
            raise _format_error(f"{json_path}: not valid JSON: {e}") from e
        try:
            npy = os.path.join(os.path.dirname(json_path), meta["file"])
            cell = float(meta["cell_size_m"])
            west = float(meta["origin"]["x_west_edge"])
            north = float(meta["origin"]["y_north_edge"])
        except (KeyError, TypeError, ValueError) as e:
            raise _format_error(
                f"{json_path}: missing or bad key {e} (need file, cell_size_m, "
                "origin.x_west_edge, origin.y_north_edge)") from e
        hm = cls.from_npy(npy, cell, west + 0.5 * cell, north - 0.5 * cell,
                          crs=meta.get("crs"))
        shape = meta.get("shape_rows_cols")
        if shape is not None and tuple(shape) != hm.shape:
            got = hm.shape
            hm.close()
            raise _format_error(f"{json_path}: shape_rows_cols {list(shape)} but "
                                f"{meta['file']} is {list(got)}")
        return hm

    @classmethod
    def from_transform(cls, heights, transform, *, crs: str | None = None) -> "HeightMap":
        """A HeightMap from a north-up raster array and its georeference.

        `heights`: (ny, nx), row 0 = north (as GDAL and rasterio read it).
        `transform`: a GDAL geotransform ``(c, a, b, f, d, e)`` (6 numbers,
        ``dataset.GetGeoTransform()``) or an ``affine.Affine`` (rasterio's
        ``dataset.transform``).  Both give the CORNER of pixel (0, 0); the
        library's nodes are the pixel CENTRES, so the heights are placed at
        ``x0 = c + cell/2``, ``y0 = f - cell/2`` (as `trav` reads a GeoTIFF):
        ``hm.height(*centre of pixel (row, col)) == heights[row, col]``.

        Refused (TravInvalidError, with the reason): rotated or sheared
        transforms (b or d != 0), south-up rasters (e > 0), non-square pixels
        (|a| != |e|), and anything that is not a transform; the heights are
        checked as by the constructor (NaN: TravNonFiniteError)."""
        z = np.asarray(heights)
        if z.ndim != 2:
            raise TravInvalidError(
                -1, f"heights must be a 2-D (ny, nx) array, got shape {z.shape}")
        cell, x0, y0 = _nodes_from_transform(transform)
        return cls(z, cell, x0, y0, crs=crs)

    @classmethod
    def from_rasterio(cls, dataset, band: int | None = None) -> "HeightMap":
        """A HeightMap from a rasterio dataset (``rasterio.open(path)``) or a
        path, which is then opened with rasterio (imported only here:
        rasterio is optional).

        Applies the DEM checks of the command line first, the same code
        (:mod:`libtrav.dem`, the C library's ``trav_dem_*``; docs/inputs.md):
        refused (TravFormatError, TravInvalidError, TravNonFiniteError,
        TravRangeError, each naming the file, the problem and a fix) are a
        geographic or geocentric CRS, a CRS not in metres, a projected CRS
        whose scale factor at the terrain is off by more than 2 % (Web
        Mercator), an image (RGB, palette), 8-bit or complex data, several
        bands without `band`, nodata/NaN cells (fill them first:
        ``gdal_fillnodata.py``), heights outside [-500, 9000] m (an
        undeclared -9999), steps over 100 m, and a median slope over 75 deg
        (heights in cm or ft?); warned about (:class:`libtrav.dem.DemWarning`)
        are heights in another length unit (converted to metres), an
        unknown unit, integer heights, no CRS, a scale factor off by more
        than 0.5 %, a cell over 1 m and a median slope over 45 deg.

        Reads `band` (1-based; None: band 1 of a one-band dataset), applies
        the band's scale, offset and unit (the heights are metres), takes
        ``dataset.transform`` through :meth:`from_transform` (pixel corners
        -> centres) and keeps ``dataset.crs`` as :attr:`crs` (a string such as
        ``"EPSG:32605"``)."""
        if isinstance(dataset, (str, bytes, os.PathLike)):
            try:
                import rasterio
            except ImportError as e:
                raise _unsupported("HeightMap.from_rasterio(path) needs the rasterio package "
                                   "(pip install rasterio)") from e
            path = os.fspath(dataset)
            try:
                ds = rasterio.open(path)
            except Exception as e:  # rasterio.errors.RasterioIOError and friends
                raise _io_error(f"{path}: cannot open with rasterio: {e}") from e
            with ds:
                return cls.from_rasterio(ds, band)
        from . import dem as _dem
        name = getattr(dataset, "name", "dataset")
        count = getattr(dataset, "count", None)
        if band is not None:
            band = int(band)
            if band < 1 or (count is not None and band > count):
                raise TravInvalidError(-1, f"{name}: band {band} does not exist "
                                       f"(the dataset has {count})")
        z, _ = _dem.check_dataset(dataset, band)
        crs = getattr(dataset, "crs", None)
        if crs is not None:
            crs = crs.to_string() if hasattr(crs, "to_string") else str(crs)
            crs = crs or None
        try:
            return cls.from_transform(z, dataset.transform, crs=crs)
        except TravInvalidError as e:
            raise type(e)(e.code, f"{name}: {e.message}") from None

    def copy(self) -> "HeightMap":
        """An independent copy (trav_hmap_clone)."""
        err = _lib.new_error()
        h = _lib.HMAP_P()
        _lib.check(_lib.trav_hmap_clone(self._handle(), byref(h), byref(err)), err,
                   "HeightMap.copy")
        return HeightMap._from_handle(h, self.crs)

    # ---- lifetime: close(), closed, with, __del__ from _lib.Owned ----------

    _destroy_fn = "trav_hmap_destroy"

    def __reduce__(self):
        g = self.grid
        return (_rebuild, (self.heights, g.cell_m, g.x0_m, g.y0_m, self.crs))

    def _handle(self):
        if not self._h:
            raise TravInvalidError(-1, "HeightMap is closed")
        return self._h

    @property
    def _as_parameter_(self):
        # lets a HeightMap be passed straight to the ctypes functions
        return self._handle()

    def __repr__(self) -> str:
        g = self._grid
        state = "closed" if self.closed else f"z in [{self._minmax[0]:g}, {self._minmax[1]:g}] m"
        return (f"HeightMap({g.ny} x {g.nx} nodes, cell={g.cell_m:g} m, "
                f"x0={g.x0_m:.10g}, y0={g.y0_m:.10g}, {state})")

    # ---- properties -------------------------------------------------------

    @property
    def grid(self) -> Grid:
        """The descriptor: Grid(nx, ny, cell_m, x0_m, y0_m)."""
        self._handle()
        return self._grid

    @property
    def shape(self) -> tuple:
        """(ny, nx), the shape of :attr:`heights`."""
        return (self.grid.ny, self.grid.nx)

    @property
    def transform(self) -> tuple:
        """GDAL geotransform ``(west_edge, cell, 0, north_edge, 0, -cell)`` of the
        raster whose pixel centres are the nodes (what `trav` would write for
        this terrain); :meth:`from_transform` of it gives back the same grid."""
        return self.grid.transform

    @property
    def cell(self) -> float:
        """Node spacing in metres."""
        return self.grid.cell_m

    @property
    def extent(self) -> tuple:
        """(xmin, xmax, ymin, ymax) of the bilinear surface, in metres."""
        vals = [c_double() for _ in range(4)]
        _lib.trav_hmap_extent(self._handle(), *[byref(v) for v in vals])
        return tuple(float(v.value) for v in vals)

    @property
    def heights(self) -> np.ndarray:
        """A COPY of the heights as a (ny, nx) float32 array (row 0 = north).

        A copy rather than a view so that no array can outlive the C buffer
        (close() frees it); editing the copy does not change the map -- build
        a new HeightMap from it instead."""
        g = self.grid
        p = _lib.trav_hmap_data(self._handle())
        buf = (c_float * (g.nx * g.ny)).from_address(ctypes.addressof(p.contents))
        return np.frombuffer(buf, dtype=np.float32).reshape(g.ny, g.nx).copy()

    @property
    def crc32(self) -> int:
        """CRC-32 (zlib) of the heights as little-endian float32 (provenance)."""
        return int(_lib.trav_hmap_crc32(self._handle()))

    def minmax(self) -> tuple:
        """(zmin, zmax) of the heights."""
        self._handle()
        return self._minmax

    def sample_grid(self, spacing_m: float, tap: bool = True) -> Grid:
        """The grid of sample points that sweeps and ground-truth rasters share:
        pixel centres of square pixels of `spacing_m` whose edges lie on
        multiples of the spacing inside the node extent (tap=True, the
        default of `sweep` and the CLI: trav_hmap_sample_grid_tap), or laid
        from the north-west corner of the extent (tap=False, the CLI's
        --no-tap: trav_hmap_sample_grid)."""
        out = _lib.GridStruct()
        err = _lib.new_error()
        f = _lib.trav_hmap_sample_grid_tap if tap else _lib.trav_hmap_sample_grid
        st = f(self._handle(), _number(spacing_m, "spacing"), byref(out), byref(err))
        _lib.check(st, err, "HeightMap.sample_grid")
        return _grid_tuple(out)

    # ---- queries ----------------------------------------------------------

    def contains(self, x, y):
        """True where (x, y) lies on the surface (boundary included).
        Scalars give a bool, arrays a bool array of the broadcast shape."""
        h = self._handle()
        fn = _lib.trav_hmap_contains
        if np.ndim(x) == 0 and np.ndim(y) == 0:
            return bool(fn(h, float(x), float(y)))
        xb, yb = np.broadcast_arrays(np.asarray(x, np.float64), np.asarray(y, np.float64))
        out = np.fromiter((fn(h, a, b) for a, b in zip(xb.ravel().tolist(),
                                                       yb.ravel().tolist())),
                          dtype=bool, count=xb.size)
        return out.reshape(xb.shape)

    def height(self, x, y, *, outside: str = "raise"):
        """Bilinear height at (x, y) (trav_hmap_height).

        Scalars give a float; arrays (broadcast together) give a float64
        array.  A point off the terrain raises TravRangeError naming it and
        the extent, or gives NaN with ``outside="nan"``."""
        return self._query(x, y, outside, 1)

    def gradient(self, x, y, *, outside: str = "raise"):
        """Gradient (dz/dx, dz/dy) of the bilinear surface at (x, y), y north
        (trav_hmap_gradient; on a cell boundary the cell to the south-east is
        used).  Returns a tuple of two floats, or of two arrays."""
        return self._query(x, y, outside, 2)

    def _query(self, x, y, outside, nout):
        if outside not in ("raise", "nan"):
            raise TravInvalidError(-1, f"outside must be 'raise' or 'nan', not {outside!r}")
        h = self._handle()
        a, b = c_double(), c_double()
        ra, rb = byref(a), byref(b)
        if nout == 1:
            fn = _lib.trav_hmap_height

            def one(px, py):
                return fn(h, px, py, ra)
        else:
            fn = _lib.trav_hmap_gradient

            def one(px, py):
                return fn(h, px, py, ra, rb)

        scalar = np.ndim(x) == 0 and np.ndim(y) == 0
        xb, yb = np.broadcast_arrays(np.asarray(x, np.float64), np.asarray(y, np.float64))
        n = xb.size
        res = np.empty((nout, n), np.float64)
        for k, (px, py) in enumerate(zip(xb.ravel().tolist(), yb.ravel().tolist())):
            st = one(px, py)
            if st == 0:
                res[0, k] = a.value
                if nout == 2:
                    res[1, k] = b.value
            elif st == -3 and outside == "nan":
                res[:, k] = np.nan
            else:
                what = "height" if nout == 1 else "gradient"
                if st == -3:
                    xmin, xmax, ymin, ymax = self.extent
                    msg = (f"point (x={px:.17g}, y={py:.17g}) is outside the terrain "
                           f"[{xmin:g}, {xmax:g}] x [{ymin:g}, {ymax:g}] m")
                    raise TravRangeError(-3, f"HeightMap.{what}: {msg}")
                _lib.check(st, None, f"HeightMap.{what}(x={px!r}, y={py!r})")
        if scalar:
            return float(res[0, 0]) if nout == 1 else (float(res[0, 0]), float(res[1, 0]))
        if nout == 1:
            return res[0].reshape(xb.shape)
        return res[0].reshape(xb.shape), res[1].reshape(xb.shape)


def _rebuild(heights, cell, x0, y0, crs):
    return HeightMap(heights, cell, x0, y0, crs=crs)


def _io_error(msg):
    from .errors import TravIOError
    return TravIOError(-6, msg)


def _unsupported(msg):
    from .errors import TravUnsupportedError
    return TravUnsupportedError(-11, msg)


def _format_error(msg):
    from .errors import TravFormatError
    return TravFormatError(-7, msg)


# ---------------------------------------------------------------------------
# Patches


def sample_patches(hmap: HeightMap, poses, threads: int = 0, strict: bool = False,
                   out: np.ndarray | None = None):
    """Sample the heading-aligned local heightmaps of n poses in one C call
    (trav_patch_sample_batch, OpenMP-parallel, identical for any thread count).

    poses:   (n, 3) array of [x_m, y_m, heading_rad] (heading 0 = east,
             counter-clockwise), converted to float64.
    threads: OpenMP threads, 0 = the OpenMP default (OMP_NUM_THREADS).
    strict:  False: poses whose rectangle leaves the terrain (or that are not
             finite) get valid False and an all-NaN patch.  True: such a pose
             raises TravRangeError naming the first one (and how many).
    out:     optional preallocated (n, 64, 32) C-contiguous float32 array to
             fill (saves an allocation per batch in training loops).

    Returns (patches (n, 64, 32) float32, valid (n,) bool).  patches[k, r, c]
    is the height at forward offset (31.5 - r) * 0.15625 m and left offset
    (15.5 - c) * 0.15625 m from pose k, minus the height at the pose: row 0 is
    the front, column 0 the left (see patch_offsets()).
    """
    if not isinstance(hmap, HeightMap):
        raise TravInvalidError(-1, f"sample_patches: hmap must be a HeightMap, "
                               f"not {type(hmap).__name__}")
    p = np.asarray(poses, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise TravInvalidError(-1, f"sample_patches: poses must have shape (n, 3) "
                               f"[x, y, heading], got {p.shape}")
    p = np.ascontiguousarray(p)
    n = p.shape[0]
    threads = int(threads)
    if threads < 0:
        raise TravInvalidError(-1, f"sample_patches: threads must be >= 0, got {threads}")
    if out is None:
        patches = np.empty((n, PATCH_ROWS, PATCH_COLS), dtype=np.float32)
    else:
        patches = out
        if (not isinstance(out, np.ndarray) or out.dtype != np.float32
                or out.shape != (n, PATCH_ROWS, PATCH_COLS)
                or not out.flags.c_contiguous or not out.flags.writeable):
            raise TravInvalidError(
                -1, f"sample_patches: out must be a writable C-contiguous float32 array "
                f"of shape ({n}, {PATCH_ROWS}, {PATCH_COLS})")
    valid = np.zeros(n, dtype=np.uint8)
    n_bad = c_size_t(0)
    err = _lib.new_error()
    st = _lib.trav_patch_sample_batch(
        hmap._handle(), p.ctypes.data_as(ctypes.c_void_p), n,
        patches.ctypes.data_as(_lib.c_float_p),
        None if strict else valid.ctypes.data_as(_lib.c_uint8_p),
        byref(n_bad), threads, byref(err))
    _lib.check(st, err, "sample_patches")
    if strict:
        valid.fill(1)  # the call fails unless every pose is valid
    return patches, valid.view(bool)


_OFFSETS = None


def patch_offsets() -> np.ndarray:
    """The (64, 32, 2) float64 array of [forward, left] offsets in metres of
    each patch sample point from the pose (trav_patch_offset):
    forward = (31.5 - r) * 0.15625, left = (15.5 - c) * 0.15625.  The map
    position of point (r, c) for pose (x, y, h) is
    (x + f cos h - l sin h, y + f sin h + l cos h)."""
    global _OFFSETS
    if _OFFSETS is None:
        o = np.empty((PATCH_ROWS, PATCH_COLS, 2), np.float64)
        s, t = c_double(), c_double()
        for r in range(PATCH_ROWS):
            for c in range(PATCH_COLS):
                _lib.trav_patch_offset(r, c, byref(s), byref(t))
                o[r, c] = (s.value, t.value)
        o.setflags(write=False)
        _OFFSETS = o
    return _OFFSETS.copy()
