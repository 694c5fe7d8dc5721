/* trav sim validate: the physics validation suite (trav/validate.h,
 * docs/validation.md) as a table, optionally JSON. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <trav.h>
#include <trav/validate.h>
#include <trav/vehicle.h>

#include "cli.h"
#include "cli_opts.h"

#define MAX_ROWS 128

static void usage(FILE *f)
{
    fprintf(f,
            "usage: trav sim validate [--vehicle F.ini] [--json OUT.json] [options]\n"
            "\n"
            "Runs the physics validation suite: flat driving at 0.5 / 1.3 / 2.5 m/s, braked\n"
            "holds on 10-35 deg planes, climbs spawned on 10-35 deg slopes and from flat\n"
            "ground over a 25 deg ramp, downhill 15-25 deg, cross-slopes 15-35 deg, steps of\n"
            "0.3-1.0 m head-on and 1 m at 45 deg, the paper's Gaussian hill and ring ditch\n"
            "(head-on and at 45 deg).  One row per scenario with its criterion and verdict;\n"
            "criteria that depend on friction use atan(mu) of the vehicle (docs/validation.md).\n"
            "Exit status 0 when every judged scenario passes, 1 when one fails.\n"
            "\n"
            "options:\n"
            "  --vehicle F.ini    vehicle description (default: the built-in forwarder)\n"
            "  --friction MU      override the tyre friction coefficient (e.g. 0.5, 0.8)\n"
            "  --only TEXT        run the scenarios whose name or group contains TEXT\n"
            "  --mirror           mirror every terrain and heading left-right (y -> -y)\n"
            "  --convergence      run the suite again with half the time step and twice the\n"
            "                     solver iterations and print the largest changes of L, E, A\n"
            "  --dt S             integration step (default 1/60 s)\n"
            "  --iterations N     solver iterations (default 30)\n"
            "  --threads N        OpenMP threads (default: all cores)\n"
            "  --json OUT.json    also write the rows as JSON (written to a temporary name,\n"
            "                     then renamed)\n"
            "  -q, --quiet        no progress\n"
            "  -h, --help         this text\n");
}

static int progress_cb(double done, double total, void *ud)
{
    (void)ud;
    fprintf(stderr, "\rtrav sim validate: %3.0f / %.0f scenarios", done, total);
    if (done >= total) fprintf(stderr, "\n");
    return 0;
}

static void fmt(char *b, size_t n, const char *f, double x)
{
    if (isnan(x))
        snprintf(b, n, "-");
    else
        snprintf(b, n, f, x);
}

static void print_table(FILE *o, const trav_validate_row *r, size_t n)
{
    fprintf(o, "%-31s %5s %5s %5s %5s %5s %8s %6s %7s %6s %7s %6s %5s  %-6s %s\n", "scenario", "v",
            "L_min", "L_avg", "E_max", "A_max", "stuck_s", "prog", "dist_m", "W/mgs", "creep_m",
            "slip_m", "tilt", "result", "criterion");
    for (size_t i = 0; i < n; i++) {
        char c[13][24];
        fmt(c[0], 24, "%.1f", r[i].speed_mps);
        fmt(c[1], 24, "%.3f", r[i].L_min);
        fmt(c[2], 24, "%.3f", r[i].L_mean);
        fmt(c[3], 24, "%.3f", r[i].E_max);
        fmt(c[4], 24, "%.3f", r[i].A_max);
        fmt(c[5], 24, "%.1f", r[i].stuck_t_s);
        fmt(c[6], 24, "%.3f", r[i].progress);
        fmt(c[7], 24, "%.2f", r[i].distance_m);
        fmt(c[8], 24, "%.3f", r[i].work_ratio);
        fmt(c[9], 24, "%.4f", r[i].creep_m);
        fmt(c[10], 24, "%.2f", r[i].sideslip_m);
        fmt(c[11], 24, "%.1f", r[i].max_tilt_deg);
        fprintf(o, "%-31s %5s %5s %5s %5s %5s %8s %6s %7s %6s %7s %6s %5s  %-6s %s%s\n", r[i].name,
                c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8], c[9], c[10], c[11],
                trav_verdict_name(r[i].verdict), r[i].expect, r[i].overturned ? " [overturned]" : "");
    }
}

static void jnum(FILE *f, const char *k, double x, int last)
{
    if (isfinite(x))
        fprintf(f, "\"%s\": %.6g%s", k, x, last ? "" : ", ");
    else
        fprintf(f, "\"%s\": null%s", k, last ? "" : ", ");
}

static int write_json(const char *path, const trav_vehicle *v, const trav_validate_params *p,
                      const trav_validate_row *r, size_t n, int n_fail)
{
    cli_out o;
    if (cli_out_open(&o, path) != CLI_OK)
        return CLI_FAIL;
    FILE *f = o.f;
    fprintf(f, "{\n  \"vehicle\": \"%s\", \"friction\": %.6g, \"atan_mu_deg\": %.4f,\n", v->name,
            v->tyre_friction, atan(v->tyre_friction) * 180 / CLI_PI);
    fprintf(f, "  \"dt_s\": %.9g, \"solver_iterations\": %d, \"mirror\": %d, \"failed\": %d,\n",
            p->sim.dt_s, p->sim.solver_iterations, p->mirror, n_fail);
    fprintf(f, "  \"rows\": [\n");
    for (size_t i = 0; i < n; i++) {
        fprintf(f, "    {\"name\": \"%s\", \"group\": \"%s\", \"verdict\": \"%s\", \"criterion\": \"%s\", ",
                r[i].name, r[i].group, trav_verdict_name(r[i].verdict), r[i].expect);
        jnum(f, "slope", r[i].slope_deg, 0);
        jnum(f, "speed_mps", r[i].speed_mps, 0);
        fprintf(f, "\"n_windows\": %d, ", r[i].n_windows);
        jnum(f, "L_min", r[i].L_min, 0);
        jnum(f, "L_mean", r[i].L_mean, 0);
        jnum(f, "E_max", r[i].E_max, 0);
        jnum(f, "E_mean", r[i].E_mean, 0);
        jnum(f, "A_max", r[i].A_max, 0);
        fprintf(f, "\"stuck\": %s, ", r[i].stuck ? "true" : "false");
        jnum(f, "stuck_t_s", r[i].stuck_t_s, 0);
        jnum(f, "progress", r[i].progress, 0);
        jnum(f, "distance_m", r[i].distance_m, 0);
        jnum(f, "work_ratio", r[i].work_ratio, 0);
        jnum(f, "creep_m", r[i].creep_m, 0);
        jnum(f, "sideslip_m", r[i].sideslip_m, 0);
        jnum(f, "max_tilt_deg", r[i].max_tilt_deg, 0);
        fprintf(f, "\"overturned\": %s, ", r[i].overturned ? "true" : "false");
        jnum(f, "min_wheel_load_n", r[i].min_wheel_load_n, 0);
        jnum(f, "wall_s", r[i].wall_s, 1);
        fprintf(f, "}%s\n", i + 1 < n ? "," : "");
    }
    fprintf(f, "  ]\n}\n");
    return cli_out_close(&o, 1);
}

static double dmax(double a, double b)
{
    if (isnan(a)) return b;
    if (isnan(b)) return a;
    return a > b ? a : b;
}

static double adiff(double a, double b) { return (isnan(a) || isnan(b)) ? NAN : fabs(a - b); }

/* After the options of CMD: no stray argument, a simulator in this build,
 * and the vehicle (vpath, or the built-in forwarder).  0 or the exit code. */
