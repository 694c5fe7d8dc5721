/* trav plan: optimal paths on the maps of `trav sweep` (see trav/plan.h). */
#include "cli.h"
#include "maps.h"
#include "raster.h"

#include <trav/plan.h>

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <ogr_srs_api.h>
#include <cpl_error.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static void usage(FILE *f)
{
    fprintf(f,
            "usage: trav plan --maps MAPS.tif --from X,Y --to X,Y [options] -o PATH.geojson\n"
            "\n"
            "Optimal path between two points on the L, E, A maps of `trav sweep` (8 headings).\n"
            "Coordinates are in the maps' coordinate system (metres); --from and --to must\n"
            "lie on points with map data (an error names the maps' extent and the nearest\n"
            "such point).\n"
            "\n"
            "options:\n"
            "  --cost paper|locomotion|weighted  per-point cost (default paper: E~/L~ + A)\n"
            "  --w-time W --w-energy W --w-wear W weights of the weighted cost (default 1 each):\n"
            "                                    c = w_time/L~ + w_energy E~ + w_wear A\n"
            "  --speed V        which speed's maps to use when MAPS has several (default: the first)\n"
            "  --astar          A* with an admissible heuristic (same cost, fewer expansions)\n"
            "  --turn-radius R  heading-aware planner respecting a turning radius of R metres\n"
            "  --vehicle F.ini  heading-aware planner with the turning radius of this vehicle\n"
            "                   description (6.7 m for vehicles/forwarder.ini); a bare NAME\n"
            "                   is found as vehicles/NAME.ini in ./, BIN/../share/libtrav/\n"
            "                   and the installed share directory\n"
            "  --compare        also plan the locomotion-only path and print the paper's Table 3\n"
            "                   comparison (max cost, min locomotion, energy and time vs c_loc)\n"
            "  --clip C         lower clip of L and E (default 0.1)\n"
            "  -o, --output F   GeoJSON output (FeatureCollection; one LineString per path)\n"
            "  --rfc7946        GeoJSON per RFC 7946, for web tools: coordinates in WGS 84\n"
            "                   longitude, latitude (7 decimals, about 1 cm), no \"crs\"\n"
            "                   member; the maps need a CRS.  Default: the maps' own\n"
            "                   coordinates (metres, 3 decimals) with a \"crs\" member\n"
            "                   naming their EPSG code (read by GDAL and QGIS)\n"
            "  -h, --help       this text\n"
            "\n"
            "The FeatureCollection's \"properties\" record the provenance: trav_version,\n"
            "command, maps (file, SHA-256, CRS, speed) and maps_provenance, the TRAV_*\n"
            "metadata of the maps (the weights, the terrain, the sweep's command).\n");
}

typedef struct {
    raster_georef geo;
    int nbands;
    float *bands;
    char **names;
    float *L, *E, *A; /* [8][ny][nx] each, gathered */
    double speed;
} maps_file;

/* "L h=45deg v=1.30" -> measure, heading, speed (tools/maps.h); the
 * standard-deviation bands of an ensemble sweep are not the planner's. */
static int parse_desc(const char *d, char *measure, double *heading_deg, double *speed)
{
    maps_band b;
    if (!maps_band_parse(d, &b) || b.is_std) return 0;
    *measure = b.measure;
    *heading_deg = b.heading_deg;
    *speed = b.speed_mps;
    return 1;
}

