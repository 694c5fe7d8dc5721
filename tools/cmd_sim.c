/* trav sim collect | truth | drive: the forwarder simulation (the command,
 * truth and drive; collect in sim_collect.c, validate in cmd_sim_validate.c). */
#include "cli.h"
#include "maps.h"
#include "raster.h"
#include "sim_cli.h"

#include <trav/dataset.h>
#include <trav/sim.h>
#include <trav/vehicle.h>

#include <ctype.h>
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>


/* SIGINT / SIGTERM stop a run cleanly (tools/cli_signal.c): the records so
 * far are kept, the temporary outputs removed. */
static void usage_top(FILE *f)
{
    fprintf(f,
            "usage: trav sim <collect|truth|drive|validate|fingerprint> [options]   (trav sim <sub> --help)\n"
            "  collect  the paper's data collection: random spawns, straight driving -> .trd\n"
            "  truth    ground-truth L, E, A maps on the sweep grid -> 3-band GeoTIFF\n"
            "  drive    follow a polyline (CSV x,y or GeoJSON LineString), log pose and L, E, A\n"
            "  validate the physics validation suite (docs/validation.md)\n"
            "  fingerprint  the simulator's physics id (datasets and weights record it)\n");
}

int sim_load_common(const char *terrain, const char *vehicle_path, trav_hmap **hm,
                       raster_georef *geo, trav_vehicle *v)
{
    trav_error err;
    if (!terrain) return cli_error("--terrain is required");
    if (vehicle_path) {
        char vp[4096]; /* a path, or a bare NAME found as vehicles/NAME.ini (cli.h) */
        if (cli_find_vehicle(vehicle_path, vp, sizeof vp)) return CLI_FAIL;
        if (trav_vehicle_load(vp, v, &err)) return cli_error("%s", err.msg);
    } else {
        trav_vehicle_default(v);
    }
    /* the DEM checks of every terrain reader (raster.h, docs/inputs.md) */
    raster_dem_opts dopt = {0, RASTER_NODATA_REFUSE, NULL, NULL};
    raster_dem_info dinfo;
    if (raster_read_dem(terrain, &dopt, hm, geo, &dinfo, &err)) return cli_error("%s", err.msg);
    for (int k = 0; k < dinfo.nwarn; k++) cli_warn("%s", dinfo.warn[k]);
    return CLI_OK;
}

/* ---- truth ---- */

typedef struct {
    double t0, last;
    int quiet;
} truth_ctx;

static int truth_progress(double done, double total, void *ud)
{
    truth_ctx *c = ud;
    double now = cli_now();
    if (!c->quiet && (now - c->last > 2.0 || done >= total)) {
        double el = now - c->t0;
        fprintf(stderr, "trav sim truth: %.0f / %.0f points, ETA %.0f s\n", done, total,
                done > 0 ? el * (total - done) / done : 0);
        c->last = now;
    }
    return cli_stop ? 1 : 0;
}

