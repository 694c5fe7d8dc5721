#define _POSIX_C_SOURCE 200809L
/* Robustness: bad input to the library (NaN/inf/absurd parameters, corrupt
 * files, mutated text) must give a status, never a crash, a hang, UB or
 * silently wrong output.  Each test names the bug it pins where there was one. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <trav.h>
#include <trav/dataset.h>
#include <trav_render.h>
#include <trav/plan.h>
#include <trav/sim.h>
#include <trav/terrain.h>
#include <trav/vehicle.h>

static const double BAD[] = {NAN, INFINITY, -INFINITY};
#define N_BAD 3

static int all_finite(const trav_hmap *hm)
{
    const trav_grid *g = trav_hmap_grid(hm);
    const float *z = trav_hmap_data(hm);
    for (int64_t k = 0; k < g->nx * g->ny; k++)
        if (!isfinite(z[k]))
            return 0;
    return 1;
}

/* A tiny deterministic generator for the mutation loops. */
static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static uint32_t rnd(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (uint32_t)(rng_state >> 16);
}

/* ---- hmap ---- */

static void test_grid_nonfinite(void **state)
{
    (void)state;
    trav_error err;
    for (int b = 0; b < N_BAD; b++) {
        trav_grid g = {10, 10, 0.5, 0, 0};
        g.cell_m = BAD[b];
        assert_int_equal(trav_grid_check(&g, &err), TRAV_E_INVALID);
        g.cell_m = 0.5;
        g.x0_m = BAD[b];
        assert_int_equal(trav_grid_check(&g, &err), TRAV_E_INVALID);
        g.x0_m = 0;
        g.y0_m = BAD[b];
        assert_int_equal(trav_grid_check(&g, &err), TRAV_E_INVALID);
    }
    trav_grid big = {TRAV_GRID_MAX_DIM, TRAV_GRID_MAX_DIM, 1.0, 0, 0};
    assert_int_equal(trav_grid_check(&big, &err), TRAV_E_INVALID);
    trav_grid neg = {-5, 10, 1.0, 0, 0};
    assert_int_equal(trav_grid_check(&neg, &err), TRAV_E_INVALID);
    float h[4] = {0, 0, NAN, 0};
    trav_grid g2 = {2, 2, 1.0, 0, 1};
    trav_hmap *hm = (trav_hmap *)1;
    assert_int_equal(trav_hmap_create(&g2, h, &hm, &err), TRAV_E_NONFINITE);
    assert_null(hm);
    assert_non_null(strstr(err.msg, "row 1, col 0"));
}

/* Spacings whose point count does not fit an int64 used to be converted
 * anyway (UB); now a clear error. */
static void test_sample_grid_absurd(void **state)
{
    (void)state;
    trav_grid g = {11, 11, 1.0, 0, 10};
    trav_hmap *hm;
    trav_error err;
    assert_int_equal(trav_hmap_create(&g, NULL, &hm, &err), TRAV_OK);
    trav_grid out;
    const double sp[] = {NAN, INFINITY, -1, 0, 1e-300, 5e-324, 1e300};
    for (size_t k = 0; k < sizeof sp / sizeof sp[0]; k++) {
        trav_error_clear(&err);
        assert_int_equal(trav_hmap_sample_grid(hm, sp[k], &out, &err), TRAV_E_INVALID);
        assert_true(err.msg[0] != '\0');
    }
    assert_int_equal(trav_hmap_sample_grid(hm, 1e-300, &out, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "too many"));
    double z;
    assert_int_equal(trav_hmap_height(hm, NAN, 5, &z), TRAV_E_RANGE);
    assert_int_equal(trav_hmap_height(hm, 5, INFINITY, &z), TRAV_E_RANGE);
    trav_hmap_destroy(hm);
}

static void test_patch_nonfinite(void **state)
{
    (void)state;
    trav_grid g = {301, 301, 0.1, 0, 30};
    trav_hmap *hm;
    assert_int_equal(trav_hmap_create(&g, NULL, &hm, NULL), TRAV_OK);
    float out[TRAV_PATCH_SIZE];
    for (int b = 0; b < N_BAD; b++) {
        trav_pose p = {15, 15, 0};
        p.heading_rad = BAD[b];
        assert_int_equal(trav_patch_sample(hm, &p, out), TRAV_E_NONFINITE);
        assert_true(isnan(out[0]));
        p.heading_rad = 0;
        p.x_m = BAD[b];
        assert_int_equal(trav_patch_sample(hm, &p, out), TRAV_E_NONFINITE);
        assert_int_equal(trav_patch_valid(hm, &p), 0);
    }
    trav_pose far = {1e300, -1e300, 1e300};
    assert_int_equal(trav_patch_sample(hm, &far, out), TRAV_E_RANGE);
    trav_error err;
    trav_pose ps[2] = {{15, 15, 0}, {NAN, 1, 1}};
    float *o = malloc(2 * TRAV_PATCH_SIZE * sizeof(float));
    assert_int_equal(trav_patch_sample_batch(hm, ps, 2, o, NULL, NULL, -1, &err), TRAV_E_INVALID);
    assert_int_equal(trav_patch_sample_batch(hm, ps, 2, o, NULL, NULL, 1 << 20, &err),
                     TRAV_E_INVALID);
    assert_int_equal(trav_patch_sample_batch(hm, ps, 2, o, NULL, NULL, 1, &err), TRAV_E_RANGE);
    assert_non_null(strstr(err.msg, "pose 1"));
    free(o);
    trav_hmap_destroy(hm);
}

/* ---- measures ---- */

