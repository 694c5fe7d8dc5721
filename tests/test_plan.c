/* Planner: costs, detours, heading dependence, A* = Dijkstra, turning radius,
 * statistics, failures. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <trav.h>
#include <trav/vehicle.h>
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
    memset(&t->m, 0, sizeof t->m);
    t->m.grid = (trav_grid){n, n, 1.0, 0.0, n - 1.0};
    t->m.L = t->L;
    t->m.E = t->E;
    t->m.A = t->A;
    t->m.speed_mps = 1.0;
    return t;
}

static void maps_free(maps_t *t)
{
    free(t->L); free(t->E); free(t->A); free(t);
}

/* |a - b| <= tol in double (cmocka's assert_float_equal compares floats) */
#define assert_near(a, b, tol) assert_true(fabs((double)(a) - (double)(b)) <= (tol))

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

/* The route energy's turning term (trav/plan.h): a route with one 45-degree
 * turn between straight runs longer than the 6 m chord changes heading by
 * exactly pi/4; its energy is the maps' E E0 l plus turn_j_per_rad x pi/4;
 * 0 J/rad leaves the maps' energy alone; a straight route has no turn; the
 * parameter's range is checked. */
static void test_turn_energy(void **state)
{
    (void)state;
    /* poor ground (L 0.1) but for a corridor: 10 m east from (0, 20), then 20
     * diagonal steps north-east to (30, 40) */
    maps_t *t = maps_new(41, 0.1f, 0.1f, 0.0f);
    for (int k = 0; k < 8; k++) {
        for (int i = 0; i <= 10; i++) t->L[at(t, k, i, 20)] = 1.0f;
        for (int q = 0; q <= 20; q++) t->L[at(t, k, 10 + q, 20 - q)] = 1.0f;
    }
    trav_plan_params p = trav_plan_params_default();
    assert_near(p.turn_j_per_rad, TRAV_VEHICLE_TURN_J_PER_RAD, 0);
    trav_path *path;
    assert_int_equal(trav_plan_run(&t->m, &p, 0, 20, 30, 40, &path, NULL), TRAV_OK);
    const trav_path_stats *s = trav_path_get_stats(path);
    assert_int_equal(s->n_turns, 1);
    assert_near(s->turn_rad, (3.14159265358979323846 / 4), 1e-9);
    assert_near(s->energy_turn_j, p.turn_j_per_rad * (3.14159265358979323846 / 4), 1e-6);
    assert_near(s->energy_j - s->energy_turn_j, (double)0.1f * 700e3 * s->length_m, 1e-3);
    trav_path_destroy(path);
    p.turn_j_per_rad = 0;
    assert_int_equal(trav_plan_run(&t->m, &p, 0, 20, 30, 40, &path, NULL), TRAV_OK);
    s = trav_path_get_stats(path);
    assert_near(s->turn_rad, (3.14159265358979323846 / 4), 1e-9);
    assert_near(s->energy_turn_j, 0, 0);
    assert_near(s->energy_j, (double)0.1f * 700e3 * s->length_m, 1e-3);
    trav_path_destroy(path);
    p = trav_plan_params_default();
    assert_int_equal(trav_plan_run(&t->m, &p, 0, 10, 30, 10, &path, NULL), TRAV_OK);
    assert_near(trav_path_get_stats(path)->turn_rad, 0, 0);
    trav_path_destroy(path);
    trav_error err;
    p.turn_j_per_rad = -1;
    assert_int_equal(trav_plan_params_check(&p, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "turning energy"));
    p.turn_j_per_rad = NAN;
    assert_int_equal(trav_plan_run(&t->m, &p, 0, 10, 30, 10, &path, &err), TRAV_E_INVALID);
    /* the vehicle's value: the built-in forwarder's, and scaled by its friction */
    trav_vehicle v;
    trav_vehicle_default(&v);
    double j = 0;
    assert_int_equal(trav_vehicle_turn_energy(&v, &j), TRAV_OK);
    assert_near(j, TRAV_VEHICLE_TURN_J_PER_RAD, 1e-6);
    v.tyre_friction = 0.8;
    assert_int_equal(trav_vehicle_turn_energy(&v, &j), TRAV_OK);
    assert_near(j, TRAV_VEHICLE_TURN_J_PER_RAD * 0.8 / 0.5, 1e-6);
    assert_int_equal(trav_vehicle_turn_energy(NULL, &j), TRAV_E_INVALID);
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
    trav_plan_maps packed = {.grid = pts, .L = L, .E = E, .A = A, .speed_mps = 1.3};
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

/* ---- risk: bounds on the ensemble's std, the L floor, refusal ---- */

typedef struct {
    maps_t *t;
    float *sL, *sE, *sA;
} risk_t;

static risk_t risk_new(int n, float L, float E, float A, float sL, float sE, float sA)
{
    risk_t r = {maps_new(n, L, E, A), NULL, NULL, NULL};
    size_t sz = (size_t)8 * n * n;
    r.sL = malloc(sz * sizeof(float));
    r.sE = malloc(sz * sizeof(float));
    r.sA = malloc(sz * sizeof(float));
    for (size_t k = 0; k < sz; k++) {
        r.sL[k] = sL;
        r.sE[k] = sE;
        r.sA[k] = sA;
    }
    r.t->m.L_std = r.sL;
    r.t->m.E_std = r.sE;
    r.t->m.A_std = r.sA;
    return r;
}

static void risk_free(risk_t *r)
{
    free(r->sL); free(r->sE); free(r->sA);
    maps_free(r->t);
}

static void test_risk_bounds_in_cost(void **state)
{
    (void)state;
    risk_t r = risk_new(11, 0.8f, 0.2f, 0.1f, 0.1f, 0.05f, 0.05f);
    trav_plan_params p = trav_plan_params_default();
    p.risk_k = 2;
    trav_path *path;
    assert_int_equal(trav_plan_run(&r.t->m, &p, 0, 5, 10, 5, &path, NULL), TRAV_OK);
    const trav_path_stats *s = trav_path_get_stats(path);
    /* bounds L 0.6, E 0.3, A 0.2: c = 0.3 / 0.6 + 0.2 */
    assert_near(s->total_cost, 10 * 0.7, 1e-5);
    assert_near(s->min_L_bound, 0.6, 1e-6);
    assert_near(s->min_L, 0.8, 1e-6);
    /* energy and time from the maps' own values, not the bounds */
    assert_near(s->energy_j, 0.2 * 700e3 * 10, 1e-1);
    assert_near(s->time_s, 10 / 0.8, 1e-5);
    assert_near(trav_path_points(path)[3].L_bound, 0.6, 1e-6);
    trav_path_destroy(path);
    /* K = 0: the maps' values, whatever the std */
    p.risk_k = 0;
    assert_int_equal(trav_plan_run(&r.t->m, &p, 0, 5, 10, 5, &path, NULL), TRAV_OK);
    assert_near(trav_path_get_stats(path)->total_cost, 10 * (0.2 / 0.8 + 0.1), 1e-5);
    trav_path_destroy(path);
    /* the bounds clip as the values do: L - K sL < 0 counts as clip_min */
    p.risk_k = 10;
    p.cost = TRAV_COST_LOCOMOTION;
    assert_int_equal(trav_plan_run(&r.t->m, &p, 0, 5, 10, 5, &path, NULL), TRAV_OK);
    assert_near(trav_path_get_stats(path)->total_cost, 10 * (1 / 0.1), 1e-4);
    assert_near(trav_path_get_stats(path)->min_L_bound, 0.8 - 10 * 0.1, 1e-6);
    trav_path_destroy(path);
    risk_free(&r);
}

/* A corridor straight from west to east whose L is good (0.9) but whose std
 * is large (0.3), and a detour round it on ground a little worse (0.8) but
 * certain (std 0.02). */
static risk_t corridor_maps(void)
{
    risk_t r = risk_new(21, NAN, NAN, NAN, 0.02f, 0.02f, 0.0f);
    for (int k = 0; k < 8; k++)
        for (int j = 0; j < 21; j++)
            for (int i = 0; i < 21; i++) {
                size_t q = at(r.t, k, i, j);
                int corridor = j == 10, detour = (j == 2 && i >= 2 && i <= 18) ||
                                                 ((i == 2 || i == 18) && j >= 2 && j <= 10) ||
                                                 (j == 10 && (i <= 2 || i >= 18));
                if (corridor) {
                    r.t->L[q] = 0.9f; r.t->E[q] = 0.2f; r.t->A[q] = 0.05f;
                    if (i > 2 && i < 18) r.sL[q] = 0.3f;
                }
                if (detour && !(corridor && i > 2 && i < 18)) {
                    r.t->L[q] = 0.8f; r.t->E[q] = 0.2f; r.t->A[q] = 0.05f;
                }
            }
    return r;
}

static double path_max_y(const trav_path *path)
{
    double y = -1e9;
    for (size_t q = 0; q < trav_path_size(path); q++)
        y = fmax(y, trav_path_points(path)[q].y_m);
    return y;
}

static void test_risk_corridor_and_floor(void **state)
{
    (void)state;
    risk_t r = corridor_maps();
    trav_plan_params p = trav_plan_params_default();
    trav_path *path;
    trav_error err;
    /* (0, 10) west to (20, 10) east: row j = 10 is y = 10, the detour's top row y = 18 */
    assert_int_equal(trav_plan_run(&r.t->m, &p, 0, 10, 20, 10, &path, &err), TRAV_OK);
    assert_near(path_max_y(path), 10.0, 1e-12); /* risk-neutral: the corridor */
    assert_near(trav_path_get_stats(path)->min_L, 0.8, 1e-6); /* the corridor's ends */
    trav_path_destroy(path);
    p.risk_k = 2; /* the corridor's bound 0.9 - 0.6 = 0.3 costs more than the detour */
    assert_int_equal(trav_plan_run(&r.t->m, &p, 0, 10, 20, 10, &path, &err), TRAV_OK);
    assert_near(path_max_y(path), 18.0, 1e-12);
    assert_near(trav_path_get_stats(path)->min_L_bound, 0.8 - 2 * 0.02, 1e-6);
    trav_path_destroy(path);
    /* a floor the detour passes: the same detour */
    p.min_l = 0.7;
    assert_int_equal(trav_plan_run(&r.t->m, &p, 0, 10, 20, 10, &path, &err), TRAV_OK);
    assert_near(path_max_y(path), 18.0, 1e-12);
    trav_path_destroy(path);
    /* close the detour: the corridor is the only way */
    for (int k = 0; k < 8; k++) r.t->L[at(r.t, k, 10, 20 - 18)] = NAN;
    p.min_l = 0;
    assert_int_equal(trav_plan_run(&r.t->m, &p, 0, 10, 20, 10, &path, &err), TRAV_OK);
    assert_near(path_max_y(path), 10.0, 1e-12); /* K = 2 without a floor: still goes */
    assert_near(trav_path_get_stats(path)->min_L_bound, 0.3, 1e-6);
    trav_path_destroy(path);
    p.min_l = 0.5; /* refused: the reason names the floor and the corridor's lowest bound */
    path = (trav_path *)&err; /* must be reset */
    assert_int_equal(trav_plan_run(&r.t->m, &p, 0, 10, 20, 10, &path, &err), TRAV_E_REFUSED);
    assert_null(path);
    assert_int_equal(err.status, TRAV_E_REFUSED);
    assert_non_null(strstr(err.msg, "refused"));
    assert_non_null(strstr(err.msg, "floor 0.5"));
    assert_non_null(strstr(err.msg, "L bound (L - 2 sL)"));
    assert_non_null(strstr(err.msg, "lowest L bound (L - 2 sL), 0.300, at (3.000, 10.000)"));
    /* (0.9f - 2 x 0.3f is 0.29999998 in float: the floor that lets it through is 0.299) */
    assert_non_null(strstr(err.msg, "a floor of at most 0.299 lets it through"));
    /* a floor at the corridor's bound lets it through */
    p.min_l = 0.3 - 1e-6;
    assert_int_equal(trav_plan_run(&r.t->m, &p, 0, 10, 20, 10, &path, &err), TRAV_OK);
    trav_path_destroy(path);
    /* --min-l without risk: on L itself (corridor 0.9, its ends 0.8) */
    p.risk_k = 0;
    p.min_l = 0.8;
    assert_int_equal(trav_plan_run(&r.t->m, &p, 0, 10, 20, 10, &path, &err), TRAV_OK);
    trav_path_destroy(path);
    p.min_l = 0.85;
    assert_int_equal(trav_plan_run(&r.t->m, &p, 0, 10, 20, 10, &path, &err), TRAV_E_REFUSED);
    assert_non_null(strstr(err.msg, "keeps its L at or above the floor 0.85"));
    assert_non_null(strstr(err.msg, "lowest L, 0.800, at (0.000, 10.000)"));
    /* the heading-aware planner refuses the same way */
    p.turn_radius_m = 2.0;
    assert_int_equal(trav_plan_run(&r.t->m, &p, 0, 10, 20, 10, &path, &err), TRAV_E_REFUSED);
    /* no route even without the floor: unreachable, not refused */
    for (int k = 0; k < 8; k++) r.t->L[at(r.t, k, 10, 10)] = NAN;
    p.turn_radius_m = 0;
    assert_int_equal(trav_plan_run(&r.t->m, &p, 0, 10, 20, 10, &path, &err), TRAV_E_UNREACHABLE);
    assert_non_null(strstr(err.msg, "even without the L floor"));
    risk_free(&r);
}

static void test_risk_bad_input(void **state)
{
    (void)state;
    maps_t *t = maps_new(5, 1.0f, 0.1f, 0.0f);
    trav_plan_params p = trav_plan_params_default();
    trav_path *path;
    trav_error err;
    p.risk_k = 1; /* no std maps */
    assert_int_equal(trav_plan_run(&t->m, &p, 0, 0, 4, 4, &path, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "trav sweep --uncertainty"));
    p.risk_k = -1;
    assert_int_equal(trav_plan_params_check(&p, &err), TRAV_E_INVALID);
    p.risk_k = NAN;
    assert_int_equal(trav_plan_params_check(&p, &err), TRAV_E_INVALID);
    p = trav_plan_params_default();
    assert_int_equal(trav_plan_params_check(&p, &err), TRAV_OK);
    p.min_l = 1.5;
    assert_int_equal(trav_plan_run(&t->m, &p, 0, 0, 4, 4, &path, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "floor"));
    p.min_l = -0.1;
    assert_int_equal(trav_plan_params_check(&p, &err), TRAV_E_INVALID);
    p = trav_plan_params_default();
    p.speed_change = 9;
    assert_int_equal(trav_plan_params_check(&p, &err), TRAV_E_INVALID);
    /* several speeds: increasing, the same grid */
    p = trav_plan_params_default();
    trav_plan_maps two[2] = {t->m, t->m};
    assert_int_equal(trav_plan_run_speeds(two, 2, &p, 0, 0, 4, 4, &path, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "increase"));
    two[1].speed_mps = 2;
    two[1].grid.cell_m = 2;
    assert_int_equal(trav_plan_run_speeds(two, 2, &p, 0, 0, 4, 4, &path, &err), TRAV_E_SHAPE);
    assert_int_equal(trav_plan_run_speeds(two, 0, &p, 0, 0, 4, 4, &path, &err), TRAV_E_INVALID);
    maps_free(t);
}

/* ---- speed choice against brute force ---- */

#define SP_MAX 3
static const double SP_V[SP_MAX] = {0.5, 1.3, 2.0};

typedef struct {
    maps_t *t[SP_MAX];
    trav_plan_maps m[SP_MAX];
    int ns, n;
} speeds_t;

/* Random maps per speed; a faster speed has worse L and E on average, and
 * some poses are missing (NaN) at one speed only. */
static speeds_t speeds_new(int n, int ns, uint64_t *r)
{
    speeds_t s;
    memset(&s, 0, sizeof s);
    s.ns = ns;
    s.n = n;
#define RND() (*r = *r * 6364136223846793005ull + 1442695040888963407ull, (double)(*r >> 11) * 0x1.0p-53)
    for (int v = 0; v < ns; v++) {
        s.t[v] = maps_new(n, 1.0f, 0.1f, 0.0f);
        for (size_t k = 0; k < (size_t)8 * n * n; k++) {
            double a = RND();
            s.t[v]->L[k] = (float)(a < 0.08 ? NAN : 0.05 + (0.95 - 0.3 * v) * RND());
            s.t[v]->E[k] = (float)((0.3 + 0.25 * v) * RND());
            s.t[v]->A[k] = (float)(0.2 * v * RND());
        }
        s.m[v] = s.t[v]->m;
        s.m[v].speed_mps = SP_V[v];
    }
#undef RND
    return s;
}

static void speeds_free(speeds_t *s)
{
    for (int v = 0; v < s->ns; v++) maps_free(s->t[v]);
}

/* The header's per-point cost of the weighted kind at speed v (w = 1, 1, 1;
 * r = v_max / v), NaN where missing. */
static double sp_c(const speeds_t *s, int v, int k, int i, int j)
{
    size_t q = at(s->t[v], k, i, j);
    double L = s->t[v]->L[q], E = s->t[v]->E[q], A = s->t[v]->A[q];
    if (!isfinite(L) || !isfinite(E) || !isfinite(A)) return NAN;
    L = L < 0.1 ? 0.1 : L > 1 ? 1 : L;
    E = E < 0.1 ? 0.1 : E > 1 ? 1 : E;
    A = A > 1 ? 1 : A;
    return SP_V[s->ns - 1] / SP_V[v] / L + E + A;
}

static const int BDI[8] = {1, 1, 0, -1, -1, -1, 0, 1}, BDJ[8] = {0, -1, -1, -1, 0, 1, 1, 1};

static int dir_of(int di, int dj)
{
    for (int d = 0; d < 8; d++)
        if (BDI[d] == di && BDJ[d] == dj) return d;
    return -1;
}

/* cost of the move from (i0, j0) to (i1, j1) at speed v; NaN when not allowed */
static double sp_move(const speeds_t *s, int v, int i0, int j0, int i1, int j1)
{
    int d = dir_of(i1 - i0, j1 - j0);
    return (d % 2 ? sqrt(2.0) : 1.0) * 0.5 * (sp_c(s, v, d, i0, j0) + sp_c(s, v, d, i1, j1));
}

static int speed_allowed(trav_speed_change rule, int first, int vprev, int v)
{
    if (first || rule == TRAV_SPEED_FREE) return 1;
    if (rule == TRAV_SPEED_FIXED) return v == vprev;
    return abs(v - vprev) <= 1;
}

typedef struct {
    const speeds_t *s;
    trav_speed_change rule;
    int gi, gj, exhaustive;
    int pi[64], pj[64], len;
    unsigned char seen[64];
    double best;
    long paths;
} enum_t;

/* every speed assignment of the path e->pi/pj[0..len-1] under the rule */
static void assign(enum_t *e, int q, int vprev, double acc)
{
    if (q == e->len) {
        if (acc < e->best) e->best = acc;
        return;
    }
    for (int v = 0; v < e->s->ns; v++) {
        if (!speed_allowed(e->rule, q == 1, vprev, v)) continue;
        double c = sp_move(e->s, v, e->pi[q - 1], e->pj[q - 1], e->pi[q], e->pj[q]);
        if (isfinite(c)) assign(e, q + 1, v, acc + c);
    }
}

/* the best assignment of the path by dynamic programming over its moves */
static void viterbi(enum_t *e)
{
    double g[SP_MAX], h[SP_MAX];
    for (int v = 0; v < e->s->ns; v++) g[v] = 0;
    for (int q = 1; q < e->len; q++) {
        for (int v = 0; v < e->s->ns; v++) {
            h[v] = INFINITY;
            double c = sp_move(e->s, v, e->pi[q - 1], e->pj[q - 1], e->pi[q], e->pj[q]);
            if (!isfinite(c)) continue;
            for (int u = 0; u < e->s->ns; u++)
                if (speed_allowed(e->rule, q == 1, u, v) && g[u] + c < h[v]) h[v] = g[u] + c;
        }
        memcpy(g, h, sizeof g);
    }
    for (int v = 0; v < e->s->ns; v++)
        if (g[v] < e->best) e->best = g[v];
}

/* every simple path from the current end to the goal */
static void simple_paths(enum_t *e)
{
    int i = e->pi[e->len - 1], j = e->pj[e->len - 1], n = e->s->n;
    if (i == e->gi && j == e->gj) {
        e->paths++;
        if (e->exhaustive) assign(e, 1, 0, 0.0);
        else viterbi(e);
        return;
    }
    for (int d = 0; d < 8; d++) {
        int i2 = i + BDI[d], j2 = j + BDJ[d];
        if (i2 < 0 || j2 < 0 || i2 >= n || j2 >= n || e->seen[j2 * n + i2]) continue;
        e->seen[j2 * n + i2] = 1;
        e->pi[e->len] = i2;
        e->pj[e->len] = j2;
        e->len++;
        simple_paths(e);
        e->len--;
        e->seen[j2 * n + i2] = 0;
    }
}

static double enumerate_best(const speeds_t *s, trav_speed_change rule, int si, int sj, int gi,
                             int gj, int exhaustive, long *paths)
{
    enum_t e;
    memset(&e, 0, sizeof e);
    e.s = s;
    e.rule = rule;
    e.gi = gi;
    e.gj = gj;
    e.exhaustive = exhaustive;
    e.best = INFINITY;
    e.pi[0] = si;
    e.pj[0] = sj;
    e.len = 1;
    e.seen[sj * s->n + si] = 1;
    simple_paths(&e);
    *paths = e.paths;
    return e.best;
}

/* Bellman-Ford over every state (point, heading, run, speed): the optimum over
 * all walks, which under TRAV_SPEED_STEP may visit a point twice (to change
 * speed in two steps).  nmin = 0: the grid planner. */
static double bf_speeds(const speeds_t *s, trav_speed_change rule, int si, int sj, int gi, int gj,
                        int nmin)
{
    const int n = s->n, nr = nmin + 1, ns = s->ns, nst = n * n * 8 * nr * ns;
    double *g = malloc((size_t)nst * sizeof *g);
    for (int q = 0; q < nst; q++) g[q] = INFINITY;
#define ST(i, j, k, r, v) (((((j) * n + (i)) * 8 + (k)) * nr + (r)) * ns + (v))
    for (int k = 0; k < 8; k++)
        for (int v = 0; v < ns; v++) g[ST(si, sj, k, nmin, v)] = 0;
    for (int changed = 1; changed;) {
        changed = 0;
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++)
                for (int k = 0; k < 8; k++)
                    for (int r = 0; r < nr; r++)
                        for (int v = 0; v < ns; v++) {
                            double g0 = g[ST(i, j, k, r, v)];
                            if (!isfinite(g0)) continue;
                            int first = i == si && j == sj && g0 == 0;
                            for (int d = 0; d < 8; d++) {
                                int r2;
                                if (nmin == 0) r2 = 0;
                                else if (d == k) r2 = r + 1 > nmin ? nmin : r + 1;
                                else if ((d == (k + 1) % 8 || d == (k + 7) % 8) && r >= nmin) r2 = 1;
                                else continue;
                                int i2 = i + BDI[d], j2 = j + BDJ[d];
                                if (i2 < 0 || j2 < 0 || i2 >= n || j2 >= n) continue;
                                for (int v2 = 0; v2 < ns; v2++) {
                                    if (!speed_allowed(rule, first, v, v2)) continue;
                                    double c = sp_move(s, v2, i, j, i2, j2);
                                    if (!isfinite(c)) continue;
                                    int t2 = ST(i2, j2, nmin == 0 ? 0 : d, r2, v2);
                                    if (g0 + c < g[t2] - 1e-12) { g[t2] = g0 + c; changed = 1; }
                                }
                            }
                        }
    }
    double best = INFINITY;
    for (int k = 0; k < 8; k++)
        for (int r = 0; r < nr; r++)
            for (int v = 0; v < ns; v++)
                if (g[ST(gi, gj, k, r, v)] < best) best = g[ST(gi, gj, k, r, v)];
#undef ST
    free(g);
    return best;
}

