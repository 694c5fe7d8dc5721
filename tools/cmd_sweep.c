/* trav sweep: traversability maps -- the network over a terrain. */
#include "cli.h"
#include "maps.h"
#include "raster.h"
#include "sweep_resume.h"
#include "sweep_tiles.h"

#include <trav/cnn.h>
#include <trav/sweep.h>

#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#define CMD "sweep"

static const char usage_text[] =
    "usage: trav sweep --terrain DEM.tif [--weights W.trvw] [--speed 1.3[,V2...]]\n"
    "                  [--headings 8 | --heading-deg A[,B...]] [--spacing 1.0]\n"
    "                  [--region XMIN,XMAX,YMIN,YMAX | --region-edges ...] [--tap]\n"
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
    "\n"
    "  --terrain DEM.tif   heightmap: any GDAL raster, north-up, heights in metres\n"
    "                      in a projected CRS in metres (checks: docs/inputs.md)\n"
    "  --band N            band of the DEM (a DEM with several bands needs it)\n"
    "  --nodata refuse     (default) nodata/NaN cells in the DEM are an error\n"
    "  --nodata mask       holes are allowed: every point whose 10 x 5 m patch\n"
    "                      touches a hole is nodata (NaN) in the maps (for that\n"
    "                      heading), the rest is computed as usual\n"
    "  --weights W.trvw    network weights: a file, or a NAME in the weights\n"
    "                      directories; default $TRAV_WEIGHTS, else\n"
    "                      trav-default.trvw from ./weights/, BIN/../share/libtrav/\n"
    "                      weights/, @SHARE@/weights/\n"
    "  --speed V[,V...]    target speeds in m/s (1.3); outside the trained range\n"
    "                      the network extrapolates and a warning is printed\n"
    "  --headings N        N headings k * 360/N deg (8: 0, 45, ..., 315)\n"
    "  --heading-deg LIST  explicit headings in degrees\n"
    "                      (headings: 0 = east, counter-clockwise, 90 = north)\n"
    "  --spacing S         point spacing in metres (1.0): the pixel centres of an\n"
    "                      S-metre raster over the terrain, the grid `trav sim truth`\n"
    "                      uses, so maps and ground truth align\n"
    "  --region X0,X1,Y0,Y1  only this part of the terrain, in map coordinates (m),\n"
    "                      inside the DEM's pixel centres (`trav terrain info`'s\n"
    "                      extent_m); the maps' pixel edges start at X0 and Y1\n"
    "  --region-edges X0,X1,Y0,Y1  the same in pixel-edge bounds, as gdalinfo and\n"
    "                      rasterio report them (clipped to the pixel centres)\n"
    "  --tap               align the maps' pixel edges to multiples of the spacing\n"
    "                      (like gdalwarp -tap; the grid shrinks to fit inside)\n"
    "  --threads N         OpenMP threads (0 = all)\n"
    "  --raw               do not clamp outputs to [0, 1]\n"
    "  --uncertainty       also write a standard-deviation band per map (\"L_std\n"
    "                      h=45deg v=1.30\"): the spread of the deep ensemble the\n"
    "                      weights record (ensemble.members, next to them), scaled\n"
    "                      so that +-2 std covers 90 % of the validation records;\n"
    "                      untiled sweeps only (docs/uncertainty.md)\n"
    "  --ensemble W2,W3    the other networks of the ensemble, as files\n"
    "  --exact             sample every patch on its own (the reference path, as\n"
    "                      trav_patch_sample and the Python API do)\n"
    "  --snap              rotated-grid sampling for every heading: each point is\n"
    "                      evaluated at the nearest pose of its heading's grid of\n"
    "                      patch cells (at most 0.078 m along and across the\n"
    "                      heading): faster sampling, an approximation (error in\n"
    "                      docs/sweeps.md)\n"
    "                      Default: rotated-grid sampling only where it is exact\n"
    "                      (headings k * 90 deg with a spacing a multiple of\n"
    "                      0.15625 m, e.g. 0.625, 1.25, 2.5 m; outputs within 1e-5\n"
    "                      of --exact), per-patch sampling elsewhere.  The network\n"
    "                      always runs per patch (docs/sweeps.md says why).\n"
    "  -q, --quiet         no progress or summary on stderr (warnings still)\n"
    "  --verbose           per-tile details and the peak memory on stderr\n"
    "  -o MAPS.tif         output\n"
    "  --cog               write a Cloud-Optimized GeoTIFF (GDAL's COG driver:\n"
    "                      overviews by averaging, 512 x 512 blocks, DEFLATE)\n"
    "  --co NAME=VALUE     a GDAL creation option (repeatable), over trav's\n"
    "                      defaults: of the GTiff driver (e.g. COMPRESS=ZSTD), or\n"
    "                      with --cog of the COG driver (e.g. BLOCKSIZE=256)\n"
    "  --info              print what the weights file records and exit\n"
    "  --info MAPS.tif     print a map's layout (blocks, compression, overviews)\n"
    "                      and its provenance metadata, and exit\n"
    "\n"
    "Rasters larger than memory (see docs/sweeps.md):\n"
    "  --tile-size N       points per tile side (default: the whole grid when it\n"
    "                      fits --max-memory-mb, else the largest multiple of 256\n"
    "                      that does); each tile reads only its DEM window plus a\n"
    "                      5.6 m halo.  The maps are bit-identical to an untiled\n"
    "                      sweep (a warning says when the spacing or georeference\n"
    "                      cannot guarantee it).  Multiples of 256 keep the\n"
    "                      output's blocks aligned.\n"
    "  --max-memory-mb M   memory budget for the automatic tile size (2048)\n"
    "  --part I/N          compute only the tiles with index % N == I (row-major,\n"
    "                      from 0) into a partial MAPS.tif (the other tiles empty);\n"
    "                      `trav sweep merge` joins the N parts.  Give every part\n"
    "                      the same options (and --tile-size); merge checks the\n"
    "                      terrain's and the options' fingerprints.  --cog goes\n"
    "                      to merge, which writes the final file (--co to both).\n"
    "  --resume            with --part: when MAPS.tif already holds this part of\n"
    "                      this sweep (same terrain, options, tiles, version) and\n"
    "                      its tiles read back, skip it (exit 0); else compute it\n"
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

/* The help text, with the compiled-in share directory in place of @SHARE@. */
static void print_usage(void)
{
    const char *at = strstr(usage_text, "@SHARE@");
    if (!at) {
        fputs(usage_text, stdout);
        return;
    }
    fwrite(usage_text, 1, (size_t)(at - usage_text), stdout);
    fputs(cli_share_dir(), stdout);
    fputs(at + 7, stdout);
}

/* "A,B,C": every element a number (an empty one, as in "1,,2", is an error). */
static int parse_list(const char *flag, const char *s, double lo, double hi, double *out,
                      int max, int *n)
{
    char buf[2048];
    if (strlen(s) >= sizeof buf)
        return cli_usage_error(CMD, "%s: list too long", flag), -1;
    strcpy(buf, s);
    *n = 0;
    char *t = buf;
    for (;;) {
        char *comma = strchr(t, ',');
        if (comma)
            *comma = 0;
        if (!*t)
            return cli_usage_error(CMD, "%s '%s': empty element (%s)", flag, s,
                                   *n == 0 && !comma ? "no value" : "two commas, or a comma at "
                                                                    "an end"),
                   -1;
        if (*n >= max)
            return cli_usage_error(CMD, "%s: at most %d values", flag, max), -1;
        if (cli_parse_double(flag, t, lo, hi, &out[*n]) != 0)
            return -1;
        (*n)++;
        if (!comma)
            break;
        t = comma + 1;
    }
    return 0;
}

/* ---- provenance: "KEY=VALUE" metadata items, NULL-terminated ------------- */
typedef struct {
    char **v;
    size_t n, cap;
    int oom;
} kvlist;

