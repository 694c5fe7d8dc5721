/* trav sim collect | truth | drive: the forwarder simulation (the command,
 * truth and drive; collect in sim_collect.c, validate in cmd_sim_validate.c). */
#include "cli.h"
#include "cli_opts.h"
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

int sim_load_common(const char *cmd, const char *terrain, const char *vehicle_path,
                    const char *out, trav_hmap **hm, raster_georef *geo, trav_vehicle *v)
{
    trav_error err;
    if (!terrain) return cli_error("--terrain is required");
    /* the output first: a run is not started only to fail at its end */
    if (out) {
        const char *ins[] = {terrain, vehicle_path};
        if (cli_check_output("-o", out, ins, 2) != CLI_OK) return CLI_FAIL;
    }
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
    /* after the inputs' checks (they tell of bad files in any build), before
     * any physics: a build without the simulator says so in its own words */
    if (!trav_has_feature("bullet")) {
        trav_hmap_destroy(*hm);
        *hm = NULL;
        return cli_error("%s: this trav was built without the simulator (WITH_BULLET=0); "
                         "rebuild with WITH_BULLET=1 (trav --version lists the features)",
                         cmd);
    }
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

/* "unsettled 3, stuck 2" (the NaN runs by reason) into out[n]; "none" if none. */
static void truth_reasons(const trav_truth_stats *S, char *out, size_t n)
{
    size_t len = 0;
    out[0] = 0;
    for (int r = 1; r < TRAV_TRUTH_REASON_COUNT; r++)
        if (S->reasons[r] && len < n)
            len += (size_t)snprintf(out + len, n - len, "%s%s %llu", len ? ", " : "",
                                    trav_truth_reason_name(r), (unsigned long long)S->reasons[r]);
    if (!out[0]) snprintf(out, n, "none");
}

/* The command line of `trav sim truth`. */
typedef struct {
    const char *terrain, *vpath, *out;
    trav_truth_params tp;
    double hdeg;
    int quiet;
} truth_opts;

/* --start run-up|rest|kick (and "runup"); 0, or a usage error. */
static int parse_truth_start(const cli_arg *a, void *vo)
{
    int k = -1;
    for (int s = 0; s < TRAV_TRUTH_START_COUNT; s++)
        if (!strcmp(a->value, trav_truth_start_name(s))) k = s;
    if (k < 0 && !strcmp(a->value, "runup")) k = TRAV_TRUTH_RUNUP;
    if (k < 0)
        return cli_usage_error("sim truth", "--start '%s': expected run-up, rest or kick", a->value);
    ((truth_opts *)vo)->tp.start = k;
    return 0;
}

static void truth_usage(void);

/* The options, in the order of --help. */
#define CLI_OPTS_OF truth_opts
static const cli_opt TRUTH_OPTS[] = {
    {CLI_STRING("terrain", 't', terrain, "T.tif", NULL)},
    {CLI_STRING("output", 'o', out, "TRUTH.tif", NULL)},
    {CLI_DOUBLE("heading", 'H', hdeg, -3600, 3600, "DEG",
                "driving direction, degrees (0 = east, CCW) (0)")},
    {CLI_DOUBLE("speed", 'v', tp.speed_mps, 0.01, 20, "V", "target speed, m/s (1.3)")},
    {CLI_DOUBLE("spacing", 'S', tp.spacing_m, 0.01, 1e5, "S",
                "grid spacing, m; the same grid as trav sweep (1)")},
    {CLI_FLAG("tap", 0, tp.tap, 1, NULL)},
    {CLI_FLAG("no-tap", 0, tp.tap, 0,
              "the grid from the terrain's north-west pixel centre, as\n"
              "trav sweep --no-tap (default: pixel edges on multiples of\n"
              "the spacing, as trav sweep's default)")},
    {CLI_CUSTOM("start", 0, parse_truth_start, "MODE",
                "how the vehicle enters each point's 1 s window (run-up):\n"
                "run-up  spawned --runup m before the point, settled free,\n"
                "        driven at the speed as collect drives; the window\n"
                "        starts when the articulation joint reaches the point\n"
                "rest    anchored drop, settle, release, one window from rest\n"
                "        (the paper's)\n"
                "kick    anchored drop, settle, release at the speed (the\n"
                "        protocol before run-up)")},
    {CLI_DOUBLE("runup", 0, tp.runup_m, 1, 50, "M", "run-up length, m, in [1, 50] (6)")},
    {CLI_DOUBLE("drift-tol", 0, tp.drift_tol_m, 0.01, 10, "M",
                "run-up: largest lateral offset at the point, m (0.5)")},
    {CLI_FLAG("per-point", 0, tp.line_drives, 0,
              "run-up: one spawn per point (default: one drive per grid\n"
              "line along headings on multiples of 45 deg)")},
    {CLI_INT("repeats", 0, tp.repeats, 1, 10000, "K",
             "simulate each point K times (1); K >= 2 adds the bands\n"
             "L_std, E_std, A_std (the labels' noise floor)")},
    {CLI_DOUBLE("jitter", 0, tp.jitter_m, 0, 5, "D",
                "offset each repeat's spawn by up to D m (0), seeded")},
    {CLI_INT("seed", 0, tp.seed, 0, 0x7fffffffL, "S", "seed of the offsets (0)")},
    {CLI_STRING("vehicle", 'V', vpath, "F", "vehicle description (built-in forwarder)")},
    {CLI_INT("threads", 'j', tp.n_threads, 0, 1024, "N",
             "threads (0 = all); results do not depend on it")},
    {CLI_FLAG("quiet", 'q', quiet, 1, "")},
    {CLI_HELP('h')},
    {CLI_END},
};
#undef CLI_OPTS_OF

static void truth_usage(void)
{
    printf("usage: trav sim truth --terrain T.tif -o TRUTH.tif [options]\n");
    cli_opts_help(stdout, TRUTH_OPTS, 22, 1);
    printf("Bands L, E, A (the mean over the repeats), then L_std, E_std, A_std when K >= 2.\n"
           "NaN where the point has no value: its patch is off the terrain, or the vehicle\n"
           "did not settle, got stuck, overturned, drifted or left the terrain before the\n"
           "window ended; the counts by reason are printed and stored as TRAV_TRUTH_NAN\n"
           "(docs/truth.md).\n");
}

/* The options into *o and the checks of the parameters: 0 to go on, -1
 * after --help, else the exit status. */
static int parse_truth_opts(int argc, char **argv, truth_opts *o)
{
    static const cli_cmd cmd = {"sim truth", NULL, TRUTH_OPTS, truth_usage, 0};
    memset(o, 0, sizeof *o);
    trav_truth_params *tp = &o->tp;
    *tp = trav_truth_params_default();
    int rc = cli_opts_parse(&cmd, argc, argv, o);
    if (rc) return rc;
    if (optind < argc) return cli_usage_error("sim truth", "unexpected argument '%s'", argv[optind]);
    if (!o->out) return cli_usage_error("sim truth", "-o/--output is required");
    if (!o->terrain) return cli_usage_error("sim truth", "--terrain is required");
    tp->heading_rad = o->hdeg * CLI_PI / 180.0;
    trav_error err;
    if (trav_truth_params_check(tp, &err)) return cli_usage_error("sim truth", "%s", err.msg);
    return 0;
}

/* What the truth map is, as a sweep's maps record it (docs/maps.md): the
 * items of its default metadata domain, list[] NULL-terminated. */
typedef struct {
    char prod[96], bands[200], speed[64], head[64], conv[96], sp[64], veh[320];
    char start[96], runup[64], rep[96], nan[600], pts[128], cost[160], drift[160];
    const char *list[16];
} truth_meta;

static void truth_meta_fill(truth_meta *m, const truth_opts *o, int nb, const trav_grid *g,
                            const trav_vehicle *v, const trav_truth_stats *S, const char *why,
                            double wall)
{
    const trav_truth_params *tp = &o->tp;
    snprintf(m->prod, sizeof m->prod, "TRAV_PRODUCT=ground truth (trav sim truth)");
    snprintf(m->bands, sizeof m->bands, "TRAV_BANDS=L, E, A of one heading and speed%s (band "
             "descriptions 'L h=45deg v=1.30'); NaN = no value (TRAV_TRUTH_NAN)",
             nb == 6 ? ", then L_std, E_std, A_std over the repeats" : "");
    snprintf(m->speed, sizeof m->speed, "TRAV_SPEEDS=%g", tp->speed_mps);
    snprintf(m->head, sizeof m->head, "TRAV_HEADINGS_DEG=%g", round(o->hdeg * 1e6) / 1e6);
    snprintf(m->conv, sizeof m->conv, "TRAV_HEADING_CONVENTION=degrees, 0 = east (+x), "
             "counter-clockwise, 90 = north (+y)");
    snprintf(m->sp, sizeof m->sp, "TRAV_SPACING_M=%.17g", g->cell_m);
    snprintf(m->veh, sizeof m->veh, "TRAV_VEHICLE=%s", v->name);
    snprintf(m->start, sizeof m->start, "TRAV_TRUTH_START=%s", trav_truth_start_name(tp->start));
    snprintf(m->runup, sizeof m->runup, "TRAV_TRUTH_RUNUP_M=%g", tp->start == TRAV_TRUTH_RUNUP ? tp->runup_m : 0.0);
    snprintf(m->rep, sizeof m->rep, "TRAV_TRUTH_REPEATS=%d jitter %g m seed %llu", tp->repeats,
             tp->jitter_m, (unsigned long long)tp->seed);
    snprintf(m->nan, sizeof m->nan, "TRAV_TRUTH_NAN=%s", why);
    snprintf(m->pts, sizeof m->pts, "TRAV_TRUTH_POINTS=%llu points, %llu with a value, %llu runs",
             (unsigned long long)S->points, (unsigned long long)S->valid, (unsigned long long)S->runs);
    snprintf(m->cost, sizeof m->cost, "TRAV_TRUTH_COST=%llu spawns, %.1f vehicle-s simulated, %.1f s wall",
             (unsigned long long)S->spawns, S->sim_time_s, wall);
    snprintf(m->drift, sizeof m->drift, "TRAV_TRUTH_DRIFT=lateral mean %.3f max %.3f m, heading mean "
             "%.2f max %.2f deg", S->drift_mean_m, S->drift_max_m, S->heading_err_mean_rad * 180 / CLI_PI,
             S->heading_err_max_rad * 180 / CLI_PI);
    const char *items[] = {m->prod, m->bands, m->speed, "TRAV_SPEED_UNIT=m/s", m->head, m->conv,
                           m->sp, m->veh, m->start, m->runup, m->rep, m->nan, m->pts, m->cost,
                           tp->start == TRAV_TRUTH_RUNUP ? m->drift : NULL, NULL};
    memcpy(m->list, items, sizeof items);
}

static void print_truth_summary(const truth_opts *o, const trav_grid *g,
                                const trav_truth_stats *S, const char *why, const char *drift,
                                double wall)
{
    const trav_truth_params *tp = &o->tp;
    fprintf(stderr, "trav sim truth: %lld x %lld points (%s) in %.1f s -> %s\n", (long long)g->nx,
            (long long)g->ny, trav_truth_start_name(tp->start), wall, o->out);
    fprintf(stderr, "trav sim truth: %llu of %llu points with a value; NaN runs by reason: %s\n",
            (unsigned long long)S->valid, (unsigned long long)S->points, why);
    fprintf(stderr, "trav sim truth: %llu spawns, %.1f vehicle-s simulated (%.2f per point), "
            "%.3f wall-s per point\n", (unsigned long long)S->spawns, S->sim_time_s,
            S->sim_time_s / (double)S->points, wall / (double)S->points);
    if (tp->start == TRAV_TRUTH_RUNUP)
        fprintf(stderr, "trav sim truth: %s\n", drift + strlen("TRAV_TRUTH_DRIFT="));
}

static int sim_truth(int argc, char **argv)
{
    truth_opts o;
    int rc = parse_truth_opts(argc, argv, &o);
    if (rc)
        return rc < 0 ? CLI_OK : rc;
    const trav_truth_params *tp = &o.tp;
    trav_error err;
    trav_hmap *hm = NULL;
    raster_georef geo;
    trav_vehicle v;
    rc = sim_load_common("sim truth", o.terrain, o.vpath, o.out, &hm, &geo, &v);
    if (rc) return rc;
    trav_grid g;
    if (trav_sim_truth_grid(hm, tp, &g, &err)) {
        trav_hmap_destroy(hm);
        return cli_error("%s", err.msg);
    }
    if (g.nx < 2 || g.ny < 2) {
        trav_hmap_destroy(hm);
        return cli_usage_error("sim truth",
                               "--spacing %g m gives a grid of %lld x %lld points on this terrain; "
                               "a map needs at least 2 x 2",
                               tp->spacing_m, (long long)g.nx, (long long)g.ny);
    }
    size_t n = (size_t)(g.nx * g.ny);
    int nb = tp->repeats >= 2 ? 6 : 3;
    float *bands = malloc((size_t)nb * n * sizeof(float));
    if (!bands) {
        trav_hmap_destroy(hm);
        return cli_error("out of memory (%zu grid points)", n);
    }
    trav_truth_out to;
    memset(&to, 0, sizeof to);
    to.L = bands;
    to.E = bands + n;
    to.A = bands + 2 * n;
    if (nb == 6) {
        to.L_std = bands + 3 * n;
        to.E_std = bands + 4 * n;
        to.A_std = bands + 5 * n;
    }
    to.n_cells = n;
    truth_ctx tc = {cli_now(), 0, o.quiet};
    trav_truth_stats S;
    cli_signals_install(NULL);
    int st = trav_sim_truth_run(hm, &v, tp, &to, truth_progress, &tc, &S, &err);
    trav_hmap_destroy(hm);
    if (st) {
        free(bands);
        return cli_error("%s", err.msg);
    }
    double wall = cli_now() - tc.t0;
    raster_georef og = geo;
    og.grid = g;
    /* The same band descriptions as `trav sweep` (--uncertainty for the
     * _std bands), so plan, render and compare treat simulated and predicted
     * maps alike. */
    char desc[6][64];
    const char *names[6];
    for (int m = 0; m < nb; m++) {
        maps_band_format(desc[m], sizeof desc[m], "LEA"[m % 3], m >= 3, o.hdeg, tp->speed_mps);
        names[m] = desc[m];
    }
    char why[512];
    truth_reasons(&S, why, sizeof why);
    truth_meta meta;
    truth_meta_fill(&meta, &o, nb, &g, &v, &S, why, wall);
    raster_dst_opts wo = {0, 0, NULL, NULL, meta.list, 0, NULL, NULL, NULL};
    st = raster_write_ex(o.out, &og, nb, bands, names, 1, NAN, &wo, &err);
    free(bands);
    if (st) return cli_error("%s", err.msg);
    if (!o.quiet)
        print_truth_summary(&o, &g, &S, why, meta.drift, wall);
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
