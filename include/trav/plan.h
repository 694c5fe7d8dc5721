/*
 * trav/plan.h - optimal paths on traversability maps.
 *
 * Input: the L, E, A maps of one target speed for 8 headings (a sweep's
 * output): value [k][j][i] for heading k * 45 deg (0 = east, counter-
 * clockwise) at the sweep point (i, j) of `grid` (row 0 = north); or several
 * such map sets, one per target speed (trav_plan_run_speeds).
 *
 * Grid planner (the paper's): Dijkstra on the 8-connected grid.  A move from
 * point p to its neighbour q in direction k (k = 0 east, 1 north-east, 2 north,
 * ... 7 south-east) at speed v has length factor u = 1 (axis) or sqrt 2
 * (diagonal) and uses the maps of heading k and speed v at both ends
 * (trapezoid rule):
 *
 *     cost(p -> q) = u * (c_kv(p) + c_kv(q)) / 2
 *
 * with the per-point cost c_kv of the chosen kind:
 *     TRAV_COST_PAPER       c = E~ / L~ + A                (the paper's eq. for C)
 *     TRAV_COST_LOCOMOTION  c = r / L~                     (the paper's c_loc)
 *     TRAV_COST_WEIGHTED    c = w_time r / L~ + w_energy E~ + w_wear A
 * where L~, E~ are L, E clipped to [clip_min, 1] (clip_min = 0.1, the paper),
 * A is clipped to [0, 1], and r = v_max / v is the time factor of the move's
 * speed: the time per metre, l / (v L~) per l, in units of the time per metre
 * at the fastest speed of the maps (v_max) on perfect ground.  With one speed
 * r = 1 and the costs are the paper's.  So a faster speed is rewarded only
 * through the time term (r smaller) and penalised through its own, usually
 * worse, L, E and A; the paper's cost has no time term: with several speeds
 * it picks the speed that drives with the least energy and wear.
 *
 * A point whose value is NaN (outside the terrain) cannot be entered or left
 * in that heading.  A* (params.astar = 1) uses the admissible, consistent
 * heuristic  h = c_min * octile distance  (c_min = the smallest c over the
 * maps), so it returns a path of the same optimal cost as Dijkstra.
 *
 * Risk (beyond the paper; params.risk_k = K > 0, needs the maps' standard
 * deviations L_std, E_std, A_std, an ensemble sweep): every cost uses the
 * bounds  L - K sL,  E + K sE,  A + K sA  in place of L, E, A (then the
 * clipping above).  Floor (params.min_l = X > 0): a pose (point, heading,
 * speed) whose L bound (L - K sL; L itself when K = 0) is below X cannot be
 * entered or left.  When the floor leaves no route, trav_plan_run refuses
 * with TRAV_E_REFUSED; its message gives the floor and the lowest L bound of
 * the best route without the floor, and where it is.
 *
 * Speed choice (beyond the paper; trav_plan_run_speeds with several map
 * sets, speeds strictly increasing): the state includes the speed index of
 * the last move, and each move picks its own speed under params.speed_change:
 * TRAV_SPEED_STEP (default) at most one step up or down the speed list from
 * the previous move (the vehicle accelerates and brakes between neighbouring
 * target speeds), TRAV_SPEED_FREE any speed, TRAV_SPEED_FIXED one speed for
 * the whole route (the best one).  The first move's speed is free.
 *
 * Heading-aware planner (beyond the paper; params.turn_radius_m > 0): the
 * state is (point, heading, straight run[, speed]).  Each step goes straight
 * or turns by 45 degrees into the neighbouring heading; a turn is allowed
 * only after at least n_min straight steps since the previous turn, n_min =
 * ceil(2 R tan(22.5 deg) / spacing): the two tangent lengths of a 45-degree
 * arc of radius R.  So no zig-zag the vehicle could not drive.  The start
 * heading is free (or fixed by params.start_heading >= 0); reversing is not
 * modelled.  It combines with risk, floor and speed choice.
 *
 * Route statistics (Table 3 of the paper; docs/planning.md "Energy and time
 * of a route"), per step with length l = u * spacing, speed v of the step, and
 * the trapezoid averages of the two ends of the maps of that step's heading
 * and speed (the maps' own values, not the risk bounds):
 *     energy  = sum E * E0 * l        (J; E0 = 700 kJ/m: E is the net motor
 *                                      work per 1 s window per metre, a window
 *                                      with negative work counting 0)
 *               + k_turn * turn       (J; the turns' scrub, which the maps'
 *                                      straight windows do not hold: turn =
 *                                      the route's heading change in radians,
 *                                      the total variation of the heading of
 *                                      6 m chords along it (a follower's
 *                                      look-ahead: grid zig-zags cancel),
 *                                      k_turn = params.turn_j_per_rad)
 *     time    = sum l / (v * L~)      (s; v = the step's target speed)
 *     max cost = max c over the visited points, min locomotion = min L,
 *     min L bound = min (L - K sL).
 *
 * Thread safety: reentrant; the maps are only read.
 */
