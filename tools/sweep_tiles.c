/* Tiled sweeps: grids, tiles, DEM windows, memory (see sweep_tiles.h). */
#include "sweep_tiles.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int64_t halo_cells(double cell_m)
{
    double h = ceil(SWEEP_TILE_HALO_M / cell_m - 1e-9);
    return h < 1 ? 1 : (int64_t)h;
}

int sweep_tiling_init(sweep_tiling *t, const trav_grid *terrain, const trav_grid *points,
                      int64_t tile, trav_error *err)
{
    if (tile < 1 || tile > SWEEP_TILE_MAX)
        return trav_error_set(err, TRAV_E_INVALID, "tile size %lld must be in 1..%d points",
                              (long long)tile, SWEEP_TILE_MAX);
    memset(t, 0, sizeof *t);
    t->terrain = *terrain;
    t->points = *points;
    t->tile = tile;
    t->ntx = (points->nx + tile - 1) / tile;
    t->nty = (points->ny + tile - 1) / tile;
    t->halo_cells = halo_cells(terrain->cell_m);
    return TRAV_OK;
}

/* One axis: the window [lo, hi] of DEM nodes for points p0 .. p0 + n - 1
 * (coordinate of point k: c0 + sgn * k * s), and whether its origin
 * reproduces the full raster's grid coordinates exactly.  Along x the grid
 * coordinate is (x - X0) * inv, along y (Y0 - y) * inv; the window origin is
 * X0 + i0 * cell, Y0 - j0 * cell (raster_src_read_hmap). */
static int plan_axis(int64_t nodes, double org, double cell, double sgn, double c0_full,
                     double s, int64_t p0, int64_t n, int64_t halo, double c0_tile,
                     int64_t *lo_out, int64_t *hi_out)
{
    const double inv = 1.0 / cell;
    int exact = 1;
    /* the tile's points are the full grid's, bit for bit */
    for (int64_t k = 0; k < n && exact; k++) {
        double full = sgn > 0 ? c0_full + (double)(p0 + k) * s : c0_full - (double)(p0 + k) * s;
        double tile = sgn > 0 ? c0_tile + (double)k * s : c0_tile - (double)k * s;
        if (full != tile)
            exact = 0;
    }
    double ca = sgn > 0 ? c0_tile : c0_tile - (double)(n - 1) * s;       /* smaller coordinate */
    double cb = sgn > 0 ? c0_tile + (double)(n - 1) * s : c0_tile;       /* larger */
    double ua = sgn > 0 ? (ca - org) * inv : (org - cb) * inv;           /* smaller grid coord */
    double ub = sgn > 0 ? (cb - org) * inv : (org - ca) * inv;
    int64_t lo = (int64_t)floor(ua) - halo, hi = (int64_t)ceil(ub) + halo;
    if (lo < 0) lo = 0;
    if (hi > nodes - 1) hi = nodes - 1;
    if (hi - lo < 1) { /* at least two nodes (the raster has them) */
        if (hi < nodes - 1) hi = lo + 1;
        else lo = hi - 1;
    }
    *hi_out = hi;
    *lo_out = lo;
    if (!exact)
        return 0;
    for (int64_t w0 = lo; w0 >= 0 && w0 >= lo - SWEEP_TILE_SEARCH; w0--) {
        double worg = sgn > 0 ? org + (double)w0 * cell : org - (double)w0 * cell;
        int ok = 1;
        for (int64_t k = 0; k < n && ok; k++) {
            double c = sgn > 0 ? c0_tile + (double)k * s : c0_tile - (double)k * s;
            double uf = sgn > 0 ? (c - org) * inv : (org - c) * inv;
            double uw = sgn > 0 ? (c - worg) * inv : (worg - c) * inv;
            ok = uw == uf - (double)w0;
        }
        if (ok) {
            *lo_out = w0;
            return 1;
        }
    }
    return 0;
}