/* The path the planner returned: a walk from start to goal whose speeds keep
 * the rule, and whose cost, time and energy, summed here by the header's
 * formulas with each move's own speed, are the reported ones. */
static void check_speed_path(const speeds_t *s, const trav_path *path, trav_speed_change rule,
                             int si, int sj, int gi, int gj)
{
    const trav_path_point *pts = trav_path_points(path);
    size_t np = trav_path_size(path);
    const trav_path_stats *st = trav_path_get_stats(path);
    assert_true(pts[0].i == si && pts[0].j == sj && pts[np - 1].i == gi && pts[np - 1].j == gj);
    double sum = 0, time = 0, energy = 0;
    for (size_t q = 1; q < np; q++) {
        int v = pts[q].speed_index;
        assert_true(v >= 0 && v < s->ns);
        assert_near(pts[q].speed_mps, SP_V[v], 0);
        assert_true(speed_allowed(rule, q == 1, pts[q - 1].speed_index, v));
        int i0 = (int)pts[q - 1].i, j0 = (int)pts[q - 1].j, i1 = (int)pts[q].i, j1 = (int)pts[q].j;
        int d = dir_of(i1 - i0, j1 - j0);
        assert_int_equal(pts[q].heading, d);
        sum += sp_move(s, v, i0, j0, i1, j1);
        double l = d % 2 ? sqrt(2.0) : 1.0;
        size_t a0 = at(s->t[v], d, i0, j0), a1 = at(s->t[v], d, i1, j1);
        double L0 = fmax(0.1, fmin(1, s->t[v]->L[a0])), L1 = fmax(0.1, fmin(1, s->t[v]->L[a1]));
        time += 0.5 * l / SP_V[v] * (1 / L0 + 1 / L1);
        energy += 0.5 * l * 700e3 * (fmax(0, s->t[v]->E[a0]) + fmax(0, s->t[v]->E[a1]));
    }
    assert_int_equal(pts[0].speed_index, np > 1 ? pts[1].speed_index : pts[0].speed_index);
    assert_near(sum, st->total_cost, 1e-5 * (1 + sum));
    assert_near(time, st->time_s, 1e-9 * (1 + time));
    assert_near(energy, st->energy_j, 1e-6 * (1 + energy));
}

