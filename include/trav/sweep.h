/*
 * trav/sweep.h - traversability maps: the network swept over a terrain.
 *
 * After the paper's "Traversability maps" section: for every point of a grid,
 * every heading and every target speed, the patch at that pose
 * (trav_patch_sample) goes through the network (trav_cnn), giving maps of
 * L, E and A.
 *
 * Points: a trav_grid of sample points, usually trav_hmap_sample_grid(hm,
 * spacing) -- the same grid `trav sim truth` uses, so predicted and simulated
 * rasters align cell for cell -- or trav_hmap_region() for part of the
 * terrain.  Every point must lie on the terrain (TRAV_E_RANGE otherwise);
 * a point whose 10 x 5 m patch leaves the terrain at some heading gets NaN
 * there (trav_patch_valid), never an extrapolated value.
 *
 * Headings: radians, 0 = east (+x), counter-clockwise (towards north);
 * by default n_headings = 8 evenly spaced: k * 2 pi / n (0, 45, ..., 315 deg).
 *
 * Output layout: one float array, [speed][heading][measure][row][col], i.e.
 *   out[(((s * n_headings + h) * 3 + m) * ny + j) * nx + i]
 * with m = 0 L, 1 E, 2 A, j = grid row (north first), i = column (west
 * first): each (speed, heading, measure) is a north-up raster on `points`.
 * Values are clamped to [0, 1] (the measures' range; the raw regression may
 * overshoot slightly) unless params.clamp = 0.
 *
 * Speeds outside the network's trained range are evaluated anyway
 * (extrapolation) and counted in stats->n_speed_outside for the caller to
 * warn about.
 *
 * Performance: parallel with OpenMP over tasks (one heading x one tile of
 * tile_points consecutive points, or, for rotated-grid sampling, one heading x
 * one block of up to 64 x 64 points), handed out one at a time (each writes
 * only its own points, so no result depends on which thread ran it); each
 * thread owns a network workspace, a 64-patch buffer and a rotated-grid
 * buffer, so memory is bounded (about 2 MB per thread, with shared
 * convolutions too) whatever the grid size; the speed-independent part of the
 * network runs once per patch for all speeds.
 * Results are bit-identical for any thread count and tile_points (the
 * rotated-grid blocks depend only on the point grid and its spacing).
 *
 * Tiles (terrains larger than memory, work split over processes): sweep a
 * rectangle of the point grid with trav_sweep_run_tile on a heightmap window
 * (trav_hmap_create_window) holding at least the nodes trav_sweep_tile_window
 * names.  Every point's values are then the untiled trav_sweep_run's on the
 * whole raster, bit for bit, for any spacing, terrain origin, rectangle and
 * thread count: the points are laid from the whole grid's origin and integer
 * indices, the window computes grid coordinates in the raster's frame, and
 * rotated-grid blocks are the whole grid's (docs/sweeps.md, "Bit-identity").
 *
 * Thread safety: reentrant; the model and terrain are only read.
 *
 * Example (8 headings at 1.3 m/s on a 1 m grid):
 *   trav_grid pts;
 *   trav_hmap_sample_grid(hm, 1.0, &pts, &err);
 *   trav_sweep_params sp = trav_sweep_params_default();
 *   size_t n = trav_sweep_out_size(&pts, &sp);
 *   float *maps = malloc(n * sizeof *maps);
 *   if (trav_sweep_run(cnn, hm, &pts, &sp, maps, n, NULL, &err)) ... err.msg ...
 */
#ifndef TRAV_SWEEP_H
#define TRAV_SWEEP_H

#include "cnn.h"
#include "common.h"
#include "error.h"
#include "hmap.h"
#include "patch.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TRAV_SWEEP_MAX_HEADINGS 360
#define TRAV_SWEEP_MAX_SPEEDS 64
#define TRAV_SWEEP_MAX_MEMBERS 64

