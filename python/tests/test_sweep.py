"""libtrav.sweep: the C sweep from Python, against `trav sweep` (bit for bit)
and against patches + Network.predict; layout, georeference, band
descriptions, memory options, cancellation and bad input."""

import os
import warnings

import numpy as np
import pytest

import libtrav as lt
from conftest import REPO, read_geotiff_georef, smooth_random_terrain, write_asc

GOLDEN = os.path.join(REPO, "tests", "data", "cnn", "golden.trvw")
WEST, NORTH, CELL = 1000.0, 5040.0, 0.2
GT = (WEST, CELL, 0.0, NORTH, 0.0, -CELL)


@pytest.fixture(scope="module")
def net():
    with lt.Network(GOLDEN) as n:
        yield n


@pytest.fixture(scope="module")
def dem():
    """(z, gt): 161 x 201 nodes at 0.2 m (32 x 40 m), corner at (1000, 5040)."""
    z = smooth_random_terrain(np.random.default_rng(7), 161, 201, amp=0.8)
    return z, GT


@pytest.fixture(scope="module")
def hm(dem):
    with lt.HeightMap.from_transform(*dem) as h:
        yield h


def cli_sweep(trav, tmp_path, z, *args):
    write_asc(tmp_path / "t.asc", z, WEST, NORTH, CELL)
    trav("sweep", "--terrain", tmp_path / "t.asc", "--weights", GOLDEN, "--quiet",
         "--dump-raw", tmp_path / "raw.bin", "-o", tmp_path / "maps.tif", *args)
    raw = np.fromfile(tmp_path / "raw.bin", dtype=np.float32)
    gt, desc = read_geotiff_georef(tmp_path / "maps.tif")
    return raw, gt, desc


@pytest.mark.parametrize("opts, kw", [
    # non-dyadic spacing, two speeds, 8 headings, 2 threads
    (["--spacing", "0.7", "--speed", "1.3,2", "--threads", "2"],
     dict(speeds=[1.3, 2.0], headings=8, spacing=0.7, threads=2)),
    # explicit headings in degrees, a region, unclamped
    (["--spacing", "0.5", "--heading-deg", "10,100,250.5", "--region", "1005,1030.3,5012,5031",
      "--raw", "--speed", "0.8"],
     dict(speeds=0.8, headings=np.radians([10, 100, 250.5]), spacing=0.5,
          region=(1005, 1030.3, 5012, 5031), clamp=False)),
    # 5 headings k * 72 deg
    (["--spacing", "1", "--headings", "5"], dict(headings=5, spacing=1.0)),
])
def test_sweep_equals_trav_sweep(trav, tmp_path, dem, hm, net, opts, kw):
    raw, gt, desc = cli_sweep(trav, tmp_path, dem[0], *opts)
    r = lt.sweep(hm, net, **kw)
    assert r.maps.dtype == np.float32 and r.maps.flags.c_contiguous
    assert raw.size == r.maps.size
    assert raw.tobytes() == r.maps.tobytes()          # bit for bit, NaN where nodata
    assert r.transform == gt                           # the GeoTIFF's geotransform, exactly
    assert r.descriptions == desc                      # "L h=45deg v=1.30", band order
    assert len(r.descriptions) == r.bands.shape[0]
    assert lt.Grid.from_transform(gt, r.shape) == r.grid


def test_sweep_net_path_and_thread_independence(hm, net):
    a = lt.sweep(hm, net, spacing=1.0, threads=1)
    b = lt.sweep(hm, GOLDEN, spacing=1.0, threads=2)   # a path: loaded and closed
    assert a.maps.tobytes() == b.maps.tobytes()
    assert a.speeds.tolist() == [1.3] and a.headings.size == 8


