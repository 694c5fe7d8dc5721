/* Terrains: procedural determinism and difficulty, synthetic shapes,
 * resampling, statistics and every bad parameter. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <trav.h>

/* Golden CRC-32s of the heights (see trav_hmap_crc32).  They change only
 * when the generator changes on purpose; then update docs/terrains.md too. */
#define GOLDEN_SEED1_SMALL 0x2d455726u /* seed 1, 10 m at 0.1 m, auto difficulty */
#define GOLDEN_SEED1_FULL 0x191bc29bu  /* seed 1, defaults: 1001 x 1001 */

static trav_hmap *procedural(uint64_t seed, double size, double cell, double d, int threads)
{
    trav_terrain_params p = trav_terrain_params_default();
    p.seed = seed;
    p.size_m = size;
    p.cell_m = cell;
    p.difficulty = d;
    p.n_threads = threads;
    trav_hmap *hm = NULL;
    trav_error err;
    trav_status st = trav_terrain_procedural(&p, &hm, &err);
    if (st != TRAV_OK)
        fail_msg("procedural: %s", err.msg);
    return hm;
}

static int same_heights(const trav_hmap *a, const trav_hmap *b)
{
    const trav_grid *ga = trav_hmap_grid(a), *gb = trav_hmap_grid(b);
    if (ga->nx != gb->nx || ga->ny != gb->ny)
        return 0;
    return !memcmp(trav_hmap_data(a), trav_hmap_data(b),
                   sizeof(float) * (size_t)ga->nx * (size_t)ga->ny);
}

/* Height at a node. */
static double node(const trav_hmap *hm, int64_t i, int64_t j)
{
    const trav_grid *g = trav_hmap_grid(hm);
    return trav_hmap_data(hm)[j * g->nx + i];
}

/* ---- difficulty ------------------------------------------------------- */

static void test_auto_difficulty_spread(void **state)
{
    (void)state;
    int bins[10] = {0};
    for (uint64_t s = 1; s <= 40; s++) {
        double d = trav_terrain_auto_difficulty(s);
        assert_true(d >= 0.5 && d < 1.0);
        /* the schedule's inverse: t = (d - 0.5) / 0.5 = (u + sqrt u) / 2,
         * sqrt u = (sqrt(1 + 8 t) - 1) / 2; u is the low-discrepancy
         * sequence frac(s phi), even over [0, 1) */
        double t = (d - 0.5) / 0.5, w = (sqrt(1 + 8 * t) - 1) / 2, u = w * w;
        bins[(int)(u * 10.0)]++;
    }
    for (int b = 0; b < 10; b++) /* 40 seeds over 10 bins: 4 each, give or take 1 */
        assert_in_range(bins[b], 3, 5);
    assert_float_equal(trav_terrain_auto_difficulty(1),
                       0.5 + 0.25 * (0.6180339887498949 + sqrt(0.6180339887498949)), 1e-15);
    trav_terrain_params p = trav_terrain_params_default();
    assert_true(p.difficulty == TRAV_TERRAIN_DIFFICULTY_AUTO);
    p.seed = 7;
    assert_true(trav_terrain_difficulty(&p) == trav_terrain_auto_difficulty(7));
    p.difficulty = 0.25;
    assert_true(trav_terrain_difficulty(&p) == 0.25);
}

/* ---- procedural ------------------------------------------------------- */

static void test_procedural_grid(void **state)
{
    (void)state;
    trav_hmap *hm = procedural(1, 50.0, 0.05, 0.5, 0);
    const trav_grid *g = trav_hmap_grid(hm);
    assert_int_equal(g->nx, 1001);
    assert_int_equal(g->ny, 1001);
    assert_float_equal(g->cell_m, 0.05, 0);
    assert_float_equal(g->x0_m, 0.0, 0);
    assert_float_equal(g->y0_m, 50.0, 1e-12);
    trav_hmap_destroy(hm);
    hm = procedural(1, 10.0, 0.3, 0.5, 0); /* 33.3 cells round to 33 */
    g = trav_hmap_grid(hm);
    assert_int_equal(g->nx, 34);
    assert_float_equal(g->y0_m, 33 * 0.3, 1e-12);
    trav_hmap_destroy(hm);
}

