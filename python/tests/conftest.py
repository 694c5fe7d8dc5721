"""Shared fixtures for the libtrav Python tests.

The tests import the package from this checkout (python/ is put first on
sys.path), so they run with plain `pytest python/tests` from the repository
root; the library is found as libtrav._lib documents (TRAV_LIBRARY, which
tests/run_all.sh sets, or the checkout's build/libtrav.so).
"""

import os
import sys

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
PYDIR = os.path.dirname(HERE)
REPO = os.path.dirname(PYDIR)
sys.path.insert(0, PYDIR)


def shared_dir():
    """The project's shared/ folder: $TRAV_SHARED, else <repo>/../shared (CI
    lays a copy of shared/ beside the clone).  None when absent."""
    for cand in (os.environ.get("TRAV_SHARED"), os.path.join(REPO, "..", "shared")):
        if cand and os.path.isdir(cand):
            return os.path.abspath(cand)
    return None


@pytest.fixture
def repo_root():
    return REPO


@pytest.fixture
def shared():
    d = shared_dir()
    if d is None:
        pytest.skip("shared/ (real terrains) not found beside the repository")
    return d


@pytest.fixture
def rng():
    return np.random.default_rng(20240917)


def smooth_random_terrain(rng, ny, nx, amp=1.0):
    """Random terrain: four random waves (wavelengths of 60-300 nodes) plus
    white noise, about +-4 amp metres.  Slopes stay below ~3 at 0.1 m cells:
    the C sampler works in float32 grid coordinates relative to the patch
    (~1e-6 m of position), so its error grows with the slope."""
    j, i = np.mgrid[0:ny, 0:nx].astype(np.float64)
    z = 0.02 * amp * rng.standard_normal((ny, nx))
    for _ in range(4):
        kx, ky = rng.uniform(0.02, 0.1, 2) * rng.choice([-1, 1], 2)
        ph = rng.uniform(0, 2 * np.pi)
        z += amp * np.sin(kx * i + ky * j + ph)
    return z.astype(np.float32)


@pytest.fixture
def terrain(rng):
    """(z, cell, x0, y0): a 161 x 201 node random terrain at 0.125 m
    (25 x 20 m), origin chosen off zero to catch origin bugs."""
    z = smooth_random_terrain(rng, 161, 201)
    return z, 0.125, 1000.0, 5020.0


# ---- independent numpy reference of the documented geometry ----------------

def ref_bilinear(z, cell, x0, y0, x, y):
    """Bilinear height (float64) of grid z (row 0 = north) at map (x, y);
    NaN outside the extent.  Written from trav/hmap.h, not from the C code."""
    z = np.asarray(z, np.float64)
    ny, nx = z.shape
    x = np.asarray(x, np.float64)
    y = np.asarray(y, np.float64)
    u = (x - x0) / cell
    v = (y0 - y) / cell
    tol = 1e-9
    inside = (u >= -tol) & (v >= -tol) & (u <= nx - 1 + tol) & (v <= ny - 1 + tol)
    uc = np.clip(np.where(inside, u, 0.0), 0, nx - 1)
    vc = np.clip(np.where(inside, v, 0.0), 0, ny - 1)
    i = np.minimum(np.floor(uc).astype(np.int64), nx - 2)
    j = np.minimum(np.floor(vc).astype(np.int64), ny - 2)
    fu = uc - i
    fv = vc - j
    h = ((1 - fu) * (1 - fv) * z[j, i] + fu * (1 - fv) * z[j, i + 1]
         + (1 - fu) * fv * z[j + 1, i] + fu * fv * z[j + 1, i + 1])
    return np.where(inside, h, np.nan)


def ref_patches(z, cell, x0, y0, poses):
    """Reference patches (n, 64, 32) float64 and validity (n,) from the
    geometry documented in trav/patch.h."""
    poses = np.asarray(poses, np.float64).reshape(-1, 3)
    ds = 10.0 / 64.0
    s = (31.5 - np.arange(64)) * ds          # forward, row 0 = front
    t = (15.5 - np.arange(32)) * ds          # left, column 0 = left
    S, T = np.meshgrid(s, t, indexing="ij")  # (64, 32)
    out = np.empty((len(poses), 64, 32))
    valid = np.empty(len(poses), bool)
    for k, (x, y, h) in enumerate(poses):
        px = x + S * np.cos(h) - T * np.sin(h)
        py = y + S * np.sin(h) + T * np.cos(h)
        zz = ref_bilinear(z, cell, x0, y0, px, py)
        ok = bool(np.all(np.isfinite(zz)))
        valid[k] = ok
        out[k] = zz - ref_bilinear(z, cell, x0, y0, x, y) if ok else np.nan
    return out, valid


