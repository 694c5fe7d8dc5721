/* Writing rasters (tools/raster.h): raster_dst, a float32 GeoTIFF created
 * empty under a temporary name, written window by window, then renamed (or,
 * with cog, copied to a Cloud-Optimized GeoTIFF first); raster_write, the
 * whole raster in one go, through the same path. */
#include "maps.h"
#include "raster_internal.h"
#include "trav/outfile.h"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_string.h>
#include <gdal.h>
#include <ogr_srs_api.h>

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <stdint.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

struct raster_dst {
    GDALDatasetH ds;
    char *path;
    trav_outfile *of; /* the temporary (trav/outfile.h) */
    const char *tmp;  /* its name */
    int nbands;
    trav_grid grid;
    int has_nodata;
    float nodata;
    float *buf;
    size_t buf_len;
    int cog;          /* copy to a COG at finish */
    char **cog_opts;  /* the COG driver's creation options */
    int (*stop)(void);
};

int raster_split_kv(const char *kv, char *key, size_t n, const char **val)
{
    const char *eq = kv ? strchr(kv, '=') : NULL;
    if (!eq || eq == kv || (size_t)(eq - kv) >= n)
        return 0;
    memcpy(key, kv, (size_t)(eq - kv));
    key[eq - kv] = 0;
    *val = eq + 1;
    return 1;
}

/* Apply user creation options over trav's defaults (the same name replaces). */
static char **apply_co(char **opt, const char *const *co)
{
    for (size_t k = 0; co && co[k]; k++) {
        char key[128];
        const char *val;
        if (raster_split_kv(co[k], key, sizeof key, &val))
            opt = CSLSetNameValue(opt, key, val);
    }
    return opt;
}

/* Provenance (default domain): the caller's items, then TRAV_VERSION and
 * TRAV_COMMAND unless the caller gave them. */
static void set_provenance(GDALDatasetH ds, const char *const *prov)
{
    int have_version = 0, have_command = 0;
    for (size_t k = 0; prov && prov[k]; k++) {
        char key[128];
        const char *val;
        if (!raster_split_kv(prov[k], key, sizeof key, &val))
            continue;
        have_version |= strcmp(key, "TRAV_VERSION") == 0;
        have_command |= strcmp(key, "TRAV_COMMAND") == 0;
        GDALSetMetadataItem((GDALMajorObjectH)ds, key, val, NULL);
    }
    if (!have_version)
        GDALSetMetadataItem((GDALMajorObjectH)ds, "TRAV_VERSION", trav_version(), NULL);
    if (!have_command) {
        char cmd[8192];
        raster_command_line(cmd, sizeof cmd);
        if (cmd[0])
            GDALSetMetadataItem((GDALMajorObjectH)ds, "TRAV_COMMAND", cmd, NULL);
    }
}

/* A maps band (its description in the band contract, docs/maps.md) also
 * carries its measure, heading and speed as band metadata, for GIS tools and
 * rasterio users that filter bands by metadata rather than by description. */
static void set_band_meta(GDALRasterBandH b, const char *desc)
{
    maps_band mb;
    if (!desc || !maps_band_parse(desc, &mb))
        return;
    char v[64];
    snprintf(v, sizeof v, "%c", mb.measure);
    GDALSetMetadataItem((GDALMajorObjectH)b, "TRAV_MEASURE", v, NULL);
    GDALSetMetadataItem((GDALMajorObjectH)b, "TRAV_STATISTIC", mb.is_std ? "std" : "value", NULL);
    snprintf(v, sizeof v, "%.17g", mb.heading_deg);
    GDALSetMetadataItem((GDALMajorObjectH)b, "TRAV_HEADING_DEG", v, NULL);
    snprintf(v, sizeof v, "%.17g", mb.speed_mps);
    GDALSetMetadataItem((GDALMajorObjectH)b, "TRAV_SPEED_MPS", v, NULL);
}

