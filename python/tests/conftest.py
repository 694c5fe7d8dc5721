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