static int load_maps(const char *path, double want_speed, maps_file *m)
{
    trav_error err;
    memset(m, 0, sizeof *m);
    if (raster_read_all(path, &m->geo, &m->nbands, &m->bands, &m->names, &err) != TRAV_OK)
        return cli_error("%s", err.msg);
    size_t np = (size_t)m->geo.grid.nx * (size_t)m->geo.grid.ny;
    int idx[3][8];
    for (int a = 0; a < 3; a++)
        for (int k = 0; k < 8; k++) idx[a][k] = -1;
    double chosen = NAN;
    for (int b = 0; b < m->nbands; b++) {
        char meas;
        double hd, v;
        if (!parse_desc(m->names[b], &meas, &hd, &v)) continue;
        if (isnan(chosen)) {
            if (isnan(want_speed) || fabs(v - want_speed) <= 0.0051 /* bands print %.2f */) chosen = v;
            else continue;
        }
        if (fabs(v - chosen) > 1e-3) continue;
        double kk = hd / 45.0;
        int k = (int)floor(kk + 0.5);
        if (fabs(kk - k) > 1e-3) continue;
        k = ((k % 8) + 8) % 8;
        int a = meas == 'L' ? 0 : (meas == 'E' ? 1 : 2);
        idx[a][k] = b;
    }
    if (isnan(chosen))
        return cli_error("%s: no bands described as 'L|E|A h=<deg>deg v=<speed>'%s; is it a map "
                         "from `trav sweep`?", path, isnan(want_speed) ? "" : " at the requested speed");
    for (int a = 0; a < 3; a++)
        for (int k = 0; k < 8; k++)
            if (idx[a][k] < 0)
                return cli_error("%s: the %c map for heading %d deg at %.2f m/s is missing; the "
                                 "planner needs L, E and A for the 8 headings 0, 45, ..., 315",
                                 path, "LEA"[a], k * 45, chosen);
    float **dst[3] = {&m->L, &m->E, &m->A};
    for (int a = 0; a < 3; a++) {
        *dst[a] = malloc(8 * np * sizeof(float));
        if (!*dst[a]) return cli_error("out of memory for the maps");
        for (int k = 0; k < 8; k++)
            memcpy(*dst[a] + k * np, m->bands + (size_t)idx[a][k] * np, np * sizeof(float));
    }
    m->speed = chosen;
    return CLI_OK;
}

static void free_maps(maps_file *m)
{
    raster_free_all(m->nbands, m->bands, m->names);
    free(m->L); free(m->E); free(m->A);
}

/* A point with map data: L, E and A finite for at least one heading. */
static int point_ok(const maps_file *m, size_t q)
{
    size_t np = (size_t)m->geo.grid.nx * (size_t)m->geo.grid.ny;
    for (int k = 0; k < 8; k++)
        if (isfinite(m->L[k * np + q]) && isfinite(m->E[k * np + q]) && isfinite(m->A[k * np + q]))
            return 1;
    return 0;
}

static void maps_extent(const maps_file *m, char *buf, size_t n)
{
    const trav_grid *g = &m->geo.grid;
    char crs[256];
    raster_crs_describe(m->geo.crs_wkt, crs, sizeof crs);
    snprintf(buf, n, "the maps cover [%.3f, %.3f] x [%.3f, %.3f] (pixel edges; CRS: %s)",
             g->x0_m - 0.5 * g->cell_m, g->x0_m + ((double)g->nx - 0.5) * g->cell_m,
             g->y0_m - ((double)g->ny - 0.5) * g->cell_m, g->y0_m + 0.5 * g->cell_m, crs);
}

/* --from / --to: inside the maps and on a point with map data, as the
 * planner snaps it (the nearest point); else an error naming the maps'
 * extent and the nearest point with data. */
static int check_endpoint(const char *what, const char *path, const maps_file *m, double x,
                          double y)
{
    const trav_grid *g = &m->geo.grid;
    double u = (x - g->x0_m) / g->cell_m, v = (g->y0_m - y) / g->cell_m;
    int inside = u > -0.5 && v > -0.5 && u < (double)g->nx - 0.5 && v < (double)g->ny - 0.5;
    if (inside) {
        int64_t i = (int64_t)floor(u + 0.5), j = (int64_t)floor(v + 0.5);
        i = i >= g->nx ? g->nx - 1 : i;
        j = j >= g->ny ? g->ny - 1 : j;
        if (point_ok(m, (size_t)(j * g->nx + i)))
            return CLI_OK;
    }
    double best = INFINITY, bx = 0, by = 0;
    for (int64_t j = 0; j < g->ny; j++)
        for (int64_t i = 0; i < g->nx; i++) {
            if (!point_ok(m, (size_t)(j * g->nx + i)))
                continue;
            double px = g->x0_m + (double)i * g->cell_m, py = g->y0_m - (double)j * g->cell_m;
            double d = hypot(px - x, py - y);
            if (d < best) {
                best = d;
                bx = px;
                by = py;
            }
        }
    char ext[512], near[160];
    maps_extent(m, ext, sizeof ext);
    if (isfinite(best))
        snprintf(near, sizeof near, "the nearest point with map data is (%.3f, %.3f), %.1f m away",
                 bx, by, best);
    else
        snprintf(near, sizeof near, "the maps hold no data at all");
    if (!inside)
        return cli_error("%s: %s (%.3f, %.3f) is outside the maps: %s; %s", path, what, x, y, ext,
                         near);
    return cli_error("%s: %s (%.3f, %.3f) lies on a point without map data (nodata: the "
                     "vehicle's 10 x 5 m patch leaves the terrain there, or touches a DEM hole, "
                     "for every heading); %s; %s",
                     path, what, x, y, near, ext);
}