int raster_dst_create(const char *path, const raster_georef *geo, int nbands,
                      const char *const *descriptions, int has_nodata, float nodata,
                      const raster_dst_opts *opts, raster_dst **out, trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "output pointer is NULL");
    *out = NULL;
    if (!path || !*path)
        return trav_error_set(err, TRAV_E_INVALID, "no output file name given");
    if (!geo || nbands < 1 || nbands > 65535)
        return trav_error_set(err, TRAV_E_INVALID, "%s: nothing to write", path);
    const trav_grid *g = &geo->grid;
    /* a map may be a single row or column of points (trav_grid_check wants 2) */
    if (!(g->nx >= 1 && g->ny >= 1 && g->cell_m > 0 && isfinite(g->cell_m) &&
          isfinite(g->x0_m) && isfinite(g->y0_m)))
        return trav_error_set(err, TRAV_E_INVALID, "%s: bad raster grid (%lld x %lld, cell %g)",
                              path, (long long)g->nx, (long long)g->ny, g->cell_m);
    if (g->nx > INT32_MAX || g->ny > INT32_MAX)
        return trav_error_set(err, TRAV_E_INVALID, "%s: raster too large for GDAL", path);
    int block = opts && opts->block ? opts->block : 256;
    if (block < 16 || block % 16 || block > 8192)
        return trav_error_set(err, TRAV_E_INVALID, "%s: block size %d is not a multiple of 16 in "
                              "16..8192", path, block);
    const int cog = opts && opts->cog;

    raster_dst *d = calloc(1, sizeof *d);
    if (d)
        d->path = strdup(path);
    if (!d || !d->path) {
        free(d);
        return trav_error_set(err, TRAV_E_NOMEM, "out of memory");
    }
    d->nbands = nbands;
    d->grid = *g;
    d->has_nodata = has_nodata;
    d->nodata = nodata;
    d->cog = cog;
    d->stop = opts ? opts->stop : NULL;
    trav_status ost = trav_outfile_begin(path, NULL, &d->of, err);
    if (ost) {
        free(d->path);
        free(d);
        return ost;
    }
    d->tmp = trav_outfile_tmp(d->of);

    raster_gdal_begin();
    int st = TRAV_OK;
    OGRSpatialReferenceH srs = NULL;
    GDALDriverH drv = GDALGetDriverByName("GTiff");
    if (!drv) {
        st = trav_error_set(err, TRAV_E_UNSUPPORTED, "%s: GDAL has no GTiff driver", path);
        goto done;
    }
    if (cog && !GDALGetDriverByName("COG")) {
        st = trav_error_set(err, TRAV_E_UNSUPPORTED, "%s: GDAL %s has no COG driver (GDAL >= 3.1 "
                            "writes Cloud-Optimized GeoTIFFs)", path, GDALVersionInfo("RELEASE_NAME"));
        goto done;
    }
    char bs[16];
    snprintf(bs, sizeof bs, "%d", block);
    char **opt = NULL;
    opt = CSLSetNameValue(opt, "TILED", "YES");
    opt = CSLSetNameValue(opt, "BLOCKXSIZE", bs);
    opt = CSLSetNameValue(opt, "BLOCKYSIZE", bs);
    opt = CSLSetNameValue(opt, "COMPRESS", "DEFLATE");
    opt = CSLSetNameValue(opt, "PREDICTOR", "3");
    if (cog) /* an intermediate, read once by the COG copy: fast compression */
        opt = CSLSetNameValue(opt, "ZLEVEL", "1");
    opt = CSLSetNameValue(opt, "BIGTIFF", "IF_SAFER");
    opt = CSLSetNameValue(opt, "NUM_THREADS", "ALL_CPUS");
    if (opts && opts->sparse)
        opt = CSLSetNameValue(opt, "SPARSE_OK", "TRUE");
    if (nbands > 1)
        opt = CSLSetNameValue(opt, "INTERLEAVE", "BAND");
    if (!cog)
        opt = apply_co(opt, opts ? opts->co : NULL);
    else {
        char **c = NULL;
        c = CSLSetNameValue(c, "COMPRESS", "DEFLATE");
        c = CSLSetNameValue(c, "PREDICTOR", "YES"); /* floating-point predictor for float32 */
        c = CSLSetNameValue(c, "RESAMPLING", "AVERAGE"); /* overviews: mean of the data, NaN skipped */
        c = CSLSetNameValue(c, "BIGTIFF", "IF_SAFER");
        c = CSLSetNameValue(c, "NUM_THREADS", "ALL_CPUS");
        d->cog_opts = apply_co(c, opts->co);
    }
    d->ds = GDALCreate(drv, d->tmp, (int)g->nx, (int)g->ny, nbands, GDT_Float32, opt);
    CSLDestroy(opt);
    if (!d->ds) {
        st = trav_error_set(err, TRAV_E_IO, "%s: cannot create GeoTIFF (%s)", path, raster_gdal_msg());
        goto done;
    }
    double gt[6] = {g->x0_m - 0.5 * g->cell_m, g->cell_m, 0.0,
                    g->y0_m + 0.5 * g->cell_m, 0.0, -g->cell_m};
    GDALSetGeoTransform(d->ds, gt);
    if (geo->crs_wkt[0]) {
        srs = OSRNewSpatialReference(NULL);
        if (!srs || OSRSetFromUserInput(srs, geo->crs_wkt) != OGRERR_NONE ||
            GDALSetSpatialRef(d->ds, srs) != CE_None) {
            st = trav_error_set(err, TRAV_E_FORMAT, "%s: cannot set the CRS (%s)", path,
                                raster_gdal_msg());
            goto done;
        }
    }
    for (int k = 0; k < nbands; k++) {
        GDALRasterBandH b = GDALGetRasterBand(d->ds, k + 1);
        if (descriptions && descriptions[k])
            GDALSetDescription((GDALMajorObjectH)b, descriptions[k]);
        if (has_nodata)
            GDALSetRasterNoDataValue(b, (double)nodata);
        if (opts && opts->units && opts->units[k] && opts->units[k][0])
            GDALSetRasterUnitType(b, opts->units[k]);
        set_band_meta(b, descriptions ? descriptions[k] : NULL);
    }
    set_provenance(d->ds, opts ? opts->prov : NULL);
    for (size_t k = 0; opts && opts->meta && opts->meta[k]; k++) {
        char key[128];
        const char *val;
        if (raster_split_kv(opts->meta[k], key, sizeof key, &val))
            GDALSetMetadataItem((GDALMajorObjectH)d->ds, key, val, opts->meta_domain);
    }
