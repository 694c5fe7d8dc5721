/* trav terrain: procedural and synthetic terrains, resampling, information. */
#include "cli.h"
#include "cli_opts.h"
#include "raster.h"

#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CMD "terrain"

static const char usage_text[] =
    "usage: trav terrain <subcommand> [options]\n"
    "\n"
    "subcommands:\n"
    "  procedural --seed S [--size 50] [--cell 0.05] [--difficulty D|auto]\n"
    "             [--disable LIST | --only LIST] [--threads N] -o T.tif\n"
    "      a procedural training terrain (Perlin relief and unevenness, bumps,\n"
    "      pits, steps, barriers, boulders, ditches), deterministic for a seed.\n"
    "      --difficulty auto (the default) = frac(seed * golden ratio).\n"
    "      LIST: comma-separated of relief,rough,bumps,pits,steps,barriers,\n"
    "      boulders,ditches.\n"
    "  synthetic KIND [--size 50] [--cell 0.05] [--center X,Y] [options] -o T.tif\n"
    "      KIND and its options (defaults from the paper):\n"
    "        flat\n"
    "        incline  --deg 10 --angle 0      plane rising toward --angle (deg, 0 = +x)\n"
    "        hill     --height 2.5 --width 12  Gaussian, width = FWHM\n"
    "        ditch    --depth 1 --width 2.3 --radius 5   ring ditch, width = FWHM\n"
    "        step     --height 1 --smooth 0.5 --angle 0  smoothstep edge through the centre\n"
    "      --center X,Y: feature centre in map coordinates (default: the middle).\n"
    "  resample T.tif --cell C [--coarse] [--band N] -o T2.tif\n"
    "      block-average (exact area means) to C-metre pixels, then bilinear back\n"
    "      onto the original grid (georeference kept); --coarse writes the coarse grid.\n"
    "  info T.tif [--band N]\n"
    "      grid, extent, CRS, height and slope statistics, CRC-32 of the heights.\n"
    "\n"
    "Exit status: 0 ok, 1 failure (bad input file, ...), 2 bad command line.\n";

static void usage(FILE *f) { fputs(usage_text, f); }

static void print_help(void) { usage(stdout); }

/* Map a library failure to an exit code: bad parameters are the command
 * line's fault. */
static int lib_fail(const trav_error *err)
{
    if (err->status == TRAV_E_INVALID) {
        fprintf(stderr, "trav %s: usage error: %s\n", CMD, err->msg);
        return CLI_USAGE;
    }
    return cli_error("%s", err->msg);
}

static int write_hmap(const char *path, const trav_hmap *hm, const raster_georef *geo_in,
                      double *secs)
{
    raster_georef geo;
    if (geo_in)
        geo = *geo_in;
    else
        raster_georef_local(&geo, trav_hmap_grid(hm));
    geo.grid = *trav_hmap_grid(hm);
    const char *desc[] = {"height_m"};
    trav_error err;
    double t0 = cli_now();
    if (raster_write(path, &geo, 1, trav_hmap_data(hm), desc, 0, 0.0f, &err) != TRAV_OK)
        return cli_error("%s", err.msg);
    *secs = cli_now() - t0;
    return CLI_OK;
}

static int parse_u64(const char *flag, const char *s, uint64_t *out)
{
    char *end;
    errno = 0;
    if (!*s || *s == '-' || *s == '+') {
        fprintf(stderr, "trav: error: %s expects a non-negative integer, got '%s'\n", flag, s);
        return -1;
    }
    /* decimal, or hex with 0x; base 0 would read "010" as octal 8 */
    int hex = s[0] == '0' && (s[1] == 'x' || s[1] == 'X');
    unsigned long long v = strtoull(s, &end, hex ? 16 : 10);
    if (end == s || *end || errno == ERANGE) {
        fprintf(stderr, "trav: error: %s expects a non-negative integer, got '%s'\n", flag, s);
        return -1;
    }
    *out = (uint64_t)v;
    return 0;
}

/* Parse a feature list into bits: relief=1, rough=2, bumps=4, ... */
static const char *const feature_names[] = {"relief", "rough",    "bumps",    "pits",
                                            "steps",  "barriers", "boulders", "ditches"};
