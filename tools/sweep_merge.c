/* trav sweep merge: the N parts of `trav sweep --part I/N` joined into one
 * map (tools/sweep_cli.h). */
#include "cli.h"
#include "cli_opts.h"
#include "sweep_cli.h"
#include "sweep_tiles.h"

#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CMD "sweep"

static const char merge_usage[] =
    "usage: trav sweep merge [--cog] [--co NAME=VALUE ...] [--quiet] -o MAPS.tif\n"
    "                        PART_0.tif PART_1.tif ...\n"
    "\n"
    "Joins the N partial maps written by `trav sweep --part I/N` (any order, all\n"
    "N of them) into one GeoTIFF, identical to a sweep in one process.  The parts\n"
    "must come from the same sweep (grid, bands, tile size are checked).  The\n"
    "merged map carries part 0's provenance metadata (TRAV_SWEEP_COMMAND: its\n"
    "command line) and TRAV_COMMAND, this merge's.\n"
    "\n";
static const char merge_usage_tail[] =
    "\n"
    "Exit status: 0 ok, 1 failure (missing or mismatched part, ...), 2 bad command line.\n";

static int same_geo(const raster_georef *a, const raster_georef *b)
{
    return a->grid.nx == b->grid.nx && a->grid.ny == b->grid.ny &&
           a->grid.cell_m == b->grid.cell_m && a->grid.x0_m == b->grid.x0_m &&
           a->grid.y0_m == b->grid.y0_m && strcmp(a->crs_wkt, b->crs_wkt) == 0;
}

/* The command line of `trav sweep merge`. */
typedef struct {
    const char *outp, *dump;
    const char *co[MAX_CO + 1];
    int quiet, cog, nco;
    char **files; /* the parts, nparts of them */
    int nparts;
} merge_opts;

static int merge_co(const cli_arg *a, void *vo)
{
    merge_opts *o = vo;
    return sweep_add_co(a->cmd, o->co, &o->nco, a->value) ? CLI_USAGE : 0;
}

static void merge_help(void);

/* The options, in the order of --help. */
#define CLI_OPTS_OF merge_opts
static const cli_opt MERGE_OPTS[] = {
    {CLI_FLAG("cog", 0, cog, 1, "write a Cloud-Optimized GeoTIFF (overviews; GDAL's COG driver)")},
    {CLI_CUSTOM("co", 0, merge_co, "NAME=VALUE",
                "a GDAL creation option (repeatable): of the GTiff driver, or\n"
                "with --cog of the COG driver")},
    {CLI_STRING("output", 'o', outp, "MAPS.tif", NULL)},
    {CLI_FLAG("quiet", 'q', quiet, 1, NULL)},
    {CLI_STRING("dump-raw", 0, dump, "F", NULL)},
    {CLI_HELP('h')},
    {CLI_END},
};
#undef CLI_OPTS_OF

static void merge_help(void)
{
    fputs(merge_usage, stdout);
    cli_opts_help(stdout, MERGE_OPTS, 19, 0);
    fputs(merge_usage_tail, stdout);
}

/* The options into *o and the checks that need no file: 0 to go on, -1
 * after --help, else the exit status (a usage error, or CLI_FAIL for an
 * output that cannot be written). */
static int parse_merge_opts(int argc, char **argv, merge_opts *o)
{
    static const cli_cmd cmd = {CMD " merge", NULL, MERGE_OPTS, merge_help, 0};
    memset(o, 0, sizeof *o);
    int rc = cli_opts_parse(&cmd, argc, argv, o);
    if (rc)
        return rc;
    if (!o->outp)
        return cli_usage_error(CMD " merge", "-o MAPS.tif is required");
    o->nparts = argc - optind;
    if (o->nparts < 1)
        return cli_usage_error(CMD " merge", "no part files given");
    if (o->nparts > 1000000)
        return cli_usage_error(CMD " merge", "too many part files");
    {
        trav_error e0;
        if (raster_check_creation_options(o->cog, o->co, &e0) != TRAV_OK)
            return cli_usage_error(CMD " merge", "%s", e0.msg);
    }
    o->files = argv + optind;
    if (cli_check_output("-o", o->outp, (const char *const *)o->files, (size_t)o->nparts) !=
            CLI_OK ||
        (o->dump && cli_check_output("--dump-raw", o->dump, (const char *const *)o->files,
                                     (size_t)o->nparts) != CLI_OK))
        return CLI_FAIL;
    return 0;
}

