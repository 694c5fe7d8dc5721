/* trav sweep: the work -- the output grid, the untiled sweep (the whole
 * terrain in memory), the tiled sweep (rasters larger than memory, --part) and
 * --resume (tools/sweep_cli.h). */
#include "cli.h"
#include "sweep_cli.h"
#include "sweep_resume.h"
#include "sweep_tiles.h"

#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

/* SIGINT / SIGTERM (tools/cli_signal.c): stop at the next task, remove the
 * temporary output; raster_dst_opts.stop (the COG copy) polls it too. */
int interrupted_error(void)
{
    return cli_error("interrupted by %s: no output written",
                     cli_stop == SIGTERM ? "SIGTERM" : "SIGINT");
}

static void fmt_eta(double s, char *buf, size_t n);

/* Progress of an untiled sweep: the library reports tasks (blocks of
 * points); shown as the share of the maps' points done, their rate and the
 * time left: one overwritten line on a terminal (at most 4 a second), in a
 * log a line at most every 10 s, and the last. */
typedef struct {
    int show, tty, finished;
    double t0, last_print, points; /* points: of the whole run (map points x poses) */
} progress_state;

static int progress_cb(double done, double total, void *ud)
{
    progress_state *ps = ud;
    if (ps && ps->show && !ps->finished && total > 0) {
        double now = cli_now(), el = now - ps->t0, f = done / total;
        int last = ps->finished = done >= total;
        if (last || now - ps->last_print >= (ps->tty ? 0.25 : 10.0)) {
            char eta[32];
            fmt_eta(f > 0 && el > 0 ? el * (1.0 - f) / f : -1, eta, sizeof eta);
            fprintf(stderr, "%strav sweep: %3.0f%%, %.0f points/s, ETA %s%s", ps->tty ? "\r" : "",
                    100.0 * f, el > 0 ? f * ps->points / el : 0.0, eta,
                    ps->tty ? (last ? "   \n" : "   ") : "\n");
            fflush(stderr);
            ps->last_print = now;
        }
    }
    return cli_stop != 0;
}

static double peak_rss_mb(void)
{
    struct rusage ru;
    if (getrusage(RUSAGE_SELF, &ru) != 0)
        return 0;
    return (double)ru.ru_maxrss / 1024.0; /* Linux: kilobytes */
}

double cache_bytes_for(double budget)
{
    double c = budget / 8;
    return c < 32 * MB ? 32 * MB : (c > 512 * MB ? 512 * MB : c);
}

