/* Tests of trav/image.h: PNG (decoded back by a small reader built on zlib's
 * uncompress), colour maps, colour scales, rasters, hillshade, font, drawing
 * and layouts. */
#define _DEFAULT_SOURCE /* mkdtemp */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <zlib.h>

#include "trav/image.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ------------------------------------------------------------------------
 * A minimal PNG reader: checks the signature, every chunk's CRC and the
 * IHDR fields, inflates the IDATs with uncompress() and undoes the filters.
 * ------------------------------------------------------------------------ */

typedef struct {
    uint32_t w, h;
    int depth, color_type, interlace;
    int channels;
    uint8_t *px; /* w * h * channels */
    int n_chunks;
    int filters_seen[5];
} png_dec;

static uint32_t rd32(const uint8_t *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

static int paeth(int a, int b, int c)
{
    int p = a + b - c, pa = abs(p - a), pb = abs(p - b), pc = abs(p - c);
    if (pa <= pb && pa <= pc)
        return a;
    return pb <= pc ? b : c;
}

/* Returns 0 on success, a negative step number on failure. */
static int png_decode(const uint8_t *buf, size_t len, png_dec *d)
{
    static const uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    memset(d, 0, sizeof *d);
    if (len < 8 || memcmp(buf, sig, 8))
        return -1;
    size_t pos = 8;
    uint8_t *idat = NULL;
    size_t idat_len = 0;
    int seen_ihdr = 0, seen_iend = 0;
    while (pos + 12 <= len) {
        uint32_t clen = rd32(buf + pos);
        if (pos + 12 + clen > len)
            return -2;
        const uint8_t *type = buf + pos + 4, *data = buf + pos + 8;
        uint32_t crc = (uint32_t)crc32(0, type, clen + 4);
        if (crc != rd32(data + clen))
            return -3;
        d->n_chunks++;
        if (!memcmp(type, "IHDR", 4)) {
            if (clen != 13 || seen_ihdr || d->n_chunks != 1)
                return -4;
            seen_ihdr = 1;
            d->w = rd32(data);
            d->h = rd32(data + 4);
            d->depth = data[8];
            d->color_type = data[9];
            if (data[10] != 0 || data[11] != 0)
                return -5;
            d->interlace = data[12];
        } else if (!memcmp(type, "IDAT", 4)) {
            idat = realloc(idat, idat_len + clen + 1);
            memcpy(idat + idat_len, data, clen);
            idat_len += clen;
        } else if (!memcmp(type, "IEND", 4)) {
            seen_iend = 1;
            pos += 12 + clen;
            break;
        }
        pos += 12 + clen;
    }
    if (!seen_ihdr || !seen_iend || pos != len || !idat)
        return -6;
    switch (d->color_type) {
    case 0: d->channels = 1; break;
    case 2: d->channels = 3; break;
    case 4: d->channels = 2; break;
    case 6: d->channels = 4; break;
    default: return -7;
    }
    size_t stride = (size_t)d->w * d->channels;
    uLongf raw_len = (uLongf)((stride + 1) * d->h);
    uint8_t *raw = malloc(raw_len);
    uLongf got = raw_len;
    if (uncompress(raw, &got, idat, idat_len) != Z_OK || got != raw_len) {
        free(raw);
        free(idat);
        return -8;
    }
    free(idat);
    d->px = malloc(stride * d->h);
    int bpp = d->channels;
    for (uint32_t y = 0; y < d->h; y++) {
        const uint8_t *f = raw + y * (stride + 1);
        uint8_t *cur = d->px + y * stride;
        const uint8_t *prev = y ? d->px + (y - 1) * stride : NULL;
        if (f[0] > 4) {
            free(raw);
            return -9;
        }
        d->filters_seen[f[0]]++;
        for (size_t i = 0; i < stride; i++) {
            int a = i >= (size_t)bpp ? cur[i - bpp] : 0;
            int b = prev ? prev[i] : 0;
            int c = prev && i >= (size_t)bpp ? prev[i - bpp] : 0;
            int x = f[1 + i], v;
            switch (f[0]) {
            case 0: v = x; break;
            case 1: v = x + a; break;
            case 2: v = x + b; break;
            case 3: v = x + ((a + b) >> 1); break;
            default: v = x + paeth(a, b, c); break;
            }
            cur[i] = (uint8_t)v;
        }
    }
    free(raw);
    return 0;
}

static uint8_t *encode(const trav_render_image *img, size_t *len)
{
    size_t cap = trav_render_image_png_bound(img);
    uint8_t *buf = malloc(cap);
    assert_non_null(buf);
    trav_error err;
    assert_int_equal(trav_render_image_encode_png(img, buf, cap, len, &err), TRAV_OK);
    assert_true(*len <= cap);
    return buf;
}

static const trav_render_rgba WHITE = {255, 255, 255, 255};
static const trav_render_rgba BLACK = {0, 0, 0, 255};

/* A test image with smooth gradients, noise and flat areas, so that
 * different rows prefer different filters. */
static trav_render_image *pattern_image(int w, int h, int alpha, int grey)
{
    trav_render_image *img;
    assert_int_equal(trav_render_image_create(w, h, WHITE, &img, NULL), TRAV_OK);
    uint8_t *p = trav_render_image_pixels(img);
    uint32_t s = 12345;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            s = s * 1103515245u + 12345u;
            uint8_t *q = p + 4 * (y * w + x);
            uint8_t noise = (uint8_t)(s >> 24);
            int band = (y / 4) % 4;
            q[0] = band == 0 ? (uint8_t)(x * 7) : band == 1 ? noise : band == 2 ? 80 : (uint8_t)(x + y);
            q[1] = grey ? q[0] : (uint8_t)(y * 3 + x);
            q[2] = grey ? q[0] : (uint8_t)(255 - x);
            q[3] = alpha ? (uint8_t)(x * 255 / (w - 1)) : 255;
        }
    return img;
}

static void check_roundtrip(const trav_render_image *img, int want_type)
{
    size_t len;
    uint8_t *buf = encode(img, &len);
    png_dec d;
    assert_int_equal(png_decode(buf, len, &d), 0);
    assert_int_equal(d.w, trav_render_image_width(img));
    assert_int_equal(d.h, trav_render_image_height(img));
    assert_int_equal(d.depth, 8);
    assert_int_equal(d.color_type, want_type);
    assert_int_equal(d.interlace, 0);
    assert_int_equal(d.n_chunks, 3);
    const uint8_t *p = trav_render_image_pixels_const(img);
    size_t n = (size_t)d.w * d.h;
    for (size_t k = 0; k < n; k++) {
        const uint8_t *s = p + 4 * k, *q = d.px + k * d.channels;
        switch (d.channels) {
        case 1: assert_int_equal(q[0], s[0]); break;
        case 2: assert_int_equal(q[0], s[0]); assert_int_equal(q[1], s[3]); break;
        case 3: assert_memory_equal(q, s, 3); break;
        default: assert_memory_equal(q, s, 4); break;
        }
    }
    free(d.px);
    free(buf);
}

static void test_png_roundtrip_rgb(void **state)
{
    (void)state;
    trav_render_image *img = pattern_image(61, 37, 0, 0);
    check_roundtrip(img, 2);
    trav_render_image_destroy(img);
}

static void test_png_roundtrip_rgba_grey(void **state)
{
    (void)state;
    trav_render_image *img = pattern_image(40, 33, 1, 0);
    check_roundtrip(img, 6);
    trav_render_image_destroy(img);
    img = pattern_image(50, 20, 0, 1);
    check_roundtrip(img, 0);
    trav_render_image_destroy(img);
    img = pattern_image(17, 9, 1, 1);
    check_roundtrip(img, 4);
    trav_render_image_destroy(img);
    /* 1 x 1 */
    trav_render_rgba c = {10, 20, 30, 255};
    assert_int_equal(trav_render_image_create(1, 1, c, &img, NULL), TRAV_OK);
    check_roundtrip(img, 2);
    trav_render_image_destroy(img);
}

/* A known image, byte for byte: 3 x 2 RGB. */
static void test_png_known_pixels(void **state)
{
    (void)state;
    trav_render_image *img;
    assert_int_equal(trav_render_image_create(3, 2, BLACK, &img, NULL), TRAV_OK);
    uint8_t *p = trav_render_image_pixels(img);
    const uint8_t want[6][3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255},
                                {255, 255, 0}, {0, 255, 255}, {12, 34, 56}};
    for (int k = 0; k < 6; k++)
        memcpy(p + 4 * k, want[k], 3);
    size_t len;
    uint8_t *buf = encode(img, &len);
    /* IHDR immediately after the signature, with its fixed layout. */
    assert_int_equal(rd32(buf + 8), 13);
    assert_memory_equal(buf + 12, "IHDR", 4);
    assert_int_equal(rd32(buf + 16), 3);
    assert_int_equal(rd32(buf + 20), 2);
    assert_memory_equal(buf + len - 8, "IEND", 4);
    png_dec d;
    assert_int_equal(png_decode(buf, len, &d), 0);
    assert_int_equal(d.channels, 3);
    assert_memory_equal(d.px, want, 18);
    /* A flipped bit anywhere in a chunk breaks its CRC. */
    buf[30] ^= 0x10;
    free(d.px);
    assert_int_not_equal(png_decode(buf, len, &d), 0);
    free(buf);
    trav_render_image_destroy(img);
}

