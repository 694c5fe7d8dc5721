/* Uncertainty maps from an ensemble (trav_sweep_run_spread): the spread equals
 * the standard deviation of the members' own sweeps, is zero for identical
 * members, scales, keeps the sweep's NaNs, does not depend on the thread
 * count, and bad arguments are refused. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <trav.h>

typedef struct {
    trav_cnn *a, *b;
    trav_hmap *hm;
    trav_grid pts;
    trav_sweep_params p;
    size_t n;
} fixture;

static int setup(void **state)
{
    fixture *fx = calloc(1, sizeof *fx);
    trav_error err;
    if (trav_cnn_load("tests/data/cnn/golden.trvw", &fx->a, &err) ||
        trav_cnn_load("weights/trav-default.trvw", &fx->b, &err))
        return -1;
    trav_synth_params sp = trav_synth_params_default(TRAV_SYNTH_DITCH);
    sp.size_m = 24;
    sp.cell_m = 0.2;
    if (trav_terrain_synthetic(TRAV_SYNTH_DITCH, &sp, &fx->hm, &err))
        return -1;
    if (trav_hmap_sample_grid(fx->hm, 1.5, &fx->pts, &err))
        return -1;
    fx->p = trav_sweep_params_default();
    static const double speeds[2] = {0.5, 1.3};
    fx->p.n_speeds = 2;
    fx->p.speeds_mps = speeds;
    fx->n = trav_sweep_out_size(&fx->pts, &fx->p);
    *state = fx;
    return 0;
}

static int teardown(void **state)
{
    fixture *fx = *state;
    trav_cnn_destroy(fx->a);
    trav_cnn_destroy(fx->b);
    trav_hmap_destroy(fx->hm);
    free(fx);
    return 0;
}

static void test_two_members(void **state)
{
    fixture *fx = *state;
    float *ya = malloc(fx->n * sizeof *ya), *yb = malloc(fx->n * sizeof *yb), *s = malloc(fx->n * sizeof *s);
    assert_int_equal(trav_sweep_run(fx->a, fx->hm, &fx->pts, &fx->p, ya, fx->n, NULL, NULL), TRAV_OK);
    assert_int_equal(trav_sweep_run(fx->b, fx->hm, &fx->pts, &fx->p, yb, fx->n, NULL, NULL), TRAV_OK);
    const trav_cnn *m[2] = {fx->a, fx->b};
    trav_sweep_stats st;
    assert_int_equal(trav_sweep_run_spread(m, 2, fx->hm, &fx->pts, &fx->p, NULL, NULL, s, fx->n, &st, NULL),
                     TRAV_OK);
    size_t nan = 0, nonzero = 0;
    for (size_t i = 0; i < fx->n; i++) {
        if (isnan(ya[i])) {
            assert_true(isnan(s[i]));
            nan++;
            continue;
        }
        /* two members: the sample std is |a - b| / sqrt 2, capped at 0.5 */
        assert_true(fabs(s[i] - fmin(fabs(ya[i] - yb[i]) / sqrt(2.0), TRAV_SWEEP_STD_MAX)) < 1e-6);
        nonzero += s[i] > 1e-4;
    }
    assert_true(nan > 0 && nonzero > fx->n / 4); /* the rim is NaN; the two networks differ */
    assert_int_equal(st.n_poses, (size_t)fx->pts.nx * fx->pts.ny * 8);
    /* the caller's own maps of members[0] give the same spread, bit for bit */
    float *sf = malloc(fx->n * sizeof *sf);
    trav_sweep_stats stf;
    assert_int_equal(trav_sweep_run_spread(m, 2, fx->hm, &fx->pts, &fx->p, NULL, ya, sf, fx->n, &stf, NULL),
                     TRAV_OK);
    assert_memory_equal(s, sf, fx->n * sizeof *s);
    assert_int_equal(stf.n_poses, st.n_poses);
    free(sf);
    /* scaled per measure: [speed][heading][measure][ny][nx] */
    const double sc[3] = {2, 3, 4};
    float *s2 = malloc(fx->n * sizeof *s2);
    assert_int_equal(trav_sweep_run_spread(m, 2, fx->hm, &fx->pts, &fx->p, sc, NULL, s2, fx->n, NULL, NULL),
                     TRAV_OK);
    size_t plane = (size_t)fx->pts.nx * fx->pts.ny;
    for (size_t i = 0; i < fx->n; i++)
        if (!isnan(s[i]))
            assert_true(s[i] >= TRAV_SWEEP_STD_MAX - 1e-6 ||
                        fabs(s2[i] - fmin(sc[(i / plane) % 3] * s[i], TRAV_SWEEP_STD_MAX)) <= 1e-6 * (1 + s2[i]));
    /* identical members: no spread */
    const trav_cnn *same[3] = {fx->a, fx->a, fx->a};
    assert_int_equal(trav_sweep_run_spread(same, 3, fx->hm, &fx->pts, &fx->p, NULL, NULL, s2, fx->n, NULL, NULL),
                     TRAV_OK);
    for (size_t i = 0; i < fx->n; i++)
        assert_true(isnan(s2[i]) ? isnan(ya[i]) : s2[i] == 0.0f);
    /* the thread count changes nothing */
    trav_sweep_params p1 = fx->p, p3 = fx->p;
    p1.n_threads = 1;
    p3.n_threads = 3;
    assert_int_equal(trav_sweep_run_spread(m, 2, fx->hm, &fx->pts, &p1, NULL, NULL, s2, fx->n, NULL, NULL), TRAV_OK);
    float *s3 = malloc(fx->n * sizeof *s3);
    assert_int_equal(trav_sweep_run_spread(m, 2, fx->hm, &fx->pts, &p3, NULL, NULL, s3, fx->n, NULL, NULL), TRAV_OK);
    for (size_t i = 0; i < fx->n; i++)
        assert_true((isnan(s2[i]) && isnan(s3[i])) || s2[i] == s3[i]);
    free(ya); free(yb); free(s); free(s2); free(s3);
}

static void test_refused(void **state)
{
    fixture *fx = *state;
    float *s = malloc(fx->n * sizeof *s);
    trav_error err;
    const trav_cnn *one[1] = {fx->a}, *withnull[2] = {fx->a, NULL}, *m[2] = {fx->a, fx->b};
    assert_int_equal(trav_sweep_run_spread(one, 1, fx->hm, &fx->pts, &fx->p, NULL, NULL, s, fx->n, NULL, &err),
                     TRAV_E_INVALID);
    assert_int_equal(trav_sweep_run_spread(withnull, 2, fx->hm, &fx->pts, &fx->p, NULL, NULL, s, fx->n, NULL, &err),
                     TRAV_E_INVALID);
    const double bad[3] = {1, NAN, 1};
    assert_int_equal(trav_sweep_run_spread(m, 2, fx->hm, &fx->pts, &fx->p, bad, NULL, s, fx->n, NULL, &err),
                     TRAV_E_INVALID);
    assert_int_equal(trav_sweep_run_spread(m, 2, fx->hm, &fx->pts, &fx->p, NULL, NULL, s, fx->n - 1, NULL, &err),
                     TRAV_E_BUFSIZE);
    assert_int_equal(trav_sweep_run_spread(NULL, 2, fx->hm, &fx->pts, &fx->p, NULL, NULL, s, fx->n, NULL, &err),
                     TRAV_E_INVALID);
    free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_two_members),
        cmocka_unit_test(test_refused),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
