/* The physics validation suite (trav/validate.h, docs/validation.md).
 *
 * Uses only the public simulation API, so a build without Bullet compiles it
 * and reports TRAV_E_UNSUPPORTED from trav_sim_create. */
#include "trav/validate.h"
#include "trav/hmap.h"
#include "trav/terrain.h"
#include "internal.h"
#include "sim_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#ifdef _OPENMP
#include <omp.h>
#endif

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#define DEG (TRAV__PI / 180.0)

/* ---- terrains ---------------------------------------------------------- */

typedef enum {
    T_FLAT,
    T_INCLINE, /* plane rising toward azimuth (scenario heading + rise_deg) */
    T_RAMP,    /* flat, 2 m transition, 25 deg for 10 m, 2 m transition, plateau (along +x) */
    T_STEP,    /* synthetic step rising toward +x, edge at the centre */
    T_HILL,
    T_DITCH
} tkind;

typedef enum {
    X_FLAT,     /* L_min >= 0.95, E_max <= 0.02, progress >= 0.95 */
    X_HOLD,     /* braked: holds below atan(mu) - 2, slides above atan(mu) + 2 */
    X_CLIMB,    /* spawned on the slope: below atan(mu) - 2 climbs without slip, above it fails */
    X_OVERTOP,  /* from flat ground over a 25 deg ramp and its crest */
    X_DOWN,     /* downhill: L_min >= 0.9 below atan(mu) - 2 */
    X_CROSS,    /* cross-slope: below atan(mu) - 2 no overturn, little sideslip; above slides */
    X_PASS,     /* crosses the feature, not stuck (L_min given) */
    X_STUCK,    /* stuck before crossing the feature */
    X_TURN,     /* flat, waist held: not stuck, scrub work per metre within Coulomb's bound */
    X_INFO      /* reported only */
} xkind;

typedef struct {
    const char *name, *group;
    tkind terrain;
    double param;       /* slope (deg) or step height (m) */
    double rise_deg;    /* incline: direction of rise relative to the heading */
    double heading_deg; /* driving direction (map), 0 = +x */
    double speed;       /* 0 = braked hold */
    double x0, y0;      /* spawn, relative to the terrain centre */
    double drive_s;     /* driving time after the ramp (max for features) */
    double x_goal;      /* features: done when the joint passes this (relative x); 0 = none */
    xkind expect;
    double l_min;       /* X_PASS: required L_min */
    int steer;          /* 1: a driver holds the line (pure pursuit on the waist), 0: waist locked,
                           2: waist held at param deg (0: the lock), 3: so, every wheel at v / r */
    double mu;          /* tyre friction of this scenario; 0: the vehicle's */
    int rel_mu;         /* 1: param is an offset (deg) from atan(mu), judged within 1 deg */
} scenario;

/* The ramp's crest (x relative to the centre) */
#define RAMP_TOP_X (-10 + 2 + 10 + 2)

