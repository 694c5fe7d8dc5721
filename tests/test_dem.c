/* The DEM checks of the core library (trav/dem.h): units, the metadata rules,
 * scale factors, heights and the slope plausibility check. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <trav.h>

static void test_units(void **state)
{
    (void)state;
    static const struct { const char *s; int kind; double m; } t[] = {
        {NULL, TRAV_DEM_UNIT_NONE, 1}, {"", TRAV_DEM_UNIT_NONE, 1}, {"  ", TRAV_DEM_UNIT_NONE, 1},
        {"m", TRAV_DEM_UNIT_METRE, 1}, {"metre", TRAV_DEM_UNIT_METRE, 1},
        {"Meters", TRAV_DEM_UNIT_METRE, 1}, {"m a.s.l.", TRAV_DEM_UNIT_METRE, 1},
        {"metre (EGM2008)", TRAV_DEM_UNIT_METRE, 1},
        {"cm", TRAV_DEM_UNIT_LENGTH, 0.01}, {"Centimetres", TRAV_DEM_UNIT_LENGTH, 0.01},
        {"mm", TRAV_DEM_UNIT_LENGTH, 0.001}, {"dm", TRAV_DEM_UNIT_LENGTH, 0.1},
        {"ft", TRAV_DEM_UNIT_LENGTH, 0.3048}, {"foot", TRAV_DEM_UNIT_LENGTH, 0.3048},
        {"feet", TRAV_DEM_UNIT_LENGTH, 0.3048}, {"FT", TRAV_DEM_UNIT_LENGTH, 0.3048},
        {"foot (international)", TRAV_DEM_UNIT_LENGTH, 0.3048},
        {"us-ft", TRAV_DEM_UNIT_LENGTH, 1200.0 / 3937.0},
        {"ftUS", TRAV_DEM_UNIT_LENGTH, 1200.0 / 3937.0},
        {"US survey foot", TRAV_DEM_UNIT_LENGTH, 1200.0 / 3937.0},
        {"foot (US survey)", TRAV_DEM_UNIT_LENGTH, 1200.0 / 3937.0},
        {"degC", TRAV_DEM_UNIT_UNKNOWN, 1}, {"mft", TRAV_DEM_UNIT_UNKNOWN, 1},
    };
    for (size_t k = 0; k < sizeof t / sizeof t[0]; k++) {
        double m = -1;
        const char *c = NULL;
        int kind = trav_dem_unit_parse(t[k].s, &m, &c);
        if (kind != t[k].kind)
            fail_msg("'%s': kind %d, wanted %d", t[k].s ? t[k].s : "(null)", kind, t[k].kind);
        assert_float_equal(m, t[k].m, 1e-15);
        assert_non_null(c);
    }
}

static trav_dem_meta utm(void)
{
    trav_dem_meta m = trav_dem_meta_default();
    m.name = "dem.tif";
    m.data_type = "Float32";
    m.crs_kind = TRAV_DEM_CRS_PROJECTED;
    m.crs_desc = "WGS 84 / UTM zone 33N (EPSG:32633)";
    m.crs_unit_name = "metre";
    m.crs_unit_m = 1.0;
    m.k_east = m.k_north = 0.9996;
    m.cell_m = 0.25;
    return m;
}

static void test_meta(void **state)
{
    (void)state;
    trav_error err;
    trav_dem_verdict v;
    trav_dem_meta m = utm();
    assert_int_equal(trav_dem_check_meta(&m, &v, &err), TRAV_OK);
    assert_int_equal(v.n_warn, 0);
    assert_int_equal(v.band, 1);
    /* cm: converted with the scale */
    m.unit = "cm";
    m.scale = 2.0;
    m.offset = 100.0;
    assert_int_equal(trav_dem_check_meta(&m, &v, &err), TRAV_OK);
    assert_float_equal(v.scale, 0.02, 1e-15);
    assert_float_equal(v.offset, 1.0, 1e-15);
    assert_int_equal(v.n_warn, 1);
    assert_non_null(strstr(v.warn[0], "holds heights in cm (unit 'cm'): converted to metres"));
    /* a CRS in US feet, geographic, images, 8-bit, several bands */
    m = utm();
    m.crs_unit_name = "US survey foot";
    m.crs_unit_m = 0.30480060960121924;
    assert_int_equal(trav_dem_check_meta(&m, &v, &err), TRAV_E_FORMAT);
    assert_non_null(strstr(err.msg, "measures in US survey foot (0.3048006096 m)"));
    m = utm();
    m.crs_kind = TRAV_DEM_CRS_GEOGRAPHIC;
    m.has_lonlat = 1;
    m.lon_deg = 15.2;
    m.lat_deg = 58.4;
    m.cell_m = 3e-6;
    assert_int_equal(trav_dem_check_meta(&m, &v, &err), TRAV_E_FORMAT);
    assert_non_null(strstr(err.msg, "EPSG:32633 = WGS 84 / UTM zone 33N"));
    m = utm();
    m.n_bands = 3;
    m.image_band = 1;
    m.image_what = "Red";
    assert_int_equal(trav_dem_check_meta(&m, &v, &err), TRAV_E_FORMAT);
    assert_non_null(strstr(err.msg, "is an image, not a DEM: 3 bands"));
    m = utm();
    m.data_type = "uint8";
    assert_int_equal(trav_dem_check_meta(&m, &v, &err), TRAV_E_FORMAT);
    m = utm();
    m.n_bands = 2;
    m.band_hint = "--band N";
    assert_int_equal(trav_dem_check_meta(&m, &v, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "has 2 bands: say which one holds the heights with --band N"));
    m.band = 2;
    assert_int_equal(trav_dem_check_meta(&m, &v, &err), TRAV_OK);
    assert_int_equal(v.band, 2);
    /* integer heights: the quantisation uses the converted step */
    m = utm();
    m.data_type = "Int16";
    m.unit = "mm";
    assert_int_equal(trav_dem_check_meta(&m, &v, &err), TRAV_OK);
    assert_float_equal(v.step_m, 0.001, 1e-15);
    assert_int_equal(v.n_warn, 1); /* the conversion, no quantisation */
    /* no CRS, a coarse cell */
    m = utm();
    m.crs_kind = TRAV_DEM_CRS_NONE;
    m.cell_m = 2.0;
    assert_int_equal(trav_dem_check_meta(&m, &v, &err), TRAV_OK);
    assert_int_equal(v.n_warn, 2);
}

