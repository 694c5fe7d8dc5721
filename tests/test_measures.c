/* The three measures against hand-computed values, edge cases, the meter. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>
#include <trav.h>

#define PI 3.14159265358979323846

static void test_locomotion(void **state)
{
    (void)state;
    const double s = 1.0 / 3.0;
    double L;
    assert_int_equal(trav_measure_L(1.3, 1.3, s, &L), TRAV_OK);
    assert_float_equal(L, 1.0, 1e-15);
    /* half the distance: r = 0.5, L = exp(-0.25 / (2/9)) = exp(-1.125) */
    assert_int_equal(trav_measure_L(1.3, 0.65, s, &L), TRAV_OK);
    assert_float_equal(L, 0.32465246735834974, 1e-12);
    /* standing still: r = 1, L = exp(-4.5) */
    assert_int_equal(trav_measure_L(1.3, 0.0, s, &L), TRAV_OK);
    assert_float_equal(L, 0.011108996538242306, 1e-14);
    /* twice the distance is as bad as none (symmetric Gaussian) */
    assert_int_equal(trav_measure_L(1.3, 2.6, s, &L), TRAV_OK);
    assert_float_equal(L, 0.011108996538242306, 1e-14);
    /* going backwards one d: r = 2, exp(-18) */
    assert_int_equal(trav_measure_L(1.0, -1.0, s, &L), TRAV_OK);
    assert_float_equal(L, exp(-18.0), 1e-20);
    /* one sigma: d_tau = d (1 - 1/3) -> exp(-1/2) */
    assert_int_equal(trav_measure_L(0.9, 0.6, s, &L), TRAV_OK);
    assert_float_equal(L, exp(-0.5), 1e-12);
    /* degenerate: zero / negative nominal distance, bad sigma, NaN */
    assert_int_equal(trav_measure_L(0.0, 0.0, s, &L), TRAV_E_INVALID);
    assert_int_equal(trav_measure_L(-1.0, 0.0, s, &L), TRAV_E_INVALID);
    assert_int_equal(trav_measure_L(1.0, 0.5, 0.0, &L), TRAV_E_INVALID);
    assert_int_equal(trav_measure_L(1.0, NAN, s, &L), TRAV_E_NONFINITE);
}

static void test_energy(void **state)
{
    (void)state;
    double E;
    /* 140 kJ over 1 m with E0 = 700 kJ/m -> 0.2 */
    assert_int_equal(trav_measure_E(140e3, 1.0, 700e3, 1.0, &E), TRAV_OK);
    assert_float_equal(E, 0.2, 1e-15);
    /* 35 kJ over 0.5 m -> 0.1; efficiency 2 doubles it */
    assert_int_equal(trav_measure_E(35e3, 0.5, 700e3, 1.0, &E), TRAV_OK);
    assert_float_equal(E, 0.1, 1e-15);
    assert_int_equal(trav_measure_E(35e3, 0.5, 700e3, 2.0, &E), TRAV_OK);
    assert_float_equal(E, 0.2, 1e-15);
    /* clipped above */
    assert_int_equal(trav_measure_E(1e9, 1.0, 700e3, 1.0, &E), TRAV_OK);
    assert_float_equal(E, 1.0, 0);
    /* negative work (braking downhill) clipped to 0 */
    assert_int_equal(trav_measure_E(-5e3, 1.0, 700e3, 1.0, &E), TRAV_OK);
    assert_float_equal(E, 0.0, 0);
    /* negative travelled distance -> 1, whatever the work */
    assert_int_equal(trav_measure_E(0.0, -0.1, 700e3, 1.0, &E), TRAV_OK);
    assert_float_equal(E, 1.0, 0);
    assert_int_equal(trav_measure_E(-1e3, -0.1, 700e3, 1.0, &E), TRAV_OK);
    assert_float_equal(E, 1.0, 0);
    /* zero distance: spinning wheels -> 1, nothing at all -> 0 */
    assert_int_equal(trav_measure_E(10.0, 0.0, 700e3, 1.0, &E), TRAV_OK);
    assert_float_equal(E, 1.0, 0);
    assert_int_equal(trav_measure_E(0.0, 0.0, 700e3, 1.0, &E), TRAV_OK);
    assert_float_equal(E, 0.0, 0);
    /* tiny distance with modest work still saturates */
    assert_int_equal(trav_measure_E(1e3, 1e-6, 700e3, 1.0, &E), TRAV_OK);
    assert_float_equal(E, 1.0, 0);
    assert_int_equal(trav_measure_E(1.0, 1.0, 0.0, 1.0, &E), TRAV_E_INVALID);
    assert_int_equal(trav_measure_E(INFINITY, 1.0, 700e3, 1.0, &E), TRAV_E_NONFINITE);
}

