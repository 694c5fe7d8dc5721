/* Dense sweeps: trav-cnn-2's convolutions run once per rotated grid
 * (lib/cnn_dense.c) instead of once per point; only the fc layers and the
 * heads run per point.  Which points use it: lib/sweep.c (the points of a
 * rotated-grid heading, with a trav-cnn-2 model, unless the caller asks for
 * the per-patch trunk).  The features equal the per-patch path's on the same
 * lattice window up to the patch's height offset, which the zero-sum first
 * kernels cancel (to float rounding: outputs within 1e-5, tested). */
#include "cnn_dense.h"
#include "sweep_internal.h"

size_t trav__sweep_dense_floats(double sp)
{
    int64_t GA, GB;
    if (!trav__sweep_grid_block(sp))
        return 0;
    trav__sweep_grid_dims(sp, &GA, &GB);
    return trav__cnn_dense_floats((int)GA, (int)GB);
}

static void flush(const trav__sweep_job *J, trav__sweep_thread *T, int h, int np)
{
    if (np == 0)
        return;
    trav__cnn_dense_clear_lanes(T->ws, np);
    trav__cnn_block_fc(J->cnn, T->ws, np);
    trav__sweep_heads_store(J, T, h, np);
}

void trav__sweep_dense_task(const trav__sweep_job *J, trav__sweep_thread *T, int h, int64_t i0,
                            int64_t i1, int64_t j0, int64_t j1)
{
    const trav_grid *g = J->g;
    const double hd = trav_sweep_heading(J->p, h);
    trav__lattice L;
    trav__sweep_lattice_bounds(J, h, i0, i1, j0, j1, &L);
    const int GA = (int)L.GA, GB = (int)L.GB;
    if (trav__cnn_dense_floats(GA, GB) > T->dense_cap) {
        T->failed = 1; /* cannot happen: the buffer is sized for the spacing */
        return;
    }
    const size_t S = trav__cnn_dense_stride(GB);
    trav__sweep_lattice_fill(J, &L, T->dense, S);
    /* Heights relative to the block's middle node.  The zero-sum kernels make
     * any constant irrelevant up to their float residual (~1e-7 of their
     * size), which a DEM's altitude would multiply; relative to a nearby node
     * it multiplies the local relief instead, as on the per-patch path (where
     * the pose height is subtracted).  Sterbenz: the differences are exact. */
    const float zref = T->dense[(size_t)(GA / 2) * S + (size_t)(GB / 2)];
    for (int a = 0; a < GA; a++) {
        float *row = T->dense + (size_t)a * S;
        for (int b = 0; b < GB; b++)
            row[b] -= zref;
    }
    trav__cnn_dense_trunk(J->cnn, T->dense, GA, GB);

    /* The block's points inside the swept rectangle (the lattice is the
     * whole block's: a tile cutting a block gives the same floats). */
    const trav_rect *R = J->r;
    const int64_t ja = j0 > R->j0 ? j0 : R->j0, jz = j1 < R->j0 + R->ny ? j1 : R->j0 + R->ny;
    const int64_t ia = i0 > R->i0 ? i0 : R->i0, iz = i1 < R->i0 + R->nx ? i1 : R->i0 + R->nx;
    int np = 0;
    for (int64_t j = ja; j < jz; j++)
        for (int64_t i = ia; i < iz; i++) {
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
            T->n_dense++;
            T->n_snapped += (size_t)trav__sweep_lattice_index(&L, i, j, &mr, &nr);
            trav__cnn_dense_gather(T->dense, GA, GB, (int)(mr - L.mlo), (int)(nr - L.nlo), T->ws,
                                   np);
            T->poses[np] = pose;
            T->idx[np] = k;
            if (++np == TRAV_CNN_BLOCK) {
                flush(J, T, h, np);
                np = 0;
            }
        }
    flush(J, T, h, np);
}