def test_layout_against_patches_and_predict(hm, net):
    """maps[s, h, m, j, i] is the network at the point (x[i], y[j]) (row 0 =
    north), heading h, speed s, measure m."""
    r = lt.sweep(hm, net, speeds=[1.0, 1.6], headings=np.radians([0, 90, 200]), spacing=0.8)
    S, H, M, ny, nx = r.maps.shape
    assert (S, H, M) == (2, 3, 3) and (ny, nx) == r.shape == r.grid.shape
    assert np.shares_memory(r.L, r.maps) and r.L.shape == (2, 3, ny, nx)
    assert np.array_equal(r.E, r.maps[:, :, 1], equal_nan=True)
    assert np.array_equal(r.bands[(1 * 3 + 1) * 3 + 2], r.A[1, 1], equal_nan=True)
    assert r.descriptions[(1 * 3 + 1) * 3 + 2] == "A h=90deg v=1.60"
    x, y = r.coords()
    assert x[0] == r.grid.x0_m and y[0] > y[-1]        # row 0 = north
    rng = np.random.default_rng(3)
    jj, ii = rng.integers(0, ny, 40), rng.integers(0, nx, 40)
    for h, head in enumerate(r.headings):
        poses = np.column_stack([x[ii], y[jj], np.full(40, head)])
        patches, valid = lt.sample_patches(hm, poses)
        for s, v in enumerate(r.speeds):
            got = r.maps[s, h][:, jj, ii].T             # (40, 3)
            assert np.all(np.isnan(got[~valid]))
            want = np.clip(net.predict(patches[valid], v), 0, 1)
            np.testing.assert_allclose(got[valid], want, atol=2e-5)
    assert r.stats["n_points"] == nx * ny and r.stats["n_poses"] == 3 * nx * ny
    assert r.stats["n_invalid"] == int(np.isnan(r.L[0]).sum())
    # edges: a point whose patch leaves the terrain is NaN at every speed
    assert np.all(np.isnan(r.maps[:, :, :, 0, 0]))


def test_band_description_format():
    assert lt.band_description("L", np.radians(45), 1.3) == "L h=45deg v=1.30"
    assert lt.band_description("E", np.radians(250.5), 0.8) == "E h=250.5deg v=0.80"
    assert lt.band_description("A", 2 * np.pi * 1 / 7, 2.345) == "A h=51.4286deg v=2.35"
    assert lt.band_description("L", 0.0, 1.0) == "L h=0deg v=1.00"


def test_out_buffer_and_memmap(tmp_path, hm, net):
    ref = lt.sweep(hm, net, spacing=1.0, headings=4)
    buf = np.lib.format.open_memmap(tmp_path / "maps.npy", mode="w+", dtype=np.float32,
                                    shape=ref.maps.shape)
    r = lt.sweep(hm, net, spacing=1.0, headings=4, out=buf)
    assert r.maps is buf
    buf.flush()
    assert np.load(tmp_path / "maps.npy").tobytes() == ref.maps.tobytes()
    with pytest.raises(lt.TravInvalidError, match="out must be"):
        lt.sweep(hm, net, spacing=1.0, headings=4, out=np.empty((1, 4, 3, 2, 2), np.float32))
    with pytest.raises(lt.TravInvalidError, match="out must be"):
        lt.sweep(hm, net, spacing=1.0, headings=4, out=ref.maps.astype(np.float64))


def test_progress_and_cancel(hm, net):
    calls = []
    lt.sweep(hm, net, spacing=0.5, headings=2, progress=lambda d, t: calls.append((d, t)))
    assert calls and calls[-1][0] == calls[-1][1]
    with pytest.raises(lt.TravCancelledError, match="cancelled"):
        lt.sweep(hm, net, spacing=0.5, headings=2, progress=lambda d, t: True)

    def boom(d, t):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):   # Ctrl-C inside the sweep reaches the caller
        lt.sweep(hm, net, spacing=0.5, headings=2, progress=boom)


