/* Planner: costs, detours, heading dependence, A* = Dijkstra, turning radius,
 * statistics, failures. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <trav.h>
#include <trav/plan.h>

typedef struct {
    trav_plan_maps m;
    float *L, *E, *A;
    int n;
} maps_t;

/* n x n points, 1 m spacing, NW point at (0, n-1): point (i, j) is at (i, n-1-j). */
static maps_t *maps_new(int n, float L, float E, float A)
{
    maps_t *t = calloc(1, sizeof *t);
    size_t sz = (size_t)8 * n * n;
    t->L = malloc(sz * sizeof(float));
    t->E = malloc(sz * sizeof(float));
    t->A = malloc(sz * sizeof(float));
    for (size_t k = 0; k < sz; k++) {
        t->L[k] = L;
        t->E[k] = E;
        t->A[k] = A;
    }
    t->n = n;
    t->m = (trav_plan_maps){{n, n, 1.0, 0.0, n - 1.0}, t->L, t->E, t->A, 1.0, 0};
    return t;
}

static void maps_free(maps_t *t)
{
    free(t->L); free(t->E); free(t->A); free(t);
}

static size_t at(maps_t *t, int k, int i, int j) { return (size_t)k * t->n * t->n + (size_t)j * t->n + i; }

static void test_uniform_straight(void **state)
{
    (void)state;
    maps_t *t = maps_new(21, 1.0f, 0.1f, 0.0f);
    trav_plan_params p = trav_plan_params_default();
    trav_path *path;
    assert_int_equal(trav_plan_run(&t->m, &p, 0, 10, 20, 10, &path, NULL), TRAV_OK);
    const trav_path_stats *s = trav_path_get_stats(path);
    assert_int_equal(trav_path_size(path), 21);
    assert_float_equal(s->total_cost, 20 * 0.1, 1e-6); /* c = E~/L~ + A = 0.1 */
    assert_float_equal(s->length_m, 20.0, 1e-9);
    assert_float_equal(s->time_s, 20.0, 1e-9);               /* 20 m at 1 m/s, L = 1 */
    assert_float_equal(s->energy_j, 0.1 * 700e3 * 20.0, 1e-3); /* E E0 l */
    assert_float_equal(s->max_cost, 0.1, 1e-6);
    assert_float_equal(s->min_L, 1.0, 0);
    const trav_path_point *pts = trav_path_points(path);
    for (size_t q = 0; q < 21; q++) {
        assert_float_equal(pts[q].y_m, 10.0, 1e-12);
        assert_int_equal(pts[q].heading, 0);
    }
    trav_path_destroy(path);
    /* diagonal: cost 0.1 * 20 sqrt 2 */
    assert_int_equal(trav_plan_run(&t->m, &p, 0, 0, 20, 20, &path, NULL), TRAV_OK);
    assert_float_equal(trav_path_get_stats(path)->total_cost, 0.1 * 20 * sqrt(2.0), 1e-6);
    assert_int_equal(trav_path_points(path)[1].heading, 1); /* north-east */
    trav_path_destroy(path);
    maps_free(t);
}

static void test_cost_kinds(void **state)
{
    (void)state;
    maps_t *t = maps_new(11, 0.5f, 0.4f, 0.2f);
    trav_plan_params p = trav_plan_params_default();
    trav_path *path;
    assert_int_equal(trav_plan_run(&t->m, &p, 0, 5, 10, 5, &path, NULL), TRAV_OK);
    assert_float_equal(trav_path_get_stats(path)->total_cost, 10 * (0.4 / 0.5 + 0.2), 1e-5);
    trav_path_destroy(path);
    p.cost = TRAV_COST_LOCOMOTION;
    assert_int_equal(trav_plan_run(&t->m, &p, 0, 5, 10, 5, &path, NULL), TRAV_OK);
    assert_float_equal(trav_path_get_stats(path)->total_cost, 10 * (1 / 0.5), 1e-5);
    assert_float_equal(trav_path_get_stats(path)->time_s, 10 / 0.5, 1e-6);
    trav_path_destroy(path);
    p.cost = TRAV_COST_WEIGHTED;
    p.w_time = 2;
    p.w_energy = 3;
    p.w_wear = 5;
    assert_int_equal(trav_plan_run(&t->m, &p, 0, 5, 10, 5, &path, NULL), TRAV_OK);
    assert_float_equal(trav_path_get_stats(path)->total_cost, 10 * (2 / 0.5 + 3 * 0.4 + 5 * 0.2), 1e-4);
    trav_path_destroy(path);
    /* clipping: L = 0 behaves as 0.1, E = 0 as 0.1 */
    maps_t *z = maps_new(11, 0.0f, 0.0f, 0.0f);
    p = trav_plan_params_default();
    assert_int_equal(trav_plan_run(&z->m, &p, 0, 5, 10, 5, &path, NULL), TRAV_OK);
    assert_float_equal(trav_path_get_stats(path)->total_cost, 10 * (0.1 / 0.1), 1e-5);
    trav_path_destroy(path);
    maps_free(z);
    maps_free(t);
}