static void test_png_filters_used(void **state)
{
    (void)state;
    trav_render_image *img = pattern_image(128, 64, 0, 0);
    size_t len;
    uint8_t *buf = encode(img, &len);
    png_dec d;
    assert_int_equal(png_decode(buf, len, &d), 0);
    int kinds = 0;
    for (int f = 0; f < 5; f++)
        kinds += d.filters_seen[f] > 0;
    assert_true(kinds >= 2); /* the per-row choice really chooses */
    /* Compresses: much smaller than raw. */
    assert_true(len < (size_t)128 * 64 * 3);
    free(d.px);
    free(buf);
    trav_render_image_destroy(img);
}

static void test_png_bufsize_and_args(void **state)
{
    (void)state;
    trav_render_image *img = pattern_image(64, 64, 0, 0);
    uint8_t small[200];
    size_t len = 99;
    trav_error err;
    assert_int_equal(trav_render_image_encode_png(img, small, sizeof small, &len, &err),
                     TRAV_E_BUFSIZE);
    assert_int_equal(len, 0);
    assert_int_equal(trav_render_image_encode_png(NULL, small, sizeof small, &len, &err),
                     TRAV_E_INVALID);
    assert_int_equal(trav_render_image_encode_png(img, NULL, 0, &len, &err), TRAV_E_INVALID);
    assert_int_equal(trav_render_image_png_bound(NULL), 0);
    trav_render_image_destroy(img);
}

static void test_png_write_file(void **state)
{
    (void)state;
    char dir[] = "/tmp/trav_image_XXXXXX";
    assert_non_null(mkdtemp(dir));
    char path[256];
    snprintf(path, sizeof path, "%s/a.png", dir);
    trav_render_image *img = pattern_image(30, 20, 0, 0);
    trav_error err;
    assert_int_equal(trav_render_image_write_png(img, path, &err), TRAV_OK);
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    uint8_t buf[65536];
    size_t len = fread(buf, 1, sizeof buf, f);
    fclose(f);
    png_dec d;
    assert_int_equal(png_decode(buf, len, &d), 0);
    assert_int_equal(d.w, 30);
    free(d.px);
    /* Unwritable: a missing directory. The message names the file. */
    char bad[300];
    snprintf(bad, sizeof bad, "%s/no/such/dir/b.png", dir);
    assert_int_equal(trav_render_image_write_png(img, bad, &err), TRAV_E_IO);
    assert_non_null(strstr(err.msg, "b.png"));
    assert_int_equal(trav_render_image_write_png(img, "", &err), TRAV_E_INVALID);
    assert_int_equal(trav_render_image_write_png(NULL, path, &err), TRAV_E_INVALID);
    /* Nothing but a.png is left behind (no temporary files). */
    char cmd[400];
    snprintf(cmd, sizeof cmd, "test $(ls -A %s | wc -l) -eq 1", dir);
    assert_int_equal(system(cmd), 0);
    remove(path);
    rmdir(dir);
    trav_render_image_destroy(img);
}

static void test_image_create_bad(void **state)
{
    (void)state;
    trav_render_image *img = (trav_render_image *)0x1;
    trav_error err;
    assert_int_equal(trav_render_image_create(0, 5, WHITE, &img, &err), TRAV_E_INVALID);
    assert_null(img);
    assert_int_equal(trav_render_image_create(5, -1, WHITE, &img, &err), TRAV_E_INVALID);
    assert_int_equal(trav_render_image_create(TRAV_RENDER_IMAGE_MAX_DIM + 1, 1, WHITE, &img, &err),
                     TRAV_E_INVALID);
    assert_int_equal(trav_render_image_create(5, 5, WHITE, NULL, &err), TRAV_E_INVALID);
    trav_render_image_destroy(NULL);
    assert_int_equal(trav_render_image_width(NULL), 0);
    trav_render_rgba c = trav_render_image_get(NULL, 0, 0);
    assert_int_equal(c.a, 0);
}

/* ------------------------------------------------------------------------
 * Colour maps
 * ------------------------------------------------------------------------ */

static double luminance(trav_render_rgba c)
{
    /* Relative luminance from linearised sRGB. */
    double v[3] = {c.r / 255.0, c.g / 255.0, c.b / 255.0};
    for (int k = 0; k < 3; k++)
        v[k] = v[k] <= 0.04045 ? v[k] / 12.92 : pow((v[k] + 0.055) / 1.055, 2.4);
    return 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2];
}

static void test_cmap_endpoints(void **state)
{
    (void)state;
    trav_render_rgba c = trav_render_colormap_lookup(TRAV_RENDER_CMAP_VIRIDIS, 0.0);
    assert_int_equal(c.r, 68);
    assert_int_equal(c.g, 1);
    assert_int_equal(c.b, 84);
    assert_int_equal(c.a, 255);
    c = trav_render_colormap_lookup(TRAV_RENDER_CMAP_VIRIDIS, 1.0);
    assert_int_equal(c.r, 253);
    assert_int_equal(c.g, 231);
    assert_int_equal(c.b, 37);
    /* matplotlib viridis(0.5) = (33, 145, 140) */
    c = trav_render_colormap_lookup(TRAV_RENDER_CMAP_VIRIDIS, 128.0 / 255.0);
    assert_true(abs(c.r - 33) <= 1 && abs(c.g - 145) <= 1 && abs(c.b - 140) <= 1);
    /* Clamping. */
    trav_render_rgba lo = trav_render_colormap_lookup(TRAV_RENDER_CMAP_VIRIDIS, -3.0);
    assert_int_equal(lo.r, 68);
    /* NaN and unknown maps are transparent. */
    assert_int_equal(trav_render_colormap_lookup(TRAV_RENDER_CMAP_VIRIDIS, NAN).a, 0);
    assert_int_equal(trav_render_colormap_lookup((trav_render_cmap)99, 0.5).a, 0);

    /* trav: red = poor at 0, green = good at 1; trav_r the reverse. */
    trav_render_rgba p = trav_render_colormap_lookup(TRAV_RENDER_CMAP_TRAV, 0.0);
    trav_render_rgba g = trav_render_colormap_lookup(TRAV_RENDER_CMAP_TRAV, 1.0);
    assert_true(p.r > 150 && p.g < 60);
    assert_true(g.g > g.r && g.g > g.b);
    for (double t = 0; t <= 1.0; t += 0.05) {
        trav_render_rgba a = trav_render_colormap_lookup(TRAV_RENDER_CMAP_TRAV, t);
        trav_render_rgba b = trav_render_colormap_lookup(TRAV_RENDER_CMAP_TRAV_R, 1.0 - t);
        assert_memory_equal(&a, &b, 4);
    }
    /* cost: cheap pale, expensive dark. */
    assert_true(luminance(trav_render_colormap_lookup(TRAV_RENDER_CMAP_COST, 0.0)) >
                luminance(trav_render_colormap_lookup(TRAV_RENDER_CMAP_COST, 1.0)) + 0.5);
    /* gray */
    assert_int_equal(trav_render_colormap_lookup(TRAV_RENDER_CMAP_GRAY, 0.0).r, 0);
    assert_int_equal(trav_render_colormap_lookup(TRAV_RENDER_CMAP_GRAY, 1.0).b, 255);
    /* diverging: blue, near-white centre, red */
    trav_render_rgba d0 = trav_render_colormap_lookup(TRAV_RENDER_CMAP_DIVERGING, 0.0);
    trav_render_rgba dm = trav_render_colormap_lookup(TRAV_RENDER_CMAP_DIVERGING, 0.5);
    trav_render_rgba d1 = trav_render_colormap_lookup(TRAV_RENDER_CMAP_DIVERGING, 1.0);
    assert_true(d0.b > d0.r);
    assert_true(d1.r > d1.b);
    assert_true(dm.r > 240 && dm.g > 240 && dm.b > 240);
}

