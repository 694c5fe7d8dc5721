/* Internals of the sweep module: lib/sweep.c (the driver: check, plan,
 * allocate, run), lib/sweep_plan.c (the parameters and the plan, computed
 * once), the sampling strategies lib/sweep_patch.c (per patch),
 * lib/sweep_grid.c (rotated grids; the lattice, with lib/sweep_fill.c) and
 * lib/sweep_dense.c (shared convolutions), which fill blocks for the output
 * store lib/sweep_store.c.  Calls go one way: driver -> plan, driver ->
 * strategies -> store (the strategies read the headings through
 * trav_sweep_heading, lib/sweep_plan.c). */
#ifndef TRAV_SWEEP_INTERNAL_H
#define TRAV_SWEEP_INTERNAL_H

#include "cnn_internal.h" /* trav__span */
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
    float *dense;              /* dense-trunk buffer, dense_cap floats (or NULL) */
    size_t dense_cap;
    struct trav__dense_spans *spans; /* what a block's windows need (lib/cnn_dense.h) */
    size_t n_dense;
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

/* A span set for the dense sweep (free() it). */
struct trav__dense_spans *trav__sweep_dense_spans_new(void);

/* The output store (lib/sweep_store.c): maps [speed][heading][measure]
 * [point] in J->out, planes of J->npts floats. */

/* The heads for every speed on the np trunk outputs in T->ws (points
 * T->idx), written for heading h. */
void trav__sweep_store_block(const trav__sweep_job *J, trav__sweep_thread *T, int h, int np);

/* Store NaN for point k of heading h (its patch leaves the terrain). */
void trav__sweep_store_nan(const trav__sweep_job *J, int h, size_t k);

/* Per-patch sampling (lib/sweep_patch.c): points p0 <= k < p1 of J->r
 * (row-major) for heading h, each patch sampled on its own. */
void trav__sweep_patch_task(const trav__sweep_job *J, trav__sweep_thread *T, int h, size_t p0,
                            size_t p1);

/* The parameters and the plan (lib/sweep_plan.c). */

/* 1 when p's counts and modes are in range (the headings and speeds
 * themselves are checked by the sweep). */
int trav__sweep_params_ok(const trav_sweep_params *p);

/* Floats of the rotated-grid buffer a block needs at this spacing (0 when
 * no rotated grid is used at it). */
size_t trav__sweep_grid_floats(double spacing_m);

/* How each task samples. */
enum { TRAV__SWEEP_PATCH, TRAV__SWEEP_GRID, TRAV__SWEEP_DENSE };

/* What a sweep of a rectangle does, computed once (trav__sweep_plan_make):
 * tasks heading-major, task0[h] <= task < task0[h + 1] for heading h; a
 * per-patch heading has one task per `tile` consecutive points, a
 * rotated-grid heading one per block of tb x tb points of the whole grid
 * (nbx x nby blocks from block (bi0, bj0)). */
typedef struct trav__sweep_plan {
    int64_t gnx, gny;          /* the whole point grid */
    size_t npts;               /* points swept, r->nx * r->ny */
    size_t tile;               /* points per per-patch task */
    int tb;                    /* points per side of a block, 0: no rotated grid */
    long long bi0, bj0, nbx, nby;
    int dense;                 /* rotated grids share the convolutions (trav-cnn-2) */
    int any_grid;              /* some heading uses a rotated grid */
    int n_headings;
    unsigned char use_grid[TRAV_SWEEP_MAX_HEADINGS];
    long long task0[TRAV_SWEEP_MAX_HEADINGS + 1];
    long long ntasks;
    int n_threads;             /* threads that get a task */
    float speed_n[TRAV_SWEEP_MAX_SPEEDS]; /* normalised speeds */
    size_t grid_floats;        /* per-thread rotated-grid buffer, or 0 */
    size_t dense_floats;       /* per-thread dense-trunk buffer, or 0 */
} trav__sweep_plan;

/* One task: heading h, its strategy, and the block [i0, i1) x [j0, j1) (of
 * the whole point grid; GRID, DENSE) or points p0 <= k < p1 of the
 * rectangle (PATCH). */
typedef struct trav__sweep_task {
    int h, strategy;
    int64_t i0, i1, j0, j1;
    size_t p0, p1;
} trav__sweep_task;

/* The plan of sweeping rectangle r of grid g with p (checked) and cnn. */
void trav__sweep_plan_make(const trav_cnn *cnn, const trav_grid *g, const trav_rect *r,
                           const trav_sweep_params *p, trav__sweep_plan *P);
/* Task number `task` (0 <= task < P->ntasks). */
void trav__sweep_plan_task(const trav__sweep_plan *P, long long task, trav__sweep_task *t);

/* Rotated-grid sampling (lib/sweep_grid.c). */

