"""HeightMap: construction, round trip, bilinear height, gradient, refusal of
bad input, lifetime, the real-terrain sidecar."""

import gc
import json
import os
import pickle
import zlib

import numpy as np
import pytest

import libtrav as lt
from conftest import ref_bilinear


def make(terrain):
    z, cell, x0, y0 = terrain
    return lt.HeightMap(z, cell, x0, y0)


def test_round_trip_and_grid(terrain):
    z, cell, x0, y0 = terrain
    with lt.HeightMap(z.astype(np.float64), cell, x0, y0) as hm:
        assert hm.shape == z.shape == (161, 201)
        assert hm.grid == lt.Grid(201, 161, cell, x0, y0)
        assert hm.cell == cell
        h = hm.heights
        assert h.dtype == np.float32 and h.shape == z.shape
        np.testing.assert_array_equal(h, z)
        assert hm.extent == (x0, x0 + 200 * cell, y0 - 160 * cell, y0)
        assert hm.minmax() == (float(z.min()), float(z.max()))
        assert hm.crc32 == zlib.crc32(z.astype("<f4").tobytes())
        # .heights is a copy: editing it leaves the map alone
        h[:] = 0
        np.testing.assert_array_equal(hm.heights, z)
        assert "161 x 201" in repr(hm)


def test_input_is_copied(terrain):
    z, cell, x0, y0 = terrain
    z = z.copy()
    hm = lt.HeightMap(z, cell, x0, y0)
    z0 = z[0, 0]
    z[0, 0] += 10
    assert hm.height(x0, y0) == pytest.approx(float(z0), abs=0)
    hm.close()


def test_default_origin_puts_south_west_node_at_zero():
    z = np.zeros((11, 21), np.float32)
    hm = lt.HeightMap(z, 0.5)
    assert hm.extent == (0.0, 10.0, 0.0, 5.0)
    assert hm.grid.y0_m == 5.0


def test_non_contiguous_and_integer_input():
    z = np.arange(60, dtype=np.int32).reshape(6, 10)
    hm = lt.HeightMap(z[:, ::2], 1.0)  # non-contiguous, converted to float32
    np.testing.assert_array_equal(hm.heights, z[:, ::2].astype(np.float32))


def test_height_at_nodes_and_bilinear(terrain, rng):
    z, cell, x0, y0 = terrain
    hm = make(terrain)
    # exactly the node values at nodes (row 0 = north: y0 is row 0)
    for i, j in [(0, 0), (200, 0), (0, 160), (200, 160), (57, 91)]:
        assert hm.height(x0 + i * cell, y0 - j * cell) == float(z[j, i])
    # random points against the numpy reference
    xmin, xmax, ymin, ymax = hm.extent
    x = rng.uniform(xmin, xmax, 2000)
    y = rng.uniform(ymin, ymax, 2000)
    got = hm.height(x, y)
    assert got.shape == (2000,) and got.dtype == np.float64
    np.testing.assert_allclose(got, ref_bilinear(z, cell, x0, y0, x, y), rtol=0, atol=1e-12)
    # scalar and vector agree; broadcasting
    assert hm.height(x[3], y[3]) == got[3]
    grid = hm.height(x[:5, None], y[None, :7])
    assert grid.shape == (5, 7)
    np.testing.assert_allclose(grid, ref_bilinear(z, cell, x0, y0, x[:5, None], y[None, :7]),
                               atol=1e-12)


def test_bilinear_midpoints_by_hand():
    z = np.array([[0.0, 1.0], [2.0, 4.0]], np.float32)  # north row first
    hm = lt.HeightMap(z, 2.0, 0.0, 2.0)
    assert hm.height(1.0, 2.0) == 0.5    # north edge midpoint
    assert hm.height(1.0, 0.0) == 3.0    # south edge midpoint
    assert hm.height(1.0, 1.0) == 1.75   # centre
    assert hm.height(0.0, 1.0) == 1.0    # west edge midpoint
    assert hm.gradient(1.0, 1.0) == (0.75, -1.25)