static void test_procedural_golden_and_threads(void **state)
{
    (void)state;
    trav_hmap *a = procedural(1, 10.0, 0.1, TRAV_TERRAIN_DIFFICULTY_AUTO, 1);
    trav_hmap *b = procedural(1, 10.0, 0.1, TRAV_TERRAIN_DIFFICULTY_AUTO, 0);
    trav_hmap *c = procedural(1, 10.0, 0.1, TRAV_TERRAIN_DIFFICULTY_AUTO, 3);
    assert_true(same_heights(a, b));
    assert_true(same_heights(a, c));
    if (trav_hmap_crc32(a) != GOLDEN_SEED1_SMALL)
        fail_msg("seed 1 small terrain crc32 %08x, golden %08x", trav_hmap_crc32(a),
                 GOLDEN_SEED1_SMALL);
    trav_hmap *d = procedural(2, 10.0, 0.1, TRAV_TERRAIN_DIFFICULTY_AUTO, 1);
    assert_false(same_heights(a, d));
    trav_hmap_destroy(a);
    trav_hmap_destroy(b);
    trav_hmap_destroy(c);
    trav_hmap_destroy(d);

    a = procedural(1, 50.0, 0.05, TRAV_TERRAIN_DIFFICULTY_AUTO, 1);
    b = procedural(1, 50.0, 0.05, TRAV_TERRAIN_DIFFICULTY_AUTO, 2);
    assert_true(same_heights(a, b));
    if (trav_hmap_crc32(a) != GOLDEN_SEED1_FULL)
        fail_msg("seed 1 full terrain crc32 %08x, golden %08x", trav_hmap_crc32(a),
                 GOLDEN_SEED1_FULL);
    trav_hmap_destroy(a);
    trav_hmap_destroy(b);
    /* NULL params = defaults = seed 1 */
    assert_int_equal(trav_terrain_procedural(NULL, &a, NULL), TRAV_OK);
    assert_int_equal(trav_hmap_crc32(a), GOLDEN_SEED1_FULL);
    trav_hmap_destroy(a);
}

static void test_difficulty_monotonic(void **state)
{
    (void)state;
    const double ds[] = {0.0, 0.25, 0.5, 0.75, 1.0};
    double prev_std = -1, prev30 = -1, prev_mean = -1, prev_range = -1;
    for (int k = 0; k < 5; k++) {
        double std = 0, f30 = 0, f10 = 0, smean = 0, range = 0;
        for (uint64_t seed = 1; seed <= 3; seed++) {
            trav_hmap *hm = procedural(seed, 30.0, 0.1, ds[k], 0);
            trav_terrain_stats s;
            assert_int_equal(trav_terrain_stats_compute(hm, &s, NULL), TRAV_OK);
            std += s.zstd_m / 3;
            f30 += s.frac_slope_30 / 3;
            f10 += s.frac_slope_10 / 3;
            smean += s.slope_mean_deg / 3;
            range += (s.zmax_m - s.zmin_m) / 3;
            trav_hmap_destroy(hm);
        }
        assert_true(std > prev_std);
        assert_true(f30 >= prev30);
        assert_true(smean > prev_mean);
        assert_true(range > prev_range);
        if (k == 0) { /* easy: mostly drivable */
            assert_true(f10 < 0.05);
            assert_true(f30 < 0.001);
        }
        if (k == 4) { /* hard: many impassable spots */
            assert_true(f30 > 0.05);
            assert_true(smean > 12.0);
        }
        prev_std = std;
        prev30 = f30;
        prev_mean = smean;
        prev_range = range;
    }
}

static void test_features_toggle(void **state)
{
    (void)state;
    trav_terrain_params p = trav_terrain_params_default();
    p.size_m = 20.0;
    p.cell_m = 0.1;
    p.difficulty = 1.0;
    trav_hmap *all, *none, *no_b, *only_b;
    assert_int_equal(trav_terrain_procedural(&p, &all, NULL), TRAV_OK);
    trav_terrain_params q = p;
    q.relief.enable = q.rough.enable = q.bumps.enable = q.pits.enable = 0;
    q.steps.enable = q.barriers.enable = q.boulders.enable = q.ditches.enable = 0;
    assert_int_equal(trav_terrain_procedural(&q, &none, NULL), TRAV_OK);
    float zmin, zmax;
    trav_hmap_minmax(none, &zmin, &zmax);
    assert_true(zmin == 0.0f && zmax == 0.0f);
    q = p;
    q.boulders.enable = 0;
    assert_int_equal(trav_terrain_procedural(&q, &no_b, NULL), TRAV_OK);
    q.relief.enable = q.rough.enable = q.bumps.enable = q.pits.enable = 0;
    q.steps.enable = q.barriers.enable = q.ditches.enable = 0;
    q.boulders.enable = 1;
    assert_int_equal(trav_terrain_procedural(&q, &only_b, NULL), TRAV_OK);
    /* each type has its own stream: all = (all but boulders) + boulders */
    size_t n = (size_t)(trav_hmap_grid(all)->nx * trav_hmap_grid(all)->ny);
    double maxdiff = 0.0, bsum = 0.0;
    for (size_t k = 0; k < n; k++) {
        double e = fabs((double)trav_hmap_data(all)[k] -
                        ((double)trav_hmap_data(no_b)[k] + trav_hmap_data(only_b)[k]));
        maxdiff = e > maxdiff ? e : maxdiff;
        bsum += trav_hmap_data(only_b)[k];
    }
    assert_true(maxdiff < 1e-5);
    assert_true(bsum > 0.0); /* there are boulders at difficulty 1 */
    trav_hmap_destroy(all);
    trav_hmap_destroy(none);
    trav_hmap_destroy(no_b);
    trav_hmap_destroy(only_b);
}

