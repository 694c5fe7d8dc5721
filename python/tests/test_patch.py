"""Batch patch sampling against an independent numpy implementation of the
geometry documented in trav/patch.h."""

import json
import os

import numpy as np
import pytest

import libtrav as lt
from conftest import ref_bilinear, ref_patches, smooth_random_terrain

HALF = lt.PATCH_HALF_DIAG_M


def random_poses(rng, hm, n, margin):
    xmin, xmax, ymin, ymax = hm.extent
    return np.column_stack([rng.uniform(xmin + margin, xmax - margin, n),
                            rng.uniform(ymin + margin, ymax - margin, n),
                            rng.uniform(-4 * np.pi, 4 * np.pi, n)])


def test_constants_and_offsets():
    assert (lt.PATCH_ROWS, lt.PATCH_COLS, lt.PATCH_SIZE) == (64, 32, 2048)
    assert lt.PATCH_SPACING_M == 0.15625
    o = lt.patch_offsets()
    assert o.shape == (64, 32, 2)
    r, c = np.mgrid[0:64, 0:32]
    np.testing.assert_array_equal(o[..., 0], (31.5 - r) * 0.15625)  # forward, row 0 front
    np.testing.assert_array_equal(o[..., 1], (15.5 - c) * 0.15625)  # left, col 0 left
    assert o[0, 0, 0] == 4.921875 and o[0, 0, 1] == 2.421875
    assert HALF == pytest.approx(np.hypot(4.921875, 2.421875), abs=1e-4)
    o[0, 0] = 0  # a copy each time
    assert lt.patch_offsets()[0, 0, 0] == 4.921875


def test_against_numpy_reference(terrain, rng):
    z, cell, x0, y0 = terrain
    hm = lt.HeightMap(z, cell, x0, y0)
    poses = random_poses(rng, hm, 300, HALF + 0.01)
    got, valid = lt.sample_patches(hm, poses)
    assert got.shape == (300, 64, 32) and got.dtype == np.float32
    assert valid.shape == (300,) and valid.dtype == bool and valid.all()
    ref, rvalid = ref_patches(z, cell, x0, y0, poses)
    assert rvalid.all()
    assert np.abs(got - ref).max() < 1e-5
    # the pose itself (the rectangle's midpoint) is height 0: the four centre
    # points average to ~0 on a smooth surface, and the offset is exact
    centre = ref_bilinear(z, cell, x0, y0, poses[:, 0], poses[:, 1])
    assert np.all(np.isfinite(centre))


def test_heading_conventions_on_a_plane():
    # z = x: heading 0 (east) climbs towards the front (row 0); heading 90 deg
    # (north) makes the slope run across, rising to the right (column 31)
    n, cell = 201, 0.1
    x = np.arange(n) * cell
    z = np.tile(x, (n, 1)).astype(np.float32)
    hm = lt.HeightMap(z, cell)
    p, v = lt.sample_patches(hm, [[10, 10, 0.0], [10, 10, np.pi / 2], [10, 10, np.pi]])
    assert v.all()
    o = lt.patch_offsets()
    np.testing.assert_allclose(p[0], o[..., 0], atol=1e-5)   # forward offset = +x
    np.testing.assert_allclose(p[1], -o[..., 1], atol=1e-5)  # left = -x when facing north
    np.testing.assert_allclose(p[2], -o[..., 0], atol=1e-5)
    assert p[0, 0, 0] > 4.9 and p[0, 63, 0] < -4.9


def test_heading_0_vs_90_on_rotated_terrain(rng):
    n, cell = 161, 0.1
    z = smooth_random_terrain(rng, n, n)
    zr = np.rot90(z).copy()  # the map turned 90 deg counter-clockwise about its centre
    c = (n - 1) * cell / 2
    a = lt.HeightMap(z, cell)
    b = lt.HeightMap(zr, cell)
    pa, _ = lt.sample_patches(a, [[c, c, 0.0], [c + 1.0, c - 2.0, 0.3]])
    # a point (dx, dy) from the centre maps to (-dy, dx), headings turn by 90 deg
    pb, _ = lt.sample_patches(b, [[c, c, np.pi / 2], [c + 2.0, c + 1.0, 0.3 + np.pi / 2]])
    assert np.abs(pa - pb).max() < 1e-5