def test_gradient_against_finite_differences(terrain, rng):
    z, cell, x0, y0 = terrain
    hm = make(terrain)
    # points well inside cells (the surface is only C0 on cell lines)
    i = rng.integers(0, 200, 500)
    j = rng.integers(0, 160, 500)
    fu, fv = rng.uniform(0.1, 0.9, (2, 500))
    x = x0 + (i + fu) * cell
    y = y0 - (j + fv) * cell
    gx, gy = hm.gradient(x, y)
    e = 1e-3 * cell  # stays inside the cell: bilinear is linear along x and y
    fx = (ref_bilinear(z, cell, x0, y0, x + e, y) - ref_bilinear(z, cell, x0, y0, x - e, y)) / (2 * e)
    fy = (ref_bilinear(z, cell, x0, y0, x, y + e) - ref_bilinear(z, cell, x0, y0, x, y - e)) / (2 * e)
    np.testing.assert_allclose(gx, fx, atol=1e-6 * max(1.0, np.abs(fx).max()))
    np.testing.assert_allclose(gy, fy, atol=1e-6 * max(1.0, np.abs(fy).max()))
    assert hm.gradient(float(x[0]), float(y[0])) == (gx[0], gy[0])


def test_gradient_of_a_plane_y_points_north():
    ny, nx, cell = 21, 31, 0.5
    j, i = np.mgrid[0:ny, 0:nx]
    x, y = i * cell, (ny - 1 - j) * cell
    z = (0.3 * x - 0.2 * y + 1.0).astype(np.float32)
    hm = lt.HeightMap(z, cell)
    gx, gy = hm.gradient([1.3, 7.7, 15.0], [2.1, 9.99, 0.0])
    np.testing.assert_allclose(gx, 0.3, atol=1e-5)
    np.testing.assert_allclose(gy, -0.2, atol=1e-5)


def test_outside_points(terrain):
    hm = make(terrain)
    xmin, xmax, ymin, ymax = hm.extent
    with pytest.raises(lt.TravRangeError, match=r"outside the terrain") as ei:
        hm.height(xmax + 0.01, ymin)
    assert ei.value.code == -3 and ei.value.name == "TRAV_E_RANGE"
    assert isinstance(ei.value, ValueError)
    with pytest.raises(lt.TravRangeError):
        hm.gradient(xmin, ymax + 1)
    with pytest.raises(lt.TravRangeError):
        hm.height([xmin, xmin - 1], [ymin, ymin])
    got = hm.height([xmin, xmin - 1, np.nan], [ymin, ymin, ymin], outside="nan")
    assert np.isfinite(got[0]) and np.isnan(got[1]) and np.isnan(got[2])
    gx, gy = hm.gradient([xmax + 5], [ymin], outside="nan")
    assert np.isnan(gx[0]) and np.isnan(gy[0])
    # the boundary belongs to the surface
    assert np.isfinite(hm.height(xmax, ymin))
    assert hm.contains(xmax, ymax) and not hm.contains(xmax + 1e-3, ymax)
    np.testing.assert_array_equal(hm.contains([xmin, xmin - 1], ymin), [True, False])
    with pytest.raises(lt.TravInvalidError, match="outside must be"):
        hm.height(xmin, ymin, outside="clip")


@pytest.mark.parametrize("bad, word", [(np.nan, "NaN"), (np.inf, "infinite"),
                                       (-np.inf, "infinite")])
def test_non_finite_heights_refused(bad, word):
    z = np.zeros((5, 7), np.float32)
    z[3, 2] = bad
    with pytest.raises(lt.TravNonFiniteError, match=rf"row 3, col 2 is {word}") as ei:
        lt.HeightMap(z, 1.0)
    assert ei.value.code == -4
    assert "row 3, col 2" in str(ei.value)


def test_float64_beyond_float32_is_refused():
    z = np.zeros((3, 3))
    z[1, 1] = 1e300  # becomes inf in float32
    with pytest.raises(lt.TravNonFiniteError, match="row 1, col 1 is infinite"):
        lt.HeightMap(z, 1.0)


