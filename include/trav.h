/*
 * trav.h - libtrav umbrella header.
 *
 * libtrav predicts how well a heavy forestry vehicle (an 8-wheel bogie
 * forwarder) can drive over rough terrain and plans routes with it, after
 * Wallin et al., "Learning multiobjective rough terrain traversability".
 *
 * Modules (each header documents its own conventions and thread safety):
 *   trav/common.h    status codes, version, logging, trav_pose
 *   trav/error.h     trav_error: the message that goes with a failed call
 *   trav/hmap.h      heightmaps (grid convention, bilinear height/gradient)
 *   trav/patch.h     the 64x32 heading-aligned local heightmap (model input)
 *   trav/measures.h  locomotion L, energy E, acceleration A over 1 s windows
 *   trav/terrain.h   procedural and synthetic terrains, resampling
 *   trav/dataset.h   simulation datasets (.trd)
 *   trav/plan.h      Dijkstra / A* / heading-aware planning on maps
 *   trav/vehicle.h   the vehicle description (vehicles/forwarder.ini)
 *   trav/sim.h       the Bullet forwarder simulation: collect, truth, drive
 *   trav/cnn.h       the network: TRVW weights, the C forward pass
 *   trav/sweep.h     traversability maps: the network swept over a terrain
 *   trav/dem.h       the DEM input checks (units, CRS, heights, slopes)
 *
 * Pictures (PNG maps, colour bars, layouts, OSMesa 3D renders) are not part
 * of this library: they are libtrav-render, <trav_render.h> (trav/image.h,
 * trav/render3d.h), a second library built and installed with this one, so
 * that libtrav itself needs only Bullet, zlib, OpenMP and libm.
 *
 * Minimal use:
 *   #include <trav.h>
 *   trav_error err;
 *   trav_hmap *hm;
 *   trav_grid g = { 501, 501, 0.1, 0.0, 50.0 };
 *   if (trav_hmap_create(&g, NULL, &hm, &err)) { puts(err.msg); return 1; }
 *   float patch[TRAV_PATCH_SIZE];
 *   trav_pose p = { 25.0, 25.0, 0.0 };
 *   trav_patch_sample(hm, &p, patch);
 *   trav_hmap_destroy(hm);
 */
#ifndef TRAV_H
#define TRAV_H

#include "trav/common.h"
#include "trav/error.h"
#include "trav/hmap.h"
#include "trav/patch.h"
#include "trav/measures.h"
#include "trav/terrain.h"
#include "trav/dataset.h"
#include "trav/plan.h"
#include "trav/vehicle.h"
#include "trav/sim.h"
#include "trav/cnn.h"
#include "trav/sweep.h"
#include "trav/validate.h"
#include "trav/dem.h"
#include "trav/outfile.h"

#endif