static void test_detour_and_gap(void **state)
{
    (void)state;
    /* A NaN wall at x = 10 with a gap at y = 2: the path goes through it. */
    maps_t *t = maps_new(21, 1.0f, 0.1f, 0.0f);
    for (int k = 0; k < 8; k++)
        for (int j = 0; j < 21; j++)
            if (20 - j != 2)
                t->L[at(t, k, 10, j)] = NAN;
    trav_plan_params p = trav_plan_params_default();
    trav_path *path;
    assert_int_equal(trav_plan_run(&t->m, &p, 0, 18, 20, 18, &path, NULL), TRAV_OK);
    int through = 0;
    for (size_t q = 0; q < trav_path_size(path); q++) {
        const trav_path_point *pt = &trav_path_points(path)[q];
        assert_true(isfinite(pt->L));
        if (pt->x_m == 10.0) { through = 1; assert_float_equal(pt->y_m, 2.0, 1e-12); }
    }
    assert_true(through);
    trav_path_destroy(path);
    /* close the gap: unreachable */
    for (int k = 0; k < 8; k++)
        t->L[at(t, k, 10, 18)] = NAN;
    trav_error err;
    assert_int_equal(trav_plan_run(&t->m, &p, 0, 18, 20, 18, &path, &err), TRAV_E_UNREACHABLE);
    assert_null(path);
    assert_non_null(strstr(err.msg, "unreachable"));
    maps_free(t);
}

static void test_heading_dependence(void **state)
{
    (void)state;
    /* Going east is hopeless in the middle band (a slope too steep to climb
     * eastward) but fine westward: the eastward trip detours, the westward
     * one goes straight. */
    maps_t *t = maps_new(31, 1.0f, 0.1f, 0.0f);
    for (int j = 0; j < 31; j++)
        for (int i = 12; i <= 18; i++)
            if (j >= 5) /* the band leaves a passage in rows 0..4 (north) */
                for (int k = 0; k < 8; k++)
                    if (k == 0 || k == 1 || k == 7) t->L[at(t, k, i, j)] = 0.0f;
    trav_plan_params p = trav_plan_params_default();
    trav_path *east, *west;
    assert_int_equal(trav_plan_run(&t->m, &p, 0, 10, 30, 10, &east, NULL), TRAV_OK);
    assert_int_equal(trav_plan_run(&t->m, &p, 30, 10, 0, 10, &west, NULL), TRAV_OK);
    double max_y = 0;
    for (size_t q = 0; q < trav_path_size(east); q++)
        max_y = fmax(max_y, trav_path_points(east)[q].y_m);
    assert_true(max_y >= 26.0); /* went north around the band */
    assert_float_equal(trav_path_get_stats(west)->total_cost, 3.0, 1e-5);
    assert_true(trav_path_get_stats(east)->total_cost > 3.0);
    assert_true(trav_path_get_stats(east)->min_L > 0.5);
    trav_path_destroy(east);
    trav_path_destroy(west);
    maps_free(t);
}