static int parse_features(const char *flag, const char *s, unsigned *mask)
{
    *mask = 0;
    char buf[256];
    if (strlen(s) >= sizeof buf) {
        fprintf(stderr, "trav: error: %s list too long\n", flag);
        return -1;
    }
    strcpy(buf, s);
    for (char *save = NULL, *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        unsigned k;
        if (!strcmp(t, "all")) {
            *mask |= 0xffu;
            continue;
        }
        for (k = 0; k < 8 && strcmp(t, feature_names[k]); k++)
            ;
        if (k == 8) {
            fprintf(stderr,
                    "trav: error: %s: unknown feature '%s' (relief, rough, bumps, pits, "
                    "steps, barriers, boulders, ditches, all)\n",
                    flag, t);
            return -1;
        }
        *mask |= 1u << k;
    }
    return 0;
}

/* The command line of `trav terrain procedural`. */
typedef struct {
    trav_terrain_params p;
    const char *out;
    int have_seed, have_disable, have_only;
    unsigned on; /* the features enabled (bits of feature_names) */
} procedural_opts;

static int parse_seed(const cli_arg *a, void *vo)
{
    return parse_u64("--seed", a->value, &((procedural_opts *)vo)->p.seed) ? CLI_USAGE : 0;
}

/* --difficulty D|auto */
static int parse_difficulty(const cli_arg *a, void *vo)
{
    double *d = &((procedural_opts *)vo)->p.difficulty;
    if (!strcmp(a->value, "auto"))
        *d = TRAV_TERRAIN_DIFFICULTY_AUTO;
    else if (cli_parse_double("--difficulty", a->value, 0.0, 1.0, d))
        return CLI_USAGE;
    return 0;
}

/* --disable LIST: off, from what is on; --only LIST: on, the rest off */
static int parse_disable(const cli_arg *a, void *vo)
{
    unsigned m;
    if (parse_features("--disable", a->value, &m)) return CLI_USAGE;
    ((procedural_opts *)vo)->on &= ~m;
    return 0;
}

static int parse_only(const cli_arg *a, void *vo)
{
    return parse_features("--only", a->value, &((procedural_opts *)vo)->on) ? CLI_USAGE : 0;
}

#define CLI_OPTS_OF procedural_opts
static const cli_opt PROCEDURAL_OPTS[] = {
    {CLI_CUSTOM("seed", 0, parse_seed, "S", NULL), CLI_SEEN(have_seed)},
    {CLI_DOUBLE("size", 0, p.size_m, 1e-6, 1e9, "M", NULL)},
    {CLI_DOUBLE("cell", 0, p.cell_m, 1e-6, 1e4, "C", NULL)},
    {CLI_CUSTOM("difficulty", 0, parse_difficulty, "D", NULL)},
    {CLI_CUSTOM("disable", 0, parse_disable, "LIST", NULL), CLI_SEEN(have_disable)},
    {CLI_CUSTOM("only", 0, parse_only, "LIST", NULL), CLI_SEEN(have_only)},
    {CLI_INT("threads", 0, p.n_threads, 0, 4096, "N", NULL)},
    {CLI_STRING("output", 'o', out, "T.tif", NULL)},
    {CLI_HELP('h')},
    {CLI_END},
};
#undef CLI_OPTS_OF