/* A higher difficulty keeps the layout: where only boulders are on, the
 * footprint at difficulty 0.5 is inside the footprint at 1. */
static void test_layout_nested(void **state)
{
    (void)state;
    trav_terrain_params p = trav_terrain_params_default();
    p.size_m = 30.0;
    p.cell_m = 0.1;
    p.relief.enable = p.rough.enable = p.bumps.enable = p.pits.enable = 0;
    p.steps.enable = p.barriers.enable = p.ditches.enable = 0;
    trav_hmap *lo, *hi;
    p.difficulty = 0.5;
    assert_int_equal(trav_terrain_procedural(&p, &lo, NULL), TRAV_OK);
    p.difficulty = 1.0;
    assert_int_equal(trav_terrain_procedural(&p, &hi, NULL), TRAV_OK);
    size_t n = (size_t)(trav_hmap_grid(lo)->nx * trav_hmap_grid(lo)->ny), nlo = 0, nhi = 0;
    for (size_t k = 0; k < n; k++) {
        float a = trav_hmap_data(lo)[k], b = trav_hmap_data(hi)[k];
        nlo += a > 0.0f;
        nhi += b > 0.0f;
        if (a > 0.0f)
            assert_true(b >= a);
    }
    assert_true(nlo > 0 && nhi > nlo);
    trav_hmap_destroy(lo);
    trav_hmap_destroy(hi);
}

/* ---- synthetic ---------------------------------------------------------- */

static trav_hmap *synth(trav_synth_kind kind, const trav_synth_params *p)
{
    trav_hmap *hm = NULL;
    trav_error err;
    if (trav_terrain_synthetic(kind, p, &hm, &err) != TRAV_OK)
        fail_msg("synthetic: %s", err.msg);
    return hm;
}

/* x where the profile along row j crosses `level` between columns, searching
 * from column i0 in direction di; linear interpolation between nodes. */
static double crossing(const trav_hmap *hm, int64_t j, int64_t i0, int di, double level)
{
    const trav_grid *g = trav_hmap_grid(hm);
    for (int64_t i = i0; i + di >= 0 && i + di < g->nx; i += di) {
        double a = node(hm, i, j) - level, b = node(hm, i + di, j) - level;
        if ((a >= 0) != (b >= 0)) {
            double t = a / (a - b);
            return g->x0_m + ((double)i + t * di) * g->cell_m;
        }
    }
    return NAN;
}

static void test_synthetic_flat_and_names(void **state)
{
    (void)state;
    trav_hmap *hm = synth(TRAV_SYNTH_FLAT, NULL);
    float zmin, zmax;
    trav_hmap_minmax(hm, &zmin, &zmax);
    assert_true(zmin == 0.0f && zmax == 0.0f);
    assert_int_equal(trav_hmap_grid(hm)->nx, 1001);
    trav_hmap_destroy(hm);
    for (int k = 0; k < TRAV_SYNTH_COUNT; k++) {
        trav_synth_kind kk;
        assert_int_equal(trav_synth_kind_parse(trav_synth_kind_name(k), &kk, NULL), TRAV_OK);
        assert_int_equal(kk, k);
    }
    assert_null(trav_synth_kind_name(TRAV_SYNTH_COUNT));
    assert_null(trav_synth_kind_name(-1));
    trav_error err;
    trav_synth_kind kk;
    assert_int_equal(trav_synth_kind_parse("mountain", &kk, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "mountain"));
}

static void test_synthetic_hill(void **state)
{
    (void)state;
    trav_hmap *hm = synth(TRAV_SYNTH_HILL, NULL); /* centre node (500, 500) = (25, 25) */
    assert_float_equal(node(hm, 500, 500), 2.5, 1e-6);
    float zmin, zmax;
    trav_hmap_minmax(hm, &zmin, &zmax);
    assert_float_equal(zmax, 2.5, 1e-6);
    assert_true(zmin >= 0.0f);
    double xr = crossing(hm, 500, 500, +1, 1.25), xl = crossing(hm, 500, 500, -1, 1.25);
    assert_float_equal(xr - xl, 12.0, 2e-3); /* FWHM */
    assert_float_equal(xr + xl, 50.0, 1e-6); /* symmetric */
    /* the same along y */
    double top = node(hm, 500, 380), bottom = node(hm, 500, 620); /* 6 m away */
    assert_float_equal(top, 1.25, 1e-6);
    assert_float_equal(bottom, 1.25, 1e-6);
    trav_hmap_destroy(hm);
    /* overrides: a 1 m hill, 4 m FWHM, 10 m east of the centre */
    trav_synth_params p = trav_synth_params_default(TRAV_SYNTH_HILL);
    p.height_m = 1.0;
    p.width_m = 4.0;
    p.offset_x_m = 10.0;
    p.size_m = 40.0;
    p.cell_m = 0.1;
    hm = synth(TRAV_SYNTH_HILL, &p);
    double z;
    assert_int_equal(trav_hmap_height(hm, 30.0, 20.0, &z), TRAV_OK);
    assert_float_equal(z, 1.0, 1e-6);
    assert_int_equal(trav_hmap_height(hm, 32.0, 20.0, &z), TRAV_OK);
    assert_float_equal(z, 0.5, 1e-6);
    trav_hmap_destroy(hm);
}

