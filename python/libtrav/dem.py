"""The DEM input checks, shared with the command line (trav/dem.h, docs/inputs.md).

The judgements live in the C library (``lib/dem.c``): this module gathers
what a rasterio dataset tells (band count, data type, band unit, scale,
nodata, colour interpretation, the CRS's kind, linear unit and scale factor
at the terrain) and hands it over through ctypes, so that
``HeightMap.from_rasterio`` refuses and warns exactly as ``trav sweep`` does
(the same rules, the same messages).  Refusals raise the TravError of the
library's status (TravFormatError, TravInvalidError, TravNonFiniteError,
TravRangeError); warnings are issued as :class:`DemWarning`.

Functions:
  unit_parse(unit)             -> (kind, metres per unit, canonical name)
  check_meta(**facts)          -> the verdict (scale, offset, band, warnings)
  prepare_heights(z, ...)      -> z in metres, holes and range checked
  slope_summary(z, cell)       -> mean / median / p90 / max slope (deg)
  check_slopes(z, cell, name)  -> raises or returns a warning text ("" none)
  check_dataset(ds, band)      -> the whole check of a rasterio dataset:
                                  (heights in metres as float32, warnings)
"""

from __future__ import annotations

import ctypes
import warnings
from ctypes import byref, c_char_p, c_double, c_size_t

import numpy as np

from . import _lib

__all__ = ["DemWarning", "unit_parse", "check_meta", "prepare_heights", "slope_summary",
           "check_slopes", "check_dataset", "UNIT_NONE", "UNIT_METRE", "UNIT_LENGTH",
           "UNIT_UNKNOWN", "SLOPE_WARN_DEG", "SLOPE_REFUSE_DEG"]

UNIT_NONE, UNIT_METRE, UNIT_LENGTH, UNIT_UNKNOWN = 0, 1, 2, 3
CRS_NONE, CRS_PROJECTED, CRS_GEOGRAPHIC, CRS_GEOCENTRIC, CRS_LOCAL = 0, 1, 2, 3, 4
SLOPE_WARN_DEG, SLOPE_REFUSE_DEG = 45.0, 75.0  # TRAV_DEM_SLOPE_*_DEG

_IMAGE_INTERP = {"red", "green", "blue", "alpha", "palette", "hue", "saturation", "lightness",
                 "cyan", "magenta", "yellow", "black", "y", "cb", "cr"}


class DemWarning(UserWarning):
    """A DEM accepted with a remark (the CLI's ``trav: warning: ...``)."""


def _b(s) -> bytes | None:
    return None if s is None else str(s).encode("utf-8", "replace")


def _s(b) -> str:
    return b.decode("utf-8", "replace") if isinstance(b, bytes) else (b or "")


def unit_parse(unit: str | None) -> tuple:
    """(kind, metres per unit, canonical name) of a band unit string
    (trav_dem_unit_parse): kind is UNIT_NONE, UNIT_METRE, UNIT_LENGTH or
    UNIT_UNKNOWN."""
    f = c_double(1.0)
    canon = c_char_p()
    k = _lib.trav_dem_unit_parse(_b(unit), byref(f), byref(canon))
    return int(k), float(f.value), _s(canon.value)


