/* trav sweep --nodata mask (tools/sweep_cli.h).
 * The DEM's holes were filled with a finite height (raster_dem_read); here
 * every pose whose patch depends on a hole node becomes NaN in all bands of
 * its heading.  "Depends" is decided by the library itself: the patch of an
 * indicator heightmap (1 at holes, 0 elsewhere) sampled with the same
 * function and the same arithmetic as the network's input is non-zero
 * exactly where a hole node has a non-zero bilinear weight; the pose's own
 * cell (the height the patch is taken relative to) is checked directly.  So
 * the masks of a tiled sweep are the untiled sweep's, like the maps.  A block
 * count of the holes skips the points that no hole is near. */
#include "sweep_cli.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define MASK_BLOCK 16
#define MASK_CHUNK 512 /* poses sampled at once; >= TRAV_SWEEP_MAX_HEADINGS */

typedef struct {
    const trav_hmap *ind;
    const trav_sweep_params *sp;
    size_t plane;
    float *out;
    trav_pose poses[MASK_CHUNK];
    size_t where[MASK_CHUNK]; /* point index */
    int head[MASK_CHUNK];
    uint8_t valid[MASK_CHUNK];
    float *buf;
    int nq;
    size_t masked;
} mask_ctx;

static void mask_pose(mask_ctx *m, size_t q, int h)
{
    const size_t nh = (size_t)m->sp->n_headings;
    for (size_t s = 0; s < m->sp->n_speeds; s++) {
        float *o = m->out + ((s * nh + (size_t)h) * 3) * m->plane + q;
        m->masked += s == 0 && !isnan(o[0]);
        o[0] = o[m->plane] = o[2 * m->plane] = NAN;
    }
}

static int mask_flush(mask_ctx *m, trav_error *err)
{
    if (m->nq == 0)
        return TRAV_OK;
    int st = trav_patch_sample_batch(m->ind, m->poses, (size_t)m->nq, m->buf, m->valid, NULL,
                                     m->sp->n_threads, err);
    if (st != TRAV_OK)
        return st;
    for (int q = 0; q < m->nq; q++) {
        if (!m->valid[q])
            continue; /* the patch leaves the terrain: nodata already */
        const float *pt = m->buf + (size_t)q * TRAV_PATCH_SIZE;
        int touch = 0;
        for (int k = 0; k < TRAV_PATCH_SIZE && !touch; k++)
            touch = pt[k] != 0.0f;
        if (touch)
            mask_pose(m, m->where[q], m->head[q]);
    }
    m->nq = 0;
    return TRAV_OK;
}