def test_speed_outside_range_warns(hm, net):
    hi = net.info["speed_max_mps"]
    with pytest.warns(lt.SpeedOutsideWarning, match="outside the range"):
        r = lt.sweep(hm, net, speeds=hi + 1.0, spacing=2.0, headings=1)
    assert r.stats["n_speed_outside"] == 1
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        lt.sweep(hm, net, speeds=1.3, spacing=2.0, headings=1)


def test_bad_input(hm, net):
    with pytest.raises(lt.TravInvalidError, match="spacing"):
        lt.sweep(hm, net, spacing=0.0)
    with pytest.raises(lt.TravRangeError, match="not inside the terrain"):
        lt.sweep(hm, net, region=(900, 1010, 5010, 5020))
    with pytest.raises(lt.TravInvalidError, match="region must be"):
        lt.sweep(hm, net, region=(1, 2, 3))
    with pytest.raises(lt.TravInvalidError, match="speed 1 = -1 m/s"):
        lt.sweep(hm, net, speeds=[1.0, -1.0])
    with pytest.raises(lt.TravInvalidError, match="speed 0 = nan"):
        lt.sweep(hm, net, speeds=np.nan)
    with pytest.raises(lt.TravInvalidError, match="65 speeds"):
        lt.sweep(hm, net, speeds=np.linspace(0.5, 2, 65))
    with pytest.raises(lt.TravNonFiniteError, match="heading 1 is not finite"):
        lt.sweep(hm, net, headings=[0.0, np.nan])
    with pytest.raises(lt.TravInvalidError, match="speeds 0 and 2 .* same to 0.01 m/s"):
        lt.sweep(hm, net, speeds=[1.3, 1.5, 1.301])
    with pytest.raises(lt.TravInvalidError, match="headings 0 and 1 .* same heading"):
        lt.sweep(hm, net, headings=[0.1, 0.1 + 2 * np.pi])
    with pytest.raises(lt.TravInvalidError, match="number of headings"):
        lt.sweep(hm, net, headings=0)
    with pytest.raises(lt.TravInvalidError, match="1-D"):
        lt.sweep(hm, net, headings=np.zeros((2, 2)))
    with pytest.raises(lt.TravInvalidError, match="hm must be a HeightMap"):
        lt.sweep(np.zeros((10, 10)), net)
    with pytest.raises(lt.TravInvalidError, match="net must be a Network"):
        lt.sweep(hm, 42)
    with pytest.raises(lt.TravIOError):
        lt.sweep(hm, "/nonexistent/w.trvw")
    with pytest.raises(lt.TravInvalidError, match="threads"):
        lt.sweep(hm, net, threads=-1)
    n2 = lt.Network(GOLDEN)
    n2.close()
    with pytest.raises(lt.TravInvalidError, match="closed"):
        lt.sweep(hm, n2)
    closed = hm.copy()
    closed.close()
    with pytest.raises(lt.TravInvalidError, match="closed"):
        lt.sweep(closed, net)


def test_result_helpers(hm, net):
    r = lt.sweep(hm, net, speeds=[1.0, 1.5], spacing=2.0)
    assert r.speed_index(None) == 0 and r.speed_index(1.5) == 1
    assert r.heading_index(90) == 2 and r.heading_index(-45) == 7 and r.heading_index(405) == 1
    with pytest.raises(lt.TravInvalidError, match="no maps at 2 m/s"):
        r.speed_index(2.0)
    with pytest.raises(lt.TravInvalidError, match="no maps for heading 10 deg"):
        r.heading_index(10)
    assert r.headings_deg.tolist() == pytest.approx([0, 45, 90, 135, 180, 225, 270, 315])
    assert r.affine == (2.0, 0.0, r.transform[0], 0.0, -2.0, r.transform[3])
    assert "2 speeds x 8 headings" in repr(r)


