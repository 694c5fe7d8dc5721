"""The DEM checks from Python (libtrav.dem, HeightMap.from_rasterio): the same
C functions as the command line (lib/dem.c), so the same refusals, warnings
and messages (issues 23.1, 23.2, 24.2; docs/inputs.md)."""
import math
import warnings

import numpy as np
import pytest

import libtrav as lt
from libtrav import dem


class Affine:
    def __init__(self, a, b, c, d, e, f):
        self.a, self.b, self.c, self.d, self.e, self.f = a, b, c, d, e, f


class CI:
    def __init__(self, name):
        self.name = name


class CRS:
    """What check_dataset reads of a rasterio CRS."""

    def __init__(self, s, geographic=False, projected=True, unit=("metre", 1.0), name=None):
        self.s, self.is_geographic, self.is_projected = s, geographic, projected
        self.linear_units_factor = unit
        self.name = name

    def to_string(self):
        return self.s


class DS:
    """A rasterio dataset look-alike."""

    def __init__(self, bands, transform, crs=None, units=None, nodata=None, scales=None,
                 offsets=None, interp=None, descs=None, name="dem.tif"):
        self.bands = [np.asarray(b) for b in bands]
        self.count = len(self.bands)
        self.height, self.width = self.bands[0].shape
        self.dtypes = tuple(b.dtype.name for b in self.bands)
        self.units = tuple(units or [""] * self.count)
        self.nodatavals = (nodata,) * self.count
        self.scales = tuple(scales or [1.0] * self.count)
        self.offsets = tuple(offsets or [0.0] * self.count)
        self.colorinterp = tuple(CI(n) for n in (interp or ["gray"] * self.count))
        self.descriptions = tuple(descs or [None] * self.count)
        self.transform, self.crs, self.name = transform, crs, name

    def read(self, band):
        return self.bands[band - 1]


UTM = CRS("EPSG:32633", name="WGS 84 / UTM zone 33N")
T = Affine(0.25, 0.0, 500000.0, 0.0, -0.25, 6400000.0)


def terrain(n=80):
    """A rough but plausible 20 m patch (median slope ~ 20 deg) at 0.25 m."""
    j, i = np.mgrid[0:n, 0:n]
    return (300.0 + 0.3 * np.sin(0.7 * i) + 0.3 * np.cos(0.5 * j) + 0.02 * i).astype(np.float32)


