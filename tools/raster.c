/* GDAL raster I/O for the tools (see raster.h).  GDAL's own error printing is
 * silenced; its last message goes into the trav_error instead. */
#include "raster.h"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_string.h>
#include <gdal.h>
#include <ogr_srs_api.h>

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <stdint.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

/* Rasters larger than this are refused before anything is allocated. */
#define RASTER_MAX_VALUES ((int64_t)1 << 31)

static void gdal_begin(void)
{
    static int registered;
    if (!registered) {
        GDALAllRegister();
        registered = 1;
    }
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
}

static void gdal_end(void) { CPLPopErrorHandler(); }

static const char *gdal_msg(void)
{
    const char *m = CPLGetLastErrorMsg();
    return m && *m ? m : "unknown GDAL error";
}

/* Open for reading, with a plain message for the common file-system errors. */
static int open_ds(const char *path, GDALDatasetH *ds, trav_error *err)
{
    *ds = NULL;
    if (!path || !*path)
        return trav_error_set(err, TRAV_E_INVALID, "no input file name given");
    if (strncmp(path, "/vsi", 4) != 0) {
        struct stat sb;
        if (stat(path, &sb) != 0)
            return trav_error_set(err, errno == ENOENT ? TRAV_E_NOTFOUND : TRAV_E_IO,
                                  "%s: %s", path, strerror(errno));
        if (S_ISDIR(sb.st_mode))
            return trav_error_set(err, TRAV_E_IO, "%s: is a directory", path);
        if (sb.st_size == 0)
            return trav_error_set(err, TRAV_E_FORMAT, "%s: empty file", path);
    }
    *ds = GDALOpenEx(path, GDAL_OF_RASTER | GDAL_OF_READONLY, NULL, NULL, NULL);
    if (!*ds)
        return trav_error_set(err, TRAV_E_FORMAT, "%s: not a raster GDAL can read (%s)", path,
                              CPLGetLastErrorMsg()[0] ? CPLGetLastErrorMsg()
                                                      : "format not recognised");
    return TRAV_OK;
}

/* windowed: the raster is only read in windows, so its size is not limited
 * by what one heightmap may hold (trav_grid_check), only by GDAL's int sizes
 * and the cell size range. */
static int georef_from_ds_ex(GDALDatasetH ds, const char *path, raster_georef *geo,
                             int windowed, trav_error *err)
{
    memset(geo, 0, sizeof *geo);
    int64_t nx = GDALGetRasterXSize(ds), ny = GDALGetRasterYSize(ds);
    double gt[6];
    if (GDALGetGeoTransform(ds, gt) != CE_None)
        return trav_error_set(err, TRAV_E_FORMAT,
                              "%s: no georeference (geotransform); a terrain needs its cell "
                              "size and origin",
                              path);
    for (int k = 0; k < 6; k++)
        if (!isfinite(gt[k]))
            return trav_error_set(err, TRAV_E_FORMAT, "%s: geotransform is not finite", path);
    if (gt[2] != 0.0 || gt[4] != 0.0)
        return trav_error_set(err, TRAV_E_FORMAT,
                              "%s: rotated or sheared raster (geotransform terms %g, %g); "
                              "warp it north-up first (gdalwarp)",
                              path, gt[2], gt[4]);
    if (!(gt[1] > 0.0) || !(gt[5] < 0.0))
        return trav_error_set(err, TRAV_E_FORMAT,
                              "%s: raster is not north-up (pixel size %g x %g); "
                              "warp it first (gdalwarp)",
                              path, gt[1], gt[5]);
    if (fabs(gt[1] + gt[5]) > 1e-9 * gt[1])
        return trav_error_set(err, TRAV_E_FORMAT,
                              "%s: pixels are not square (%g x %g m); resample it first "
                              "(gdalwarp -tr)",
                              path, gt[1], -gt[5]);
    geo->grid.nx = nx;
    geo->grid.ny = ny;
    geo->grid.cell_m = gt[1];
    geo->grid.x0_m = gt[0] + 0.5 * gt[1];
    geo->grid.y0_m = gt[3] - 0.5 * gt[1];
    trav_error e2;
    if (windowed) {
        trav_grid g = geo->grid; /* check cell and origin on a small grid of the same cells */
        g.nx = nx < 2 ? nx : 2;
        g.ny = ny < 2 ? ny : 2;
        if (trav_grid_check(&g, &e2) != TRAV_OK)
            return trav_error_set(err, TRAV_E_FORMAT, "%s: %s", path, e2.msg);
    } else if (trav_grid_check(&geo->grid, &e2) != TRAV_OK)
        return trav_error_set(err, TRAV_E_FORMAT, "%s: %s", path, e2.msg);
    const char *wkt = GDALGetProjectionRef(ds);
    if (wkt && *wkt) {
        if (strlen(wkt) < sizeof geo->crs_wkt) {
            strcpy(geo->crs_wkt, wkt);
        } else {
            /* Long WKT: keep the authority code if there is one. */
            OGRSpatialReferenceH srs = OSRNewSpatialReference(wkt);
            const char *name = srs ? OSRGetAuthorityName(srs, NULL) : NULL;
            const char *code = srs ? OSRGetAuthorityCode(srs, NULL) : NULL;
            if (name && code)
                snprintf(geo->crs_wkt, sizeof geo->crs_wkt, "%s:%s", name, code);
            if (srs)
                OSRDestroySpatialReference(srs);
            if (!geo->crs_wkt[0])
                return trav_error_set(err, TRAV_E_FORMAT,
                                      "%s: CRS definition too long (%zu characters) and without "
                                      "an authority code",
                                      path, strlen(wkt));
        }
    }
    return TRAV_OK;
}

static int georef_from_ds(GDALDatasetH ds, const char *path, raster_georef *geo,
                          trav_error *err)
{
    return georef_from_ds_ex(ds, path, geo, 0, err);
}

/* Heights beyond this are refused: no terrain is 10,000 km high, and such
 * values (e.g. a float64 raster's 1e39 that GDAL clamps to FLT_MAX) overflow
 * the float arithmetic downstream to inf/NaN. */
#define RASTER_MAX_ABS_HEIGHT 1e7

/* Count NaN/inf and nodata cells of a window (columns from i0, rows from j0
 * of the full raster geo); fill err naming the first by its full-raster row
 * and column. */
static int check_cells_win(const char *path, const trav_grid *full, int band, const float *z,
                           int64_t i0, int64_t j0, int64_t wnx, int64_t wny, int has_nd,
                           double nd, trav_error *err)
{
    size_t n = (size_t)wnx * (size_t)wny, bad = 0, first = 0;
    float ndf = (float)nd;
    int nd_is_nan = has_nd && isnan(nd);
    for (size_t k = 0; k < n; k++) {
        float v = z[k];
        if (!isfinite(v) || (has_nd && !nd_is_nan && v == ndf)) {
            if (!bad++)
                first = k;
        }
    }
    if (!bad) {
        for (size_t k = 0; k < n; k++)
            if (fabsf(z[k]) > RASTER_MAX_ABS_HEIGHT) {
                size_t row = k / (size_t)wnx + (size_t)j0, col = k % (size_t)wnx + (size_t)i0;
                return trav_error_set(err, TRAV_E_RANGE,
                                      "%s: band %d: height %g at row %zu, col %zu is beyond "
                                      "+-%g m; is it a heightmap in metres?",
                                      path, band, (double)z[k], row, col, RASTER_MAX_ABS_HEIGHT);
            }
        return TRAV_OK;
    }
    size_t row = first / (size_t)wnx + (size_t)j0, col = first % (size_t)wnx + (size_t)i0;
    float v = z[first];
    return trav_error_set(err, TRAV_E_NONFINITE,
                          "%s: band %d has %zu nodata/NaN cell%s%s (first at row %zu, col %zu, "
                          "x %.3f, y %.3f: %s); fill them first, e.g. with gdal_fillnodata.py",
                          path, band, bad, bad == 1 ? "" : "s",
                          (wnx == full->nx && wny == full->ny) ? "" : " in the window read",
                          row, col, full->x0_m + (double)col * full->cell_m,
                          full->y0_m - (double)row * full->cell_m,
                          isnan(v) ? "NaN" : isinf(v) ? "infinite" : "nodata");
}

