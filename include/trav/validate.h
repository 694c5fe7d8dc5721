/*
 * trav/validate.h - the physics validation suite of the forwarder simulation.
 *
 * Every scenario drives (or parks) the vehicle in a situation whose outcome
 * physical law or the paper fixes, and checks the outcome: a braked vehicle
 * holds on a plane below atan(mu) and slides above it, a climb without slip
 * costs m g sin(theta) per metre, flat driving costs nothing (no rolling
 * resistance in the model), the paper's hill is traversed, its ring ditch and
 * 1 m step are not traversable head-on but are at an angle.  The criteria and
 * their physical reasoning are in docs/validation.md; `trav sim validate`
 * prints the table.
 *
 * Scenarios whose verdict depends on the friction coefficient (hold, climb,
 * cross-slope) compare the slope with atan(mu) of the vehicle given: within
 * 2 deg of it the outcome is reported but not judged.
 *
 * Protocol of every run: spawn on the terrain's local plane, relax anchored
 * (x, y, yaw held), release, 1 s braked, then the target speed ramped
 * linearly from 0 over ramp_s (no overshoot), the waist yaw locked (the
 * vehicle drives along its initial heading).  Statistics skip the windows
 * that start during the ramp.
 *
 * Thread safety: trav_sim_validate may be called from any thread; it runs the
 * scenarios on n_threads OpenMP threads, each scenario in its own world, so
 * results do not depend on the thread count.
 */
#ifndef TRAV_VALIDATE_H
#define TRAV_VALIDATE_H

#include "common.h"
#include "error.h"
#include "measures.h"
#include "sim.h"
#include "vehicle.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Verdict of one scenario. */
typedef enum trav_verdict {
    TRAV_VERDICT_FAIL = 0,
    TRAV_VERDICT_PASS = 1,
    TRAV_VERDICT_INFO = 2 /* reported, not judged (e.g. within 2 deg of atan(mu)) */
} trav_verdict;

typedef struct trav_validate_row {
    char name[40];        /* e.g. "hold 28 deg" */
    char group[16];       /* flat, hold, climb, ramp, down, cross, step, hill, ditch, turn */
    char expect[72];      /* the criterion, in words */
    trav_verdict verdict;
    double slope_deg;     /* slope or feature size of the scenario (step height in m) */
    double speed_mps;     /* target speed (0: braked) */
    int n_windows;        /* 1 s windows judged (after the ramp) */
    double L_min, L_mean; /* NaN when no window (braked runs) */
    double E_max, E_mean;
    double A_max;
    int stuck;            /* the paper's stuck rule fired */
    double stuck_t_s;     /* when (s after the drive started), NaN if never */
    double progress;      /* distance along the ground in the initial heading / nominal
                           * (v x (drive time - ramp / 2)) */
    double distance_m;    /* horizontal distance along the initial heading */
    double work_ratio;    /* climbs: motor work per metre / (m g sin theta); ramp: total motor
                           * work / (m g dh), never below 1; turns: work per metre of the
                           * joint's path / Coulomb's scrub bound mu m g (d + w/2) / R
                           * (docs/validation.md); NaN otherwise */
    double creep_m;       /* braked: 3-D displacement over the hold after settling */
    double sideslip_m;    /* displacement across the initial heading (signed, + = left) */
    double max_tilt_deg;  /* largest frame tilt from upright */
    int overturned;
    double min_wheel_load_n; /* smallest single-wheel load over the last 2 s */
    double wall_s;        /* wall time of the scenario */
} trav_validate_row;

typedef struct trav_validate_params {
    trav_sim_params sim;          /* trav_sim_params_default() */
    trav_measure_params measure;  /* trav_measure_params_default() */
    double ramp_s;                /* target speed ramp, 2 s */
    double hold_s;                /* braked hold judged for creep, 8 s */
    const char *only;             /* the scenario of this exact name, else those whose name or
                                   * group contains it; NULL = all */
    int mirror;                   /* 1: mirror every terrain and heading left-right (y -> -y) */
    int n_threads;                /* 0 = OpenMP default */
} trav_validate_params;

TRAV_API trav_validate_params trav_validate_params_default(void);

/* Number of scenarios in the suite (rows of a full run). */
TRAV_API size_t trav_validate_count(void);

/* Run the suite (or the scenarios p->only selects) with vehicle v: rows[cap]
 * receive the results in the suite's order, *n_rows how many ran.  Errors:
 * TRAV_E_INVALID (bad parameters, cap too small), TRAV_E_UNSUPPORTED (built
 * without Bullet), TRAV_E_NOMEM, simulation errors. */
TRAV_API trav_status trav_sim_validate(const trav_vehicle *v, const trav_validate_params *p,
                                       trav_validate_row *rows, size_t cap, size_t *n_rows,
                                       trav_progress_fn progress, void *pud, trav_error *err);

/* ---- the physics fingerprint (docs/validation.md, Fingerprint) ----
 *
 * A short id of the simulator's physics: a fixed set of the suite's smooth
 * scenarios (flat driving, holds below and above atan(mu), two climbs, a
 * descent, a cross-slope, the 0.5 m and 1 m steps, the hill) run with the
 * vehicle v and sim parameters p, their outcomes rounded (L, E, A to 0.01,
 * work ratios to 0.001, distances to 1 cm, tilt to 0.1 deg, windows and the
 * stuck flag exactly) and hashed (FNV-1a, 64 bits) into 16 lower-case hex
 * digits.  It changes when the physics changes (contacts, friction, drives,
 * solver, step, the vehicle, the measures) and not when code is rearranged
 * bit for bit; a change that only moves the last bits of a result keeps it
 * unless a rounded value sits on a rounding edge.  Datasets record it
 * (`sim.fingerprint`), training copies it into the weights, and `make test`
 * fails when the shipped weights were made with another one.  About 1 s of
 * CPU.  TRAV_E_UNSUPPORTED without Bullet.
 *
 * text (may be NULL): the rounded outcomes that were hashed, one scenario a
 * line, NUL-terminated in text_cap bytes (truncated when smaller). */
#define TRAV_SIM_FINGERPRINT_LEN 16
TRAV_API trav_status trav_sim_fingerprint(const trav_vehicle *v, const trav_sim_params *p,
                                          char out[TRAV_SIM_FINGERPRINT_LEN + 1], char *text,
                                          size_t text_cap, trav_error *err);

/* The steered drive's id (`trav sim fingerprint --drive`): the scenarios of
 * trav_sim_fingerprint, the suite's steady turns ("turn 20 deg", "turn at
 * the lock": the waist held, the wheels' speed split) and two drives of
 * trav_sim_drive_run on flat ground (a lattice path reached, a goal missed:
 * the follower and the stop rules) hashed together, so it changes with
 * everything that changes trav_sim_fingerprint and also when only steered
 * driving or the drive tool changes, which collection and the truth maps
 * never use (their waist is locked).  Results of `trav sim drive` (the route
 * benchmark, the report's driven items) are keyed and labelled by it;
 * datasets and weights by trav_sim_fingerprint.  Same arguments and errors. */
TRAV_API trav_status trav_sim_drive_fingerprint(const trav_vehicle *v, const trav_sim_params *p,
                                                char out[TRAV_SIM_FINGERPRINT_LEN + 1], char *text,
                                                size_t text_cap, trav_error *err);

/* Name of a verdict: "FAIL", "pass", "info". */
TRAV_API const char *trav_verdict_name(trav_verdict v);

#ifdef __cplusplus
}
#endif
#endif /* TRAV_VALIDATE_H */