static const scenario SUITE[] = {
    {"flat 0.5 m/s", "flat", T_FLAT, 0, 0, 0, 0.5, -15, 0, 8, 0, X_FLAT, 0, 0, 0, 0},
    {"flat 1.3 m/s", "flat", T_FLAT, 0, 0, 0, 1.3, -15, 0, 8, 0, X_FLAT, 0, 0, 0, 0},
    {"flat 2.5 m/s", "flat", T_FLAT, 0, 0, 0, 2.5, -20, 0, 8, 0, X_FLAT, 0, 0, 0, 0},
    {"hold 10 deg", "hold", T_INCLINE, 10, 0, 0, 0, 0, 0, 0, 0, X_HOLD, 0, 0, 0, 0},
    {"hold 15 deg", "hold", T_INCLINE, 15, 0, 0, 0, 0, 0, 0, 0, X_HOLD, 0, 0, 0, 0},
    {"hold 20 deg", "hold", T_INCLINE, 20, 0, 0, 0, 0, 0, 0, 0, X_HOLD, 0, 0, 0, 0},
    {"hold 25 deg", "hold", T_INCLINE, 25, 0, 0, 0, 0, 0, 0, 0, X_HOLD, 0, 0, 0, 0},
    {"hold 28 deg", "hold", T_INCLINE, 28, 0, 0, 0, 0, 0, 0, 0, X_HOLD, 0, 0, 0, 0},
    {"hold 30 deg", "hold", T_INCLINE, 30, 0, 0, 0, 0, 0, 0, 0, X_HOLD, 0, 0, 0, 0},
    {"hold 33 deg", "hold", T_INCLINE, 33, 0, 0, 0, 0, 0, 0, 0, X_HOLD, 0, 0, 0, 0},
    {"hold 35 deg", "hold", T_INCLINE, 35, 0, 0, 0, 0, 0, 0, 0, X_HOLD, 0, 0, 0, 0},
    {"hold atan(mu) - 1 deg", "hold", T_INCLINE, -1, 0, 0, 0, 0, 0, 0, 0, X_HOLD, 0, 0, 0, 1},
    {"hold atan(mu) + 1 deg", "hold", T_INCLINE, 1, 0, 0, 0, 0, 0, 0, 0, X_HOLD, 0, 0, 0, 1},
    {"hold atan(mu) - 1 deg, mu 0.8", "hold", T_INCLINE, -1, 0, 0, 0, 0, 0, 0, 0, X_HOLD, 0, 0, 0.8, 1},
    {"hold atan(mu) + 1 deg, mu 0.8", "hold", T_INCLINE, 1, 0, 0, 0, 0, 0, 0, 0, X_HOLD, 0, 0, 0.8, 1},
    {"climb 7 deg", "climb", T_INCLINE, 7, 0, 0, 1.3, 0, 0, 10, 0, X_CLIMB, 0, 0, 0, 0},
    {"climb 10 deg", "climb", T_INCLINE, 10, 0, 0, 1.3, 0, 0, 10, 0, X_CLIMB, 0, 0, 0, 0},
    {"climb 13 deg", "climb", T_INCLINE, 13, 0, 0, 1.3, 0, 0, 10, 0, X_CLIMB, 0, 0, 0, 0},
    {"climb 15 deg", "climb", T_INCLINE, 15, 0, 0, 1.3, 0, 0, 10, 0, X_CLIMB, 0, 0, 0, 0},
    {"climb 20 deg", "climb", T_INCLINE, 20, 0, 0, 1.3, 0, 0, 10, 0, X_CLIMB, 0, 0, 0, 0},
    {"climb 22 deg", "climb", T_INCLINE, 22, 0, 0, 1.3, 0, 0, 10, 0, X_CLIMB, 0, 0, 0, 0},
    {"climb 24 deg", "climb", T_INCLINE, 24, 0, 0, 1.3, 0, 0, 10, 0, X_CLIMB, 0, 0, 0, 0},
    {"climb 25 deg", "climb", T_INCLINE, 25, 0, 0, 1.3, 0, 0, 10, 0, X_CLIMB, 0, 0, 0, 0},
    {"climb 28 deg", "climb", T_INCLINE, 28, 0, 0, 1.3, 0, 0, 10, 0, X_CLIMB, 0, 0, 0, 0},
    {"climb 30 deg", "climb", T_INCLINE, 30, 0, 0, 1.3, 0, 0, 10, 0, X_CLIMB, 0, 0, 0, 0},
    {"climb 35 deg", "climb", T_INCLINE, 35, 0, 0, 1.3, 0, 0, 10, 0, X_CLIMB, 0, 0, 0, 0},
    {"climb 27 deg, mu 0.8", "climb", T_INCLINE, 27, 0, 0, 1.3, 0, 0, 10, 0, X_CLIMB, 0, 0, 0.8, 0},
    {"climb 33 deg, mu 0.8", "climb", T_INCLINE, 33, 0, 0, 1.3, 0, 0, 10, 0, X_CLIMB, 0, 0, 0.8, 0},
    {"ramp 25 deg from flat", "ramp", T_RAMP, 25, 0, 0, 1.3, -22, 0, 40, RAMP_TOP_X + 8, X_OVERTOP, 0, 0, 0, 0},
    {"down 15 deg", "down", T_INCLINE, 15, 180, 0, 1.3, 0, 0, 10, 0, X_DOWN, 0, 0, 0, 0},
    {"down 20 deg", "down", T_INCLINE, 20, 180, 0, 1.3, 0, 0, 10, 0, X_DOWN, 0, 0, 0, 0},
    {"down 25 deg", "down", T_INCLINE, 25, 180, 0, 1.3, 0, 0, 10, 0, X_DOWN, 0, 0, 0, 0},
    {"cross 15 deg", "cross", T_INCLINE, 15, 90, 0, 1.3, -10, 0, 10, 0, X_CROSS, 0, 0, 0, 0},
    {"cross 25 deg", "cross", T_INCLINE, 25, 90, 0, 1.3, -10, 0, 10, 0, X_CROSS, 0, 0, 0, 0},
    {"cross 35 deg", "cross", T_INCLINE, 35, 90, 0, 1.3, -10, 0, 10, 0, X_CROSS, 0, 0, 0, 0},
    {"step 0.3 m", "step", T_STEP, 0.3, 0, 0, 1.0, -12, 0, 30, 6, X_PASS, 0.0, 0, 0, 0},
    {"step 0.5 m", "step", T_STEP, 0.5, 0, 0, 1.0, -12, 0, 30, 6, X_PASS, 0.0, 0, 0, 0},
    {"step 0.7 m", "step", T_STEP, 0.7, 0, 0, 1.0, -12, 0, 30, 6, X_INFO, 0.0, 0, 0, 0},
    {"step 1.0 m", "step", T_STEP, 1.0, 0, 0, 1.0, -12, 0, 30, 6, X_STUCK, 0.0, 0, 0, 0},
    {"step 1.0 m at 30 deg", "step", T_STEP, 1.0, 0, 30, 1.0, -10.4, -6, 40, 6, X_INFO, 0.0, 1, 0, 0},
    {"step 1.0 m at 45 deg", "step", T_STEP, 1.0, 0, 45, 1.0, -9, -9, 40, 6, X_PASS, 0.0, 1, 0, 0},
    {"step 1.0 m at 60 deg", "step", T_STEP, 1.0, 0, 60, 1.0, -6, -10.4, 40, 6, X_INFO, 0.0, 1, 0, 0},
    {"hill head-on", "hill", T_HILL, 2.5, 0, 0, 1.0, -17, 0, 40, 15, X_PASS, 0.8, 0, 0, 0},
    {"ditch head-on", "ditch", T_DITCH, 1.0, 0, 0, 1.0, -17, 0, 45, 15, X_STUCK, 0.0, 0, 0, 0},
    {"ditch head-on, mu 0.8", "ditch", T_DITCH, 1.0, 0, 0, 1.0, -17, 0, 45, 15, X_STUCK, 0.0, 0, 0.8, 0},
    {"ditch at 45 deg (offset 3.5 m)", "ditch", T_DITCH, 1.0, 0, 0, 1.0, -17, 3.5, 45, 10, X_PASS, 0.0, 1, 0, 0},
    {"turn 20 deg", "turn", T_FLAT, 20, 0, 0, 1.3, 0, -8, 20, 0, X_TURN, 0, 2, 0, 0},
    {"turn at the lock", "turn", T_FLAT, 0, 0, 0, 1.3, 0, -4, 20, 0, X_TURN, 0, 2, 0, 0},
    {"turn at the lock, one speed", "turn", T_FLAT, 0, 0, 0, 1.3, 0, -4, 20, 0, X_INFO, 0, 3, 0, 0},
};
#define N_SUITE (sizeof SUITE / sizeof SUITE[0])

