/* Physical tests of the forwarder simulation. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <trav.h>
#include <trav/sim.h>
#include <trav/terrain.h>
#include <trav/vehicle.h>

#define DEG (3.14159265358979323846 / 180.0)

static trav_hmap *synth(trav_synth_kind k, double size, double cell, double param)
{
    trav_synth_params p = trav_synth_params_default(k);
    p.size_m = size;
    p.cell_m = cell;
    if (k == TRAV_SYNTH_INCLINE) p.incline_deg = param;
    trav_hmap *hm = NULL;
    trav_error err;
    int st = trav_terrain_synthetic(k, &p, &hm, &err);
    if (st) fprintf(stderr, "%s\n", err.msg);
    assert_int_equal(st, TRAV_OK);
    return hm;
}

typedef struct {
    trav_hmap *hm;
    trav_sim *s;
    trav_vehicle v;
    trav_sim_params sp;
} fixture;

static void make(fixture *f, trav_hmap *hm, trav_pose pose)
{
    trav_error err;
    f->hm = hm;
    trav_vehicle_default(&f->v);
    f->sp = trav_sim_params_default();
    assert_int_equal(trav_sim_create(hm, &f->v, &f->sp, &f->s, &err), TRAV_OK);
    int st = trav_sim_spawn(f->s, &pose, &err);
    if (st) fprintf(stderr, "%s\n", err.msg);
    assert_int_equal(st, TRAV_OK);
    int settled = 0;
    assert_int_equal(trav_sim_relax(f->s, &settled, &err), TRAV_OK);
    assert_true(settled);
}

static void unmake(fixture *f)
{
    trav_sim_destroy(f->s);
    trav_hmap_destroy(f->hm);
}

typedef struct {
    int n, stuck;
    double Lmin, Lmean, Emax, Emean, Amax;
    double x_end;
} drive_result;

/* Drive straight at v for up to t_max s (or until x > x_stop or stuck),
 * skipping the first t_skip s of records in the statistics. */
static drive_result drive(fixture *f, double v, double t_max, double t_skip, double x_stop)
{
    trav_error err;
    trav_measure_params mp = trav_measure_params_default();
    trav_meter *m;
    assert_int_equal(trav_meter_create(&mp, v, &m, &err), TRAV_OK);
    trav_sim_set_speed(f->s, v, NULL);
    drive_result r = {0, 0, 1, 0, 0, 0, 0, 0};
    trav_sim_state st;
    trav_sim_get_state(f->s, &st);
    double t0 = st.t_s;
    int steps = (int)(t_max / f->sp.dt_s);
    for (int i = 0; i <= steps; i++) {
        if (i) {
            assert_int_equal(trav_sim_step(f->s, 1, &err), TRAV_OK);
            trav_sim_get_state(f->s, &st);
            assert_true(st.max_body_speed_mps < 15.0);
            assert_int_equal(trav_meter_step(m, f->sp.dt_s, st.power_w, st.accel_mps2), TRAV_OK);
        }
        if (i % 3) continue;
        /* 3-D: sim.h's pitch is + nose down, the meter's + nose up */
        trav_meter_obs o = {st.t_s, st.pose.x_m, st.pose.y_m, st.vel_mps[0], st.vel_mps[1],
                            st.pose.heading_rad, st.z_m, st.vel_mps[2], -st.pitch_rad};
        trav_meter_record rec;
        int ready = 0;
        assert_int_equal(trav_meter_observe(m, &o, &rec, &ready), TRAV_OK);
        if (ready) {
            if (rec.stuck) r.stuck = 1;
            if (rec.t_s - t0 >= t_skip) {
                r.n++;
                if (rec.m.L < r.Lmin) r.Lmin = rec.m.L;
                if (rec.m.E > r.Emax) r.Emax = rec.m.E;
                if (rec.m.A > r.Amax) r.Amax = rec.m.A;
                r.Lmean += rec.m.L;
                r.Emean += rec.m.E;
            }
        }
        if (r.stuck || st.pose.x_m > x_stop) break;
    }
    if (r.n) {
        r.Lmean /= r.n;
        r.Emean /= r.n;
    }
    r.x_end = st.pose.x_m;
    trav_meter_destroy(m);
    return r;
}

/* Wheel loads add up to the weight within 1%; a parked vehicle does not creep. */
static void test_flat_loads_parked(void **state)
{
    (void)state;
    fixture f;
    make(&f, synth(TRAV_SYNTH_FLAT, 30, 0.05, 0), (trav_pose){15, 15, 0.7});
    trav_error err;
    assert_int_equal(trav_sim_step(f.s, 120, &err), TRAV_OK);
    trav_sim_state a, b;
    trav_sim_get_state(f.s, &a);
    double sum = 0;
    for (int k = 0; k < 8; k++) {
        assert_true(a.wheel_load_n[k] > 0);
        sum += a.wheel_load_n[k];
    }
    double W = trav_vehicle_mass(&f.v) * f.sp.gravity_mps2;
    assert_true(fabs(sum - W) < 0.01 * W);
    assert_true(a.chassis_load_n < 1e-6 * W);
    /* left/right symmetric */
    assert_true(fabs(a.wheel_load_n[0] - a.wheel_load_n[2]) < 0.02 * a.wheel_load_n[0]);
    assert_int_equal(trav_sim_step(f.s, 600, &err), TRAV_OK); /* 10 s parked */
    trav_sim_get_state(f.s, &b);
    double creep = hypot(b.pose.x_m - a.pose.x_m, b.pose.y_m - a.pose.y_m);
    assert_true(creep < 0.002);
    assert_true(fabs(b.pose.heading_rad - a.pose.heading_rad) < 1e-3);
    assert_true(b.max_body_speed_mps < 1e-3);
    unmake(&f);
}

