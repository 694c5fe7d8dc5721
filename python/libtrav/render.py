"""Pictures through libtrav-render, the pictures library (loaded on first use).

``import libtrav`` loads only the core library (libtrav.so: no Mesa, no GL).
The first call of a function here loads libtrav-render.so (PNG encoder, colour
maps, layouts and, when it was built with OSMesa, the 3-D renders); a process
that never draws never loads it.  Search order, the first that exists wins (a
file that exists but fails to load is an error):

  1. the path in ``$TRAV_RENDER_LIBRARY``;
  2. ``libtrav-render.so`` in this package's directory (``make python-lib``);
  3. ``libtrav-render.so`` beside the loaded core library (the checkout's
     build/, or the PREFIX/lib of ``make install``);
  4. the system library path (``ctypes.util.find_library("trav-render")``).

    import libtrav.render as lr
    rgba = lr.render_map(L, cell=1.0, cmap="trav", vmin=0, vmax=1,
                         title="L", path="L.png")      # (h, w, 4) uint8
    if lr.has_feature("osmesa"):
        lr.render_3d(hm, path="hill.png")
"""

from __future__ import annotations

import ctypes
import ctypes.util
import math
import os
from ctypes import POINTER, Structure, c_char_p, c_double, c_int, c_size_t, c_uint8, c_void_p

import numpy as np

from . import _lib
from .errors import TravInvalidError
from .hmap import HeightMap

__all__ = ["library_path", "loaded", "has_feature", "render_map", "render_3d", "CMAPS"]

#: colour map names trav_render_colormap_parse() accepts
CMAPS = ("viridis", "trav", "trav_r", "cost", "gray", "diverging")


class RGBAStruct(Structure):
    """trav_render_rgba (trav/image.h)."""
    _fields_ = [("r", c_uint8), ("g", c_uint8), ("b", c_uint8), ("a", c_uint8)]


class ColorScaleStruct(Structure):
    """trav_render_colorscale (trav/image.h); cmap is the enum trav_render_cmap."""
    _fields_ = [("cmap", c_int), ("vmin", c_double), ("vmax", c_double),
                ("log_scale", c_int), ("nodata", RGBAStruct)]


class MapDescStruct(Structure):
    """trav_render_map_desc (trav/image.h)."""
    _fields_ = [("values", POINTER(ctypes.c_float)), ("grid", _lib.GridStruct),
                ("shade", POINTER(ctypes.c_float)), ("shade_mode", c_int),
                ("shade_strength", c_double), ("title", c_char_p), ("heading_rad", c_double)]


class LayoutParamsStruct(Structure):
    """trav_render_layout_params (trav/image.h)."""
    _fields_ = [("title", c_char_p), ("label", c_char_p), ("colorbar_label", c_char_p),
                ("colorbar", c_int), ("scale", c_double), ("font_scale", c_int),
                ("n_ticks", c_int), ("cols", c_int), ("background", RGBAStruct),
                ("foreground", RGBAStruct), ("arrow", RGBAStruct), ("scale_bar", c_int),
                ("north_arrow", c_int), ("legend", c_void_p), ("n_legend", c_int)]


class Render3DParamsStruct(Structure):
    """trav_render_3d_params (trav/render3d.h)."""
    _fields_ = [("width_px", c_int), ("height_px", c_int), ("azimuth_deg", c_double),
                ("elevation_deg", c_double), ("z_scale", c_double),
                ("max_side_vertices", c_int), ("scale", ColorScaleStruct),
                ("background", RGBAStruct), ("height_low", RGBAStruct),
                ("height_high", RGBAStruct), ("path_width_px", c_double),
                ("path_lift_m", c_double), ("arrow_heading_rad", c_double)]


assert ctypes.sizeof(ColorScaleStruct) == 32
assert ctypes.sizeof(MapDescStruct) == 88
assert ctypes.sizeof(LayoutParamsStruct) == 88
assert ctypes.sizeof(Render3DParamsStruct) == 112

IMAGE_P = c_void_p
ERR_P = _lib.ERR_P

