/* Heightmap: creation, validation, bilinear lookup, gradient, sample grid. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <trav.h>

static trav_hmap *make_plane(double a, double b, double c, int nx, int ny, double cell)
{
    trav_grid g = {nx, ny, cell, 10.0, 100.0};
    float *z = malloc(sizeof(float) * nx * ny);
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            double x = g.x0_m + i * cell, y = g.y0_m - j * cell;
            z[j * nx + i] = (float)(a * (x - 10.0) + b * (y - 100.0) + c);
        }
    trav_hmap *hm = NULL;
    assert_int_equal(trav_hmap_create(&g, z, &hm, NULL), TRAV_OK);
    free(z);
    return hm;
}

static void test_create_zeros_and_accessors(void **state)
{
    (void)state;
    trav_grid g = {5, 4, 0.5, 1.0, 2.0};
    trav_hmap *hm = NULL;
    assert_int_equal(trav_hmap_create(&g, NULL, &hm, NULL), TRAV_OK);
    const trav_grid *gg = trav_hmap_grid(hm);
    assert_int_equal(gg->nx, 5);
    assert_int_equal(gg->ny, 4);
    for (int k = 0; k < 20; k++)
        assert_true(trav_hmap_data(hm)[k] == 0.0f);
    double xmin, xmax, ymin, ymax;
    trav_hmap_extent(hm, &xmin, &xmax, &ymin, &ymax);
    assert_float_equal(xmin, 1.0, 1e-12);
    assert_float_equal(xmax, 3.0, 1e-12);
    assert_float_equal(ymin, 0.5, 1e-12);
    assert_float_equal(ymax, 2.0, 1e-12);
    assert_true(trav_hmap_contains(hm, 1.0, 0.5));
    assert_true(trav_hmap_contains(hm, 3.0, 2.0));
    assert_false(trav_hmap_contains(hm, 3.01, 1.0));
    assert_false(trav_hmap_contains(hm, NAN, 1.0));
    trav_hmap_destroy(hm);
    trav_hmap_destroy(NULL); /* no-op */
}

static void test_bad_grids(void **state)
{
    (void)state;
    trav_error err;
    trav_hmap *hm = (trav_hmap *)0x1;
    trav_grid g = {1, 10, 0.1, 0, 0};
    assert_int_equal(trav_hmap_create(&g, NULL, &hm, &err), TRAV_E_INVALID);
    assert_null(hm);
    assert_non_null(strstr(err.msg, "at least 2 x 2"));
    g = (trav_grid){10, 10, -0.1, 0, 0};
    assert_int_equal(trav_hmap_create(&g, NULL, &hm, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "cell size"));
    g = (trav_grid){10, 10, 0.0, 0, 0};
    assert_int_equal(trav_hmap_create(&g, NULL, &hm, &err), TRAV_E_INVALID);
    g = (trav_grid){10, 10, NAN, 0, 0};
    assert_int_equal(trav_hmap_create(&g, NULL, &hm, &err), TRAV_E_INVALID);
    g = (trav_grid){10, 10, 0.1, INFINITY, 0};
    assert_int_equal(trav_hmap_create(&g, NULL, &hm, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "origin"));
    g = (trav_grid){(int64_t)1 << 23, 10, 0.1, 0, 0};
    assert_int_equal(trav_hmap_create(&g, NULL, &hm, &err), TRAV_E_INVALID);
    g = (trav_grid){(int64_t)1 << 22, (int64_t)1 << 22, 0.1, 0, 0};
    assert_int_equal(trav_hmap_create(&g, NULL, &hm, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "nodes"));
    assert_int_equal(trav_hmap_create(NULL, NULL, &hm, &err), TRAV_E_INVALID);
    assert_int_equal(trav_hmap_create(&g, NULL, NULL, &err), TRAV_E_INVALID);
}

static void test_nonfinite_heights(void **state)
{
    (void)state;
    float z[12] = {0};
    z[7] = NAN;
    trav_grid g = {4, 3, 1.0, 0, 0};
    trav_error err;
    trav_hmap *hm;
    assert_int_equal(trav_hmap_create(&g, z, &hm, &err), TRAV_E_NONFINITE);
    assert_int_equal(err.status, TRAV_E_NONFINITE);
    assert_string_equal(err.msg, "height at row 1, col 3 is NaN");
    z[7] = 0;
    z[2] = -INFINITY;
    assert_int_equal(trav_hmap_create(&g, z, &hm, &err), TRAV_E_NONFINITE);
    assert_string_equal(err.msg, "height at row 0, col 2 is infinite");
}

static void test_bilinear_reproduces_planes(void **state)
{
    (void)state;
    trav_hmap *hm = make_plane(0.3, -0.7, 5.0, 21, 31, 0.25);
    double pts[][2] = {{10.0, 100.0}, {15.0, 92.5}, {12.34, 97.89}, {11.111, 93.3}, {10.01, 99.99}};
    for (size_t k = 0; k < sizeof pts / sizeof pts[0]; k++) {
        double z, gx, gy;
        assert_int_equal(trav_hmap_height(hm, pts[k][0], pts[k][1], &z), TRAV_OK);
        assert_float_equal(z, 0.3 * (pts[k][0] - 10) - 0.7 * (pts[k][1] - 100) + 5.0, 1e-5);
        assert_int_equal(trav_hmap_gradient(hm, pts[k][0], pts[k][1], &gx, &gy), TRAV_OK);
        assert_float_equal(gx, 0.3, 1e-4);
        assert_float_equal(gy, -0.7, 1e-4);
    }
    double z;
    assert_int_equal(trav_hmap_height(hm, 9.99, 95.0, &z), TRAV_E_RANGE);
    assert_int_equal(trav_hmap_height(hm, 12.0, 100.01, &z), TRAV_E_RANGE);
    assert_int_equal(trav_hmap_height(hm, 12.0, NAN, &z), TRAV_E_RANGE);
    trav_hmap_destroy(hm);
}