# ---- the trav command-line tool and the files it reads and writes ----------

def trav_path():
    """The `trav` binary the CLI comparisons run: $TRAV, else <repo>/bin/trav."""
    return os.environ.get("TRAV", os.path.join(REPO, "bin", "trav"))


@pytest.fixture
def trav():
    """A function running `trav ARGS...` (checked), skipping when the tool is not built."""
    import subprocess
    exe = trav_path()
    if not os.access(exe, os.X_OK):
        pytest.skip(f"{exe} not built (make tools, or set TRAV)")

    def run(*args, check=True):
        p = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"trav {' '.join(map(str, args))}: exit {p.returncode}\n"
                                 f"{p.stderr}")
        return p
    return run


def write_asc(path, z, west, north, cell):
    """Write z (row 0 = north) as an ESRI ASCII grid whose pixel (0, 0) has its
    north-west CORNER at (west, north): the heights are written as the exact
    decimal of their float32 values, so GDAL (and `trav`) read the same floats."""
    z = np.asarray(z, np.float32)
    ny, nx = z.shape
    south = north - ny * cell
    assert south + ny * cell == north, "pick values whose corner arithmetic is exact"
    with open(path, "w") as f:
        f.write(f"ncols {nx}\nnrows {ny}\nxllcorner {west!r}\nyllcorner {south!r}\n"
                f"cellsize {cell!r}\n")
        for row in z.astype(np.float64):
            f.write(" ".join("%.17g" % v for v in row) + "\n")


def read_tiff_tags(path):
    """{tag: value} of the first IFD of a (Big)TIFF, enough for the georeference
    and GDAL's metadata: numeric tags as tuples, ASCII tags as str.  A reader
    of its own, so the tests need no GDAL in Python."""
    import struct
    with open(path, "rb") as f:
        data = f.read()
    bo = {b"II": "<", b"MM": ">"}[data[:2]]
    magic = struct.unpack(bo + "H", data[2:4])[0]
    big = magic == 43
    if big:
        off = struct.unpack(bo + "Q", data[8:16])[0]
        n = struct.unpack(bo + "Q", data[off:off + 8])[0]
        pos, esize, inline = off + 8, 20, 8
    else:
        off = struct.unpack(bo + "I", data[4:8])[0]
        n = struct.unpack(bo + "H", data[off:off + 2])[0]
        pos, esize, inline = off + 2, 12, 4
    sizes = {1: ("B", 1), 2: ("s", 1), 3: ("H", 2), 4: ("I", 4), 11: ("f", 4), 12: ("d", 8),
             16: ("Q", 8)}
    tags = {}
    for k in range(n):
        e = data[pos + k * esize: pos + (k + 1) * esize]
        tag, typ = struct.unpack(bo + "HH", e[:4])
        if big:
            cnt = struct.unpack(bo + "Q", e[4:12])[0]
            val = e[12:20]
        else:
            cnt = struct.unpack(bo + "I", e[4:8])[0]
            val = e[8:12]
        if typ not in sizes:
            continue
        ch, sz = sizes[typ]
        nbytes = cnt * sz
        if nbytes > inline:
            o = struct.unpack(bo + ("Q" if big else "I"), val[:8 if big else 4])[0]
            raw = data[o:o + nbytes]
        else:
            raw = val[:nbytes]
        if typ == 2:
            tags[tag] = raw.rstrip(b"\0").decode("utf-8", "replace")
        else:
            tags[tag] = struct.unpack(bo + ch * cnt, raw)
    return tags


def read_geotiff_georef(path):
    """(GDAL geotransform, [band descriptions]) of a north-up GeoTIFF written by GDAL."""
    import re
    t = read_tiff_tags(path)
    sx, sy, _ = t[33550]                 # ModelPixelScale
    i, j, _, x, y, _ = t[33922][:6]      # ModelTiepoint (pixel-is-area)
    gt = (x - i * sx, sx, 0.0, y + j * sy, 0.0, -sy)
    items = re.findall(r'<Item name="DESCRIPTION" sample="(\d+)" role="description">(.*?)</Item>',
                       t.get(42112, ""))
    desc = [d for _, d in sorted(items, key=lambda s: int(s[0]))]
    return gt, desc