size_t trav_validate_count(void) { return N_SUITE; }

const char *trav_verdict_name(trav_verdict v)
{
    switch (v) {
    case TRAV_VERDICT_PASS: return "pass";
    case TRAV_VERDICT_FAIL: return "FAIL";
    default: return "info";
    }
}

trav_validate_params trav_validate_params_default(void)
{
    trav_validate_params p;
    memset(&p, 0, sizeof p);
    p.sim = trav_sim_params_default();
    p.measure = trav_measure_params_default();
    p.ramp_s = 2.0;
    p.hold_s = 8.0;
    p.only = NULL;
    p.mirror = 0;
    p.n_threads = 0;
    return p;
}

/* Heights of the scenario's terrain, centred on (0, 0) of a side x side
 * square: row 0 north. */
static trav_status make_terrain(const scenario *sc, int mirror, trav_hmap **out, trav_error *err)
{
    double side = 60, cell = 0.1;
    if (sc->terrain == T_STEP || sc->terrain == T_DITCH || sc->terrain == T_HILL) {
        side = 50;
        cell = 0.05;
    }
    if (sc->terrain == T_RAMP) side = 70;
    double sgn = mirror ? -1 : 1;
    if (sc->terrain == T_FLAT || sc->terrain == T_INCLINE || sc->terrain == T_STEP ||
        sc->terrain == T_HILL || sc->terrain == T_DITCH) {
        trav_synth_kind k = sc->terrain == T_FLAT      ? TRAV_SYNTH_FLAT
                            : sc->terrain == T_INCLINE ? TRAV_SYNTH_INCLINE
                            : sc->terrain == T_STEP    ? TRAV_SYNTH_STEP
                            : sc->terrain == T_HILL    ? TRAV_SYNTH_HILL
                                                       : TRAV_SYNTH_DITCH;
        trav_synth_params sp = trav_synth_params_default(k);
        sp.size_m = side;
        sp.cell_m = cell;
        if (k == TRAV_SYNTH_INCLINE) {
            sp.incline_deg = sc->param;
            sp.azimuth_rad = sgn * (sc->heading_deg + sc->rise_deg) * DEG;
        }
        if (k == TRAV_SYNTH_STEP) {
            sp.height_m = sc->param;
            sp.azimuth_rad = 0;
        }
        if (k == TRAV_SYNTH_HILL) sp.height_m = sc->param;
        if (k == TRAV_SYNTH_DITCH) sp.depth_m = sc->param;
        return trav_terrain_synthetic(k, &sp, out, err);
    }
    /* T_RAMP along +x: flat to x = -10, slope rising to tan(param) over 2 m,
     * constant for 10 m, back to 0 over 2 m, plateau */
    int64_t n = (int64_t)llround(side / cell) + 1;
    trav_grid g = {n, n, cell, -side / 2, side / 2};
    float *z = trav__malloc((size_t)(n * n) * sizeof *z);
    if (!z) return (trav_status)trav_error_set(err, TRAV_E_NOMEM, "validate: out of memory");
    const double t = tan(sc->param * DEG), xa = -10, tr = 2, lc = 10;
    for (int64_t i = 0; i < n; i++) {
        double x = g.x0_m + (double)i * cell, h;
        double u = x - xa;
        if (u <= 0)
            h = 0;
        else if (u <= tr)
            h = t * u * u / (2 * tr);
        else if (u <= tr + lc)
            h = t * tr / 2 + t * (u - tr);
        else if (u <= 2 * tr + lc) {
            double w = u - tr - lc;
            h = t * tr / 2 + t * lc + t * (w - w * w / (2 * tr));
        } else
            h = t * tr + t * lc;
        for (int64_t j = 0; j < n; j++) z[j * n + i] = (float)h;
    }
    trav_status st = trav_hmap_create(&g, z, out, err);
    free(z);
    return st;
}


