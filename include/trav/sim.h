/*
 * trav/sim.h - the forwarder simulation (Bullet) and what is built on it:
 * dataset collection, ground-truth maps and path driving.
 *
 * Model (docs/vehicle.md has the details and the differences from the
 * paper's AGX model): a front and a rear frame joined by a waist joint that
 * lets them roll relative to each other (and yaw, driven by a steering
 * actuator); four bogies on transverse hinges; eight wheel bodies on hinge
 * motors that hold w = v/r with |M| <= motor.torque_max_nm.  Bullet integrates
 * the bodies and solves joints and contacts (sequential impulse); the contacts
 * themselves are computed from the trav_hmap's bilinear surface -- the same
 * surface the patch sampler sees -- never by Bullet's narrowphase: each tyre
 * casts a fan of radial rays over its contact arc in several slices across its
 * width (a cylinder: a step pushes on the front of the tyre), and contact
 * spheres on the frames' and bogies' undersides let the chassis hang up.
 * Tyre contacts are compliant (radial stiffness and damping from the vehicle
 * file, solved implicitly), friction is Coulomb (stick as a velocity
 * constraint, slip at mu N).  A virtual accelerometer on the rear frame
 * gives |a| (kinematic, gravity excluded) at every step.
 *
 * Each trav_sim is one vehicle in its own Bullet world (vehicles never
 * collide, and a world per vehicle makes every vehicle's trajectory
 * independent of how many others run and on which thread).  Coordinates on the
 * C side are map coordinates (doubles); the Bullet side works in a local frame
 * re-centred at every spawn, so georeferenced terrains keep full precision.
 *
 * Example (one vehicle, 10 s at 1.3 m/s):
 *   trav_sim *s;
 *   trav_sim_params sp = trav_sim_params_default();
 *   trav_sim_create(hm, &vehicle, &sp, &s, &err);
 *   trav_pose p = { 25, 25, 0 };
 *   trav_sim_spawn(s, &p, &err);
 *   trav_sim_relax(s, &relaxed, &err);      // drop and settle
 *   trav_sim_set_speed(s, 1.3, &err);
 *   trav_sim_step(s, 600, &err);
 *   trav_sim_state st; trav_sim_get_state(s, &st);
 *   trav_sim_destroy(s);
 *
 * Thread safety: one thread per trav_sim; different trav_sim may run
 * concurrently on the same (read-only) heightmap.  The collect/truth/drive
 * functions parallelise internally with OpenMP (n_threads, 0 = default) and
 * give bit-identical results for any thread count.
 */
#ifndef TRAV_SIM_H
#define TRAV_SIM_H

#include "common.h"
#include "error.h"
#include "hmap.h"
#include "measures.h"
#include "dataset.h"
#include "vehicle.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct trav_sim_params {
    double dt_s;              /* integration step, 1/60 s (the paper's rate) */
    int substeps;             /* Bullet steps per dt_s (1); > 1 for stiffer setups */
    int solver_iterations;    /* sequential-impulse iterations per step (30) */
    double gravity_mps2;      /* 9.81 */
    double drop_clearance_m;  /* lowest tyre point above the terrain at spawn (0.05) */
    double relax_max_s;       /* give up stabilising after this (4 s) -> unstable */
    double relax_speed_mps;   /* settled: every body slower than this ... (0.03) */
    double relax_hold_s;      /* ... for this long (0.5 s) */
    double overturn_tilt_rad; /* a frame tilted more than this (60 deg) is overturned */
    double max_speed_mps;     /* a body faster than this (30 m/s) means an explosion */
} trav_sim_params;

TRAV_API trav_sim_params trav_sim_params_default(void);
TRAV_API trav_status trav_sim_params_check(const trav_sim_params *p, trav_error *err);

typedef struct trav_sim trav_sim;

/* Build one vehicle in its own world on `hm`.  The heightmap is BORROWED and
 * must outlive the sim (it is read at every step); the vehicle is copied.
 * Errors: TRAV_E_INVALID (bad vehicle or params, or a terrain smaller than the
 * vehicle), TRAV_E_NOMEM, TRAV_E_UNSUPPORTED (built without Bullet). */
TRAV_API trav_status trav_sim_create(const trav_hmap *hm, const trav_vehicle *v,
                                     const trav_sim_params *p, trav_sim **out,
                                     trav_error *err);
