/* RGBA images, compositing and anti-aliased drawing primitives. */
#include "image_internal.h"
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

trav_status trav_render_image_create(int width, int height, trav_render_rgba fill,
                                     trav_render_image **out, trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "image: NULL output pointer");
    *out = NULL;
    if (width < 1 || height < 1 || width > TRAV_RENDER_IMAGE_MAX_DIM ||
        height > TRAV_RENDER_IMAGE_MAX_DIM)
        return trav_error_set(err, TRAV_E_INVALID,
                              "image: size %d x %d outside 1 .. %d pixels per side", width,
                              height, TRAV_RENDER_IMAGE_MAX_DIM);
    trav_render_image *img = malloc(sizeof *img);
    size_t n = (size_t)width * (size_t)height;
    uint8_t *px = img ? malloc(n * 4) : NULL;
    if (!px) {
        free(img);
        return trav_error_set(err, TRAV_E_NOMEM, "image: out of memory for %d x %d pixels",
                              width, height);
    }
    for (size_t k = 0; k < n; k++) {
        px[4 * k + 0] = fill.r;
        px[4 * k + 1] = fill.g;
        px[4 * k + 2] = fill.b;
        px[4 * k + 3] = fill.a;
    }
    img->w = width;
    img->h = height;
    img->px = px;
    *out = img;
    return TRAV_OK;
}

void trav_render_image_destroy(trav_render_image *img)
{
    if (!img)
        return;
    free(img->px);
    free(img);
}

int trav_render_image_width(const trav_render_image *img) { return img ? img->w : 0; }
int trav_render_image_height(const trav_render_image *img) { return img ? img->h : 0; }
uint8_t *trav_render_image_pixels(trav_render_image *img) { return img ? img->px : NULL; }
const uint8_t *trav_render_image_pixels_const(const trav_render_image *img)
{
    return img ? img->px : NULL;
}

trav_render_rgba trav_render_image_get(const trav_render_image *img, int x, int y)
{
    trav_render_rgba c = {0, 0, 0, 0};
    if (!img || x < 0 || y < 0 || x >= img->w || y >= img->h)
        return c;
    const uint8_t *p = img->px + 4 * ((size_t)y * img->w + x);
    c.r = p[0];
    c.g = p[1];
    c.b = p[2];
    c.a = p[3];
    return c;
}

trav__clip trav__clip_image(const trav_render_image *img)
{
    trav__clip c = {0, 0, img->w, img->h};
    return c;
}

static trav__clip clip_and(trav__clip a, trav__clip b)
{
    trav__clip c = {a.x0 > b.x0 ? a.x0 : b.x0, a.y0 > b.y0 ? a.y0 : b.y0,
                    a.x1 < b.x1 ? a.x1 : b.x1, a.y1 < b.y1 ? a.y1 : b.y1};
    return c;
}

/* "Source over" for straight alpha.  The common opaque-on-opaque case is a
 * plain lerp, which keeps results exact for cov = 1. */
void trav__blend_px(trav_render_image *img, int x, int y, trav_render_rgba c, double cov)
{
    uint8_t *p = img->px + 4 * ((size_t)y * img->w + x);
    double sa = cov * c.a / 255.0;
    if (sa <= 0.0)
        return;
    if (sa >= 1.0) {
        p[0] = c.r;
        p[1] = c.g;
        p[2] = c.b;
        p[3] = 255;
        return;
    }
    double da = p[3] / 255.0;
    double oa = sa + da * (1.0 - sa);
    double kd = da * (1.0 - sa);
    p[0] = (uint8_t)lrint((c.r * sa + p[0] * kd) / oa);
    p[1] = (uint8_t)lrint((c.g * sa + p[1] * kd) / oa);
    p[2] = (uint8_t)lrint((c.b * sa + p[2] * kd) / oa);
    p[3] = (uint8_t)lrint(oa * 255.0);
}

void trav_render_image_blit(trav_render_image *dst, const trav_render_image *src, int x, int y)
{
    if (!dst || !src)
        return;
    for (int j = 0; j < src->h; j++) {
        int yy = y + j;
        if (yy < 0 || yy >= dst->h)
            continue;
        for (int i = 0; i < src->w; i++) {
            int xx = x + i;
            if (xx < 0 || xx >= dst->w)
                continue;
            const uint8_t *s = src->px + 4 * ((size_t)j * src->w + i);
            trav_render_rgba c = {s[0], s[1], s[2], s[3]};
            trav__blend_px(dst, xx, yy, c, 1.0);
        }
    }
}

void trav_render_image_fill_rect(trav_render_image *img, int x, int y, int w, int h,
                                 trav_render_rgba c)
{
    if (!img || w <= 0 || h <= 0)
        return;
    int x0 = x < 0 ? 0 : x, y0 = y < 0 ? 0 : y;
    int x1 = x + w > img->w ? img->w : x + w;
    int y1 = y + h > img->h ? img->h : y + h;
    for (int j = y0; j < y1; j++)
        for (int i = x0; i < x1; i++)
            trav__blend_px(img, i, j, c, 1.0);
}

