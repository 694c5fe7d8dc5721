/* Hillshade (Horn's gradient) and shading of coloured maps. */
#include "image_internal.h"
#include "internal.h"

#include <math.h>
#include <stdlib.h>

trav_render_hillshade_params trav_render_hillshade_params_default(void)
{
    trav_render_hillshade_params p;
    p.azimuth_deg = 315.0;
    p.altitude_deg = 45.0;
    p.z_factor = 1.0;
    p.n_threads = 0;
    return p;
}

static trav_status check_params(const trav_render_hillshade_params *p, trav_error *err)
{
    if (!p)
        return trav_error_set(err, TRAV_E_INVALID, "hillshade: NULL parameters");
    if (!isfinite(p->azimuth_deg))
        return trav_error_set(err, TRAV_E_INVALID, "hillshade: azimuth must be finite");
    if (!(p->altitude_deg > 0 && p->altitude_deg <= 90))
        return trav_error_set(err, TRAV_E_INVALID,
                              "hillshade: altitude %g deg outside (0, 90]", p->altitude_deg);
    if (!(p->z_factor > 0 && p->z_factor < 1e6))
        return trav_error_set(err, TRAV_E_INVALID, "hillshade: z factor %g must be in (0, 1e6)",
                              p->z_factor);
    if (p->n_threads < 0)
        return trav_error_set(err, TRAV_E_INVALID, "hillshade: n_threads %d < 0", p->n_threads);
    return TRAV_OK;
}

/* Horn's method over a row-major grid z[ny][nx] with spacing cell; inside
 * (nullable) marks nodes that get a value (others NaN).  At the edges the
 * missing neighbours are replicated and the difference divided by the
 * distance actually spanned, i.e. one-sided differences there. */
static void horn(const float *z, const uint8_t *inside, int64_t nx, int64_t ny, double cell,
                 const trav_render_hillshade_params *p, float *out)
{
    double az = p->azimuth_deg * (M_PI / 180.0), alt = p->altitude_deg * (M_PI / 180.0);
    /* Light direction (east, north, up). */
    double lx = sin(az) * cos(alt), ly = cos(az) * cos(alt), lz = sin(alt);
    double zf = p->z_factor;
    int nth = trav__threads(p->n_threads);
    (void)nth;
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(nth)
#endif
    for (int64_t j = 0; j < ny; j++) {
        int64_t jn = j > 0 ? j - 1 : 0, js = j < ny - 1 ? j + 1 : ny - 1;
        const float *rn = z + jn * nx, *rc = z + j * nx, *rs = z + js * nx;
        double dy = (double)(js - jn) * cell;
        for (int64_t i = 0; i < nx; i++) {
            if (inside && !inside[j * nx + i]) {
                out[j * nx + i] = NAN;
                continue;
            }
            int64_t iw = i > 0 ? i - 1 : 0, ie = i < nx - 1 ? i + 1 : nx - 1;
            double dx = (double)(ie - iw) * cell;
            double a = rn[iw], b = rn[i], c = rn[ie];
            double d = rc[iw], f = rc[ie];
            double g = rs[iw], h = rs[i], k = rs[ie];
            double gx = dx > 0 ? ((c + 2 * f + k) - (a + 2 * d + g)) / (4.0 * dx) : 0.0;
            double gy = dy > 0 ? ((a + 2 * b + c) - (g + 2 * h + k)) / (4.0 * dy) : 0.0;
            gx *= zf;
            gy *= zf;
            double s = (-gx * lx - gy * ly + lz) / sqrt(1.0 + gx * gx + gy * gy);
            out[j * nx + i] = (float)(s < 0 ? 0 : s > 1 ? 1 : s);
        }
    }
}

trav_status trav_render_hillshade(const trav_hmap *hm, const trav_render_hillshade_params *p,
                                  float *out, size_t out_len, trav_error *err)
{
    if (!hm || !out)
        return trav_error_set(err, TRAV_E_INVALID, "hillshade: NULL heightmap or output");
    trav_status st = check_params(p, err);
    if (st)
        return st;
    const trav_grid *g = trav_hmap_grid(hm);
    if (out_len < (size_t)(g->nx * g->ny))
        return trav_error_set(err, TRAV_E_BUFSIZE,
                              "hillshade: output of %zu floats, need %lld x %lld", out_len,
                              (long long)g->nx, (long long)g->ny);
    horn(trav_hmap_data(hm), NULL, g->nx, g->ny, g->cell_m, p, out);
    return TRAV_OK;
}

