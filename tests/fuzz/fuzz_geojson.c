/* Fuzz trav plan's GeoJSON output read back by the CLI's path readers.
 * The input makes small maps and a plan (trav_plan_run): its bytes give the
 * grid (2..8 x 2..8 points, cell, origin, which can be far from 0), the cost
 * kind, A*, the heading-aware radius, the floor, start, goal and speed, L,
 * E, A per heading and point (byte 255 = NaN), and the rest is the command
 * line the provenance quotes.  The path is written by plan_write_geojson
 * (tools/cmd_plan.c, as trav plan -o writes it) and read back by
 *   cli_geojson_linestring + cli_geojson_linestring_numbers (tools/cli.c),
 *   sim_drive_read_path (trav sim drive --path) and
 *   load_paths (trav render --path, with the legend name from the properties);
 * the coordinates must come back within the printed precision (3 decimals),
 * one speed_mps per coordinate within its 4 significant digits. */
#include "fuzz.h"

#include "cli.h"
#include "plan_cli.h"
#include "raster.h"
#include "render_cli.h"
#include "sim_cli.h"

#include <math.h>
#include <cpl_conv.h>
#include <ogr_srs_api.h>

#define NMAX 8

static char utm_wkt[4096];

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    OGRSpatialReferenceH s = OSRNewSpatialReference(NULL);
    char *w = NULL;
    if (s && OSRImportFromEPSG(s, 32605) == OGRERR_NONE && OSRExportToWkt(s, &w) == OGRERR_NONE)
        snprintf(utm_wkt, sizeof utm_wkt, "%s", w);
    CPLFree(w);
    if (s) OSRDestroySpatialReference(s);
    return 0;
}

typedef struct {
    const uint8_t *p;
    size_t left;
} bytes;

static unsigned next(bytes *b, unsigned dflt)
{
    if (!b->left) return dflt;
    b->left--;
    return *b->p++;
}