static const char *cost_name(trav_cost_kind k)
{
    return k == TRAV_COST_PAPER ? "paper" : (k == TRAV_COST_LOCOMOTION ? "locomotion" : "weighted");
}

/* A JSON string (quotes, escapes; control characters as \u00XX). */
static void json_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)(s ? s : ""); *p; p++) {
        if (*p == '"' || *p == '\\')
            fprintf(f, "\\%c", *p);
        else if (*p == '\n')
            fputs("\\n", f);
        else if (*p == '\t')
            fputs("\\t", f);
        else if (*p < 0x20)
            fprintf(f, "\\u%04x", *p);
        else
            fputc(*p, f);
    }
    fputc('"', f);
}

/* Where the output's coordinates come from: the maps' own (x, y) in metres,
 * or (with --rfc7946) WGS 84 longitude, latitude through OGR. */
typedef struct {
    OGRCoordinateTransformationH ct; /* NULL: the maps' coordinates */
    const char *maps, *maps_sha256, *maps_crs, *version, *command;
    double speed;
    const char *const *maps_meta; /* the maps' TRAV_* metadata */
} geojson_ctx;

static int write_feature(FILE *f, const geojson_ctx *g, const trav_path *path,
                         const trav_plan_params *p, int last)
{
    const trav_path_stats *s = trav_path_get_stats(path);
    const trav_path_point *pt = trav_path_points(path);
    size_t n = trav_path_size(path);
    fprintf(f, "    {\"type\": \"Feature\",\n     \"geometry\": {\"type\": \"LineString\", \"coordinates\": [");
    for (size_t q = 0; q < n + (n == 1); q++) {
        double x = pt[q < n ? q : 0].x_m, y = pt[q < n ? q : 0].y_m;
        if (g->ct) {
            int ok = 0;
            if (!OCTTransformEx(g->ct, 1, &x, &y, NULL, &ok) || !ok || !isfinite(x) || !isfinite(y))
                return cli_error("cannot transform (%.3f, %.3f) from %s to WGS 84 longitude, "
                                 "latitude (%s)", pt[q < n ? q : 0].x_m, pt[q < n ? q : 0].y_m,
                                 g->maps_crs, CPLGetLastErrorMsg());
            fprintf(f, "%s[%.7f, %.7f]", q ? ", " : "", x, y);
        } else {
            fprintf(f, "%s[%.3f, %.3f]", q ? ", " : "", x, y);
        }
    }
    fprintf(f, "]},\n     \"properties\": {\"cost_kind\": \"%s\", \"planner\": \"%s\"", cost_name(p->cost),
            p->turn_radius_m > 0 ? "heading-aware" : (p->astar ? "astar" : "dijkstra"));
    if (p->turn_radius_m > 0) fprintf(f, ", \"turn_radius_m\": %g", p->turn_radius_m);
    if (p->cost == TRAV_COST_WEIGHTED)
        fprintf(f, ", \"w_time\": %g, \"w_energy\": %g, \"w_wear\": %g", p->w_time, p->w_energy, p->w_wear);
    fprintf(f, ",\n       \"total_cost\": %.6g, \"max_cost\": %.6g, \"min_L\": %.6g, \"length_m\": %.6g, "
               "\"energy_J\": %.6g, \"time_s\": %.6g, \"turns\": %lld, \"expanded\": %lld",
            s->total_cost, s->max_cost, s->min_L, s->length_m, s->energy_j, s->time_s,
            (long long)s->n_turns, (long long)s->expanded);
    const char *keys[6] = {"L", "E", "A", "step_cost", "cum_cost", "heading_deg"};
    for (int k = 0; k < 6; k++) {
        fprintf(f, ",\n       \"%s\": [", keys[k]);
        for (size_t q = 0; q < n; q++) {
            double v = k == 0 ? pt[q].L : k == 1 ? pt[q].E : k == 2 ? pt[q].A
                     : k == 3 ? pt[q].cost : k == 4 ? pt[q].cum_cost : pt[q].heading * 45.0;
            fprintf(f, "%s%.5g", q ? ", " : "", v);
        }
        fprintf(f, "]");
    }
    /* (the provenance is the FeatureCollection's: the features' properties
     * are those of libtrav.Path.to_geojson) */
    fprintf(f, "}}%s\n", last ? "" : ",");
    return CLI_OK;
}

