/* OSMesa 3D renders: they draw something sensible, colour by values, show
 * paths, and refuse bad parameters. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <trav.h>
#include <trav_render.h>

static trav_hmap *hill(void)
{
    trav_grid g = {201, 201, 0.25, 0.0, 50.0};
    trav_hmap *hm;
    assert_int_equal(trav_hmap_create(&g, NULL, &hm, NULL), TRAV_OK);
    float *z = trav_hmap_data_mut(hm);
    for (int j = 0; j < 201; j++)
        for (int i = 0; i < 201; i++) {
            double x = i * 0.25 - 25, y = 25 - j * 0.25;
            z[j * 201 + i] = (float)(2.5 * exp(-(x * x + y * y) / (2 * 5.1 * 5.1)));
        }
    return hm;
}

static int count_color(const trav_render_image *img, int r, int g, int b, int tol)
{
    const uint8_t *px = trav_render_image_pixels_const(img);
    int n = 0;
    for (int k = 0; k < trav_render_image_width(img) * trav_render_image_height(img); k++)
        if (abs(px[4 * k] - r) <= tol && abs(px[4 * k + 1] - g) <= tol && abs(px[4 * k + 2] - b) <= tol)
            n++;
    return n;
}

static void test_render_values_and_path(void **state)
{
    (void)state;
    trav_hmap *hm = hill();
    /* values: 0 in the west half, 1 in the east half, on a 1 m grid */
    trav_grid vg;
    assert_int_equal(trav_hmap_sample_grid(hm, 1.0, &vg, NULL), TRAV_OK);
    float *v = malloc(sizeof(float) * vg.nx * vg.ny);
    for (int j = 0; j < vg.ny; j++)
        for (int i = 0; i < vg.nx; i++)
            v[j * vg.nx + i] = i < vg.nx / 2 ? 0.0f : 1.0f;
    trav_render_3d_params p = trav_render_3d_params_default();
    p.width_px = 320;
    p.height_px = 240;
    p.scale.cmap = TRAV_RENDER_CMAP_TRAV;
    p.scale.vmin = 0;
    p.scale.vmax = 1;
    p.azimuth_deg = 180; /* from the south: west on the left, east on the right */
    p.arrow_heading_rad = 0.0;
    double xy[4] = {5, 5, 45, 45};
    trav_render_3d_path path = {xy, 2, {255, 0, 255, 255}};
    trav_render_image *img;
    trav_error err;
    trav_status st = trav_render_3d_draw(hm, v, &vg, &p, &path, 1, &img, &err);
    if (st == TRAV_E_INTERNAL) /* a build with OSMesa whose renderer fails: a failure */
        fail_msg("OSMesa failed: %s", err.msg);
    assert_int_equal(st, TRAV_OK);
    assert_int_equal(trav_render_image_width(img), 320);
    /* the left half is reddish (L = 0), the right half greenish (L = 1) */
    const uint8_t *px = trav_render_image_pixels_const(img);
    long red_left = 0, green_right = 0;
    for (int y = 60; y < 180; y++)
        for (int x = 0; x < 320; x++) {
            const uint8_t *c = px + (y * 320 + x) * 4;
            if (x < 140 && c[0] > c[1] + 40) red_left++;
            if (x > 180 && c[1] > c[0] + 40) green_right++;
        }
    assert_true(red_left > 2000);
    assert_true(green_right > 2000);
    /* the magenta path is visible, the background is white at the corners */
    assert_true(count_color(img, 255, 0, 255, 60) > 50);
    assert_true(px[0] == 255 && px[1] == 255 && px[2] == 255);
    const char *dir = getenv("TRAV_TEST_OUT");
    if (dir) {
        char path_png[512];
        snprintf(path_png, sizeof path_png, "%s/render3d_test.png", dir);
        assert_int_equal(trav_render_image_write_png(img, path_png, NULL), TRAV_OK);
    }
    trav_render_image_destroy(img);
    free(v);
    trav_hmap_destroy(hm);
}

static void test_render_height_colours_lit(void **state)
{
    (void)state;
    trav_hmap *hm = hill();
    trav_render_3d_params p = trav_render_3d_params_default();
    p.width_px = 200;
    p.height_px = 200;
    p.elevation_deg = 90; /* straight down: north up, west left */
    p.azimuth_deg = 180;
    trav_render_image *img;
    trav_status st = trav_render_3d_draw(hm, NULL, NULL, &p, NULL, 0, &img, NULL);
    if (st == TRAV_E_INTERNAL) fail_msg("OSMesa failed");
    assert_int_equal(st, TRAV_OK);
    /* the sun is in the north-west: the NW flank is brighter than the SE one */
    trav_render_rgba nw = trav_render_image_get(img, 82,
                                                82), se = trav_render_image_get(img, 118, 118);
    assert_true(nw.r + nw.g + nw.b > se.r + se.g + se.b + 30);
    trav_render_image_destroy(img);
    trav_hmap_destroy(hm);
}

static void test_render_bad_params(void **state)
{
    (void)state;
    trav_hmap *hm = hill();
    trav_render_3d_params p = trav_render_3d_params_default();
    trav_render_image *img = NULL;
    trav_error err;
    p.width_px = 0;
    assert_int_equal(trav_render_3d_draw(hm, NULL, NULL, &p, NULL, 0, &img, &err), TRAV_E_INVALID);
    assert_null(img);
    p = trav_render_3d_params_default();
    p.elevation_deg = -5;
    assert_int_equal(trav_render_3d_draw(hm, NULL, NULL, &p, NULL, 0, &img, &err), TRAV_E_INVALID);
    p = trav_render_3d_params_default();
    p.z_scale = NAN;
    assert_int_equal(trav_render_3d_draw(hm, NULL, NULL, &p, NULL, 0, &img, &err), TRAV_E_INVALID);
    float v[4] = {0};
    assert_int_equal(trav_render_3d_draw(hm, v, NULL, NULL, NULL, 0, &img, &err), TRAV_E_INVALID);
    assert_int_equal(trav_render_3d_draw(NULL, NULL, NULL, NULL, NULL, 0, &img, &err),
                     TRAV_E_INVALID);
    trav_hmap_destroy(hm);
}

int main(void)
{
    /* the core never has OSMesa: the renders are libtrav-render's */
    if (trav_has_feature("osmesa")) {
        fprintf(stderr, "test_render3d: the core library claims the osmesa feature\n");
        return 1;
    }
    if (!trav_render_has_feature("osmesa")) {
        printf("skip: libtrav-render was built without OSMesa (WITH_OSMESA=0)\n");
        return 77; /* tests/run_all.sh: skipped, not passed */
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_render_values_and_path),
        cmocka_unit_test(test_render_height_colours_lit),
        cmocka_unit_test(test_render_bad_params),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
