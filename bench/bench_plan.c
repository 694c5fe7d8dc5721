/* Planner benchmark: 1001 x 1001 points x 8 headings, corner to corner,
 * Dijkstra and A* (the planning issue's target: well under 1 s); and with
 * 3 speeds, the speed chosen per move (issue 22: <= 3 s on 2 cores). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <trav.h>
#include <trav/plan.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* CPU time of the process: on a loaded machine the wall time also counts the
 * time waiting for a core (the planner runs on one thread) */
static double cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv)
{
    int n = argc > 1 ? atoi(argv[1]) : 1001;
    /* bench_plan [N [NAME]]: NAME runs only the benchmarks whose name starts with it */
    const char *only = argc > 2 ? argv[2] : "";
#define SKIP(name) (strncmp((name), only, strlen(only)) != 0)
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
    trav_plan_maps m = {.grid = {n, n, 1.0, 0.0, n - 1.0}, .L = L, .E = E, .A = A, .speed_mps = 1.3};
    const char *names[3] = {"plan_dijkstra", "plan_astar", "plan_heading_aware_R7"};
    for (int v = 0; v < 3; v++) {
        trav_plan_params p = trav_plan_params_default();
        p.astar = v == 1;
        if (SKIP(names[v])) continue;
        if (v == 2) {
            if (n > 401) continue; /* the heading-aware state space is 8 x 6 times larger */
            p.turn_radius_m = 7.0;
        }
        trav_path *path;
        trav_error err;
        double t0 = now(), c0 = cpu();
        if (trav_plan_run(&m, &p, 0, 0, n - 1.0, n - 1.0, &path, &err)) {
            fprintf(stderr, "%s\n", err.msg);
            return 1;
        }
        double dt = now() - t0, dc = cpu() - c0;
        const trav_path_stats *s = trav_path_get_stats(path);
        printf("%s %lld 1 %.1f %.0f   (%.3f s, CPU %.3f s, %dx%d x 8 headings, %zu points, cost %.3f, %lld expanded)\n",
               names[v], (long long)s->expanded, dt / (double)s->expanded * 1e9,
               (double)s->expanded / dt, dt, dc, n, n, trav_path_size(path), s->total_cost,
               (long long)s->expanded);
        trav_path_destroy(path);
    }
    if (n > 401 && !SKIP("plan_heading_aware_R7")) {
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
    /* 3 speeds: the maps of 0.5 and 2.0 m/s are those of 1.3 made better and
     * worse (not shared: each speed has its own arrays, as trav plan has) */
    {
        static const double v[3] = {0.5, 1.3, 2.0};
        trav_plan_maps ms[3];
        float *own[3][3] = {{NULL}};
        for (int s = 0; s < 3; s++) {
            ms[s] = m;
            ms[s].speed_mps = v[s];
            for (int a = 0; a < 3; a++) {
                const float *src = a == 0 ? L : a == 1 ? E : A;
                float *d = own[s][a] = malloc(sz * 4);
                for (size_t q = 0; q < sz; q++) {
                    double x = src[q];
                    if (a == 0) x = fmin(1.0, x * (1.15 - 0.15 * s));  /* L worse when faster */
                    else x = x * (0.8 + 0.2 * s);                    /* E, A larger */
                    d[q] = (float)x;
                }
            }
            ms[s].L = own[s][0]; ms[s].E = own[s][1]; ms[s].A = own[s][2];
        }
        const char *vn[4] = {"plan_3speeds_step", "plan_3speeds_free", "plan_3speeds_step_astar",
                             "plan_3speeds_step_weighted"};
        for (int k = 0; k < 4; k++) {
            if (SKIP(vn[k])) continue;
            trav_plan_params p = trav_plan_params_default();
            p.speed_change = k == 1 ? TRAV_SPEED_FREE : TRAV_SPEED_STEP;
            p.astar = k == 2;
            if (k == 3) p.cost = TRAV_COST_WEIGHTED;
            trav_path *path;
            trav_error err;
            double t0 = now(), c0 = cpu();
            if (trav_plan_run_speeds(ms, 3, &p, 0, 0, n - 1.0, n - 1.0, &path, &err)) {
                fprintf(stderr, "%s\n", err.msg);
                return 1;
            }
            double dt = now() - t0, dc = cpu() - c0;
            const trav_path_stats *s = trav_path_get_stats(path);
            printf("%s %lld 1 %.1f %.0f   (%.3f s, CPU %.3f s, %dx%d x 8 headings x 3 speeds, "
                   "cost %.3f, time %.0f s)\n", vn[k], (long long)s->expanded,
                   dt / (double)s->expanded * 1e9, (double)s->expanded / dt, dt, dc, n, n,
                   s->total_cost, s->time_s);
            trav_path_destroy(path);
        }
        for (int s = 0; s < 3; s++)
            for (int a = 0; a < 3; a++) free(own[s][a]);
    }
    free(L); free(E); free(A);
    return 0;
}
