/* trav compare: predicted maps against ground truth (the paper's error maps).
 *
 * Band descriptions "M h=<deg>deg v=<speed>" (what `trav sweep` and
 * `trav sim truth` write) pair the bands of the two rasters; the errors are
 * over the cells that are finite in both. */
#include "cli.h"
#include "cli_opts.h"
#include "maps.h"
#include "raster.h"

#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void usage(FILE *f)
{
    fprintf(f,
            "usage: trav compare TRUTH.tif PRED.tif [--diff DIFF.tif] [--json]\n"
            "\n"
            "Compares every band of TRUTH (e.g. `trav sim truth`) with the band of PRED\n"
            "(e.g. `trav sweep`) that has the same measure, heading and speed in its\n"
            "description ('L h=0deg v=1.30'), over the cells that are finite in both.\n"
            "Both rasters must lie on the same grid (same --spacing on the same terrain).\n"
            "Prints per band: cells, mean absolute error (x 100 = the paper's error in %%),\n"
            "RMSE, bias (pred - truth) and the correlation.\n"
            "\n"
            "  --diff DIFF.tif   also write pred - truth for each compared band\n"
            "  --json            print the table as JSON\n");
}

typedef struct {
    raster_georef geo;
    int nb;
    float *v;
    char **names;
} rast;

static void rast_free(rast *r)
{
    raster_free_all(r->nb, r->v, r->names);
}

/* "L h=45deg v=1.30" -> measure, heading, speed; 0 when not a maps band or
 * a standard-deviation band (tools/maps.h). */
static int parse_desc(const char *d, char *m, double *h, double *v)
{
    maps_band b;
    if (!maps_band_parse(d, &b) || b.is_std) return 0;
    *m = b.measure;
    *h = b.heading_deg;
    *v = b.speed_mps;
    return 1;
}

static int same_grid(const trav_grid *a, const trav_grid *b)
{
    double tol = 1e-6 * a->cell_m;
    return a->nx == b->nx && a->ny == b->ny && fabs(a->cell_m - b->cell_m) <= tol &&
           fabs(a->x0_m - b->x0_m) <= tol && fabs(a->y0_m - b->y0_m) <= tol;
}

/* The command line of `trav compare`. */
typedef struct {
    const char *diff;
    int json;
} compare_opts;

static void print_help(void) { usage(stdout); }

#define CLI_OPTS_OF compare_opts
static const cli_opt COMPARE_OPTS[] = {
    {CLI_STRING("diff", 'd', diff, "DIFF.tif", NULL)},
    {CLI_FLAG("json", 'j', json, 1, NULL)},
    {CLI_HELP('h')},
    {CLI_END},
};
#undef CLI_OPTS_OF