static void test_acceleration(void **state)
{
    (void)state;
    double A;
    assert_int_equal(trav_measure_A(50.0, 100.0, &A), TRAV_OK);
    assert_float_equal(A, 0.5, 1e-15);
    assert_int_equal(trav_measure_A(0.0, 100.0, &A), TRAV_OK);
    assert_float_equal(A, 0.0, 0);
    assert_int_equal(trav_measure_A(250.0, 100.0, &A), TRAV_OK);
    assert_float_equal(A, 1.0, 0);
    assert_int_equal(trav_measure_A(-1.0, 100.0, &A), TRAV_E_INVALID);
    assert_int_equal(trav_measure_A(NAN, 100.0, &A), TRAV_E_NONFINITE);
    assert_int_equal(trav_measure_A(1.0, 0.0, &A), TRAV_E_INVALID);
}

static void test_travelled_direction(void **state)
{
    (void)state;
    double p0[2] = {0, 0}, p1[2] = {1, 1}, d;
    /* velocity along x: d = displacement . x = 1 (heading ignored) */
    double v[2] = {1.0, 0.0};
    assert_int_equal(trav_measure_travelled(p0, p1, v, 0.5, 0.02, &d), TRAV_OK);
    assert_float_equal(d, 1.0, 1e-15);
    /* velocity at 45 deg: d = sqrt 2 */
    double v45[2] = {0.5, 0.5};
    assert_int_equal(trav_measure_travelled(p0, p1, v45, 0.0, 0.02, &d), TRAV_OK);
    assert_float_equal(d, sqrt(2.0), 1e-15);
    /* at rest: the heading (north) gives the direction, d = 1 */
    double v0[2] = {0.01, 0.0};
    assert_int_equal(trav_measure_travelled(p0, p1, v0, PI / 2, 0.02, &d), TRAV_OK);
    assert_float_equal(d, 1.0, 1e-12);
    double vz[2] = {0.0, 0.0};
    assert_int_equal(trav_measure_travelled(p0, p1, vz, 0.0, 0.0, &d), TRAV_OK);
    assert_float_equal(d, 1.0, 1e-12);
    /* rolling backwards (v opposite to heading east): heading wins, and a
     * backward displacement is negative */
    double vb[2] = {-1.0, 0.0};
    double pb[2] = {-0.8, 0.0};
    assert_int_equal(trav_measure_travelled(p0, pb, vb, 0.0, 0.02, &d), TRAV_OK);
    assert_float_equal(d, -0.8, 1e-15);
    double vn[2] = {NAN, 0};
    assert_int_equal(trav_measure_travelled(p0, p1, vn, 0.0, 0.02, &d), TRAV_E_NONFINITE);
}

/* A straight climb up a 30 deg plane at the target speed: d_tau is the
 * distance along the ground, v tau, so L = 1 (the horizontal distance,
 * v tau cos 30, would give L = 0.92), and E is work per metre along the
 * ground. */
