/* Windowed reads of a raster opened once (raster_src; tools/raster.h). */
#include "raster_internal.h"

#include <cpl_error.h>
#include <gdal.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

int raster_src_start(const char *path, raster_src **out, trav_error *err)
{
    raster_src *s = calloc(1, sizeof *s);
    *out = s;
    int st = s ? raster_open_ds(path, &s->ds, err) : trav_error_set(err, TRAV_E_NOMEM, "out of memory");
    if (st == TRAV_OK && !(s->path = strdup(path)))
        st = trav_error_set(err, TRAV_E_NOMEM, "out of memory");
    return st;
}

int raster_src_describe(raster_src *s, trav_error *err)
{
    int st = raster_georef_from_ds(s->ds, s->path, &s->geo, 1, err);
    if (st == TRAV_OK) {
        s->nbands = GDALGetRasterCount(s->ds);
        if (s->nbands < 1)
            st = trav_error_set(err, TRAV_E_FORMAT, "%s: no raster bands", s->path);
    }
    return st;
}

int raster_src_finish(raster_src *s, int st, raster_src **out, raster_georef *geo)
{
    raster_gdal_end();
    if (st) {
        raster_src_close(s);
        return st;
    }
    if (geo)
        *geo = s->geo;
    *out = s;
    return TRAV_OK;
}

int raster_src_open(const char *path, raster_src **out, raster_georef *geo, trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "output pointer is NULL");
    *out = NULL;
    raster_gdal_begin();
    raster_src *s;
    int st = raster_src_start(path, &s, err);
    if (st == TRAV_OK)
        st = raster_src_describe(s, err);
    return raster_src_finish(s, st, out, geo);
}

void raster_src_close(raster_src *s)
{
    if (!s)
        return;
    if (s->ds) {
        raster_gdal_begin();
        GDALClose(s->ds);
        raster_gdal_end();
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

int raster_window_ok(const char *path, const trav_grid *g, int64_t i0, int64_t j0, int64_t nx,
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

int raster_read_window(raster_src *s, int band, int64_t i0, int64_t j0, int64_t nx, int64_t ny,
                float *buf, int *has_nd, double *nd, trav_error *err)
{
    if (band < 1 || band > s->nbands)
        return trav_error_set(err, TRAV_E_INVALID, "%s: band %d does not exist (the file has %d)",
                              s->path, band, s->nbands);
    int st = raster_window_ok(s->path, &s->geo.grid, i0, j0, nx, ny, err);
    if (st)
        return st;
    raster_gdal_begin();
    GDALRasterBandH b = GDALGetRasterBand(s->ds, band);
    if (GDALDataTypeIsComplex(GDALGetRasterDataType(b))) {
        st = trav_error_set(err, TRAV_E_FORMAT, "%s: band %d is complex-valued", s->path, band);
    } else if (GDALRasterIO(b, GF_Read, (int)i0, (int)j0, (int)nx, (int)ny, buf, (int)nx,
                            (int)ny, GDT_Float32, 0, 0) != CE_None) {
        st = trav_error_set(err, TRAV_E_IO,
                            "%s: cannot read band %d, columns %lld..%lld, rows %lld..%lld (%s)",
                            s->path, band, (long long)i0, (long long)(i0 + nx - 1),
                            (long long)j0, (long long)(j0 + ny - 1), raster_gdal_msg());
    } else {
        *nd = GDALGetRasterNoDataValue(b, has_nd);
    }
    raster_gdal_end();
    return st;
}

int raster_read_window_hmap(raster_src *s, int band, int64_t i0, int64_t j0, int64_t nx,
                            int64_t ny, trav_hmap **out, int *has_nd, double *nd,
                            trav_error *err)
{
    *out = NULL;
    int st = raster_window_ok(s->path, &s->geo.grid, i0, j0, nx, ny, err);
    if (st)
        return st;
    /* a window of the raster: it samples in the raster's frame (trav/hmap.h) */
    trav_rect win = {i0, j0, nx, ny};
    trav_error e2;
    trav_hmap *hm;
    if (trav_hmap_create_window(&s->geo.grid, &win, NULL, &hm, &e2) != TRAV_OK)
        return trav_error_set(err, e2.status, "%s: window %lld x %lld: %s", s->path,
                              (long long)nx, (long long)ny, e2.msg);
    *has_nd = 0;
    *nd = 0;
    st = raster_read_window(s, band, i0, j0, nx, ny, trav_hmap_data_mut(hm), has_nd, nd, err);
    if (st) {
        trav_hmap_destroy(hm);
        return st;
    }
    *out = hm;
    return TRAV_OK;
}

int raster_src_read_hmap(raster_src *s, int band, int64_t i0, int64_t j0, int64_t nx,
                         int64_t ny, trav_hmap **out, trav_error *err)
{
    if (!s || !out)
        return trav_error_set(err, TRAV_E_INVALID, "NULL raster or output");
    *out = NULL;
    trav_hmap *hm = NULL;
    int has_nd;
    double nd;
    int st = raster_read_window_hmap(s, band, i0, j0, nx, ny, &hm, &has_nd, &nd, err);
    if (st)
        return st;
    const trav_grid *fg = &s->geo.grid;
    float *z = trav_hmap_data_mut(hm);
    st = raster_check_cells(s->path, fg, band, z, i0, j0, nx, ny, has_nd, nd, err);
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
    int st = raster_read_window(s, band, i0, j0, nx, ny, buf, &has_nd, &nd, err);
    if (st == TRAV_OK && has_nd && !isnan(nd)) {
        float ndf = (float)nd;
        size_t n = (size_t)nx * (size_t)ny;
        for (size_t k = 0; k < n; k++)
            if (buf[k] == ndf)
                buf[k] = NAN;
    }
    return st;
}

const char *const *raster_src_meta_list(const raster_src *s, const char *domain)
{
    if (!s)
        return NULL;
    return (const char *const *)GDALGetMetadata((GDALMajorObjectH)s->ds, domain);
}
