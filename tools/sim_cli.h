/* Internal to `trav sim`: what tools/cmd_sim.c (the command, truth, drive)
 * and tools/sim_collect.c (collect) share. */
#ifndef TRAV_TOOLS_SIM_CLI_H
#define TRAV_TOOLS_SIM_CLI_H

#include "raster.h"

#include <trav/hmap.h>
#include <trav/vehicle.h>

/* The terrain (read with the DEM checks of every terrain reader, warnings
 * printed) and the vehicle (a path, a bare NAME found as vehicles/NAME.ini,
 * or the default when vehicle_path is NULL).  CLI_OK or an error printed. */
int sim_load_common(const char *terrain, const char *vehicle_path, trav_hmap **hm,
                    raster_georef *geo, trav_vehicle *v);

/* trav sim collect (argv[0] = "collect"). */
int sim_collect(int argc, char **argv);

#endif