/* What the parts must agree on, taken from the first file given. */
typedef struct {
    raster_georef g0;
    long N, T;           /* parts, tile size */
    int nb;              /* bands */
    const char *tf0, *of0, *tn0, *on0; /* its terrain and options: fingerprints, names */
    int unchecked;       /* a part without fingerprints */
} merge_set;

/* Part k's grid, part count, tile size and bands against the first file's
 * (k == 0: records them).  CLI_OK, or CLI_FAIL after printing the error. */
static int check_part_layout(const merge_opts *o, int k, raster_src **src,
                             const raster_georef *g, long pi, long pn, long t, merge_set *ms)
{
    char **files = o->files;
    if (k == 0) {
        ms->g0 = *g;
        ms->N = pn;
        ms->T = t;
        ms->nb = raster_src_nbands(src[0]);
        if (ms->N != o->nparts)
            return cli_error("%s is part %ld of %ld, but %d part file%s given: all %ld are needed",
                             files[k], pi, pn, o->nparts, o->nparts == 1 ? " is" : "s are", pn);
    } else if (pn != ms->N || t != ms->T || !same_geo(g, &ms->g0) ||
               raster_src_nbands(src[k]) != ms->nb) {
        return cli_error("%s does not belong to the same sweep as %s (parts %ld vs %ld, tile size "
                         "%ld vs %ld, %d vs %d bands, or another grid/CRS)",
                         files[k], files[0], pn, ms->N, t, ms->T, raster_src_nbands(src[k]),
                         ms->nb);
    } else {
        for (int b = 1; b <= ms->nb; b++)
            if (strcmp(raster_src_band_desc(src[k], b), raster_src_band_desc(src[0], b)))
                return cli_error("%s: band %d is '%s', in %s it is '%s': not the same sweep",
                                 files[k], b, raster_src_band_desc(src[k], b), files[0],
                                 raster_src_band_desc(src[0], b));
    }
    return CLI_OK;
}

/* Part k's terrain and options fingerprints against the first file's (k ==
 * 0: records them).  CLI_OK, or CLI_FAIL after printing the error. */
static int check_part_origin(const merge_opts *o, int k, raster_src *s, merge_set *ms)
{
    char **files = o->files;
    const char *tf = raster_src_meta(s, "TERRAIN_FINGERPRINT", "TRAV_SWEEP");
    const char *of = raster_src_meta(s, "OPTIONS_FINGERPRINT", "TRAV_SWEEP");
    const char *tn = raster_src_meta(s, "TERRAIN", "TRAV_SWEEP");
    const char *on = raster_src_meta(s, "OPTIONS", "TRAV_SWEEP");
    tf = tf ? tf : "";
    of = of ? of : "";
    if (k == 0) {
        ms->tf0 = tf;
        ms->of0 = of;
        ms->tn0 = tn ? tn : "?";
        ms->on0 = on ? on : "?";
    } else if (strcmp(tf, ms->tf0) != 0) {
        return cli_error("%s was computed on another terrain than %s: terrain fingerprint %s "
                         "(%s) vs %s (%s); all parts must sweep the same DEM (and band)",
                         files[k], files[0], *tf ? tf : "none", tn ? tn : "?",
                         *ms->tf0 ? ms->tf0 : "none", ms->tn0);
    } else if (strcmp(of, ms->of0) != 0) {
        return cli_error("%s was computed with other options than %s: '%s' vs '%s'; give every "
                         "part the same options",
                         files[k], files[0], on ? on : "?", ms->on0);
    }
    if (!*tf || !*of)
        ms->unchecked = 1;
    return CLI_OK;
}

