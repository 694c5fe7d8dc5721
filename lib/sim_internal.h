/* Internals shared by lib/sim.cpp (the vehicle), lib/sim_run.cpp
 * (collection, path driving), lib/sim_truth.cpp (truth maps) and lib/sim_validate.c.  Not installed. */
#ifndef TRAV_SIM_INTERNAL_H
#define TRAV_SIM_INTERNAL_H

#include "trav/sim.h"
#include "trav/measures.h"

/* Solver selection, for the bit-for-bit test (tests/test_sim_solver.c):
 * 0 = the packed solver as built (default), 1 = its exact mode (Bullet's row
 * order, no joint warm starting, every float operation), 2 = Bullet's own
 * btSequentialImpulseConstraintSolver.  Modes 1 and 2 must give identical
 * trajectories.  Call before the spawn. */
#ifdef __cplusplus
extern "C" {
#endif
trav_status trav__sim_select_solver(trav_sim *s, int mode);
/* Steered wheel speeds (lib/sim.cpp, wheel_speeds): 1 (the default) each
 * wheel at its no-slip speed for the waist angle, 0 every wheel at v / r (the
 * paper's, a locked drive), for the validation suite's comparison. */
trav_status trav__sim_set_wheel_split(trav_sim *s, int on);

/* lib/sim_observe.c: the meter observation of a state (3-D, pitch + = nose
 * up), and the pure-pursuit articulation angle toward the look-ahead point
 * (lx, ly) seen from the joint against the front frame's heading:
 * atan(2 sin(alpha) / distance x base), base = bogie-to-bogie distance. */
trav_meter_obs trav__meter_obs(const trav_sim_state *st);
double trav__pursuit_steer(const trav_sim_state *st, double lx, double ly, double base_m);
/* Pure pursuit for an articulated vehicle (the adaptive follower): the arc
 * through (lx, ly) tangent to the joint's direction of motion, and the waist
 * angle that makes the joint run on it by the articulated-steering
 * kinematics (front bogie pivots a ahead of the joint, rear b behind),
 * clamped to +-lock. */
double trav__pursuit_steer_articulated(const trav_sim_state *st, double lx, double ly, double a,
                                       double b, double lock);
#ifdef __cplusplus
}
#endif

#ifdef __cplusplus
#include <exception>
#include <new>

const trav_sim_params *trav__sim_params(const trav_sim *s);
const trav_vehicle *trav__sim_vehicle(const trav_sim *s);

/* The C API's C++ guard: no exception crosses into C.  A function body
 * between TRY_BEGIN and TRY_END (needs trav_error *err) returns
 * TRAV_E_NOMEM for a std::bad_alloc (the project's new and std::vector, and
 * Bullet's allocations through lib/sim_alloc.cpp), TRAV_E_INTERNAL with its
 * what() for another std::exception, TRAV_E_INTERNAL for anything else.
 * Whatever was built on the way is freed by the destructors (RAII). */
#define TRY_BEGIN try {
#define TRY_END TRY_END_DO((void)0)
/* the same, running on_fail first */
#define TRY_END_DO(on_fail)                                                                     \
    }                                                                                           \
    catch (const std::bad_alloc &) {                                                            \
        on_fail;                                                                                \
        return (trav_status)trav_error_set(err, TRAV_E_NOMEM, "sim: out of memory");            \
    }                                                                                           \
    catch (const std::exception &e) {                                                           \
        on_fail;                                                                                \
        return (trav_status)trav_error_set(err, TRAV_E_INTERNAL, "sim: internal error (%s)",    \
                                           e.what());                                           \
    }                                                                                           \
    catch (...) {                                                                               \
        on_fail;                                                                                \
        return (trav_status)trav_error_set(err, TRAV_E_INTERNAL, "sim: internal error (C++ "    \
                                                                 "exception)");                 \
    }
#endif

#endif