/* Count NaN/inf and nodata cells; fill err naming the first. */
static int check_cells(const char *path, const raster_georef *geo, int band, const float *z,
                       int has_nd, double nd, trav_error *err)
{
    return check_cells_win(path, &geo->grid, band, z, 0, 0, geo->grid.nx, geo->grid.ny, has_nd,
                           nd, err);
}

int raster_read(const char *path, int band, trav_hmap **out, raster_georef *geo,
                trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "output pointer is NULL");
    *out = NULL;
    raster_georef local;
    if (!geo)
        geo = &local;
    gdal_begin();
    GDALDatasetH ds;
    int st = open_ds(path, &ds, err);
    if (st) {
        gdal_end();
        return st;
    }
    trav_hmap *hm = NULL;
    int nb = GDALGetRasterCount(ds);
    if ((st = georef_from_ds(ds, path, geo, err)))
        goto done;
    if (band < 1 || band > nb) {
        st = trav_error_set(err, TRAV_E_INVALID, "%s: band %d does not exist (the file has %d)",
                            path, band, nb);
        goto done;
    }
    if (geo->grid.nx * geo->grid.ny > RASTER_MAX_VALUES) {
        st = trav_error_set(err, TRAV_E_INVALID, "%s: %lld x %lld raster is too large", path,
                            (long long)geo->grid.nx, (long long)geo->grid.ny);
        goto done;
    }
    GDALRasterBandH b = GDALGetRasterBand(ds, band);
    if (GDALDataTypeIsComplex(GDALGetRasterDataType(b))) {
        st = trav_error_set(err, TRAV_E_FORMAT, "%s: band %d is complex-valued", path, band);
        goto done;
    }
    trav_error e2;
    if (trav_hmap_create(&geo->grid, NULL, &hm, &e2) != TRAV_OK) {
        st = trav_error_set(err, e2.status, "%s: %s", path, e2.msg);
        goto done;
    }
    float *z = trav_hmap_data_mut(hm);
    CPLErrorReset();
    if (GDALRasterIO(b, GF_Read, 0, 0, (int)geo->grid.nx, (int)geo->grid.ny, z,
                     (int)geo->grid.nx, (int)geo->grid.ny, GDT_Float32, 0, 0) != CE_None) {
        st = trav_error_set(err, TRAV_E_FORMAT, "%s: cannot read band %d (%s)", path, band,
                            gdal_msg());
        goto done;
    }
    int has_nd = 0;
    double nd = GDALGetRasterNoDataValue(b, &has_nd);
    st = check_cells(path, geo, band, z, has_nd, nd, err);
done:
    GDALClose(ds);
    gdal_end();
    if (st) {
        trav_hmap_destroy(hm);
        return st;
    }
    *out = hm;
    return TRAV_OK;
}

int raster_read_all(const char *path, raster_georef *geo, int *nbands, float **bands,
                    char ***names, trav_error *err)
{
    if (!geo || !nbands || !bands)
        return trav_error_set(err, TRAV_E_INVALID, "NULL output argument");
    *nbands = 0;
    *bands = NULL;
    if (names)
        *names = NULL;
    gdal_begin();
    GDALDatasetH ds;
    int st = open_ds(path, &ds, err);
    if (st) {
        gdal_end();
        return st;
    }
    float *data = NULL;
    char **nm = NULL;
    int nb = GDALGetRasterCount(ds);
    if ((st = georef_from_ds(ds, path, geo, err)))
        goto done;
    if (nb < 1) {
        st = trav_error_set(err, TRAV_E_FORMAT, "%s: no raster bands", path);
        goto done;
    }
    size_t n = (size_t)geo->grid.nx * (size_t)geo->grid.ny;
    if ((int64_t)n * nb > RASTER_MAX_VALUES) {
        st = trav_error_set(err, TRAV_E_INVALID, "%s: %d bands of %lld x %lld are too large",
                            path, nb, (long long)geo->grid.nx, (long long)geo->grid.ny);
        goto done;
    }
    data = malloc(n * (size_t)nb * sizeof *data);
    nm = names ? calloc((size_t)nb, sizeof *nm) : NULL;
    if (!data || (names && !nm)) {
        st = trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory for %d bands", path, nb);
        goto done;
    }
    for (int k = 0; k < nb; k++) {
        GDALRasterBandH b = GDALGetRasterBand(ds, k + 1);
        float *z = data + (size_t)k * n;
        CPLErrorReset();
        if (GDALDataTypeIsComplex(GDALGetRasterDataType(b)) ||
            GDALRasterIO(b, GF_Read, 0, 0, (int)geo->grid.nx, (int)geo->grid.ny, z,
                         (int)geo->grid.nx, (int)geo->grid.ny, GDT_Float32, 0, 0) != CE_None) {
            st = trav_error_set(err, TRAV_E_FORMAT, "%s: cannot read band %d (%s)", path, k + 1,
                                gdal_msg());
            goto done;
        }
        int has_nd = 0;
        double nd = GDALGetRasterNoDataValue(b, &has_nd);
        if (has_nd && !isnan(nd)) {
            float ndf = (float)nd;
            for (size_t i = 0; i < n; i++)
                if (z[i] == ndf)
                    z[i] = NAN;
        }
        if (nm) {
            const char *d = GDALGetDescription((GDALMajorObjectH)b);
            nm[k] = strdup(d ? d : "");
            if (!nm[k]) {
                st = trav_error_set(err, TRAV_E_NOMEM, "out of memory");
                goto done;
            }
        }
    }
done:
    GDALClose(ds);
    gdal_end();
    if (st) {
        free(data);
        if (nm) {
            for (int k = 0; k < nb; k++)
                free(nm[k]);
            free(nm);
        }
        return st;
    }
    *nbands = nb;
    *bands = data;
    if (names)
        *names = nm;
    return TRAV_OK;
}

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
    trav_error e2;
    if (trav_grid_check(&geo->grid, &e2) != TRAV_OK)
        return trav_error_set(err, TRAV_E_INVALID, "%s: %s", path, e2.msg);
    const trav_grid *g = &geo->grid;
    if (g->nx > INT32_MAX || g->ny > INT32_MAX)
        return trav_error_set(err, TRAV_E_INVALID, "%s: raster too large for GDAL", path);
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

void raster_georef_local(raster_georef *geo, const trav_grid *g)
{
    memset(geo, 0, sizeof *geo);
    geo->grid = *g;
}

void raster_crs_describe(const char *crs_wkt, char *buf, size_t n)
{
    if (!n)
        return;
    if (!crs_wkt || !*crs_wkt) {
        snprintf(buf, n, "none");
        return;
    }
    gdal_begin();
    OGRSpatialReferenceH srs = OSRNewSpatialReference(NULL);
    if (srs && OSRSetFromUserInput(srs, crs_wkt) == OGRERR_NONE) {
        const char *name = OSRGetName(srs);
        int geog = OSRIsGeographic(srs);
        const char *an = OSRGetAuthorityName(srs, geog ? "GEOGCS" : NULL);
        const char *ac = OSRGetAuthorityCode(srs, geog ? "GEOGCS" : NULL);
        if (an && ac)
            snprintf(buf, n, "%s (%s:%s)", name ? name : "unnamed", an, ac);
        else
            snprintf(buf, n, "%s", name ? name : "unnamed");
    } else {
        snprintf(buf, n, "unparsed: %.60s", crs_wkt);
    }
    if (srs)
        OSRDestroySpatialReference(srs);
    gdal_end();
}

/* ---- Windowed I/O ------------------------------------------------------- */

struct raster_src {
    GDALDatasetH ds;
    char *path;
    raster_georef geo;
    int nbands;
    /* set by raster_dem_open */
    int dem, band, nodata_mode, has_nd;
    double nd, scale, offset;
    char nodata_hint[160];
};

int raster_src_open(const char *path, raster_src **out, raster_georef *geo, trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "output pointer is NULL");
    *out = NULL;
    gdal_begin();
    raster_src *s = calloc(1, sizeof *s);
    int st = s ? open_ds(path, &s->ds, err) : trav_error_set(err, TRAV_E_NOMEM, "out of memory");
    if (st == TRAV_OK)
        st = georef_from_ds_ex(s->ds, path, &s->geo, 1, err);
    if (st == TRAV_OK && !(s->path = strdup(path)))
        st = trav_error_set(err, TRAV_E_NOMEM, "out of memory");
    if (st == TRAV_OK) {
        s->nbands = GDALGetRasterCount(s->ds);
        if (s->nbands < 1)
            st = trav_error_set(err, TRAV_E_FORMAT, "%s: no raster bands", path);
    }
    gdal_end();
    if (st) {
        raster_src_close(s);
        return st;
    }
    if (geo)
        *geo = s->geo;
    *out = s;
    return TRAV_OK;
}

