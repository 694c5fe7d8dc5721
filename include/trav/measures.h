/*
 * trav/measures.h - the three traversability measures over a time window.
 *
 * After the paper's "Simulations and data collection" section, for a window
 * of length tau (1 s) starting at time t and a target speed v:
 *
 *   nominal distance    d     = v tau
 *   travelled distance  d_tau = [x(t + tau) - x(t)] . t(t), in 3-D: x is the
 *                               articulation joint's position (x, y, z) and
 *                               t(t) = v(t)/|v(t)| its 3-D unit velocity, so
 *                               a climb counts its length along the ground
 *   locomotion          L     = exp(-((d - d_tau)/d)^2 / (2 sigma^2)),  sigma = 1/3
 *   energy              E     = c W / (d_tau E0), clipped to [0, 1],     E0 = 700 kJ/m
 *                               with W = integral of sum_i w_i M_i over the window;
 *                               E = 1 when d_tau < 0
 *   acceleration        A     = max |a| over the window / A0, clipped to [0, 1],
 *                               A0 = 100 m/s^2
 *   stuck               d_tau < 0.2 d for 5 consecutive observations
 *
 * Decisions where the paper is silent (see docs/measures.md):
 *   - direction t(t): v/|v| (3-D) at the window start, as in the paper, but
 *     the vehicle's heading when |v| < dir_min_speed_mps (0.02 m/s; a vehicle
 *     starting from rest has no meaningful velocity direction) or when the
 *     velocity points backwards (v . heading < 0: rolling back must not count
 *     as progress).  The heading is the 3-D unit vector of heading angle h
 *     and pitch (elevation) e: (cos e cos h, cos e sin h, sin e), i.e. the
 *     vehicle's forward axis, so a vehicle starting from rest on a slope
 *     measures along the slope too; e = 0 (callers that give no pitch) is
 *     the horizontal heading;
 *   - d <= 0 (zero or negative target speed) is an error (TRAV_E_INVALID);
 *   - d_tau == 0: E = 1 if W > 0 (infinite energy per metre), else E = 0;
 *     0 < d_tau: E = clip(c W / (d_tau E0)), so braking (W < 0) gives E = 0;
 *   - W is integrated at the simulation rate (trav_meter_step), not at the
 *     20 Hz observation rate, and the peak |a| covers every simulation step
 *     in (t, t + tau];
 *   - |a| is the magnitude of the accelerometer point's kinematic
 *     acceleration, gravity excluded (a parked vehicle reads 0).
 *
 * Thread safety: the formula functions are pure; a trav_meter is used by one
 * thread at a time (one meter per vehicle).
 */
#ifndef TRAV_MEASURES_H
#define TRAV_MEASURES_H

#include "common.h"
#include "error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct trav_measure_params {
    double tau_s;             /* window length, 1.0 */
    double obs_rate_hz;       /* observation rate, 20.0 */
    double sigma;             /* Gaussian width of L, 1/3 */
    double e0_j_per_m;        /* energy normalisation, 700e3 */
    double a0_mps2;           /* acceleration normalisation, 100.0 */
    double motor_efficiency;  /* c, 1.0 */
    double stuck_ratio;       /* d_tau < stuck_ratio * d counts towards stuck, 0.2 */
    int stuck_count;          /* consecutive observations for stuck, 5 */
    double dir_min_speed_mps; /* below this the heading gives t(t), 0.02 */
} trav_measure_params;

/* The paper's values. */
TRAV_API trav_measure_params trav_measure_params_default(void);

/* Check every field (positive, finite, tau*rate a whole number >= 1). */
TRAV_API trav_status trav_measure_params_check(const trav_measure_params *p,
                                               trav_error *err);

/* L from nominal distance d (> 0) and travelled distance d_tau. */
TRAV_API trav_status trav_measure_L(double d_m, double d_tau_m, double sigma,
                                    double *L);

/* E from motor work W (J, may be negative), travelled distance, E0 and c. */
TRAV_API trav_status trav_measure_E(double work_j, double d_tau_m, double e0_j_per_m,
                                    double efficiency, double *E);

/* A from the peak acceleration magnitude (>= 0) and A0. */
TRAV_API trav_status trav_measure_A(double a_peak_mps2, double a0_mps2, double *A);

/* Travelled distance along the start direction (rule above), in 3-D.
 * p0, p1: positions (x, y, z) at window start and end; v0: velocity
 * (vx, vy, vz) at the start; heading0_rad, pitch0_rad: the vehicle's heading
 * and pitch (elevation of its forward axis, + = nose up) at the start, used
 * when |v0| < dir_min_speed_mps or v0 points backwards.
 * TRAV_E_INVALID for NULL or a negative/NaN dir_min_speed_mps,
 * TRAV_E_NONFINITE for a non-finite input. */