static void test_astar_matches_dijkstra(void **state)
{
    (void)state;
    maps_t *t = maps_new(61, 1.0f, 0.1f, 0.0f);
    uint64_t r = 7;
    for (size_t k = 0; k < (size_t)8 * 61 * 61; k++) {
        r = r * 6364136223846793005ull + 1442695040888963407ull;
        double a = (r >> 11) * 0x1.0p-53;
        r = r * 6364136223846793005ull + 1442695040888963407ull;
        double b = (r >> 11) * 0x1.0p-53;
        t->L[k] = (float)(a * a > 0.9 ? 0.05 : 0.3 + 0.7 * a);
        t->E[k] = (float)(b * 0.8);
        t->A[k] = (float)(0.3 * a * b);
        if (a < 0.02) t->L[k] = NAN;
    }
    const trav_cost_kind kinds[3] = {TRAV_COST_PAPER, TRAV_COST_LOCOMOTION, TRAV_COST_WEIGHTED};
    for (int c = 0; c < 3; c++) {
        trav_plan_params p = trav_plan_params_default();
        p.cost = kinds[c];
        trav_path *d, *a;
        assert_int_equal(trav_plan_run(&t->m, &p, 0.2, 0.3, 59.7, 59.9, &d, NULL), TRAV_OK);
        p.astar = 1;
        assert_int_equal(trav_plan_run(&t->m, &p, 0.2, 0.3, 59.7, 59.9, &a, NULL), TRAV_OK);
        assert_float_equal(trav_path_get_stats(a)->total_cost, trav_path_get_stats(d)->total_cost,
                           1e-9 * trav_path_get_stats(d)->total_cost);
        assert_true(trav_path_get_stats(a)->expanded <= trav_path_get_stats(d)->expanded);
        /* the reported cost equals the re-evaluated cost of the returned path */
        trav_path_stats ev;
        assert_int_equal(trav_path_evaluate(&t->m, &p, d, &ev, NULL), TRAV_OK);
        assert_float_equal(ev.total_cost, trav_path_get_stats(d)->total_cost, 1e-4);
        trav_path_destroy(d);
        trav_path_destroy(a);
    }
    maps_free(t);
}

static void test_turn_radius(void **state)
{
    (void)state;
    /* Cheap diagonal-free corridor forcing turns: with a turning radius the
     * path never turns twice within n_min steps and costs at least as much. */
    maps_t *t = maps_new(41, 1.0f, 0.1f, 0.0f);
    uint64_t r = 99;
    for (size_t k = 0; k < (size_t)8 * 41 * 41; k++) {
        r = r * 6364136223846793005ull + 1442695040888963407ull;
        double a = (r >> 11) * 0x1.0p-53;
        t->L[k] = (float)(0.2 + 0.8 * a);
    }
    trav_plan_params p = trav_plan_params_default();
    trav_path *grid, *ha;
    assert_int_equal(trav_plan_run(&t->m, &p, 0, 0, 40, 30, &grid, NULL), TRAV_OK);
    p.turn_radius_m = 6.0; /* n_min = ceil(2 * 6 * tan(22.5 deg)) = 5 */
    assert_int_equal(trav_plan_run(&t->m, &p, 0, 0, 40, 30, &ha, NULL), TRAV_OK);
    assert_true(trav_path_get_stats(ha)->total_cost >= trav_path_get_stats(grid)->total_cost - 1e-9);
    const trav_path_point *pts = trav_path_points(ha);
    size_t n = trav_path_size(ha);
    int since = 1000, last = pts[1].heading;
    for (size_t q = 2; q < n; q++) {
        int d = pts[q].heading;
        if (d != last) {
            int turn = (d - last + 8) % 8;
            assert_true(turn == 1 || turn == 7); /* 45 degrees at a time */
            assert_true(since >= 5);
            since = 1;
        } else {
            since++;
        }
        last = d;
    }
    assert_true(trav_path_get_stats(grid)->n_turns > trav_path_get_stats(ha)->n_turns);
    trav_path_destroy(grid);
    trav_path_destroy(ha);
    maps_free(t);
}

