/* The key cases of the physics validation suite (trav/validate.h,
 * docs/validation.md), checked against physical law and the paper. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <trav.h>
#include <trav/validate.h>
#include <trav/vehicle.h>

static trav_validate_row run(const char *only, int mirror)
{
    trav_vehicle v;
    trav_vehicle_default(&v);
    trav_validate_params p = trav_validate_params_default();
    p.only = only;
    p.mirror = mirror;
    trav_validate_row rows[4];
    size_t n = 0;
    trav_error err;
    int st = trav_sim_validate(&v, &p, rows, 4, &n, NULL, NULL, &err);
    if (st) fprintf(stderr, "%s\n", err.msg);
    assert_int_equal(st, TRAV_OK);
    assert_int_equal(n, 1);
    fprintf(stderr, "  %-24s %s  L_mean %.3f  E_max %.3f  work %.3f  creep %.4f m  slip %.2f m\n",
            rows[0].name, trav_verdict_name(rows[0].verdict), rows[0].L_mean, rows[0].E_max,
            rows[0].work_ratio, rows[0].creep_m, rows[0].sideslip_m);
    return rows[0];
}

static int skip_without_bullet(void)
{
    if (!trav_has_feature("bullet")) {
        fprintf(stderr, "  skipped: built without Bullet\n");
        return 1;
    }
    return 0;
}

/* Braked on a plane below atan(mu): holds (creep < 2 cm in 8 s). */
static void test_hold_below_atan_mu(void **state)
{
    (void)state;
    if (skip_without_bullet()) skip();
    trav_validate_row r = run("hold 20 deg", 0);
    assert_int_equal(r.verdict, TRAV_VERDICT_PASS);
    assert_true(r.creep_m < 0.02);
    assert_true(r.min_wheel_load_n > 0); /* every wheel loaded on the static slope */
}

/* ... and above it slides (Coulomb). */
static void test_slide_above_atan_mu(void **state)
{
    (void)state;
    if (skip_without_bullet()) skip();
    trav_validate_row r = run("hold 33 deg", 0);
    assert_int_equal(r.verdict, TRAV_VERDICT_PASS);
    assert_true(r.creep_m > 0.5);
}

/* Climbing without slip costs m g sin(theta) per metre, at the target speed. */
static void test_climb_work(void **state)
{
    (void)state;
    if (skip_without_bullet()) skip();
    trav_validate_row r = run("climb 20 deg", 0);
    assert_int_equal(r.verdict, TRAV_VERDICT_PASS);
    assert_true(r.work_ratio > 0.97 && r.work_ratio < 1.10);
    assert_true(r.L_mean >= 0.95);
}

/* ... at every angle of the suite, not only at multiples of the tyre's ray
 * step: within 0.3 % of m g sin(theta) (the fan's discretisation once cost
 * 0.976 at 7 deg and 1.017 at 13 deg); 27 and 33 deg at mu 0.8. */
static void test_climb_work_every_angle(void **state)
{
    (void)state;
    if (skip_without_bullet()) skip();
    const char *names[] = {"climb 7 deg", "climb 13 deg", "climb 22 deg", "climb 24 deg",
                           "climb 27 deg, mu 0.8", "climb 33 deg, mu 0.8"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        trav_validate_row r = run(names[i], 0);
        assert_int_equal(r.verdict, TRAV_VERDICT_PASS);
        assert_true(fabs(r.work_ratio - 1.0) < 0.003);
        assert_false(r.stuck);
    }
}

/* Coulomb at +-1 deg of atan(mu), for mu 0.5 and 0.8: holds (creep under
 * 2 cm in 8 s) just below, slides (over 0.5 m) just above. */