static void test_scale_factor(void **state)
{
    (void)state;
    trav_error err;
    trav_dem_verdict v;
    /* Web Mercator (sphere of radius a) at 60 N: points 10 m east and north */
    const double R = 6378137.0, D = 180.0 / 3.14159265358979323846;
    double lat0 = 60.0, y0 = R * log(tan(3.14159265358979323846 / 4 + lat0 / D / 2));
    double lat_n = (2 * atan(exp((y0 + 10) / R)) - 3.14159265358979323846 / 2) * D;
    double ke, kn;
    assert_int_equal(trav_dem_scale_factors(15.0, lat0, 15.0 + 10 / R * D, lat0, 15.0, lat_n,
                                            10.0, &ke, &kn, &err),
                     TRAV_OK);
    assert_float_equal(ke, 1.99497, 2e-4);
    assert_float_equal(kn, 1.99833, 2e-4);
    trav_dem_meta m = utm();
    m.crs_desc = "WGS 84 / Pseudo-Mercator (EPSG:3857)";
    m.has_lonlat = 1;
    m.lon_deg = 15;
    m.lat_deg = 60;
    m.k_east = ke;
    m.k_north = kn;
    assert_int_equal(trav_dem_check_meta(&m, &v, &err), TRAV_E_FORMAT);
    assert_non_null(strstr(err.msg, "does not keep ground distances"));
    assert_non_null(strstr(err.msg, "gdalwarp -t_srs EPSG:32633"));
    m.k_east = m.k_north = 1.01; /* 1 %: warned */
    assert_int_equal(trav_dem_check_meta(&m, &v, &err), TRAV_OK);
    assert_int_equal(v.n_warn, 1);
    assert_non_null(strstr(v.warn[0], "distorts ground distances at the terrain by 1.00 %"));
    m.k_east = m.k_north = 1.004; /* inside 0.5 %: nothing */
    assert_int_equal(trav_dem_check_meta(&m, &v, &err), TRAV_OK);
    assert_int_equal(v.n_warn, 0);
    int epsg;
    assert_int_equal(trav_dem_utm_zone(-155.84, 19.73, &epsg), 5);
    assert_int_equal(epsg, 32605);
    assert_int_equal(trav_dem_utm_zone(15.2, -33.0, &epsg), 33);
    assert_int_equal(epsg, 32733);
}