int sweep_tile_plan(const sweep_tiling *t, int64_t index, sweep_tile *o, trav_error *err)
{
    if (index < 0 || index >= sweep_tiling_count(t))
        return trav_error_set(err, TRAV_E_INVALID, "tile %lld out of range", (long long)index);
    memset(o, 0, sizeof *o);
    const trav_grid *P = &t->points, *G = &t->terrain;
    int64_t tx = index % t->ntx, ty = index / t->ntx;
    o->index = index;
    o->pi0 = tx * t->tile;
    o->pj0 = ty * t->tile;
    o->pnx = P->nx - o->pi0 < t->tile ? P->nx - o->pi0 : t->tile;
    o->pny = P->ny - o->pj0 < t->tile ? P->ny - o->pj0 : t->tile;
    o->pts.nx = o->pnx;
    o->pts.ny = o->pny;
    o->pts.cell_m = P->cell_m;
    o->pts.x0_m = P->x0_m + (double)o->pi0 * P->cell_m; /* = the full grid's point pi0 */
    o->pts.y0_m = P->y0_m - (double)o->pj0 * P->cell_m;
    int64_t lo, hi;
    int ex = plan_axis(G->nx, G->x0_m, G->cell_m, +1.0, P->x0_m, P->cell_m, o->pi0, o->pnx,
                       t->halo_cells, o->pts.x0_m, &lo, &hi);
    o->wi0 = lo;
    o->wnx = hi - lo + 1;
    int ey = plan_axis(G->ny, G->y0_m, G->cell_m, -1.0, P->y0_m, P->cell_m, o->pj0, o->pny,
                       t->halo_cells, o->pts.y0_m, &lo, &hi);
    o->wj0 = lo;
    o->wny = hi - lo + 1;
    o->exact = ex && ey;
    return TRAV_OK;
}

static int positions_exact(double c0, double sgn, double s, int64_t p0, int64_t n)
{
    double c0t = sgn > 0 ? c0 + (double)p0 * s : c0 - (double)p0 * s;
    for (int64_t k = 0; k < n; k++) {
        double full = sgn > 0 ? c0 + (double)(p0 + k) * s : c0 - (double)(p0 + k) * s;
        double tile = sgn > 0 ? c0t + (double)k * s : c0t - (double)k * s;
        if (full != tile)
            return 0;
    }
    return 1;
}

int64_t sweep_tiling_inexact_positions(const sweep_tiling *t)
{
    const trav_grid *P = &t->points;
    int64_t bad = 0;
    for (int64_t tx = 0; tx < t->ntx; tx++) {
        int64_t p0 = tx * t->tile, n = P->nx - p0 < t->tile ? P->nx - p0 : t->tile;
        bad += !positions_exact(P->x0_m, +1.0, P->cell_m, p0, n);
    }
    for (int64_t ty = 0; ty < t->nty; ty++) {
        int64_t p0 = ty * t->tile, n = P->ny - p0 < t->tile ? P->ny - p0 : t->tile;
        bad += !positions_exact(P->y0_m, -1.0, P->cell_m, p0, n);
    }
    return bad;
}

int64_t sweep_tiling_max_window(const trav_grid *terrain, const trav_grid *points, int64_t tile)
{
    double span = ceil((double)(tile - 1) * points->cell_m / terrain->cell_m) + 2.0;
    double w = span + 2.0 * (double)halo_cells(terrain->cell_m) + SWEEP_TILE_SEARCH + 2.0;
    double wx = w < (double)terrain->nx ? w : (double)terrain->nx;
    double wy = w < (double)terrain->ny ? w : (double)terrain->ny;
    double n = wx * wy;
    return n > 9e18 ? INT64_MAX : (int64_t)n;
}

double sweep_tile_bytes(const trav_grid *terrain, const trav_grid *points, int64_t tile,
                        int nbands, int n_threads, double cache_bytes)
{
    double tx = (double)(tile < points->nx ? tile : points->nx);
    double ty = (double)(tile < points->ny ? tile : points->ny);
    double dem = 4.0 * (double)sweep_tiling_max_window(terrain, points, tile);
    double out = 4.0 * tx * ty * (double)nbands;
    double ws = 2.0e6 * (double)(n_threads > 0 ? n_threads : 1);
    return dem + out + ws + cache_bytes;
}

int sweep_parse_part(const char *s, long *i, long *n, trav_error *err)
{
    const char *p = s;
    long a = 0, b = 0;
    int da = 0, db = 0;
    while (*p >= '0' && *p <= '9' && da < 8)
        a = a * 10 + (*p++ - '0'), da++;
    if (*p == '/')
        p++;
    else
        da = 0;
    while (*p >= '0' && *p <= '9' && db < 8)
        b = b * 10 + (*p++ - '0'), db++;
    if (!da || !db || *p)
        return trav_error_set(err, TRAV_E_INVALID, "--part '%s': expected I/N, e.g. 0/4", s),
               -1;
    if (b < 1 || b > 1000000 || a >= b)
        return trav_error_set(err, TRAV_E_INVALID,
                              "--part %ld/%ld: need 0 <= I < N <= 1000000 (parts are numbered "
                              "from 0)",
                              a, b),
               -1;
    *i = a;
    *n = b;
    return 0;
}
