/* Simulation speed: the paper's 20 vehicles on a 1001 x 1001 (50 m at
 * 0.05 m) procedural terrain, trav_sim_collect (spawns, relaxation and
 * respawns included), with 1 and 2 threads.  items_per_s = simulated
 * vehicle-seconds per wall-second per core (target >= 100, goal 200).
 *
 *   bench_sim [duration_s [n_vehicles [max_threads]]]
 *
 * defaults 10 s, 20 vehicles, 2 threads; a short run for profiling, e.g.
 * `valgrind --tool=callgrind build/bench/bench_sim 5 2 1`. */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include <trav.h>
#include <trav/sim.h>
#include <trav/terrain.h>

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static int sink(const trav_dataset_record *r, size_t n, void *ud)
{
    (void)r;
    *(size_t *)ud += n;
    return 0;
}

static int arg_int(const char *s, int lo, int hi, const char *what)
{
    char *end;
    long v = strtol(s, &end, 10);
    if (*end || v < lo || v > hi) {
        fprintf(stderr, "bench_sim: %s '%s' is not an integer in [%d, %d]\n", what, s, lo, hi);
        exit(2);
    }
    return (int)v;
}

int main(int argc, char **argv)
{
    double duration = 10.0;
    if (argc > 1) {
        char *end;
        duration = strtod(argv[1], &end);
        if (*end || !(duration > 0 && duration <= 1e5)) {
            fprintf(stderr, "bench_sim: duration '%s' is not in (0, 1e5] s\n", argv[1]);
            return 2;
        }
    }
    int n_vehicles = argc > 2 ? arg_int(argv[2], 1, 1000, "vehicle count") : 20;
    int max_threads = argc > 3 ? arg_int(argv[3], 1, 64, "thread count") : 2;
    trav_terrain_params tp = trav_terrain_params_default();
    tp.seed = 7;
    trav_hmap *hm;
    trav_error err;
    if (trav_terrain_procedural(&tp, &hm, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    trav_vehicle v;
    trav_vehicle_default(&v);
    for (int threads = 1; threads <= max_threads; threads++) {
        trav_collect_params cp = trav_collect_params_default();
        cp.n_vehicles = n_vehicles;
        cp.duration_s = duration;
        cp.seed = 1;
        cp.n_threads = threads;
        size_t n = 0;
        trav_collect_stats st;
        double t0 = now();
        if (trav_sim_collect(hm, &v, &cp, sink, &n, NULL, NULL, &st, &err)) {
            fprintf(stderr, "%s\n", err.msg);
            trav_hmap_destroy(hm);
            return 1;
        }
        double el = now() - t0;
        double vsec = st.sim_time_s;
        double steps = vsec / cp.sim.dt_s;
        printf("sim_collect_%dveh_1001 %.0f %d %.0f %.1f\n", n_vehicles, steps, threads,
               el * 1e9 / steps, vsec / el / threads);
        fflush(stdout);
    }
    trav_hmap_destroy(hm);
    return 0;
}