void raster_src_close(raster_src *s)
{
    if (!s)
        return;
    if (s->ds) {
        gdal_begin();
        GDALClose(s->ds);
        gdal_end();
    }
    free(s->path);
    free(s);
}

int raster_src_nbands(const raster_src *s) { return s ? s->nbands : 0; }

const char *raster_src_band_desc(const raster_src *s, int band)
{
    if (!s || band < 1 || band > s->nbands)
        return "";
    const char *d = GDALGetDescription((GDALMajorObjectH)GDALGetRasterBand(s->ds, band));
    return d ? d : "";
}

const char *raster_src_meta(const raster_src *s, const char *key, const char *domain)
{
    if (!s || !key)
        return NULL;
    return GDALGetMetadataItem((GDALMajorObjectH)s->ds, key, domain);
}

static int window_ok(const char *path, const trav_grid *g, int64_t i0, int64_t j0, int64_t nx,
                     int64_t ny, trav_error *err)
{
    if (i0 < 0 || j0 < 0 || nx < 1 || ny < 1 || i0 + nx > g->nx || j0 + ny > g->ny ||
        nx > INT32_MAX || ny > INT32_MAX || (double)nx * (double)ny > (double)RASTER_MAX_VALUES)
        return trav_error_set(err, TRAV_E_INVALID,
                              "%s: window of %lld x %lld pixels at column %lld, row %lld does not "
                              "fit the %lld x %lld raster",
                              path, (long long)nx, (long long)ny, (long long)i0, (long long)j0,
                              (long long)g->nx, (long long)g->ny);
    return TRAV_OK;
}

static int read_window(raster_src *s, int band, int64_t i0, int64_t j0, int64_t nx, int64_t ny,
                       float *buf, int *has_nd, double *nd, trav_error *err)
{
    if (band < 1 || band > s->nbands)
        return trav_error_set(err, TRAV_E_INVALID, "%s: band %d does not exist (the file has %d)",
                              s->path, band, s->nbands);
    int st = window_ok(s->path, &s->geo.grid, i0, j0, nx, ny, err);
    if (st)
        return st;
    gdal_begin();
    GDALRasterBandH b = GDALGetRasterBand(s->ds, band);
    if (GDALDataTypeIsComplex(GDALGetRasterDataType(b))) {
        st = trav_error_set(err, TRAV_E_FORMAT, "%s: band %d is complex-valued", s->path, band);
    } else if (GDALRasterIO(b, GF_Read, (int)i0, (int)j0, (int)nx, (int)ny, buf, (int)nx,
                            (int)ny, GDT_Float32, 0, 0) != CE_None) {
        st = trav_error_set(err, TRAV_E_IO,
                            "%s: cannot read band %d, columns %lld..%lld, rows %lld..%lld (%s)",
                            s->path, band, (long long)i0, (long long)(i0 + nx - 1),
                            (long long)j0, (long long)(j0 + ny - 1), gdal_msg());
    } else {
        *nd = GDALGetRasterNoDataValue(b, has_nd);
    }
    gdal_end();
    return st;
}

int raster_src_read_hmap(raster_src *s, int band, int64_t i0, int64_t j0, int64_t nx,
                         int64_t ny, trav_hmap **out, trav_error *err)
{
    if (!s || !out)
        return trav_error_set(err, TRAV_E_INVALID, "NULL raster or output");
    *out = NULL;
    int st = window_ok(s->path, &s->geo.grid, i0, j0, nx, ny, err);
    if (st)
        return st;
    const trav_grid *fg = &s->geo.grid;
    trav_grid g = {nx, ny, fg->cell_m, fg->x0_m + (double)i0 * fg->cell_m,
                   fg->y0_m - (double)j0 * fg->cell_m};
    trav_hmap *hm = NULL;
    trav_error e2;
    if (trav_hmap_create(&g, NULL, &hm, &e2) != TRAV_OK)
        return trav_error_set(err, e2.status, "%s: window %lld x %lld: %s", s->path,
                              (long long)nx, (long long)ny, e2.msg);
    float *z = trav_hmap_data_mut(hm);
    int has_nd = 0;
    double nd = 0;
    st = read_window(s, band, i0, j0, nx, ny, z, &has_nd, &nd, err);
    if (st == TRAV_OK)
        st = check_cells_win(s->path, fg, band, z, i0, j0, nx, ny, has_nd, nd, err);
    if (st) {
        trav_hmap_destroy(hm);
        return st;
    }
    *out = hm;
    return TRAV_OK;
}

int raster_src_read(raster_src *s, int band, int64_t i0, int64_t j0, int64_t nx, int64_t ny,
                    float *buf, trav_error *err)
{
    if (!s || !buf)
        return trav_error_set(err, TRAV_E_INVALID, "NULL raster or buffer");
    int has_nd = 0;
    double nd = 0;
    int st = read_window(s, band, i0, j0, nx, ny, buf, &has_nd, &nd, err);
    if (st == TRAV_OK && has_nd && !isnan(nd)) {
        float ndf = (float)nd;
        size_t n = (size_t)nx * (size_t)ny;
        for (size_t k = 0; k < n; k++)
            if (buf[k] == ndf)
                buf[k] = NAN;
    }
    return st;
}

struct raster_dst {
    GDALDatasetH ds;
    char *path, *tmp;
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

/* "NAME=VALUE" -> name (into key[n]) and value; 0 when malformed. */
static int split_kv(const char *kv, char *key, size_t n, const char **val)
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
        if (split_kv(co[k], key, sizeof key, &val))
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
        if (!split_kv(prov[k], key, sizeof key, &val))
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
    size_t plen = strlen(path);
    if (d) {
        d->path = strdup(path);
        d->tmp = malloc(plen + 16);
    }
    if (!d || !d->path || !d->tmp) {
        if (d) {
            free(d->path);
            free(d->tmp);
            free(d);
        }
        return trav_error_set(err, TRAV_E_NOMEM, "out of memory");
    }
    d->nbands = nbands;
    d->grid = *g;
    d->has_nodata = has_nodata;
    d->nodata = nodata;
    d->cog = cog;
    d->stop = opts ? opts->stop : NULL;
    snprintf(d->tmp, plen + 16, "%s.tmp.XXXXXX", path);
    int fd = mkstemp(d->tmp);
    if (fd < 0) {
        int e = errno;
        free(d->path);
        free(d->tmp);
        free(d);
        return trav_error_set(err, TRAV_E_IO, "%s: cannot create a file there: %s", path,
                              strerror(e));
    }
    mode_t um = umask(0);
    umask(um);
    fchmod(fd, 0666 & ~um);
    close(fd);

    gdal_begin();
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
        st = trav_error_set(err, TRAV_E_IO, "%s: cannot create GeoTIFF (%s)", path, gdal_msg());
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
                                gdal_msg());
            goto done;
        }
    }
    for (int k = 0; k < nbands; k++) {
        GDALRasterBandH b = GDALGetRasterBand(d->ds, k + 1);
        if (descriptions && descriptions[k])
            GDALSetDescription((GDALMajorObjectH)b, descriptions[k]);
        if (has_nodata)
            GDALSetRasterNoDataValue(b, (double)nodata);
    }
    set_provenance(d->ds, opts ? opts->prov : NULL);
    for (size_t k = 0; opts && opts->meta && opts->meta[k]; k++) {
        char key[128];
        const char *val;
        if (split_kv(opts->meta[k], key, sizeof key, &val))
            GDALSetMetadataItem((GDALMajorObjectH)d->ds, key, val, opts->meta_domain);
    }