_PROTOTYPES = {
    "trav_render_version": (c_char_p, []),
    "trav_render_has_feature": (c_int, [c_char_p]),
    "trav_render_image_destroy": (None, [IMAGE_P]),
    "trav_render_image_width": (c_int, [IMAGE_P]),
    "trav_render_image_height": (c_int, [IMAGE_P]),
    "trav_render_image_pixels_const": (POINTER(c_uint8), [IMAGE_P]),
    "trav_render_image_write_png": (c_int, [IMAGE_P, c_char_p, ERR_P]),
    "trav_render_colormap_parse": (c_int, [c_char_p, POINTER(c_int), ERR_P]),
    "trav_render_colorscale_default": (ColorScaleStruct, []),
    "trav_render_map_desc_default": (MapDescStruct, []),
    "trav_render_layout_params_default": (LayoutParamsStruct, []),
    "trav_render_image_render_map": (c_int, [POINTER(MapDescStruct), POINTER(ColorScaleStruct),
                                             POINTER(LayoutParamsStruct), POINTER(IMAGE_P),
                                             c_void_p, ERR_P]),
    "trav_render_3d_params_default": (Render3DParamsStruct, []),
    "trav_render_3d_draw": (c_int, [_lib.HMAP_P, POINTER(ctypes.c_float), POINTER(_lib.GridStruct),
                              POINTER(Render3DParamsStruct), c_void_p, c_size_t,
                              POINTER(IMAGE_P), ERR_P]),
}

_state = {"lib": None, "path": None}


def candidate_paths() -> list:
    """The places searched, in order, as (description, path or None)."""
    env = os.environ.get("TRAV_RENDER_LIBRARY")
    core_dir = os.path.dirname(_lib.path) if os.sep in _lib.path else None
    return [
        ("$TRAV_RENDER_LIBRARY", env if env else None),
        ("package directory", os.path.join(_lib._PKG_DIR, "libtrav-render.so")),
        ("beside the core library",
         os.path.join(core_dir, "libtrav-render.so") if core_dir else None),
        ("system library path", ctypes.util.find_library("trav-render")),
    ]


#: the ctypes mirrors of libtrav-render's public structs, by C name
ABI_STRUCTS = {"trav_render_rgba": RGBAStruct, "trav_render_colorscale": ColorScaleStruct,
               "trav_render_map_desc": MapDescStruct,
               "trav_render_layout_params": LayoutParamsStruct,
               "trav_render_3d_params": Render3DParamsStruct}


def _library():
    """The loaded libtrav-render (loading it on the first call)."""
    if _state["lib"] is not None:
        return _state["lib"]
    lib, path = _lib.load_first(
        candidate_paths(), "libtrav.render", "TRAV_RENDER_LIBRARY",
        "cannot find libtrav-render.so (the pictures library). Build it with `make lib` or "
        "point TRAV_RENDER_LIBRARY at it.")
    _lib.check_abi(lib, "trav_render_abi_sizeof", ABI_STRUCTS, "libtrav.render", path)
    for name, (restype, argtypes) in _PROTOTYPES.items():
        fn = getattr(lib, name)
        fn.restype = restype
        fn.argtypes = argtypes
    _state["lib"], _state["path"] = lib, path
    return lib


def loaded() -> bool:
    """True once libtrav-render has been loaded into this process."""
    return _state["lib"] is not None


def library_path() -> str:
    """Path of libtrav-render (loads it)."""
    _library()
    return _state["path"]


def has_feature(name: str) -> bool:
    """trav_render_has_feature(): "osmesa" when render_3d() can draw."""
    return bool(_library().trav_render_has_feature(name.encode()))


def _take_image(lib, img) -> np.ndarray:
    """Copy a trav_render_image into an (h, w, 4) uint8 array and destroy it."""
    try:
        w, h = lib.trav_render_image_width(img), lib.trav_render_image_height(img)
        px = lib.trav_render_image_pixels_const(img)
        return np.ctypeslib.as_array(px, shape=(h, w, 4)).copy()
    finally:
        lib.trav_render_image_destroy(img)


def _scale(lib, cmap: str, vmin, vmax, log: bool) -> ColorScaleStruct:
    cs = lib.trav_render_colorscale_default()
    err = _lib.new_error()
    k = c_int()
    _lib.check(lib.trav_render_colormap_parse(cmap.encode(), ctypes.byref(k), ctypes.byref(err)),
               err)
    cs.cmap = k.value
    cs.vmin = math.nan if vmin is None else float(vmin)
    cs.vmax = math.nan if vmax is None else float(vmax)
    cs.log_scale = 1 if log else 0
    return cs