static void test_measure_params_nonfinite(void **state)
{
    (void)state;
    trav_error err;
    size_t offs[] = {offsetof(trav_measure_params, tau_s), offsetof(trav_measure_params, obs_rate_hz),
                     offsetof(trav_measure_params, sigma), offsetof(trav_measure_params, e0_j_per_m),
                     offsetof(trav_measure_params, a0_mps2),
                     offsetof(trav_measure_params, motor_efficiency),
                     offsetof(trav_measure_params, stuck_ratio),
                     offsetof(trav_measure_params, dir_min_speed_mps)};
    for (size_t k = 0; k < sizeof offs / sizeof offs[0]; k++)
        for (int b = 0; b < N_BAD; b++) {
            trav_measure_params p = trav_measure_params_default();
            *(double *)((char *)&p + offs[k]) = BAD[b];
            assert_int_equal(trav_measure_params_check(&p, &err), TRAV_E_INVALID);
            trav_meter *m = (trav_meter *)1;
            assert_int_equal(trav_meter_create(&p, 1.0, &m, &err), TRAV_E_INVALID);
            assert_null(m);
        }
    trav_measure_params p = trav_measure_params_default();
    p.stuck_count = 0;
    assert_int_equal(trav_measure_params_check(&p, &err), TRAV_E_INVALID);
    p = trav_measure_params_default();
    p.tau_s = 1e300; /* window of 2e301 observations */
    assert_int_equal(trav_measure_params_check(&p, &err), TRAV_E_INVALID);
    double v;
    assert_int_equal(trav_measure_L(1, NAN, 0.3, &v), TRAV_E_NONFINITE);
    assert_int_equal(trav_measure_E(INFINITY, 1, 700e3, 1, &v), TRAV_E_NONFINITE);
    assert_int_equal(trav_measure_A(NAN, 100, &v), TRAV_E_NONFINITE);
    assert_int_equal(trav_measure_A(-1, 100, &v), TRAV_E_INVALID);
    trav_meter *m;
    assert_int_equal(trav_meter_create(NULL, NAN, &m, &err), TRAV_E_INVALID);
    assert_int_equal(trav_meter_create(NULL, 1.0, &m, &err), TRAV_OK);
    assert_int_equal(trav_meter_step(m, NAN, 1, 1), TRAV_E_INVALID);
    assert_int_equal(trav_meter_step(m, 0.01, INFINITY, 1), TRAV_E_NONFINITE);
    trav_meter_obs o = {0, 0, 0, 0, 0, NAN, 0, 0, 0};
    trav_meter_record rec;
    int ready;
    assert_int_equal(trav_meter_observe(m, &o, &rec, &ready), TRAV_E_NONFINITE);
    assert_int_equal(trav_meter_reset(m, -1), TRAV_E_INVALID);
    trav_meter_destroy(m);
}

/* ---- terrain ---- */

static trav_terrain_params small_terrain(void)
{
    trav_terrain_params p = trav_terrain_params_default();
    p.size_m = 10;
    p.cell_m = 0.25;
    return p;
}

static void test_terrain_params_nonfinite(void **state)
{
    (void)state;
    trav_error err;
    /* every double of every noise layer and feature */
    size_t noise_offs[] = {offsetof(trav_terrain_noise, wavelength_m),
                           offsetof(trav_terrain_noise, gain),
                           offsetof(trav_terrain_noise, lacunarity),
                           offsetof(trav_terrain_noise, amplitude_d0_m),
                           offsetof(trav_terrain_noise, amplitude_d1_m)};
    size_t feat_offs[] = {offsetof(trav_terrain_feature, density_d0_per_ha),
                          offsetof(trav_terrain_feature, density_d1_per_ha),
                          offsetof(trav_terrain_feature, height_d0_m),
                          offsetof(trav_terrain_feature, height_d1_m),
                          offsetof(trav_terrain_feature, size_min_m),
                          offsetof(trav_terrain_feature, size_max_m),
                          offsetof(trav_terrain_feature, length_min_m),
                          offsetof(trav_terrain_feature, length_max_m),
                          offsetof(trav_terrain_feature, edge_m)};
    for (int b = 0; b < N_BAD; b++) {
        trav_terrain_params p = small_terrain();
        p.size_m = BAD[b];
        assert_int_equal(trav_terrain_params_check(&p, &err), TRAV_E_INVALID);
        p = small_terrain();
        p.cell_m = BAD[b];
        assert_int_equal(trav_terrain_params_check(&p, &err), TRAV_E_INVALID);
        p = small_terrain();
        p.difficulty = BAD[b];
        assert_int_equal(trav_terrain_params_check(&p, &err), TRAV_E_INVALID);
        for (int layer = 0; layer < 2; layer++)
            for (size_t k = 0; k < sizeof noise_offs / sizeof noise_offs[0]; k++) {
                p = small_terrain();
                trav_terrain_noise *n = layer ? &p.rough : &p.relief;
                *(double *)((char *)n + noise_offs[k]) = BAD[b];
                assert_int_equal(trav_terrain_params_check(&p, &err), TRAV_E_INVALID);
                trav_hmap *hm = (trav_hmap *)1;
                assert_int_equal(trav_terrain_procedural(&p, &hm, &err), TRAV_E_INVALID);
                assert_null(hm);
            }
        for (int f = 0; f < 6; f++)
            for (size_t k = 0; k < sizeof feat_offs / sizeof feat_offs[0]; k++) {
                p = small_terrain();
                trav_terrain_feature *fs[6] = {&p.bumps, &p.pits, &p.steps,
                                               &p.barriers, &p.boulders, &p.ditches};
                *(double *)((char *)fs[f] + feat_offs[k]) = BAD[b];
                assert_int_equal(trav_terrain_params_check(&p, &err), TRAV_E_INVALID);
            }
    }
    trav_terrain_params p = small_terrain();
    p.relief.octaves = 0;
    assert_int_equal(trav_terrain_params_check(&p, &err), TRAV_E_INVALID);
    p = small_terrain();
    p.n_threads = -3;
    assert_int_equal(trav_terrain_params_check(&p, &err), TRAV_E_INVALID);
}

/* Bug: a tiny (positive, finite) noise wavelength passed the check; x / 1e-310
 * is inf, 0 * inf is NaN, and the terrain came out with NaN heights (and the
 * Perlin lattice index was an out-of-range float -> int64 conversion). */
static void test_terrain_tiny_wavelength(void **state)
{
    (void)state;
    const double wl[] = {1e-310, 1e-300, 1e-20, 1e-9};
    for (size_t k = 0; k < sizeof wl / sizeof wl[0]; k++) {
        trav_terrain_params p = small_terrain();
        p.relief.wavelength_m = wl[k];
        trav_error err;
        trav_hmap *hm = NULL;
        trav_status st = trav_terrain_procedural(&p, &hm, &err);
        if (st == TRAV_OK) {
            assert_true(all_finite(hm));
            trav_hmap_destroy(hm);
        } else {
            assert_int_equal(st, TRAV_E_INVALID);
            assert_non_null(strstr(err.msg, "wavelength"));
        }
    }
    /* the same through huge lacunarity^octaves */
    trav_terrain_params p = small_terrain();
    p.rough.octaves = 16;
    p.rough.lacunarity = 8;
    p.rough.wavelength_m = 1e-3;
    trav_hmap *hm = NULL;
    trav_error err;
    trav_status st = trav_terrain_procedural(&p, &hm, &err);
    if (st == TRAV_OK) {
        assert_true(all_finite(hm));
        trav_hmap_destroy(hm);
    } else {
        assert_int_equal(st, TRAV_E_INVALID);
    }
}