/* Open every part into src[] and check that they make one sweep; owner[i]
 * is part i's file.  CLI_OK, or CLI_FAIL after printing the error. */
static int open_parts(const merge_opts *o, raster_src **src, raster_src **owner, merge_set *ms)
{
    trav_error err;
    char **files = o->files;
    for (int k = 0; k < o->nparts; k++) {
        raster_georef g;
        if (raster_src_open(files[k], &src[k], &g, &err) != TRAV_OK)
            return cli_error("%s", err.msg);
        const char *mp = raster_src_meta(src[k], "PART", "TRAV_SWEEP");
        const char *mt = raster_src_meta(src[k], "TILE_SIZE", "TRAV_SWEEP");
        long pi, pn, t;
        trav_error e2;
        if (!mp || !mt || sweep_parse_part(mp, &pi, &pn, &e2) != 0 ||
            cli_parse_int("TILE_SIZE", mt, 1, SWEEP_TILE_MAX, &t) != 0)
            return cli_error("%s: not a partial map of `trav sweep --part` (no TRAV_SWEEP PART / "
                             "TILE_SIZE metadata)",
                             files[k]);
        if (check_part_layout(o, k, src, &g, pi, pn, t, ms) != CLI_OK ||
            check_part_origin(o, k, src[k], ms) != CLI_OK)
            return CLI_FAIL;
        if (owner[pi])
            return cli_error("%s: part %ld/%ld given twice", files[k], pi, pn);
        owner[pi] = src[k];
    }
    return CLI_OK;
}

/* Provenance: part 0's, its command as TRAV_SWEEP_COMMAND; TRAV_VERSION and
 * TRAV_COMMAND (this merge's) are added by the writer. */
static void merge_provenance(raster_src *part0, long N, kvlist *prov)
{
    const char *const *pm = raster_src_meta_list(part0, NULL);
    for (size_t k = 0; pm && pm[k]; k++) {
        const char *kv = pm[k];
        if (!strncmp(kv, "TRAV_COMMAND=", 13))
            kv_add(prov, "TRAV_SWEEP_COMMAND", "%s", kv + 13);
        else if (!strncmp(kv, "TRAV_VERSION=", 13)) {
            if (strcmp(kv + 13, trav_version()) != 0)
                kv_add(prov, "TRAV_SWEEP_VERSION", "%s", kv + 13);
        } else if (!strncmp(kv, "TRAV_", 5) && strchr(kv, '=') &&
                   strchr(kv, '=') - kv < 128) {
            char key[128];
            size_t kl = (size_t)(strchr(kv, '=') - kv);
            memcpy(key, kv, kl);
            key[kl] = 0;
            kv_add(prov, key, "%s", kv + kl + 1);
        }
    }
    kv_add(prov, "TRAV_PARTS", "%ld", N);
}

/* Every tile from its part's file into dst (and raw, when not NULL), through
 * buf; on an error or an interruption restores the signals (old) and prints
 * it.  CLI_OK or CLI_FAIL. */