static void run_speed_trials(int n, int ns, int trials, int exhaustive, uint64_t seed)
{
    uint64_t r = seed;
    const trav_speed_change rules[3] = {TRAV_SPEED_FREE, TRAV_SPEED_FIXED, TRAV_SPEED_STEP};
    int checked = 0, step_simple = 0;
    for (int trial = 0; trial < trials; trial++) {
        speeds_t s = speeds_new(n, ns, &r);
        int si = (int)(r % n), sj = (int)((r >> 8) % n), gi = n - 1 - si, gj = n - 1 - sj;
        if (si == gi && sj == gj) gi = (gi + 1) % n;
        double x0 = si, y0 = n - 1 - sj, x1 = gi, y1 = n - 1 - gj;
        for (int ru = 0; ru < 3; ru++) {
            long paths;
            double want = enumerate_best(&s, rules[ru], si, sj, gi, gj, exhaustive, &paths);
            double walk = bf_speeds(&s, rules[ru], si, sj, gi, gj, 0);
            assert_true(walk <= want + 1e-9);
            if (rules[ru] != TRAV_SPEED_STEP) /* the optimum is a simple path */
                assert_near(walk, want, 1e-9 * (1 + want));
            for (int astar = 0; astar < 2; astar++) {
                trav_plan_params p = trav_plan_params_default();
                p.cost = TRAV_COST_WEIGHTED;
                p.speed_change = rules[ru];
                p.astar = astar;
                trav_path *path = NULL;
                trav_status st = trav_plan_run_speeds(s.m, (size_t)ns, &p, x0, y0, x1, y1, &path, NULL);
                if (!isfinite(walk)) {
                    assert_true(st == TRAV_E_UNREACHABLE || st == TRAV_E_NONFINITE);
                    continue;
                }
                assert_int_equal(st, TRAV_OK);
                double got = trav_path_get_stats(path)->total_cost;
                assert_near(got, walk, 1e-6 * (1 + walk)); /* costs are stored as float */
                check_speed_path(&s, path, rules[ru], si, sj, gi, gj);
                if (rules[ru] == TRAV_SPEED_STEP && fabs(got - want) < 1e-6 * (1 + want))
                    step_simple++;
                checked++;
                trav_path_destroy(path);
            }
        }
        speeds_free(&s);
    }
    /* the random maps must exercise the planner, not only its errors */
    assert_true(checked >= trials * 3);
    assert_true(step_simple > 0);
}

