/* Simulation parameters: defaults and checks.  Feature-free (no Bullet), so
 * a build without the simulator still gives the real defaults and validates
 * parameters (trav_has_feature("bullet") tells whether it can run them). */
#include "trav/sim.h"
#include "trav/patch.h"
#include "trav/measures.h"
#include "internal.h"

#include <math.h>
#include <string.h>


trav_sim_params trav_sim_params_default(void)
{
    trav_sim_params p;
    p.dt_s = 1.0 / 60.0;
    p.substeps = 1;
#ifdef TRAV_SIM_BULLET_SOLVER
    p.solver_iterations = 50;
#else
    p.solver_iterations = 30; /* with warm-started joints: see build() */
#endif
    p.gravity_mps2 = 9.81;
    p.drop_clearance_m = 0.05;
    p.relax_max_s = 4.0;
    p.relax_speed_mps = 0.03;
    p.relax_hold_s = 0.5;
    p.overturn_tilt_rad = 60.0 * TRAV__PI / 180.0;
    p.max_speed_mps = 30.0;
    return p;
}

trav_status trav_sim_params_check(const trav_sim_params *p, trav_error *err)
{
    if (!p) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "sim params: NULL");
#define CHK(c, ...)                                                                             \
    if (!(c)) return (trav_status)trav_error_set(err, TRAV_E_INVALID, __VA_ARGS__)
    CHK(isfinite(p->dt_s) && p->dt_s >= 1e-4 && p->dt_s <= 0.05,
        "sim: dt_s = %g is outside [1e-4, 0.05]", p->dt_s);
    CHK(p->substeps >= 1 && p->substeps <= 64, "sim: substeps = %d is outside [1, 64]",
        p->substeps);
    CHK(p->solver_iterations >= 1 && p->solver_iterations <= 1000,
        "sim: solver_iterations = %d is outside [1, 1000]", p->solver_iterations);
    CHK(isfinite(p->gravity_mps2) && p->gravity_mps2 >= 0 && p->gravity_mps2 <= 100,
        "sim: gravity = %g is outside [0, 100]", p->gravity_mps2);
    CHK(isfinite(p->drop_clearance_m) && p->drop_clearance_m >= 0 &&
            p->drop_clearance_m <= 10,
        "sim: drop clearance %g is outside [0, 10] m", p->drop_clearance_m);
    CHK(isfinite(p->relax_max_s) && p->relax_max_s > 0 && p->relax_max_s <= 600,
        "sim: relax_max_s = %g is outside (0, 600]", p->relax_max_s);
    CHK(isfinite(p->relax_speed_mps) && p->relax_speed_mps > 0,
        "sim: relax_speed_mps must be > 0");
    CHK(isfinite(p->relax_hold_s) && p->relax_hold_s >= 0 && p->relax_hold_s < p->relax_max_s,
        "sim: relax_hold_s must be in [0, relax_max_s)");
    CHK(isfinite(p->overturn_tilt_rad) && p->overturn_tilt_rad > 0 &&
            p->overturn_tilt_rad <= TRAV__PI,
        "sim: overturn tilt must be in (0, pi]");
    CHK(isfinite(p->max_speed_mps) && p->max_speed_mps > 0, "sim: max_speed_mps must be > 0");
#undef CHK
    return TRAV_OK;
}

/* ---- collection, truth maps, path driving ---- */

trav_collect_params trav_collect_params_default(void)
{
    trav_collect_params p;
    memset(&p, 0, sizeof p);
    p.n_vehicles = 20;
    p.duration_s = 500;
    p.seed = 1;
    p.speed_min_mps = 0.07;
    p.speed_max_mps = 2.69;
    p.max_spawn_s = 0;
    p.margin_m = TRAV_PATCH_HALF_DIAG_M + 0.2;
    p.spawn_id_base = 0;
    p.n_threads = 0;
    p.sim = trav_sim_params_default();
    p.measure = trav_measure_params_default();
    return p;
}

