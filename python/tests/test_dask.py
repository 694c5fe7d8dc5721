"""libtrav.dask on a real dask.distributed LocalCluster of 2 worker processes:
the real 300 m DEM (tests/data/real/hawaii_w_area300.tif) as a VRT mosaic of
GeoTIFF tiles, swept in 4 parts on the workers and merged into one COG, must
be the one-process sweep's maps bit for bit; a second call resumes (every part
verified and skipped), and a failing part raises PartFailedError naming it.
Skips where dask.distributed is not installed or trav is not built."""

import os

import pytest

import gdal_ctypes

distributed = pytest.importorskip(
    "distributed", reason="dask.distributed not installed (pip install 'dask[distributed]', "
    "python/requirements.txt)")

from libtrav.dask import PartFailedError, sweep_map  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
DEM = os.path.join(REPO, "tests", "data", "real", "hawaii_w_area300.tif")
WEIGHTS = os.path.join(REPO, "weights", "trav-default.trvw")
OPTS = ["--weights", WEIGHTS, "--spacing", "2", "--headings", "2", "--speed", "1.3"]
OPTS_FAST = ["--weights", WEIGHTS, "--spacing", "8", "--headings", "1", "--speed", "1.3"]


@pytest.fixture(scope="module")
def client():
    from distributed import Client, LocalCluster
    try:
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=40)
    except Exception as e:  # no sockets, no processes: a machine where Dask cannot run
        pytest.skip(f"a dask LocalCluster cannot start here: {e}")
    with cluster, Client(cluster) as c:
        yield c


@pytest.fixture(scope="module")
def mosaic(tmp_path_factory):
    """The DEM cut into 3 x 3 GeoTIFF tiles of 400 x 400 cells and a VRT over them."""
    tmp_path = tmp_path_factory.mktemp("mosaic")
    tiles = []
    for r in range(3):
        for c in range(3):
            t = tmp_path / f"t_{r}_{c}.tif"
            gdal_ctypes.translate(DEM, t, ["-srcwin", str(c * 400), str(r * 400), "400", "400",
                                           "-co", "TILED=YES", "-co", "COMPRESS=DEFLATE"])
            tiles.append(str(t))
    vrt = tmp_path / "mosaic.vrt"
    gdal_ctypes.buildvrt(vrt, tiles)
    return str(vrt)


def test_dask_sweep_bit_identical_and_resumes(client, trav, mosaic, tmp_path):
    ref = tmp_path / "ref.raw"
    trav("sweep", "--terrain", DEM, *OPTS, "--threads", "2", "--quiet", "--dump-raw", ref,
         "-o", tmp_path / "ref.tif")
    out, raw = tmp_path / "maps.tif", tmp_path / "maps.raw"
    run = sweep_map(mosaic, out, workdir=tmp_path / "run", parts=4,
                    options=OPTS + ["--tile-size", "32"], cog=True,
                    merge_options=["--dump-raw", str(raw)], client=client,
                    trav=os.environ.get("TRAV", os.path.join(REPO, "bin", "trav")))
    assert run.output == str(out) and os.path.exists(out)
    assert [p.index for p in run.parts] == [0, 1, 2, 3]
    assert run.computed == [0, 1, 2, 3]
    assert len({p.worker for p in run.parts}) == 2, "the parts did not spread over both workers"
    assert ref.read_bytes() == raw.read_bytes(), "Dask-merged maps differ from one process"
    info = trav("sweep", "--info", out).stdout
    assert "COG" in info and "overviews" in info

    # again, same workdir: every part verified and skipped, the same maps
    raw.unlink()
    run2 = sweep_map(mosaic, out, workdir=tmp_path / "run", parts=4,
                     options=OPTS + ["--tile-size", "32"], cog=True,
                     merge_options=["--dump-raw", str(raw)], client=client,
                     trav=os.environ.get("TRAV", os.path.join(REPO, "bin", "trav")))
    assert run2.computed == []
    assert ref.read_bytes() == raw.read_bytes()


def test_dask_failed_part_is_named(client, trav, mosaic, tmp_path):
    work = tmp_path / "run"
    (work / "parts" / "part_1.tif").mkdir(parents=True)  # trav cannot rename onto it
    with pytest.raises(PartFailedError) as e:
        sweep_map(mosaic, tmp_path / "maps.tif", workdir=work, parts=2,
                  options=OPTS_FAST + ["--tile-size", "16"], client=client, retries=0,
                  trav=os.environ.get("TRAV", os.path.join(REPO, "bin", "trav")))
    assert e.value.part == 1 and "part 1 failed" in str(e.value)
    assert not (tmp_path / "maps.tif").exists()
    # the part that worked is kept: the next call computes part 1 alone
    (work / "parts" / "part_1.tif").rmdir()
    run = sweep_map(mosaic, tmp_path / "maps.tif", workdir=work, parts=2,
                    options=OPTS_FAST + ["--tile-size", "16"], client=client, retries=0,
                    trav=os.environ.get("TRAV", os.path.join(REPO, "bin", "trav")))
    assert run.computed == [1]


def test_dask_refuses_its_own_options():
    with pytest.raises(ValueError, match="--part"):
        sweep_map(DEM, "x.tif", workdir="w", parts=2, options=["--part", "0/2"], client=object())