static void test_travelled_incline(void **state)
{
    (void)state;
    const double v = 1.3, tau = 1.0, th = 30.0 * PI / 180.0, h = 0.7;
    const double u[3] = {cos(th) * cos(h), cos(th) * sin(h), sin(th)}; /* up the slope */
    double p0[3] = {12, -3, 4}, p1[3], v0[3], d;
    for (int k = 0; k < 3; k++) {
        p1[k] = p0[k] + v * tau * u[k];
        v0[k] = v * u[k];
    }
    assert_int_equal(trav_measure_travelled_3d(p0, p1, v0, h, th, 0.02, &d), TRAV_OK);
    assert_float_equal(d, v * tau, 1e-12);
    /* pitch is only the fallback: a wrong pitch does not matter while moving */
    assert_int_equal(trav_measure_travelled_3d(p0, p1, v0, h, 0.0, 0.02, &d), TRAV_OK);
    assert_float_equal(d, v * tau, 1e-12);
    /* the planar function sees only the horizontal part */
    assert_int_equal(trav_measure_travelled(p0, p1, v0, h, 0.02, &d), TRAV_OK);
    assert_float_equal(d, v * tau * cos(th), 1e-12);
    double L;
    assert_int_equal(trav_measure_L(v * tau, v * tau * cos(th), 1.0 / 3.0, &L), TRAV_OK);
    assert_float_equal(L, exp(-4.5 * (1 - cos(th)) * (1 - cos(th))), 1e-12); /* 0.9224 */
    assert_true(L < 0.93);

    /* the window: L = 1, E = W / (d_tau E0) with W the lift m g dz */
    const double mass = 20000, g = 9.81;
    trav_measure_params p = trav_measure_params_default();
    trav_window w;
    memset(&w, 0, sizeof w);
    w.target_speed_mps = v;
    memcpy(w.p0, p0, sizeof p0);
    memcpy(w.p1, p1, sizeof p1);
    memcpy(w.v0, v0, sizeof v0);
    w.heading0_rad = h;
    w.pitch0_rad = th;
    w.work_j = mass * g * (p1[2] - p0[2]);
    w.a_peak_mps2 = 0.0;
    trav_measures m;
    assert_int_equal(trav_measures_window(&p, &w, &m, NULL), TRAV_OK);
    assert_float_equal(m.d_tau_m, v * tau, 1e-12);
    assert_float_equal(m.L, 1.0, 1e-15);
    assert_float_equal(m.E, w.work_j / (v * tau * 700e3), 1e-12);
    assert_float_equal(m.E, mass * g * sin(th) / 700e3, 1e-12); /* 0.1401 */

    /* from rest (|v| < 0.02): the forward axis (heading and pitch) gives the
     * direction, so the start of a climb is measured along the slope too */
    double vr[3] = {0.01 * u[0], 0.01 * u[1], 0.01 * u[2]};
    assert_int_equal(trav_measure_travelled_3d(p0, p1, vr, h, th, 0.02, &d), TRAV_OK);
    assert_float_equal(d, v * tau, 1e-12);
    /* ... level pitch: the horizontal heading, the old planar answer */
    assert_int_equal(trav_measure_travelled_3d(p0, p1, vr, h, 0.0, 0.02, &d), TRAV_OK);
    assert_float_equal(d, v * tau * cos(th), 1e-12);
    /* rolling back down the slope against the heading: negative, along it */
    double pb[3], vb[3];
    for (int k = 0; k < 3; k++) {
        pb[k] = p0[k] - 0.4 * u[k];
        vb[k] = -0.5 * u[k];
    }
    assert_int_equal(trav_measure_travelled_3d(p0, pb, vb, h, th, 0.02, &d), TRAV_OK);
    assert_float_equal(d, -0.4, 1e-12);
    /* sliding down backwards seen with a level heading: only the horizontal part */
    assert_int_equal(trav_measure_travelled_3d(p0, pb, vb, h, 0.0, 0.02, &d), TRAV_OK);
    assert_float_equal(d, -0.4 * cos(th), 1e-12);
    /* bad input */
    double vn[3] = {0, 0, NAN};
    assert_int_equal(trav_measure_travelled_3d(p0, p1, vn, h, th, 0.02, &d), TRAV_E_NONFINITE);
    assert_int_equal(trav_measure_travelled_3d(p0, p1, v0, h, NAN, 0.02, &d), TRAV_E_NONFINITE);
    assert_int_equal(trav_measure_travelled_3d(p0, p1, v0, h, th, -1, &d), TRAV_E_INVALID);
    assert_int_equal(trav_measure_travelled_3d(NULL, p1, v0, h, th, 0.02, &d), TRAV_E_INVALID);
}

/* The meter on the 30 deg climb: starts from rest (pitch fallback), then
 * constant speed along the slope; every window L = 1 and E per metre along
 * the ground. */