static int cmd_procedural(int argc, char **argv)
{
    static const cli_cmd cmd = {CMD, "procedural", PROCEDURAL_OPTS, print_help, 0};
    procedural_opts o = {trav_terrain_params_default(), NULL, 0, 0, 0, 0xffu};
    int rc = cli_opts_parse(&cmd, argc, argv, &o);
    if (rc)
        return rc < 0 ? CLI_OK : rc;
    trav_terrain_params p = o.p;
    const char *out = o.out;
    const int have_seed = o.have_seed, have_disable = o.have_disable, have_only = o.have_only;
    const unsigned on = o.on;
    if (optind < argc)
        return cli_usage_error(CMD, "procedural: unexpected argument '%s'", argv[optind]);
    if (!have_seed)
        return cli_usage_error(CMD, "procedural: --seed is required");
    if (!out)
        return cli_usage_error(CMD, "procedural: -o OUTPUT.tif is required");
    if (cli_check_output("-o", out, NULL, 0) != CLI_OK)
        return CLI_FAIL;
    if (have_disable && have_only)
        return cli_usage_error(CMD, "procedural: --disable and --only exclude each other");
    int *en[8] = {&p.relief.enable, &p.rough.enable,    &p.bumps.enable,    &p.pits.enable,
                  &p.steps.enable,  &p.barriers.enable, &p.boulders.enable, &p.ditches.enable};
    for (int k = 0; k < 8; k++)
        *en[k] = (on >> k) & 1u;

    trav_error err;
    if (trav_terrain_params_check(&p, &err) != TRAV_OK)
        return lib_fail(&err);
    trav_hmap *hm;
    double t0 = cli_now();
    if (trav_terrain_procedural(&p, &hm, &err) != TRAV_OK)
        return lib_fail(&err);
    double tg = cli_now() - t0, tw = 0.0;
    rc = write_hmap(out, hm, NULL, &tw);
    if (rc == CLI_OK) {
        const trav_grid *g = trav_hmap_grid(hm);
        printf("%s: procedural terrain, seed %" PRIu64 ", difficulty %.6f, %lld x %lld nodes, "
               "cell %g m, crc32 %08x\n",
               out, p.seed, trav_terrain_difficulty(&p), (long long)g->nx, (long long)g->ny,
               g->cell_m, (unsigned)trav_hmap_crc32(hm));
        fprintf(stderr, "trav terrain: generated in %.3f s, written in %.3f s\n", tg, tw);
    }
    trav_hmap_destroy(hm);
    return rc;
}

/* The command line of `trav terrain synthetic`: the values, and which
 * were given (given[S_DEG], ...). */
enum { S_DEG, S_HEIGHT, S_WIDTH, S_RADIUS, S_DEPTH, S_SMOOTH, S_ANGLE, S_CENTER, S_COUNT };
typedef struct {
    double deg, height, width, radius, depth, smooth, angle, center[2], size, cell;
    int given[S_COUNT];
    const char *out;
} synthetic_opts;

#define CLI_OPTS_OF synthetic_opts
static const cli_opt SYNTHETIC_OPTS[] = {
    {CLI_DOUBLE("deg", 0, deg, -89.9, 89.9, "DEG", NULL), CLI_SEEN(given[S_DEG])},
    {CLI_DOUBLE("height", 0, height, -1e4, 1e4, "M", NULL), CLI_SEEN(given[S_HEIGHT])},
    {CLI_DOUBLE("width", 0, width, 1e-6, 1e6, "M", NULL), CLI_SEEN(given[S_WIDTH])},
    {CLI_DOUBLE("radius", 0, radius, 0.0, 1e6, "M", NULL), CLI_SEEN(given[S_RADIUS])},
    {CLI_DOUBLE("depth", 0, depth, -1e4, 1e4, "M", NULL), CLI_SEEN(given[S_DEPTH])},
    {CLI_DOUBLE("smooth", 0, smooth, 0.0, 1e6, "M", NULL), CLI_SEEN(given[S_SMOOTH])},
    {CLI_DOUBLE("angle", 0, angle, -3600.0, 3600.0, "DEG", NULL), CLI_SEEN(given[S_ANGLE])},
    {CLI_XY("center|centre", 0, center, "X,Y", NULL), CLI_SEEN(given[S_CENTER])},
    {CLI_DOUBLE("size", 0, size, 1e-6, 1e9, "M", NULL)},
    {CLI_DOUBLE("cell", 0, cell, 1e-6, 1e4, "C", NULL)},
    {CLI_STRING("output", 'o', out, "T.tif", NULL)},
    {CLI_HELP('h')},
    {CLI_END},
};
#undef CLI_OPTS_OF

