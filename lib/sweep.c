/* Traversability maps: the network swept over a grid of points x headings x
 * speeds (see trav/sweep.h).  The driver: a sweep is checked, planned once
 * (lib/sweep_plan.c), given its per-thread buffers, and run, each task
 * handed to its strategy (lib/sweep_patch.c, sweep_grid.c, sweep_dense.c),
 * which fills blocks for the output store (lib/sweep_store.c). */
#include "trav/sweep.h"
#include "cnn_internal.h"
#include "sweep_internal.h"
#include "internal.h"
#include "trav/patch.h"

#include <math.h>
#include <stdlib.h>
#include <time.h>

typedef trav__sweep_thread sweep_thread;
typedef trav__sweep_job sweep_job;
typedef trav__sweep_plan sweep_plan;

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

trav_status trav_sweep_run(const trav_cnn *cnn, const trav_hmap *hm, const trav_grid *g,
                           const trav_sweep_params *p, float *out, size_t out_len,
                           trav_sweep_stats *stats, trav_error *err)
{
    if (!g)
        return trav_error_set(err, TRAV_E_INVALID, "NULL model, terrain, grid or output");
    trav_rect all = {0, 0, g->nx, g->ny};
    return trav_sweep_run_tile(cnn, hm, g, &all, p, out, out_len, stats, err);
}

/* The arguments, in this order: pointers, parameters, headings, speeds
 * (counting those outside the network's trained range), the grid, the
 * rectangle and the output's size, and every point on the terrain. */
static trav_status check(const trav_cnn *cnn, const trav_hmap *hm, const trav_grid *g,
                         const trav_rect *r, const trav_sweep_params *p, const float *out,
                         size_t out_len, size_t *n_outside, trav_error *err)
{
    if (!cnn || !hm || !g || !r || !out)
        return trav_error_set(err, TRAV_E_INVALID,
                              "NULL model, terrain, grid, rectangle or output");
    if (!trav__sweep_params_ok(p))
        return trav_error_set(err, TRAV_E_INVALID,
                              "bad sweep parameters: %d headings (1..%d), %zu speeds (1..%d), "
                              "sampling %d (0..2), trunk %d (0..1)",
                              p->n_headings, TRAV_SWEEP_MAX_HEADINGS, p->n_speeds,
                              TRAV_SWEEP_MAX_SPEEDS, p->sampling, p->trunk);
    for (int h = 0; h < p->n_headings; h++)
        if (!isfinite(trav_sweep_heading(p, h)))
            return trav_error_set(err, TRAV_E_NONFINITE, "heading %d is not finite", h);
    *n_outside = 0;
    for (size_t s = 0; s < p->n_speeds; s++) {
        double v = trav_sweep_speed(p, s);
        if (!isfinite(v) || !(v > 0))
            return trav_error_set(err, TRAV_E_INVALID, "speed %zu = %g m/s must be > 0", s, v);
        if (v < cnn->speed_min || v > cnn->speed_max)
            (*n_outside)++;
    }
    if (g->nx < 1 || g->ny < 1 || !(g->cell_m > 0) || !isfinite(g->x0_m) || !isfinite(g->y0_m))
        return trav_error_set(err, TRAV_E_INVALID, "bad point grid (%lld x %lld, cell %g m)",
                              (long long)g->nx, (long long)g->ny, g->cell_m);
    trav_grid sub; /* the rectangle's points, for the size and the range check */
    trav_status rs = trav_grid_subgrid(g, r, &sub, err);
    if (rs != TRAV_OK)
        return rs;
    size_t need = trav_sweep_out_size(&sub, p);
    if (need == 0)
        return trav_error_set(err, TRAV_E_INVALID, "sweep output too large to address");
    if (out_len < need)
        return trav_error_set(err, TRAV_E_BUFSIZE, "output holds %zu floats, the sweep needs %zu",
                              out_len, need);
    /* Every point on the terrain (the rectangle is convex: test its corners,
     * computed as the points are). */
    const double xs[2] = {g->x0_m + (double)r->i0 * g->cell_m,
                          g->x0_m + (double)(r->i0 + r->nx - 1) * g->cell_m};
    const double ys[2] = {g->y0_m - (double)r->j0 * g->cell_m,
                          g->y0_m - (double)(r->j0 + r->ny - 1) * g->cell_m};
    for (int a = 0; a < 2; a++)
        for (int b = 0; b < 2; b++)
            if (!trav_hmap_contains(hm, xs[a], ys[b])) {
                double exmin, exmax, eymin, eymax;
                trav_hmap_extent(hm, &exmin, &exmax, &eymin, &eymax);
                return trav_error_set(err, TRAV_E_RANGE,
                                      "sweep point (%.3f, %.3f) is outside the terrain "
                                      "[%g, %g] x [%g, %g]",
                                      xs[a], ys[b], exmin, exmax, eymin, eymax);
            }
    return TRAV_OK;
}