def test_mirror_symmetry(rng):
    # terrain symmetric about the row through the centre (north-south mirror),
    # a vehicle on that line heading east sees a left-right symmetric patch
    n, cell = 141, 0.1
    z = smooth_random_terrain(rng, n, n)
    z = (0.5 * (z + z[::-1])).astype(np.float32)
    hm = lt.HeightMap(z, cell)
    c = (n - 1) * cell / 2
    p, v = lt.sample_patches(hm, [[c, c, 0.0], [c - 0.7, c, np.pi]])
    assert v.all()
    assert np.abs(p - p[:, :, ::-1]).max() < 1e-5
    # and mirroring the terrain mirrors the patch of a mirrored pose
    z2 = smooth_random_terrain(rng, n, n)
    h1, h2 = lt.HeightMap(z2, cell), lt.HeightMap(z2[::-1].copy(), cell)
    q1, v1 = lt.sample_patches(h1, [[7.0, 6.5, 0.4]])
    q2, v2 = lt.sample_patches(h2, [[7.0, 2 * c - 6.5, -0.4]])
    assert v1.all() and v2.all()
    assert np.abs(q1 - q2[:, :, ::-1]).max() < 1e-5


def test_constant_offset_does_not_change_patches(terrain, rng):
    z, cell, x0, y0 = terrain
    hm = lt.HeightMap(z, cell, x0, y0)
    hm2 = lt.HeightMap(z + np.float32(50.0), cell, x0, y0)
    poses = random_poses(rng, hm, 20, HALF + 0.01)
    p1, _ = lt.sample_patches(hm, poses)
    p2, _ = lt.sample_patches(hm2, poses)
    assert np.abs(p1 - p2).max() < 1e-4  # float32 arithmetic at 50 m


def test_out_of_terrain_poses(terrain, rng):
    z, cell, x0, y0 = terrain
    hm = lt.HeightMap(z, cell, x0, y0)
    xmin, xmax, ymin, ymax = hm.extent
    xc, yc = (xmin + xmax) / 2, (ymin + ymax) / 2
    poses = np.array([
        [xc, yc, 0.3],                 # valid
        [xmin + 1.0, yc, 0.0],         # rear hangs off the west edge
        [xmin + 5.0, yc, 0.0],         # 4.92 m behind -> inside: valid
        [xmin + 4.9, yc, 0.0],         # rear row at xmin - 0.02: invalid
        [xc, ymax - 2.0, 0.0],         # left side off the north edge (2.42 m)
        [xc, ymax - 2.5, 0.0],         # valid
        [xc, ymax - 2.5, np.pi / 2],   # front off the north edge
        [np.nan, yc, 0.0],             # not finite
        [xc, yc, np.inf],
        [1e12, -1e12, 0.0],
    ])
    p, v = lt.sample_patches(hm, poses)
    np.testing.assert_array_equal(v, [1, 0, 1, 0, 0, 1, 0, 0, 0, 0])
    assert np.all(np.isnan(p[~v])) and np.all(np.isfinite(p[v]))
    _, rv = ref_patches(z, cell, x0, y0, poses[:7])
    np.testing.assert_array_equal(rv, v[:7])
    # any pose HALF_DIAG from every edge is valid whatever its heading
    h = np.linspace(-np.pi, np.pi, 73)
    corner = np.column_stack([np.full_like(h, xmin + HALF + 1e-3),
                              np.full_like(h, ymin + HALF + 1e-3), h])
    assert lt.sample_patches(hm, corner)[1].all()


def test_strict_raises_naming_the_first_bad_pose(terrain):
    z, cell, x0, y0 = terrain
    hm = lt.HeightMap(z, cell, x0, y0)
    poses = [[1012.5, 5010.0, 0.0], [1012.5, 5010.0, 1.0], [0.0, 0.0, 0.0],
             [np.nan, 0.0, 0.0]]
    with pytest.raises(lt.TravRangeError, match=r"2 of 4 poses .* first is pose 2") as ei:
        lt.sample_patches(hm, poses, strict=True)
    assert ei.value.code == -3
    p, v = lt.sample_patches(hm, poses[:2], strict=True)
    assert v.all() and np.isfinite(p).all()