static int sim_vehicle_for(const char *cmd, int argc, char **argv, const char *vpath, trav_vehicle *v)
{
    if (optind < argc) return cli_usage_error(cmd, "unexpected argument '%s'", argv[optind]);
    if (!trav_has_feature("bullet"))
        return cli_error("%s: this libtrav was built without Bullet (WITH_BULLET=0)", cmd);
    trav_error err;
    if (vpath) {
        if (trav_vehicle_load(vpath, v, &err)) return cli_error("%s", err.msg);
    } else {
        trav_vehicle_default(v);
    }
    return 0;
}

/* The command line of `trav sim validate`. */
typedef struct {
    const char *vpath, *json;
    double mu;
    int conv, quiet;
    trav_validate_params p;
} validate_opts;

static void validate_help(void) { usage(stdout); }

#define CLI_OPTS_OF validate_opts
static const cli_opt VALIDATE_OPTS[] = {
    {CLI_STRING("vehicle", 0, vpath, "F.ini", NULL)},
    {CLI_DOUBLE("friction", 0, mu, 0.05, 2.0, "MU", NULL), .why = "--friction must be in [0.05, 2]"},
    {CLI_STRING("only", 0, p.only, "NAME", NULL)},
    {CLI_FLAG("mirror", 0, p.mirror, 1, NULL)},
    {CLI_FLAG("convergence", 0, conv, 1, NULL)},
    {CLI_DOUBLE("dt", 0, p.sim.dt_s, 1e-4, 0.05, "S", NULL),
     .why = "--dt must be in [1e-4, 0.05] s"},
    {CLI_INT("iterations", 0, p.sim.solver_iterations, 1, 10000, "N", NULL),
     .why = "--iterations must be in [1, 10000]"},
    {CLI_INT("threads", 0, p.n_threads, 1, 1024, "N", NULL), .why = "--threads must be in [1, 1024]"},
    {CLI_STRING("json", 0, json, "F.json", NULL)},
    {CLI_FLAG("quiet", 'q', quiet, 1, NULL)},
    {CLI_HELP('h')},
    {CLI_END},
};
#undef CLI_OPTS_OF

