/* Rotated-grid sampling for sweeps (see trav/sweep.h, TRAV_SWEEP_SAMPLING_*).
 *
 * For one heading and a block of points, the terrain is resampled once onto
 * the lattice of patch sample points shared by the block: node (a, b) lies at
 *
 *     A + (31.5 - a) ds f + (15.5 - b) ds l
 *
 * with A the block's first point, f / l the forward / left unit vectors and
 * ds = TRAV_PATCH_SPACING_M, so that node (a, b) is sample (row a, col b) of
 * A's own patch.  A point P = A - m ds f - n ds l with integer m, n has the
 * patch window rows m..m+63, columns n..n+31: the same world points as
 * trav_patch_sample's (trav/patch.h), i.e. the same heights up to rounding.
 * The sampler puts samples at the cell centres (31.5 - r) ds, so the lattice
 * is the per-patch one only when the point offsets are whole multiples of ds
 * along and across the heading; otherwise (SNAP) m and n are rounded and the
 * point is evaluated at the lattice pose A - m ds f - n ds l.
 *
 * Rounding and tiles: grid coordinates are the parent raster's (a window of
 * a DEM finds the whole DEM's doubles, lib/hmap_internal.h) and, as in
 * lib/patch.c, taken relative to an integer base cell of the anchor; blocks
 * are laid from the point grid's first point whatever rectangle of it is
 * swept, so a tile gives the untiled sweep's floats; heights are
 * interpolated with lib/patch.c's own formulas (samples in single
 * precision, the pose height in double), so that where both paths
 * find the same coordinates -- dyadic cells and points, e.g. a 0.25 m DEM
 * and 0.625 m spacing -- the patches are the same bit for bit.  Elsewhere
 * they differ by rounding: a sample height's last bit, which at 1300 m
 * altitude is 1.2e-4 m (the per-patch path's own rounding there). */
#include "sweep_internal.h"
#include "cnn_internal.h"
#include "hmap_internal.h"
#include "internal.h"

#include <math.h>
#include <string.h>

#define DS TRAV_PATCH_SPACING_M
#define SNAP_TOL 1e-6 /* lattice index within this of an integer: on the lattice */

/* Clamp relative grid coordinates to the terrain and find the cell (ib, jb
 * and the cell in the parent's column / row numbers, lib/hmap_internal.h). */
static inline const float *cell_of(const trav_hmap *hm, int64_t ib, int64_t jb, double *ur,
                                   double *vr)
{
    const trav_grid *g = &hm->g;
    const int64_t ilast = hm->i0 + g->nx - 1, jlast = hm->j0 + g->ny - 1;
    double ulo = (double)(hm->i0 - ib), uhi = (double)(ilast - ib);
    double vlo = (double)(hm->j0 - jb), vhi = (double)(jlast - jb);
    double u = *ur < ulo ? ulo : (*ur > uhi ? uhi : *ur);
    double v = *vr < vlo ? vlo : (*vr > vhi ? vhi : *vr);
    double fi = floor(u), fj = floor(v);
    int64_t i = ib + (int64_t)fi, j = jb + (int64_t)fj;
    if (i > ilast - 1) {
        i = ilast - 1;
        fi = (double)(i - ib);
    }
    if (j > jlast - 1) {
        j = jlast - 1;
        fj = (double)(j - jb);
    }
    *ur = u - fi;
    *vr = v - fj;
    return trav__hmap_node(hm, i, j);
}

/* The pose height, in double as lib/patch.c takes it (trav__hmap_bilinear_uv). */
static double height_d(const trav_hmap *hm, int64_t ib, int64_t jb, double ur, double vr)
{
    const float *r0 = cell_of(hm, ib, jb, &ur, &vr);
    const float *r1 = r0 + hm->g.nx;
    double top = (double)r0[0] + ur * ((double)r0[1] - (double)r0[0]);
    double bot = (double)r1[0] + ur * ((double)r1[1] - (double)r1[0]);
    return top + vr * (bot - top);
}

/* A sample height, in single precision with lib/patch.c's formula: where the
 * two paths' coordinates agree exactly (dyadic cells and points), so do the
 * heights, bit for bit. */
static float height_f(const trav_hmap *hm, int64_t ib, int64_t jb, double ur, double vr)
{
    const float *p0 = cell_of(hm, ib, jb, &ur, &vr);
    const float *p1 = p0 + hm->g.nx;
    const float fu = (float)ur, fv = (float)vr;
    float top = p0[0] + fu * (p0[1] - p0[0]);
    float bot = p1[0] + fu * (p1[1] - p1[0]);
    return top + fv * (bot - top);
}