static void test_hold_slide_within_1_deg(void **state)
{
    (void)state;
    if (skip_without_bullet()) skip();
    const char *mu[] = {"", ", mu 0.8"};
    for (int k = 0; k < 2; k++) {
        char a[64], b[64];
        snprintf(a, sizeof a, "hold atan(mu) - 1 deg%s", mu[k]);
        snprintf(b, sizeof b, "hold atan(mu) + 1 deg%s", mu[k]);
        trav_validate_row lo = run(a, 0), hi = run(b, 0);
        double mu_deg = atan(k ? 0.8 : 0.5) * 180 / 3.14159265358979;
        assert_true(fabs(lo.slope_deg - (mu_deg - 1)) < 1e-6);
        assert_true(lo.creep_m < 0.02);
        assert_true(hi.creep_m > 0.5);
        assert_int_equal(lo.verdict, TRAV_VERDICT_PASS);
        assert_int_equal(hi.verdict, TRAV_VERDICT_PASS);
    }
}

/* Flat ground: no rolling resistance in the model, so E ~ 0 and L ~ 1. */
static void test_flat(void **state)
{
    (void)state;
    if (skip_without_bullet()) skip();
    trav_validate_row r = run("flat 2.5", 0);
    assert_int_equal(r.verdict, TRAV_VERDICT_PASS);
    /* the quantities, not only the suite's own verdict */
    assert_true(r.L_min >= 0.95 && r.E_max <= 0.02 && !r.stuck);
    assert_true(r.progress > 0.95 && r.progress < 1.05);
    assert_true(fabs(r.sideslip_m) < 0.1);
}

/* Driving down 20 deg with the drives braking: L >= 0.9, no energy spent. */
static void test_downhill(void **state)
{
    (void)state;
    if (skip_without_bullet()) skip();
    trav_validate_row r = run("down 20 deg", 0);
    assert_int_equal(r.verdict, TRAV_VERDICT_PASS);
    assert_true(r.E_max < 0.01);
}

/* From flat ground over the 25 deg ramp and its crest. */
static void test_ramp_over_the_top(void **state)
{
    (void)state;
    if (skip_without_bullet()) skip();
    trav_validate_row r = run("ramp 25", 0);
    assert_int_equal(r.verdict, TRAV_VERDICT_PASS);
    /* energy is never below m g h; over the crest, not stuck */
    assert_true(r.work_ratio >= 1.0 && r.work_ratio < 1.2);
    assert_true(!r.stuck && r.L_mean >= 0.9 && r.progress > 0.9);
}

/* The paper's verdicts: the ring ditch and the 1 m step are not traversable
 * head-on, they are at 45 deg (with struggle). */
static void test_ditch_verdicts(void **state)
{
    (void)state;
    if (skip_without_bullet()) skip();
    /* judged at the near wall (the ring's centre x = 0 on the spawn line
     * x = -17: the joint 17 + 1.5 m from the spawn): its 31.8 deg wall stops
     * the vehicle at mu 0.5 (atan 26.6) before the wall, and at mu 0.8
     * (atan 38.7) friction alone climbs it */
    trav_validate_row d = run("ditch head-on", 0);
    assert_int_equal(d.verdict, TRAV_VERDICT_PASS);
    assert_true(d.stuck && d.distance_m < 17 + 1.5);
    d = run("ditch head-on, mu 0.8", 0);
    assert_int_equal(d.verdict, TRAV_VERDICT_PASS);
    assert_true(d.distance_m > 17 + 1.5);
    d = run("ditch at 45", 0);
    assert_int_equal(d.verdict, TRAV_VERDICT_PASS);
    assert_true(!d.stuck && d.progress > 0.9 && !d.overturned);
    d = run("hill head-on", 0);
    assert_int_equal(d.verdict, TRAV_VERDICT_PASS);
    assert_true(!d.stuck && d.L_min >= 0.8 && d.progress > 0.9);
}

static void test_step_verdicts(void **state)
{
    (void)state;
    if (skip_without_bullet()) skip();
    trav_validate_row r = run("step 1.0 m", 0); /* head-on: stuck */
    assert_int_equal(r.verdict, TRAV_VERDICT_PASS);
    assert_true(r.stuck);
    r = run("step 1.0 m at 45 deg", 0); /* crossed, with struggle */
    assert_int_equal(r.verdict, TRAV_VERDICT_PASS);
    assert_false(r.stuck);
    assert_true(r.L_min < 0.5);
    assert_true(fabs(r.sideslip_m) < 1.0); /* the line held, not driven along the edge */
    r = run("step 0.5 m", 0); /* crossed */
    assert_int_equal(r.verdict, TRAV_VERDICT_PASS);
    assert_true(!r.stuck && r.progress > 0.9 && r.L_min < 1.0);
}

