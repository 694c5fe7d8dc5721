/* trav sweep: traversability maps -- the network over a terrain. */
#include "cli.h"
#include "raster.h"

#include <trav/cnn.h>
#include <trav/sweep.h>

#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define CMD "sweep"
#define DEFAULT_WEIGHTS "weights/trav-default.trvw"

static const char usage_text[] =
    "usage: trav sweep --terrain DEM.tif [--weights W.trvw] [--speed 1.3[,V2...]]\n"
    "                  [--headings 8 | --heading-deg A[,B...]] [--spacing 1.0]\n"
    "                  [--region XMIN,XMAX,YMIN,YMAX] [--threads N] [--raw] [--quiet]\n"
    "                  -o MAPS.tif\n"
    "       trav sweep --info --weights W.trvw\n"
    "\n"
    "Runs the traversability network at every point of a grid, for every heading\n"
    "and speed, and writes the L, E, A maps as one multi-band float32 GeoTIFF on\n"
    "the terrain's georeference (pixel = sample point).\n"
    "\n"
    "  --terrain DEM.tif   heightmap (any GDAL raster, north-up, no nodata)\n"
    "  --band N            band of the DEM (1)\n"
    "  --weights W.trvw    network weights (default $TRAV_WEIGHTS, else\n"
    "                      " DEFAULT_WEIGHTS ")\n"
    "  --speed V[,V...]    target speeds in m/s (1.3); outside the trained range\n"
    "                      the network extrapolates and a warning is printed\n"
    "  --headings N        N headings k * 360/N deg (8: 0, 45, ..., 315)\n"
    "  --heading-deg LIST  explicit headings in degrees\n"
    "                      (headings: 0 = east, counter-clockwise, 90 = north)\n"
    "  --spacing S         point spacing in metres (1.0): the pixel centres of an\n"
    "                      S-metre raster over the terrain, the grid `trav sim truth`\n"
    "                      uses, so maps and ground truth align\n"
    "  --region X0,X1,Y0,Y1  only this part of the terrain (map coordinates, m)\n"
    "  --threads N         OpenMP threads (0 = all)\n"
    "  --raw               do not clamp outputs to [0, 1]\n"
    "  --quiet             no progress or summary on stderr\n"
    "  -o MAPS.tif         output\n"
    "  --info              print what the weights file records and exit\n"
    "\n"
    "Bands, in order: for each speed, for each heading: L, E, A; descriptions such\n"
    "as \"L h=45deg v=1.30\".  Cells whose 10 x 5 m patch leaves the terrain are\n"
    "nodata (NaN).\n"
    "\n"
    "Exit status: 0 ok, 1 failure (bad input file, ...), 2 bad command line.\n";

static int parse_list(const char *flag, const char *s, double lo, double hi, double *out,
                      int max, int *n)
{
    char buf[2048];
    if (strlen(s) >= sizeof buf)
        return cli_usage_error(CMD, "%s: list too long", flag), -1;
    strcpy(buf, s);
    *n = 0;
    for (char *save = NULL, *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        if (*n >= max)
            return cli_usage_error(CMD, "%s: at most %d values", flag, max), -1;
        if (cli_parse_double(flag, t, lo, hi, &out[*n]) != 0)
            return -1;
        (*n)++;
    }
    if (*n == 0)
        return cli_usage_error(CMD, "%s: empty list", flag), -1;
    return 0;
}

typedef struct {
    int tty;
    int last;
} progress_state;

static int progress_cb(double done, double total, void *ud)
{
    progress_state *ps = ud;
    int pct = total > 0 ? (int)(100.0 * done / total) : 100;
    if (ps->tty && pct != ps->last) {
        fprintf(stderr, "\rtrav sweep: %3d%%", pct);
        if (pct == 100)
            fputc('\n', stderr);
        fflush(stderr);
        ps->last = pct;
    }
    return 0;
}

static int print_info(const char *path, const trav_cnn *cnn)
{
    trav_cnn_info in;
    trav_cnn_get_info(cnn, &in);
    printf("file            %s\n", path);
    printf("format version  %d\n", in.format_version);
    printf("architecture    %s (%zu parameters)\n", in.arch, in.n_params);
    printf("speed           normalised (v - %.4f) / %.4f, trained %.2f .. %.2f m/s\n",
           in.speed_mean_mps, in.speed_std_mps, in.speed_min_mps, in.speed_max_mps);
    printf("validation MAE  loss %.4f  L %.4f  E %.4f  A %.4f\n", in.val_loss, in.val_mae[0],
           in.val_mae[1], in.val_mae[2]);
    printf("dataset         %s\n", in.dataset);
    printf("git commit      %s\n", in.git_commit);
    printf("date            %s\n", in.date);
    printf("kernel          %s\n", trav_cnn_kernel_name());
    size_t n = trav_cnn_meta_count(cnn);
    for (size_t i = 0; i < n; i++) {
        const char *k = trav_cnn_meta_key(cnn, i), *s;
        double d;
        if (trav_cnn_meta_str(cnn, k, &s) == TRAV_OK)
            printf("  %s = %s\n", k, s);
        else if (trav_cnn_meta_f64(cnn, k, &d) == TRAV_OK)
            printf("  %s = %.10g\n", k, d);
        else
            printf("  %s = (array)\n", k);
    }
    return CLI_OK;
}