static void close_to(double got, double want, double tol, const char *what, size_t k)
{
    FUZZ_CHECK(fabs(got - want) <= tol, "%s %zu: wrote %.17g, read back %.17g (tolerance %g)", what,
               k, want, got, tol);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 4096) return 0;
    bytes b = {data, size};
    int nx = 2 + (int)(next(&b, 3) % (NMAX - 1)), ny = 2 + (int)(next(&b, 3) % (NMAX - 1));
    double cell = pow(10.0, (double)(next(&b, 2) % 5) - 2.0) * (1.0 + next(&b, 0) / 64.0);
    int32_t ix = (int32_t)(next(&b, 0) | next(&b, 0) << 8 | next(&b, 0) << 16 | next(&b, 0) << 24);
    int32_t iy = (int32_t)(next(&b, 0) | next(&b, 0) << 8 | next(&b, 0) << 16 | next(&b, 0) << 24);
    double x0 = ix / 128.0 + next(&b, 0) / 997.0, y0 = iy / 128.0 + next(&b, 0) / 991.0;
    unsigned mode = next(&b, 0);
    trav_plan_params pp = trav_plan_params_default();
    pp.cost = (trav_cost_kind)(mode % 3);
    pp.astar = (mode >> 2) & 1;
    if ((mode >> 3) & 1) pp.turn_radius_m = cell * (1 + (mode >> 4) % 4);
    pp.min_l = (next(&b, 0) % 4) * 0.2;
    int crs = (mode >> 6) & 1;
    int fi = (int)(next(&b, 0) % (unsigned)nx), fj = (int)(next(&b, 0) % (unsigned)ny);
    int ti = (int)(next(&b, 1) % (unsigned)nx), tj = (int)(next(&b, 1) % (unsigned)ny);
    double speed = 0.2 + next(&b, 55) / 50.0;
    size_t np = (size_t)nx * (size_t)ny * 8;
    float L[NMAX * NMAX * 8], E[NMAX * NMAX * 8], A[NMAX * NMAX * 8];
    float *maps[3] = {L, E, A};
    const float dflt[3] = {0.9f, 0.3f, 0.2f};
    for (int m = 0; m < 3; m++)
        for (size_t k = 0; k < np; k++) {
            unsigned v = b.left ? next(&b, 0) : 256;
            maps[m][k] = v == 255 ? NAN : v == 256 ? dflt[m] : (float)v / 254.0f;
        }
    char command[201];
    size_t cl = b.left < 200 ? b.left : 200;
    memcpy(command, b.p, cl);
    command[cl] = 0;

    trav_plan_maps pm;
    memset(&pm, 0, sizeof pm);
    pm.grid = (trav_grid){nx, ny, cell, x0, y0};
    pm.L = L;
    pm.E = E;
    pm.A = A;
    pm.speed_mps = speed;
    trav_path *route = NULL;
    trav_error err;
    if (trav_plan_run(&pm, &pp, x0 + fi * cell, y0 - fj * cell, x0 + ti * cell, y0 - tj * cell, &route,
                      &err) != TRAV_OK)
        return 0;

    char fn[300];
    fuzz_path(fn, sizeof fn, "plan.geojson");
    geojson_ctx gj;
    memset(&gj, 0, sizeof gj);
    double speeds[1] = {speed};
    const char *meta[] = {"TRAV_VERSION=0.2.0", "TRAV_COMMAND=trav sweep \"x\"\n\t\x01", "OTHER=1", NULL};
    gj.maps = "maps.tif";
    gj.maps_sha256 = "0123";
    gj.maps_crs = crs ? "WGS 84 / UTM zone 5N" : "none";
    gj.version = TRAV_VERSION_STRING;
    gj.command = command;
    gj.speeds = speeds;
    gj.n_speeds = 1;
    gj.maps_meta = meta;
    const char *wkt = crs ? utm_wkt : "";
    FUZZ_CHECK(plan_write_geojson(fn, wkt, &gj, &route, &pp, 1) == CLI_OK, "writing %s", fn);

    size_t n = trav_path_size(route), nw = n + (n == 1); /* one point is written twice */
    const trav_path_point *pt = trav_path_points(route);
    char *text = cli_slurp(fn, NULL);
    FUZZ_CHECK(text != NULL, "reading %s back", fn);
    if (getenv("FUZZ_SHOW")) fputs(text, stderr); /* replaying one input: what was written */

    /* tools/cli.c */
    double *xy = NULL, *sp = NULL;
    size_t n2 = 0, ns = 0;
    char why[256];
    FUZZ_CHECK(cli_geojson_linestring(text, &xy, &n2, why, sizeof why) == 0, "%s\n%s", why, text);
    FUZZ_CHECK(n2 == nw, "%zu coordinates of %zu", n2, nw);
    for (size_t k = 0; k < nw; k++) {
        const trav_path_point *q = &pt[k < n ? k : 0];
        close_to(xy[2 * k], q->x_m, 0.0005 + 4e-16 * fabs(q->x_m), "x", k);
        close_to(xy[2 * k + 1], q->y_m, 0.0005 + 4e-16 * fabs(q->y_m), "y", k);
    }
    FUZZ_CHECK(cli_geojson_linestring_numbers(text, "speed_mps", &sp, &ns, why, sizeof why) == 0,
               "speed_mps: %s", why);
    FUZZ_CHECK(ns == nw, "%zu speeds for %zu coordinates", ns, nw);
    for (size_t k = 0; k < ns; k++) close_to(sp[k], speed, 5.0001e-4 * speed, "speed", k);
    free(xy);
    free(sp);

    /* trav sim drive --path */
    double *dxy = NULL, *dsp = NULL;
    size_t dn = 0;
    FUZZ_CHECK(sim_drive_read_path(fn, &dxy, &dsp, &dn) == CLI_OK, "sim drive cannot read it");
    FUZZ_CHECK(dn == nw && dsp != NULL, "sim drive: %zu points, speeds %s", dn, dsp ? "yes" : "no");
    free(dxy);
    free(dsp);

    /* trav render --path on these maps */
    raster_georef map;
    memset(&map, 0, sizeof map);
    map.grid = pm.grid;
    snprintf(map.crs_wkt, sizeof map.crs_wkt, "%s", wkt);
    path paths[4];
    memset(paths, 0, sizeof paths);
    int npaths = 0;
    FUZZ_CHECK(load_paths(fn, &map, paths, &npaths, 4) == CLI_OK, "render cannot read it");
    FUZZ_CHECK(npaths == 1 && paths[0].n == nw, "render: %d paths", npaths);
    for (size_t k = 0; k < nw; k++) {
        const trav_path_point *q = &pt[k < n ? k : 0];
        close_to(paths[0].xy[2 * k], q->x_m, 0.0005 + 4e-16 * fabs(q->x_m), "render x", k);
        close_to(paths[0].xy[2 * k + 1], q->y_m, 0.0005 + 4e-16 * fabs(q->y_m), "render y", k);
    }
    const char *kind = pp.cost == TRAV_COST_PAPER ? "paper" : pp.cost == TRAV_COST_LOCOMOTION ? "locomotion" : "weighted";
    FUZZ_CHECK(!strncmp(paths[0].name, kind, strlen(kind)), "legend name '%s' (cost %s)", paths[0].name,
               kind);
    free(paths[0].xy);

    free(text);
    trav_path_destroy(route);
    return 0;
}
