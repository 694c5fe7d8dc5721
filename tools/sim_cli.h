/* Internal to `trav sim`: what tools/cmd_sim.c (the command, truth, drive)
 * and tools/sim_collect.c (collect) share. */
#ifndef TRAV_TOOLS_SIM_CLI_H
#define TRAV_TOOLS_SIM_CLI_H

#include "raster.h"

#include <trav/hmap.h>
#include <trav/vehicle.h>

/* For the simulation command CMD: the output OUT (cli_check_output; NULL or
 * "-" = stdout), the vehicle (a path, a bare NAME found as vehicles/NAME.ini,
 * or the default when vehicle_path is NULL), the terrain (read with the DEM
 * checks of every terrain reader, warnings printed), and last a simulator in
 * this build.  CLI_OK, or an error printed and *hm NULL. */
int sim_load_common(const char *cmd, const char *terrain, const char *vehicle_path,
                    const char *out, trav_hmap **hm, raster_georef *geo, trav_vehicle *v);

/* trav sim collect (argv[0] = "collect"). */
int sim_collect(int argc, char **argv);

/* trav sim drive (argv[0] = "drive"; tools/sim_drive.c). */
int sim_drive(int argc, char **argv);

/* The --path file of trav sim drive: CSV "x,y[,speed]" lines or the first
 * GeoJSON LineString (with properties.speed_mps): *xy receives 2 * *n
 * malloc'd doubles, *speed *n speeds or NULL when the file gives none.  At
 * least 2 points.  CLI_OK, or CLI_FAIL after printing the error
 * (tests/fuzz/fuzz_path.c reads it too). */
int sim_drive_read_path(const char *path, double **xy, double **speed, size_t *n);

#endif