done:
    if (srs)
        OSRDestroySpatialReference(srs);
    raster_gdal_end();
    if (st) {
        raster_dst_abort(d);
        return st;
    }
    *out = d;
    return TRAV_OK;
}

int raster_dst_write(raster_dst *d, int band, int64_t i0, int64_t j0, int64_t nx, int64_t ny,
                     const float *buf, trav_error *err)
{
    if (!d || !buf)
        return trav_error_set(err, TRAV_E_INVALID, "NULL raster or buffer");
    if (band < 1 || band > d->nbands)
        return trav_error_set(err, TRAV_E_INVALID, "%s: band %d does not exist", d->path, band);
    int st = raster_window_ok(d->path, &d->grid, i0, j0, nx, ny, err);
    if (st)
        return st;
    size_t n = (size_t)nx * (size_t)ny;
    const float *z = buf;
    if (d->has_nodata && !isnan(d->nodata)) {
        size_t i = 0;
        while (i < n && !isnan(buf[i]))
            i++;
        if (i < n) {
            if (d->buf_len < n) {
                free(d->buf);
                d->buf_len = 0;
                if (!(d->buf = malloc(n * sizeof *d->buf)))
                    return trav_error_set(err, TRAV_E_NOMEM, "out of memory");
                d->buf_len = n;
            }
            for (i = 0; i < n; i++)
                d->buf[i] = isnan(buf[i]) ? d->nodata : buf[i];
            z = d->buf;
        }
    }
    raster_gdal_begin();
    if (GDALRasterIO(GDALGetRasterBand(d->ds, band), GF_Write, (int)i0, (int)j0, (int)nx, (int)ny,
                     (void *)z, (int)nx, (int)ny, GDT_Float32, 0, 0) != CE_None)
        st = trav_error_set(err, TRAV_E_IO, "%s: write failed (%s)", d->path, raster_gdal_msg());
    raster_gdal_end();
    return st;
}

static int CPL_STDCALL cog_progress(double done, const char *msg, void *ud)
{
    (void)done;
    (void)msg;
    const raster_dst *d = ud;
    return !(d->stop && d->stop());
}

/* d->tmp (a complete GeoTIFF) -> tmp2, a Cloud-Optimized GeoTIFF. */
static int cog_copy(raster_dst *d, const char *tmp2, trav_error *err)
{
    int st = TRAV_OK;
    GDALDatasetH src = GDALOpenEx(d->tmp, GDAL_OF_RASTER | GDAL_OF_READONLY, NULL, NULL, NULL);
    if (!src)
        return trav_error_set(err, TRAV_E_IO, "%s: cannot reopen the temporary GeoTIFF (%s)",
                              d->path, raster_gdal_msg());
    CPLErrorReset();
    GDALDatasetH out = GDALCreateCopy(GDALGetDriverByName("COG"), tmp2, src, FALSE, d->cog_opts,
                                      cog_progress, d);
    if (!out) {
        if (d->stop && d->stop())
            st = trav_error_set(err, TRAV_E_CANCELLED, "%s: interrupted while writing the "
                                "Cloud-Optimized GeoTIFF", d->path);
        else
            st = trav_error_set(err, TRAV_E_IO, "%s: cannot write the Cloud-Optimized GeoTIFF "
                                "(%s)", d->path, raster_gdal_msg());
    } else {
        CPLErrorReset();
        GDALClose(out);
        if (CPLGetLastErrorType() >= CE_Failure)
            st = trav_error_set(err, TRAV_E_IO, "%s: cannot write the Cloud-Optimized GeoTIFF "
                                "(%s)", d->path, raster_gdal_msg());
    }
    GDALClose(src);
    return st;
}