static void test_synthetic_ditch(void **state)
{
    (void)state;
    trav_hmap *hm = synth(TRAV_SYNTH_DITCH, NULL);
    /* deepest at radius 5: nodes (600, 500) = (30, 25) and (500, 400) = (25, 30) */
    assert_float_equal(node(hm, 600, 500), -1.0, 1e-6);
    assert_float_equal(node(hm, 500, 400), -1.0, 1e-6);
    assert_float_equal(node(hm, 400, 500), -1.0, 1e-6);
    assert_true(fabs(node(hm, 500, 500)) < 1e-3); /* flat in the middle */
    float zmin, zmax;
    trav_hmap_minmax(hm, &zmin, &zmax);
    assert_float_equal(zmin, -1.0, 1e-6);
    assert_true(zmax <= 0.0f);
    /* half depth 1.15 m either side of the ring */
    double xo = crossing(hm, 500, 600, +1, -0.5), xi = crossing(hm, 500, 600, -1, -0.5);
    assert_float_equal(xo - xi, 2.3, 2e-3);
    assert_float_equal(0.5 * (xo + xi), 30.0, 2e-3);
    trav_hmap_destroy(hm);
}

static void test_synthetic_step(void **state)
{
    (void)state;
    trav_hmap *hm = synth(TRAV_SYNTH_STEP, NULL);
    const trav_grid *g = trav_hmap_grid(hm);
    for (int64_t j = 0; j < g->ny; j += 250) {
        assert_float_equal(node(hm, 500, j), 0.5, 1e-6);  /* x = 25: half way */
        assert_float_equal(node(hm, 495, j), 0.0, 0);     /* x = 24.75: bottom */
        assert_float_equal(node(hm, 505, j), 1.0, 0);     /* x = 25.25: top */
        assert_float_equal(node(hm, 0, j), 0.0, 0);
        assert_float_equal(node(hm, 1000, j), 1.0, 0);
        for (int64_t i = 0; i < g->nx; i++) {
            double z = node(hm, i, j);
            if (z > 0.0 && z < 1.0)
                assert_in_range(i, 496, 504); /* the transition is 0.5 m wide */
            if (i > 0)
                assert_true(z >= node(hm, i - 1, j));
        }
    }
    /* smoothstep 3s^2 - 2s^3: at s = 1/4 (x = 24.875) 5/32 */
    double z;
    assert_int_equal(trav_hmap_height(hm, 24.875, 10.0, &z), TRAV_OK);
    assert_float_equal(z, 5.0 / 32.0, 5e-3); /* bilinear between nodes */
    trav_hmap_destroy(hm);
    /* a step rising toward +y, sharp */
    trav_synth_params p = trav_synth_params_default(TRAV_SYNTH_STEP);
    p.size_m = 10.0;
    p.cell_m = 0.1;
    p.smooth_m = 0.0;
    p.azimuth_rad = 0.5 * 3.14159265358979323846;
    hm = synth(TRAV_SYNTH_STEP, &p);
    assert_float_equal(node(hm, 50, 0), 1.0, 0);   /* north */
    assert_float_equal(node(hm, 50, 100), 0.0, 0); /* south */
    trav_hmap_destroy(hm);
}