/* Distance from (px, py) to the segment a-b. */
static double seg_dist(double px, double py, double ax, double ay, double bx, double by)
{
    double dx = bx - ax, dy = by - ay;
    double l2 = dx * dx + dy * dy;
    double t = l2 > 0 ? ((px - ax) * dx + (py - ay) * dy) / l2 : 0.0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    double ex = ax + t * dx - px, ey = ay + t * dy - py;
    return sqrt(ex * ex + ey * ey);
}

static double clamp01(double v) { return v < 0 ? 0 : v > 1 ? 1 : v; }

/* Coverage of a capsule of radius r at distance d: a one-pixel linear ramp
 * centred on the edge; lines thinner than a pixel fade instead of vanishing. */
static double capsule_cov(double d, double r)
{
    if (r < 0.5)
        return clamp01(0.5 + 0.5 - d) * (2.0 * r);
    return clamp01(r + 0.5 - d);
}

trav_status trav__polyline(trav_render_image *img, const double *xy, size_t n, double width_px,
                           trav_render_rgba c, trav__clip clip)
{
    if (!img || !xy || n == 0 || !(width_px > 0) || !isfinite(width_px))
        return TRAV_E_INVALID;
    for (size_t k = 0; k < 2 * n; k++)
        if (!isfinite(xy[k]))
            return TRAV_E_NONFINITE;
    clip = clip_and(clip, trav__clip_image(img));
    double r = width_px / 2.0;
    double pad = r + 1.0;
    double bx0 = xy[0], bx1 = xy[0], by0 = xy[1], by1 = xy[1];
    for (size_t k = 1; k < n; k++) {
        bx0 = fmin(bx0, xy[2 * k]);
        bx1 = fmax(bx1, xy[2 * k]);
        by0 = fmin(by0, xy[2 * k + 1]);
        by1 = fmax(by1, xy[2 * k + 1]);
    }
    /* Bounding box in pixels, clipped (doubles first: paths far outside the
     * image must not overflow int). */
    double fx0 = fmax(floor(bx0 - pad), clip.x0), fx1 = fmin(ceil(bx1 + pad), clip.x1);
    double fy0 = fmax(floor(by0 - pad), clip.y0), fy1 = fmin(ceil(by1 + pad), clip.y1);
    if (fx0 >= fx1 || fy0 >= fy1)
        return TRAV_OK;
    int x0 = (int)fx0, x1 = (int)fx1, y0 = (int)fy0, y1 = (int)fy1;
    int bw = x1 - x0, bh = y1 - y0;
    /* Per-pixel maximum coverage over all segments, then one blend per pixel. */
    float *mask = calloc((size_t)bw * bh, sizeof *mask);
    if (!mask)
        return TRAV_E_NOMEM;
    for (size_t k = 0; k + 1 < n || (n == 1 && k == 0); k++) {
        double ax = xy[2 * k], ay = xy[2 * k + 1];
        double qx = n == 1 ? ax : xy[2 * k + 2], qy = n == 1 ? ay : xy[2 * k + 3];
        int sx0 = (int)fmax(floor(fmin(ax, qx) - pad), x0);
        int sx1 = (int)fmin(ceil(fmax(ax, qx) + pad), x1);
        int sy0 = (int)fmax(floor(fmin(ay, qy) - pad), y0);
        int sy1 = (int)fmin(ceil(fmax(ay, qy) + pad), y1);
        for (int j = sy0; j < sy1; j++)
            for (int i = sx0; i < sx1; i++) {
                double cov = capsule_cov(seg_dist(i + 0.5, j + 0.5, ax, ay, qx, qy), r);
                float *m = &mask[(size_t)(j - y0) * bw + (i - x0)];
                if (cov > *m)
                    *m = (float)cov;
            }
        if (n == 1)
            break;
    }
    for (int j = 0; j < bh; j++)
        for (int i = 0; i < bw; i++) {
            float m = mask[(size_t)j * bw + i];
            if (m > 0)
                trav__blend_px(img, x0 + i, y0 + j, c, m);
        }
    free(mask);
    return TRAV_OK;
}

void trav_render_image_draw_line(trav_render_image *img, double x0, double y0, double x1, double y1,
                                 double width_px, trav_render_rgba c)
{
    if (!img)
        return;
    double xy[4] = {x0, y0, x1, y1};
    (void)trav__polyline(img, xy, 2, width_px, c, trav__clip_image(img));
}

trav_status trav_render_image_draw_polyline(trav_render_image *img, const double *xy, size_t n,
                                            double width_px, trav_render_rgba c)
{
    if (!img)
        return TRAV_E_INVALID;
    return trav__polyline(img, xy, n, width_px, c, trav__clip_image(img));
}