static void test_cmap_monotonic_luminance(void **state)
{
    (void)state;
    /* viridis and gray rise, cost falls, over 256 steps.  8-bit rounding
     * makes viridis dip by < 0.2 % at two steps (matplotlib's own 8-bit table
     * does too), so single steps get that tolerance and every 8 steps must
     * rise strictly. */
    double prev_v = -1, prev_g = -1, prev_c = 2;
    for (int k = 0; k + 8 <= 255; k++)
        assert_true(
            luminance(trav_render_colormap_lookup(TRAV_RENDER_CMAP_VIRIDIS, (k + 8) / 255.0)) >
            luminance(trav_render_colormap_lookup(TRAV_RENDER_CMAP_VIRIDIS, k / 255.0)));
    for (int k = 0; k <= 255; k++) {
        double t = k / 255.0;
        double v = luminance(trav_render_colormap_lookup(TRAV_RENDER_CMAP_VIRIDIS, t));
        double g = luminance(trav_render_colormap_lookup(TRAV_RENDER_CMAP_GRAY, t));
        double c = luminance(trav_render_colormap_lookup(TRAV_RENDER_CMAP_COST, t));
        assert_true(v >= prev_v * (1 - 3e-3));
        assert_true(g > prev_g);
        assert_true(c <= prev_c);
        prev_v = v;
        prev_g = g;
        prev_c = c;
    }
    /* diverging: luminance peaks in the middle. */
    assert_true(luminance(trav_render_colormap_lookup(TRAV_RENDER_CMAP_DIVERGING, 0.5)) >
                luminance(trav_render_colormap_lookup(TRAV_RENDER_CMAP_DIVERGING, 0.1)));
    assert_true(luminance(trav_render_colormap_lookup(TRAV_RENDER_CMAP_DIVERGING, 0.5)) >
                luminance(trav_render_colormap_lookup(TRAV_RENDER_CMAP_DIVERGING, 0.9)));
}

static void test_cmap_names(void **state)
{
    (void)state;
    for (int k = 0; k < TRAV_RENDER_CMAP_COUNT; k++) {
        trav_render_cmap c;
        const char *name = trav_render_colormap_name((trav_render_cmap)k);
        assert_non_null(name);
        assert_int_equal(trav_render_colormap_parse(name, &c, NULL), TRAV_OK);
        assert_int_equal(c, k);
    }
    trav_render_cmap c;
    assert_int_equal(trav_render_colormap_parse("grey", &c, NULL), TRAV_OK);
    assert_int_equal(c, TRAV_RENDER_CMAP_GRAY);
    assert_int_equal(trav_render_colormap_parse("VIRIDIS", &c, NULL), TRAV_OK);
    trav_error err;
    assert_int_equal(trav_render_colormap_parse("jet", &c, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "jet"));
    assert_null(trav_render_colormap_name((trav_render_cmap)-1));
    assert_null(trav_render_colormap_name((trav_render_cmap)TRAV_RENDER_CMAP_COUNT));
}

static void test_colorscale_resolve(void **state)
{
    (void)state;
    float v[5] = {1.0f, NAN, -2.0f, 4.0f, INFINITY};
    trav_render_colorscale cs = trav_render_colorscale_default();
    assert_int_equal(trav_render_colorscale_resolve(&cs, v, 5, NULL), TRAV_OK);
    assert_true(cs.vmin == -2.0 && cs.vmax == 4.0);
    /* vmin >= vmax: automatic */
    cs = trav_render_colorscale_default();
    cs.vmin = 3;
    cs.vmax = 3;
    assert_int_equal(trav_render_colorscale_resolve(&cs, v, 5, NULL), TRAV_OK);
    assert_true(cs.vmin < cs.vmax);
    /* a given range is kept */
    cs = trav_render_colorscale_default();
    cs.vmin = 0;
    cs.vmax = 10;
    assert_int_equal(trav_render_colorscale_resolve(&cs, v, 5, NULL), TRAV_OK);
    assert_true(cs.vmin == 0 && cs.vmax == 10);
    assert_true(trav_render_colorscale_norm(&cs, 5.0) == 0.5);
    assert_true(trav_render_colorscale_norm(&cs, 50.0) == 1.0);
    assert_true(isnan(trav_render_colorscale_norm(&cs, NAN)));
    /* diverging: symmetric */
    cs = trav_render_colorscale_default();
    cs.cmap = TRAV_RENDER_CMAP_DIVERGING;
    assert_int_equal(trav_render_colorscale_resolve(&cs, v, 5, NULL), TRAV_OK);
    assert_true(cs.vmin == -4.0 && cs.vmax == 4.0);
    /* constant field and all-NaN */
    float k3[3] = {2, 2, 2}, nn[2] = {NAN, NAN};
    cs = trav_render_colorscale_default();
    assert_int_equal(trav_render_colorscale_resolve(&cs, k3, 3, NULL), TRAV_OK);
    assert_true(cs.vmin == 1.5 && cs.vmax == 2.5);
    cs = trav_render_colorscale_default();
    assert_int_equal(trav_render_colorscale_resolve(&cs, nn, 2, NULL), TRAV_OK);
    assert_true(cs.vmin == 0 && cs.vmax == 1);
    /* log scale: positive values only; norm of a decade */
    cs = trav_render_colorscale_default();
    cs.log_scale = 1;
    assert_int_equal(trav_render_colorscale_resolve(&cs, v, 5, NULL), TRAV_OK);
    assert_true(cs.vmin == 1.0 && cs.vmax == 4.0);
    assert_true(fabs(trav_render_colorscale_norm(&cs, 2.0) - 0.5) < 1e-12);
    assert_true(isnan(trav_render_colorscale_norm(&cs, -1.0)));
    cs.vmin = -1;
    cs.vmax = 10;
    trav_error err;
    assert_int_equal(trav_render_colorscale_resolve(&cs, v, 5, &err), TRAV_E_INVALID);
    cs = trav_render_colorscale_default();
    cs.vmin = -INFINITY;
    assert_int_equal(trav_render_colorscale_resolve(&cs, v, 5, &err), TRAV_E_INVALID);
    cs = trav_render_colorscale_default();
    cs.cmap = (trav_render_cmap)42;
    assert_int_equal(trav_render_colorscale_resolve(&cs, v, 5, &err), TRAV_E_INVALID);
    assert_int_equal(trav_render_colorscale_resolve(NULL, v, 5, &err), TRAV_E_INVALID);
}

static void test_ticks(void **state)
{
    (void)state;
    trav_render_colorscale cs = trav_render_colorscale_default();
    cs.vmin = 0;
    cs.vmax = 1;
    double t[64];
    int n = trav_render_colorscale_ticks(&cs, 6, t, 64);
    assert_int_equal(n, 6);
    assert_true(t[0] == 0 && fabs(t[5] - 1.0) < 1e-12);
    cs.vmin = -0.37;
    cs.vmax = 2.9;
    n = trav_render_colorscale_ticks(&cs, 5, t, 64);
    assert_true(n >= 3 && n <= 9);
    for (int k = 0; k < n; k++)
        assert_true(t[k] >= cs.vmin && t[k] <= cs.vmax);
    /* the paper's cost range on a log scale: 0.1, 1, 10 */
    cs.vmin = 0.1;
    cs.vmax = 11;
    cs.log_scale = 1;
    n = trav_render_colorscale_ticks(&cs, 6, t, 64);
    assert_int_equal(n, 3);
    assert_true(fabs(t[0] - 0.1) < 1e-12 && fabs(t[2] - 10) < 1e-9);
    cs.vmin = 0.5;
    cs.vmax = 3;
    n = trav_render_colorscale_ticks(&cs, 6, t, 64);
    assert_true(n >= 2); /* 0.5, 1, 2 */
    char buf[32];
    trav_render_format_tick(0.30000000000000004, 0.1, buf, sizeof buf);
    assert_string_equal(buf, "0.3");
    trav_render_format_tick(-1e-17, 0.2, buf, sizeof buf);
    assert_string_equal(buf, "0");
    trav_render_format_tick(-0.001, 0.5, buf, sizeof buf);
    assert_string_equal(buf, "0.0");
    trav_render_format_tick(0.25, 0.25, buf, sizeof buf);
    assert_string_equal(buf, "0.25");
    trav_render_format_tick(150, 50, buf, sizeof buf);
    assert_string_equal(buf, "150");
    trav_render_format_tick(2.5e6, 5e5, buf, sizeof buf);
    assert_string_equal(buf, "2.5e+06");
}

/* ------------------------------------------------------------------------
 * Rasters
 * ------------------------------------------------------------------------ */