static void kv_add(kvlist *l, const char *key, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void kv_add(kvlist *l, const char *key, const char *fmt, ...)
{
    if (l->oom)
        return;
    if (l->n + 2 > l->cap) {
        size_t nc = l->cap ? 2 * l->cap : 32;
        char **nv = realloc(l->v, nc * sizeof *nv);
        if (!nv) {
            l->oom = 1;
            return;
        }
        l->v = nv;
        l->cap = nc;
    }
    va_list ap;
    va_start(ap, fmt);
    int len = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    size_t kl = strlen(key);
    char *e = len >= 0 ? malloc(kl + 2 + (size_t)len) : NULL;
    if (!e) {
        l->oom = 1;
        return;
    }
    memcpy(e, key, kl);
    e[kl] = '=';
    va_start(ap, fmt);
    vsnprintf(e + kl + 1, (size_t)len + 1, fmt, ap);
    va_end(ap);
    l->v[l->n++] = e;
    l->v[l->n] = NULL;
}

static void kv_free(kvlist *l)
{
    for (size_t k = 0; k < l->n; k++)
        free(l->v[k]);
    free(l->v);
    memset(l, 0, sizeof *l);
}

/* The weights: file, SHA-256 of its bytes, and what it records about its
 * training (every train.* key, arch and exporter) as TRAV_WEIGHTS_<KEY>
 * (upper case, '.' -> '_': train.git_commit -> TRAV_WEIGHTS_TRAIN_GIT_COMMIT). */
static void prov_weights(kvlist *l, const char *wpath, const char *sha, const trav_cnn *cnn)
{
    kv_add(l, "TRAV_WEIGHTS", "%s", wpath);
    kv_add(l, "TRAV_WEIGHTS_SHA256", "%s", sha);
    trav_cnn_info in;
    trav_cnn_get_info(cnn, &in);
    size_t n = trav_cnn_meta_count(cnn);
    for (size_t i = 0; i < n; i++) {
        const char *k = trav_cnn_meta_key(cnn, i), *sv;
        if (!k || !(strncmp(k, "train.", 6) == 0 || !strcmp(k, "arch") || !strcmp(k, "exporter")))
            continue;
        char name[128] = "TRAV_WEIGHTS_";
        size_t u = strlen(name);
        for (const char *p = k; *p && u + 1 < sizeof name; p++)
            name[u++] = (*p >= 'a' && *p <= 'z') ? (char)(*p - 'a' + 'A')
                        : ((*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9')) ? *p : '_';
        name[u] = 0;
        double d;
        if (trav_cnn_meta_str(cnn, k, &sv) == TRAV_OK)
            kv_add(l, name, "%s", sv);
        else if (trav_cnn_meta_f64(cnn, k, &d) == TRAV_OK)
            kv_add(l, name, "%.10g", d);
        else if (!strcmp(k, "train.val_mae"))
            kv_add(l, name, "%.6g,%.6g,%.6g", in.val_mae[0], in.val_mae[1], in.val_mae[2]);
    }
}

/* "--co NAME=VALUE" options, at most MAX_CO. */
#define MAX_CO 64
static int add_co(const char *cmd, const char **co, int *nco, const char *arg)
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

/* SIGINT / SIGTERM (tools/cli_signal.c): stop at the next task, remove the
 * temporary output; raster_dst_opts.stop (the COG copy) polls it too. */
static int interrupted_error(void)
{
    return cli_error("interrupted by %s: no output written",
                     cli_stop == SIGTERM ? "SIGTERM" : "SIGINT");
}

typedef struct {
    int tty;
    int last;
} progress_state;

static int progress_cb(double done, double total, void *ud)
{
    progress_state *ps = ud;
    int pct = total > 0 ? (int)(100.0 * done / total) : 100;
    if (ps && ps->tty && pct != ps->last) {
        fprintf(stderr, "\rtrav sweep: %3d%%", pct);
        if (pct == 100)
            fputc('\n', stderr);
        fflush(stderr);
        ps->last = pct;
    }
    return cli_stop != 0;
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


/* ---- raw dump (--dump-raw, for bit-exact comparisons) --------------------
 * The output as float32, band-major [band][row][col], native (little-endian)
 * order, NaN where the maps are nodata: exactly the floats the sweep
 * computed.  Written in place at its full size (sparse), renamed at the end. */
typedef struct {
    int fd;
    char *path, *tmp;
    int64_t nx, ny;
    int nbands;
} raw_out;

static int raw_open(raw_out *r, const char *path, int64_t nx, int64_t ny, int nbands)
{
    memset(r, 0, sizeof *r);
    r->fd = -1;
    size_t n = strlen(path) + 16;
    r->path = strdup(path);
    r->tmp = malloc(n);
    if (!r->path || !r->tmp)
        return cli_error("out of memory");
    snprintf(r->tmp, n, "%s.tmp.XXXXXX", path);
    r->fd = mkstemp(r->tmp);
    if (r->fd < 0)
        return cli_error("%s: cannot create a file there: %s", path, strerror(errno));
    r->nx = nx;
    r->ny = ny;
    r->nbands = nbands;
    if (ftruncate(r->fd, (off_t)(nx * ny * nbands * (int64_t)sizeof(float))) != 0)
        return cli_error("%s: %s", path, strerror(errno));
    return CLI_OK;
}

/* One band's window buf[ny * nx] at (i0, j0). */
static int raw_write(raw_out *r, int band, int64_t i0, int64_t j0, int64_t nx, int64_t ny,
                     const float *buf)
{
    for (int64_t j = 0; j < ny; j++) {
        off_t off = (off_t)((((int64_t)band * r->ny + j0 + j) * r->nx + i0) * (int64_t)sizeof(float));
        size_t len = (size_t)nx * sizeof(float);
        const char *p = (const char *)(buf + j * nx);
        while (len > 0) {
            ssize_t w = pwrite(r->fd, p, len, off);
            if (w < 0 && errno == EINTR)
                continue;
            if (w <= 0)
                return cli_error("%s: write failed: %s", r->path, strerror(errno));
            p += w;
            off += w;
            len -= (size_t)w;
        }
    }
    return CLI_OK;
}

static int raw_finish(raw_out *r, int ok)
{
    int rc = CLI_OK;
    if (r->fd >= 0) {
        if (close(r->fd) != 0 && ok)
            rc = cli_error("%s: %s", r->path, strerror(errno));
        r->fd = -1;
        if (ok && rc == CLI_OK) {
            mode_t um = umask(0);
            umask(um);
            chmod(r->tmp, 0666 & ~um);
            if (rename(r->tmp, r->path) != 0)
                rc = cli_error("%s: cannot rename the temporary file: %s", r->path,
                               strerror(errno));
        }
        if (!ok || rc != CLI_OK)
            unlink(r->tmp);
    }
    free(r->path);
    free(r->tmp);
    r->path = r->tmp = NULL;
    return rc;
}

/* ---- memory ---------------------------------------------------------------- */

#define MB (1024.0 * 1024.0)
/* Network workspaces and patch buffers: about 1.5 MB per thread (sweep.h);
 * a fixed allowance for 16 threads keeps the automatic tile size the same on
 * every machine, so that the parts of a cluster job agree. */
#define WS_ALLOWANCE (16 * 2.0e6)

static double peak_rss_mb(void)
{
    struct rusage ru;
    if (getrusage(RUSAGE_SELF, &ru) != 0)
        return 0;
    return (double)ru.ru_maxrss / 1024.0; /* Linux: kilobytes */
}

static double cache_bytes_for(double budget)
{
    double c = budget / 8;
    return c < 32 * MB ? 32 * MB : (c > 512 * MB ? 512 * MB : c);
}

/* GeoTIFF block side for tiles of T points: aligned with the tiles when
 * possible, so that every block is written once, whole. */
static int block_for_tile(int64_t T)
{
    if (T % 256 == 0)
        return 256;
    if (T % 16 == 0 && T <= 1024)
        return (int)T;
    return 256;
}

/* ---- the sweep's setup ------------------------------------------------------ */

typedef struct {
    const char *terrain, *outp, *dump_raw;
    long band;
    int nspeeds;
    const double *speeds;
    int quiet, verbose;
    long tile;          /* 0 = automatic */
    double budget;      /* bytes */
    long part_i, part_n; /* part_n = 0: no --part */
    int nodata_mask;     /* --nodata mask */
    const char *meta_terrain, *meta_tfp, *meta_options, *meta_ofp; /* parts' fingerprints */
    const char *const *prov; /* provenance metadata (default domain) */
    int cog;                 /* --cog */
    const char *const *co;   /* --co NAME=VALUE ..., NULL-terminated */
    const trav_cnn *const *members; /* --uncertainty: the ensemble (members[0] = the main network) */
    int n_members;                  /* 0 = no uncertainty bands */
    const double *std_scale;        /* calibration of the spread, per measure */
} sweep_cfg;

static const char meas_names[3] = {'L', 'E', 'A'};

/* Band descriptions (tools/maps.h): nbands maps bands in the sweep's order
 * [speed][heading][measure], then, with_std, the same again as "_std" bands. */
static char **make_descs(const trav_sweep_params *sp, const double *speeds, size_t nbands,
                         int with_std)
{
    size_t total = with_std ? 2 * nbands : nbands;
    char **desc = calloc(total, sizeof *desc);
    if (!desc)
        return NULL;
    for (size_t bb = 0; bb < total; bb++) {
        size_t b = bb % nbands;
        size_t s = b / (3 * (size_t)sp->n_headings), h = (b / 3) % (size_t)sp->n_headings;
        double deg = trav_sweep_heading(sp, (int)h) * (180.0 / CLI_PI);
        desc[bb] = malloc(64);
        if (!desc[bb]) {
            for (size_t k = 0; k < bb; k++)
                free(desc[k]);
            free(desc);
            return NULL;
        }
        maps_band_format(desc[bb], 64, meas_names[b % 3], bb >= nbands, deg, speeds[s]);
    }
    return desc;
}

static void print_summary(const sweep_cfg *c, const trav_grid *pts, const trav_sweep_params *sp,
                          double seconds, size_t n_eval, size_t n_invalid, size_t n_masked,
                          const char *extra)
{
    if (c->quiet)
        return;
    char masked[96] = "";
    if (c->nodata_mask)
        snprintf(masked, sizeof masked, ", %zu masked: patch touches a DEM hole", n_masked);
    fprintf(stderr,
            "trav sweep: %lld x %lld points x %d headings x %d speeds in %.2f s "
            "(%zu poses evaluated, %zu nodata: patch leaves the terrain%s) -> %s%s\n",
            (long long)pts->nx, (long long)pts->ny, sp->n_headings, c->nspeeds, seconds, n_eval,
            n_invalid, masked, c->outp, extra ? extra : "");
}

/* ---- --nodata mask ----------------------------------------------------------
 * The DEM's holes were filled with a finite height (raster_dem_read); here
 * every pose whose patch depends on a hole node becomes NaN in all bands of
 * its heading.  "Depends" is decided by the library itself: the patch of an
 * indicator heightmap (1 at holes, 0 elsewhere) sampled with the same
 * function and the same arithmetic as the network's input is non-zero
 * exactly where a hole node has a non-zero bilinear weight; the pose's own
 * cell (the height the patch is taken relative to) is checked directly.  So
 * the masks of a tiled sweep are the untiled sweep's, like the maps.  A block
 * count of the holes skips the points that no hole is near. */
#define MASK_BLOCK 16
#define MASK_CHUNK 512 /* poses sampled at once; >= TRAV_SWEEP_MAX_HEADINGS */

typedef struct {
    const trav_hmap *ind;
    const trav_sweep_params *sp;
    size_t plane;
    float *out;
    trav_pose poses[MASK_CHUNK];
    size_t where[MASK_CHUNK]; /* point index */
    int head[MASK_CHUNK];
    uint8_t valid[MASK_CHUNK];
    float *buf;
    int nq;
    size_t masked;
} mask_ctx;

static void mask_pose(mask_ctx *m, size_t q, int h)
{
    const size_t nh = (size_t)m->sp->n_headings;
    for (size_t s = 0; s < m->sp->n_speeds; s++) {
        float *o = m->out + ((s * nh + (size_t)h) * 3) * m->plane + q;
        m->masked += s == 0 && !isnan(o[0]);
        o[0] = o[m->plane] = o[2 * m->plane] = NAN;
    }
}

static int mask_flush(mask_ctx *m, trav_error *err)
{
    if (m->nq == 0)
        return TRAV_OK;
    int st = trav_patch_sample_batch(m->ind, m->poses, (size_t)m->nq, m->buf, m->valid, NULL,
                                     m->sp->n_threads, err);
    if (st != TRAV_OK)
        return st;
    for (int q = 0; q < m->nq; q++) {
        if (!m->valid[q])
            continue; /* the patch leaves the terrain: nodata already */
        const float *pt = m->buf + (size_t)q * TRAV_PATCH_SIZE;
        int touch = 0;
        for (int k = 0; k < TRAV_PATCH_SIZE && !touch; k++)
            touch = pt[k] != 0.0f;
        if (touch)
            mask_pose(m, m->where[q], m->head[q]);
    }
    m->nq = 0;
    return TRAV_OK;
}

static int mask_holes(const trav_hmap *hm, const uint8_t *holes, const trav_grid *pts,
                      const trav_sweep_params *sp, float *out, size_t *n_masked, trav_error *err)
{
    const trav_grid *g = trav_hmap_grid(hm);
    const int64_t nx = g->nx, ny = g->ny;
    const int64_t bnx = (nx + MASK_BLOCK - 1) / MASK_BLOCK, bny = (ny + MASK_BLOCK - 1) / MASK_BLOCK;
    trav_hmap *ind = NULL;
    uint32_t *bc = calloc((size_t)bnx * (size_t)bny, sizeof *bc);
    mask_ctx *m = calloc(1, sizeof *m);
    float *buf = malloc((size_t)MASK_CHUNK * TRAV_PATCH_SIZE * sizeof *buf);
    int st = TRAV_OK;
    if (!bc || !m || !buf) {
        st = trav_error_set(err, TRAV_E_NOMEM, "out of memory for the hole mask");
        goto done;
    }
    if ((st = trav_hmap_create(g, NULL, &ind, err)) != TRAV_OK)
        goto done;
    float *iz = trav_hmap_data_mut(ind);
    for (int64_t j = 0; j < ny; j++)
        for (int64_t i = 0; i < nx; i++) {
            size_t k = (size_t)(j * nx + i);
            iz[k] = holes[k] ? 1.0f : 0.0f;
            if (holes[k])
                bc[(size_t)((j / MASK_BLOCK) * bnx + i / MASK_BLOCK)]++;
        }
    m->ind = ind;
    m->sp = sp;
    m->plane = (size_t)pts->nx * (size_t)pts->ny;
    m->out = out;
    m->buf = buf;
    const int nh = sp->n_headings;
    const double inv = 1.0 / g->cell_m;
    /* the nodes a patch can read lie within its half diagonal plus a cell,
     * in rows and in columns, of the pose */
    const int64_t R = (int64_t)ceil(TRAV_PATCH_HALF_DIAG_M * inv) + 2;
    for (int64_t pj = 0; pj < pts->ny; pj++)
        for (int64_t pi = 0; pi < pts->nx; pi++) {
            const double x = pts->x0_m + (double)pi * pts->cell_m;
            const double y = pts->y0_m - (double)pj * pts->cell_m;
            const double u = (x - g->x0_m) * inv, v = (g->y0_m - y) * inv;
            int64_t i0 = (int64_t)floor(u) - R, i1 = (int64_t)floor(u) + R;
            int64_t j0 = (int64_t)floor(v) - R, j1 = (int64_t)floor(v) + R;
            i0 = i0 < 0 ? 0 : i0;
            j0 = j0 < 0 ? 0 : j0;
            i1 = i1 > nx - 1 ? nx - 1 : i1;
            j1 = j1 > ny - 1 ? ny - 1 : j1;
            int near = 0;
            for (int64_t bj = j0 / MASK_BLOCK; !near && bj <= j1 / MASK_BLOCK; bj++)
                for (int64_t bi = i0 / MASK_BLOCK; !near && bi <= i1 / MASK_BLOCK; bi++)
                    near = bc[(size_t)(bj * bnx + bi)] != 0;
            if (!near)
                continue;
            const size_t q = (size_t)pj * (size_t)pts->nx + (size_t)pi;
            /* the pose's own cell: the height the patch is relative to */
            double uc = u < 0 ? 0 : (u > (double)(nx - 1) ? (double)(nx - 1) : u);
            double vc = v < 0 ? 0 : (v > (double)(ny - 1) ? (double)(ny - 1) : v);
            int64_t ci = (int64_t)floor(uc), cj = (int64_t)floor(vc);
            int centre = 0;
            for (int64_t dj = 0; dj < 2; dj++)
                for (int64_t di = 0; di < 2; di++) {
                    int64_t a = ci + di > nx - 1 ? nx - 1 : ci + di;
                    int64_t b = cj + dj > ny - 1 ? ny - 1 : cj + dj;
                    centre |= holes[(size_t)(b * nx + a)];
                }
            if (centre) {
                for (int h = 0; h < nh; h++)
                    mask_pose(m, q, h);
                continue;
            }
            if (m->nq + nh > MASK_CHUNK && (st = mask_flush(m, err)) != TRAV_OK)
                goto done;
            for (int h = 0; h < nh; h++) {
                m->poses[m->nq] = (trav_pose){x, y, trav_sweep_heading(sp, h)};
                m->where[m->nq] = q;
                m->head[m->nq] = h;
                m->nq++;
            }
        }
    if ((st = mask_flush(m, err)) != TRAV_OK)
        goto done;
    if (n_masked)
        *n_masked += m->masked;
done:
    trav_hmap_destroy(ind);
    free(bc);
    free(m);
    free(buf);
    return st;
}

/* The whole terrain in memory, one sweep, one write (the untiled sweep). */
static int run_single(const sweep_cfg *c, const trav_cnn *cnn, raster_src *src,
                      const raster_georef *geo, const trav_grid *pts_replica,
                      const double region[4], int have_region, double spacing,
                      trav_sweep_params *sp, char **desc, size_t nbands)
{
    trav_error err;
    trav_hmap *hm = NULL;
    float *maps = NULL;
    uint8_t *holes = NULL;
    size_t n_masked = 0;
    int rc = CLI_FAIL;
    if (raster_dem_read(src, 0, 0, geo->grid.nx, geo->grid.ny, &hm,
                        c->nodata_mask ? &holes : NULL, NULL, &err) != TRAV_OK) {
        cli_error("%s", err.msg);
        goto done;
    }
    trav_grid pts;
    trav_status st = have_region ? trav_sweep_region(hm, region[0], region[1], region[2],
                                                     region[3], spacing, &pts, &err)
                                 : trav_hmap_sample_grid(hm, spacing, &pts, &err);
    if (st != TRAV_OK) {
        cli_error("%s: %s", c->terrain, err.msg);
        goto done;
    }
    if (memcmp(&pts, pts_replica, sizeof pts) != 0) { /* sweep_tiles.c drifted from lib/ */
        cli_error("internal: the tiled point grid (%lld x %lld at %.17g, %.17g) differs from "
                  "the library's (%lld x %lld at %.17g, %.17g)",
                  (long long)pts_replica->nx, (long long)pts_replica->ny, pts_replica->x0_m,
                  pts_replica->y0_m, (long long)pts.nx, (long long)pts.ny, pts.x0_m, pts.y0_m);
        goto done;
    }
    size_t n = trav_sweep_out_size(&pts, sp);
    if (n == 0 || n > ((size_t)16 << 30) / sizeof(float)) {
        cli_error("%s: %lld x %lld points x %d headings x %d speeds is too large for one raster "
                  "in memory (use --tile-size, --spacing or --region)",
                  c->terrain, (long long)pts.nx, (long long)pts.ny, sp->n_headings, c->nspeeds);
        goto done;
    }
    /* with --uncertainty the standard-deviation bands follow the maps in one buffer */
    const size_t n_all = c->n_members ? 2 * n : n;
    if (!(maps = malloc(n_all * sizeof(float)))) {
        cli_error("out of memory for %zu map values (use --tile-size)", n_all);
        goto done;
    }
    progress_state ps = {isatty(2) && !c->quiet, -1};
    sp->progress = progress_cb;
    sp->progress_ud = &ps;
    trav_sweep_stats stats;
    if (trav_sweep_run(cnn, hm, &pts, sp, maps, n, &stats, &err) != TRAV_OK) {
        if (cli_stop)
            interrupted_error();
        else
            cli_error("%s", err.msg);
        goto done;
    }
    if (c->n_members) {
        trav_sweep_stats ss;
        if (trav_sweep_run_spread(c->members, c->n_members, hm, &pts, sp, c->std_scale, maps + n, n,
                                  &ss, &err) != TRAV_OK) {
            if (cli_stop)
                interrupted_error();
            else
                cli_error("%s", err.msg);
            goto done;
        }
        stats.seconds += ss.seconds;
    }
    if (holes && mask_holes(hm, holes, &pts, sp, maps, &n_masked, &err) != TRAV_OK) {
        cli_error("%s", err.msg);
        goto done;
    }
    if (holes && c->n_members) {
        size_t dummy;
        if (mask_holes(hm, holes, &pts, sp, maps + n, &dummy, &err) != TRAV_OK) {
            cli_error("%s", err.msg);
            goto done;
        }
    }
    raster_georef og = *geo;
    og.grid = pts;
    raster_dst_opts wo = {0, 0, NULL, NULL, c->prov, c->cog, c->co, cli_stop_requested};
    double tw = cli_now();
    if (raster_write_ex(c->outp, &og, (int)nbands, maps, (const char *const *)desc, 1, NAN, &wo,
                        &err) != TRAV_OK) {
        if (cli_stop)
            interrupted_error();
        else
            cli_error("%s", err.msg);
        goto done;
    }
    if (c->verbose && !c->quiet)
        fprintf(stderr, "trav sweep: wrote %s%s in %.2f s\n", c->outp,
                c->cog ? " (Cloud-Optimized GeoTIFF, overviews)" : "", cli_now() - tw);
    if (c->dump_raw) {
        raw_out r;
        int ok = raw_open(&r, c->dump_raw, pts.nx, pts.ny, (int)nbands) == CLI_OK;
        size_t plane = (size_t)pts.nx * (size_t)pts.ny;
        for (size_t b = 0; ok && b < nbands; b++)
            ok = raw_write(&r, (int)b, 0, 0, pts.nx, pts.ny, maps + b * plane) == CLI_OK;
        if (raw_finish(&r, ok) != CLI_OK || !ok)
            goto done;
    }
    print_summary(c, &pts, sp, stats.seconds, stats.n_poses - stats.n_invalid, stats.n_invalid,
                  n_masked, NULL);
    if (c->verbose && !c->quiet)
        fprintf(stderr, "trav sweep: untiled (whole terrain in memory), peak memory %.0f MB\n",
                peak_rss_mb());
    rc = CLI_OK;
done:
    free(maps);
    free(holes);
    trav_hmap_destroy(hm);
    return rc;
}

static void fmt_eta(double s, char *buf, size_t n)
{
    if (!(s >= 0) || s > 1e8)
        snprintf(buf, n, "?");
    else if (s >= 3600)
        snprintf(buf, n, "%dh%02dm", (int)(s / 3600), (int)fmod(s / 60, 60));
    else
        snprintf(buf, n, "%dm%02ds", (int)(s / 60), (int)fmod(s, 60));
}

/* Tiles: each reads its DEM window (+ halo), is swept, and written. */
static int run_tiled(const sweep_cfg *c, const trav_cnn *cnn, raster_src *src,
                     const raster_georef *geo, const trav_grid *pts, int64_t T,
                     trav_sweep_params *sp, char **desc, size_t nbands)
{
    trav_error err;
    sweep_tiling tl;
    if (sweep_tiling_init(&tl, &geo->grid, pts, T, &err) != TRAV_OK)
        return cli_error("%s", err.msg);
    const int64_t ntiles = sweep_tiling_count(&tl);
    const long N = c->part_n ? c->part_n : 1, I = c->part_n ? c->part_i : 0;
    const double cache = cache_bytes_for(c->budget);
    raster_set_cache_max((int64_t)cache);
    const double est = sweep_tile_bytes(&geo->grid, pts, T, (int)nbands, 1, cache) +
                       WS_ALLOWANCE - 2.0e6;
    if (est > c->budget)
        cli_warn("tiles of %lld points need about %.0f MB, more than --max-memory-mb %.0f",
                 (long long)T, est / MB, c->budget / MB);
    int64_t n_pos = sweep_tiling_inexact_positions(&tl);
    if (n_pos)
        cli_warn("spacing %g m: %lld of %lld tile columns/rows cannot lay their points exactly "
                 "where the untiled sweep does (x0 + i * spacing in doubles), so those tiles may "
                 "differ from an untiled sweep in the last bits; dyadic spacings (0.25, 0.5, 1, "
                 "2 m, ...) are exact (see docs/sweeps.md)",
                 pts->cell_m, (long long)n_pos, (long long)(tl.ntx + tl.nty));
    if (c->part_n && I >= ntiles)
        cli_warn("part %ld/%ld has no tiles (the grid has %lld tiles of %lld points): its output "
                 "is empty",
                 I, N, (long long)ntiles, (long long)T);

    /* What this process computes. */
    double pts_total = 0;
    int64_t my_tiles = 0;
    for (int64_t k = I; k < ntiles; k += N) {
        int64_t tx = k % tl.ntx, ty = k / tl.ntx;
        int64_t a = pts->nx - tx * T < T ? pts->nx - tx * T : T;
        int64_t b = pts->ny - ty * T < T ? pts->ny - ty * T : T;
        pts_total += (double)a * (double)b;
        my_tiles++;
    }

    raster_georef og = *geo;
    og.grid = *pts;
    char m_part[64], m_tile[64], m_tiles[64], m_grid[160], m_terr[1100], m_tfp[64],
        m_opt[2200], m_ofp[64];
    snprintf(m_part, sizeof m_part, "PART=%ld/%ld", I, N);
    snprintf(m_tile, sizeof m_tile, "TILE_SIZE=%lld", (long long)T);
    snprintf(m_tiles, sizeof m_tiles, "TILES=%lldx%lld", (long long)tl.ntx, (long long)tl.nty);
    snprintf(m_grid, sizeof m_grid, "POINTS=%lldx%lld", (long long)pts->nx, (long long)pts->ny);
    snprintf(m_terr, sizeof m_terr, "TERRAIN=%.1000s", c->meta_terrain ? c->meta_terrain : "");
    snprintf(m_tfp, sizeof m_tfp, "TERRAIN_FINGERPRINT=%s", c->meta_tfp ? c->meta_tfp : "");
    snprintf(m_opt, sizeof m_opt, "OPTIONS=%.2100s", c->meta_options ? c->meta_options : "");
    snprintf(m_ofp, sizeof m_ofp, "OPTIONS_FINGERPRINT=%s", c->meta_ofp ? c->meta_ofp : "");
    const char *meta[] = {m_part, m_tile, m_tiles, m_grid, m_terr, m_tfp, m_opt, m_ofp, NULL};
    raster_dst_opts o = {block_for_tile(T), c->part_n != 0, c->part_n ? meta : NULL,
                         "TRAV_SWEEP", c->prov, c->cog, c->co, cli_stop_requested};
    raster_dst *dst = NULL;
    float *buf = NULL;
    raw_out raw;
    int raw_open_ok = 0, rc = CLI_FAIL;
    memset(&raw, 0, sizeof raw);
    raw.fd = -1;
    if (raster_dst_create(c->outp, &og, (int)nbands, (const char *const *)desc, 1, NAN, &o, &dst,
                          &err) != TRAV_OK)
        return cli_error("%s", err.msg);
    if (c->dump_raw) {
        if (raw_open(&raw, c->dump_raw, pts->nx, pts->ny, (int)nbands) != CLI_OK)
            goto done;
        raw_open_ok = 1;
    }
    const int64_t tx_max = T < pts->nx ? T : pts->nx, ty_max = T < pts->ny ? T : pts->ny;
    const size_t buf_len = (size_t)tx_max * (size_t)ty_max * nbands;
    if (!(buf = malloc(buf_len * sizeof *buf))) {
        cli_error("out of memory for a tile of %lld x %lld points x %zu bands (use a smaller "
                  "--tile-size)",
                  (long long)tx_max, (long long)ty_max, nbands);
        goto done;
    }
    sp->progress = progress_cb;
    sp->progress_ud = NULL; /* no percentage inside a tile; the stop flag only */
    const int tty = isatty(2);
    const double t0 = cli_now();
    double last_print = t0, pts_done = 0, sweep_s = 0, io_s = 0;
    size_t n_eval = 0, n_invalid = 0, n_masked = 0;
    int64_t n_inexact = 0, done_tiles = 0;
    double max_window = 0;
    if (c->verbose && !c->quiet)
        fprintf(stderr,
                "trav sweep: %lld x %lld points in %lld x %lld tiles of %lld (%lld for part "
                "%ld/%ld), halo %lld cells (%.2f m), memory estimate %.0f MB\n",
                (long long)pts->nx, (long long)pts->ny, (long long)tl.ntx, (long long)tl.nty,
                (long long)T, (long long)my_tiles, I, N, (long long)tl.halo_cells,
                (double)tl.halo_cells * geo->grid.cell_m, est / MB);
    for (int64_t k = I; k < ntiles; k += N) {
        if (cli_stop) {
            interrupted_error();
            goto done;
        }
        sweep_tile t;
        if (sweep_tile_plan(&tl, k, &t, &err) != TRAV_OK) {
            cli_error("%s", err.msg);
            goto done;
        }
        double ta = cli_now();
        trav_hmap *hm = NULL;
        uint8_t *holes = NULL;
        if (raster_dem_read(src, t.wi0, t.wj0, t.wnx, t.wny, &hm, c->nodata_mask ? &holes : NULL,
                            NULL, &err) != TRAV_OK) {
            cli_error("tile %lld: %s", (long long)k, err.msg);
            goto done;
        }
        double tb = cli_now();
        size_t n = trav_sweep_out_size(&t.pts, sp);
        trav_sweep_stats stats;
        trav_status st = n && n <= buf_len
                             ? trav_sweep_run(cnn, hm, &t.pts, sp, buf, buf_len, &stats, &err)
                             : trav_error_set(&err, TRAV_E_INTERNAL, "tile buffer too small");
        if (st == TRAV_OK && holes)
            st = mask_holes(hm, holes, &t.pts, sp, buf, &n_masked, &err);
        free(holes);
        trav_hmap_destroy(hm);
        if (st != TRAV_OK) {
            if (cli_stop)
                interrupted_error();
            else
                cli_error("tile %lld: %s", (long long)k, err.msg);
            goto done;
        }
        double tc = cli_now();
        const size_t plane = (size_t)t.pnx * (size_t)t.pny;
        for (size_t b = 0; b < nbands; b++) {
            if (raster_dst_write(dst, (int)b + 1, t.pi0, t.pj0, t.pnx, t.pny, buf + b * plane,
                                 &err) != TRAV_OK) {
                cli_error("%s", err.msg);
                goto done;
            }
            if (raw_open_ok &&
                raw_write(&raw, (int)b, t.pi0, t.pj0, t.pnx, t.pny, buf + b * plane) != CLI_OK)
                goto done;
        }
        double td = cli_now();
        sweep_s += tc - tb;
        io_s += (tb - ta) + (td - tc);
        n_eval += stats.n_poses - stats.n_invalid;
        n_invalid += stats.n_invalid;
        n_inexact += !t.exact;
        double wb = 4.0 * (double)t.wnx * (double)t.wny;
        max_window = wb > max_window ? wb : max_window;
        pts_done += (double)plane;
        done_tiles++;
        if (c->quiet)
            continue;
        double now = cli_now(), rate = pts_done / (now - t0 > 1e-9 ? now - t0 : 1e-9);
        char eta[32];
        fmt_eta((pts_total - pts_done) / rate, eta, sizeof eta);
        if (c->verbose)
            fprintf(stderr,
                    "trav sweep: tile %lld/%lld #%lld (points %lld..%lld x %lld..%lld, DEM window "
                    "%lld x %lld at %lld,%lld%s): read %.2f s, sweep %.2f s, write %.2f s; "
                    "%.0f points/s, ETA %s\n",
                    (long long)done_tiles, (long long)my_tiles, (long long)k, (long long)t.pi0,
                    (long long)(t.pi0 + t.pnx - 1), (long long)t.pj0,
                    (long long)(t.pj0 + t.pny - 1), (long long)t.wnx, (long long)t.wny,
                    (long long)t.wi0, (long long)t.wj0, t.exact ? "" : ", inexact", tb - ta,
                    tc - tb, td - tc, rate, eta);
        else if (tty || now - last_print >= 10.0 || done_tiles == my_tiles) {
            fprintf(stderr, "%strav sweep: tile %lld/%lld (%3.0f%%), %.0f points/s, ETA %s%s",
                    tty ? "\r" : "", (long long)done_tiles, (long long)my_tiles,
                    100.0 * pts_done / (pts_total > 0 ? pts_total : 1), rate, eta,
                    tty ? (done_tiles == my_tiles ? "   \n" : "   ") : "\n");
            fflush(stderr);
            last_print = now;
        }
    }
    double tf = cli_now();
    if (raster_dst_finish(dst, &err) != TRAV_OK) {
        dst = NULL;
        if (cli_stop)
            interrupted_error();
        else
            cli_error("%s", err.msg);
        goto done;
    }
    dst = NULL;
    io_s += cli_now() - tf;
    if (c->verbose && !c->quiet && c->cog)
        fprintf(stderr, "trav sweep: closed and copied to a Cloud-Optimized GeoTIFF (overviews) "
                "in %.2f s\n", cli_now() - tf);
    if (raw_open_ok) {
        raw_open_ok = 0;
        if (raw_finish(&raw, 1) != CLI_OK)
            goto done;
    }
    if (n_inexact)
        cli_warn("%lld tile(s) could not reproduce the untiled sweep's grid coordinates exactly "
                 "(georeference not exactly representable); their values may differ from an "
                 "untiled sweep in the last bits (see docs/sweeps.md)",
                 (long long)n_inexact);
    char extra[160];
    if (c->part_n)
        snprintf(extra, sizeof extra, " (part %ld/%ld: %lld of %lld tiles of %lld points)", I, N,
                 (long long)my_tiles, (long long)ntiles, (long long)T);
    else
        snprintf(extra, sizeof extra, " (%lld tiles of %lld points)", (long long)ntiles,
                 (long long)T);
    print_summary(c, pts, sp, cli_now() - t0, n_eval, n_invalid, n_masked, extra);
    if (c->verbose && !c->quiet)
        fprintf(stderr,
                "trav sweep: sweep %.2f s, DEM reads + writes %.2f s; largest DEM window "
                "%.1f MB, output tile %.1f MB, GDAL cache cap %.0f MB; peak memory %.0f MB\n",
                sweep_s, io_s, max_window / MB, 4.0 * (double)buf_len / MB, cache / MB,
                peak_rss_mb());
    rc = CLI_OK;
done:
    raster_dst_abort(dst);
    if (raw_open_ok)
        raw_finish(&raw, 0);
    else if (raw.path)
        raw_finish(&raw, 0);
    free(buf);
    return rc;
}

/* ---- trav sweep merge ------------------------------------------------------- */

static const char merge_usage[] =
    "usage: trav sweep merge [--cog] [--co NAME=VALUE ...] [--quiet] -o MAPS.tif\n"
    "                        PART_0.tif PART_1.tif ...\n"
    "\n"
    "Joins the N partial maps written by `trav sweep --part I/N` (any order, all\n"
    "N of them) into one GeoTIFF, identical to a sweep in one process.  The parts\n"
    "must come from the same sweep (grid, bands, tile size are checked).  The\n"
    "merged map carries part 0's provenance metadata (TRAV_SWEEP_COMMAND: its\n"
    "command line) and TRAV_COMMAND, this merge's.\n"
    "\n"
    "  --cog            write a Cloud-Optimized GeoTIFF (overviews; GDAL's COG driver)\n"
    "  --co NAME=VALUE  a GDAL creation option (repeatable): of the GTiff driver, or\n"
    "                   with --cog of the COG driver\n"
    "\n"
    "Exit status: 0 ok, 1 failure (missing or mismatched part, ...), 2 bad command line.\n";

static int same_geo(const raster_georef *a, const raster_georef *b)
{
    return a->grid.nx == b->grid.nx && a->grid.ny == b->grid.ny &&
           a->grid.cell_m == b->grid.cell_m && a->grid.x0_m == b->grid.x0_m &&
           a->grid.y0_m == b->grid.y0_m && strcmp(a->crs_wkt, b->crs_wkt) == 0;
}

static int sweep_merge(int argc, char **argv)
{
    static const struct option lopts[] = {
        {"output", required_argument, NULL, 'o'}, {"quiet", no_argument, NULL, 'q'},
        {"dump-raw", required_argument, NULL, 'r'}, {"help", no_argument, NULL, 'h'},
        {"cog", no_argument, NULL, 'c'}, {"co", required_argument, NULL, 'C'},
        {NULL, 0, NULL, 0},
    };
    const char *outp = NULL, *dump = NULL;
    const char *co[MAX_CO + 1] = {NULL};
    int quiet = 0, c, cog = 0, nco = 0;
    optind = 0;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":o:qh", lopts, NULL)) != -1) {
        switch (c) {
        case 'o': outp = optarg; break;
        case 'q': quiet = 1; break;
        case 'r': dump = optarg; break;
        case 'c': cog = 1; break;
        case 'C':
            if (add_co(CMD " merge", co, &nco, optarg)) return CLI_USAGE;
            break;
        case 'h': fputs(merge_usage, stdout); return CLI_OK;
        case ':': return cli_usage_error(CMD " merge", "option '%s' needs a value", argv[optind - 1]);
        default: return cli_usage_error(CMD " merge", "unknown option '%s'", argv[optind - 1]);
        }
    }
    if (!outp)
        return cli_usage_error(CMD " merge", "-o MAPS.tif is required");
    int nparts = argc - optind;
    if (nparts < 1)
        return cli_usage_error(CMD " merge", "no part files given");
    if (nparts > 1000000)
        return cli_usage_error(CMD " merge", "too many part files");
    {
        trav_error e0;
        if (raster_check_creation_options(cog, co, &e0) != TRAV_OK)
            return cli_usage_error(CMD " merge", "%s", e0.msg);
    }
    char **files = argv + optind;
    raster_src **src = calloc((size_t)nparts, sizeof *src);
    raster_src **owner = calloc((size_t)nparts, sizeof *owner);
    float *buf = NULL;
    raster_dst *dst = NULL;
    raw_out raw;
    memset(&raw, 0, sizeof raw);
    raw.fd = -1;
    int rc = CLI_FAIL, raw_ok = 0;
    kvlist prov = {NULL, 0, 0, 0};
    raster_georef g0;
    long N = 0, T = 0;
    int nb = 0, unchecked = 0;
    const char *tf0 = "", *of0 = "", *tn0 = "?", *on0 = "?";
    trav_error err;
    if (!src || !owner) {
        cli_error("out of memory");
        goto done;
    }
    for (int k = 0; k < nparts; k++) {
        raster_georef g;
        if (raster_src_open(files[k], &src[k], &g, &err) != TRAV_OK) {
            cli_error("%s", err.msg);
            goto done;
        }
        const char *mp = raster_src_meta(src[k], "PART", "TRAV_SWEEP");
        const char *mt = raster_src_meta(src[k], "TILE_SIZE", "TRAV_SWEEP");
        long pi, pn, t;
        trav_error e2;
        if (!mp || !mt || sweep_parse_part(mp, &pi, &pn, &e2) != 0 ||
            cli_parse_int("TILE_SIZE", mt, 1, SWEEP_TILE_MAX, &t) != 0) {
            cli_error("%s: not a partial map of `trav sweep --part` (no TRAV_SWEEP PART / "
                      "TILE_SIZE metadata)",
                      files[k]);
            goto done;
        }
        if (k == 0) {
            g0 = g;
            N = pn;
            T = t;
            nb = raster_src_nbands(src[0]);
            if (N != nparts) {
                cli_error("%s is part %ld of %ld, but %d part file%s given: all %ld are needed",
                          files[k], pi, pn, nparts, nparts == 1 ? " is" : "s are", pn);
                goto done;
            }
        } else if (pn != N || t != T || !same_geo(&g, &g0) || raster_src_nbands(src[k]) != nb) {
            cli_error("%s does not belong to the same sweep as %s (parts %ld vs %ld, tile size "
                      "%ld vs %ld, %d vs %d bands, or another grid/CRS)",
                      files[k], files[0], pn, N, t, T, raster_src_nbands(src[k]), nb);
            goto done;
        } else {
            for (int b = 1; b <= nb; b++)
                if (strcmp(raster_src_band_desc(src[k], b), raster_src_band_desc(src[0], b))) {
                    cli_error("%s: band %d is '%s', in %s it is '%s': not the same sweep",
                              files[k], b, raster_src_band_desc(src[k], b), files[0],
                              raster_src_band_desc(src[0], b));
                    goto done;
                }
        }
        {
            const char *tf = raster_src_meta(src[k], "TERRAIN_FINGERPRINT", "TRAV_SWEEP");
            const char *of = raster_src_meta(src[k], "OPTIONS_FINGERPRINT", "TRAV_SWEEP");
            const char *tn = raster_src_meta(src[k], "TERRAIN", "TRAV_SWEEP");
            const char *on = raster_src_meta(src[k], "OPTIONS", "TRAV_SWEEP");
            tf = tf ? tf : "";
            of = of ? of : "";
            if (k == 0) {
                tf0 = tf;
                of0 = of;
                tn0 = tn ? tn : "?";
                on0 = on ? on : "?";
            } else if (strcmp(tf, tf0) != 0) {
                cli_error("%s was computed on another terrain than %s: terrain fingerprint %s "
                          "(%s) vs %s (%s); all parts must sweep the same DEM (and band)",
                          files[k], files[0], *tf ? tf : "none", tn ? tn : "?",
                          *tf0 ? tf0 : "none", tn0);
                goto done;
            } else if (strcmp(of, of0) != 0) {
                cli_error("%s was computed with other options than %s: '%s' vs '%s'; give every "
                          "part the same options",
                          files[k], files[0], on ? on : "?", on0);
                goto done;
            }
            if (!*tf || !*of)
                unchecked = 1;
        }
        if (owner[pi]) {
            cli_error("%s: part %ld/%ld given twice", files[k], pi, pn);
            goto done;
        }
        owner[pi] = src[k];
    }
    if (unchecked)
        cli_warn("the parts carry no terrain or options fingerprint (written by an older trav): "
                 "merge cannot check that they come from the same terrain and options");
    sweep_tiling tl;
    if (sweep_tiling_init(&tl, &g0.grid, &g0.grid, T, &err) != TRAV_OK) {
        cli_error("%s", err.msg);
        goto done;
    }
    const char **desc = calloc((size_t)nb, sizeof *desc);
    if (!desc) {
        cli_error("out of memory");
        goto done;
    }
    for (int b = 0; b < nb; b++)
        desc[b] = raster_src_band_desc(src[0], b + 1);
    raster_set_cache_max((int64_t)(256 * MB));
    /* Provenance: part 0's, its command as TRAV_SWEEP_COMMAND; TRAV_VERSION and
     * TRAV_COMMAND (this merge's) are added by the writer. */
    const char *const *pm = raster_src_meta_list(owner[0], NULL);
    for (size_t k = 0; pm && pm[k]; k++) {
        const char *kv = pm[k];
        if (!strncmp(kv, "TRAV_COMMAND=", 13))
            kv_add(&prov, "TRAV_SWEEP_COMMAND", "%s", kv + 13);
        else if (!strncmp(kv, "TRAV_VERSION=", 13)) {
            if (strcmp(kv + 13, trav_version()) != 0)
                kv_add(&prov, "TRAV_SWEEP_VERSION", "%s", kv + 13);
        } else if (!strncmp(kv, "TRAV_", 5) && strchr(kv, '=') &&
                   strchr(kv, '=') - kv < 128) {
            char key[128];
            size_t kl = (size_t)(strchr(kv, '=') - kv);
            memcpy(key, kv, kl);
            key[kl] = 0;
            kv_add(&prov, key, "%s", kv + kl + 1);
        }
    }
    kv_add(&prov, "TRAV_PARTS", "%ld", N);
    if (prov.oom) {
        free(desc);
        cli_error("out of memory");
        goto done;
    }
    raster_dst_opts o = {block_for_tile(T), 0, NULL, NULL, (const char *const *)prov.v, cog,
                         nco ? co : NULL, cli_stop_requested};
    int st = raster_dst_create(outp, &g0, nb, desc, 1, NAN, &o, &dst, &err);
    free(desc);
    if (st != TRAV_OK) {
        cli_error("%s", err.msg);
        goto done;
    }
    if (dump) {
        if (raw_open(&raw, dump, g0.grid.nx, g0.grid.ny, nb) != CLI_OK)
            goto done;
        raw_ok = 1;
    }
    int64_t tx = T < g0.grid.nx ? T : g0.grid.nx, ty = T < g0.grid.ny ? T : g0.grid.ny;
    if (!(buf = malloc((size_t)tx * (size_t)ty * sizeof *buf))) {
        cli_error("out of memory");
        goto done;
    }
    struct sigaction old[2];
    cli_signals_install(old);
    const int64_t ntiles = sweep_tiling_count(&tl);
    double t0 = cli_now();
    for (int64_t k = 0; k < ntiles; k++) {
        if (cli_stop) {
            cli_signals_restore(old);
            interrupted_error();
            goto done;
        }
        int64_t i0 = (k % tl.ntx) * T, j0 = (k / tl.ntx) * T;
        int64_t nx = g0.grid.nx - i0 < T ? g0.grid.nx - i0 : T;
        int64_t ny = g0.grid.ny - j0 < T ? g0.grid.ny - j0 : T;
        raster_src *s = owner[k % N];
        for (int b = 1; b <= nb; b++) {
            if (raster_src_read(s, b, i0, j0, nx, ny, buf, &err) != TRAV_OK ||
                raster_dst_write(dst, b, i0, j0, nx, ny, buf, &err) != TRAV_OK) {
                cli_signals_restore(old);
                cli_error("%s", err.msg);
                goto done;
            }
            if (raw_ok && raw_write(&raw, b - 1, i0, j0, nx, ny, buf) != CLI_OK) {
                cli_signals_restore(old);
                goto done;
            }
        }
    }
    st = raster_dst_finish(dst, &err);
    dst = NULL;
    if (st != TRAV_OK) {
        if (cli_stop)
            interrupted_error();
        else
            cli_error("%s", err.msg);
        cli_signals_restore(old);
        goto done;
    }
    cli_signals_restore(old);
    if (raw_ok) {
        raw_ok = 0;
        if (raw_finish(&raw, 1) != CLI_OK)
            goto done;
    }
    if (!quiet)
        fprintf(stderr, "trav sweep merge: %d parts, %lld tiles of %ld points, %lld x %lld x %d "
                "bands in %.2f s -> %s\n",
                nparts, (long long)ntiles, T, (long long)g0.grid.nx, (long long)g0.grid.ny, nb,
                cli_now() - t0, outp);
    rc = CLI_OK;
done:
    raster_dst_abort(dst);
    if (raw_ok || raw.path)
        raw_finish(&raw, 0);
    for (int k = 0; src && k < nparts; k++)
        raster_src_close(src[k]);
    kv_free(&prov);
    free(src);
    free(owner);
    free(buf);
    return rc;
}

/* ---- trav sweep ---------------------------------------------------------------- */

/* The output grid: the whole terrain's, or the region's (node or pixel-edge
 * bounds), aligned to multiples of the spacing with --tap.  *use_region says
 * whether it is a region (the library's trav_grid_region) and region[] its
 * final bounds.  Errors print the coordinates in full with the CRS. */
static int sweep_points(const char *terrain, const raster_georef *geo, int have_region,
                        int edges, int tap, double region[4], int *use_region, double s,
                        trav_grid *pts)
{
    const trav_grid *g = &geo->grid;
    const double c = g->cell_m;
    const double n0 = g->x0_m, n1 = g->x0_m + (double)(g->nx - 1) * c;
    const double m0 = g->y0_m - (double)(g->ny - 1) * c, m1 = g->y0_m;
    const double e0 = n0 - 0.5 * c, e1 = n1 + 0.5 * c, f0 = m0 - 0.5 * c, f1 = m1 + 0.5 * c;
    const double tol = 1e-9 * (n1 - n0 + m1 - m0 + 1.0);
    char crs[256], ext[400];
    raster_crs_describe(geo->crs_wkt, crs, sizeof crs);
    snprintf(ext, sizeof ext,
             "its pixel centres cover [%.3f, %.3f] x [%.3f, %.3f], its pixel edges [%.3f, %.3f] "
             "x [%.3f, %.3f] (CRS: %s)",
             n0, n1, m0, m1, e0, e1, f0, f1, crs);
    double r[4] = {n0, n1, m0, m1};
    *use_region = 0;
    if (have_region) {
        memcpy(r, region, sizeof r);
        if (edges) {
            if (r[0] < e0 - tol || r[1] > e1 + tol || r[2] < f0 - tol || r[3] > f1 + tol)
                return cli_error("%s: --region-edges [%.3f, %.3f] x [%.3f, %.3f] is not inside "
                                 "the raster: %s",
                                 terrain, r[0], r[1], r[2], r[3], ext);
            /* the half cell between an edge and the first centre has no surface */
            r[0] = r[0] < n0 ? n0 : r[0];
            r[1] = r[1] > n1 ? n1 : r[1];
            r[2] = r[2] < m0 ? m0 : r[2];
            r[3] = r[3] > m1 ? m1 : r[3];
        } else if (r[0] < n0 - tol || r[1] > n1 + tol || r[2] < m0 - tol || r[3] > m1 + tol) {
            int in_edges = r[0] >= e0 - tol && r[1] <= e1 + tol && r[2] >= f0 - tol &&
                           r[3] <= f1 + tol;
            return cli_error("%s: --region [%.3f, %.3f] x [%.3f, %.3f] is not inside the "
                             "terrain: %s; --region takes pixel-centre bounds%s",
                             terrain, r[0], r[1], r[2], r[3], ext,
                             in_edges ? "; these lie within the pixel edges, as gdalinfo and "
                                        "rasterio report them: give them with --region-edges"
                                      : "");
        }
        *use_region = 1;
    }
    if (tap) {
        const double eps = 1e-9;
        r[0] = ceil(r[0] / s - eps) * s;
        r[1] = floor(r[1] / s + eps) * s;
        r[2] = ceil(r[2] / s - eps) * s;
        r[3] = floor(r[3] / s + eps) * s;
        *use_region = 1;
    }
    if (*use_region) {
        if (!(floor((r[1] - r[0]) / s) >= 1) || !(floor((r[3] - r[2]) / s) >= 1))
            return cli_error("%s: %s[%.3f, %.3f] x [%.3f, %.3f] holds no whole pixel of %g m%s; "
                             "%s",
                             terrain, tap ? "the aligned region " : "the region ", r[0], r[1],
                             r[2], r[3], s, tap ? " at multiples of the spacing" : "", ext);
        trav_error err;
        if (trav_grid_region(g, r[0], r[1], r[2], r[3], s, pts, &err) != TRAV_OK)
            return cli_error("%s: %s", terrain, err.msg);
        memcpy(region, r, sizeof r);
        return CLI_OK;
    }
    trav_error err;
    if (trav_grid_sample_grid(g, s, pts, &err) != TRAV_OK)
        return cli_error("%s: %s", terrain, err.msg);
    return CLI_OK;
}

/* CRC-32 of a file's bytes. */
static int file_crc32(const char *path, uint32_t *out)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    unsigned char buf[65536];
    uLong crc = crc32(0L, Z_NULL, 0);
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, f)) > 0)
        crc = crc32(crc, buf, (uInt)n);
    int bad = ferror(f);
    fclose(f);
    *out = (uint32_t)crc;
    return bad ? -1 : 0;
}