static void test_synthetic_incline(void **state)
{
    (void)state;
    trav_hmap *hm = synth(TRAV_SYNTH_INCLINE, NULL);
    double t = tan(10.0 * 3.14159265358979323846 / 180.0);
    const double pts[][2] = {{1.0, 1.0}, {25.0, 25.0}, {40.3, 7.7}, {49.0, 49.0}};
    for (int k = 0; k < 4; k++) {
        double gx, gy;
        assert_int_equal(trav_hmap_gradient(hm, pts[k][0], pts[k][1], &gx, &gy), TRAV_OK);
        assert_float_equal(gx, t, 1e-4);
        assert_float_equal(gy, 0.0, 1e-6);
    }
    double z;
    assert_int_equal(trav_hmap_height(hm, 25.0, 3.0, &z), TRAV_OK);
    assert_float_equal(z, 0.0, 1e-6); /* zero through the centre */
    trav_hmap_destroy(hm);
    trav_synth_params p = trav_synth_params_default(TRAV_SYNTH_INCLINE);
    p.incline_deg = 20.0;
    p.azimuth_rad = 0.5 * 3.14159265358979323846; /* rising to the north */
    p.size_m = 20.0;
    p.cell_m = 0.5;
    hm = synth(TRAV_SYNTH_INCLINE, &p);
    double gx, gy;
    assert_int_equal(trav_hmap_gradient(hm, 5.0, 12.0, &gx, &gy), TRAV_OK);
    assert_float_equal(gx, 0.0, 1e-5);
    assert_float_equal(gy, tan(20.0 * 3.14159265358979323846 / 180.0), 1e-4);
    trav_terrain_stats s;
    assert_int_equal(trav_terrain_stats_compute(hm, &s, NULL), TRAV_OK);
    assert_float_equal(s.slope_max_deg, 20.0, 1e-3);
    assert_float_equal(s.slope_mean_deg, 20.0, 1e-3);
    assert_float_equal(s.frac_slope_10, 1.0, 0);
    assert_float_equal(s.frac_slope_30, 0.0, 0);
    trav_hmap_destroy(hm);
}

/* ---- resampling ------------------------------------------------------- */

static trav_hmap *plane(int64_t n, double cell, double a, double b, double c)
{
    trav_grid g = {n, n, cell, 100.0, 200.0};
    float *z = malloc(sizeof(float) * (size_t)(n * n));
    for (int64_t j = 0; j < n; j++)
        for (int64_t i = 0; i < n; i++)
            z[j * n + i] = (float)(c + a * (double)i * cell + b * (200.0 - (double)j * cell));
    trav_hmap *hm;
    assert_int_equal(trav_hmap_create(&g, z, &hm, NULL), TRAV_OK);
    free(z);
    return hm;
}

/* Mean of the bilinear surface: the trapezoid rule on the nodes. */
static double surface_mean(const trav_hmap *hm)
{
    const trav_grid *g = trav_hmap_grid(hm);
    double s = 0.0;
    for (int64_t j = 0; j < g->ny; j++)
        for (int64_t i = 0; i < g->nx; i++) {
            double w = (i == 0 || i == g->nx - 1 ? 0.5 : 1.0) *
                       (j == 0 || j == g->ny - 1 ? 0.5 : 1.0);
            s += w * node(hm, i, j);
        }
    return s / ((double)(g->nx - 1) * (double)(g->ny - 1));
}

static void test_resample_constant(void **state)
{
    (void)state;
    trav_hmap *src = plane(101, 0.1, 0.0, 0.0, 123.456);
    const double cells[] = {0.1, 0.25, 0.3, 1.0, 3.0, 10.0, 50.0};
    for (int k = 0; k < 7; k++) {
        trav_hmap *c, *back;
        assert_int_equal(trav_hmap_resample(src, cells[k], &c, NULL), TRAV_OK);
        const trav_grid *cg = trav_hmap_grid(c);
        for (int64_t q = 0; q < cg->nx * cg->ny; q++)
            assert_true(trav_hmap_data(c)[q] == 123.456f);
        assert_int_equal(trav_hmap_resample_roundtrip(src, cells[k], &back, NULL), TRAV_OK);
        assert_memory_equal(trav_hmap_grid(back), trav_hmap_grid(src), sizeof(trav_grid));
        for (int64_t q = 0; q < 101 * 101; q++)
            assert_true(trav_hmap_data(back)[q] == 123.456f);
        trav_hmap_destroy(c);
        trav_hmap_destroy(back);
    }
    trav_hmap_destroy(src);
}