static void test_from_raster(void **state)
{
    (void)state;
    /* 3 x 2 grid, row 0 (north) low, row 1 high; one NaN. */
    float v[6] = {0, 0, NAN, 1, 1, 1};
    trav_render_colorscale cs = trav_render_colorscale_default();
    cs.cmap = TRAV_RENDER_CMAP_GRAY;
    trav_render_image *img;
    trav_error err;
    assert_int_equal(trav_render_image_from_raster(v, 3, 2, &cs, 1.0, &img, &err), TRAV_OK);
    assert_int_equal(trav_render_image_width(img), 3);
    assert_int_equal(trav_render_image_height(img), 2);
    assert_int_equal(trav_render_image_get(img, 0, 0).r, 0);   /* north row at the top */
    assert_int_equal(trav_render_image_get(img, 0, 1).r, 255);
    trav_render_rgba nd = trav_render_image_get(img, 2, 0);
    assert_int_equal(nd.r, 200);                        /* nodata grey */
    assert_true(isnan(cs.vmin));                        /* input untouched */
    trav_render_image_destroy(img);
    /* scale 3 replicates */
    assert_int_equal(trav_render_image_from_raster(v, 3, 2, &cs, 3.0, &img, &err), TRAV_OK);
    assert_int_equal(trav_render_image_width(img), 9);
    assert_int_equal(trav_render_image_height(img), 6);
    assert_int_equal(trav_render_image_get(img, 2, 2).r, 0);
    assert_int_equal(trav_render_image_get(img, 2, 3).r, 255);
    trav_render_image_destroy(img);
    /* scale 0.5 averages the finite values */
    float w[16];
    for (int k = 0; k < 16; k++)
        w[k] = (float)(k % 2);
    w[0] = NAN;
    cs.vmin = 0;
    cs.vmax = 1;
    assert_int_equal(trav_render_image_from_raster(w, 4, 4, &cs, 0.5, &img, &err), TRAV_OK);
    assert_int_equal(trav_render_image_width(img), 2);
    /* box {NaN, 1, 0, 1}: mean 2/3 */
    assert_int_equal(trav_render_image_get(img, 0, 0).r, 170);
    assert_int_equal(trav_render_image_get(img, 1, 1).r, 128);
    trav_render_image_destroy(img);
    /* bad arguments */
    assert_int_equal(trav_render_image_from_raster(v, 0, 2, &cs, 1.0, &img, &err), TRAV_E_INVALID);
    assert_null(img);
    assert_int_equal(trav_render_image_from_raster(NULL, 3, 2, &cs, 1.0, &img, &err),
                     TRAV_E_INVALID);
    assert_int_equal(trav_render_image_from_raster(v, 3, 2, &cs, 0.0, &img, &err), TRAV_E_INVALID);
    assert_int_equal(trav_render_image_from_raster(v, 3, 2, &cs, NAN, &img, &err), TRAV_E_INVALID);
    assert_int_equal(trav_render_image_from_raster(v, 3, 2, &cs, 1e5, &img, &err), TRAV_E_INVALID);
    assert_int_equal(trav_render_image_from_raster(v, 3, 2, NULL, 1.0, &img, &err), TRAV_E_INVALID);
}

/* ------------------------------------------------------------------------
 * Hillshade
 * ------------------------------------------------------------------------ */

static trav_hmap *plane(int n, double cell, double ax, double ay)
{
    trav_grid g = {n, n, cell, 0.0, (n - 1) * cell};
    float *h = malloc(sizeof(float) * n * n);
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            double x = i * cell, y = g.y0_m - j * cell;
            h[j * n + i] = (float)(ax * x + ay * y);
        }
    trav_hmap *hm;
    assert_int_equal(trav_hmap_create(&g, h, &hm, NULL), TRAV_OK);
    free(h);
    return hm;
}

static void test_hillshade_flat_uniform(void **state)
{
    (void)state;
    trav_hmap *hm = plane(20, 0.5, 0, 0);
    float out[400];
    trav_render_hillshade_params p = trav_render_hillshade_params_default();
    assert_int_equal(trav_render_hillshade(hm, &p, out, 400, NULL), TRAV_OK);
    for (int k = 0; k < 400; k++)
        assert_true(fabs(out[k] - sin(45 * M_PI / 180)) < 1e-6);
    p.altitude_deg = 90;
    assert_int_equal(trav_render_hillshade(hm, &p, out, 400, NULL), TRAV_OK);
    assert_true(fabs(out[123] - 1.0) < 1e-6);
    trav_hmap_destroy(hm);
}

static void test_hillshade_facing_sun(void **state)
{
    (void)state;
    trav_render_hillshade_params p = trav_render_hillshade_params_default(); /* sun from the NW */
    /* Rising towards the south-east: faces the north-west sun. */
    trav_hmap *towards = plane(16, 0.25, 0.3, -0.3);
    trav_hmap *away = plane(16, 0.25, -0.3, 0.3);
    float a[256], b[256];
    assert_int_equal(trav_render_hillshade(towards, &p, a, 256, NULL), TRAV_OK);
    assert_int_equal(trav_render_hillshade(away, &p, b, 256, NULL), TRAV_OK);
    double flat = sin(45 * M_PI / 180);
    for (int k = 0; k < 256; k++) {
        assert_true(a[k] > flat);
        assert_true(b[k] < flat);
        /* Exact for a plane (edges too, being one-sided there):
         * n = (-gx, -gy, 1)/|.|, L = (sin az cos alt, cos az cos alt, sin alt). */
        double gx = 0.3, gy = -0.3;
        double az = 315 * M_PI / 180, alt = 45 * M_PI / 180;
        double want = (-gx * sin(az) * cos(alt) - gy * cos(az) * cos(alt) + sin(alt)) /
                      sqrt(1 + gx * gx + gy * gy);
        assert_true(fabs(a[k] - want) < 1e-5);
    }
    /* Sun from the east on a slope falling to the east: lit; z factor
     * steepens the slope and lights it more. */
    trav_hmap *east = plane(16, 0.25, -0.2, 0);
    p.azimuth_deg = 90;
    assert_int_equal(trav_render_hillshade(east, &p, a, 256, NULL), TRAV_OK);
    p.z_factor = 2;
    assert_int_equal(trav_render_hillshade(east, &p, b, 256, NULL), TRAV_OK);
    assert_true(a[100] > flat && b[100] > a[100]);
    trav_hmap_destroy(towards);
    trav_hmap_destroy(away);
    trav_hmap_destroy(east);
}

static void test_hillshade_cell_size(void **state)
{
    (void)state;
    /* The same heights over a larger cell are a gentler slope. */
    trav_grid g1 = {8, 8, 0.1, 0, 0.7}, g2 = {8, 8, 1.0, 0, 7};
    float h[64];
    for (int k = 0; k < 64; k++)
        h[k] = (float)(0.05 * (k % 8));
    trav_hmap *a, *b;
    assert_int_equal(trav_hmap_create(&g1, h, &a, NULL), TRAV_OK);
    assert_int_equal(trav_hmap_create(&g2, h, &b, NULL), TRAV_OK);
    trav_render_hillshade_params p = trav_render_hillshade_params_default();
    float sa[64], sb[64];
    assert_int_equal(trav_render_hillshade(a, &p, sa, 64, NULL), TRAV_OK);
    assert_int_equal(trav_render_hillshade(b, &p, sb, 64, NULL), TRAV_OK);
    double flat = sin(45 * M_PI / 180);
    assert_true(fabs(sb[27] - flat) < fabs(sa[27] - flat));
    trav_hmap_destroy(a);
    trav_hmap_destroy(b);
}

static void test_hillshade_grid_and_threads(void **state)
{
    (void)state;
    int n = 64;
    trav_grid g = {n, n, 0.2, 10, 30};
    float *h = malloc(sizeof(float) * n * n);
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++)
            h[j * n + i] = (float)(2.0 * exp(-((i - 30) * (i - 30) + (j - 25) * (j - 25)) / 150.0));
    trav_hmap *hm;
    assert_int_equal(trav_hmap_create(&g, h, &hm, NULL), TRAV_OK);
    float *a = malloc(sizeof(float) * n * n), *b = malloc(sizeof(float) * n * n);
    trav_render_hillshade_params p = trav_render_hillshade_params_default();
    p.n_threads = 1;
    assert_int_equal(trav_render_hillshade(hm, &p, a, (size_t)n * n, NULL), TRAV_OK);
    p.n_threads = 3;
    assert_int_equal(trav_render_hillshade(hm, &p, b, (size_t)n * n, NULL), TRAV_OK);
    assert_memory_equal(a, b, sizeof(float) * n * n);
    /* On the heightmap's own grid the grid variant agrees. */
    assert_int_equal(trav_render_hillshade_grid(hm, &p, &g, b, (size_t)n * n, NULL), TRAV_OK);
    for (int k = 0; k < n * n; k++)
        assert_true(fabs(a[k] - b[k]) < 1e-5);
    /* A target grid half off the terrain: NaN outside, values inside. */
    trav_grid t = {10, 10, 1.0, 10 + 0.2 * 63 - 4.5, 30};
    float s[100];
    assert_int_equal(trav_render_hillshade_grid(hm, &p, &t, s, 100, NULL), TRAV_OK);
    assert_false(isnan(s[0]));
    assert_true(isnan(s[9]));
    /* Errors. */
    trav_error err;
    assert_int_equal(trav_render_hillshade(hm, &p, a, 10, &err), TRAV_E_BUFSIZE);
    p.altitude_deg = 0;
    assert_int_equal(trav_render_hillshade(hm, &p, a, (size_t)n * n, &err), TRAV_E_INVALID);
    p = trav_render_hillshade_params_default();
    p.z_factor = -1;
    assert_int_equal(trav_render_hillshade(hm, &p, a, (size_t)n * n, &err), TRAV_E_INVALID);
    p = trav_render_hillshade_params_default();
    p.azimuth_deg = NAN;
    assert_int_equal(trav_render_hillshade(hm, &p, a, (size_t)n * n, &err), TRAV_E_INVALID);
    assert_int_equal(trav_render_hillshade(NULL, &p, a, (size_t)n * n, &err), TRAV_E_INVALID);
    p = trav_render_hillshade_params_default();
    t.cell_m = 0;
    assert_int_equal(trav_render_hillshade_grid(hm, &p, &t, s, 100, &err), TRAV_E_INVALID);
    free(a);
    free(b);
    free(h);
    trav_hmap_destroy(hm);
}