static int cmd_synthetic(int argc, char **argv)
{
    static const struct {
        int opt;
        const char *flag;
        unsigned kinds; /* bit per trav_synth_kind */
    } applies[] = {
        {S_DEG, "--deg", 1u << TRAV_SYNTH_INCLINE},
        {S_HEIGHT, "--height", 1u << TRAV_SYNTH_HILL | 1u << TRAV_SYNTH_STEP},
        {S_WIDTH, "--width", 1u << TRAV_SYNTH_HILL | 1u << TRAV_SYNTH_DITCH},
        {S_RADIUS, "--radius", 1u << TRAV_SYNTH_DITCH},
        {S_DEPTH, "--depth", 1u << TRAV_SYNTH_DITCH},
        {S_SMOOTH, "--smooth", 1u << TRAV_SYNTH_STEP},
        {S_ANGLE, "--angle", 1u << TRAV_SYNTH_INCLINE | 1u << TRAV_SYNTH_STEP},
        {S_CENTER, "--center", 0x1eu},
    };
    static const cli_cmd cmd = {CMD, "synthetic", SYNTHETIC_OPTS, print_help, 0};
    synthetic_opts o;
    memset(&o, 0, sizeof o);
    o.size = 50.0;
    o.cell = 0.05;
    int rc = cli_opts_parse(&cmd, argc, argv, &o);
    if (rc)
        return rc < 0 ? CLI_OK : rc;
    const char *out = o.out;
    const double size = o.size, cell = o.cell, cx = o.center[0], cy = o.center[1];
    if (optind >= argc)
        return cli_usage_error(CMD, "synthetic: KIND is missing (flat, incline, hill, ditch, step)");
    if (optind + 1 < argc)
        return cli_usage_error(CMD, "synthetic: unexpected argument '%s'", argv[optind + 1]);
    trav_error err;
    trav_synth_kind kind;
    if (trav_synth_kind_parse(argv[optind], &kind, &err) != TRAV_OK)
        return cli_usage_error(CMD, "synthetic: %s", err.msg);
    for (size_t k = 0; k < sizeof applies / sizeof applies[0]; k++)
        if (o.given[applies[k].opt] && !(applies[k].kinds & (1u << kind)))
            return cli_usage_error(CMD, "synthetic: %s does not apply to %s", applies[k].flag,
                                   trav_synth_kind_name(kind));
    if (!out)
        return cli_usage_error(CMD, "synthetic: -o OUTPUT.tif is required");
    if (cli_check_output("-o", out, NULL, 0) != CLI_OK)
        return CLI_FAIL;

    trav_synth_params p = trav_synth_params_default(kind);
    p.size_m = size;
    p.cell_m = cell;
    if (o.given[S_DEG]) p.incline_deg = o.deg;
    if (o.given[S_HEIGHT]) p.height_m = o.height;
    if (o.given[S_WIDTH]) p.width_m = o.width;
    if (o.given[S_RADIUS]) p.radius_m = o.radius;
    if (o.given[S_DEPTH]) p.depth_m = o.depth;
    if (o.given[S_SMOOTH]) p.smooth_m = o.smooth;
    if (o.given[S_ANGLE]) p.azimuth_rad = o.angle * (CLI_PI / 180.0);
    trav_hmap *hm;
    double t0 = cli_now();
    if (o.given[S_CENTER]) {
        /* the generator takes an offset from the middle of its grid */
        trav_hmap *probe;
        trav_synth_params pf = trav_synth_params_default(TRAV_SYNTH_FLAT);
        pf.size_m = size;
        pf.cell_m = cell;
        if (trav_terrain_synthetic(TRAV_SYNTH_FLAT, &pf, &probe, &err) != TRAV_OK)
            return lib_fail(&err);
        double xmin, xmax, ymin, ymax;
        trav_hmap_extent(probe, &xmin, &xmax, &ymin, &ymax);
        trav_hmap_destroy(probe);
        p.offset_x_m = cx - 0.5 * (xmin + xmax);
        p.offset_y_m = cy - 0.5 * (ymin + ymax);
    }
    if (trav_terrain_synthetic(kind, &p, &hm, &err) != TRAV_OK)
        return lib_fail(&err);
    double tg = cli_now() - t0, tw = 0.0;
    rc = write_hmap(out, hm, NULL, &tw);
    if (rc == CLI_OK) {
        const trav_grid *g = trav_hmap_grid(hm);
        printf("%s: synthetic %s, %lld x %lld nodes, cell %g m, crc32 %08x\n", out,
               trav_synth_kind_name(kind), (long long)g->nx, (long long)g->ny, g->cell_m,
               (unsigned)trav_hmap_crc32(hm));
        fprintf(stderr, "trav terrain: generated in %.3f s, written in %.3f s\n", tg, tw);
    }
    trav_hmap_destroy(hm);
    return rc;
}

typedef struct {
    double cell;
    int have_cell, coarse;
    long band;
    const char *out;
} resample_opts;

