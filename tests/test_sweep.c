/* Tests of the sweep: agreement with per-pose sampling + trav_cnn_run, NaN
 * where the patch leaves the terrain, thread/tile invariance, region and
 * parameter errors, progress and cancellation. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#include "trav/cnn.h"
#include "trav/hmap.h"
#include "trav/patch.h"
#include "trav/sweep.h"
#include "sweep_internal.h" /* the lattice fill, tested below */

/* Under AddressSanitizer (make asan: -O2 and instrumented, several times
 * slower on the tile loops) the exhaustive tile comparisons run on a sample:
 * ASan is there for memory errors; the default build checks every tile. */
#if defined(__SANITIZE_ADDRESS__)
#define LIGHT 1
#else
#define LIGHT 0
#endif

typedef struct {
    trav_cnn *cnn;
    trav_hmap *hm;
} fixture;

static int setup(void **state)
{
    fixture *fx = calloc(1, sizeof *fx);
    trav_error err;
    if (trav_cnn_load("tests/data/cnn/golden.trvw", &fx->cnn, &err) != TRAV_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return -1;
    }
    /* 24 x 20 m at 0.2 m, origin off zero, smooth hills and a ramp. */
    trav_grid g = {121, 101, 0.2, 500.0, 2020.0};
    float *z = malloc((size_t)g.nx * g.ny * sizeof(float));
    for (int j = 0; j < g.ny; j++)
        for (int i = 0; i < g.nx; i++)
            z[j * g.nx + i] = (float)(0.8 * sin(0.11 * i + 0.05 * j) + 0.4 * cos(0.07 * j) +
                                      0.01 * i);
    if (trav_hmap_create(&g, z, &fx->hm, &err) != TRAV_OK)
        return -1;
    free(z);
    *state = fx;
    return 0;
}

static int teardown(void **state)
{
    fixture *fx = *state;
    trav_cnn_destroy(fx->cnn);
    trav_hmap_destroy(fx->hm);
    free(fx);
    return 0;
}

static void test_matches_run(void **state)
{
    fixture *fx = *state;
    trav_error err;
    trav_grid pts;
    assert_int_equal(trav_hmap_sample_grid(fx->hm, 1.5, &pts, &err), TRAV_OK);
    double speeds[2] = {0.5, 2.0};
    trav_sweep_params sp = trav_sweep_params_default();
    sp.n_headings = 5;
    sp.speeds_mps = speeds;
    sp.n_speeds = 2;
    sp.clamp = 0;
    size_t n = trav_sweep_out_size(&pts, &sp);
    assert_int_equal(n, (size_t)pts.nx * pts.ny * 3 * 5 * 2);
    float *out = malloc(n * sizeof(float));
    trav_sweep_stats st;
    assert_int_equal(trav_sweep_run(fx->cnn, fx->hm, &pts, &sp, out, n, &st, &err), TRAV_OK);
    assert_int_equal(st.n_points, (size_t)pts.nx * pts.ny);
    assert_true(st.n_invalid > 0 && st.n_invalid < st.n_poses);
    trav_cnn_ws *ws;
    assert_int_equal(trav_cnn_ws_create(fx->cnn, &ws, &err), TRAV_OK);
    float patch[TRAV_PATCH_SIZE];
    size_t plane = (size_t)pts.nx * pts.ny, n_invalid = 0;
    for (size_t s = 0; s < 2; s++)
        for (int h = 0; h < 5; h++)
            for (int64_t j = 0; j < pts.ny; j++)
                for (int64_t i = 0; i < pts.nx; i++) {
                    trav_pose pose = {pts.x0_m + i * pts.cell_m, pts.y0_m - j * pts.cell_m,
                                      2 * M_PI * h / 5};
                    size_t k = (size_t)(j * pts.nx + i);
                    const float *o = out + ((s * 5 + h) * 3) * plane + k;
                    if (trav_patch_sample(fx->hm, &pose, patch) != TRAV_OK) {
                        n_invalid += s == 0;
                        for (int m = 0; m < 3; m++)
                            assert_true(isnan(o[m * plane]));
                        continue;
                    }
                    float v = (float)speeds[s], r[3];
                    assert_int_equal(trav_cnn_run(fx->cnn, ws, patch, &v, 1, r, NULL, &err),
                                     TRAV_OK);
                    for (int m = 0; m < 3; m++)
                        assert_true(o[m * plane] == r[m]); /* bit for bit */
                }
    assert_int_equal(n_invalid, st.n_invalid);
    trav_cnn_ws_destroy(ws);
    free(out);
}

static void test_invariance_and_clamp(void **state)
{
    fixture *fx = *state;
    trav_error err;
    trav_grid pts;
    assert_int_equal(trav_hmap_sample_grid(fx->hm, 0.7, &pts, &err), TRAV_OK);
    trav_sweep_params sp = trav_sweep_params_default();
    size_t n = trav_sweep_out_size(&pts, &sp);
    float *a = malloc(n * sizeof(float)), *b = malloc(n * sizeof(float));
    sp.n_threads = 1;
    assert_int_equal(trav_sweep_run(fx->cnn, fx->hm, &pts, &sp, a, n, NULL, &err), TRAV_OK);
    const size_t tiles[3] = {1, 77, 100000};
    for (int t = LIGHT; t < 3 - LIGHT; t++) { /* ASan: the 2-thread run only */
        sp.n_threads = 1 + t; /* 1, 2, 3 threads */
        sp.tile_points = tiles[t];
        memset(b, 0, n * sizeof(float));
        assert_int_equal(trav_sweep_run(fx->cnn, fx->hm, &pts, &sp, b, n, NULL, &err), TRAV_OK);
        assert_memory_equal(a, b, n * sizeof(float));
    }
    size_t nan = 0;
    for (size_t k = 0; k < n; k++) {
        if (isnan(a[k]))
            nan++;
        else
            assert_true(a[k] >= 0.0f && a[k] <= 1.0f);
    }
    assert_true(nan > 0 && nan < n);
    free(a);
    free(b);
}