static void test_shade_blend(void **state)
{
    (void)state;
    trav_render_rgba c = {200, 100, 50, 255};
    trav_render_image *img;
    assert_int_equal(trav_render_image_create(2, 1, c, &img, NULL), TRAV_OK);
    float s[2] = {1.0f, 0.0f};
    assert_int_equal(trav_render_image_shade(img, s, 2, TRAV_RENDER_BLEND_MULTIPLY, 1.0, NULL),
                     TRAV_OK);
    assert_int_equal(trav_render_image_get(img, 0, 0).r, 200); /* fully lit: unchanged */
    assert_int_equal(trav_render_image_get(img, 1, 0).r, 0);   /* full shadow: black */
    float half[2] = {0.5f, NAN};
    trav_render_image_fill_rect(img, 0, 0, 2, 1, c);
    assert_int_equal(trav_render_image_shade(img, half, 2, TRAV_RENDER_BLEND_OVERLAY, 1.0, NULL),
                     TRAV_OK);
    assert_int_equal(trav_render_image_get(img, 0, 0).r, 200); /* overlay: 0.5 is neutral */
    assert_int_equal(trav_render_image_get(img, 1, 0).g, 100); /* NaN: untouched */
    trav_error err;
    assert_int_equal(trav_render_image_shade(img, s, 3, TRAV_RENDER_BLEND_MULTIPLY, 1.0, &err),
                     TRAV_E_SHAPE);
    assert_int_equal(trav_render_image_shade(img, s, 2, TRAV_RENDER_BLEND_MULTIPLY, 1.5, &err),
                     TRAV_E_INVALID);
    assert_int_equal(trav_render_image_shade(img, s, 2, (trav_render_blend)7, 1.0, &err),
                     TRAV_E_INVALID);
    trav_render_image_destroy(img);
}

/* ------------------------------------------------------------------------
 * Font and drawing
 * ------------------------------------------------------------------------ */

static void test_font(void **state)
{
    (void)state;
    uint8_t rows[TRAV_RENDER_FONT_H];
    for (int ch = 33; ch <= 126; ch++) {
        assert_int_equal(trav_render_font_glyph(ch, rows), 1);
        int ink = 0;
        for (int r = 0; r < TRAV_RENDER_FONT_H; r++) {
            assert_true(rows[r] < 32); /* 5 bits wide */
            ink += rows[r] != 0;
        }
        assert_true(ink > 0);
    }
    assert_int_equal(trav_render_font_glyph(' ', rows), 1);
    for (int r = 0; r < TRAV_RENDER_FONT_H; r++)
        assert_int_equal(rows[r], 0);
    /* Outside ASCII: the '?' glyph. */
    uint8_t q[TRAV_RENDER_FONT_H];
    trav_render_font_glyph('?', q);
    assert_int_equal(trav_render_font_glyph(200, rows), 0);
    assert_memory_equal(rows, q, TRAV_RENDER_FONT_H);
    /* Distinct glyphs for look-alikes. */
    uint8_t o[TRAV_RENDER_FONT_H], z[TRAV_RENDER_FONT_H];
    trav_render_font_glyph('O', o);
    trav_render_font_glyph('0', z);
    assert_memory_not_equal(o, z, TRAV_RENDER_FONT_H);

    int w, h;
    trav_render_text_size("abc", 2, &w, &h);
    assert_int_equal(w, (3 * 6 - 1) * 2);
    assert_int_equal(h, 7 * 2);
    trav_render_text_size("ab\nlonger", 1, &w, &h);
    assert_int_equal(w, 6 * 6 - 1);
    assert_int_equal(h, 15);
    trav_render_text_size("", 1, &w, &h);
    assert_int_equal(w, 0);

    trav_render_image *img;
    assert_int_equal(trav_render_image_create(40, 20, WHITE, &img, NULL), TRAV_OK);
    trav_render_image_draw_text(img, 2, 2, "L=1", 2, BLACK);
    int dark = 0;
    for (int y = 0; y < 20; y++)
        for (int x = 0; x < 40; x++)
            dark += trav_render_image_get(img, x, y).r == 0;
    assert_true(dark > 20);
    /* 'L' has its vertical stroke in column 0: pixels (2..3, 2..15) */
    assert_int_equal(trav_render_image_get(img, 2, 2).r, 0);
    assert_int_equal(trav_render_image_get(img, 3, 15).r, 0);
    assert_int_equal(trav_render_image_get(img, 1, 2).r, 255);
    trav_render_image_destroy(img);
}

/* Dark pixels (r < 128) in a rectangle. */
static int count_dark(const trav_render_image *img, int x0, int y0, int x1, int y1)
{
    int n = 0;
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++)
            n += trav_render_image_get(img, x, y).r < 128;
    return n;
}

/* Pixels of exactly colour c in a rectangle. */
static int count_colour(const trav_render_image *img, int x0, int y0, int x1, int y1,
                        trav_render_rgba c)
{
    int n = 0;
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++) {
            trav_render_rgba p = trav_render_image_get(img, x, y);
            n += p.r == c.r && p.g == c.g && p.b == c.b;
        }
    return n;
}

static void test_font_degree_utf8(void **state)
{
    (void)state;
    uint8_t deg[TRAV_RENDER_FONT_H], q[TRAV_RENDER_FONT_H], o[TRAV_RENDER_FONT_H];
    assert_int_equal(trav_render_font_glyph(TRAV_RENDER_FONT_DEGREE, deg), 1);
    trav_render_font_glyph('?', q);
    trav_render_font_glyph('o', o);
    int ink = 0;
    for (int r = 0; r < TRAV_RENDER_FONT_H; r++) {
        assert_true(deg[r] < 32);
        ink += deg[r] != 0;
    }
    assert_true(ink >= 3);
    assert_int_equal(deg[TRAV_RENDER_FONT_H - 1], 0); /* raised: a superscript ring */
    assert_memory_not_equal(deg, q, TRAV_RENDER_FONT_H);
    assert_memory_not_equal(deg, o, TRAV_RENDER_FONT_H);
    /* The other symbols. */
    const int extra[] = {0x00B2, 0x00B3, 0x00B5, 0x00B1, 0x00D7, 0x2212};
    for (size_t k = 0; k < sizeof extra / sizeof extra[0]; k++) {
        uint8_t rows[TRAV_RENDER_FONT_H];
        assert_int_equal(trav_render_font_glyph(extra[k], rows), 1);
        assert_memory_not_equal(rows, q, TRAV_RENDER_FONT_H);
    }
    assert_int_equal(trav_render_font_glyph(0x20AC, q), 0); /* euro: not in the font */

    /* UTF-8: one glyph per character. */
    int w, h;
    trav_render_text_size("45\xc2\xb0", 1, &w, &h);
    assert_int_equal(w, 3 * 6 - 1);
    trav_render_text_size("A0 = 100 m/s\xc2\xb2", 1, &w, &h);
    assert_int_equal(w, 13 * 6 - 1);
    trav_render_text_size("\xe2\x88\x92" "5", 1, &w, &h); /* U+2212 minus, 3 bytes */
    assert_int_equal(w, 2 * 6 - 1);
    trav_render_text_size("x\xff", 1, &w, &h); /* invalid UTF-8: one character per byte */
    assert_int_equal(w, 2 * 6 - 1);

    /* The degree sign renders non-empty pixels, the same in UTF-8 and as a
     * lone Latin-1 byte, and not as '?'. */
    trav_render_image *a, *b, *c;
    assert_int_equal(trav_render_image_create(20, 12, WHITE, &a, NULL), TRAV_OK);
    assert_int_equal(trav_render_image_create(20, 12, WHITE, &b, NULL), TRAV_OK);
    assert_int_equal(trav_render_image_create(20, 12, WHITE, &c, NULL), TRAV_OK);
    trav_render_image_draw_text(a, 1, 1, "\xc2\xb0", 1, BLACK);
    trav_render_image_draw_text(b, 1, 1, "\xb0", 1, BLACK);
    trav_render_image_draw_text(c, 1, 1, "?", 1, BLACK);
    int dark = count_dark(a, 0, 0, 20, 12);
    assert_true(dark >= 6);
    assert_memory_equal(trav_render_image_pixels(a), trav_render_image_pixels(b), 20 * 12 * 4);
    assert_memory_not_equal(trav_render_image_pixels(a), trav_render_image_pixels(c), 20 * 12 * 4);
    /* All of it in the upper half of the cell, right at the text's start. */
    assert_int_equal(count_dark(a, 0, 5, 20, 12), 0);
    assert_true(count_dark(a, 1, 1, 3, 5) > 0);
    trav_render_image_destroy(a);
    trav_render_image_destroy(b);
    trav_render_image_destroy(c);
}

