/* Heightmap internals shared by the sampling, sweep and simulation modules. */
#ifndef TRAV_HMAP_INTERNAL_H
#define TRAV_HMAP_INTERNAL_H

#include "trav/hmap.h"

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "libtrav assumes a little-endian host (file formats are little-endian)"
#endif

struct trav_hmap {
    trav_grid g;
    float *z; /* nx*ny, row-major, row 0 = north */
};

/* Map coordinates -> fractional grid coordinates (u = column, v = row).
 * Returns 1 when inside the surface (a tolerance of 1e-9 cells absorbs
 * rounding at the boundary), 0 otherwise. */
static inline int trav__hmap_uv(const trav_hmap *hm, double x, double y, double *u,
                                double *v)
{
    const trav_grid *g = &hm->g;
    double inv = 1.0 / g->cell_m;
    double uu = (x - g->x0_m) * inv;
    double vv = (g->y0_m - y) * inv;
    const double tol = 1e-9;
    if (!(uu >= -tol && vv >= -tol && uu <= (double)(g->nx - 1) + tol &&
          vv <= (double)(g->ny - 1) + tol))
        return 0; /* also catches NaN */
    if (uu < 0.0) uu = 0.0;
    if (vv < 0.0) vv = 0.0;
    if (uu > (double)(g->nx - 1)) uu = (double)(g->nx - 1);
    if (vv > (double)(g->ny - 1)) vv = (double)(g->ny - 1);
    *u = uu;
    *v = vv;
    return 1;
}

/* Bilinear height at fractional grid coordinates already known to be inside. */
static inline double trav__hmap_bilinear_uv(const trav_hmap *hm, double u, double v)
{
    const trav_grid *g = &hm->g;
    int64_t i = (int64_t)u, j = (int64_t)v;
    if (i > g->nx - 2) i = g->nx - 2;
    if (j > g->ny - 2) j = g->ny - 2;
    double fu = u - (double)i, fv = v - (double)j;
    const float *r0 = hm->z + j * g->nx + i;
    const float *r1 = r0 + g->nx;
    double top = (double)r0[0] + fu * ((double)r0[1] - (double)r0[0]);
    double bot = (double)r1[0] + fu * ((double)r1[1] - (double)r1[0]);
    return top + fv * (bot - top);
}

#endif
