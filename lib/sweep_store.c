/* The sweep's output store: the maps [speed][heading][measure][point] of the
 * points swept (trav/sweep.h), J->out with planes of J->npts floats.  The
 * sampling strategies (lib/sweep_patch.c, sweep_grid.c, sweep_dense.c) fill
 * a block of trunk outputs and hand it here; the store runs the heads once
 * per speed on it and writes every speed's L, E, A (clamped unless the
 * caller asked for raw outputs), or NaN for a point whose patch leaves the
 * terrain.  Nothing here calls back into the strategies or lib/sweep.c. */
#include "sweep_internal.h"
#include "cnn_internal.h"

#include <math.h>

static inline float clamp01(float v) { return v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v); }

void trav__sweep_store_block(const trav__sweep_job *J, trav__sweep_thread *T, int h, int np)
{
    const size_t plane = J->npts;
    for (size_t s = 0; s < J->p->n_speeds; s++) {
        for (int i = 0; i < np; i++)
            T->sn[i] = J->speed_n[s];
        trav__cnn_block_heads(J->cnn, T->ws, T->sn, np, T->res, 3);
        float *base = J->out + ((s * (size_t)J->p->n_headings + (size_t)h) * 3) * plane;
        for (int i = 0; i < np; i++)
            for (int m = 0; m < 3; m++) {
                float v = T->res[i * 3 + m];
                base[(size_t)m * plane + T->idx[i]] = J->p->clamp ? clamp01(v) : v;
            }
    }
}

void trav__sweep_store_nan(const trav__sweep_job *J, int h, size_t k)
{
    const size_t plane = J->npts;
    for (size_t s = 0; s < J->p->n_speeds; s++) {
        float *base = J->out + ((s * (size_t)J->p->n_headings + (size_t)h) * 3) * plane;
        for (int m = 0; m < 3; m++)
            base[(size_t)m * plane + k] = NAN;
    }
}