/* Mirrored terrain and heading give the mirrored result. */
static void test_mirror(void **state)
{
    (void)state;
    if (skip_without_bullet()) skip();
    trav_validate_row a = run("cross 15", 0), b = run("cross 15", 1);
    assert_true(fabs(a.L_mean - b.L_mean) < 0.01);
    assert_true(fabs(a.A_max - b.A_max) < 0.01);
    assert_true(fabs(a.sideslip_m - b.sideslip_m) < 0.05); /* sideslip is reported un-mirrored */
    assert_true(fabs(a.distance_m - b.distance_m) < 0.05);
}

/* A steady turn on flat ground at 20 deg and at the lock: the forwarder
 * keeps its speed, and its wheels, each driven at its hub's no-slip speed,
 * dissipate no more than Coulomb allows for the scrub its tandem bogies and
 * tread widths cannot avoid (work per metre <= mu m g (d + w/2) / R), but
 * some (the bogies do scrub).  Every wheel at one speed (the paper's drive)
 * makes the inner and outer wheels fight: well above that bound.  Left and
 * right turns cost the same. */
static void test_turn_scrub(void **state)
{
    (void)state;
    if (skip_without_bullet()) skip();
    trav_validate_row a = run("turn 20 deg", 0), b = run("turn at the lock", 0);
    trav_validate_row c = run("turn at the lock, one speed", 0), m = run("turn at the lock", 1);
    assert_int_equal(a.verdict, TRAV_VERDICT_PASS);
    assert_int_equal(b.verdict, TRAV_VERDICT_PASS);
    assert_true(a.work_ratio > 0.2 && a.work_ratio <= 1.0);
    assert_true(b.work_ratio > 0.2 && b.work_ratio <= 1.0);
    assert_true(b.L_min >= 0.95 && !b.stuck);
    assert_true(c.work_ratio > 1.0 && c.work_ratio > b.work_ratio + 0.3);
    assert_true(fabs(m.work_ratio - b.work_ratio) < 0.02 * b.work_ratio);
    assert_true(fabs(m.distance_m - b.distance_m) < 0.01 * b.distance_m);
}

static void test_bad_params(void **state)
{
    (void)state;
    trav_vehicle v;
    trav_vehicle_default(&v);
    trav_validate_params p = trav_validate_params_default();
    trav_validate_row rows[2];
    size_t n = 99;
    trav_error err;
    p.only = "no such scenario";
    int st = trav_sim_validate(&v, &p, rows, 2, &n, NULL, NULL, &err);
    assert_int_equal(st, TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "no scenario"));
    p = trav_validate_params_default();
    assert_int_equal(trav_sim_validate(&v, &p, rows, 2, &n, NULL, NULL, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "do not fit"));
    p.hold_s = NAN;
    assert_int_equal(trav_sim_validate(&v, &p, rows, 2, &n, NULL, NULL, &err), TRAV_E_INVALID);
    assert_int_equal(trav_sim_validate(NULL, &p, rows, 2, &n, NULL, NULL, &err), TRAV_E_INVALID);
    assert_true(trav_validate_count() >= 30);
    assert_string_equal(trav_verdict_name(TRAV_VERDICT_FAIL), "FAIL");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hold_below_atan_mu), cmocka_unit_test(test_slide_above_atan_mu),
        cmocka_unit_test(test_climb_work),         cmocka_unit_test(test_flat),
        cmocka_unit_test(test_climb_work_every_angle), cmocka_unit_test(test_hold_slide_within_1_deg),
        cmocka_unit_test(test_downhill),           cmocka_unit_test(test_ramp_over_the_top),
        cmocka_unit_test(test_ditch_verdicts),     cmocka_unit_test(test_step_verdicts),
        cmocka_unit_test(test_mirror),             cmocka_unit_test(test_turn_scrub),
        cmocka_unit_test(test_bad_params),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