/* --resume: 1 when c->outp already holds this part, verified (sweep_resume.h);
 * *rc is then the exit status. */
static int resume_skip(const sweep_cfg *c, const raster_georef *geo, const trav_grid *pts,
                       int64_t T, char **desc, size_t nbands, int *rc)
{
    trav_error err;
    sweep_tiling tl;
    if (sweep_tiling_init(&tl, &geo->grid, pts, T, &err) != TRAV_OK)
        return *rc = cli_error("%s", err.msg), 1;
    raster_georef og = *geo;
    og.grid = *pts;
    sweep_part_id id = {c->part_i, c->part_n, &tl, &og, (int)nbands,
                        (const char *const *)desc, c->meta_tfp, c->meta_ofp};
    char why[1200];
    long long nread = 0;
    if (sweep_part_done(c->outp, &id, &nread, why, sizeof why)) {
        if (!c->quiet)
            fprintf(stderr, "trav sweep: %s already holds part %ld/%ld of this sweep (same "
                    "terrain, options and tiles; its %lld tile%s read back): skipped (--resume)\n",
                    c->outp, c->part_i, c->part_n, nread, nread == 1 ? "" : "s");
        *rc = CLI_OK;
        return 1;
    }
    if (why[0])
        cli_warn("--resume: %s exists but is not this sweep's part %ld/%ld: %s; computing it "
                 "again", c->outp, c->part_i, c->part_n, why);
    return 0;
}

