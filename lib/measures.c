/* The three traversability measures and the observation ring buffer.
 * Formulas and the decisions where the paper is silent: trav/measures.h. */
#include "trav/measures.h"
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

trav_measure_params trav_measure_params_default(void)
{
    trav_measure_params p;
    p.tau_s = 1.0;
    p.obs_rate_hz = 20.0;
    p.sigma = 1.0 / 3.0;
    p.e0_j_per_m = 700e3;
    p.a0_mps2 = 100.0;
    p.motor_efficiency = 1.0;
    p.stuck_ratio = 0.2;
    p.stuck_count = 5;
    p.dir_min_speed_mps = 0.02;
    return p;
}

static int pos_finite(double v) { return isfinite(v) && v > 0.0; }

/* Observations per window, or 0 when tau * rate is not a whole number >= 1. */
static int window_samples(const trav_measure_params *p)
{
    double n = p->tau_s * p->obs_rate_hz;
    double r = floor(n + 0.5);
    if (r < 1.0 || r > 100000.0 || fabs(n - r) > 1e-6 * r)
        return 0;
    return (int)r;
}

trav_status trav_measure_params_check(const trav_measure_params *p, trav_error *err)
{
    if (!p)
        return trav_error_set(err, TRAV_E_INVALID, "measure parameters are NULL");
    if (!pos_finite(p->tau_s) || !pos_finite(p->obs_rate_hz))
        return trav_error_set(err, TRAV_E_INVALID,
                              "window %g s and observation rate %g Hz must be positive",
                              p->tau_s, p->obs_rate_hz);
    if (!window_samples(p))
        return trav_error_set(err, TRAV_E_INVALID,
                              "window %g s x rate %g Hz must be a whole number of "
                              "observations (1..100000)",
                              p->tau_s, p->obs_rate_hz);
    if (!pos_finite(p->sigma))
        return trav_error_set(err, TRAV_E_INVALID, "sigma %g must be positive", p->sigma);
    if (!pos_finite(p->e0_j_per_m))
        return trav_error_set(err, TRAV_E_INVALID, "E0 %g J/m must be positive", p->e0_j_per_m);
    if (!pos_finite(p->a0_mps2))
        return trav_error_set(err, TRAV_E_INVALID, "A0 %g m/s^2 must be positive", p->a0_mps2);
    if (!pos_finite(p->motor_efficiency))
        return trav_error_set(err, TRAV_E_INVALID, "motor efficiency %g must be positive",
                              p->motor_efficiency);
    if (!isfinite(p->stuck_ratio) || p->stuck_ratio < 0.0 || p->stuck_ratio > 1.0)
        return trav_error_set(err, TRAV_E_INVALID, "stuck ratio %g must be in [0, 1]",
                              p->stuck_ratio);
    if (p->stuck_count < 1)
        return trav_error_set(err, TRAV_E_INVALID, "stuck count %d must be >= 1",
                              p->stuck_count);
    if (!isfinite(p->dir_min_speed_mps) || p->dir_min_speed_mps < 0.0)
        return trav_error_set(err, TRAV_E_INVALID, "direction minimum speed %g must be >= 0",
                              p->dir_min_speed_mps);
    return TRAV_OK;
}

static double clip01(double v) { return v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v); }

trav_status trav_measure_L(double d_m, double d_tau_m, double sigma, double *L)
{
    if (!L || !pos_finite(d_m) || !pos_finite(sigma))
        return TRAV_E_INVALID;
    if (!isfinite(d_tau_m))
        return TRAV_E_NONFINITE;
    double r = (d_m - d_tau_m) / d_m;
    *L = exp(-r * r / (2.0 * sigma * sigma));
    return TRAV_OK;
}

trav_status trav_measure_E(double work_j, double d_tau_m, double e0_j_per_m,
                           double efficiency, double *E)
{
    if (!E || !pos_finite(e0_j_per_m) || !pos_finite(efficiency))
        return TRAV_E_INVALID;
    if (!isfinite(work_j) || !isfinite(d_tau_m))
        return TRAV_E_NONFINITE;
    double w = efficiency * work_j;
    if (d_tau_m < 0.0)
        *E = 1.0; /* the paper: negative travelled distance */
    else if (d_tau_m == 0.0)
        *E = w > 0.0 ? 1.0 : 0.0; /* W/0: +inf clips to 1; no work, no energy */
    else
        *E = clip01(w / (d_tau_m * e0_j_per_m));
    return TRAV_OK;
}

trav_status trav_measure_A(double a_peak_mps2, double a0_mps2, double *A)
{
    if (!A || !pos_finite(a0_mps2))
        return TRAV_E_INVALID;
    if (!isfinite(a_peak_mps2))
        return TRAV_E_NONFINITE;
    if (a_peak_mps2 < 0.0)
        return TRAV_E_INVALID;
    *A = clip01(a_peak_mps2 / a0_mps2);
    return TRAV_OK;
}