TRAV_API void trav_sim_destroy(trav_sim *s);

/* Place the vehicle at rest, straight (waist angle 0), with its articulation
 * joint above (pose.x, pose.y) and heading pose.heading, high enough that its
 * lowest tyre point clears the terrain by drop_clearance_m.  Motors hold
 * speed 0, steering 0, anchor off, time and work counters reset.
 * TRAV_E_RANGE when any tyre or contact sphere would be off the terrain. */
TRAV_API trav_status trav_sim_spawn(trav_sim *s, const trav_pose *pose, trav_error *err);

/* Anchor (the rest and kick truth maps, drives): while on, the rear frame may only move vertically and
 * keeps its yaw (roll and pitch free).  Turning it off releases the vehicle. */
TRAV_API trav_status trav_sim_set_anchor(trav_sim *s, int on, trav_error *err);

/* Drop and settle: step until every body (max_body_speed_mps; the truth maps'
 * run-up and rest use settle_speed_mps instead, docs/truth.md) is slower than relax_speed_mps for
 * relax_hold_s (*settled = 1) or relax_max_s elapsed (*settled = 0).
 * Simulation time advances; work/accel counters are reset at the end. */
TRAV_API trav_status trav_sim_relax(trav_sim *s, int *settled, trav_error *err);

/* Target speed v (m/s, any sign) for every wheel motor: w = v / r. */
TRAV_API trav_status trav_sim_set_speed(trav_sim *s, double v_mps, trav_error *err);

/* Target waist (articulation) angle, rad, + = front frame turned left;
 * clamped to the vehicle's limit.  The actuator moves at most
 * motor.steer_rate_max_deg_s with at most motor.steer_torque_max_nm. */
TRAV_API trav_status trav_sim_set_steer(trav_sim *s, double angle_rad, trav_error *err);

/* Give every body the velocity of rigid motion at v_mps along the current
 * heading and every wheel the matching spin (release at target speed). */
TRAV_API trav_status trav_sim_kick(trav_sim *s, double v_mps, trav_error *err);

/* Advance n steps of dt_s.  TRAV_E_NONFINITE if the state became non-finite
 * (the sim must then be respawned).  TRAV_E_NOMEM when memory ran out
 * inside the step (also from trav_sim_relax): Bullet is left half-way, so
 * the sim only accepts trav_sim_destroy from then on (trav_sim_spawn,
 * _set_anchor, _relax and _step return TRAV_E_NOMEM).  Every trav_sim_*
 * call returns TRAV_E_NOMEM, never crashes or throws, when an allocation
 * fails (docs/architecture.md, Allocation failure). */
TRAV_API trav_status trav_sim_step(trav_sim *s, int n, trav_error *err);

/* Everything observable, in map coordinates. */
typedef struct trav_sim_state {
    double t_s;                 /* time since the spawn */
    trav_pose pose;             /* articulation joint x, y; heading = bisector
                                   of the two frames' headings */
    double z_m;                 /* joint height */
    double vel_mps[3];          /* joint velocity */
    double front_heading_rad, rear_heading_rad;
    double roll_rad, pitch_rad; /* of the rear frame (Euler ZYX; pitch > 0 = nose DOWN) */
    double tilt_rad;            /* larger tilt of the two frames from upright */
    double waist_roll_rad;      /* front relative to rear */
    double waist_yaw_rad;       /* articulation angle */
    double power_w;             /* sum_i w_i M_i over the last step */
    double work_j;              /* its integral since spawn/relax */
    double accel_mps2;          /* |a| of the accelerometer over the last step */
    double wheel_omega_rad_s[TRAV_VEHICLE_WHEELS]; /* spin relative to the bogie */
    double wheel_torque_nm[TRAV_VEHICLE_WHEELS];   /* motor torque */
    double wheel_load_n[TRAV_VEHICLE_WHEELS];      /* normal contact force */
    double chassis_load_n;      /* normal force on the contact spheres */
    double max_body_speed_mps;  /* fastest body */
    double settle_speed_mps;    /* fastest body that bears on the ground: the two
                                   frames, and each bogie with its two wheels unless
                                   both wheels are unloaded (a bogie hanging free
                                   swings about its hinge with no restoring torque
                                   and would never come to rest; docs/truth.md) */
    int n_contacts;             /* active contact points */
    int off_terrain;            /* 1 when a tyre or sphere left the terrain */
    int overturned;             /* tilt > overturn_tilt_rad */
} trav_sim_state;