/* Bug: the number of features is density x area with no bound; a large terrain
 * at maximum density asked for billions of features (minutes of work and
 * tens of GB) before failing.  Now refused up front. */
static void test_terrain_feature_count(void **state)
{
    (void)state;
    trav_terrain_params p = trav_terrain_params_default();
    p.size_m = 3.0e5; /* 30001 x 30001 nodes at 10 m: within the node limit */
    p.cell_m = 10.0;
    p.difficulty = 1.0;
    p.bumps.density_d1_per_ha = 2000;
    trav_error err;
    trav_hmap *hm = NULL;
    assert_int_equal(trav_terrain_params_check(&p, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "features"));
    assert_int_equal(trav_terrain_procedural(&p, &hm, &err), TRAV_E_INVALID);
    assert_null(hm);
}

/* Bug: a hill or ditch width that is positive but tiny made 1/(2 sigma^2)
 * infinite, and 0 * inf = NaN heights at the centre (hill) or on the ring
 * (ditch) -- a heightmap with NaN despite hmap.h's promise. */
static void test_synthetic_tiny_width(void **state)
{
    (void)state;
    const trav_synth_kind kinds[] = {TRAV_SYNTH_HILL, TRAV_SYNTH_DITCH};
    for (int k = 0; k < 2; k++) {
        trav_synth_params p = trav_synth_params_default(kinds[k]);
        p.size_m = 20;
        p.cell_m = 0.5;
        p.radius_m = 5; /* a node lies exactly on the ring */
        const double ws[] = {1e-300, 1e-160, 5e-324};
        for (int w = 0; w < 3; w++) {
            p.width_m = ws[w];
            trav_hmap *hm = NULL;
            trav_error err;
            trav_status st = trav_terrain_synthetic(kinds[k], &p, &hm, &err);
            if (st == TRAV_OK) {
                assert_true(all_finite(hm));
                trav_hmap_destroy(hm);
            } else {
                assert_int_equal(st, TRAV_E_INVALID);
                assert_non_null(strstr(err.msg, "width"));
            }
        }
    }
}

static void test_synthetic_nonfinite(void **state)
{
    (void)state;
    size_t offs[] = {offsetof(trav_synth_params, size_m), offsetof(trav_synth_params, cell_m),
                     offsetof(trav_synth_params, offset_x_m),
                     offsetof(trav_synth_params, offset_y_m),
                     offsetof(trav_synth_params, height_m), offsetof(trav_synth_params, depth_m),
                     offsetof(trav_synth_params, width_m), offsetof(trav_synth_params, radius_m),
                     offsetof(trav_synth_params, smooth_m),
                     offsetof(trav_synth_params, incline_deg),
                     offsetof(trav_synth_params, azimuth_rad)};
    for (int kind = 0; kind < TRAV_SYNTH_COUNT; kind++)
        for (size_t k = 0; k < sizeof offs / sizeof offs[0]; k++)
            for (int b = 0; b < N_BAD; b++) {
                trav_synth_params p = trav_synth_params_default((trav_synth_kind)kind);
                p.size_m = 10;
                p.cell_m = 0.5;
                *(double *)((char *)&p + offs[k]) = BAD[b];
                trav_hmap *hm = NULL;
                trav_error err;
                trav_status st = trav_terrain_synthetic((trav_synth_kind)kind, &p, &hm, &err);
                /* a field the kind ignores may be anything; the result must be finite */
                if (st == TRAV_OK) {
                    assert_true(all_finite(hm));
                    trav_hmap_destroy(hm);
                } else {
                    assert_int_equal(st, TRAV_E_INVALID);
                    assert_null(hm);
                }
            }
    trav_hmap *hm;
    assert_int_equal(trav_terrain_synthetic((trav_synth_kind)99, NULL, &hm, NULL), TRAV_E_INVALID);
    trav_synth_kind sk;
    trav_error err;
    assert_int_equal(trav_synth_kind_parse("hil", &sk, &err), TRAV_E_INVALID);
}

static void test_resample_bad(void **state)
{
    (void)state;
    trav_synth_params sp = trav_synth_params_default(TRAV_SYNTH_HILL);
    sp.size_m = 10;
    sp.cell_m = 0.5;
    trav_hmap *hm, *out = (trav_hmap *)1;
    trav_error err;
    assert_int_equal(trav_terrain_synthetic(TRAV_SYNTH_HILL, &sp, &hm, &err), TRAV_OK);
    const double cells[] = {NAN, INFINITY, -1, 0, 0.1, 1e300};
    for (size_t k = 0; k < sizeof cells / sizeof cells[0]; k++) {
        assert_int_equal(trav_hmap_resample(hm, cells[k], &out, &err), TRAV_E_INVALID);
        assert_null(out);
        assert_int_equal(trav_hmap_resample_roundtrip(hm, cells[k], &out, &err), TRAV_E_INVALID);
    }
    trav_grid fine = {10, 10, NAN, 0, 0};
    assert_int_equal(trav_hmap_resample_back(hm, &fine, &out, &err), TRAV_E_INVALID);
    /* coarser than the terrain: one pixel, still finite */
    assert_int_equal(trav_hmap_resample_roundtrip(hm, 1000, &out, &err), TRAV_OK);
    assert_true(all_finite(out));
    trav_hmap_destroy(out);
    trav_hmap_destroy(hm);
}

/* ---- plan ---- */

typedef struct {
    trav_plan_maps m;
    float *buf;
} pmaps;

static pmaps *pmaps_new(int n)
{
    pmaps *t = calloc(1, sizeof *t);
    size_t sz = (size_t)8 * n * n;
    t->buf = malloc(3 * sz * sizeof(float));
    for (size_t k = 0; k < sz; k++) {
        t->buf[k] = 0.8f;
        t->buf[sz + k] = 0.3f;
        t->buf[2 * sz + k] = 0.1f;
    }
    t->m = (trav_plan_maps){.grid = {n, n, 1.0, 0.0, n - 1.0}, .L = t->buf, .E = t->buf + sz,
                            .A = t->buf + 2 * sz, .speed_mps = 1.0, .heading_stride = 0};
    return t;
}