static int write_geojson(const char *out, const char *crs_wkt, const geojson_ctx *g,
                         trav_path **paths, trav_plan_params *params, int n)
{
    cli_out o;
    if (cli_out_open(&o, out) != CLI_OK)
        return CLI_FAIL;
    FILE *f = o.f;
    fprintf(f, "{\"type\": \"FeatureCollection\",\n");
    /* RFC 7946 has no crs member: its coordinates are WGS 84 longitude,
     * latitude.  The default output is in the maps' (projected) system and
     * names it in the old (2008) crs member, which QGIS and GDAL honour. */
    if (!g->ct && crs_wkt && *crs_wkt) {
        OGRSpatialReferenceH srs = OSRNewSpatialReference(crs_wkt);
        if (srs && OSRAutoIdentifyEPSG(srs) == OGRERR_NONE && OSRGetAuthorityCode(srs, NULL))
            fprintf(f, " \"crs\": {\"type\": \"name\", \"properties\": {\"name\": \"EPSG:%s\"}},\n",
                    OSRGetAuthorityCode(srs, NULL));
        if (srs) OSRDestroySpatialReference(srs);
    }
    /* Provenance: a foreign member of the FeatureCollection (RFC 7946 6.1). */
    fprintf(f, " \"properties\": {\"trav_version\": ");
    json_str(f, g->version);
    fprintf(f, ",\n  \"command\": ");
    json_str(f, g->command);
    fprintf(f, ",\n  \"coordinate_system\": ");
    if (g->ct) {
        json_str(f, "WGS 84 longitude, latitude in degrees (RFC 7946)");
    } else {
        char cs[400];
        snprintf(cs, sizeof cs, "the maps' CRS: %s, metres", g->maps_crs);
        json_str(f, cs);
    }
    fprintf(f, ",\n  \"cost\": \"%s\", \"maps\": ", cost_name(params[0].cost));
    json_str(f, g->maps);
    fprintf(f, ", \"maps_sha256\": ");
    json_str(f, g->maps_sha256);
    fprintf(f, ",\n  \"maps_crs\": ");
    json_str(f, g->maps_crs);
    fprintf(f, ", \"maps_speed_mps\": %g,\n  \"maps_provenance\": {", g->speed);
    int first = 1;
    for (size_t k = 0; g->maps_meta && g->maps_meta[k]; k++) {
        const char *kv = g->maps_meta[k], *eq = strchr(kv, '=');
        if (strncmp(kv, "TRAV_", 5) != 0 || !eq || eq - kv >= 128)
            continue;
        char key[128];
        memcpy(key, kv, (size_t)(eq - kv));
        key[eq - kv] = 0;
        fprintf(f, "%s\n    ", first ? "" : ",");
        json_str(f, key);
        fprintf(f, ": ");
        json_str(f, eq + 1);
        first = 0;
    }
    fprintf(f, "}},\n");
    fprintf(f, " \"features\": [\n");
    int rc = CLI_OK;
    for (int k = 0; k < n && rc == CLI_OK; k++)
        rc = write_feature(f, g, paths[k], &params[k], k == n - 1);
    fprintf(f, " ]}\n");
    int rc2 = cli_out_close(&o, rc == CLI_OK);
    return rc != CLI_OK ? rc : rc2;
}

