/* The sweep's parameters and its plan (trav/sweep.h): what a sweep of a
 * rectangle of points does, decided once before any work.  The plan names
 * the rotated-grid blocks (points per side for the spacing, the whole
 * grid's blocks that meet the rectangle), the strategy of every heading
 * (per patch, rotated grid, or shared convolutions: lib/sweep_patch.c,
 * sweep_grid.c, sweep_dense.c), the tasks in their heading-major order, the
 * threads, the normalised speeds and the per-thread buffer sizes.  The
 * choice depends only on the model, the grid, the spacing and the headings,
 * never on the threads or tile_points, so the outputs do not either.  This
 * file calls nothing of the sweep's other files. */
#include "sweep_internal.h"
#include "cnn_dense.h"
#include "cnn_internal.h"
#include "internal.h"

#include <math.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define DS TRAV_PATCH_SPACING_M
#define DEFAULT_SPEED_MPS 1.3
#define DEFAULT_TILE 1024

trav_sweep_params trav_sweep_params_default(void)
{
    trav_sweep_params p;
    memset(&p, 0, sizeof p);
    p.n_headings = 8;
    p.n_speeds = 1;
    p.clamp = 1;
    p.sampling = TRAV_SWEEP_SAMPLING_AUTO;
    return p;
}

double trav_sweep_heading(const trav_sweep_params *p, int k)
{
    if (p->headings_rad)
        return p->headings_rad[k];
    return 2.0 * M_PI * (double)k / (double)p->n_headings;
}

double trav_sweep_speed(const trav_sweep_params *p, size_t s)
{
    return p->speeds_mps ? p->speeds_mps[s] : DEFAULT_SPEED_MPS;
}

int trav__sweep_params_ok(const trav_sweep_params *p)
{
    return p && p->n_headings >= 1 && p->n_headings <= TRAV_SWEEP_MAX_HEADINGS &&
           p->n_speeds >= 1 && p->n_speeds <= TRAV_SWEEP_MAX_SPEEDS &&
           p->sampling >= TRAV_SWEEP_SAMPLING_AUTO && p->sampling <= TRAV_SWEEP_SAMPLING_SNAP &&
           p->trunk >= TRAV_SWEEP_TRUNK_AUTO && p->trunk <= TRAV_SWEEP_TRUNK_PATCH;
}

size_t trav_sweep_out_size(const trav_grid *g, const trav_sweep_params *p)
{
    if (!g || !trav__sweep_params_ok(p) || g->nx < 1 || g->ny < 1)
        return 0;
    double n = (double)g->nx * (double)g->ny * 3.0 * p->n_headings * (double)p->n_speeds;
    if (n > (double)(SIZE_MAX / sizeof(float)) / 2)
        return 0;
    return (size_t)g->nx * (size_t)g->ny * 3u * (size_t)p->n_headings * p->n_speeds;
}

/* ---- rotated-grid blocks (lib/sweep_grid.c lays their lattices) ---- */

/* Points per side of a rotated-grid block for this point spacing (a power
 * of two), 0 when rotated-grid sampling is not used at this spacing. */
static int grid_block(double sp)
{
    if (!(sp > 0) || sp > TRAV_SWEEP_GRID_MAX_SPACING_M + 1e-12)
        return 0;
    /* Blocks of about 16 m at most (bounded buffers: 3 MB per thread for the
     * shared trunk), a power of two.  Larger blocks share more of the
     * lattice: a block's lattice is its points' span plus one patch window,
     * so 32 x 32 points at 0.5 m resample and convolve 27 nodes per point
     * where 16 x 16 needed 43. */
    int tb = TRAV_SWEEP_GRID_BLOCK;
    while (tb > 1 && (double)tb * sp > TRAV_SWEEP_GRID_BLOCK_MAX_M + 1e-9)
        tb /= 2;
    return tb;
}

static int near_int(double x) { return fabs(x - nearbyint(x)) < 1e-9 * (1.0 + fabs(x)); }

/* 1 when heading hd puts every point of a grid of spacing sp on one rotated
 * grid (exact sampling): the spacing is a whole number of patch cells along
 * and across the heading. */
static int on_lattice(double sp, double hd)
{
    double c = cos(hd), s = sin(hd);
    return near_int(sp * c / DS) && near_int(sp * s / DS);
}

/* Lattice extent of a block of tb x tb points along one axis: its points
 * span (tb - 1) sp (|cos| + |sin|) <= (tb - 1) sp sqrt(2) metres, plus
 * rounding, plus the window. */
