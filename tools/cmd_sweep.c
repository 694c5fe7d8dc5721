/* trav sweep: traversability maps -- the network over a terrain.  This file:
 * the command line (help, options, checks) and main; the work is in
 * tools/sweep_*.c (tools/sweep_cli.h). */
#include "cli.h"
#include "cli_opts.h"
#include "sweep_cli.h"
#include "sweep_tiles.h"
#include "fingerprint_state.h"

#include <getopt.h> /* optind */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CMD "sweep"

static const char usage_head[] =
    "usage: trav sweep --terrain DEM.tif [--weights W.trvw] [--speed 1.3[,V2...]]\n"
    "                  [--headings 8 | --heading-deg A[,B...]] [--spacing 1.0]\n"
    "                  [--region XMIN,XMAX,YMIN,YMAX | --region-edges ...] [--no-tap]\n"
    "                  [--band N] [--nodata refuse|mask] [--threads N] [--raw]\n"
    "                  [--exact | --snap]\n"
    "                  [--tile-size N] [--max-memory-mb 2048] [--part I/N [--resume]]\n"
    "                  [--cog] [--co NAME=VALUE ...] [-q | --quiet] [--verbose]\n"
    "                  -o MAPS.tif\n"
    "       trav sweep merge [--cog] [--co NAME=VALUE ...] [--quiet] -o MAPS.tif\n"
    "                  PART_0.tif PART_1.tif ...\n"
    "       trav sweep --info [--weights W.trvw]\n"
    "       trav sweep --info MAPS.tif\n"
    "\n"
    "Runs the traversability network at every point of a grid, for every heading\n"
    "and speed, and writes the L, E, A maps as one multi-band float32 GeoTIFF on\n"
    "the terrain's georeference (pixel = sample point).\n"
    "\n";

/* After the option lines. */
static const char usage_tail[] =
    "\n"
    "The maps carry their provenance as GDAL metadata (gdalinfo shows it):\n"
    "TRAV_VERSION, TRAV_COMMAND, TRAV_SPEEDS (TRAV_SPEED_UNIT m/s),\n"
    "TRAV_HEADINGS_DEG, TRAV_SPACING_M, TRAV_TERRAIN, TRAV_WEIGHTS,\n"
    "TRAV_WEIGHTS_SHA256 and the network's training record (TRAV_WEIGHTS_TRAIN_*).\n"
    "\n"
    "Bands, in order: for each speed, for each heading: L, E, A; descriptions such\n"
    "as \"L h=45deg v=1.30\".  Cells whose 10 x 5 m patch leaves the terrain (or,\n"
    "with --nodata mask, touches a hole) are nodata (NaN).  Outputs are written\n"
    "to a temporary name and renamed when complete; Ctrl-C (SIGINT/SIGTERM) stops\n"
    "cleanly and leaves no output.\n"
    "\n"
    "Refused DEMs (exit 1): a geographic CRS (degrees), 8-bit or RGB images,\n"
    "several bands without --band, heights outside [-500, 9000] m or steps of\n"
    "more than 100 m between neighbours (unmarked nodata such as -9999).\n"
    "Warnings: integer heights, no CRS, a cell coarser than 1 m.\n"
    "\n"
    "Exit status: 0 ok, 1 failure (bad input file, interrupted, ...), 2 bad command line.\n";


int sweep_add_co(const char *cmd, const char **co, int *nco, const char *arg)
{
    if (*nco >= MAX_CO)
        return cli_usage_error(cmd, "at most %d --co options", MAX_CO);
    const char *eq = strchr(arg, '=');
    if (!eq || eq == arg)
        return cli_usage_error(cmd, "--co '%s': give a creation option as NAME=VALUE (e.g. "
                               "--co COMPRESS=ZSTD)", arg);
    co[(*nco)++] = arg;
    co[*nco] = NULL;
    return 0;
}