static void pmaps_free(pmaps *t)
{
    free(t->buf);
    free(t);
}

static void test_plan_nonfinite(void **state)
{
    (void)state;
    pmaps *t = pmaps_new(12);
    trav_error err;
    trav_path *path = (trav_path *)1;
    for (int b = 0; b < N_BAD; b++) {
        trav_plan_params p = trav_plan_params_default();
        p.clip_min = BAD[b];
        assert_int_equal(trav_plan_run(&t->m, &p, 1, 1, 9, 9, &path, &err), TRAV_E_INVALID);
        assert_null(path);
        p = trav_plan_params_default();
        p.turn_radius_m = BAD[b];
        assert_int_equal(trav_plan_run(&t->m, &p, 1, 1, 9, 9, &path, &err), TRAV_E_INVALID);
        p = trav_plan_params_default();
        p.e0_j_per_m = BAD[b];
        assert_int_equal(trav_plan_run(&t->m, &p, 1, 1, 9, 9, &path, &err), TRAV_E_INVALID);
        p = trav_plan_params_default();
        p.cost = TRAV_COST_WEIGHTED;
        p.w_energy = BAD[b];
        assert_int_equal(trav_plan_run(&t->m, &p, 1, 1, 9, 9, &path, &err), TRAV_E_INVALID);
        p = trav_plan_params_default();
        assert_int_equal(trav_plan_run(&t->m, &p, BAD[b], 1, 9, 9, &path, &err), TRAV_E_RANGE);
        assert_int_equal(trav_plan_run(&t->m, &p, 1, 1, 9, BAD[b], &path, &err), TRAV_E_RANGE);
        trav_plan_maps m2 = t->m;
        m2.speed_mps = BAD[b];
        assert_int_equal(trav_plan_run(&m2, &p, 1, 1, 9, 9, &path, &err), TRAV_E_INVALID);
        m2 = t->m;
        m2.grid.cell_m = BAD[b];
        assert_int_equal(trav_plan_run(&m2, &p, 1, 1, 9, 9, &path, &err), TRAV_E_INVALID);
    }
    trav_plan_params p = trav_plan_params_default();
    p.cost = (trav_cost_kind)7;
    assert_int_equal(trav_plan_run(&t->m, &p, 1, 1, 9, 9, &path, &err), TRAV_E_INVALID);
    p = trav_plan_params_default();
    p.start_heading = 8;
    p.turn_radius_m = 1;
    assert_int_equal(trav_plan_run(&t->m, &p, 1, 1, 9, 9, &path, &err), TRAV_E_INVALID);
    pmaps_free(t);
}

/* Bug: a finite but huge turning radius made the straight-run count an
 * out-of-range double -> int conversion (INT_MIN on x86), clamped to 1: the
 * planner silently ignored the radius.  Now an error naming the radius. */
static void test_plan_huge_turn_radius(void **state)
{
    (void)state;
    pmaps *t = pmaps_new(12);
    trav_error err;
    trav_path *path = NULL;
    const double radii[] = {1e300, 1e12, 3e9, 1e6};
    for (size_t k = 0; k < sizeof radii / sizeof radii[0]; k++) {
        trav_plan_params p = trav_plan_params_default();
        p.turn_radius_m = radii[k];
        assert_int_equal(trav_plan_run(&t->m, &p, 1, 1, 9, 9, &path, &err), TRAV_E_INVALID);
        assert_null(path);
        assert_non_null(strstr(err.msg, "turn radius"));
    }
    pmaps_free(t);
}

/* Bug: weights whose cost overflows float (w = 1e300: 1e301 per point) made
 * every stored cost +inf, reported as "start lies on a point without map data". */
static void test_plan_huge_weights(void **state)
{
    (void)state;
    pmaps *t = pmaps_new(12);
    trav_error err;
    trav_path *path = NULL;
    trav_plan_params p = trav_plan_params_default();
    p.cost = TRAV_COST_WEIGHTED;
    p.w_time = 1e300;
    trav_status st = trav_plan_run(&t->m, &p, 1, 1, 9, 9, &path, &err);
    if (st == TRAV_OK) {
        assert_true(isfinite(trav_path_get_stats(path)->total_cost));
        trav_path_destroy(path);
    } else {
        assert_int_equal(st, TRAV_E_INVALID);
        assert_non_null(strstr(err.msg, "weight"));
    }
    pmaps_free(t);
}

/* Bug: trav_path_evaluate indexed the maps with the path's grid points
 * without checking them against the maps' grid: evaluating a path on smaller
 * maps read out of bounds. */
static void test_path_evaluate_other_maps(void **state)
{
    (void)state;
    pmaps *big = pmaps_new(20), *small = pmaps_new(5);
    trav_plan_params p = trav_plan_params_default();
    trav_path *path;
    trav_error err;
    assert_int_equal(trav_plan_run(&big->m, &p, 1, 1, 18, 18, &path, &err), TRAV_OK);
    trav_path_stats s;
    assert_int_equal(trav_path_evaluate(&small->m, &p, path, &s, &err), TRAV_E_SHAPE);
    assert_non_null(strstr(err.msg, "outside"));
    assert_int_equal(trav_path_evaluate(&big->m, &p, path, &s, &err), TRAV_OK);
    assert_int_equal(trav_path_evaluate(&big->m, &p, NULL, &s, &err), TRAV_E_INVALID);
    trav_path_destroy(path);
    pmaps_free(big);
    pmaps_free(small);
}

/* ---- image ---- */

