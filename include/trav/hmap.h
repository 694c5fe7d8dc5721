/*
 * trav/hmap.h - heightmaps: a regular grid of float heights.
 *
 * Grid convention (the same as a north-up GeoTIFF and as numpy arrays read
 * from one, so no flipping is ever needed):
 *
 *   - heights are stored row-major, h[j * nx + i], i = column (0..nx-1,
 *     west -> east), j = row (0..ny-1, north -> south);
 *   - node (i, j) lies at x = x0_m + i * cell_m, y = y0_m - j * cell_m,
 *     i.e. (x0_m, y0_m) is the north-west node and rows go southward;
 *   - for a raster whose pixels are areas, the node is the pixel centre:
 *     x0_m = west_edge + cell/2, y0_m = north_edge - cell/2;
 *   - the surface between nodes is bilinear; the terrain covers
 *     [x0, x0 + (nx-1) cell] x [y0 - (ny-1) cell, y0].  A 50 m x 50 m terrain
 *     at 0.05 m therefore has 1001 x 1001 nodes.
 *
 * Heights must be finite: a grid with NaN or infinity is refused at creation
 * (fill nodata first, e.g. with gdal_fillnodata).
 *
 * Windows: a heightmap may hold only a rectangle of a larger raster (the
 * parent), e.g. a tile of a DEM too large for memory read with its halo
 * (trav_hmap_create_window, trav_sweep_tile_window).  It knows its integer
 * offset in the parent and computes every grid coordinate in the parent's
 * frame, (x - X0) / cell with X0 the parent's origin, so a height, a patch
 * (trav/patch.h) or a sweep (trav/sweep.h) taken where the window holds the
 * nodes it needs is the same float, bit for bit, as on the whole raster.  Its
 * descriptor (trav_hmap_grid) is the window's own: x0 = X0 + i0 * cell, y0 =
 * Y0 - j0 * cell.
 *
 * Thread safety: a trav_hmap is immutable after creation except through
 * trav_hmap_data_mut(); any number of threads may read one concurrently.
 *
 * Example:
 *   trav_grid g = { 1001, 1001, 0.05, 0.0, 50.0 };
 *   trav_hmap *hm;
 *   if (trav_hmap_create(&g, heights, &hm, &err) != TRAV_OK) ... err.msg ...
 *   double z; trav_hmap_height(hm, 25.0, 25.0, &z);
 *   trav_hmap_destroy(hm);
 */
#ifndef TRAV_HMAP_H
#define TRAV_HMAP_H

#include "common.h"
#include "error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Grid descriptor. */
typedef struct trav_grid {
    int64_t nx;    /* columns, west -> east, >= 2 */
    int64_t ny;    /* rows, north -> south, >= 2 */
    double cell_m; /* node spacing in both directions, > 0 */
    double x0_m;   /* x of column 0 */
    double y0_m;   /* y of row 0 (the northern edge) */
} trav_grid;

/* Limits checked by trav_grid_check() (and so by every constructor). */
#define TRAV_GRID_MAX_DIM ((int64_t)1 << 22)     /* 4,194,304 nodes per side */
#define TRAV_GRID_MAX_CELLS ((int64_t)1 << 33)   /* 8.6e9 nodes = 32 GiB */
#define TRAV_GRID_MIN_CELL_M 1e-4
#define TRAV_GRID_MAX_CELL_M 1e4

/* A rectangle of a grid's nodes (or points): columns i0 .. i0 + nx - 1, rows
 * j0 .. j0 + ny - 1, numbered as in the grid (0 = west column, north row). */
typedef struct trav_rect {
    int64_t i0, j0; /* first column, first row */
    int64_t nx, ny; /* columns, rows, >= 1 */
} trav_rect;

typedef struct trav_hmap trav_hmap;

/* Validate a descriptor: sizes, cell size and finite origin. */
TRAV_API trav_status trav_grid_check(const trav_grid *g, trav_error *err);

/* Create a heightmap with a copy of `heights` (nx*ny floats, row-major as
 * above) or all zeros when heights is NULL.  Errors: TRAV_E_INVALID for a bad
 * descriptor, TRAV_E_NONFINITE when a height is NaN/inf (the message names the
 * first such cell), TRAV_E_NOMEM. */
TRAV_API trav_status trav_hmap_create(const trav_grid *g, const float *heights,
                                      trav_hmap **out, trav_error *err);

/* Deep copy. */
TRAV_API trav_status trav_hmap_clone(const trav_hmap *src, trav_hmap **out,
                                     trav_error *err);

/* A window of a parent raster (see "Windows" above): the parent's nodes
 * `win` (at least 2 x 2, inside the parent), heights a copy of `heights`
 * (win->nx * win->ny floats, row-major, the window's rows only) or zeros
 * when heights is NULL.  Only the parent's descriptor is needed, not its
 * heights.  Errors as trav_hmap_create, and TRAV_E_RANGE when the window is
 * not inside the parent. */
TRAV_API trav_status trav_hmap_create_window(const trav_grid *parent, const trav_rect *win,
                                             const float *heights, trav_hmap **out,
                                             trav_error *err);

/* A copy of the nodes `win` of src (in src's own column / row numbers) as a
 * window of src's parent (src itself when src is not a window), so the
 * copy samples as src does.  Errors as trav_hmap_create_window. */
TRAV_API trav_status trav_hmap_clone_window(const trav_hmap *src, const trav_rect *win,
                                            trav_hmap **out, trav_error *err);

/* The parent raster's descriptor and the window's nodes in it (for a
 * heightmap that is not a window: its own descriptor and all its nodes).
 * Either output may be NULL. */