/* Features are crossed toward +x (the step rises toward +x, the ditch and
 * the hill are centred): the scenario is through when the articulation joint
 * is x_goal metres past the terrain centre in x, far enough that every wheel
 * has left the feature (the rear axle is 3.75 m behind the joint). */
static int reached_goal(const scenario *sc, double x_rel) { return x_rel >= sc->x_goal - 0.05; }

/* The ring ditch's near wall is behind the vehicle when the joint is this far
 * past the ring's centre (the rear bogie 3.75 m behind, +-0.75 m wheels). */
#define DITCH_PAST_X 1.5

/* ---- one scenario ------------------------------------------------------ */

static trav_sim_state state_of(trav_sim *s)
{
    trav_sim_state st;
    trav_sim_get_state(s, &st);
    return st;
}

static double clampd(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }

/* What one scenario's run shares between its phases (run_one). */
typedef struct {
    const scenario *sc;
    const trav_vehicle *v;
    const trav_validate_params *p;
    trav_validate_row *row;
    trav_sim *s;
    double cx, cy, sgn, fx, fy, dt, W; /* the terrain's centre, the mirror sign, the heading */
    trav_sim_state s0;       /* after the release and the 1 s braked */
    double max_tilt, min_load, turn_r;
} run_ctx;

/* A braked hold: creep, along-heading distance and sideslip over hold_s. */
static trav_status run_hold(run_ctx *c, trav_error *err)
{
    const trav_validate_params *p = c->p;
    trav_validate_row *row = c->row;
    trav_sim *s = c->s;
    const double dt = c->dt, sgn = c->sgn, fx = c->fx, fy = c->fy;
    const trav_sim_state s0 = c->s0;
    double max_tilt = c->max_tilt, min_load = c->min_load;
    trav_status st = TRAV_OK;
    int n = (int)llround(p->hold_s / dt);
    for (int i = 0; i < n; i++) {
        st = trav_sim_step(s, 1, err);
        if (st) goto out;
        trav_sim_state x = state_of(s);
        if (x.tilt_rad > max_tilt) max_tilt = x.tilt_rad;
        if (x.overturned) row->overturned = 1;
        if (i >= n - (int)llround(2.0 / dt))
            for (int k = 0; k < TRAV_VEHICLE_WHEELS; k++)
                if (x.wheel_load_n[k] < min_load) min_load = x.wheel_load_n[k];
        /* a sliding vehicle is stopped before it leaves the terrain */
        double dx = x.pose.x_m - s0.pose.x_m, dy = x.pose.y_m - s0.pose.y_m;
        if (hypot(dx, dy) > 10) break;
    }
    trav_sim_state x = state_of(s);
    double dx = x.pose.x_m - s0.pose.x_m, dy = x.pose.y_m - s0.pose.y_m, dz = x.z_m - s0.z_m;
    row->creep_m = sqrt(dx * dx + dy * dy + dz * dz);
    row->distance_m = dx * fx + dy * fy;
    row->sideslip_m = sgn * (-dx * fy + dy * fx);
out:
    c->max_tilt = max_tilt;
    c->min_load = min_load;
    return st;
}

/* Driving at the scenario's speed (ramped), steered as it says: the judged
 * windows' L, E, A, the stuck rule, progress, and the work ratios of climbs,
 * the ramp and the turns.  *m is the meter (the caller destroys it). */
