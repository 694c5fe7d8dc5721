/* Sweep benchmarks (the reference case): 100 x 100 points x 8
 * headings at 1.3 m/s over a 50 x 50 m region of a 0.1 m terrain, patch
 * sampling included.
 *   sweep_100x100x8       the 50 x 50 m region inside a 62 x 62 m terrain, so
 *                         all 80,000 patches are evaluated (the paper's count)
 *   sweep_100x100x8_edge  a 50 x 50 m terrain: poses whose patch leaves it are
 *                         NaN and skipped (what `trav sweep` does on a 50 m DEM)
 *   sweep_100x100x8_snap  the first with rotated-grid sampling everywhere
 *                         (TRAV_SWEEP_SAMPLING_SNAP, `trav sweep --snap`)
 *   sweep_80x80x8_0625_exact / _auto  80 x 80 points at 0.625 m (4 patch
 *                         cells) on the same region: per-patch sampling, and
 *                         the default, which samples the 4 axis headings
 *                         through the rotated grid (exact there)
 *   sample_80000          trav_patch_sample_batch alone for the same poses
 *   cnn_80000             trav_cnn_predict alone for the same patches
 *   dense_*               the same cases with a trav-cnn-2 model (the third
 *                         argument, default the golden dense test model: the
 *                         cost does not depend on the weights): _snap shares
 *                         the convolutions over the rotated grids (the fast
 *                         mode), _snap_pertrunk the same poses with the
 *                         per-patch trunk, _exact per-patch sampling, and
 *                         40 x 40 at 1.25 m (8 cells) by default (exact on the
 *                         4 axis headings, shared there)
 *   fast_100x100x8_snap   dense_100x100x8_snap with a narrow-headed trav-cnn-2
 *                         (the fourth argument, default weights/trav-fast.trvw)
 * Each line: name n threads ns_per_op items_per_s (op = one pose x heading).
 *   build/bench/bench_sweep [weights.trvw] [threads] [dense.trvw] [fast.trvw]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#include "trav/cnn.h"
#include "trav/hmap.h"
#include "trav/patch.h"
#include "trav/sweep.h"

#ifdef _OPENMP
#include <omp.h>
#endif

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* CPU seconds of the process (all threads): on the shared VM the wall time
 * depends on the other jobs, the CPU time much less (it is what core-hours
 * extrapolate from). */
static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static trav_hmap *terrain(double size_m, double cell_m)
{
    int64_t n = (int64_t)llround(size_m / cell_m) + 1;
    trav_grid g = {n, n, cell_m, 0.0, size_m};
    float *z = malloc((size_t)n * n * sizeof(float));
    for (int64_t j = 0; j < n; j++)
        for (int64_t i = 0; i < n; i++) {
            double x = i * cell_m, y = size_m - j * cell_m;
            z[j * n + i] = (float)(1.5 * sin(0.21 * x) * cos(0.17 * y) + 0.3 * sin(1.3 * x + 0.7 * y) +
                                   0.05 * x);
        }
    trav_hmap *hm = NULL;
    trav_error err;
    if (trav_hmap_create(&g, z, &hm, &err) != TRAV_OK)
        fprintf(stderr, "bench_sweep: %s\n", err.msg);
    free(z);
    return hm;
}