#ifndef TRAV_PLAN_H
#define TRAV_PLAN_H

#include "common.h"
#include "error.h"
#include "hmap.h"
#include "sweep.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TRAV_PLAN_HEADINGS 8

typedef struct trav_plan_maps {
    trav_grid grid;     /* the sweep points */
    const float *L;     /* heading k's map at L + k * heading_stride: [ny][nx] */
    const float *E;     /* the same layout */
    const float *A;     /* the same layout */
    double speed_mps;   /* target speed of the maps (for the time statistic) */
    size_t heading_stride; /* floats from one heading's map to the next; 0 = ny * nx
                              (three packed [8][ny][nx] arrays).  A sweep's output
                              has 3 * ny * nx: see trav_plan_maps_from_sweep. */
    /* Optional (NULL = none): the standard deviations of L, E, A (an ensemble
     * sweep, trav_sweep_run_spread / trav sweep --uncertainty), in the same
     * layout and stride as L, E, A.  Needed by params.risk_k > 0. */
    const float *L_std;
    const float *E_std;
    const float *A_std;
} trav_plan_maps;

typedef enum trav_cost_kind {
    TRAV_COST_PAPER = 0,
    TRAV_COST_LOCOMOTION = 1,
    TRAV_COST_WEIGHTED = 2
} trav_cost_kind;

/* How the speed may change between consecutive moves (trav_plan_run_speeds). */
typedef enum trav_speed_change {
    TRAV_SPEED_STEP = 0,  /* at most one step up or down the speed list */
    TRAV_SPEED_FREE = 1,  /* any speed */
    TRAV_SPEED_FIXED = 2  /* one speed for the whole route */
} trav_speed_change;

typedef struct trav_plan_params {
    trav_cost_kind cost;
    double w_time, w_energy, w_wear; /* TRAV_COST_WEIGHTED weights (in [0, 1e12], not all 0) */
    double clip_min;                 /* lower clip of L and E, 0.1 */
    double e0_j_per_m;               /* for the energy statistic, 700e3 */
    int astar;                       /* 1 = A* with the admissible heuristic */
    double turn_radius_m;            /* > 0: heading-aware planner */
    int start_heading;               /* -1 = free, else 0..7 (heading-aware only) */
    double risk_k;                   /* K in [0, 100]: cost on L - K sL, E + K sE, A + K sA;
                                        > 0 needs the maps' std (0 = the maps' values) */
    double min_l;                    /* floor X in [0, 1] on the L bound; 0 = no floor */
    trav_speed_change speed_change;  /* several speeds: TRAV_SPEED_STEP (default) */
    double turn_j_per_rad;           /* the energy statistic's turning term, J per radian of
                                        heading change, in [0, 1e9]: 31e3 (the built-in
                                        forwarder, measured on calibration terrains:
                                        docs/planning.md); 0 = the
                                        maps' straight windows alone (the paper's). The search
                                        does not price turns (the costs are the paper's). */
} trav_plan_params;

TRAV_API trav_plan_params trav_plan_params_default(void);

/* The planner's view of one speed of a sweep's output (trav/sweep.h:
 * [speed][heading][measure][ny][nx]), without copying: L, E, A and the heading
 * stride point into `maps`.  The sweep must have the planner's 8 headings,
 * k * 45 deg in order (the default).  TRAV_E_INVALID otherwise, or when
 * speed_index is out of range. */
TRAV_API trav_status trav_plan_maps_from_sweep(const float *maps, const trav_grid *points,
                                               const trav_sweep_params *sweep, size_t speed_index,
                                               trav_plan_maps *out, trav_error *err);

