/* The vehicle description: defaults, the shipped .ini, parser errors. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <trav/vehicle.h>

static void test_default_paper_numbers(void **state)
{
    (void)state;
    trav_vehicle v;
    trav_vehicle_default(&v);
    assert_int_equal(trav_vehicle_check(&v, NULL), TRAV_OK);
    assert_true(fabs(trav_vehicle_mass(&v) - 16950.0) < 1e-9);
    assert_true(fabs(v.length_m - 9.3) < 1e-12);
    assert_true(fabs(v.wheel_radius_m - 0.675) < 1e-12);
    assert_true(fabs(v.motor_torque_max_nm - 40e3) < 1e-9);
    assert_true(fabs(v.accel_offset_m[0] + 0.5) < 1e-12 && fabs(v.accel_offset_m[2] - 1.5) < 1e-12);
}

/* vehicles/forwarder.ini describes exactly the built-in vehicle. */
static void test_shipped_ini(void **state)
{
    (void)state;
    trav_vehicle a, b;
    trav_error err;
    int st = trav_vehicle_load("vehicles/forwarder.ini", &a, &err);
    if (st) fprintf(stderr, "%s\n", err.msg);
    assert_int_equal(st, TRAV_OK);
    trav_vehicle_default(&b);
    assert_int_equal(trav_vehicle_crc32(&a), trav_vehicle_crc32(&b));
    assert_memory_equal(&a, &b, sizeof a);
}

static void test_roundtrip(void **state)
{
    (void)state;
    trav_vehicle a, b;
    trav_vehicle_default(&a);
    a.load_mass_kg = 12000;
    a.n_bogie_spheres = 0;
    size_t n = 0;
    assert_int_equal(trav_vehicle_to_ini(&a, NULL, 0, &n), TRAV_E_BUFSIZE);
    char *buf = malloc(n + 1);
    assert_int_equal(trav_vehicle_to_ini(&a, buf, n + 1, NULL), TRAV_OK);
    assert_int_equal(trav_vehicle_to_ini(&a, buf, n, NULL), TRAV_E_BUFSIZE);
    trav_error err;
    assert_int_equal(trav_vehicle_parse(buf, "rt", &b, &err), TRAV_OK);
    assert_true(fabs(trav_vehicle_mass(&b) - 28950.0) < 1e-9);
    assert_int_equal(b.n_bogie_spheres, 0);
    assert_int_equal(trav_vehicle_crc32(&a), trav_vehicle_crc32(&b));
    free(buf);
}

static void expect_error(const char *text, int status, const char *needle)
{
    trav_vehicle v;
    trav_error err;
    trav_error_clear(&err);
    int st = trav_vehicle_parse(text, "bad.ini", &v, &err);
    if (st != status || !strstr(err.msg, needle))
        fprintf(stderr, "text '%s': status %d, msg '%s'\n", text, st, err.msg);
    assert_int_equal(st, status);
    assert_non_null(strstr(err.msg, needle));
}

static void test_errors(void **state)
{
    (void)state;
    expect_error("[wheel]\nradius_m = 0.7\ncolour = red\n", TRAV_E_FORMAT, "bad.ini:3: unknown key 'wheel.colour'");
    expect_error("[front_frame]\nmass_kg =\n", TRAV_E_FORMAT, "bad.ini:2: missing value for 'front_frame.mass_kg'");
    expect_error("[front_frame]\nmass_kg = -7000\n", TRAV_E_INVALID, "bad.ini:2: front_frame.mass_kg = -7000 is outside");
    expect_error("", TRAV_E_FORMAT, "bad.ini: no vehicle keys");          /* -V /dev/null */
    expect_error("# only\n; comments\n[wheel]\n", TRAV_E_FORMAT, "no vehicle keys");
    expect_error("wheel.radius_m = abc\n", TRAV_E_FORMAT, "not a finite number");
    expect_error("wheel.radius_m = nan\n", TRAV_E_FORMAT, "not a finite number");
    expect_error("wheel.radius_m = 0.7 0.8\n", TRAV_E_FORMAT, "not a finite number");
    expect_error("front_frame.com_m = 1, 2\n", TRAV_E_FORMAT, "three comma-separated");
    expect_error("wheel.slices = 2.5\n", TRAV_E_FORMAT, "not an integer");
    expect_error("[wheel\n", TRAV_E_FORMAT, "malformed section");
    expect_error("just words\n", TRAV_E_FORMAT, "expected 'key = value'");
    expect_error("chassis.front_spheres = 1, 2, 3\n", TRAV_E_FORMAT, "sphere 1");
    expect_error("chassis.front_spheres = 1, 2, 3, -1\n", TRAV_E_INVALID, "radius");
    expect_error("chassis.front_belly_m = 0.4, 3.2, 0.8\n", TRAV_E_FORMAT, "x from, x to, half width");
    expect_error("chassis.rear_belly_m = -0.5, -4.4, -0.8, 0.6\n", TRAV_E_INVALID, "half width");
    expect_error("chassis.belly_spacing_m = 0\n", TRAV_E_INVALID, "belly_spacing_m");
    expect_error("wheel.radius_m = 0.9\n", TRAV_E_INVALID, "overlap");
    trav_vehicle v;
    trav_error err;
    assert_int_equal(trav_vehicle_load("/nonexistent/x.ini", &v, &err), TRAV_E_IO);
    assert_non_null(strstr(err.msg, "/nonexistent/x.ini"));
    assert_int_equal(trav_vehicle_parse(NULL, NULL, &v, &err), TRAV_E_INVALID);
    trav_vehicle_default(&v);
    v.wheel_mass_kg = NAN;
    assert_int_equal(trav_vehicle_check(&v, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "wheel.mass_kg"));
}