static trav_status run_drive(run_ctx *c, trav_meter **mp, trav_error *err)
{
    const scenario *sc = c->sc;
    const trav_vehicle *v = c->v;
    const trav_validate_params *p = c->p;
    trav_validate_row *row = c->row;
    trav_sim *s = c->s;
    const double dt = c->dt, sgn = c->sgn, fx = c->fx, fy = c->fy, W = c->W, cx = c->cx;
    const double cy = c->cy;
    const trav_sim_state s0 = c->s0;
    const int obs_every = (int)llround(1.0 / (p->measure.obs_rate_hz * dt));
    double max_tilt = c->max_tilt, min_load = c->min_load, turn_r = c->turn_r;
    trav_meter *m = NULL;
    trav_status st = TRAV_OK;
    st = trav_meter_create(&p->measure, sc->speed, &m, err);
    if (st) goto out;
    const double t_ramp = p->ramp_s, t_end = t_ramp + sc->drive_s;
    const int n = (int)llround(t_end / dt);
    double Ls = 0, Es = 0;
    int nw = 0, stuck_rec = 0;
    double w_a = NAN, w_b = NAN, p_a[3] = {0}, p_b[3] = {0};
    /* a turn's work is counted once the waist has reached its angle
     * (20 deg/s) and the vehicle runs on its circle */
    const double t_work = t_ramp + (sc->steer >= 2 ? 4.0 : 1.0);
    double arc = 0; /* the joint's path length from t_work */
    const double base = v->front_bogie_x_m - v->rear_bogie_x_m;
    trav_sim_state x = s0;
    for (int i = 0; i <= n; i++) {
        double t = i * dt;
        if (i) {
            double vt = t_ramp > 0 ? sc->speed * clampd(t / t_ramp, 0, 1) : sc->speed;
            trav_sim_set_speed(s, vt, NULL);
            if (sc->steer >= 2) {
                trav_sim_set_steer(s, sgn * sc->param * DEG, NULL);
            } else if (sc->steer) {
                /* pure pursuit of the straight line through the spawn
                 * along h, look-ahead 6 m, as trav sim drive steers */
                double ax = x.pose.x_m - s0.pose.x_m, ay = x.pose.y_m - s0.pose.y_m;
                double along = ax * fx + ay * fy + 6.0;
                double lx = s0.pose.x_m + along * fx, ly = s0.pose.y_m + along * fy;
                trav_sim_set_steer(s, trav__pursuit_steer(&x, lx, ly, base), NULL);
            }
            st = trav_sim_step(s, 1, err);
            if (st) goto out;
            x = state_of(s);
            st = trav_meter_step(m, dt, x.power_w, x.accel_mps2);
            if (st) goto out;
            if (x.tilt_rad > max_tilt) max_tilt = x.tilt_rad;
            if (x.overturned) row->overturned = 1;
        }
        if (isnan(w_a) && t >= t_work - 1e-9) {
            w_a = x.work_j;
            p_a[0] = x.pose.x_m;
            p_a[1] = x.pose.y_m;
            p_a[2] = x.z_m;
        }
        if (!isnan(w_a) && t > t_work + 1e-9) arc += hypot(x.pose.x_m - p_b[0], x.pose.y_m - p_b[1]);
        w_b = x.work_j;
        p_b[0] = x.pose.x_m;
        p_b[1] = x.pose.y_m;
        p_b[2] = x.z_m;
        if (t > t_end - 2.0)
            for (int k = 0; k < TRAV_VEHICLE_WHEELS; k++)
                if (x.wheel_load_n[k] < min_load) min_load = x.wheel_load_n[k];
        if (i % obs_every == 0) {
            trav_meter_obs o = trav__meter_obs(&x);
            trav_meter_record rec;
            int ready = 0;
            st = trav_meter_observe(m, &o, &rec, &ready);
            if (st) goto out;
            if (ready && rec.t_s - s0.t_s >= t_ramp - 1e-9) {
                nw++;
                double L = rec.m.L, E = rec.m.E, A = rec.m.A;
                Ls += L;
                Es += E;
                if (nw == 1 || L < row->L_min) row->L_min = L;
                if (nw == 1 || E > row->E_max) row->E_max = E;
                if (nw == 1 || A > row->A_max) row->A_max = A;
                if (rec.stuck && !stuck_rec) {
                    stuck_rec = 1;
                    row->stuck_t_s = rec.t_s + p->measure.tau_s - s0.t_s;
                }
            }
        }
        if (stuck_rec) break;
        if (sc->x_goal > 0 && reached_goal(sc, x.pose.x_m - cx)) break;
        if (row->overturned) break;
        if (fabs(x.pose.x_m - cx) > 27 || fabs(x.pose.y_m - cy) > 27) break; /* edge */
    }
    row->n_windows = nw;
    row->stuck = stuck_rec;
    if (nw) {
        row->L_mean = Ls / nw;
        row->E_mean = Es / nw;
    }
    double dx = x.pose.x_m - s0.pose.x_m, dy = x.pose.y_m - s0.pose.y_m, dz = x.z_m - s0.z_m;
    row->distance_m = dx * fx + dy * fy;
    row->sideslip_m = sgn * (-dx * fy + dy * fx);
    /* progress along the ground: the along-heading distance with its rise */
    double along = row->distance_m;
    double ground = (along < 0 ? -1 : 1) * sqrt(along * along + dz * dz);
    double t_drive = x.t_s - s0.t_s;
    double nominal = sc->speed * (t_drive - t_ramp / 2);
    row->progress = nominal > 0 ? ground / nominal : NAN;
    if (sc->terrain == T_RAMP) {
        /* energy is never below the potential energy gained: W / (m g dh) */
        double dh = x.z_m - s0.z_m;
        if (dh > 0.5) row->work_ratio = (x.work_j - s0.work_j) / (W * dh);
    }
    if (sc->terrain == T_INCLINE && sc->rise_deg == 0 && !isnan(w_a)) {
        double ddx = p_b[0] - p_a[0], ddy = p_b[1] - p_a[1], ddz = p_b[2] - p_a[2];
        double d3 = sqrt(ddx * ddx + ddy * ddy + ddz * ddz);
        double need = W * sin(sc->param * DEG);
        if (d3 > 0.5 && need > 0) row->work_ratio = (w_b - w_a) / d3 / need;
    }
    if (sc->steer >= 2 && arc > 1 && !isnan(w_a)) {
        /* Coulomb's bound on a steady turn's scrub when every hub runs at
         * its no-slip speed: a tyre slides sideways at most at the yaw rate
         * times its distance from its bogie's pivot line (d = half the
         * bogie spacing) and lengthwise across its tread at most at the yaw
         * rate times half its width, against at most mu N; the yaw rate is
         * the joint's speed over its radius R (at the waist angle g).  So
         * work per metre <= mu m g (d + w / 2) / R.  Reported as the work
         * per metre over that bound. */
        double g = sc->param * DEG, a = v->front_bogie_x_m, b = -v->rear_bogie_x_m;
        double rf = (a * cos(g) + b) / sin(g), R = sqrt(rf * rf + a * a);
        turn_r = R;
        double bound = v->tyre_friction * W * (v->bogie_spacing_m / 2 + v->tyre_width_m / 2) / R;
        row->work_ratio = (w_b - w_a) / arc / bound;
        row->distance_m = arc; /* along the circle; progress along a heading means nothing here */
        row->progress = NAN;
    }
out:
    *mp = m;
    c->max_tilt = max_tilt;
    c->min_load = min_load;
    c->turn_r = turn_r;
    return st;
}