static void test_bilinear_hand_values(void **state)
{
    (void)state;
    /* 2 x 2 nodes: NW=1 NE=2 / SW=3 SE=5, cell 2 m, NW node at (0, 2). */
    float z[4] = {1, 2, 3, 5};
    trav_grid g = {2, 2, 2.0, 0.0, 2.0};
    trav_hmap *hm;
    assert_int_equal(trav_hmap_create(&g, z, &hm, NULL), TRAV_OK);
    double h, gx, gy;
    assert_int_equal(trav_hmap_height(hm, 1.0, 1.0, &h), TRAV_OK); /* centre */
    assert_float_equal(h, (1 + 2 + 3 + 5) / 4.0, 1e-12);
    assert_int_equal(trav_hmap_height(hm, 2.0, 0.0, &h), TRAV_OK); /* SE corner */
    assert_float_equal(h, 5.0, 1e-12);
    assert_int_equal(trav_hmap_height(hm, 0.5, 2.0, &h), TRAV_OK); /* north edge, 1/4 */
    assert_float_equal(h, 1.25, 1e-12);
    /* gradient at the centre: dz/dx = mean of (2-1, 5-3)/2 = 0.75,
     * dz/dy (north positive) = -mean of (3-1, 5-2)/2 = -1.25 */
    assert_int_equal(trav_hmap_gradient(hm, 1.0, 1.0, &gx, &gy), TRAV_OK);
    assert_float_equal(gx, 0.75, 1e-12);
    assert_float_equal(gy, -1.25, 1e-12);
    float lo, hi;
    trav_hmap_minmax(hm, &lo, &hi);
    assert_true(lo == 1.0f && hi == 5.0f);
    trav_hmap_destroy(hm);
}

static void test_clone_and_crc(void **state)
{
    (void)state;
    trav_hmap *a = make_plane(0.1, 0.2, 0.0, 11, 9, 0.5), *b = NULL;
    assert_int_equal(trav_hmap_clone(a, &b, NULL), TRAV_OK);
    assert_int_equal(trav_hmap_crc32(a), trav_hmap_crc32(b));
    trav_hmap_data_mut(b)[3] += 1.0f;
    assert_int_not_equal(trav_hmap_crc32(a), trav_hmap_crc32(b));
    trav_hmap_destroy(a);
    trav_hmap_destroy(b);
    /* Known value: CRC-32 of four little-endian 0.0f is crc32(00 x 16) = 0xecbb4b55 */
    float z[4] = {0};
    trav_grid g = {2, 2, 1.0, 0, 0};
    assert_int_equal(trav_hmap_create(&g, z, &a, NULL), TRAV_OK);
    assert_int_equal(trav_hmap_crc32(a), 0xecbb4b55u);
    trav_hmap_destroy(a);
}

static void test_sample_grid(void **state)
{
    (void)state;
    trav_grid g = {1001, 1001, 0.05, 0.0, 50.0};
    trav_hmap *hm;
    assert_int_equal(trav_hmap_create(&g, NULL, &hm, NULL), TRAV_OK);
    trav_grid s;
    assert_int_equal(trav_hmap_sample_grid(hm, 0.5, &s, NULL), TRAV_OK);
    assert_int_equal(s.nx, 100);
    assert_int_equal(s.ny, 100);
    assert_float_equal(s.x0_m, 0.25, 1e-12);
    assert_float_equal(s.y0_m, 49.75, 1e-12);
    assert_int_equal(trav_hmap_sample_grid(hm, 1.0, &s, NULL), TRAV_OK);
    assert_int_equal(s.nx, 50);
    assert_int_equal(trav_hmap_sample_grid(hm, 0.3, &s, NULL), TRAV_OK);
    assert_int_equal(s.nx, 166);
    trav_error err;
    assert_int_equal(trav_hmap_sample_grid(hm, 0.0, &s, &err), TRAV_E_INVALID);
    assert_int_equal(trav_hmap_sample_grid(hm, -1.0, &s, &err), TRAV_E_INVALID);
    assert_int_equal(trav_hmap_sample_grid(hm, 60.0, &s, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "larger than the terrain"));
    trav_hmap_destroy(hm);
}

static void test_status_strings(void **state)
{
    (void)state;
    assert_string_equal(trav_strerror(TRAV_OK), "success");
    assert_string_equal(trav_status_name(TRAV_E_RANGE), "TRAV_E_RANGE");
    assert_string_equal(trav_strerror(-999), "unknown status");
    assert_string_equal(trav_version(), TRAV_VERSION_STRING);
    trav_error e;
    assert_int_equal(trav_error_set(&e, TRAV_E_IO, "file %s", "x.tif"), TRAV_E_IO);
    assert_string_equal(e.msg, "file x.tif");
    trav_error_clear(&e);
    assert_int_equal(e.status, TRAV_OK);
    assert_int_equal(trav_error_set(NULL, TRAV_E_IO, "ignored"), TRAV_E_IO);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_create_zeros_and_accessors),
        cmocka_unit_test(test_bad_grids),
        cmocka_unit_test(test_nonfinite_heights),
        cmocka_unit_test(test_bilinear_reproduces_planes),
        cmocka_unit_test(test_bilinear_hand_values),
        cmocka_unit_test(test_clone_and_crc),
        cmocka_unit_test(test_sample_grid),
        cmocka_unit_test(test_status_strings),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