/* Repeated speeds or headings would make bands with the same description. */
static int check_unique(const char *flag, const double *v, int n, int angles)
{
    for (int a = 0; a < n; a++)
        for (int b = a + 1; b < n; b++) {
            int same;
            if (angles) {
                double d = fmod(fabs(v[a] - v[b]), 360.0);
                same = fmin(d, 360.0 - d) < 1e-6;
            } else {
                same = llround(v[a] * 100.0) == llround(v[b] * 100.0); /* "v=%.2f" */
            }
            if (same)
                return cli_usage_error(CMD, "%s: %g and %g are the same %s (values %d and %d): "
                                       "the maps would have two bands of the same name",
                                       flag, v[a], v[b],
                                       angles ? "heading" : "speed to 0.01 m/s", a + 1, b + 1);
        }
    return 0;
}

static int print_info(const char *path, const trav_cnn *cnn)
{
    trav_cnn_info in;
    trav_cnn_get_info(cnn, &in);
    printf("file            %s\n", path);
    printf("format version  %d\n", in.format_version);
    printf("architecture    %s (%zu parameters; fc %d, heads %d wide)\n", in.arch, in.n_params,
           in.fc_width, in.head_fc_width);
    printf("speed           normalised (v - %.4f) / %.4f, trained %.2f .. %.2f m/s\n",
           in.speed_mean_mps, in.speed_std_mps, in.speed_min_mps, in.speed_max_mps);
    printf("validation MAE  loss %.4f  L %.4f  E %.4f  A %.4f\n", in.val_loss, in.val_mae[0],
           in.val_mae[1], in.val_mae[2]);
    printf("dataset         %s\n", in.dataset);
    printf("git commit      %s\n", in.git_commit);
    printf("date            %s\n", in.date);
    printf("kernel          %s\n", trav_cnn_kernel_name());
    {
        const char *wfp = NULL;
        if (trav_cnn_meta_str(cnn, "sim.fingerprint", &wfp) != TRAV_OK) wfp = NULL;
        char cur[TRAV_SIM_FINGERPRINT_LEN + 1], note[1024];
        fingerprint_state(path, wfp, cur, note, sizeof note);
        printf("fingerprint     %s (the simulator that made the training data)\n",
               wfp ? wfp : "unknown (made before fingerprints were recorded)");
        printf("this simulator  fingerprint %s: %s\n", cur[0] ? cur : "-", note);
    }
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

/* The command line as given: what parse_opts fills and the checks and the
 * run read. */
typedef struct {
    const char *terrain, *weights, *outp, *dump, *ensemble;
    const char *co[MAX_CO + 1];
    int nco, cog, resume;
    long band, nhead, threads, tile, maxmem, part_i, part_n;
    double speeds[TRAV_SWEEP_MAX_SPEEDS], headings_deg[TRAV_SWEEP_MAX_HEADINGS];
    int nspeeds, nhdeg, raw, quiet, verbose, info, have_region;
    int region_edges, tap, nodata;
    int sampling, n_sampling_opts;
    int uncertainty;
    double spacing, region[4];
} sweep_opts;

/* Repeated speeds or headings would make bands with the same description. */
static int speeds_unique(const cli_arg *a, void *vo)
{
    (void)a;
    const sweep_opts *o = vo;
    return check_unique("--speed", o->speeds, o->nspeeds, 0);
}

static int headings_unique(const cli_arg *a, void *vo)
{
    (void)a;
    const sweep_opts *o = vo;
    return check_unique("--heading-deg", o->headings_deg, o->nhdeg, 1);
}

/* --headings N after --heading-deg: the last one given counts */
static int headings_n(const cli_arg *a, void *vo)
{
    (void)a;
    ((sweep_opts *)vo)->nhdeg = 0;
    return 0;
}

/* --region / --region-edges XMIN,XMAX,YMIN,YMAX (a->opt says which) */
static int parse_region(const cli_arg *a, void *vo)
{
    sweep_opts *o = vo;
    const int edges = !strcmp(a->opt->name, "region-edges");
    const char *flag = edges ? "--region-edges" : "--region";
    int n;
    if (o->have_region && o->region_edges != edges)
        return cli_usage_error(CMD, "give either --region or --region-edges");
    if (cli_parse_list(CMD, flag, a->value, -1e12, 1e12, o->region, 4, &n)) return CLI_USAGE;
    if (n != 4)
        return cli_usage_error(CMD, "%s needs XMIN,XMAX,YMIN,YMAX (4 numbers, got %d)",
                               flag, n);
    if (!(o->region[0] < o->region[1]) || !(o->region[2] < o->region[3]))
        return cli_usage_error(CMD, "%s %s: XMIN must be below XMAX and YMIN below "
                               "YMAX", flag, a->value);
    o->have_region = 1;
    o->region_edges = edges;
    return 0;
}

static int parse_tile(const cli_arg *a, void *vo)
{
    if (cli_parse_int("--tile-size", a->value, 1, SWEEP_TILE_MAX, &((sweep_opts *)vo)->tile))
        return cli_usage_error(CMD, "--tile-size is points per tile side, 1..%d",
                               SWEEP_TILE_MAX);
    return 0;
}

static int parse_part(const cli_arg *a, void *vo)
{
    sweep_opts *o = vo;
    trav_error perr;
    if (sweep_parse_part(a->value, &o->part_i, &o->part_n, &perr))
        return cli_usage_error(CMD, "%s", perr.msg);
    return 0;
}

static int parse_co(const cli_arg *a, void *vo)
{
    sweep_opts *o = vo;
    return sweep_add_co(CMD, o->co, &o->nco, a->value) ? CLI_USAGE : 0;
}

static void print_usage(void);

static const cli_enum NODATA[] = {
    {"refuse", RASTER_NODATA_REFUSE}, {"mask", RASTER_NODATA_MASK}, {NULL, 0}};

/* The options, in the order of --help (a row without help text is not
 * listed: --tap, the default, and the testing aid --dump-raw, docs/sweeps.md). */
#define CLI_OPTS_OF sweep_opts
static const cli_opt OPTS[] = {
    {CLI_STRING("terrain", 0, terrain, "DEM.tif",
                "heightmap: any GDAL raster, north-up, heights in metres\n"
                "in a projected CRS in metres (checks: docs/inputs.md)")},
    {CLI_INT("band", 0, band, 1, 65535, "N",
             "band of the DEM (a DEM with several bands needs it)")},
    {CLI_ENUM("nodata", 0, nodata, NODATA,
              "--nodata '%s': give refuse (the default: holes in the DEM are an error) or "
              "mask (patches touching a hole are nodata)",
              "refuse", "(default) nodata/NaN cells in the DEM are an error")},
    {CLI_NOTE("--nodata mask", "holes are allowed: every point whose 10 x 5 m patch\n"
                               "touches a hole is nodata (NaN) in the maps (for that\n"
                               "heading), the rest is computed as usual")},
    {CLI_STRING("weights", 0, weights, "W.trvw",
                "network weights: a file, or a NAME in the weights\n"
                "directories; default $TRAV_WEIGHTS, else\n"
                "trav-default.trvw from ./weights/, BIN/../share/libtrav/\n"
                "weights/, @SHARE@/weights/")},
    {CLI_LIST("speed", 0, speeds, nspeeds, TRAV_SWEEP_MAX_SPEEDS, 1e-3, 100.0, "V[,V...]",
              "target speeds in m/s (1.3); outside the trained range\n"
              "the network extrapolates and a warning is printed"),
     .fn = speeds_unique},
    {CLI_INT("headings", 0, nhead, 1, TRAV_SWEEP_MAX_HEADINGS, "N",
             "N headings k * 360/N deg (8: 0, 45, ..., 315)"),
     .fn = headings_n},
    {CLI_LIST("heading-deg", 0, headings_deg, nhdeg, TRAV_SWEEP_MAX_HEADINGS, -3600.0, 3600.0,
              "LIST",
              "explicit headings in degrees\n"
              "(headings: 0 = east, counter-clockwise, 90 = north)"),
     .fn = headings_unique},
    {CLI_DOUBLE("spacing", 0, spacing, 1e-3, 1e5, "S",
                "point spacing in metres (1.0): the pixel centres of an\n"
                "S-metre raster over the terrain, the grid `trav sim truth`\n"
                "uses, so maps and ground truth align")},
    {CLI_CUSTOM("region", 0, parse_region, "X0,X1,Y0,Y1",
                "only this part of the terrain, in map coordinates (m),\n"
                "inside the DEM's pixel centres (`trav terrain info`'s\n"
                "extent_m); the maps' pixel edges start at X0 and Y1")},
    {CLI_CUSTOM("region-edges", 0, parse_region, "X0,X1,Y0,Y1",
                "the same in pixel-edge bounds, as gdalinfo and\n"
                "rasterio report them (clipped to the pixel centres)")},
    {CLI_FLAG("tap", 0, tap, 1, NULL)},
    {CLI_FLAG("no-tap", 0, tap, 0,
              "lay the pixels from the north-west corner of the terrain's\n"
              "pixel centres (or of --region) as given; by default\n"
              "(--tap) the maps' pixel edges lie on multiples of the\n"
              "spacing, like gdalwarp -tap, so maps stack with other\n"
              "rasters (the grid shrinks to the whole pixels inside)")},
    {CLI_INT("threads", 0, threads, 0, 1024, "N", "OpenMP threads (0 = all)")},
    {CLI_FLAG("raw", 0, raw, 1, "do not clamp outputs to [0, 1]")},
    {CLI_FLAG("uncertainty", 0, uncertainty, 1,
              "also write a standard-deviation band per map (\"L_std\n"
              "h=45deg v=1.30\"): the spread of the deep ensemble the\n"
              "weights record (ensemble.members, next to them), scaled\n"
              "so that +-2 std covers 90 % of the validation records;\n"
              "untiled sweeps only (docs/uncertainty.md)")},
    {CLI_STRING("ensemble", 0, ensemble, "W2,W3",
                "the other networks of the ensemble, as files")},
    {CLI_FLAG("exact", 0, sampling, TRAV_SWEEP_SAMPLING_PATCH,
              "sample every patch on its own (the reference path, as\n"
              "trav_patch_sample and the Python API do)"),
     CLI_SEEN(n_sampling_opts)},
    {CLI_FLAG("snap", 0, sampling, TRAV_SWEEP_SAMPLING_SNAP,
              "rotated-grid sampling for every heading: each point is\n"
              "evaluated at the nearest pose of its heading's grid of\n"
              "patch cells (at most 0.078 m along and across the\n"
              "heading): faster sampling, an approximation (error in\n"
              "docs/sweeps.md)\n"
              "Default: rotated-grid sampling only where it is exact\n"
              "(headings k * 90 deg with a spacing a multiple of\n"
              "0.15625 m, e.g. 0.625, 1.25, 2.5 m; outputs within 1e-5\n"
              "of --exact), per-patch sampling elsewhere.\n"
              "With a trav-cnn-2 (dense) network, the points a rotated\n"
              "grid serves share its convolutions: the same outputs\n"
              "(within 1e-5), 2-5x faster; so --snap is the fast\n"
              "mode there (--weights weights/trav-fast.trvw: the\n"
              "fastest, about 10x the default sweep).  trav-cnn-1\n"
              "(the paper's network) runs per patch always\n"
              "(docs/sweeps.md says why)."),
     CLI_SEEN(n_sampling_opts)},
    {CLI_FLAG("quiet", 'q', quiet, 1, "no progress or summary on stderr (warnings still)")},
    {CLI_FLAG("verbose", 0, verbose, 1, "per-tile details and the peak memory on stderr")},
    {CLI_STRING("output", 'o', outp, "MAPS.tif", "output"), .label = "-o MAPS.tif"},
    {CLI_FLAG("cog", 0, cog, 1,
              "write a Cloud-Optimized GeoTIFF (GDAL's COG driver:\n"
              "overviews by averaging, 512 x 512 blocks, DEFLATE)")},
    {CLI_CUSTOM("co", 0, parse_co, "NAME=VALUE",
                "a GDAL creation option (repeatable), over trav's\n"
                "defaults: of the GTiff driver (e.g. COMPRESS=ZSTD), or\n"
                "with --cog of the COG driver (e.g. BLOCKSIZE=256)")},
    {CLI_FLAG("info", 0, info, 1, "print what the weights file records and exit")},
    {CLI_NOTE("--info MAPS.tif", "print a map's layout (blocks, compression, overviews)\n"
                                 "and its provenance metadata, and exit")},
    {CLI_NOTE(NULL, "\nRasters larger than memory (see docs/sweeps.md):")},
    {CLI_CUSTOM("tile-size", 0, parse_tile, "N",
                "points per tile side (default: the whole grid when it\n"
                "fits --max-memory-mb, else the largest multiple of 256\n"
                "that does); each tile reads only its DEM window plus a\n"
                "5.6 m halo.  The maps are bit-identical to an untiled\n"
                "sweep (a warning says when the spacing or georeference\n"
                "cannot guarantee it).  Multiples of 256 keep the\n"
                "output's blocks aligned.")},
    {CLI_INT("max-memory-mb", 0, maxmem, 64, 1L << 24, "M",
             "memory budget for the automatic tile size (2048)")},
    {CLI_CUSTOM("part", 0, parse_part, "I/N",
                "compute only the tiles with index % N == I (row-major,\n"
                "from 0) into a partial MAPS.tif (the other tiles empty);\n"
                "`trav sweep merge` joins the N parts.  Give every part\n"
                "the same options (and --tile-size); merge checks the\n"
                "terrain's and the options' fingerprints.  --cog goes\n"
                "to merge, which writes the final file (--co to both).")},
    {CLI_FLAG("resume", 0, resume, 1,
              "with --part: when MAPS.tif already holds this part of\n"
              "this sweep (same terrain, options, tiles, version) and\n"
              "its tiles read back, skip it (exit 0); else compute it")},
    {CLI_STRING("dump-raw", 0, dump, "F", NULL)}, /* testing aid (docs/sweeps.md) */
    {CLI_HELP('h')},
    {CLI_END},
};
#undef CLI_OPTS_OF

static const cli_cmd SWEEP_CMD = {CMD, NULL, OPTS, print_usage, 0};

/* The help text, with the compiled-in share directory in place of @SHARE@. */
static void print_usage(void)
{
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    if (!f)
        return;
    fputs(usage_head, f);
    cli_opts_help(f, OPTS, 22, 0);
    fputs(usage_tail, f);
    fclose(f);
    const char *at = strstr(text, "@SHARE@");
    if (at) {
        fwrite(text, 1, (size_t)(at - text), stdout);
        fputs(cli_share_dir(), stdout);
        fputs(at + 7, stdout);
    } else {
        fputs(text, stdout);
    }
    free(text);
}

/* The options into *o: 0 to go on (optind at the first operand), -1 after
 * --help, else the exit status of a usage error. */
static int parse_opts(int argc, char **argv, sweep_opts *o)
{
    memset(o, 0, sizeof *o);
    o->nhead = 8;
    o->maxmem = 2048;
    o->speeds[0] = 1.3;
    o->nspeeds = 1;
    o->nodata = RASTER_NODATA_REFUSE;
    o->sampling = TRAV_SWEEP_SAMPLING_AUTO;
    o->spacing = 1.0;
    o->tap = 1; /* target-aligned pixels by default (docs/inputs.md) */
    int rc = cli_opts_parse(&SWEEP_CMD, argc, argv, o);
    if (o->ensemble)
        o->uncertainty = 1; /* --ensemble implies --uncertainty */
    return rc;
}

/* The checks of a sweep's options that need no file, and the outputs before
 * the work (a sweep can take hours).  CLI_OK, CLI_USAGE or CLI_FAIL. */
static int check_opts(const sweep_opts *o)
{
    trav_error err;
    if (!o->terrain)
        return cli_usage_error(CMD, "--terrain DEM.tif is required");
    if (!o->outp)
        return cli_usage_error(CMD, "-o MAPS.tif is required");
    if (o->dump && strcmp(o->dump, o->outp) == 0)
        return cli_usage_error(CMD, "--dump-raw and -o name the same file");
    if (o->n_sampling_opts > 1)
        return cli_usage_error(CMD, "give at most one of --exact and --snap");
    if (o->cog && o->part_n)
        return cli_usage_error(CMD, "--cog with --part: the parts are intermediate files; "
                               "give --cog to `trav sweep merge`, which writes the final "
                               "map");
    if (raster_check_creation_options(o->cog, o->co, &err) != TRAV_OK)
        return cli_usage_error(CMD, "%s", err.msg);
    if (o->resume && !o->part_n)
        return cli_usage_error(CMD, "--resume goes with --part I/N: it skips a part "
                               "already written and verified");
    const char *ins[] = {o->terrain, o->weights, o->ensemble};
    if (cli_check_output("-o", o->outp, ins, 3) != CLI_OK ||
        (o->dump && cli_check_output("--dump-raw", o->dump, ins, 3) != CLI_OK))
        return CLI_FAIL;
    return CLI_OK;
}

/* --info without a map: what the weights file wpath records. */
static int weights_info(const char *wpath)
{
    trav_cnn *cnn = NULL;
    trav_error err;
    if (trav_cnn_load(wpath, &cnn, &err) != TRAV_OK)
        return cli_error("%s", err.msg);
    int rc = print_info(wpath, cnn);
    trav_cnn_destroy(cnn);
    return rc;
}

/* The DEM: its metadata, then one streamed pass over every value (the
 * terrain fingerprint, the height and slope checks, before any work); its
 * warnings printed.  *band becomes the band read.  CLI_OK or CLI_FAIL. */
static int open_terrain(const sweep_opts *o, raster_src **src, raster_georef *geo, long *band)
{
    trav_error err;
    raster_dem_opts dopt = {(int)o->band, o->nodata, "--band N",
                            o->nodata == RASTER_NODATA_REFUSE
                                ? "or give --nodata mask to leave the points whose patch touches "
                                  "them out of the maps"
                                : NULL};
    raster_dem_info dinfo;
    if (raster_dem_open(o->terrain, &dopt, src, geo, &dinfo, &err) != TRAV_OK ||
        raster_dem_scan(*src, &dinfo, &err) != TRAV_OK) {
        for (int k = 0; k < dinfo.nwarn; k++)
            cli_warn("%s", dinfo.warn[k]);
        return cli_error("%s", err.msg);
    }
    for (int k = 0; k < dinfo.nwarn; k++)
        cli_warn("%s", dinfo.warn[k]);
    *band = dinfo.band;
    return CLI_OK;
}

/* The library's parameters from the options; head_rad[] holds the explicit
 * headings (sp points at it). */
static trav_sweep_params sweep_params_of(const sweep_opts *o, double *head_rad)
{
    trav_sweep_params sp = trav_sweep_params_default();
    sp.n_headings = o->nhdeg ? o->nhdeg : (int)o->nhead;
    if (o->nhdeg) {
        for (int k = 0; k < o->nhdeg; k++)
            head_rad[k] = o->headings_deg[k] * (CLI_PI / 180.0);
        sp.headings_rad = head_rad;
    }
    sp.speeds_mps = o->speeds;
    sp.n_speeds = (size_t)o->nspeeds;
    sp.clamp = !o->raw;
    sp.n_threads = (int)o->threads;
    sp.sampling = o->sampling;
    return sp;
}

static void warn_speed_range(const trav_cnn *cnn, const sweep_opts *o)
{
    trav_cnn_info in;
    trav_cnn_get_info(cnn, &in);
    for (int s = 0; s < o->nspeeds; s++)
        if (o->speeds[s] < in.speed_min_mps || o->speeds[s] > in.speed_max_mps)
            cli_warn("speed %.2f m/s is outside the range the network was trained on "
                     "(%.2f .. %.2f m/s): its predictions there are extrapolations",
                     o->speeds[s], in.speed_min_mps, in.speed_max_mps);
}

/* Tile size *T: given, or the whole grid when it fits the budget, or the
 * largest multiple of 256 (then 128, 64, 32, 16) that does; *single when the
 * sweep runs untiled.  Sets GDAL's cache for the budget.  CLI_OK, or CLI_FAIL
 * after printing the error. */
static int choose_tiling(const sweep_opts *o, const sweep_cfg *cfg, const raster_georef *geo,
                         const trav_grid *pts, size_t nbands, int64_t *T, int *single)
{
    *T = o->tile;
    /* Untiled: the DEM (and its blocks in GDAL's cache while it is read),
     * the maps (and one band's copy in the writer), the workspaces. */
    const double cache = cache_bytes_for(cfg->budget);
    const double dem_bytes = 4.0 * (double)geo->grid.nx * (double)geo->grid.ny;
    const double whole = dem_bytes + (dem_bytes < cache ? dem_bytes : cache) +
                         4.0 * (double)pts->nx * (double)pts->ny * (double)(nbands + 1) +
                         WS_ALLOWANCE;
    raster_set_cache_max((int64_t)cache);
    *single = 0;
    if (*T == 0) {
        int64_t side = pts->nx > pts->ny ? pts->nx : pts->ny;
        if (!o->part_n && whole <= cfg->budget) {
            *single = 1;
        } else {
            int64_t best = 0;
            int64_t top = (side + 255) / 256 * 256;
            for (int64_t t = top; t >= 16 && !best; t = t > 256 ? t - 256 : t / 2) {
                if (o->part_n && (t - 1 + pts->nx) / t * ((t - 1 + pts->ny) / t) < o->part_n &&
                    t > 256)
                    continue; /* prefer at least one tile per part */
                if (sweep_tile_bytes(&geo->grid, pts, t, (int)nbands, 1, cache) + WS_ALLOWANCE -
                        2.0e6 <= cfg->budget)
                    best = t;
            }
            if (!best)
                return cli_error("--max-memory-mb %ld is too small even for tiles of 16 points "
                                 "(the DEM window and %zu bands); raise it",
                                 o->maxmem, nbands);
            *T = best;
        }
    } else if (!o->part_n && *T >= pts->nx && *T >= pts->ny && whole <= cfg->budget) {
        *single = 1; /* one tile holding the whole terrain: the untiled sweep */
    }
    return CLI_OK;
}

/* The sweep of checked options with the weights wpath: the DEM, the grid,
 * the metadata, then the untiled or the tiled run. */
static int run_sweep(sweep_opts *o, const char *wpath)
{
    trav_error err;
    trav_cnn *cnn = NULL;
    int n_members = 0;
    trav_cnn *members[TRAV_SWEEP_MAX_MEMBERS] = {NULL};
    double std_scale[3] = {1, 1, 1};
    if (trav_cnn_load(wpath, &cnn, &err) != TRAV_OK)
        return cli_error("%s", err.msg);
    if (o->uncertainty &&
        load_ensemble(wpath, cnn, o->ensemble, members, &n_members, std_scale) != CLI_OK) {
        for (int k = 1; k < n_members; k++) trav_cnn_destroy(members[k]);
        trav_cnn_destroy(cnn);
        return CLI_FAIL;
    }
    raster_src *src = NULL;
    raster_georef geo;
    char **desc = NULL;
    kvlist prov = {NULL, 0, 0, 0};
    int rc = CLI_FAIL;
    size_t nbands = 0;
    struct sigaction old_sig[2];
    cli_signals_install(old_sig);
    if (open_terrain(o, &src, &geo, &o->band) != CLI_OK)
        goto done;
    trav_grid pts;
    int use_region = 0;
    if (sweep_points(o->terrain, &geo, o->have_region, o->region_edges, o->tap, o->region,
                     &use_region, o->spacing, &pts) != CLI_OK)
        goto done;
    double head_rad[TRAV_SWEEP_MAX_HEADINGS];
    trav_sweep_params sp = sweep_params_of(o, head_rad);
    nbands = (size_t)o->nspeeds * sp.n_headings * 3;
    if (!(desc = make_descs(&sp, o->speeds, nbands, n_members > 0))) {
        cli_error("out of memory");
        goto done;
    }
    if (n_members)
        nbands *= 2; /* the "_std" bands after the maps */
    warn_speed_range(cnn, o);

    /* A part records what it was computed from, for `trav sweep merge`. */
    char tfp[16] = "", ofp[16] = "", opts_s[2048] = "";
    const char *tname = strrchr(o->terrain, '/') ? strrchr(o->terrain, '/') + 1 : o->terrain;
    sweep_origin origin = {o->terrain, wpath, src, cnn, o->band, o->nodata, o->raw, o->sampling,
                           o->spacing, o->speeds, o->nspeeds, &sp, n_members, std_scale};
    if (o->part_n && sweep_part_fingerprints(&origin, tfp, ofp, opts_s, sizeof opts_s) != CLI_OK)
        goto done;
    /* Provenance, in the maps' default metadata domain (docs/sweeps.md). */
    if (sweep_provenance(&origin, tfp, &prov) != CLI_OK)
        goto done;
    sweep_cfg cfg = {o->terrain, o->outp, o->dump, o->band, o->nspeeds, o->speeds, o->quiet,
                     o->verbose, o->tile, (double)o->maxmem * MB, o->part_i, o->part_n,
                     o->nodata == RASTER_NODATA_MASK, tname, tfp, opts_s, ofp,
                     (const char *const *)prov.v, o->cog, o->nco ? o->co : NULL,
                     (const trav_cnn *const *)members, n_members, std_scale};
    int64_t T;
    int single;
    if (choose_tiling(o, &cfg, &geo, &pts, nbands, &T, &single) != CLI_OK)
        goto done;
    if (n_members && !single) {
        cli_error("--uncertainty needs the maps in memory in one piece (no --tile-size, --part or "
                  "a grid above --max-memory-mb %ld): use a smaller --region or a coarser "
                  "--spacing, or raise --max-memory-mb", o->maxmem);
        goto done;
    }
    if (o->resume && resume_skip(&cfg, &geo, &pts, T, desc, nbands, &rc))
        goto done;
    if (single)
        rc = run_single(&cfg, cnn, src, &geo, &pts, o->region, use_region, o->spacing, &sp, desc,
                        nbands);
    else
        rc = run_tiled(&cfg, cnn, src, &geo, &pts, T, &sp, desc, nbands);
done:
    cli_signals_restore(old_sig);
    kv_free(&prov);
    for (size_t b = 0; desc && b < nbands; b++)
        free(desc[b]);
    free(desc);
    raster_src_close(src);
    for (int k = 1; k < n_members; k++)
        trav_cnn_destroy(members[k]);
    trav_cnn_destroy(cnn);
    return rc;
}

int cmd_sweep(int argc, char **argv)
{
    if (argc >= 2 && strcmp(argv[1], "merge") == 0)
        return sweep_merge(argc - 1, argv + 1);
    sweep_opts o;
    int rc = parse_opts(argc, argv, &o);
    if (rc)
        return rc < 0 ? CLI_OK : rc;
    trav_error err;
    if (o.info && optind == argc - 1) { /* --info MAPS.tif */
        if (raster_print_info(argv[optind], stdout, &err) != TRAV_OK)
            return cli_error("%s", err.msg);
        return CLI_OK;
    }
    if (optind < argc)
        return cli_usage_error(CMD, "unexpected argument '%s'%s", argv[optind],
                               o.info ? " (--info takes one map file, or none for the weights)"
                                      : "");
    if (!o.info && (rc = check_opts(&o)) != CLI_OK)
        return rc;
    char wpath[4096];
    if (cli_find_weights(o.weights, wpath, sizeof wpath) != 0)
        return CLI_FAIL;
    if (o.info)
        return weights_info(wpath);
    return run_sweep(&o, wpath);
}
