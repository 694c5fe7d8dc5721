/* Tiled sweeps: the terrain window a tile of points needs (trav/sweep.h). */
#include "trav/sweep.h"
#include "trav/patch.h"
#include "internal.h"

#include <math.h>

/* The halo (TRAV_SWEEP_TILE_HALO_M plus one DEM cell, trav/sweep.h) keeps
 * every node a valid patch reads strictly inside the window's edges that are
 * not the raster's, where the window's clamping never acts: so the window
 * samples as the raster does. */

/* One axis: nodes lo..hi of `nodes` covering the grid coordinates [ua, ub]
 * plus `halo` cells, at least two nodes. */
static void axis(int64_t nodes, double ua, double ub, int64_t halo, int64_t *lo, int64_t *n)
{
    double a = floor(ua) - (double)halo, b = ceil(ub) + (double)halo;
    int64_t l = a < 0 ? 0 : (int64_t)a;
    int64_t h = b > (double)(nodes - 1) ? nodes - 1 : (int64_t)b;
    if (h - l < 1) {
        if (h < nodes - 1)
            h = l + 1;
        else
            l = h - 1;
    }
    *lo = l;
    *n = h - l + 1;
}

trav_status trav_sweep_tile_window(const trav_grid *terrain, const trav_grid *points,
                                   const trav_rect *tile, trav_rect *window, trav_error *err)
{
    if (!terrain || !points || !tile || !window)
        return trav_error_set(err, TRAV_E_INVALID, "NULL terrain, points, tile or window");
    trav_status st = trav_grid_check(terrain, err);
    if (st != TRAV_OK)
        return st;
    if (points->nx < 1 || points->ny < 1 || !(points->cell_m > 0) || !isfinite(points->x0_m) ||
        !isfinite(points->y0_m))
        return trav_error_set(err, TRAV_E_INVALID, "bad point grid (%lld x %lld, cell %g m)",
                              (long long)points->nx, (long long)points->ny, points->cell_m);
    trav_grid sub;
    if ((st = trav_grid_subgrid(points, tile, &sub, err)) != TRAV_OK)
        return st;
    /* the tile's extreme points, as the sweep lays them */
    const double xa = points->x0_m + (double)tile->i0 * points->cell_m;
    const double xb = points->x0_m + (double)(tile->i0 + tile->nx - 1) * points->cell_m;
    const double yb = points->y0_m - (double)tile->j0 * points->cell_m;
    const double ya = points->y0_m - (double)(tile->j0 + tile->ny - 1) * points->cell_m;
    const double inv = 1.0 / terrain->cell_m;
    const double ua = (xa - terrain->x0_m) * inv, ub = (xb - terrain->x0_m) * inv;
    const double va = (terrain->y0_m - yb) * inv, vb = (terrain->y0_m - ya) * inv;
    const double tol = 1e-9;
    if (!(ua >= -tol && va >= -tol && ub <= (double)(terrain->nx - 1) + tol &&
          vb <= (double)(terrain->ny - 1) + tol))
        return trav_error_set(err, TRAV_E_RANGE,
                              "tile [%g, %g] x [%g, %g] is not inside the terrain", xa, xb, ya,
                              yb);
    const int64_t halo = (int64_t)ceil(TRAV_SWEEP_TILE_HALO_M * inv) + 1;
    axis(terrain->nx, ua, ub, halo, &window->i0, &window->nx);
    axis(terrain->ny, va, vb, halo, &window->j0, &window->ny);
    return TRAV_OK;
}