int cmd_sweep(int argc, char **argv)
{
    enum { O_TERRAIN = 256, O_BAND, O_WEIGHTS, O_SPEED, O_HEADINGS, O_HEADING_DEG, O_SPACING,
           O_REGION, O_THREADS, O_RAW, O_QUIET, O_INFO, O_HELP };
    static const struct option lopts[] = {
        {"terrain", required_argument, NULL, O_TERRAIN},
        {"band", required_argument, NULL, O_BAND},
        {"weights", required_argument, NULL, O_WEIGHTS},
        {"speed", required_argument, NULL, O_SPEED},
        {"headings", required_argument, NULL, O_HEADINGS},
        {"heading-deg", required_argument, NULL, O_HEADING_DEG},
        {"spacing", required_argument, NULL, O_SPACING},
        {"region", required_argument, NULL, O_REGION},
        {"threads", required_argument, NULL, O_THREADS},
        {"raw", no_argument, NULL, O_RAW},
        {"quiet", no_argument, NULL, O_QUIET},
        {"info", no_argument, NULL, O_INFO},
        {"help", no_argument, NULL, O_HELP},
        {"output", required_argument, NULL, 'o'},
        {NULL, 0, NULL, 0},
    };
    const char *terrain = NULL, *weights = NULL, *outp = NULL;
    long band = 1, nhead = 8, threads = 0;
    double speeds[TRAV_SWEEP_MAX_SPEEDS] = {1.3}, headings_deg[TRAV_SWEEP_MAX_HEADINGS];
    int nspeeds = 1, nhdeg = 0, raw = 0, quiet = 0, info = 0, have_region = 0;
    double spacing = 1.0, region[4];
    optind = 0;
    opterr = 0;
    int c;
    while ((c = getopt_long(argc, argv, ":o:h", lopts, NULL)) != -1) {
        int n;
        switch (c) {
        case O_TERRAIN: terrain = optarg; break;
        case O_BAND:
            if (cli_parse_int("--band", optarg, 1, 65535, &band)) return CLI_USAGE;
            break;
        case O_WEIGHTS: weights = optarg; break;
        case O_SPEED:
            if (parse_list("--speed", optarg, 1e-3, 100.0, speeds, TRAV_SWEEP_MAX_SPEEDS,
                           &nspeeds))
                return CLI_USAGE;
            break;
        case O_HEADINGS:
            if (cli_parse_int("--headings", optarg, 1, TRAV_SWEEP_MAX_HEADINGS, &nhead))
                return CLI_USAGE;
            nhdeg = 0;
            break;
        case O_HEADING_DEG:
            if (parse_list("--heading-deg", optarg, -3600.0, 3600.0, headings_deg,
                           TRAV_SWEEP_MAX_HEADINGS, &nhdeg))
                return CLI_USAGE;
            break;
        case O_SPACING:
            if (cli_parse_double("--spacing", optarg, 1e-3, 1e5, &spacing)) return CLI_USAGE;
            break;
        case O_REGION:
            if (parse_list("--region", optarg, -1e12, 1e12, region, 4, &n)) return CLI_USAGE;
            if (n != 4)
                return cli_usage_error(CMD, "--region needs XMIN,XMAX,YMIN,YMAX");
            have_region = 1;
            break;
        case O_THREADS:
            if (cli_parse_int("--threads", optarg, 0, 1024, &threads)) return CLI_USAGE;
            break;
        case O_RAW: raw = 1; break;
        case O_QUIET: quiet = 1; break;
        case O_INFO: info = 1; break;
        case 'o': outp = optarg; break;
        case 'h':
        case O_HELP: fputs(usage_text, stdout); return CLI_OK;
        case ':': return cli_usage_error(CMD, "option '%s' needs a value", argv[optind - 1]);
        default: return cli_usage_error(CMD, "unknown option '%s'", argv[optind - 1]);
        }
    }
    if (optind < argc)
        return cli_usage_error(CMD, "unexpected argument '%s'", argv[optind]);
    if (!weights)
        weights = getenv("TRAV_WEIGHTS") && *getenv("TRAV_WEIGHTS") ? getenv("TRAV_WEIGHTS")
                                                                    : DEFAULT_WEIGHTS;
    trav_error err;
    trav_cnn *cnn = NULL;
    if (info) {
        if (trav_cnn_load(weights, &cnn, &err) != TRAV_OK)
            return cli_error("%s", err.msg);
        int rc = print_info(weights, cnn);
        trav_cnn_destroy(cnn);
        return rc;
    }
    if (!terrain)
        return cli_usage_error(CMD, "--terrain DEM.tif is required");
    if (!outp)
        return cli_usage_error(CMD, "-o MAPS.tif is required");

    if (trav_cnn_load(weights, &cnn, &err) != TRAV_OK)
        return cli_error("%s", err.msg);
    trav_hmap *hm = NULL;
    raster_georef geo;
    float *maps = NULL;
    char **desc = NULL;
    int rc = CLI_FAIL;
    size_t nbands = 0;
    if (raster_read(terrain, (int)band, &hm, &geo, &err) != TRAV_OK) {
        cli_error("%s", err.msg);
        goto done;
    }
    trav_grid pts;
    trav_status st = have_region ? trav_sweep_region(hm, region[0], region[1], region[2],
                                                     region[3], spacing, &pts, &err)
                                 : trav_hmap_sample_grid(hm, spacing, &pts, &err);
    if (st != TRAV_OK) {
        cli_error("%s: %s", terrain, err.msg);
        goto done;
    }
    double head_rad[TRAV_SWEEP_MAX_HEADINGS];
    trav_sweep_params sp = trav_sweep_params_default();
    sp.n_headings = nhdeg ? nhdeg : (int)nhead;
    if (nhdeg) {
        for (int k = 0; k < nhdeg; k++)
            head_rad[k] = headings_deg[k] * (3.14159265358979323846 / 180.0);
        sp.headings_rad = head_rad;
    }
    sp.speeds_mps = speeds;
    sp.n_speeds = (size_t)nspeeds;
    sp.clamp = !raw;
    sp.n_threads = (int)threads;
    progress_state ps = {isatty(2) && !quiet, -1};
    sp.progress = progress_cb;
    sp.progress_ud = &ps;
    size_t n = trav_sweep_out_size(&pts, &sp);
    if (n == 0 || n > ((size_t)16 << 30) / sizeof(float)) {
        cli_error("%s: %lld x %lld points x %d headings x %d speeds is too large for one raster "
                  "(use --spacing or --region)",
                  terrain, (long long)pts.nx, (long long)pts.ny, sp.n_headings, nspeeds);
        goto done;
    }
    maps = malloc(n * sizeof(float));
    nbands = (size_t)nspeeds * sp.n_headings * 3;
    desc = calloc(nbands, sizeof *desc);
    if (!maps || !desc) {
        cli_error("out of memory for %zu map values", n);
        goto done;
    }
    trav_cnn_info in;
    trav_cnn_get_info(cnn, &in);
    for (int s = 0; s < nspeeds; s++)
        if (speeds[s] < in.speed_min_mps || speeds[s] > in.speed_max_mps)
            cli_warn("speed %.2f m/s is outside the range the network was trained on "
                     "(%.2f .. %.2f m/s): its predictions there are extrapolations",
                     speeds[s], in.speed_min_mps, in.speed_max_mps);
    trav_sweep_stats stats;
    if (trav_sweep_run(cnn, hm, &pts, &sp, maps, n, &stats, &err) != TRAV_OK) {
        cli_error("%s", err.msg);
        goto done;
    }
    static const char meas[3] = {'L', 'E', 'A'};
    for (size_t b = 0; b < nbands; b++) {
        size_t s = b / (3 * (size_t)sp.n_headings), h = (b / 3) % (size_t)sp.n_headings;
        double deg = trav_sweep_heading(&sp, (int)h) * (180.0 / 3.14159265358979323846);
        desc[b] = malloc(64);
        if (!desc[b]) {
            cli_error("out of memory");
            goto done;
        }
        snprintf(desc[b], 64, "%c h=%gdeg v=%.2f", meas[b % 3], round(deg * 1e6) / 1e6,
                 speeds[s]);
    }
    raster_georef og = geo;
    og.grid = pts;
    if (raster_write(outp, &og, (int)nbands, maps, (const char *const *)desc, 1, NAN, &err) !=
        TRAV_OK) {
        cli_error("%s", err.msg);
        goto done;
    }
    if (!quiet)
        fprintf(stderr,
                "trav sweep: %lld x %lld points x %d headings x %d speeds in %.2f s "
                "(%zu poses evaluated, %zu nodata: patch leaves the terrain) -> %s\n",
                (long long)pts.nx, (long long)pts.ny, sp.n_headings, nspeeds, stats.seconds,
                stats.n_poses - stats.n_invalid, stats.n_invalid, outp);
    rc = CLI_OK;
done:
    for (size_t b = 0; desc && b < nbands; b++)
        free(desc[b]);
    free(desc);
    free(maps);
    trav_hmap_destroy(hm);
    trav_cnn_destroy(cnn);
    return rc;
}