done:
    if (srs)
        OSRDestroySpatialReference(srs);
    gdal_end();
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
    int st = window_ok(d->path, &d->grid, i0, j0, nx, ny, err);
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
    gdal_begin();
    if (GDALRasterIO(GDALGetRasterBand(d->ds, band), GF_Write, (int)i0, (int)j0, (int)nx, (int)ny,
                     (void *)z, (int)nx, (int)ny, GDT_Float32, 0, 0) != CE_None)
        st = trav_error_set(err, TRAV_E_IO, "%s: write failed (%s)", d->path, gdal_msg());
    gdal_end();
    return st;
}

static int CPL_STDCALL cog_progress(double done, const char *msg, void *ud)
{
    (void)done;
    (void)msg;
    const raster_dst *d = ud;
    return !(d->stop && d->stop());
}

/* The temporary names of the COG copy: TMP.cog and GDAL's own overview
 * temporary next to it (removed by GDAL, and here again after a failure). */
static void cog_unlink(const char *tmp2)
{
    char x[4200];
    unlink(tmp2);
    snprintf(x, sizeof x, "%s.ovr.tmp", tmp2);
    unlink(x);
    snprintf(x, sizeof x, "%s.msk.ovr.tmp", tmp2);
    unlink(x);
}

/* d->tmp (a complete GeoTIFF) -> tmp2, a Cloud-Optimized GeoTIFF. */
static int cog_copy(raster_dst *d, const char *tmp2, trav_error *err)
{
    int st = TRAV_OK;
    GDALDatasetH src = GDALOpenEx(d->tmp, GDAL_OF_RASTER | GDAL_OF_READONLY, NULL, NULL, NULL);
    if (!src)
        return trav_error_set(err, TRAV_E_IO, "%s: cannot reopen the temporary GeoTIFF (%s)",
                              d->path, gdal_msg());
    CPLErrorReset();
    GDALDatasetH out = GDALCreateCopy(GDALGetDriverByName("COG"), tmp2, src, FALSE, d->cog_opts,
                                      cog_progress, d);
    if (!out) {
        if (d->stop && d->stop())
            st = trav_error_set(err, TRAV_E_CANCELLED, "%s: interrupted while writing the "
                                "Cloud-Optimized GeoTIFF", d->path);
        else
            st = trav_error_set(err, TRAV_E_IO, "%s: cannot write the Cloud-Optimized GeoTIFF "
                                "(%s)", d->path, gdal_msg());
    } else {
        CPLErrorReset();
        GDALClose(out);
        if (CPLGetLastErrorType() >= CE_Failure)
            st = trav_error_set(err, TRAV_E_IO, "%s: cannot write the Cloud-Optimized GeoTIFF "
                                "(%s)", d->path, gdal_msg());
    }
    GDALClose(src);
    return st;
}

int raster_dst_finish(raster_dst *d, trav_error *err)
{
    if (!d)
        return trav_error_set(err, TRAV_E_INVALID, "NULL raster");
    gdal_begin();
    CPLErrorReset();
    GDALClose(d->ds);
    d->ds = NULL;
    int st = TRAV_OK;
    if (CPLGetLastErrorType() >= CE_Failure)
        st = trav_error_set(err, TRAV_E_IO, "%s: write failed (%s)", d->path, gdal_msg());
    char *tmp2 = NULL;
    if (st == TRAV_OK && d->cog) {
        size_t n = strlen(d->tmp) + 8;
        if (!(tmp2 = malloc(n)))
            st = trav_error_set(err, TRAV_E_NOMEM, "out of memory");
        else {
            snprintf(tmp2, n, "%s.cog", d->tmp);
            st = cog_copy(d, tmp2, err);
            unlink(d->tmp); /* the GeoTIFF it was copied from */
            if (st == TRAV_OK) {
                mode_t um = umask(0);
                umask(um);
                chmod(tmp2, 0666 & ~um);
            }
        }
    }
    gdal_end();
    const char *from = tmp2 ? tmp2 : d->tmp;
    if (st == TRAV_OK && rename(from, d->path) != 0)
        st = trav_error_set(err, TRAV_E_IO, "%s: cannot rename the temporary file: %s", d->path,
                            strerror(errno));
    if (st) {
        unlink(d->tmp);
        if (tmp2)
            cog_unlink(tmp2);
    }
    free(tmp2);
    free(d->path);
    free(d->tmp);
    free(d->buf);
    CSLDestroy(d->cog_opts);
    free(d);
    return st;
}

void raster_dst_abort(raster_dst *d)
{
    if (!d)
        return;
    if (d->ds) {
        gdal_begin();
        GDALClose(d->ds);
        gdal_end();
    }
    unlink(d->tmp);
    free(d->path);
    free(d->tmp);
    free(d->buf);
    CSLDestroy(d->cog_opts);
    free(d);
}

const char *raster_dst_tmpname(const raster_dst *d) { return d ? d->tmp : NULL; }

void raster_set_cache_max(int64_t bytes)
{
    if (bytes > 0)
        GDALSetCacheMax64((GIntBig)bytes);
}

/* ---- DEMs: input checks (raster.h, docs/inputs.md) ------------------------ */

static void srs_describe(OGRSpatialReferenceH srs, char *buf, size_t n)
{
    const char *name = OSRGetName(srs);
    int geog = OSRIsGeographic(srs);
    const char *an = OSRGetAuthorityName(srs, geog ? "GEOGCS" : NULL);
    const char *ac = OSRGetAuthorityCode(srs, geog ? "GEOGCS" : NULL);
    if (an && ac)
        snprintf(buf, n, "%s (%s:%s)", name ? name : "unnamed", an, ac);
    else
        snprintf(buf, n, "%s", name ? name : "unnamed");
}