typedef struct trav_path_point {
    int64_t i, j;        /* sweep point */
    double x_m, y_m;     /* its map coordinates */
    int heading;         /* heading index of the move that reached it (start: of the first move) */
    float L, E, A;       /* the maps' values at this point for that heading */
    double cost;         /* c_kv at this point */
    double cum_cost;     /* accumulated path cost up to here */
    int speed_index;     /* speed (index into the map sets) of the move that reached it
                            (start: of the first move); 0 with one map set */
    double speed_mps;    /* that speed */
    float L_bound;       /* L - K sL there (= L when risk_k = 0) */
} trav_path_point;

typedef struct trav_path_stats {
    double total_cost;
    double max_cost;       /* max c over the path's points */
    double min_L;          /* min L over the path's points */
    double length_m;
    double energy_j;
    double time_s;
    int64_t n_turns;       /* heading changes */
    int64_t expanded;      /* states expanded by the search */
    double min_L_bound;    /* min (L - K sL) over the path's points (= min_L when K = 0) */
    int64_t min_L_bound_at; /* index of the path point where it is */
    double turn_rad;       /* the route's heading change (6 m chords, radians) */
    double energy_turn_j;  /* its share of energy_j: turn_j_per_rad * turn_rad */
} trav_path_stats;

typedef struct trav_path trav_path;

/* Check the parameters alone (ranges, enum values): TRAV_E_INVALID naming
 * the first bad one. */
TRAV_API trav_status trav_plan_params_check(const trav_plan_params *p, trav_error *err);

/* Plan from (x0, y0) to (x1, y1) (map coordinates, snapped to the nearest
 * sweep point).  Errors: TRAV_E_RANGE start/goal outside the grid,
 * TRAV_E_NONFINITE start/goal on a point with no data, TRAV_E_UNREACHABLE no
 * path, TRAV_E_REFUSED no path above the floor params.min_l (there is one
 * without it: the message says what it would need), TRAV_E_INVALID bad
 * maps/params (risk_k > 0 without the std maps), TRAV_E_NOMEM. */
TRAV_API trav_status trav_plan_run(const trav_plan_maps *maps, const trav_plan_params *p,
                                   double x0_m, double y0_m, double x1_m, double y1_m,
                                   trav_path **out, trav_error *err);

/* The same with speed choice: maps[0..n_speeds-1] are the map sets of the
 * target speeds maps[s].speed_mps, strictly increasing, on the same grid (and
 * all with std maps when risk_k > 0).  n_speeds = 1 is trav_plan_run.  The
 * path's points carry the speed of each move (trav_path_point.speed_index). */
TRAV_API trav_status trav_plan_run_speeds(const trav_plan_maps *maps, size_t n_speeds,
                                          const trav_plan_params *p, double x0_m, double y0_m,
                                          double x1_m, double y1_m, trav_path **out,
                                          trav_error *err);

TRAV_API void trav_path_destroy(trav_path *path);
TRAV_API size_t trav_path_size(const trav_path *path);
TRAV_API const trav_path_point *trav_path_points(const trav_path *path);
TRAV_API const trav_path_stats *trav_path_get_stats(const trav_path *path);

/* Evaluate an arbitrary path (e.g. planned with another cost) under the
 * maps and params: fills the statistics as trav_plan_run would (the floor
 * is not applied: a path below it is evaluated, and min_L_bound shows it).
 * With one map set every step is evaluated at its speed, whatever speed the
 * path was planned at.  TRAV_E_SHAPE when a point of the path lies outside
 * these maps' grid. */
TRAV_API trav_status trav_path_evaluate(const trav_plan_maps *maps, const trav_plan_params *p,
                                        const trav_path *path, trav_path_stats *out,
                                        trav_error *err);

/* The same on several map sets (as trav_plan_run_speeds): each step at the
 * speed its point records; TRAV_E_SHAPE when a speed index is >= n_speeds. */
TRAV_API trav_status trav_path_evaluate_speeds(const trav_plan_maps *maps, size_t n_speeds,
                                               const trav_plan_params *p, const trav_path *path,
                                               trav_path_stats *out, trav_error *err);

#ifdef __cplusplus
}
#endif
#endif /* TRAV_PLAN_H */