/* One scratch per thread of the plan, with the buffers its strategies
 * need; *out is set even on failure (free_threads frees what was made). */
static trav_status alloc_threads(const trav_cnn *cnn, const sweep_plan *P, sweep_thread **out,
                                 trav_error *err)
{
    const int nt = P->n_threads;
    sweep_thread *th = trav__calloc((size_t)nt, sizeof *th);
    *out = th;
    trav_status rc = th ? TRAV_OK : trav_error_set(err, TRAV_E_NOMEM, "out of memory");
    for (int t = 0; rc == TRAV_OK && t < nt; t++) {
        rc = trav_cnn_ws_create(cnn, &th[t].ws, err);
        if (rc == TRAV_OK) {
            th[t].patches = trav__aligned_alloc(64, (size_t)TRAV_CNN_BLOCK * TRAV_PATCH_SIZE * sizeof(float));
            if (!th[t].patches)
                rc = trav_error_set(err, TRAV_E_NOMEM, "out of memory");
        }
        if (rc == TRAV_OK && P->grid_floats) {
            th[t].grid_cap = P->grid_floats;
            th[t].grid = trav__malloc(th[t].grid_cap * sizeof(float));
            if (!th[t].grid)
                rc = trav_error_set(err, TRAV_E_NOMEM, "out of memory for the rotated grid");
        }
        if (rc == TRAV_OK && P->dense_floats) {
            /* Zeroed once: columns past a block's lattice are read, never used. */
            th[t].dense_cap = P->dense_floats;
            th[t].dense = trav__calloc(th[t].dense_cap, sizeof(float));
            th[t].spans = trav__sweep_dense_spans_new();
            if (!th[t].dense || !th[t].spans)
                rc = trav_error_set(err, TRAV_E_NOMEM, "out of memory for the dense trunk");
        }
    }
    return rc;
}

static void free_threads(sweep_thread *th, int nt)
{
    for (int t = 0; th && t < nt; t++) {
        trav_cnn_ws_destroy(th[t].ws);
        free(th[t].patches);
        free(th[t].grid);
        free(th[t].dense);
        free(th[t].spans);
    }
    free(th);
}

/* Every task of the plan, over its threads (dynamic schedule); 1 when the
 * progress callback cancelled, *done the tasks finished. */