static void test_text_degrees(void **state)
{
    (void)state;
    char buf[64];
    assert_int_equal(trav_render_text_degrees("L h=45deg v=1.30", buf, sizeof buf), 15);
    assert_string_equal(buf, "L h=45\xc2\xb0 v=1.30");
    trav_render_text_degrees("heading 90 deg, -22.5deg", buf, sizeof buf);
    assert_string_equal(buf, "heading 90\xc2\xb0, -22.5\xc2\xb0");
    trav_render_text_degrees("degrees deg 5degrees 7deg_x", buf, sizeof buf);
    assert_string_equal(buf, "degrees deg 5degrees 7deg_x"); /* not after a digit, or a word */
    trav_render_text_degrees("h=0deg", buf, sizeof buf);
    assert_string_equal(buf, "h=0\xc2\xb0");
    /* Truncation: NUL-terminated, never half a degree sign. */
    assert_int_equal(trav_render_text_degrees("h=45deg", buf, 6), 6);
    assert_string_equal(buf, "h=45");
    assert_int_equal(trav_render_text_degrees("h=45deg", buf, 7), 6);
    assert_string_equal(buf, "h=45\xc2\xb0");
    assert_int_equal(trav_render_text_degrees("abc", NULL, 0), 3);
    assert_int_equal(trav_render_text_degrees(NULL, buf, sizeof buf), 0);
    assert_string_equal(buf, "");
}

static void test_scale_bar_length(void **state)
{
    (void)state;
    /* Round (1, 2 or 5 x 10^k) and about a fifth of the width, over many
     * magnitudes. */
    for (double wm = 0.37; wm < 2e5; wm *= 1.13) {
        double l = trav_render_scale_bar_length(wm, 0.2);
        assert_true(l > 0);
        double mag = pow(10.0, floor(log10(l) + 1e-9));
        double f = l / mag;
        assert_true(fabs(f - 1) < 1e-9 || fabs(f - 2) < 1e-9 || fabs(f - 5) < 1e-9);
        double frac = l / wm;
        assert_true(frac >= 0.2 / 1.59 && frac <= 0.2 * 1.59);
    }
    assert_true(trav_render_scale_bar_length(50, 0.2) == 10);
    assert_true(trav_render_scale_bar_length(100, 0.2) == 20);
    assert_true(trav_render_scale_bar_length(40, 0.2) == 10);   /* 8: 10 is nearer than 5 */
    assert_true(trav_render_scale_bar_length(25, 0.2) == 5);
    assert_true(trav_render_scale_bar_length(2.5, 0.2) == 0.5); /* exact, not 0.5000001 */
    assert_true(trav_render_scale_bar_length(50, 0) == 10);     /* default fraction */
    assert_true(trav_render_scale_bar_length(1000, 0.5) == 500);
    assert_true(trav_render_scale_bar_length(0, 0.2) == 0);
    assert_true(trav_render_scale_bar_length(-5, 0.2) == 0);
    assert_true(trav_render_scale_bar_length(NAN, 0.2) == 0);
    assert_true(trav_render_scale_bar_length(INFINITY, 0.2) == 0);
    char buf[32];
    trav_render_format_length(10, buf, sizeof buf);
    assert_string_equal(buf, "10 m");
    trav_render_format_length(0.5, buf, sizeof buf);
    assert_string_equal(buf, "0.5 m");
    trav_render_format_length(2000, buf, sizeof buf);
    assert_string_equal(buf, "2 km");
}

static void test_legend(void **state)
{
    (void)state;
    const trav_render_rgba blue = {0, 90, 255, 255}, cyan = {0, 200, 255, 255},
                    green = {40, 220, 40, 255};
    trav_render_legend_entry e[4] = {
        {"paper cost", blue, TRAV_RENDER_LEGEND_LINE, 3},
        {NULL, BLACK, TRAV_RENDER_LEGEND_LINE, 0}, /* left out */
        {"locomotion cost", cyan, TRAV_RENDER_LEGEND_LINE, 0},
        {"start", green, TRAV_RENDER_LEGEND_MARKER, 0},
    };
    int w1, h1, w2, h2;
    assert_int_equal(trav_render_legend_size(e, 4, 1, 0, &w1, &h1), 3);
    assert_true(w1 > 0 && h1 >= TRAV_RENDER_FONT_H);
    /* Wrapped to a narrow width: more rows, narrower. */
    assert_int_equal(trav_render_legend_size(e, 4, 1, 120, &w2, &h2), 3);
    assert_true(h2 >= 3 * h1 && w2 <= 120 && w2 < w1);
    /* Scale 2 is about twice the size. */
    int w3, h3;
    trav_render_legend_size(e, 4, 2, 0, &w3, &h3);
    assert_true(w3 > 3 * w1 / 2 && h3 > 3 * h1 / 2);
    assert_int_equal(trav_render_legend_size(e, 0, 1, 0, &w2, &h2), 0);
    assert_int_equal(h2, 0);
    assert_int_equal(trav_render_legend_size(NULL, 3, 1, 0, &w2, &h2), 0);

    trav_render_image *img;
    assert_int_equal(trav_render_image_create(w1 + 10, h1 + 10, WHITE, &img, NULL), TRAV_OK);
    assert_int_equal(trav_render_image_draw_legend(img, 5, 5, e, 4, 1, 0, BLACK), 3);
    assert_true(count_colour(img, 0, 0, w1 + 10, h1 + 10, blue) > 5);
    assert_true(count_colour(img, 0, 0, w1 + 10, h1 + 10, cyan) > 5);
    assert_true(count_colour(img, 0, 0, w1 + 10, h1 + 10, green) > 5);
    assert_true(count_dark(img, 0, 0, w1 + 10, h1 + 10) > 50); /* labels */
    /* Nothing outside its box. */
    assert_int_equal(count_dark(img, 0, 0, w1 + 10, 4), 0);
    assert_int_equal(count_dark(img, 0, h1 + 6, w1 + 10, h1 + 10), 0);
    trav_render_image_destroy(img);
}

static void test_drawing(void **state)
{
    (void)state;
    trav_render_image *img;
    assert_int_equal(trav_render_image_create(50, 50, WHITE, &img, NULL), TRAV_OK);
    trav_render_rgba red = {255, 0, 0, 255};
    trav_render_image_draw_line(img, 5, 10.5, 45, 10.5, 3, red);
    trav_render_rgba c = trav_render_image_get(img, 25, 10);
    assert_int_equal(c.r, 255);
    assert_int_equal(c.g, 0);
    assert_int_equal(trav_render_image_get(img, 25, 14).g, 255); /* off the line */
    /* translucent polyline: the joint is blended once */
    trav_render_rgba blue = {0, 0, 255, 128};
    double xy[6] = {5, 30.5, 25, 30.5, 25, 45};
    assert_int_equal(trav_render_image_draw_polyline(img, xy, 3, 4, blue), TRAV_OK);
    trav_render_rgba j = trav_render_image_get(img, 24, 30), s = trav_render_image_get(img, 15, 30);
    assert_memory_equal(&j, &s, 4);
    assert_true(s.r > 100 && s.r < 160 && s.b == 255);
    double bad[2] = {NAN, 1};
    assert_int_equal(trav_render_image_draw_polyline(img, bad, 1, 2, red), TRAV_E_NONFINITE);
    assert_int_equal(trav_render_image_draw_polyline(img, xy, 3, 0, red), TRAV_E_INVALID);
    /* far outside: clipped, no crash */
    double far[4] = {-1e12, -1e12, 1e12, 1e12};
    assert_int_equal(trav_render_image_draw_polyline(img, far, 2, 2, red), TRAV_OK);
    /* disc with outline */
    trav_render_rgba green = {0, 200, 0, 255};
    trav_render_image_draw_circle(img, 40.0, 40.0, 4, green, 2, BLACK);
    assert_int_equal(trav_render_image_get(img, 39, 39).g, 200);
    c = trav_render_image_get(img, 45, 39); /* in the ring (r 4..6) */
    assert_true(c.g < 60 && c.r < 60);
    /* arrow pointing right: the tip region is coloured */
    trav_render_image_fill_rect(img, 0, 0, 50, 50, WHITE);
    trav_render_image_draw_arrow(img, 5, 25, 45, 25, 2, 10, BLACK);
    assert_int_equal(trav_render_image_get(img, 20, 24).r, 0);
    assert_true(trav_render_image_get(img, 39, 23).r < 128); /* head wider than shaft */
    assert_int_equal(trav_render_image_get(img, 20, 20).r, 255);
    /* blit with alpha */
    trav_render_image *src;
    trav_render_rgba half = {0, 0, 0, 128};
    assert_int_equal(trav_render_image_create(4, 4, half, &src, NULL), TRAV_OK);
    trav_render_image_blit(img, src, 48, 0); /* half clipped */
    c = trav_render_image_get(img, 49, 0);
    assert_true(c.r > 120 && c.r < 135);
    trav_render_image_destroy(src);
    trav_render_image_destroy(img);
}

/* ------------------------------------------------------------------------
 * Layouts
 * ------------------------------------------------------------------------ */