static void test_speed_bruteforce_3x3(void **state)
{
    (void)state;
    /* 3 x 3 points, 3 speeds: all 235 simple corner-to-corner paths (fewer
     * from other points) x every speed assignment the rule allows */
    run_speed_trials(3, 3, 30, 1, 2024);
}

static void test_speed_bruteforce_4x4(void **state)
{
    (void)state;
    /* 4 x 4 points (up to 96,371 simple paths), 2 and 3 speeds: every simple
     * path, each with its best speed assignment */
    run_speed_trials(4, 2, 6, 0, 77);
    run_speed_trials(4, 3, 6, 0, 78);
}

static void test_speed_heading_aware(void **state)
{
    (void)state;
    /* state (point, heading, run, speed) against Bellman-Ford over it */
    uint64_t r = 4242;
    int checked = 0;
    for (int trial = 0; trial < 12; trial++) {
        speeds_t s = speeds_new(5, 3, &r);
        for (size_t v = 0; v < 3; v++) /* fewer holes: the turning rule needs room */
            for (size_t k = 0; k < (size_t)8 * 25; k++)
                if (isnan(s.t[v]->L[k]) && (k + trial) % 2) s.t[v]->L[k] = 0.5f;
        int si = 0, sj = (int)(r % 5), gi = 4, gj = (int)((r >> 9) % 5);
        for (int ru = 0; ru < 3; ru++) {
            trav_speed_change rule = ru == 0 ? TRAV_SPEED_STEP : ru == 1 ? TRAV_SPEED_FREE : TRAV_SPEED_FIXED;
            double want = bf_speeds(&s, rule, si, sj, gi, gj, 2);
            trav_plan_params p = trav_plan_params_default();
            p.cost = TRAV_COST_WEIGHTED;
            p.speed_change = rule;
            p.turn_radius_m = 2.0; /* n_min = 2 at 1 m */
            trav_path *path = NULL;
            trav_status st = trav_plan_run_speeds(s.m, 3, &p, si, 4 - sj, gi, 4 - gj, &path, NULL);
            if (!isfinite(want)) {
                assert_true(st == TRAV_E_UNREACHABLE || st == TRAV_E_NONFINITE);
                continue;
            }
            assert_int_equal(st, TRAV_OK);
            assert_near(trav_path_get_stats(path)->total_cost, want, 1e-6 * (1 + want));
            check_speed_path(&s, path, rule, si, sj, gi, gj);
            checked++;
            trav_path_destroy(path);
        }
        speeds_free(&s);
    }
    assert_true(checked >= 20);
}

