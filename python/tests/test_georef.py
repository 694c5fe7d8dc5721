"""HeightMap.from_transform / from_rasterio and Grid.transform: a GDAL or
rasterio georeference gives the pixel CORNER, the library's nodes are the
pixel CENTRES (docs/conventions.md); the conversion, its round trip, and the
refusal of what the library cannot represent."""

import math
import os

import numpy as np
import pytest

import libtrav as lt
from conftest import write_asc


class FakeAffine:
    """Duck type of affine.Affine: x = a col + b row + c, y = d col + e row + f."""

    def __init__(self, a, b, c, d, e, f):
        self.a, self.b, self.c, self.d, self.e, self.f = a, b, c, d, e, f


def test_corner_transform_puts_heights_at_pixel_centres(rng):
    z = rng.normal(size=(7, 9)).astype(np.float32)
    gt = (100.0, 0.5, 0.0, 200.0, 0.0, -0.5)      # corner of pixel (0, 0) at (100, 200)
    with lt.HeightMap.from_transform(z, gt) as hm:
        assert hm.grid == lt.Grid(9, 7, 0.5, 100.25, 199.75)
        for j in range(7):
            for i in range(9):
                xc, yc = 100.0 + (i + 0.5) * 0.5, 200.0 - (j + 0.5) * 0.5   # pixel centre
                assert hm.height(xc, yc) == pytest.approx(float(z[j, i]), abs=1e-6)
        # the corner itself is half a cell outside the node surface
        assert not hm.contains(100.0, 200.0)
        with pytest.raises(lt.TravRangeError, match="outside the terrain"):
            hm.height(100.0, 200.0)
        # the extent of the nodes is the raster's bounds [100, 104.5] x [196.5, 200]
        # shrunk by half a cell
        assert hm.extent == (100.25, 104.25, 196.75, 199.75)
    # Taking the corner as the origin (the old mistake) shifts everything by half a cell:
    with lt.HeightMap(z, 0.5, x0=100.0, y0=200.0) as wrong:
        assert wrong.height(100.25, 199.75) != pytest.approx(float(z[0, 0]), abs=1e-3)


def test_affine_objects_and_gdal_tuples_agree(rng):
    z = rng.normal(size=(5, 6)).astype(np.float32)
    gt = (500123.0, 0.25, 0.0, 6400240.0, 0.0, -0.25)
    aff = FakeAffine(0.25, 0.0, 500123.0, 0.0, -0.25, 6400240.0)
    nine = (0.25, 0.0, 500123.0, 0.0, -0.25, 6400240.0, 0.0, 0.0, 1.0)  # Affine as a tuple
    g1 = lt.HeightMap.from_transform(z, gt).grid
    assert lt.HeightMap.from_transform(z, aff).grid == g1
    assert lt.HeightMap.from_transform(z, nine).grid == g1
    assert g1 == lt.Grid(6, 5, 0.25, 500123.125, 6400239.875)
    assert g1.affine == nine[:6]
    try:
        from affine import Affine
    except ImportError:
        return
    a = Affine(0.25, 0.0, 500123.0, 0.0, -0.25, 6400240.0)
    assert lt.HeightMap.from_transform(z, a).grid == g1
    assert Affine.from_gdal(*g1.transform) == a
    # rasterio's convention: Affine * (col + 0.5, row + 0.5) is a pixel centre = a node
    x, y = a.c + a.a * 2.5, a.f + a.e * 3.5            # a * (2.5, 3.5)
    assert (x, y) == (g1.x0_m + 2 * g1.cell_m, g1.y0_m - 3 * g1.cell_m)


@pytest.mark.parametrize("gt", [
    (0.0, 1.0, 0.0, 100.0, 0.0, -1.0),
    (1000.0, 0.125, 0.0, 5020.0, 0.0, -0.125),
    (500123.5, 0.1, 0.0, 6400240.5, 0.0, -0.1),      # UTM at 0.1 m (not dyadic)
    (-153.25, 0.05, 0.0, 19.75, 0.0, -0.05),
    (431200.0, 0.25, 0.0, 2145600.0, 0.0, -0.25),
])
def test_transform_round_trips(gt):
    z = np.zeros((4, 3), np.float32)
    with lt.HeightMap.from_transform(z, gt) as hm:
        assert hm.transform == gt
        assert lt.Grid.from_transform(hm.transform, hm.shape) == hm.grid
        with lt.HeightMap.from_transform(z, hm.transform) as hm2:
            assert hm2.grid == hm.grid
    g = lt.Grid.from_transform(gt, (4, 3))
    assert g.transform == gt and g.shape == (4, 3)