def test_to_rasterio(tmp_path, hm, net):
    pytest.importorskip("rasterio")
    import rasterio
    r = lt.sweep(hm, net, spacing=1.0)
    p = tmp_path / "maps.tif"
    r.to_rasterio(p)
    with rasterio.open(p) as ds:
        assert list(ds.descriptions) == r.descriptions
        assert ds.transform.to_gdal() == r.transform
        assert np.array_equal(ds.read(), r.bands, equal_nan=True)
        # issue 23 defect 7: compressed in tiles, not one-row strips, and the provenance kept
        assert ds.compression.name.lower() == "deflate"
        assert ds.block_shapes[0] == (256, 256)
        tags = ds.tags()
    import hashlib
    assert tags["TRAV_WEIGHTS_SHA256"] == hashlib.sha256(open(net.path, "rb").read()).hexdigest()
    assert tags["TRAV_VERSION"] == lt.__version__
    assert tags["TRAV_SPEEDS"] == "1.3" and tags["TRAV_SPACING_M"] == "1"
    assert tags["TRAV_HEADINGS_DEG"] == "0,45,90,135,180,225,270,315"
    assert tags["TRAV_TERRAIN_CRC32"] == "%08x" % hm.crc32
    assert not [f for f in os.listdir(tmp_path) if ".tmp." in f]
    r.to_rasterio(p, compress="lzw")                       # the caller's profile wins
    with rasterio.open(p) as ds:
        assert ds.compression.name.lower() == "lzw"


def test_ctrl_c_stops_a_long_sweep(tmp_path):
    """SIGINT during a sweep raises KeyboardInterrupt in the caller within a
    task, and the process stays sound afterwards (the buffers outlive the C
    sweep)."""
    import signal
    import subprocess
    import sys
    import time
    code = f"""
import signal, sys, time
sys.path.insert(0, {os.path.join(REPO, 'python')!r})
import numpy as np, libtrav as lt
signal.signal(signal.SIGINT, signal.default_int_handler)
hm = lt.HeightMap(np.zeros((1001, 1001), np.float32), 0.1)
first = []
def progress(done, total):
    if not first:
        first.append(1)
        print("running", flush=True)
t = time.time()
try:
    lt.sweep(hm, {GOLDEN!r}, spacing=0.25, progress=progress)
    print("finished")
except KeyboardInterrupt:
    print("interrupted %.1f" % (time.time() - t))
r = lt.sweep(hm, {GOLDEN!r}, spacing=5.0, headings=1)
hm.close()
print("ok", int(np.isfinite(r.L).sum()))
"""
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True,
                         env=dict(os.environ, OMP_NUM_THREADS="2"))
    try:
        assert p.stdout.readline().strip() == "running"
        time.sleep(0.2)
        p.send_signal(signal.SIGINT)
        out, _ = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 0, out
    lines = out.split()
    assert lines[0] == "interrupted" and float(lines[1]) < 30, out
    assert lines[2] == "ok", out


def test_sampling_modes(tmp_path):
    """sampling= reaches the C sweep: "exact" equals the default at 1 m (the
    default samples per patch there), "snap" stays close, a bad name is refused."""
    import numpy as np
    import libtrav as lt
    z = (0.5 * np.sin(np.arange(161)[None, :] * 0.05) + 0.3 * np.cos(np.arange(161)[:, None] * 0.04)).astype(np.float32)
    with lt.HeightMap(z, cell=0.125) as hm, lt.Network("tests/data/cnn/golden.trvw") as net:
        a = lt.sweep(hm, net, spacing=1.0, headings=4)
        b = lt.sweep(hm, net, spacing=1.0, headings=4, sampling="exact")
        c = lt.sweep(hm, net, spacing=1.0, headings=4, sampling="snap")
        assert np.array_equal(a.maps, b.maps, equal_nan=True)
        ok = np.isfinite(a.maps)
        assert np.array_equal(ok, np.isfinite(c.maps))
        assert np.abs(a.maps[ok] - c.maps[ok]).max() < 0.2
        try:
            lt.sweep(hm, net, spacing=1.0, sampling="fast")
        except lt.TravInvalidError:
            pass
        else:
            raise AssertionError("sampling='fast' accepted")