static void test_image_bad(void **state)
{
    (void)state;
    trav_render_image *img = (trav_render_image *)1;
    trav_render_rgba white = {255, 255, 255, 255};
    trav_error err;
    assert_int_equal(trav_render_image_create(0, 10, white, &img, &err), TRAV_E_INVALID);
    assert_null(img);
    assert_int_equal(trav_render_image_create(-1, 10, white, &img, &err), TRAV_E_INVALID);
    assert_int_equal(trav_render_image_create(TRAV_RENDER_IMAGE_MAX_DIM + 1, 1, white, &img, &err),
                     TRAV_E_INVALID);
    assert_int_equal(trav_render_image_create(64, 64, white, &img, &err), TRAV_OK);
    /* drawing with NaN/inf/huge coordinates and widths never crashes */
    for (int b = 0; b < N_BAD; b++) {
        trav_render_image_draw_line(img, BAD[b], 0, 10, 10, 2, white);
        trav_render_image_draw_line(img, 0, 0, 10, 10, BAD[b], white);
        trav_render_image_draw_circle(img, BAD[b], 3, 4, white, 1, white);
        trav_render_image_draw_circle(img, 3, 3, BAD[b], white, BAD[b], white);
        trav_render_image_draw_arrow(img, 0, 0, BAD[b], 5, 2, BAD[b], white);
        double xy[4] = {0, 0, BAD[b], 3};
        assert_int_not_equal(trav_render_image_draw_polyline(img, xy, 2, 2, white), TRAV_OK);
    }
    trav_render_image_draw_line(img, -1e300, -1e300, 1e300, 1e300, 1e300, white);
    trav_render_image_draw_circle(img, 1e18, -1e18, 1e300, white, 0, white);
    trav_render_image_draw_arrow(img, -1e300, 0, 1e300, 0, 3, 1e300, white);
    trav_render_image_fill_rect(img, -2000000000, -2000000000, 2000000000, 2000000000, white);
    trav_render_image_draw_text(img, -1000000, 5, "abc", 3, white);
    trav_render_image_write_png(img, "/nonexistent-dir/x.png", &err);
    assert_int_equal(err.status, TRAV_E_IO);
    assert_non_null(strstr(err.msg, "/nonexistent-dir/x.png"));
    trav_render_image_destroy(img);

    trav_render_hillshade_params hp = trav_render_hillshade_params_default();
    trav_grid g = {10, 10, 1, 0, 9};
    trav_hmap *hm;
    assert_int_equal(trav_hmap_create(&g, NULL, &hm, NULL), TRAV_OK);
    float out[100];
    for (int b = 0; b < N_BAD; b++) {
        hp = trav_render_hillshade_params_default();
        hp.azimuth_deg = BAD[b];
        assert_int_equal(trav_render_hillshade(hm, &hp, out, 100, &err), TRAV_E_INVALID);
        hp = trav_render_hillshade_params_default();
        hp.altitude_deg = BAD[b];
        assert_int_equal(trav_render_hillshade(hm, &hp, out, 100, &err), TRAV_E_INVALID);
        hp = trav_render_hillshade_params_default();
        hp.z_factor = BAD[b];
        assert_int_equal(trav_render_hillshade(hm, &hp, out, 100, &err), TRAV_E_INVALID);
        trav_grid tg = g;
        tg.x0_m = BAD[b];
        hp = trav_render_hillshade_params_default();
        assert_int_equal(trav_render_hillshade_grid(hm, &hp, &tg, out, 100, &err), TRAV_E_INVALID);
    }
    hp = trav_render_hillshade_params_default();
    assert_int_equal(trav_render_hillshade(hm, &hp, out, 99, &err), TRAV_E_BUFSIZE);
    trav_hmap_destroy(hm);

    /* colour scales */
    float vals[4] = {1, 2, NAN, 3};
    for (int b = 1; b < N_BAD; b++) {
        trav_render_colorscale cs = trav_render_colorscale_default();
        cs.vmin = BAD[b];
        assert_int_equal(trav_render_colorscale_resolve(&cs, vals, 4, &err), TRAV_E_INVALID);
    }
    trav_render_colorscale cs = trav_render_colorscale_default();
    cs.cmap = (trav_render_cmap)77;
    assert_int_equal(trav_render_colorscale_resolve(&cs, vals, 4, &err), TRAV_E_INVALID);
    cs = trav_render_colorscale_default();
    cs.log_scale = 1;
    cs.vmin = -1;
    cs.vmax = 5;
    assert_int_equal(trav_render_colorscale_resolve(&cs, vals, 4, &err), TRAV_E_INVALID);
    for (int b = 0; b < N_BAD; b++)
        assert_int_equal(trav_render_image_scaled_size(100, BAD[b]), 0);
    img = (trav_render_image *)1;
    cs = trav_render_colorscale_default();
    assert_int_not_equal(trav_render_image_from_raster(vals, 2, 2, &cs, NAN, &img, &err), TRAV_OK);
    assert_null(img);
    assert_int_not_equal(trav_render_image_from_raster(vals, 2, 2, &cs, 1e300, &img, &err),
                         TRAV_OK);
    assert_int_not_equal(trav_render_image_from_raster(vals, -2, 2, &cs, 1, &img, &err), TRAV_OK);
}

/* Bug: a map whose values are all the same huge number (|v| >~ 1e16) got a
 * zero-width range (v - 0.5 == v) and was drawn in the nodata colour. */
static void test_colorscale_uniform_huge(void **state)
{
    (void)state;
    const float levels[] = {1e20f, -3e38f, 3e38f, 0.0f, 5.0f};
    for (size_t k = 0; k < sizeof levels / sizeof levels[0]; k++) {
        float v[4] = {levels[k], levels[k], levels[k], levels[k]};
        trav_render_colorscale cs = trav_render_colorscale_default();
        trav_error err;
        assert_int_equal(trav_render_colorscale_resolve(&cs, v, 4, &err), TRAV_OK);
        assert_true(cs.vmin < cs.vmax);
        assert_false(isnan(trav_render_colorscale_norm(&cs, v[0])));
    }
}

/* ---- render3d ---- */

