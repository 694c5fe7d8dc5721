/* Patch sampling: geometry, orientation, offsets, validity, batch, threads. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <trav.h>

#define PI 3.14159265358979323846

/* z = a x + b y on a 40 x 30 m terrain with 0.1 m cells, SW corner at (0, 0). */
static trav_hmap *plane(double a, double b)
{
    trav_grid g = {401, 301, 0.1, 0.0, 30.0};
    float *z = malloc(sizeof(float) * g.nx * g.ny);
    for (int j = 0; j < g.ny; j++)
        for (int i = 0; i < g.nx; i++)
            z[j * g.nx + i] = (float)(a * (i * 0.1) + b * (30.0 - j * 0.1));
    trav_hmap *hm;
    assert_int_equal(trav_hmap_create(&g, z, &hm, NULL), TRAV_OK);
    free(z);
    return hm;
}

static void test_offsets(void **state)
{
    (void)state;
    double s, t;
    trav_patch_offset(0, 0, &s, &t);
    assert_float_equal(s, 4.921875, 1e-12); /* front */
    assert_float_equal(t, 2.421875, 1e-12); /* left */
    trav_patch_offset(63, 31, &s, &t);
    assert_float_equal(s, -4.921875, 1e-12);
    assert_float_equal(t, -2.421875, 1e-12);
    trav_patch_offset(32, 16, &s, &t);
    assert_float_equal(s, -0.078125, 1e-12);
    assert_float_equal(t, -0.078125, 1e-12);
    assert_float_equal(hypot(4.921875, 2.421875), TRAV_PATCH_HALF_DIAG_M, 1e-4);
}

static void test_plane_exact(void **state)
{
    (void)state;
    const double a = 0.2, b = -0.1;
    trav_hmap *hm = plane(a, b);
    float p[TRAV_PATCH_SIZE];
    for (int k = 0; k < 16; k++) {
        double h = k * PI / 8 + 0.1;
        trav_pose pose = {20.0 + 0.37 * k, 14.0 + 0.11 * k, h};
        assert_int_equal(trav_patch_sample(hm, &pose, p), TRAV_OK);
        for (int r = 0; r < TRAV_PATCH_ROWS; r++)
            for (int c = 0; c < TRAV_PATCH_COLS; c++) {
                double s, t;
                trav_patch_offset(r, c, &s, &t);
                double dx = s * cos(h) - t * sin(h), dy = s * sin(h) + t * cos(h);
                assert_float_equal(p[r * TRAV_PATCH_COLS + c], a * dx + b * dy, 2e-5);
            }
    }
    trav_hmap_destroy(hm);
}

static void test_orientation(void **state)
{
    (void)state;
    /* Terrain rising to the east: heading east -> the front row (r = 0) is
     * highest; heading north -> the right column (c = 31, east) is highest. */
    trav_hmap *hm = plane(0.1, 0.0);
    float p[TRAV_PATCH_SIZE];
    trav_pose east = {20.0, 15.0, 0.0};
    assert_int_equal(trav_patch_sample(hm, &east, p), TRAV_OK);
    assert_float_equal(p[0], 0.4921875, 1e-5);
    assert_float_equal(p[63 * 32], -0.4921875, 1e-5);
    assert_float_equal(p[0], p[31], 1e-6);
    trav_pose north = {20.0, 15.0, PI / 2};
    assert_int_equal(trav_patch_sample(hm, &north, p), TRAV_OK);
    assert_float_equal(p[31], 0.2421875, 1e-5);  /* right = east */
    assert_float_equal(p[0], -0.2421875, 1e-5);  /* left = west */
    trav_hmap_destroy(hm);
}

static void test_midpoint_offset(void **state)
{
    (void)state;
    /* Constant terrain at 123 m: every value is 0 after the offset. */
    trav_grid g = {201, 201, 0.1, 1000.0, 5000.0};
    float *z = malloc(sizeof(float) * 201 * 201);
    for (int k = 0; k < 201 * 201; k++) z[k] = 123.0f;
    trav_hmap *hm;
    assert_int_equal(trav_hmap_create(&g, z, &hm, NULL), TRAV_OK);
    free(z);
    float p[TRAV_PATCH_SIZE];
    trav_pose pose = {1010.0, 4990.0, 1.0};
    assert_int_equal(trav_patch_sample(hm, &pose, p), TRAV_OK);
    for (int k = 0; k < TRAV_PATCH_SIZE; k++)
        assert_true(p[k] == 0.0f);
    trav_hmap_destroy(hm);
}

