/* Tiled, out-of-core sweeps (trav sweep --tile-size): the geometry.
 *
 * The output grid of points is the untiled sweep's (trav_hmap_sample_grid
 * or trav_hmap_region over the full terrain), cut into square tiles of
 * `tile` x `tile` points, numbered row-major from the north-west.  Each tile
 * is evaluated on a heightmap holding only the DEM window that covers its
 * points plus a halo (>= SWEEP_TILE_HALO_M, whole cells) on every side,
 * clipped to the raster, so every patch a tile needs lies in its window
 * exactly when it lies on the full terrain.
 *
 * Bit-identity with the untiled sweep needs the library to see the same
 * numbers: the tile's points must be the full grid's points bit for bit
 * (x0 + i * spacing evaluated in doubles), and the window's grid
 * coordinates (x - x0_window) / cell must be the full raster's minus the
 * window's first column, exactly.  sweep_tile_plan() checks both for every
 * column and row of the tile and, where the natural window origin does not
 * reproduce them, moves the window's first column (row) up to
 * SWEEP_TILE_SEARCH cells further out until it does (the window only grows).
 * A tile where no origin works is flagged inexact: its values may then
 * differ from the untiled sweep's in the last bits.  Tested: exact for
 * dyadic spacings (0.25, 0.5, 1, 2 m) on 0.1 m local and UTM DEMs and on
 * 0.25 m UTM DEMs; spacings such as 0.3 or 0.7 m cannot lay the tile's
 * points bit-identically (the library computes x0 + i * spacing from the
 * tile's first point) and are flagged.
 *
 * Pure arithmetic: no GDAL, no allocation. */
#ifndef TRAV_TOOLS_SWEEP_TILES_H
#define TRAV_TOOLS_SWEEP_TILES_H

#include <trav.h>

#define SWEEP_TILE_HALO_M 5.6     /* >= TRAV_PATCH_HALF_DIAG_M (5.4854) */
#define SWEEP_TILE_SEARCH 64      /* extra cells tried for an exact window origin */
#define SWEEP_TILE_MAX (1 << 22)  /* points per tile side (TRAV_GRID_MAX_DIM) */

/* The full output grid comes from trav_grid_sample_grid / trav_grid_region
 * (the library's own arithmetic, from the DEM's grid descriptor alone). */

typedef struct sweep_tiling {
    trav_grid terrain;  /* the full DEM's node grid */
    trav_grid points;   /* the full output grid */
    int64_t tile;       /* points per tile side */
    int64_t ntx, nty;   /* tiles per row, per column */
    int64_t halo_cells; /* halo in DEM cells */
} sweep_tiling;

typedef struct sweep_tile {
    int64_t index;          /* row-major tile number */
    int64_t pi0, pj0;       /* first point column, row in the output grid */
    int64_t pnx, pny;       /* points in the tile */
    trav_grid pts;          /* the tile's points (bit-identical to the full grid's) */
    int64_t wi0, wj0;       /* DEM window: first column, row */
    int64_t wnx, wny;       /* DEM window size in cells (nodes) */
    int exact;              /* 1: coordinates reproduced exactly (see above) */
} sweep_tile;

/* Set up the tiling; TRAV_E_INVALID for a tile size outside 1..SWEEP_TILE_MAX. */
int sweep_tiling_init(sweep_tiling *t, const trav_grid *terrain, const trav_grid *points,
                      int64_t tile, trav_error *err);

static inline int64_t sweep_tiling_count(const sweep_tiling *t) { return t->ntx * t->nty; }

/* Geometry of tile `index` (0 .. count-1). */
int sweep_tile_plan(const sweep_tiling *t, int64_t index, sweep_tile *out, trav_error *err);

/* Tile columns + tile rows whose points x0 + i * spacing (as the library
 * lays them from the tile's first point) differ from the full grid's in
 * some bit (0 in practice for dyadic spacings: 0.25, 0.5, 1, 2 m). O(nx + ny). */
int64_t sweep_tiling_inexact_positions(const sweep_tiling *t);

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