/* The verdict of a finished run (its row filled in), by the scenario's
 * expectation (docs/validation.md, "Criteria"). */
static void judge(const scenario *sc, const trav_validate_params *p, double mu_deg, double x_end_rel,
                  double turn_r, trav_validate_row *row)
{
/* ---- verdicts ---- */
const double th = sc->param;
/* the band around atan(mu) where nothing is judged: 2 deg, or 1 deg for
 * the rows placed relative to atan(mu) (they are judged at +-1 deg) */
const double band = sc->rel_mu ? 1.0 - 1e-9 : 2.0;
const int below = th <= mu_deg - band, above = th >= mu_deg + band;
const double band_deg = sc->rel_mu ? 1.0 : 2.0;
char *ex = row->expect;
const size_t exn = sizeof row->expect;
int ok = 0;
row->verdict = TRAV_VERDICT_INFO;
switch (sc->expect) {
case X_FLAT:
    snprintf(ex, exn, "L_min >= 0.95, E_max <= 0.02, progress >= 0.95");
    ok = row->n_windows > 0 && row->L_min >= 0.95 && row->E_max <= 0.02 &&
         row->progress >= 0.95 && !row->stuck;
    row->verdict = ok ? TRAV_VERDICT_PASS : TRAV_VERDICT_FAIL;
    break;
case X_HOLD:
    if (below) {
        snprintf(ex, exn, "holds: creep < 0.02 m in %.0f s (%.1f < atan(mu) - %.0f)", p->hold_s,
                 th, band_deg);
        ok = row->creep_m < 0.02;
    } else if (above) {
        snprintf(ex, exn, "slides: creep > 0.5 m (%.1f > atan(mu) + %.0f)", th, band_deg);
        ok = row->creep_m > 0.5;
    } else {
        snprintf(ex, exn, "within 2 deg of atan(mu) = %.1f: reported", mu_deg);
        break;
    }
    row->verdict = ok ? TRAV_VERDICT_PASS : TRAV_VERDICT_FAIL;
    break;
case X_CLIMB:
    if (below) {
        /* nothing slips: the motors' work per metre is the climb's, m g sin(theta) */
        snprintf(ex, exn, "L_mean >= 0.95, work/m 0.997-1.003 x m g sin, no stuck");
        ok = row->L_mean >= 0.95 && row->work_ratio >= 0.997 && row->work_ratio <= 1.003 &&
             !row->stuck;
    } else if (above) {
        snprintf(ex, exn, "not climbable: stuck or progress < 0.5 (%.0f > atan(mu) + 2)", th);
        ok = row->stuck || !(row->progress >= 0.5);
    } else {
        snprintf(ex, exn, "within 2 deg of atan(mu) = %.1f: reported", mu_deg);
        break;
    }
    row->verdict = ok ? TRAV_VERDICT_PASS : TRAV_VERDICT_FAIL;
    break;
case X_OVERTOP:
    snprintf(ex, exn, "over the crest, not stuck, L_mean >= 0.9, work >= m g dh");
    ok = !row->stuck && reached_goal(sc, x_end_rel) && row->L_mean >= 0.9 &&
         row->work_ratio >= 1.0;
    row->verdict = ok ? TRAV_VERDICT_PASS : TRAV_VERDICT_FAIL;
    break;
case X_DOWN:
    if (below) {
        snprintf(ex, exn, "L_min >= 0.9 (braking on %.0f deg < atan(mu) - 2)", th);
        ok = row->L_min >= 0.9 && !row->stuck;
        row->verdict = ok ? TRAV_VERDICT_PASS : TRAV_VERDICT_FAIL;
    } else
        snprintf(ex, exn, "near or above atan(mu): reported");
    break;
case X_CROSS:
    if (below) {
        snprintf(ex, exn, "no overturn, |sideslip| < 0.3 m, L_min >= 0.9");
        ok = !row->overturned && fabs(row->sideslip_m) < 0.3 && row->L_min >= 0.9;
    } else if (above) {
        snprintf(ex, exn, "slides sideways > 1 m or overturns (%.0f > atan(mu) + 2)", th);
        ok = row->overturned || fabs(row->sideslip_m) > 1.0;
    } else {
        snprintf(ex, exn, "within 2 deg of atan(mu) = %.1f: reported", mu_deg);
        break;
    }
    row->verdict = ok ? TRAV_VERDICT_PASS : TRAV_VERDICT_FAIL;
    break;
case X_PASS:
    if (sc->l_min > 0)
        snprintf(ex, exn, "crosses it, not stuck, L_min >= %.1f", sc->l_min);
    else
        snprintf(ex, exn, "crosses it (with struggle allowed), not stuck");
    ok = !row->stuck && reached_goal(sc, x_end_rel) && (sc->l_min <= 0 || row->L_min >= sc->l_min);
    row->verdict = ok ? TRAV_VERDICT_PASS : TRAV_VERDICT_FAIL;
    break;
case X_STUCK:
    if (sc->terrain == T_DITCH) {
        /* Judged at the ring's near wall only: the vehicle is past it
         * when the joint is DITCH_PAST_X beyond the ring's centre (the
         * rear bogie, 3.75 m behind the joint, then clear of the near
         * ditch).  The expectation follows from the wall: the Gaussian
         * section's steepest slope atan(depth e^-1/2 / sigma) (31.8 deg
         * for 1 m deep, 2.3 m wide at half depth) against atan(mu), as
         * for the climbs: steeper than atan(mu) + 2, the paper's verdict
         * (stuck head-on); gentler than atan(mu) - 2, friction alone
         * climbs it (mu 0.8: crossed); in between reported. */
        const double sigma = 2.3 / 2.3548200450309493; /* trav_synth default width (FWHM) */
        const double wall = atan(sc->param * exp(-0.5) / sigma) / DEG;
        const int past = x_end_rel >= DITCH_PAST_X;
        if (wall >= mu_deg + 2) {
            snprintf(ex, exn, "stuck at the near wall (wall %.1f > atan(mu) + 2)", wall);
            ok = row->stuck && !past;
        } else if (wall <= mu_deg - 2) {
            snprintf(ex, exn, "crosses the near wall (wall %.1f < atan(mu) - 2)", wall);
            ok = past;
        } else {
            snprintf(ex, exn, "near wall %.1f within 2 deg of atan(mu): reported", wall);
            break;
        }
    } else {
        snprintf(ex, exn, "not traversable: stuck before crossing it");
        ok = row->stuck && !reached_goal(sc, x_end_rel);
    }
    row->verdict = ok ? TRAV_VERDICT_PASS : TRAV_VERDICT_FAIL;
    break;
case X_TURN:
    snprintf(ex, exn, "not stuck, L_min >= 0.95, work/m <= mu m g (d + w/2) / R, R %.1f m", turn_r);
    ok = !row->stuck && row->L_min >= 0.95 && row->work_ratio <= 1.0;
    row->verdict = ok ? TRAV_VERDICT_PASS : TRAV_VERDICT_FAIL;
    break;
case X_INFO:
    if (sc->steer == 3)
        snprintf(ex, exn, "reported: the paper's one wheel speed, R %.1f m", turn_r);
    else
        snprintf(ex, exn, "reported (no verdict in the paper)");
    break;
}
}