static int sim_truth(int argc, char **argv)
{
    static const struct option opts[] = {
        {"terrain", required_argument, 0, 't'}, {"vehicle", required_argument, 0, 'V'},
        {"heading", required_argument, 0, 'H'}, {"speed", required_argument, 0, 'v'},
        {"spacing", required_argument, 0, 'S'}, {"output", required_argument, 0, 'o'},
        {"threads", required_argument, 0, 'j'}, {"quiet", no_argument, 0, 'q'},
        {"help", no_argument, 0, 'h'},          {0, 0, 0, 0}};
    const char *terrain = NULL, *vpath = NULL, *out = NULL;
    trav_truth_params tp = trav_truth_params_default();
    double hdeg = 0;
    int quiet = 0, c;
    long lv;
    optind = 1;
    while ((c = getopt_long(argc, argv, "t:V:H:v:S:o:j:qh", opts, NULL)) != -1) {
        switch (c) {
        case 't': terrain = optarg; break;
        case 'V': vpath = optarg; break;
        case 'H':
            if (cli_parse_double("--heading", optarg, -3600, 3600, &hdeg)) return CLI_USAGE;
            break;
        case 'v':
            if (cli_parse_double("--speed", optarg, 0.01, 20, &tp.speed_mps)) return CLI_USAGE;
            break;
        case 'S':
            if (cli_parse_double("--spacing", optarg, 0.01, 1e5, &tp.spacing_m)) return CLI_USAGE;
            break;
        case 'o': out = optarg; break;
        case 'j':
            if (cli_parse_int("--threads", optarg, 0, 1024, &lv)) return CLI_USAGE;
            tp.n_threads = (int)lv;
            break;
        case 'q': quiet = 1; break;
        case 'h':
            printf("usage: trav sim truth --terrain T.tif -o TRUTH.tif [options]\n"
                   "  -H, --heading DEG   driving direction, degrees (0 = east, CCW) (0)\n"
                   "  -v, --speed V       target speed, m/s (1.3)\n"
                   "  -S, --spacing S     grid spacing, m; the same grid as trav sweep (1)\n"
                   "  -V, --vehicle F     vehicle description (built-in forwarder)\n"
                   "  -j, --threads N     threads (0 = all); results do not depend on it\n"
                   "  -q, --quiet\n"
                   "Each grid point: anchored drop (vertical only, fixed yaw), relax, release at\n"
                   "the speed, one 1 s window.  Bands L, E, A; NaN where the vehicle does not fit.\n");
            return CLI_OK;
        default: return cli_usage_error("sim truth", "bad option");
        }
    }
    if (optind < argc) return cli_usage_error("sim truth", "unexpected argument '%s'", argv[optind]);
    if (!out) return cli_usage_error("sim truth", "-o/--output is required");
    if (!terrain) return cli_usage_error("sim truth", "--terrain is required");
    tp.heading_rad = hdeg * CLI_PI / 180.0;
    trav_hmap *hm = NULL;
    raster_georef geo;
    trav_vehicle v;
    int rc = sim_load_common(terrain, vpath, &hm, &geo, &v);
    if (rc) return rc;
    trav_error err;
    trav_grid g;
    if (trav_sim_truth_grid(hm, &tp, &g, &err)) {
        trav_hmap_destroy(hm);
        return cli_error("%s", err.msg);
    }
    if (g.nx < 2 || g.ny < 2) {
        trav_hmap_destroy(hm);
        return cli_usage_error("sim truth",
                               "--spacing %g m gives a grid of %lld x %lld points on this terrain; "
                               "a map needs at least 2 x 2",
                               tp.spacing_m, (long long)g.nx, (long long)g.ny);
    }
    size_t n = (size_t)(g.nx * g.ny);
    float *bands = malloc(3 * n * sizeof(float));
    if (!bands) {
        trav_hmap_destroy(hm);
        return cli_error("out of memory (%zu grid points)", n);
    }
    truth_ctx tc = {cli_now(), 0, quiet};
    cli_signals_install(NULL);
    int st = trav_sim_truth(hm, &v, &tp, bands, bands + n, bands + 2 * n, n, truth_progress, &tc,
                            &err);
    trav_hmap_destroy(hm);
    if (st) {
        free(bands);
        return cli_error("%s", err.msg);
    }
    raster_georef og = geo;
    og.grid = g;
    /* The same band descriptions as `trav sweep`, so plan, render and compare
     * treat simulated and predicted maps alike. */
    char desc[3][64];
    const char *names[3];
    for (int m = 0; m < 3; m++) {
        maps_band_format(desc[m], sizeof desc[m], "LEA"[m], 0, hdeg, tp.speed_mps);
        names[m] = desc[m];
    }
    /* what the truth map is, as a sweep's maps record it (docs/maps.md) */
    char m_prod[96], m_bands[160], m_speed[64], m_head[64], m_conv[96], m_sp[64], m_veh[320];
    snprintf(m_prod, sizeof m_prod, "TRAV_PRODUCT=ground truth (trav sim truth)");
    snprintf(m_bands, sizeof m_bands, "TRAV_BANDS=L, E, A of one heading and speed (band "
             "descriptions 'L h=45deg v=1.30'); NaN = the vehicle does not fit");
    snprintf(m_speed, sizeof m_speed, "TRAV_SPEEDS=%g", tp.speed_mps);
    snprintf(m_head, sizeof m_head, "TRAV_HEADINGS_DEG=%g", round(hdeg * 1e6) / 1e6);
    snprintf(m_conv, sizeof m_conv, "TRAV_HEADING_CONVENTION=degrees, 0 = east (+x), "
             "counter-clockwise, 90 = north (+y)");
    snprintf(m_sp, sizeof m_sp, "TRAV_SPACING_M=%.17g", g.cell_m);
    snprintf(m_veh, sizeof m_veh, "TRAV_VEHICLE=%s", v.name);
    const char *const prov[] = {m_prod, m_bands, m_speed, "TRAV_SPEED_UNIT=m/s", m_head, m_conv,
                                m_sp, m_veh, NULL};
    raster_dst_opts wo = {0, 0, NULL, NULL, prov, 0, NULL, NULL};
    st = raster_write_ex(out, &og, 3, bands, names, 1, NAN, &wo, &err);
    free(bands);
    if (st) return cli_error("%s", err.msg);
    if (!quiet)
        fprintf(stderr, "trav sim truth: %lld x %lld points in %.1f s -> %s\n", (long long)g.nx,
                (long long)g.ny, cli_now() - tc.t0, out);
    return CLI_OK;
}