static void dem_warn(raster_dem_info *info, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
static void dem_warn(raster_dem_info *info, const char *fmt, ...)
{
    if (info->nwarn >= RASTER_DEM_MAX_WARN)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(info->warn[info->nwarn++], sizeof info->warn[0], fmt, ap);
    va_end(ap);
}

/* The CRS: geographic, geocentric and non-metre projected ones are refused,
 * none is a warning.  Runs before the grid checks, which would judge a cell
 * of 1e-6 degrees as a cell of 1e-6 m. */
static int dem_check_crs(GDALDatasetH ds, const char *path, raster_dem_info *info,
                         trav_error *err)
{
    OGRSpatialReferenceH srs = GDALGetSpatialRef(ds);
    if (!srs) {
        snprintf(info->crs, sizeof info->crs, "none");
        dem_warn(info,
                 "%s has no CRS: its coordinates are taken as metres, and the outputs will carry "
                 "no CRS either (assign the right one if you know it: gdal_edit.py -a_srs "
                 "EPSG:XXXX %s)",
                 path, path);
        return TRAV_OK;
    }
    srs_describe(srs, info->crs, sizeof info->crs);
    if (OSRIsGeographic(srs)) {
        double gt[6];
        char code[16] = "EPSG:326xx", why[200] = "xx = the UTM zone";
        if (GDALGetGeoTransform(ds, gt) == CE_None) {
            double lon = gt[0] + 0.5 * gt[1] * GDALGetRasterXSize(ds);
            double lat = gt[3] + 0.5 * gt[5] * GDALGetRasterYSize(ds);
            if (isfinite(lon) && isfinite(lat) && fabs(lon) <= 180 && fabs(lat) <= 90) {
                int zone = (int)floor((lon + 180.0) / 6.0) + 1;
                zone = zone < 1 ? 1 : (zone > 60 ? 60 : zone);
                snprintf(code, sizeof code, "EPSG:%d", (lat >= 0 ? 32600 : 32700) + zone);
                snprintf(why, sizeof why,
                         "%s = WGS 84 / UTM zone %d%c, the zone of the DEM's centre at "
                         "longitude %.4f, latitude %.4f",
                         code, zone, lat >= 0 ? 'N' : 'S', lon, lat);
            }
        }
        return trav_error_set(err, TRAV_E_FORMAT,
                              "%s: the CRS %s is geographic: its coordinates and cell size are "
                              "degrees, but trav works in metres; reproject the DEM to a "
                              "projected CRS in metres first, e.g. gdalwarp -t_srs %s -r bilinear "
                              "-tr C C %s DEM_m.tif (%s, or use your national grid; C = the "
                              "cell in metres)",
                              path, info->crs, code, path, why);
    }
    if (OSRIsGeocentric(srs))
        return trav_error_set(err, TRAV_E_FORMAT,
                              "%s: the CRS %s is geocentric: reproject the DEM to a projected "
                              "CRS in metres first (gdalwarp -t_srs EPSG:326xx)",
                              path, info->crs);
    char *unit = NULL;
    double f = OSRGetLinearUnits(srs, &unit);
    if (!(fabs(f - 1.0) <= 1e-9))
        return trav_error_set(err, TRAV_E_FORMAT,
                              "%s: the CRS %s measures in %s (%.10g m): trav needs metres; "
                              "reproject the DEM to a CRS in metres first (gdalwarp -t_srs "
                              "EPSG:XXXX)",
                              path, info->crs, unit && *unit ? unit : "another unit", f);
    return TRAV_OK;
}

static int is_image_interp(GDALColorInterp ci)
{
    switch (ci) {
    case GCI_RedBand: case GCI_GreenBand: case GCI_BlueBand: case GCI_AlphaBand:
    case GCI_PaletteIndex: case GCI_HueBand: case GCI_SaturationBand:
    case GCI_LightnessBand: case GCI_CyanBand: case GCI_MagentaBand: case GCI_YellowBand:
    case GCI_BlackBand: case GCI_YCbCr_YBand: case GCI_YCbCr_CbBand: case GCI_YCbCr_CrBand:
        return 1;
    default:
        return 0;
    }
}

static int unit_is_feet(const char *u)
{
    if (!u || !*u)
        return 0;
    char l[64];
    size_t k = 0;
    for (; u[k] && k + 1 < sizeof l; k++)
        l[k] = (char)(u[k] >= 'A' && u[k] <= 'Z' ? u[k] - 'A' + 'a' : u[k]);
    l[k] = 0;
    return strcmp(l, "ft") == 0 || strcmp(l, "us-ft") == 0 || strstr(l, "foot") ||
           strstr(l, "feet");
}

static int dem_check_bands(raster_src *s, const raster_dem_opts *o, raster_dem_info *info,
                           trav_error *err)
{
    const char *path = s->path;
    int nb = s->nbands;
    info->nbands = nb;
    /* an image (orthophoto, RGB, palette) is refused whatever band is asked */
    for (int k = 1; k <= nb; k++) {
        GDALRasterBandH b = GDALGetRasterBand(s->ds, k);
        GDALColorInterp ci = GDALGetRasterColorInterpretation(b);
        if (is_image_interp(ci) || GDALGetRasterColorTable(b))
            return trav_error_set(
                err, TRAV_E_FORMAT,
                "%s is an image, not a DEM: %d band%s of %s, band %d is %s; trav needs a "
                "heightmap (one band of heights in metres, float32); was an orthophoto given as "
                "the terrain?",
                path, nb, nb == 1 ? "" : "s", GDALGetDataTypeName(GDALGetRasterDataType(b)), k,
                GDALGetRasterColorTable(b) ? "a palette (colour table)"
                                           : GDALGetColorInterpretationName(ci));
    }
    int band = o->band > 0 ? o->band : 1;
    if (o->band <= 0 && nb > 1) {
        char list[256] = "";
        size_t used = 0;
        for (int k = 1; k <= nb && k <= 4 && used < sizeof list; k++) {
            const char *d = GDALGetDescription((GDALMajorObjectH)GDALGetRasterBand(s->ds, k));
            used += (size_t)snprintf(list + used, sizeof list - used, "%s%d%s%.40s%s",
                                     k > 1 ? ", " : "", k, d && *d ? " '" : "", d ? d : "",
                                     d && *d ? "'" : "");
        }
        if (nb > 4 && used < sizeof list)
            snprintf(list + used, sizeof list - used, ", ...");
        if (o->band_hint)
            return trav_error_set(err, TRAV_E_FORMAT,
                                  "%s has %d bands (%s): say which one holds the heights with "
                                  "%s",
                                  path, nb, list, o->band_hint);
        return trav_error_set(err, TRAV_E_FORMAT,
                              "%s has %d bands (%s): this command reads one band of heights; "
                              "extract it first, e.g. gdal_translate -b N %s dem.tif",
                              path, nb, list, path);
    }
    if (band > nb)
        return trav_error_set(err, TRAV_E_INVALID, "%s: band %d does not exist (the file has %d)",
                              path, band, nb);
    info->band = band;
    GDALRasterBandH b = GDALGetRasterBand(s->ds, band);
    GDALDataType dt = GDALGetRasterDataType(b);
    snprintf(info->type, sizeof info->type, "%s", GDALGetDataTypeName(dt));
    if (GDALDataTypeIsComplex(dt))
        return trav_error_set(err, TRAV_E_FORMAT, "%s: band %d is complex-valued (%s), not heights",
                              path, band, info->type);
    if (GDALGetDataTypeSizeBits(dt) <= 8)
        return trav_error_set(err, TRAV_E_FORMAT,
                              "%s: band %d holds 8-bit values (%s): an image or a classification, "
                              "not heights (0..255 in steps of 1); a DEM needs heights in metres "
                              "as float32 (or at least 16-bit integers with a scale)",
                              path, band, info->type);
    int hs = 0, ho = 0;
    double sc = GDALGetRasterScale(b, &hs), of = GDALGetRasterOffset(b, &ho);
    info->scale = hs ? sc : 1.0;
    info->offset = ho ? of : 0.0;
    hs = info->scale != 1.0 || info->offset != 0.0; /* some drivers report 1 and 0 as set */
    if (!isfinite(info->scale) || info->scale == 0.0 || !isfinite(info->offset))
        return trav_error_set(err, TRAV_E_FORMAT, "%s: band %d has a scale of %g and an offset "
                              "of %g: not usable heights", path, band, info->scale, info->offset);
    const char *unit = GDALGetRasterUnitType(b);
    if (unit_is_feet(unit))
        return trav_error_set(err, TRAV_E_FORMAT,
                              "%s: band %d holds heights in %s: trav needs metres; convert them "
                              "first, e.g. gdal_calc.py -A %s --calc=\"A*0.3048\" "
                              "--outfile=dem_m.tif (and reproject if the CRS is in feet too)",
                              path, band, unit, path);
    if (GDALDataTypeIsInteger(dt)) {
        info->step_m = fabs(info->scale);
        if (info->step_m > RASTER_DEM_QUANT_OK_M)
            dem_warn(info,
                     "%s: the heights are %s integers%s, quantised in steps of %g m: the network "
                     "sees the steps as terraces and small walls (smooth ground stored in 1 m "
                     "steps gives many poor cells); use a floating-point (float32) DEM if you "
                     "have one",
                     path, info->type, hs ? " with a scale" : " without a scale", info->step_m);
    }
    info->nodata = GDALGetRasterNoDataValue(b, &info->has_nodata);
    s->dem = 1;
    s->band = band;
    s->nodata_mode = o->nodata;
    s->has_nd = info->has_nodata;
    s->nd = info->nodata;
    s->scale = info->scale;
    s->offset = info->offset;
    snprintf(s->nodata_hint, sizeof s->nodata_hint, "%s", o->nodata_hint ? o->nodata_hint : "");
    return TRAV_OK;
}

int raster_dem_open(const char *path, const raster_dem_opts *opts, raster_src **out,
                    raster_georef *geo, raster_dem_info *info, trav_error *err)
{
    raster_dem_opts o0;
    raster_dem_info local;
    memset(&o0, 0, sizeof o0);
    if (!opts)
        opts = &o0;
    if (!info)
        info = &local;
    memset(info, 0, sizeof *info);
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "output pointer is NULL");
    *out = NULL;
    gdal_begin();
    raster_src *s = calloc(1, sizeof *s);
    int st = s ? open_ds(path, &s->ds, err) : trav_error_set(err, TRAV_E_NOMEM, "out of memory");
    if (st == TRAV_OK && !(s->path = strdup(path)))
        st = trav_error_set(err, TRAV_E_NOMEM, "out of memory");
    if (st == TRAV_OK)
        st = dem_check_crs(s->ds, path, info, err);
    if (st == TRAV_OK)
        st = georef_from_ds_ex(s->ds, path, &s->geo, 1, err);
    if (st == TRAV_OK) {
        s->nbands = GDALGetRasterCount(s->ds);
        if (s->nbands < 1)
            st = trav_error_set(err, TRAV_E_FORMAT, "%s: no raster bands", path);
    }
    if (st == TRAV_OK)
        st = dem_check_bands(s, opts, info, err);
    if (st == TRAV_OK && s->geo.grid.cell_m > RASTER_DEM_COARSE_M)
        dem_warn(info,
                 "%s: the cell of %g m is much coarser than the 0.156 m spacing of the network's "
                 "local heightmap: the maps lose the small features the network uses (the "
                 "paper: errors below 10 %% need a cell of 0.25 m or finer)",
                 path, s->geo.grid.cell_m);
    gdal_end();
    if (st) {
        raster_src_close(s);
        return st;
    }
    if (geo)
        *geo = s->geo;
    *out = s;
    return TRAV_OK;
}