static void test_heights(void **state)
{
    (void)state;
    trav_error err;
    enum { NX = 20, NY = 10 };
    float z[NX * NY];
    uint8_t holes[NX * NY];
    trav_dem_heights h = trav_dem_heights_default();
    h.name = "dem.tif";
    h.full = (trav_grid){NX, NY, 0.5, 1000.0, 2000.0};
    h.scale = 0.01; /* cm */
    h.has_nodata = 1;
    h.nodata = -9999;
    for (int k = 0; k < NX * NY; k++)
        z[k] = 10000.0f + (float)(k % NX);
    size_t nh = 7;
    assert_int_equal(trav_dem_heights_prepare(&h, z, NX, NY, NULL, &nh, &err), TRAV_OK);
    assert_int_equal(nh, 0);
    assert_float_equal(z[3], 100.03, 1e-4);
    /* a hole: refused naming it, or masked and filled */
    for (int k = 0; k < NX * NY; k++)
        z[k] = 10000.0f;
    z[2 * NX + 5] = -9999.0f;
    assert_int_equal(trav_dem_heights_prepare(&h, z, NX, NY, NULL, &nh, &err), TRAV_E_NONFINITE);
    assert_non_null(strstr(err.msg, "1 nodata/NaN cell (first at row 2, col 5, x 1002.500, y 1999.000"));
    z[2 * NX + 5] = -9999.0f;
    h.mask_holes = 1;
    assert_int_equal(trav_dem_heights_prepare(&h, z, NX, NY, holes, &nh, &err), TRAV_OK);
    assert_int_equal(nh, 1);
    assert_int_equal(holes[2 * NX + 5], 1);
    assert_float_equal(z[2 * NX + 5], 100.0, 1e-4);
    /* -9999 without a tag; a spike */
    h = trav_dem_heights_default();
    h.full = (trav_grid){NX, NY, 0.5, 0, 0};
    h.i0 = 100;
    for (int k = 0; k < NX * NY; k++)
        z[k] = 50.0f;
    z[3] = -9999.0f;
    assert_int_equal(trav_dem_heights_prepare(&h, z, NX, NY, NULL, NULL, &err), TRAV_E_RANGE);
    assert_non_null(strstr(err.msg, "row 0, col 103"));
    assert_non_null(strstr(err.msg, "tag it as nodata"));
    z[3] = 250.0f;
    assert_int_equal(trav_dem_heights_prepare(&h, z, NX, NY, NULL, NULL, &err), TRAV_E_RANGE);
    assert_non_null(strstr(err.msg, "jumps by 200.00 m"));
}

/* heights z(i, j) = a * sin(0.7 i) + a * cos(0.5 j), 0.25 m cells */
static float *wavy(int n, double a)
{
    float *z = malloc(sizeof(float) * (size_t)n * (size_t)n);
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++)
            z[j * n + i] = (float)(300.0 + a * sin(0.7 * i) + a * cos(0.5 * j));
    return z;
}

static void test_slopes(void **state)
{
    (void)state;
    trav_error err;
    const int n = 101;
    float *z = wavy(n, 0.1);
    trav_dem_slope s, s2;
    trav_dem_slope_init(&s);
    assert_int_equal(trav_dem_slope_add(&s, z, NULL, n, n, 0.25, &err), TRAV_OK);
    assert_int_equal(s.n, (uint64_t)(n - 1) * (n - 1));
    /* streamed in strips of rows (the last row repeated) == at once */
    trav_dem_slope_init(&s2);
    for (int j = 0; j < n - 1; j += 7) {
        int r = j + 8 <= n ? 8 : n - j;
        assert_int_equal(trav_dem_slope_add(&s2, z + (size_t)j * n, NULL, n, r, 0.25, &err), TRAV_OK);
    }
    assert_int_equal(s2.n, s.n);
    assert_memory_equal(s.hist, s2.hist, sizeof s.hist);
    trav_dem_slope_summary m;
    trav_dem_slope_get_summary(&s, &m);
    assert_true(m.median_deg > 5 && m.median_deg < 20);
    char warn[TRAV_DEM_WARN_MAX];
    assert_int_equal(trav_dem_slope_judge(&s, "dem.tif", warn, sizeof warn, &err), TRAV_OK);
    assert_string_equal(warn, "");
    /* the same in cm: refused; a steeper one in ft: warned */
    for (int k = 0; k < n * n; k++)
        z[k] = (z[k] - 300.0f) * 100.0f;
    trav_dem_slope_init(&s);
    trav_dem_slope_add(&s, z, NULL, n, n, 0.25, &err);
    assert_int_equal(trav_dem_slope_judge(&s, "dem.tif", warn, sizeof warn, &err), TRAV_E_RANGE);
    assert_non_null(strstr(err.msg, "heights in cm or ft?"));
    free(z);
    z = wavy(n, 0.35);
    for (int k = 0; k < n * n; k++)
        z[k] = z[k] / 0.3048f;
    trav_dem_slope_init(&s);
    trav_dem_slope_add(&s, z, NULL, n, n, 0.25, &err);
    trav_dem_slope_get_summary(&s, &m);
    assert_true(m.median_deg > TRAV_DEM_SLOPE_WARN_DEG && m.median_deg < TRAV_DEM_SLOPE_REFUSE_DEG);
    assert_int_equal(trav_dem_slope_judge(&s, "dem.tif", warn, sizeof warn, &err), TRAV_OK);
    assert_non_null(strstr(warn, "heights in ft?"));
    /* holes leave their cells out */
    uint8_t *holes = calloc((size_t)n * n, 1);
    holes[0] = 1;
    trav_dem_slope_init(&s2);
    trav_dem_slope_add(&s2, z, holes, n, n, 0.25, &err);
    assert_int_equal(s2.n, s.n - 1);
    assert_int_equal(trav_dem_slope_add(&s2, z, NULL, n, n, 0.0, &err), TRAV_E_INVALID);
    free(holes);
    free(z);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_units),
        cmocka_unit_test(test_meta),
        cmocka_unit_test(test_scale_factor),
        cmocka_unit_test(test_heights),
        cmocka_unit_test(test_slopes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