/* The rotated-grid lattice of one heading and block of points. */
typedef struct trav__lattice {
    int64_t mlo, nlo;          /* lattice index of node (0, 0) */
    int64_t GA, GB;            /* nodes along / across the heading */
    int64_t i0, j0;            /* the block's first point (the anchor) */
    int64_t ib, jb;            /* the anchor's base terrain cell */
    double uar, var;           /* the anchor's grid coordinates relative to it */
    double ch, sh;             /* cos, sin of the heading */
    double fu, fv, lu, lv;     /* grid steps of 1 m forward and 1 m left */
    double sp;                 /* point spacing */
} trav__lattice;

/* The lattice of heading h covering the windows of points [i0, i1) x [j0, j1). */
void trav__sweep_lattice_bounds(const trav__sweep_job *J, int h, int64_t i0, int64_t i1,
                                int64_t j0, int64_t j1, trav__lattice *L);
/* Resample the terrain onto it: grid[a * stride + b] = height - zsub, a <
 * GA, b < GB (or, with cols, b in [cols[a].lo, cols[a].hi) only).  Rows
 * inside the terrain go through trav__sweep_fill_row (SIMD where the CPU has
 * it and simd is 1), the others through the clamped scalar path: the same
 * bits either way (tests compare simd 1 and 0). */
void trav__sweep_lattice_fill(const trav__sweep_job *J, const trav__lattice *L, float *grid,
                              size_t stride, const trav__span *cols, float zsub, int simd);
/* The height of node (a, b) alone, as the fill computes it. */
float trav__sweep_lattice_node(const trav__sweep_job *J, const trav__lattice *L, int64_t a,
                               int64_t b);
/* One lattice row inside the terrain (lib/sweep_fill.c): base is node (ib,
 * jb) in the terrain's array of row length nx; (us, vs) the row's grid
 * coordinates at t = 0, (lu, lv) per metre across; nodes b0 <= b < b1, each
 * minus zsub. */
void trav__sweep_fill_row(const float *base, int64_t nx, double us, double vs, double lu,
                          double lv, int64_t nlo, int64_t b0, int64_t b1, float zsub, float *row,
                          int simd);
/* Lattice index (m, n) of point (i, j), rounded; 1 when it had to be rounded
 * (the point is not on the lattice: SNAP), else 0.  Its window is nodes
 * (m - mlo .. + 63, n - nlo .. + 31). */
int trav__sweep_lattice_index(const trav__lattice *L, int64_t i, int64_t j, int64_t *m,
                              int64_t *n);

/* Clip block [i0, i1) x [j0, j1) (of the whole point grid) to the swept
 * rectangle R (the lattice stays the whole block's, so a rectangle cutting a
 * block changes no result). */
static inline void trav__sweep_clip_block(const trav_rect *R, int64_t *i0, int64_t *i1,
                                          int64_t *j0, int64_t *j1)
{
    *i0 = *i0 > R->i0 ? *i0 : R->i0;
    *i1 = *i1 < R->i0 + R->nx ? *i1 : R->i0 + R->nx;
    *j0 = *j0 > R->j0 ? *j0 : R->j0;
    *j1 = *j1 < R->j0 + R->ny ? *j1 : R->j0 + R->ny;
}

/* Walk the points of block [i0, i1) x [j0, j1) (of the whole point grid)
 * that lie in J->r, for heading h: NaN for a point whose patch leaves the
 * terrain, else put(slot, m, n) with its lattice index (counted in n_grid,
 * n_snapped) and its pose and output index in T->poses / T->idx[slot];
 * flush(np) after every TRAV_CNN_BLOCK points and at the end (np > 0). */
typedef void (*trav__lattice_put)(const trav__sweep_job *J, trav__sweep_thread *T,
                                  const trav__lattice *L, int slot, int64_t m, int64_t n,
                                  void *ud);
typedef void (*trav__lattice_flush)(const trav__sweep_job *J, trav__sweep_thread *T, int h,
                                    int np);
void trav__sweep_lattice_walk(const trav__sweep_job *J, trav__sweep_thread *T, int h,
                              const trav__lattice *L, int64_t i0, int64_t i1, int64_t j0,
                              int64_t j1, trav__lattice_put put, trav__lattice_flush flush,
                              void *ud);

/* Evaluate the points of block [i0, i1) x [j0, j1) (of the whole point grid)
 * that lie in J->r, for heading h, through a rotated grid (T->grid holds
 * the plan's grid_floats floats). */
void trav__sweep_grid_task(const trav__sweep_job *J, trav__sweep_thread *T, int h, int64_t i0,
                           int64_t i1, int64_t j0, int64_t j1);

/* The shared trunk (lib/sweep_dense.c): the points of block [i0, i1) x [j0,
 * j1) that lie in J->r, heading h, through a rotated grid and one convolution
 * pass over it
 * (trav-cnn-2 models; T->dense holds the plan's dense_floats floats). */
void trav__sweep_dense_task(const trav__sweep_job *J, trav__sweep_thread *T, int h, int64_t i0,
                            int64_t i1, int64_t j0, int64_t j1);

#endif
