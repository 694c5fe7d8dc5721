/* Internals of the sweep module shared by lib/sweep.c (tasks, per-patch
 * sampling, the network) and lib/sweep_grid.c (rotated-grid sampling). */
#ifndef TRAV_SWEEP_INTERNAL_H
#define TRAV_SWEEP_INTERNAL_H

#include "trav/patch.h"
#include "trav/sweep.h"

/* Per-thread scratch. */
typedef struct {
    trav_cnn_ws *ws;
    float *patches;            /* TRAV_CNN_BLOCK patches */
    trav_pose poses[TRAV_CNN_BLOCK];
    size_t idx[TRAV_CNN_BLOCK];  /* point index of each pending pose */
    float res[TRAV_CNN_BLOCK * 3];
    float sn[TRAV_CNN_BLOCK];
    float *grid;               /* rotated-grid buffer, grid_cap floats (or NULL) */
    size_t grid_cap;
    size_t n_invalid;
    size_t n_grid, n_snapped;
    int failed;                /* sampling failed unexpectedly */
} trav__sweep_thread;

typedef struct {
    const trav_cnn *cnn;
    const trav_hmap *hm;
    const trav_grid *g;        /* the point grid */
    const trav_rect *r;        /* the points swept: a rectangle of g, output row-major */
    const trav_sweep_params *p;
    float *out;
    size_t npts;               /* r->nx * r->ny */
    float *speed_n;            /* normalised speeds */
} trav__sweep_job;

/* Run the network on the np patches in T->patches (poses T->poses, points
 * T->idx) of heading h and store their outputs. */
void trav__sweep_eval(const trav__sweep_job *J, trav__sweep_thread *T, int h, int np);

/* Store NaN for point k of heading h (its patch leaves the terrain). */
void trav__sweep_store_nan(const trav__sweep_job *J, int h, size_t k);

/* Rotated-grid sampling (lib/sweep_grid.c). */

/* Points per side of a rotated-grid block for this point spacing (a power of
 * two, 1..16), 0 when rotated-grid sampling is not used at this spacing. */
int trav__sweep_grid_block(double spacing_m);

/* 1 when heading_rad puts every point of a grid of this spacing on one
 * rotated grid (exact sampling): the spacing is a whole number of patch
 * cells along and across the heading. */
int trav__sweep_grid_exact(double spacing_m, double heading_rad);

/* Floats of the rotated-grid buffer a block needs at this spacing. */
size_t trav__sweep_grid_floats(double spacing_m);

/* Evaluate the points of block [i0, i1) x [j0, j1) (of the whole point grid)
 * that lie in J->r, for heading h, through a rotated grid (T->grid must hold
 * trav__sweep_grid_floats floats). */
void trav__sweep_grid_task(const trav__sweep_job *J, trav__sweep_thread *T, int h, int64_t i0,
                           int64_t i1, int64_t j0, int64_t j1);

#endif
