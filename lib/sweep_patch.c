/* Per-patch sampling for sweeps (TRAV_SWEEP_SAMPLING_PATCH, and every
 * heading the rotated grid does not serve): each point's patch is sampled on
 * its own (trav_patch_sample_batch, the reference path), a block of up to
 * TRAV_CNN_BLOCK patches goes through the trunk, and the output store
 * (lib/sweep_store.c) runs the heads and writes the maps. */
#include "sweep_internal.h"
#include "cnn_internal.h"

static void flush(const trav__sweep_job *J, trav__sweep_thread *T, int h, int np)
{
    if (np == 0)
        return;
    if (trav_patch_sample_batch(J->hm, T->poses, (size_t)np, T->patches, NULL, NULL, 1, NULL) !=
        TRAV_OK) {
        T->failed = 1; /* cannot happen: every pose was checked valid */
        return;
    }
    trav__cnn_block_trunk(J->cnn, T->ws, T->patches, np);
    trav__sweep_store_block(J, T, h, np);
}

void trav__sweep_patch_task(const trav__sweep_job *J, trav__sweep_thread *T, int h, size_t p0,
                            size_t p1)
{
    const trav_grid *g = J->g;
    const double hd = trav_sweep_heading(J->p, h);
    int np = 0;
    for (size_t k = p0; k < p1; k++) {
        /* point k of the rectangle, at the whole grid's (i, j) */
        size_t i = (size_t)J->r->i0 + k % (size_t)J->r->nx;
        size_t j = (size_t)J->r->j0 + k / (size_t)J->r->nx;
        trav_pose pose = {g->x0_m + (double)i * g->cell_m, g->y0_m - (double)j * g->cell_m, hd};
        if (trav_patch_valid(J->hm, &pose)) {
            T->poses[np] = pose;
            T->idx[np] = k;
            if (++np == TRAV_CNN_BLOCK) {
                flush(J, T, h, np);
                np = 0;
            }
        } else {
            T->n_invalid++;
            trav__sweep_store_nan(J, h, k);
        }
    }
    flush(J, T, h, np);
}
