/* Resampling for the resolution study: exact area means of the bilinear
 * surface over coarse pixels, and bilinear interpolation back. */
#include "trav/terrain.h"
#include "hmap_internal.h"
#include "internal.h"

#include <math.h>
#include <stdlib.h>

/* Antiderivative of the hat function max(0, 1 - |t|). */
static double hat_int(double t)
{
    if (t <= -1.0) return 0.0;
    if (t <= 0.0) return 0.5 * (t + 1.0) * (t + 1.0);
    if (t < 1.0) return 1.0 - 0.5 * (1.0 - t) * (1.0 - t);
    return 1.0;
}

/* Per-axis weights: for each coarse pixel k, the source nodes first[k] ..
 * first[k] + cnt[k] - 1 with weights w[off[k] ..] = integral of each node's
 * hat over the pixel (in source cells), the pixel clipped to [0, n - 1]. */
typedef struct axis_w {
    int64_t *first, *cnt, *off;
    double *w, *wsum;
} axis_w;

static void axis_free(axis_w *a)
{
    free(a->first);
    free(a->cnt);
    free(a->off);
    free(a->w);
    free(a->wsum);
}

/* Pixel k covers [start + k * step, start + (k + 1) * step] in source node
 * units (start <= 0, the coverage centred on [0, n - 1]). */
static int axis_build(axis_w *a, int64_t n, int64_t npix, double start, double step)
{
    a->first = trav__malloc((size_t)npix * sizeof(int64_t));
    a->cnt = trav__malloc((size_t)npix * sizeof(int64_t));
    a->off = trav__malloc((size_t)npix * sizeof(int64_t));
    a->wsum = trav__malloc((size_t)npix * sizeof(double));
    /* each pixel touches at most ceil(step) + 2 nodes */
    size_t cap = (size_t)npix * ((size_t)ceil(step) + 2);
    a->w = trav__malloc(cap * sizeof(double));
    if (!a->first || !a->cnt || !a->off || !a->wsum || !a->w)
        return -1;
    double last = (double)(n - 1);
    int64_t off = 0;
    for (int64_t k = 0; k < npix; k++) {
        double lo = start + (double)k * step, hi = start + (double)(k + 1) * step;
        if (k == npix - 1) hi = start + (double)npix * step;
        if (lo < 0.0) lo = 0.0;
        if (hi > last) hi = last;
        int64_t i0 = (int64_t)floor(lo), i1 = (int64_t)ceil(hi);
        if (i1 > n - 1) i1 = n - 1;
        if (i0 < 0) i0 = 0;
        /* drop nodes whose weight is zero at the ends */
        a->first[k] = i0;
        a->off[k] = off;
        double s = 0.0;
        int64_t c = 0;
        for (int64_t i = i0; i <= i1; i++) {
            double wi = hat_int(hi - (double)i) - hat_int(lo - (double)i);
            a->w[off + c++] = wi;
            s += wi;
        }
        a->cnt[k] = c;
        a->wsum[k] = s;
        off += c;
    }
    return 0;
}