/* ---- drive ---- */

/* Polyline from CSV ("x,y" per line; '#' comments and a non-numeric header
 * line are skipped) or GeoJSON (the first LineString's coordinates). */
static int read_path(const char *path, double **xy, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f) return cli_error("%s: cannot open: %s", path, strerror(errno));
    size_t cap = 1 << 16, len = 0;
    char *buf = malloc(cap + 1);
    size_t got;
    while (buf && (got = fread(buf + len, 1, cap - len, f)) > 0) {
        len += got;
        if (len == cap) {
            char *nb = cap < ((size_t)1 << 28) ? realloc(buf, cap * 2 + 1) : NULL;
            if (!nb) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb;
            cap *= 2;
        }
    }
    fclose(f);
    if (!buf) return cli_error("%s: too large or out of memory", path);
    buf[len] = 0;
    size_t pcap = 256, pn = 0;
    double *pts = malloc(pcap * 2 * sizeof(double));
    if (!pts) {
        free(buf);
        return cli_error("out of memory");
    }
    const char *s = buf;
    while (*s && isspace((unsigned char)*s)) s++;
    int geojson = *s == '{';
    int rc = CLI_OK;
    if (geojson) {
        /* the first LineString (a MultiPoint or Polygon feature before it is skipped) */
        double *gxy = NULL;
        size_t gn = 0;
        char why[256];
        if (cli_geojson_linestring(buf, &gxy, &gn, why, sizeof why) != 0) {
            rc = cli_error("%s: %s", path, why);
        } else {
            free(pts);
            pts = gxy;
            pn = gn;
        }
    } else {
        int line = 0;
        char *save = NULL;
        for (char *l = strtok_r(buf, "\n", &save); l && rc == CLI_OK; l = strtok_r(NULL, "\n", &save)) {
            line++;
            char *h = strchr(l, '#');
            if (h) *h = 0;
            while (*l && isspace((unsigned char)*l)) l++;
            if (!*l || *l == '\r') continue;
            char *e;
            double x = strtod(l, &e);
            if (e == l) {
                if (pn == 0 && line == 1) continue; /* header line */
                rc = cli_error("%s:%d: expected 'x,y'", path, line);
                break;
            }
            char *q = e;
            while (*q && (isspace((unsigned char)*q) || *q == ',' || *q == ';')) q++;
            double y = strtod(q, &e);
            if (e == q) { rc = cli_error("%s:%d: expected 'x,y'", path, line); break; }
            /* further numeric columns are allowed, junk is not */
            if (e[strspn(e, "0123456789+-.eE,; \t\r")] != '\0') {
                rc = cli_error("%s:%d: unexpected text after 'x,y': '%.40s'", path, line, e);
                break;
            }
            if (!isfinite(x) || !isfinite(y)) { rc = cli_error("%s:%d: non-finite coordinate", path, line); break; }
            if (pn == pcap) {
                pcap *= 2;
                double *np = realloc(pts, pcap * 2 * sizeof(double));
                if (!np) { rc = cli_error("out of memory"); break; }
                pts = np;
            }
            pts[2 * pn] = x;
            pts[2 * pn + 1] = y;
            pn++;
        }
    }
    free(buf);
    if (rc == CLI_OK && pn < 2) rc = cli_error("%s: the path needs at least 2 points", path);
    if (rc) {
        free(pts);
        return rc;
    }
    *xy = pts;
    *n = pn;
    return CLI_OK;
}

