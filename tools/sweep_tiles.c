/* Tiled sweeps: grids, tiles, DEM windows, memory (see sweep_tiles.h). */
#include "sweep_tiles.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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
    return TRAV_OK;
}

int sweep_tile_plan(const sweep_tiling *t, int64_t index, sweep_tile *o, trav_error *err)
{
    if (index < 0 || index >= sweep_tiling_count(t))
        return trav_error_set(err, TRAV_E_INVALID, "tile %lld out of range", (long long)index);
    memset(o, 0, sizeof *o);
    const trav_grid *P = &t->points;
    int64_t tx = index % t->ntx, ty = index / t->ntx;
    o->index = index;
    o->pts.i0 = tx * t->tile;
    o->pts.j0 = ty * t->tile;
    o->pts.nx = P->nx - o->pts.i0 < t->tile ? P->nx - o->pts.i0 : t->tile;
    o->pts.ny = P->ny - o->pts.j0 < t->tile ? P->ny - o->pts.j0 : t->tile;
    return trav_sweep_tile_window(&t->terrain, P, &o->pts, &o->win, err);
}

int64_t sweep_tiling_max_window(const trav_grid *terrain, const trav_grid *points, int64_t tile)
{
    /* trav_sweep_tile_window's rule (trav/sweep.h), a node more for rounding */
    double halo = ceil(TRAV_SWEEP_TILE_HALO_M / terrain->cell_m) + 1.0;
    double span = ceil((double)(tile - 1) * points->cell_m / terrain->cell_m) + 2.0;
    double w = span + 2.0 * halo + 1.0;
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
