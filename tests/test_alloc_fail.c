/* Allocation-failure injection (SQLite's malloc tests; lib/alloc.c): each
 * operation below is run once to count its allocations, then once per
 * allocation N with the N-th made to fail.  Every run must either fail with
 * TRAV_E_NOMEM and a message, or succeed with the very result of the clean
 * run (a failure the code tolerates); under `make asan` LeakSanitizer checks
 * that no failure leaks, and the writers' runs check that no partial file
 * stands under the final name.  Covered: weights loads (both containers'
 * networks), a procedural terrain, sweeps (per-patch and shared-convolution
 * with --snap, the ensemble spread), the planner, a vehicle file, a dataset
 * written and read back, and the Bullet simulation (the direct API, a
 * collection, a drive, a truth map): there the project's new / std::vector
 * (through this executable's operator new, tests/alloc_fail_new.cpp) and
 * Bullet's own allocations (lib/sim_alloc.cpp) are failed in turn, none
 * excluded.  Not covered: zlib's internal allocations, and the pictures
 * library and tools (their own malloc). */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L /* mkdtemp */
#endif
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "internal.h" /* trav__alloc_fail_after, trav__alloc_count */
#include "trav/cnn.h"
#include "trav/dataset.h"
#include "trav/hmap.h"
#include "trav/plan.h"
#include "trav/sim.h"
#include "trav/sweep.h"
#include "trav/terrain.h"
#include "trav/vehicle.h"

static char g_dir[256];

/* One operation: does everything (and frees everything) itself; *key is a
 * checksum of its result. */
typedef trav_status (*op_fn)(uint32_t *key, trav_error *err);

static int g_tolerated;

static void walk(const char *name, op_fn op)
{
    trav_error err;
    uint32_t ref = 0, key;
    trav__alloc_fail_after(0);
    trav_status st = op(&ref, &err);
    if (st != TRAV_OK)
        fail_msg("%s: the clean run failed: %s", name, err.msg);
    long n_alloc = trav__alloc_count();
    assert_true(n_alloc > 0);
    int failed = 0, tolerated = 0;
    for (long n = 1; n <= n_alloc; n++) {
        err.msg[0] = 0;
        key = 0;
        trav__alloc_fail_after(n);
        st = op(&key, &err);
        int fired = trav__alloc_count() >= n;
        trav__alloc_fail_after(0);
        if (st == TRAV_OK) {
            if (key != ref)
                fail_msg("%s: allocation %ld of %ld failed, yet the call returned TRAV_OK with "
                         "a different result", name, n, n_alloc);
            tolerated += fired;
        } else {
            if (st != TRAV_E_NOMEM)
                fail_msg("%s: allocation %ld of %ld failed: status %d (%s), not TRAV_E_NOMEM",
                         name, n, n_alloc, st, err.msg);
            if (!err.msg[0])
                fail_msg("%s: allocation %ld of %ld failed without a message", name, n, n_alloc);
            failed++;
        }
    }
    printf("  %-26s %4ld allocations: %4d failed cleanly, %3d tolerated with the same result\n",
           name, n_alloc, failed, tolerated);
    g_tolerated += tolerated;
}

static uint32_t crc_floats(const float *x, size_t n)
{
    return trav_crc32(0, x, n * sizeof *x);
}

/* ---- operations ---------------------------------------------------------- */

static trav_status load_key(const char *path, uint32_t *key, trav_error *err)
{
    trav_cnn *c;
    trav_status st = trav_cnn_load(path, &c, err);
    if (st)
        return st;
    trav_cnn_info info;
    trav_cnn_get_info(c, &info);
    *key = trav_crc32(0, &info, sizeof info);
    trav_cnn_destroy(c);
    return TRAV_OK;
}
static trav_status op_load(uint32_t *key, trav_error *err)
{
    return load_key("tests/data/cnn/golden.trvw", key, err);
}
static trav_status op_load_dense(uint32_t *key, trav_error *err)
{
    return load_key("tests/data/cnn/golden_dense.trvw", key, err);
}