void trav__disc(trav_render_image *img, double cx, double cy, double r, trav_render_rgba c,
                trav__clip clip)
{
    if (!isfinite(cx) || !isfinite(cy) || !(r > 0) || !isfinite(r))
        return;
    clip = clip_and(clip, trav__clip_image(img));
    double fx0 = fmax(floor(cx - r - 1), clip.x0), fx1 = fmin(ceil(cx + r + 1), clip.x1);
    double fy0 = fmax(floor(cy - r - 1), clip.y0), fy1 = fmin(ceil(cy + r + 1), clip.y1);
    for (int j = (int)fy0; j < (int)fy1; j++)
        for (int i = (int)fx0; i < (int)fx1; i++) {
            double d = hypot(i + 0.5 - cx, j + 0.5 - cy);
            double cov = capsule_cov(d, r);
            if (cov > 0)
                trav__blend_px(img, i, j, c, cov);
        }
}

void trav_render_image_draw_circle(trav_render_image *img, double cx, double cy, double radius_px,
                                   trav_render_rgba fill, double outline_px,
                                   trav_render_rgba outline)
{
    if (!img)
        return;
    trav__clip clip = trav__clip_image(img);
    if (outline_px > 0) {
        /* Ring = outline disc, then the fill disc over it.  With an opaque
         * fill this is exact; a translucent fill shows the outline colour
         * through it, which is what a marker wants anyway. */
        trav__disc(img, cx, cy, radius_px + outline_px, outline, clip);
    }
    trav__disc(img, cx, cy, radius_px, fill, clip);
}

void trav__triangle(trav_render_image *img, const double p[6], trav_render_rgba c, trav__clip clip)
{
    for (int k = 0; k < 6; k++)
        if (!isfinite(p[k]))
            return;
    /* Orientation, so edge normals point outwards. */
    double area = (p[2] - p[0]) * (p[5] - p[1]) - (p[4] - p[0]) * (p[3] - p[1]);
    if (fabs(area) < 1e-12)
        return;
    double s = area > 0 ? 1.0 : -1.0;
    double nx[3], ny[3], off[3];
    for (int e = 0; e < 3; e++) {
        double ax = p[2 * e], ay = p[2 * e + 1];
        double bx = p[(2 * e + 2) % 6], by = p[(2 * e + 3) % 6];
        double ex = bx - ax, ey = by - ay, l = hypot(ex, ey);
        /* outward normal */
        nx[e] = s * ey / l;
        ny[e] = -s * ex / l;
        off[e] = nx[e] * ax + ny[e] * ay;
    }
    clip = clip_and(clip, trav__clip_image(img));
    double xmin = fmin(p[0], fmin(p[2], p[4])), xmax = fmax(p[0], fmax(p[2], p[4]));
    double ymin = fmin(p[1], fmin(p[3], p[5])), ymax = fmax(p[1], fmax(p[3], p[5]));
    double fx0 = fmax(floor(xmin - 1), clip.x0), fx1 = fmin(ceil(xmax + 1), clip.x1);
    double fy0 = fmax(floor(ymin - 1), clip.y0), fy1 = fmin(ceil(ymax + 1), clip.y1);
    for (int j = (int)fy0; j < (int)fy1; j++)
        for (int i = (int)fx0; i < (int)fx1; i++) {
            double x = i + 0.5, y = j + 0.5, d = -1e30;
            for (int e = 0; e < 3; e++)
                d = fmax(d, nx[e] * x + ny[e] * y - off[e]);
            double cov = clamp01(0.5 - d);
            if (cov > 0)
                trav__blend_px(img, i, j, c, cov);
        }
}

void trav__arrow(trav_render_image *img, double x0, double y0, double x1, double y1,
                 double width_px, double head_px, trav_render_rgba c, trav__clip clip)
{
    double dx = x1 - x0, dy = y1 - y0, l = hypot(dx, dy);
    if (!(l > 0) || !isfinite(l))
        return;
    double ux = dx / l, uy = dy / l;
    if (!(head_px > 0))
        head_px = 3.0 * width_px;
    if (head_px > l)
        head_px = l;
    double hw = 0.5 * head_px * 1.1; /* half width of the head's base */
    double bx = x1 - ux * head_px, by = y1 - uy * head_px;
    /* Shaft stops inside the head so its round cap does not poke out. */
    double sx = x1 - ux * head_px * 0.6, sy = y1 - uy * head_px * 0.6;
    double xy[4] = {x0, y0, sx, sy};
    (void)trav__polyline(img, xy, 2, width_px, c, clip);
    double tri[6] = {x1, y1, bx - uy * hw, by + ux * hw, bx + uy * hw, by - ux * hw};
    trav__triangle(img, tri, c, clip);
}

void trav_render_image_draw_arrow(trav_render_image *img, double x0, double y0, double x1,
                                  double y1, double width_px, double head_px, trav_render_rgba c)
{
    if (!img)
        return;
    trav__arrow(img, x0, y0, x1, y1, width_px, head_px, c, trav__clip_image(img));
}