static float *ramp(int nx, int ny)
{
    float *v = malloc(sizeof(float) * nx * ny);
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++)
            v[j * nx + i] = (float)i / (nx - 1);
    return v;
}

static void test_render_map(void **state)
{
    (void)state;
    int nx = 50, ny = 40;
    float *v = ramp(nx, ny);
    trav_render_map_desc m = trav_render_map_desc_default();
    m.values = v;
    m.grid = (trav_grid){nx, ny, 1.0, 0.5, 39.5}; /* cells span x 0..50, y 0..40 */
    m.heading_rad = 0.0;
    trav_render_colorscale cs = trav_render_colorscale_default();
    cs.cmap = TRAV_RENDER_CMAP_TRAV;
    trav_render_layout_params lp = trav_render_layout_params_default();
    lp.title = "L, heading 0 deg, 1.3 m/s";
    lp.label = "test terrain";
    lp.colorbar_label = "L";
    lp.scale = 4;
    trav_render_image *img;
    trav_render_map_view view;
    trav_error err;
    assert_int_equal(trav_render_image_render_map(&m, &cs, &lp, &img, &view, &err), TRAV_OK);
    assert_true(cs.vmin == 0 && cs.vmax == 1); /* resolved range written back */
    assert_int_equal(view.pw, 200);
    assert_int_equal(view.ph, 160);
    assert_true(view.px > 0 && view.py > 0);
    /* room for the colour bar */
    assert_true(trav_render_image_width(img) > view.px + view.pw + 40);
    assert_true(trav_render_image_height(img) >= view.py + view.ph);
    /* Map corners through the view. */
    double px, py;
    trav_render_map_view_to_px(&view, 0.0, 40.0, &px, &py);
    assert_true(fabs(px - view.px) < 1e-9 && fabs(py - view.py) < 1e-9);
    trav_render_map_view_to_px(&view, 50.0, 0.0, &px, &py);
    assert_true(fabs(px - (view.px + 200)) < 1e-9 && fabs(py - (view.py + 160)) < 1e-9);
    /* The map's east edge is green (L = 1), its west edge red. */
    trav_render_rgba e = trav_render_image_get(img, view.px + view.pw - 2, view.py + view.ph - 2);
    trav_render_rgba w = trav_render_image_get(img, view.px + 1, view.py + view.ph - 2);
    assert_true(e.g > e.r && w.r > w.g);
    /* A path in map coordinates lands where the view says. */
    double path[4] = {10, 20, 40, 20};
    trav_render_rgba blue = {0, 0, 255, 255};
    assert_int_equal(trav_render_image_draw_path(img, &view, path, 2, 3, blue), TRAV_OK);
    trav_render_map_view_to_px(&view, 25, 20, &px, &py);
    trav_render_rgba c = trav_render_image_get(img, (int)px, (int)py);
    assert_true(c.b == 255 && c.r == 0);
    trav_render_image_draw_marker(img, &view, 10, 20, 5, (trav_render_rgba){255, 255, 0, 255});
    trav_render_map_view_to_px(&view, 10, 20, &px, &py);
    c = trav_render_image_get(img, (int)px, (int)py);
    assert_true(c.r == 255 && c.g == 255 && c.b == 0);
    /* A PNG of it round-trips. */
    size_t len;
    uint8_t *buf = encode(img, &len);
    png_dec d;
    assert_int_equal(png_decode(buf, len, &d), 0);
    assert_int_equal(d.w, trav_render_image_width(img));
    free(d.px);
    free(buf);
    trav_render_image_destroy(img);

    /* Automatic scale: small maps are zoomed to >= 400 px. */
    lp.scale = 0;
    assert_int_equal(trav_render_image_render_map(&m, &cs, &lp, &img, &view, &err), TRAV_OK);
    assert_true(view.pw >= 400);
    trav_render_image_destroy(img);
    /* No colour bar (and no title): just the framed map and margins. */
    lp.colorbar = 0;
    lp.scale = 4;
    lp.title = lp.label = NULL;
    assert_int_equal(trav_render_image_render_map(&m, &cs, &lp, &img, &view, &err), TRAV_OK);
    assert_true(trav_render_image_width(img) < view.px + view.pw + 20);
    trav_render_image_destroy(img);
    lp.title = "L";

    /* With a hillshade of the pixel grid. */
    trav_grid pg;
    assert_int_equal(trav_render_map_pixel_grid(&m.grid, 4, &pg, &err), TRAV_OK);
    assert_int_equal(pg.nx, 200);
    assert_true(fabs(pg.cell_m - 0.25) < 1e-12 && fabs(pg.x0_m - 0.125) < 1e-12);
    float *shade = malloc(sizeof(float) * 200 * 160);
    for (int k = 0; k < 200 * 160; k++)
        shade[k] = 0.0f;
    m.shade = shade;
    m.shade_strength = 1.0;
    lp.colorbar = 1;
    assert_int_equal(trav_render_image_render_map(&m, &cs, &lp, &img, &view, &err), TRAV_OK);
    c = trav_render_image_get(img, view.px + 100, view.py + 150);
    assert_true(c.r == 0 && c.g == 0 && c.b == 0);
    trav_render_image_destroy(img);
    free(shade);

    /* Scale bar and north arrow under the map; the legend under them. */
    m.shade = NULL;
    lp.scale = 4;
    lp.colorbar = 1;
    lp.title = "L";
    lp.colorbar_label = NULL;
    assert_int_equal(trav_render_image_render_map(&m, &cs, &lp, &img, &view, &err), TRAV_OK);
    int h_foot = trav_render_image_height(img);
    int below = view.py + view.ph + 2;
    /* 50 m wide map: a 10 m bar = 40 px from the map's left edge. */
    assert_true(count_dark(img, view.px, below, view.px + 40, h_foot) > 40);
    assert_int_equal(count_dark(img, view.px + 60, below, view.px + view.pw - 30, h_foot), 0);
    /* The north arrow: ink under the map's right edge. */
    assert_true(count_dark(img, view.px + view.pw - 20, below, view.px + view.pw + 1, h_foot) > 20);
    trav_render_image_destroy(img);
    lp.scale_bar = 0;
    assert_int_equal(trav_render_image_render_map(&m, &cs, &lp, &img, &view, &err), TRAV_OK);
    assert_int_equal(count_dark(img, view.px, view.py + view.ph + 2, view.px + 40,
                                trav_render_image_height(img)), 0);
    trav_render_image_destroy(img);
    lp.north_arrow = 0;
    assert_int_equal(trav_render_image_render_map(&m, &cs, &lp, &img, &view, &err), TRAV_OK);
    int h_plain = trav_render_image_height(img);
    assert_true(h_plain < h_foot);
    assert_int_equal(count_dark(img, 0, view.py + view.ph + 2, view.px + view.pw + 1, h_plain), 0);
    trav_render_image_destroy(img);
    lp.scale_bar = lp.north_arrow = 1;
    trav_render_legend_entry le[2] = {{"paper cost", {0, 90, 255, 255}, TRAV_RENDER_LEGEND_LINE, 0},
                                      {"goal", {230, 30, 30, 255}, TRAV_RENDER_LEGEND_MARKER, 0}};
    lp.legend = le;
    lp.n_legend = 2;
    assert_int_equal(trav_render_image_render_map(&m, &cs, &lp, &img, &view, &err), TRAV_OK);
    assert_true(trav_render_image_height(img) > h_foot);
    assert_true(count_colour(img, 0, h_foot - 8, trav_render_image_width(img),
                             trav_render_image_height(img), le[0].color) > 5);
    assert_true(count_colour(img, 0, h_foot - 8, trav_render_image_width(img),
                             trav_render_image_height(img), le[1].color) > 5);
    trav_render_image_destroy(img);
    lp.legend = NULL;
    lp.n_legend = 0;

    /* A caption too wide for the bar runs along it (turned), so the picture
     * widens by a text line, not by the caption's length. */
    lp.colorbar_label = "L";
    assert_int_equal(trav_render_image_render_map(&m, &cs, &lp, &img, &view, &err), TRAV_OK);
    int w_short = trav_render_image_width(img), h_short = trav_render_image_height(img);
    trav_render_image_destroy(img);
    const char *cap = "cost (per step)";
    int cw, ch;
    trav_render_text_size(cap, 1, &cw, &ch); /* font scale 1 for a 200 x 160 px map */
    assert_true(cw < view.ph);
    lp.colorbar_label = cap;
    assert_int_equal(trav_render_image_render_map(&m, &cs, &lp, &img, &view, &err), TRAV_OK);
    int w_long = trav_render_image_width(img);
    assert_true(w_long > w_short && w_long <= w_short + 2 * ch);
    /* Its ink: a column right of the tick labels, centred on the bar. */
    int cx0 = w_long - 2 * 6 - ch - 1; /* caption, then the margins of the bar column and picture */
    assert_true(count_dark(img, cx0, view.py + (view.ph - cw) / 2,
                           w_long, view.py + (view.ph + cw) / 2) > 50);
    assert_int_equal(count_dark(img, cx0, view.py, w_long, view.py + (view.ph - cw) / 2 - 1), 0);
    trav_render_image_destroy(img);
    /* Longer than the bar: along it in two balanced lines. */
    cap = "E (normalised, E0 = 700 kJ/m)";
    trav_render_text_size(cap, 1, &cw, &ch);
    assert_true(cw > view.ph);
    lp.colorbar_label = cap;
    assert_int_equal(trav_render_image_render_map(&m, &cs, &lp, &img, &view, &err), TRAV_OK);
    assert_true(trav_render_image_width(img) > w_long &&
                trav_render_image_width(img) <= w_short + 4 * ch);
    assert_int_equal(trav_render_image_height(img), h_short);
    trav_render_image_destroy(img);
    /* Longer still: above the bar, wrapped at spaces into lines. */
    cap = "A (normalised, A0 = 100 m/s\xc2\xb2: the peak acceleration over the next second)";
    trav_render_text_size(cap, 1, &cw, &ch);
    lp.colorbar_label = cap;
    assert_int_equal(trav_render_image_render_map(&m, &cs, &lp, &img, &view, &err), TRAV_OK);
    assert_true(trav_render_image_width(img) < w_short + cw / 4);
    assert_true(trav_render_image_height(img) > h_short + 3 * ch); /* several lines above the bar */
    trav_render_image_destroy(img);
    lp.colorbar_label = NULL;

    /* Bad input. */
    m = trav_render_map_desc_default();
    assert_int_equal(trav_render_image_render_map(&m, &cs, &lp, &img, &view, &err), TRAV_E_INVALID);
    assert_null(img);
    m.values = v;
    m.grid = (trav_grid){0, ny, 1.0, 0, 0};
    assert_int_equal(trav_render_image_render_map(&m, &cs, &lp, &img, &view, &err), TRAV_E_INVALID);
    m.grid = (trav_grid){nx, ny, -1.0, 0, 0};
    assert_int_equal(trav_render_image_render_map(&m, &cs, &lp, &img, &view, &err), TRAV_E_INVALID);
    m.grid = (trav_grid){nx, ny, 1.0, 0, 0};
    lp.scale = -1;
    assert_int_equal(trav_render_image_render_map(&m, &cs, &lp, &img, &view, &err), TRAV_E_INVALID);
    lp.scale = 1e4;
    assert_int_equal(trav_render_image_render_map(&m, &cs, &lp, &img, &view, &err), TRAV_E_INVALID);
    assert_int_equal(trav_render_image_render_map(NULL, &cs, &lp, &img, &view, &err),
                     TRAV_E_INVALID);
    free(v);
}

