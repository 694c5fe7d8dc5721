/* Dense sweeps: trav-cnn-2's convolutions run once per rotated grid
 * (lib/cnn_dense.c) instead of once per point; only the fc layers and the
 * heads run per point.  Which points use it: the plan (lib/sweep_plan.c:
 * the points of a rotated-grid heading, with a trav-cnn-2 model, unless the
 * caller asks for the per-patch trunk).  The features equal the per-patch path's on the same
 * lattice window up to the patch's height offset, which the zero-sum first
 * kernels cancel (to float rounding: outputs within 1e-5, tested). */
#include "cnn_dense.h"
#include "internal.h"
#include "sweep_internal.h"

#include <stdlib.h>

struct trav__dense_spans *trav__sweep_dense_spans_new(void)
{
    return trav__malloc(sizeof(struct trav__dense_spans));
}

/* What the block's windows need: every point of the block in the swept
 * rectangle (those whose patch leaves the terrain too: a little more than
 * needed, never less). */
static const trav__dense_spans *block_spans(const trav__sweep_job *J, trav__sweep_thread *T,
                                            const trav__lattice *L, int64_t i0, int64_t i1,
                                            int64_t j0, int64_t j1)
{
    trav__dense_spans *s = T->spans;
    if (L->GA > TRAV__DENSE_MAX_ROWS)
        return NULL; /* cannot happen at 16 m blocks; the whole lattice then */
    trav__cnn_dense_spans_init(s, (int)L->GA);
    trav__sweep_clip_block(J->r, &i0, &i1, &j0, &j1);
    for (int64_t j = j0; j < j1; j++)
        for (int64_t i = i0; i < i1; i++) {
            int64_t mr, nr;
            trav__sweep_lattice_index(L, i, j, &mr, &nr);
            trav__cnn_dense_spans_add(s, (int)(mr - L->mlo), (int)(nr - L->nlo));
        }
    trav__cnn_dense_spans_derive(s);
    return s;
}

static void flush(const trav__sweep_job *J, trav__sweep_thread *T, int h, int np)
{
    trav__cnn_dense_clear_lanes(T->ws, np);
    trav__cnn_block_fc(J->cnn, T->ws, np);
    trav__sweep_store_block(J, T, h, np);
}

/* The features of lattice pose (m, n), gathered from the dense maps. */
static void put_features(const trav__sweep_job *J, trav__sweep_thread *T,
                         const trav__lattice *L, int slot, int64_t mr, int64_t nr, void *ud)
{
    (void)J;
    (void)ud;
    T->n_dense++;
    trav__cnn_dense_gather(T->dense, (int)L->GA, (int)L->GB, (int)(mr - L->mlo),
                           (int)(nr - L->nlo), T->ws, slot);
}

void trav__sweep_dense_task(const trav__sweep_job *J, trav__sweep_thread *T, int h, int64_t i0,
                            int64_t i1, int64_t j0, int64_t j1)
{
    trav__lattice L;
    trav__sweep_lattice_bounds(J, h, i0, i1, j0, j1, &L);
    const int GA = (int)L.GA, GB = (int)L.GB;
    if (trav__cnn_dense_floats(GA, GB) > T->dense_cap) {
        T->failed = 1; /* cannot happen: the plan sizes the buffer (lib/sweep_plan.c) */
        return;
    }
    const size_t S = trav__cnn_dense_stride(GB);
    /* Heights relative to the block's middle node.  The zero-sum kernels make
     * any constant irrelevant up to their float residual (~1e-7 of their
     * size), which a DEM's altitude would multiply; relative to a nearby node
     * it multiplies the local relief instead, as on the per-patch path (where
     * the pose height is subtracted).  Sterbenz: the differences are exact. */
    const float zref = trav__sweep_lattice_node(J, &L, GA / 2, GB / 2);
    /* Only what the block's windows need: at a diagonal heading the block is
     * a diamond of its lattice, about 60 % of the bounding box. */
    const trav__dense_spans *sp = block_spans(J, T, &L, i0, i1, j0, j1);
    trav__sweep_lattice_fill(J, &L, T->dense, S, sp ? sp->g : NULL, zref, 1);
    trav__cnn_dense_trunk(J->cnn, T->dense, GA, GB, sp);
    trav__sweep_lattice_walk(J, T, h, &L, i0, i1, j0, j1, put_features, flush, NULL);
}