def check_meta(*, name="dataset", n_bands=1, band=0, band_hint=None, band_list=None,
               image_band=0, image_what=None, image_type=None, data_type="float32", unit=None,
               scale=1.0, offset=0.0, nodata=None, crs_kind=CRS_NONE, crs_desc=None,
               crs_unit_name=None, crs_unit_m=1.0, lonlat=None, k=None, cell_m=0.0) -> dict:
    """trav_dem_check_meta on the facts given: raises on a refusal, else
    returns {"scale", "offset", "unit_m", "step_m", "band", "warnings"} (the
    warnings as a list of str, not issued)."""
    m = _lib.trav_dem_meta_default()
    keep = []  # the bytes must outlive the call

    def s(v):
        b = _b(v)
        keep.append(b)
        return b
    m.name, m.n_bands, m.band = s(name), int(n_bands), int(band)
    m.band_hint, m.band_list = s(band_hint), s(band_list)
    m.image_band, m.image_what, m.image_type = int(image_band), s(image_what), s(image_type)
    m.data_type, m.unit = s(data_type), s(unit)
    m.scale = 1.0 if scale is None else float(scale)
    m.offset = 0.0 if offset is None else float(offset)
    if nodata is not None:
        m.has_nodata, m.nodata = 1, float(nodata)
    m.crs_kind, m.crs_desc = int(crs_kind), s(crs_desc)
    m.crs_unit_name = s(crs_unit_name)
    m.crs_unit_m = 0.0 if crs_unit_m is None else float(crs_unit_m)
    if lonlat is not None:
        m.has_lonlat, m.lon_deg, m.lat_deg = 1, float(lonlat[0]), float(lonlat[1])
    if k is not None:
        m.k_east, m.k_north = float(k[0]), float(k[1])
    m.cell_m = float(cell_m)
    v = _lib.DemVerdictStruct()
    err = _lib.new_error()
    _lib.check(_lib.trav_dem_check_meta(byref(m), byref(v), byref(err)), err,
               "trav_dem_check_meta")
    return {"scale": v.scale, "offset": v.offset, "unit_m": v.unit_m, "step_m": v.step_m,
            "band": v.band, "warnings": [_s(v.warn[i].value) for i in range(v.n_warn)]}


def prepare_heights(z, *, name="dataset", band=1, scale=1.0, offset=0.0, nodata=None,
                    grid=None, nodata_hint=None) -> np.ndarray:
    """trav_dem_heights_prepare: stored values -> metres as a new float32
    array; holes (nodata, NaN) are refused naming the first (row, col, x, y of
    `grid`, a Grid or None), as are heights outside [-500, 9000] m and steps
    of more than 100 m between neighbours."""
    a = np.array(z, dtype=np.float32, order="C", copy=True)
    if a.ndim != 2:
        raise _lib.make_error(-1, f"{name}: heights must be 2-D, got shape {a.shape}")
    ny, nx = a.shape
    h = _lib.trav_dem_heights_default()
    keep = [_b(name), _b(nodata_hint)]
    h.name, h.band, h.nodata_hint = keep[0], int(band), keep[1]
    if grid is not None:
        h.full = _lib.GridStruct(grid.nx, grid.ny, grid.cell_m, grid.x0_m, grid.y0_m)
    else:
        h.full = _lib.GridStruct(nx, ny, 1.0, 0.0, 0.0)
    h.scale, h.offset = float(scale), float(offset)
    if nodata is not None:
        h.has_nodata, h.nodata = 1, float(nodata)
    err = _lib.new_error()
    nh = c_size_t(0)
    _lib.check(_lib.trav_dem_heights_prepare(byref(h), a.ctypes.data_as(_lib.c_float_p), nx, ny,
                                             None, byref(nh), byref(err)), err,
               "trav_dem_heights_prepare")
    return a


def _slopes(z, cell):
    a = np.ascontiguousarray(z, dtype=np.float32)
    if a.ndim != 2:
        raise _lib.make_error(-1, f"heights must be 2-D, got shape {a.shape}")
    s = _lib.DemSlopeStruct()
    _lib.trav_dem_slope_init(byref(s))
    err = _lib.new_error()
    _lib.check(_lib.trav_dem_slope_add(byref(s), a.ctypes.data_as(_lib.c_float_p), None,
                                       a.shape[1], a.shape[0], float(cell), byref(err)), err,
               "trav_dem_slope_add")
    return s


def slope_summary(z, cell) -> dict:
    """The cell slopes of heights z (metres, `cell` m apart):
    {"n", "mean_deg", "median_deg", "p90_deg", "max_deg", "frac_over_45"}."""
    s = _slopes(z, cell)
    out = _lib.DemSlopeSummaryStruct()
    _lib.trav_dem_slope_get_summary(byref(s), byref(out))
    return {k: getattr(out, k) for k, _ in out._fields_}