def _write(lib, img, path) -> None:
    err = _lib.new_error()
    st = lib.trav_render_image_write_png(img, os.fsencode(path), ctypes.byref(err))
    if st:
        lib.trav_render_image_destroy(img)
        _lib.check(st, err)


def render_map(values, *, cell: float = 1.0, x0: float = 0.0, y0: float | None = None,
               cmap: str = "viridis", vmin=None, vmax=None, log: bool = False,
               title: str | None = None, label: str | None = None,
               colorbar_label: str | None = None, path=None) -> np.ndarray:
    """One map with a colour bar, scale bar and north arrow
    (trav_render_image_render_map).  values: (ny, nx), row 0 = north; NaN = nodata.
    Returns the picture as an (h, w, 4) uint8 RGBA array; writes it as PNG
    to `path` too when given.  vmin/vmax None: the finite range."""
    v = np.ascontiguousarray(values, dtype=np.float32)
    if v.ndim != 2 or v.size == 0:
        raise TravInvalidError(
            -1, f"render_map: values must be a non-empty 2-D array, got shape {v.shape}")
    lib = _library()
    ny, nx = v.shape
    m = lib.trav_render_map_desc_default()
    m.values = v.ctypes.data_as(POINTER(ctypes.c_float))
    m.grid = _lib.GridStruct(nx, ny, float(cell), float(x0),
                             float(y0) if y0 is not None else (ny - 1) * float(cell))
    cs = _scale(lib, cmap, vmin, vmax, log)
    lp = lib.trav_render_layout_params_default()
    keep = [s.encode() if s is not None else None for s in (title, label, colorbar_label)]
    lp.title, lp.label, lp.colorbar_label = keep
    img = IMAGE_P()
    err = _lib.new_error()
    _lib.check(lib.trav_render_image_render_map(ctypes.byref(m), ctypes.byref(cs), ctypes.byref(lp),
                                                ctypes.byref(img), None, ctypes.byref(err)), err)
    if path is not None:
        _write(lib, img, path)
    return _take_image(lib, img)


def render_3d(hm: HeightMap, values=None, *, values_grid=None, width: int = 1200,
              height: int = 900, azimuth_deg: float = 200.0, elevation_deg: float = 35.0,
              z_scale: float = 1.0, cmap: str = "viridis", vmin=None, vmax=None,
              path=None) -> np.ndarray:
    """An OSMesa 3-D render of the terrain (trav_render_3d_draw), coloured by
    `values` ((ny, nx) on `values_grid`, a Grid; default the terrain's own
    grid) or by height when values is None.  Returns (h, w, 4) uint8; writes
    a PNG to `path` when given.  Raises TravUnsupportedError when this
    libtrav-render has no OSMesa (see has_feature("osmesa"))."""
    lib = _library()
    p = lib.trav_render_3d_params_default()
    p.width_px, p.height_px = int(width), int(height)
    p.azimuth_deg, p.elevation_deg = float(azimuth_deg), float(elevation_deg)
    p.z_scale = float(z_scale)
    p.scale = _scale(lib, cmap, vmin, vmax, False)
    vp, gp = None, None
    if values is not None:
        v = np.ascontiguousarray(values, dtype=np.float32)
        g = values_grid if values_grid is not None else hm.grid
        if v.ndim != 2 or v.shape != (g.ny, g.nx):
            raise TravInvalidError(
                -1, f"render_3d: values shape {v.shape} != grid ({g.ny}, {g.nx})")
        vp = v.ctypes.data_as(POINTER(ctypes.c_float))
        gp = ctypes.byref(_lib.GridStruct(g.nx, g.ny, g.cell_m, g.x0_m, g.y0_m))
    img = IMAGE_P()
    err = _lib.new_error()
    _lib.check(lib.trav_render_3d_draw(hm, vp, gp, ctypes.byref(p), None, 0, ctypes.byref(img),
                                 ctypes.byref(err)), err)
    if path is not None:
        _write(lib, img, path)
    return _take_image(lib, img)