static int count_cb(double done, double total, void *ud)
{
    int *c = ud;
    assert_true(done <= total && done > 0);
    c[0]++;
    return c[1] && c[0] >= c[1];
}

static void test_progress_cancel(void **state)
{
    fixture *fx = *state;
    trav_error err;
    trav_grid pts;
    assert_int_equal(trav_hmap_sample_grid(fx->hm, 1.0, &pts, &err), TRAV_OK);
    trav_sweep_params sp = trav_sweep_params_default();
    sp.tile_points = 16;
    size_t n = trav_sweep_out_size(&pts, &sp);
    float *a = malloc(n * sizeof(float));
    int c[2] = {0, 0};
    sp.progress = count_cb;
    sp.progress_ud = c;
    assert_int_equal(trav_sweep_run(fx->cnn, fx->hm, &pts, &sp, a, n, NULL, &err), TRAV_OK);
    assert_true(c[0] >= 1);
    c[0] = 0;
    c[1] = 2; /* cancel at the second call */
    assert_int_equal(trav_sweep_run(fx->cnn, fx->hm, &pts, &sp, a, n, NULL, &err),
                     TRAV_E_CANCELLED);
    assert_non_null(strstr(err.msg, "cancelled"));
    free(a);
}

static void test_errors(void **state)
{
    fixture *fx = *state;
    trav_error err;
    trav_grid pts;
    trav_sweep_params sp = trav_sweep_params_default();
    /* Regions. */
    assert_int_equal(trav_hmap_region(fx->hm, 505, 515, 2005, 2015, 0.5, &pts, &err), TRAV_OK);
    assert_int_equal(pts.nx, 20);
    assert_int_equal(pts.ny, 20);
    assert_true(fabs(pts.x0_m - 505.25) < 1e-12 && fabs(pts.y0_m - 2014.75) < 1e-12);
    assert_int_equal(trav_hmap_region(fx->hm, 0, 10, 0, 10, 0.5, &pts, &err), TRAV_E_RANGE);
    assert_non_null(strstr(err.msg, "not inside the terrain"));
    assert_int_equal(trav_hmap_region(fx->hm, 505, 515, 2005, 2015, 0, &pts, &err),
                     TRAV_E_INVALID);
    assert_int_equal(trav_hmap_region(fx->hm, 505, 505.1, 2005, 2015, 0.5, &pts, &err),
                     TRAV_E_INVALID);
    assert_int_equal(trav_hmap_region(fx->hm, NAN, 515, 2005, 2015, 0.5, &pts, &err),
                     TRAV_E_NONFINITE);
    /* A grid with points off the terrain. */
    trav_grid off = {10, 10, 1.0, 0.0, 0.0};
    float buf[2 * 3 * 8 * 100];
    assert_int_equal(trav_sweep_run(fx->cnn, fx->hm, &off, &sp, buf, 2400, NULL, &err),
                     TRAV_E_RANGE);
    assert_non_null(strstr(err.msg, "outside the terrain"));
    /* Parameters. */
    assert_int_equal(trav_hmap_region(fx->hm, 505, 515, 2005, 2015, 1.0, &pts, &err), TRAV_OK);
    assert_int_equal(trav_sweep_run(fx->cnn, fx->hm, &pts, &sp, buf, 10, NULL, &err),
                     TRAV_E_BUFSIZE);
    sp.n_headings = 0;
    assert_int_equal(trav_sweep_out_size(&pts, &sp), 0);
    assert_int_equal(trav_sweep_run(fx->cnn, fx->hm, &pts, &sp, buf, 2400, NULL, &err),
                     TRAV_E_INVALID);
    sp = trav_sweep_params_default();
    double bad_speed = -1.0;
    sp.speeds_mps = &bad_speed;
    assert_int_equal(trav_sweep_run(fx->cnn, fx->hm, &pts, &sp, buf, 2400, NULL, &err),
                     TRAV_E_INVALID);
    double h = NAN;
    sp = trav_sweep_params_default();
    sp.n_headings = 1;
    sp.headings_rad = &h;
    assert_int_equal(trav_sweep_run(fx->cnn, fx->hm, &pts, &sp, buf, 2400, NULL, &err),
                     TRAV_E_NONFINITE);
    assert_int_equal(trav_sweep_run(NULL, fx->hm, &pts, &sp, buf, 2400, NULL, &err),
                     TRAV_E_INVALID);
    /* Speeds outside the trained range: evaluated and counted. */
    double fast[2] = {1.0, 5.0};
    sp = trav_sweep_params_default();
    sp.speeds_mps = fast;
    sp.n_speeds = 2;
    trav_sweep_stats st;
    assert_int_equal(trav_sweep_run(fx->cnn, fx->hm, &pts, &sp, buf, 4800, &st, &err), TRAV_OK);
    assert_int_equal(st.n_speed_outside, 1);
    /* Defaults: 8 headings k * 45 deg. */
    sp = trav_sweep_params_default();
    assert_int_equal(sp.n_headings, 8);
    assert_true(fabs(trav_sweep_heading(&sp, 2) - M_PI / 2) < 1e-15);
    assert_true(trav_sweep_speed(&sp, 0) == 1.3);
}

/* Rotated-grid sampling where it is exact: headings multiples of 90 deg and
 * a spacing of 4 patch cells (0.625 m).  AUTO takes the grid for the four
 * axis headings and per-patch sampling for the diagonal ones; every output
 * equals the per-patch path (--exact) to 1e-5, with the same NaN mask. */
