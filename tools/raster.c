/* GDAL raster I/O for the tools (see raster.h): GDAL's set-up, georeferences,
 * whole-raster reads and CRS descriptions.  GDAL's own error printing is
 * silenced; its last message goes into the trav_error instead.  The windowed
 * reader, the writer, the DEM checks and the provenance helpers are in
 * raster_src.c, raster_dst.c, raster_dem.c, raster_provenance.c
 * (tools/raster_internal.h). */
#include "raster_internal.h"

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

void raster_gdal_begin(void)
{
    static int registered;
    if (!registered) {
        GDALAllRegister();
        registered = 1;
    }
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
}

void raster_gdal_end(void) { CPLPopErrorHandler(); }

const char *raster_gdal_msg(void)
{
    const char *m = CPLGetLastErrorMsg();
    return m && *m ? m : "unknown GDAL error";
}

int raster_open_ds(const char *path, GDALDatasetH *ds, trav_error *err)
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

int raster_georef_from_ds(GDALDatasetH ds, const char *path, raster_georef *geo,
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
        /* check cell and origin on a small grid of the same cells; a single
         * row or column of pixels is a map (raster_dst writes them), and a
         * heightmap's 2 x 2 minimum is trav_hmap_create's to enforce */
        trav_grid g = geo->grid;
        g.nx = 2;
        g.ny = 2;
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
    return raster_georef_from_ds(ds, path, geo, 0, err);
}

/* Heights beyond this are refused: no terrain is 10,000 km high, and such
 * values (e.g. a float64 raster's 1e39 that GDAL clamps to FLT_MAX) overflow
 * the float arithmetic downstream to inf/NaN. */
#define RASTER_MAX_ABS_HEIGHT 1e7


int raster_check_cells(const char *path, const trav_grid *full, int band, const float *z,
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
    return raster_check_cells(path, &geo->grid, band, z, 0, 0, geo->grid.nx, geo->grid.ny, has_nd,
                           nd, err);
}

/* Holes (nodata, NaN, inf) -> NaN, counted; the finite heights checked as
 * raster_check_cells checks them. */
static int holes_to_nan(const char *path, int band, float *z, size_t n, int has_nd, double nd,
                        int64_t *n_holes, trav_error *err)
{
    float ndf = (float)nd;
    int64_t holes = 0;
    for (size_t k = 0; k < n; k++) {
        if (!isfinite(z[k]) || (has_nd && !isnan(nd) && z[k] == ndf)) {
            z[k] = NAN;
            holes++;
        } else if (fabsf(z[k]) > RASTER_MAX_ABS_HEIGHT) {
            return trav_error_set(err, TRAV_E_RANGE,
                                  "%s: band %d: height %g is beyond +-%g m; is it a heightmap "
                                  "in metres?",
                                  path, band, (double)z[k], RASTER_MAX_ABS_HEIGHT);
        }
    }
    if (holes == (int64_t)n)
        return trav_error_set(err, TRAV_E_NONFINITE, "%s: band %d has no data (every cell is "
                              "nodata or NaN)", path, band);
    *n_holes = holes;
    return TRAV_OK;
}

/* raster_read, and with n_holes != NULL raster_read_holes. */
static int read_band(const char *path, int band, trav_hmap **out, raster_georef *geo,
                     int64_t *n_holes, trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "output pointer is NULL");
    *out = NULL;
    raster_georef local;
    if (!geo)
        geo = &local;
    raster_gdal_begin();
    GDALDatasetH ds;
    int st = raster_open_ds(path, &ds, err);
    if (st) {
        raster_gdal_end();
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
                            raster_gdal_msg());
        goto done;
    }
    int has_nd = 0;
    double nd = GDALGetRasterNoDataValue(b, &has_nd);
    if (n_holes)
        st = holes_to_nan(path, band, z, (size_t)geo->grid.nx * (size_t)geo->grid.ny, has_nd, nd,
                          n_holes, err);
    else
        st = check_cells(path, geo, band, z, has_nd, nd, err);
done:
    GDALClose(ds);
    raster_gdal_end();
    if (st) {
        trav_hmap_destroy(hm);
        return st;
    }
    *out = hm;
    return TRAV_OK;
}

int raster_read(const char *path, int band, trav_hmap **out, raster_georef *geo,
                trav_error *err)
{
    return read_band(path, band, out, geo, NULL, err);
}

int raster_read_holes(const char *path, int band, trav_hmap **out, raster_georef *geo,
                      int64_t *n_holes, trav_error *err)
{
    int64_t local = 0;
    return read_band(path, band, out, geo, n_holes ? n_holes : &local, err);
}

void raster_free_all(int nbands, float *bands, char **names)
{
    for (int k = 0; names && k < nbands; k++)
        free(names[k]);
    free(names);
    free(bands);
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
    raster_gdal_begin();
    GDALDatasetH ds;
    int st = raster_open_ds(path, &ds, err);
    if (st) {
        raster_gdal_end();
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
                                raster_gdal_msg());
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
    raster_gdal_end();
    if (st) {
        raster_free_all(nb, data, nm);
        return st;
    }
    *nbands = nb;
    *bands = data;
    if (names)
        *names = nm;
    return TRAV_OK;
}

void raster_georef_local(raster_georef *geo, const trav_grid *g)
{
    memset(geo, 0, sizeof *geo);
    geo->grid = *g;
}

void raster_srs_describe(OGRSpatialReferenceH srs, char *buf, size_t n)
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

void raster_crs_describe(const char *crs_wkt, char *buf, size_t n)
{
    if (!n)
        return;
    if (!crs_wkt || !*crs_wkt) {
        snprintf(buf, n, "none");
        return;
    }
    raster_gdal_begin();
    OGRSpatialReferenceH srs = OSRNewSpatialReference(NULL);
    if (srs && OSRSetFromUserInput(srs, crs_wkt) == OGRERR_NONE) {
        raster_srs_describe(srs, buf, n);
    } else {
        snprintf(buf, n, "unparsed: %.60s", crs_wkt);
    }
    if (srs)
        OSRDestroySpatialReference(srs);
    raster_gdal_end();
}

int raster_crs_same(const char *a, const char *b)
{
    int ea = !a || !*a, eb = !b || !*b;
    if (ea || eb)
        return ea == eb;
    if (strcmp(a, b) == 0)
        return 1;
    raster_gdal_begin();
    OGRSpatialReferenceH sa = OSRNewSpatialReference(NULL), sb = OSRNewSpatialReference(NULL);
    int same = sa && sb && OSRSetFromUserInput(sa, a) == OGRERR_NONE &&
               OSRSetFromUserInput(sb, b) == OGRERR_NONE && OSRIsSame(sa, sb);
    if (sa)
        OSRDestroySpatialReference(sa);
    if (sb)
        OSRDestroySpatialReference(sb);
    raster_gdal_end();
    return same;
}

void raster_set_cache_max(int64_t bytes)
{
    if (bytes > 0)
        GDALSetCacheMax64((GIntBig)bytes);
}
