/* trav sim drive: drive a path (and its planned speed profile) in the
 * simulator; the log, the summary (docs/driving.md). */
#include "cli.h"
#include "cli_opts.h"
#include "raster.h"
#include "sim_cli.h"

#include <trav/sim.h>
#include <trav/vehicle.h>

#include <ctype.h>
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* The whole file, NUL-terminated, into *text (malloc'd). */
static int read_text(const char *path, char **text)
{
    errno = 0;
    if (!(*text = cli_slurp(path, NULL)))
        return cli_error("%s: cannot read: %s", path, errno ? strerror(errno) : "out of memory");
    return CLI_OK;
}

/* A path being read: points and (optionally) a speed per point. */
typedef struct {
    double *xy, *speed;
    size_t n, cap;
} path_pts;

static int path_add(path_pts *p, double x, double y, double v)
{
    if (p->n == p->cap) {
        size_t cap = p->cap ? p->cap * 2 : 256;
        double *nxy = realloc(p->xy, cap * 2 * sizeof(double));
        if (nxy) p->xy = nxy;
        double *nv = nxy ? realloc(p->speed, cap * sizeof(double)) : NULL;
        if (!nv) return cli_error("out of memory");
        p->speed = nv;
        p->cap = cap;
    }
    p->xy[2 * p->n] = x;
    p->xy[2 * p->n + 1] = y;
    p->speed[p->n++] = v;
    return CLI_OK;
}

/* The third name of a CSV header line is a speed column: "speed" or "speed_mps". */
static int header_has_speed(const char *l)
{
    for (int col = 0; col < 2; col++) {
        l += strcspn(l, ",;\t ");
        l += strspn(l, ",;\t ");
    }
    size_t k = strcspn(l, ",;\t \r");
    return (k == 5 && !strncasecmp(l, "speed", 5)) || (k == 9 && !strncasecmp(l, "speed_mps", 9));
}

/* CSV: "x,y" or "x,y,speed" per line; '#' comments; a non-numeric first line
 * is a header.  With a header, the third column is the speed only if it is
 * named speed or speed_mps (other columns are ignored, as always); without
 * one, a third number on the first line makes it the speed column, and then
 * every line needs one.  *has_speed: the file gave speeds. */
static int parse_csv(const char *path, char *buf, path_pts *p, int *has_speed)
{
    int line = 0, speed_col = -1; /* -1: not known yet */
    char *save = NULL;
    for (char *l = strtok_r(buf, "\n", &save); l; l = strtok_r(NULL, "\n", &save)) {
        line++;
        char *h = strchr(l, '#');
        if (h) *h = 0;
        while (*l && isspace((unsigned char)*l)) l++;
        if (!*l || *l == '\r') continue;
        char *e;
        double x = strtod(l, &e), y, v = NAN;
        if (e == l) {
            if (p->n == 0 && line == 1) { /* header line */
                speed_col = header_has_speed(l);
                continue;
            }
            return cli_error("%s:%d: expected 'x,y' or 'x,y,speed'", path, line);
        }
        char *q = e + strspn(e, ",; \t");
        y = strtod(q, &e);
        if (e == q) return cli_error("%s:%d: expected 'x,y' or 'x,y,speed'", path, line);
        q = e + strspn(e, ",; \t\r");
        int has3 = 0;
        if (*q) {
            v = strtod(q, &e);
            has3 = e != q;
        }
        if (speed_col < 0) speed_col = has3;
        /* further numeric columns are allowed, junk is not */
        const char *rest = has3 ? e : q;
        if (rest[strspn(rest, "0123456789+-.eE,; \t\r")] != '\0')
            return cli_error("%s:%d: unexpected text after 'x,y': '%.40s'", path, line, rest);
        if (!isfinite(x) || !isfinite(y)) return cli_error("%s:%d: non-finite coordinate", path, line);
        if (speed_col && !has3)
            return cli_error("%s:%d: no speed in the third column (the file's first point has "
                             "one: every point needs one)", path, line);
        if (speed_col && !(isfinite(v) && v >= 0.05 && v <= 20))
            return cli_error("%s:%d: speed %g m/s is not in [0.05, 20]", path, line, v);
        if (path_add(p, x, y, speed_col ? v : NAN)) return CLI_FAIL;
    }
    *has_speed = speed_col == 1;
    return CLI_OK;
}

/* GeoJSON: the first LineString; its Feature's properties.speed_mps, when
 * there, one speed per coordinate. */
static int parse_geojson(const char *path, const char *buf, path_pts *p, int *has_speed)
{
    double *gxy = NULL, *gv = NULL;
    size_t gn = 0, nv = 0;
    char why[256];
    if (cli_geojson_linestring(buf, &gxy, &gn, why, sizeof why) != 0)
        return cli_error("%s: %s", path, why);
    int r = cli_geojson_linestring_numbers(buf, "speed_mps", &gv, &nv, why, sizeof why);
    int rc = CLI_OK;
    if (r < 0) {
        rc = cli_error("%s: %s", path, why);
    } else if (r == 0 && nv != gn) {
        rc = cli_error("%s: properties.speed_mps has %zu values for %zu coordinates (one per "
                       "coordinate: the speed of the segment starting there)", path, nv, gn);
    }
    for (size_t k = 0; rc == CLI_OK && k < nv; k++)
        if (!(isfinite(gv[k]) && gv[k] >= 0.05 && gv[k] <= 20))
            rc = cli_error("%s: properties.speed_mps[%zu] = %g m/s is not in [0.05, 20]", path, k,
                           gv[k]);
    for (size_t k = 0; rc == CLI_OK && k < gn; k++)
        rc = path_add(p, gxy[2 * k], gxy[2 * k + 1], r == 0 ? gv[k] : NAN) ? CLI_FAIL : CLI_OK;
    *has_speed = r == 0;
    free(gxy);
    free(gv);
    return rc;
}

/* The path file: points, and *speed (NULL: the file gives none); sim_cli.h. */
int sim_drive_read_path(const char *path, double **xy, double **speed, size_t *n)
{
    char *buf = NULL;
    int rc = read_text(path, &buf);
    if (rc) return rc;
    path_pts p = {NULL, NULL, 0, 0};
    const char *s = cli_skip_bom(buf);
    s += strspn(s, " \t\r\n");
    int has_speed = 0;
    char *b = buf + (cli_skip_bom(buf) - buf);
    rc = *s == '{' ? parse_geojson(path, b, &p, &has_speed) : parse_csv(path, b, &p, &has_speed);
    free(buf);
    if (rc == CLI_OK && p.n < 2) rc = cli_error("%s: the path needs at least 2 points", path);
    if (rc) {
        free(p.xy);
        free(p.speed);
        return rc;
    }
    if (!has_speed) {
        free(p.speed);
        p.speed = NULL;
    }
    *xy = p.xy;
    *speed = p.speed;
    *n = p.n;
    return CLI_OK;
}

static int drive_row(const trav_drive_row *r, void *ud)
{
    FILE *f = ud;
    fprintf(f, "%.3f,%.4f,%.4f,%.4f,%.5f,%.4f,%.5f,%.3f,%.5f,%.5f,%.5f,%.1f,%d,%.1f,%.4f,%.4f\n",
            r->t_s, r->x_m, r->y_m, r->z_m, r->heading_rad, r->speed_mps, r->waist_yaw_rad, r->s_m,
            r->L, r->E, r->A, r->power_w, r->stuck, r->energy_j, r->target_speed_mps, r->offline_m);
    return cli_stop ? 1 : 0;
}

#define DRIVE_LOG_HEADER "t,x,y,z,heading,speed,waist,s,L,E,A,power,stuck,energy_J,target,offline\n"

static void json_num(FILE *f, const char *key, double v, int last)
{
    if (isfinite(v))
        fprintf(f, "  \"%s\": %.10g%s\n", key, v, last ? "" : ",");
    else
        fprintf(f, "  \"%s\": null%s\n", key, last ? "" : ",");
}

/* The summary as JSON, written crash-safe to out. */
static int write_summary(const char *out, const trav_drive_summary *S, const trav_drive_params *dp,
                         int profile, double mass_kg)
{
    cli_out o;
    if (cli_out_open(&o, out) != CLI_OK) return CLI_FAIL;
    FILE *f = o.f;
    fprintf(f, "{\n  \"reached\": %s,\n  \"stop\": \"%s\",\n", S->reached ? "true" : "false",
            trav_drive_stop_name(S->stop));
    fprintf(f, "  \"steer\": \"%s\",\n", trav_drive_steer_name(dp->steer));
    if (profile)
        fprintf(f, "  \"speed\": \"profile\",\n");
    else
        json_num(f, "speed", dp->speed_mps, 0);
    json_num(f, "hold_s", dp->hold_s, 0);
    json_num(f, "mass_kg", mass_kg, 0);
    json_num(f, "ramp_s", dp->ramp_s, 0);
    json_num(f, "t_s", S->t_s, 0);
    json_num(f, "x", S->x_m, 0);
    json_num(f, "y", S->y_m, 0);
    json_num(f, "heading_rad", S->heading_rad, 0);
    json_num(f, "s_m", S->s_m, 0);
    json_num(f, "path_length_m", S->path_length_m, 0);
    json_num(f, "time_s", S->time_s, 0);
    json_num(f, "distance_m", S->distance_m, 0);
    json_num(f, "energy_J", S->energy_j, 0);
    json_num(f, "positive_work_J", S->positive_work_j, 0);
    json_num(f, "min_L", S->min_L, 0);
    json_num(f, "offline_max_m", S->offline_max_m, 0);
    json_num(f, "waist_max_last5s_rad", S->waist_max_rad, 0);
    json_num(f, "steer_rate_last5s_rad_s", S->steer_rate_rad_s, 0);
    json_num(f, "first_stuck_t_s", S->first_stuck_t_s, 0);
    fprintf(f, "  \"rows\": %zu\n}\n", S->rows);
    return cli_out_close(&o, 1);
}

static void print_summary(const trav_drive_summary *S)
{
    fprintf(stderr,
            "trav sim drive: %s (%s at t = %.1f s, s = %.1f of %.1f m): %.1f m in %.1f s, "
            "energy %.1f kJ, min L %.2f, off the line <= %.2f m\n",
            S->reached ? "reached the end of the path" : "did not reach the end of the path",
            trav_drive_stop_name(S->stop), S->t_s, S->s_m, S->path_length_m, S->distance_m,
            S->time_s, S->energy_j / 1e3, S->min_L, S->offline_max_m);
}

/* The command line of `trav sim drive`. */
typedef struct {
    const char *terrain, *vpath, *out, *ppath, *summary;
    trav_drive_params dp;
    int quiet, speed_given;
} drive_opts;

static int parse_steer(const cli_arg *a, void *vo)
{
    for (int k = 0; k < TRAV_STEER_COUNT; k++)
        if (!strcmp(a->value, trav_drive_steer_name(k))) {
            ((drive_opts *)vo)->dp.steer = k;
            return CLI_OK;
        }
    return cli_usage_error("sim drive", "--steer: '%s' is not 'pursuit', 'adaptive' or 'fixed'", a->value);
}

static void drive_help(void);

/* The options, in the order of --help. */
#define CLI_OPTS_OF drive_opts
static const cli_opt DRIVE_OPTS[] = {
    {CLI_STRING("terrain", 't', terrain, "T.tif", NULL)},
    {CLI_STRING("path", 'p', ppath, "P",
                "polyline: CSV 'x,y' or 'x,y,speed' lines, or a GeoJSON\n"
                "LineString (its Feature's properties.speed_mps: one speed\n"
                "per coordinate); a speed is that of the segment starting\n"
                "at the point, m/s in [0.05, 20]")},
    {CLI_DOUBLE("speed", 'v', dp.speed_mps, 0, 20, "V",
                "constant target speed, m/s, 0..20; overrides the path's\n"
                "speeds (default: the path's, else 0.675); 0 = a braked hold"),
     CLI_SEEN(speed_given)},
    {CLI_DOUBLE("accel", 0, dp.accel_mps2, 0.01, 10, "A",
                "changes of a speed profile's (or adaptive's) target at\n"
                "most A m/s^2, slowdowns before the slow segment (0.3)")},
    {CLI_DOUBLE("hold", 0, dp.hold_s, 0, 1e6, "S", "braked (target 0, wheels held) for S s first (0)")},
    {CLI_DOUBLE("ramp", 0, dp.ramp_s, 0, 1e6, "S",
                "then ramp the target linearly from 0 to V over S s\n"
                "(0 = a step)")},
    {CLI_CUSTOM("steer", 0, parse_steer, "MODE",
                "adaptive (default): pure pursuit with the articulated\n"
                "steering kinematics, target lowered before and in turns\n"
                "(docs/driving.md); pursuit: the earlier pure pursuit\n"
                "(bicycle law, fixed look-ahead); fixed: waist held at 0,\n"
                "straight along the initial heading")},
    {CLI_DOUBLE("lookahead", 'l', dp.lookahead_m, 0.6, 99, "M", "pure-pursuit look-ahead, m (6)")},
    {CLI_DOUBLE("lookahead-min", 0, dp.lookahead_min_m, 0.6, 99, "M",
                "adaptive: shortest look-ahead near turns, m (6: none)")},
    {CLI_DOUBLE("lat-accel", 0, dp.lat_accel_mps2, 0.01, 10, "A",
                "adaptive: target <= sqrt(A x R) in turns of radius R\n"
                "(at least the vehicle's turning radius), m/s^2 (0.3)")},
    {CLI_FLAG("keep-going", 0, dp.keep_going, 1,
              "do not stop when the stuck rule fires (d_tau < 0.2 d for\n"
              "5 windows); it is only logged in the stuck column")},
    {CLI_DOUBLE("max-time", 'T', dp.max_time_s, 0, 1e6, "S",
                "stop after S s (0 = hold + ramp + 30 + 3 x the path's time\n"
                "at its target; hold + 30 at --speed 0)")},
    {CLI_DOUBLE("time", 0, dp.max_time_s, 0.05, 1e6, "S", "the same, with S > 0")},
    {CLI_STRING("vehicle", 'V', vpath, "F", "vehicle description (built-in forwarder)")},
    {CLI_STRING("output", 'o', out, "F",
                "CSV log (default stdout): t,x,y,z,heading,speed,waist,s,\n"
                "L,E,A,power,stuck,energy_J,target,offline at 20 Hz")},
    {CLI_STRING("summary", 0, summary, "F",
                "the drive's summary as JSON (reached, stop reason, stop\n"
                "pose, distance, time, energy_J, min L, off-line, ...)")},
    {CLI_FLAG("quiet", 'q', quiet, 1, "no summary line on stderr")},
    {CLI_HELP('h')},
    {CLI_END},
};
#undef CLI_OPTS_OF

static void drive_help(void)
{
    printf("usage: trav sim drive --terrain T.tif --path P.csv|P.geojson [-o LOG.csv]\n");
    cli_opts_help(stdout, DRIVE_OPTS, 22, 1);
    printf("The vehicle is spawned at the first point heading along the first segment,\n"
           "on the terrain's local plane, and relaxed anchored (x, y, yaw held) so it can\n"
           "start on a slope; t = 0 is the release.  Each row's L, E, A are those of the\n"
           "window [t, t + 1 s]; speed is |v| of the joint in 3-D; the nominal distance d\n"
           "of a window is the integral of the target over it (v tau at a constant\n"
           "target).  L and E are nan where d = 0 (the hold, --speed 0: no distance was\n"
           "asked for) and in the last second; A is measured in every complete window.\n"
           "stuck is 1 on the row that completes the stuck rule.  energy_J is the route\n"
           "energy so far: net motor work per 1 s window from the brake release, windows\n"
           "with negative work counting 0; offline the joint's distance from the path.\n"
           "The run ends at the path's end (goal), the time limit (timeout), the terrain's\n"
           "edge (boundary), an overturn, an unstable simulation, past the path's end\n"
           "1 m farther from the goal than at the closest without reaching it (missed),\n"
           "or (without\n"
           "--keep-going) the first stuck row (stuck); every end exits 0.\n");
}

/* The options into *o and the checks that need no file: 0 to go on, -1
 * after --help, else the exit status. */
static int parse_drive_opts(int argc, char **argv, drive_opts *o)
{
    static const cli_cmd cmd = {"sim drive", NULL, DRIVE_OPTS, drive_help, 0};
    memset(o, 0, sizeof *o);
    o->dp = trav_drive_params_default();
    int rc = cli_opts_parse(&cmd, argc, argv, o);
    if (rc) return rc;
    if (optind < argc) return cli_usage_error("sim drive", "unexpected argument '%s'", argv[optind]);
    if (!o->ppath) return cli_usage_error("sim drive", "--path is required");
    if (!o->terrain) return cli_usage_error("sim drive", "--terrain is required");
    if (o->summary) {
        const char *ins[4] = {o->terrain, o->ppath};
        size_t k = 2;
        if (o->vpath) ins[k++] = o->vpath;
        if (o->out && strcmp(o->out, "-")) ins[k++] = o->out;
        if (cli_check_output("--summary", o->summary, ins, k) != CLI_OK) return CLI_FAIL;
    }
    return 0;
}

int sim_drive(int argc, char **argv)
{
    drive_opts opt;
    int rc = parse_drive_opts(argc, argv, &opt);
    if (rc) return rc < 0 ? CLI_OK : rc;
    const char *terrain = opt.terrain, *vpath = opt.vpath, *out = opt.out, *summary = opt.summary;
    trav_drive_params dp = opt.dp;
    const int quiet = opt.quiet;
    double *xy = NULL, *speed = NULL;
    size_t n = 0;
    rc = sim_drive_read_path(opt.ppath, &xy, &speed, &n);
    if (rc) return rc;
    if (speed && opt.speed_given) {
        /* --speed wins: a constant drive of a planned route */
        if (!quiet)
            fprintf(stderr, "trav sim drive: --speed %g overrides the path's speed profile\n",
                    dp.speed_mps);
        free(speed);
        speed = NULL;
    }
    trav_hmap *hm = NULL;
    raster_georef geo;
    trav_vehicle v;
    if ((rc = sim_load_common("sim drive", terrain, vpath, out, &hm, &geo, &v))) {
        free(xy);
        free(speed);
        return rc;
    }
    cli_out o;
    if (cli_out_open(&o, out) != CLI_OK) {
        free(xy);
        free(speed);
        trav_hmap_destroy(hm);
        return CLI_FAIL;
    }
    fputs(DRIVE_LOG_HEADER, o.f);
    cli_signals_install(NULL);
    trav_error err;
    trav_drive_summary S;
    int st = trav_sim_drive_run(hm, &v, &dp, xy, speed, n, drive_row, o.f, &S, &err);
    int profile = speed != NULL;
    free(xy);
    free(speed);
    trav_hmap_destroy(hm);
    if (st) {
        cli_out_close(&o, 0);
        return cli_error("%s", err.msg);
    }
    if (cli_out_close(&o, 1) != CLI_OK) return CLI_FAIL;
    if (summary && write_summary(summary, &S, &dp, profile, trav_vehicle_mass(&v)) != CLI_OK) return CLI_FAIL;
    if (!quiet) print_summary(&S);
    return CLI_OK;
}
