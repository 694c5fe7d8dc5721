/* DEMs: the input checks of every command that reads a terrain (raster.h,
 * docs/inputs.md). */
#include "raster_internal.h"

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
    raster_srs_describe(srs, info->crs, sizeof info->crs);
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
    raster_gdal_begin();
    raster_src *s;
    int st = raster_src_start(path, &s, err);
    if (st == TRAV_OK)
        st = dem_check_crs(s->ds, path, info, err);
    if (st == TRAV_OK)
        st = raster_src_describe(s, err);
    if (st == TRAV_OK)
        st = dem_check_bands(s, opts, info, err);
    if (st == TRAV_OK && s->geo.grid.cell_m > RASTER_DEM_COARSE_M)
        dem_warn(info,
                 "%s: the cell of %g m is much coarser than the 0.156 m spacing of the network's "
                 "local heightmap: the maps lose the small features the network uses (the "
                 "paper: errors below 10 %% need a cell of 0.25 m or finer)",
                 path, s->geo.grid.cell_m);
    return raster_src_finish(s, st, out, geo);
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
    trav_hmap *hm = NULL;
    int has_nd;
    double nd;
    int st = raster_read_window_hmap(s, s->band, i0, j0, nx, ny, &hm, &has_nd, &nd, err);
    if (st)
        return st;
    const trav_grid *fg = &s->geo.grid;
    float *z = trav_hmap_data_mut(hm);
    uint8_t *mask = NULL;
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
    uint32_t crc = trav_crc32(0, head, (size_t)(hn < (int)sizeof head ? hn : (int)sizeof head - 1));
    for (int a = 0; a <= 16; a++)
        for (int b = 0; b <= 16; b++) {
            int64_t i = (int64_t)llround((double)b * (double)(g->nx - 1) / 16.0);
            int64_t j = (int64_t)llround((double)a * (double)(g->ny - 1) / 16.0);
            float v;
            int has_nd;
            double nd;
            int st = raster_read_window(s, s->band, i, j, 1, 1, &v, &has_nd, &nd, err);
            if (st)
                return st;
            uint32_t bits;
            if (isnan(v))
                v = NAN; /* one NaN pattern */
            memcpy(&bits, &v, sizeof bits);
            unsigned char le[4] = {(unsigned char)bits, (unsigned char)(bits >> 8),
                                   (unsigned char)(bits >> 16), (unsigned char)(bits >> 24)};
            crc = trav_crc32(crc, le, 4);
        }
    *crc_out = crc;
    return TRAV_OK;
}
