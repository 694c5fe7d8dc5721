/* Internal to `trav plan` (tools/cmd_plan.c): the GeoJSON output, which
 * tests/fuzz/fuzz_geojson.c also writes and reads back. */
#ifndef TRAV_TOOLS_PLAN_CLI_H
#define TRAV_TOOLS_PLAN_CLI_H

#include <trav/plan.h>

#include <ogr_srs_api.h>

/* Where the output's coordinates come from: the maps' own (x, y) in metres,
 * or (with --rfc7946) WGS 84 longitude, latitude through OGR. */
typedef struct {
    OGRCoordinateTransformationH ct; /* NULL: the maps' coordinates */
    const char *maps, *maps_sha256, *maps_crs, *version, *command;
    const double *speeds;         /* the speeds planned on, increasing */
    int n_speeds, speed_auto;
    trav_speed_change speed_change;
    const char *const *maps_meta; /* the maps' TRAV_* metadata */
} geojson_ctx;

/* The FeatureCollection of the n paths (planned with params[k]) into out,
 * crash-safe (cli_out): the maps' coordinates with 3 decimals (a crs member
 * naming crs_wkt's EPSG code when it has one), or WGS 84 with 7 decimals
 * through g->ct; per feature the planner's properties, statistics and one
 * speed_mps per coordinate.  CLI_OK, or CLI_FAIL after printing the error. */
int plan_write_geojson(const char *out, const char *crs_wkt, const geojson_ctx *g,
                       trav_path **paths, trav_plan_params *params, int n);

#endif
