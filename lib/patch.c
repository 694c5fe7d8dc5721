/* Heading-aligned local heightmap sampling (see trav/patch.h for geometry). */
#include "trav/patch.h"
#include "hmap_internal.h"
#include "internal.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

void trav_patch_offset(int r, int c, double *s_fwd_m, double *t_left_m)
{
    if (s_fwd_m) *s_fwd_m = (0.5 * (TRAV_PATCH_ROWS - 1) - r) * TRAV_PATCH_SPACING_M;
    if (t_left_m) *t_left_m = (0.5 * (TRAV_PATCH_COLS - 1) - c) * TRAV_PATCH_SPACING_M;
}

/* Per-pose geometry in fractional grid coordinates. */
typedef struct {
    double uc, vc;   /* pose in grid coordinates */
    double fu, fv;   /* forward unit step (1 m) in grid coordinates */
    double lu, lv;   /* left unit step (1 m) in grid coordinates */
} frame;

static int pose_frame(const trav_hmap *hm, const trav_pose *p, frame *f)
{
    if (!isfinite(p->x_m) || !isfinite(p->y_m) || !isfinite(p->heading_rad))
        return 0;
    const trav_grid *g = &hm->g;
    double inv = 1.0 / g->cell_m;
    double ch = cos(p->heading_rad), sh = sin(p->heading_rad);
    /* in the parent's frame (lib/hmap_internal.h): a window gives the whole
     * raster's coordinates */
    f->uc = (p->x_m - hm->parent.x0_m) * inv;
    f->vc = (hm->parent.y0_m - p->y_m) * inv;
    f->fu = ch * inv;
    f->fv = -sh * inv; /* rows run southward */
    f->lu = -sh * inv;
    f->lv = -ch * inv;
    return 1;
}

static int inside_uv(const trav_hmap *hm, double u, double v)
{
    const double tol = 1e-9;
    const double ulo = (double)hm->i0, vlo = (double)hm->j0;
    return u >= ulo - tol && v >= vlo - tol && u <= ulo + (double)(hm->g.nx - 1) + tol &&
           v <= vlo + (double)(hm->g.ny - 1) + tol;
}

static int frame_valid(const trav_hmap *hm, const frame *f)
{
    static const int rs[2] = {0, TRAV_PATCH_ROWS - 1};
    static const int cs[2] = {0, TRAV_PATCH_COLS - 1};
    for (int a = 0; a < 2; a++)
        for (int b = 0; b < 2; b++) {
            double s, t;
            trav_patch_offset(rs[a], cs[b], &s, &t);
            double u = f->uc + s * f->fu + t * f->lu;
            double v = f->vc + s * f->fv + t * f->lv;
            if (!inside_uv(hm, u, v))
                return 0;
        }
    return 1;
}

int trav_patch_valid(const trav_hmap *hm, const trav_pose *pose)
{
    frame f;
    if (!hm || !pose || !pose_frame(hm, pose, &f))
        return 0;
    return frame_valid(hm, &f);
}

static void fill_nan(float *out)
{
    for (int k = 0; k < TRAV_PATCH_SIZE; k++)
        out[k] = NAN;
}

/* Hot loop: all points are known to be inside, so only clamp (for points
 * exactly on the last row/column) and interpolate.  Coordinates are taken
 * relative to the cell holding the pose, so single precision is exact enough
 * (a patch spans at most a few hundred cells) on grids of any size. */