int cmd_sim_validate(int argc, char **argv)
{
    static const cli_cmd cmd = {"sim validate", NULL, VALIDATE_OPTS, validate_help, 0};
    validate_opts o = {NULL, NULL, NAN, 0, 0, trav_validate_params_default()};
    int prc = cli_opts_parse(&cmd, argc, argv, &o);
    if (prc)
        return prc < 0 ? CLI_OK : prc;
    const char *vpath = o.vpath, *json = o.json;
    const double mu = o.mu;
    const int conv = o.conv, quiet = o.quiet;
    trav_validate_params p = o.p;
    trav_vehicle v;
    trav_error err;
    int rc0 = sim_vehicle_for("sim validate", argc, argv, vpath, &v);
    if (rc0) return rc0;
    if (!isnan(mu)) v.tyre_friction = mu;
    static trav_validate_row rows[MAX_ROWS], rows2[MAX_ROWS];
    size_t n = 0;
    double t0 = cli_now();
    if (trav_sim_validate(&v, &p, rows, MAX_ROWS, &n, quiet ? NULL : progress_cb, NULL, &err))
        return cli_error("%s", err.msg);
    double wall = cli_now() - t0;
    int n_fail = 0, n_pass = 0;
    for (size_t i = 0; i < n; i++) {
        if (rows[i].verdict == TRAV_VERDICT_FAIL) n_fail++;
        if (rows[i].verdict == TRAV_VERDICT_PASS) n_pass++;
    }
    printf("physics validation: %s, mu = %.2f (atan(mu) = %.1f deg), dt = %.5f s, %d iterations%s\n",
           v.name, v.tyre_friction, atan(v.tyre_friction) * 180 / CLI_PI,
           p.sim.dt_s, p.sim.solver_iterations, p.mirror ? ", mirrored" : "");
    print_table(stdout, rows, n);
    printf("%d passed, %d failed, %d reported; %.1f s wall\n", n_pass, n_fail,
           (int)n - n_pass - n_fail, wall);
    if (conv) {
        trav_validate_params p2 = p;
        p2.sim.dt_s = p.sim.dt_s / 2;
        p2.sim.solver_iterations = p.sim.solver_iterations * 2;
        size_t n2 = 0;
        if (trav_sim_validate(&v, &p2, rows2, MAX_ROWS, &n2, quiet ? NULL : progress_cb, NULL, &err))
            return cli_error("%s", err.msg);
        printf("\nconvergence: dt %.5f -> %.5f s, iterations %d -> %d (criterion: |dL|, |dE| < "
               "0.02, |dA| < 0.05 on L_mean, E_mean, A_max)\n",
               p.sim.dt_s, p2.sim.dt_s, p.sim.solver_iterations, p2.sim.solver_iterations);
        printf("%-31s %7s %7s %7s %8s %8s  %s\n", "scenario", "dL_avg", "dE_avg", "dA_max",
               "dcreep_m", "verdict2", "result");
        double mL = NAN, mE = NAN, mA = NAN;
        int conv_fail = 0;
        for (size_t i = 0; i < n && i < n2; i++) {
            double dL = adiff(rows[i].L_mean, rows2[i].L_mean);
            double dE = adiff(rows[i].E_mean, rows2[i].E_mean);
            double dA = adiff(rows[i].A_max, rows2[i].A_max);
            double dc = adiff(rows[i].creep_m, rows2[i].creep_m);
            /* scenarios that end stuck are chaotic in when they stop; they
             * are judged by their verdict staying the same */
            int judged = !rows[i].stuck && !rows2[i].stuck;
            int ok = rows[i].verdict == rows2[i].verdict &&
                     (!judged || (!(dL >= 0.02) && !(dE >= 0.02) && !(dA >= 0.05)));
            if (!ok) conv_fail++;
            if (judged) {
                mL = dmax(mL, dL);
                mE = dmax(mE, dE);
                mA = dmax(mA, dA);
            }
            char b[4][24];
            fmt(b[0], 24, "%.4f", dL);
            fmt(b[1], 24, "%.4f", dE);
            fmt(b[2], 24, "%.4f", dA);
            fmt(b[3], 24, "%.4f", dc);
            printf("%-31s %7s %7s %7s %8s %8s  %s\n", rows[i].name, b[0], b[1], b[2], b[3],
                   trav_verdict_name(rows2[i].verdict), ok ? "pass" : "FAIL");
        }
        printf("largest changes (runs not ending stuck): dL %.4f, dE %.4f, dA %.4f; %d failed\n",
               isnan(mL) ? 0 : mL, isnan(mE) ? 0 : mE, isnan(mA) ? 0 : mA, conv_fail);
        n_fail += conv_fail;
    }
    if (json) {
        int rc = write_json(json, &v, &p, rows, n, n_fail);
        if (rc) return rc;
    }
    return n_fail ? CLI_FAIL : CLI_OK;
}