def check_slopes(z, cell, name="dataset") -> str:
    """trav_dem_slope_judge: raises TravRangeError for a median slope over
    SLOPE_REFUSE_DEG (heights in cm or ft?); returns the warning text for one
    over SLOPE_WARN_DEG, else ""."""
    s = _slopes(z, cell)
    buf = ctypes.create_string_buffer(_lib.TRAV_DEM_WARN_MAX)
    err = _lib.new_error()
    _lib.check(_lib.trav_dem_slope_judge(byref(s), _b(name), buf, len(buf), byref(err)), err,
               "trav_dem_slope_judge")
    return _s(buf.value)


# ---------------------------------------------------------------------------
# rasterio datasets


def _to_lonlat(crs, xs, ys):
    """Longitudes and latitudes (WGS 84) of points in `crs`, through rasterio
    (GDAL); None when that is not possible (no rasterio: a duck-typed
    dataset).  Tests replace it."""
    try:
        from rasterio.warp import transform
    except ImportError:
        return None
    try:
        lon, lat = transform(crs, "EPSG:4326", list(xs), list(ys))
    except Exception:  # a CRS PROJ cannot transform: nothing to judge
        return None
    return list(lon), list(lat)


def _crs_facts(crs, transform, shape) -> dict:
    """The CRS fields of check_meta from a rasterio CRS (or a look-alike)."""
    if crs is None or (hasattr(crs, "to_string") and not crs.to_string()):
        return {"crs_kind": CRS_NONE}
    desc = crs.to_string() if hasattr(crs, "to_string") else str(crs)
    name = getattr(crs, "name", None) if not callable(getattr(crs, "name", None)) else None
    if name and name != desc:
        desc = f"{name} ({desc})" if desc.upper().startswith("EPSG:") else name
    facts = {"crs_desc": desc}
    if getattr(crs, "is_geographic", False):
        facts["crs_kind"] = CRS_GEOGRAPHIC
    elif getattr(crs, "is_projected", False):
        facts["crs_kind"] = CRS_PROJECTED
    else:
        facts["crs_kind"] = CRS_LOCAL
    if facts["crs_kind"] != CRS_GEOGRAPHIC:
        unit, factor = None, None
        luf = getattr(crs, "linear_units_factor", None)
        if isinstance(luf, tuple) and len(luf) == 2:
            unit, factor = luf
        else:
            unit = getattr(crs, "linear_units", None)
        if factor is None and unit:
            kind, f, _ = unit_parse(unit)
            factor = f if kind in (UNIT_METRE, UNIT_LENGTH) else 0.0
        facts["crs_unit_name"] = unit or ""
        facts["crs_unit_m"] = 1.0 if factor is None else float(factor)
    # the centre, and points 10 units east and north of it
    a, b, c, d, e, f = _lib_coeffs(transform)
    ny, nx = shape
    cx, cy = c + a * nx / 2 + b * ny / 2, f + d * nx / 2 + e * ny / 2
    if facts["crs_kind"] in (CRS_PROJECTED, CRS_GEOGRAPHIC):
        dd = 10.0
        ll = _to_lonlat(crs, [cx, cx + dd, cx], [cy, cy, cy + dd])
        if ll is not None:
            lon, lat = ll
            facts["lonlat"] = (lon[0], lat[0])
            if facts["crs_kind"] == CRS_PROJECTED and facts.get("crs_unit_m", 0) > 0:
                ke, kn = c_double(0), c_double(0)
                if _lib.trav_dem_scale_factors(lon[0], lat[0], lon[1], lat[1], lon[2], lat[2],
                                               dd * facts["crs_unit_m"], byref(ke), byref(kn),
                                               None) == 0:
                    facts["k"] = (ke.value, kn.value)
        elif facts["crs_kind"] == CRS_GEOGRAPHIC and abs(cx) <= 180 and abs(cy) <= 90:
            facts["lonlat"] = (cx, cy)
    return facts


def _lib_coeffs(t):
    from .hmap import _transform_coeffs
    return _transform_coeffs(t)