static void test_bad_input(void **state)
{
    (void)state;
    maps_t *t = maps_new(11, 1.0f, 0.1f, 0.0f);
    trav_plan_params p = trav_plan_params_default();
    trav_path *path;
    trav_error err;
    assert_int_equal(trav_plan_run(&t->m, &p, -3, 5, 10, 5, &path, &err), TRAV_E_RANGE);
    assert_non_null(strstr(err.msg, "start"));
    assert_int_equal(trav_plan_run(&t->m, &p, 0, 5, 10, 50, &path, &err), TRAV_E_RANGE);
    assert_non_null(strstr(err.msg, "goal"));
    assert_int_equal(trav_plan_run(&t->m, &p, NAN, 5, 10, 5, &path, &err), TRAV_E_RANGE);
    for (int k = 0; k < 8; k++) t->E[at(t, k, 10, 5)] = NAN;
    assert_int_equal(trav_plan_run(&t->m, &p, 0, 5, 10, 5, &path, &err), TRAV_E_NONFINITE);
    assert_non_null(strstr(err.msg, "goal"));
    p.cost = 42;
    assert_int_equal(trav_plan_run(&t->m, &p, 0, 5, 9, 5, &path, &err), TRAV_E_INVALID);
    p = trav_plan_params_default();
    p.cost = TRAV_COST_WEIGHTED;
    p.w_time = p.w_energy = p.w_wear = 0;
    assert_int_equal(trav_plan_run(&t->m, &p, 0, 5, 9, 5, &path, &err), TRAV_E_INVALID);
    p = trav_plan_params_default();
    p.turn_radius_m = -1;
    assert_int_equal(trav_plan_run(&t->m, &p, 0, 5, 9, 5, &path, &err), TRAV_E_INVALID);
    p = trav_plan_params_default();
    t->m.speed_mps = 0;
    assert_int_equal(trav_plan_run(&t->m, &p, 0, 5, 9, 5, &path, &err), TRAV_E_INVALID);
    t->m.speed_mps = 1;
    /* start = goal: a one-point path */
    assert_int_equal(trav_plan_run(&t->m, &p, 3, 3, 3.2, 2.9, &path, &err), TRAV_OK);
    assert_int_equal(trav_path_size(path), 1);
    assert_float_equal(trav_path_get_stats(path)->total_cost, 0.0, 0);
    trav_path_destroy(path);
    trav_path_destroy(NULL);
    maps_free(t);
}

/* Brute force on tiny grids: the optimum by Bellman-Ford relaxation over every
 * state (a second, independent search) against Dijkstra, A* and the heading-
 * aware planner, on random maps with holes.  The rules are the header's: a move
 * in direction k costs u_k (c_k(p) + c_k(q)) / 2, c = E~/L~ + A with L, E
 * clipped to [0.1, 1]; heading-aware: straight or a 45-degree turn, a turn
 * only after n_min straight steps (the start counts as a finished run). */
#define BF_N 5
static double bf_c(const maps_t *t, int k, int i, int j)
{
    size_t q = (size_t)k * t->n * t->n + (size_t)j * t->n + i;
    double L = t->L[q], E = t->E[q], A = t->A[q];
    if (!isfinite(L) || !isfinite(E) || !isfinite(A)) return NAN;
    L = L < 0.1 ? 0.1 : L > 1 ? 1 : L;
    E = E < 0.1 ? 0.1 : E > 1 ? 1 : E;
    return E / L + A;
}

static double bruteforce(const maps_t *t, int si, int sj, int gi, int gj, int nmin)
{
    static const int di[8] = {1, 1, 0, -1, -1, -1, 0, 1}, dj[8] = {0, -1, -1, -1, 0, 1, 1, 1};
    const int n = t->n, nr = nmin + 1, ns = n * n * 8 * nr; /* state (i, j, heading, run) */
    double *g = malloc((size_t)ns * sizeof *g);
    for (int q = 0; q < ns; q++) g[q] = INFINITY;
#define ST(i, j, k, r) ((((j) * n + (i)) * 8 + (k)) * nr + (r))
    for (int k = 0; k < 8; k++) g[ST(si, sj, k, nmin)] = 0;
    for (int changed = 1; changed;) {
        changed = 0;
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++)
                for (int k = 0; k < 8; k++)
                    for (int r = 0; r < nr; r++) {
                        double g0 = g[ST(i, j, k, r)];
                        if (!isfinite(g0)) continue;
                        for (int d = 0; d < 8; d++) {
                            int nr2;
                            if (nmin == 0) nr2 = 0;                    /* grid planner */
                            else if (d == k) nr2 = r + 1 > nmin ? nmin : r + 1;
                            else if ((d == (k + 1) % 8 || d == (k + 7) % 8) && r >= nmin) nr2 = 1;
                            else continue;
                            int i2 = i + di[d], j2 = j + dj[d];
                            if (i2 < 0 || j2 < 0 || i2 >= n || j2 >= n) continue;
                            double c = (d % 2 ? sqrt(2.0) : 1.0) * 0.5 * (bf_c(t, d, i, j) + bf_c(t, d, i2, j2));
                            if (!isfinite(c)) continue;
                            int s2 = ST(i2, j2, nmin == 0 ? 0 : d, nr2);
                            if (g0 + c < g[s2] - 1e-12) { g[s2] = g0 + c; changed = 1; }
                        }
                    }
    }
    double best = INFINITY;
    for (int k = 0; k < 8; k++)
        for (int r = 0; r < nr; r++)
            if (g[ST(gi, gj, k, r)] < best) best = g[ST(gi, gj, k, r)];
