"""The trained network through the C forward pass (trav/cnn.h), numpy in, numpy out.

    with libtrav.Network("weights/trav-default.trvw") as net:
        lea = net.predict(patches, speeds)        # (n, 3) float32: L, E, A
        print(net.info["val_mae"])

This is the very forward pass `trav sweep` runs, so Python evaluations report
what users get from the maps.  Thread-safe: one loaded Network may serve any
number of concurrent predict() calls.
"""

from __future__ import annotations

import ctypes
from ctypes import POINTER, c_float, c_void_p

import numpy as np

from . import _lib
from .hmap import PATCH_COLS, PATCH_ROWS, PATCH_SIZE


def _s(b):
    return b.decode("utf-8", "replace") if b else ""


class Network(_lib.Owned):
    """A loaded TRVW weights file (trav_cnn_load); close() or use `with`."""

    def __init__(self, path: str):
        self._h = None
        err = _lib.new_error()
        h = c_void_p()
        _lib.check(_lib.trav_cnn_load(str(path).encode(), ctypes.byref(h), ctypes.byref(err)),
                   err, f"loading {path}")
        self._h = h
        self.path = str(path)
        i = _lib.CnnInfoStruct()
        _lib.trav_cnn_get_info(self._h, ctypes.byref(i))
        self.info = {
            "format_version": i.format_version, "arch": _s(i.arch),
            "speed_mean_mps": i.speed_mean_mps, "speed_std_mps": i.speed_std_mps,
            "speed_min_mps": i.speed_min_mps, "speed_max_mps": i.speed_max_mps,
            "val_loss": i.val_loss, "val_mae": list(i.val_mae), "dataset": _s(i.dataset),
            "git_commit": _s(i.git_commit), "date": _s(i.date), "n_params": i.n_params,
            "fc_width": i.fc_width, "head_fc_width": i.head_fc_width,
        }

    @staticmethod
    def kernel() -> str:
        """The forward-pass kernel this machine runs (avx512, avx2 or portable)."""
        return _s(_lib.trav_cnn_kernel_name())

    def predict(self, patches, speeds, threads: int = 0):
        """L, E, A (raw network outputs, not clamped) for n patches (n, 64, 32)
        at speeds (n,) or a scalar, in m/s.  Returns (n, 3) float32.  A NaN
        patch or speed gives NaN in its row only."""
        if self._h is None:
            raise _lib.make_error(-1, "the network is closed")
        p = np.ascontiguousarray(patches, dtype=np.float32)
        if p.ndim == 2 and p.shape == (PATCH_ROWS, PATCH_COLS):
            p = p[None]
        if p.ndim != 3 or p.shape[1:] != (PATCH_ROWS, PATCH_COLS):
            raise _lib.make_error(-1, f"patches must be (n, {PATCH_ROWS}, {PATCH_COLS}), got {p.shape}")
        n = p.shape[0]
        v = np.ascontiguousarray(np.broadcast_to(np.asarray(speeds, dtype=np.float32), (n,)))
        out = np.empty((n, 3), dtype=np.float32)
        if n == 0:
            return out
        err = _lib.new_error()
        st = _lib.CnnStatsStruct()
        fp = POINTER(c_float)
        _lib.check(_lib.trav_cnn_predict(self._h, p.ctypes.data_as(fp), v.ctypes.data_as(fp), n,
                                          out.ctypes.data_as(fp), int(threads), ctypes.byref(st),
                                          ctypes.byref(err)), err, "trav_cnn_predict")
        self.last_speed_outside = st.n_speed_outside
        return out

    def _destroy(self, h) -> None:  # close(), with, __del__: _lib.Owned
        _lib.trav_cnn_destroy(h)


assert PATCH_SIZE == PATCH_ROWS * PATCH_COLS
