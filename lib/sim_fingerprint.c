/* The physics fingerprint (trav/validate.h, docs/validation.md): smooth
 * scenarios of the validation suite, their outcomes rounded and hashed. */
#include "trav/validate.h"
#include "trav/sim.h"
#include "trav/terrain.h"
#include "internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Scenarios whose outcome is a smooth function of the physics (no chaotic
 * struggle over rough ground), so that rounding holds them steady. */
static const char *const FP_SCENARIOS[] = {
    "flat 1.3 m/s", "hold 20 deg", "hold 30 deg",  "climb 13 deg",   "climb 22 deg",
    "down 20 deg",  "cross 15 deg", "step 0.5 m",  "step 1.0 m",     "hill head-on",
};
#define FP_N (sizeof FP_SCENARIOS / sizeof FP_SCENARIOS[0])

/* The steered drive's own scenarios (steady turns, the waist held): what
 * trav sim drive adds to the physics above and collection never uses. */
static const char *const DRIVE_SCENARIOS[] = {"turn 20 deg", "turn at the lock"};
#define DRIVE_N (sizeof DRIVE_SCENARIOS / sizeof DRIVE_SCENARIOS[0])
#define ALL_N (FP_N + DRIVE_N)

/* x in units of q, as an integer ("nan" kept apart); -0 prints as 0 */
static int put_q(char *b, size_t n, double x, double q)
{
    if (!isfinite(x)) return snprintf(b, n, " nan");
    long long k = (long long)llround(x / q);
    return snprintf(b, n, " %lld", k);
}

static uint64_t fnv1a(const char *s, uint64_t h)
{
    for (; *s; s++) {
        h ^= (unsigned char)*s;
        h *= 1099511628211ULL;
    }
    return h;
}

/* The hash of the first n scenarios of FP_SCENARIOS then DRIVE_SCENARIOS. */
static trav_status fingerprint_of(size_t n, const trav_vehicle *v, const trav_sim_params *p,
                                  char out[TRAV_SIM_FINGERPRINT_LEN + 1], char *text, size_t text_cap,
                                  trav_error *err)
{
    if (!v || !p || !out)
        return (trav_status)trav_error_set(err, TRAV_E_INVALID, "fingerprint: NULL argument");
    out[0] = 0;
    if (text && text_cap) text[0] = 0;
    trav_validate_params vp = trav_validate_params_default();
    vp.sim = *p;
    vp.n_threads = 1;
    trav_validate_row *rows = trav__calloc(n, sizeof *rows);
    trav_status *sts = trav__calloc(n, sizeof *sts);
    trav_error *errs = trav__calloc(n, sizeof *errs);
    if (!rows || !sts || !errs) {
        free(rows);
        free(sts);
        free(errs);
        return (trav_status)trav_error_set(err, TRAV_E_NOMEM, "fingerprint: out of memory");
    }
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 1)
#endif
    for (int i = 0; i < (int)n; i++) {
        trav_validate_params q = vp;
        q.only = (size_t)i < FP_N ? FP_SCENARIOS[i] : DRIVE_SCENARIOS[(size_t)i - FP_N];
        size_t got = 0;
        sts[i] = trav_sim_validate(v, &q, &rows[i], 1, &got, NULL, NULL, &errs[i]);
        if (!sts[i] && got != 1)
            sts[i] = (trav_status)trav_error_set(&errs[i], TRAV_E_INTERNAL,
                                                 "fingerprint: scenario '%s' not in the suite", q.only);
    }
    trav_status st = TRAV_OK;
    for (size_t i = 0; i < n && !st; i++)
        if (sts[i]) {
            st = sts[i];
            if (err) {
                *err = errs[i];
                trav_error_set(err, st, "fingerprint: %s", errs[i].msg);
            }
        }
    if (!st) {
        uint64_t h = fnv1a("trav-fingerprint-1\n", 1469598103934665603ULL);
        size_t used = 0;
        for (size_t i = 0; i < n; i++) {
            const trav_validate_row *r = &rows[i];
            char line[512];
            int k = snprintf(line, sizeof line, "%s:", r->name);
            k += put_q(line + k, sizeof line - (size_t)k, r->L_min, 0.01);
            k += put_q(line + k, sizeof line - (size_t)k, r->L_mean, 0.01);
            k += put_q(line + k, sizeof line - (size_t)k, r->E_max, 0.01);
            k += put_q(line + k, sizeof line - (size_t)k, r->E_mean, 0.01);
            k += put_q(line + k, sizeof line - (size_t)k, r->A_max, 0.01);
            k += put_q(line + k, sizeof line - (size_t)k, r->work_ratio, 0.001);
            k += put_q(line + k, sizeof line - (size_t)k, r->distance_m, 0.01);
            k += put_q(line + k, sizeof line - (size_t)k, r->creep_m, 0.01);
            k += put_q(line + k, sizeof line - (size_t)k, r->sideslip_m, 0.01);
            k += put_q(line + k, sizeof line - (size_t)k, r->max_tilt_deg, 0.1);
            k += snprintf(line + k, sizeof line - (size_t)k, " w%d s%d o%d\n", r->n_windows,
                          r->stuck, r->overturned);
            h = fnv1a(line, h);
            if (text && text_cap > used + 1) {
                size_t ln = strlen(line), room = text_cap - used - 1;
                if (ln > room) ln = room;
                memcpy(text + used, line, ln);
                used += ln;
                text[used] = 0;
            }
        }
        snprintf(out, TRAV_SIM_FINGERPRINT_LEN + 1, "%016llx", (unsigned long long)h);
    }
    free(rows);
    free(sts);
    free(errs);
    return st;
}