static void test_resample_planar_and_grid(void **state)
{
    (void)state;
    trav_hmap *src = plane(201, 0.05, 0.3, -0.2, 5.0); /* 10 m x 10 m */
    trav_hmap *c;
    assert_int_equal(trav_hmap_resample(src, 0.5, &c, NULL), TRAV_OK);
    const trav_grid *cg = trav_hmap_grid(c);
    assert_int_equal(cg->nx, 20);
    assert_int_equal(cg->ny, 20);
    assert_float_equal(cg->cell_m, 0.5, 0);
    assert_float_equal(cg->x0_m, 100.25, 1e-9); /* pixel centres */
    assert_float_equal(cg->y0_m, 199.75, 1e-9);
    for (int64_t q = 0; q < cg->ny; q++)
        for (int64_t p = 0; p < cg->nx; p++) {
            double x = cg->x0_m + p * 0.5, y = cg->y0_m - q * 0.5;
            double want = 5.0 + 0.3 * (x - 100.0) + (-0.2) * y;
            assert_float_equal(node(c, p, q), want, 2e-5);
        }
    /* back: exact inside the hull of the coarse nodes */
    trav_hmap *back;
    assert_int_equal(trav_hmap_resample_back(c, trav_hmap_grid(src), &back, NULL), TRAV_OK);
    for (int64_t j = 5; j <= 195; j++)
        for (int64_t i = 5; i <= 195; i++)
            assert_float_equal(node(back, i, j), node(src, i, j), 3e-5);
    /* clamped outside it: the first columns equal column 5 */
    for (int64_t i = 0; i < 5; i++)
        assert_float_equal(node(back, i, 100), node(back, 5, 100), 1e-6);
    trav_hmap_destroy(back);
    trav_hmap_destroy(c);
    /* a cell that does not divide the extent: pixels centred, n = ceil */
    assert_int_equal(trav_hmap_resample(src, 3.0, &c, NULL), TRAV_OK);
    cg = trav_hmap_grid(c);
    assert_int_equal(cg->nx, 4);
    assert_float_equal(cg->x0_m, 100.0 - 1.0 + 1.5, 1e-9); /* 12 m centred on 10 m */
    trav_hmap_destroy(c);
    trav_hmap_destroy(src);
}

static void test_resample_mean_and_flat(void **state)
{
    (void)state;
    trav_hmap *src = procedural(5, 20.0, 0.05, 0.8, 0);
    double mean = surface_mean(src);
    trav_hmap *c;
    assert_int_equal(trav_hmap_resample(src, 1.0, &c, NULL), TRAV_OK); /* divides 20 m */
    const trav_grid *cg = trav_hmap_grid(c);
    double s = 0.0;
    for (int64_t q = 0; q < cg->nx * cg->ny; q++)
        s += trav_hmap_data(c)[q];
    assert_float_equal(s / (double)(cg->nx * cg->ny), mean, 1e-5);
    trav_hmap_destroy(c);
    /* a cell larger than the extent: flat at the mean */
    const double big[] = {20.0, 25.0, 1000.0};
    for (int k = 0; k < 3; k++) {
        assert_int_equal(trav_hmap_resample(src, big[k], &c, NULL), TRAV_OK);
        cg = trav_hmap_grid(c);
        assert_int_equal(cg->nx, 2);
        assert_int_equal(cg->ny, 2);
        for (int q = 0; q < 4; q++)
            assert_float_equal(trav_hmap_data(c)[q], mean, 1e-5);
        trav_hmap *back;
        assert_int_equal(trav_hmap_resample_back(c, trav_hmap_grid(src), &back, NULL), TRAV_OK);
        float zmin, zmax;
        trav_hmap_minmax(back, &zmin, &zmax);
        assert_true(zmin == zmax);
        assert_float_equal(zmin, mean, 1e-5);
        trav_hmap_destroy(back);
        trav_hmap_destroy(c);
    }
    /* finer resampling is closer to the original */
    double prev = 0.0;
    const double cells[] = {0.25, 1.0, 5.0};
    for (int k = 0; k < 3; k++) {
        trav_hmap *back;
        assert_int_equal(trav_hmap_resample_roundtrip(src, cells[k], &back, NULL), TRAV_OK);
        double e = 0.0;
        size_t n = (size_t)(trav_hmap_grid(src)->nx * trav_hmap_grid(src)->ny);
        for (size_t q = 0; q < n; q++)
            e += fabs((double)trav_hmap_data(back)[q] - trav_hmap_data(src)[q]);
        assert_true(e > prev);
        prev = e;
        trav_hmap_destroy(back);
    }
    trav_hmap_destroy(src);
}

/* ---- statistics ------------------------------------------------------- */

static void test_stats(void **state)
{
    (void)state;
    trav_hmap *hm = plane(11, 1.0, 1.0, 0.0, 0.0); /* 45 deg */
    trav_terrain_stats s;
    assert_int_equal(trav_terrain_stats_compute(hm, &s, NULL), TRAV_OK);
    assert_float_equal(s.zmin_m, 0.0, 1e-9);
    assert_float_equal(s.zmax_m, 10.0, 1e-9);
    assert_float_equal(s.zmean_m, 5.0, 1e-9);
    assert_float_equal(s.slope_mean_deg, 45.0, 1e-9);
    assert_float_equal(s.frac_slope_30, 1.0, 0);
    assert_int_equal(trav_terrain_stats_compute(NULL, &s, NULL), TRAV_E_INVALID);
    assert_int_equal(trav_terrain_stats_compute(hm, NULL, NULL), TRAV_E_INVALID);
    /* holes (NaN) are left out: of the heights, and of the slopes every cell
     * with a hole at a corner (the plane stays 45 deg everywhere else) */
    float *z = trav_hmap_data_mut(hm);
    for (int j = 0; j < 11; j++) z[j * 11] = NAN; /* column 0, height 0 */
    z[5 * 11 + 5] = NAN;                          /* an inner node, height 5 */
    assert_int_equal(trav_terrain_stats_compute(hm, &s, NULL), TRAV_OK);
    assert_float_equal(s.zmin_m, 1.0, 1e-9);
    assert_float_equal(s.zmean_m, (11.0 * 55.0 - 5.0) / 109.0, 1e-9);
    assert_float_equal(s.zmax_m, 10.0, 1e-9);
    assert_float_equal(s.slope_mean_deg, 45.0, 1e-9);
    assert_float_equal(s.slope_max_deg, 45.0, 1e-9);
    for (int k = 0; k < 11 * 11; k++) z[k] = NAN;
    trav_error err;
    assert_int_equal(trav_terrain_stats_compute(hm, &s, &err), TRAV_E_NONFINITE);
    trav_hmap_destroy(hm);
}

