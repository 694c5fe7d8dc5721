/*
 * trav/plan.h - optimal paths on traversability maps.
 *
 * Input: the L, E, A maps of one target speed for 8 headings (a sweep's
 * output): value [k][j][i] for heading k * 45 deg (0 = east, counter-
 * clockwise) at the sweep point (i, j) of `grid` (row 0 = north).
 *
 * Grid planner (the paper's): Dijkstra on the 8-connected grid.  A move from
 * point p to its neighbour q in direction k (k = 0 east, 1 north-east, 2 north,
 * ... 7 south-east) has length factor u = 1 (axis) or sqrt 2 (diagonal) and
 * uses the maps of heading k at both ends (trapezoid rule):
 *
 *     cost(p -> q) = u * (c_k(p) + c_k(q)) / 2
 *
 * with the per-point cost c_k of the chosen kind:
 *     TRAV_COST_PAPER       c = E~ / L~ + A          (the paper's eq. for C)
 *     TRAV_COST_LOCOMOTION  c = 1 / L~               (the paper's c_loc)
 *     TRAV_COST_WEIGHTED    c = w_time / L~ + w_energy E~ + w_wear A
 * where L~, E~ are L, E clipped to [clip_min, 1] (clip_min = 0.1, the paper).
 * A point whose value is NaN (outside the terrain) cannot be entered or left
 * in that heading.  A* (params.astar = 1) uses the admissible, consistent
 * heuristic  h = c_min * octile distance  (c_min = the smallest c_k over the
 * maps), so it returns a path of the same optimal cost as Dijkstra.
 *
 * Heading-aware planner (beyond the paper; params.turn_radius_m > 0): the
 * state is (point, heading, straight run).  Each step goes straight or turns
 * by 45 degrees into the neighbouring heading; a turn is allowed only after at
 * least n_min straight steps since the previous turn, n_min = ceil(2 R
 * tan(22.5 deg) / spacing): the two tangent lengths of a 45-degree arc of
 * radius R.  So no zig-zag the vehicle could not drive.  The start heading is
 * free (or fixed by params.start_heading >= 0); reversing is not modelled.
 *
 * Path statistics (Table 3 of the paper), per step with length l = u * spacing
 * and the trapezoid averages of the two ends:
 *     energy  = sum E * E0 * l        (J; E0 = 700 kJ/m)
 *     time    = sum l / (v * L~)      (s; v = the maps' target speed)
 *     max cost = max c over the visited points, min locomotion = min L.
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
} trav_plan_maps;

typedef enum trav_cost_kind {
    TRAV_COST_PAPER = 0,
    TRAV_COST_LOCOMOTION = 1,
    TRAV_COST_WEIGHTED = 2
} trav_cost_kind;

typedef struct trav_plan_params {
    trav_cost_kind cost;
    double w_time, w_energy, w_wear; /* TRAV_COST_WEIGHTED weights (in [0, 1e12], not all 0) */
    double clip_min;                 /* lower clip of L and E, 0.1 */
    double e0_j_per_m;               /* for the energy statistic, 700e3 */
    int astar;                       /* 1 = A* with the admissible heuristic */
    double turn_radius_m;            /* > 0: heading-aware planner */
    int start_heading;               /* -1 = free, else 0..7 (heading-aware only) */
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
    double cost;         /* c_k at this point */
    double cum_cost;     /* accumulated path cost up to here */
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
} trav_path_stats;

typedef struct trav_path trav_path;

/* Plan from (x0, y0) to (x1, y1) (map coordinates, snapped to the nearest
 * sweep point).  Errors: TRAV_E_RANGE start/goal outside the grid,
 * TRAV_E_NONFINITE start/goal on a point with no data, TRAV_E_UNREACHABLE no
 * path, TRAV_E_INVALID bad maps/params, TRAV_E_NOMEM. */
TRAV_API trav_status trav_plan_run(const trav_plan_maps *maps, const trav_plan_params *p,
                                   double x0_m, double y0_m, double x1_m, double y1_m,
                                   trav_path **out, trav_error *err);

TRAV_API void trav_path_destroy(trav_path *path);
TRAV_API size_t trav_path_size(const trav_path *path);
TRAV_API const trav_path_point *trav_path_points(const trav_path *path);
TRAV_API const trav_path_stats *trav_path_get_stats(const trav_path *path);

/* Evaluate an arbitrary path (e.g. planned with another cost) under the
 * maps and params: fills the statistics as trav_plan_run would.  TRAV_E_SHAPE
 * when a point of the path lies outside these maps' grid. */
TRAV_API trav_status trav_path_evaluate(const trav_plan_maps *maps, const trav_plan_params *p,
                                        const trav_path *path, trav_path_stats *out,
                                        trav_error *err);

#ifdef __cplusplus
}
#endif
#endif /* TRAV_PLAN_H */