/* --uncertainty: the ensemble of the main weights wpath.  Its members are
 * --ensemble LIST (file paths, comma-separated) or else the ensemble.members
 * the main file records (python -m libtrav.ensemble), next to it; the spread's
 * calibration is the main file's ensemble.std_scale_L/E/A (1 when it has
 * none: the raw spread, with a warning).  members[0] is the main network. */
static char member_paths[TRAV_SWEEP_MAX_MEMBERS][4096];
static int ensemble_calibrated;

static int load_ensemble(const char *wpath, trav_cnn *main_cnn, const char *list,
                         trav_cnn **members, int *n, double scale[3])
{
    trav_error err;
    members[0] = main_cnn;
    snprintf(member_paths[0], sizeof member_paths[0], "%s", wpath);
    *n = 1;
    const char *rec = NULL;
    int recorded = !list;
    if (recorded) {
        if (trav_cnn_meta_str(main_cnn, "ensemble.members", &rec) != TRAV_OK || !rec || !*rec)
            return cli_error("%s records no ensemble (no ensemble.members): give --ensemble "
                             "W2.trvw,W3.trvw,... or calibrate one with python -m "
                             "libtrav.ensemble (docs/uncertainty.md)", wpath);
        list = rec;
    }
    char dir[4096] = ".";
    const char *slash = strrchr(wpath, '/');
    if (slash)
        snprintf(dir, sizeof dir, "%.*s", (int)(slash - wpath), wpath);
    trav_cnn_info mi;
    trav_cnn_get_info(main_cnn, &mi);
    const char *p = list;
    while (*p) {
        while (*p == ' ' || *p == ',')
            p++;
        size_t k = strcspn(p, ",");
        while (k && p[k - 1] == ' ')
            k--;
        if (!k)
            break;
        if (*n >= TRAV_SWEEP_MAX_MEMBERS)
            return cli_error("--uncertainty: more than %d networks", TRAV_SWEEP_MAX_MEMBERS);
        char *dst = member_paths[*n];
        if (recorded && p[0] != '/')
            snprintf(dst, sizeof member_paths[0], "%s/%.*s", dir, (int)k, p);
        else
            snprintf(dst, sizeof member_paths[0], "%.*s", (int)k, p);
        if (trav_cnn_load(dst, &members[*n], &err) != TRAV_OK)
            return cli_error("ensemble member: %s", err.msg);
        trav_cnn_info in;
        trav_cnn_get_info(members[*n], &in);
        (*n)++;
        if (strcmp(in.arch, mi.arch) != 0 || in.n_params != mi.n_params)
            return cli_error("ensemble member %s is a %s network, %s is a %s one", dst, in.arch,
                             wpath, mi.arch);
        p += strcspn(p, ",");
    }
    if (*n < 2)
        return cli_error("--uncertainty: the ensemble of %s has no other network", wpath);
    int calibrated = 1;
    for (int m = 0; m < 3; m++) {
        char key[64];
        snprintf(key, sizeof key, "ensemble.std_scale_%c", meas_names[m]);
        double v;
        if (trav_cnn_meta_f64(main_cnn, key, &v) == TRAV_OK && isfinite(v) && v > 0)
            scale[m] = v;
        else
            calibrated = 0;
    }
    ensemble_calibrated = calibrated;
    if (!calibrated) {
        scale[0] = scale[1] = scale[2] = 1;
        cli_warn("%s has no ensemble.std_scale_* calibration: the *_std bands are the raw "
                 "spread of the %d networks (python -m libtrav.ensemble calibrates it)", wpath, *n);
    }
    return CLI_OK;
}