static int is_typical_nodata(double v)
{
    return v == -9999.0 || v == -32768.0 || v == -32767.0 || v == 32767.0 || v == 65535.0 ||
           v == -99999.0 || v == -999.0 || fabs(v) > 3e38;
}

int raster_dem_read(raster_src *s, int64_t i0, int64_t j0, int64_t nx, int64_t ny,
                    trav_hmap **out, uint8_t **holes, size_t *n_holes, trav_error *err)
{
    if (!s || !out)
        return trav_error_set(err, TRAV_E_INVALID, "NULL raster or output");
    *out = NULL;
    if (holes)
        *holes = NULL;
    if (n_holes)
        *n_holes = 0;
    if (!s->dem)
        return trav_error_set(err, TRAV_E_INVALID, "%s: not opened with raster_dem_open", s->path);
    int st = window_ok(s->path, &s->geo.grid, i0, j0, nx, ny, err);
    if (st)
        return st;
    const trav_grid *fg = &s->geo.grid;
    trav_grid g = {nx, ny, fg->cell_m, fg->x0_m + (double)i0 * fg->cell_m,
                   fg->y0_m - (double)j0 * fg->cell_m};
    trav_hmap *hm = NULL;
    trav_error e2;
    if (trav_hmap_create(&g, NULL, &hm, &e2) != TRAV_OK)
        return trav_error_set(err, e2.status, "%s: window %lld x %lld: %s", s->path,
                              (long long)nx, (long long)ny, e2.msg);
    float *z = trav_hmap_data_mut(hm);
    int has_nd = 0;
    double nd = 0;
    uint8_t *mask = NULL;
    st = read_window(s, s->band, i0, j0, nx, ny, z, &has_nd, &nd, err);
    const size_t n = (size_t)nx * (size_t)ny;
    size_t nh = 0, first = 0;
    if (st == TRAV_OK) {
        const float ndf = (float)nd;
        const int nd_cmp = has_nd && !isnan(nd);
        for (size_t k = 0; k < n; k++)
            if (!isfinite(z[k]) || (nd_cmp && z[k] == ndf)) {
                if (!nh++)
                    first = k;
            }
        if (nh && s->nodata_mode != RASTER_NODATA_MASK) {
            size_t row = first / (size_t)nx + (size_t)j0, col = first % (size_t)nx + (size_t)i0;
            float v = z[first];
            st = trav_error_set(
                err, TRAV_E_NONFINITE,
                "%s: band %d has %zu nodata/NaN cell%s%s (first at row %zu, col %zu, x %.3f, "
                "y %.3f: %s); fill them first, e.g. with gdal_fillnodata.py%s%s",
                s->path, s->band, nh, nh == 1 ? "" : "s",
                (nx == fg->nx && ny == fg->ny) ? "" : " in the window read", row, col,
                fg->x0_m + (double)col * fg->cell_m, fg->y0_m - (double)row * fg->cell_m,
                isnan(v) ? "NaN" : isinf(v) ? "infinite" : "nodata",
                s->nodata_hint[0] ? ", " : "", s->nodata_hint);
        } else if (nh) {
            if (!holes)
                st = trav_error_set(err, TRAV_E_INVALID, "%s: holes but no mask", s->path);
            else if (!(mask = calloc(n, 1)))
                st = trav_error_set(err, TRAV_E_NOMEM, "out of memory for the hole mask");
            for (size_t k = 0; st == TRAV_OK && k < n; k++)
                if (!isfinite(z[k]) || (nd_cmp && z[k] == ndf))
                    mask[k] = 1;
        }
    }
    /* stored values -> metres */
    if (st == TRAV_OK && (s->scale != 1.0 || s->offset != 0.0))
        for (size_t k = 0; k < n; k++)
            if (!mask || !mask[k])
                z[k] = (float)((double)z[k] * s->scale + s->offset);
    /* plausible heights */
    for (size_t k = 0; st == TRAV_OK && k < n; k++) {
        if (mask && mask[k])
            continue;
        double v = z[k];
        if (v >= RASTER_DEM_MIN_M && v <= RASTER_DEM_MAX_M)
            continue;
        size_t row = k / (size_t)nx + (size_t)j0, col = k % (size_t)nx + (size_t)i0;
        char why[320];
        if (v < RASTER_DEM_MIN_M || is_typical_nodata(v))
            snprintf(why, sizeof why,
                     "if %g marks missing data, tag it as nodata (gdal_edit.py -a_nodata %g %s, "
                     "or gdal_translate -a_nodata %g in.tif out.tif)",
                     v, v, s->path, v);
        else
            snprintf(why, sizeof why, "heights in another unit, or missing data without a "
                                      "nodata tag?");
        st = trav_error_set(err, TRAV_E_RANGE,
                            "%s: band %d: height %g m at row %zu, col %zu (x %.3f, y %.3f) is "
                            "outside the plausible range [%g, %g] m; %s",
                            s->path, s->band, v, row, col, fg->x0_m + (double)col * fg->cell_m,
                            fg->y0_m - (double)row * fg->cell_m, RASTER_DEM_MIN_M,
                            RASTER_DEM_MAX_M, why);
    }
    /* steps between neighbours */
    for (int64_t j = 0; st == TRAV_OK && j < ny; j++)
        for (int64_t i = 0; st == TRAV_OK && i < nx; i++) {
            size_t k = (size_t)j * (size_t)nx + (size_t)i;
            if (mask && mask[k])
                continue;
            for (int d = 0; d < 2; d++) {
                int64_t i2 = i + (d == 0), j2 = j + (d == 1);
                if (i2 >= nx || j2 >= ny)
                    continue;
                size_t k2 = (size_t)j2 * (size_t)nx + (size_t)i2;
                if (mask && mask[k2])
                    continue;
                double dz = (double)z[k2] - (double)z[k];
                if (!(fabs(dz) > RASTER_DEM_MAX_STEP_M))
                    continue;
                long long r1 = j + j0, c1 = i + i0, r2 = j2 + j0, c2 = i2 + i0;
                st = trav_error_set(
                    err, TRAV_E_RANGE,
                    "%s: band %d: the height jumps by %.2f m between row %lld, col %lld (x %.3f, "
                    "y %.3f, %.2f m) and row %lld, col %lld (%.2f m): more than %g m between "
                    "neighbouring cells is not ground (a spike, or missing data without a nodata "
                    "tag?); fix those cells, or tag them as nodata",
                    s->path, s->band, fabs(dz), r1, c1, fg->x0_m + (double)c1 * fg->cell_m,
                    fg->y0_m - (double)r1 * fg->cell_m, (double)z[k], r2, c2, (double)z[k2],
                    RASTER_DEM_MAX_STEP_M);
                break;
            }
        }
    if (st == TRAV_OK && mask) {
        /* a finite height under the holes: the sweep leaves every patch
         * touching them out of the maps, so its value never shows */
        double sum = 0;
        size_t cnt = 0;
        for (size_t k = 0; k < n; k++)
            if (!mask[k]) {
                sum += z[k];
                cnt++;
            }
        float fill = cnt ? (float)(sum / (double)cnt) : 0.0f;
        for (size_t k = 0; k < n; k++)
            if (mask[k])
                z[k] = fill;
    }
    if (st) {
        free(mask);
        trav_hmap_destroy(hm);
        return st;
    }
    if (holes)
        *holes = mask;
    if (n_holes)
        *n_holes = nh;
    *out = hm;
    return TRAV_OK;
}