static void test_meter_incline(void **state)
{
    (void)state;
    const double v = 0.9, th = 30.0 * PI / 180.0, h = -2.0, dt = 1.0 / 60.0;
    const double u[3] = {cos(th) * cos(h), cos(th) * sin(h), sin(th)};
    const double P = 20000 * 9.81 * v * sin(th); /* lifting power at speed v */
    trav_meter *m;
    assert_int_equal(trav_meter_create(NULL, v, &m, NULL), TRAV_OK);
    int records = 0;
    for (int k = 0; k <= 3 * 40; k++) {
        double t = k * dt, s = v * t;
        if (k > 0) assert_int_equal(trav_meter_step(m, dt, P, 0.5), TRAV_OK);
        if (k % 3) continue;
        /* at t = 0 the velocity is 0: the heading and pitch give t(t) */
        double vk = k == 0 ? 0.0 : v;
        trav_meter_obs o = {.t_s = t, .x_m = 3 + s * u[0], .y_m = 4 + s * u[1],
                            .vx_mps = vk * u[0], .vy_mps = vk * u[1], .heading_rad = h,
                            .z_m = 1 + s * u[2], .vz_mps = vk * u[2], .pitch_rad = th};
        trav_meter_record rec;
        int ready;
        assert_int_equal(trav_meter_observe(m, &o, &rec, &ready), TRAV_OK);
        if (!ready) continue;
        records++;
        assert_float_equal(rec.m.d_tau_m, v, 1e-9);
        assert_float_equal(rec.m.L, 1.0, 1e-12);
        assert_float_equal(rec.m.E, P / (v * 700e3), 1e-9);
        assert_false(rec.stuck);
    }
    assert_int_equal(records, 21);
    /* a non-finite z is refused like x */
    trav_meter_obs bad = {.t_s = 100, .z_m = NAN};
    trav_meter_record rec;
    int ready;
    assert_int_equal(trav_meter_observe(m, &bad, &rec, &ready), TRAV_E_NONFINITE);
    trav_meter_destroy(m);
}

static void test_window(void **state)
{
    (void)state;
    trav_measure_params p = trav_measure_params_default();
    trav_window w = {.target_speed_mps = 2.0, .p0 = {10, 10}, .p1 = {11, 10},
                     .v0 = {2, 0}, .heading0_rad = 0.0, .work_j = 70e3, .a_peak_mps2 = 12.5};
    trav_measures m;
    assert_int_equal(trav_measures_window(&p, &w, &m, NULL), TRAV_OK);
    assert_float_equal(m.d_m, 2.0, 1e-15);
    assert_float_equal(m.d_tau_m, 1.0, 1e-15);
    assert_float_equal(m.L, exp(-0.25 * 4.5), 1e-12);
    assert_float_equal(m.E, 0.1, 1e-12);
    assert_float_equal(m.A, 0.125, 1e-15);
    trav_error err;
    w.target_speed_mps = 0.0;
    assert_int_equal(trav_measures_window(&p, &w, &m, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "target speed"));
    p.tau_s = 1.01; /* 20.2 observations: not whole */
    w.target_speed_mps = 1.0;
    assert_int_equal(trav_measures_window(&p, &w, &m, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "whole number"));
    p = trav_measure_params_default();
    p.stuck_count = 0;
    assert_int_equal(trav_measure_params_check(&p, &err), TRAV_E_INVALID);
}

/* Drive a meter at 60 Hz physics, 20 Hz observations. */
static void test_meter_constant_speed(void **state)
{
    (void)state;
    const double v = 1.3, h = 0.3, P = 50e3, dt = 1.0 / 60.0;
    trav_meter *m;
    assert_int_equal(trav_meter_create(NULL, v, &m, NULL), TRAV_OK);
    int records = 0;
    for (int k = 0; k <= 3 * 40; k++) { /* 2 s */
        double t = k * dt;
        if (k > 0) {
            double a = (k == 30) ? 30.0 : 1.0; /* one spike at t = 0.5 s */
            assert_int_equal(trav_meter_step(m, dt, P, a), TRAV_OK);
        }
        if (k % 3 == 0) {
            trav_meter_obs o = {t, 5 + v * t * cos(h), 7 + v * t * sin(h), v * cos(h), v * sin(h), h, 0, 0, 0};
            trav_meter_record rec;
            int ready;
            assert_int_equal(trav_meter_observe(m, &o, &rec, &ready), TRAV_OK);
            if (k / 3 < 20) {
                assert_false(ready);
                continue;
            }
            assert_true(ready);
            double t0 = (k / 3 - 20) / 20.0;
            assert_float_equal(rec.t_s, t0, 1e-12);
            assert_float_equal(rec.x_m, 5 + v * t0 * cos(h), 1e-12);
            assert_float_equal(rec.m.d_tau_m, v, 1e-9);
            assert_float_equal(rec.m.L, 1.0, 1e-12);
            assert_float_equal(rec.work_j, P * 1.0, 1e-6);
            assert_float_equal(rec.m.E, P / (v * 700e3), 1e-9);
            /* the spike at t = 0.5 s lies in (t0, t0 + 1] for t0 < 0.5 */
            assert_float_equal(rec.m.A, t0 < 0.5 - 1e-9 ? 0.3 : 0.01, 1e-12);
            assert_false(rec.stuck);
            records++;
        }
    }
    assert_int_equal(records, 21);
    trav_meter_destroy(m);
}