trav_status trav_sim_fingerprint(const trav_vehicle *v, const trav_sim_params *p,
                                 char out[TRAV_SIM_FINGERPRINT_LEN + 1], char *text,
                                 size_t text_cap, trav_error *err)
{
    return fingerprint_of(FP_N, v, p, out, text, text_cap, err);
}

/* The drive tool itself (trav_sim_drive_run: the adaptive follower, the
 * speed, the stop rules) on two polylines over flat ground: a lattice path of
 * three 45-degree turns, reached, and one whose last turn the forwarder
 * cannot make (missed).  One line each, rounded like the scenarios. */
static trav_status drive_lines(const trav_vehicle *v, const trav_sim_params *p, char *buf,
                               size_t cap, trav_error *err)
{
    static const double lattice[] = {7, 8, 15, 8, 22, 15, 29, 15, 34, 20};
    static const double missed[] = {10, 12, 30, 12, 28, 15};
    const struct {
        const char *name;
        const double *xy;
        size_t n;
    } paths[2] = {{"drive lattice", lattice, 5}, {"drive missed goal", missed, 3}};
    trav_synth_params sp = trav_synth_params_default(TRAV_SYNTH_FLAT);
    sp.size_m = 40;
    sp.cell_m = 0.1;
    trav_hmap *hm = NULL;
    trav_status st = trav_terrain_synthetic(TRAV_SYNTH_FLAT, &sp, &hm, err);
    if (st) return st;
    trav_drive_params dp = trav_drive_params_default();
    dp.sim = *p;
    dp.speed_mps = 1.3;
    size_t used = 0;
    buf[0] = 0;
    for (int k = 0; k < 2 && !st; k++) {
        trav_drive_summary sm;
        st = trav_sim_drive_run(hm, v, &dp, paths[k].xy, NULL, paths[k].n, NULL, NULL, &sm, err);
        if (st) break;
        char line[256];
        int q = snprintf(line, sizeof line, "%s: %s r%d", paths[k].name,
                         trav_drive_stop_name(sm.stop) ? trav_drive_stop_name(sm.stop) : "?", sm.reached);
        q += put_q(line + q, sizeof line - (size_t)q, sm.time_s, 0.1);
        q += put_q(line + q, sizeof line - (size_t)q, sm.distance_m, 0.1);
        q += put_q(line + q, sizeof line - (size_t)q, sm.energy_j, 1000);
        q += put_q(line + q, sizeof line - (size_t)q, sm.offline_max_m, 0.1);
        q += put_q(line + q, sizeof line - (size_t)q, sm.min_L, 0.01);
        snprintf(line + q, sizeof line - (size_t)q, "\n");
        size_t ln = strlen(line);
        if (used + ln < cap) {
            memcpy(buf + used, line, ln + 1);
            used += ln;
        }
    }
    trav_hmap_destroy(hm);
    return st;
}

trav_status trav_sim_drive_fingerprint(const trav_vehicle *v, const trav_sim_params *p,
                                       char out[TRAV_SIM_FINGERPRINT_LEN + 1], char *text,
                                       size_t text_cap, trav_error *err)
{
    trav_status st = fingerprint_of(ALL_N, v, p, out, text, text_cap, err);
    if (st) return st;
    char lines[1024];
    st = drive_lines(v, p, lines, sizeof lines, err);
    if (st) {
        out[0] = 0;
        char why[sizeof err->msg];
        snprintf(why, sizeof why, "%s", err ? err->msg : "a drive failed"); /* not onto itself */
        return (trav_status)trav_error_set(err, st, "fingerprint: %s", why);
    }
    uint64_t h = fnv1a(lines, strtoull(out, NULL, 16));
    snprintf(out, TRAV_SIM_FINGERPRINT_LEN + 1, "%016llx", (unsigned long long)h);
    if (text && text_cap) {
        size_t used = strlen(text), ln = strlen(lines);
        if (used + ln + 1 <= text_cap) memcpy(text + used, lines, ln + 1);
    }
    return TRAV_OK;
}
