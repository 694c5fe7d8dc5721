/* trav terrain: procedural and synthetic terrains, resampling, information. */
#include "cli.h"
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

/* getopt_long with our own messages: returns the option or -2 after printing
 * a usage error. */
static int next_opt(int argc, char **argv, const char *sopts, const struct option *lopts,
                    const char *sub)
{
    int c = getopt_long(argc, argv, sopts, lopts, NULL);
    if (c == '?') {
        const char *a = argv[optind - 1];
        if (optopt && !(a && a[0] == '-' && a[1] == '-'))
            cli_usage_error(CMD, "%s: unknown option '-%c'", sub, optopt);
        else
            cli_usage_error(CMD, "%s: unknown option '%s'", sub, a);
        return -2;
    }
    if (c == ':') {
        cli_usage_error(CMD, "%s: option '%s' needs a value", sub, argv[optind - 1]);
        return -2;
    }
    return c;
}

static void reset_getopt(void)
{
    optind = 0; /* GNU: full re-initialisation */
    opterr = 0;
}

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

static int cmd_procedural(int argc, char **argv)
{
    static const struct option lo[] = {
        {"seed", required_argument, 0, 's'},    {"size", required_argument, 0, 'S'},
        {"cell", required_argument, 0, 'c'},    {"difficulty", required_argument, 0, 'd'},
        {"disable", required_argument, 0, 'x'}, {"only", required_argument, 0, 'O'},
        {"threads", required_argument, 0, 't'}, {"output", required_argument, 0, 'o'},
        {"help", no_argument, 0, 'h'},          {0, 0, 0, 0}};
    trav_terrain_params p = trav_terrain_params_default();
    const char *out = NULL;
    int have_seed = 0, have_disable = 0, have_only = 0;
    unsigned on = 0xffu;
    long lv;
    int c;
    reset_getopt();
    while ((c = next_opt(argc, argv, ":o:h", lo, "procedural")) != -1) {
        switch (c) {
        case 's':
            if (parse_u64("--seed", optarg, &p.seed)) return CLI_USAGE;
            have_seed = 1;
            break;
        case 'S':
            if (cli_parse_double("--size", optarg, 1e-6, 1e9, &p.size_m)) return CLI_USAGE;
            break;
        case 'c':
            if (cli_parse_double("--cell", optarg, 1e-6, 1e4, &p.cell_m)) return CLI_USAGE;
            break;
        case 'd':
            if (!strcmp(optarg, "auto"))
                p.difficulty = TRAV_TERRAIN_DIFFICULTY_AUTO;
            else if (cli_parse_double("--difficulty", optarg, 0.0, 1.0, &p.difficulty))
                return CLI_USAGE;
            break;
        case 'x': {
            unsigned m;
            if (parse_features("--disable", optarg, &m)) return CLI_USAGE;
            on &= ~m;
            have_disable = 1;
            break;
        }
        case 'O':
            if (parse_features("--only", optarg, &on)) return CLI_USAGE;
            have_only = 1;
            break;
        case 't':
            if (cli_parse_int("--threads", optarg, 0, 4096, &lv)) return CLI_USAGE;
            p.n_threads = (int)lv;
            break;
        case 'o': out = optarg; break;
        case 'h': usage(stdout); return CLI_OK;
        default: return CLI_USAGE;
        }
    }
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
    int rc = write_hmap(out, hm, NULL, &tw);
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

enum { O_DEG = 1, O_HEIGHT = 2, O_WIDTH = 4, O_RADIUS = 8, O_DEPTH = 16, O_SMOOTH = 32,
       O_ANGLE = 64, O_CENTER = 128 };

static int cmd_synthetic(int argc, char **argv)
{
    static const struct option lo[] = {
        {"deg", required_argument, 0, 'D'},    {"height", required_argument, 0, 'H'},
        {"width", required_argument, 0, 'W'},  {"radius", required_argument, 0, 'R'},
        {"depth", required_argument, 0, 'P'},  {"smooth", required_argument, 0, 'M'},
        {"angle", required_argument, 0, 'A'},  {"center", required_argument, 0, 'C'},
        {"centre", required_argument, 0, 'C'}, {"size", required_argument, 0, 'S'},
        {"cell", required_argument, 0, 'c'},   {"output", required_argument, 0, 'o'},
        {"help", no_argument, 0, 'h'},         {0, 0, 0, 0}};
    static const struct {
        int bit;
        const char *flag;
        unsigned kinds; /* bit per trav_synth_kind */
    } applies[] = {
        {O_DEG, "--deg", 1u << TRAV_SYNTH_INCLINE},
        {O_HEIGHT, "--height", 1u << TRAV_SYNTH_HILL | 1u << TRAV_SYNTH_STEP},
        {O_WIDTH, "--width", 1u << TRAV_SYNTH_HILL | 1u << TRAV_SYNTH_DITCH},
        {O_RADIUS, "--radius", 1u << TRAV_SYNTH_DITCH},
        {O_DEPTH, "--depth", 1u << TRAV_SYNTH_DITCH},
        {O_SMOOTH, "--smooth", 1u << TRAV_SYNTH_STEP},
        {O_ANGLE, "--angle", 1u << TRAV_SYNTH_INCLINE | 1u << TRAV_SYNTH_STEP},
        {O_CENTER, "--center", 0x1eu},
    };
    double deg = 0, height = 0, width = 0, radius = 0, depth = 0, smooth = 0, angle = 0;
    double cx = 0, cy = 0, size = 50.0, cell = 0.05;
    unsigned given = 0;
    const char *out = NULL;
    int c;
    reset_getopt();
    while ((c = next_opt(argc, argv, ":o:h", lo, "synthetic")) != -1) {
        switch (c) {
        case 'D':
            if (cli_parse_double("--deg", optarg, -89.9, 89.9, &deg)) return CLI_USAGE;
            given |= O_DEG;
            break;
        case 'H':
            if (cli_parse_double("--height", optarg, -1e4, 1e4, &height)) return CLI_USAGE;
            given |= O_HEIGHT;
            break;
        case 'W':
            if (cli_parse_double("--width", optarg, 1e-6, 1e6, &width)) return CLI_USAGE;
            given |= O_WIDTH;
            break;
        case 'R':
            if (cli_parse_double("--radius", optarg, 0.0, 1e6, &radius)) return CLI_USAGE;
            given |= O_RADIUS;
            break;
        case 'P':
            if (cli_parse_double("--depth", optarg, -1e4, 1e4, &depth)) return CLI_USAGE;
            given |= O_DEPTH;
            break;
        case 'M':
            if (cli_parse_double("--smooth", optarg, 0.0, 1e6, &smooth)) return CLI_USAGE;
            given |= O_SMOOTH;
            break;
        case 'A':
            if (cli_parse_double("--angle", optarg, -3600.0, 3600.0, &angle)) return CLI_USAGE;
            given |= O_ANGLE;
            break;
        case 'C':
            if (cli_parse_xy("--center", optarg, &cx, &cy)) return CLI_USAGE;
            given |= O_CENTER;
            break;
        case 'S':
            if (cli_parse_double("--size", optarg, 1e-6, 1e9, &size)) return CLI_USAGE;
            break;
        case 'c':
            if (cli_parse_double("--cell", optarg, 1e-6, 1e4, &cell)) return CLI_USAGE;
            break;
        case 'o': out = optarg; break;
        case 'h': usage(stdout); return CLI_OK;
        default: return CLI_USAGE;
        }
    }
    if (optind >= argc)
        return cli_usage_error(CMD, "synthetic: KIND is missing (flat, incline, hill, ditch, step)");
    if (optind + 1 < argc)
        return cli_usage_error(CMD, "synthetic: unexpected argument '%s'", argv[optind + 1]);
    trav_error err;
    trav_synth_kind kind;
    if (trav_synth_kind_parse(argv[optind], &kind, &err) != TRAV_OK)
        return cli_usage_error(CMD, "synthetic: %s", err.msg);
    for (size_t k = 0; k < sizeof applies / sizeof applies[0]; k++)
        if ((given & applies[k].bit) && !(applies[k].kinds & (1u << kind)))
            return cli_usage_error(CMD, "synthetic: %s does not apply to %s", applies[k].flag,
                                   trav_synth_kind_name(kind));
    if (!out)
        return cli_usage_error(CMD, "synthetic: -o OUTPUT.tif is required");
    if (cli_check_output("-o", out, NULL, 0) != CLI_OK)
        return CLI_FAIL;

    trav_synth_params p = trav_synth_params_default(kind);
    p.size_m = size;
    p.cell_m = cell;
    if (given & O_DEG) p.incline_deg = deg;
    if (given & O_HEIGHT) p.height_m = height;
    if (given & O_WIDTH) p.width_m = width;
    if (given & O_RADIUS) p.radius_m = radius;
    if (given & O_DEPTH) p.depth_m = depth;
    if (given & O_SMOOTH) p.smooth_m = smooth;
    if (given & O_ANGLE) p.azimuth_rad = angle * (CLI_PI / 180.0);
    trav_hmap *hm;
    double t0 = cli_now();
    if (given & O_CENTER) {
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
    int rc = write_hmap(out, hm, NULL, &tw);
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

static int cmd_resample(int argc, char **argv)
{
    static const struct option lo[] = {
        {"cell", required_argument, 0, 'c'}, {"coarse", no_argument, 0, 'C'},
        {"band", required_argument, 0, 'b'}, {"output", required_argument, 0, 'o'},
        {"help", no_argument, 0, 'h'},       {0, 0, 0, 0}};
    double cell = 0.0;
    int have_cell = 0, coarse = 0;
    long band = 1;
    const char *out = NULL;
    int c;
    reset_getopt();
    while ((c = next_opt(argc, argv, ":o:h", lo, "resample")) != -1) {
        switch (c) {
        case 'c':
            if (cli_parse_double("--cell", optarg, 1e-6, 1e4, &cell)) return CLI_USAGE;
            have_cell = 1;
            break;
        case 'C': coarse = 1; break;
        case 'b':
            if (cli_parse_int("--band", optarg, 1, 65535, &band)) return CLI_USAGE;
            break;
        case 'o': out = optarg; break;
        case 'h': usage(stdout); return CLI_OK;
        default: return CLI_USAGE;
        }
    }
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
    int rc = write_hmap(out, dst, &geo, &tw);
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

static int cmd_info(int argc, char **argv)
{
    static const struct option lo[] = {
        {"band", required_argument, 0, 'b'}, {"help", no_argument, 0, 'h'}, {0, 0, 0, 0}};
    long band = 1;
    int c;
    reset_getopt();
    while ((c = next_opt(argc, argv, ":h", lo, "info")) != -1) {
        switch (c) {
        case 'b':
            if (cli_parse_int("--band", optarg, 1, 65535, &band)) return CLI_USAGE;
            break;
        case 'h': usage(stdout); return CLI_OK;
        default: return CLI_USAGE;
        }
    }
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
