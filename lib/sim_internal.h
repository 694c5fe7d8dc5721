/* Internals shared by lib/sim.cpp (the vehicle) and lib/sim_run.cpp
 * (collection, truth maps, path driving).  Not installed. */
#ifndef TRAV_SIM_INTERNAL_H
#define TRAV_SIM_INTERNAL_H

#include "trav/sim.h"

/* Solver selection, for the bit-for-bit test (tests/test_sim_solver.c):
 * 0 = the packed solver as built (default), 1 = its exact mode (Bullet's row
 * order, no joint warm starting, every float operation), 2 = Bullet's own
 * btSequentialImpulseConstraintSolver.  Modes 1 and 2 must give identical
 * trajectories.  Call before the spawn. */
#ifdef __cplusplus
extern "C" {
#endif
trav_status trav__sim_select_solver(trav_sim *s, int mode);
#ifdef __cplusplus
}
#endif

#ifdef __cplusplus
const trav_sim_params *trav__sim_params(const trav_sim *s);
const trav_vehicle *trav__sim_vehicle(const trav_sim *s);
#endif

#endif