/* Flat ground at 1.3 m/s: L > 0.95 and E ~ 0 in steady state. */
static void test_flat_drive(void **state)
{
    (void)state;
    fixture f;
    make(&f, synth(TRAV_SYNTH_FLAT, 40, 0.05, 0), (trav_pose){10, 20, 0});
    drive_result r = drive(&f, 1.3, 12, 3, 1e9);
    assert_true(r.n > 100);
    assert_false(r.stuck);
    assert_true(r.Lmin > 0.95);
    assert_true(r.Emax < 0.01);
    assert_true(r.Amax < 0.05);
    unmake(&f);
}

/* The actuator setters refuse absurd targets with a message naming them. */
static void test_setters_refuse(void **state)
{
    (void)state;
    fixture f;
    make(&f, synth(TRAV_SYNTH_FLAT, 40, 0.1, 0), (trav_pose){20, 20, 0});
    trav_error err;
    assert_int_equal(trav_sim_set_speed(f.s, NAN, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "target speed"));
    assert_int_equal(trav_sim_set_speed(f.s, 1e6, &err), TRAV_E_INVALID);
    assert_int_equal(trav_sim_set_steer(f.s, INFINITY, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "waist angle"));
    assert_int_equal(trav_sim_kick(f.s, NAN, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "release speed"));
    assert_int_equal(trav_sim_set_speed(NULL, 1.0, &err), TRAV_E_INVALID);
    assert_int_equal(trav_sim_set_speed(f.s, 1.3, &err), TRAV_OK);
    unmake(&f);
}

/* 15 deg incline: motor work per metre (along the slope) vs m g sin(theta). */
static void test_incline_work(void **state)
{
    (void)state;
    /* Steady climb without slip: work per metre m g sin(theta) within 0.3 %
     * at angles off the tyre ray fan's 5 deg symmetry (the fan's tilted arc
     * normal once gave 0.976 at 7 deg and 1.017 at 13 deg) */
    const double angles[] = {3.7, 11.3, 17.9, 23.2};
    for (size_t i = 0; i < sizeof angles / sizeof angles[0]; i++) {
        fixture f;
        make(&f, synth(TRAV_SYNTH_INCLINE, 40, 0.05, angles[i]), (trav_pose){10, 20, 0});
        trav_error err;
        trav_sim_set_speed(f.s, 1.0, NULL);
        assert_int_equal(trav_sim_step(f.s, 180, &err), TRAV_OK); /* reach steady speed */
        trav_sim_state a, b;
        trav_sim_get_state(f.s, &a);
        assert_int_equal(trav_sim_step(f.s, 600, &err), TRAV_OK);
        trav_sim_get_state(f.s, &b);
        double dx = b.pose.x_m - a.pose.x_m, dy = b.pose.y_m - a.pose.y_m, dz = b.z_m - a.z_m;
        double dist = sqrt(dx * dx + dy * dy + dz * dz);
        double per_m = (b.work_j - a.work_j) / dist;
        double expect = trav_vehicle_mass(&f.v) * f.sp.gravity_mps2 * sin(angles[i] * DEG);
        fprintf(stderr, "  climb %.1f deg: work/m %.5f x m g sin\n", angles[i], per_m / expect);
        assert_true(dist > 8.0);
        assert_true(fabs(per_m / expect - 1.0) < 0.003);
        unmake(&f);
    }
}

/* Coulomb's law on a plane steeper than atan(mu): the braked vehicle (wheels
 * held by their drives) slides down with a = g (sin theta - mu cos theta). */
static void test_coulomb_slide(void **state)
{
    (void)state;
    const double th = 36 * DEG;
    trav_hmap *hm = synth(TRAV_SYNTH_INCLINE, 80, 0.1, 36);
    trav_error err;
    fixture f;
    f.hm = hm;
    trav_vehicle_default(&f.v);
    f.sp = trav_sim_params_default();
    assert_int_equal(trav_sim_create(hm, &f.v, &f.sp, &f.s, &err), TRAV_OK);
    trav_pose pose = {55, 40, 0};
    assert_int_equal(trav_sim_spawn(f.s, &pose, &err), TRAV_OK);
    assert_int_equal(trav_sim_set_anchor(f.s, 1, &err), TRAV_OK);
    int settled = 0;
    assert_int_equal(trav_sim_relax(f.s, &settled, &err), TRAV_OK);
    assert_int_equal(trav_sim_set_anchor(f.s, 0, &err), TRAV_OK);
    trav_sim_set_speed(f.s, 0, NULL);
    assert_int_equal(trav_sim_step(f.s, 60, &err), TRAV_OK);
    trav_sim_state a, b;
    trav_sim_get_state(f.s, &a);
    assert_int_equal(trav_sim_step(f.s, 120, &err), TRAV_OK);
    trav_sim_get_state(f.s, &b);
    double va = sqrt(a.vel_mps[0] * a.vel_mps[0] + a.vel_mps[2] * a.vel_mps[2]);
    double vb = sqrt(b.vel_mps[0] * b.vel_mps[0] + b.vel_mps[2] * b.vel_mps[2]);
    double acc = (vb - va) / (b.t_s - a.t_s);
    double expect = f.sp.gravity_mps2 * (sin(th) - f.v.tyre_friction * cos(th));
    fprintf(stderr, "  slide on 36 deg, mu %.2f: a = %.3f m/s^2, Coulomb %.3f\n", f.v.tyre_friction,
            acc, expect);
    assert_true(b.vel_mps[0] < -0.5); /* downhill */
    assert_true(fabs(acc - expect) < 0.05 * expect);
    unmake(&f);
}