static void test_grid_exact(void **state)
{
    fixture *fx = *state;
    trav_error err;
    trav_grid pts;
    assert_int_equal(trav_hmap_sample_grid(fx->hm, 0.625, &pts, &err), TRAV_OK);
    double speeds[2] = {0.7, 1.9};
    trav_sweep_params sp = trav_sweep_params_default();
    assert_int_equal(sp.sampling, TRAV_SWEEP_SAMPLING_AUTO);
    sp.speeds_mps = speeds;
    sp.n_speeds = 2;
    sp.clamp = 0;
    size_t n = trav_sweep_out_size(&pts, &sp);
    float *a = malloc(n * sizeof(float)), *b = malloc(n * sizeof(float));
    trav_sweep_stats sa, sb;
    sp.sampling = TRAV_SWEEP_SAMPLING_PATCH;
    assert_int_equal(trav_sweep_run(fx->cnn, fx->hm, &pts, &sp, a, n, &sa, &err), TRAV_OK);
    assert_int_equal(sa.n_grid, 0);
    sp.sampling = TRAV_SWEEP_SAMPLING_AUTO;
    assert_int_equal(trav_sweep_run(fx->cnn, fx->hm, &pts, &sp, b, n, &sb, &err), TRAV_OK);
    assert_int_equal(sa.n_invalid, sb.n_invalid);
    /* the four axis headings went through the grid, none snapped */
    size_t valid_axis = 0;
    for (int h = 0; h < 8; h += 2)
        for (size_t k = 0; k < (size_t)pts.nx * pts.ny; k++)
            valid_axis += !isnan(a[((size_t)h * 3) * pts.nx * pts.ny + k]);
    assert_int_equal(sb.n_grid, valid_axis);
    assert_true(sb.n_grid > 0);
    assert_int_equal(sb.n_snapped, 0);
    double maxd = 0;
    size_t nbits = 0;
    for (size_t k = 0; k < n; k++) {
        assert_int_equal(isnan(a[k]), isnan(b[k]));
        if (isnan(a[k]))
            continue;
        double d = fabs((double)a[k] - (double)b[k]);
        maxd = d > maxd ? d : maxd;
        nbits += a[k] != b[k];
    }
    printf("  grid vs per-patch (0.625 m, 8 headings): max |diff| %.3g, %zu of %zu differ\n",
           maxd, nbits, n);
    assert_true(maxd <= 1e-5);
    /* Thread counts and tile_points do not change the grid path's bits. */
    const size_t tiles[3] = {1, 77, 100000};
    for (int t = LIGHT; t < 3 - LIGHT; t++) { /* ASan: the 2-thread run only */
        sp.n_threads = 1 + t; /* 1, 2, 3 threads */
        sp.tile_points = tiles[t];
        memset(a, 0, n * sizeof(float));
        assert_int_equal(trav_sweep_run(fx->cnn, fx->hm, &pts, &sp, a, n, NULL, &err), TRAV_OK);
        assert_memory_equal(a, b, n * sizeof(float));
    }
    free(a);
    free(b);
}

/* The rotated-grid block at spacing sp, as trav/sweep.h documents it: the
 * largest power of two <= TRAV_SWEEP_GRID_BLOCK with B sp <= 16 m. */
static int block_of(double sp)
{
    int B = TRAV_SWEEP_GRID_BLOCK;
    while (B > 1 && B * sp > 16.0 + 1e-9)
        B /= 2;
    return B;
}

/* Points [B, B + 16) x [B, nx) of a grid (fewer rows where it has fewer). */
static trav_grid sub_grid(const trav_grid *pts, int B)
{
    trav_grid sub = *pts;
    assert_true(pts->nx > B && pts->ny > B);
    sub.x0_m = pts->x0_m + B * pts->cell_m;
    sub.y0_m = pts->y0_m - B * pts->cell_m;
    sub.nx = pts->nx - B;
    sub.ny = pts->ny - B < 16 ? pts->ny - B : 16;
    return sub;
}

/* A sub-grid swept on its own, starting at a multiple of the block,
 * gives the same floats as the full sweep in
 * every sampling mode; SNAP moves points by at most half a cell and stays
 * close to the per-patch maps; the NaN mask never changes. */