static int run_tasks(const sweep_job *J, const sweep_plan *P, sweep_thread *th, long long *done_out)
{
    const trav_sweep_params *p = J->p;
    const long long ntasks = P->ntasks;
    int cancel = 0;
    long long done = 0;
#ifdef _OPENMP
#pragma omp parallel num_threads(P->n_threads)
#endif
    {
        int t = 0;
#ifdef _OPENMP
        t = omp_get_thread_num();
#endif
        sweep_thread *T = &th[t];
#ifdef _OPENMP
#pragma omp for schedule(dynamic, 1)
#endif
        for (long long task = 0; task < ntasks; task++) {
            int c;
#ifdef _OPENMP
#pragma omp atomic read
#endif
            c = cancel;
            if (c)
                continue;
            trav__sweep_task k;
            trav__sweep_plan_task(P, task, &k);
            if (k.strategy == TRAV__SWEEP_DENSE)
                trav__sweep_dense_task(J, T, k.h, k.i0, k.i1, k.j0, k.j1);
            else if (k.strategy == TRAV__SWEEP_GRID)
                trav__sweep_grid_task(J, T, k.h, k.i0, k.i1, k.j0, k.j1);
            else
                trav__sweep_patch_task(J, T, k.h, k.p0, k.p1);
            long long d;
#ifdef _OPENMP
#pragma omp atomic capture
#endif
            d = ++done;
            if (t == 0 && p->progress && p->progress((double)d, (double)ntasks, p->progress_ud)) {
#ifdef _OPENMP
#pragma omp atomic write
#endif
                cancel = 1;
            }
        }
    }
    *done_out = done;
    return cancel;
}

/* The outcome of a run: an error if a thread failed or the caller
 * cancelled, else the final 100 % progress; the counts of every thread. */
static trav_status finish(const sweep_job *J, const sweep_plan *P, const sweep_thread *th,
                          int cancel, long long done, size_t n_outside, double t_start,
                          trav_sweep_stats *stats, trav_error *err)
{
    const trav_sweep_params *p = J->p;
    trav_status rc = TRAV_OK;
    size_t n_invalid = 0, n_grid = 0, n_snapped = 0, n_dense = 0;
    int failed = 0;
    for (int t = 0; t < P->n_threads; t++) {
        n_invalid += th[t].n_invalid;
        n_grid += th[t].n_grid;
        n_snapped += th[t].n_snapped;
        n_dense += th[t].n_dense;
        failed |= th[t].failed;
    }
    if (failed)
        rc = trav_error_set(err, TRAV_E_INTERNAL, "patch sampling failed in the sweep");
    else if (cancel)
        rc = trav_error_set(err, TRAV_E_CANCELLED, "sweep cancelled after %lld of %lld tasks",
                            done, P->ntasks);
    else if (p->progress)
        (void)p->progress((double)P->ntasks, (double)P->ntasks, p->progress_ud); /* 100 % */
    if (stats) {
        stats->n_points = P->npts;
        stats->n_poses = P->npts * (size_t)p->n_headings;
        stats->n_invalid = n_invalid;
        stats->n_speed_outside = n_outside;
        stats->seconds = now_s() - t_start;
        stats->n_grid = n_grid;
        stats->n_snapped = n_snapped;
        stats->n_dense = n_dense;
    }
    return rc;
}

trav_status trav_sweep_run_tile(const trav_cnn *cnn, const trav_hmap *hm, const trav_grid *g,
                                const trav_rect *r, const trav_sweep_params *p, float *out,
                                size_t out_len, trav_sweep_stats *stats, trav_error *err)
{
    const double t_start = now_s();
    trav_sweep_params def = trav_sweep_params_default();
    if (!p)
        p = &def;
    size_t n_outside = 0;
    trav_status rc = check(cnn, hm, g, r, p, out, out_len, &n_outside, err);
    if (rc != TRAV_OK)
        return rc;
    sweep_plan P;
    trav__sweep_plan_make(cnn, g, r, p, &P);
    sweep_job J = {cnn, hm, g, r, p, out, P.npts, P.speed_n};
    sweep_thread *th = NULL;
    rc = alloc_threads(cnn, &P, &th, err);
    if (rc == TRAV_OK) {
        long long done = 0;
        int cancel = run_tasks(&J, &P, th, &done);
        rc = finish(&J, &P, th, cancel, done, n_outside, t_start, stats, err);
    }
    free_threads(th, P.n_threads);
    return rc;
}