static void test_render3d_bad(void **state)
{
    (void)state;
    trav_grid g = {21, 21, 0.5, 0, 10};
    trav_hmap *hm;
    assert_int_equal(trav_hmap_create(&g, NULL, &hm, NULL), TRAV_OK);
    trav_error err;
    trav_render_image *img = (trav_render_image *)1;
    size_t offs[] = {offsetof(trav_render_3d_params, azimuth_deg),
                     offsetof(trav_render_3d_params, elevation_deg),
                     offsetof(trav_render_3d_params, z_scale),
                     offsetof(trav_render_3d_params, path_width_px),
                     offsetof(trav_render_3d_params, path_lift_m)};
    /* a build without OSMesa refuses everything as unsupported, one with it
     * each bad value as invalid: the code the build must give, not either */
    const int gl = trav_render_has_feature("osmesa");
    const trav_status want = gl ? TRAV_E_INVALID : TRAV_E_UNSUPPORTED;
    for (size_t k = 0; k < sizeof offs / sizeof offs[0]; k++)
        for (int b = 0; b < N_BAD; b++) {
            trav_render_3d_params p = trav_render_3d_params_default();
            p.width_px = p.height_px = 32;
            *(double *)((char *)&p + offs[k]) = BAD[b];
            trav_status st = trav_render_3d_draw(hm, NULL, NULL, &p, NULL, 0, &img, &err);
            assert_int_equal(st, want);
            assert_null(img);
        }
    /* each refused for its own reason, with a message naming it */
#define REFUSED(call, words)                                                                  \
    do {                                                                                      \
        assert_int_equal((call), want);                                                       \
        if (gl) assert_non_null(strstr(err.msg, words));                                      \
    } while (0)
    trav_render_3d_params p = trav_render_3d_params_default();
    p.width_px = p.height_px = 32;
    p.max_side_vertices = 1;
    REFUSED(trav_render_3d_draw(hm, NULL, NULL, &p, NULL, 0, &img, &err), "mesh size");
    p = trav_render_3d_params_default();
    p.width_px = 100000;
    REFUSED(trav_render_3d_draw(hm, NULL, NULL, &p, NULL, 0, &img, &err), "picture size");
    /* values on a grid with a non-finite origin or cell */
    float vals[4] = {0, 1, 2, 3};
    trav_grid vg = {2, 2, INFINITY, 0, 0};
    p = trav_render_3d_params_default();
    p.width_px = p.height_px = 32;
    REFUSED(trav_render_3d_draw(hm, vals, &vg, &p, NULL, 0, &img, &err), "grid");
    vg.cell_m = 1;
    vg.x0_m = NAN;
    REFUSED(trav_render_3d_draw(hm, vals, &vg, &p, NULL, 0, &img, &err), "grid");
#undef REFUSED
    /* paths with NaN, inf and far-away points: drawn what can be, never UB */
    double xy[] = {1, 1, NAN, 2, 3, INFINITY, 1e300, -1e300, 4, 4, 9, 9};
    trav_render_3d_path path = {xy, 6, {255, 0, 0, 255}};
    trav_status st = trav_render_3d_draw(hm, NULL, NULL, &p, &path, 1, &img, &err);
    assert_int_equal(st, gl ? TRAV_OK : TRAV_E_UNSUPPORTED);
    trav_render_image_destroy(st == TRAV_OK ? img : NULL);
    trav_render_3d_path nopts = {NULL, 3, {0, 0, 0, 255}};
    st = trav_render_3d_draw(hm, NULL, NULL, &p, &nopts, 1, &img, &err);
    assert_int_equal(st, want);
    trav_hmap_destroy(hm);
}

/* ---- sim params ---- */

static int drop_records(const trav_dataset_record *r, size_t n, void *ud)
{
    (void)r; (void)n; (void)ud;
    return 0;
}

static int drop_row(const trav_drive_row *r, void *ud)
{
    (void)r; (void)ud;
    return 0;
}


static void test_sim_params_nonfinite(void **state)
{
    (void)state;
    trav_error err;
    trav_sim_params d = trav_sim_params_default();
    trav_status base = trav_sim_params_check(&d, &err);
    if (base == TRAV_E_UNSUPPORTED)
        skip();
    assert_int_equal(base, TRAV_OK);
    size_t offs[] = {offsetof(trav_sim_params, dt_s), offsetof(trav_sim_params, gravity_mps2),
                     offsetof(trav_sim_params, drop_clearance_m),
                     offsetof(trav_sim_params, relax_max_s),
                     offsetof(trav_sim_params, relax_speed_mps),
                     offsetof(trav_sim_params, relax_hold_s),
                     offsetof(trav_sim_params, overturn_tilt_rad),
                     offsetof(trav_sim_params, max_speed_mps)};
    for (size_t k = 0; k < sizeof offs / sizeof offs[0]; k++)
        for (int b = 0; b < N_BAD; b++) {
            trav_sim_params p = trav_sim_params_default();
            *(double *)((char *)&p + offs[k]) = BAD[b];
            assert_int_equal(trav_sim_params_check(&p, &err), TRAV_E_INVALID);
        }
    trav_sim_params p = trav_sim_params_default();
    p.substeps = 0;
    assert_int_equal(trav_sim_params_check(&p, &err), TRAV_E_INVALID);
    p = trav_sim_params_default();
    p.solver_iterations = -1;
    assert_int_equal(trav_sim_params_check(&p, &err), TRAV_E_INVALID);
    /* collect / truth / drive parameters with NaN fail before any simulation */
    trav_grid g = {201, 201, 0.2, 0, 40};
    trav_hmap *hm;
    assert_int_equal(trav_hmap_create(&g, NULL, &hm, NULL), TRAV_OK);
    trav_vehicle v;
    trav_vehicle_default(&v);
    trav_collect_params cp = trav_collect_params_default();
    cp.duration_s = NAN;
    assert_int_equal(trav_sim_collect(hm, &v, &cp, drop_records, NULL, NULL, NULL, NULL, &err),
                     TRAV_E_INVALID);
    cp = trav_collect_params_default();
    cp.speed_max_mps = INFINITY;
    assert_int_equal(trav_sim_collect(hm, &v, &cp, drop_records, NULL, NULL, NULL, NULL, &err),
                     TRAV_E_INVALID);
    trav_truth_params tp = trav_truth_params_default();
    tp.heading_rad = NAN;
    float L[4], E[4], A[4];
    assert_int_equal(trav_sim_truth(hm, &v, &tp, L, E, A, 4, NULL, NULL, &err), TRAV_E_INVALID);
    tp = trav_truth_params_default();
    tp.spacing_m = NAN;
    assert_int_not_equal(trav_sim_truth(hm, &v, &tp, L, E, A, 4, NULL, NULL, &err), TRAV_OK);
    trav_drive_params dp = trav_drive_params_default();
    double xy[4] = {10, 10, NAN, 20};
    int reached;
    /* the path is checked by the simulation itself (without Bullet: unsupported) */
    assert_int_equal(trav_sim_drive(hm, &v, &dp, xy, 2, drop_row, NULL, &reached, &err),
                     trav_has_feature("bullet") ? TRAV_E_NONFINITE : TRAV_E_UNSUPPORTED);
    dp.lookahead_m = NAN;
    xy[2] = 20;
    assert_int_equal(trav_sim_drive(hm, &v, &dp, xy, 2, drop_row, NULL, &reached, &err),
                     TRAV_E_INVALID);
    trav_hmap_destroy(hm);
}

/* ---- vehicle ---- */