static void test_grid_tiles_snap(void **state)
{
    fixture *fx = *state;
    trav_error err;
    const double spacings[2] = {0.625, 0.5};
    for (int si = LIGHT; si < 2; si++) { /* ASan: 0.5 m only (the snapped points) */
        trav_grid pts;
        assert_int_equal(trav_hmap_sample_grid(fx->hm, spacings[si], &pts, &err), TRAV_OK);
        for (int mode = 0; mode < 3; mode++) {
            trav_sweep_params sp = trav_sweep_params_default();
            sp.sampling = mode;
            size_t n = trav_sweep_out_size(&pts, &sp), plane = (size_t)pts.nx * pts.ny;
            float *full = malloc(n * sizeof(float));
            trav_sweep_stats st;
            assert_int_equal(trav_sweep_run(fx->cnn, fx->hm, &pts, &sp, full, n, &st, &err),
                             TRAV_OK);
            if (mode == TRAV_SWEEP_SAMPLING_SNAP) {
                assert_int_equal(st.n_grid, st.n_poses - st.n_invalid);
                assert_true(si == 0 || st.n_snapped > 0);
            }
            /* the sub-grid of points [B, B + 16) x [B, nx), B the block */
            const int B = block_of(pts.cell_m);
            const trav_grid sub = sub_grid(&pts, B);
            size_t ns = trav_sweep_out_size(&sub, &sp), splane = (size_t)sub.nx * sub.ny;
            float *part = malloc(ns * sizeof(float));
            assert_int_equal(trav_sweep_run(fx->cnn, fx->hm, &sub, &sp, part, ns, NULL, &err),
                             TRAV_OK);
            for (size_t b = 0; b < (size_t)8 * 3; b++)
                for (int64_t j = 0; j < sub.ny; j++)
                    for (int64_t i = 0; i < sub.nx; i++) {
                        float u = full[b * plane + (size_t)(j + B) * pts.nx + (size_t)(i + B)];
                        float v = part[b * splane + (size_t)j * sub.nx + (size_t)i];
                        assert_memory_equal(&u, &v, sizeof u);
                    }
            free(part);
            free(full);
        }
    }
    /* SNAP against the per-patch path at 0.5 m (snapped everywhere but the
     * points on the lattice). */
    trav_grid pts;
    assert_int_equal(trav_hmap_sample_grid(fx->hm, 0.5, &pts, &err), TRAV_OK);
    trav_sweep_params sp = trav_sweep_params_default();
    size_t n = trav_sweep_out_size(&pts, &sp);
    float *a = malloc(n * sizeof(float)), *b = malloc(n * sizeof(float));
    sp.sampling = TRAV_SWEEP_SAMPLING_PATCH;
    assert_int_equal(trav_sweep_run(fx->cnn, fx->hm, &pts, &sp, a, n, NULL, &err), TRAV_OK);
    sp.sampling = TRAV_SWEEP_SAMPLING_SNAP;
    assert_int_equal(trav_sweep_run(fx->cnn, fx->hm, &pts, &sp, b, n, NULL, &err), TRAV_OK);
    double maxd = 0, sum = 0;
    size_t cnt = 0;
    for (size_t k = 0; k < n; k++) {
        assert_int_equal(isnan(a[k]), isnan(b[k]));
        if (isnan(a[k]))
            continue;
        double d = fabs((double)a[k] - (double)b[k]);
        maxd = d > maxd ? d : maxd;
        sum += d;
        cnt++;
    }
    printf("  snap vs per-patch (0.5 m, 8 headings, golden model): max |diff| %.3g, mean %.3g\n",
           maxd, sum / (double)cnt);
    assert_true(maxd < 0.2);
    /* A bad sampling mode is refused. */
    sp.sampling = 3;
    trav_error e2;
    assert_int_equal(trav_sweep_run(fx->cnn, fx->hm, &pts, &sp, b, n, NULL, &e2), TRAV_E_INVALID);
    free(a);
    free(b);
}

/* A trav-cnn-2 model shares its convolutions over the rotated grids: the
 * outputs equal the per-patch trunk's on the same poses within 1e-5, in
 * every sampling mode, for any thread count, tile by tile; trav-cnn-1 never
 * uses it. */
static void test_dense(void **state)
{
    fixture *fx = *state;
    trav_error err;
    trav_cnn *dn;
    assert_int_equal(trav_cnn_load("tests/data/cnn/golden_dense.trvw", &dn, &err), TRAV_OK);
    const double spacings[2] = {0.625, 0.5};
    for (int si = 0; si < 2 - LIGHT; si++) { /* ASan: 0.625 m only */
        trav_grid pts;
        assert_int_equal(trav_hmap_sample_grid(fx->hm, spacings[si], &pts, &err), TRAV_OK);
        for (int mode = 0; mode < 3; mode++) {
            if (si == 1 && mode != TRAV_SWEEP_SAMPLING_SNAP)
                continue; /* at 0.5 m only SNAP shares (the others are per patch) */
            trav_sweep_params sp = trav_sweep_params_default();
            double speeds[2] = {0.7, 1.9};
            sp.speeds_mps = speeds;
            sp.n_speeds = 2;
            sp.clamp = 0;
            sp.sampling = mode;
            size_t n = trav_sweep_out_size(&pts, &sp), plane = (size_t)pts.nx * pts.ny;
            float *a = malloc(n * sizeof(float)), *b = malloc(n * sizeof(float));
            trav_sweep_stats sa, sb;
            sp.trunk = TRAV_SWEEP_TRUNK_PATCH;
            assert_int_equal(trav_sweep_run(dn, fx->hm, &pts, &sp, a, n, &sa, &err), TRAV_OK);
            assert_int_equal(sa.n_dense, 0);
            sp.trunk = TRAV_SWEEP_TRUNK_AUTO;
            sp.n_threads = 2;
            assert_int_equal(trav_sweep_run(dn, fx->hm, &pts, &sp, b, n, &sb, &err), TRAV_OK);
            assert_int_equal(sb.n_dense, sb.n_grid);
            assert_int_equal(sb.n_grid, sa.n_grid);
            if (mode == TRAV_SWEEP_SAMPLING_SNAP)
                assert_int_equal(sb.n_dense, sb.n_poses - sb.n_invalid);
            if (mode == TRAV_SWEEP_SAMPLING_PATCH)
                assert_int_equal(sb.n_dense, 0);
            double maxd = 0;
            for (size_t k = 0; k < n; k++) {
                assert_int_equal(isnan(a[k]), isnan(b[k]));
                if (!isnan(a[k]))
                    maxd = fmax(maxd, fabs((double)a[k] - (double)b[k]));
            }
            printf("  dense vs per-patch trunk (%.3f m, sampling %d): %zu dense poses, "
                   "max |diff| %.3g\n", spacings[si], mode, sb.n_dense, maxd);
            assert_true(maxd <= 1e-5);
            /* threads and a tile (a sub-grid at a multiple of the block) */
            sp.n_threads = 3;
            assert_int_equal(trav_sweep_run(dn, fx->hm, &pts, &sp, a, n, NULL, &err), TRAV_OK);
            assert_memory_equal(a, b, n * sizeof(float));
            const int B = block_of(pts.cell_m);
            const trav_grid sub = sub_grid(&pts, B);
            size_t ns = trav_sweep_out_size(&sub, &sp), splane = (size_t)sub.nx * sub.ny;
            float *part = malloc(ns * sizeof(float));
            assert_int_equal(trav_sweep_run(dn, fx->hm, &sub, &sp, part, ns, NULL, &err),
                             TRAV_OK);
            for (size_t q = 0; q < (size_t)2 * 8 * 3; q++)
                for (int64_t j = 0; j < sub.ny; j++)
                    for (int64_t i = 0; i < sub.nx; i++) {
                        float u = b[q * plane + (size_t)(j + B) * pts.nx + (size_t)(i + B)];
                        float v = part[q * splane + (size_t)j * sub.nx + (size_t)i];
                        assert_memory_equal(&u, &v, sizeof u);
                    }
            free(part);
            free(a);
            free(b);
        }
    }
    /* At a mountain's altitude (1300 m: a height's last bit is 1.2e-4 m) the
     * shared trunk stays as close: it works relative to a nearby node. */
    {
        trav_grid g = {121, 101, 0.2, 500.0, 2020.0};
        float *z = malloc((size_t)g.nx * g.ny * sizeof(float));
        for (int j = 0; j < g.ny; j++)
            for (int i = 0; i < g.nx; i++)
                z[j * g.nx + i] = (float)(1300.0 + 0.8 * sin(0.11 * i + 0.05 * j) +
                                          0.4 * cos(0.07 * j) + 0.01 * i);
        trav_hmap *hi;
        assert_int_equal(trav_hmap_create(&g, z, &hi, &err), TRAV_OK);
        free(z);
        trav_grid pts;
        assert_int_equal(trav_hmap_sample_grid(hi, 0.5, &pts, &err), TRAV_OK);
        trav_sweep_params sp = trav_sweep_params_default();
        sp.sampling = TRAV_SWEEP_SAMPLING_SNAP;
        sp.clamp = 0;
        size_t n = trav_sweep_out_size(&pts, &sp);
        float *a = malloc(n * sizeof(float)), *b = malloc(n * sizeof(float));
        sp.trunk = TRAV_SWEEP_TRUNK_PATCH;
        assert_int_equal(trav_sweep_run(dn, hi, &pts, &sp, a, n, NULL, &err), TRAV_OK);
        sp.trunk = TRAV_SWEEP_TRUNK_AUTO;
        assert_int_equal(trav_sweep_run(dn, hi, &pts, &sp, b, n, NULL, &err), TRAV_OK);
        double maxd = 0;
        for (size_t k = 0; k < n; k++)
            if (!isnan(a[k]))
                maxd = fmax(maxd, fabs((double)a[k] - (double)b[k]));
        printf("  dense vs per-patch trunk at 1300 m altitude: max |diff| %.3g\n", maxd);
        assert_true(maxd <= 1e-5);
        free(a);
        free(b);
        trav_hmap_destroy(hi);
    }
    /* trav-cnn-1 has no shared trunk; a bad trunk value is refused. */
    trav_grid pts;
    assert_int_equal(trav_hmap_sample_grid(fx->hm, 0.625, &pts, &err), TRAV_OK);
    trav_sweep_params sp = trav_sweep_params_default();
    size_t n = trav_sweep_out_size(&pts, &sp);
    float *a = malloc(n * sizeof(float));
    trav_sweep_stats st;
    assert_int_equal(trav_sweep_run(fx->cnn, fx->hm, &pts, &sp, a, n, &st, &err), TRAV_OK);
    assert_true(st.n_grid > 0);
    assert_int_equal(st.n_dense, 0);
    sp.trunk = 2;
    assert_int_equal(trav_sweep_run(dn, fx->hm, &pts, &sp, a, n, NULL, &err), TRAV_E_INVALID);
    free(a);
    trav_cnn_destroy(dn);
}