trav_status trav_collect_params_check(const trav_collect_params *p, trav_error *err)
{
    if (!p) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "collect: NULL params");
    if (p->n_vehicles < 1 || p->n_vehicles > 100000)
        return (trav_status)trav_error_set(err, TRAV_E_INVALID,
                                           "collect: n_vehicles = %d is outside [1, 100000]",
                                           p->n_vehicles);
    if (!(isfinite(p->duration_s) && p->duration_s > 0 && p->duration_s <= 1e7))
        return (trav_status)trav_error_set(err, TRAV_E_INVALID,
                                           "collect: duration %g s is outside (0, 1e7]",
                                           p->duration_s);
    if (!(isfinite(p->speed_min_mps) && isfinite(p->speed_max_mps) &&
          p->speed_min_mps > 0 && p->speed_max_mps >= p->speed_min_mps &&
          p->speed_max_mps <= 20))
        return (trav_status)trav_error_set(err, TRAV_E_INVALID,
                                           "collect: speed range [%g, %g] is not within (0, 20]",
                                           p->speed_min_mps, p->speed_max_mps);
    if (!(isfinite(p->max_spawn_s) && p->max_spawn_s >= 0) ||
        !(isfinite(p->margin_m) && p->margin_m >= 0))
        return (trav_status)trav_error_set(err, TRAV_E_INVALID, "collect: bad max_spawn_s/margin");
    if (p->resume)
        for (int k = 0; k < p->n_vehicles; k++) {
            const trav_collect_resume r = p->resume[k];
            if (!(isfinite(r.t_s) && r.t_s >= 0 && r.t_s <= p->duration_s) ||
                r.n_spawns < 0 || r.n_spawns > 100000000 || r.skip_records < 0 ||
                !(isfinite(r.release_s) && r.release_s <= p->duration_s))
                return (trav_status)trav_error_set(
                    err, TRAV_E_INVALID,
                    "collect: resume point of vehicle %d (t = %g s, release %g s, %lld spawns, "
                    "%lld records to skip) is outside [0, %g] s or negative",
                    k, r.t_s, r.release_s, (long long)r.n_spawns, (long long)r.skip_records,
                    p->duration_s);
        }
    trav_status st;
    if ((st = trav_measure_params_check(&p->measure, err)) != TRAV_OK) return st;
    if ((st = trav_sim_params_check(&p->sim, err)) != TRAV_OK) return st;
    return TRAV_OK;
}

trav_truth_params trav_truth_params_default(void)
{
    trav_truth_params p;
    memset(&p, 0, sizeof p);
    p.heading_rad = 0;
    p.speed_mps = 1.3;
    p.spacing_m = 1.0;
    p.n_threads = 0;
    p.sim = trav_sim_params_default(); /* relax_max_s 4 s, as collect */
    p.measure = trav_measure_params_default();
    p.start = TRAV_TRUTH_RUNUP;
    p.runup_m = 6.0;
    p.drift_tol_m = 0.5;
    p.drift_tol_rad = 10.0 * TRAV__PI / 180.0;
    p.line_drives = 1;
    p.repeats = 1;
    p.jitter_m = 0.0;
    p.seed = 0;
    p.tap = 1;
    return p;
}

const char *trav_truth_reason_name(int reason)
{
    static const char *const names[TRAV_TRUTH_REASON_COUNT] = {
        "valid", "nofit", "runup-off", "unsettled", "stuck", "overturn", "boundary", "drift",
        "unstable"};
    return reason >= 0 && reason < TRAV_TRUTH_REASON_COUNT ? names[reason] : NULL;
}

const char *trav_truth_start_name(int start)
{
    static const char *const names[TRAV_TRUTH_START_COUNT] = {"run-up", "rest", "kick"};
    return start >= 0 && start < TRAV_TRUTH_START_COUNT ? names[start] : NULL;
}

