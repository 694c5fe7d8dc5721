/* Planner benchmark: 1001 x 1001 points x 8 headings, corner to corner,
 * Dijkstra and A* (the planning issue's target: well under 1 s). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include <trav.h>
#include <trav/plan.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv)
{
    int n = argc > 1 ? atoi(argv[1]) : 1001;
    size_t sz = (size_t)8 * n * n;
    float *L = malloc(sz * 4), *E = malloc(sz * 4), *A = malloc(sz * 4);
    /* smooth random-looking fields so that paths are not trivial */
    for (int k = 0; k < 8; k++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                size_t q = ((size_t)k * n + j) * n + i;
                double a = sin(i * 0.021 + k) * cos(j * 0.017 - k) + 0.3 * sin((i + j) * 0.11);
                L[q] = (float)(0.55 + 0.45 * a);
                E[q] = (float)(0.3 - 0.25 * a * cos(k));
                A[q] = (float)(0.1 + 0.05 * sin(i * 0.3 + j * 0.2));
            }
    trav_plan_maps m = {{n, n, 1.0, 0.0, n - 1.0}, L, E, A, 1.3, 0};
    const char *names[3] = {"plan_dijkstra", "plan_astar", "plan_heading_aware_R7"};
    for (int v = 0; v < 3; v++) {
        trav_plan_params p = trav_plan_params_default();
        p.astar = v == 1;
        if (v == 2) {
            if (n > 401) continue; /* the heading-aware state space is 8 x 6 times larger */
            p.turn_radius_m = 7.0;
        }
        trav_path *path;
        trav_error err;
        double t0 = now();
        if (trav_plan_run(&m, &p, 0, 0, n - 1.0, n - 1.0, &path, &err)) {
            fprintf(stderr, "%s\n", err.msg);
            return 1;
        }
        double dt = now() - t0;
        const trav_path_stats *s = trav_path_get_stats(path);
        printf("%s %lld 1 %.1f %.0f   (%.3f s, %dx%d x 8 headings, %zu points, cost %.3f, %lld expanded)\n",
               names[v], (long long)s->expanded, dt / (double)s->expanded * 1e9,
               (double)s->expanded / dt, dt, n, n, trav_path_size(path), s->total_cost,
               (long long)s->expanded);
        trav_path_destroy(path);
    }
    if (n > 401) {
        /* heading-aware on a 401 x 401 crop */
        trav_plan_maps c = m;
        int nc = 401;
        float *Lc = malloc((size_t)8 * nc * nc * 4), *Ec = malloc((size_t)8 * nc * nc * 4),
              *Ac = malloc((size_t)8 * nc * nc * 4);
        for (int k = 0; k < 8; k++)
            for (int j = 0; j < nc; j++)
                for (int i = 0; i < nc; i++) {
                    size_t q = ((size_t)k * nc + j) * nc + i, r = ((size_t)k * n + j) * n + i;
                    Lc[q] = L[r]; Ec[q] = E[r]; Ac[q] = A[r];
                }
        c.grid = (trav_grid){nc, nc, 1.0, 0.0, nc - 1.0};
        c.L = Lc; c.E = Ec; c.A = Ac;
        trav_plan_params p = trav_plan_params_default();
        p.turn_radius_m = 7.0;
        trav_path *path;
        trav_error err;
        double t0 = now();
        if (trav_plan_run(&c, &p, 0, 0, nc - 1.0, nc - 1.0, &path, &err)) {
            fprintf(stderr, "%s\n", err.msg);
            return 1;
        }
        double dt = now() - t0;
        const trav_path_stats *s = trav_path_get_stats(path);
        printf("plan_heading_aware_R7 %lld 1 %.1f %.0f   (%.3f s, %dx%d x 8 headings x 7 runs, cost %.3f)\n",
               (long long)s->expanded, dt / (double)s->expanded * 1e9, (double)s->expanded / dt, dt,
               nc, nc, s->total_cost);
        trav_path_destroy(path);
        free(Lc); free(Ec); free(Ac);
    }
    free(L); free(E); free(A);
    return 0;
}