trav_status trav_hmap_resample(const trav_hmap *src, double cell_m, trav_hmap **coarse,
                               trav_error *err)
{
    if (!coarse)
        return trav_error_set(err, TRAV_E_INVALID, "output pointer is NULL");
    *coarse = NULL;
    if (!src)
        return trav_error_set(err, TRAV_E_INVALID, "source heightmap is NULL");
    const trav_grid *g = trav_hmap_grid(src);
    if (!isfinite(cell_m) || cell_m <= 0.0)
        return trav_error_set(err, TRAV_E_INVALID, "resample cell %g m must be positive",
                              cell_m);
    if (cell_m < g->cell_m * (1.0 - 1e-9))
        return trav_error_set(err, TRAV_E_INVALID,
                              "resample cell %g m is finer than the terrain's %g m", cell_m,
                              g->cell_m);
    if (cell_m > TRAV_GRID_MAX_CELL_M)
        return trav_error_set(err, TRAV_E_INVALID, "resample cell %g m is larger than %g m",
                              cell_m, TRAV_GRID_MAX_CELL_M);
    double W = (double)(g->nx - 1) * g->cell_m, H = (double)(g->ny - 1) * g->cell_m;
    double fx = W / cell_m, fy = H / cell_m;
    int64_t px = (int64_t)ceil(fx - 1e-9 * (fx > 1.0 ? fx : 1.0));
    int64_t py = (int64_t)ceil(fy - 1e-9 * (fy > 1.0 ? fy : 1.0));
    if (px < 1) px = 1;
    if (py < 1) py = 1;
    double step = cell_m / g->cell_m;
    double sx = -0.5 * ((double)px * step - (double)(g->nx - 1));
    double sy = -0.5 * ((double)py * step - (double)(g->ny - 1));

    trav_grid cg;
    cg.cell_m = cell_m;
    cg.nx = px > 1 ? px : 2;
    cg.ny = py > 1 ? py : 2;
    /* pixel centres; a single pixel becomes two equal nodes around it */
    cg.x0_m = px > 1 ? g->x0_m + (sx + 0.5 * step) * g->cell_m : g->x0_m + 0.5 * W - 0.5 * cell_m;
    cg.y0_m = py > 1 ? g->y0_m - (sy + 0.5 * step) * g->cell_m : g->y0_m - 0.5 * H + 0.5 * cell_m;

    trav_hmap *out = NULL;
    trav_status st = trav_hmap_create(&cg, NULL, &out, err);
    if (st)
        return st;
    axis_w ax = {0}, ay = {0};
    if (axis_build(&ax, g->nx, px, sx, step) || axis_build(&ay, g->ny, py, sy, step)) {
        axis_free(&ax);
        axis_free(&ay);
        trav_hmap_destroy(out);
        return trav_error_set(err, TRAV_E_NOMEM, "out of memory for resampling weights");
    }
    const float *z = trav_hmap_data(src);
    float *zc = trav_hmap_data_mut(out);
    int64_t nx = g->nx;

#ifdef _OPENMP
#pragma omp parallel for schedule(static)
#endif
    for (int64_t q = 0; q < py; q++) {
        for (int64_t p = 0; p < px; p++) {
            /* subtracting a node of the block makes constant blocks exact */
            double ref = z[ay.first[q] * nx + ax.first[p]];
            const double *wx = ax.w + ax.off[p];
            const double *wy = ay.w + ay.off[q];
            double s = 0.0;
            for (int64_t b = 0; b < ay.cnt[q]; b++) {
                const float *row = z + (ay.first[q] + b) * nx + ax.first[p];
                double sr = 0.0;
                for (int64_t a = 0; a < ax.cnt[p]; a++)
                    sr += wx[a] * ((double)row[a] - ref);
                s += wy[b] * sr;
            }
            float v = (float)(ref + s / (ax.wsum[p] * ay.wsum[q]));
            /* fan out when an axis has a single pixel */
            for (int64_t qq = q; qq < (py > 1 ? q + 1 : 2); qq++)
                for (int64_t pp = p; pp < (px > 1 ? p + 1 : 2); pp++)
                    zc[qq * cg.nx + pp] = v;
        }
    }
    axis_free(&ax);
    axis_free(&ay);
    *coarse = out;
    return TRAV_OK;
}

trav_status trav_hmap_resample_back(const trav_hmap *coarse, const trav_grid *fine,
                                    trav_hmap **out, trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "output pointer is NULL");
    *out = NULL;
    if (!coarse || !fine)
        return trav_error_set(err, TRAV_E_INVALID, "NULL coarse heightmap or fine grid");
    trav_hmap *hm;
    trav_status st = trav_hmap_create(fine, NULL, &hm, err);
    if (st)
        return st;
    const trav_grid *cg = trav_hmap_grid(coarse);
    float *z = trav_hmap_data_mut(hm);
    double inv = 1.0 / cg->cell_m, umax = (double)(cg->nx - 1), vmax = (double)(cg->ny - 1);

#ifdef _OPENMP
#pragma omp parallel for schedule(static)
#endif
    for (int64_t j = 0; j < fine->ny; j++) {
        double v = (cg->y0_m - (fine->y0_m - (double)j * fine->cell_m)) * inv;
        v = v < 0.0 ? 0.0 : v > vmax ? vmax : v;
        float *zr = z + j * fine->nx;
        for (int64_t i = 0; i < fine->nx; i++) {
            double u = (fine->x0_m + (double)i * fine->cell_m - cg->x0_m) * inv;
            u = u < 0.0 ? 0.0 : u > umax ? umax : u;
            zr[i] = (float)trav__hmap_bilinear_uv(coarse, u, v);
        }
    }
    *out = hm;
    return TRAV_OK;
}

trav_status trav_hmap_resample_roundtrip(const trav_hmap *src, double cell_m, trav_hmap **out,
                                         trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "output pointer is NULL");
    *out = NULL;
    trav_hmap *c;
    trav_status st = trav_hmap_resample(src, cell_m, &c, err);
    if (st)
        return st;
    st = trav_hmap_resample_back(c, trav_hmap_grid(src), out, err);
    trav_hmap_destroy(c);
    return st;
}