/* How a sweep builds the patches (trav_sweep_params.sampling).
 *
 *   TRAV_SWEEP_SAMPLING_AUTO   (default) rotated-grid sampling for every heading
 *       where it is exact, per-patch sampling elsewhere.  Rotated grid: for one
 *       heading and a block of points the terrain is resampled once onto a grid
 *       aligned with the heading at the patch's own spacing ds = 10/64 m; a
 *       patch is then a 64 x 32 window of it minus the pose height.  It gives the
 *       per-patch heights exactly (up to float rounding, outputs within 1e-5)
 *       when the points are commensurate with that grid: the point spacing is a
 *       whole number of ds along and across the heading, i.e. the heading is a
 *       multiple of 90 deg and the spacing a multiple of 0.15625 m (0.3125,
 *       0.625, 1.25, 2.5 m).  The usual 0.25 / 0.5 / 1 m spacings are not, so
 *       they sample per patch: AUTO never changes a result by more than 1e-5.
 *   TRAV_SWEEP_SAMPLING_PATCH  per-patch sampling everywhere (trav_patch_sample,
 *       the reference: `trav sweep --exact`).
 *   TRAV_SWEEP_SAMPLING_SNAP   rotated grid for every heading: a point whose
 *       window does not fall on the grid is evaluated at the nearest grid pose
 *       (at most ds/2 = 0.078 m along and across the heading from the point; the
 *       heading is exact).  An approximation: its error against the per-patch
 *       path is measured in docs/sweeps.md.  Which points are NaN (patch leaves
 *       the terrain) is decided for the point itself, as in the other modes.
 * Spacings above TRAV_SWEEP_GRID_MAX_SPACING_M sample per patch in every mode
 * (the windows of neighbouring points hardly overlap there).
 *
 * Shared convolutions (dense sweeps).  With a trav-cnn-2 model (trav/cnn.h)
 * the points a rotated grid serves (above) run the network's convolutions once
 * over the whole grid and only its fc layers and heads per point: the
 * trunk's cost per point drops about 8x and the sweep's about 2.5x
 * (docs/benchmarks.md).  The features are those of the same window on the
 * per-patch path (outputs within 1e-5; tested), so the mode only decides
 * which poses are evaluated, never how.  trav-cnn-1, the paper's network,
 * always runs per patch: its zero padding and the per-pose height offset
 * before a ReLU cannot be shared (docs/sweeps.md).
 * trav_sweep_params.trunk = TRAV_SWEEP_TRUNK_PATCH forces the per-patch trunk
 * (the reference, for tests and benchmarks). */
typedef enum trav_sweep_sampling {
    TRAV_SWEEP_SAMPLING_AUTO = 0,
    TRAV_SWEEP_SAMPLING_PATCH = 1,
    TRAV_SWEEP_SAMPLING_SNAP = 2
} trav_sweep_sampling;

/* Where the network's convolutions run (trav_sweep_params.trunk). */
typedef enum trav_sweep_trunk {
    TRAV_SWEEP_TRUNK_AUTO = 0,  /* shared over rotated grids when the model allows */
    TRAV_SWEEP_TRUNK_PATCH = 1  /* per patch always */
} trav_sweep_trunk;

#define TRAV_SWEEP_GRID_MAX_SPACING_M 2.5
/* Rotated-grid blocks are B x B points, B a power of two <= 64 with B x
 * spacing <= 16 m (B = 64 up to 0.25 m, 32 at 0.5 m, 16 at 1 m), laid from
 * the grid's first point (trav_sweep_run_tile lays the whole grid's blocks,
 * so a tile of any size gives the same floats). */
#define TRAV_SWEEP_GRID_BLOCK 64
/* The side of a rotated-grid block is at most this (B x spacing). */
#define TRAV_SWEEP_GRID_BLOCK_MAX_M 16.0

typedef struct trav_sweep_params {
    int n_headings;              /* 8 */
    const double *headings_rad;  /* NULL: k * 2 pi / n_headings; else n_headings values */
    size_t n_speeds;             /* 1 */
    const double *speeds_mps;    /* NULL: 1.3 m/s (the paper's maps); else n_speeds values > 0 */
    int clamp;                   /* 1: clamp outputs to [0, 1] */
    size_t tile_points;          /* points per task, 0 = 1024 */
    int n_threads;               /* 0 = OpenMP default */
    trav_progress_fn progress;   /* NULL or called with (done, total) tasks, from one
                                    thread; non-zero return cancels */
    void *progress_ud;
    int sampling;                /* trav_sweep_sampling, TRAV_SWEEP_SAMPLING_AUTO */
    int trunk;                   /* trav_sweep_trunk, TRAV_SWEEP_TRUNK_AUTO */
} trav_sweep_params;

typedef struct trav_sweep_stats {
    size_t n_points;        /* grid points */
    size_t n_poses;         /* points x headings */
    size_t n_invalid;       /* poses whose patch leaves the terrain (NaN) */
    size_t n_speed_outside; /* requested speeds outside the trained range */
    double seconds;         /* wall time */
    size_t n_grid;          /* valid poses whose patch came from a rotated grid */
    size_t n_snapped;       /* of those, poses moved to the grid (SNAP only) */
    size_t n_dense;         /* of those, poses evaluated with shared convolutions */
} trav_sweep_stats;

TRAV_API trav_sweep_params trav_sweep_params_default(void);

/* Heading k of the params (radians). */
TRAV_API double trav_sweep_heading(const trav_sweep_params *p, int k);

/* Speed s of the params (m/s). */
TRAV_API double trav_sweep_speed(const trav_sweep_params *p, size_t s);

/* Floats the output needs: n_speeds * n_headings * 3 * nx * ny
 * (0 for invalid params or a grid too large to address). */
TRAV_API size_t trav_sweep_out_size(const trav_grid *points, const trav_sweep_params *p);

/* Run the sweep into out[out_len] (layout above).  Errors: TRAV_E_INVALID
 * (bad params, NULL), TRAV_E_BUFSIZE (out_len < trav_sweep_out_size),
 * TRAV_E_RANGE (a point outside the terrain), TRAV_E_NOMEM,
 * TRAV_E_CANCELLED (the progress callback asked; out is then partial).
 * stats may be NULL. */