TRAV_API void trav_sim_get_state(const trav_sim *s, trav_sim_state *out);

/* Wheel order: 0..3 front frame (front-left-front, front-left-rear,
 * front-right-front, front-right-rear), 4..7 the same on the rear frame. */

/* ---- collection (the paper's procedure) ---- */

typedef struct trav_collect_params {
    int n_vehicles;           /* 20 */
    double duration_s;        /* simulated time per vehicle, 500 */
    uint64_t seed;            /* master seed; vehicle slot k draws from its own stream */
    double speed_min_mps, speed_max_mps; /* U[0.07, 2.69] */
    double max_spawn_s;       /* end a spawn after this long (TIMEOUT); 0 = never */
    double margin_m;          /* spawn/boundary margin: poses stay this far inside
                                 the terrain (TRAV_PATCH_HALF_DIAG_M + 0.2) */
    int64_t spawn_id_base;    /* added to every spawn id (0) */
    int n_threads;            /* 0 = OpenMP default */
    trav_sim_params sim;
    trav_measure_params measure;
    /* Resumed runs (trav sim collect --resume): n_vehicles entries, where
     * each slot goes on; NULL = a fresh run.  Borrowed for the call. */
    const struct trav_collect_resume *resume;
} trav_collect_params;

/* Where a vehicle slot of an interrupted run goes on.  A slot's spawns are
 * drawn from its own random stream (pose, heading, speed) and a spawn's
 * trajectory depends only on its pose and speed, so a slot replayed over its
 * first n_spawns spawns (poses only, no physics) makes the spawns, spawn ids
 * and records an uninterrupted run makes.
 *
 * Exact resume (release_s >= 0, what trav sim collect --resume uses): the
 * slot goes on with its spawn number n_spawns (0-based), whose release (the
 * end of its relaxation) was at slot time release_s; that spawn is simulated
 * again from its start and its first skip_records records are dropped (they
 * are stored), and from its release on the slot's clock is the uninterrupted
 * run's, step for step (slot time = steps x dt), so every later record, its
 * sim_time and the order in which records are handed over are the same bits.
 * release_s comes from any stored record of that spawn: sim_time_s - t_s.
 * A slot with no stored spawn has release_s < 0, t_s = 0, n_spawns = 0.
 *
 * Time resume (release_s < 0): the slot goes on at slot time t_s, after its
 * first n_spawns spawns (fresh spawns of an older numbering: n_spawns = 0). */
typedef struct trav_collect_resume {
    double t_s;               /* time resume: slot time where it goes on, in
                                 [0, duration_s] (duration_s: the slot is done) */
    int64_t n_spawns;         /* spawns before the one it goes on with (>= 0) */
    int64_t skip_records;     /* its first records from there on are already stored:
                                 they are simulated but not handed to on_records */
    double release_s;         /* exact resume: slot time of that spawn's release; < 0: time resume */
} trav_collect_resume;

TRAV_API trav_collect_params trav_collect_params_default(void);
/* Check every field (and those of sim, measure); TRAV_E_INVALID names the
 * first bad one.  Works in builds without Bullet too. */
TRAV_API trav_status trav_collect_params_check(const trav_collect_params *p, trav_error *err);

/* Records of finished spawns, in a deterministic order (by time block, then
 * vehicle slot).  Return non-zero to stop (TRAV_E_CANCELLED). */
typedef int (*trav_record_fn)(const trav_dataset_record *recs, size_t n, void *ud);

typedef struct trav_collect_stats {
    uint64_t records, spawns;
    uint64_t end_counts[TRAV_END_COUNT]; /* spawns per trav_end_reason */
    double sim_time_s;        /* vehicle-seconds simulated by this call (relaxation included) */
} trav_collect_stats;

/* Run the collection.  progress (may be NULL) gets done/total in simulated
 * seconds per vehicle (done: the time all slots have reached, a whole number
 * of ~1 s blocks, resumed starts included; one call before the first block
 * with the starting time); on_records is called from the calling thread.  A
 * record's sim_time_s is its slot's simulated time at the window start: it
 * increases along a slot's records, over spawns and resumed runs.  Records
 * are handed over when their spawn has ended, each spawn's records together,
 * so a stream cut anywhere holds whole spawns except possibly its last one;
 * TRAV_END_NONE records (spawns cut by the end) come in the final batch.
 * The spawn ids of slot k are spawn_id_base + i * n_vehicles + k for its
 * i-th spawn.
 * Respawns at random poses on unstable/boundary/stuck/overturn/timeout;
 * records of a spawn carry its end reason (NONE for spawns cut by the end of
 * the run).  stats may be NULL. */
