/* Heightmaps: storage, validation, bilinear lookup and gradient. */
#include "trav/hmap.h"
#include "hmap_internal.h"
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

trav_status trav_grid_check(const trav_grid *g, trav_error *err)
{
    if (!g)
        return trav_error_set(err, TRAV_E_INVALID, "grid descriptor is NULL");
    if (g->nx < 2 || g->ny < 2)
        return trav_error_set(err, TRAV_E_INVALID,
                              "grid is %lld x %lld nodes; at least 2 x 2 are needed",
                              (long long)g->nx, (long long)g->ny);
    if (g->nx > TRAV_GRID_MAX_DIM || g->ny > TRAV_GRID_MAX_DIM)
        return trav_error_set(err, TRAV_E_INVALID,
                              "grid is %lld x %lld nodes; at most %lld per side",
                              (long long)g->nx, (long long)g->ny,
                              (long long)TRAV_GRID_MAX_DIM);
    if (g->nx * g->ny > TRAV_GRID_MAX_CELLS)
        return trav_error_set(err, TRAV_E_INVALID,
                              "grid has %lld nodes; at most %lld are supported",
                              (long long)(g->nx * g->ny), (long long)TRAV_GRID_MAX_CELLS);
    if (!isfinite(g->cell_m) || g->cell_m < TRAV_GRID_MIN_CELL_M ||
        g->cell_m > TRAV_GRID_MAX_CELL_M)
        return trav_error_set(err, TRAV_E_INVALID,
                              "cell size %g m is outside [%g, %g] m", g->cell_m,
                              TRAV_GRID_MIN_CELL_M, TRAV_GRID_MAX_CELL_M);
    if (!isfinite(g->x0_m) || !isfinite(g->y0_m))
        return trav_error_set(err, TRAV_E_INVALID, "grid origin is not finite");
    return TRAV_OK;
}

trav_status trav_hmap_create(const trav_grid *g, const float *heights,
                             trav_hmap **out, trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "output pointer is NULL");
    *out = NULL;
    trav_status st = trav_grid_check(g, err);
    if (st != TRAV_OK)
        return st;
    size_t n = (size_t)g->nx * (size_t)g->ny;
    if (heights) {
        for (size_t k = 0; k < n; k++) {
            if (!isfinite(heights[k]))
                return trav_error_set(err, TRAV_E_NONFINITE,
                                      "height at row %lld, col %lld is %s",
                                      (long long)(k / (size_t)g->nx),
                                      (long long)(k % (size_t)g->nx),
                                      isnan(heights[k]) ? "NaN" : "infinite");
        }
    }
    trav_hmap *hm = trav__calloc(1, sizeof *hm);
    if (!hm)
        return trav_error_set(err, TRAV_E_NOMEM, "out of memory for heightmap");
    hm->z = heights ? trav__malloc(n * sizeof(float)) : trav__calloc(n, sizeof(float));
    if (!hm->z) {
        free(hm);
        return trav_error_set(err, TRAV_E_NOMEM,
                              "out of memory for %lld x %lld heightmap",
                              (long long)g->nx, (long long)g->ny);
    }
    if (heights)
        memcpy(hm->z, heights, n * sizeof(float));
    hm->g = *g;
    hm->parent = *g;
    *out = hm;
    return TRAV_OK;
}

trav_status trav_grid_subgrid(const trav_grid *g, const trav_rect *r, trav_grid *out,
                              trav_error *err)
{
    if (!g || !r || !out)
        return trav_error_set(err, TRAV_E_INVALID, "NULL grid, rectangle or output");
    if (r->nx < 1 || r->ny < 1 || r->i0 < 0 || r->j0 < 0 || r->i0 > g->nx - r->nx ||
        r->j0 > g->ny - r->ny)
        return trav_error_set(err, TRAV_E_RANGE,
                              "rectangle of %lld x %lld nodes at column %lld, row %lld is not "
                              "inside the %lld x %lld grid",
                              (long long)r->nx, (long long)r->ny, (long long)r->i0,
                              (long long)r->j0, (long long)g->nx, (long long)g->ny);
    out->nx = r->nx;
    out->ny = r->ny;
    out->cell_m = g->cell_m;
    out->x0_m = g->x0_m + (double)r->i0 * g->cell_m;
    out->y0_m = g->y0_m - (double)r->j0 * g->cell_m;
    return TRAV_OK;
}

