/* Tiled, out-of-core sweeps (trav sweep --tile-size): the geometry.
 *
 * The output grid of points is the untiled sweep's (trav_hmap_sample_grid
 * or trav_hmap_region over the full terrain), cut into square tiles of
 * `tile` x `tile` points, numbered row-major from the north-west.  Each tile
 * is evaluated with trav_sweep_run_tile on a window of the DEM
 * (trav_hmap_create_window) holding the nodes trav_sweep_tile_window names:
 * the tile's points plus a halo, clipped to the raster.  The library makes
 * that bit-identical to the untiled sweep for any spacing and georeference
 * (trav/sweep.h, docs/sweeps.md "Bit-identity"); this file only numbers the
 * tiles and bounds their memory.
 *
 * Pure arithmetic: no GDAL, no allocation. */
#ifndef TRAV_TOOLS_SWEEP_TILES_H
#define TRAV_TOOLS_SWEEP_TILES_H

#include <trav.h>

#define SWEEP_TILE_MAX (1 << 22)  /* points per tile side (TRAV_GRID_MAX_DIM) */

/* The full output grid comes from trav_grid_sample_grid / trav_grid_region
 * (the library's own arithmetic, from the DEM's grid descriptor alone). */

typedef struct sweep_tiling {
    trav_grid terrain;  /* the full DEM's node grid */
    trav_grid points;   /* the full output grid */
    int64_t tile;       /* points per tile side */
    int64_t ntx, nty;   /* tiles per row, per column */
} sweep_tiling;

typedef struct sweep_tile {
    int64_t index;      /* row-major tile number */
    trav_rect pts;      /* the tile's points in the output grid */
    trav_rect win;      /* the DEM window (trav_sweep_tile_window) */
} sweep_tile;

/* Set up the tiling; TRAV_E_INVALID for a tile size outside 1..SWEEP_TILE_MAX. */
int sweep_tiling_init(sweep_tiling *t, const trav_grid *terrain, const trav_grid *points,
                      int64_t tile, trav_error *err);

static inline int64_t sweep_tiling_count(const sweep_tiling *t) { return t->ntx * t->nty; }

/* Geometry of tile `index` (0 .. count-1). */
int sweep_tile_plan(const sweep_tiling *t, int64_t index, sweep_tile *out, trav_error *err);

/* Largest DEM window (nodes) a tile of `tile` points can need. */
int64_t sweep_tiling_max_window(const trav_grid *terrain, const trav_grid *points,
                                int64_t tile);

/* Bytes a tile of `tile` points needs: DEM window + output + per-thread
 * network workspaces (n_threads) + GDAL cache (cache_bytes). */
double sweep_tile_bytes(const trav_grid *terrain, const trav_grid *points, int64_t tile,
                        int nbands, int n_threads, double cache_bytes);

/* Parse "I/N" (0 <= I < N <= 1000000); 0 ok, -1 with err filled. */
int sweep_parse_part(const char *s, long *i, long *n, trav_error *err);

#endif
