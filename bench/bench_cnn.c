/* Forward-pass benchmarks: batched throughput (1 and N threads, each kernel
 * variant) and single-patch latency.  Prints `name n threads ns_per_op
 * items_per_s` per line (op = one patch).
 *   build/bench/bench_cnn [weights.trvw]     (default tests/data/cnn/golden.trvw) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cnn_internal.h"
#include "trav/cnn.h"
#include "trav/patch.h"

#ifdef _OPENMP
#include <omp.h>
#endif

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv)
{
    const char *path = argc > 1 ? argv[1] : "tests/data/cnn/golden.trvw";
    trav_error err;
    trav_cnn *cnn;
    if (trav_cnn_load(path, &cnn, &err) != TRAV_OK) {
        fprintf(stderr, "bench_cnn: %s\n", err.msg);
        return 1;
    }
    const size_t N = 8192;
    float *P = malloc(N * TRAV_PATCH_SIZE * sizeof(float));
    float *V = malloc(N * sizeof(float));
    float *out = malloc(N * 3 * sizeof(float));
    unsigned s = 12345;
    for (size_t i = 0; i < N * TRAV_PATCH_SIZE; i++) {
        s = s * 1664525u + 1013904223u;
        P[i] = (float)((s >> 8) * (1.0 / 16777216.0) - 0.5);
    }
    for (size_t i = 0; i < N; i++)
        V[i] = 0.1f + 2.5f * (float)i / (float)N;
    int maxt = 1;
#ifdef _OPENMP
    maxt = omp_get_max_threads();
#endif
    static const char *const kern[] = {"avx512", "avx2", "c"};
    for (int k = 0; k < 3; k++) {
        if (trav__cnn_set_kernel(cnn, kern[k]) != TRAV_OK)
            continue;
        size_t n = strcmp(kern[k], "c") ? N : 256;
        for (int t = 1; t <= maxt; t = t < maxt ? maxt : maxt + 1) {
            trav_cnn_predict(cnn, P, V, n < 256 ? n : 256, out, t, NULL, &err); /* warm */
            double best = 1e30;
            for (int rep = 0; rep < 3; rep++) {
                double t0 = now();
                trav_cnn_predict(cnn, P, V, n, out, t, NULL, &err);
                double dt = now() - t0;
                if (dt < best)
                    best = dt;
            }
            printf("cnn_batch_%s %zu %d %.1f %.0f\n", kern[k], n, t, best / n * 1e9, n / best);
        }
    }
    trav__cnn_set_kernel(cnn, trav_cnn_kernel_name());
    /* Single-patch latency with a reused workspace. */
    trav_cnn_ws *ws;
    trav_cnn_ws_create(cnn, &ws, &err);
    const int R = 2000;
    double best = 1e30;
    for (int rep = 0; rep < 3; rep++) {
        double t0 = now();
        for (int i = 0; i < R; i++)
            trav_cnn_run(cnn, ws, P + (size_t)(i % 64) * TRAV_PATCH_SIZE, V + i % 64, 1, out,
                         NULL, &err);
        double dt = (now() - t0) / R;
        if (dt < best)
            best = dt;
    }
    printf("cnn_latency_1 1 1 %.1f %.0f\n", best * 1e9, 1.0 / best);
    /* Latency of one full block (64 patches). */
    best = 1e30;
    for (int rep = 0; rep < 20; rep++) {
        double t0 = now();
        trav_cnn_run(cnn, ws, P, V, TRAV_CNN_BLOCK, out, NULL, &err);
        double dt = now() - t0;
        if (dt < best)
            best = dt;
    }
    printf("cnn_latency_64 64 1 %.1f %.0f\n", best / 64 * 1e9, 64 / best);
    fprintf(stderr, "bench_cnn: kernel %s, %.2f MFLOP per patch\n", trav_cnn_kernel_name(),
            2.47);
    trav_cnn_ws_destroy(ws);
    trav_cnn_destroy(cnn);
    free(P);
    free(V);
    free(out);
    return 0;
}