static void test_vehicle_bad_values(void **state)
{
    (void)state;
    const char *bad[] = {
        "[wheel]\nradius_m = nan\n",      "[wheel]\nradius_m = inf\n",
        "[wheel]\nradius_m = -inf\n",     "[wheel]\nradius_m = 0.7x\n",
        "[wheel]\nradius_m = 1e999\n",    "[wheel]\nradius_m = 0x1p-1\nslices = 2.5\n",
        "[wheel]\nslices = 1e300\n",      "[wheel]\nslices = nan\n",
        "[front_frame]\ncom_m = 1, 2\n",  "[front_frame]\ncom_m = 1, 2, nan\n",
        "[front_frame]\ncom_m = 1, 2, 3, 4\n",
        "[chassis]\nfront_spheres = 0, 0, 0, nan\n",
        "[chassis]\nfront_spheres = 0, 0, 0, 0\n",
        "[chassis]\nfront_spheres = 1e300, 0, 0, 0.1\n",
        "[wheel\nradius_m = 0.7\n",       "radius_m\n",
        "[wheel]\nradius_m =\n",          "[wheel]\n = 3\n",
        "[geometry]\nlength_m = 1e-400\n",
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        trav_vehicle v;
        trav_error err;
        trav_error_clear(&err);
        trav_status st = trav_vehicle_parse(bad[k], "t.ini", &v, &err);
        if (st == TRAV_OK)
            fail_msg("accepted: %s", bad[k]);
        assert_non_null(strstr(err.msg, "t.ini"));
    }
    /* a long line, a huge name, a sphere list beyond the maximum */
    char *big = malloc(20000);
    memset(big, 'a', 19999);
    big[19999] = 0;
    memcpy(big, "name = ", 7);
    trav_vehicle v;
    trav_error err;
    assert_int_not_equal(trav_vehicle_parse(big, NULL, &v, &err), TRAV_OK);
    size_t n = (size_t)sprintf(big, "[chassis]\nfront_spheres = ");
    for (int k = 0; k < TRAV_VEHICLE_MAX_SPHERES + 1; k++)
        n += (size_t)sprintf(big + n, "0, 0, 1, 0.1; ");
    assert_int_not_equal(trav_vehicle_parse(big, NULL, &v, &err), TRAV_OK);
    free(big);
    trav_vehicle_default(&v);
    v.front_mass_kg = NAN;
    assert_int_equal(trav_vehicle_check(&v, &err), TRAV_E_INVALID);
    trav_vehicle_default(&v);
    v.tyre_rays = 1 << 30;
    assert_int_equal(trav_vehicle_check(&v, &err), TRAV_E_INVALID);
    trav_vehicle_default(&v);
    v.n_front_spheres = -1;
    assert_int_equal(trav_vehicle_check(&v, &err), TRAV_E_INVALID);
    assert_int_equal(trav_vehicle_load("/nonexistent/v.ini", &v, &err), TRAV_E_IO);
    assert_non_null(strstr(err.msg, "/nonexistent/v.ini"));
    assert_int_equal(trav_vehicle_load(".", &v, &err), TRAV_E_IO);
    assert_non_null(strstr(err.msg, "directory"));
}

/* Random mutations of the canonical text: truncations, byte flips, inserted
 * bytes.  Every result is a status; an accepted vehicle passes the check. */
static void test_vehicle_fuzz(void **state)
{
    (void)state;
    trav_vehicle v0;
    trav_vehicle_default(&v0);
    size_t need = 0;
    trav_vehicle_to_ini(&v0, NULL, 0, &need);
    char *text = malloc(need + 1);
    assert_int_equal(trav_vehicle_to_ini(&v0, text, need + 1, NULL), TRAV_OK);
    char *m = malloc(need + 64);
    int accepted = 0;
    for (int it = 0; it < 3000; it++) {
        size_t n = need;
        memcpy(m, text, n);
        int kind = (int)(rnd() % 3);
        if (kind == 0) {
            n = rnd() % (need + 1);
        } else {
            int flips = 1 + (int)(rnd() % 4);
            for (int f = 0; f < flips; f++) {
                size_t at = rnd() % n;
                m[at] = kind == 1 ? (char)(m[at] ^ (1 << (rnd() % 8))) : "=,;[]#.-e\n 9"[rnd() % 12];
            }
        }
        m[n] = 0;
        trav_vehicle v;
        trav_error err;
        trav_error_clear(&err);
        trav_status st = trav_vehicle_parse(m, "fuzz", &v, &err);
        if (st == TRAV_OK) {
            accepted++;
            assert_int_equal(trav_vehicle_check(&v, NULL), TRAV_OK);
        } else {
            assert_true(st < 0);
            assert_true(err.msg[0] != '\0');
        }
    }
    assert_true(accepted > 0);
    free(m);
    free(text);
}

/* ---- dataset ---- */

static char tmpdir[256];

static int setup_tmp(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/trav_robust_XXXXXX");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static int teardown_tmp(void **state)
{
    (void)state;
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

static unsigned char *slurp(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long s = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *b = malloc((size_t)s + 1);
    *n = fread(b, 1, (size_t)s, f);
    fclose(f);
    return b;
}

static void spit(const char *path, const unsigned char *b, size_t n)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(b, 1, n, f), n);
    assert_int_equal(fclose(f), 0);
}

/* Open and read everything; the reader must not crash and must give back no
 * more records than were written. */
static void read_all(const char *path, unsigned flags, uint64_t written)
{
    trav_dataset_reader *r = NULL;
    trav_error err;
    trav_error_clear(&err);
    trav_status st = trav_dataset_reader_open(path, flags, &r, &err);
    if (st != TRAV_OK) {
        assert_null(r);
        assert_true(err.msg[0] != '\0');
        return;
    }
    uint64_t n = trav_dataset_reader_count(r);
    assert_true(n <= written);
    trav_dataset_record *recs = malloc((size_t)(n ? n : 1) * sizeof *recs);
    st = trav_dataset_reader_read(r, 0, (size_t)n, recs, &err);
    if (st == TRAV_OK)
        for (uint64_t i = 0; i < n; i++)
            assert_true(isfinite(recs[i].x_m) || isnan(recs[i].x_m));
    /* a read past the end is a range error, not a crash */
    assert_int_equal(trav_dataset_reader_read(r, n, 1, recs, &err), TRAV_E_RANGE);
    assert_int_equal(trav_dataset_reader_read(r, UINT64_MAX, 2, recs, &err), TRAV_E_RANGE);
    (void)trav_dataset_reader_damage_text(r);
    free(recs);
    trav_dataset_reader_close(r);
}