/* Every float of the tile's maps part[nb][tile] equals the untiled maps'
 * full[nb][points] at the same point, bit for bit; the count of non-NaN. */
static size_t assert_tile_equal(const float *full, const trav_grid *pts, const float *part,
                                const trav_rect *tile, size_t nb, const char *what)
{
    const size_t plane = (size_t)pts->nx * pts->ny, tplane = (size_t)tile->nx * tile->ny;
    size_t n_valid = 0;
    for (size_t b = 0; b < nb; b++)
        for (int64_t j = 0; j < tile->ny; j++)
            for (int64_t i = 0; i < tile->nx; i++) {
                float u = full[b * plane + (size_t)(tile->j0 + j) * pts->nx + (size_t)(tile->i0 + i)];
                float v = part[b * tplane + (size_t)j * tile->nx + (size_t)i];
                if (memcmp(&u, &v, sizeof u) != 0)
                    fail_msg("%s, tile at %lld,%lld (%lld x %lld): point (%lld, %lld) band %zu: "
                             "%.9g untiled, %.9g tiled",
                             what, (long long)tile->i0, (long long)tile->j0, (long long)tile->nx,
                             (long long)tile->ny, (long long)i, (long long)j, b, u, v);
                n_valid += !isnan(u);
            }
    return n_valid;
}

/* Tiles are exact by construction: a rectangle of the points swept on a
 * window of the terrain (trav_sweep_tile_window's nodes) gives the untiled
 * sweep's floats bit for bit, at spacings whose points a tile cannot lay
 * from its own first point (0.3, 0.7 m), on a 0.1 m DEM at UTM-like
 * coordinates, per patch and on rotated grids, with tiles that cut the
 * rotated-grid blocks. */
