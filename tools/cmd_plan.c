/* trav plan: optimal paths on the maps of `trav sweep` (see trav/plan.h). */
#include "cli.h"
#include "cli_opts.h"
#include "maps.h"
#include "plan_cli.h"
#include "plan_layers.h"
#include "raster.h"

#include <trav/plan.h>

#include <errno.h>
#include <getopt.h>
#include <pthread.h>
#include <math.h>
#include <ogr_srs_api.h>
#include <cpl_error.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char usage_head[] =
    "usage: trav plan --maps MAPS.tif --from X,Y --to X,Y [options] -o PATH.geojson\n"
    "\n"
    "Optimal path between two points on the L, E, A maps of `trav sweep` (8 headings).\n"
    "Coordinates are in the maps' coordinate system (metres); --from and --to must\n"
    "lie on points with map data (an error names the maps' extent and the nearest\n"
    "such point).\n"
    "\n"
    "options:\n";

/* After the option lines. */
static const char usage_tail[] =
    "\n"
    "Exit status: 0 planned, 1 failed (bad input, no route at all), 2 usage error,\n"
    "3 refused: no route keeps above the --min-l floor (the message gives the\n"
    "lowest L bound of the best route without it, and where).\n"
    "\n"
    "The FeatureCollection's \"properties\" record the provenance: trav_version,\n"
    "command, maps (file, SHA-256, CRS, speed) and maps_provenance, the TRAV_*\n"
    "metadata of the maps (the weights, the terrain, the sweep's command).\n";

#define MAX_SPEEDS 16

typedef struct {
    raster_georef geo;
    raster_src *src;           /* the maps, open: bands are read as selected */
    int ns;                    /* speeds in the file, in band order */
    double speeds[MAX_SPEEDS];
    int idx[MAX_SPEEDS][2][3][8]; /* band of [speed][is_std][L, E, A][heading], -1 = none */
    /* the selected speeds, increasing: their maps gathered into [8][ny][nx] arrays */
    int nsel;
    int sel[MAX_SPEEDS];
    float *lea[MAX_SPEEDS][2][3]; /* [selected][is_std][measure], NULL = none */
    struct { int band; float *dst; } jobs[MAX_SPEEDS * 2 * 3 * 8]; /* bands to read, where */
    int njobs;
    int have_std;              /* every selected speed has its std maps */
} maps_file;

/* The file's speed matching v (the bands print %.2f), or -1. */
static int find_speed(const maps_file *m, double v, double tol)
{
    for (int s = 0; s < m->ns; s++)
        if (fabs(m->speeds[s] - v) <= tol) return s;
    return -1;
}

static void list_speeds(const maps_file *m, char *buf, size_t n)
{
    size_t k = 0;
    buf[0] = 0;
    for (int s = 0; s < m->ns && k < n; s++)
        k += (size_t)snprintf(buf + k, n - k, "%s%.2f", s ? ", " : "", m->speeds[s]);
}

/* Open the maps and read the table of their bands ("L h=45deg v=1.30",
 * tools/maps.h): every speed with its L, E, A (and, from an ensemble sweep,
 * *_std) bands.  Only the bands planned on are read (select_speeds). */
static int load_maps(const char *path, maps_file *m)
{
    trav_error err;
    memset(m, 0, sizeof *m);
    memset(m->idx, -1, sizeof m->idx);
    if (raster_src_open(path, &m->src, &m->geo, &err) != TRAV_OK)
        return cli_error("%s", err.msg);
    int nbands = raster_src_nbands(m->src);
    /* the speeds are those of the L, E, A bands (pass 0); their std bands next */
    for (int pass = 0; pass < 2; pass++)
        for (int b = 0; b < nbands; b++) {
            maps_band mb;
            if (!maps_band_parse(raster_src_band_desc(m->src, b + 1), &mb) || mb.is_std != pass)
                continue;
            double kk = mb.heading_deg / 45.0;
            int k = (int)floor(kk + 0.5);
            if (fabs(kk - k) > 1e-3) continue;
            k = ((k % 8) + 8) % 8;
            int s = find_speed(m, mb.speed_mps, 1e-3);
            if (s < 0 && pass == 1) continue; /* a std band without its maps */
            if (s < 0) {
                if (m->ns == MAX_SPEEDS)
                    return cli_error("%s: more than %d speeds; the planner reads at most %d",
                                     path, MAX_SPEEDS, MAX_SPEEDS);
                s = m->ns++;
                m->speeds[s] = mb.speed_mps;
            }
            m->idx[s][mb.is_std][maps_measure_index(mb.measure)][k] = b;
        }
    if (m->ns == 0)
        return cli_error("%s: no bands described as 'L|E|A h=<deg>deg v=<speed>'; is it a map "
                         "from `trav sweep`?", path);
    return CLI_OK;
}

