"""Loading libtrav.so and declaring the C prototypes (internal).

Search order (the first that exists is loaded; a file that exists but fails
to load is an error, never silently skipped):

  1. the path in the environment variable ``TRAV_LIBRARY``;
  2. ``libtrav.so`` in this package's directory (``make python-lib`` copies it
     there, and ``pip install ./python`` then ships it as package data);
  3. ``build/libtrav.so`` of the source checkout this package sits in
     (``<repo>/python/libtrav/`` -> ``<repo>/build/libtrav.so``);
  4. the system library path (``ctypes.util.find_library("trav")``, e.g.
     after ``make install PREFIX=/usr/local`` and ``ldconfig``).

Every C function the package calls is declared below with its argtypes and
restype.  A function missing from the loaded library (an older build) is
replaced by a stub that raises TravUnsupportedError when called, so the rest
of the package keeps working.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
from ctypes import (POINTER, Structure, c_char, c_char_p, c_double, c_float, c_int,
                    c_int64, c_size_t, c_uint8, c_uint32, c_uint64, c_void_p)

from .errors import TravUnsupportedError, make_error

# ---------------------------------------------------------------------------
# Structures (must match include/trav/*.h field for field)

TRAV_ERRMSG_MAX = 512


class TravErrorStruct(Structure):
    """trav_error (trav/error.h)."""
    _fields_ = [("status", c_int), ("msg", c_char * TRAV_ERRMSG_MAX)]


class GridStruct(Structure):
    """trav_grid (trav/hmap.h)."""
    _fields_ = [("nx", c_int64), ("ny", c_int64), ("cell_m", c_double),
                ("x0_m", c_double), ("y0_m", c_double)]


class PoseStruct(Structure):
    """trav_pose (trav/common.h): three doubles, so an (n, 3) float64 array is
    an array of poses."""
    _fields_ = [("x_m", c_double), ("y_m", c_double), ("heading_rad", c_double)]


class MeasureParamsStruct(Structure):
    """trav_measure_params (trav/measures.h)."""
    _fields_ = [("tau_s", c_double), ("obs_rate_hz", c_double), ("sigma", c_double),
                ("e0_j_per_m", c_double), ("a0_mps2", c_double),
                ("motor_efficiency", c_double), ("stuck_ratio", c_double),
                ("stuck_count", c_int), ("dir_min_speed_mps", c_double)]


class WindowStruct(Structure):
    """trav_window (trav/measures.h)."""
    _fields_ = [("target_speed_mps", c_double), ("p0", c_double * 3),
                ("p1", c_double * 3), ("v0", c_double * 3), ("heading0_rad", c_double),
                ("pitch0_rad", c_double), ("work_j", c_double), ("a_peak_mps2", c_double)]


class MeasuresStruct(Structure):
    """trav_measures (trav/measures.h)."""
    _fields_ = [("L", c_double), ("E", c_double), ("A", c_double),
                ("d_m", c_double), ("d_tau_m", c_double)]


class MeterObsStruct(Structure):
    """trav_meter_obs (trav/measures.h)."""
    _fields_ = [("t_s", c_double), ("x_m", c_double), ("y_m", c_double),
                ("vx_mps", c_double), ("vy_mps", c_double), ("heading_rad", c_double),
                ("z_m", c_double), ("vz_mps", c_double), ("pitch_rad", c_double)]


class MeterRecordStruct(Structure):
    """trav_meter_record (trav/measures.h)."""
    _fields_ = [("t_s", c_double), ("x_m", c_double), ("y_m", c_double),
                ("heading_rad", c_double), ("target_speed_mps", c_double),
                ("m", MeasuresStruct), ("work_j", c_double), ("a_peak_mps2", c_double),
                ("stuck", c_int)]


PROGRESS_FN = ctypes.CFUNCTYPE(c_int, c_double, c_double, c_void_p)


class SweepParamsStruct(Structure):
    """trav_sweep_params (trav/sweep.h)."""
    _fields_ = [("n_headings", c_int), ("headings_rad", POINTER(c_double)),
                ("n_speeds", c_size_t), ("speeds_mps", POINTER(c_double)),
                ("clamp", c_int), ("tile_points", c_size_t), ("n_threads", c_int),
                ("progress", PROGRESS_FN), ("progress_ud", c_void_p), ("sampling", c_int),
                ("trunk", c_int)]


class SweepStatsStruct(Structure):
    """trav_sweep_stats (trav/sweep.h)."""
    _fields_ = [("n_points", c_size_t), ("n_poses", c_size_t), ("n_invalid", c_size_t),
                ("n_speed_outside", c_size_t), ("seconds", c_double),
                ("n_grid", c_size_t), ("n_snapped", c_size_t),
                ("n_dense", c_size_t)]


class PlanMapsStruct(Structure):
    """trav_plan_maps (trav/plan.h)."""
    _fields_ = [("grid", GridStruct), ("L", POINTER(c_float)), ("E", POINTER(c_float)),
                ("A", POINTER(c_float)), ("speed_mps", c_double), ("heading_stride", c_size_t),
                ("L_std", POINTER(c_float)), ("E_std", POINTER(c_float)),
                ("A_std", POINTER(c_float))]


class PlanParamsStruct(Structure):
    """trav_plan_params (trav/plan.h); cost is the enum trav_cost_kind (an int)."""
    _fields_ = [("cost", c_int), ("w_time", c_double), ("w_energy", c_double),
                ("w_wear", c_double), ("clip_min", c_double), ("e0_j_per_m", c_double),
                ("astar", c_int), ("turn_radius_m", c_double), ("start_heading", c_int),
                ("risk_k", c_double), ("min_l", c_double), ("speed_change", c_int),
                ("turn_j_per_rad", c_double)]


class PathPointStruct(Structure):
    """trav_path_point (trav/plan.h)."""
    _fields_ = [("i", c_int64), ("j", c_int64), ("x_m", c_double), ("y_m", c_double),
                ("heading", c_int), ("L", c_float), ("E", c_float), ("A", c_float),
                ("cost", c_double), ("cum_cost", c_double), ("speed_index", c_int),
                ("speed_mps", c_double), ("L_bound", c_float)]


class PathStatsStruct(Structure):
    """trav_path_stats (trav/plan.h)."""
    _fields_ = [("total_cost", c_double), ("max_cost", c_double), ("min_L", c_double),
                ("length_m", c_double), ("energy_j", c_double), ("time_s", c_double),
                ("n_turns", c_int64), ("expanded", c_int64), ("min_L_bound", c_double),
                ("min_L_bound_at", c_int64), ("turn_rad", c_double), ("energy_turn_j", c_double)]


class CnnInfoStruct(Structure):
    """trav_cnn_info (trav/cnn.h)."""
    _fields_ = [("format_version", c_int), ("arch", c_char_p),
                ("speed_mean_mps", c_double), ("speed_std_mps", c_double),
                ("speed_min_mps", c_double), ("speed_max_mps", c_double),
                ("val_loss", c_double), ("val_mae", c_double * 3),
                ("dataset", c_char_p), ("git_commit", c_char_p), ("date", c_char_p),
                ("n_params", c_size_t), ("fc_width", c_int), ("head_fc_width", c_int)]


class CnnStatsStruct(Structure):
    """trav_cnn_stats (trav/cnn.h)."""
    _fields_ = [("n_items", c_size_t), ("n_speed_outside", c_size_t), ("n_nonfinite", c_size_t)]


#: bytes reserved for a trav_vehicle (trav/vehicle.h; 2808 bytes in 0.1, a
#: plain struct the wrapper only passes from trav_vehicle_load to
#: trav_vehicle_turn_radius, so it need not mirror the fields)
VEHICLE_BYTES = 65536

# Opaque handles are passed as void pointers.
HMAP_P = c_void_p
METER_P = c_void_p
CNN_P = c_void_p
class DemMetaStruct(Structure):
    """trav_dem_meta (trav/dem.h)."""
    _fields_ = [("name", c_char_p), ("n_bands", c_int), ("band", c_int),
                ("band_hint", c_char_p), ("band_list", c_char_p), ("image_band", c_int),
                ("image_what", c_char_p), ("image_type", c_char_p), ("data_type", c_char_p),
                ("unit", c_char_p), ("scale", c_double), ("offset", c_double),
                ("has_nodata", c_int), ("nodata", c_double), ("crs_kind", c_int),
                ("crs_desc", c_char_p), ("crs_unit_name", c_char_p), ("crs_unit_m", c_double),
                ("has_lonlat", c_int), ("lon_deg", c_double), ("lat_deg", c_double),
                ("k_east", c_double), ("k_north", c_double), ("cell_m", c_double)]


TRAV_DEM_MAX_WARN = 6
TRAV_DEM_WARN_MAX = 640
TRAV_DEM_SLOPE_BINS = 360


class DemVerdictStruct(Structure):
    """trav_dem_verdict (trav/dem.h)."""
    _fields_ = [("scale", c_double), ("offset", c_double), ("unit_m", c_double),
                ("step_m", c_double), ("band", c_int), ("n_warn", c_int),
                ("warn", (c_char * TRAV_DEM_WARN_MAX) * TRAV_DEM_MAX_WARN)]


class DemHeightsStruct(Structure):
    """trav_dem_heights (trav/dem.h)."""
    _fields_ = [("name", c_char_p), ("band", c_int), ("full", GridStruct), ("i0", c_int64),
                ("j0", c_int64), ("has_nodata", c_int), ("nodata", c_double),
                ("scale", c_double), ("offset", c_double), ("mask_holes", c_int),
                ("nodata_hint", c_char_p)]


class DemSlopeStruct(Structure):
    """trav_dem_slope (trav/dem.h)."""
    _fields_ = [("n", c_uint64), ("sum_deg", c_double), ("max_deg", c_double),
                ("hist", c_uint64 * TRAV_DEM_SLOPE_BINS)]


class DemSlopeSummaryStruct(Structure):
    """trav_dem_slope_summary (trav/dem.h)."""
    _fields_ = [("n", c_uint64), ("mean_deg", c_double), ("median_deg", c_double),
                ("p90_deg", c_double), ("max_deg", c_double), ("frac_over_45", c_double)]


PATH_P = c_void_p

c_double_p = POINTER(c_double)
c_float_p = POINTER(c_float)
c_uint8_p = POINTER(c_uint8)
c_size_t_p = POINTER(c_size_t)
c_int_p = POINTER(c_int)
ERR_P = POINTER(TravErrorStruct)

# name: (restype, argtypes)
_PROTOTYPES = {
    # common.h / error.h
    "trav_strerror": (c_char_p, [c_int]),
    "trav_status_name": (c_char_p, [c_int]),
    "trav_version": (c_char_p, []),
    "trav_has_feature": (c_int, [c_char_p]),
    "trav_error_clear": (None, [ERR_P]),
    # hmap.h
    "trav_grid_check": (c_int, [POINTER(GridStruct), ERR_P]),
    "trav_hmap_create": (c_int, [POINTER(GridStruct), c_float_p, POINTER(HMAP_P), ERR_P]),
    "trav_hmap_clone": (c_int, [HMAP_P, POINTER(HMAP_P), ERR_P]),
    "trav_hmap_destroy": (None, [HMAP_P]),
    "trav_hmap_grid": (POINTER(GridStruct), [HMAP_P]),
    "trav_hmap_data": (c_float_p, [HMAP_P]),
    "trav_hmap_extent": (None, [HMAP_P, c_double_p, c_double_p, c_double_p, c_double_p]),
    "trav_hmap_contains": (c_int, [HMAP_P, c_double, c_double]),
    "trav_hmap_height": (c_int, [HMAP_P, c_double, c_double, c_double_p]),
    "trav_hmap_gradient": (c_int, [HMAP_P, c_double, c_double, c_double_p, c_double_p]),
    "trav_hmap_sample_grid": (c_int, [HMAP_P, c_double, POINTER(GridStruct), ERR_P]),
    "trav_hmap_sample_grid_tap": (c_int, [HMAP_P, c_double, POINTER(GridStruct), ERR_P]),
    "trav_grid_tap_bounds": (None, [POINTER(c_double), c_double]),
    "trav_grid_sample_grid": (c_int, [POINTER(GridStruct), c_double, POINTER(GridStruct),
                                      ERR_P]),
    "trav_hmap_minmax": (None, [HMAP_P, c_float_p, c_float_p]),
    "trav_hmap_crc32": (c_uint32, [HMAP_P]),
    # dem.h
    "trav_dem_unit_parse": (c_int, [c_char_p, c_double_p, POINTER(c_char_p)]),
    "trav_dem_meta_default": (DemMetaStruct, []),
    "trav_dem_check_meta": (c_int, [POINTER(DemMetaStruct), POINTER(DemVerdictStruct), ERR_P]),
    "trav_dem_scale_factors": (c_int, [c_double, c_double, c_double, c_double, c_double,
                                       c_double, c_double, c_double_p, c_double_p, ERR_P]),
    "trav_dem_utm_zone": (c_int, [c_double, c_double, c_int_p]),
    "trav_dem_heights_default": (DemHeightsStruct, []),
    "trav_dem_heights_prepare": (c_int, [POINTER(DemHeightsStruct), c_float_p, c_int64,
                                         c_int64, c_uint8_p, c_size_t_p, ERR_P]),
    "trav_dem_slope_init": (None, [POINTER(DemSlopeStruct)]),
    "trav_dem_slope_add": (c_int, [POINTER(DemSlopeStruct), c_float_p, c_uint8_p, c_int64,
                                   c_int64, c_double, ERR_P]),
    "trav_dem_slope_get_summary": (None, [POINTER(DemSlopeStruct),
                                          POINTER(DemSlopeSummaryStruct)]),
    "trav_dem_slope_judge": (c_int, [POINTER(DemSlopeStruct), c_char_p, c_char_p, c_size_t,
                                     ERR_P]),
    # patch.h
    "trav_patch_offset": (None, [c_int, c_int, c_double_p, c_double_p]),
    "trav_patch_valid": (c_int, [HMAP_P, POINTER(PoseStruct)]),
    "trav_patch_sample": (c_int, [HMAP_P, POINTER(PoseStruct), c_float_p]),
    "trav_patch_sample_batch": (c_int, [HMAP_P, c_void_p, c_size_t, c_float_p, c_uint8_p,
                                        c_size_t_p, c_int, ERR_P]),
    # measures.h
    "trav_measure_params_default": (MeasureParamsStruct, []),
    "trav_measure_params_check": (c_int, [POINTER(MeasureParamsStruct), ERR_P]),
    "trav_measure_L": (c_int, [c_double, c_double, c_double, c_double_p]),
    "trav_measure_E": (c_int, [c_double, c_double, c_double, c_double, c_double_p]),
    "trav_measure_A": (c_int, [c_double, c_double, c_double_p]),
    "trav_measure_travelled": (c_int, [c_double_p, c_double_p, c_double_p, c_double,
                                       c_double, c_double_p]),
    "trav_measure_travelled_3d": (c_int, [c_double_p, c_double_p, c_double_p, c_double,
                                          c_double, c_double, c_double_p]),
    "trav_measures_window": (c_int, [POINTER(MeasureParamsStruct), POINTER(WindowStruct),
                                     POINTER(MeasuresStruct), ERR_P]),
    "trav_meter_create": (c_int, [POINTER(MeasureParamsStruct), c_double, POINTER(METER_P),
                                  ERR_P]),
    "trav_meter_destroy": (None, [METER_P]),
    "trav_meter_reset": (c_int, [METER_P, c_double]),
    "trav_meter_step": (c_int, [METER_P, c_double, c_double, c_double]),
    "trav_meter_observe": (c_int, [METER_P, POINTER(MeterObsStruct),
                                   POINTER(MeterRecordStruct), c_int_p]),
    "trav_meter_slow_count": (c_int, [METER_P]),
    # cnn.h
    "trav_cnn_load": (c_int, [c_char_p, POINTER(CNN_P), ERR_P]),
    "trav_cnn_destroy": (None, [CNN_P]),
    "trav_cnn_get_info": (None, [CNN_P, POINTER(CnnInfoStruct)]),
    "trav_cnn_predict": (c_int, [CNN_P, c_float_p, c_float_p, c_size_t, c_float_p, c_int,
                                 POINTER(CnnStatsStruct), ERR_P]),
    "trav_cnn_kernel_name": (c_char_p, []),
    # sweep.h
    "trav_sweep_params_default": (SweepParamsStruct, []),
    "trav_sweep_heading": (c_double, [POINTER(SweepParamsStruct), c_int]),
    "trav_sweep_out_size": (c_size_t, [POINTER(GridStruct), POINTER(SweepParamsStruct)]),
    "trav_hmap_region": (c_int, [HMAP_P, c_double, c_double, c_double, c_double, c_double,
                                  POINTER(GridStruct), ERR_P]),
    "trav_grid_region": (c_int, [POINTER(GridStruct), c_double, c_double, c_double, c_double,
                                 c_double, POINTER(GridStruct), ERR_P]),
    "trav_sweep_run": (c_int, [CNN_P, HMAP_P, POINTER(GridStruct),
                               POINTER(SweepParamsStruct), c_float_p, c_size_t,
                               POINTER(SweepStatsStruct), ERR_P]),
    "trav_sweep_run_spread": (c_int, [POINTER(CNN_P), c_int, HMAP_P, POINTER(GridStruct),
                                      POINTER(SweepParamsStruct), c_double_p, c_float_p, c_float_p,
                                      c_size_t, POINTER(SweepStatsStruct), ERR_P]),
    # plan.h
    "trav_plan_params_default": (PlanParamsStruct, []),
    "trav_plan_run": (c_int, [POINTER(PlanMapsStruct), POINTER(PlanParamsStruct), c_double,
                          c_double, c_double, c_double, POINTER(PATH_P), ERR_P]),
    "trav_plan_run_speeds": (c_int, [POINTER(PlanMapsStruct), c_size_t,
                                     POINTER(PlanParamsStruct), c_double, c_double, c_double,
                                     c_double, POINTER(PATH_P), ERR_P]),
    "trav_path_destroy": (None, [PATH_P]),
    "trav_path_size": (c_size_t, [PATH_P]),
    "trav_path_points": (POINTER(PathPointStruct), [PATH_P]),
    "trav_path_get_stats": (POINTER(PathStatsStruct), [PATH_P]),
    "trav_path_evaluate": (c_int, [POINTER(PlanMapsStruct), POINTER(PlanParamsStruct),
                                   PATH_P, POINTER(PathStatsStruct), ERR_P]),
    # vehicle.h (the turning radius for the heading-aware planner)
    "trav_vehicle_load": (c_int, [c_char_p, c_void_p, ERR_P]),
    "trav_vehicle_turn_radius": (c_int, [c_void_p, c_double_p]),
    "trav_vehicle_turn_energy": (c_int, [c_void_p, c_double_p]),
}

# The layouts are checked against the loaded library's own sizes (check_abi, below).


# ---------------------------------------------------------------------------
# Loading

_PKG_DIR = os.path.dirname(os.path.abspath(__file__))


def candidate_paths() -> list:
    """The places searched, in order, as (description, path or None)."""
    env = os.environ.get("TRAV_LIBRARY")
    repo_build = os.path.normpath(os.path.join(_PKG_DIR, "..", "..", "build", "libtrav.so"))
    return [
        ("$TRAV_LIBRARY", env if env else None),
        ("package directory", os.path.join(_PKG_DIR, "libtrav.so")),
        ("source checkout", repo_build),
        ("system library path", ctypes.util.find_library("trav")),
    ]


def load_first(candidates, who: str, env_var: str, missing_hint: str):
    """ctypes.CDLL of the first existing candidate ((what, path) pairs, as
    candidate_paths() gives them) -> (lib, path).  ImportError naming `who`
    when $env_var points nowhere, a library will not load, or none is found
    (missing_hint, then every place looked in).  Shared with libtrav.render."""
    tried = []
    for what, path in candidates:
        if not path:
            tried.append(f"  {what}: " + ("not set" if what.startswith("$") else "not found"))
            continue
        # find_library returns a bare soname ("libtrav.so.0") that dlopen
        # resolves itself; the other candidates are paths that must exist.
        is_soname = what == "system library path" and os.sep not in path
        if not is_soname and not os.path.exists(path):
            if what.startswith("$"):
                raise ImportError(f"{who}: {env_var}={path} does not exist")
            tried.append(f"  {what}: {path} (no such file)")
            continue
        try:
            return ctypes.CDLL(path), path
        except OSError as e:
            raise ImportError(f"{who}: cannot load {path} ({what}): {e}") from e
    raise ImportError(f"{who}: {missing_hint} Looked in:\n" + "\n".join(tried))


def _load():
    return load_first(candidate_paths(), "libtrav", "TRAV_LIBRARY",
                      "cannot find libtrav.so. Build it with `make lib` (and `make python-lib` "
                      "to copy it into the package) or point TRAV_LIBRARY at it.")


lib, path = _load()

missing = []


def _unsupported_stub(name):
    def stub(*args, **kwargs):
        raise TravUnsupportedError(
            -11, f"{name} is not in {path} (an older or partial build of libtrav)")
    stub.__name__ = name
    return stub


def _declare():
    g = globals()
    for name, (restype, argtypes) in _PROTOTYPES.items():
        try:
            fn = getattr(lib, name)
        except AttributeError:
            missing.append(name)
            g[name] = _unsupported_stub(name)
            continue
        fn.restype = restype
        fn.argtypes = argtypes
        g[name] = fn


_declare()

#: the ctypes mirrors of the library's public structs, by C name
ABI_STRUCTS = {
    "trav_error": TravErrorStruct, "trav_grid": GridStruct, "trav_pose": PoseStruct,
    "trav_measure_params": MeasureParamsStruct, "trav_window": WindowStruct,
    "trav_measures": MeasuresStruct, "trav_meter_obs": MeterObsStruct,
    "trav_meter_record": MeterRecordStruct, "trav_sweep_params": SweepParamsStruct,
    "trav_sweep_stats": SweepStatsStruct, "trav_plan_maps": PlanMapsStruct,
    "trav_plan_params": PlanParamsStruct, "trav_path_point": PathPointStruct,
    "trav_path_stats": PathStatsStruct, "trav_cnn_info": CnnInfoStruct,
    "trav_cnn_stats": CnnStatsStruct, "trav_dem_meta": DemMetaStruct,
    "trav_dem_verdict": DemVerdictStruct, "trav_dem_heights": DemHeightsStruct,
    "trav_dem_slope": DemSlopeStruct, "trav_dem_slope_summary": DemSlopeSummaryStruct,
}


def check_abi(lib_, sizeof_name: str, structs: dict, who: str, where: str) -> None:
    """ImportError unless every ctypes mirror has the size of the library's
    struct (trav_abi_sizeof): a library and a package of different versions
    would otherwise pass structs of the wrong size and corrupt memory."""
    try:
        fn = getattr(lib_, sizeof_name)
    except AttributeError:
        raise ImportError(f"{who}: {where} has no {sizeof_name}(): a library older than this "
                          "package; rebuild it (make lib)") from None
    fn.restype, fn.argtypes = ctypes.c_size_t, [ctypes.c_char_p]
    bad = [f"{name}: the library's {fn(name.encode())} bytes, the package's "
           f"{ctypes.sizeof(st)}" for name, st in structs.items()
           if fn(name.encode()) != ctypes.sizeof(st)]
    if bad:
        raise ImportError(f"{who}: {where} does not match this package (" + "; ".join(bad)
                          + "): use the library and the package of the same version "
                          "(make lib, or point TRAV_LIBRARY at the right one)")


check_abi(lib, "trav_abi_sizeof", ABI_STRUCTS, "libtrav", path)


def has(name: str) -> bool:
    """True when the loaded library exports the C function `name`."""
    return name in _PROTOTYPES and name not in missing


# ---------------------------------------------------------------------------
# Helpers


def status_text(code: int) -> str:
    """trav_strerror() of a code, as str."""
    return trav_strerror(int(code)).decode("utf-8", "replace")  # noqa: F821


def check(status: int, err: TravErrorStruct | None = None, context: str = "") -> None:
    """Raise the exception for a non-OK status.

    The message is the trav_error text when the call filled one, otherwise
    `context` (what the wrapper knows: the call and its arguments) followed by
    the generic text of the code."""
    if status == 0:
        return
    msg = ""
    if err is not None and err.status == status and err.msg:
        msg = err.msg.decode("utf-8", "replace")
    if not msg:
        msg = status_text(status)
        if context:
            msg = f"{context}: {msg}"
    raise make_error(status, msg)


def new_error() -> TravErrorStruct:
    """A cleared trav_error for one call."""
    e = TravErrorStruct()
    e.status = 0
    return e


class Owned:
    """Lifetime of an object that owns one C handle in ``self._h``:
    close() (idempotent), ``closed``, the context manager and a __del__ that
    never frees twice.  Subclasses set ``_destroy_fn`` to the name of the C
    destroy function and may define ``_handle()`` (the live handle, or raise)."""

    _h = None
    _destroy_fn = ""

    def _destroy(self, h) -> None:
        globals()[self._destroy_fn](h)

    def close(self) -> None:
        """Free the C object now.  Idempotent."""
        h, self._h = self._h, None
        if h:
            self._destroy(h)

    @property
    def closed(self) -> bool:
        return not self._h

    def __enter__(self):
        if hasattr(self, "_handle"):
            self._handle()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:  # interpreter shutdown: the library may already be gone
            pass
