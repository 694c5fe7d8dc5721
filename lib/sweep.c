/* Traversability maps: the network swept over a grid of points x headings x
 * speeds (see trav/sweep.h). */
#include "trav/sweep.h"
#include "cnn_internal.h"
#include "sweep_internal.h"
#include "internal.h"
#include "trav/patch.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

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

static int params_ok(const trav_sweep_params *p)
{
    return p && p->n_headings >= 1 && p->n_headings <= TRAV_SWEEP_MAX_HEADINGS &&
           p->n_speeds >= 1 && p->n_speeds <= TRAV_SWEEP_MAX_SPEEDS &&
           p->sampling >= TRAV_SWEEP_SAMPLING_AUTO && p->sampling <= TRAV_SWEEP_SAMPLING_SNAP &&
           p->trunk >= TRAV_SWEEP_TRUNK_AUTO && p->trunk <= TRAV_SWEEP_TRUNK_PATCH;
}

size_t trav_sweep_out_size(const trav_grid *g, const trav_sweep_params *p)
{
    if (!g || !params_ok(p) || g->nx < 1 || g->ny < 1)
        return 0;
    double n = (double)g->nx * (double)g->ny * 3.0 * p->n_headings * (double)p->n_speeds;
    if (n > (double)(SIZE_MAX / sizeof(float)) / 2)
        return 0;
    return (size_t)g->nx * (size_t)g->ny * 3u * (size_t)p->n_headings * p->n_speeds;
}

typedef trav__sweep_thread sweep_thread;
typedef trav__sweep_job sweep_job;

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