int cmd_sweep(int argc, char **argv)
{
    if (argc >= 2 && strcmp(argv[1], "merge") == 0)
        return sweep_merge(argc - 1, argv + 1);
    enum { O_TERRAIN = 256, O_BAND, O_WEIGHTS, O_SPEED, O_HEADINGS, O_HEADING_DEG, O_SPACING,
           O_REGION, O_THREADS, O_RAW, O_QUIET, O_INFO, O_HELP, O_TILE, O_MAXMEM, O_PART,
           O_VERBOSE, O_DUMP, O_NODATA, O_REGION_EDGES, O_TAP, O_COG, O_CO, O_RESUME, O_EXACT,
           O_SNAP, O_UNCERTAINTY, O_ENSEMBLE };
    static const struct option lopts[] = {
        {"terrain", required_argument, NULL, O_TERRAIN},
        {"band", required_argument, NULL, O_BAND},
        {"nodata", required_argument, NULL, O_NODATA},
        {"weights", required_argument, NULL, O_WEIGHTS},
        {"speed", required_argument, NULL, O_SPEED},
        {"headings", required_argument, NULL, O_HEADINGS},
        {"heading-deg", required_argument, NULL, O_HEADING_DEG},
        {"spacing", required_argument, NULL, O_SPACING},
        {"region", required_argument, NULL, O_REGION},
        {"region-edges", required_argument, NULL, O_REGION_EDGES},
        {"tap", no_argument, NULL, O_TAP},
        {"threads", required_argument, NULL, O_THREADS},
        {"raw", no_argument, NULL, O_RAW},
        {"exact", no_argument, NULL, O_EXACT},
        {"snap", no_argument, NULL, O_SNAP},
        {"uncertainty", no_argument, NULL, O_UNCERTAINTY},
        {"ensemble", required_argument, NULL, O_ENSEMBLE},
        {"quiet", no_argument, NULL, O_QUIET},
        {"verbose", no_argument, NULL, O_VERBOSE},
        {"info", no_argument, NULL, O_INFO},
        {"help", no_argument, NULL, O_HELP},
        {"tile-size", required_argument, NULL, O_TILE},
        {"max-memory-mb", required_argument, NULL, O_MAXMEM},
        {"part", required_argument, NULL, O_PART},
        {"dump-raw", required_argument, NULL, O_DUMP}, /* testing aid (docs/sweeps.md) */
        {"cog", no_argument, NULL, O_COG},
        {"co", required_argument, NULL, O_CO},
        {"resume", no_argument, NULL, O_RESUME},
        {"output", required_argument, NULL, 'o'},
        {NULL, 0, NULL, 0},
    };
    const char *terrain = NULL, *weights = NULL, *outp = NULL, *dump = NULL;
    const char *co[MAX_CO + 1] = {NULL};
    int nco = 0, cog = 0, resume = 0;
    long band = 0, nhead = 8, threads = 0, tile = 0, maxmem = 2048, part_i = 0, part_n = 0;
    double speeds[TRAV_SWEEP_MAX_SPEEDS] = {1.3}, headings_deg[TRAV_SWEEP_MAX_HEADINGS];
    int nspeeds = 1, nhdeg = 0, raw = 0, quiet = 0, verbose = 0, info = 0, have_region = 0;
    int region_edges = 0, tap = 0, nodata = RASTER_NODATA_REFUSE;
    int sampling = TRAV_SWEEP_SAMPLING_AUTO, n_sampling_opts = 0;
    int uncertainty = 0, n_members = 0;
    const char *ensemble = NULL;
    trav_cnn *members[TRAV_SWEEP_MAX_MEMBERS] = {NULL};
    double std_scale[3] = {1, 1, 1};
    double spacing = 1.0, region[4];
    optind = 0;
    opterr = 0;
    int c;
    while ((c = getopt_long(argc, argv, ":o:qh", lopts, NULL)) != -1) {
        int n;
        trav_error perr;
        switch (c) {
        case O_TERRAIN: terrain = optarg; break;
        case O_BAND:
            if (cli_parse_int("--band", optarg, 1, 65535, &band)) return CLI_USAGE;
            break;
        case O_NODATA:
            if (strcmp(optarg, "refuse") == 0)
                nodata = RASTER_NODATA_REFUSE;
            else if (strcmp(optarg, "mask") == 0)
                nodata = RASTER_NODATA_MASK;
            else
                return cli_usage_error(CMD, "--nodata '%s': give refuse (the default: holes "
                                       "in the DEM are an error) or mask (patches touching "
                                       "a hole are nodata)", optarg);
            break;
        case O_WEIGHTS: weights = optarg; break;
        case O_SPEED:
            if (parse_list("--speed", optarg, 1e-3, 100.0, speeds, TRAV_SWEEP_MAX_SPEEDS,
                           &nspeeds) ||
                check_unique("--speed", speeds, nspeeds, 0))
                return CLI_USAGE;
            break;
        case O_HEADINGS:
            if (cli_parse_int("--headings", optarg, 1, TRAV_SWEEP_MAX_HEADINGS, &nhead))
                return CLI_USAGE;
            nhdeg = 0;
            break;
        case O_HEADING_DEG:
            if (parse_list("--heading-deg", optarg, -3600.0, 3600.0, headings_deg,
                           TRAV_SWEEP_MAX_HEADINGS, &nhdeg) ||
                check_unique("--heading-deg", headings_deg, nhdeg, 1))
                return CLI_USAGE;
            break;
        case O_SPACING:
            if (cli_parse_double("--spacing", optarg, 1e-3, 1e5, &spacing)) return CLI_USAGE;
            break;
        case O_REGION:
        case O_REGION_EDGES: {
            const char *flag = c == O_REGION ? "--region" : "--region-edges";
            if (have_region && region_edges != (c == O_REGION_EDGES))
                return cli_usage_error(CMD, "give either --region or --region-edges");
            if (parse_list(flag, optarg, -1e12, 1e12, region, 4, &n)) return CLI_USAGE;
            if (n != 4)
                return cli_usage_error(CMD, "%s needs XMIN,XMAX,YMIN,YMAX (4 numbers, got %d)",
                                       flag, n);
            if (!(region[0] < region[1]) || !(region[2] < region[3]))
                return cli_usage_error(CMD, "%s %s: XMIN must be below XMAX and YMIN below "
                                       "YMAX", flag, optarg);
            have_region = 1;
            region_edges = c == O_REGION_EDGES;
            break;
        }
        case O_TAP: tap = 1; break;
        case O_THREADS:
            if (cli_parse_int("--threads", optarg, 0, 1024, &threads)) return CLI_USAGE;
            break;
        case O_TILE:
            if (cli_parse_int("--tile-size", optarg, 1, SWEEP_TILE_MAX, &tile))
                return cli_usage_error(CMD, "--tile-size is points per tile side, 1..%d",
                                       SWEEP_TILE_MAX);
            break;
        case O_MAXMEM:
            if (cli_parse_int("--max-memory-mb", optarg, 64, 1L << 24, &maxmem))
                return CLI_USAGE;
            break;
        case O_PART:
            if (sweep_parse_part(optarg, &part_i, &part_n, &perr))
                return cli_usage_error(CMD, "%s", perr.msg);
            break;
        case O_DUMP: dump = optarg; break;
        case O_COG: cog = 1; break;
        case O_RESUME: resume = 1; break;
        case O_CO:
            if (add_co(CMD, co, &nco, optarg)) return CLI_USAGE;
            break;
        case O_RAW: raw = 1; break;
        case O_EXACT: sampling = TRAV_SWEEP_SAMPLING_PATCH; n_sampling_opts++; break;
        case O_SNAP: sampling = TRAV_SWEEP_SAMPLING_SNAP; n_sampling_opts++; break;
        case O_UNCERTAINTY: uncertainty = 1; break;
        case O_ENSEMBLE: ensemble = optarg; uncertainty = 1; break;
        case 'q':
        case O_QUIET: quiet = 1; break;
        case O_VERBOSE: verbose = 1; break;
        case O_INFO: info = 1; break;
        case 'o': outp = optarg; break;
        case 'h':
        case O_HELP: print_usage(); return CLI_OK;
        case ':': return cli_usage_error(CMD, "option '%s' needs a value", argv[optind - 1]);
        default: return cli_usage_error(CMD, "unknown option '%s'", argv[optind - 1]);
        }
    }
    trav_error err;
    if (info && optind == argc - 1) { /* --info MAPS.tif */
        if (raster_print_info(argv[optind], stdout, &err) != TRAV_OK)
            return cli_error("%s", err.msg);
        return CLI_OK;
    }
    if (optind < argc)
        return cli_usage_error(CMD, "unexpected argument '%s'%s", argv[optind],
                               info ? " (--info takes one map file, or none for the weights)"
                                    : "");
    char wpath[4096];
    trav_cnn *cnn = NULL;
    if (!info) {
        if (!terrain)
            return cli_usage_error(CMD, "--terrain DEM.tif is required");
        if (!outp)
            return cli_usage_error(CMD, "-o MAPS.tif is required");
        if (dump && strcmp(dump, outp) == 0)
            return cli_usage_error(CMD, "--dump-raw and -o name the same file");
        if (n_sampling_opts > 1)
            return cli_usage_error(CMD, "give at most one of --exact and --snap");
        if (sampling == TRAV_SWEEP_SAMPLING_SNAP && tile % TRAV_SWEEP_GRID_BLOCK != 0)
            return cli_usage_error(CMD, "--snap needs a --tile-size that is a multiple of %d "
                                   "(the rotated-grid blocks must not straddle tiles)",
                                   TRAV_SWEEP_GRID_BLOCK);
        if (cog && part_n)
            return cli_usage_error(CMD, "--cog with --part: the parts are intermediate files; "
                                   "give --cog to `trav sweep merge`, which writes the final "
                                   "map");
        if (raster_check_creation_options(cog, co, &err) != TRAV_OK)
            return cli_usage_error(CMD, "%s", err.msg);
        if (resume && !part_n)
            return cli_usage_error(CMD, "--resume goes with --part I/N: it skips a part "
                                   "already written and verified");
    }
    if (cli_find_weights(weights, wpath, sizeof wpath) != 0)
        return CLI_FAIL;
    if (info) {
        if (trav_cnn_load(wpath, &cnn, &err) != TRAV_OK)
            return cli_error("%s", err.msg);
        int rc = print_info(wpath, cnn);
        trav_cnn_destroy(cnn);
        return rc;
    }

    if (trav_cnn_load(wpath, &cnn, &err) != TRAV_OK)
        return cli_error("%s", err.msg);
    if (uncertainty && load_ensemble(wpath, cnn, ensemble, members, &n_members, std_scale) != CLI_OK) {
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
    raster_dem_opts dopt = {(int)band, nodata, "--band N",
                            nodata == RASTER_NODATA_REFUSE
                                ? "or give --nodata mask to leave the points whose patch touches "
                                  "them out of the maps"
                                : NULL};
    raster_dem_info dinfo;
    if (raster_dem_open(terrain, &dopt, &src, &geo, &dinfo, &err) != TRAV_OK) {
        cli_error("%s", err.msg);
        goto done;
    }
    for (int k = 0; k < dinfo.nwarn; k++)
        cli_warn("%s", dinfo.warn[k]);
    band = dinfo.band;
    trav_grid pts;
    int use_region = 0;
    if (sweep_points(terrain, &geo, have_region, region_edges, tap, region, &use_region, spacing,
                     &pts) != CLI_OK)
        goto done;
    double head_rad[TRAV_SWEEP_MAX_HEADINGS];
    trav_sweep_params sp = trav_sweep_params_default();
    sp.n_headings = nhdeg ? nhdeg : (int)nhead;
    if (nhdeg) {
        for (int k = 0; k < nhdeg; k++)
            head_rad[k] = headings_deg[k] * (CLI_PI / 180.0);
        sp.headings_rad = head_rad;
    }
    sp.speeds_mps = speeds;
    sp.n_speeds = (size_t)nspeeds;
    sp.clamp = !raw;
    sp.n_threads = (int)threads;
    sp.sampling = sampling;
    nbands = (size_t)nspeeds * sp.n_headings * 3;
    if (!(desc = make_descs(&sp, speeds, nbands, n_members > 0))) {
        cli_error("out of memory");
        goto done;
    }
    if (n_members)
        nbands *= 2; /* the "_std" bands after the maps */
    trav_cnn_info in;
    trav_cnn_get_info(cnn, &in);
    for (int s = 0; s < nspeeds; s++)
        if (speeds[s] < in.speed_min_mps || speeds[s] > in.speed_max_mps)
            cli_warn("speed %.2f m/s is outside the range the network was trained on "
                     "(%.2f .. %.2f m/s): its predictions there are extrapolations",
                     speeds[s], in.speed_min_mps, in.speed_max_mps);

    /* A part records what it was computed from, for `trav sweep merge`. */
    char tfp[16] = "", ofp[16] = "", opts_s[2048] = "";
    const char *tname = strrchr(terrain, '/') ? strrchr(terrain, '/') + 1 : terrain;
    if (part_n) {
        uint32_t tcrc = 0, wcrc = 0;
        if (raster_dem_fingerprint(src, &tcrc, &err) != TRAV_OK) {
            cli_error("%s", err.msg);
            goto done;
        }
        if (file_crc32(wpath, &wcrc) != 0) {
            cli_error("%s: cannot read: %s", wpath, strerror(errno));
            goto done;
        }
        snprintf(tfp, sizeof tfp, "%08x", tcrc);
        size_t u = (size_t)snprintf(opts_s, sizeof opts_s,
                                    "weights=%08x band=%ld nodata=%s raw=%d spacing=%.17g speeds=",
                                    wcrc, band, nodata == RASTER_NODATA_MASK ? "mask" : "refuse",
                                    raw, spacing);
        for (int k = 0; k < nspeeds && u < sizeof opts_s; k++)
            u += (size_t)snprintf(opts_s + u, sizeof opts_s - u, "%s%.17g", k ? "," : "",
                                  speeds[k]);
        if (u < sizeof opts_s)
            u += (size_t)snprintf(opts_s + u, sizeof opts_s - u, " headings=");
        for (int k = 0; k < sp.n_headings && u < sizeof opts_s; k++)
            u += (size_t)snprintf(opts_s + u, sizeof opts_s - u, "%s%.17g", k ? "," : "",
                                  trav_sweep_heading(&sp, k));
        /* (the default sampling leaves the string as it always was) */
        if (sampling != TRAV_SWEEP_SAMPLING_AUTO && u < sizeof opts_s)
            u += (size_t)snprintf(opts_s + u, sizeof opts_s - u, " sampling=%s",
                                  sampling == TRAV_SWEEP_SAMPLING_SNAP ? "snap" : "exact");
        snprintf(ofp, sizeof ofp, "%08x",
                 (uint32_t)crc32(crc32(0L, Z_NULL, 0), (const Bytef *)opts_s,
                                 (uInt)strlen(opts_s)));
    }

    /* Provenance, in the maps' default metadata domain (docs/sweeps.md). */
    char wsha[65];
    if (raster_file_sha256(wpath, wsha) != 0) {
        cli_error("%s: cannot read: %s", wpath, strerror(errno));
        goto done;
    }
    {
        uint32_t tcrc = 0;
        char list[8192];
        size_t u = 0;
        kv_add(&prov, "TRAV_VERSION", "%s", trav_version());
        kv_add(&prov, "TRAV_PRODUCT", "traversability maps (trav sweep)");
        kv_add(&prov, "TRAV_BANDS", "for each speed, for each heading: L, E, A (band "
               "descriptions 'L h=45deg v=1.30'); NaN = nodata: the 10 x 5 m patch leaves the "
               "terrain%s", nodata == RASTER_NODATA_MASK ? " or touches a DEM hole" : "");
        kv_add(&prov, "TRAV_MEASURES", "L locomotion (1 = drives at the target speed, 0 = does "
               "not move), E energy per metre / 700 kJ/m, A peak acceleration / 100 m/s^2; "
               "each in [0, 1]%s", raw ? " (--raw: not clamped)" : "");
        for (int k = 0; k < nspeeds && u < sizeof list; k++)
            u += (size_t)snprintf(list + u, sizeof list - u, "%s%g", k ? "," : "", speeds[k]);
        kv_add(&prov, "TRAV_SPEEDS", "%s", list);
        kv_add(&prov, "TRAV_SPEED_UNIT", "m/s");
        u = 0;
        for (int k = 0; k < sp.n_headings && u < sizeof list; k++)
            u += (size_t)snprintf(list + u, sizeof list - u, "%s%g", k ? "," : "",
                                  round(trav_sweep_heading(&sp, k) *
                                        (180.0 / CLI_PI) * 1e6) / 1e6);
        kv_add(&prov, "TRAV_HEADINGS_DEG", "%s", list);
        kv_add(&prov, "TRAV_HEADING_CONVENTION", "degrees, 0 = east (+x), counter-clockwise, "
               "90 = north (+y)");
        kv_add(&prov, "TRAV_SPACING_M", "%.17g", spacing);
        kv_add(&prov, "TRAV_CLAMPED", "%s", raw ? "no" : "yes");
        kv_add(&prov, "TRAV_SAMPLING", "%s",
               sampling == TRAV_SWEEP_SAMPLING_SNAP
                   ? "snap: rotated grid, points moved to the nearest grid pose (<= 0.078 m)"
                   : sampling == TRAV_SWEEP_SAMPLING_PATCH
                         ? "exact: per-patch sampling"
                         : "auto: rotated grid where exact, per-patch elsewhere");
        kv_add(&prov, "TRAV_NODATA_MODE", "%s", nodata == RASTER_NODATA_MASK ? "mask" : "refuse");
        if (n_members) {
            size_t w = 0;
            for (int k = 0; k < n_members && w < sizeof list; k++) {
                const char *slash = strrchr(member_paths[k], '/');
                w += (size_t)snprintf(list + w, sizeof list - w, "%s%s", k ? "," : "",
                                      slash ? slash + 1 : member_paths[k]);
            }
            kv_add(&prov, "TRAV_UNCERTAINTY", "the *_std bands: sample standard deviation of %d "
                   "networks (deep ensemble) x %s", n_members,
                   ensemble_calibrated ? "the calibration scale of the main weights (+-2 std "
                                         "covers 90 % of their validation records: python -m "
                                         "libtrav.ensemble)"
                                       : "1 (not calibrated: the raw spread)");
            kv_add(&prov, "TRAV_ENSEMBLE", "%s", list);
            kv_add(&prov, "TRAV_ENSEMBLE_STD_SCALE", "%.6g,%.6g,%.6g", std_scale[0], std_scale[1],
                   std_scale[2]);
        }
        kv_add(&prov, "TRAV_TERRAIN", "%s", terrain);
        kv_add(&prov, "TRAV_TERRAIN_BAND", "%ld", band);
        if (tfp[0])
            kv_add(&prov, "TRAV_TERRAIN_FINGERPRINT", "%s", tfp);
        else if (raster_dem_fingerprint(src, &tcrc, &err) == TRAV_OK)
            kv_add(&prov, "TRAV_TERRAIN_FINGERPRINT", "%08x", tcrc);
        prov_weights(&prov, wpath, wsha, cnn);
        if (prov.oom) {
            cli_error("out of memory");
            goto done;
        }
    }
    sweep_cfg cfg = {terrain, outp, dump, band, nspeeds, speeds, quiet, verbose, tile,
                     (double)maxmem * MB, part_i, part_n, nodata == RASTER_NODATA_MASK,
                     tname, tfp, opts_s, ofp, (const char *const *)prov.v, cog,
                     nco ? co : NULL, (const trav_cnn *const *)members, n_members, std_scale};
    /* Tile size: given, or the whole grid when it fits the budget, or the
     * largest multiple of 256 (then 128, 64, 32, 16) that does. */
    int64_t T = tile;
    /* Untiled: the DEM (and its blocks in GDAL's cache while it is read),
     * the maps (and one band's copy in the writer), the workspaces. */
    const double cache = cache_bytes_for(cfg.budget);
    const double dem_bytes = 4.0 * (double)geo.grid.nx * (double)geo.grid.ny;
    const double whole = dem_bytes + (dem_bytes < cache ? dem_bytes : cache) +
                         4.0 * (double)pts.nx * (double)pts.ny * (double)(nbands + 1) +
                         WS_ALLOWANCE;
    raster_set_cache_max((int64_t)cache);
    int single = 0;
    if (T == 0) {
        int64_t side = pts.nx > pts.ny ? pts.nx : pts.ny;
        if (!part_n && whole <= cfg.budget) {
            single = 1;
        } else {
            int64_t best = 0;
            int64_t top = (side + 255) / 256 * 256;
            for (int64_t t = top; t >= 16 && !best; t = t > 256 ? t - 256 : t / 2) {
                if (part_n && (t - 1 + pts.nx) / t * ((t - 1 + pts.ny) / t) < part_n && t > 256)
                    continue; /* prefer at least one tile per part */
                if (sweep_tile_bytes(&geo.grid, &pts, t, (int)nbands, 1, cache) + WS_ALLOWANCE -
                        2.0e6 <= cfg.budget)
                    best = t;
            }
            if (!best) {
                cli_error("--max-memory-mb %ld is too small even for tiles of 16 points (the "
                          "DEM window and %zu bands); raise it",
                          maxmem, nbands);
                goto done;
            }
            T = best;
        }
    } else if (!part_n && T >= pts.nx && T >= pts.ny && whole <= cfg.budget) {
        single = 1; /* one tile holding the whole terrain: the untiled sweep */
    }
    if (n_members && !single) {
        cli_error("--uncertainty needs the maps in memory in one piece (no --tile-size, --part or "
                  "a grid above --max-memory-mb %ld): use a smaller --region or a coarser "
                  "--spacing, or raise --max-memory-mb", maxmem);
        goto done;
    }
    if (resume && resume_skip(&cfg, &geo, &pts, T, desc, nbands, &rc))
        goto done;
    if (single)
        rc = run_single(&cfg, cnn, src, &geo, &pts, region, use_region, spacing, &sp, desc,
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