TRAV_API trav_status trav_sim_collect(const trav_hmap *hm, const trav_vehicle *v,
                                      const trav_collect_params *p, trav_record_fn on_records,
                                      void *ud, trav_progress_fn progress, void *pud,
                                      trav_collect_stats *stats, trav_error *err);

/* ---- ground-truth maps (docs/truth.md) ---- */

/* How the vehicle starts into a point's window. */
typedef enum trav_truth_start {
    TRAV_TRUTH_RUNUP = 0,     /* spawned runup_m before the point along the heading,
                                 settled free (not anchored), driven on at the target
                                 speed as collect drives (waist locked, no steering);
                                 the window starts when the articulation joint crosses
                                 the line through the point perpendicular to the heading */
    TRAV_TRUTH_REST = 1,      /* the paper's: anchored drop, settle, release the anchor,
                                 target speed set, one window from rest */
    TRAV_TRUTH_KICK = 2       /* the protocol before run-up: anchored drop, trav_sim_relax,
                                 release with trav_sim_kick at the target speed */
} trav_truth_start;
#define TRAV_TRUTH_START_COUNT 3

/* Why a point (one simulation of it) has no value. */
typedef enum trav_truth_reason {
    TRAV_TRUTH_VALID = 0,     /* measured */
    TRAV_TRUTH_NOFIT = 1,     /* the point's patch, or the vehicle at the point, is off the terrain */
    TRAV_TRUTH_RUNUP_OFF = 2, /* run-up: the vehicle does not fit at the run-up start */
    TRAV_TRUTH_UNSETTLED = 3, /* not settled within sim.relax_max_s */
    TRAV_TRUTH_STUCK = 4,     /* run-up: the stuck rule, or the point not reached in
                                 3 x distance / speed + 5 s */
    TRAV_TRUTH_OVERTURN = 5,  /* overturned while settling or in the run-up */
    TRAV_TRUTH_BOUNDARY = 6,  /* a tyre or sphere left the terrain before the window ended */
    TRAV_TRUTH_DRIFT = 7,     /* run-up: at the point the joint is more than drift_tol_m
                                 beside the line, or the heading more than
                                 drift_tol_rad off */
    TRAV_TRUTH_UNSTABLE = 8   /* the simulation became non-finite or a body exceeded
                                 sim.max_speed_mps */
} trav_truth_reason;
#define TRAV_TRUTH_REASON_COUNT 9

/* "valid", "nofit", "runup-off", "unsettled", "stuck", "overturn", "boundary",
 * "drift", "unstable"; NULL for an unknown value. */
TRAV_API const char *trav_truth_reason_name(int reason);
/* "run-up", "rest", "kick"; NULL for an unknown value. */
TRAV_API const char *trav_truth_start_name(int start);

typedef struct trav_truth_params {
    double heading_rad;       /* driving direction */
    double speed_mps;         /* target speed (> 0) */
    double spacing_m;         /* grid spacing (see tap) */
    int n_threads;
    trav_sim_params sim;      /* relax_max_s etc. (trav_sim_params_default) */
    trav_measure_params measure;
    int start;                /* trav_truth_start (TRAV_TRUTH_RUNUP) */
    double runup_m;           /* run-up length, joint to point along the heading (6 m; [1, 50]) */
    double drift_tol_m;       /* run-up: largest lateral offset of the joint at the point (0.5 m) */
    double drift_tol_rad;     /* run-up: largest heading error at the point (10 deg) */
    int line_drives;          /* run-up: 1 = one drive serves all points of a grid line
                                 along the heading, for headings on multiples of 45 deg
                                 (other headings: one spawn per point); 0 = one spawn per
                                 point always (1) */
    int repeats;              /* simulations per point, K >= 1 (1) */
    double jitter_m;          /* each simulation's spawn is offset by a point drawn
                                 uniformly from the disc of this radius (0; [0, 5]) */
    uint64_t seed;            /* of the offsets (0) */
    int tap;                  /* 1: the grid of trav_hmap_sample_grid_tap(), pixel edges on
                                 multiples of the spacing, as trav sweep's default; 0: the
                                 grid of trav_hmap_sample_grid(), from the node extent's
                                 north-west corner (1) */
} trav_truth_params;