static int drive_row(const trav_drive_row *r, void *ud)
{
    FILE *f = ud;
    fprintf(f, "%.3f,%.4f,%.4f,%.4f,%.5f,%.4f,%.5f,%.3f,%.5f,%.5f,%.5f,%.1f,%d\n", r->t_s, r->x_m,
            r->y_m, r->z_m, r->heading_rad, r->speed_mps, r->waist_yaw_rad, r->s_m, r->L, r->E,
            r->A, r->power_w, r->stuck);
    return cli_stop ? 1 : 0;
}

static int sim_drive(int argc, char **argv)
{
    static const struct option opts[] = {
        {"terrain", required_argument, 0, 't'},   {"vehicle", required_argument, 0, 'V'},
        {"path", required_argument, 0, 'p'},      {"speed", required_argument, 0, 'v'},
        {"lookahead", required_argument, 0, 'l'}, {"output", required_argument, 0, 'o'},
        {"max-time", required_argument, 0, 'T'},  {"time", required_argument, 0, 1},
        {"hold", required_argument, 0, 2},        {"ramp", required_argument, 0, 3},
        {"steer", required_argument, 0, 4},       {"keep-going", no_argument, 0, 5},
        {"quiet", no_argument, 0, 'q'},           {"help", no_argument, 0, 'h'},
        {0, 0, 0, 0}};
    const char *terrain = NULL, *vpath = NULL, *out = NULL, *ppath = NULL;
    trav_drive_params dp = trav_drive_params_default();
    int quiet = 0, c;
    optind = 1;
    while ((c = getopt_long(argc, argv, "t:V:p:v:l:o:T:qh", opts, NULL)) != -1) {
        switch (c) {
        case 't': terrain = optarg; break;
        case 'V': vpath = optarg; break;
        case 'p': ppath = optarg; break;
        case 'v':
            if (cli_parse_double("--speed", optarg, 0, 20, &dp.speed_mps)) return CLI_USAGE;
            break;
        case 'l':
            if (cli_parse_double("--lookahead", optarg, 0.6, 99, &dp.lookahead_m)) return CLI_USAGE;
            break;
        case 'T':
            if (cli_parse_double("--max-time", optarg, 0, 1e6, &dp.max_time_s)) return CLI_USAGE;
            break;
        case 1:
            if (cli_parse_double("--time", optarg, 0.05, 1e6, &dp.max_time_s)) return CLI_USAGE;
            break;
        case 2:
            if (cli_parse_double("--hold", optarg, 0, 1e6, &dp.hold_s)) return CLI_USAGE;
            break;
        case 3:
            if (cli_parse_double("--ramp", optarg, 0, 1e6, &dp.ramp_s)) return CLI_USAGE;
            break;
        case 4:
            if (!strcmp(optarg, "fixed"))
                dp.steer = TRAV_STEER_FIXED;
            else if (!strcmp(optarg, "pursuit"))
                dp.steer = TRAV_STEER_PURSUIT;
            else
                return cli_usage_error("sim drive", "--steer: '%s' is not 'fixed' or 'pursuit'",
                                       optarg);
            break;
        case 5: dp.keep_going = 1; break;
        case 'o': out = optarg; break;
        case 'q': quiet = 1; break;
        case 'h':
            printf("usage: trav sim drive --terrain T.tif --path P.csv|P.geojson [-o LOG.csv]\n"
                   "  -p, --path P        polyline: CSV 'x,y' lines or a GeoJSON LineString\n"
                   "  -v, --speed V       target speed, m/s, 0..20 (0.675); 0 = a braked hold\n"
                   "      --hold S        braked (target 0, wheels held) for S s first (0)\n"
                   "      --ramp S        then ramp the target linearly from 0 to V over S s\n"
                   "                      (0 = a step)\n"
                   "      --steer MODE    pursuit: pure pursuit along the path on the waist angle\n"
                   "                      (default); fixed: waist held at 0, straight along the\n"
                   "                      initial heading (the path's first segment)\n"
                   "  -l, --lookahead M   pure-pursuit look-ahead, m (6)\n"
                   "      --keep-going    do not stop when the stuck rule fires (d_tau < 0.2 d for\n"
                   "                      5 windows); it is only logged in the stuck column\n"
                   "  -T, --max-time S    stop after S s (0 = hold + ramp + 30 + 3 x length / V;\n"
                   "      --time S        hold + 30 at --speed 0); --time is the same, S > 0\n"
                   "  -V, --vehicle F     vehicle description (built-in forwarder)\n"
                   "  -o, --output F      CSV log (default stdout): t,x,y,z,heading,speed,\n"
                   "                      waist,s,L,E,A,power,stuck at 20 Hz\n"
                   "The vehicle is spawned at the first point heading along the first segment,\n"
                   "on the terrain's local plane, and relaxed anchored (x, y, yaw held) so it can\n"
                   "start on a slope; t = 0 is the release.  Each row's L, E, A are those of the\n"
                   "window [t, t + 1 s]; speed is |v| of the joint in 3-D; the nominal distance d\n"
                   "of a window is the integral of the target over it (v tau at a constant\n"
                   "target).  L and E are nan where d = 0 (the hold, --speed 0: no distance was\n"
                   "asked for) and in the last second; A is measured in every complete window.\n"
                   "stuck is 1 on the row that completes the stuck rule.  The run ends at the\n"
                   "path's end, the time limit, the terrain's edge, an overturn, or (without\n"
                   "--keep-going) the first stuck row.\n");
            return CLI_OK;
        default: return cli_usage_error("sim drive", "bad option");
        }
    }
    if (optind < argc) return cli_usage_error("sim drive", "unexpected argument '%s'", argv[optind]);
    if (!ppath) return cli_usage_error("sim drive", "--path is required");
    if (!terrain) return cli_usage_error("sim drive", "--terrain is required");
    double *xy = NULL;
    size_t n = 0;
    int rc = read_path(ppath, &xy, &n);
    if (rc) return rc;
    trav_hmap *hm = NULL;
    raster_georef geo;
    trav_vehicle v;
    if ((rc = sim_load_common(terrain, vpath, &hm, &geo, &v))) {
        free(xy);
        return rc;
    }
    cli_out o;
    if (cli_out_open(&o, out) != CLI_OK) {
        free(xy);
        trav_hmap_destroy(hm);
        return CLI_FAIL;
    }
    FILE *f = o.f;
    fprintf(f, "t,x,y,z,heading,speed,waist,s,L,E,A,power,stuck\n");
    cli_signals_install(NULL);
    trav_error err;
    int reached = 0;
    int st = trav_sim_drive(hm, &v, &dp, xy, n, drive_row, f, &reached, &err);
    free(xy);
    trav_hmap_destroy(hm);
    if (st) {
        cli_out_close(&o, 0);
        return cli_error("%s", err.msg);
    }
    if (cli_out_close(&o, 1) != CLI_OK) return CLI_FAIL;
    if (!quiet) fprintf(stderr, "trav sim drive: %s\n", reached ? "reached the end of the path" : "did not reach the end of the path");
    return CLI_OK;
}

int cmd_sim(int argc, char **argv)
{
    if (argc < 2) {
        usage_top(stderr);
        return CLI_USAGE;
    }
    const char *sub = argv[1];
    if (!strcmp(sub, "-h") || !strcmp(sub, "--help")) {
        usage_top(stdout);
        return CLI_OK;
    }
    if (!strcmp(sub, "collect")) return sim_collect(argc - 1, argv + 1);
    if (!strcmp(sub, "truth")) return sim_truth(argc - 1, argv + 1);
    if (!strcmp(sub, "drive")) return sim_drive(argc - 1, argv + 1);
    if (!strcmp(sub, "validate")) return cmd_sim_validate(argc - 1, argv + 1);
    if (!strcmp(sub, "fingerprint")) return cmd_sim_fingerprint(argc - 1, argv + 1);
    return cli_usage_error("sim", "unknown subcommand '%s'", sub);
}