/* ---- bad parameters --------------------------------------------------- */

static void expect_bad_proc(const trav_terrain_params *p, const char *word)
{
    trav_hmap *hm = (trav_hmap *)p; /* must be reset to NULL */
    trav_error err;
    trav_error_clear(&err);
    assert_int_equal(trav_terrain_procedural(p, &hm, &err), TRAV_E_INVALID);
    assert_null(hm);
    assert_int_equal(err.status, TRAV_E_INVALID);
    if (!strstr(err.msg, word))
        fail_msg("message '%s' lacks '%s'", err.msg, word);
    assert_int_equal(trav_terrain_params_check(p, NULL), TRAV_E_INVALID);
}

static void test_bad_procedural(void **state)
{
    (void)state;
    const trav_terrain_params d = trav_terrain_params_default();
    trav_terrain_params p;
    assert_int_equal(trav_terrain_params_check(&d, NULL), TRAV_OK);
    assert_int_equal(trav_terrain_procedural(&d, NULL, NULL), TRAV_E_INVALID);
#define BAD(stmt, word) do { p = d; stmt; expect_bad_proc(&p, word); } while (0)
    BAD(p.cell_m = 0.0, "cell");
    BAD(p.cell_m = -1.0, "cell");
    BAD(p.cell_m = NAN, "cell");
    BAD(p.cell_m = INFINITY, "cell");
    BAD(p.cell_m = 1e-6, "cell");
    BAD(p.size_m = 0.0, "size");
    BAD(p.size_m = -5.0, "size");
    BAD(p.size_m = NAN, "size");
    BAD(p.size_m = 0.09, "2 cells");
    BAD(p.size_m = 1e9, "nodes per side");   /* refused before allocating */
    BAD(p.size_m = 1e5, "nodes");
    BAD(p.size_m = 2000.0, "limit");         /* 40001^2 nodes > 2^30 */
    BAD(p.difficulty = 1.5, "difficulty");
    BAD(p.difficulty = -0.5, "difficulty");
    BAD(p.difficulty = NAN, "difficulty");
    BAD(p.n_threads = -1, "n_threads");
    BAD(p.relief.octaves = 0, "relief.octaves");
    BAD(p.rough.octaves = 17, "rough.octaves");
    BAD(p.rough.wavelength_m = 0.0, "wavelength");
    BAD(p.rough.wavelength_m = NAN, "wavelength");
    BAD(p.relief.gain = 2.0, "gain");
    BAD(p.relief.lacunarity = 0.5, "lacunarity");
    BAD(p.relief.amplitude_d1_m = -1.0, "amplitude");
    BAD(p.bumps.density_d1_per_ha = -1.0, "bumps densities");
    BAD(p.pits.density_d0_per_ha = 1e9, "pits densities");
    BAD(p.steps.height_d1_m = -1.0, "steps heights");
    BAD(p.steps.height_d1_m = NAN, "steps heights");
    BAD(p.barriers.size_min_m = 0.0, "barriers size");
    BAD((p.boulders.size_min_m = 2.0, p.boulders.size_max_m = 1.0), "boulders size");
    BAD(p.ditches.length_max_m = NAN, "ditches length");
    BAD(p.ditches.edge_m = -0.1, "edge");
#undef BAD
    /* a disabled layer is not validated */
    p = d;
    p.rough.enable = 0;
    p.rough.octaves = 0;
    assert_int_equal(trav_terrain_params_check(&p, NULL), TRAV_OK);
    assert_int_equal(trav_terrain_params_check(NULL, NULL), TRAV_E_INVALID);
}

static void expect_bad_synth(trav_synth_kind kind, const trav_synth_params *p, const char *word)
{
    trav_hmap *hm = (trav_hmap *)p;
    trav_error err;
    assert_int_equal(trav_terrain_synthetic(kind, p, &hm, &err), TRAV_E_INVALID);
    assert_null(hm);
    if (!strstr(err.msg, word))
        fail_msg("message '%s' lacks '%s'", err.msg, word);
}