/* The temporary's memory and GDAL's state; not the files. */
static void dst_free(raster_dst *d)
{
    free(d->path);
    free(d->buf);
    CSLDestroy(d->cog_opts);
    free(d);
}

int raster_dst_finish(raster_dst *d, trav_error *err)
{
    if (!d)
        return trav_error_set(err, TRAV_E_INVALID, "NULL raster");
    raster_gdal_begin();
    CPLErrorReset();
    GDALClose(d->ds);
    d->ds = NULL;
    int st = TRAV_OK;
    if (CPLGetLastErrorType() >= CE_Failure)
        st = trav_error_set(err, TRAV_E_IO, "%s: write failed (%s)", d->path, raster_gdal_msg());
    if (st == TRAV_OK && d->cog) {
        /* TMP.cog (and GDAL's TMP.cog.ovr.tmp) start with the temporary's
         * name: an abort or the next run's clean-up removes them too */
        size_t n = strlen(d->tmp) + 8;
        char *tmp2 = malloc(n);
        if (!tmp2)
            st = trav_error_set(err, TRAV_E_NOMEM, "out of memory");
        else {
            snprintf(tmp2, n, "%s.cog", d->tmp);
            st = cog_copy(d, tmp2, err);
            /* the COG replaces the GeoTIFF it was copied from */
            if (st == TRAV_OK && rename(tmp2, d->tmp) != 0)
                st = trav_error_set(err, TRAV_E_IO, "%s: cannot rename the temporary file: %s",
                                    d->path, strerror(errno));
            free(tmp2);
        }
    }
    raster_gdal_end();
    if (st)
        trav_outfile_abort(d->of);
    else
        st = trav_outfile_commit(d->of, err);
    dst_free(d);
    return st;
}

void raster_dst_abort(raster_dst *d)
{
    if (!d)
        return;
    if (d->ds) {
        raster_gdal_begin();
        GDALClose(d->ds);
        raster_gdal_end();
    }
    trav_outfile_abort(d->of);
    dst_free(d);
}

const char *raster_dst_tmpname(const raster_dst *d) { return d ? d->tmp : NULL; }

int raster_write(const char *path, const raster_georef *geo, int nbands, const float *data,
                 const char *const *descriptions, int has_nodata, float nodata,
                 trav_error *err)
{
    return raster_write_ex(path, geo, nbands, data, descriptions, has_nodata, nodata, NULL, err);
}

/* The whole raster in one go: raster_dst_create, one window per band, finish. */
int raster_write_ex(const char *path, const raster_georef *geo, int nbands, const float *data,
                    const char *const *descriptions, int has_nodata, float nodata,
                    const raster_dst_opts *opts, trav_error *err)
{
    if (!path || !*path)
        return trav_error_set(err, TRAV_E_INVALID, "no output file name given");
    if (!geo || !data || nbands < 1)
        return trav_error_set(err, TRAV_E_INVALID, "%s: nothing to write", path);
    /* the grid is raster_dst_create's to check: the same maps (a single row
     * or column of points included) whichever way they are written */
    const trav_grid *g = &geo->grid;
    raster_dst_opts o;
    memset(&o, 0, sizeof o);
    if (opts)
        o = *opts;
    o.sparse = 0;
    raster_dst *d = NULL;
    int st = raster_dst_create(path, geo, nbands, descriptions, has_nodata, nodata, &o, &d, err);
    if (st)
        return st;
    const size_t n = (size_t)g->nx * (size_t)g->ny;
    for (int k = 0; k < nbands && st == TRAV_OK; k++)
        st = raster_dst_write(d, k + 1, 0, 0, g->nx, g->ny, data + (size_t)k * n, err);
    if (st) {
        raster_dst_abort(d);
        return st;
    }
    return raster_dst_finish(d, err);
}