static void test_tiles_exact(void **state)
{
    fixture *fx = *state;
    trav_error err;
    /* 46 x 22 m at 0.1 m, north-west node at UTM-like coordinates (wider
     * than a tile's window, whose halo is 17 m: TRAV_SWEEP_TILE_HALO_M) */
    trav_grid tg = {461, 221, 0.1, 512345.05, 6400240.95};
    float *z = malloc((size_t)tg.nx * tg.ny * sizeof(float));
    for (int64_t j = 0; j < tg.ny; j++)
        for (int64_t i = 0; i < tg.nx; i++)
            z[j * tg.nx + i] = (float)(312.0 + 0.9 * sin(0.043 * i + 0.021 * j) +
                                       0.5 * cos(0.037 * j - 0.011 * i) + 0.004 * i);
    trav_hmap *hm;
    assert_int_equal(trav_hmap_create(&tg, z, &hm, &err), TRAV_OK);
    trav_cnn *dn;
    assert_int_equal(trav_cnn_load("tests/data/cnn/golden_dense.trvw", &dn, &err), TRAV_OK);
    const double headings[3] = {0.0, M_PI / 6, M_PI / 2};
    const double spacings[2] = {0.3, 0.7};
    for (int si = LIGHT; si < 2; si++) { /* ASan: 0.7 m only (with the shared trunk) */
        trav_grid pts;
        assert_int_equal(trav_hmap_sample_grid(hm, spacings[si], &pts, &err), TRAV_OK);
        /* the naive tile grid (laid from the tile's first point) differs: this
         * is the case the library must handle */
        int naive_differs = 0;
        for (int64_t i0 = 0; i0 < pts.nx && !naive_differs; i0 += 13)
            for (int64_t i = 0; i0 + i < pts.nx && i < 13; i++) {
                double t0 = pts.x0_m + (double)i0 * pts.cell_m;
                naive_differs |= t0 + (double)i * pts.cell_m !=
                                 pts.x0_m + (double)(i0 + i) * pts.cell_m;
            }
        assert_true(naive_differs);
        /* AUTO (per patch here) and SNAP; the paper's model, and a trav-cnn-2
         * one whose SNAP shares its convolutions over blocks a tile cuts */
        for (int mode = 0; mode < 6; mode += 2) {
            if (mode > 2 && si == 0)
                continue; /* the shared trunk at one spacing is enough */
            const trav_cnn *M = mode < 3 ? fx->cnn : dn;
            trav_sweep_params sp = trav_sweep_params_default();
            sp.n_headings = 3;
            sp.headings_rad = headings;
            sp.sampling = mode < 3 ? mode : TRAV_SWEEP_SAMPLING_SNAP;
            sp.n_threads = 2;
            size_t n = trav_sweep_out_size(&pts, &sp);
            float *full = malloc(n * sizeof(float));
            trav_sweep_stats st;
            assert_int_equal(trav_sweep_run(M, hm, &pts, &sp, full, n, &st, &err), TRAV_OK);
            if (mode > 2)
                assert_true(st.n_dense > 0 && st.n_dense == st.n_grid);
            assert_true(st.n_invalid < st.n_poses);
            if (mode == TRAV_SWEEP_SAMPLING_SNAP)
                assert_true(st.n_grid > 0);
            const int64_t TX = 13, TY = 11;
            size_t n_valid = 0, n_windows = 0;
            for (int64_t ty = 0; ty * TY < pts.ny; ty++)
                for (int64_t tx = 0; tx * TX < pts.nx; tx++) {
                    if (LIGHT && (tx + 2 * ty) % 5) continue; /* ASan: a fifth of the tiles */
                    trav_rect tile = {tx * TX, ty * TY, TX, TY};
                    if (tile.i0 + tile.nx > pts.nx) tile.nx = pts.nx - tile.i0;
                    if (tile.j0 + tile.ny > pts.ny) tile.ny = pts.ny - tile.j0;
                    trav_rect win;
                    assert_int_equal(trav_sweep_tile_window(&tg, &pts, &tile, &win, &err),
                                     TRAV_OK);
                    n_windows += win.nx < tg.nx || win.ny < tg.ny;
                    trav_hmap *w;
                    assert_int_equal(trav_hmap_clone_window(hm, &win, &w, &err), TRAV_OK);
                    trav_grid sub;
                    assert_int_equal(trav_grid_subgrid(&pts, &tile, &sub, &err), TRAV_OK);
                    size_t nt = trav_sweep_out_size(&sub, &sp);
                    float *part = malloc(nt * sizeof(float));
                    sp.n_threads = 1 + (int)((tx + ty) % 3);
                    assert_int_equal(trav_sweep_run_tile(M, w, &pts, &tile, &sp, part, nt,
                                                         NULL, &err),
                                     TRAV_OK);
                    sp.n_threads = 2;
                    char what[64];
                    snprintf(what, sizeof what, "spacing %g, mode %d", pts.cell_m, mode);
                    n_valid += assert_tile_equal(full, &pts, part, &tile, 3 * 3, what);
                    free(part);
                    trav_hmap_destroy(w);
                }
            assert_true(n_valid > (LIGHT ? 200 : 1000));
            assert_true(n_windows > 0); /* some tiles really ran on a window */
            free(full);
        }
    }
    /* A window made from the parent's descriptor and the heights alone is
     * the clone's. */
    trav_rect win = {40, 30, 120, 100};
    float *wz = malloc((size_t)win.nx * win.ny * sizeof(float));
    for (int64_t j = 0; j < win.ny; j++)
        memcpy(wz + j * win.nx, z + (win.j0 + j) * tg.nx + win.i0, (size_t)win.nx * sizeof *wz);
    trav_hmap *a, *b;
    assert_int_equal(trav_hmap_create_window(&tg, &win, wz, &a, &err), TRAV_OK);
    assert_int_equal(trav_hmap_clone_window(hm, &win, &b, &err), TRAV_OK);
    trav_grid pg;
    trav_rect pr;
    trav_hmap_get_window(a, &pg, &pr);
    assert_memory_equal(&pg, &tg, sizeof pg);
    assert_memory_equal(&pr, &win, sizeof pr);
    const trav_grid *ag = trav_hmap_grid(a);
    assert_int_equal(ag->nx, win.nx);
    assert_true(ag->x0_m == tg.x0_m + 40 * tg.cell_m && ag->y0_m == tg.y0_m - 30 * tg.cell_m);
    for (int k = 0; k < 200; k++) {
        double x = ag->x0_m + fmod(0.0731 * (k + 1), 11.5);
        double y = ag->y0_m - fmod(0.0517 * (k + 3), 9.5);
        double h0, h1, h2;
        assert_int_equal(trav_hmap_height(hm, x, y, &h0), TRAV_OK);
        assert_int_equal(trav_hmap_height(a, x, y, &h1), TRAV_OK);
        assert_int_equal(trav_hmap_height(b, x, y, &h2), TRAV_OK);
        assert_memory_equal(&h0, &h1, sizeof h0);
        assert_memory_equal(&h0, &h2, sizeof h0);
    }
    /* a window of a window is a window of the parent */
    trav_rect inner = {10, 5, 50, 40};
    trav_hmap *c;
    assert_int_equal(trav_hmap_clone_window(a, &inner, &c, &err), TRAV_OK);
    trav_hmap_get_window(c, NULL, &pr);
    assert_true(pr.i0 == 50 && pr.j0 == 35 && pr.nx == 50 && pr.ny == 40);
    trav_hmap_destroy(c);
    /* bad input */
    trav_rect out_r = {400, 0, 100, 10}, one = {0, 0, 1, 10};
    assert_int_equal(trav_hmap_create_window(&tg, &out_r, NULL, &c, &err), TRAV_E_RANGE);
    assert_non_null(strstr(err.msg, "not inside"));
    assert_int_equal(trav_hmap_create_window(&tg, &one, NULL, &c, &err), TRAV_E_INVALID);
    trav_grid pts;
    assert_int_equal(trav_hmap_sample_grid(hm, 0.7, &pts, &err), TRAV_OK);
    trav_rect bad = {pts.nx - 2, 0, 5, 5}, win2;
    assert_int_equal(trav_sweep_tile_window(&tg, &pts, &bad, &win2, &err), TRAV_E_RANGE);
    trav_sweep_params sp = trav_sweep_params_default();
    float buf[8 * 3 * 25];
    assert_int_equal(trav_sweep_run_tile(fx->cnn, hm, &pts, &bad, &sp, buf, 8 * 3 * 25, NULL,
                                         &err),
                     TRAV_E_RANGE);
    assert_int_equal(trav_sweep_run_tile(fx->cnn, hm, &pts, NULL, &sp, buf, 8 * 3 * 25, NULL,
                                         &err),
                     TRAV_E_INVALID);
    /* a point of the rectangle outside the window */
    trav_rect t0 = {0, 0, 5, 5};
    assert_int_equal(trav_sweep_run_tile(fx->cnn, c = b, &pts, &t0, &sp, buf, 8 * 3 * 25, NULL,
                                         &err),
                     TRAV_E_RANGE);
    trav_hmap_destroy(a);
    trav_hmap_destroy(b);
    trav_hmap_destroy(hm);
    trav_cnn_destroy(dn);
    free(wz);
    free(z);
}