int raster_read_dem(const char *path, const raster_dem_opts *opts, trav_hmap **out,
                    raster_georef *geo, raster_dem_info *info, trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "output pointer is NULL");
    *out = NULL;
    raster_dem_opts o;
    memset(&o, 0, sizeof o);
    if (opts)
        o = *opts;
    o.nodata = RASTER_NODATA_REFUSE; /* a heightmap in memory has no holes */
    raster_src *s = NULL;
    raster_georef g;
    int st = raster_dem_open(path, &o, &s, &g, info, err);
    if (st)
        return st;
    if (g.grid.nx * g.grid.ny > RASTER_MAX_VALUES)
        st = trav_error_set(err, TRAV_E_INVALID, "%s: %lld x %lld raster is too large", path,
                            (long long)g.grid.nx, (long long)g.grid.ny);
    if (st == TRAV_OK)
        st = raster_dem_read(s, 0, 0, g.grid.nx, g.grid.ny, out, NULL, NULL, err);
    raster_src_close(s);
    if (st == TRAV_OK && geo)
        *geo = g;
    return st;
}

int raster_dem_fingerprint(raster_src *s, uint32_t *crc_out, trav_error *err)
{
    if (!s || !crc_out || !s->dem)
        return trav_error_set(err, TRAV_E_INVALID, "no DEM to fingerprint");
    const trav_grid *g = &s->geo.grid;
    char head[8192];
    int hn = snprintf(head, sizeof head, "grid=%lld,%lld,%.17g,%.17g,%.17g crs=%s band=%d "
                      "nodata=%d,%.17g scale=%.17g,%.17g",
                      (long long)g->nx, (long long)g->ny, g->cell_m, g->x0_m, g->y0_m,
                      s->geo.crs_wkt, s->band, s->has_nd, s->has_nd ? s->nd : 0.0, s->scale,
                      s->offset);
    uLong crc = crc32(0L, Z_NULL, 0);
    crc = crc32(crc, (const Bytef *)head, (uInt)(hn < (int)sizeof head ? hn : (int)sizeof head - 1));
    for (int a = 0; a <= 16; a++)
        for (int b = 0; b <= 16; b++) {
            int64_t i = (int64_t)llround((double)b * (double)(g->nx - 1) / 16.0);
            int64_t j = (int64_t)llround((double)a * (double)(g->ny - 1) / 16.0);
            float v;
            int has_nd;
            double nd;
            int st = read_window(s, s->band, i, j, 1, 1, &v, &has_nd, &nd, err);
            if (st)
                return st;
            uint32_t bits;
            if (isnan(v))
                v = NAN; /* one NaN pattern */
            memcpy(&bits, &v, sizeof bits);
            unsigned char le[4] = {(unsigned char)bits, (unsigned char)(bits >> 8),
                                   (unsigned char)(bits >> 16), (unsigned char)(bits >> 24)};
            crc = crc32(crc, le, 4);
        }
    *crc_out = (uint32_t)crc;
    return TRAV_OK;
}

int raster_crs_same(const char *a, const char *b)
{
    int ea = !a || !*a, eb = !b || !*b;
    if (ea || eb)
        return ea == eb;
    if (strcmp(a, b) == 0)
        return 1;
    gdal_begin();
    OGRSpatialReferenceH sa = OSRNewSpatialReference(NULL), sb = OSRNewSpatialReference(NULL);
    int same = sa && sb && OSRSetFromUserInput(sa, a) == OGRERR_NONE &&
               OSRSetFromUserInput(sb, b) == OGRERR_NONE && OSRIsSame(sa, sb);
    if (sa)
        OSRDestroySpatialReference(sa);
    if (sb)
        OSRDestroySpatialReference(sb);
    gdal_end();
    return same;
}

const char *const *raster_src_meta_list(const raster_src *s, const char *domain)
{
    if (!s)
        return NULL;
    return (const char *const *)GDALGetMetadata((GDALMajorObjectH)s->ds, domain);
}

/* ---- Output options and provenance ----------------------------------------- */

typedef struct {
    char msg[1024];
} err_collect;

static void CPL_STDCALL collect_errors(CPLErr cls, CPLErrorNum num, const char *msg)
{
    (void)num;
    err_collect *c = CPLGetErrorHandlerUserData();
    if (!c || cls < CE_Warning || !msg)
        return;
    size_t u = strlen(c->msg);
    if (u + 3 < sizeof c->msg)
        snprintf(c->msg + u, sizeof c->msg - u, "%s%s", u ? "; " : "", msg);
}

int raster_check_creation_options(int cog, const char *const *co, trav_error *err)
{
    const char *dn = cog ? "COG" : "GTiff";
    for (size_t k = 0; co && co[k]; k++) {
        char key[128];
        const char *val;
        if (!split_kv(co[k], key, sizeof key, &val))
            return trav_error_set(err, TRAV_E_INVALID,
                                  "--co '%s': give a creation option as NAME=VALUE (e.g. "
                                  "COMPRESS=ZSTD)", co[k]);
    }
    gdal_begin();
    GDALDriverH drv = GDALGetDriverByName(dn);
    int st = TRAV_OK;
    if (!drv) {
        st = trav_error_set(err, TRAV_E_UNSUPPORTED, "GDAL %s has no %s driver%s",
                            GDALVersionInfo("RELEASE_NAME"), dn,
                            cog ? " (GDAL >= 3.1 writes Cloud-Optimized GeoTIFFs)" : "");
        gdal_end();
        return st;
    }
    char **l = NULL;
    for (size_t k = 0; co && co[k]; k++)
        l = CSLAddString(l, co[k]);
    err_collect c;
    c.msg[0] = 0;
    CPLPushErrorHandlerEx(collect_errors, &c);
    int ok = l ? GDALValidateCreationOptions(drv, l) : TRUE;
    CPLPopErrorHandler();
    CSLDestroy(l);
    if (!ok)
        st = trav_error_set(err, TRAV_E_INVALID,
                            "--co: %s (the %s driver's creation options: "
                            "https://gdal.org/drivers/raster/%s.html)",
                            c.msg[0] ? c.msg : "an option GDAL does not accept", dn,
                            cog ? "cog" : "gtiff");
    gdal_end();
    return st;
}

