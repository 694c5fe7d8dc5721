/* Heightmap internals shared by the sampling, sweep and simulation modules. */
#ifndef TRAV_HMAP_INTERNAL_H
#define TRAV_HMAP_INTERNAL_H

#include "trav/hmap.h"

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "libtrav assumes a little-endian host (file formats are little-endian)"
#endif

/* Grid coordinates are computed in the parent raster's frame: u = (x - X0) /
 * cell with X0 the parent's origin, so a window (trav_hmap_create_window)
 * finds the very doubles the whole raster finds for the same point, and only
 * the memory index subtracts the window's integer offset.  A heightmap that
 * is not a window is its own parent (offset 0), where this is the plain
 * (x - x0) / cell. */
struct trav_hmap {
    trav_grid g;      /* the window itself (x0 = X0 + i0 cell, y0 = Y0 - j0 cell) */
    trav_grid parent; /* the raster it is a window of (g itself when not a window) */
    int64_t i0, j0;   /* the window's first column, row in the parent */
    float *z;         /* nx*ny, row-major, row 0 = north */
};

/* Node (i, j), in the parent's column / row numbers. */
static inline const float *trav__hmap_node(const trav_hmap *hm, int64_t i, int64_t j)
{
    return hm->z + (j - hm->j0) * hm->g.nx + (i - hm->i0);
}

/* Map coordinates -> fractional grid coordinates in the parent's frame (u =
 * column, v = row).  Returns 1 when inside the heightmap's surface (a
 * tolerance of 1e-9 cells absorbs rounding at the boundary), 0 otherwise. */
static inline int trav__hmap_uv(const trav_hmap *hm, double x, double y, double *u,
                                double *v)
{
    const trav_grid *g = &hm->g;
    double inv = 1.0 / g->cell_m;
    double uu = (x - hm->parent.x0_m) * inv;
    double vv = (hm->parent.y0_m - y) * inv;
    const double ulo = (double)hm->i0, uhi = (double)(hm->i0 + g->nx - 1);
    const double vlo = (double)hm->j0, vhi = (double)(hm->j0 + g->ny - 1);
    const double tol = 1e-9;
    if (!(uu >= ulo - tol && vv >= vlo - tol && uu <= uhi + tol && vv <= vhi + tol))
        return 0; /* also catches NaN */
    if (uu < ulo) uu = ulo;
    if (vv < vlo) vv = vlo;
    if (uu > uhi) uu = uhi;
    if (vv > vhi) vv = vhi;
    *u = uu;
    *v = vv;
    return 1;
}

/* The cell holding fractional grid coordinates (the parent's frame) already
 * known to be inside: its north-west node, and the fractions fu, fv of the
 * point within it (the last row / column belong to the cell before). */
static inline const float *trav__hmap_cell(const trav_hmap *hm, double u, double v, double *fu,
                                           double *fv)
{
    const trav_grid *g = &hm->g;
    int64_t i = (int64_t)u, j = (int64_t)v;
    if (i > hm->i0 + g->nx - 2) i = hm->i0 + g->nx - 2;
    if (j > hm->j0 + g->ny - 2) j = hm->j0 + g->ny - 2;
    *fu = u - (double)i;
    *fv = v - (double)j;
    return trav__hmap_node(hm, i, j);
}

/* Bilinear height at fractional grid coordinates (the parent's frame) already
 * known to be inside. */
static inline double trav__hmap_bilinear_uv(const trav_hmap *hm, double u, double v)
{
    double fu, fv;
    const float *r0 = trav__hmap_cell(hm, u, v, &fu, &fv);
    const float *r1 = r0 + hm->g.nx;
    double top = (double)r0[0] + fu * ((double)r0[1] - (double)r0[0]);
    double bot = (double)r1[0] + fu * ((double)r1[1] - (double)r1[0]);
    return top + fv * (bot - top);
}

#endif
