/* The tools' GDAL raster I/O (tools/raster*.c): maps written whole
 * (raster_write) and window by window (raster_dst_*) read back the same,
 * values, nodata, descriptions and georeference, down to a single row or a
 * single column of points. */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L /* mkdtemp */
#endif
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../tools/raster.h"

static char dir[] = "/tmp/test_raster.XXXXXX";

static int setup(void **state)
{
    (void)state;
    return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    return rmdir(dir);
}

/* nb bands of g: distinct values, a NaN (nodata) in band 1 */
static float *make_values(const trav_grid *g, int nb)
{
    size_t n = (size_t)g->nx * (size_t)g->ny;
    float *v = malloc(n * (size_t)nb * sizeof *v);
    assert_non_null(v);
    for (size_t k = 0; k < n * (size_t)nb; k++)
        v[k] = 0.25f * (float)k - 1.5f;
    v[n > 1 ? 1 : 0] = NAN;
    return v;
}

/* path holds g's nb bands of want, described desc[] */
static void read_back(const char *path, const trav_grid *g, int nb, const float *want,
                      const char *const *desc)
{
    trav_error err;
    raster_src *s = NULL;
    raster_georef geo;
    if (raster_src_open(path, &s, &geo, &err) != TRAV_OK)
        fail_msg("raster_src_open: %s", err.msg);
    assert_int_equal(geo.grid.nx, g->nx);
    assert_int_equal(geo.grid.ny, g->ny);
    assert_true(geo.grid.cell_m == g->cell_m);
    assert_true(geo.grid.x0_m == g->x0_m);
    assert_true(geo.grid.y0_m == g->y0_m);
    assert_int_equal(raster_src_nbands(s), nb);
    size_t n = (size_t)g->nx * (size_t)g->ny;
    float *got = malloc(n * sizeof *got);
    assert_non_null(got);
    for (int b = 0; b < nb; b++) {
        assert_string_equal(raster_src_band_desc(s, b + 1), desc[b]);
        assert_int_equal(raster_src_read(s, b + 1, 0, 0, g->nx, g->ny, got, &err), TRAV_OK);
        for (size_t k = 0; k < n; k++) {
            const float w = want[(size_t)b * n + k];
            if (isnan(w))
                assert_true(isnan(got[k]));
            else
                assert_true(got[k] == w);
        }
    }
    free(got);
    raster_src_close(s);
}

/* The same map written both ways reads back the same. */
static void roundtrip(int64_t nx, int64_t ny)
{
    const trav_grid g = {nx, ny, 0.5, 500000.25, 6400001.75};
    raster_georef geo;
    raster_georef_local(&geo, &g);
    const char *desc[] = {"L h=0deg v=1.30", "E h=0deg v=1.30"};
    float *v = make_values(&g, 2);
    char whole[256], windows[256];
    snprintf(whole, sizeof whole, "%s/whole_%lldx%lld.tif", dir, (long long)nx, (long long)ny);
    snprintf(windows, sizeof windows, "%s/win_%lldx%lld.tif", dir, (long long)nx, (long long)ny);
    trav_error err;
    int st = raster_write(whole, &geo, 2, v, desc, 1, NAN, &err);
    if (st != TRAV_OK)
        fail_msg("raster_write %lld x %lld: %s", (long long)nx, (long long)ny, err.msg);
    read_back(whole, &g, 2, v, desc);

    /* window by window: one row (or column) at a time */
    raster_dst *d = NULL;
    assert_int_equal(raster_dst_create(windows, &geo, 2, desc, 1, NAN, NULL, &d, &err), TRAV_OK);
    const size_t n = (size_t)nx * (size_t)ny;
    float *buf = malloc((size_t)nx * sizeof *buf);
    assert_non_null(buf);
    for (int b = 0; b < 2; b++)
        for (int64_t j = 0; j < ny; j++) {
            memcpy(buf, v + (size_t)b * n + (size_t)j * (size_t)nx, (size_t)nx * sizeof *buf);
            assert_int_equal(raster_dst_write(d, b + 1, 0, j, nx, 1, buf, &err), TRAV_OK);
        }
    assert_int_equal(raster_dst_finish(d, &err), TRAV_OK);
    read_back(windows, &g, 2, v, desc);
    free(buf);
    free(v);
    assert_int_equal(unlink(whole), 0);
    assert_int_equal(unlink(windows), 0);
}

static void test_single_row(void **state)
{
    (void)state;
    roundtrip(7, 1);
}

static void test_single_column(void **state)
{
    (void)state;
    roundtrip(1, 7);
}

static void test_single_point(void **state)
{
    (void)state;
    roundtrip(1, 1);
}

static void test_grid(void **state)
{
    (void)state;
    roundtrip(5, 3);
}

/* Both write paths refuse the same bad grids. */
static void test_bad_grid(void **state)
{
    (void)state;
    const trav_grid bad[] = {{0, 3, 0.5, 0, 0}, {3, 0, 0.5, 0, 0}, {3, 3, 0, 0, 0},
                             {3, 3, NAN, 0, 0}, {3, 3, 0.5, INFINITY, 0}};
    float v[9] = {0};
    char path[256];
    snprintf(path, sizeof path, "%s/bad.tif", dir);
    for (size_t k = 0; k < sizeof bad / sizeof *bad; k++) {
        raster_georef geo;
        raster_georef_local(&geo, &bad[k]);
        trav_error e1, e2;
        raster_dst *d = NULL;
        assert_int_equal(raster_write(path, &geo, 1, v, NULL, 0, 0.0f, &e1), TRAV_E_INVALID);
        assert_int_equal(raster_dst_create(path, &geo, 1, NULL, 0, 0.0f, NULL, &d, &e2),
                         TRAV_E_INVALID);
        assert_null(d);
        assert_string_equal(e1.msg, e2.msg);
        assert_int_equal(access(path, F_OK), -1);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_single_row),
        cmocka_unit_test(test_single_column),
        cmocka_unit_test(test_single_point),
        cmocka_unit_test(test_grid),
        cmocka_unit_test(test_bad_grid),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