static trav_status op_terrain(uint32_t *key, trav_error *err)
{
    trav_terrain_params p = trav_terrain_params_default();
    p.seed = 7;
    p.size_m = 12;
    p.cell_m = 0.1;
    p.difficulty = 0.8;
    trav_hmap *hm;
    trav_status st = trav_terrain_procedural(&p, &hm, err);
    if (st)
        return st;
    const trav_grid *g = trav_hmap_grid(hm);
    *key = crc_floats(trav_hmap_data(hm), (size_t)g->nx * g->ny);
    trav_hmap_destroy(hm);
    return TRAV_OK;
}

/* A 24 x 22 m hilly heightmap at 0.2 m (not from the allocator under test). */
static trav_hmap *g_hm;
static trav_cnn *g_cnn, *g_dense;

static trav_status sweep_key(const trav_cnn *cnn, int sampling, uint32_t *key, float **keep,
                             trav_error *err)
{
    trav_grid pts;
    trav_status st = trav_hmap_sample_grid(g_hm, 1.0, &pts, err);
    if (st)
        return st;
    trav_sweep_params sp = trav_sweep_params_default();
    sp.sampling = sampling;
    sp.n_threads = 2;
    size_t n = trav_sweep_out_size(&pts, &sp);
    float *out = malloc(n * sizeof *out);
    assert_non_null(out);
    st = trav_sweep_run(cnn, g_hm, &pts, &sp, out, n, NULL, err);
    if (st == TRAV_OK)
        *key = crc_floats(out, n);
    if (keep && st == TRAV_OK)
        *keep = out;
    else
        free(out);
    return st;
}
static trav_status op_sweep(uint32_t *key, trav_error *err)
{
    return sweep_key(g_cnn, TRAV_SWEEP_SAMPLING_AUTO, key, NULL, err);
}
static trav_status op_sweep_patch(uint32_t *key, trav_error *err)
{
    return sweep_key(g_cnn, TRAV_SWEEP_SAMPLING_PATCH, key, NULL, err);
}
static trav_status op_sweep_dense_snap(uint32_t *key, trav_error *err)
{
    return sweep_key(g_dense, TRAV_SWEEP_SAMPLING_SNAP, key, NULL, err);
}

static trav_status op_spread(uint32_t *key, trav_error *err)
{
    trav_grid pts;
    trav_status st = trav_hmap_sample_grid(g_hm, 1.5, &pts, err);
    if (st)
        return st;
    trav_sweep_params sp = trav_sweep_params_default();
    sp.n_threads = 2;
    size_t n = trav_sweep_out_size(&pts, &sp);
    float *sd = malloc(n * sizeof *sd);
    assert_non_null(sd);
    const trav_cnn *members[2] = {g_cnn, g_dense};
    st = trav_sweep_run_spread(members, 2, g_hm, &pts, &sp, NULL, NULL, sd, n, NULL, err);
    if (st == TRAV_OK)
        *key = crc_floats(sd, n);
    free(sd);
    return st;
}

static float *g_maps;
static trav_grid g_pts;

/* From 7 m inside the north-west corner to 7 m inside the south-east one
 * (the patch needs about 5.6 m to every side; the points run south from y0). */
static trav_status plan_corners(const trav_plan_maps *m, const trav_plan_params *pp,
                                trav_path **path, trav_error *err)
{
    double w = (g_pts.nx - 1) * g_pts.cell_m, h = (g_pts.ny - 1) * g_pts.cell_m;
    return trav_plan_run(m, pp, g_pts.x0_m + 6.5, g_pts.y0_m - 6.5, g_pts.x0_m + w - 6.5,
                         g_pts.y0_m - h + 6.5, path, err);
}
static trav_status op_plan(uint32_t *key, trav_error *err)
{
    trav_sweep_params sp = trav_sweep_params_default();
    trav_plan_maps m;
    trav_status st = trav_plan_maps_from_sweep(g_maps, &g_pts, &sp, 0, &m, err);
    if (st)
        return st;
    trav_plan_params pp = trav_plan_params_default();
    trav_path *path;
    if ((st = plan_corners(&m, &pp, &path, err)))
        return st;
    *key = trav_crc32(0, trav_path_points(path), trav_path_size(path) * sizeof(trav_path_point));
    trav_path_destroy(path);
    return TRAV_OK;
}
static trav_status op_plan_heading(uint32_t *key, trav_error *err)
{
    trav_sweep_params sp = trav_sweep_params_default();
    trav_plan_maps m;
    trav_status st = trav_plan_maps_from_sweep(g_maps, &g_pts, &sp, 0, &m, err);
    if (st)
        return st;
    trav_plan_params pp = trav_plan_params_default();
    pp.turn_radius_m = 3.0;
    pp.astar = 1;
    trav_path *path;
    if ((st = plan_corners(&m, &pp, &path, err)))
        return st;
    *key = trav_crc32(0, trav_path_points(path), trav_path_size(path) * sizeof(trav_path_point));
    trav_path_destroy(path);
    return TRAV_OK;
}