TRAV_API trav_truth_params trav_truth_params_default(void);
TRAV_API trav_status trav_truth_params_check(const trav_truth_params *p, trav_error *err);

/* Size query: the grid the maps will have (trav_hmap_sample_grid_tap, or
 * trav_hmap_sample_grid when p->tap is 0). */
TRAV_API trav_status trav_sim_truth_grid(const trav_hmap *hm, const trav_truth_params *p,
                                         trav_grid *out, trav_error *err);

/* Where the maps go: n_cells floats each, row-major like the grid; any
 * pointer may be NULL. */
typedef struct trav_truth_out {
    float *L, *E, *A;         /* mean over the point's finite repeats; NaN if none */
    float *L_std, *E_std, *A_std; /* sample standard deviation (n - 1) over the
                                     finite repeats; NaN where fewer than 2 */
    uint8_t *reason;          /* TRAV_TRUTH_VALID, or the first repeat's trav_truth_reason
                                 where the point has no value */
    size_t n_cells;           /* length of each buffer (>= nx * ny) */
} trav_truth_out;

typedef struct trav_truth_stats {
    uint64_t points;          /* grid points */
    uint64_t valid;           /* points with a value */
    uint64_t runs;            /* point simulations: points x repeats */
    uint64_t reasons[TRAV_TRUTH_REASON_COUNT]; /* runs per outcome ([0]: measured) */
    uint64_t spawns;          /* vehicles spawned (a line drive serves many runs) */
    double sim_time_s;        /* simulated vehicle-seconds, settling included */
    double drift_mean_m, drift_max_m; /* run-up: |lateral offset| of the joint at the
                                         window start, over the measured runs */
    double heading_err_mean_rad, heading_err_max_rad; /* run-up: |heading error| there */
    double start_offset_max_m;/* run-up: largest distance of the joint past the point's
                                 line at the window start (less than one step's travel) */
} trav_truth_stats;

/* For every grid point (and repeat), the protocol of p->start, one
 * observation window of the target speed, L, E, A.  NaN where the point has
 * no value, with the reason.  TRAV_E_BUFSIZE if out->n_cells < nx*ny.
 * progress: done/total in grid points.  stats may be NULL.  Results do not
 * depend on n_threads. */
TRAV_API trav_status trav_sim_truth_run(const trav_hmap *hm, const trav_vehicle *v,
                                        const trav_truth_params *p, const trav_truth_out *out,
                                        trav_progress_fn progress, void *pud,
                                        trav_truth_stats *stats, trav_error *err);

/* trav_sim_truth_run with only the means: L, E, A (each n_cells floats, any
 * may be NULL). */
TRAV_API trav_status trav_sim_truth(const trav_hmap *hm, const trav_vehicle *v,
                                    const trav_truth_params *p, float *L, float *E, float *A,
                                    size_t n_cells, trav_progress_fn progress, void *pud,
                                    trav_error *err);

/* ---- path driving ---- */

typedef enum trav_drive_steer {
    TRAV_STEER_PURSUIT = 0,   /* pure pursuit on the waist angle along the path,
                                 fixed look-ahead lookahead_m, bicycle steering law
                                 from the front frame's heading (the default before
                                 the adaptive follower) */
    TRAV_STEER_FIXED = 1,     /* waist held at 0: straight along the initial heading
                                 (the path's first segment) */
    TRAV_STEER_ADAPTIVE = 2   /* the default: pure pursuit from the joint's direction of
                                 motion with the articulated-steering kinematics; the
                                 look-ahead shortened from lookahead_m to
                                 lookahead_min_m near turns (equal by default), the
                                 target lowered before and in turns to
                                 sqrt(lat_accel_mps2 x R), R the path's radius (at least
                                 the vehicle's turning radius); no steering while
                                 braked; docs/driving.md */
} trav_drive_steer;
#define TRAV_STEER_COUNT 3