#define CLI_OPTS_OF resample_opts
static const cli_opt RESAMPLE_OPTS[] = {
    {CLI_DOUBLE("cell", 0, cell, 1e-6, 1e4, "C", NULL), CLI_SEEN(have_cell)},
    {CLI_FLAG("coarse", 0, coarse, 1, NULL)},
    {CLI_INT("band", 0, band, 1, 65535, "N", NULL)},
    {CLI_STRING("output", 'o', out, "T2.tif", NULL)},
    {CLI_HELP('h')},
    {CLI_END},
};
#undef CLI_OPTS_OF

static int cmd_resample(int argc, char **argv)
{
    static const cli_cmd cmd = {CMD, "resample", RESAMPLE_OPTS, print_help, 0};
    resample_opts o = {0.0, 0, 0, 1, NULL};
    int rc = cli_opts_parse(&cmd, argc, argv, &o);
    if (rc)
        return rc < 0 ? CLI_OK : rc;
    const double cell = o.cell;
    const int have_cell = o.have_cell, coarse = o.coarse;
    const long band = o.band;
    const char *out = o.out;
    if (optind >= argc)
        return cli_usage_error(CMD, "resample: input raster is missing");
    if (optind + 1 < argc)
        return cli_usage_error(CMD, "resample: unexpected argument '%s'", argv[optind + 1]);
    if (!have_cell)
        return cli_usage_error(CMD, "resample: --cell C is required");
    if (!out)
        return cli_usage_error(CMD, "resample: -o OUTPUT.tif is required");
    const char *in = argv[optind];
    if (cli_check_output("-o", out, &in, 1) != CLI_OK)
        return CLI_FAIL;
    trav_error err;
    trav_hmap *src, *dst;
    raster_georef geo;
    if (raster_read(in, (int)band, &src, &geo, &err) != TRAV_OK)
        return cli_error("%s", err.msg);
    double t0 = cli_now();
    trav_status st = coarse ? trav_hmap_resample(src, cell, &dst, &err)
                            : trav_hmap_resample_roundtrip(src, cell, &dst, &err);
    trav_hmap_destroy(src);
    if (st != TRAV_OK)
        return lib_fail(&err);
    double tg = cli_now() - t0, tw = 0.0;
    rc = write_hmap(out, dst, &geo, &tw);
    if (rc == CLI_OK) {
        const trav_grid *g = trav_hmap_grid(dst);
        printf("%s: %s resampled to %g m%s, %lld x %lld nodes, cell %g m\n", out, in, cell,
               coarse ? " (coarse grid)" : ", back on the original grid", (long long)g->nx,
               (long long)g->ny, g->cell_m);
        fprintf(stderr, "trav terrain: resampled in %.3f s, written in %.3f s\n", tg, tw);
    }
    trav_hmap_destroy(dst);
    return rc;
}

typedef struct {
    long band;
} info_opts;

#define CLI_OPTS_OF info_opts
static const cli_opt INFO_OPTS[] = {
    {CLI_INT("band", 0, band, 1, 65535, "N", NULL)},
    {CLI_HELP('h')},
    {CLI_END},
};
#undef CLI_OPTS_OF