static void test_validity(void **state)
{
    (void)state;
    trav_hmap *hm = plane(0.0, 0.0);
    float p[TRAV_PATCH_SIZE];
    /* Heading east at 4.93 m from the west edge: the rear row is outside. */
    trav_pose pose = {4.90, 15.0, 0.0};
    assert_false(trav_patch_valid(hm, &pose));
    assert_int_equal(trav_patch_sample(hm, &pose, p), TRAV_E_RANGE);
    assert_true(isnan(p[0]) && isnan(p[TRAV_PATCH_SIZE - 1]));
    pose.x_m = 4.921875; /* exactly on the edge: valid */
    assert_true(trav_patch_valid(hm, &pose));
    /* At the half diagonal from a corner every heading is valid. */
    for (int k = 0; k < 36; k++) {
        trav_pose q = {TRAV_PATCH_HALF_DIAG_M, TRAV_PATCH_HALF_DIAG_M, k * PI / 18};
        assert_true(trav_patch_valid(hm, &q));
    }
    trav_pose nanpose = {20.0, NAN, 0.0};
    assert_int_equal(trav_patch_sample(hm, &nanpose, p), TRAV_E_NONFINITE);
    assert_false(trav_patch_valid(hm, &nanpose));
    trav_hmap_destroy(hm);
}

static void test_batch(void **state)
{
    (void)state;
    trav_hmap *hm = plane(0.05, 0.03);
    /* perturb so the terrain is not a plane */
    float *z = trav_hmap_data_mut(hm);
    for (int k = 0; k < 401 * 301; k++) z[k] += 0.2f * (float)sin(k * 0.37);
    const size_t n = 257;
    trav_pose *poses = malloc(n * sizeof *poses);
    for (size_t k = 0; k < n; k++)
        poses[k] = (trav_pose){3.0 + fmod(k * 1.731, 34.0), 3.0 + fmod(k * 0.917, 24.0), k * 0.1};
    float *a = malloc(n * TRAV_PATCH_SIZE * sizeof(float));
    float *b = malloc(n * TRAV_PATCH_SIZE * sizeof(float));
    uint8_t *va = malloc(n), *vb = malloc(n);
    size_t bad1 = 0, bad2 = 0;
    assert_int_equal(trav_patch_sample_batch(hm, poses, n, a, va, &bad1, 1, NULL), TRAV_OK);
    assert_int_equal(trav_patch_sample_batch(hm, poses, n, b, vb, &bad2, 2, NULL), TRAV_OK);
    assert_true(bad1 > 0 && bad1 < n);
    assert_int_equal(bad1, bad2);
    assert_memory_equal(va, vb, n);
    assert_memory_equal(a, b, n * TRAV_PATCH_SIZE * sizeof(float)); /* NaN bits too */
    float one[TRAV_PATCH_SIZE];
    for (size_t k = 0; k < n; k++) {
        trav_status st = trav_patch_sample(hm, &poses[k], one);
        assert_int_equal(st == TRAV_OK, va[k]);
        if (va[k])
            assert_memory_equal(one, a + k * TRAV_PATCH_SIZE, sizeof one);
    }
    trav_error err;
    assert_int_equal(trav_patch_sample_batch(hm, poses, n, a, NULL, NULL, 0, &err), TRAV_E_RANGE);
    assert_non_null(strstr(err.msg, "leave the terrain"));
    assert_int_equal(trav_patch_sample_batch(hm, poses, 0, NULL, NULL, NULL, 0, &err), TRAV_OK);
    assert_int_equal(trav_patch_sample_batch(NULL, poses, n, a, NULL, NULL, 0, &err), TRAV_E_INVALID);
    assert_int_equal(trav_patch_sample_batch(hm, poses, n, a, va, NULL, -1, &err), TRAV_E_INVALID);
    assert_int_equal(trav_patch_sample_batch(hm, poses, n, a, va, NULL, 100000, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "n_threads"));
    free(poses); free(a); free(b); free(va); free(vb);
    trav_hmap_destroy(hm);
}

static void test_mirror_symmetry(void **state)
{
    (void)state;
    /* A terrain symmetric about y = 15 sampled heading east at y = 15 gives a
     * patch whose rows are palindromes (left/right mirror). */
    trav_grid g = {401, 301, 0.1, 0.0, 30.0};
    float *z = malloc(sizeof(float) * g.nx * g.ny);
    for (int j = 0; j < g.ny; j++)
        for (int i = 0; i < g.nx; i++) {
            double y = 30.0 - j * 0.1 - 15.0, x = i * 0.1;
            z[j * g.nx + i] = (float)(0.3 * cos(1.3 * y) + 0.1 * sin(0.7 * x) + 0.05 * y * y);
        }
    trav_hmap *hm;
    assert_int_equal(trav_hmap_create(&g, z, &hm, NULL), TRAV_OK);
    free(z);
    float p[TRAV_PATCH_SIZE];
    trav_pose pose = {20.0, 15.0, 0.0};
    assert_int_equal(trav_patch_sample(hm, &pose, p), TRAV_OK);
    for (int r = 0; r < TRAV_PATCH_ROWS; r++)
        for (int c = 0; c < TRAV_PATCH_COLS; c++)
            assert_float_equal(p[r * 32 + c], p[r * 32 + 31 - c], 2e-3);
    trav_hmap_destroy(hm);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_offsets),
        cmocka_unit_test(test_plane_exact),
        cmocka_unit_test(test_orientation),
        cmocka_unit_test(test_midpoint_offset),
        cmocka_unit_test(test_validity),
        cmocka_unit_test(test_batch),
        cmocka_unit_test(test_mirror_symmetry),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