void trav__sweep_lattice_bounds(const trav__sweep_job *J, int h, int64_t i0, int64_t i1,
                                int64_t j0, int64_t j1, trav__lattice *L)
{
    const trav_grid *g = J->g;
    const trav_hmap *hm = J->hm;
    const double sp = g->cell_m;
    const double hd = trav_sweep_heading(J->p, h);
    L->sp = sp;
    L->i0 = i0;
    L->j0 = j0;
    L->ch = cos(hd);
    L->sh = sin(hd);
    const double inv = 1.0 / hm->g.cell_m;
    /* Steps in grid coordinates of 1 m forward and 1 m left (as lib/patch.c). */
    L->fu = L->ch * inv, L->fv = -L->sh * inv, L->lu = -L->sh * inv, L->lv = -L->ch * inv;

    /* The anchor and its base cell. */
    const double ax = g->x0_m + (double)i0 * g->cell_m, ay = g->y0_m - (double)j0 * g->cell_m;
    const double ua = (ax - hm->parent.x0_m) * inv, va = (hm->parent.y0_m - ay) * inv;
    L->ib = (int64_t)floor(ua), L->jb = (int64_t)floor(va);
    L->uar = ua - (double)L->ib, L->var = va - (double)L->jb;

    /* Lattice indices of the block's corner points bound everyone's. */
    int64_t mlo = INT64_MAX, mhi = INT64_MIN, nlo = INT64_MAX, nhi = INT64_MIN;
    for (int cj = 0; cj < 2; cj++)
        for (int ci = 0; ci < 2; ci++) {
            double dx = (double)((ci ? i1 - 1 : i0) - i0) * sp;
            double dy = -(double)((cj ? j1 - 1 : j0) - j0) * sp;
            double m = -(dx * L->ch + dy * L->sh) / DS, n = -(-dx * L->sh + dy * L->ch) / DS;
            int64_t mf = (int64_t)floor(m), mc = (int64_t)ceil(m);
            int64_t nf = (int64_t)floor(n), nc = (int64_t)ceil(n);
            mlo = mf < mlo ? mf : mlo;
            mhi = mc > mhi ? mc : mhi;
            nlo = nf < nlo ? nf : nlo;
            nhi = nc > nhi ? nc : nhi;
        }
    L->mlo = mlo, L->nlo = nlo;
    L->GA = mhi - mlo + TRAV_PATCH_ROWS, L->GB = nhi - nlo + TRAV_PATCH_COLS;
}

/* Whether nodes b0 <= b < b1 of a lattice row lie in the terrain's interior,
 * where cell_of's clamps change nothing: u in [ulo, uhi) and v in [vlo, vhi)
 * at both ends (the coordinates are linear in b; the margin absorbs their
 * rounding). */
static int row_inside(const trav_hmap *hm, const trav__lattice *L, double us, double vs,
                      int64_t b0, int64_t b1)
{
    const double m = 1e-6;
    const double ulo = (double)(hm->i0 - L->ib) + m;
    const double uhi = (double)(hm->i0 + hm->g.nx - 1 - L->ib) - m;
    const double vlo = (double)(hm->j0 - L->jb) + m;
    const double vhi = (double)(hm->j0 + hm->g.ny - 1 - L->jb) - m;
    for (int e = 0; e < 2; e++) {
        const double t = (15.5 - (double)((e ? b1 - 1 : b0) + L->nlo)) * DS;
        const double u = us + t * L->lu, v = vs + t * L->lv;
        if (!(u >= ulo && u < uhi && v >= vlo && v < vhi))
            return 0;
    }
    return 1;
}

float trav__sweep_lattice_node(const trav__sweep_job *J, const trav__lattice *L, int64_t a,
                               int64_t b)
{
    const double s = (31.5 - (double)(a + L->mlo)) * DS, t = (15.5 - (double)(b + L->nlo)) * DS;
    const double us = L->uar + s * L->fu, vs = L->var + s * L->fv;
    return height_f(J->hm, L->ib, L->jb, us + t * L->lu, vs + t * L->lv);
}

void trav__sweep_lattice_fill(const trav__sweep_job *J, const trav__lattice *L, float *grid,
                              size_t stride, const trav__span *cols, float zsub, int simd)
{
    const trav_hmap *hm = J->hm;
    /* Node (ib, jb) of the parent, where it is in the window's array. */
    const float *base = hm->z + (L->jb - hm->j0) * hm->g.nx + (L->ib - hm->i0);
    for (int64_t a = 0; a < L->GA; a++) {
        const int64_t b0 = cols ? cols[a].lo : 0, b1 = cols ? cols[a].hi : L->GB;
        if (b1 <= b0)
            continue;
        const double s = (31.5 - (double)(a + L->mlo)) * DS;
        const double us = L->uar + s * L->fu, vs = L->var + s * L->fv;
        float *row = grid + a * (int64_t)stride;
        if (row_inside(hm, L, us, vs, b0, b1)) {
            trav__sweep_fill_row(base, hm->g.nx, us, vs, L->lu, L->lv, L->nlo, b0, b1, zsub, row,
                                 simd);
            continue;
        }
        for (int64_t b = b0; b < b1; b++) {
            const double t = (15.5 - (double)(b + L->nlo)) * DS;
            row[b] = height_f(hm, L->ib, L->jb, us + t * L->lu, vs + t * L->lv) - zsub;
        }
    }
}