/* A 1 m step head-on stops the vehicle. */
static void test_step(void **state)
{
    (void)state;
    fixture f;
    make(&f, synth(TRAV_SYNTH_STEP, 50, 0.05, 0), (trav_pose){15, 25, 0});
    drive_result r = drive(&f, 1.0, 30, 0, 40);
    assert_true(r.stuck);
    assert_true(r.x_end < 25.0);
    assert_true(r.Lmin < 0.1);
    unmake(&f);
}

/* The paper's Gaussian hill is traversable head-on at moderate speed. */
static void test_hill(void **state)
{
    (void)state;
    fixture f;
    make(&f, synth(TRAV_SYNTH_HILL, 50, 0.05, 0), (trav_pose){8, 25, 0});
    drive_result r = drive(&f, 1.0, 45, 0, 40);
    assert_false(r.stuck);
    assert_true(r.x_end > 40);
    assert_true(r.Lmin > 0.8);
    unmake(&f);
}

/* The circular ditch is not traversable head-on. */
static void test_ditch(void **state)
{
    (void)state;
    fixture f;
    make(&f, synth(TRAV_SYNTH_DITCH, 50, 0.05, 0), (trav_pose){8, 25, 0});
    drive_result r = drive(&f, 1.0, 45, 0, 40);
    assert_true(r.stuck);
    assert_true(r.x_end < 25.0);
    unmake(&f);
}

/* A long random drive on the roughest procedural terrain stays physical. */
static void test_rough(void **state)
{
    (void)state;
    trav_terrain_params tp = trav_terrain_params_default();
    tp.seed = 3;
    tp.size_m = 40;
    tp.cell_m = 0.1;
    tp.difficulty = 1.0;
    trav_hmap *hm;
    trav_error err;
    assert_int_equal(trav_terrain_procedural(&tp, &hm, &err), TRAV_OK);
    trav_vehicle v;
    trav_vehicle_default(&v);
    trav_sim_params sp = trav_sim_params_default();
    trav_sim *s;
    assert_int_equal(trav_sim_create(hm, &v, &sp, &s, &err), TRAV_OK);
    uint64_t x = 12345;
    double total = 0;
    for (int spawn = 0; spawn < 6; spawn++) {
        x = x * 6364136223846793005ull + 1442695040888963407ull;
        trav_pose p = {8 + (double)(x >> 40) / (1 << 24) * 24, 8 + (double)(x & 0xffffff) / (1 << 24) * 24,
                       (double)((x >> 20) & 0xfff) / 4096.0 * 6.28};
        if (trav_sim_spawn(s, &p, &err) != TRAV_OK) continue;
        int settled;
        assert_int_equal(trav_sim_relax(s, &settled, &err), TRAV_OK);
        trav_sim_set_speed(s, 2.69, NULL);
        trav_meter *m;
        trav_measure_params mp = trav_measure_params_default();
        assert_int_equal(trav_meter_create(&mp, 2.69, &m, &err), TRAV_OK);
        for (int i = 0; i < 60 * 15; i++) {
            assert_int_equal(trav_sim_step(s, 1, &err), TRAV_OK);
            trav_sim_state st;
            trav_sim_get_state(s, &st);
            total += sp.dt_s;
            assert_true(isfinite(st.pose.x_m) && isfinite(st.z_m) && isfinite(st.power_w));
            assert_true(st.max_body_speed_mps < 15.0);
            assert_true(fabs(st.power_w) < 8 * 40e3 * 10.0); /* |P| <= 8 M_max w with w < 10 rad/s */
            assert_true(st.accel_mps2 < 2000.0);
            trav_meter_step(m, sp.dt_s, st.power_w, st.accel_mps2);
            if (i % 3 == 0) {
                trav_meter_obs o = {st.t_s, st.pose.x_m, st.pose.y_m, st.vel_mps[0], st.vel_mps[1],
                                    st.pose.heading_rad, st.z_m, st.vel_mps[2], -st.pitch_rad};
                trav_meter_record r;
                int ready;
                trav_meter_observe(m, &o, &r, &ready);
                if (ready) {
                    assert_true(r.m.L >= 0 && r.m.L <= 1);
                    assert_true(r.m.E >= 0 && r.m.E <= 1);
                    assert_true(r.m.A >= 0 && r.m.A <= 1);
                }
            }
            if (st.off_terrain || st.overturned) break;
        }
        trav_meter_destroy(m);
    }
    assert_true(total > 30);
    trav_sim_destroy(s);
    trav_hmap_destroy(hm);
}

/* Collection: records in range, deterministic for 1 and 2 threads. */
typedef struct {
    trav_dataset_record *r;
    size_t n, cap;
} recbuf;

static int collect_cb(const trav_dataset_record *recs, size_t n, void *ud)
{
    recbuf *b = ud;
    if (b->n + n > b->cap) {
        b->cap = (b->n + n) * 2;
        b->r = realloc(b->r, b->cap * sizeof *b->r);
    }
    memcpy(b->r + b->n, recs, n * sizeof *recs);
    b->n += n;
    return 0;
}