def quiet(fn, *a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return fn(*a, **k)


def test_a_good_dem_passes_without_a_word():
    z = terrain()
    hm = quiet(lt.HeightMap.from_rasterio, DS([z], T, crs=UTM))
    assert np.array_equal(hm.heights, z)
    assert hm.crs == "EPSG:32633"


def test_undeclared_9999_refused():
    z = terrain()
    z[30, 40] = -9999.0
    with pytest.raises(lt.TravRangeError, match=r"height -9999 m at row 30, col 40 .*plausible "
                       r"range \[-500, 9000\] m; if -9999 marks missing data, tag it as nodata"):
        lt.HeightMap.from_rasterio(DS([z], T, crs=UTM))


def test_declared_nodata_refused_naming_the_first():
    z = terrain()
    z[4, 5] = -9999.0
    with pytest.raises(lt.TravNonFiniteError, match=r"1 nodata/NaN cell \(first at row 4, col 5, "
                       r"x 500001.375, y 6399998.875: nodata\)"):
        lt.HeightMap.from_rasterio(DS([z], T, crs=UTM, nodata=-9999.0))


def test_rgb_orthophoto_refused():
    rgb = [np.full((40, 40), v, np.uint8) for v in (10, 120, 200)]
    with pytest.raises(lt.TravFormatError, match=r"is an image, not a DEM: 3 bands of uint8, "
                       r"band 1 is Red.*orthophoto"):
        lt.HeightMap.from_rasterio(DS(rgb, T, crs=UTM, interp=["red", "green", "blue"]))
    with pytest.raises(lt.TravFormatError, match="8-bit"):
        lt.HeightMap.from_rasterio(DS([rgb[0]], T, crs=UTM))


@pytest.mark.parametrize("unit,factor", [("ft", 0.3048), ("feet", 0.3048), ("cm", 0.01),
                                         ("mm", 0.001), ("dm", 0.1),
                                         ("ftUS", 1200 / 3937), ("US survey foot", 1200 / 3937)])
def test_band_units_converted(unit, factor):
    z = terrain()
    stored = (z / np.float32(factor)).astype(np.float32)
    with pytest.warns(dem.DemWarning, match=r"band 1 holds heights in .*converted to metres"):
        hm = lt.HeightMap.from_rasterio(DS([stored], T, crs=UTM, units=[unit]))
    assert np.allclose(hm.heights, z, atol=2e-4)


def test_metre_spellings_need_no_word():
    for u in ("m", "metre", "Meters", "m a.s.l.", "metre (EGM2008)"):
        quiet(lt.HeightMap.from_rasterio, DS([terrain()], T, crs=UTM, units=[u]))


def test_unit_parse_table():
    assert dem.unit_parse("")[0] == dem.UNIT_NONE
    assert dem.unit_parse("metre") == (dem.UNIT_METRE, 1.0, "m")
    assert dem.unit_parse("US survey foot")[1] == pytest.approx(0.3048006096)
    assert dem.unit_parse("us-ft")[2] == "US survey ft"
    assert dem.unit_parse("foot (international)")[1] == 0.3048
    assert dem.unit_parse("Centimeters")[1] == 0.01
    assert dem.unit_parse("degC")[0] == dem.UNIT_UNKNOWN


def test_us_feet_crs_refused():
    crs = CRS("EPSG:2927", unit=("US survey foot", 0.30480060960121924),
              name="NAD83(HARN) / Washington South (ftUS)")
    with pytest.raises(lt.TravFormatError, match=r"measures in US survey foot \(0.3048006096 m\): "
                       "trav needs metres"):
        lt.HeightMap.from_rasterio(DS([terrain()], T, crs=crs))


def test_geographic_refused_before_the_cell_size():
    t = Affine(2.99e-06, 0.0, 15.2, 0.0, -2.99e-06, 58.4)
    crs = CRS("EPSG:4326", geographic=True, projected=False, name="WGS 84")
    with pytest.raises(lt.TravFormatError, match=r"is geographic.*gdalwarp -t_srs EPSG:32633 .*"
                       r"UTM zone 33N"):
        lt.HeightMap.from_rasterio(DS([terrain()], t, crs=crs))


def test_int16_and_scale():
    z = np.round(terrain()).astype(np.int16)
    with pytest.warns(dem.DemWarning, match="quantised in steps of 1 m"):
        lt.HeightMap.from_rasterio(DS([z], T, crs=UTM))
    zc = np.round(terrain() * 100 - 29000).astype(np.int16)  # cm above 290 m, scale 0.01
    hm = quiet(lt.HeightMap.from_rasterio, DS([zc], T, crs=UTM, scales=[0.01], offsets=[290.0]))
    assert np.allclose(hm.heights, terrain(), atol=0.006)


def test_centimetres_without_a_unit_refused_by_the_slopes():
    z = (terrain() - 290.0) * 100  # a low-lying DEM in cm: heights in the plausible range
    s = dem.slope_summary(z, 0.25)
    assert s["median_deg"] > 80
    with pytest.raises(lt.TravRangeError, match=r"half of the DEM's cells are steeper than "
                       r"8\d.\d deg.*heights in cm or ft\?"):
        lt.HeightMap.from_rasterio(DS([z.astype(np.float32)], T, crs=UTM))


def test_feet_without_a_unit_warned_by_the_slopes():
    j, i = np.mgrid[0:80, 0:80]
    z = 300 + 0.24 * np.sin(0.6 * i) + 0.24 * np.cos(0.6 * j)   # median ~ 30 deg in metres
    m = dem.slope_summary(z, 0.25)["median_deg"]
    assert 25 < m < dem.SLOPE_WARN_DEG
    quiet(lt.HeightMap.from_rasterio, DS([z.astype(np.float32)], T, crs=UTM))
    with pytest.warns(dem.DemWarning, match=r"heights in ft\?"):
        lt.HeightMap.from_rasterio(DS([(z / 0.3048).astype(np.float32)], T, crs=UTM))


def web_mercator_inverse(crs, xs, ys):
    R = 6378137.0
    return ([math.degrees(x / R) for x in xs],
            [math.degrees(2 * math.atan(math.exp(y / R)) - math.pi / 2) for y in ys])


def test_web_mercator_refused_far_from_the_equator(monkeypatch):
    monkeypatch.setattr(dem, "_to_lonlat", web_mercator_inverse)
    R = 6378137.0
    y60 = R * math.log(math.tan(math.pi / 4 + math.radians(60) / 2))
    crs = CRS("EPSG:3857", name="WGS 84 / Pseudo-Mercator")
    t = Affine(0.25, 0.0, 1669792.0, 0.0, -0.25, y60)
    with pytest.raises(lt.TravFormatError, match=r"does not keep ground distances.*scale factor "
                       r"at the DEM's centre \(longitude 15.0\d+, latitude (59.99|60.00)\d+\) is 1.99.*"
                       r"EPSG:32633.*UTM zone 33N.*national grid"):
        lt.HeightMap.from_rasterio(DS([terrain()], t, crs=crs))
    y2 = R * math.log(math.tan(math.pi / 4 + math.radians(2) / 2))
    with pytest.warns(dem.DemWarning, match="distorts ground distances at the terrain by 0.7"):
        lt.HeightMap.from_rasterio(DS([terrain()], Affine(0.25, 0, 1669792.0, 0, -0.25, y2),
                                      crs=crs))


def test_scale_factors_of_web_mercator():
    # x + 10 m and y + 10 m on the sphere of Web Mercator at 60 N
    R = 6378137.0
    lat0 = 60.0
    y0 = R * math.log(math.tan(math.pi / 4 + math.radians(lat0) / 2))
    lon, lat = web_mercator_inverse(None, [0, 10, 0], [y0, y0, y0 + 10])
    from ctypes import byref, c_double
    from libtrav import _lib
    a, b = c_double(), c_double()
    assert _lib.trav_dem_scale_factors(lon[0], lat[0], lon[1], lat[1], lon[2], lat[2], 10.0,
                                       byref(a), byref(b), None) == 0
    assert a.value == pytest.approx(1.9950, abs=2e-4)
    assert b.value == pytest.approx(1.9983, abs=2e-4)


def test_several_bands_need_a_band():
    z = terrain()
    with pytest.raises(lt.TravInvalidError, match=r"has 2 bands \(1 'dtm', 2 'dsm'\): say which "
                       r"one holds the heights with band=N"):
        lt.HeightMap.from_rasterio(DS([z, z + 10], T, crs=UTM, descs=["dtm", "dsm"]))
    hm = quiet(lt.HeightMap.from_rasterio, DS([z, z + 10], T, crs=UTM), band=2)
    assert np.array_equal(hm.heights, z + 10)


def test_no_crs_warned():
    with pytest.warns(dem.DemWarning, match="has no CRS"):
        lt.HeightMap.from_rasterio(DS([terrain()], T))