trav_status trav_truth_params_check(const trav_truth_params *p, trav_error *err)
{
    if (!p) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "truth: NULL params");
    if (!(isfinite(p->speed_mps) && p->speed_mps > 0 && p->speed_mps <= 20))
        return (trav_status)trav_error_set(err, TRAV_E_INVALID,
                                           "truth: speed %g m/s is outside (0, 20]", p->speed_mps);
    if (!isfinite(p->heading_rad))
        return (trav_status)trav_error_set(err, TRAV_E_INVALID, "truth: non-finite heading");
    if (!(isfinite(p->spacing_m) && p->spacing_m > 0))
        return (trav_status)trav_error_set(err, TRAV_E_INVALID, "truth: spacing %g m must be > 0",
                                           p->spacing_m);
    if (p->tap != 0 && p->tap != 1)
        return (trav_status)trav_error_set(err, TRAV_E_INVALID, "truth: tap %d is not 0 or 1",
                                           p->tap);
    if (!trav_truth_start_name(p->start))
        return (trav_status)trav_error_set(err, TRAV_E_INVALID,
                                           "truth: unknown start %d (run-up 0, rest 1, kick 2)",
                                           p->start);
    if (!(isfinite(p->runup_m) && p->runup_m >= 1 && p->runup_m <= 50))
        return (trav_status)trav_error_set(err, TRAV_E_INVALID,
                                           "truth: run-up %g m is outside [1, 50]", p->runup_m);
    if (!(isfinite(p->drift_tol_m) && p->drift_tol_m > 0) ||
        !(isfinite(p->drift_tol_rad) && p->drift_tol_rad > 0))
        return (trav_status)trav_error_set(err, TRAV_E_INVALID,
                                           "truth: drift tolerances %g m, %g rad must be > 0",
                                           p->drift_tol_m, p->drift_tol_rad);
    if (p->start == TRAV_TRUTH_RUNUP && p->jitter_m > 0.5 * p->runup_m)
        return (trav_status)trav_error_set(err, TRAV_E_INVALID,
                                           "truth: jitter %g m is more than half the run-up %g m",
                                           p->jitter_m, p->runup_m);
    if (p->repeats < 1 || p->repeats > 10000)
        return (trav_status)trav_error_set(err, TRAV_E_INVALID,
                                           "truth: repeats %d is outside [1, 10000]", p->repeats);
    if (!(isfinite(p->jitter_m) && p->jitter_m >= 0 && p->jitter_m <= 5))
        return (trav_status)trav_error_set(err, TRAV_E_INVALID,
                                           "truth: jitter %g m is outside [0, 5]", p->jitter_m);
    trav_status st;
    if ((st = trav_sim_params_check(&p->sim, err)) != TRAV_OK) return st;
    if ((st = trav_measure_params_check(&p->measure, err)) != TRAV_OK) return st;
    return TRAV_OK;
}

trav_drive_params trav_drive_params_default(void)
{
    trav_drive_params p;
    memset(&p, 0, sizeof p);
    p.speed_mps = 0.675;
    p.lookahead_m = 6.0;
    p.log_rate_hz = 20;
    p.max_time_s = 0;
    p.goal_tol_m = 1.5;
    p.sim = trav_sim_params_default();
    p.measure = trav_measure_params_default();
    p.hold_s = 0;
    p.ramp_s = 0;
    p.steer = TRAV_STEER_ADAPTIVE;
    p.keep_going = 0;
    p.accel_mps2 = 0.3;
    p.lookahead_min_m = 6.0;
    p.lat_accel_mps2 = 0.3;
    return p;
}

const char *trav_drive_stop_name(int stop)
{
    static const char *names[TRAV_DRIVE_STOP_COUNT] = {"goal",    "stuck",    "overturn", "boundary",
                                                       "timeout", "unstable", "missed"};
    return stop >= 0 && stop < TRAV_DRIVE_STOP_COUNT ? names[stop] : NULL;
}