int cmd_plan(int argc, char **argv)
{
    static const struct option opts[] = {
        {"maps", required_argument, 0, 'm'},   {"from", required_argument, 0, 'f'},
        {"to", required_argument, 0, 't'},     {"cost", required_argument, 0, 'c'},
        {"w-time", required_argument, 0, 1},   {"w-energy", required_argument, 0, 2},
        {"w-wear", required_argument, 0, 3},   {"speed", required_argument, 0, 's'},
        {"astar", no_argument, 0, 4},          {"turn-radius", required_argument, 0, 'r'},
        {"compare", no_argument, 0, 5},        {"clip", required_argument, 0, 6},
        {"vehicle", required_argument, 0, 'V'}, {"rfc7946", no_argument, 0, 7},
        {"output", required_argument, 0, 'o'}, {"help", no_argument, 0, 'h'},
        {0, 0, 0, 0}};
    const char *maps_path = NULL, *out = NULL;
    double fx = NAN, fy = NAN, tx = NAN, ty = NAN, speed = NAN;
    int have_from = 0, have_to = 0, compare = 0, rfc7946 = 0;
    trav_plan_params p = trav_plan_params_default();
    int c;
    optind = 1;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":m:f:t:c:s:r:o:hV:", opts, NULL)) != -1) {
        switch (c) {
        case 'm': maps_path = optarg; break;
        case 'f': if (cli_parse_xy("--from", optarg, &fx, &fy)) return CLI_USAGE; have_from = 1; break;
        case 't': if (cli_parse_xy("--to", optarg, &tx, &ty)) return CLI_USAGE; have_to = 1; break;
        case 'c':
            if (!strcmp(optarg, "paper")) p.cost = TRAV_COST_PAPER;
            else if (!strcmp(optarg, "locomotion")) p.cost = TRAV_COST_LOCOMOTION;
            else if (!strcmp(optarg, "weighted")) p.cost = TRAV_COST_WEIGHTED;
            else return cli_usage_error("plan", "unknown cost '%s' (paper, locomotion, weighted)", optarg);
            break;
        case 1: if (cli_parse_double("--w-time", optarg, 0, 1e6, &p.w_time)) return CLI_USAGE; break;
        case 2: if (cli_parse_double("--w-energy", optarg, 0, 1e6, &p.w_energy)) return CLI_USAGE; break;
        case 3: if (cli_parse_double("--w-wear", optarg, 0, 1e6, &p.w_wear)) return CLI_USAGE; break;
        case 's': if (cli_parse_double("--speed", optarg, 1e-3, 100, &speed)) return CLI_USAGE; break;
        case 4: p.astar = 1; break;
        case 'r': if (cli_parse_double("--turn-radius", optarg, 0, 1000, &p.turn_radius_m)) return CLI_USAGE; break;
        case 5: compare = 1; break;
        case 7: rfc7946 = 1; break;
        case 6: if (cli_parse_double("--clip", optarg, 1e-6, 0.999, &p.clip_min)) return CLI_USAGE; break;
        case 'V': {
            trav_vehicle veh;
            trav_error verr;
            char vp[4096]; /* a path, or a bare NAME found as vehicles/NAME.ini */
            if (cli_find_vehicle(optarg, vp, sizeof vp) != 0)
                return CLI_FAIL;
            if (trav_vehicle_load(vp, &veh, &verr) != TRAV_OK)
                return cli_error("%s", verr.msg);
            if (trav_vehicle_turn_radius(&veh, &p.turn_radius_m) != TRAV_OK)
                return cli_error("%s: the vehicle cannot turn (no articulation angle)", optarg);
            fprintf(stderr, "trav plan: %s turns with a radius of %.2f m\n", optarg, p.turn_radius_m);
            break;
        }
        case 'o': out = optarg; break;
        case 'h': usage(stdout); return CLI_OK;
        case ':': return cli_usage_error("plan", "option %s needs a value", argv[optind - 1]);
        default: return cli_usage_error("plan", "unknown option %s", argv[optind - 1]);
        }
    }
    if (optind < argc) return cli_usage_error("plan", "unexpected argument '%s'", argv[optind]);
    if (!maps_path) return cli_usage_error("plan", "--maps is required");
    if (!have_from || !have_to) return cli_usage_error("plan", "--from and --to are required");
    if (!out) return cli_usage_error("plan", "-o PATH.geojson is required");
    if (p.cost == TRAV_COST_WEIGHTED && p.w_time + p.w_energy + p.w_wear <= 0)
        return cli_usage_error("plan", "--w-time, --w-energy and --w-wear are all 0");

    maps_file m;
    int rc = load_maps(maps_path, speed, &m);
    if (rc != CLI_OK) { free_maps(&m); return rc; }
    /* The output's coordinates and provenance, checked before planning. */
    geojson_ctx gj;
    memset(&gj, 0, sizeof gj);
    char crs_name[300], sha[65] = "", cmdline[8192];
    raster_crs_describe(m.geo.crs_wkt, crs_name, sizeof crs_name);
    OGRSpatialReferenceH s_src = NULL, s_dst = NULL;
    if (rfc7946) {
        if (!m.geo.crs_wkt[0]) {
            free_maps(&m);
            return cli_error("%s has no CRS: --rfc7946 writes WGS 84 longitude, latitude, and the "
                             "maps' coordinates cannot be transformed without knowing their CRS; "
                             "assign it (gdal_edit.py -a_srs EPSG:XXXX %s, or to the DEM before "
                             "the sweep), or leave out --rfc7946 to write the maps' coordinates",
                             maps_path, maps_path);
        }
        CPLPushErrorHandler(CPLQuietErrorHandler);
        CPLErrorReset();
        s_src = OSRNewSpatialReference(NULL);
        s_dst = OSRNewSpatialReference(NULL);
        if (s_src && s_dst && OSRSetFromUserInput(s_src, m.geo.crs_wkt) == OGRERR_NONE &&
            OSRSetWellKnownGeogCS(s_dst, "WGS84") == OGRERR_NONE) {
            OSRSetAxisMappingStrategy(s_src, OAMS_TRADITIONAL_GIS_ORDER);
            OSRSetAxisMappingStrategy(s_dst, OAMS_TRADITIONAL_GIS_ORDER); /* lon, lat */
            gj.ct = OCTNewCoordinateTransformation(s_src, s_dst);
        }
        CPLPopErrorHandler();
        if (!gj.ct) {
            cli_error("%s: cannot transform its CRS %s to WGS 84 longitude, latitude for "
                      "--rfc7946 (%s)", maps_path, crs_name,
                      CPLGetLastErrorMsg()[0] ? CPLGetLastErrorMsg() : "no transformation");
            if (s_src) OSRDestroySpatialReference(s_src);
            if (s_dst) OSRDestroySpatialReference(s_dst);
            free_maps(&m);
            return CLI_FAIL;
        }
    }
    raster_src *msrc = NULL;
    {
        trav_error e2;
        if (raster_src_open(maps_path, &msrc, NULL, &e2) == TRAV_OK)
            gj.maps_meta = raster_src_meta_list(msrc, NULL);
        if (raster_file_sha256(maps_path, sha) != 0)
            sha[0] = 0;
    }
    raster_command_line(cmdline, sizeof cmdline);
    gj.maps = maps_path;
    gj.maps_sha256 = sha;
    gj.maps_crs = crs_name;
    gj.version = trav_version();
    gj.command = cmdline;
    gj.speed = m.speed;
    trav_plan_maps pm = {m.geo.grid, m.L, m.E, m.A, m.speed, 0};
    trav_path *paths[2] = {NULL, NULL};
    trav_plan_params params[2] = {p, p};
    int n = compare ? 2 : 1;
    if (check_endpoint("start --from", maps_path, &m, fx, fy) != CLI_OK ||
        check_endpoint("goal --to", maps_path, &m, tx, ty) != CLI_OK) {
        rc = CLI_FAIL;
        goto out;
    }
    params[1].cost = TRAV_COST_LOCOMOTION;
    trav_error err;
    for (int k = 0; k < n; k++) {
        double t0 = cli_now();
        if (trav_plan_run(&pm, &params[k], fx, fy, tx, ty, &paths[k], &err) != TRAV_OK) {
            if (err.status == TRAV_E_UNREACHABLE) {
                char ext[512];
                maps_extent(&m, ext, sizeof ext);
                cli_error("%s: no path from (%.3f, %.3f) to (%.3f, %.3f)%s: the points with map "
                          "data do not connect them (nodata, where the patch leaves the terrain "
                          "or touches a DEM hole, blocks the way); %s",
                          maps_path, fx, fy, tx, ty,
                          params[k].turn_radius_m > 0 ? " within the turning radius" : "", ext);
            } else {
                cli_error("%s", err.msg);
            }
            rc = CLI_FAIL;
            goto out;
        }
        const trav_path_stats *s = trav_path_get_stats(paths[k]);
        fprintf(stderr, "trav plan: %s cost: %zu points, %.1f m, cost %.3f, max cost %.3f, min L %.3f, "
                        "energy %.3g MJ, time %.0f s, %lld turns (%.3f s)\n",
                cost_name(params[k].cost), trav_path_size(paths[k]), s->length_m, s->total_cost,
                s->max_cost, s->min_L, s->energy_j / 1e6, s->time_s, (long long)s->n_turns,
                cli_now() - t0);
    }
    if (compare) {
        /* The paper's Table 3: both paths judged by the chosen cost. */
        const trav_path_stats *a = trav_path_get_stats(paths[0]);
        trav_path_stats b;
        if (trav_path_evaluate(&pm, &params[0], paths[1], &b, &err) != TRAV_OK) {
            cli_error("%s", err.msg);
            rc = CLI_FAIL;
            goto out;
        }
        printf("%-26s %12s %12s\n", "path planned with", cost_name(params[0].cost), "locomotion");
        printf("%-26s %12.2f %12.2f\n", "max cost", a->max_cost, b.max_cost);
        printf("%-26s %12.2f %12.2f\n", "min locomotion", a->min_L, b.min_L);
        /* a path of one point (start = goal) has no energy or time to compare */
        if (b.energy_j > 0)
            printf("%-26s %11.0f%% %11.0f%%\n", "energy c.f. c_loc", 100 * a->energy_j / b.energy_j, 100.0);
        else
            printf("%-26s %12s %12s\n", "energy c.f. c_loc", "n/a", "n/a");
        if (b.time_s > 0)
            printf("%-26s %11.0f%% %11.0f%%\n", "time c.f. c_loc", 100 * a->time_s / b.time_s, 100.0);
        else
            printf("%-26s %12s %12s\n", "time c.f. c_loc", "n/a", "n/a");
        printf("%-26s %12.1f %12.1f\n", "length (m)", a->length_m, b.length_m);
        printf("(max cost: the %s cost c along each path; energy sum E E0 l, time sum l / (v L~))\n",
               cost_name(params[0].cost));
    }
    rc = write_geojson(out, m.geo.crs_wkt, &gj, paths, params, n);
    if (rc == CLI_OK) fprintf(stderr, "trav plan: wrote %s\n", out);
out:
    for (int k = 0; k < n; k++) trav_path_destroy(paths[k]);
    raster_src_close(msrc); /* after the GeoJSON: gj.maps_meta is its metadata */
    if (gj.ct) OCTDestroyCoordinateTransformation(gj.ct);
    if (s_src) OSRDestroySpatialReference(s_src);
    if (s_dst) OSRDestroySpatialReference(s_dst);
    free_maps(&m);
    return rc;
}