def _seq(ds, attr, band, default=None):
    v = getattr(ds, attr, None)
    if v is None:
        return default
    try:
        return v[band - 1]
    except (IndexError, TypeError):
        return default


def check_dataset(ds, band: int | None = 1, *, band_hint="band=N", issue=True):
    """The CLI's checks on a rasterio dataset (or a look-alike with count,
    dtypes, units, scales, offsets, nodatavals, colorinterp, descriptions,
    crs, transform and read): the metadata (trav_dem_check_meta), then the
    heights of `band` (holes, range, steps: trav_dem_heights_prepare), then
    their slopes (trav_dem_slope_judge).  band None: as the CLI without
    --band (several bands refused).  Returns (heights in metres, float32;
    the warnings, a list of str), issuing each as a DemWarning when `issue`."""
    name = getattr(ds, "name", None) or "dataset"
    count = int(getattr(ds, "count", 1) or 1)
    asked = 0 if band is None else int(band)
    b = asked if asked > 0 else 1
    image_band, image_what = 0, None
    interps = getattr(ds, "colorinterp", None) or ()
    for k, ci in enumerate(interps, start=1):
        nm = str(getattr(ci, "name", ci)).lower().split(".")[-1]
        if nm in _IMAGE_INTERP:
            image_band, image_what = k, nm.capitalize()
            break
    if not image_band and hasattr(ds, "colormap"):
        for k in range(1, count + 1):
            try:
                if ds.colormap(k):
                    image_band, image_what = k, "a palette (colour table)"
                    break
            except Exception:  # rasterio: ValueError when the band has none
                pass
    descs = getattr(ds, "descriptions", None) or ()
    band_list = ", ".join(f"{k}" + (f" '{d[:40]}'" if d else "")
                          for k, d in enumerate(list(descs)[:4], start=1))
    if count > 4 and band_list:
        band_list += ", ..."
    dtypes = getattr(ds, "dtypes", None)
    data_type = _seq(ds, "dtypes", b, None)
    shape = (getattr(ds, "height", None), getattr(ds, "width", None))
    z = None
    if data_type is None or shape[0] is None:
        if b <= count:
            z = np.asarray(ds.read(b))
            data_type = data_type or z.dtype.name
            shape = z.shape
    nodata = _seq(ds, "nodatavals", b, getattr(ds, "nodata", None) if count == 1 else None)
    facts = _crs_facts(getattr(ds, "crs", None), ds.transform, shape) \
        if shape[0] is not None else {"crs_kind": CRS_NONE}
    try:
        from .hmap import _nodes_from_transform
        cell = _nodes_from_transform(ds.transform)[0]
    except Exception:
        cell = 0.0  # the transform is refused below, with its own message
    v = check_meta(name=name, n_bands=count, band=asked, band_hint=band_hint,
                   band_list=band_list, image_band=image_band, image_what=image_what,
                   image_type=(dtypes[image_band - 1] if dtypes and image_band else None),
                   data_type=data_type, unit=_seq(ds, "units", b, None),
                   scale=_seq(ds, "scales", b, 1.0), offset=_seq(ds, "offsets", b, 0.0),
                   nodata=nodata, cell_m=cell if facts["crs_kind"] != CRS_GEOGRAPHIC else 0.0,
                   **facts)
    msgs = list(v["warnings"])
    if z is None:
        z = np.asarray(ds.read(v["band"]))
    if z.ndim != 2:
        raise _lib.make_error(-1, f"{name}: band {v['band']} read as shape {z.shape}, not 2-D")
    grid = None
    try:
        from .hmap import Grid
        grid = Grid.from_transform(ds.transform, z.shape)
    except Exception:
        pass
    heights = prepare_heights(z, name=name, band=v["band"], scale=v["scale"],
                              offset=v["offset"], nodata=nodata, grid=grid)
    if cell and cell > 0:
        w = check_slopes(heights, cell, name)
        if w:
            msgs.append(w)
    if issue:
        for w in msgs:
            warnings.warn(DemWarning(w), stacklevel=3)
    return heights, msgs