/* 1 when speed s has all 8 headings of the three measures (std = 1: of their std). */
static int speed_complete(const maps_file *m, int s, int std, int *miss_a, int *miss_k)
{
    for (int a = 0; a < 3; a++)
        for (int k = 0; k < 8; k++)
            if (m->idx[s][std][a][k] < 0) {
                if (miss_a) *miss_a = a;
                if (miss_k) *miss_k = k;
                return 0;
            }
    return 1;
}

/* The bands planned on, read one after the other.  (They were decoded on two
 * threads through two GDAL handles; that read wrong values now and then:
 * tests/cli/test_plan_risk_cli.sh planned through a corridor it should have
 * avoided, or found no path at all.  GDAL's raster_src layer here is not
 * safe to use from two threads, so one thread reads them.) */
static int read_bands(const char *path, maps_file *m)
{
    (void)path;
    const trav_grid *g = &m->geo.grid;
    trav_error err;
    for (int q = 0; q < m->njobs; q++)
        if (raster_src_read(m->src, m->jobs[q].band, 0, 0, g->nx, g->ny, m->jobs[q].dst, &err) !=
            TRAV_OK)
            return cli_error("%s", err.msg);
    return CLI_OK;
}

/* Select the speeds to plan on: `want` (NaN: the file's first; auto: all, in
 * increasing order) and read their maps into [8][ny][nx] arrays (and their
 * std maps where all are there and `std`). */
static int select_speeds(const char *path, maps_file *m, double want, int all, int std_wanted)
{
    char avail[256];
    list_speeds(m, avail, sizeof avail);
    if (all) {
        for (int s = 0; s < m->ns; s++) m->sel[m->nsel++] = s;
        for (int a = 1; a < m->nsel; a++) /* insertion sort by speed */
            for (int b = a; b > 0 && m->speeds[m->sel[b]] < m->speeds[m->sel[b - 1]]; b--) {
                int t = m->sel[b]; m->sel[b] = m->sel[b - 1]; m->sel[b - 1] = t;
            }
    } else {
        int s = isnan(want) ? 0 : find_speed(m, want, 0.0051 /* bands print %.2f */);
        if (s < 0)
            return cli_error("%s: no maps at %.2f m/s (the maps have %s m/s); choose one with "
                             "--speed, or --speed auto to plan on all of them", path, want, avail);
        m->sel[m->nsel++] = s;
    }
    size_t np = (size_t)m->geo.grid.nx * (size_t)m->geo.grid.ny;
    m->have_std = 1;
    for (int q = 0; q < m->nsel; q++) {
        int s = m->sel[q], a0, k0;
        if (!speed_complete(m, s, 0, &a0, &k0))
            return cli_error("%s: the %c map for heading %d deg at %.2f m/s is missing; the "
                             "planner needs L, E and A for the 8 headings 0, 45, ..., 315",
                             path, "LEA"[a0], k0 * 45, m->speeds[s]);
        int nstd = speed_complete(m, s, 1, NULL, NULL) ? 2 : 1;
        m->have_std &= nstd == 2;
        if (!std_wanted) nstd = 1;
        for (int std = 0; std < nstd; std++)
            for (int a = 0; a < 3; a++) {
                float *dst = malloc(8 * np * sizeof(float));
                if (!dst) return cli_error("out of memory for the maps");
                m->lea[q][std][a] = dst;
                for (int k = 0; k < 8; k++) {
                    m->jobs[m->njobs].band = m->idx[s][std][a][k] + 1;
                    m->jobs[m->njobs++].dst = dst + k * np;
                }
            }
    }
    if (!std_wanted) m->have_std = 0;
    return read_bands(path, m);
}

/* The SHA-256 of the maps for the provenance (thread body). */
typedef struct {
    const char *path;
    char hex[65];
    int ok;
    pthread_t thread;
} sha_job;