TRAV_API void trav_hmap_get_window(const trav_hmap *hm, trav_grid *parent, trav_rect *win);

/* Free. NULL is a no-op. */
TRAV_API void trav_hmap_destroy(trav_hmap *hm);

/* The descriptor (owned by the heightmap, valid until destroy). */
TRAV_API const trav_grid *trav_hmap_grid(const trav_hmap *hm);

/* The heights, nx*ny floats row-major (owned by the heightmap). */
TRAV_API const float *trav_hmap_data(const trav_hmap *hm);

/* Writable heights for generators.  The caller must keep them finite. */
TRAV_API float *trav_hmap_data_mut(trav_hmap *hm);

/* Extent of the bilinear surface, in map coordinates. */
TRAV_API void trav_hmap_extent(const trav_hmap *hm, double *xmin, double *xmax,
                               double *ymin, double *ymax);

/* 1 if (x, y) lies on the surface (boundary included), else 0. */
TRAV_API int trav_hmap_contains(const trav_hmap *hm, double x, double y);

/* Bilinear height at (x, y).  TRAV_E_RANGE outside the extent. */
TRAV_API trav_status trav_hmap_height(const trav_hmap *hm, double x, double y,
                                      double *z);

/* Gradient (dz/dx, dz/dy) of the bilinear surface at (x, y), with y pointing
 * north.  On a cell boundary the cell to the south-east of the point is used
 * (the surface is only C0 there).  TRAV_E_RANGE outside the extent. */
TRAV_API trav_status trav_hmap_gradient(const trav_hmap *hm, double x, double y,
                                        double *dzdx, double *dzdy);

/* The grid of sample points that sweeps and ground-truth maps share, so their
 * rasters align cell for cell: the pixel centres of a raster with square
 * pixels of `spacing_m` laid from the north-west corner of the terrain's
 * extent, as many whole pixels as fit: nx = floor(W / spacing), ny =
 * floor(H / spacing), x0 = xmin + spacing/2, y0 = ymax - spacing/2.
 * TRAV_E_INVALID when spacing is not positive or larger than the terrain. */
TRAV_API trav_status trav_hmap_sample_grid(const trav_hmap *hm, double spacing_m,
                                           trav_grid *out, trav_error *err);

/* The same from a terrain's grid descriptor alone (no heights needed: tiled
 * sweeps lay the points of a raster they never load whole). */
TRAV_API trav_status trav_grid_sample_grid(const trav_grid *terrain, double spacing_m,
                                           trav_grid *out, trav_error *err);

/* Target-aligned pixels (gdalwarp -tap; `trav sweep`'s and `trav sim truth`'s
 * default grid): the whole pixels of spacing_m whose edges lie on multiples of
 * spacing_m in map coordinates, inside the extent of the terrain's node
 * centres, so maps of one spacing stack pixel on pixel with each other and
 * with other rasters of that resolution whatever the DEM's origin.  Where the
 * extent's edges already are multiples of the spacing it is the grid of
 * trav_grid_sample_grid.  TRAV_E_INVALID when no whole pixel fits. */
TRAV_API trav_status trav_grid_sample_grid_tap(const trav_grid *terrain, double spacing_m,
                                               trav_grid *out, trav_error *err);
TRAV_API trav_status trav_hmap_sample_grid_tap(const trav_hmap *hm, double spacing_m,
                                               trav_grid *out, trav_error *err);

/* The alignment those grids and `--region ... ` (tap) use: bounds
 * {xmin, xmax, ymin, ymax} moved inward, in place, to the nearest multiples
 * of spacing_m (> 0; a bound within 1e-9 spacings of a multiple keeps it). */
TRAV_API void trav_grid_tap_bounds(double bounds[4], double spacing_m);

/* Grid of points for the region [xmin, xmax] x [ymin, ymax] (metres) at
 * spacing_m: pixel centres as trav_hmap_sample_grid lays them, nx =
 * floor((xmax - xmin) / spacing), x0 = xmin + spacing / 2, y0 = ymax -
 * spacing / 2.  TRAV_E_RANGE when the region is not inside the terrain,
 * TRAV_E_INVALID when it is empty or spacing is not positive. */
TRAV_API trav_status trav_hmap_region(const trav_hmap *hm, double xmin_m, double xmax_m,
                                      double ymin_m, double ymax_m, double spacing_m,
                                      trav_grid *out, trav_error *err);

/* The same from the terrain's grid descriptor alone (tiled sweeps). */
TRAV_API trav_status trav_grid_region(const trav_grid *terrain, double xmin_m, double xmax_m,
                                      double ymin_m, double ymax_m, double spacing_m,
                                      trav_grid *out, trav_error *err);

/* The descriptor of the nodes (or points) `r` of grid g: x0 = g->x0 + i0 *
 * cell, y0 = g->y0 - j0 * cell, the same cell.  TRAV_E_RANGE when r is empty
 * or not inside g. */
TRAV_API trav_status trav_grid_subgrid(const trav_grid *g, const trav_rect *r,
                                       trav_grid *out, trav_error *err);

/* Minimum and maximum height. */
TRAV_API void trav_hmap_minmax(const trav_hmap *hm, float *zmin, float *zmax);

/* CRC-32 (zlib polynomial) of the heights as little-endian float32, for
 * provenance records (datasets say which terrain produced them). */
TRAV_API uint32_t trav_hmap_crc32(const trav_hmap *hm);

#ifdef __cplusplus
}
#endif
#endif /* TRAV_HMAP_H */