static int cmd_info(int argc, char **argv)
{
    static const cli_cmd cmd = {CMD, "info", INFO_OPTS, print_help, 0};
    info_opts o = {1};
    int rc = cli_opts_parse(&cmd, argc, argv, &o);
    if (rc)
        return rc < 0 ? CLI_OK : rc;
    const long band = o.band;
    if (optind >= argc)
        return cli_usage_error(CMD, "info: input raster is missing");
    if (optind + 1 < argc)
        return cli_usage_error(CMD, "info: unexpected argument '%s'", argv[optind + 1]);
    const char *in = argv[optind];
    trav_error err;
    trav_hmap *hm;
    raster_georef geo;
    int64_t n_holes = 0;
    if (raster_read_holes(in, (int)band, &hm, &geo, &n_holes, &err) != TRAV_OK)
        return cli_error("%s", err.msg);
    trav_terrain_stats s;
    if (trav_terrain_stats_compute(hm, &s, &err) != TRAV_OK) {
        trav_hmap_destroy(hm);
        return cli_error("%s", err.msg);
    }
    const trav_grid *g = trav_hmap_grid(hm);
    double xmin, xmax, ymin, ymax;
    trav_hmap_extent(hm, &xmin, &xmax, &ymin, &ymax);
    char crs[512];
    raster_crs_describe(geo.crs_wkt, crs, sizeof crs);
    printf("file: %s\n", in);
    printf("nodes: %lld x %lld\n", (long long)g->nx, (long long)g->ny);
    printf("cell_m: %.10g\n", g->cell_m);
    printf("size_m: %.10g x %.10g\n", xmax - xmin, ymax - ymin);
    printf("extent_m: %.10g %.10g %.10g %.10g (xmin xmax ymin ymax of the nodes)\n", xmin, xmax,
           ymin, ymax);
    printf("bounds_m: %.10g %.10g %.10g %.10g (pixel edges)\n", xmin - 0.5 * g->cell_m,
           xmax + 0.5 * g->cell_m, ymin - 0.5 * g->cell_m, ymax + 0.5 * g->cell_m);
    printf("crs: %s\n", crs);
    /* holes are shown, not refused: the commands that compute say what they do with them */
    printf("nodata: %lld cells (%.2f %%)%s\n", (long long)n_holes,
           100.0 * (double)n_holes / ((double)g->nx * (double)g->ny),
           n_holes ? "; left out of the figures below (sweep and sim refuse them; sweep "
                     "--nodata mask computes around them)"
                   : "");
    printf("height_m: min %.4f max %.4f mean %.4f std %.4f\n", s.zmin_m, s.zmax_m, s.zmean_m,
           s.zstd_m);
    printf("slope_deg: mean %.2f max %.2f; cells over 10/20/30 deg: %.4f %.4f %.4f\n",
           s.slope_mean_deg, s.slope_max_deg, s.frac_slope_10, s.frac_slope_20, s.frac_slope_30);
    /* the plausibility check every command that reads a terrain applies
     * (trav/dem.h): shown here, not applied */
    trav_dem_slope sl;
    trav_dem_slope_init(&sl);
    trav_dem_slope_summary ss;
    char warn[TRAV_DEM_WARN_MAX];
    trav_error e2;
    uint8_t *holes = n_holes ? malloc((size_t)g->nx * (size_t)g->ny) : NULL;
    if (holes)
        for (size_t k = 0; k < (size_t)g->nx * (size_t)g->ny; k++)
            holes[k] = isnan(trav_hmap_data(hm)[k]);
    if ((!n_holes || holes) &&
        trav_dem_slope_add(&sl, trav_hmap_data(hm), holes, g->nx, g->ny, g->cell_m, &e2) ==
            TRAV_OK) {
        trav_dem_slope_get_summary(&sl, &ss);
        int st = trav_dem_slope_judge(&sl, in, warn, sizeof warn, &e2);
        printf("slope_check: median %.2f deg, p90 %.2f deg, %.2f %% of the cells over 45 deg: "
               "%s (a median over %g deg is warned about, over %g deg refused: heights in cm or "
               "ft?)\n",
               ss.median_deg, ss.p90_deg, 100.0 * ss.frac_over_45,
               st != TRAV_OK ? "refused by sweep and sim" : warn[0] ? "warned about" : "ok",
               TRAV_DEM_SLOPE_WARN_DEG, TRAV_DEM_SLOPE_REFUSE_DEG);
    }
    free(holes);
    printf("crc32: %08x\n", (unsigned)trav_hmap_crc32(hm));
    trav_hmap_destroy(hm);
    return CLI_OK;
}

int cmd_terrain(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return CLI_USAGE;
    }
    const char *sub = argv[1];
    if (!strcmp(sub, "--help") || !strcmp(sub, "-h") || !strcmp(sub, "help")) {
        usage(stdout);
        return CLI_OK;
    }
    if (!strcmp(sub, "procedural")) return cmd_procedural(argc - 1, argv + 1);
    if (!strcmp(sub, "synthetic")) return cmd_synthetic(argc - 1, argv + 1);
    if (!strcmp(sub, "resample")) return cmd_resample(argc - 1, argv + 1);
    if (!strcmp(sub, "info")) return cmd_info(argc - 1, argv + 1);
    return cli_usage_error(CMD, "unknown subcommand '%s' (procedural, synthetic, resample, info)",
                           sub);
}