static void *sha_thread(void *arg)
{
    sha_job *j = arg;
    j->ok = raster_file_sha256(j->path, j->hex) == 0;
    return NULL;
}

static void free_maps(maps_file *m)
{
    raster_src_close(m->src);
    for (int q = 0; q < MAX_SPEEDS; q++)
        for (int std = 0; std < 2; std++)
            for (int a = 0; a < 3; a++) free(m->lea[q][std][a]);
}

/* The planner's view of the selected speeds. */
static void plan_maps(const maps_file *m, trav_plan_maps *pm)
{
    for (int q = 0; q < m->nsel; q++) {
        memset(&pm[q], 0, sizeof pm[q]);
        pm[q].grid = m->geo.grid;
        pm[q].L = m->lea[q][0][0];
        pm[q].E = m->lea[q][0][1];
        pm[q].A = m->lea[q][0][2];
        pm[q].speed_mps = m->speeds[m->sel[q]];
        if (m->have_std) {
            pm[q].L_std = m->lea[q][1][0];
            pm[q].E_std = m->lea[q][1][1];
            pm[q].A_std = m->lea[q][1][2];
        }
    }
}

/* A point with map data: L, E and A finite for at least one heading (and speed). */
static int point_ok(const maps_file *m, size_t q)
{
    size_t np = (size_t)m->geo.grid.nx * (size_t)m->geo.grid.ny;
    for (int v = 0; v < m->nsel; v++) {
        const float *L = m->lea[v][0][0], *E = m->lea[v][0][1], *A = m->lea[v][0][2];
        for (int k = 0; k < 8; k++)
            if (isfinite(L[k * np + q]) && isfinite(E[k * np + q]) && isfinite(A[k * np + q]))
                return 1;
    }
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

/* The planner starts and ends on sweep points: say how far they are from
 * what was asked (a field crew may have a GPS fix to compare with). */
static void report_snap(const trav_path *path, double fx, double fy, double tx, double ty)
{
    size_t n = trav_path_size(path);
    const trav_path_point *p = trav_path_points(path);
    if (!n) return;
    double ds = hypot(p[0].x_m - fx, p[0].y_m - fy), dg = hypot(p[n - 1].x_m - tx, p[n - 1].y_m - ty);
    if (ds > 1e-6)
        fprintf(stderr, "trav plan: start (%.3f, %.3f) snapped to the sweep point (%.3f, %.3f), "
                        "%.2f m away\n", fx, fy, p[0].x_m, p[0].y_m, ds);
    if (dg > 1e-6)
        fprintf(stderr, "trav plan: goal (%.3f, %.3f) snapped to the sweep point (%.3f, %.3f), "
                        "%.2f m away\n", tx, ty, p[n - 1].x_m, p[n - 1].y_m, dg);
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

static const char *speed_change_name(trav_speed_change c)
{
    return c == TRAV_SPEED_FREE ? "free" : (c == TRAV_SPEED_FIXED ? "fixed" : "step");
}

/* After `before`, a number in fmt, or null when it is not finite: JSON has
 * no inf or nan (a path that starts and ends on one point below the floor
 * has an infinite step cost there, a heading with no data a NaN L). */
static void json_num(FILE *f, const char *before, const char *fmt, double v)
{
    fputs(before, f);
    if (isfinite(v))
        fprintf(f, fmt, v);
    else
        fputs("null", f);
}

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
    if (g->speed_auto) fprintf(f, ", \"speed_choice\": \"%s\"", speed_change_name(g->speed_change));
    if (p->risk_k > 0) fprintf(f, ", \"risk_k\": %g", p->risk_k);
    if (p->min_l > 0) fprintf(f, ", \"min_l\": %g", p->min_l);
    if (p->cost == TRAV_COST_WEIGHTED)
        fprintf(f, ", \"w_time\": %g, \"w_energy\": %g, \"w_wear\": %g", p->w_time, p->w_energy, p->w_wear);
    json_num(f, ",\n       \"total_cost\": ", "%.6g", s->total_cost);
    json_num(f, ", \"max_cost\": ", "%.6g", s->max_cost);
    json_num(f, ", \"min_L\": ", "%.6g", s->min_L);
    json_num(f, ", \"length_m\": ", "%.6g", s->length_m);
    json_num(f, ", \"energy_J\": ", "%.6g", s->energy_j);
    json_num(f, ", \"energy_turns_J\": ", "%.6g", s->energy_turn_j);
    json_num(f, ", \"heading_change_rad\": ", "%.6g", s->turn_rad);
    json_num(f, ", \"time_s\": ", "%.6g", s->time_s);
    fprintf(f, ", \"turns\": %lld, \"expanded\": %lld", (long long)s->n_turns, (long long)s->expanded);
    if (p->risk_k > 0) json_num(f, ", \"min_L_bound\": ", "%.6g", s->min_L_bound);
    /* the target speed of the segment that starts at each coordinate (the last
     * repeats): what trav sim drive follows; one value per coordinate */
    fprintf(f, ",\n       \"speed_mps\": [");
    for (size_t q = 0; q < n + (n == 1); q++)
        json_num(f, q ? ", " : "", "%.4g", pt[q + 1 < n ? q + 1 : n - 1].speed_mps);
    fprintf(f, "]");
    const char *keys[7] = {"L", "E", "A", "step_cost", "cum_cost", "heading_deg", "L_bound"};
    for (int k = 0; k < (p->risk_k > 0 ? 7 : 6); k++) {
        fprintf(f, ",\n       \"%s\": [", keys[k]);
        for (size_t q = 0; q < n; q++) {
            double v = k == 0 ? pt[q].L : k == 1 ? pt[q].E : k == 2 ? pt[q].A
                     : k == 3 ? pt[q].cost : k == 4 ? pt[q].cum_cost
                     : k == 5 ? pt[q].heading * 45.0 : pt[q].L_bound;
            json_num(f, q ? ", " : "", "%.5g", v);
        }
        fprintf(f, "]");
    }
    /* (the provenance is the FeatureCollection's: the features' properties
     * are those of libtrav.Path.to_geojson) */
    fprintf(f, "}}%s\n", last ? "" : ",");
    return CLI_OK;
}

int plan_write_geojson(const char *out, const char *crs_wkt, const geojson_ctx *g,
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
    if (!g->speed_auto) fprintf(f, ", \"maps_speed_mps\": %g", g->speeds[0]);
    fprintf(f, ", \"maps_speeds_mps\": [");
    for (int k = 0; k < g->n_speeds; k++) fprintf(f, "%s%g", k ? ", " : "", g->speeds[k]);
    fprintf(f, "],\n  \"maps_provenance\": {");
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

/* The paper's Table 3 (--compare): the planned path against the
 * locomotion-only one, both judged by the chosen cost.  CLI_OK or CLI_FAIL. */
static int print_compare(const trav_plan_maps *pm, size_t ns, const trav_plan_params *params,
                         trav_path *const paths[2])
{
    trav_error err;
    /* The paper's Table 3: both paths judged by the chosen cost. */
    const trav_path_stats *a = trav_path_get_stats(paths[0]);
    trav_path_stats b;
    if (trav_path_evaluate_speeds(pm, ns, &params[0], paths[1], &b, &err) != TRAV_OK) {
        return cli_error("%s", err.msg);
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
    printf("(max cost: the %s cost c along each path; energy sum E E0 l + the turns, time sum l / (v L~))\n",
           cost_name(params[0].cost));
    return CLI_OK;
}

/* --rfc7946: the transformation from the maps' CRS to WGS 84 longitude,
 * latitude into gj->ct, and the two spatial references (*src, *dst) that the
 * caller destroys.  CLI_OK or CLI_FAIL (with the message). */
static int setup_wgs84(const char *maps_path, const char *crs_wkt, const char *crs_name,
                       geojson_ctx *gj, OGRSpatialReferenceH *src, OGRSpatialReferenceH *dst)
{
    if (!crs_wkt[0])
        return cli_error("%s has no CRS: --rfc7946 writes WGS 84 longitude, latitude, and the "
                         "maps' coordinates cannot be transformed without knowing their CRS; "
                         "assign it (gdal_edit.py -a_srs EPSG:XXXX %s, or to the DEM before "
                         "the sweep), or leave out --rfc7946 to write the maps' coordinates",
                         maps_path, maps_path);
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
    *src = OSRNewSpatialReference(NULL);
    *dst = OSRNewSpatialReference(NULL);
    if (*src && *dst && OSRSetFromUserInput(*src, crs_wkt) == OGRERR_NONE &&
        OSRSetWellKnownGeogCS(*dst, "WGS84") == OGRERR_NONE) {
        OSRSetAxisMappingStrategy(*src, OAMS_TRADITIONAL_GIS_ORDER);
        OSRSetAxisMappingStrategy(*dst, OAMS_TRADITIONAL_GIS_ORDER); /* lon, lat */
        gj->ct = OCTNewCoordinateTransformation(*src, *dst);
    }
    CPLPopErrorHandler();
    if (!gj->ct)
        return cli_error("%s: cannot transform its CRS %s to WGS 84 longitude, latitude for "
                         "--rfc7946 (%s)", maps_path, crs_name,
                         CPLGetLastErrorMsg()[0] ? CPLGetLastErrorMsg() : "no transformation");
    return CLI_OK;
}

/* What `trav plan`'s command line asks for. */
typedef struct {
    plan_layers lay;
    const char *maps_path, *out;
    double from[2], to[2], speed;
    int compare, rfc7946, speed_auto;
    int have_from, have_to, have_change, have_turn_energy;
    double veh_turn; /* the vehicle's turning energy (J/rad), from --vehicle */
    trav_plan_params p;
} plan_opts;

/* --speed V|auto */
static int parse_speed(const cli_arg *a, void *vo)
{
    plan_opts *o = vo;
    if (!strcmp(a->value, "auto")) o->speed_auto = 1;
    else if (cli_parse_double("--speed", a->value, 1e-3, 100, &o->speed)) return CLI_USAGE;
    else o->speed_auto = 0;
    return 0;
}

/* --vehicle: its turning radius, and its turning energy unless --turn-energy */
static int parse_vehicle(const cli_arg *a, void *vo)
{
    plan_opts *o = vo;
    trav_vehicle veh;
    trav_error verr;
    char vp[4096]; /* a path, or a bare NAME found as vehicles/NAME.ini */
    if (cli_find_vehicle(a->value, vp, sizeof vp) != 0)
        return CLI_FAIL;
    if (trav_vehicle_load(vp, &veh, &verr) != TRAV_OK)
        return cli_error("%s", verr.msg);
    if (trav_vehicle_turn_radius(&veh, &o->p.turn_radius_m) != TRAV_OK)
        return cli_error("%s: the vehicle cannot turn (no articulation angle)", a->value);
    fprintf(stderr, "trav plan: %s turns with a radius of %.2f m\n", a->value, o->p.turn_radius_m);
    if (trav_vehicle_turn_energy(&veh, &o->veh_turn) != TRAV_OK)
        return cli_error("%s: no turning energy for this vehicle (friction, mass and bogie "
                         "and tyre sizes must be positive)", a->value);
    return 0;
}

static void print_usage(void);

static const cli_enum COSTS[] = {{"paper", TRAV_COST_PAPER},
                                 {"locomotion", TRAV_COST_LOCOMOTION},
                                 {"weighted", TRAV_COST_WEIGHTED},
                                 {NULL, 0}};
static const cli_enum SPEED_CHANGES[] = {
    {"step", TRAV_SPEED_STEP}, {"free", TRAV_SPEED_FREE}, {"fixed", TRAV_SPEED_FIXED}, {NULL, 0}};

/* The options, in the order of --help (--maps, --from and --to: the usage line;
 * the labels leave out the short options -c, -s, -r and -V). */
#define CLI_OPTS_OF plan_opts
static const cli_opt OPTS[] = {
    {CLI_STRING("maps", 'm', maps_path, "MAPS.tif", NULL)},
    {CLI_XY("from", 'f', from, "X,Y", NULL), CLI_SEEN(have_from)},
    {CLI_XY("to", 't', to, "X,Y", NULL), CLI_SEEN(have_to)},
    {CLI_ENUM("cost", 'c', p.cost, COSTS, "unknown cost '%s' (paper, locomotion, weighted)",
              "paper|locomotion|weighted", "per-point cost (default paper: E~/L~ + A)"),
     .label = "--cost paper|locomotion|weighted"},
    {CLI_DOUBLE("w-time", 0, p.w_time, 0, 1e6, "W",
                "weight of the time in the weighted cost (1):\n"
                "c = w_time/L~ + w_energy E~ + w_wear A")},
    {CLI_DOUBLE("w-energy", 0, p.w_energy, 0, 1e6, "W", "weight of the energy (1)")},
    {CLI_DOUBLE("w-wear", 0, p.w_wear, 0, 1e6, "W", "weight of the wear (1)")},
    {CLI_CUSTOM("speed", 's', parse_speed, "V|auto",
                "which speed's maps to use when MAPS has several (default: the\n"
                "first); auto: all of them, the planner picks the speed of\n"
                "every move (the time at each move's own speed)"),
     .label = "--speed V|auto"},
    {CLI_ENUM("speed-change", 0, p.speed_change, SPEED_CHANGES,
              "unknown --speed-change '%s' (step, free, fixed)", "step|free|fixed",
              "with --speed auto: at most one step up or\n"
              "down the speeds between moves (default), any, or one speed\n"
              "for the whole route"),
     CLI_SEEN(have_change)},
    {CLI_DOUBLE("risk", 0, p.risk_k, 0, 100, "K",
                "plan on the bounds L - K sL, E + K sE, A + K sA (K >= 0; the\n"
                "maps need their std bands: trav sweep --uncertainty)")},
    {CLI_DOUBLE("min-l", 0, p.min_l, 0, 1, "X",
                "poses whose L bound (L - K sL; L without --risk) is below X\n"
                "are no-go; no route above it: refused, exit 3")},
    {CLI_FLAG("astar", 0, p.astar, 1,
              "A* with an admissible heuristic (same cost, fewer expansions)")},
    {CLI_DOUBLE("turn-radius", 'r', p.turn_radius_m, 0, 1000, "R",
                "heading-aware planner respecting a turning radius of R metres"),
     .label = "--turn-radius R"},
    {CLI_CUSTOM("vehicle", 'V', parse_vehicle, "F.ini",
                "heading-aware planner with the turning radius of this vehicle\n"
                "description (6.7 m for vehicles/forwarder.ini); a bare NAME\n"
                "is found as vehicles/NAME.ini in ./, BIN/../share/libtrav/\n"
                "and the installed share directory"),
     .label = "--vehicle F.ini"},
    {CLI_DOUBLE("turn-energy", 0, p.turn_j_per_rad, 0, 1e9, "J",
                "the route energy's turning term, J per radian of heading change\n"
                "(default 31000, measured for the built-in forwarder; scaled\n"
                "by friction, weight and bogie and tyre geometry with --vehicle;\n"
                "0 = the maps' straight windows alone, the paper's energy)"),
     CLI_SEEN(have_turn_energy)},
    {CLI_FLAG("compare", 0, compare, 1,
              "also plan the locomotion-only path and print the paper's Table 3\n"
              "comparison (max cost, min locomotion, energy and time vs c_loc)")},
    {CLI_DOUBLE("clip", 0, p.clip_min, 1e-6, 0.999, "C", "lower clip of L and E (default 0.1)")},
    {CLI_STRING("output", 'o', out, "F",
                "GeoJSON output (FeatureCollection; one LineString per path)")},
    {CLI_STRING("points", 0, lay.points, "F.csv|F.gpkg",
                "the route's vertices as a point layer for GIS: distance\n"
                "along, x, y, height (--dem), heading, speed, L, E, A, cost\n"
                "(GeoPackage: with the maps' CRS)")},
    {CLI_STRING("gpx", 0, lay.gpx, "F.gpx", "the route as a GPX track (WGS 84) for field devices")},
    {CLI_STRING("dem", 0, lay.dem, "DEM.tif", "heights for --points and --gpx")},
    {CLI_FLAG("rfc7946", 0, rfc7946, 1,
              "GeoJSON per RFC 7946, for web tools: coordinates in WGS 84\n"
              "longitude, latitude (7 decimals, about 1 cm), no \"crs\"\n"
              "member; the maps need a CRS.  Default: the maps' own\n"
              "coordinates (metres, 3 decimals) with a \"crs\" member\n"
              "naming their EPSG code (read by GDAL and QGIS)")},
    {CLI_HELP('h'), .help = "this text"},
    {CLI_END},
};
#undef CLI_OPTS_OF

static void print_usage(void)
{
    fputs(usage_head, stdout);
    cli_opts_help(stdout, OPTS, 19, 0);
    fputs(usage_tail, stdout);
}

/* Parse and check the options into *o: 0 to go on, -1 after --help, else the
 * exit status. */
static int parse_plan_opts(int argc, char **argv, plan_opts *o)
{
    static const cli_cmd cmd = {"plan", NULL, OPTS, print_usage, 0};
    memset(o, 0, sizeof *o);
    o->from[0] = o->from[1] = o->to[0] = o->to[1] = o->speed = NAN;
    o->veh_turn = NAN;
    o->p = trav_plan_params_default();
    int rc = cli_opts_parse(&cmd, argc, argv, o);
    if (rc) return rc;
    trav_plan_params *p = &o->p;
    if (optind < argc) return cli_usage_error("plan", "unexpected argument '%s'", argv[optind]);
    if (!o->have_turn_energy && isfinite(o->veh_turn)) p->turn_j_per_rad = o->veh_turn;
    if (!o->maps_path) return cli_usage_error("plan", "--maps is required");
    if (!o->have_from || !o->have_to) return cli_usage_error("plan", "--from and --to are required");
    if (!o->out) return cli_usage_error("plan", "-o PATH.geojson is required");
    if (p->cost == TRAV_COST_WEIGHTED && p->w_time + p->w_energy + p->w_wear <= 0)
        return cli_usage_error("plan", "--w-time, --w-energy and --w-wear are all 0");
    if (o->have_change && !o->speed_auto)
        return cli_usage_error("plan", "--speed-change needs --speed auto");
    if (o->lay.dem && !o->lay.points && !o->lay.gpx)
        return cli_usage_error("plan", "--dem gives the heights of --points and --gpx; give one");
    return 0;
}

int cmd_plan(int argc, char **argv)
{
    plan_opts o;
    memset(&o, 0, sizeof o);
    int prc = parse_plan_opts(argc, argv, &o);
    if (prc) return prc < 0 ? CLI_OK : prc;
    plan_layers lay = o.lay;
    const char *maps_path = o.maps_path, *out = o.out;
    const double fx = o.from[0], fy = o.from[1], tx = o.to[0], ty = o.to[1], speed = o.speed;
    const int compare = o.compare, rfc7946 = o.rfc7946, speed_auto = o.speed_auto;
    trav_plan_params p = o.p;
    {   /* every output checked before the work */
        const char *ins[] = {maps_path, lay.dem};
        if (cli_check_output("-o", out, ins, 2) != CLI_OK) return CLI_FAIL;
        int lrc = plan_check_layers(&lay, maps_path);
        if (lrc != CLI_OK) return lrc;
    }

    maps_file m;
    int rc = load_maps(maps_path, &m);
    if (rc == CLI_OK) rc = select_speeds(maps_path, &m, speed, speed_auto, p.risk_k > 0);
    if (rc == CLI_OK && p.risk_k > 0 && !m.have_std)
        rc = cli_error("%s has no standard-deviation bands (L_std, E_std, A_std) for every speed "
                       "planned on: --risk needs the maps of an ensemble sweep; make them with "
                       "trav sweep --uncertainty (docs/uncertainty.md), or plan without --risk",
                       maps_path);
    if (rc == CLI_OK && lay.gpx && !m.geo.crs_wkt[0])
        rc = cli_error("--gpx %s: %s has no CRS, and GPX holds WGS 84 longitude, latitude; assign "
                       "the CRS to the maps (gdal_edit.py -a_srs EPSG:XXXX)", lay.gpx, maps_path);
    if (rc != CLI_OK) { free_maps(&m); return rc; }
    /* The output's coordinates and provenance, checked before planning. */
    geojson_ctx gj;
    memset(&gj, 0, sizeof gj);
    char crs_name[300], sha[65] = "", cmdline[8192];
    raster_crs_describe(m.geo.crs_wkt, crs_name, sizeof crs_name);
    OGRSpatialReferenceH s_src = NULL, s_dst = NULL;
    if (rfc7946 && setup_wgs84(maps_path, m.geo.crs_wkt, crs_name, &gj, &s_src, &s_dst) != CLI_OK) {
        if (s_src) OSRDestroySpatialReference(s_src);
        if (s_dst) OSRDestroySpatialReference(s_dst);
        free_maps(&m);
        return CLI_FAIL;
    }
    gj.maps_meta = raster_src_meta_list(m.src, NULL);
    /* the maps' SHA-256 on a second thread, while the planner runs on this one */
    sha_job job = {.path = maps_path};
    int hashing = pthread_create(&job.thread, NULL, sha_thread, &job) == 0;
    if (!hashing) sha_thread(&job);
    raster_command_line(cmdline, sizeof cmdline);
    gj.maps = maps_path;
    gj.maps_sha256 = sha;
    gj.maps_crs = crs_name;
    gj.version = trav_version();
    gj.command = cmdline;
    trav_plan_maps pm[MAX_SPEEDS];
    double speeds[MAX_SPEEDS];
    plan_maps(&m, pm);
    for (int k = 0; k < m.nsel; k++) speeds[k] = pm[k].speed_mps;
    gj.speeds = speeds;
    gj.n_speeds = m.nsel;
    gj.speed_auto = speed_auto;
    gj.speed_change = p.speed_change;
    const size_t ns = (size_t)m.nsel;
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
        if (trav_plan_run_speeds(pm, ns, &params[k], fx, fy, tx, ty, &paths[k], &err) != TRAV_OK) {
            if (err.status == TRAV_E_REFUSED) {
                /* the library's message names the floor, the best route's lowest bound and where */
                cli_error("%s: %s", maps_path, err.msg);
                rc = CLI_REFUSED;
                goto out;
            }
            if (err.status == TRAV_E_UNREACHABLE) {
                char ext[512];
                maps_extent(&m, ext, sizeof ext);
                cli_error("%s: no path from (%.3f, %.3f) to (%.3f, %.3f)%s%s: the points with map "
                          "data do not connect them (nodata, where the patch leaves the terrain "
                          "or touches a DEM hole, blocks the way); %s",
                          maps_path, fx, fy, tx, ty,
                          params[k].turn_radius_m > 0 ? " within the turning radius" : "",
                          params[k].min_l > 0 ? ", even without the L floor --min-l" : "", ext);
            } else {
                cli_error("%s", err.msg);
            }
            rc = CLI_FAIL;
            goto out;
        }
        const trav_path_stats *s = trav_path_get_stats(paths[k]);
        char bound[64] = "";
        if (params[k].risk_k > 0)
            snprintf(bound, sizeof bound, ", min L bound %.3f", s->min_L_bound);
        fprintf(stderr, "trav plan: %s cost: %zu points, %.1f m, cost %.3f, max cost %.3f, min L %.3f%s, "
                        "energy %.3g MJ (turns %.3g), time %.0f s, %lld turns (%.3f s)\n",
                cost_name(params[k].cost), trav_path_size(paths[k]), s->length_m, s->total_cost,
                s->max_cost, s->min_L, bound, s->energy_j / 1e6, s->energy_turn_j / 1e6, s->time_s,
                (long long)s->n_turns,
                cli_now() - t0);
    }
    if (compare && print_compare(pm, ns, params, paths) != CLI_OK) {
        rc = CLI_FAIL;
        goto out;
    }
    if (hashing) pthread_join(job.thread, NULL);
    hashing = 0;
    if (job.ok) memcpy(sha, job.hex, sizeof sha);
    report_snap(paths[0], fx, fy, tx, ty);
    /* the layers first: a DEM that misses the route fails before any output */
    rc = plan_write_layers(&lay, m.geo.crs_wkt, paths[0]);
    if (rc == CLI_OK && (lay.points || lay.gpx))
        fprintf(stderr, "trav plan: wrote%s%s%s%s\n", lay.points ? " " : "",
                lay.points ? lay.points : "", lay.gpx ? " " : "", lay.gpx ? lay.gpx : "");
    if (rc == CLI_OK) rc = plan_write_geojson(out, m.geo.crs_wkt, &gj, paths, params, n);
    if (rc == CLI_OK) fprintf(stderr, "trav plan: wrote %s\n", out);
out:
    if (hashing) pthread_join(job.thread, NULL);
    for (int k = 0; k < n; k++) trav_path_destroy(paths[k]);
    /* free_maps closes the maps after the GeoJSON: gj.maps_meta is their metadata */
    if (gj.ct) OCTDestroyCoordinateTransformation(gj.ct);
    if (s_src) OSRDestroySpatialReference(s_src);
    if (s_dst) OSRDestroySpatialReference(s_dst);
    free_maps(&m);
    return rc;
}