/* The rotated-lattice fill: the SIMD rows (where this CPU has them) give the
 * portable rows' bits, and every node inside the terrain is the terrain's
 * bilinear height at the node's world point; blocks partly outside the
 * terrain exercise the clamped rows. */
static void test_lattice_fill(void **state)
{
    fixture *fx = *state;
    const trav_grid *tg = trav_hmap_grid(fx->hm);
    trav_error err;
    trav_grid pts;
    assert_int_equal(trav_hmap_sample_grid(fx->hm, 0.5, &pts, &err), TRAV_OK);
    trav_sweep_params sp = trav_sweep_params_default();
    sp.n_headings = 16;
    trav_rect all = {0, 0, pts.nx, pts.ny};
    trav__sweep_job J = {fx->cnn, fx->hm, &pts, &all, &sp, NULL, 0, NULL};
    const int64_t blocks[3][2] = {{0, 0}, {16, 8}, {pts.nx - 12, pts.ny - 12}};
    const size_t cap = trav__sweep_grid_floats(0.5);
    float *a = malloc(cap * sizeof(float)), *b = malloc(cap * sizeof(float));
    double maxd = 0;
    size_t checked = 0;
    for (int h = 0; h < sp.n_headings; h++)
        for (int k = 0; k < 3; k++) {
            const int64_t i0 = blocks[k][0], j0 = blocks[k][1];
            trav__lattice L;
            trav__sweep_lattice_bounds(&J, h, i0, i0 + 12, j0, j0 + 12, &L);
            assert_true((size_t)(L.GA * L.GB) <= cap);
            trav__sweep_lattice_fill(&J, &L, a, (size_t)L.GB, NULL, 0.0f, 1);
            trav__sweep_lattice_fill(&J, &L, b, (size_t)L.GB, NULL, 0.0f, 0);
            assert_memory_equal(a, b, (size_t)(L.GA * L.GB) * sizeof(float));
            /* minus a node's height, as the dense sweep fills it */
            const float zr = trav__sweep_lattice_node(&J, &L, L.GA / 2, L.GB / 2);
            assert_memory_equal(&zr, &a[(L.GA / 2) * L.GB + L.GB / 2], sizeof zr);
            trav__sweep_lattice_fill(&J, &L, b, (size_t)L.GB, NULL, zr, 1);
            for (int64_t q = 0; q < L.GA * L.GB; q++) {
                const float d = a[q] - zr;
                assert_memory_equal(&d, &b[q], sizeof d);
            }
            const double ax = pts.x0_m + (double)i0 * pts.cell_m;
            const double ay = pts.y0_m - (double)j0 * pts.cell_m;
            for (int64_t r = 0; r < L.GA; r += 3)
                for (int64_t c = 0; c < L.GB; c += 2) {
                    const double s = (31.5 - (double)(r + L.mlo)) * TRAV_PATCH_SPACING_M;
                    const double t = (15.5 - (double)(c + L.nlo)) * TRAV_PATCH_SPACING_M;
                    const double x = ax + s * L.ch - t * L.sh, y = ay + s * L.sh + t * L.ch;
                    double z;
                    if (x < tg->x0_m + 1e-6 || y > tg->y0_m - 1e-6 ||
                        trav_hmap_height(fx->hm, x, y, &z) != TRAV_OK)
                        continue;
                    maxd = fmax(maxd, fabs(z - (double)a[r * L.GB + c]));
                    checked++;
                }
        }
    printf("  lattice fill: %zu nodes against the terrain, max |diff| %.3g m\n", checked, maxd);
    assert_true(checked > 10000);
    assert_true(maxd < 1e-5);
    free(a);
    free(b);
}