static char *g_ini;
static trav_status op_vehicle(uint32_t *key, trav_error *err)
{
    trav_vehicle v;
    trav_status st = trav_vehicle_parse(g_ini, "forwarder.ini", &v, err);
    if (st == TRAV_OK)
        *key = trav_vehicle_crc32(&v);
    return st;
}

static int count_tmp(void)
{
    int n = 0;
    DIR *d = opendir(g_dir);
    struct dirent *e;
    while (d && (e = readdir(d)))
        n += strstr(e->d_name, ".tmp.") != NULL;
    if (d)
        closedir(d);
    return n;
}

static trav_dataset_record rec(uint64_t i)
{
    trav_dataset_record r;
    memset(&r, 0, sizeof r);
    r.x_m = 0.5 * (double)i;
    r.y_m = -1.0 * (double)i;
    r.heading_rad = 0.01 * (double)(i % 600);
    r.speed_mps = 1.3;
    r.L = (double)(i % 97) / 96.0;
    r.E = 0.25;
    r.A = 0.125;
    r.t_s = (double)i;
    r.spawn_id = (int64_t)(i / 50);
    return r;
}

static trav_status op_dataset(uint32_t *key, trav_error *err)
{
    char path[300];
    snprintf(path, sizeof path, "%s/d.trd", g_dir);
    unlink(path);
    enum { N = 3000 };
    static trav_dataset_record buf[N], back[N];
    for (uint64_t i = 0; i < N; i++)
        buf[i] = rec(i);
    trav_dataset_writer *w;
    trav_status st = trav_dataset_writer_open(path, "kind=test\nsim.fingerprint=0\n", 0, &w, err);
    if (st) {
        assert_int_equal(access(path, F_OK), -1); /* the header never stood half-written */
        assert_int_equal(count_tmp(), 0);
        return st;
    }
    trav_error e2;
    if ((st = trav_dataset_writer_set_chunk(w, 1000, -1, err)) ||
        (st = trav_dataset_writer_append(w, buf, N, err))) {
        trav_dataset_writer_close(w, &e2);
        return st;
    }
    if ((st = trav_dataset_writer_close(w, err)))
        return st;
    assert_int_equal(count_tmp(), 0);
    trav_dataset_reader *r;
    if ((st = trav_dataset_reader_open(path, 0, &r, err)))
        return st;
    uint64_t n = trav_dataset_reader_count(r);
    assert_int_equal(n, N);
    st = trav_dataset_reader_read(r, 0, N, back, err);
    trav_dataset_reader_close(r);
    if (st == TRAV_OK) {
        assert_memory_equal(buf, back, sizeof buf);
        *key = trav_crc32(0, back, sizeof back);
    }
    return st;
}

/* ---- the simulation ------------------------------------------------------ */

/* Bullet's allocations reach lib/alloc.c through lib/sim_alloc.cpp and the
 * simulation's C++ new / std::vector through this test's operator new
 * (tests/alloc_fail_new.cpp); both throw std::bad_alloc, which every entry
 * of trav/sim.h turns into TRAV_E_NOMEM.  The runs are short (a few hundred
 * steps on g_hm, 24 x 22 m): a world's allocations are made by building it
 * (~217) and by its first steps, while Bullet's solver and island arrays
 * grow with the number of contacts; once at their largest a step allocates
 * nothing (600 more steps: none), so longer runs would add no failure
 * point, only time.  Two allocations of the first run happen once per
 * process (the lists of Bullet's static fixed body, which the anchor
 * constraint uses): they do not fire again in the later runs. */