static void test_collect_deterministic(void **state)
{
    (void)state;
    trav_terrain_params tp = trav_terrain_params_default();
    tp.seed = 5;
    tp.size_m = 30;
    tp.cell_m = 0.1;
    tp.difficulty = 0.5;
    trav_hmap *hm;
    trav_error err;
    assert_int_equal(trav_terrain_procedural(&tp, &hm, &err), TRAV_OK);
    trav_vehicle v;
    trav_vehicle_default(&v);
    trav_collect_params cp = trav_collect_params_default();
    cp.n_vehicles = 3;
    cp.duration_s = 12;
    cp.seed = 99;
    recbuf a = {0}, b = {0};
    trav_collect_stats sa, sb;
    cp.n_threads = 1;
    assert_int_equal(trav_sim_collect(hm, &v, &cp, collect_cb, &a, NULL, NULL, &sa, &err), TRAV_OK);
    cp.n_threads = 2;
    assert_int_equal(trav_sim_collect(hm, &v, &cp, collect_cb, &b, NULL, NULL, &sb, &err), TRAV_OK);
    assert_true(a.n > 20);
    assert_int_equal(a.n, b.n);
    assert_memory_equal(a.r, b.r, a.n * sizeof *a.r);
    for (size_t k = 0; k < a.n; k++) {
        const trav_dataset_record *r = &a.r[k];
        assert_true(r->L >= 0 && r->L <= 1 && r->E >= 0 && r->E <= 1 && r->A >= 0 && r->A <= 1);
        assert_true(r->speed_mps >= 0.07 && r->speed_mps <= 2.69);
        assert_true(r->vehicle_id >= 0 && r->vehicle_id < 3);
        assert_true(r->end_reason >= 0 && r->end_reason <= 5);
        assert_true(trav_hmap_contains(hm, r->x_m, r->y_m));
        trav_pose p = {r->x_m, r->y_m, r->heading_rad};
        assert_true(trav_patch_valid(hm, &p));
    }
    assert_int_equal(sa.records, a.n);
    free(a.r);
    free(b.r);
    trav_hmap_destroy(hm);
}

/* Truth maps on flat ground: aligned to the sample grid, L ~ 1. */
static void test_truth_flat(void **state)
{
    (void)state;
    trav_hmap *hm = synth(TRAV_SYNTH_FLAT, 16, 0.1, 0);
    trav_vehicle v;
    trav_vehicle_default(&v);
    trav_truth_params tp = trav_truth_params_default();
    tp.start = TRAV_TRUTH_KICK; /* a 16 m terrain leaves no room for the run-up */
    tp.spacing_m = 4.0;
    tp.speed_mps = 1.3;
    tp.heading_rad = 0.3;
    trav_grid g;
    trav_error err;
    assert_int_equal(trav_sim_truth_grid(hm, &tp, &g, &err), TRAV_OK);
    assert_int_equal(g.nx, 4);
    float L[16], E[16], A[16];
    assert_int_equal(trav_sim_truth(hm, &v, &tp, L, E, A, 16, NULL, NULL, &err), TRAV_OK);
    int valid = 0;
    for (int k = 0; k < 16; k++) {
        if (isnan(L[k])) continue;
        valid++;
        assert_true(L[k] > 0.95);
        assert_true(E[k] < 0.05);
        assert_true(A[k] < 0.1);
    }
    assert_true(valid >= 1);
    assert_int_equal(trav_sim_truth(hm, &v, &tp, L, E, A, 3, NULL, NULL, &err), TRAV_E_BUFSIZE);
    trav_hmap_destroy(hm);
}

/* Run-up on flat ground at 1.3 m/s: L ~ 1, E ~ 0, the window starts where
 * the joint crosses the point, points without room for the run-up are NaN
 * with their reason, and one drive per grid line serves its points. */
static void test_truth_runup_flat(void **state)
{
    (void)state;
    trav_hmap *hm = synth(TRAV_SYNTH_FLAT, 24, 0.1, 0);
    trav_vehicle v;
    trav_vehicle_default(&v);
    trav_truth_params tp = trav_truth_params_default();
    assert_int_equal(tp.start, TRAV_TRUTH_RUNUP);
    tp.spacing_m = 2.0;
    tp.speed_mps = 1.3;
    trav_grid g;
    trav_error err;
    assert_int_equal(trav_sim_truth_grid(hm, &tp, &g, &err), TRAV_OK);
    size_t n = (size_t)(g.nx * g.ny);
    float *L = malloc(n * sizeof *L), *E = malloc(n * sizeof *E), *A = malloc(n * sizeof *A);
    uint8_t *why = malloc(n);
    trav_truth_out o = {L, E, A, NULL, NULL, NULL, why, n};
    trav_truth_stats S;
    assert_int_equal(trav_sim_truth_run(hm, &v, &tp, &o, NULL, NULL, &S, &err), TRAV_OK);
    int valid = 0, nofit = 0, off = 0;
    for (size_t c = 0; c < n; c++) {
        double x = g.x0_m + (double)(c % (size_t)g.nx) * g.cell_m;
        trav_pose p = {x, g.y0_m - (double)(c / (size_t)g.nx) * g.cell_m, 0};
        if (!trav_patch_valid(hm, &p)) {
            assert_int_equal(why[c], TRAV_TRUTH_NOFIT);
            nofit++;
        }
        if (why[c] == TRAV_TRUTH_RUNUP_OFF) {
            assert_true(trav_patch_valid(hm, &p)); /* the point fits, its run-up start does not */
            assert_true(x < tp.runup_m + v.length_m);
            off++;
        }
        if (why[c] == TRAV_TRUTH_VALID) {
            valid++;
            assert_true(x >= tp.runup_m);
            assert_true(L[c] > 0.97);
            assert_true(E[c] < 0.03);
            assert_true(A[c] < 0.05);
        } else {
            assert_true(isnan(L[c]) && isnan(E[c]) && isnan(A[c]));
        }
    }
    assert_true(valid >= 4 && nofit > 0 && off > 0);
    assert_int_equal(S.points, n);
    assert_int_equal(S.valid, (uint64_t)valid);
    assert_int_equal(S.reasons[TRAV_TRUTH_VALID], (uint64_t)valid);
    assert_int_equal(S.reasons[TRAV_TRUTH_RUNUP_OFF], (uint64_t)off);
    /* the window starts at the crossing: less than one step's travel past it */
    assert_true(S.start_offset_max_m >= 0 && S.start_offset_max_m < 1.3 * (1.0 / 60) + 1e-6);
    assert_true(S.drift_max_m < 0.05 && S.heading_err_max_rad < 1 * DEG);
    /* one drive per row: fewer spawns than measured points */
    assert_true(S.spawns < (uint64_t)valid);
    assert_true(S.sim_time_s > 0);
    /* one spawn per point: the same verdicts, values within 0.01 */
    float *L2 = malloc(n * sizeof *L2);
    uint8_t *why2 = malloc(n);
    trav_truth_stats S2;
    trav_truth_out o2 = {L2, NULL, NULL, NULL, NULL, NULL, why2, n};
    tp.line_drives = 0;
    tp.n_threads = 2;
    assert_int_equal(trav_sim_truth_run(hm, &v, &tp, &o2, NULL, NULL, &S2, &err), TRAV_OK);
    for (size_t c = 0; c < n; c++) {
        assert_int_equal(why[c], why2[c]);
        if (why[c] == TRAV_TRUTH_VALID) assert_true(fabs(L[c] - L2[c]) < 0.01);
    }
    assert_true(S2.spawns == (uint64_t)valid);
    free(L2);
    free(why2);
    free(L);
    free(E);
    free(A);
    free(why);
    trav_hmap_destroy(hm);
}

