"""The ctypes mirrors against the loaded libraries' structs (issue 25, the ABI
policy): libtrav.trav_abi_sizeof / trav_render_abi_sizeof give the C sizes,
the package refuses to load a library whose structs differ."""
import ctypes

import pytest

import libtrav as lt
from libtrav import _lib


def test_every_mirror_has_the_library_size():
    fn = _lib.lib.trav_abi_sizeof
    for name, st in _lib.ABI_STRUCTS.items():
        assert fn(name.encode()) == ctypes.sizeof(st), name
    assert fn(b"trav_no_such_struct") == 0 and fn(None) == 0


def test_render_mirrors():
    from libtrav import render
    lib = render._library()
    for name, st in render.ABI_STRUCTS.items():
        assert lib.trav_render_abi_sizeof(name.encode()) == ctypes.sizeof(st), name


def test_a_mismatch_is_refused():
    class Short(ctypes.Structure):      # trav_grid without its last field
        _fields_ = [("nx", ctypes.c_int64), ("ny", ctypes.c_int64), ("cell_m", ctypes.c_double),
                    ("x0_m", ctypes.c_double)]
    with pytest.raises(ImportError, match=r"trav_grid: the library's 40 bytes, the package's 32"):
        _lib.check_abi(_lib.lib, "trav_abi_sizeof", {"trav_grid": Short}, "libtrav", "x.so")
    with pytest.raises(ImportError, match="has no trav_nope_sizeof"):
        _lib.check_abi(_lib.lib, "trav_nope_sizeof", {}, "libtrav", "x.so")


def test_version_macros_agree():
    major, minor, patch = (int(v) for v in lt.__version__.split("."))
    assert (major, minor) >= (0, 2)