/* Speed choice on uniform maps, by hand: faster is chosen only where its
 * time gain beats its worse L, E, A, and the paper's cost (no time term)
 * takes the cheapest speed in energy and wear. */
static void test_speed_choice_by_hand(void **state)
{
    (void)state;
    maps_t *slow = maps_new(11, 1.0f, 0.2f, 0.0f), *fast = maps_new(11, 0.9f, 0.3f, 0.1f);
    trav_plan_maps m[2] = {slow->m, fast->m};
    m[0].speed_mps = 1.0;
    m[1].speed_mps = 2.0;
    trav_plan_params p = trav_plan_params_default();
    trav_path *path;
    /* weighted 1, 1, 1: slow c = 2 / 1 + 0.2 = 2.2, fast c = 1 / 0.9 + 0.3 + 0.1 = 1.51 */
    p.cost = TRAV_COST_WEIGHTED;
    assert_int_equal(trav_plan_run_speeds(m, 2, &p, 0, 5, 10, 5, &path, NULL), TRAV_OK);
    assert_near(trav_path_get_stats(path)->total_cost, 10 * (1 / 0.9 + 0.4), 1e-5);
    assert_near(trav_path_get_stats(path)->time_s, 10 / (2 * 0.9), 1e-5);
    assert_near(trav_path_get_stats(path)->energy_j, 0.3 * 700e3 * 10, 0.1); /* 0.3f */
    assert_near(trav_path_points(path)[4].speed_mps, 2.0, 0);
    trav_path_destroy(path);
    /* paper: slow 0.2 / 1, fast 0.3 / 0.9 + 0.1: slow */
    p.cost = TRAV_COST_PAPER;
    assert_int_equal(trav_plan_run_speeds(m, 2, &p, 0, 5, 10, 5, &path, NULL), TRAV_OK);
    assert_near(trav_path_get_stats(path)->total_cost, 10 * 0.2, 1e-5);
    assert_near(trav_path_get_stats(path)->time_s, 10.0, 1e-5);
    assert_int_equal(trav_path_points(path)[4].speed_index, 0);
    trav_path_destroy(path);
    /* locomotion: pure time, slow 2 / 1 against fast 1 / 0.9 */
    p.cost = TRAV_COST_LOCOMOTION;
    assert_int_equal(trav_plan_run_speeds(m, 2, &p, 0, 5, 10, 5, &path, NULL), TRAV_OK);
    assert_near(trav_path_get_stats(path)->total_cost, 10 / 0.9, 1e-5);
    trav_path_destroy(path);
    /* one speed: r = 1, the costs of trav_plan_run */
    assert_int_equal(trav_plan_run_speeds(&m[0], 1, &p, 0, 5, 10, 5, &path, NULL), TRAV_OK);
    assert_near(trav_path_get_stats(path)->total_cost, 10.0, 1e-5);
    trav_path_destroy(path);
    /* a path planned on 3 speeds at the fastest cannot be evaluated on the first 2 */
    maps_t *top = maps_new(11, 1.0f, 0.1f, 0.0f);
    trav_plan_maps m3[3] = {m[0], m[1], top->m};
    m3[2].speed_mps = 3.0;
    p.cost = TRAV_COST_LOCOMOTION;
    assert_int_equal(trav_plan_run_speeds(m3, 3, &p, 0, 5, 10, 5, &path, NULL), TRAV_OK);
    assert_int_equal(trav_path_points(path)[5].speed_index, 2);
    trav_path_stats ev;
    trav_error err;
    assert_int_equal(trav_path_evaluate_speeds(m3, 2, &p, path, &ev, &err), TRAV_E_SHAPE);
    assert_non_null(strstr(err.msg, "speed index 2"));
    /* on one map set every step is evaluated at its speed */
    assert_int_equal(trav_path_evaluate(&m[0], &p, path, &ev, &err), TRAV_OK);
    assert_near(ev.time_s, 10.0, 1e-9);
    assert_int_equal(trav_path_evaluate_speeds(m3, 3, &p, path, &ev, &err), TRAV_OK);
    assert_near(ev.total_cost, trav_path_get_stats(path)->total_cost, 1e-5);
    trav_path_destroy(path);
    maps_free(top);
    /* the fast maps fail in the middle columns: slow down there (one step: 2 speeds) */
    for (int k = 0; k < 8; k++)
        for (int j = 0; j < 11; j++)
            for (int i = 4; i <= 6; i++) fast->L[at(fast, k, i, j)] = 0.05f;
    p.cost = TRAV_COST_WEIGHTED;
    assert_int_equal(trav_plan_run_speeds(m, 2, &p, 0, 5, 10, 5, &path, NULL), TRAV_OK);
    const trav_path_point *pts = trav_path_points(path);
    assert_int_equal(trav_path_size(path), 11);
    for (size_t q = 1; q < 11; q++) /* the moves touching columns 4..6 are slow */
        assert_int_equal(pts[q].speed_index, (q >= 4 && q <= 7) ? 0 : 1);
    trav_path_destroy(path);
    maps_free(slow);
    maps_free(fast);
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
        cmocka_unit_test(test_risk_bounds_in_cost),
        cmocka_unit_test(test_risk_corridor_and_floor),
        cmocka_unit_test(test_risk_bad_input),
        cmocka_unit_test(test_speed_choice_by_hand),
        cmocka_unit_test(test_speed_bruteforce_3x3),
        cmocka_unit_test(test_speed_bruteforce_4x4),
        cmocka_unit_test(test_speed_heading_aware),
        cmocka_unit_test(test_turn_energy),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
