/* Internal to `trav plan`: the route as field-ready layers (tools/plan_layers.c). */
#ifndef TRAV_TOOLS_PLAN_LAYERS_H
#define TRAV_TOOLS_PLAN_LAYERS_H

#include <trav/plan.h>

typedef struct plan_layers {
    const char *points; /* NULL, or a .csv / .gpkg point layer: a point per vertex with s_m,
                           x, y, z_m, heading_deg, speed_mps, L, E, A, L_bound, cost, cum_cost */
    const char *gpx;    /* NULL, or a GPX track (WGS 84) for field devices */
    const char *dem;    /* NULL, or the DEM whose heights the layers carry (z_m, GPX ele) */
} plan_layers;

/* Before the planning: the outputs writable and not the inputs, the DEM
 * readable.  CLI_OK or the exit code, the error printed. */
int plan_check_layers(const plan_layers *o, const char *maps);

/* Write the layers of `path` (coordinates in the maps' CRS crs_wkt, "" none). */
int plan_write_layers(const plan_layers *o, const char *crs_wkt, const trav_path *path);

#endif