trav_status trav_measure_travelled_3d(const double p0[3], const double p1[3], const double v0[3],
                                      double heading0_rad, double pitch0_rad,
                                      double dir_min_speed_mps, double *d_tau_m)
{
    if (!p0 || !p1 || !v0 || !d_tau_m || !isfinite(dir_min_speed_mps) || dir_min_speed_mps < 0.0)
        return TRAV_E_INVALID;
    for (int k = 0; k < 3; k++)
        if (!isfinite(p0[k]) || !isfinite(p1[k]) || !isfinite(v0[k]))
            return TRAV_E_NONFINITE;
    if (!isfinite(heading0_rad) || !isfinite(pitch0_rad))
        return TRAV_E_NONFINITE;
    /* the vehicle's forward axis: heading h, elevation e */
    double ce = cos(pitch0_rad);
    double h[3] = {ce * cos(heading0_rad), ce * sin(heading0_rad), sin(pitch0_rad)};
    double speed = sqrt(v0[0] * v0[0] + v0[1] * v0[1] + v0[2] * v0[2]);
    double t[3] = {h[0], h[1], h[2]};
    /* The paper's t = v/|v|, unless the vehicle is (nearly) at rest or rolling
     * backwards; then the heading is the only meaningful direction. */
    if (speed >= dir_min_speed_mps && speed > 0.0 &&
        v0[0] * h[0] + v0[1] * h[1] + v0[2] * h[2] >= 0.0)
        for (int k = 0; k < 3; k++)
            t[k] = v0[k] / speed;
    *d_tau_m = (p1[0] - p0[0]) * t[0] + (p1[1] - p0[1]) * t[1] + (p1[2] - p0[2]) * t[2];
    return TRAV_OK;
}

trav_status trav_measure_travelled(const double p0[2], const double p1[2], const double v0[2],
                                   double heading0_rad, double dir_min_speed_mps,
                                   double *d_tau_m)
{
    if (!p0 || !p1 || !v0)
        return TRAV_E_INVALID;
    double a[3] = {p0[0], p0[1], 0.0}, b[3] = {p1[0], p1[1], 0.0}, v[3] = {v0[0], v0[1], 0.0};
    return trav_measure_travelled_3d(a, b, v, heading0_rad, 0.0, dir_min_speed_mps, d_tau_m);
}

trav_status trav_measures_window(const trav_measure_params *p, const trav_window *w,
                                 trav_measures *out, trav_error *err)
{
    trav_status st = trav_measure_params_check(p, err);
    if (st != TRAV_OK)
        return st;
    if (!w || !out)
        return trav_error_set(err, TRAV_E_INVALID, "NULL window or output");
    if (!pos_finite(w->target_speed_mps))
        return trav_error_set(err, TRAV_E_INVALID,
                              "target speed %g m/s must be positive (L is undefined at 0)",
                              w->target_speed_mps);
    double d = w->target_speed_mps * p->tau_s, d_tau;
    st = trav_measure_travelled_3d(w->p0, w->p1, w->v0, w->heading0_rad, w->pitch0_rad,
                                   p->dir_min_speed_mps, &d_tau);
    if (st != TRAV_OK)
        return trav_error_set(err, st, "window positions, velocity, heading or pitch not finite");
    if ((st = trav_measure_L(d, d_tau, p->sigma, &out->L)) != TRAV_OK ||
        (st = trav_measure_E(w->work_j, d_tau, p->e0_j_per_m, p->motor_efficiency, &out->E)) != TRAV_OK)
        return trav_error_set(err, st, "window work %g J or distance %g m invalid", w->work_j, d_tau);
    if ((st = trav_measure_A(w->a_peak_mps2, p->a0_mps2, &out->A)) != TRAV_OK)
        return trav_error_set(err, st, "peak acceleration %g m/s^2 invalid", w->a_peak_mps2);
    out->d_m = d;
    out->d_tau_m = d_tau;
    return TRAV_OK;
}

/* ---- Meter ---- */

typedef struct {
    trav_meter_obs o;
    double work_j;      /* cumulative motor work at this observation */
    double peak_before; /* peak |a| over (previous observation, this one] */
} sample;

struct trav_meter {
    trav_measure_params p;
    int nwin;          /* observations per window */
    double speed;
    sample *ring;      /* nwin + 1 slots */
    long long count;   /* observations pushed since reset */
    double work_j;     /* cumulative work */
    double peak;       /* running peak |a| since the last observation */
    int slow;          /* consecutive slow records */
};