trav_status trav_render_hillshade_grid(const trav_hmap *hm, const trav_render_hillshade_params *p,
                                       const trav_grid *t, float *out, size_t out_len,
                                       trav_error *err)
{
    if (!hm || !t || !out)
        return trav_error_set(err, TRAV_E_INVALID, "hillshade: NULL argument");
    trav_status st = check_params(p, err);
    if (st)
        return st;
    if (t->nx < 1 || t->ny < 1 || t->nx > TRAV_GRID_MAX_DIM || t->ny > TRAV_GRID_MAX_DIM ||
        t->nx * t->ny > TRAV_GRID_MAX_CELLS || !(t->cell_m > 0) || !isfinite(t->cell_m) ||
        !isfinite(t->x0_m) || !isfinite(t->y0_m))
        return trav_error_set(err, TRAV_E_INVALID, "hillshade: bad target grid %lld x %lld",
                              (long long)t->nx, (long long)t->ny);
    size_t n = (size_t)(t->nx * t->ny);
    if (out_len < n)
        return trav_error_set(err, TRAV_E_BUFSIZE,
                              "hillshade: output of %zu floats, need %lld x %lld", out_len,
                              (long long)t->nx, (long long)t->ny);
    float *z = malloc(n * sizeof *z);
    uint8_t *inside = malloc(n);
    if (!z || !inside) {
        free(z);
        free(inside);
        return trav_error_set(err, TRAV_E_NOMEM, "hillshade: out of memory");
    }
    const trav_grid *g = trav_hmap_grid(hm);
    const float *h = trav_hmap_data(hm);
    double xmax = (double)(g->nx - 1), ymax = (double)(g->ny - 1);
    double tol = 1e-9 * (1.0 + fmax(xmax, ymax));
    int nth = trav__threads(p->n_threads);
    (void)nth;
    /* Bilinear samples of the heightmap at the target nodes, clamped. */
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(nth)
#endif
    for (int64_t j = 0; j < t->ny; j++) {
        double y = t->y0_m - (double)j * t->cell_m;
        double fj = (g->y0_m - y) / g->cell_m;
        for (int64_t i = 0; i < t->nx; i++) {
            double x = t->x0_m + (double)i * t->cell_m;
            double fi = (x - g->x0_m) / g->cell_m;
            inside[j * t->nx + i] =
                fi >= -tol && fi <= xmax + tol && fj >= -tol && fj <= ymax + tol;
            double ci = fi < 0 ? 0 : fi > xmax ? xmax : fi;
            double cj = fj < 0 ? 0 : fj > ymax ? ymax : fj;
            int64_t i0 = (int64_t)ci, j0 = (int64_t)cj;
            if (i0 > g->nx - 2)
                i0 = g->nx - 2;
            if (j0 > g->ny - 2)
                j0 = g->ny - 2;
            double u = ci - i0, v = cj - j0;
            const float *r0 = h + j0 * g->nx, *r1 = r0 + g->nx;
            z[j * t->nx + i] =
                (float)((1 - v) * ((1 - u) * r0[i0] + u * r0[i0 + 1]) +
                        v * ((1 - u) * r1[i0] + u * r1[i0 + 1]));
        }
    }
    horn(z, inside, t->nx, t->ny, t->cell_m, p, out);
    free(z);
    free(inside);
    return TRAV_OK;
}

trav_status trav_render_image_shade(trav_render_image *img, const float *shade, size_t n,
                                    trav_render_blend mode, double strength, trav_error *err)
{
    if (!img || !shade)
        return trav_error_set(err, TRAV_E_INVALID, "shade: NULL image or shade");
    if (n != (size_t)img->w * img->h)
        return trav_error_set(err, TRAV_E_SHAPE, "shade: %zu values for a %d x %d image", n,
                              img->w, img->h);
    if (!(strength >= 0 && strength <= 1))
        return trav_error_set(err, TRAV_E_INVALID, "shade: strength %g outside [0, 1]",
                              strength);
    if (mode != TRAV_RENDER_BLEND_MULTIPLY && mode != TRAV_RENDER_BLEND_OVERLAY)
        return trav_error_set(err, TRAV_E_INVALID, "shade: unknown blend mode %d", (int)mode);
    for (size_t k = 0; k < n; k++) {
        double s = shade[k];
        if (isnan(s))
            continue;
        s = s < 0 ? 0 : s > 1 ? 1 : s;
        uint8_t *p = img->px + 4 * k;
        for (int c = 0; c < 3; c++) {
            double v = p[c] / 255.0, o;
            if (mode == TRAV_RENDER_BLEND_MULTIPLY) {
                o = v * (1.0 - strength * (1.0 - s));
            } else {
                double ov = v < 0.5 ? 2 * v * s : 1 - 2 * (1 - v) * (1 - s);
                o = v + strength * (ov - v);
            }
            p[c] = (uint8_t)lrint(255.0 * (o < 0 ? 0 : o > 1 ? 1 : o));
        }
    }
    return TRAV_OK;
}