def test_coords_are_the_nodes():
    g = lt.Grid.from_transform((10.0, 0.5, 0.0, 20.0, 0.0, -0.5), (3, 4))
    x, y = g.coords()
    assert x.tolist() == [10.25, 10.75, 11.25, 11.75]
    assert y.tolist() == [19.75, 19.25, 18.75]


def test_agrees_with_the_cli_reading_the_same_raster(tmp_path, trav, rng):
    """`trav terrain info` of an ESRI ASCII grid (pixel-corner georeference)
    reports the node extent that from_transform computes."""
    z = rng.normal(size=(12, 20)).astype(np.float32)
    gt = (250.0, 0.5, 0.0, 120.0, 0.0, -0.5)
    write_asc(tmp_path / "t.asc", z, 250.0, 120.0, 0.5)
    out = trav("terrain", "info", tmp_path / "t.asc").stdout
    ext = [float(v) for v in next(l for l in out.splitlines()
                                  if l.startswith("extent_m:")).split()[1:5]]
    with lt.HeightMap.from_transform(z, gt) as hm:
        assert tuple(ext) == pytest.approx(hm.extent, abs=1e-9)
        crc = next(l for l in out.splitlines() if l.startswith("crc32:")).split()[1]
        assert int(crc, 16) == hm.crc32


@pytest.mark.parametrize("t, err, msg", [
    ((0.0, 1.0, 0.1, 10.0, 0.0, -1.0), lt.TravInvalidError, "rotated or sheared"),
    ((0.0, 1.0, 0.0, 10.0, 0.2, -1.0), lt.TravInvalidError, "rotated or sheared"),
    (FakeAffine(1.0, 0.3, 0.0, 0.0, -1.0, 10.0), lt.TravInvalidError, "rotated or sheared"),
    ((0.0, 1.0, 0.0, 0.0, 0.0, 1.0), lt.TravInvalidError, "SOUTH edge"),
    ((0.0, -1.0, 0.0, 10.0, 0.0, -1.0), lt.TravInvalidError, "west to east"),
    ((0.0, 1.0, 0.0, 10.0, 0.0, -0.5), lt.TravInvalidError, "not square"),
    ((1.0, 0.0, 100.0, 0.0, -1.0, 200.0), lt.TravInvalidError, "looks like affine"),
    ((0.0, 1.0, 0.0, 10.0), lt.TravInvalidError, "6 terms"),
    ("0 1 0 10 0 -1", lt.TravInvalidError, "GDAL geotransform"),
    ((0.0, 1.0, 0.0, math.nan, 0.0, -1.0), lt.TravNonFiniteError, "non-finite"),
    ((1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 2.0), lt.TravInvalidError, "not an affine"),
])
def test_bad_transforms_are_refused(t, err, msg):
    with pytest.raises(err, match=msg):
        lt.HeightMap.from_transform(np.zeros((3, 3)), t)


def test_bad_heights_are_refused():
    z = np.zeros((5, 4), np.float32)
    z[3, 2] = np.nan
    gt = (0.0, 1.0, 0.0, 5.0, 0.0, -1.0)
    with pytest.raises(lt.TravNonFiniteError, match="row 3, col 2 is NaN"):
        lt.HeightMap.from_transform(z, gt)
    with pytest.raises(lt.TravInvalidError, match="2-D"):
        lt.HeightMap.from_transform(np.zeros(12), gt)
    with pytest.raises(lt.TravInvalidError, match=r"\(ny, nx\)"):
        lt.Grid.from_transform(gt, (3,))
    with pytest.raises(lt.TravInvalidError, match="cell"):
        lt.HeightMap.from_transform(np.zeros((3, 3)), (0.0, 1e-9, 0.0, 5.0, 0.0, -1e-9))