/* trav sim fingerprint: the physics fingerprint (trav/validate.h); the id is
 * the last word of the output, as scripts read it. */
typedef struct {
    const char *vpath;
    int verbose, drive;
} fingerprint_opts;

static void fingerprint_help(void);

#define CLI_OPTS_OF fingerprint_opts
static const cli_opt FINGERPRINT_OPTS[] = {
    {CLI_STRING("vehicle", 0, vpath, "F.ini", NULL)},
    {CLI_FLAG("drive", 0, drive, 1,
              "the steered drive's id instead: the same scenarios and two\n"
              "steady turns (the waist held), for results of trav sim\n"
              "drive (collection and truth never steer)")},
    {CLI_FLAG("verbose", 'v', verbose, 1, "also print the rounded outcomes that were hashed")},
    {CLI_HELP('h')},
    {CLI_END},
};
#undef CLI_OPTS_OF

static void fingerprint_help(void)
{
    printf("usage: trav sim fingerprint [--vehicle F.ini] [--drive] [-v]\n"
           "Prints the physics fingerprint of this simulator with the vehicle (default:\n"
           "the built-in forwarder) and the default step and solver: 16 hex digits, the\n"
           "last word of the line.  Datasets record it (sim.fingerprint), trained weights\n"
           "copy it, `trav sweep --info` shows the weights' one, and make test fails when\n"
           "the shipped weights carry another one (docs/validation.md, Fingerprint).\n");
    cli_opts_help(stdout, FINGERPRINT_OPTS, 18, 0);
}

int cmd_sim_fingerprint(int argc, char **argv)
{
    static const cli_cmd cmd = {"sim fingerprint", NULL, FINGERPRINT_OPTS, fingerprint_help, 0};
    fingerprint_opts o = {NULL, 0, 0};
    int prc = cli_opts_parse(&cmd, argc, argv, &o);
    if (prc)
        return prc < 0 ? CLI_OK : prc;
    const char *vpath = o.vpath;
    const int verbose = o.verbose, drive = o.drive;
    trav_vehicle v;
    trav_error err;
    int rc0 = sim_vehicle_for("sim fingerprint", argc, argv, vpath, &v);
    if (rc0) return rc0;
    trav_sim_params sp = trav_sim_params_default();
    char fp[TRAV_SIM_FINGERPRINT_LEN + 1];
    static char text[8192];
    trav_status st = drive ? trav_sim_drive_fingerprint(&v, &sp, fp, text, sizeof text, &err)
                           : trav_sim_fingerprint(&v, &sp, fp, text, sizeof text, &err);
    if (st) return cli_error("%s", err.msg);
    if (verbose) fputs(text, stdout);
    printf("%s fingerprint (%s): %s\n", drive ? "steered-drive" : "simulator", v.name, fp);
    return CLI_OK;
}
