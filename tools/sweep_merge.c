/* trav sweep merge: the N parts of `trav sweep --part I/N` joined into one
 * map (tools/sweep_cli.h). */
#include "cli.h"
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

int sweep_merge(int argc, char **argv)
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
            if (sweep_add_co(CMD " merge", co, &nco, optarg)) return CLI_USAGE;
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
    if (cli_check_output("-o", outp, (const char *const *)files, (size_t)nparts) != CLI_OK ||
        (dump && cli_check_output("--dump-raw", dump, (const char *const *)files,
                                  (size_t)nparts) != CLI_OK))
        return CLI_FAIL;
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
                         nco ? co : NULL, cli_stop_requested, NULL};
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