TRAV_API trav_status trav_sweep_run(const trav_cnn *cnn, const trav_hmap *hm,
                                    const trav_grid *points, const trav_sweep_params *p,
                                    float *out, size_t out_len, trav_sweep_stats *stats,
                                    trav_error *err);

/* The sweep of the points `tile` (a rectangle of `points`) into out[out_len]:
 * trav_sweep_run's layout on the rectangle's nx x ny points, i.e. out_len >=
 * trav_sweep_out_size of trav_grid_subgrid(points, tile).  Point (i, j) of the
 * rectangle is point (tile->i0 + i, tile->j0 + j) of the grid, laid out as
 * the grid lays it (x0 + (tile->i0 + i) * cell), and its values are bit for
 * bit trav_sweep_run's over the whole grid on the whole raster when hm is
 * that raster or a window of it holding trav_sweep_tile_window's nodes (on a
 * smaller window a patch that leaves it is NaN, and one that comes within
 * the halo of its edge may differ in the last bits).
 * Errors as trav_sweep_run, and TRAV_E_RANGE when the rectangle is not inside
 * the grid; stats count the rectangle's points. */
TRAV_API trav_status trav_sweep_run_tile(const trav_cnn *cnn, const trav_hmap *hm,
                                         const trav_grid *points, const trav_rect *tile,
                                         const trav_sweep_params *p, float *out, size_t out_len,
                                         trav_sweep_stats *stats, trav_error *err);

/* The halo trav_sweep_tile_window puts around a tile's points: the patch's
 * half diagonal (its corner samples) plus one patch cell (a rotated-grid pose
 * snapped to the lattice reads a window up to ds / sqrt 2 away), plus half a
 * block's diagonal and one more patch cell: a shared-convolution (trav-cnn-2)
 * block takes its heights relative to its lattice's middle node, which must
 * be the same node in every tile that cuts the block, so that tiles stay
 * bit-identical to the untiled sweep (lib/sweep_dense.c). */
#define TRAV_SWEEP_TILE_HALO_M                                                                  \
    (TRAV_PATCH_HALF_DIAG_M + 2.0 * TRAV_PATCH_SPACING_M + 0.70710678 * TRAV_SWEEP_GRID_BLOCK_MAX_M)

/* The terrain nodes a tile of points needs: the nodes of `terrain` (the whole
 * raster's descriptor; no heights needed) from floor(u0) - H to ceil(u1) + H
 * in columns, u0, u1 the grid coordinates of the tile's first and last
 * points, H = ceil(TRAV_SWEEP_TILE_HALO_M / cell) + 1 (the extra cell: the
 * bilinear cell of a sample just inside the halo), and likewise in rows;
 * clipped to the raster, at least 2 x 2 nodes.  Read those
 * nodes into a window (trav_hmap_create_window(terrain, window, ...)) and
 * trav_sweep_run_tile on it gives the untiled sweep's floats; a patch lies in
 * the window exactly when it lies on the raster, so NaN is where it is
 * untiled.  Errors: TRAV_E_INVALID (NULL, a bad grid), TRAV_E_RANGE (the
 * rectangle is not inside the points or its points are not on the terrain). */
TRAV_API trav_status trav_sweep_tile_window(const trav_grid *terrain, const trav_grid *points,
                                            const trav_rect *tile, trav_rect *window,
                                            trav_error *err);

/* The largest value trav_sweep_run_spread writes: L, E and A lie in [0, 1],
 * and no distribution on [0, 1] has a larger standard deviation than 0.5
 * (half the mass at each end), so a calibrated spread is capped there. */
#define TRAV_SWEEP_STD_MAX 0.5

/* Uncertainty of a sweep from an ensemble of networks (a deep ensemble:
 * members trained alike from different seeds).  Runs the sweep of params p
 * with each of the n_members networks (2 to TRAV_SWEEP_MAX_MEMBERS) and writes
 * into std_out, in trav_sweep_run's layout, the sample standard deviation of
 * the members' outputs (divisor n_members - 1) times scale[measure] (L, E, A;
 * NULL = 1), capped at TRAV_SWEEP_STD_MAX: the calibration that makes +-2 std
 * cover the truth as often as it should, fitted on validation data and
 * recorded with the weights.  NaN
 * where the patch leaves the terrain.  Deterministic (members in order, any
 * thread count); the progress callback sees the whole run.  first: members[0]'s
 * own trav_sweep_run output with these params when the caller has it (out_len
 * floats; the usual case: the maps are the main network's), so that sweep is
 * not run again; NULL computes it.  Memory: out_len x 20 bytes besides std_out.
 * Errors as trav_sweep_run, and TRAV_E_INVALID for a NULL member or a bad
 * scale. */
TRAV_API trav_status trav_sweep_run_spread(const trav_cnn *const *members, int n_members,
                                           const trav_hmap *hm, const trav_grid *points,
                                           const trav_sweep_params *p, const double scale[3],
                                           const float *first, float *std_out, size_t out_len,
                                           trav_sweep_stats *stats, trav_error *err);

#ifdef __cplusplus
}
#endif
#endif /* TRAV_SWEEP_H */