trav_status trav_hmap_create_window(const trav_grid *parent, const trav_rect *win,
                                    const float *heights, trav_hmap **out, trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "output pointer is NULL");
    *out = NULL;
    trav_status st = trav_grid_check(parent, err);
    if (st != TRAV_OK)
        return st;
    trav_grid g;
    if ((st = trav_grid_subgrid(parent, win, &g, err)) != TRAV_OK)
        return st;
    if (g.nx < 2 || g.ny < 2)
        return trav_error_set(err, TRAV_E_INVALID,
                              "window is %lld x %lld nodes; at least 2 x 2 are needed",
                              (long long)g.nx, (long long)g.ny);
    trav_hmap *hm;
    if ((st = trav_hmap_create(&g, heights, &hm, err)) != TRAV_OK)
        return st;
    hm->parent = *parent;
    hm->i0 = win->i0;
    hm->j0 = win->j0;
    *out = hm;
    return TRAV_OK;
}

trav_status trav_hmap_clone_window(const trav_hmap *src, const trav_rect *win,
                                   trav_hmap **out, trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "output pointer is NULL");
    *out = NULL;
    if (!src || !win)
        return trav_error_set(err, TRAV_E_INVALID, "NULL heightmap or window");
    /* win is in src's own nodes; the copy is a window of src's parent */
    trav_rect pw = {src->i0 + win->i0, src->j0 + win->j0, win->nx, win->ny};
    trav_grid g;
    trav_status st = trav_grid_subgrid(&src->g, win, &g, err);
    if (st != TRAV_OK)
        return st;
    trav_hmap *hm;
    if ((st = trav_hmap_create_window(&src->parent, &pw, NULL, &hm, err)) != TRAV_OK)
        return st;
    for (int64_t j = 0; j < win->ny; j++)
        memcpy(hm->z + j * win->nx, src->z + (win->j0 + j) * src->g.nx + win->i0,
               (size_t)win->nx * sizeof(float));
    *out = hm;
    return TRAV_OK;
}

void trav_hmap_get_window(const trav_hmap *hm, trav_grid *parent, trav_rect *win)
{
    if (parent)
        *parent = hm->parent;
    if (win)
        *win = (trav_rect){hm->i0, hm->j0, hm->g.nx, hm->g.ny};
}

trav_status trav_hmap_clone(const trav_hmap *src, trav_hmap **out, trav_error *err)
{
    if (!src)
        return trav_error_set(err, TRAV_E_INVALID, "source heightmap is NULL");
    trav_rect all = {0, 0, src->g.nx, src->g.ny};
    return trav_hmap_clone_window(src, &all, out, err);
}

void trav_hmap_destroy(trav_hmap *hm)
{
    if (!hm)
        return;
    free(hm->z);
    free(hm);
}

const trav_grid *trav_hmap_grid(const trav_hmap *hm) { return &hm->g; }
const float *trav_hmap_data(const trav_hmap *hm) { return hm->z; }
float *trav_hmap_data_mut(trav_hmap *hm) { return hm->z; }

void trav_hmap_extent(const trav_hmap *hm, double *xmin, double *xmax, double *ymin,
                      double *ymax)
{
    const trav_grid *g = &hm->g;
    if (xmin) *xmin = g->x0_m;
    if (xmax) *xmax = g->x0_m + (double)(g->nx - 1) * g->cell_m;
    if (ymin) *ymin = g->y0_m - (double)(g->ny - 1) * g->cell_m;
    if (ymax) *ymax = g->y0_m;
}

int trav_hmap_contains(const trav_hmap *hm, double x, double y)
{
    double u, v;
    return trav__hmap_uv(hm, x, y, &u, &v);
}

trav_status trav_hmap_height(const trav_hmap *hm, double x, double y, double *z)
{
    double u, v;
    if (!hm || !z)
        return TRAV_E_INVALID;
    if (!trav__hmap_uv(hm, x, y, &u, &v))
        return TRAV_E_RANGE;
    *z = trav__hmap_bilinear_uv(hm, u, v);
    return TRAV_OK;
}