int main(int argc, char **argv)
{
    const char *path = argc > 1 ? argv[1] : "tests/data/cnn/golden.trvw";
    int threads = argc > 2 ? atoi(argv[2]) : 0;
#ifdef _OPENMP
    if (threads <= 0)
        threads = omp_get_max_threads();
#else
    threads = 1;
#endif
    trav_error err;
    trav_cnn *cnn;
    if (trav_cnn_load(path, &cnn, &err) != TRAV_OK) {
        fprintf(stderr, "bench_sweep: %s\n", err.msg);
        return 1;
    }
    trav_hmap *big = terrain(62.0, 0.1), *small = terrain(50.0, 0.1);
    if (!big || !small)
        return 1;
    trav_sweep_params sp = trav_sweep_params_default();
    sp.n_threads = threads;
    trav_grid pts;
    if (trav_hmap_region(big, 6.0, 56.0, 6.0, 56.0, 0.5, &pts, &err) != TRAV_OK) {
        fprintf(stderr, "bench_sweep: %s\n", err.msg);
        return 1;
    }
    size_t n = trav_sweep_out_size(&pts, &sp);
    float *out = malloc(n * sizeof(float));
    size_t nposes = (size_t)pts.nx * pts.ny * sp.n_headings;
    const int reps = 3;
    for (int variant = 0; variant < 2; variant++) {
        trav_hmap *hm = variant == 0 ? big : small;
        trav_grid g = pts;
        if (variant == 1)
            trav_hmap_sample_grid(small, 0.5, &g, &err);
        double best = 1e30, cpu = 1e30;
        trav_sweep_stats st;
        for (int r = 0; r < reps; r++) {
            double t0 = now(), c0 = cpu_now();
            if (trav_sweep_run(cnn, hm, &g, &sp, out, n, &st, &err) != TRAV_OK) {
                fprintf(stderr, "bench_sweep: %s\n", err.msg);
                return 1;
            }
            double dt = now() - t0, dc = cpu_now() - c0;
            if (dt < best)
                best = dt;
            if (dc < cpu)
                cpu = dc;
        }
        printf("%s %zu %d %.1f %.0f\n", variant ? "sweep_100x100x8_edge" : "sweep_100x100x8",
               nposes, threads, best / nposes * 1e9, nposes / best);
        fprintf(stderr, "bench_sweep: %s: %.3f s (%.3f CPU-s) for %zu poses (%zu evaluated), "
                "kernel %s\n",
                variant ? "50 m terrain" : "62 m terrain", best, cpu, nposes,
                st.n_poses - st.n_invalid, trav_cnn_kernel_name());
    }
    /* Uncertainty (trav sweep --uncertainty): a three-network ensemble whose
     * main maps are already there (first), so two more sweeps and the spread.
     * The same network three times: the cost does not depend on the weights. */
    {
        float *sd = malloc(n * sizeof(float));
        const trav_cnn *members[3] = {cnn, cnn, cnn};
        if (!sd || trav_sweep_run(cnn, big, &pts, &sp, out, n, NULL, &err) != TRAV_OK) {
            fprintf(stderr, "bench_sweep: %s\n", sd ? err.msg : "out of memory");
            return 1;
        }
        double best = 1e30;
        for (int r = 0; r < reps; r++) {
            double t0 = now();
            if (trav_sweep_run_spread(members, 3, big, &pts, &sp, NULL, out, sd, n, NULL, &err) != TRAV_OK) {
                fprintf(stderr, "bench_sweep: %s\n", err.msg);
                return 1;
            }
            double dt = now() - t0;
            if (dt < best)
                best = dt;
        }
        printf("sweep_spread3_100x100x8 %zu %d %.1f %.0f\n", nposes, threads, best / nposes * 1e9,
               nposes / best);
        fprintf(stderr, "bench_sweep: the std of a 3-network ensemble (main maps given): %.3f s\n", best);
        free(sd);
    }
    /* Sampling modes, and a trav-cnn-2 model (shared convolutions). */
    const char *dpath = argc > 3 ? argv[3] : "tests/data/cnn/golden_dense.trvw";
    trav_cnn *dn;
    if (trav_cnn_load(dpath, &dn, &err) != TRAV_OK) {
        fprintf(stderr, "bench_sweep: %s\n", err.msg);
        return 1;
    }
    /* The fastest sweep: a narrow-headed trav-cnn-2 (the fourth argument,
     * default weights/trav-fast.trvw; its line is skipped when it is missing). */
    const char *fpath = argc > 4 ? argv[4] : "weights/trav-fast.trvw";
    trav_cnn *fast = NULL;
    if (trav_cnn_load(fpath, &fast, &err) != TRAV_OK)
        fprintf(stderr, "bench_sweep: fast_100x100x8_snap skipped: %s\n", err.msg);
    const trav_cnn *nets[3] = {cnn, dn, fast};
    const struct {
        const char *name;
        int net; /* 0 the main weights, 1 the dense model, 2 the fast one */
        double spacing;
        int sampling, trunk;
    } modes[8] = {
        {"sweep_100x100x8_snap", 0, 0.5, TRAV_SWEEP_SAMPLING_SNAP, TRAV_SWEEP_TRUNK_AUTO},
        {"sweep_80x80x8_0625_exact", 0, 0.625, TRAV_SWEEP_SAMPLING_PATCH, TRAV_SWEEP_TRUNK_AUTO},
        {"sweep_80x80x8_0625_auto", 0, 0.625, TRAV_SWEEP_SAMPLING_AUTO, TRAV_SWEEP_TRUNK_AUTO},
        {"dense_100x100x8_snap", 1, 0.5, TRAV_SWEEP_SAMPLING_SNAP, TRAV_SWEEP_TRUNK_AUTO},
        {"dense_100x100x8_snap_pertrunk", 1, 0.5, TRAV_SWEEP_SAMPLING_SNAP, TRAV_SWEEP_TRUNK_PATCH},
        {"dense_100x100x8_exact", 1, 0.5, TRAV_SWEEP_SAMPLING_PATCH, TRAV_SWEEP_TRUNK_AUTO},
        {"dense_40x40x8_125_auto", 1, 1.25, TRAV_SWEEP_SAMPLING_AUTO, TRAV_SWEEP_TRUNK_AUTO},
        {"fast_100x100x8_snap", 2, 0.5, TRAV_SWEEP_SAMPLING_SNAP, TRAV_SWEEP_TRUNK_AUTO}};
    for (int v = 0; v < 8; v++) {
        const trav_cnn *net = nets[modes[v].net];
        if (!net)
            continue;
        trav_grid g;
        if (trav_hmap_region(big, 6.0, 56.0, 6.0, 56.0, modes[v].spacing, &g, &err) != TRAV_OK) {
            fprintf(stderr, "bench_sweep: %s\n", err.msg);
            return 1;
        }
        trav_sweep_params sm = sp;
        sm.sampling = modes[v].sampling;
        sm.trunk = modes[v].trunk;
        size_t nm = trav_sweep_out_size(&g, &sm);
        size_t np = (size_t)g.nx * g.ny * sm.n_headings;
        float *o = malloc(nm * sizeof(float));
        double best = 1e30, cpu = 1e30;
        trav_sweep_stats st;
        for (int r = 0; r < reps; r++) {
            double t0 = now(), c0 = cpu_now();
            if (trav_sweep_run(net, big, &g, &sm, o, nm, &st, &err) != TRAV_OK) {
                fprintf(stderr, "bench_sweep: %s\n", err.msg);
                return 1;
            }
            double dt = now() - t0, dc = cpu_now() - c0;
            if (dt < best)
                best = dt;
            if (dc < cpu)
                cpu = dc;
        }
        printf("%s %zu %d %.1f %.0f\n", modes[v].name, np, threads, best / np * 1e9, np / best);
        fprintf(stderr, "bench_sweep: %s: %.3f s (%.3f CPU-s), %zu of %zu poses through the "
                "rotated grid (%zu snapped, %zu with shared convolutions)\n", modes[v].name, best,
                cpu, st.n_grid, np, st.n_snapped, st.n_dense);
        free(o);
    }
    trav_cnn_destroy(dn);
    trav_cnn_destroy(fast);
    /* The two parts alone. */
    trav_pose *poses = malloc(nposes * sizeof *poses);
    size_t k = 0;
    for (int h = 0; h < 8; h++)
        for (int64_t j = 0; j < pts.ny; j++)
            for (int64_t i = 0; i < pts.nx; i++)
                poses[k++] = (trav_pose){pts.x0_m + i * pts.cell_m, pts.y0_m - j * pts.cell_m,
                                         h * M_PI / 4};
    float *patches = malloc(nposes * TRAV_PATCH_SIZE * sizeof(float));
    float *speeds = malloc(nposes * sizeof(float));
    float *res = malloc(nposes * 3 * sizeof(float));
    for (size_t i = 0; i < nposes; i++)
        speeds[i] = 1.3f;
    double best = 1e30;
    for (int r = 0; r < reps; r++) {
        double t0 = now();
        trav_patch_sample_batch(big, poses, nposes, patches, NULL, NULL, threads, &err);
        double dt = now() - t0;
        if (dt < best)
            best = dt;
    }
    printf("sample_80000 %zu %d %.1f %.0f\n", nposes, threads, best / nposes * 1e9, nposes / best);
    best = 1e30;
    for (int r = 0; r < reps; r++) {
        double t0 = now();
        trav_cnn_predict(cnn, patches, speeds, nposes, res, threads, NULL, &err);
        double dt = now() - t0;
        if (dt < best)
            best = dt;
    }
    printf("cnn_80000 %zu %d %.1f %.0f\n", nposes, threads, best / nposes * 1e9, nposes / best);
    free(poses);
    free(patches);
    free(speeds);
    free(res);
    free(out);
    trav_hmap_destroy(big);
    trav_hmap_destroy(small);
    trav_cnn_destroy(cnn);
    return 0;
}