int mask_holes(const trav_hmap *hm, const uint8_t *holes, const trav_grid *pts,
               const trav_rect *tile, const trav_sweep_params *sp, float *out, size_t *n_masked,
               trav_error *err)
{
    const trav_grid *g = trav_hmap_grid(hm);
    /* hm may be a window: the indicator is the same window, and grid
     * coordinates are the parent raster's (as the library computes them) */
    trav_grid parent;
    trav_rect win;
    trav_hmap_get_window(hm, &parent, &win);
    const trav_rect all = {0, 0, pts->nx, pts->ny};
    const trav_rect *rect = tile ? tile : &all;
    const int64_t nx = g->nx, ny = g->ny;
    const int64_t bnx = (nx + MASK_BLOCK - 1) / MASK_BLOCK, bny = (ny + MASK_BLOCK - 1) / MASK_BLOCK;
    trav_hmap *ind = NULL;
    uint32_t *bc = calloc((size_t)bnx * (size_t)bny, sizeof *bc);
    mask_ctx *m = calloc(1, sizeof *m);
    float *buf = malloc((size_t)MASK_CHUNK * TRAV_PATCH_SIZE * sizeof *buf);
    int st = TRAV_OK;
    if (!bc || !m || !buf) {
        st = trav_error_set(err, TRAV_E_NOMEM, "out of memory for the hole mask");
        goto done;
    }
    if ((st = trav_hmap_create_window(&parent, &win, NULL, &ind, err)) != TRAV_OK)
        goto done;
    float *iz = trav_hmap_data_mut(ind);
    for (int64_t j = 0; j < ny; j++)
        for (int64_t i = 0; i < nx; i++) {
            size_t k = (size_t)(j * nx + i);
            iz[k] = holes[k] ? 1.0f : 0.0f;
            if (holes[k])
                bc[(size_t)((j / MASK_BLOCK) * bnx + i / MASK_BLOCK)]++;
        }
    m->ind = ind;
    m->sp = sp;
    m->plane = (size_t)rect->nx * (size_t)rect->ny;
    m->out = out;
    m->buf = buf;
    const int nh = sp->n_headings;
    const double inv = 1.0 / g->cell_m;
    /* the nodes a patch can read lie within its half diagonal plus a cell,
     * in rows and in columns, of the pose */
    const int64_t R = (int64_t)ceil(TRAV_PATCH_HALF_DIAG_M * inv) + 2;
    for (int64_t pj = rect->j0; pj < rect->j0 + rect->ny; pj++)
        for (int64_t pi = rect->i0; pi < rect->i0 + rect->nx; pi++) {
            const double x = pts->x0_m + (double)pi * pts->cell_m;
            const double y = pts->y0_m - (double)pj * pts->cell_m;
            /* in the window's nodes, from the parent's coordinates */
            const double u = (x - parent.x0_m) * inv - (double)win.i0;
            const double v = (parent.y0_m - y) * inv - (double)win.j0;
            int64_t i0 = (int64_t)floor(u) - R, i1 = (int64_t)floor(u) + R;
            int64_t j0 = (int64_t)floor(v) - R, j1 = (int64_t)floor(v) + R;
            i0 = i0 < 0 ? 0 : i0;
            j0 = j0 < 0 ? 0 : j0;
            i1 = i1 > nx - 1 ? nx - 1 : i1;
            j1 = j1 > ny - 1 ? ny - 1 : j1;
            int near = 0;
            for (int64_t bj = j0 / MASK_BLOCK; !near && bj <= j1 / MASK_BLOCK; bj++)
                for (int64_t bi = i0 / MASK_BLOCK; !near && bi <= i1 / MASK_BLOCK; bi++)
                    near = bc[(size_t)(bj * bnx + bi)] != 0;
            if (!near)
                continue;
            const size_t q = (size_t)(pj - rect->j0) * (size_t)rect->nx + (size_t)(pi - rect->i0);
            /* the pose's own cell: the height the patch is relative to */
            double uc = u < 0 ? 0 : (u > (double)(nx - 1) ? (double)(nx - 1) : u);
            double vc = v < 0 ? 0 : (v > (double)(ny - 1) ? (double)(ny - 1) : v);
            int64_t ci = (int64_t)floor(uc), cj = (int64_t)floor(vc);
            int centre = 0;
            for (int64_t dj = 0; dj < 2; dj++)
                for (int64_t di = 0; di < 2; di++) {
                    int64_t a = ci + di > nx - 1 ? nx - 1 : ci + di;
                    int64_t b = cj + dj > ny - 1 ? ny - 1 : cj + dj;
                    centre |= holes[(size_t)(b * nx + a)];
                }
            if (centre) {
                for (int h = 0; h < nh; h++)
                    mask_pose(m, q, h);
                continue;
            }
            if (m->nq + nh > MASK_CHUNK && (st = mask_flush(m, err)) != TRAV_OK)
                goto done;
            for (int h = 0; h < nh; h++) {
                m->poses[m->nq] = (trav_pose){x, y, trav_sweep_heading(sp, h)};
                m->where[m->nq] = q;
                m->head[m->nq] = h;
                m->nq++;
            }
        }
    if ((st = mask_flush(m, err)) != TRAV_OK)
        goto done;
    if (n_masked)
        *n_masked += m->masked;
done:
    trav_hmap_destroy(ind);
    free(bc);
    free(m);
    free(buf);
    return st;
}