trav_status trav_hmap_gradient(const trav_hmap *hm, double x, double y, double *dzdx,
                               double *dzdy)
{
    double u, v;
    if (!hm || !dzdx || !dzdy)
        return TRAV_E_INVALID;
    if (!trav__hmap_uv(hm, x, y, &u, &v))
        return TRAV_E_RANGE;
    const trav_grid *g = &hm->g;
    double fu, fv;
    const float *r0 = trav__hmap_cell(hm, u, v, &fu, &fv);
    const float *r1 = r0 + g->nx;
    double h00 = r0[0], h10 = r0[1], h01 = r1[0], h11 = r1[1];
    double dzdu = (1.0 - fv) * (h10 - h00) + fv * (h11 - h01);
    double dzdv = (1.0 - fu) * (h01 - h00) + fu * (h11 - h10);
    *dzdx = dzdu / g->cell_m;
    *dzdy = -dzdv / g->cell_m; /* rows run southward */
    return TRAV_OK;
}

void trav_hmap_minmax(const trav_hmap *hm, float *zmin, float *zmax)
{
    size_t n = (size_t)hm->g.nx * (size_t)hm->g.ny;
    float lo = hm->z[0], hi = hm->z[0];
    for (size_t k = 1; k < n; k++) {
        float h = hm->z[k];
        lo = h < lo ? h : lo;
        hi = h > hi ? h : hi;
    }
    if (zmin) *zmin = lo;
    if (zmax) *zmax = hi;
}

uint32_t trav_hmap_crc32(const trav_hmap *hm)
{
    /* The library targets little-endian hosts (checked in hmap_internal.h),
     * so the in-memory floats are the little-endian bytes. */
    return trav_crc32(0, hm->z, (size_t)hm->g.nx * (size_t)hm->g.ny * sizeof(float));
}

trav_status trav_grid_sample_grid(const trav_grid *g, double spacing_m, trav_grid *out,
                                  trav_error *err)
{
    if (!g || !out)
        return trav_error_set(err, TRAV_E_INVALID, "NULL grid or output grid");
    double xmin = g->x0_m, xmax = g->x0_m + (double)(g->nx - 1) * g->cell_m;
    double ymin = g->y0_m - (double)(g->ny - 1) * g->cell_m, ymax = g->y0_m;
    double w = xmax - xmin, h = ymax - ymin;
    if (!isfinite(spacing_m) || spacing_m <= 0.0)
        return trav_error_set(err, TRAV_E_INVALID, "spacing %g m must be positive", spacing_m);
    /* A relative tolerance keeps 50 m / 0.5 m at 100 points despite rounding. */
    double fx = w / spacing_m, fy = h / spacing_m;
    fx = floor(fx + 1e-9 * (fx > 1 ? fx : 1));
    fy = floor(fy + 1e-9 * (fy > 1 ? fy : 1));
    if (fx < 1 || fy < 1)
        return trav_error_set(err, TRAV_E_INVALID,
                              "spacing %g m is larger than the terrain (%g x %g m)",
                              spacing_m, w, h);
    /* in doubles first: a tiny spacing gives counts no int64 holds */
    if (!(fx <= (double)TRAV_GRID_MAX_DIM && fy <= (double)TRAV_GRID_MAX_DIM &&
          fx * fy <= (double)TRAV_GRID_MAX_CELLS))
        return trav_error_set(err, TRAV_E_INVALID,
                              "spacing %g m gives %.3g x %.3g points, too many", spacing_m, fx,
                              fy);
    out->nx = (int64_t)fx;
    out->ny = (int64_t)fy;
    out->cell_m = spacing_m;
    out->x0_m = xmin + 0.5 * spacing_m;
    out->y0_m = ymax - 0.5 * spacing_m;
    return TRAV_OK;
}

trav_status trav_hmap_sample_grid(const trav_hmap *hm, double spacing_m, trav_grid *out,
                                  trav_error *err)
{
    if (!hm)
        return trav_error_set(err, TRAV_E_INVALID, "NULL heightmap or output grid");
    return trav_grid_sample_grid(&hm->g, spacing_m, out, err);
}