/* Run-up results do not depend on the thread count, line drives included. */
static void test_truth_runup_threads(void **state)
{
    (void)state;
    trav_hmap *hm = synth(TRAV_SYNTH_HILL, 24, 0.1, 0);
    trav_vehicle v;
    trav_vehicle_default(&v);
    trav_truth_params tp = trav_truth_params_default();
    tp.spacing_m = 3.0;
    tp.heading_rad = 90 * DEG; /* north: lines are columns */
    float a[64], b[64];
    uint8_t wa[64], wb[64];
    trav_truth_out oa = {a, NULL, NULL, NULL, NULL, NULL, wa, 64};
    trav_truth_out ob = {b, NULL, NULL, NULL, NULL, NULL, wb, 64};
    trav_error err;
    tp.n_threads = 1;
    assert_int_equal(trav_sim_truth_run(hm, &v, &tp, &oa, NULL, NULL, NULL, &err), TRAV_OK);
    tp.n_threads = 2;
    assert_int_equal(trav_sim_truth_run(hm, &v, &tp, &ob, NULL, NULL, NULL, &err), TRAV_OK);
    assert_memory_equal(a, b, sizeof a);
    assert_memory_equal(wa, wb, sizeof wa);
    int valid = 0;
    for (int k = 0; k < 64; k++) valid += wa[k] == TRAV_TRUTH_VALID;
    assert_true(valid >= 2);
    trav_hmap_destroy(hm);
}

/* A vehicle that never settles gives NaN, counted as unsettled, in every
 * protocol (relax_speed_mps far below what the contacts reach). */
static void test_truth_unsettled(void **state)
{
    (void)state;
    trav_hmap *hm = synth(TRAV_SYNTH_FLAT, 20, 0.1, 0);
    trav_vehicle v;
    trav_vehicle_default(&v);
    for (int m = 0; m < TRAV_TRUTH_START_COUNT; m++) {
        trav_truth_params tp = trav_truth_params_default();
        tp.start = m;
        tp.spacing_m = 4.0;
        tp.sim.relax_speed_mps = 1e-12;
        tp.sim.relax_max_s = 0.6;
        tp.sim.relax_hold_s = 0.5;
        float L[25];
        uint8_t why[25];
        trav_truth_out o = {L, NULL, NULL, NULL, NULL, NULL, why, 25};
        trav_truth_stats S;
        trav_error err;
        assert_int_equal(trav_sim_truth_run(hm, &v, &tp, &o, NULL, NULL, &S, &err), TRAV_OK);
        assert_int_equal(S.valid, 0);
        assert_true(S.reasons[TRAV_TRUTH_UNSETTLED] >= 1);
        for (int k = 0; k < 25; k++) {
            assert_true(isnan(L[k]));
            assert_true(why[k] != TRAV_TRUTH_VALID);
        }
    }
    trav_hmap_destroy(hm);
}

/* --repeats: std >= 0, exactly 0 without jitter; the mean of identical
 * repeats is the single run's value. */