int cmd_compare(int argc, char **argv)
{
    static const cli_cmd cmd = {"compare", NULL, COMPARE_OPTS, print_help, 0};
    compare_opts o = {NULL, 0};
    int rc0 = cli_opts_parse(&cmd, argc, argv, &o);
    if (rc0)
        return rc0 < 0 ? CLI_OK : rc0;
    const char *diff = o.diff;
    const int json = o.json;
    if (argc - optind != 2)
        return cli_usage_error("compare", "expected TRUTH.tif PRED.tif");
    const char *tp = argv[optind], *pp = argv[optind + 1];
    rast t = {0}, p = {0};
    trav_error err;
    int rc = CLI_FAIL;
    float *dv = NULL;
    if (raster_read_all(tp, &t.geo, &t.nb, &t.v, &t.names, &err) != TRAV_OK) {
        cli_error("%s", err.msg);
        goto done;
    }
    if (raster_read_all(pp, &p.geo, &p.nb, &p.v, &p.names, &err) != TRAV_OK) {
        cli_error("%s", err.msg);
        goto done;
    }
    if (!same_grid(&t.geo.grid, &p.geo.grid)) {
        char ct[256];
        raster_crs_describe(t.geo.crs_wkt, ct, sizeof ct);
        cli_error("%s (%lld x %lld points, %g m, first point at %.3f, %.3f) and %s (%lld x %lld "
                  "points, %g m, first point at %.3f, %.3f) are not on the same grid (CRS: %s): "
                  "make both with the same --spacing (and --region / --no-tap) on the same terrain",
                  tp, (long long)t.geo.grid.nx, (long long)t.geo.grid.ny, t.geo.grid.cell_m,
                  t.geo.grid.x0_m, t.geo.grid.y0_m, pp, (long long)p.geo.grid.nx,
                  (long long)p.geo.grid.ny, p.geo.grid.cell_m, p.geo.grid.x0_m, p.geo.grid.y0_m,
                  ct);
        goto done;
    }
    if (!raster_crs_same(t.geo.crs_wkt, p.geo.crs_wkt)) {
        char ct[256], cp[256];
        raster_crs_describe(t.geo.crs_wkt, ct, sizeof ct);
        raster_crs_describe(p.geo.crs_wkt, cp, sizeof cp);
        if (t.geo.crs_wkt[0] && p.geo.crs_wkt[0]) {
            cli_error("%s (CRS %s) and %s (CRS %s) are in different coordinate systems: make both "
                      "from the same terrain", tp, ct, pp, cp);
            goto done;
        }
        cli_warn("%s has CRS %s, %s has %s: compared on the grid alone", tp, ct, pp, cp);
    }
    size_t n = (size_t)t.geo.grid.nx * (size_t)t.geo.grid.ny;
    int pairs[1024][2], np = 0;
    for (int a = 0; a < t.nb && np < 1024; a++) {
        char m1, m2;
        double h1, v1, h2, v2;
        if (!parse_desc(t.names[a], &m1, &h1, &v1)) continue;
        for (int b = 0; b < p.nb; b++) {
            if (!parse_desc(p.names[b], &m2, &h2, &v2)) continue;
            double dh = fmod(fabs(h1 - h2), 360.0);
            if (m1 == m2 && fmin(dh, 360.0 - dh) < 1e-3 && fabs(v1 - v2) < 5e-3) {
                pairs[np][0] = a;
                pairs[np][1] = b;
                np++;
                break;
            }
        }
    }
    if (np == 0) {
        cli_error("no band of %s matches a band of %s (descriptions 'L|E|A h=<deg>deg v=<speed>' "
                  "with the same measure, heading and speed)", tp, pp);
        goto done;
    }
    if (diff && !(dv = malloc((size_t)np * n * sizeof(float)))) {
        cli_error("out of memory");
        goto done;
    }
    if (json) printf("{\"truth\": \"%s\", \"pred\": \"%s\", \"bands\": [\n", tp, pp);
    else printf("%-20s %8s %8s %8s %8s %7s\n", "band", "cells", "MAE", "RMSE", "bias", "r");
    double sum_mae = 0;
    for (int k = 0; k < np; k++) {
        const float *a = t.v + (size_t)pairs[k][0] * n, *b = p.v + (size_t)pairs[k][1] * n;
        double s = 0, s2 = 0, sb = 0, sa = 0, sp = 0, saa = 0, spp = 0, sap = 0;
        size_t cnt = 0;
        for (size_t q = 0; q < n; q++) {
            double x = a[q], y = b[q];
            if (dv) dv[(size_t)k * n + q] = (isfinite(x) && isfinite(y)) ? (float)(y - x) : NAN;
            if (!isfinite(x) || !isfinite(y)) continue;
            double d = y - x;
            s += fabs(d); s2 += d * d; sb += d;
            sa += x; sp += y; saa += x * x; spp += y * y; sap += x * y;
            cnt++;
        }
        double mae = cnt ? s / cnt : NAN, rmse = cnt ? sqrt(s2 / cnt) : NAN, bias = cnt ? sb / cnt : NAN;
        double cov = cnt ? sap / cnt - (sa / cnt) * (sp / cnt) : NAN;
        double va = cnt ? saa / cnt - (sa / cnt) * (sa / cnt) : NAN, vp = cnt ? spp / cnt - (sp / cnt) * (sp / cnt) : NAN;
        double r = (va > 0 && vp > 0) ? cov / sqrt(va * vp) : NAN;
        sum_mae += mae;
        if (json) {
            /* JSON has no NaN: undefined statistics are null */
            char js[4][32];
            const double vals[4] = {mae, rmse, bias, r};
            for (int q = 0; q < 4; q++) {
                if (isfinite(vals[q])) snprintf(js[q], sizeof js[q], "%.6g", vals[q]);
                else snprintf(js[q], sizeof js[q], "null");
            }
            printf("  {\"band\": \"%s\", \"cells\": %zu, \"mae\": %s, \"rmse\": %s, \"bias\": %s, "
                   "\"r\": %s}%s\n", t.names[pairs[k][0]], cnt, js[0], js[1], js[2], js[3],
                   k + 1 < np ? "," : "");
        }
        else
            printf("%-20s %8zu %8.4f %8.4f %+8.4f %7.3f\n", t.names[pairs[k][0]], cnt, mae, rmse, bias, r);
    }
    if (json) {
        if (isfinite(sum_mae)) printf("], \"mean_mae\": %.6g}\n", sum_mae / np);
        else printf("], \"mean_mae\": null}\n");
    }
    else printf("mean absolute error over %d band%s: %.4f (%.1f%%)\n", np, np == 1 ? "" : "s",
                sum_mae / np, 100 * sum_mae / np);
    if (diff) {
        char (*dn)[80] = malloc((size_t)np * sizeof *dn);
        const char **dnp = malloc((size_t)np * sizeof *dnp);
        if (!dn || !dnp) { free(dn); free(dnp); cli_error("out of memory"); goto done; }
        for (int k = 0; k < np; k++) {
            snprintf(dn[k], sizeof dn[k], "d%s", t.names[pairs[k][0]]);
            dnp[k] = dn[k];
        }
        int st = raster_write(diff, &t.geo, np, dv, dnp, 1, NAN, &err);
        free(dn);
        free(dnp);
        if (st != TRAV_OK) { cli_error("%s", err.msg); goto done; }
    }
    rc = CLI_OK;
done:
    free(dv);
    rast_free(&t);
    rast_free(&p);
    return rc;
}
