/* Rasters to images (colouring at a scale) and map views (map <-> pixel
 * coordinates, paths and markers drawn on a map). */
#include "image_internal.h"
#include "internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------------------------
 * Rasters
 * ------------------------------------------------------------------------ */

int trav_render_image_scaled_size(int64_t n, double scale)
{
    if (n < 1 || !(scale > 0) || !isfinite(scale))
        return 0;
    double s = floor((double)n * scale + 0.5);
    if (s < 1)
        s = 1;
    if (s > TRAV_RENDER_IMAGE_MAX_DIM)
        return TRAV_RENDER_IMAGE_MAX_DIM + 1; /* refused by the callers */
    return (int)s;
}

/* Source cell range [lo[p], hi[p]) for each of the m output pixels along an
 * axis of n cells: the nearest cell when magnifying, the covered box when
 * shrinking. */
static void axis_map(int64_t n, int m, int64_t *lo, int64_t *hi)
{
    for (int p = 0; p < m; p++) {
        if (m >= n) {
            int64_t i = (int64_t)floor((p + 0.5) * (double)n / m);
            lo[p] = i < n ? i : n - 1;
            hi[p] = lo[p] + 1;
        } else {
            int64_t a = (int64_t)floor((double)p * n / m);
            int64_t b = (int64_t)floor((double)(p + 1) * n / m);
            if (b > n)
                b = n;
            if (b <= a)
                b = a + 1;
            lo[p] = a;
            hi[p] = b;
        }
    }
}

/* Colour values into an existing w x h image (already sized). */
trav_status trav__colour_raster(const float *values, int64_t nx, int64_t ny,
                                const trav_render_colorscale *cs, trav_render_image *img,
                                trav_error *err)
{
    int w = img->w, h = img->h;
    int64_t *xl = malloc(sizeof(int64_t) * 2 * ((size_t)w + h));
    if (!xl)
        return trav_error_set(err, TRAV_E_NOMEM, "raster image: out of memory");
    int64_t *xh = xl + w, *yl = xh + w, *yh = yl + h;
    axis_map(nx, w, xl, xh);
    axis_map(ny, h, yl, yh);
    for (int q = 0; q < h; q++)
        for (int p = 0; p < w; p++) {
            double v;
            if (xh[p] - xl[p] == 1 && yh[q] - yl[q] == 1) {
                v = values[yl[q] * nx + xl[p]];
            } else {
                double s = 0;
                int64_t cnt = 0;
                for (int64_t j = yl[q]; j < yh[q]; j++)
                    for (int64_t i = xl[p]; i < xh[p]; i++) {
                        double x = values[j * nx + i];
                        if (isfinite(x)) {
                            s += x;
                            cnt++;
                        }
                    }
                v = cnt ? s / (double)cnt : NAN;
            }
            trav_render_rgba c = isfinite(v) ? trav_render_colorscale_color(cs, v) : cs->nodata;
            uint8_t *d = img->px + 4 * ((size_t)q * w + p);
            d[0] = c.r;
            d[1] = c.g;
            d[2] = c.b;
            d[3] = c.a;
        }
    free(xl);
    return TRAV_OK;
}

static trav_status check_raster(const float *values, int64_t nx, int64_t ny, double scale,
                                int *w, int *h, trav_error *err)
{
    if (!values)
        return trav_error_set(err, TRAV_E_INVALID, "raster image: NULL values");
    if (nx < 1 || ny < 1 || nx > TRAV_GRID_MAX_DIM || ny > TRAV_GRID_MAX_DIM ||
        nx * ny > TRAV_GRID_MAX_CELLS)
        return trav_error_set(err, TRAV_E_INVALID, "raster image: bad size %lld x %lld",
                              (long long)nx, (long long)ny);
    if (!(scale > 0) || !isfinite(scale))
        return trav_error_set(err, TRAV_E_INVALID, "raster image: scale %g must be > 0", scale);
    *w = trav_render_image_scaled_size(nx, scale);
    *h = trav_render_image_scaled_size(ny, scale);
    if (*w > TRAV_RENDER_IMAGE_MAX_DIM || *h > TRAV_RENDER_IMAGE_MAX_DIM)
        return trav_error_set(err, TRAV_E_INVALID,
                              "raster image: %lld x %lld cells at scale %g exceed %d pixels",
                              (long long)nx, (long long)ny, scale, TRAV_RENDER_IMAGE_MAX_DIM);
    return TRAV_OK;
}