/* The frames' undersides are plates: the shipped ones, "none", and the
 * canonical text keeps either. */
static void test_belly_plates(void **state)
{
    (void)state;
    trav_vehicle v;
    trav_error err;
    trav_vehicle_default(&v);
    assert_true(fabs(v.front_belly_m[1] - 3.2) < 1e-12 && fabs(v.front_belly_m[3] - 0.6) < 1e-12);
    assert_true(fabs(v.rear_belly_m[1] + 4.4) < 1e-12 && fabs(v.rear_belly_m[2] - 0.8) < 1e-12);
    /* within the tyres' outline: no flat underside reaches ahead of the front tyres */
    assert_true(v.front_belly_m[1] <= v.front_bogie_x_m + v.bogie_spacing_m / 2 + v.wheel_radius_m);
    assert_int_equal(v.n_front_spheres, 3); /* the bumpers */
    assert_int_equal(trav_vehicle_parse("[chassis]\nfront_belly_m = none\n", NULL, &v, &err), TRAV_OK);
    assert_true(v.front_belly_m[2] == 0);
    size_t n = 0;
    trav_vehicle_to_ini(&v, NULL, 0, &n);
    char *buf = malloc(n + 1);
    assert_int_equal(trav_vehicle_to_ini(&v, buf, n + 1, NULL), TRAV_OK);
    assert_non_null(strstr(buf, "front_belly_m = none"));
    assert_non_null(strstr(buf, "rear_belly_m = -0.5, -4.4"));
    trav_vehicle b;
    assert_int_equal(trav_vehicle_parse(buf, "rt", &b, &err), TRAV_OK);
    assert_memory_equal(&v, &b, sizeof v);
    free(buf);
}

static void test_partial_override(void **state)
{
    (void)state;
    trav_vehicle v;
    trav_error err;
    assert_int_equal(trav_vehicle_parse("; comment\n# c\nname = loaded\n[load]\nmass_kg = 12000 # logs\n", NULL, &v, &err), TRAV_OK);
    assert_string_equal(v.name, "loaded");
    assert_true(fabs(v.load_mass_kg - 12000) < 1e-9);
    assert_true(fabs(v.wheel_radius_m - 0.675) < 1e-12);
}

static void test_turn_radius(void **state)
{
    (void)state;
    trav_vehicle v;
    trav_vehicle_default(&v);
    /* a = 2, b = 2, lock 60 deg: r_front = (2 cos 60 + 2) / sin 60 = 3.4641,
     * joint radius sqrt(12 + 4) = 4 */
    v.front_bogie_x_m = 2.0;
    v.rear_bogie_x_m = -2.0;
    v.waist_yaw_limit_rad = 60.0 * 3.14159265358979323846 / 180.0;
    double r;
    assert_int_equal(trav_vehicle_turn_radius(&v, &r), TRAV_OK);
    assert_float_equal(r, 4.0, 1e-9);
    /* the shipped forwarder: a = 1.8, b = 3.0, 42 deg -> 6.728 m */
    trav_vehicle_default(&v);
    assert_int_equal(trav_vehicle_turn_radius(&v, &r), TRAV_OK);
    assert_float_equal(r, 6.7277, 1e-3);
    v.waist_yaw_limit_rad = 0.0;
    assert_int_equal(trav_vehicle_turn_radius(&v, &r), TRAV_E_INVALID);
    assert_int_equal(trav_vehicle_turn_radius(NULL, &r), TRAV_E_INVALID);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_turn_radius),
        cmocka_unit_test(test_default_paper_numbers), cmocka_unit_test(test_shipped_ini),
        cmocka_unit_test(test_roundtrip),             cmocka_unit_test(test_errors),
        cmocka_unit_test(test_partial_override),      cmocka_unit_test(test_belly_plates),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