def test_threads_identical(terrain, rng):
    z, cell, x0, y0 = terrain
    hm = lt.HeightMap(z, cell, x0, y0)
    poses = random_poses(rng, hm, 2000, 2.0)  # some invalid near the edges
    p1, v1 = lt.sample_patches(hm, poses, threads=1)
    p2, v2 = lt.sample_patches(hm, poses, threads=2)
    p0, v0 = lt.sample_patches(hm, poses, threads=0)
    assert 0 < v1.sum() < len(v1)
    assert np.array_equal(v1, v2) and np.array_equal(v1, v0)
    assert np.array_equal(p1, p2, equal_nan=True)
    assert np.array_equal(p1, p0, equal_nan=True)
    assert p1.tobytes() == p2.tobytes()  # bit for bit, NaN payloads included


def test_out_argument_and_bad_arguments(terrain, rng):
    z, cell, x0, y0 = terrain
    hm = lt.HeightMap(z, cell, x0, y0)
    poses = random_poses(rng, hm, 10, HALF + 0.1)
    out = np.full((10, 64, 32), 7.0, np.float32)
    p, v = lt.sample_patches(hm, poses, out=out)
    assert p is out
    np.testing.assert_array_equal(out, lt.sample_patches(hm, poses)[0])
    for bad in (np.empty((9, 64, 32), np.float32), np.empty((10, 64, 32), np.float64),
                np.empty((10, 32, 64), np.float32)[:, ::-1]):
        with pytest.raises(lt.TravInvalidError, match="out must be"):
            lt.sample_patches(hm, poses, out=bad)
    with pytest.raises(lt.TravInvalidError, match=r"shape \(n, 3\)"):
        lt.sample_patches(hm, np.zeros((5, 2)))
    with pytest.raises(lt.TravInvalidError, match=r"shape \(n, 3\)"):
        lt.sample_patches(hm, np.zeros(3))
    with pytest.raises(lt.TravInvalidError, match="HeightMap"):
        lt.sample_patches(z, poses)
    with pytest.raises(lt.TravInvalidError, match="threads"):
        lt.sample_patches(hm, poses, threads=-1)
    p, v = lt.sample_patches(hm, np.zeros((0, 3)))
    assert p.shape == (0, 64, 32) and v.shape == (0,)
    # poses may be any float-convertible sequence, Fortran order included
    pf = np.asfortranarray(poses.astype(np.float32))
    np.testing.assert_allclose(lt.sample_patches(hm, pf)[0],
                               lt.sample_patches(hm, pf.astype(np.float64))[0])


def test_real_terrain_patch(shared):
    js = os.path.join(shared, "terrains", "real", "hawaii_w01.json")
    if not os.path.exists(js):
        pytest.skip("hawaii_w01 not in shared/terrains/real")
    with open(js) as f:
        meta = json.load(f)
    z = np.load(os.path.join(os.path.dirname(js), meta["file"]))
    hm = lt.HeightMap.from_sidecar(js)
    g = hm.grid
    xmin, xmax, ymin, ymax = hm.extent
    xc, yc = (xmin + xmax) / 2, (ymin + ymax) / 2
    poses = np.array([[xc, yc, 0.0], [xc - 12.3, yc + 8.1, 2.2], [xc + 15, yc - 15, -0.7]])
    p, v = lt.sample_patches(hm, poses)
    assert v.all()
    ref, _ = ref_patches(z, g.cell_m, g.x0_m, g.y0_m, poses)
    # absolute heights ~1270 m: float32 carries ~1e-4 m there
    assert np.abs(p - ref).max() < 2e-3
    relief = meta["stats"]["relief_m"]
    assert np.abs(p).max() < relief
    assert np.abs(p).max() > 0.1  # rough lava terrain: not flat


def test_concurrent_python_threads(terrain, rng):
    # the C call releases the GIL; concurrent calls on one map are safe
    from concurrent.futures import ThreadPoolExecutor
    z, cell, x0, y0 = terrain
    hm = lt.HeightMap(z, cell, x0, y0)
    poses = random_poses(rng, hm, 500, 1.0)
    want = lt.sample_patches(hm, poses, threads=1)[0]
    with ThreadPoolExecutor(4) as ex:
        outs = list(ex.map(lambda k: lt.sample_patches(hm, poses, threads=1)[0], range(8)))
    for o in outs:
        assert np.array_equal(o, want, equal_nan=True)