@pytest.mark.parametrize("cell", [0.0, -0.5, np.nan, np.inf, 1e-6, 1e9])
def test_bad_cell_refused(cell):
    with pytest.raises(lt.TravInvalidError, match=r"cell size .* is outside") as ei:
        lt.HeightMap(np.zeros((4, 4)), cell)
    assert ei.value.code == -1 and isinstance(ei.value, ValueError)


@pytest.mark.parametrize("shape", [(1, 5), (5, 1), (1, 1), (0, 3)])
def test_too_small_refused(shape):
    with pytest.raises(lt.TravInvalidError, match=r"at least 2 x 2"):
        lt.HeightMap(np.zeros(shape), 1.0)


def test_other_bad_arguments():
    with pytest.raises(lt.TravInvalidError, match=r"2-D"):
        lt.HeightMap(np.zeros((3, 3, 3)), 1.0)
    with pytest.raises(lt.TravInvalidError, match=r"2-D"):
        lt.HeightMap(np.zeros(9), 1.0)
    with pytest.raises(lt.TravInvalidError, match=r"origin is not finite"):
        lt.HeightMap(np.zeros((3, 3)), 1.0, np.nan, 0.0)
    with pytest.raises(lt.TravInvalidError, match=r"cell must be a number"):
        lt.HeightMap(np.zeros((3, 3)), "one")


def test_close_context_manager_and_del(terrain):
    hm = make(terrain)
    assert not hm.closed
    hm.close()
    hm.close()  # idempotent
    assert hm.closed
    for call in (lambda: hm.height(1000, 5000), lambda: hm.heights, lambda: hm.crc32,
                 lambda: hm.extent, lambda: lt.sample_patches(hm, np.zeros((1, 3)))):
        with pytest.raises(lt.TravInvalidError, match="closed"):
            call()
    assert "closed" in repr(hm)
    with make(terrain) as hm2:
        assert np.isfinite(hm2.height(1001, 5001))
    assert hm2.closed
    hm2.__del__()  # after close: no double free
    for _ in range(50):  # garbage collection frees the C side
        lt.HeightMap(np.zeros((100, 100)), 1.0)
    gc.collect()


def test_copy_and_pickle(terrain):
    z, cell, x0, y0 = terrain
    hm = make(terrain)
    c = hm.copy()
    hm.close()
    np.testing.assert_array_equal(c.heights, z)
    p = pickle.loads(pickle.dumps(c))
    assert p.grid == c.grid and p.crc32 == c.crc32


def test_sample_grid(terrain):
    hm = make(terrain)  # 25 x 20 m
    g = hm.sample_grid(0.5)
    assert (g.nx, g.ny, g.cell_m) == (50, 40, 0.5)
    assert g.x0_m == pytest.approx(1000.25) and g.y0_m == pytest.approx(5019.75)
    with pytest.raises(lt.TravInvalidError, match="larger than the terrain"):
        hm.sample_grid(100.0)
    with pytest.raises(lt.TravInvalidError, match="must be positive"):
        hm.sample_grid(-1.0)
    assert hm.sample_grid(0.5, tap=False) == g     # the nodes start on a multiple of 0.5 m


def test_sample_grid_tap(terrain):
    """Target-aligned pixels (the default): edges on multiples of the spacing
    whatever the DEM's origin; tap=False lays them from the nodes' corner."""
    z, cell, _, _ = terrain                        # 25 x 20 m; the north-west node at:
    with lt.HeightMap(z, cell, 1000.13, 5020.37) as hm:
        g, n = hm.sample_grid(0.5), hm.sample_grid(0.5, tap=False)
        assert n.x0_m == pytest.approx(1000.13 + 0.25)
        assert g.x0_m == pytest.approx(1000.75) and g.y0_m == pytest.approx(5019.75)
        assert (g.nx, g.ny) == (n.nx - 1, n.ny - 1)
        with pytest.raises(lt.TravInvalidError, match="no whole pixel"):
            hm.sample_grid(18.0)   # fits the extent, no aligned pixel does


