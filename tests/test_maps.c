/* The maps band contract (tools/maps.c, docs/maps.md): what the writers print
 * the parser reads back; what is not a maps band is refused. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "../tools/maps.c"

static void test_roundtrip(void **state)
{
    (void)state;
    char buf[64];
    const double headings[] = {0, 45, 90, 135, 180, 225, 270, 315, 22.5, 360.0 / 7, -10, 359.999999};
    const double speeds[] = {0.07, 0.675, 1.3, 2.69, 10};
    for (size_t h = 0; h < sizeof headings / sizeof *headings; h++)
        for (size_t v = 0; v < sizeof speeds / sizeof *speeds; v++)
            for (int m = 0; m < 3; m++)
                for (int sd = 0; sd < 2; sd++) {
                    int n = maps_band_format(buf, sizeof buf, "LEA"[m], sd, headings[h], speeds[v]);
                    assert_true(n > 0 && n < 48);
                    maps_band b;
                    assert_int_equal(maps_band_parse(buf, &b), 1);
                    assert_int_equal(b.measure, "LEA"[m]);
                    assert_int_equal(b.is_std, sd);
                    /* %g: 6 significant digits; the readers match headings to 1e-3 deg */
                    assert_true(fabs(b.heading_deg - headings[h]) <= 1e-3);
                    assert_true(fabs(b.speed_mps - speeds[v]) <= 0.0051); /* printed %.2f */
                }
    maps_band_format(buf, sizeof buf, 'L', 0, 45, 1.3);
    assert_string_equal(buf, "L h=45deg v=1.30");
    maps_band_format(buf, sizeof buf, 'A', 1, 360.0 / 7, 1.3);
    assert_string_equal(buf, "A_std h=51.4286deg v=1.30");
    assert_int_equal(maps_band_format(buf, sizeof buf, 'X', 0, 0, 1), -1);
}

static void test_refused(void **state)
{
    (void)state;
    maps_band b;
    const char *bad[] = {NULL, "", "height", "L", "Lh=0deg v=1.30", "X h=0deg v=1.30",
                         "LE h=0deg v=1.30", "L_sd h=0deg v=1.30", "dL h=0deg v=1.30",
                         "L h=deg v=1.30", "L h=0deg v=0", "L h=0deg v=-1", "L h=nandeg v=1.3",
                         "L h=1e9deg v=1.3", "L h=0deg", "L v=1.30", "L h=0deg v=1.30 extra",
                         "cost h=0deg v=1.30"};
    for (size_t k = 0; k < sizeof bad / sizeof *bad; k++)
        assert_int_equal(maps_band_parse(bad[k], &b), 0);
    /* accepted variants: leading blanks, no unit */
    assert_int_equal(maps_band_parse("  E h=90 v=2.00", &b), 1);
    assert_true(b.measure == 'E' && b.heading_deg == 90 && b.speed_mps == 2.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_roundtrip),
        cmocka_unit_test(test_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
