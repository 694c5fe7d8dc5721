/* Fuzz the path files the CLI reads (CSV "x,y[,speed]" lines and GeoJSON):
 *   - trav sim drive --path: sim_drive_read_path (tools/sim_drive.c: its CSV
 *     reader, or cli_geojson_linestring + cli_geojson_linestring_numbers of
 *     tools/cli.c for GeoJSON);
 *   - trav render --path: load_paths (tools/render_paths.c: every
 *     "coordinates" array or x,y text, the legend names from the features'
 *     properties), then finish_names;
 *   - the GeoJSON functions of tools/cli.c on the text directly.
 * Every point a reader returns must be finite; the CSV speeds must be in the
 * range the reader promises.  The readers take a file name: the input is
 * written to a file in a scratch directory of tmpfs. */
#include "fuzz.h"

#include "cli.h"
#include "raster.h"
#include "render_cli.h"
#include "sim_cli.h"

#include <math.h>

static void check_points(const double *xy, size_t n, const char *who)
{
    for (size_t k = 0; k < 2 * n; k++)
        FUZZ_CHECK(isfinite(xy[k]), "%s: point %zu is not finite", who, k / 2);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 65536) return 0;
    char fn[300];
    fuzz_path(fn, sizeof fn, "path.geojson");
    fuzz_write_file(fn, data, size);

    /* trav sim drive */
    double *xy = NULL, *speed = NULL;
    size_t n = 0;
    if (sim_drive_read_path(fn, &xy, &speed, &n) == CLI_OK) {
        FUZZ_CHECK(n >= 2, "sim drive: %zu points", n);
        check_points(xy, n, "sim drive");
        for (size_t k = 0; speed && k < n; k++)
            FUZZ_CHECK(speed[k] >= 0.05 && speed[k] <= 20, "sim drive: speed[%zu] = %g", k,
                       speed[k]);
        free(xy);
        free(speed);
    }

    /* trav render --path, on a map of 1001 x 1001 one-metre cells around
     * the origin (a path with no point on it is refused) */
    raster_georef map;
    memset(&map, 0, sizeof map);
    map.grid = (trav_grid){1001, 1001, 1.0, -500.0, 500.0};
    path paths[8];
    memset(paths, 0, sizeof paths);
    int np = 0;
    int rc = load_paths(fn, &map, paths, &np, 8);
    FUZZ_CHECK(np >= 0 && np <= 8, "render: %d paths", np);
    if (rc == CLI_OK) {
        for (int k = 0; k < np; k++) check_points(paths[k].xy, paths[k].n, "render");
        finish_names(paths, np);
        for (int k = 0; k < np; k++)
            FUZZ_CHECK(memchr(paths[k].name, 0, sizeof paths[k].name), "render: name unterminated");
    }
    for (int k = 0; k < np; k++) free(paths[k].xy);

    /* tools/cli.c's GeoJSON reader on the text */
    char *text = fuzz_text(data, size), why[256];
    double *gxy = NULL, *vals = NULL;
    size_t gn = 0, nv = 0;
    if (cli_geojson_linestring(text, &gxy, &gn, why, sizeof why) == 0) {
        check_points(gxy, gn, "cli_geojson_linestring");
        free(gxy);
    } else {
        FUZZ_CHECK(memchr(why, 0, sizeof why), "why unterminated");
    }
    if (cli_geojson_linestring_numbers(text, "speed_mps", &vals, &nv, why, sizeof why) == 0)
        free(vals);
    free(text);
    return 0;
}