const char *trav_drive_steer_name(int steer)
{
    static const char *names[TRAV_STEER_COUNT] = {"pursuit", "fixed", "adaptive"};
    return steer >= 0 && steer < TRAV_STEER_COUNT ? names[steer] : NULL;
}

trav_status trav_drive_profile_check(const double *speed_mps, size_t n, trav_error *err)
{
    if (!speed_mps) return TRAV_OK;
    for (size_t k = 0; k < n; k++)
        if (!(isfinite(speed_mps[k]) && speed_mps[k] >= 0.05 && speed_mps[k] <= 20))
            return (trav_status)trav_error_set(err, TRAV_E_INVALID,
                                               "drive: the speed %g m/s of point %zu is not "
                                               "in [0.05, 20]", speed_mps[k], k + 1);
    return TRAV_OK;
}

trav_status trav_drive_params_check(const trav_drive_params *p, trav_error *err)
{
    if (!p) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "drive: NULL params");
    if (!(isfinite(p->speed_mps) && p->speed_mps >= 0 && p->speed_mps <= 20))
        return (trav_status)trav_error_set(err, TRAV_E_INVALID, "drive: speed %g is outside [0, 20]",
                                           p->speed_mps);
    if (!(isfinite(p->lookahead_m) && p->lookahead_m > 0.5 && p->lookahead_m < 100))
        return (trav_status)trav_error_set(err, TRAV_E_INVALID, "drive: look-ahead must be in (0.5, 100) m");
    if (!(isfinite(p->goal_tol_m) && p->goal_tol_m > 0) || !(isfinite(p->max_time_s) && p->max_time_s >= 0))
        return (trav_status)trav_error_set(err, TRAV_E_INVALID, "drive: bad goal tolerance or time limit");
    if (!(isfinite(p->hold_s) && p->hold_s >= 0 && p->hold_s <= 1e6) ||
        !(isfinite(p->ramp_s) && p->ramp_s >= 0 && p->ramp_s <= 1e6))
        return (trav_status)trav_error_set(err, TRAV_E_INVALID,
                                           "drive: hold %g s and ramp %g s must be in [0, 1e6]",
                                           p->hold_s, p->ramp_s);
    if (!trav_drive_steer_name(p->steer))
        return (trav_status)trav_error_set(err, TRAV_E_INVALID, "drive: unknown steer mode %d",
                                           p->steer);
    if (!(isfinite(p->accel_mps2) && p->accel_mps2 > 0 && p->accel_mps2 <= 10))
        return (trav_status)trav_error_set(err, TRAV_E_INVALID,
                                           "drive: acceleration %g m/s^2 is outside (0, 10]",
                                           p->accel_mps2);
    if (!(isfinite(p->lookahead_min_m) && p->lookahead_min_m > 0.5 && p->lookahead_min_m < 100))
        return (trav_status)trav_error_set(err, TRAV_E_INVALID,
                                           "drive: shortest look-ahead %g m is outside (0.5, 100)",
                                           p->lookahead_min_m);
    if (!(isfinite(p->lat_accel_mps2) && p->lat_accel_mps2 > 0 && p->lat_accel_mps2 <= 10))
        return (trav_status)trav_error_set(err, TRAV_E_INVALID,
                                           "drive: lateral acceleration %g m/s^2 is outside (0, 10]",
                                           p->lat_accel_mps2);
    trav_status st;
    if ((st = trav_measure_params_check(&p->measure, err)) != TRAV_OK) return st;
    if (fabs(p->log_rate_hz - p->measure.obs_rate_hz) > 1e-9)
        return (trav_status)trav_error_set(err, TRAV_E_INVALID,
                                           "drive: log rate must equal the observation rate (%g Hz)",
                                           p->measure.obs_rate_hz);
    if ((st = trav_sim_params_check(&p->sim, err)) != TRAV_OK) return st;
    return TRAV_OK;
}