def test_from_npy_and_sidecar(tmp_path, terrain):
    z, cell, _, _ = terrain
    np.save(tmp_path / "t.npy", z)
    hm = lt.HeightMap.from_npy(tmp_path / "t.npy", cell)
    np.testing.assert_array_equal(hm.heights, z)
    meta = {"file": "t.npy", "shape_rows_cols": list(z.shape), "cell_size_m": cell,
            "crs": "EPSG:32633", "origin": {"x_west_edge": 500.0, "y_north_edge": 7000.0}}
    (tmp_path / "t.json").write_text(json.dumps(meta))
    hs = lt.HeightMap.from_sidecar(tmp_path / "t.json")
    # nodes at pixel centres
    assert hs.grid.x0_m == 500.0 + cell / 2 and hs.grid.y0_m == 7000.0 - cell / 2
    assert hs.crs == "EPSG:32633"
    np.testing.assert_array_equal(hs.heights, z)

    meta["shape_rows_cols"] = [10, 10]
    (tmp_path / "bad.json").write_text(json.dumps(meta))
    with pytest.raises(lt.TravFormatError, match=r"shape_rows_cols \[10, 10\]"):
        lt.HeightMap.from_sidecar(tmp_path / "bad.json")
    del meta["cell_size_m"]
    (tmp_path / "bad2.json").write_text(json.dumps(meta))
    with pytest.raises(lt.TravFormatError, match="cell_size_m"):
        lt.HeightMap.from_sidecar(tmp_path / "bad2.json")
    (tmp_path / "bad3.json").write_text("{ not json")
    with pytest.raises(lt.TravFormatError, match="not valid JSON"):
        lt.HeightMap.from_sidecar(tmp_path / "bad3.json")
    with pytest.raises(lt.TravIOError) as ei:
        lt.HeightMap.from_sidecar(tmp_path / "missing.json")
    assert isinstance(ei.value, OSError)
    with pytest.raises(lt.TravIOError, match="cannot read"):
        lt.HeightMap.from_npy(tmp_path / "missing.npy", 1.0)
    (tmp_path / "trunc.npy").write_bytes((tmp_path / "t.npy").read_bytes()[:200])
    with pytest.raises(lt.TravFormatError, match="trunc.npy: not a valid .npy"):
        lt.HeightMap.from_npy(tmp_path / "trunc.npy", 1.0)
    (tmp_path / "text.npy").write_text("hello")
    with pytest.raises(lt.TravFormatError, match="text.npy"):
        lt.HeightMap.from_npy(tmp_path / "text.npy", 1.0)
    np.savez(tmp_path / "arch.npz", z=z)
    with pytest.raises(lt.TravFormatError, match="npz"):
        lt.HeightMap.from_npy(tmp_path / "arch.npz", 1.0)
    np.save(tmp_path / "nan.npy", np.full((4, 4), np.nan, np.float32))
    with pytest.raises(lt.TravNonFiniteError, match="row 0, col 0 is NaN"):
        lt.HeightMap.from_npy(tmp_path / "nan.npy", 1.0)


def test_real_terrain_sidecar(shared):
    js = os.path.join(shared, "terrains", "real", "hawaii_w01.json")
    if not os.path.exists(js):
        pytest.skip("hawaii_w01 not in shared/terrains/real")
    with open(js) as f:
        meta = json.load(f)
    z = np.load(os.path.join(os.path.dirname(js), meta["file"]))
    with lt.HeightMap.from_sidecar(js) as hm:
        assert hm.shape == (200, 200) and hm.cell == 0.25
        assert hm.grid.x0_m == 202280.125 and hm.grid.y0_m == 2184944.875
        assert hm.crs == "EPSG:32605"
        np.testing.assert_array_equal(hm.heights, z)
        # the centre of pixel (row 10, col 20) is node (20, 10)
        x = meta["origin"]["x_west_edge"] + 20.5 * 0.25
        y = meta["origin"]["y_north_edge"] - 10.5 * 0.25
        assert hm.height(x, y) == float(z[10, 20])
        lo, hi = hm.minmax()
        assert lo == pytest.approx(meta["stats"]["z_min"], abs=0.01)
        assert hi == pytest.approx(meta["stats"]["z_max"], abs=0.01)