static int64_t extent(int tb, double sp, int win)
{
    return (int64_t)ceil((double)(tb - 1) * sp * 1.4142135623730951 / DS) + 3 + win;
}

size_t trav__sweep_grid_floats(double sp)
{
    const int tb = grid_block(sp);
    if (!tb)
        return 0;
    return (size_t)extent(tb, sp, TRAV_PATCH_ROWS) * (size_t)extent(tb, sp, TRAV_PATCH_COLS);
}

/* ---- the plan ---- */

void trav__sweep_plan_make(const trav_cnn *cnn, const trav_grid *g, const trav_rect *r,
                           const trav_sweep_params *p, trav__sweep_plan *P)
{
    memset(P, 0, sizeof *P);
    P->gnx = g->nx;
    P->gny = g->ny;
    P->npts = (size_t)r->nx * (size_t)r->ny;
    P->tile = p->tile_points ? p->tile_points : DEFAULT_TILE;
    const size_t ntiles = (P->npts + P->tile - 1) / P->tile;
    /* Tasks, heading-major: per-patch headings have ntiles tiles of
     * consecutive points, rotated-grid headings nbx * nby blocks of tb x tb
     * points; blocks are the whole grid's that meet the rectangle. */
    const int tb = p->sampling == TRAV_SWEEP_SAMPLING_PATCH ? 0 : grid_block(g->cell_m);
    P->tb = tb;
    P->bi0 = tb ? r->i0 / tb : 0, P->bj0 = tb ? r->j0 / tb : 0;
    P->nbx = tb ? (r->i0 + r->nx - 1) / tb - P->bi0 + 1 : 0;
    P->nby = tb ? (r->j0 + r->ny - 1) / tb - P->bj0 + 1 : 0;
    /* trav-cnn-2 on a rotated grid: one convolution pass per block (dense). */
    P->dense = cnn->arch == TRAV__ARCH_DENSE && p->trunk != TRAV_SWEEP_TRUNK_PATCH;
    P->task0[0] = 0;
    for (int h = 0; h < p->n_headings; h++) {
        P->use_grid[h] = tb && (p->sampling == TRAV_SWEEP_SAMPLING_SNAP ||
                                on_lattice(g->cell_m, trav_sweep_heading(p, h)));
        P->any_grid |= P->use_grid[h];
        P->task0[h + 1] = P->task0[h] + (P->use_grid[h] ? P->nbx * P->nby : (long long)ntiles);
    }
    P->n_headings = p->n_headings;
    P->ntasks = P->task0[p->n_headings];
    P->n_threads = trav__threads(p->n_threads);
    if ((long long)P->n_threads > P->ntasks)
        P->n_threads = (int)P->ntasks;
    for (size_t s = 0; s < p->n_speeds; s++)
        P->speed_n[s] = (float)trav_cnn_speed_norm(cnn, trav_sweep_speed(p, s));
    /* Per-thread buffers: the largest lattice of a block at this spacing. */
    if (P->any_grid) {
        const int64_t GA = extent(tb, g->cell_m, TRAV_PATCH_ROWS);
        const int64_t GB = extent(tb, g->cell_m, TRAV_PATCH_COLS);
        if (P->dense)
            P->dense_floats = trav__cnn_dense_floats((int)GA, (int)GB);
        else
            P->grid_floats = (size_t)GA * (size_t)GB;
    }
}

void trav__sweep_plan_task(const trav__sweep_plan *P, long long task, trav__sweep_task *t)
{
    /* Heading-major: consecutive tasks share a heading. */
    int h = 0;
    while (task >= P->task0[h + 1])
        h++;
    const long long tl = task - P->task0[h];
    memset(t, 0, sizeof *t);
    t->h = h;
    if (P->use_grid[h]) {
        t->strategy = P->dense ? TRAV__SWEEP_DENSE : TRAV__SWEEP_GRID;
        const int64_t tb = P->tb;
        int64_t bi = (int64_t)(P->bi0 + tl % P->nbx), bj = (int64_t)(P->bj0 + tl / P->nbx);
        t->i0 = bi * tb, t->j0 = bj * tb;
        t->i1 = t->i0 + tb < P->gnx ? t->i0 + tb : P->gnx;
        t->j1 = t->j0 + tb < P->gny ? t->j0 + tb : P->gny;
    } else {
        t->strategy = TRAV__SWEEP_PATCH;
        t->p0 = (size_t)tl * P->tile;
        t->p1 = t->p0 + P->tile < P->npts ? t->p0 + P->tile : P->npts;
    }
}