static trav_status run_one(const scenario *sc0, const trav_vehicle *v0, const trav_validate_params *p,
                           trav_validate_row *row, trav_error *err)
{
    /* the scenario's own friction, and its slope resolved against atan(mu) */
    trav_vehicle vmu = *v0;
    if (sc0->mu > 0) vmu.tyre_friction = sc0->mu;
    const trav_vehicle *v = &vmu;
    scenario scr = *sc0;
    if (sc0->rel_mu) scr.param = atan(v->tyre_friction) / DEG + sc0->param;
    if (sc0->steer >= 2 && sc0->param == 0) scr.param = v->waist_yaw_limit_rad / DEG;
    const scenario *sc = &scr;
    memset(row, 0, sizeof *row);
    snprintf(row->name, sizeof row->name, "%s", sc->name);
    snprintf(row->group, sizeof row->group, "%s", sc->group);
    row->slope_deg = sc->param;
    row->speed_mps = sc->speed;
    row->L_min = row->L_mean = row->E_max = row->E_mean = row->A_max = NAN;
    row->stuck_t_s = row->work_ratio = row->creep_m = NAN;
    row->progress = row->distance_m = NAN;

    const double mu_deg = atan(v->tyre_friction) / DEG;
    const double sgn = p->mirror ? -1 : 1;
    trav_hmap *hm = NULL;
    trav_sim *s = NULL;
    trav_meter *m = NULL;
    trav_status st = make_terrain(sc, p->mirror, &hm, err);
    if (st) return st;
    st = trav_sim_create(hm, v, &p->sim, &s, err);
    if (st) goto done;
    if (sc->steer == 3) trav__sim_set_wheel_split(s, 0);
    double cx, cy, x_end_rel = 0, turn_r = NAN;
    {
        const trav_grid *g = trav_hmap_grid(hm);
        cx = g->x0_m + (double)(g->nx - 1) * g->cell_m / 2;
        cy = g->y0_m - (double)(g->ny - 1) * g->cell_m / 2;
    }
    const double h = sgn * sc->heading_deg * DEG;
    trav_pose pose = {cx + sc->x0, cy + sgn * sc->y0, h};
    st = trav_sim_spawn(s, &pose, err);
    if (st) goto done;
    st = trav_sim_set_anchor(s, 1, err);
    if (st) goto done;
    int settled = 0;
    st = trav_sim_relax(s, &settled, err);
    if (st) goto done;
    st = trav_sim_set_anchor(s, 0, err);
    if (st) goto done;
    const double dt = p->sim.dt_s;
    const double W = trav_vehicle_mass(v) * p->sim.gravity_mps2;
    /* 1 s braked after the release */
    trav_sim_set_speed(s, 0, NULL);
    st = trav_sim_step(s, (int)llround(1.0 / dt), err);
    if (st) goto done;
    trav_sim_state s0 = state_of(s);
    double max_tilt = s0.tilt_rad, min_load = INFINITY;
    const double fx = cos(h), fy = sin(h);

    run_ctx c = {sc, v, p, row, s, cx, cy, sgn, fx, fy, dt, W, s0, max_tilt, min_load, turn_r};
    st = sc->speed == 0 ? run_hold(&c, err) : run_drive(&c, &m, err);
    if (st) goto done;
    x_end_rel = state_of(s).pose.x_m - cx;
    row->max_tilt_deg = c.max_tilt / DEG;
    row->min_wheel_load_n = isfinite(c.min_load) ? c.min_load : NAN;
    judge(sc, p, mu_deg, x_end_rel, c.turn_r, row);
done:
    trav_meter_destroy(m);
    trav_sim_destroy(s);
    trav_hmap_destroy(hm);
    return st;
}

