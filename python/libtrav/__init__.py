"""libtrav: Python bindings (ctypes) for the libtrav C library.

libtrav predicts how well an 8-wheel bogie forestry forwarder can drive over
rough terrain.  This package wraps the parts Python needs: heightmaps from
numpy arrays, batch sampling of the model's 64 x 32 heading-aligned patches
(the very function the C sweeps use, so training and inference agree), the
locomotion / energy / acceleration measures, the network, traversability
maps (the C sweep) and optimal paths on them (the C planner).

    import numpy as np, libtrav
    with libtrav.HeightMap(z, cell=0.05) as hm:          # z: (ny, nx), row 0 = north
        patches, valid = libtrav.sample_patches(hm, poses)   # poses: (n, 3) x, y, heading
        maps = libtrav.sweep(hm, "weights/trav-default.trvw", speeds=1.3, spacing=1.0)
    path = libtrav.plan(maps, start=(7, 7), goal=(33, 33), cost="paper")

The shared library is found through $TRAV_LIBRARY, the package directory,
the source checkout's build/ or the system path (see libtrav._lib).  Errors
raise TravError subclasses carrying the library's message.  Only the core
library is loaded; pictures (PNG maps, 3-D renders) are libtrav.render, which
loads libtrav-render.so on first use.  Docs: docs/python.md.
"""

from . import _lib
from .errors import (STATUS_NAMES, TravBufSizeError, TravCancelledError,
                     TravChecksumError, TravError, TravFormatError, TravInternalError,
                     TravInvalidError, TravIOError, TravNoMemError, TravNonFiniteError,
                     TravNotFoundError, TravRangeError, TravRefusedError, TravShapeError,
                     TravUnreachableError, TravUnsupportedError, TravVersionError)
from .hmap import (PATCH_COLS, PATCH_HALF_DIAG_M, PATCH_LENGTH_M, PATCH_ROWS,
                   PATCH_SIZE, PATCH_SPACING_M, PATCH_WIDTH_M, Grid, HeightMap,
                   patch_offsets, sample_patches)
from .measures import (MeasureParams, Meter, acceleration, energy, locomotion,
                       measure_window, travelled)
from .dataset import read_dataset, write_dataset

#: version of the loaded C library (trav_version())
__version__ = _lib.trav_version().decode("ascii")

#: path of the loaded libtrav.so
library_path = _lib.path


def strerror(code: int) -> str:
    """The library's short text for a status code (trav_strerror)."""
    return _lib.status_text(code)


def has_feature(name: str) -> bool:
    """What the loaded core library was built with (trav_has_feature):
    "bullet", "openmp".  The pictures are libtrav.render's (loaded only when
    used): libtrav.render.has_feature("osmesa") for the 3-D renders."""
    return bool(_lib.trav_has_feature(name.encode()))


def status_name(code: int) -> str:
    """The symbolic name of a status code, e.g. "TRAV_E_RANGE"."""
    return _lib.trav_status_name(int(code)).decode("ascii")


__all__ = [
    "__version__", "library_path", "strerror", "status_name", "has_feature",
    # heightmaps and patches
    "Grid", "HeightMap", "sample_patches", "patch_offsets",
    "PATCH_ROWS", "PATCH_COLS", "PATCH_SIZE", "PATCH_LENGTH_M", "PATCH_WIDTH_M",
    "PATCH_SPACING_M", "PATCH_HALF_DIAG_M",
    # measures
    "MeasureParams", "Meter", "locomotion", "energy", "acceleration", "travelled",
    "measure_window",
    # network, sweeps and planning
    "Network", "sweep", "SweepResult", "SpeedOutsideWarning", "band_description",
    "plan", "Path", "vehicle_turn_radius", "vehicle_turn_energy",
    # datasets (pure numpy, libtrav.dataset)
    "read_dataset", "write_dataset",
    # errors
    "STATUS_NAMES", "TravError", "TravInvalidError", "TravNoMemError", "TravRangeError",
    "TravNonFiniteError", "TravBufSizeError", "TravIOError", "TravFormatError",
    "TravVersionError", "TravChecksumError", "TravShapeError", "TravUnsupportedError",
    "TravInternalError", "TravNotFoundError", "TravUnreachableError",
    "TravCancelledError", "TravRefusedError",
]

from .network import Network  # noqa: E402  (needs the loaded library)
from .sweep import SpeedOutsideWarning, SweepResult, band_description, sweep  # noqa: E402
from .plan import Path, plan, vehicle_turn_energy, vehicle_turn_radius  # noqa: E402