static void test_render_panel(void **state)
{
    (void)state;
    int nx = 30, ny = 30;
    float *v[8];
    trav_render_map_desc m[8];
    char titles[8][32];
    for (int k = 0; k < 8; k++) {
        v[k] = ramp(nx, ny);
        for (int i = 0; i < nx * ny; i++)
            v[k][i] = 0.1f + 10.9f * v[k][i] * (k + 1) / 8.0f;
        m[k] = trav_render_map_desc_default();
        m[k].values = v[k];
        m[k].grid = (trav_grid){nx, ny, 1.0, 0.5, 29.5};
        snprintf(titles[k], sizeof titles[k], "h=%d deg", 45 * k);
        m[k].title = titles[k];
        m[k].heading_rad = k * M_PI / 4;
    }
    trav_render_colorscale cs = trav_render_colorscale_default();
    cs.cmap = TRAV_RENDER_CMAP_COST;
    cs.log_scale = 1;
    trav_render_layout_params lp = trav_render_layout_params_default();
    lp.title = "cost, 8 headings";
    lp.cols = 4;
    lp.scale = 5;
    trav_render_image *img;
    trav_render_map_view views[8];
    trav_error err;
    assert_int_equal(trav_render_image_render_panel(m, 8, &cs, &lp, &img, views, &err), TRAV_OK);
    /* Shared range over all maps. */
    assert_true(fabs(cs.vmin - 0.1) < 1e-6 && fabs(cs.vmax - 11.0) < 1e-5);
    /* 4 columns, 2 rows, same size, left to right then down. */
    assert_int_equal(views[0].pw, 150);
    assert_int_equal(views[0].py, views[3].py);
    assert_true(views[1].px > views[0].px + 150);
    assert_int_equal(views[4].px, views[0].px);
    assert_true(views[4].py > views[0].py + 150);
    assert_true(trav_render_image_width(img) > views[3].px + 150);
    /* The heading-0 arrow points east: blue pixels in the top-left corner. */
    int blue = 0;
    for (int y = views[0].py; y < views[0].py + 60; y++)
        for (int x = views[0].px; x < views[0].px + 60; x++) {
            trav_render_rgba c = trav_render_image_get(img, x, y);
            blue += c.b > 200 && c.r < 60;
        }
    assert_true(blue > 20);
    /* One scale bar for the figure, under the first panel (30 m wide: 5 m
     * = 25 px); nothing under the other panels but the north arrow at the
     * grid's right edge. */
    int hh = trav_render_image_height(img), below = views[4].py + views[4].ph + 2;
    assert_true(count_dark(img, views[4].px, below, views[4].px + 25, hh) > 25);
    for (int k = 5; k < 7; k++)
        assert_int_equal(count_dark(img, views[k].px, below, views[k].px + views[k].pw, hh), 0);
    assert_true(count_dark(img, views[7].px + 100, below, views[7].px + 151, hh) > 20);
    trav_render_image_destroy(img);
    /* Mismatched shapes. */
    m[3].grid.nx = 29;
    assert_int_equal(trav_render_image_render_panel(m, 8, &cs, &lp, &img, views, &err),
                     TRAV_E_SHAPE);
    m[3].grid.nx = 30;
    assert_int_equal(trav_render_image_render_panel(m, 0, &cs, &lp, &img, views, &err),
                     TRAV_E_INVALID);
    for (int k = 0; k < 8; k++)
        free(v[k]);
}

static void test_render_colorbar(void **state)
{
    (void)state;
    trav_render_colorscale cs = trav_render_colorscale_default();
    trav_render_image *img;
    trav_error err;
    /* unresolved */
    assert_int_equal(trav_render_image_render_colorbar(&cs, 20, 200, NULL, &img, &err),
                     TRAV_E_INVALID);
    cs.vmin = 0;
    cs.vmax = 1;
    trav_render_layout_params lp = trav_render_layout_params_default();
    lp.colorbar_label = "L";
    assert_int_equal(trav_render_image_render_colorbar(&cs, 20, 200, &lp, &img, &err), TRAV_OK);
    assert_true(trav_render_image_height(img) > 200);
    /* Top of the bar is the map's top colour, bottom its bottom colour. */
    int x = 4 * 1 + 10; /* margin + half bar (font scale 1 for 200 px) */
    int top = trav_render_image_height(img) - 4 - 200;
    trav_render_rgba t = trav_render_image_get(img, x,
                                               top), b = trav_render_image_get(img, x, top + 199);
    trav_render_rgba want_t = trav_render_colormap_lookup(TRAV_RENDER_CMAP_VIRIDIS,
                                                          1.0 - 0.5 / 200);
    trav_render_rgba want_b = trav_render_colormap_lookup(TRAV_RENDER_CMAP_VIRIDIS, 0.5 / 200);
    assert_memory_equal(&t, &want_t, 4);
    assert_memory_equal(&b, &want_b, 4);
    trav_render_image_destroy(img);
    assert_int_equal(trav_render_image_render_colorbar(&cs, 0, 200, &lp, &img, &err),
                     TRAV_E_INVALID);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_png_roundtrip_rgb),
        cmocka_unit_test(test_png_roundtrip_rgba_grey),
        cmocka_unit_test(test_png_known_pixels),
        cmocka_unit_test(test_png_filters_used),
        cmocka_unit_test(test_png_bufsize_and_args),
        cmocka_unit_test(test_png_write_file),
        cmocka_unit_test(test_image_create_bad),
        cmocka_unit_test(test_cmap_endpoints),
        cmocka_unit_test(test_cmap_monotonic_luminance),
        cmocka_unit_test(test_cmap_names),
        cmocka_unit_test(test_colorscale_resolve),
        cmocka_unit_test(test_ticks),
        cmocka_unit_test(test_from_raster),
        cmocka_unit_test(test_hillshade_flat_uniform),
        cmocka_unit_test(test_hillshade_facing_sun),
        cmocka_unit_test(test_hillshade_cell_size),
        cmocka_unit_test(test_hillshade_grid_and_threads),
        cmocka_unit_test(test_shade_blend),
        cmocka_unit_test(test_font),
        cmocka_unit_test(test_font_degree_utf8),
        cmocka_unit_test(test_text_degrees),
        cmocka_unit_test(test_scale_bar_length),
        cmocka_unit_test(test_legend),
        cmocka_unit_test(test_drawing),
        cmocka_unit_test(test_render_map),
        cmocka_unit_test(test_render_panel),
        cmocka_unit_test(test_render_colorbar),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