class FakeDataset:
    """What from_rasterio uses of a rasterio dataset."""

    def __init__(self, z, transform, nodata=None, crs=None):
        self.z, self.transform, self.crs = z, transform, crs
        self.count = 1
        self.nodatavals = (nodata,)
        self.name = "fake.tif"

    def read(self, band):
        assert band == 1
        return self.z


class FakeCRS:
    def to_string(self):
        return "EPSG:32605"


def test_from_rasterio_duck_typed(rng):
    z = (100 + 0.05 * rng.normal(size=(6, 8))).astype(np.float32)  # plausible slopes
    t = FakeAffine(0.5, 0.0, 10.0, 0.0, -0.5, 40.0)
    with lt.HeightMap.from_rasterio(FakeDataset(z, t, crs=FakeCRS())) as hm:
        assert hm.grid == lt.Grid(8, 6, 0.5, 10.25, 39.75)
        assert hm.crs == "EPSG:32605"
        assert np.array_equal(hm.heights, z)
    z2 = z.copy()
    z2[4, 5] = -9999.0
    with pytest.raises(lt.TravNonFiniteError, match="nodata.*row 4, col 5"):
        lt.HeightMap.from_rasterio(FakeDataset(z2, t, nodata=-9999.0))
    z3 = z.copy()
    z3[1, 2] = np.nan
    with pytest.raises(lt.TravNonFiniteError, match="row 1, col 2"):
        lt.HeightMap.from_rasterio(FakeDataset(z3, t, nodata=float("nan")))
    with pytest.raises(lt.TravInvalidError, match="band 2 does not exist"):
        lt.HeightMap.from_rasterio(FakeDataset(z, t), band=2)
    with pytest.raises(lt.TravInvalidError, match="fake.tif: rotated"):
        lt.HeightMap.from_rasterio(FakeDataset(z, FakeAffine(0.5, 0.1, 10.0, 0.0, -0.5, 40.0)))


def test_from_rasterio_real(tmp_path, rng):
    rasterio = pytest.importorskip("rasterio")
    from affine import Affine
    z = (100.0 + 0.05 * rng.normal(size=(30, 40))).astype(np.float32)  # plausible ground
    a = Affine(0.25, 0.0, 431200.0, 0.0, -0.25, 2145600.0)
    p = str(tmp_path / "dem.tif")
    with rasterio.open(p, "w", driver="GTiff", width=40, height=30, count=1, dtype="float32",
                       transform=a, crs="EPSG:32605") as ds:
        ds.write(z, 1)
    with rasterio.open(p) as ds:
        hm = lt.HeightMap.from_rasterio(ds)
    assert hm.grid == lt.Grid(40, 30, 0.25, 431200.125, 2145599.875)
    assert hm.crs == "EPSG:32605"
    assert np.array_equal(hm.heights, z)
    x, y = a.c + a.a * 7.5, a.f + a.e * 11.5             # centre of pixel row 11, col 7
    assert hm.height(x, y) == pytest.approx(float(z[11, 7]), abs=1e-6)
    with lt.HeightMap.from_rasterio(p) as hm2:           # a path opens it
        assert hm2.grid == hm.grid
    with pytest.raises(lt.TravIOError, match="cannot open"):
        lt.HeightMap.from_rasterio(str(tmp_path / "missing.tif"))


def test_sidecar_and_transform_agree(tmp_path, rng):
    import json
    z = rng.normal(size=(5, 7)).astype(np.float32)
    np.save(tmp_path / "t.npy", z)
    (tmp_path / "t.json").write_text(json.dumps({
        "file": "t.npy", "cell_size_m": 0.25,
        "origin": {"x_west_edge": 431200.0, "y_north_edge": 2145600.0}}))
    a = lt.HeightMap.from_sidecar(tmp_path / "t.json")
    b = lt.HeightMap.from_transform(z, (431200.0, 0.25, 0.0, 2145600.0, 0.0, -0.25))
    assert a.grid == b.grid and a.transform == b.transform
    assert os.path.exists(tmp_path / "t.npy")
