/* Terrain benchmarks: procedural 1001 x 1001 (1 thread and the default),
 * synthetic hill, resampling, statistics.
 * Output, one line each: name n threads ns_per_op items_per_s (items = nodes). */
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
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int default_threads(void)
{
#ifdef _OPENMP
    return omp_get_max_threads();
#else
    return 1;
#endif
}

static void report(const char *name, int n, int threads, double secs, double items)
{
    double per = secs / n;
    printf("%s %d %d %.0f %.4g\n", name, n, threads, per * 1e9, items / per);
}

static void bench_procedural(int threads, int reps)
{
    trav_terrain_params p = trav_terrain_params_default();
    p.n_threads = threads;
    trav_hmap *hm;
    trav_error err;
    double t0 = now();
    for (int k = 0; k < reps; k++) {
        p.seed = (uint64_t)k + 1;
        if (trav_terrain_procedural(&p, &hm, &err)) {
            fprintf(stderr, "bench_terrain: %s\n", err.msg);
            exit(1);
        }
        trav_hmap_destroy(hm);
    }
    char name[64];
    snprintf(name, sizeof name, "terrain_procedural_1001");
    report(name, reps, threads ? threads : default_threads(), now() - t0, 1001.0 * 1001.0);
}

int main(void)
{
    const int reps = 5;
    bench_procedural(1, reps);
    bench_procedural(0, reps);

    trav_hmap *hm, *out;
    double t0 = now();
    for (int k = 0; k < reps; k++) {
        trav_terrain_synthetic(TRAV_SYNTH_HILL, NULL, &hm, NULL);
        trav_hmap_destroy(hm);
    }
    report("terrain_synthetic_hill_1001", reps, default_threads(), now() - t0, 1001.0 * 1001.0);

    trav_terrain_procedural(NULL, &hm, NULL);
    const double cells[] = {0.25, 5.0};
    const char *names[] = {"terrain_resample_roundtrip_0.25m_1001",
                           "terrain_resample_roundtrip_5m_1001"};
    for (int c = 0; c < 2; c++) {
        t0 = now();
        for (int k = 0; k < reps; k++) {
            trav_hmap_resample_roundtrip(hm, cells[c], &out, NULL);
            trav_hmap_destroy(out);
        }
        report(names[c], reps, default_threads(), now() - t0, 1001.0 * 1001.0);
    }
    trav_terrain_stats s;
    t0 = now();
    for (int k = 0; k < reps; k++)
        trav_terrain_stats_compute(hm, &s, NULL);
    report("terrain_stats_1001", reps, 1, now() - t0, 1001.0 * 1001.0);
    trav_hmap_destroy(hm);
    return 0;
}