static void test_meter_stuck_rule(void **state)
{
    (void)state;
    trav_meter *m;
    assert_int_equal(trav_meter_create(NULL, 1.0, &m, NULL), TRAV_OK);
    int stuck_at = -1, n = 0;
    for (int k = 0; k < 40; k++) {
        double t = k / 20.0;
        /* moves at 0.1 m/s: d_tau = 0.1 < 0.2 d -> slow every record */
        trav_meter_obs o = {t, 0.1 * t, 0, 0.1, 0, 0, 0, 0, 0};
        trav_meter_record rec;
        int ready;
        assert_int_equal(trav_meter_step(m, 0.05, 1000.0, 0.0), TRAV_OK);
        assert_int_equal(trav_meter_observe(m, &o, &rec, &ready), TRAV_OK);
        if (ready) {
            n++;
            if (rec.stuck && stuck_at < 0) stuck_at = n;
            assert_float_equal(rec.m.E, 1000.0 / (0.1 * 700e3), 1e-9);
        }
    }
    assert_int_equal(stuck_at, 5);
    assert_true(trav_meter_slow_count(m) >= 5);
    /* reset forgets everything */
    assert_int_equal(trav_meter_reset(m, 2.0), TRAV_OK);
    assert_int_equal(trav_meter_slow_count(m), 0);
    trav_meter_obs o = {0.0, 0, 0, 0, 0, 0, 0, 0, 0};
    trav_meter_record rec;
    int ready;
    assert_int_equal(trav_meter_observe(m, &o, &rec, &ready), TRAV_OK);
    assert_false(ready);
    /* time must increase; NaN refused */
    assert_int_equal(trav_meter_observe(m, &o, &rec, &ready), TRAV_E_INVALID);
    o.t_s = 1.0;
    o.x_m = NAN;
    assert_int_equal(trav_meter_observe(m, &o, &rec, &ready), TRAV_E_NONFINITE);
    assert_int_equal(trav_meter_step(m, 0.0, 1.0, 1.0), TRAV_E_INVALID);
    assert_int_equal(trav_meter_step(m, 0.01, NAN, 1.0), TRAV_E_NONFINITE);
    assert_int_equal(trav_meter_step(m, 0.01, 1.0, -1.0), TRAV_E_INVALID);
    assert_int_equal(trav_meter_reset(m, 0.0), TRAV_E_INVALID);
    trav_meter_destroy(m);
    trav_meter_destroy(NULL);
    assert_int_equal(trav_meter_create(NULL, 0.0, &m, NULL), TRAV_E_INVALID);
}

static void test_meter_slow_streak_breaks(void **state)
{
    (void)state;
    /* Exactly 4 slow records (windows 0..3 see no motion), then the vehicle
     * breaks free: the streak resets and the stuck rule never fires. */
    trav_meter *m;
    assert_int_equal(trav_meter_create(NULL, 1.0, &m, NULL), TRAV_OK);
    int any_stuck = 0, n = 0, max_slow = 0;
    for (int k = 0; k < 60; k++) {
        double t = k / 20.0;
        double x = k < 24 ? 0.0 : 0.5 + (k - 23) / 20.0;
        double v = k < 24 ? 0.0 : 1.0;
        trav_meter_obs o = {t, x, 0, v, 0, 0, 0, 0, 0};
        trav_meter_record rec;
        int ready;
        assert_int_equal(trav_meter_observe(m, &o, &rec, &ready), TRAV_OK);
        if (ready) {
            n++;
            any_stuck |= rec.stuck;
            if (trav_meter_slow_count(m) > max_slow) max_slow = trav_meter_slow_count(m);
        }
    }
    assert_int_equal(n, 40);
    assert_int_equal(max_slow, 4);
    assert_int_equal(trav_meter_slow_count(m), 0);
    assert_false(any_stuck);
    trav_meter_destroy(m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_locomotion),
        cmocka_unit_test(test_energy),
        cmocka_unit_test(test_acceleration),
        cmocka_unit_test(test_travelled_direction),
        cmocka_unit_test(test_travelled_incline),
        cmocka_unit_test(test_meter_incline),
        cmocka_unit_test(test_window),
        cmocka_unit_test(test_meter_constant_speed),
        cmocka_unit_test(test_meter_stuck_rule),
        cmocka_unit_test(test_meter_slow_streak_breaks),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
