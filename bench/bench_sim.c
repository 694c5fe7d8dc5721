/* Simulation speed: the paper's 20 vehicles on a 1001 x 1001 (50 m at
 * 0.05 m) procedural terrain, one thread, trav_sim_collect (spawns, relaxation
 * and respawns included).  items_per_s = simulated vehicle-seconds per
 * wall-second per core (target >= 100, goal 200). */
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

int main(int argc, char **argv)
{
    double duration = argc > 1 ? atof(argv[1]) : 10.0;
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
    for (int threads = 1; threads <= 2; threads++) {
        trav_collect_params cp = trav_collect_params_default();
        cp.n_vehicles = 20;
        cp.duration_s = duration;
        cp.seed = 1;
        cp.n_threads = threads;
        size_t n = 0;
        trav_collect_stats st;
        double t0 = now();
        if (trav_sim_collect(hm, &v, &cp, sink, &n, NULL, NULL, &st, &err)) {
            fprintf(stderr, "%s\n", err.msg);
            return 1;
        }
        double el = now() - t0;
        double vsec = st.sim_time_s;
        double steps = vsec / cp.sim.dt_s;
        printf("sim_collect_20veh_1001 %.0f %d %.0f %.1f\n", steps, threads, el * 1e9 / steps,
               vsec / el / threads);
        fflush(stdout);
    }
    trav_hmap_destroy(hm);
    return 0;
}