#undef ST
    free(g);
    return best;
}

static void test_bruteforce_optimal(void **state)
{
    (void)state;
    uint64_t r = 12345;
#define RND() (r = r * 6364136223846793005ull + 1442695040888963407ull, (double)(r >> 11) * 0x1.0p-53)
    int checked[3] = {0, 0, 0}, unreachable = 0;
    for (int trial = 0; trial < 40; trial++) {
        maps_t *t = maps_new(BF_N, 1.0f, 0.1f, 0.0f);
        for (size_t k = 0; k < (size_t)8 * BF_N * BF_N; k++) {
            double a = RND(), b = RND();
            t->L[k] = (float)(a < 0.1 ? NAN : 0.05 + 0.95 * RND());
            t->E[k] = (float)(0.8 * b);
            t->A[k] = (float)(0.4 * RND());
        }
        int si = (int)(RND() * BF_N), sj = (int)(RND() * BF_N), gi = (int)(RND() * BF_N),
            gj = (int)(RND() * BF_N);
        if (si == gi && sj == gj) gi = (gi + 2) % BF_N;
        double x0 = si, y0 = BF_N - 1 - sj, x1 = gi, y1 = BF_N - 1 - gj;
        for (int mode = 0; mode < 3; mode++) { /* Dijkstra, A*, heading-aware (n_min 2) */
            trav_plan_params p = trav_plan_params_default();
            p.astar = mode == 1;
            int nmin = 0;
            if (mode == 2) {
                p.turn_radius_m = 2.0; /* ceil(2 * 2 * tan 22.5 / 1 m) = 2 straight steps */
                nmin = 2;
            }
            double want = bruteforce(t, si, sj, gi, gj, nmin);
            trav_path *path = NULL;
            trav_status st = trav_plan_run(&t->m, &p, x0, y0, x1, y1, &path, NULL);
            if (!isfinite(want)) {
                /* unreachable, or start/goal without data in every heading */
                assert_true(st == TRAV_E_UNREACHABLE || st == TRAV_E_NONFINITE);
                unreachable++;
                continue;
            }
            assert_int_equal(st, TRAV_OK);
            const trav_path_stats *s = trav_path_get_stats(path);
            assert_float_equal(s->total_cost, want, 1e-9 * (1 + want));
            /* the path itself: adjacent steps, from start to goal, its steps' costs add up */
            const trav_path_point *pts = trav_path_points(path);
            size_t np = trav_path_size(path);
            assert_int_equal(pts[0].i, si);
            assert_int_equal(pts[0].j, sj);
            assert_int_equal(pts[np - 1].i, gi);
            assert_int_equal(pts[np - 1].j, gj);
            double sum = 0;
            for (size_t q = 1; q < np; q++) {
                int64_t di = pts[q].i - pts[q - 1].i, dj = pts[q].j - pts[q - 1].j;
                assert_true(llabs(di) <= 1 && llabs(dj) <= 1 && (di || dj));
                int k = pts[q].heading;
                sum += (di && dj ? sqrt(2.0) : 1.0) * 0.5 *
                       (bf_c(t, k, (int)pts[q - 1].i, (int)pts[q - 1].j) + bf_c(t, k, (int)pts[q].i, (int)pts[q].j));
            }
            assert_float_equal(sum, want, 1e-6 * (1 + want));
            checked[mode]++;
            trav_path_destroy(path);
        }
        maps_free(t);
    }
#undef RND
    /* the random maps must exercise every planner, not only the error paths */
    assert_true(checked[0] >= 20 && checked[1] >= 20 && checked[2] >= 15);
    (void)unreachable;
}

/* C users plan on a sweep's output as it is: terrain -> sweep -> plan, the
 * sweep's [speed][heading][measure] layout through trav_plan_maps_from_sweep,
 * against the same maps copied into the packed layout. */