static void test_truth_repeats(void **state)
{
    (void)state;
    trav_hmap *hm = synth(TRAV_SYNTH_HILL, 20, 0.1, 0);
    trav_vehicle v;
    trav_vehicle_default(&v);
    trav_truth_params tp = trav_truth_params_default();
    tp.start = TRAV_TRUTH_REST;
    tp.spacing_m = 4.0;
    tp.heading_rad = 0.4;
    float one[25], m[3][25], sd[3][25];
    trav_error err;
    assert_int_equal(trav_sim_truth(hm, &v, &tp, one, NULL, NULL, 25, NULL, NULL, &err), TRAV_OK);
    tp.repeats = 3;
    trav_truth_out o = {m[0], m[1], m[2], sd[0], sd[1], sd[2], NULL, 25};
    trav_truth_stats S;
    assert_int_equal(trav_sim_truth_run(hm, &v, &tp, &o, NULL, NULL, &S, &err), TRAV_OK);
    assert_int_equal(S.runs, 75);
    int valid = 0;
    for (int k = 0; k < 25; k++) {
        if (isnan(one[k])) {
            assert_true(isnan(m[0][k]) && isnan(sd[0][k]));
            continue;
        }
        valid++;
        assert_true(fabsf(m[0][k] - one[k]) < 1e-6f);
        for (int q = 0; q < 3; q++) assert_true(sd[q][k] == 0.0f);
    }
    assert_true(valid >= 1);
    tp.jitter_m = 0.3;
    tp.seed = 5;
    assert_int_equal(trav_sim_truth_run(hm, &v, &tp, &o, NULL, NULL, &S, &err), TRAV_OK);
    int spread = 0;
    for (int k = 0; k < 25; k++) {
        if (isnan(m[0][k])) continue;
        for (int q = 0; q < 3; q++) {
            assert_true(isnan(sd[q][k]) || sd[q][k] >= 0);
            spread += sd[q][k] > 0;
        }
    }
    assert_true(spread >= 1); /* the offsets move the hill under the vehicle */
    /* seeded: the same again */
    float m2[25];
    trav_truth_out o2 = {m2, NULL, NULL, NULL, NULL, NULL, NULL, 25};
    tp.n_threads = 1;
    assert_int_equal(trav_sim_truth_run(hm, &v, &tp, &o2, NULL, NULL, NULL, &err), TRAV_OK);
    assert_memory_equal(m2, m[0], sizeof m2);
    trav_hmap_destroy(hm);
}

/* --start kick is the protocol before run-up, bit for bit, where that one's
 * relaxation settled; NaN where it did not. The reference is the old loop
 * of trav_sim_truth, written out on the public API. */
static void test_truth_kick_unchanged(void **state)
{
    (void)state;
    trav_terrain_params pp = trav_terrain_params_default();
    pp.seed = 31;
    pp.size_m = 16;
    pp.cell_m = 0.1;
    trav_hmap *hm = NULL;
    trav_error err;
    assert_int_equal(trav_terrain_procedural(&pp, &hm, &err), TRAV_OK);
    trav_vehicle v;
    trav_vehicle_default(&v);
    trav_truth_params tp = trav_truth_params_default();
    tp.start = TRAV_TRUTH_KICK;
    tp.spacing_m = 1.5;
    tp.sim.relax_max_s = 3.0; /* the old default */
    trav_grid g;
    assert_int_equal(trav_sim_truth_grid(hm, &tp, &g, &err), TRAV_OK);
    size_t n = (size_t)(g.nx * g.ny);
    float *got = malloc(3 * n * sizeof(float));
    assert_int_equal(trav_sim_truth(hm, &v, &tp, got, got + n, got + 2 * n, n, NULL, NULL, &err),
                     TRAV_OK);
    trav_sim *sim;
    trav_meter *m;
    assert_int_equal(trav_sim_create(hm, &v, &tp.sim, &sim, &err), TRAV_OK);
    assert_int_equal(trav_meter_create(&tp.measure, tp.speed_mps, &m, &err), TRAV_OK);
    int spo = (int)llround(1.0 / (tp.sim.dt_s * tp.measure.obs_rate_hz));
    int win = (int)llround(tp.measure.tau_s * tp.measure.obs_rate_hz);
    int checked = 0, unsettled = 0;
    for (size_t c = 0; c < n; c++) {
        float l = NAN, e = NAN, a = NAN;
        trav_pose pose = {g.x0_m + (double)(c % (size_t)g.nx) * g.cell_m,
                          g.y0_m - (double)(c / (size_t)g.nx) * g.cell_m, tp.heading_rad};
        int settled = 0;
        if (trav_patch_valid(hm, &pose) && trav_sim_spawn(sim, &pose, NULL) == TRAV_OK &&
            trav_sim_set_anchor(sim, 1, NULL) == TRAV_OK &&
            trav_sim_relax(sim, &settled, NULL) == TRAV_OK) {
            trav_sim_set_anchor(sim, 0, NULL);
            trav_sim_set_speed(sim, tp.speed_mps, NULL);
            trav_sim_kick(sim, tp.speed_mps, NULL);
            trav_meter_reset(m, tp.speed_mps);
            trav_sim_state s;
            trav_sim_get_state(sim, &s);
            trav_meter_obs o = {s.t_s, s.pose.x_m, s.pose.y_m, s.vel_mps[0], s.vel_mps[1],
                                s.pose.heading_rad, s.z_m, s.vel_mps[2], -s.pitch_rad};
            trav_meter_record r;
            int ready = 0, ok = 1;
            trav_meter_observe(m, &o, &r, &ready);
            for (int k = 0; k < win && ok; k++) {
                for (int q = 0; q < spo && ok; q++) {
                    if (trav_sim_step(sim, 1, NULL) != TRAV_OK) ok = 0;
                    trav_sim_get_state(sim, &s);
                    trav_meter_step(m, tp.sim.dt_s, s.power_w, s.accel_mps2);
                }
                if (!ok || s.off_terrain) ok = 0;
                if (!ok) break;
                trav_meter_obs o2 = {s.t_s, s.pose.x_m, s.pose.y_m, s.vel_mps[0], s.vel_mps[1],
                                     s.pose.heading_rad, s.z_m, s.vel_mps[2], -s.pitch_rad};
                ready = 0;
                trav_meter_observe(m, &o2, &r, &ready);
                if (ready) {
                    l = (float)r.m.L;
                    e = (float)r.m.E;
                    a = (float)r.m.A;
                }
            }
            if (!ok) l = e = a = NAN;
            if (!settled) {
                unsettled++;
                assert_true(isnan(got[c])); /* the fix: no value without a settled start */
                continue;
            }
        }
        if (isnan(l)) {
            assert_true(isnan(got[c]));
            continue;
        }
        checked++;
        assert_memory_equal(&got[c], &l, sizeof l);
        assert_memory_equal(&got[n + c], &e, sizeof e);
        assert_memory_equal(&got[2 * n + c], &a, sizeof a);
    }
    assert_true(checked >= 3);
    fprintf(stderr, "kick: %d points bit for bit, %d unsettled\n", checked, unsettled);
    trav_meter_destroy(m);
    trav_sim_destroy(sim);
    free(got);
    trav_hmap_destroy(hm);
}