TRAV_API trav_status trav_measure_travelled_3d(const double p0[3], const double p1[3],
                                               const double v0[3], double heading0_rad,
                                               double pitch0_rad, double dir_min_speed_mps,
                                               double *d_tau_m);

/* The same for planar motion: 2-vectors (x, y), z = vz = pitch = 0. */
TRAV_API trav_status trav_measure_travelled(const double p0[2], const double p1[2],
                                            const double v0[2], double heading0_rad,
                                            double dir_min_speed_mps, double *d_tau_m);

/* One window, everything known: the pure function the meter uses.
 * 3-D positions and velocity; leave z components and pitch 0 for planar
 * motion. */
typedef struct trav_window {
    double target_speed_mps;  /* v > 0 */
    double p0[3], p1[3];      /* position (x, y, z) at start and end (m) */
    double v0[3];             /* velocity at the start (m/s) */
    double heading0_rad;      /* heading at the start */
    double pitch0_rad;        /* pitch at the start (+ = nose up; 0 = level) */
    double work_j;            /* motor work over the window */
    double a_peak_mps2;       /* peak |a| over the window */
} trav_window;

typedef struct trav_measures {
    double L, E, A;           /* the measures, each in [0, 1] */
    double d_m;               /* nominal distance v tau */
    double d_tau_m;           /* travelled distance */
} trav_measures;

TRAV_API trav_status trav_measures_window(const trav_measure_params *p,
                                          const trav_window *w, trav_measures *out,
                                          trav_error *err);

/* ---- Meter: a ring buffer of observations that emits one record per
 * observation once its window has elapsed. ----
 *
 * Use (one meter per vehicle):
 *   every simulation step:   trav_meter_step(m, dt, sum_i w_i M_i, |a|)
 *   every 1/20 s:            trav_meter_observe(m, &obs, &rec, &ready)
 *                            if (ready) ... rec holds L, E, A of the
 *                            observation made tau seconds ago ...
 * The window of the observation at t ends at the observation made
 * round(tau * rate) observations later, so the caller must observe at the
 * rate given in the params.  Work and peak acceleration between two
 * observations are accumulated by trav_meter_step.
 */
typedef struct trav_meter trav_meter;

/* Defined since trav_meter_obs has z_m, vz_mps and pitch_rad (3-D d_tau). */
#define TRAV_METER_OBS_3D 1

typedef struct trav_meter_obs {
    double t_s;               /* simulation time, strictly increasing */
    double x_m, y_m;          /* position of the reference point (articulation joint) */
    double vx_mps, vy_mps;    /* its velocity */
    double heading_rad;       /* vehicle heading */
    /* The vertical part (at the end, so that an initializer of the six
     * fields above still means planar motion: z = vz = pitch = 0). */
    double z_m;               /* height of the reference point */
    double vz_mps;            /* its vertical velocity */
    double pitch_rad;         /* elevation of the vehicle's forward axis, + = nose up */
} trav_meter_obs;

typedef struct trav_meter_record {
    double t_s;               /* time of the observation (window start) */
    double x_m, y_m, heading_rad; /* pose at the window start */
    double target_speed_mps;
    trav_measures m;          /* L, E, A, d, d_tau */
    double work_j;            /* motor work over the window */
    double a_peak_mps2;       /* peak |a| over the window */
    int stuck;                /* 1 when this record completes the stuck rule */
} trav_meter_record;

TRAV_API trav_status trav_meter_create(const trav_measure_params *p,
                                       double target_speed_mps, trav_meter **out,
                                       trav_error *err);
TRAV_API void trav_meter_destroy(trav_meter *m);

/* Forget all observations (e.g. after a respawn); new target speed (> 0). */
TRAV_API trav_status trav_meter_reset(trav_meter *m, double target_speed_mps);

/* Accumulate one simulation step: total motor power (W, any sign) held over
 * dt_s (> 0), and the accelerometer magnitude (>= 0) at the end of the step. */
TRAV_API trav_status trav_meter_step(trav_meter *m, double dt_s, double power_w,
                                     double accel_mps2);

/* Add an observation; *ready = 1 and *rec filled when a window completed. */
TRAV_API trav_status trav_meter_observe(trav_meter *m, const trav_meter_obs *obs,
                                        trav_meter_record *rec, int *ready);

/* Consecutive records so far with d_tau < stuck_ratio * d. */
TRAV_API int trav_meter_slow_count(const trav_meter *m);

#ifdef __cplusplus
}
#endif
#endif /* TRAV_MEASURES_H */