static void test_bad_synthetic(void **state)
{
    (void)state;
    trav_synth_params p;
#define BADS(kind, stmt, word) \
    do { p = trav_synth_params_default(kind); stmt; expect_bad_synth(kind, &p, word); } while (0)
    BADS(TRAV_SYNTH_FLAT, p.cell_m = -1.0, "cell");
    BADS(TRAV_SYNTH_FLAT, p.size_m = 0.0, "size");
    BADS(TRAV_SYNTH_FLAT, p.size_m = 1e12, "nodes");
    BADS(TRAV_SYNTH_FLAT, p.offset_x_m = NAN, "offset");
    BADS(TRAV_SYNTH_INCLINE, p.incline_deg = 90.0, "incline");
    BADS(TRAV_SYNTH_INCLINE, p.incline_deg = NAN, "incline");
    BADS(TRAV_SYNTH_INCLINE, p.azimuth_rad = INFINITY, "azimuth");
    BADS(TRAV_SYNTH_HILL, p.width_m = 0.0, "width");
    BADS(TRAV_SYNTH_HILL, p.height_m = NAN, "height");
    BADS(TRAV_SYNTH_DITCH, p.radius_m = -1.0, "radius");
    BADS(TRAV_SYNTH_DITCH, p.depth_m = 1e9, "depth");
    BADS(TRAV_SYNTH_DITCH, p.width_m = -2.0, "width");
    BADS(TRAV_SYNTH_STEP, p.smooth_m = -0.5, "smoothing");
    BADS(TRAV_SYNTH_STEP, p.height_m = INFINITY, "height");
    BADS((trav_synth_kind)99, (void)0, "kind");
#undef BADS
    trav_hmap *hm;
    assert_int_equal(trav_terrain_synthetic(TRAV_SYNTH_FLAT, NULL, NULL, NULL), TRAV_E_INVALID);
    /* parameters of other kinds are ignored */
    p = trav_synth_params_default(TRAV_SYNTH_FLAT);
    p.radius_m = -1.0;
    p.size_m = 2.0;
    assert_int_equal(trav_terrain_synthetic(TRAV_SYNTH_FLAT, &p, &hm, NULL), TRAV_OK);
    trav_hmap_destroy(hm);
}

static void test_bad_resample(void **state)
{
    (void)state;
    trav_hmap *src = plane(11, 0.5, 0.0, 0.0, 1.0), *out = src;
    trav_error err;
    assert_int_equal(trav_hmap_resample(src, 0.0, &out, &err), TRAV_E_INVALID);
    assert_null(out);
    assert_int_equal(trav_hmap_resample(src, NAN, &out, &err), TRAV_E_INVALID);
    assert_int_equal(trav_hmap_resample(src, -1.0, &out, &err), TRAV_E_INVALID);
    assert_int_equal(trav_hmap_resample(src, 0.25, &out, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "finer"));
    assert_int_equal(trav_hmap_resample(src, 1e5, &out, &err), TRAV_E_INVALID);
    assert_int_equal(trav_hmap_resample(NULL, 1.0, &out, &err), TRAV_E_INVALID);
    assert_int_equal(trav_hmap_resample(src, 1.0, NULL, &err), TRAV_E_INVALID);
    assert_int_equal(trav_hmap_resample_roundtrip(src, 0.1, &out, &err), TRAV_E_INVALID);
    assert_null(out);
    trav_grid bad = {1, 5, 0.5, 0.0, 0.0};
    assert_int_equal(trav_hmap_resample_back(src, &bad, &out, &err), TRAV_E_INVALID);
    assert_int_equal(trav_hmap_resample_back(src, NULL, &out, &err), TRAV_E_INVALID);
    assert_int_equal(trav_hmap_resample_back(NULL, trav_hmap_grid(src), &out, &err),
                     TRAV_E_INVALID);
    trav_hmap_destroy(src);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_auto_difficulty_spread),
        cmocka_unit_test(test_procedural_grid),
        cmocka_unit_test(test_procedural_golden_and_threads),
        cmocka_unit_test(test_difficulty_monotonic),
        cmocka_unit_test(test_features_toggle),
        cmocka_unit_test(test_layout_nested),
        cmocka_unit_test(test_synthetic_flat_and_names),
        cmocka_unit_test(test_synthetic_hill),
        cmocka_unit_test(test_synthetic_ditch),
        cmocka_unit_test(test_synthetic_step),
        cmocka_unit_test(test_synthetic_incline),
        cmocka_unit_test(test_resample_constant),
        cmocka_unit_test(test_resample_planar_and_grid),
        cmocka_unit_test(test_resample_mean_and_flat),
        cmocka_unit_test(test_stats),
        cmocka_unit_test(test_bad_procedural),
        cmocka_unit_test(test_bad_synthetic),
        cmocka_unit_test(test_bad_resample),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
