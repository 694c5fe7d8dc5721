/* Uncertainty maps from a deep ensemble (trav_sweep_run_spread, trav/sweep.h):
 * the same sweep with every member network, and per band the spread of the
 * members' outputs.  Uses only the public sweep, so it inherits its checks,
 * determinism and memory bounds; the members run one after the other. */
#include "trav/sweep.h"
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The callers' progress over all members: member i's (done, total) becomes
 * (i * total + done, n * total). */
typedef struct {
    trav_progress_fn fn;
    void *ud;
    int member, n;
} spread_progress;

static int on_progress(double done, double total, void *ud)
{
    spread_progress *sp = ud;
    return sp->fn(sp->member * total + done, sp->n * total, sp->ud);
}

trav_status trav_sweep_run_spread(const trav_cnn *const *members, int n_members, const trav_hmap *hm,
                                  const trav_grid *points, const trav_sweep_params *p,
                                  const double scale[3], const float *first, float *std_out,
                                  size_t out_len,
                                  trav_sweep_stats *stats, trav_error *err)
{
    if (!members || !hm || !points || !p || !std_out)
        return trav_error_set(err, TRAV_E_INVALID, "sweep spread: NULL argument");
    if (n_members < 2 || n_members > TRAV_SWEEP_MAX_MEMBERS)
        return trav_error_set(err, TRAV_E_INVALID, "sweep spread: %d members (2 to %d)", n_members,
                              TRAV_SWEEP_MAX_MEMBERS);
    for (int k = 0; k < n_members; k++)
        if (!members[k])
            return trav_error_set(err, TRAV_E_INVALID, "sweep spread: member %d is NULL", k);
    double sc[3] = {1, 1, 1};
    if (scale)
        for (int m = 0; m < 3; m++) {
            if (!(isfinite(scale[m]) && scale[m] > 0 && scale[m] <= 1e3))
                return trav_error_set(err, TRAV_E_INVALID, "sweep spread: scale[%d] = %g (in (0, 1000])",
                                      m, scale[m]);
            sc[m] = scale[m];
        }
    size_t need = trav_sweep_out_size(points, p);
    if (need == 0)
        return trav_error_set(err, TRAV_E_INVALID, "sweep spread: bad parameters or a grid too large");
    if (out_len < need)
        return trav_error_set(err, TRAV_E_BUFSIZE, "output holds %zu floats, the sweep needs %zu",
                              out_len, need);
    /* Welford over the members, in member order (deterministic) */
    float *y = trav__malloc(need * sizeof *y);
    double *mean = trav__calloc(need, sizeof *mean), *m2 = trav__calloc(need, sizeof *m2);
    if (!y || !mean || !m2) {
        free(y); free(mean); free(m2);
        return trav_error_set(err, TRAV_E_NOMEM, "sweep spread: out of memory for %zu floats x 5", need);
    }
    trav_sweep_params q = *p;
    spread_progress sp = {p->progress, p->progress_ud, 0, n_members};
    if (p->progress) {
        q.progress = on_progress;
        q.progress_ud = &sp;
    }
    trav_status st = TRAV_OK;
    trav_sweep_stats s0, sk;
    memset(&s0, 0, sizeof s0);
    for (int k = 0; k < n_members && st == TRAV_OK; k++) {
        sp.member = k;
        const float *yk = y;
        if (k == 0 && first) {
            yk = first;     /* the caller's own sweep of members[0] */
        } else {
            st = trav_sweep_run(members[k], hm, points, &q, y, need, &sk, err);
            if (st != TRAV_OK)
                break;
            sk.seconds += s0.seconds; /* the counts of one sweep, the time of all */
            s0 = sk;
        }
        const double w = 1.0 / (k + 1);
        for (size_t i = 0; i < need; i++) {
            double d = (double)yk[i] - mean[i];
            mean[i] += d * w;
            m2[i] += d * ((double)yk[i] - mean[i]);
        }
    }
    if (st == TRAV_OK) {
        const size_t plane = (size_t)points->nx * (size_t)points->ny;
        for (size_t i = 0; i < need; i++) {
            int m = (int)((i / plane) % 3); /* [speed][heading][measure][ny][nx] */
            double v = m2[i] / (n_members - 1);
            double sd = sc[m] * sqrt(v > 0 ? v : 0);
            /* no quantity in [0, 1] has a larger standard deviation */
            std_out[i] = isnan(v) ? NAN : (float)(sd < TRAV_SWEEP_STD_MAX ? sd : TRAV_SWEEP_STD_MAX);
        }
        if (stats)
            *stats = s0;
    }
    free(y); free(mean); free(m2);
    return st;
}