int trav__sweep_lattice_index(const trav__lattice *L, int64_t i, int64_t j, int64_t *mr,
                              int64_t *nr)
{
    double dx = (double)(i - L->i0) * L->sp, dy = -(double)(j - L->j0) * L->sp;
    double m = -(dx * L->ch + dy * L->sh) / DS, n = -(-dx * L->sh + dy * L->ch) / DS;
    double mf = nearbyint(m), nf = nearbyint(n);
    *mr = (int64_t)mf;
    *nr = (int64_t)nf;
    return fabs(m - mf) > SNAP_TOL || fabs(n - nf) > SNAP_TOL;
}

void trav__sweep_lattice_walk(const trav__sweep_job *J, trav__sweep_thread *T, int h,
                              const trav__lattice *L, int64_t i0, int64_t i1, int64_t j0,
                              int64_t j1, trav__lattice_put put, trav__lattice_flush flush,
                              void *ud)
{
    const trav_grid *g = J->g;
    const double hd = trav_sweep_heading(J->p, h);
    const trav_rect *R = J->r;
    trav__sweep_clip_block(R, &i0, &i1, &j0, &j1);
    int np = 0;
    for (int64_t j = j0; j < j1; j++)
        for (int64_t i = i0; i < i1; i++) {
            size_t k = (size_t)(j - R->j0) * (size_t)R->nx + (size_t)(i - R->i0);
            trav_pose pose = {g->x0_m + (double)i * g->cell_m, g->y0_m - (double)j * g->cell_m,
                              hd};
            if (!trav_patch_valid(J->hm, &pose)) {
                T->n_invalid++;
                trav__sweep_store_nan(J, h, k);
                continue;
            }
            int64_t mr, nr;
            T->n_grid++;
            T->n_snapped += (size_t)trav__sweep_lattice_index(L, i, j, &mr, &nr);
            put(J, T, L, np, mr, nr, ud);
            T->poses[np] = pose;
            T->idx[np] = k;
            if (++np == TRAV_CNN_BLOCK) {
                flush(J, T, h, np);
                np = 0;
            }
        }
    if (np)
        flush(J, T, h, np);
}

/* The patch of lattice pose (m, n): its window of the grid minus the pose's
 * height, into slot `slot` of T->patches. */
static void put_patch(const trav__sweep_job *J, trav__sweep_thread *T, const trav__lattice *L,
                      int slot, int64_t mr, int64_t nr, void *ud)
{
    const float *grid = ud;
    const int64_t GB = L->GB;
    const double md = (double)mr, nd = (double)nr;
    const float zcf =
        (float)height_d(J->hm, L->ib, L->jb, L->uar - md * DS * L->fu - nd * DS * L->lu,
                        L->var - md * DS * L->fv - nd * DS * L->lv);
    const float *src = grid + (mr - L->mlo) * GB + (nr - L->nlo);
    float *dst = T->patches + (size_t)slot * TRAV_PATCH_SIZE;
    for (int r = 0; r < TRAV_PATCH_ROWS; r++)
        for (int c = 0; c < TRAV_PATCH_COLS; c++)
            dst[r * TRAV_PATCH_COLS + c] = src[r * GB + c] - zcf;
}

/* A block of patches through the trunk, then to the output store. */
static void eval(const trav__sweep_job *J, trav__sweep_thread *T, int h, int np)
{
    trav__cnn_block_trunk(J->cnn, T->ws, T->patches, np);
    trav__sweep_store_block(J, T, h, np);
}

void trav__sweep_grid_task(const trav__sweep_job *J, trav__sweep_thread *T, int h, int64_t i0,
                           int64_t i1, int64_t j0, int64_t j1)
{
    trav__lattice L;
    trav__sweep_lattice_bounds(J, h, i0, i1, j0, j1, &L);
    if ((size_t)(L.GA * L.GB) > T->grid_cap) {
        T->failed = 1; /* cannot happen: the plan sizes the buffer (lib/sweep_plan.c) */
        return;
    }
    trav__sweep_lattice_fill(J, &L, T->grid, (size_t)L.GB, NULL, 0.0f, 1);
    trav__sweep_lattice_walk(J, T, h, &L, i0, i1, j0, j1, put_patch, eval, T->grid);
}