/* Why a drive ended (trav_drive_summary.stop). */
typedef enum trav_drive_stop {
    TRAV_DRIVE_GOAL = 0,      /* within goal_tol_m of the last point, near the path's end */
    TRAV_DRIVE_STUCK = 1,     /* the stuck rule fired (keep_going = 0) */
    TRAV_DRIVE_OVERTURN = 2,  /* a frame tilted past sim.overturn_tilt_rad */
    TRAV_DRIVE_BOUNDARY = 3,  /* a tyre or sphere, or the joint, left the terrain */
    TRAV_DRIVE_TIMEOUT = 4,   /* max_time_s (or its default) ran out */
    TRAV_DRIVE_UNSTABLE = 5,  /* the state became non-finite or a body exceeded
                                 sim.max_speed_mps */
    TRAV_DRIVE_MISSED = 6     /* past the path's end without coming within goal_tol_m of
                                 the last point: 1 m farther from it than at the closest
                                 (the follower left the line; it would drive on forever) */
} trav_drive_stop;
#define TRAV_DRIVE_STOP_COUNT 7

/* "goal", "stuck", "overturn", "boundary", "timeout", "unstable", "missed"; NULL for an
 * unknown value. */
TRAV_API const char *trav_drive_stop_name(int stop);
/* "pursuit", "fixed", "adaptive"; NULL for an unknown value. */
TRAV_API const char *trav_drive_steer_name(int steer);

/* The protocol (times from the end of the relaxation, t = 0 in the log):
 *   spawn at the path's first point heading along its first segment, on the
 *   terrain's local plane; relax ANCHORED (x, y and yaw held, roll, pitch and
 *   height free, as the rest and kick truth maps), then release the anchor;
 *   [0, hold_s)                    braked: target speed 0, wheels held;
 *   [hold_s, hold_s + ramp_s)      target speed ramped linearly from 0 to speed_mps;
 *   then                           speed_mps;
 *   until the goal is reached, max_time_s, the terrain boundary, an overturn,
 *   or (keep_going = 0) the stuck rule. */
typedef struct trav_drive_params {
    double speed_mps;         /* target speed (>= 0; 0 = a braked hold for max_time_s) */
    double lookahead_m;       /* pure-pursuit look-ahead (6 m; adaptive: the longest) */
    double log_rate_hz;       /* rows per second (= measure obs rate, 20) */
    double max_time_s;        /* give up after (0 = hold_s + ramp_s + 30
                                 + 3 x path length / speed when speed > 0) */
    double goal_tol_m;        /* done within this of the last point (1.5 m) */
    trav_sim_params sim;
    trav_measure_params measure;
    double hold_s;            /* braked at the start for this long (0) */
    double ramp_s;            /* target ramped from 0 over this long (0 = a step) */
    int steer;                /* trav_drive_steer (TRAV_STEER_ADAPTIVE) */
    int keep_going;           /* 1: the stuck rule is only logged (row.stuck);
                                 0: the run stops at the first stuck row */
    /* (added with the speed profile and the adaptive follower) */
    double accel_mps2;        /* a speed profile's (and the adaptive follower's)
                                 changes of target: at most this acceleration and
                                 deceleration (0.3 m/s^2, in (0, 10]); a slowdown
                                 starts before the slow segment */
    double lookahead_min_m;   /* adaptive: shortest look-ahead (6 m = no shortening;
                                 (0.5, 100); used as min(this, lookahead_m)) */
    double lat_accel_mps2;    /* adaptive: target <= sqrt(this x R) in turns (0.3 m/s^2;
                                 (0, 10]) */
} trav_drive_params;

TRAV_API trav_drive_params trav_drive_params_default(void);
TRAV_API trav_status trav_drive_params_check(const trav_drive_params *p, trav_error *err);

/* One row per observation (log_rate_hz).  The measures of a row are those of
 * the window [t_s, t_s + tau], with the nominal distance d = the integral of
 * the target speed over the window (v tau at a constant target; smaller in
 * the ramp).  L and E are NaN where d = 0 (windows that start in the hold and
 * end before the ramp or step starts, and every window at speed 0: no
 * distance was asked for, docs/measures.md) and in the last second (window
 * incomplete); A is measured in every complete window. */
typedef struct trav_drive_row {
    double t_s;
    double x_m, y_m, z_m, heading_rad;
    double speed_mps;         /* actual speed of the joint, |v| in 3-D */
    double waist_yaw_rad;
    double s_m;               /* arc length of the nearest path point */
    double L, E, A;           /* of the window that started at t_s (NaN: see above) */
    double power_w;
    double target_speed_mps;  /* the target at t_s */
    int stuck;                /* 1: this window completes the stuck rule (d_tau < 0.2 d,
                                 d > 0, for 5 consecutive rows); 0 also for the last second */
    /* (added with the drive summary) */
    double energy_j;          /* the route energy so far (trav_drive_summary.energy_j):
                                 closed windows plus the open one's work if positive */
    double offline_m;         /* distance of the joint from the path (at s_m) */
} trav_drive_row;

