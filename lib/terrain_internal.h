/* Internals shared by the terrain generators. */
#ifndef TRAV_TERRAIN_INTERNAL_H
#define TRAV_TERRAIN_INTERNAL_H

#include "trav/terrain.h"

/* The square grid of a generated terrain: n = round(size/cell) + 1 nodes per
 * side, south-west node at (0, 0).  Validates size and cell (finite,
 * positive, at least 2 cells, at most TRAV_GRID_MAX_DIM nodes per side and
 * TRAV_TERRAIN_MAX_NODES nodes) before anything is allocated. */
trav_status trav__terrain_grid(double size_m, double cell_m, trav_grid *g,
                               trav_error *err);

static inline double trav__lerp(double a, double b, double t) { return a + (b - a) * t; }

#endif