trav_status trav_sweep_run_tile(const trav_cnn *cnn, const trav_hmap *hm, const trav_grid *g,
                                const trav_rect *r, const trav_sweep_params *p, float *out,
                                size_t out_len, trav_sweep_stats *stats, trav_error *err)
{
    double t_start = now_s();
    if (!cnn || !hm || !g || !r || !out)
        return trav_error_set(err, TRAV_E_INVALID,
                              "NULL model, terrain, grid, rectangle or output");
    trav_sweep_params def = trav_sweep_params_default();
    if (!p)
        p = &def;
    if (!params_ok(p))
        return trav_error_set(err, TRAV_E_INVALID,
                              "bad sweep parameters: %d headings (1..%d), %zu speeds (1..%d), "
                              "sampling %d (0..2), trunk %d (0..1)",
                              p->n_headings, TRAV_SWEEP_MAX_HEADINGS, p->n_speeds,
                              TRAV_SWEEP_MAX_SPEEDS, p->sampling, p->trunk);
    for (int h = 0; h < p->n_headings; h++)
        if (!isfinite(trav_sweep_heading(p, h)))
            return trav_error_set(err, TRAV_E_NONFINITE, "heading %d is not finite", h);
    size_t n_outside = 0;
    for (size_t s = 0; s < p->n_speeds; s++) {
        double v = trav_sweep_speed(p, s);
        if (!isfinite(v) || !(v > 0))
            return trav_error_set(err, TRAV_E_INVALID, "speed %zu = %g m/s must be > 0", s, v);
        if (v < cnn->speed_min || v > cnn->speed_max)
            n_outside++;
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

    const size_t npts = (size_t)r->nx * (size_t)r->ny;
    const size_t tile = p->tile_points ? p->tile_points : DEFAULT_TILE;
    const size_t ntiles = (npts + tile - 1) / tile;
    /* Tasks, heading-major: per-patch headings have ntiles tiles of
     * consecutive points, rotated-grid headings nbx * nby blocks of tb x tb
     * points (the choice depends only on the grid, the spacing and the
     * heading, never on the threads or tile_points); blocks are the whole
     * grid's that meet the rectangle. */
    const int tb = p->sampling == TRAV_SWEEP_SAMPLING_PATCH ? 0 : trav__sweep_grid_block(g->cell_m);
    const long long bi0 = tb ? r->i0 / tb : 0, bj0 = tb ? r->j0 / tb : 0;
    const long long nbx = tb ? (r->i0 + r->nx - 1) / tb - bi0 + 1 : 0;
    const long long nby = tb ? (r->j0 + r->ny - 1) / tb - bj0 + 1 : 0;
    unsigned char use_grid[TRAV_SWEEP_MAX_HEADINGS];
    long long task0[TRAV_SWEEP_MAX_HEADINGS + 1];
    int any_grid = 0;
    /* trav-cnn-2 on a rotated grid: one convolution pass per block (dense). */
    const int dense = cnn->arch == TRAV__ARCH_DENSE && p->trunk != TRAV_SWEEP_TRUNK_PATCH;
    task0[0] = 0;
    for (int h = 0; h < p->n_headings; h++) {
        use_grid[h] = tb && (p->sampling == TRAV_SWEEP_SAMPLING_SNAP ||
                             trav__sweep_grid_exact(g->cell_m, trav_sweep_heading(p, h)));
        any_grid |= use_grid[h];
        task0[h + 1] = task0[h] + (use_grid[h] ? nbx * nby : (long long)ntiles);
    }
    const long long ntasks = task0[p->n_headings];
    int nt = trav__threads(p->n_threads);
    if ((long long)nt > ntasks)
        nt = (int)ntasks;

    float speed_n[TRAV_SWEEP_MAX_SPEEDS];
    for (size_t s = 0; s < p->n_speeds; s++)
        speed_n[s] = (float)trav_cnn_speed_norm(cnn, trav_sweep_speed(p, s));
    sweep_job J = {cnn, hm, g, r, p, out, npts, speed_n};

    sweep_thread *th = trav__calloc((size_t)nt, sizeof *th);
    trav_status rc = th ? TRAV_OK : trav_error_set(err, TRAV_E_NOMEM, "out of memory");
    for (int t = 0; rc == TRAV_OK && t < nt; t++) {
        rc = trav_cnn_ws_create(cnn, &th[t].ws, err);
        if (rc == TRAV_OK) {
            th[t].patches = trav__aligned_alloc(64, (size_t)TRAV_CNN_BLOCK * TRAV_PATCH_SIZE * sizeof(float));
            if (!th[t].patches)
                rc = trav_error_set(err, TRAV_E_NOMEM, "out of memory");
        }
        if (rc == TRAV_OK && any_grid && !dense) {
            th[t].grid_cap = trav__sweep_grid_floats(g->cell_m);
            th[t].grid = trav__malloc(th[t].grid_cap * sizeof(float));
            if (!th[t].grid)
                rc = trav_error_set(err, TRAV_E_NOMEM, "out of memory for the rotated grid");
        }
        if (rc == TRAV_OK && any_grid && dense) {
            /* Zeroed once: columns past a block's lattice are read, never used. */
            th[t].dense_cap = trav__sweep_dense_floats(g->cell_m);
            th[t].dense = trav__calloc(th[t].dense_cap, sizeof(float));
            th[t].spans = trav__sweep_dense_spans_new();
            if (!th[t].dense || !th[t].spans)
                rc = trav_error_set(err, TRAV_E_NOMEM, "out of memory for the dense trunk");
        }
    }
    int cancel = 0;
    long long done = 0;
    if (rc == TRAV_OK) {
#ifdef _OPENMP
#pragma omp parallel num_threads(nt)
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
                /* Heading-major: consecutive tasks share a heading. */
                int h = 0;
                while (task >= task0[h + 1])
                    h++;
                long long tl = task - task0[h];
                if (use_grid[h]) {
                    int64_t bi = (int64_t)(bi0 + tl % nbx), bj = (int64_t)(bj0 + tl / nbx);
                    int64_t i0 = bi * tb, j0 = bj * tb;
                    int64_t i1 = i0 + tb < g->nx ? i0 + tb : g->nx;
                    int64_t j1 = j0 + tb < g->ny ? j0 + tb : g->ny;
                    if (dense)
                        trav__sweep_dense_task(&J, T, h, i0, i1, j0, j1);
                    else
                        trav__sweep_grid_task(&J, T, h, i0, i1, j0, j1);
                } else {
                    size_t p0 = (size_t)tl * tile, p1 = p0 + tile < npts ? p0 + tile : npts;
                    trav__sweep_patch_task(&J, T, h, p0, p1);
                }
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
        size_t n_invalid = 0, n_grid = 0, n_snapped = 0, n_dense = 0;
        int failed = 0;
        for (int t = 0; t < nt; t++) {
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
                                done, ntasks);
        else if (p->progress)
            (void)p->progress((double)ntasks, (double)ntasks, p->progress_ud); /* 100 % */
        if (stats) {
            stats->n_points = npts;
            stats->n_poses = npts * (size_t)p->n_headings;
            stats->n_invalid = n_invalid;
            stats->n_speed_outside = n_outside;
            stats->seconds = now_s() - t_start;
            stats->n_grid = n_grid;
            stats->n_snapped = n_snapped;
            stats->n_dense = n_dense;
        }
    }
    for (int t = 0; th && t < nt; t++) {
        trav_cnn_ws_destroy(th[t].ws);
        free(th[t].patches);
        free(th[t].grid);
        free(th[t].dense);
        free(th[t].spans);
    }
    free(th);
    return rc;
}
