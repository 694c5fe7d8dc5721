"""gdal_translate and gdalbuildvrt through libgdal's C API (ctypes), for the
tests: the GDAL library the project links against is always there, its
command-line tools (gdal-bin) and Python bindings often are not.

    python3 python/tests/gdal_ctypes.py translate SRC DST [gdal_translate options...]
    python3 python/tests/gdal_ctypes.py buildvrt DST SRC... [-- gdalbuildvrt options...]

As a module: translate(src, dst, args), buildvrt(dst, srcs, args); both raise
RuntimeError with GDAL's message on failure.
"""

import ctypes
import ctypes.util
import sys

_lib = None


def _gdal():
    global _lib
    if _lib is None:
        name = ctypes.util.find_library("gdal")
        if not name:
            raise RuntimeError("libgdal not found")
        lib = ctypes.CDLL(name)
        lib.GDALAllRegister.restype = None
        lib.GDALOpen.argtypes = [ctypes.c_char_p, ctypes.c_int]
        lib.GDALOpen.restype = ctypes.c_void_p
        lib.GDALClose.argtypes = [ctypes.c_void_p]
        lib.GDALClose.restype = None
        lib.CPLGetLastErrorMsg.restype = ctypes.c_char_p
        for new, free in (("GDALTranslateOptionsNew", "GDALTranslateOptionsFree"),
                          ("GDALBuildVRTOptionsNew", "GDALBuildVRTOptionsFree")):
            getattr(lib, new).argtypes = [ctypes.POINTER(ctypes.c_char_p), ctypes.c_void_p]
            getattr(lib, new).restype = ctypes.c_void_p
            getattr(lib, free).argtypes = [ctypes.c_void_p]
            getattr(lib, free).restype = None
        lib.GDALTranslate.argtypes = [ctypes.c_char_p, ctypes.c_void_p, ctypes.c_void_p,
                                      ctypes.POINTER(ctypes.c_int)]
        lib.GDALTranslate.restype = ctypes.c_void_p
        lib.GDALBuildVRT.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_void_p,
                                     ctypes.POINTER(ctypes.c_char_p), ctypes.c_void_p,
                                     ctypes.POINTER(ctypes.c_int)]
        lib.GDALBuildVRT.restype = ctypes.c_void_p
        lib.GDALAllRegister()
        _lib = lib
    return _lib


def _argv(args):
    a = (ctypes.c_char_p * (len(args) + 1))()
    a[:len(args)] = [str(x).encode() for x in args]
    a[len(args)] = None
    return a


def _fail(what):
    msg = _gdal().CPLGetLastErrorMsg()
    raise RuntimeError(f"{what}: {msg.decode(errors='replace') if msg else 'failed'}")


def translate(src, dst, args=()):
    """gdal_translate [args] src dst."""
    g = _gdal()
    ds = g.GDALOpen(str(src).encode(), 0)
    if not ds:
        _fail(f"cannot open {src}")
    opts = g.GDALTranslateOptionsNew(_argv(list(args)), None)
    if not opts:
        g.GDALClose(ds)
        _fail(f"gdal_translate options {list(args)}")
    err = ctypes.c_int(0)
    out = g.GDALTranslate(str(dst).encode(), ds, opts, ctypes.byref(err))
    g.GDALTranslateOptionsFree(opts)
    g.GDALClose(ds)
    if not out:
        _fail(f"gdal_translate {src} {dst}")
    g.GDALClose(out)


def buildvrt(dst, srcs, args=()):
    """gdalbuildvrt [args] dst srcs..."""
    g = _gdal()
    opts = g.GDALBuildVRTOptionsNew(_argv(list(args)), None)
    if not opts:
        _fail(f"gdalbuildvrt options {list(args)}")
    err = ctypes.c_int(0)
    names = _argv(list(srcs))
    out = g.GDALBuildVRT(str(dst).encode(), len(srcs), None, names, opts, ctypes.byref(err))
    g.GDALBuildVRTOptionsFree(opts)
    if not out:
        _fail(f"gdalbuildvrt {dst}")
    g.GDALClose(out)


def main(argv):
    if len(argv) >= 3 and argv[0] == "translate":
        translate(argv[1], argv[2], argv[3:])
    elif len(argv) >= 2 and argv[0] == "buildvrt":
        rest = argv[2:]
        opts = rest[rest.index("--") + 1:] if "--" in rest else []
        srcs = rest[:rest.index("--")] if "--" in rest else rest
        buildvrt(argv[1], srcs, opts)
    else:
        sys.stderr.write(__doc__)
        return 2
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except RuntimeError as e:
        sys.stderr.write(f"gdal_ctypes: {e}\n")
        sys.exit(1)