/* ---- the suite --------------------------------------------------------- */

static int selected(const scenario *sc, const char *only)
{
    return !only || !*only || strstr(sc->name, only) || strstr(sc->group, only);
}

trav_status trav_sim_validate(const trav_vehicle *v, const trav_validate_params *p,
                              trav_validate_row *rows, size_t cap, size_t *n_rows,
                              trav_progress_fn progress, void *pud, trav_error *err)
{
    if (!v || !p || !n_rows || (!rows && cap))
        return (trav_status)trav_error_set(err, TRAV_E_INVALID, "validate: NULL argument");
    *n_rows = 0;
    trav_status st = trav_sim_params_check(&p->sim, err);
    if (st) return st;
    st = trav_measure_params_check(&p->measure, err);
    if (st) return st;
    st = trav_vehicle_check(v, err);
    if (st) return st;
    if (!(p->ramp_s >= 0 && p->ramp_s <= 30) || !(p->hold_s >= 1 && p->hold_s <= 600))
        return (trav_status)trav_error_set(err, TRAV_E_INVALID,
                                           "validate: ramp_s must be in [0, 30] s and hold_s in "
                                           "[1, 600] s");
    int idx[N_SUITE], n = 0;
    for (size_t i = 0; i < N_SUITE; i++) /* an exact name selects that scenario alone */
        if (p->only && !strcmp(SUITE[i].name, p->only)) idx[n++] = (int)i;
    if (n == 0)
        for (size_t i = 0; i < N_SUITE; i++)
            if (selected(&SUITE[i], p->only)) idx[n++] = (int)i;
    if (n == 0)
        return (trav_status)trav_error_set(err, TRAV_E_INVALID,
                                           "validate: no scenario matches '%s'", p->only);
    if ((size_t)n > cap)
        return (trav_status)trav_error_set(err, TRAV_E_INVALID,
                                           "validate: %d rows do not fit in %zu", n, cap);
    trav_status *sts = trav__calloc((size_t)n, sizeof *sts);
    trav_error *errs = trav__calloc((size_t)n, sizeof *errs);
    if (!sts || !errs) {
        free(sts);
        free(errs);
        return (trav_status)trav_error_set(err, TRAV_E_NOMEM, "validate: out of memory");
    }
#ifdef _OPENMP
    int nt = p->n_threads;
    if (nt <= 0) nt = omp_get_max_threads();
#endif
    int done = 0, cancel = 0;
#ifdef _OPENMP
#pragma omp parallel for num_threads(nt) schedule(dynamic, 1)
#endif
    for (int k = 0; k < n; k++) {
        int c;
#ifdef _OPENMP
#pragma omp atomic read
#endif
        c = cancel;
        if (c) continue;
        double t0 = now_s();
        sts[k] = run_one(&SUITE[idx[k]], v, p, &rows[k], &errs[k]);
        rows[k].wall_s = now_s() - t0;
        int d;
#ifdef _OPENMP
#pragma omp atomic capture
#endif
        d = ++done;
        if (progress) {
#ifdef _OPENMP
#pragma omp critical(trav_validate_progress)
#endif
            if (progress((double)d, (double)n, pud)) {
#ifdef _OPENMP
#pragma omp atomic write
#endif
                cancel = 1;
            }
        }
    }
    st = TRAV_OK;
    for (int k = 0; k < n && !st; k++)
        if (sts[k]) {
            st = sts[k];
            if (err) {
                *err = errs[k];
                trav_error_set(err, st, "validate: %s: %s", SUITE[idx[k]].name, errs[k].msg);
            }
        }
    if (!st && cancel) st = (trav_status)trav_error_set(err, TRAV_E_CANCELLED, "validate: cancelled");
    free(sts);
    free(errs);
    if (!st) *n_rows = (size_t)n;
    return st;
}