/* What a drive came to (trav_sim_drive_run).  Times are log times (from the
 * end of the relaxation); the brake release is at hold_s.
 *
 * Route energy (one definition, docs/driving.md): the net work of all wheel
 * motors in consecutive windows of measure.tau_s from the brake release, a
 * window with negative net work counting 0 (no regeneration), summed; the
 * last, incomplete window counts its work if positive.  The maps predict it
 * as sum E * E0 * l along the route. */
typedef struct trav_drive_summary {
    int reached;              /* 1: stop == TRAV_DRIVE_GOAL */
    int stop;                 /* trav_drive_stop */
    double t_s;               /* the stop: log time, joint x, y, heading */
    double x_m, y_m, heading_rad;
    double s_m;               /* path arc length at the stop (as row.s_m) */
    double path_length_m;     /* of the polyline */
    double time_s;            /* from the brake release to the stop (>= 0) */
    double distance_m;        /* driven by the joint from the brake release (3-D,
                                 summed over the log rows) */
    double energy_j;          /* route energy (above) */
    double positive_work_j;   /* integral of max(0, motor power) from the release:
                                 every positive burst, for reference */
    double min_L;             /* smallest L of the complete windows that start after
                                 hold_s + ramp_s (NaN if none) */
    double offline_max_m;     /* largest row.offline_m */
    double waist_max_rad;     /* largest |waist yaw| in the last 5 s before the stop */
    double steer_rate_rad_s;  /* mean |d waist yaw / dt| over those 5 s (steering activity) */
    double first_stuck_t_s;   /* first row whose window completes the stuck rule (NaN: none) */
    size_t rows;              /* rows handed to on_row */
} trav_drive_summary;


/* Drive along the polyline xy[2*n] (map coordinates, n >= 2) from its first
 * point, heading towards the second, with the protocol above.
 * Rows go to on_row in time order; *reached = 1 when the goal was reached.
 * Errors: TRAV_E_RANGE when the path leaves the terrain, TRAV_E_INVALID for
 * bad parameters (speed outside [0, 20], negative hold or ramp, unknown
 * steer mode, ...). */
typedef int (*trav_drive_row_fn)(const trav_drive_row *row, void *ud);
TRAV_API trav_status trav_sim_drive(const trav_hmap *hm, const trav_vehicle *v,
                                    const trav_drive_params *p, const double *xy, size_t n,
                                    trav_drive_row_fn on_row, void *ud, int *reached,
                                    trav_error *err);

/* trav_sim_drive with a planned speed profile and a summary.  speed_mps
 * (NULL: p->speed_mps everywhere) holds n targets, one per point: the speed
 * of the segment that starts there (the last one is not driven); each in
 * [0.05, 20] and finite, else TRAV_E_INVALID naming the point.  The target at
 * the joint's arc length s is its segment's speed, lowered ahead of every
 * slower segment so that it decelerates at p->accel_mps2 and reaches the slow
 * speed where that segment starts; a faster segment raises it, at most at
 * accel_mps2, once the joint has passed its first point (docs/driving.md).
 * The start's hold and ramp scale that target as they scale a constant one.
 * A drive that stops (any trav_drive_stop) returns TRAV_OK with the reason in
 * *summary (may be NULL); rows go to on_row (may be NULL). */
TRAV_API trav_status trav_sim_drive_run(const trav_hmap *hm, const trav_vehicle *v,
                                        const trav_drive_params *p, const double *xy,
                                        const double *speed_mps, size_t n,
                                        trav_drive_row_fn on_row, void *ud,
                                        trav_drive_summary *summary, trav_error *err);

/* The check of a speed profile (speed_mps[n] as trav_sim_drive_run takes it),
 * without a simulation: TRAV_E_INVALID naming the first bad point. */
TRAV_API trav_status trav_drive_profile_check(const double *speed_mps, size_t n, trav_error *err);

#ifdef __cplusplus
}
#endif
#endif /* TRAV_SIM_H */