/* The vehicle on the hills: anchored settle, a straight drive, a steered
 * one; the key is the final state. */
static trav_status op_sim(uint32_t *key, trav_error *err)
{
    trav_vehicle v;
    trav_vehicle_default(&v);
    trav_sim_params sp = trav_sim_params_default();
    sp.relax_max_s = 1; /* settled or not: the walk's runs stay short */
    trav_sim *s;
    trav_status st = trav_sim_create(g_hm, &v, &sp, &s, err);
    if (st)
        return st;
    trav_pose pose = {112.0, -51.0, 0.3};
    int settled = 0;
    if (!(st = trav_sim_spawn(s, &pose, err)) && !(st = trav_sim_set_anchor(s, 1, err)) &&
        !(st = trav_sim_step(s, 30, err)) && !(st = trav_sim_set_anchor(s, 0, err)) &&
        !(st = trav_sim_relax(s, &settled, err)) && !(st = trav_sim_set_speed(s, 1.0, err)) &&
        !(st = trav_sim_step(s, 100, err)) && !(st = trav_sim_set_steer(s, 0.2, err)) &&
        !(st = trav_sim_step(s, 60, err))) {
        trav_sim_state x;
        trav_sim_get_state(s, &x);
        *key = trav_crc32(0, &x, sizeof x);
    }
    trav_sim_destroy(s);
    return st;
}

static int crc_records(const trav_dataset_record *r, size_t n, void *ud)
{
    uint32_t *crc = ud;
    *crc = trav_crc32(*crc, r, n * sizeof *r);
    return 0;
}

/* Collection: one vehicle, one thread (a deterministic allocation order),
 * 4 s of simulated time: a spawn, its settling and a few records. */
static trav_status op_collect(uint32_t *key, trav_error *err)
{
    trav_vehicle v;
    trav_vehicle_default(&v);
    trav_collect_params cp = trav_collect_params_default();
    cp.n_vehicles = 1;
    cp.n_threads = 1;
    cp.duration_s = 4;
    cp.seed = 3;
    uint32_t crc = 0;
    trav_collect_stats S;
    memset(&S, 0, sizeof S);
    trav_status st = trav_sim_collect(g_hm, &v, &cp, crc_records, &crc, NULL, NULL, &S, err);
    if (st == TRAV_OK)
        *key = trav_crc32(crc, &S, sizeof S);
    return st;
}

static int crc_rows(const trav_drive_row *r, void *ud)
{
    uint32_t *crc = ud;
    *crc = trav_crc32(*crc, r, sizeof *r);
    return 0;
}

/* A steered drive (pure pursuit) of at most 2.5 s along two segments. */
static trav_status op_drive(uint32_t *key, trav_error *err)
{
    trav_vehicle v;
    trav_vehicle_default(&v);
    trav_drive_params dp = trav_drive_params_default();
    dp.speed_mps = 1.5;
    dp.max_time_s = 2.5;
    dp.sim.relax_max_s = 1; /* the anchored settling before the start */
    double xy[] = {108, -50, 114, -50, 116, -56};
    uint32_t crc = 0;
    trav_drive_summary S;
    memset(&S, 0, sizeof S);
    trav_status st = trav_sim_drive_run(g_hm, &v, &dp, xy, NULL, 3, crc_rows, &crc, &S, err);
    if (st == TRAV_OK)
        *key = trav_crc32(crc, &S, sizeof S);
    return st;
}

/* A run-up truth map of two points (12 m apart along x, heading 0, one line
 * drive; one thread): the first has no room for its run-up, the second is
 * measured. */