trav_status trav_grid_region(const trav_grid *g, double xmin, double xmax, double ymin,
                             double ymax, double spacing, trav_grid *out, trav_error *err)
{
    if (!g || !out)
        return trav_error_set(err, TRAV_E_INVALID, "NULL terrain or output grid");
    if (!isfinite(xmin) || !isfinite(xmax) || !isfinite(ymin) || !isfinite(ymax) ||
        !isfinite(spacing))
        return trav_error_set(err, TRAV_E_NONFINITE, "region or spacing is not finite");
    if (!(spacing > 0))
        return trav_error_set(err, TRAV_E_INVALID, "spacing %g m must be > 0", spacing);
    double nxf = floor((xmax - xmin) / spacing), nyf = floor((ymax - ymin) / spacing);
    if (!(nxf >= 1) || !(nyf >= 1))
        return trav_error_set(err, TRAV_E_INVALID,
                              "region [%g, %g] x [%g, %g] holds no point at spacing %g m", xmin,
                              xmax, ymin, ymax, spacing);
    if (nxf * nyf > 1e10)
        return trav_error_set(err, TRAV_E_INVALID, "region holds %.3g points: too many",
                              nxf * nyf);
    double exmin = g->x0_m, exmax = g->x0_m + (double)(g->nx - 1) * g->cell_m;
    double eymin = g->y0_m - (double)(g->ny - 1) * g->cell_m, eymax = g->y0_m;
    const double tol = 1e-9 * (exmax - exmin + eymax - eymin + 1.0);
    if (xmin < exmin - tol || xmax > exmax + tol || ymin < eymin - tol || ymax > eymax + tol)
        return trav_error_set(err, TRAV_E_RANGE,
                              "region [%g, %g] x [%g, %g] is not inside the terrain "
                              "[%g, %g] x [%g, %g]",
                              xmin, xmax, ymin, ymax, exmin, exmax, eymin, eymax);
    out->nx = (int64_t)nxf;
    out->ny = (int64_t)nyf;
    out->cell_m = spacing;
    out->x0_m = xmin + 0.5 * spacing;
    out->y0_m = ymax - 0.5 * spacing;
    return TRAV_OK;
}

void trav_grid_tap_bounds(double b[4], double spacing)
{
    const double eps = 1e-9;
    b[0] = ceil(b[0] / spacing - eps) * spacing;
    b[1] = floor(b[1] / spacing + eps) * spacing;
    b[2] = ceil(b[2] / spacing - eps) * spacing;
    b[3] = floor(b[3] / spacing + eps) * spacing;
}

trav_status trav_grid_sample_grid_tap(const trav_grid *g, double spacing, trav_grid *out,
                                      trav_error *err)
{
    if (!g || !out)
        return trav_error_set(err, TRAV_E_INVALID, "NULL terrain or output grid");
    if (!isfinite(spacing) || !(spacing > 0))
        return trav_error_set(err, TRAV_E_INVALID, "spacing %g m must be positive", spacing);
    /* the node extent, its edges moved inward to multiples of the spacing */
    const double x0 = g->x0_m, x1 = g->x0_m + (double)(g->nx - 1) * g->cell_m;
    const double y0 = g->y0_m - (double)(g->ny - 1) * g->cell_m, y1 = g->y0_m;
    double r[4] = {x0, x1, y0, y1};
    trav_grid_tap_bounds(r, spacing);
    const double r0 = r[0], r1 = r[1], r2 = r[2], r3 = r[3];
    if (spacing > x1 - x0 || spacing > y1 - y0)
        return trav_error_set(err, TRAV_E_INVALID,
                              "spacing %g m is larger than the terrain (%g x %g m)", spacing,
                              x1 - x0, y1 - y0);
    if (!(floor((r1 - r0) / spacing) >= 1) || !(floor((r3 - r2) / spacing) >= 1))
        return trav_error_set(err, TRAV_E_INVALID,
                              "the terrain [%.3f, %.3f] x [%.3f, %.3f] holds no whole pixel of "
                              "%g m with edges at multiples of the spacing",
                              x0, x1, y0, y1, spacing);
    return trav_grid_region(g, r0, r1, r2, r3, spacing, out, err);
}

trav_status trav_hmap_sample_grid_tap(const trav_hmap *hm, double spacing_m, trav_grid *out,
                                      trav_error *err)
{
    if (!hm)
        return trav_error_set(err, TRAV_E_INVALID, "NULL heightmap or output grid");
    return trav_grid_sample_grid_tap(&hm->g, spacing_m, out, err);
}

trav_status trav_hmap_region(const trav_hmap *hm, double xmin, double xmax, double ymin,
                             double ymax, double spacing, trav_grid *out, trav_error *err)
{
    if (!hm)
        return trav_error_set(err, TRAV_E_INVALID, "NULL terrain or output grid");
    return trav_grid_region(trav_hmap_grid(hm), xmin, xmax, ymin, ymax, spacing, out, err);
}