static void test_sweep_then_plan(void **state)
{
    (void)state;
    trav_error err;
    trav_cnn *cnn;
    assert_int_equal(trav_cnn_load("tests/data/cnn/golden.trvw", &cnn, &err), TRAV_OK);
    trav_synth_params sp = trav_synth_params_default(TRAV_SYNTH_HILL);
    sp.size_m = 40;
    sp.cell_m = 0.2;
    trav_hmap *hm;
    assert_int_equal(trav_terrain_synthetic(TRAV_SYNTH_HILL, &sp, &hm, &err), TRAV_OK);
    trav_grid pts;
    assert_int_equal(trav_hmap_sample_grid(hm, 2.0, &pts, &err), TRAV_OK);
    double speeds[2] = {0.7, 1.3};
    trav_sweep_params swp = trav_sweep_params_default();
    swp.n_speeds = 2;
    swp.speeds_mps = speeds;
    size_t n = trav_sweep_out_size(&pts, &swp);
    float *maps = malloc(n * sizeof *maps);
    assert_int_equal(trav_sweep_run(cnn, hm, &pts, &swp, maps, n, NULL, &err), TRAV_OK);

    trav_plan_maps pm;
    assert_int_equal(trav_plan_maps_from_sweep(maps, &pts, &swp, 1, &pm, &err), TRAV_OK);
    assert_float_equal(pm.speed_mps, 1.3, 1e-12);
    /* the same speed copied into three packed [8][ny][nx] arrays */
    size_t plane = (size_t)pts.nx * pts.ny;
    float *L = malloc(8 * plane * sizeof *L), *E = malloc(8 * plane * sizeof *E),
          *A = malloc(8 * plane * sizeof *A);
    for (int k = 0; k < 8; k++)
        for (size_t q = 0; q < plane; q++) {
            L[k * plane + q] = maps[((8 + k) * 3 + 0) * plane + q];
            E[k * plane + q] = maps[((8 + k) * 3 + 1) * plane + q];
            A[k * plane + q] = maps[((8 + k) * 3 + 2) * plane + q];
        }
    trav_plan_maps packed = {pts, L, E, A, 1.3, 0};
    double x0 = pts.x0_m + 3 * pts.cell_m, y0 = pts.y0_m - 3 * pts.cell_m;
    double x1 = pts.x0_m + (pts.nx - 4) * pts.cell_m, y1 = pts.y0_m - (pts.ny - 4) * pts.cell_m;
    for (int mode = 0; mode < 2; mode++) {
        trav_plan_params p = trav_plan_params_default();
        if (mode) p.turn_radius_m = 4.0;
        trav_path *a, *b;
        assert_int_equal(trav_plan_run(&pm, &p, x0, y0, x1, y1, &a, &err), TRAV_OK);
        assert_int_equal(trav_plan_run(&packed, &p, x0, y0, x1, y1, &b, NULL), TRAV_OK);
        assert_int_equal(trav_path_size(a), trav_path_size(b));
        assert_true(trav_path_get_stats(a)->total_cost == trav_path_get_stats(b)->total_cost);
        const trav_path_point *pa = trav_path_points(a), *pb = trav_path_points(b);
        for (size_t q = 0; q < trav_path_size(a); q++) {
            assert_int_equal(pa[q].i, pb[q].i);
            assert_int_equal(pa[q].j, pb[q].j);
            assert_true(pa[q].L == pb[q].L && pa[q].E == pb[q].E && pa[q].A == pb[q].A);
        }
        /* a path crosses the hill or goes round it: it must cost more than the flat ground */
        assert_true(trav_path_get_stats(a)->total_cost > 0);
        trav_path_destroy(a);
        trav_path_destroy(b);
    }
    /* what the view refuses */
    assert_int_equal(trav_plan_maps_from_sweep(maps, &pts, &swp, 2, &pm, &err), TRAV_E_INVALID);
    trav_sweep_params s4 = swp;
    s4.n_headings = 4;
    assert_int_equal(trav_plan_maps_from_sweep(maps, &pts, &s4, 0, &pm, &err), TRAV_E_INVALID);
    double odd[8] = {0, 45, 90, 135, 180, 225, 270, 300};
    for (int k = 0; k < 8; k++) odd[k] *= 3.14159265358979323846 / 180;
    trav_sweep_params so = swp;
    so.headings_rad = odd;
    assert_int_equal(trav_plan_maps_from_sweep(maps, &pts, &so, 0, &pm, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "heading 7"));
    free(L); free(E); free(A); free(maps);
    trav_hmap_destroy(hm);
    trav_cnn_destroy(cnn);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_uniform_straight),
        cmocka_unit_test(test_cost_kinds),
        cmocka_unit_test(test_detour_and_gap),
        cmocka_unit_test(test_heading_dependence),
        cmocka_unit_test(test_astar_matches_dijkstra),
        cmocka_unit_test(test_bruteforce_optimal),
        cmocka_unit_test(test_sweep_then_plan),
        cmocka_unit_test(test_turn_radius),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