static void sample_frame(const trav_hmap *hm, const frame *f, float *out)
{
    const trav_grid *g = &hm->g;
    const int64_t i0 = hm->i0, j0 = hm->j0;
    const double umin0 = (double)i0, vmin0 = (double)j0;
    const double umax = (double)(i0 + g->nx - 1), vmax = (double)(j0 + g->ny - 1);
    double uc = f->uc < umin0 ? umin0 : (f->uc > umax ? umax : f->uc);
    double vc = f->vc < vmin0 ? vmin0 : (f->vc > vmax ? vmax : f->vc);
    const float zc = (float)trav__hmap_bilinear_uv(hm, uc, vc);

    /* Base cell: the lowest corner of the patch's bounding box, so every
     * relative coordinate is >= 0 and truncation is floor. */
    double umin = f->uc, vmin = f->vc;
    {
        double s, t;
        trav_patch_offset(0, 0, &s, &t);
        const double cs[4][2] = {{s, t}, {s, -t}, {-s, t}, {-s, -t}};
        for (int k = 0; k < 4; k++) {
            double u = f->uc + cs[k][0] * f->fu + cs[k][1] * f->lu;
            double v = f->vc + cs[k][0] * f->fv + cs[k][1] * f->lv;
            umin = u < umin ? u : umin;
            vmin = v < vmin ? v : vmin;
        }
    }
    const int64_t ib = umin > umin0 ? (int64_t)umin : i0, jb = vmin > vmin0 ? (int64_t)vmin : j0;
    const float *zb = trav__hmap_node(hm, ib, jb);
    const ptrdiff_t nx = (ptrdiff_t)g->nx;
    const float uhi = (float)(umax - (double)ib), vhi = (float)(vmax - (double)jb);
    const int32_t ihi = (int32_t)(i0 + g->nx - 2 - ib), jhi = (int32_t)(j0 + g->ny - 2 - jb);
    const float ucr = (float)(f->uc - (double)ib), vcr = (float)(f->vc - (double)jb);
    const double ds = TRAV_PATCH_SPACING_M;
    const float du = (float)(-ds * f->lu), dv = (float)(-ds * f->lv);

    double s0, t0;
    trav_patch_offset(0, 0, &s0, &t0);
    for (int r = 0; r < TRAV_PATCH_ROWS; r++) {
        double s = s0 - r * ds;
        float ur = ucr + (float)(s * f->fu + t0 * f->lu);
        float vr = vcr + (float)(s * f->fv + t0 * f->lv);
        float *row = out + r * TRAV_PATCH_COLS;
        for (int c = 0; c < TRAV_PATCH_COLS; c++) {
            float u = ur + (float)c * du, v = vr + (float)c * dv;
            u = u < 0.0f ? 0.0f : (u > uhi ? uhi : u);
            v = v < 0.0f ? 0.0f : (v > vhi ? vhi : v);
            int32_t i = (int32_t)u, j = (int32_t)v;
            i = i > ihi ? ihi : i;
            j = j > jhi ? jhi : j;
            float fu = u - (float)i, fv = v - (float)j;
            const float *p0 = zb + (ptrdiff_t)j * nx + i;
            const float *p1 = p0 + nx;
            float top = p0[0] + fu * (p0[1] - p0[0]);
            float bot = p1[0] + fu * (p1[1] - p1[0]);
            row[c] = (top + fv * (bot - top)) - zc;
        }
    }
}

trav_status trav_patch_sample(const trav_hmap *hm, const trav_pose *pose, float *out)
{
    frame f;
    if (!hm || !pose || !out)
        return TRAV_E_INVALID;
    if (!pose_frame(hm, pose, &f)) {
        fill_nan(out);
        return TRAV_E_NONFINITE;
    }
    if (!frame_valid(hm, &f)) {
        fill_nan(out);
        return TRAV_E_RANGE;
    }
    sample_frame(hm, &f, out);
    return TRAV_OK;
}

trav_status trav_patch_sample_batch(const trav_hmap *hm, const trav_pose *poses,
                                    size_t n, float *out, uint8_t *valid,
                                    size_t *n_invalid, int n_threads, trav_error *err)
{
    if (!hm || (n > 0 && (!poses || !out)))
        return trav_error_set(err, TRAV_E_INVALID, "NULL heightmap, poses or output");
    if (n_threads < 0 || n_threads > TRAV_MAX_THREADS)
        return trav_error_set(err, TRAV_E_INVALID, "n_threads %d must be in 0..%d", n_threads,
                              TRAV_MAX_THREADS);
    long long bad = 0;
    long long first_bad = -1;
    const long long nn = (long long)n;
    int nt = trav__threads(n_threads);
    (void)nt;
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(nt) reduction(+ : bad)
#endif
    for (long long k = 0; k < nn; k++) {
        frame f;
        float *o = out + (size_t)k * TRAV_PATCH_SIZE;
        int ok = pose_frame(hm, &poses[k], &f) && frame_valid(hm, &f);
        if (ok)
            sample_frame(hm, &f, o);
        else {
            fill_nan(o);
            bad++;
        }
        if (valid)
            valid[k] = (uint8_t)ok;
    }
    if (n_invalid)
        *n_invalid = (size_t)bad;
    if (bad > 0 && !valid) {
        for (long long k = 0; k < nn; k++)
            if (!trav_patch_valid(hm, &poses[k])) {
                first_bad = k;
                break;
            }
        const trav_pose *p = &poses[first_bad];
        return trav_error_set(err, TRAV_E_RANGE,
                              "%lld of %lld poses leave the terrain or are not finite; "
                              "first is pose %lld (x=%g, y=%g, heading=%g rad)",
                              bad, nn, first_bad, p->x_m, p->y_m, p->heading_rad);
    }
    return TRAV_OK;
}