static trav_status op_truth(uint32_t *key, trav_error *err)
{
    trav_vehicle v;
    trav_vehicle_default(&v);
    trav_truth_params tp = trav_truth_params_default();
    tp.spacing_m = 12;
    tp.heading_rad = 0;
    tp.n_threads = 1;
    float L[2], E[2], A[2];
    uint8_t why[2];
    trav_truth_out o;
    memset(&o, 0, sizeof o);
    o.L = L;
    o.E = E;
    o.A = A;
    o.reason = why;
    o.n_cells = 2;
    trav_truth_stats S;
    trav_status st = trav_sim_truth_run(g_hm, &v, &tp, &o, NULL, NULL, &S, err);
    if (st == TRAV_OK) {
        uint32_t c = trav_crc32(0, L, sizeof L);
        c = trav_crc32(c, E, sizeof E);
        c = trav_crc32(c, A, sizeof A);
        c = trav_crc32(c, why, sizeof why);
        *key = trav_crc32(c, &S, sizeof S);
    }
    return st;
}

/* ---- tests --------------------------------------------------------------- */

static int setup(void **state)
{
    (void)state;
    snprintf(g_dir, sizeof g_dir, "/tmp/test_alloc_fail.XXXXXX");
    if (!mkdtemp(g_dir))
        return -1;
    trav_error err;
    if (trav_cnn_load("tests/data/cnn/golden.trvw", &g_cnn, &err) ||
        trav_cnn_load("tests/data/cnn/golden_dense.trvw", &g_dense, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return -1;
    }
    trav_grid g = {121, 111, 0.2, 100.0, -40.0}; /* 24 x 22 m */
    float *z = malloc((size_t)g.nx * g.ny * sizeof *z);
    for (int j = 0; j < g.ny; j++)
        for (int i = 0; i < g.nx; i++)
            z[j * g.nx + i] = (float)(0.6 * sin(0.13 * i + 0.07 * j) + 0.02 * i);
    if (trav_hmap_create(&g, z, &g_hm, &err))
        return -1;
    free(z);
    uint32_t k;
    if (sweep_key(g_cnn, TRAV_SWEEP_SAMPLING_AUTO, &k, &g_maps, &err) ||
        trav_hmap_sample_grid(g_hm, 1.0, &g_pts, &err))
        return -1;
    FILE *f = fopen("vehicles/forwarder.ini", "rb");
    if (!f)
        return -1;
    g_ini = calloc(1, 1 << 16);
    size_t got = fread(g_ini, 1, (1 << 16) - 1, f);
    fclose(f);
    return got > 0 ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    trav_cnn_destroy(g_cnn);
    trav_cnn_destroy(g_dense);
    trav_hmap_destroy(g_hm);
    free(g_maps);
    free(g_ini);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", g_dir);
    return system(cmd) == 0 ? 0 : -1;
}

static void test_weights(void **s)
{
    (void)s;
    walk("weights (trav-cnn-1)", op_load);
    walk("weights (trav-cnn-2)", op_load_dense);
}
static void test_terrain(void **s)
{
    (void)s;
    walk("procedural terrain", op_terrain);
}
static void test_sweeps(void **s)
{
    (void)s;
    walk("sweep (auto)", op_sweep);
    walk("sweep (per patch)", op_sweep_patch);
    walk("sweep (dense, snap)", op_sweep_dense_snap);
    walk("sweep spread (ensemble)", op_spread);
}
static void test_plan(void **s)
{
    (void)s;
    walk("plan (Dijkstra)", op_plan);
    walk("plan (heading-aware A*)", op_plan_heading);
}
static void test_vehicle(void **s)
{
    (void)s;
    walk("vehicle file", op_vehicle);
}
static void test_dataset(void **s)
{
    (void)s;
    walk("dataset write + read", op_dataset);
}
static void test_sim(void **s)
{
    (void)s;
    if (!trav_has_feature("bullet")) {
        printf("  (built without Bullet: no simulation)\n");
        return;
    }
    walk("sim (spawn, anchor, steps)", op_sim);
    walk("sim collect", op_collect);
    walk("sim drive", op_drive);
    walk("sim truth map (run-up)", op_truth);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_weights), cmocka_unit_test(test_terrain),
        cmocka_unit_test(test_sweeps),  cmocka_unit_test(test_plan),
        cmocka_unit_test(test_vehicle), cmocka_unit_test(test_dataset),
        cmocka_unit_test(test_sim),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