trav_status trav_render_image_from_raster(const float *values, int64_t nx, int64_t ny,
                                          const trav_render_colorscale *cs_in, double scale,
                                          trav_render_image **out, trav_error *err)
{
    if (!out || !cs_in)
        return trav_error_set(err, TRAV_E_INVALID, "raster image: NULL argument");
    *out = NULL;
    int w = 0, h = 0;
    trav_status st = check_raster(values, nx, ny, scale, &w, &h, err);
    if (st)
        return st;
    trav_render_colorscale cs = *cs_in;
    if ((st = trav_render_colorscale_resolve(&cs, values, (size_t)(nx * ny), err)))
        return st;
    trav_render_image *img;
    if ((st = trav_render_image_create(w, h, cs.nodata, &img, err)))
        return st;
    if ((st = trav__colour_raster(values, nx, ny, &cs, img, err))) {
        trav_render_image_destroy(img);
        return st;
    }
    *out = img;
    return TRAV_OK;
}

/* ------------------------------------------------------------------------
 * Views
 * ------------------------------------------------------------------------ */

void trav_render_map_view_to_px(const trav_render_map_view *v, double x_m, double y_m, double *px,
                                double *py)
{
    *px = v->px + (x_m - v->x_left_m) / v->m_per_px;
    *py = v->py + (v->y_top_m - y_m) / v->m_per_px;
}

trav_status trav_render_map_pixel_grid(const trav_grid *g, double scale, trav_grid *out,
                                       trav_error *err)
{
    if (!g || !out)
        return trav_error_set(err, TRAV_E_INVALID, "pixel grid: NULL argument");
    if (g->nx < 1 || g->ny < 1 || !(g->cell_m > 0) || !isfinite(g->cell_m))
        return trav_error_set(err, TRAV_E_INVALID, "pixel grid: bad map grid");
    int w = trav_render_image_scaled_size(g->nx,
                                          scale), h = trav_render_image_scaled_size(g->ny, scale);
    if (w < 1 || h < 1 || w > TRAV_RENDER_IMAGE_MAX_DIM || h > TRAV_RENDER_IMAGE_MAX_DIM)
        return trav_error_set(err, TRAV_E_INVALID, "pixel grid: bad scale %g", scale);
    double mpp = g->cell_m * (double)g->nx / w;
    out->nx = w;
    out->ny = h;
    out->cell_m = mpp;
    out->x0_m = g->x0_m - 0.5 * g->cell_m + 0.5 * mpp;
    out->y0_m = g->y0_m + 0.5 * g->cell_m - 0.5 * mpp;
    return TRAV_OK;
}

trav__clip trav__view_clip(const trav_render_map_view *v)
{
    trav__clip c = {v->px, v->py, v->px + v->pw, v->py + v->ph};
    return c;
}

trav_status trav_render_image_draw_path(trav_render_image *img, const trav_render_map_view *v,
                                        const double *xy_m, size_t n, double width_px,
                                        trav_render_rgba c)
{
    if (!img || !v || !xy_m || !(v->m_per_px > 0))
        return TRAV_E_INVALID;
    if (n == 0)
        return TRAV_OK;
    double *xy = malloc(2 * n * sizeof *xy);
    if (!xy)
        return TRAV_E_NOMEM;
    for (size_t k = 0; k < n; k++)
        trav_render_map_view_to_px(v, xy_m[2 * k], xy_m[2 * k + 1], &xy[2 * k], &xy[2 * k + 1]);
    trav_status st = trav__polyline(img, xy, n, width_px, c, trav__view_clip(v));
    free(xy);
    return st;
}

void trav_render_image_draw_marker(trav_render_image *img, const trav_render_map_view *v,
                                   double x_m, double y_m, double radius_px, trav_render_rgba fill)
{
    if (!img || !v || !(v->m_per_px > 0))
        return;
    double px, py;
    trav_render_map_view_to_px(v, x_m, y_m, &px, &py);
    trav_render_rgba ring = {20, 20, 20, 255};
    trav__clip clip = trav__view_clip(v);
    double ow = fmax(1.0, radius_px * 0.25);
    trav__disc(img, px, py, radius_px + ow, ring, clip);
    trav__disc(img, px, py, radius_px, fill, clip);
}