static void test_dataset_fuzz(void **state)
{
    (void)state;
    char path[512], mpath[512];
    snprintf(path, sizeof path, "%s/d.trd", tmpdir);
    snprintf(mpath, sizeof mpath, "%s/m.trd", tmpdir);
    trav_dataset_writer *w;
    trav_error err;
    assert_int_equal(trav_dataset_writer_open(path, "a=1\nb=x\\ny", 0, &w, &err), TRAV_OK);
    assert_int_equal(trav_dataset_writer_set_chunk(w, 97, 1, &err), TRAV_OK);
    enum { N = 700 };
    trav_dataset_record recs[N];
    memset(recs, 0, sizeof recs);
    for (int i = 0; i < N; i++) {
        recs[i].x_m = i;
        recs[i].L = 0.5;
        recs[i].spawn_id = i / 50;
    }
    assert_int_equal(trav_dataset_writer_append(w, recs, N, &err), TRAV_OK);
    /* NaN records are refused whole */
    trav_dataset_record bad = recs[0];
    bad.E = NAN;
    assert_int_equal(trav_dataset_writer_append(w, &bad, 1, &err), TRAV_E_NONFINITE);
    assert_int_equal(trav_dataset_writer_close(w, &err), TRAV_OK);
    size_t n = 0;
    unsigned char *orig = slurp(path, &n);
    assert_non_null(orig);
    read_all(path, 0, N);
    unsigned char *m = malloc(n + 16);
    /* every truncation length near the header and some through the chunks */
    for (size_t cut = 0; cut < n; cut += cut < 200 ? 1 : 211) {
        spit(mpath, orig, cut);
        read_all(mpath, 0, N);
        read_all(mpath, TRAV_DATASET_STRICT, N);
    }
    /* random bit flips and byte overwrites */
    for (int it = 0; it < 400; it++) {
        memcpy(m, orig, n);
        int flips = 1 + (int)(rnd() % 6);
        for (int f = 0; f < flips; f++) {
            size_t at = rnd() % n;
            if (rnd() & 1)
                m[at] ^= (unsigned char)(1u << (rnd() % 8));
            else
                m[at] = (unsigned char)rnd();
        }
        spit(mpath, m, n);
        read_all(mpath, it & 1 ? TRAV_DATASET_STRICT : 0, N);
    }
    /* a directory, an empty file, a missing file */
    trav_dataset_reader *r = (trav_dataset_reader *)1;
    assert_int_equal(trav_dataset_reader_open(tmpdir, 0, &r, &err), TRAV_E_IO);
    assert_null(r);
    spit(mpath, orig, 0);
    assert_int_equal(trav_dataset_reader_open(mpath, 0, &r, &err), TRAV_E_FORMAT);
    assert_non_null(strstr(err.msg, "empty"));
    assert_int_equal(trav_dataset_reader_open("/nonexistent/x.trd", 0, &r, &err), TRAV_E_IO);
    assert_non_null(strstr(err.msg, "/nonexistent/x.trd"));
    /* absurd thread counts are clamped, not obeyed */
    assert_int_equal(trav_dataset_reader_open(path, 0, &r, &err), TRAV_OK);
    trav_dataset_reader_set_threads(r, 1 << 30);
    trav_dataset_record *all = malloc(N * sizeof *all);
    assert_int_equal(trav_dataset_reader_read(r, 0, N, all, &err), TRAV_OK);
    assert_int_equal(memcmp(all, recs, sizeof recs), 0);
    free(all);
    trav_dataset_reader_close(r);
    /* writers: bad header keys, control bytes, a missing directory -- and no
     * file left behind */
    const char *bad_headers[] = {"novalue", "=x", "a b=1", "a=1\na=2", "k=\x01"};
    for (size_t k = 0; k < sizeof bad_headers / sizeof bad_headers[0]; k++) {
        char p2[600];
        snprintf(p2, sizeof p2, "%s/h%zu.trd", tmpdir, k);
        w = (trav_dataset_writer *)1;
        assert_int_equal(trav_dataset_writer_open(p2, bad_headers[k], 0, &w, &err), TRAV_E_INVALID);
        assert_null(w);
        assert_int_not_equal(access(p2, F_OK), 0);
    }
    assert_int_equal(trav_dataset_writer_open("/nonexistent/x.trd", "", 0, &w, &err), TRAV_E_IO);
    assert_int_equal(trav_dataset_writer_open(path, "", 0, &w, &err), TRAV_OK);
    assert_int_equal(trav_dataset_writer_set_chunk(w, 0, 1, &err), TRAV_E_INVALID);
    assert_int_equal(trav_dataset_writer_set_chunk(w, 10, 42, &err), TRAV_E_INVALID);
    trav_dataset_writer_set_threads(w, 1 << 30);
    assert_int_equal(trav_dataset_writer_append(w, recs, N, &err), TRAV_OK);
    assert_int_equal(trav_dataset_writer_close(w, &err), TRAV_OK);
    read_all(path, TRAV_DATASET_STRICT, N);
    free(m);
    free(orig);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_grid_nonfinite),
        cmocka_unit_test(test_sample_grid_absurd),
        cmocka_unit_test(test_patch_nonfinite),
        cmocka_unit_test(test_measure_params_nonfinite),
        cmocka_unit_test(test_terrain_params_nonfinite),
        cmocka_unit_test(test_terrain_tiny_wavelength),
        cmocka_unit_test(test_terrain_feature_count),
        cmocka_unit_test(test_synthetic_tiny_width),
        cmocka_unit_test(test_synthetic_nonfinite),
        cmocka_unit_test(test_resample_bad),
        cmocka_unit_test(test_plan_nonfinite),
        cmocka_unit_test(test_plan_huge_turn_radius),
        cmocka_unit_test(test_plan_huge_weights),
        cmocka_unit_test(test_path_evaluate_other_maps),
        cmocka_unit_test(test_image_bad),
        cmocka_unit_test(test_colorscale_uniform_huge),
        cmocka_unit_test(test_render3d_bad),
        cmocka_unit_test(test_sim_params_nonfinite),
        cmocka_unit_test(test_vehicle_bad_values),
        cmocka_unit_test(test_vehicle_fuzz),
        cmocka_unit_test(test_dataset_fuzz),
    };
    return cmocka_run_group_tests(tests, setup_tmp, teardown_tmp);
}