/* Issue 24 #3: every tile size gives the untiled floats, for every model and
 * sampling mode, on rough ground at altitude (where a shared-convolution
 * block's height reference matters): square tiles of 1 (a sample of them)
 * to 64 points over a 24 x 24 part of a 0.5 m grid, 8 headings. */
static void test_tile_sizes_exact(void **state)
{
    (void)state;
    trav_error err;
    /* 40 x 40 m (under ASan 30 x 30 m: the untiled sweeps of 5 models and modes are most of
     * this test's time there) */
    const int64_t NT = LIGHT ? 301 : 401;
    trav_grid tg = {NT, NT, 0.1, 412000.05, 7200040.95};
    float *z = malloc((size_t)tg.nx * tg.ny * sizeof(float));
    for (int64_t j = 0; j < tg.ny; j++)
        for (int64_t i = 0; i < tg.nx; i++)
            z[j * tg.nx + i] = (float)(812.0 + 2.5 * sin(0.031 * i + 0.017 * j) +
                                       1.2 * cos(0.053 * j - 0.029 * i) +
                                       0.3 * sin(0.41 * i) * cos(0.37 * j) + 0.02 * i);
    trav_hmap *hm;
    assert_int_equal(trav_hmap_create(&tg, z, &hm, &err), TRAV_OK);
    free(z);
    const char *models[3] = {"tests/data/cnn/golden.trvw", "tests/data/cnn/golden_dense.trvw",
                             "tests/data/cnn/golden_narrow.trvw"};
    trav_grid pts;
    assert_int_equal(trav_hmap_sample_grid(hm, 0.5, &pts, &err), TRAV_OK);
    const int64_t R0 = LIGHT ? 8 : 28, RN = 24; /* the part of the points tiled */
    assert_true(R0 + RN <= pts.nx && R0 + RN <= pts.ny);
    const int sizes[7] = {1, 7, 11, 17, 23, 31, 64};
    /* under ASan a few tiles of two of the sizes that were not exact (the
     * default build runs the whole set) */
    const int n_sizes = LIGHT ? 2 : 7, size0 = LIGHT ? 1 : 0, max_tiles = LIGHT ? 2 : 1 << 30;
    for (int mi = 0; mi < 3; mi++) {
        trav_cnn *M;
        assert_int_equal(trav_cnn_load(models[mi], &M, &err), TRAV_OK);
        for (int mode = 0; mode < 3; mode++) {
            /* per patch (PATCH, and AUTO at this spacing for trav-cnn-1) is one code path for
             * every model; the shared trunk of trav-cnn-2 is what SNAP adds */
            if (mi > 0 && mode != TRAV_SWEEP_SAMPLING_SNAP) continue;
            if (mi == 0 && mode == TRAV_SWEEP_SAMPLING_PATCH) continue;
            trav_sweep_params sp = trav_sweep_params_default();
            sp.sampling = mode;
            sp.n_threads = 2;
            size_t n = trav_sweep_out_size(&pts, &sp);
            float *full = malloc(n * sizeof(float));
            trav_sweep_stats st;
            assert_int_equal(trav_sweep_run(M, hm, &pts, &sp, full, n, &st, &err), TRAV_OK);
            for (int si = size0; si < size0 + n_sizes; si++) {
                const int64_t t = sizes[si];
                for (int64_t ty = 0; ty * t < RN && ty < max_tiles; ty++)
                    for (int64_t tx = 0; tx * t < RN && tx < max_tiles; tx++) {
                        if (t == 1 && (tx * 7 + ty * 3) % 11) continue; /* a sample of 1 x 1 */
                        trav_rect tile = {R0 + tx * t, R0 + ty * t, t, t};
                        if (tile.i0 + tile.nx > pts.nx) tile.nx = pts.nx - tile.i0;
                        if (tile.j0 + tile.ny > pts.ny) tile.ny = pts.ny - tile.j0;
                        trav_rect win;
                        assert_int_equal(trav_sweep_tile_window(&tg, &pts, &tile, &win, &err), TRAV_OK);
                        trav_hmap *w;
                        assert_int_equal(trav_hmap_clone_window(hm, &win, &w, &err), TRAV_OK);
                        trav_grid sub;
                        assert_int_equal(trav_grid_subgrid(&pts, &tile, &sub, &err), TRAV_OK);
                        size_t nt = trav_sweep_out_size(&sub, &sp);
                        float *part = malloc(nt * sizeof(float));
                        sp.n_threads = 1;
                        assert_int_equal(trav_sweep_run_tile(M, w, &pts, &tile, &sp, part, nt, NULL, &err),
                                         TRAV_OK);
                        sp.n_threads = 2;
                        char what[160];
                        snprintf(what, sizeof what, "%s, mode %d, tile size %lld", models[mi], mode,
                                 (long long)t);
                        assert_tile_equal(full, &pts, part, &tile, 8 * 3, what);
                        free(part);
                        trav_hmap_destroy(w);
                    }
            }
            free(full);
        }
        trav_cnn_destroy(M);
    }
    trav_hmap_destroy(hm);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_dense),
        cmocka_unit_test(test_matches_run),
        cmocka_unit_test(test_invariance_and_clamp),
        cmocka_unit_test(test_progress_cancel),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_grid_exact),
        cmocka_unit_test(test_grid_tiles_snap),
        cmocka_unit_test(test_tiles_exact),
        cmocka_unit_test(test_tile_sizes_exact),
        cmocka_unit_test(test_lattice_fill),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