static int copy_tiles(const merge_set *ms, const sweep_tiling *tl, raster_src **owner,
                      raster_dst *dst, raw_out *raw, float *buf, const struct sigaction old[2])
{
    trav_error err;
    const int64_t T = ms->T, gnx = ms->g0.grid.nx, gny = ms->g0.grid.ny;
    const int64_t ntiles = sweep_tiling_count(tl);
    for (int64_t k = 0; k < ntiles; k++) {
        if (cli_stop) {
            cli_signals_restore(old);
            return interrupted_error();
        }
        int64_t i0 = (k % tl->ntx) * T, j0 = (k / tl->ntx) * T;
        int64_t nx = gnx - i0 < T ? gnx - i0 : T;
        int64_t ny = gny - j0 < T ? gny - j0 : T;
        raster_src *s = owner[k % ms->N];
        for (int b = 1; b <= ms->nb; b++) {
            if (raster_src_read(s, b, i0, j0, nx, ny, buf, &err) != TRAV_OK ||
                raster_dst_write(dst, b, i0, j0, nx, ny, buf, &err) != TRAV_OK) {
                cli_signals_restore(old);
                return cli_error("%s", err.msg);
            }
            if (raw && raw_write(raw, b - 1, i0, j0, nx, ny, buf) != CLI_OK) {
                cli_signals_restore(old);
                return CLI_FAIL;
            }
        }
    }
    return CLI_OK;
}

int sweep_merge(int argc, char **argv)
{
    merge_opts mo;
    int rc = parse_merge_opts(argc, argv, &mo);
    if (rc)
        return rc < 0 ? CLI_OK : rc;
    const int nparts = mo.nparts;
    raster_src **src = calloc((size_t)nparts, sizeof *src);
    raster_src **owner = calloc((size_t)nparts, sizeof *owner);
    float *buf = NULL;
    raster_dst *dst = NULL;
    raw_out raw;
    memset(&raw, 0, sizeof raw);
    raw.fd = -1;
    int raw_ok = 0;
    rc = CLI_FAIL;
    kvlist prov = {NULL, 0, 0, 0};
    merge_set ms = {.tf0 = "", .of0 = "", .tn0 = "?", .on0 = "?"};
    trav_error err;
    if (!src || !owner) {
        cli_error("out of memory");
        goto done;
    }
    if (open_parts(&mo, src, owner, &ms) != CLI_OK)
        goto done;
    if (ms.unchecked)
        cli_warn("the parts carry no terrain or options fingerprint (written by an older trav): "
                 "merge cannot check that they come from the same terrain and options");
    const raster_georef *g0 = &ms.g0;
    const long T = ms.T;
    const int nb = ms.nb;
    sweep_tiling tl;
    if (sweep_tiling_init(&tl, &g0->grid, &g0->grid, T, &err) != TRAV_OK) {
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
    merge_provenance(owner[0], ms.N, &prov);
    if (prov.oom) {
        free(desc);
        cli_error("out of memory");
        goto done;
    }
    raster_dst_opts o = {block_for_tile(T), 0, NULL, NULL, (const char *const *)prov.v, mo.cog,
                         mo.nco ? mo.co : NULL, cli_stop_requested, NULL};
    int st = raster_dst_create(mo.outp, g0, nb, desc, 1, NAN, &o, &dst, &err);
    free(desc);
    if (st != TRAV_OK) {
        cli_error("%s", err.msg);
        goto done;
    }
    if (mo.dump) {
        if (raw_open(&raw, mo.dump, g0->grid.nx, g0->grid.ny, nb) != CLI_OK)
            goto done;
        raw_ok = 1;
    }
    int64_t tx = T < g0->grid.nx ? T : g0->grid.nx, ty = T < g0->grid.ny ? T : g0->grid.ny;
    if (!(buf = malloc((size_t)tx * (size_t)ty * sizeof *buf))) {
        cli_error("out of memory");
        goto done;
    }
    struct sigaction old[2];
    cli_signals_install(old);
    const int64_t ntiles = sweep_tiling_count(&tl);
    double t0 = cli_now();
    if (copy_tiles(&ms, &tl, owner, dst, raw_ok ? &raw : NULL, buf, old) != CLI_OK)
        goto done;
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
    if (!mo.quiet)
        fprintf(stderr, "trav sweep merge: %d parts, %lld tiles of %ld points, %lld x %lld x %d "
                "bands in %.2f s -> %s\n",
                nparts, (long long)ntiles, T, (long long)g0->grid.nx, (long long)g0->grid.ny, nb,
                cli_now() - t0, mo.outp);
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