/* Bad truth parameters are refused with a message. */
static void test_truth_bad_params(void **state)
{
    (void)state;
    trav_error err;
    trav_truth_params tp = trav_truth_params_default();
    assert_int_equal(trav_truth_params_check(&tp, &err), TRAV_OK);
    tp.start = 7;
    assert_int_equal(trav_truth_params_check(&tp, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "start"));
    tp = trav_truth_params_default();
    tp.runup_m = 0.5;
    assert_int_equal(trav_truth_params_check(&tp, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "run-up"));
    tp = trav_truth_params_default();
    tp.repeats = 0;
    assert_int_equal(trav_truth_params_check(&tp, &err), TRAV_E_INVALID);
    tp = trav_truth_params_default();
    tp.jitter_m = -0.1;
    assert_int_equal(trav_truth_params_check(&tp, &err), TRAV_E_INVALID);
    tp.jitter_m = NAN;
    assert_int_equal(trav_truth_params_check(&tp, &err), TRAV_E_INVALID);
    tp = trav_truth_params_default();
    tp.jitter_m = 4; /* more than half the 6 m run-up */
    assert_int_equal(trav_truth_params_check(&tp, &err), TRAV_E_INVALID);
    tp.start = TRAV_TRUTH_REST;
    assert_int_equal(trav_truth_params_check(&tp, &err), TRAV_OK);
    assert_string_equal(trav_truth_start_name(TRAV_TRUTH_RUNUP), "run-up");
    assert_string_equal(trav_truth_reason_name(TRAV_TRUTH_UNSETTLED), "unsettled");
    assert_null(trav_truth_reason_name(TRAV_TRUTH_REASON_COUNT));
}

/* Path mode: an L-shaped path is followed with articulated steering. */
typedef struct {
    int n;
    double x, y, max_dev;
} drive_log;

static int row_cb(const trav_drive_row *r, void *ud)
{
    drive_log *d = ud;
    d->n++;
    d->x = r->x_m;
    d->y = r->y_m;
    return 0;
}

static void test_drive_path(void **state)
{
    (void)state;
    trav_hmap *hm = synth(TRAV_SYNTH_FLAT, 50, 0.1, 0);
    trav_vehicle v;
    trav_vehicle_default(&v);
    trav_drive_params dp = trav_drive_params_default();
    dp.speed_mps = 1.5;
    double xy[] = {10, 10, 25, 10, 25, 35};
    drive_log d = {0, 0, 0, 0};
    int reached = 0;
    trav_error err;
    int st = trav_sim_drive(hm, &v, &dp, xy, 3, row_cb, &d, &reached, &err);
    if (st) fprintf(stderr, "%s\n", err.msg);
    assert_int_equal(st, TRAV_OK);
    assert_true(reached);
    assert_true(d.n > 100);
    assert_true(hypot(d.x - 25, d.y - 35) < 2.0);
    trav_hmap_destroy(hm);
}

/* The summary agrees with the rows; a speed profile is checked and followed;
 * a drive with no row callback still gives its summary. */
typedef struct {
    int n;
    double energy, offline_max, target_max_slow; /* last energy_j, max offline_m, max target on x in [26, 29] */
} summary_log;

static int summary_cb(const trav_drive_row *r, void *ud)
{
    summary_log *d = ud;
    d->n++;
    d->energy = r->energy_j;
    if (r->offline_m > d->offline_max) d->offline_max = r->offline_m;
    if (r->x_m > 26 && r->x_m < 29 && r->target_speed_mps > d->target_max_slow)
        d->target_max_slow = r->target_speed_mps;
    return 0;
}

