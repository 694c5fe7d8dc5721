#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L /* mkstemp, clock_gettime */
#endif
/* Dataset writer/reader throughput: 1 M records of realistic-looking data
 * (smooth poses, measures in [0, 1], small ids). One line per benchmark:
 * name n threads ns_per_op items_per_s  (items = records). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "trav/dataset.h"

#ifdef _OPENMP
#include <omp.h>
#endif

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
    size_t n = argc > 1 ? (size_t)atol(argv[1]) : 1000000;
    trav_dataset_record *recs = malloc(n * sizeof *recs), *back = malloc(n * sizeof *back);
    if (!recs || !back)
        return 1;
    uint64_t s = 88172645463325252ull;
    for (size_t i = 0; i < n; i++) {
        s ^= s << 13; s ^= s >> 7; s ^= s << 17;
        double u = (double)(s >> 11) / 9007199254740992.0;
        size_t v = i % 20, step = i / 20;
        trav_dataset_record *r = &recs[i];
        r->x_m = 25.0 + 20.0 * sin(0.001 * (double)step + (double)v);
        r->y_m = 25.0 + 20.0 * cos(0.0013 * (double)step + (double)v);
        r->heading_rad = fmod(0.01 * (double)step, 6.283185307179586) - 3.141592653589793;
        r->speed_mps = 0.07 + 2.62 * fmod((double)(step / 400 + v) * 0.618, 1.0);
        r->L = u; r->E = u * u; r->A = 1.0 - u;
        r->d_tau_m = r->speed_mps * r->L;
        r->work_j = 5e4 * r->E;
        r->a_peak_mps2 = 15.0 * u;
        r->t_s = 0.05 * (double)(step % 400);
        r->sim_time_s = 0.05 * (double)step;
        r->vehicle_id = (int64_t)v;
        r->spawn_id = (int64_t)(step / 400 * 20 + v);
        r->end_reason = (int64_t)(step / 400 % 4);
        r->flags = 0;
    }
    char path[] = "/tmp/bench_dataset.XXXXXX";
    int fd = mkstemp(path);
    if (fd < 0)
        return 1;
    close(fd);
    trav_error err;
    int nt_default = 1;
#ifdef _OPENMP
    nt_default = omp_get_max_threads();
#endif
    for (int pass = 0; pass < 2; pass++) {
        int nt = pass == 0 ? 1 : nt_default;
        if (pass == 1 && nt == 1)
            break;
        trav_dataset_writer *w;
        double t0 = now();
        if (trav_dataset_writer_open(path, "bench=1", 0, &w, &err)) {
            fprintf(stderr, "bench_dataset: %s\n", err.msg);
            return 1;
        }
        trav_dataset_writer_set_threads(w, nt);
        if (trav_dataset_writer_append(w, recs, n, &err) || trav_dataset_writer_close(w, &err)) {
            fprintf(stderr, "bench_dataset: %s\n", err.msg);
            return 1;
        }
        double tw = now() - t0;
        trav_dataset_reader *r;
        t0 = now();
        if (trav_dataset_reader_open(path, 0, &r, &err)) {
            fprintf(stderr, "bench_dataset: %s\n", err.msg);
            return 1;
        }
        trav_dataset_reader_set_threads(r, nt);
        if (trav_dataset_reader_read(r, 0, n, back, &err)) {
            fprintf(stderr, "bench_dataset: %s\n", err.msg);
            return 1;
        }
        double tr = now() - t0;
        trav_dataset_info info;
        trav_dataset_reader_get_info(r, &info);
        trav_dataset_reader_close(r);
        if (memcmp(recs, back, n * sizeof *recs) != 0) {
            fprintf(stderr, "bench_dataset: round trip differs\n");
            return 1;
        }
        printf("dataset_write %zu %d %.1f %.0f\n", n, nt, 1e9 * tw / (double)n, (double)n / tw);
        printf("dataset_read %zu %d %.1f %.0f\n", n, nt, 1e9 * tr / (double)n, (double)n / tr);
        if (pass == 0)
            fprintf(stderr, "# %.1f MB on disk for %.1f MB of records (%.2fx)\n",
                    (double)info.file_bytes / 1e6, (double)n * 128 / 1e6,
                    (double)n * 128 / (double)info.file_bytes);
    }
    remove(path);
    free(recs);
    free(back);
    return 0;
}
