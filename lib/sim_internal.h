/* Internals shared by lib/sim.cpp (the vehicle) and lib/sim_run.cpp
 * (collection, truth maps, path driving).  Not installed. */
#ifndef TRAV_SIM_INTERNAL_H
#define TRAV_SIM_INTERNAL_H

#include "trav/sim.h"

#ifdef __cplusplus
const trav_sim_params *trav__sim_params(const trav_sim *s);
const trav_vehicle *trav__sim_vehicle(const trav_sim *s);
#endif

#endif