trav_status trav_meter_create(const trav_measure_params *p, double target_speed_mps,
                              trav_meter **out, trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "output pointer is NULL");
    *out = NULL;
    trav_measure_params def = trav_measure_params_default();
    if (!p)
        p = &def;
    trav_status st = trav_measure_params_check(p, err);
    if (st != TRAV_OK)
        return st;
    if (!pos_finite(target_speed_mps))
        return trav_error_set(err, TRAV_E_INVALID, "target speed %g m/s must be positive",
                              target_speed_mps);
    trav_meter *m = trav__calloc(1, sizeof *m);
    if (!m)
        return trav_error_set(err, TRAV_E_NOMEM, "out of memory for meter");
    m->p = *p;
    m->nwin = window_samples(p);
    m->ring = trav__calloc((size_t)m->nwin + 1, sizeof *m->ring);
    if (!m->ring) {
        free(m);
        return trav_error_set(err, TRAV_E_NOMEM, "out of memory for meter");
    }
    m->speed = target_speed_mps;
    *out = m;
    return TRAV_OK;
}

void trav_meter_destroy(trav_meter *m)
{
    if (!m)
        return;
    free(m->ring);
    free(m);
}

trav_status trav_meter_reset(trav_meter *m, double target_speed_mps)
{
    if (!m || !pos_finite(target_speed_mps))
        return TRAV_E_INVALID;
    m->speed = target_speed_mps;
    m->count = 0;
    m->work_j = 0.0;
    m->peak = 0.0;
    m->slow = 0;
    return TRAV_OK;
}

trav_status trav_meter_step(trav_meter *m, double dt_s, double power_w, double accel_mps2)
{
    if (!m || !pos_finite(dt_s))
        return TRAV_E_INVALID;
    if (!isfinite(power_w) || !isfinite(accel_mps2))
        return TRAV_E_NONFINITE;
    if (accel_mps2 < 0.0)
        return TRAV_E_INVALID;
    m->work_j += power_w * dt_s;
    if (accel_mps2 > m->peak)
        m->peak = accel_mps2;
    return TRAV_OK;
}

trav_status trav_meter_observe(trav_meter *m, const trav_meter_obs *obs,
                               trav_meter_record *rec, int *ready)
{
    if (!m || !obs || !rec || !ready)
        return TRAV_E_INVALID;
    *ready = 0;
    if (!isfinite(obs->t_s) || !isfinite(obs->x_m) || !isfinite(obs->y_m) ||
        !isfinite(obs->vx_mps) || !isfinite(obs->vy_mps) || !isfinite(obs->heading_rad) ||
        !isfinite(obs->z_m) || !isfinite(obs->vz_mps) || !isfinite(obs->pitch_rad))
        return TRAV_E_NONFINITE;
    const int slots = m->nwin + 1;
    if (m->count > 0) {
        const sample *last = &m->ring[(m->count - 1) % slots];
        if (!(obs->t_s > last->o.t_s))
            return TRAV_E_INVALID; /* time must increase */
    }
    sample *s = &m->ring[m->count % slots];
    s->o = *obs;
    s->work_j = m->work_j;
    s->peak_before = m->peak;
    m->peak = 0.0;
    m->count++;
    if (m->count <= m->nwin)
        return TRAV_OK;

    /* The window of the observation nwin observations ago is complete. */
    const sample *s0 = &m->ring[(m->count - 1 - m->nwin) % slots];
    double peak = 0.0;
    for (int k = 1; k <= m->nwin; k++) {
        const sample *sk = &m->ring[(m->count - 1 - m->nwin + k) % slots];
        if (sk->peak_before > peak)
            peak = sk->peak_before;
    }
    trav_window w;
    w.target_speed_mps = m->speed;
    w.p0[0] = s0->o.x_m;
    w.p0[1] = s0->o.y_m;
    w.p0[2] = s0->o.z_m;
    w.p1[0] = obs->x_m;
    w.p1[1] = obs->y_m;
    w.p1[2] = obs->z_m;
    w.v0[0] = s0->o.vx_mps;
    w.v0[1] = s0->o.vy_mps;
    w.v0[2] = s0->o.vz_mps;
    w.heading0_rad = s0->o.heading_rad;
    w.pitch0_rad = s0->o.pitch_rad;
    w.work_j = m->work_j - s0->work_j;
    w.a_peak_mps2 = peak;
    trav_status st = trav_measures_window(&m->p, &w, &rec->m, NULL);
    if (st != TRAV_OK)
        return st;
    rec->t_s = s0->o.t_s;
    rec->x_m = s0->o.x_m;
    rec->y_m = s0->o.y_m;
    rec->heading_rad = s0->o.heading_rad;
    rec->target_speed_mps = m->speed;
    rec->work_j = w.work_j;
    rec->a_peak_mps2 = peak;
    if (rec->m.d_tau_m < m->p.stuck_ratio * rec->m.d_m)
        m->slow++;
    else
        m->slow = 0;
    rec->stuck = m->slow >= m->p.stuck_count;
    *ready = 1;
    return TRAV_OK;
}

int trav_meter_slow_count(const trav_meter *m) { return m ? m->slow : 0; }