int block_for_tile(int64_t T)
{
    if (T % 256 == 0)
        return 256;
    if (T % 16 == 0 && T <= 1024)
        return (int)T;
    return 256;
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

/* The output grid: the whole terrain's, or the region's (node or pixel-edge
 * bounds), aligned to multiples of the spacing with --tap.  *use_region says
 * whether it is a region (the library's trav_grid_region) and region[] its
 * final bounds.  Errors print the coordinates in full with the CRS. */
int sweep_points(const char *terrain, const raster_georef *geo, int have_region,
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
        trav_grid_tap_bounds(r, s);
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

/* --resume: 1 when c->outp already holds this part, verified (sweep_resume.h);
 * *rc is then the exit status. */
int resume_skip(const sweep_cfg *c, const raster_georef *geo, const trav_grid *pts,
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

/* The whole terrain in memory, one sweep, one write (the untiled sweep). */
int run_single(const sweep_cfg *c, const trav_cnn *cnn, raster_src *src,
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
    trav_status st = have_region ? trav_hmap_region(hm, region[0], region[1], region[2],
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
    progress_state ps = {!c->quiet, isatty(2), 0, cli_now(), cli_now(), (double)pts.nx * (double)pts.ny};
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
        /* members[0] is the main network: its maps are already in maps[0, n) */
        if (trav_sweep_run_spread(c->members, c->n_members, hm, &pts, sp, c->std_scale, maps,
                                  maps + n, n, &ss, &err) != TRAV_OK) {
            if (cli_stop)
                interrupted_error();
            else
                cli_error("%s", err.msg);
            goto done;
        }
        stats.seconds += ss.seconds;
    }
    if (holes && mask_holes(hm, holes, &pts, NULL, sp, maps, &n_masked, &err) != TRAV_OK) {
        cli_error("%s", err.msg);
        goto done;
    }
    if (holes && c->n_members) {
        size_t dummy;
        if (mask_holes(hm, holes, &pts, NULL, sp, maps + n, &dummy, &err) != TRAV_OK) {
            cli_error("%s", err.msg);
            goto done;
        }
    }
    raster_georef og = *geo;
    og.grid = pts;
    raster_dst_opts wo = {0, 0, NULL, NULL, c->prov, c->cog, c->co, cli_stop_requested, NULL};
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
    char how[96] = "";
    if (stats.n_dense)
        snprintf(how, sizeof how, "; %zu poses with shared convolutions", stats.n_dense);
    print_summary(c, &pts, sp, stats.seconds, stats.n_poses - stats.n_invalid, stats.n_invalid,
                  n_masked, how);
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

/* The points of the tiles this process computes (k = I, I + N, ...) and how
 * many tiles they are. */
static double my_points(const sweep_tiling *tl, const trav_grid *pts, int64_t T, long I, long N,
                        int64_t *my_tiles)
{
    const int64_t ntiles = sweep_tiling_count(tl);
    double pts_total = 0;
    *my_tiles = 0;
    for (int64_t k = I; k < ntiles; k += N) {
        int64_t tx = k % tl->ntx, ty = k / tl->ntx;
        int64_t a = pts->nx - tx * T < T ? pts->nx - tx * T : T;
        int64_t b = pts->ny - ty * T < T ? pts->ny - ty * T : T;
        pts_total += (double)a * (double)b;
        (*my_tiles)++;
    }
    return pts_total;
}

/* What a part records in the "TRAV_SWEEP" metadata domain, for `trav sweep
 * merge` and --resume; list[] is the NULL-terminated items. */
typedef struct {
    char part[64], tile[64], tiles[64], grid[160], terr[1100], tfp[64], opt[2200], ofp[64];
    const char *list[9];
} part_meta;

static void part_meta_fill(part_meta *m, const sweep_cfg *c, long I, long N, int64_t T,
                           const sweep_tiling *tl, const trav_grid *pts)
{
    snprintf(m->part, sizeof m->part, "PART=%ld/%ld", I, N);
    snprintf(m->tile, sizeof m->tile, "TILE_SIZE=%lld", (long long)T);
    snprintf(m->tiles, sizeof m->tiles, "TILES=%lldx%lld", (long long)tl->ntx,
             (long long)tl->nty);
    snprintf(m->grid, sizeof m->grid, "POINTS=%lldx%lld", (long long)pts->nx,
             (long long)pts->ny);
    snprintf(m->terr, sizeof m->terr, "TERRAIN=%.1000s", c->meta_terrain ? c->meta_terrain : "");
    snprintf(m->tfp, sizeof m->tfp, "TERRAIN_FINGERPRINT=%s", c->meta_tfp ? c->meta_tfp : "");
    snprintf(m->opt, sizeof m->opt, "OPTIONS=%.2100s", c->meta_options ? c->meta_options : "");
    snprintf(m->ofp, sizeof m->ofp, "OPTIONS_FINGERPRINT=%s", c->meta_ofp ? c->meta_ofp : "");
    const char *items[] = {m->part, m->tile, m->tiles, m->grid, m->terr, m->tfp, m->opt, m->ofp,
                           NULL};
    memcpy(m->list, items, sizeof items);
}

/* The running totals of a tiled sweep. */
typedef struct {
    double pts_done, sweep_s, io_s, max_window;
    size_t n_eval, n_invalid, n_masked;
    int64_t done_tiles;
} tile_tally;

/* The work of one tile, read in a shared buffer. */
typedef struct {
    const sweep_cfg *c;
    const trav_cnn *cnn;
    raster_src *src;
    const trav_grid *pts;
    trav_sweep_params *sp;
    size_t nbands;
    float *buf;
    size_t buf_len;
    raster_dst *dst;
    raw_out *raw; /* NULL: no --dump-raw */
} tile_job;

/* Tile k: its DEM window read, swept, masked and written; *t its plan and
 * tm[4] the clock at the read, the sweep, the write and the end.  CLI_OK,
 * or CLI_FAIL after printing the error. */
static int sweep_one_tile(const tile_job *j, const sweep_tiling *tl, int64_t k, sweep_tile *t,
                          double tm[4], tile_tally *tt)
{
    trav_error err;
    const sweep_cfg *c = j->c;
    if (sweep_tile_plan(tl, k, t, &err) != TRAV_OK)
        return cli_error("%s", err.msg);
    tm[0] = cli_now();
    trav_hmap *hm = NULL;
    uint8_t *holes = NULL;
    /* a window of the DEM (it samples in the raster's frame) and the
     * tile's rectangle of the full grid: the untiled sweep's floats */
    if (raster_dem_read(j->src, t->win.i0, t->win.j0, t->win.nx, t->win.ny, &hm,
                        c->nodata_mask ? &holes : NULL, NULL, &err) != TRAV_OK)
        return cli_error("tile %lld: %s", (long long)k, err.msg);
    tm[1] = cli_now();
    trav_grid tg = {t->pts.nx, t->pts.ny, j->pts->cell_m, 0, 0};
    size_t n = trav_sweep_out_size(&tg, j->sp);
    trav_sweep_stats stats;
    trav_status st = n && n <= j->buf_len
                         ? trav_sweep_run_tile(j->cnn, hm, j->pts, &t->pts, j->sp, j->buf,
                                               j->buf_len, &stats, &err)
                         : trav_error_set(&err, TRAV_E_INTERNAL, "tile buffer too small");
    if (st == TRAV_OK && holes)
        st = mask_holes(hm, holes, j->pts, &t->pts, j->sp, j->buf, &tt->n_masked, &err);
    free(holes);
    trav_hmap_destroy(hm);
    if (st != TRAV_OK) {
        if (cli_stop)
            return interrupted_error();
        return cli_error("tile %lld: %s", (long long)k, err.msg);
    }
    tm[2] = cli_now();
    const trav_rect *P = &t->pts;
    const size_t plane = (size_t)P->nx * (size_t)P->ny;
    for (size_t b = 0; b < j->nbands; b++) {
        if (raster_dst_write(j->dst, (int)b + 1, P->i0, P->j0, P->nx, P->ny, j->buf + b * plane,
                             &err) != TRAV_OK)
            return cli_error("%s", err.msg);
        if (j->raw &&
            raw_write(j->raw, (int)b, P->i0, P->j0, P->nx, P->ny, j->buf + b * plane) != CLI_OK)
            return CLI_FAIL;
    }
    tm[3] = cli_now();
    tt->sweep_s += tm[2] - tm[1];
    tt->io_s += (tm[1] - tm[0]) + (tm[3] - tm[2]);
    tt->n_eval += stats.n_poses - stats.n_invalid;
    tt->n_invalid += stats.n_invalid;
    double wb = 4.0 * (double)t->win.nx * (double)t->win.ny;
    tt->max_window = wb > tt->max_window ? wb : tt->max_window;
    tt->pts_done += (double)plane;
    tt->done_tiles++;
    return CLI_OK;
}

/* Progress after tile k (t, tm[] as sweep_one_tile gives them): a line per
 * tile with --verbose, else a counter (on a terminal in place, else every
 * 10 s and at the end). */
static void tile_progress(const sweep_cfg *c, const tile_tally *tt, int64_t k,
                          const sweep_tile *t, const double tm[4], int64_t my_tiles,
                          double pts_total, double t0, int tty, double *last_print)
{
    const trav_rect *P = &t->pts;
    double now = cli_now(), rate = tt->pts_done / (now - t0 > 1e-9 ? now - t0 : 1e-9);
    char eta[32];
    fmt_eta((pts_total - tt->pts_done) / rate, eta, sizeof eta);
    if (c->verbose)
        fprintf(stderr,
                "trav sweep: tile %lld/%lld #%lld (points %lld..%lld x %lld..%lld, DEM window "
                "%lld x %lld at %lld,%lld): read %.2f s, sweep %.2f s, write %.2f s; "
                "%.0f points/s, ETA %s\n",
                (long long)tt->done_tiles, (long long)my_tiles, (long long)k, (long long)P->i0,
                (long long)(P->i0 + P->nx - 1), (long long)P->j0,
                (long long)(P->j0 + P->ny - 1), (long long)t->win.nx, (long long)t->win.ny,
                (long long)t->win.i0, (long long)t->win.j0, tm[1] - tm[0], tm[2] - tm[1],
                tm[3] - tm[2], rate, eta);
    else if (tty || now - *last_print >= 10.0 || tt->done_tiles == my_tiles) {
        fprintf(stderr, "%strav sweep: tile %lld/%lld (%3.0f%%), %.0f points/s, ETA %s%s",
                tty ? "\r" : "", (long long)tt->done_tiles, (long long)my_tiles,
                100.0 * tt->pts_done / (pts_total > 0 ? pts_total : 1), rate, eta,
                tty ? (tt->done_tiles == my_tiles ? "   \n" : "   ") : "\n");
        fflush(stderr);
        *last_print = now;
    }
}

/* The memory a tile needs against the budget, and a part without tiles:
 * warnings.  Returns the estimate (bytes). */
static double tiled_memory_check(const sweep_cfg *c, const raster_georef *geo,
                                 const trav_grid *pts, int64_t T, size_t nbands, double cache,
                                 int64_t ntiles, long I, long N)
{
    const double est = sweep_tile_bytes(&geo->grid, pts, T, (int)nbands, 1, cache) +
                       WS_ALLOWANCE - 2.0e6;
    if (est > c->budget)
        cli_warn("tiles of %lld points need about %.0f MB, more than --max-memory-mb %.0f",
                 (long long)T, est / MB, c->budget / MB);
    if (c->part_n && I >= ntiles)
        cli_warn("part %ld/%ld has no tiles (the grid has %lld tiles of %lld points): its output "
                 "is empty",
                 I, N, (long long)ntiles, (long long)T);
    return est;
}

/* The summary of a tiled sweep (t0: its start), with --verbose its times and
 * memory. */
static void print_tiled_summary(const sweep_cfg *c, const trav_grid *pts,
                                const trav_sweep_params *sp, const tile_tally *tt, double t0,
                                int64_t my_tiles, int64_t ntiles, int64_t T, long I, long N,
                                size_t buf_len, double cache)
{
    char extra[160];
    if (c->part_n)
        snprintf(extra, sizeof extra, " (part %ld/%ld: %lld of %lld tiles of %lld points)", I, N,
                 (long long)my_tiles, (long long)ntiles, (long long)T);
    else
        snprintf(extra, sizeof extra, " (%lld tiles of %lld points)", (long long)ntiles,
                 (long long)T);
    print_summary(c, pts, sp, cli_now() - t0, tt->n_eval, tt->n_invalid, tt->n_masked, extra);
    if (c->verbose && !c->quiet)
        fprintf(stderr,
                "trav sweep: sweep %.2f s, DEM reads + writes %.2f s; largest DEM window "
                "%.1f MB, output tile %.1f MB, GDAL cache cap %.0f MB; peak memory %.0f MB\n",
                tt->sweep_s, tt->io_s, tt->max_window / MB, 4.0 * (double)buf_len / MB,
                cache / MB, peak_rss_mb());
}

/* Tiles: each reads its DEM window (+ halo), is swept, and written. */
int run_tiled(const sweep_cfg *c, const trav_cnn *cnn, raster_src *src,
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
    const double est = tiled_memory_check(c, geo, pts, T, nbands, cache, ntiles, I, N);

    /* What this process computes. */
    int64_t my_tiles;
    const double pts_total = my_points(&tl, pts, T, I, N, &my_tiles);

    raster_georef og = *geo;
    og.grid = *pts;
    part_meta meta;
    part_meta_fill(&meta, c, I, N, T, &tl, pts);
    raster_dst_opts o = {block_for_tile(T), c->part_n != 0, c->part_n ? meta.list : NULL,
                         "TRAV_SWEEP", c->prov, c->cog, c->co, cli_stop_requested, NULL};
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
    double last_print = t0;
    tile_tally tt;
    memset(&tt, 0, sizeof tt);
    if (c->verbose && !c->quiet)
        fprintf(stderr,
                "trav sweep: %lld x %lld points in %lld x %lld tiles of %lld (%lld for part "
                "%ld/%ld), halo %.2f m + 1 cell, memory estimate %.0f MB\n",
                (long long)pts->nx, (long long)pts->ny, (long long)tl.ntx, (long long)tl.nty,
                (long long)T, (long long)my_tiles, I, N, TRAV_SWEEP_TILE_HALO_M, est / MB);
    const tile_job job = {c, cnn, src, pts, sp, nbands, buf, buf_len, dst,
                          raw_open_ok ? &raw : NULL};
    for (int64_t k = I; k < ntiles; k += N) {
        if (cli_stop) {
            interrupted_error();
            goto done;
        }
        sweep_tile t;
        double tm[4] = {0, 0, 0, 0};
        if (sweep_one_tile(&job, &tl, k, &t, tm, &tt) != CLI_OK)
            goto done;
        if (c->quiet)
            continue;
        tile_progress(c, &tt, k, &t, tm, my_tiles, pts_total, t0, tty, &last_print);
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
    tt.io_s += cli_now() - tf;
    if (c->verbose && !c->quiet && c->cog)
        fprintf(stderr, "trav sweep: closed and copied to a Cloud-Optimized GeoTIFF (overviews) "
                "in %.2f s\n", cli_now() - tf);
    if (raw_open_ok) {
        raw_open_ok = 0;
        if (raw_finish(&raw, 1) != CLI_OK)
            goto done;
    }
    print_tiled_summary(c, pts, sp, &tt, t0, my_tiles, ntiles, T, I, N, buf_len, cache);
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
