/* trav sweep --resume: skip a part already written and verified
 * (sweep_resume.h). */
#include "sweep_resume.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static int say(char *why, size_t n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, n, fmt, ap);
    va_end(ap);
    return 0;
}

/* Metadata item `key` of the TRAV_SWEEP domain must be `want`. */
static int meta_is(raster_src *s, const char *key, const char *want, char *why, size_t n)
{
    const char *v = raster_src_meta(s, key, "TRAV_SWEEP");
    if (v && strcmp(v, want) == 0)
        return 1;
    return say(why, n, "its %s is %s%s%s, this run's %s", key, v ? "'" : "", v ? v : "absent",
               v ? "'" : "", want);
}

int sweep_part_done(const char *path, const sweep_part_id *id, long long *ntiles_read,
                    char *why, size_t n)
{
    struct stat st;
    why[0] = 0;
    *ntiles_read = 0;
    if (stat(path, &st) != 0)
        return 0; /* not written yet */
    raster_src *s = NULL;
    raster_georef g;
    trav_error err;
    if (raster_src_open(path, &s, &g, &err) != TRAV_OK)
        return say(why, n, "cannot be read: %s", err.msg);
    const sweep_tiling *tl = id->tiling;
    const trav_grid *p = &id->maps->grid;
    char want[64];
    int ok = 1;
    snprintf(want, sizeof want, "%ld/%ld", id->part_i, id->part_n);
    ok = ok && meta_is(s, "PART", want, why, n);
    snprintf(want, sizeof want, "%lld", (long long)tl->tile);
    ok = ok && meta_is(s, "TILE_SIZE", want, why, n);
    snprintf(want, sizeof want, "%lldx%lld", (long long)tl->ntx, (long long)tl->nty);
    ok = ok && meta_is(s, "TILES", want, why, n);
    snprintf(want, sizeof want, "%lldx%lld", (long long)p->nx, (long long)p->ny);
    ok = ok && meta_is(s, "POINTS", want, why, n);
    ok = ok && meta_is(s, "TERRAIN_FINGERPRINT", id->terrain_fp, why, n);
    ok = ok && meta_is(s, "OPTIONS_FINGERPRINT", id->options_fp, why, n);
    if (ok) {
        const char *v = raster_src_meta(s, "TRAV_VERSION", NULL);
        if (!v || strcmp(v, trav_version()) != 0)
            ok = say(why, n, "it was written by trav %s, this is %s", v ? v : "(unknown)",
                     trav_version());
    }
    /* The points' georeference; the GeoTIFF keeps the doubles, a tolerance
     * of a billionth of a cell only absorbs the edge/centre conversion. */
    const double tol = 1e-9 * p->cell_m;
    if (ok && (g.grid.nx != p->nx || g.grid.ny != p->ny || fabs(g.grid.cell_m - p->cell_m) > tol ||
               fabs(g.grid.x0_m - p->x0_m) > tol || fabs(g.grid.y0_m - p->y0_m) > tol ||
               !raster_crs_same(g.crs_wkt, id->maps->crs_wkt)))
        ok = say(why, n, "its grid or CRS is not this run's");
    if (ok && raster_src_nbands(s) != id->nbands)
        ok = say(why, n, "it has %d bands, this run writes %d", raster_src_nbands(s), id->nbands);
    for (int b = 1; ok && b <= id->nbands; b++)
        if (strcmp(raster_src_band_desc(s, b), id->desc[b - 1]) != 0)
            ok = say(why, n, "its band %d is '%s', this run's '%s'", b, raster_src_band_desc(s, b),
                     id->desc[b - 1]);
    /* Its own tiles, every band, read back. */
    float *buf = NULL;
    if (ok) {
        const int64_t T = tl->tile;
        const int64_t tx = T < p->nx ? T : p->nx, ty = T < p->ny ? T : p->ny;
        if (!(buf = malloc((size_t)tx * (size_t)ty * sizeof *buf)))
            ok = say(why, n, "out of memory to read it back");
        const int64_t ntiles = sweep_tiling_count(tl);
        for (int64_t k = id->part_i; ok && k < ntiles; k += id->part_n) {
            const int64_t i0 = (k % tl->ntx) * T, j0 = (k / tl->ntx) * T;
            const int64_t nx = p->nx - i0 < T ? p->nx - i0 : T;
            const int64_t ny = p->ny - j0 < T ? p->ny - j0 : T;
            for (int b = 1; ok && b <= id->nbands; b++)
                if (raster_src_read(s, b, i0, j0, nx, ny, buf, &err) != TRAV_OK)
                    ok = say(why, n, "tile %lld, band %d does not read back: %s", (long long)k,
                             b, err.msg);
            *ntiles_read += ok;
        }
    }
    free(buf);
    raster_src_close(s);
    return ok;
}