static void test_drive_summary_profile(void **state)
{
    (void)state;
    trav_hmap *hm = synth(TRAV_SYNTH_FLAT, 50, 0.1, 0);
    trav_vehicle v;
    trav_vehicle_default(&v);
    trav_drive_params dp = trav_drive_params_default();
    dp.steer = TRAV_STEER_FIXED;
    double xy[] = {10, 25, 25, 25, 30, 25, 40, 25};
    double speed[] = {1.5, 0.4, 1.5, 1.5};
    summary_log d = {0, 0, 0, 0};
    trav_drive_summary S;
    trav_error err;
    int st = trav_sim_drive_run(hm, &v, &dp, xy, speed, 4, summary_cb, &d, &S, &err);
    if (st) fprintf(stderr, "%s\n", err.msg);
    assert_int_equal(st, TRAV_OK);
    assert_true(S.reached);
    assert_int_equal(S.stop, TRAV_DRIVE_GOAL);
    assert_string_equal(trav_drive_stop_name(S.stop), "goal");
    assert_int_equal((int)S.rows, d.n);
    assert_true(S.energy_j > 0 && S.energy_j <= S.positive_work_j + 1e-6);
    assert_true(fabs(S.energy_j - d.energy) < 1e-9);
    assert_true(fabs(S.offline_max_m - d.offline_max) < 1e-12 && S.offline_max_m < 0.1);
    assert_true(fabs(S.path_length_m - 30) < 1e-9 && S.s_m > 27);
    assert_true(S.distance_m > 27 && S.distance_m < 31);
    assert_true(d.target_max_slow <= 0.4 + 1e-9); /* the slow segment x in [25, 30] */
    assert_true(S.min_L > 0.5);
    assert_true(isnan(S.first_stuck_t_s));
    /* without a callback: the same drive */
    trav_drive_summary S2;
    assert_int_equal(trav_sim_drive_run(hm, &v, &dp, xy, speed, 4, NULL, NULL, &S2, &err), TRAV_OK);
    assert_true(S2.energy_j == S.energy_j && S2.t_s == S.t_s && S2.rows == S.rows);
    /* a bad speed names its point */
    speed[2] = 0.01;
    assert_int_equal(trav_sim_drive_run(hm, &v, &dp, xy, speed, 4, NULL, NULL, &S2, &err),
                     TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "point 3"));
    speed[2] = NAN;
    assert_int_equal(trav_drive_profile_check(speed, 4, &err), TRAV_E_INVALID);
    assert_int_equal(trav_drive_profile_check(NULL, 4, &err), TRAV_OK);
    /* the new parameters are checked */
    dp.accel_mps2 = 0;
    assert_int_equal(trav_drive_params_check(&dp, &err), TRAV_E_INVALID);
    dp = trav_drive_params_default();
    dp.steer = TRAV_STEER_COUNT;
    assert_int_equal(trav_drive_params_check(&dp, &err), TRAV_E_INVALID);
    assert_string_equal(trav_drive_steer_name(TRAV_STEER_ADAPTIVE), "adaptive");
    assert_null(trav_drive_stop_name(TRAV_DRIVE_STOP_COUNT));
    assert_string_equal(trav_drive_stop_name(TRAV_DRIVE_MISSED), "missed");
    trav_hmap_destroy(hm);
}

/* Bad input. */
static void test_bad_input(void **state)
{
    (void)state;
    trav_hmap *small = synth(TRAV_SYNTH_FLAT, 5, 0.1, 0);
    trav_vehicle v;
    trav_vehicle_default(&v);
    trav_sim *s = NULL;
    trav_error err;
    assert_int_equal(trav_sim_create(small, &v, NULL, &s, &err), TRAV_E_INVALID);
    assert_null(s);
    assert_non_null(strstr(err.msg, "smaller than the vehicle"));
    trav_hmap_destroy(small);

    trav_hmap *hm = synth(TRAV_SYNTH_FLAT, 20, 0.1, 0);
    v.front_mass_kg = -5;
    assert_int_equal(trav_sim_create(hm, &v, NULL, &s, &err), TRAV_E_INVALID);
    trav_vehicle_default(&v);
    trav_sim_params sp = trav_sim_params_default();
    sp.dt_s = NAN;
    assert_int_equal(trav_sim_create(hm, &v, &sp, &s, &err), TRAV_E_INVALID);
    assert_int_equal(trav_sim_create(hm, &v, NULL, &s, &err), TRAV_OK);
    trav_pose p = {NAN, 1, 0};
    assert_int_equal(trav_sim_spawn(s, &p, &err), TRAV_E_NONFINITE);
    p = (trav_pose){1.0, 1.0, 0}; /* the vehicle hangs over the edge */
    assert_int_equal(trav_sim_spawn(s, &p, &err), TRAV_E_RANGE);
    p = (trav_pose){50, 50, 0};
    assert_int_equal(trav_sim_spawn(s, &p, &err), TRAV_E_RANGE);
    trav_sim_destroy(s);
    trav_sim_destroy(NULL);
    trav_collect_params cp = trav_collect_params_default();
    cp.n_vehicles = 1;
    cp.duration_s = 1;
    recbuf b = {0};
    /* 20 m terrain: no pose keeps the patch 5.7 m inside with room */
    cp.margin_m = 9.99;
    assert_int_equal(trav_sim_collect(hm, &v, &cp, collect_cb, &b, NULL, NULL, NULL, &err),
                     TRAV_E_INVALID);
    cp = trav_collect_params_default();
    cp.speed_min_mps = -1;
    assert_int_equal(trav_sim_collect(hm, &v, &cp, collect_cb, &b, NULL, NULL, NULL, &err),
                     TRAV_E_INVALID);
    free(b.r);
    trav_hmap_destroy(hm);
}

int main(void)
{
    if (!trav_has_feature("bullet")) {
        printf("skip: libtrav was built without Bullet (WITH_BULLET=0)\n");
        return 77; /* tests/run_all.sh: skipped, not passed */
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_flat_loads_parked),
        cmocka_unit_test(test_flat_drive),
        cmocka_unit_test(test_setters_refuse),
        cmocka_unit_test(test_incline_work),
        cmocka_unit_test(test_coulomb_slide),
        cmocka_unit_test(test_step),
        cmocka_unit_test(test_hill),
        cmocka_unit_test(test_ditch),
        cmocka_unit_test(test_rough),
        cmocka_unit_test(test_collect_deterministic),
        cmocka_unit_test(test_truth_flat),
        cmocka_unit_test(test_truth_runup_flat),
        cmocka_unit_test(test_truth_runup_threads),
        cmocka_unit_test(test_truth_unsettled),
        cmocka_unit_test(test_truth_repeats),
        cmocka_unit_test(test_truth_kick_unchanged),
        cmocka_unit_test(test_truth_bad_params),
        cmocka_unit_test(test_drive_path),
        cmocka_unit_test(test_drive_summary_profile),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
