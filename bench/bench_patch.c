/* Patch sampling benchmark: 100,000 random poses on a 1001 x 1001 terrain
 * (50 m at 0.05 m), as the foundation issue asks.  Prints
 *   name n threads ns_per_op items_per_s
 * for 1 thread and for the OpenMP default. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include <trav.h>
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
    size_t n = argc > 1 ? (size_t)atol(argv[1]) : 100000;
    trav_grid g = {1001, 1001, 0.05, 0.0, 50.0};
    trav_hmap *hm;
    trav_error err;
    if (trav_hmap_create(&g, NULL, &hm, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    float *z = trav_hmap_data_mut(hm);
    for (int j = 0; j < 1001; j++)
        for (int i = 0; i < 1001; i++)
            z[j * 1001 + i] = (float)(0.5 * sin(i * 0.013) * cos(j * 0.021) + 0.1 * sin(i * 0.37 + j * 0.29));
    trav_pose *poses = malloc(n * sizeof *poses);
    uint64_t s = 12345;
    for (size_t k = 0; k < n; k++) {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        double a = (s >> 11) * 0x1.0p-53;
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        double b = (s >> 11) * 0x1.0p-53;
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        double c = (s >> 11) * 0x1.0p-53;
        poses[k] = (trav_pose){5.6 + a * 38.8, 5.6 + b * 38.8, c * 2 * 3.14159265358979};
    }
    float *out = malloc(n * TRAV_PATCH_SIZE * sizeof(float));
    uint8_t *valid = malloc(n);
    int max_threads = 1;
#ifdef _OPENMP
    max_threads = omp_get_max_threads();
#endif
    int threads[2] = {1, max_threads};
    for (int t = 0; t < (max_threads > 1 ? 2 : 1); t++) {
        size_t bad;
        trav_patch_sample_batch(hm, poses, n, out, valid, &bad, threads[t], NULL); /* warm-up */
        double best = 1e30;
        for (int rep = 0; rep < 3; rep++) {
            double t0 = now();
            trav_patch_sample_batch(hm, poses, n, out, valid, &bad, threads[t], NULL);
            double dt = now() - t0;
            best = dt < best ? dt : best;
        }
        printf("patch_sample_batch %zu %d %.1f %.0f   (%.3f s for %zu poses, %zu invalid)\n", n,
               threads[t], best / n * 1e9, n / best, best, n, bad);
    }
    free(poses);
    free(out);
    free(valid);
    trav_hmap_destroy(hm);
    return 0;
}