static int shell_safe(const char *a)
{
    if (!*a)
        return 0;
    for (const char *p = a; *p; p++)
        if (!((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9') ||
              strchr("_-+=.,:/@%", *p)))
            return 0;
    return 1;
}

void raster_command_line(char *buf, size_t n)
{
    if (!n)
        return;
    buf[0] = 0;
    FILE *f = fopen("/proc/self/cmdline", "rb");
    if (!f)
        return;
    size_t u = 0;
    int trunc = 0;
    char arg[4096];
    size_t al = 0;
    int c;
    for (;;) {
        c = fgetc(f);
        if (c != EOF && c != 0) {
            if (al + 1 < sizeof arg)
                arg[al++] = (char)c;
            continue;
        }
        if (c == EOF && al == 0)
            break;
        arg[al] = 0;
        /* one argument: plain, or in single quotes with ' as '\'' */
        char q[8300];
        size_t qn = 0;
        if (shell_safe(arg)) {
            qn = (size_t)snprintf(q, sizeof q, "%s", arg);
        } else {
            q[qn++] = '\'';
            for (const char *p = arg; *p && qn + 6 < sizeof q; p++) {
                if (*p == '\'') {
                    memcpy(q + qn, "'\\''", 4);
                    qn += 4;
                } else {
                    q[qn++] = *p;
                }
            }
            q[qn++] = '\'';
            q[qn] = 0;
        }
        if (u + (u ? 1 : 0) + qn + 4 >= n) {
            trunc = 1;
            break;
        }
        u += (size_t)snprintf(buf + u, n - u, "%s%s", u ? " " : "", q);
        al = 0;
        if (c == EOF)
            break;
    }
    fclose(f);
    if (trunc && u + 4 < n)
        snprintf(buf + u, n - u, " ...");
}

/* SHA-256 (FIPS 180-4). */
typedef struct {
    uint32_t h[8];
    uint64_t len;
    unsigned char blk[64];
    size_t nb;
} sha256_ctx;

static const uint32_t sha256_k[64] = {
    0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4,
    0xab1c5ed5, 0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe,
    0x9bdc06a7, 0xc19bf174, 0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f,
    0x4a7484aa, 0x5cb0a9dc, 0x76f988da, 0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7,
    0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967, 0x27b70a85, 0x2e1b2138, 0x4d2c6dfc,
    0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85, 0xa2bfe8a1, 0xa81a664b,
    0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070, 0x19a4c116,
    0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
    0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7,
    0xc67178f2};

#define ROR32(x, r) (((x) >> (r)) | ((x) << (32 - (r))))

static void sha256_block(sha256_ctx *c, const unsigned char *p)
{
    uint32_t w[64];
    for (int i = 0; i < 16; i++)
        w[i] = (uint32_t)p[4 * i] << 24 | (uint32_t)p[4 * i + 1] << 16 |
               (uint32_t)p[4 * i + 2] << 8 | (uint32_t)p[4 * i + 3];
    for (int i = 16; i < 64; i++) {
        uint32_t s0 = ROR32(w[i - 15], 7) ^ ROR32(w[i - 15], 18) ^ (w[i - 15] >> 3);
        uint32_t s1 = ROR32(w[i - 2], 17) ^ ROR32(w[i - 2], 19) ^ (w[i - 2] >> 10);
        w[i] = w[i - 16] + s0 + w[i - 7] + s1;
    }
    uint32_t a = c->h[0], b = c->h[1], cc = c->h[2], d = c->h[3], e = c->h[4], f = c->h[5],
             g = c->h[6], h = c->h[7];
    for (int i = 0; i < 64; i++) {
        uint32_t t1 = h + (ROR32(e, 6) ^ ROR32(e, 11) ^ ROR32(e, 25)) + ((e & f) ^ (~e & g)) +
                      sha256_k[i] + w[i];
        uint32_t t2 = (ROR32(a, 2) ^ ROR32(a, 13) ^ ROR32(a, 22)) + ((a & b) ^ (a & cc) ^ (b & cc));
        h = g;
        g = f;
        f = e;
        e = d + t1;
        d = cc;
        cc = b;
        b = a;
        a = t1 + t2;
    }
    c->h[0] += a;
    c->h[1] += b;
    c->h[2] += cc;
    c->h[3] += d;
    c->h[4] += e;
    c->h[5] += f;
    c->h[6] += g;
    c->h[7] += h;
}

static void sha256_init(sha256_ctx *c)
{
    static const uint32_t h0[8] = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                                   0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
    memcpy(c->h, h0, sizeof h0);
    c->len = 0;
    c->nb = 0;
}

static void sha256_update(sha256_ctx *c, const unsigned char *p, size_t n)
{
    c->len += n;
    while (n) {
        size_t k = 64 - c->nb < n ? 64 - c->nb : n;
        memcpy(c->blk + c->nb, p, k);
        c->nb += k;
        p += k;
        n -= k;
        if (c->nb == 64) {
            sha256_block(c, c->blk);
            c->nb = 0;
        }
    }
}

static void sha256_final(sha256_ctx *c, unsigned char out[32])
{
    uint64_t bits = c->len * 8;
    unsigned char pad = 0x80, zero = 0, lb[8];
    sha256_update(c, &pad, 1);
    while (c->nb != 56)
        sha256_update(c, &zero, 1);
    for (int i = 0; i < 8; i++)
        lb[i] = (unsigned char)(bits >> (56 - 8 * i));
    sha256_update(c, lb, 8);
    for (int i = 0; i < 8; i++) {
        out[4 * i] = (unsigned char)(c->h[i] >> 24);
        out[4 * i + 1] = (unsigned char)(c->h[i] >> 16);
        out[4 * i + 2] = (unsigned char)(c->h[i] >> 8);
        out[4 * i + 3] = (unsigned char)c->h[i];
    }
}

int raster_file_sha256(const char *path, char hex[65])
{
    hex[0] = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    sha256_ctx c;
    sha256_init(&c);
    unsigned char buf[65536];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, f)) > 0)
        sha256_update(&c, buf, n);
    int bad = ferror(f);
    int e = errno;
    fclose(f);
    if (bad) {
        errno = e;
        return -1;
    }
    unsigned char d[32];
    sha256_final(&c, d);
    for (int i = 0; i < 32; i++)
        snprintf(hex + 2 * i, 3, "%02x", d[i]);
    return 0;
}

static void print_meta(FILE *f, GDALMajorObjectH o, const char *domain, const char *title)
{
    char **md = GDALGetMetadata(o, domain);
    if (!md || !md[0])
        return;
    fprintf(f, "%s\n", title);
    for (size_t k = 0; md[k]; k++)
        fprintf(f, "  %s\n", md[k]);
}

int raster_print_info(const char *path, FILE *f, trav_error *err)
{
    gdal_begin();
    GDALDatasetH ds;
    int st = open_ds(path, &ds, err);
    if (st) {
        gdal_end();
        return st;
    }
    int nx = GDALGetRasterXSize(ds), ny = GDALGetRasterYSize(ds), nb = GDALGetRasterCount(ds);
    GDALDriverH drv = GDALGetDatasetDriver(ds);
    fprintf(f, "file          %s\n", path);
    fprintf(f, "driver        %s\n", drv ? GDALGetDriverShortName(drv) : "?");
    GDALRasterBandH b1 = nb > 0 ? GDALGetRasterBand(ds, 1) : NULL;
    fprintf(f, "size          %d x %d pixels, %d band%s%s%s\n", nx, ny, nb, nb == 1 ? "" : "s",
            b1 ? " of " : "", b1 ? GDALGetDataTypeName(GDALGetRasterDataType(b1)) : "");
    double gt[6];
    if (GDALGetGeoTransform(ds, gt) == CE_None)
        fprintf(f, "pixel         %.10g x %.10g m; edges [%.3f, %.3f] x [%.3f, %.3f]\n", gt[1],
                -gt[5], gt[0], gt[0] + gt[1] * nx, gt[3] + gt[5] * ny, gt[3]);
    char crs[300];
    const char *wkt = GDALGetProjectionRef(ds);
    raster_crs_describe(wkt, crs, sizeof crs);
    fprintf(f, "crs           %s\n", crs);
    if (b1) {
        int bx = 0, by = 0;
        GDALGetBlockSize(b1, &bx, &by);
        fprintf(f, "blocks        %d x %d\n", bx, by);
        const char *comp = GDALGetMetadataItem((GDALMajorObjectH)ds, "COMPRESSION",
                                               "IMAGE_STRUCTURE");
        const char *pred = GDALGetMetadataItem((GDALMajorObjectH)ds, "PREDICTOR",
                                               "IMAGE_STRUCTURE");
        const char *lay = GDALGetMetadataItem((GDALMajorObjectH)ds, "LAYOUT", "IMAGE_STRUCTURE");
        const char *il = GDALGetMetadataItem((GDALMajorObjectH)ds, "INTERLEAVE",
                                             "IMAGE_STRUCTURE");
        fprintf(f, "compression   %s\n", comp ? comp : "none");
        if (pred)
            fprintf(f, "predictor     %s\n", pred);
        if (il)
            fprintf(f, "interleave    %s\n", il);
        fprintf(f, "layout        %s\n",
                lay && !strcmp(lay, "COG") ? "COG (Cloud-Optimized GeoTIFF)" : (lay ? lay : "-"));
        int no = GDALGetOverviewCount(b1);
        fprintf(f, "overviews     %d", no);
        for (int k = 0; k < no; k++) {
            GDALRasterBandH o = GDALGetOverview(b1, k);
            fprintf(f, "%s%d x %d", k ? ", " : ": ", o ? GDALGetRasterBandXSize(o) : 0,
                    o ? GDALGetRasterBandYSize(o) : 0);
        }
        fprintf(f, "\n");
        int has_nd = 0;
        double nd = GDALGetRasterNoDataValue(b1, &has_nd);
        if (has_nd)
            fprintf(f, "nodata        %g\n", nd);
    }
    print_meta(f, (GDALMajorObjectH)ds, NULL, "metadata:");
    print_meta(f, (GDALMajorObjectH)ds, "TRAV_SWEEP", "metadata (domain TRAV_SWEEP):");
    if (nb > 0) {
        fprintf(f, "bands:\n");
        for (int k = 1; k <= nb; k++) {
            const char *d = GDALGetDescription((GDALMajorObjectH)GDALGetRasterBand(ds, k));
            fprintf(f, "  %d  %s\n", k, d && *d ? d : "-");
        }
    }
    GDALClose(ds);
    gdal_end();
    return TRAV_OK;
}
