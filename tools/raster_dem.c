/* DEMs: the input checks of every command that reads a terrain (raster.h,
 * docs/inputs.md).  The judgements are the core library's (trav/dem.h, shared
 * with Python); this file reads what GDAL knows and hands it over. */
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

static void dem_warn(raster_dem_info *info, const char *msg)
{
    if (info->nwarn < RASTER_DEM_MAX_WARN && msg && *msg)
        snprintf(info->warn[info->nwarn++], sizeof info->warn[0], "%s", msg);
}

/* What the CRS tells (trav_dem_meta's CRS fields): its kind, name, linear
 * unit, the terrain centre's longitude and latitude and the projection's
 * scale factors there.  Strings go to the caller's buffers. */
static void dem_read_crs(GDALDatasetH ds, trav_dem_meta *m, char *crs, size_t crs_n,
                         char *unit, size_t unit_n, char *vunit, size_t vunit_n)
{
    OGRSpatialReferenceH srs = GDALGetSpatialRef(ds);
    unit[0] = vunit[0] = 0;
    if (!srs) {
        snprintf(crs, crs_n, "none");
        m->crs_kind = TRAV_DEM_CRS_NONE;
        return;
    }
    raster_srs_describe(srs, crs, crs_n);
    m->crs_desc = crs;
    if (OSRIsGeographic(srs))
        m->crs_kind = TRAV_DEM_CRS_GEOGRAPHIC;
    else if (OSRIsGeocentric(srs))
        m->crs_kind = TRAV_DEM_CRS_GEOCENTRIC;
    else if (OSRIsProjected(srs))
        m->crs_kind = TRAV_DEM_CRS_PROJECTED;
    else
        m->crs_kind = TRAV_DEM_CRS_LOCAL;
    if (m->crs_kind == TRAV_DEM_CRS_PROJECTED || m->crs_kind == TRAV_DEM_CRS_LOCAL) {
        char *un = NULL;
        m->crs_unit_m = OSRGetLinearUnits(srs, &un);
        snprintf(unit, unit_n, "%s", un ? un : "");
        m->crs_unit_name = unit;
    }
    /* a compound CRS's vertical part (NAVD88 height (ftUS)): the heights' unit
     * when the band has none */
    if (OSRIsCompound(srs) || OSRIsVertical(srs)) {
        char *vn = NULL;
        double vf = OSRGetTargetLinearUnits(srs, "VERT_CS", &vn);
        if (vf > 0 && vn && *vn)
            snprintf(vunit, vunit_n, "%s", vn);
    }
    /* the centre in longitude and latitude, and points 10 units east and
     * north of it: the scale factors */
    double gt[6];
    if (GDALGetGeoTransform(ds, gt) != CE_None)
        return;
    double cx = gt[0] + 0.5 * gt[1] * GDALGetRasterXSize(ds) + 0.5 * gt[2] * GDALGetRasterYSize(ds);
    double cy = gt[3] + 0.5 * gt[4] * GDALGetRasterXSize(ds) + 0.5 * gt[5] * GDALGetRasterYSize(ds);
    if (m->crs_kind == TRAV_DEM_CRS_GEOCENTRIC || m->crs_kind == TRAV_DEM_CRS_LOCAL)
        return;
    OGRSpatialReferenceH wgs = OSRNewSpatialReference(NULL);
    OGRSpatialReferenceH src = OSRClone(srs);
    OGRCoordinateTransformationH ct = NULL;
    if (wgs && src && OSRImportFromEPSG(wgs, 4326) == OGRERR_NONE) {
        OSRSetAxisMappingStrategy(wgs, OAMS_TRADITIONAL_GIS_ORDER);
        OSRSetAxisMappingStrategy(src, OAMS_TRADITIONAL_GIS_ORDER);
        ct = OCTNewCoordinateTransformation(src, wgs);
    }
    const double d = 10.0;
    double x[3] = {cx, cx + d, cx}, y[3] = {cy, cy, cy + d};
    int ok[3] = {0, 0, 0};
    if (ct && OCTTransformEx(ct, 3, x, y, NULL, ok) && ok[0]) {
        m->has_lonlat = 1;
        m->lon_deg = x[0];
        m->lat_deg = y[0];
        if (m->crs_kind == TRAV_DEM_CRS_PROJECTED && ok[1] && ok[2] && m->crs_unit_m > 0 &&
            trav_dem_scale_factors(x[0], y[0], x[1], y[1], x[2], y[2], d * m->crs_unit_m,
                                   &m->k_east, &m->k_north, NULL) != TRAV_OK)
            m->k_east = m->k_north = 0;
    } else if (m->crs_kind == TRAV_DEM_CRS_GEOGRAPHIC && isfinite(cx) && isfinite(cy) &&
               fabs(cx) <= 180 && fabs(cy) <= 90) {
        m->has_lonlat = 1; /* the degrees as they are */
        m->lon_deg = cx;
        m->lat_deg = cy;
    }
    if (ct)
        OCTDestroyCoordinateTransformation(ct);
    if (src)
        OSRDestroySpatialReference(src);
    if (wgs)
        OSRDestroySpatialReference(wgs);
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

/* Gather the metadata (CRS, bands) GDAL has, judge it with
 * trav_dem_check_meta, and set the source up for raster_dem_read. */
static int dem_check_meta(raster_src *s, const raster_dem_opts *o, raster_dem_info *info,
                          int described, trav_error *err)
{
    const char *path = s->path;
    trav_dem_meta m = trav_dem_meta_default();
    char crs[256], unit[64], vunit[64], list[256] = "", itype[32] = "";
    m.name = path;
    dem_read_crs(s->ds, &m, crs, sizeof crs, unit, sizeof unit, vunit, sizeof vunit);
    snprintf(info->crs, sizeof info->crs, "%s", crs);
    int nb = GDALGetRasterCount(s->ds);
    info->nbands = nb;
    m.n_bands = nb;
    m.band = o->band;
    m.band_hint = o->band_hint;
    /* an image (orthophoto, RGB, palette) is refused whatever band is asked */
    for (int k = 1; k <= nb && !m.image_band; k++) {
        GDALRasterBandH b = GDALGetRasterBand(s->ds, k);
        GDALColorInterp ci = GDALGetRasterColorInterpretation(b);
        if (is_image_interp(ci) || GDALGetRasterColorTable(b)) {
            m.image_band = k;
            m.image_what = GDALGetRasterColorTable(b) ? "a palette (colour table)"
                                                      : GDALGetColorInterpretationName(ci);
            snprintf(itype, sizeof itype, "%s",
                     GDALGetDataTypeName(GDALGetRasterDataType(b)));
            m.image_type = itype;
        }
    }
    size_t used = 0;
    for (int k = 1; k <= nb && k <= 4 && used < sizeof list; k++) {
        const char *d = GDALGetDescription((GDALMajorObjectH)GDALGetRasterBand(s->ds, k));
        used += (size_t)snprintf(list + used, sizeof list - used, "%s%d%s%.40s%s",
                                 k > 1 ? ", " : "", k, d && *d ? " '" : "", d ? d : "",
                                 d && *d ? "'" : "");
    }
    if (nb > 4 && used < sizeof list)
        snprintf(list + used, sizeof list - used, ", ...");
    m.band_list = list;
    int band = o->band > 0 ? o->band : 1;
    GDALRasterBandH b = band <= nb ? GDALGetRasterBand(s->ds, band) : NULL;
    if (b) {
        GDALDataType dt = GDALGetRasterDataType(b);
        snprintf(info->type, sizeof info->type, "%s", GDALGetDataTypeName(dt));
        m.data_type = info->type;
        int hs = 0, ho = 0;
        double sc = GDALGetRasterScale(b, &hs), of = GDALGetRasterOffset(b, &ho);
        m.scale = hs ? sc : 1.0;
        m.offset = ho ? of : 0.0;
        const char *u = GDALGetRasterUnitType(b);
        m.unit = u && *u ? u : vunit;
        m.nodata = GDALGetRasterNoDataValue(b, &m.has_nodata);
    }
    m.cell_m = described ? s->geo.grid.cell_m : 0.0;
    trav_dem_verdict v;
    int st = trav_dem_check_meta(&m, &v, err);
    for (int k = 0; k < v.n_warn; k++)
        dem_warn(info, v.warn[k]);
    if (st)
        return st;
    info->band = v.band;
    info->scale = v.scale;
    info->offset = v.offset;
    info->unit_m = v.unit_m;
    info->step_m = v.step_m;
    info->has_nodata = m.has_nodata;
    info->nodata = m.nodata;
    snprintf(info->unit, sizeof info->unit, "%s", m.unit ? m.unit : "");
    s->dem = 1;
    s->band = v.band;
    s->nodata_mode = o->nodata;
    s->has_nd = m.has_nodata;
    s->nd = m.nodata;
    s->scale = v.scale;
    s->offset = v.offset;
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
    /* the metadata first (a geographic CRS before the grid checks, which would
     * judge a cell of 1e-6 degrees as a cell of 1e-6 m), then the grid, then
     * the metadata again with the cell (its warnings, once) */
    if (st == TRAV_OK)
        st = dem_check_meta(s, opts, info, 0, err);
    if (st == TRAV_OK)
        st = raster_src_describe(s, err);
    if (st == TRAV_OK) {
        info->nwarn = 0;
        st = dem_check_meta(s, opts, info, 1, err);
    }
    return raster_src_finish(s, st, out, geo);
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
    float *z = trav_hmap_data_mut(hm);
    const size_t n = (size_t)nx * (size_t)ny;
    uint8_t *mask = NULL;
    if (s->nodata_mode == RASTER_NODATA_MASK && !holes)
        st = trav_error_set(err, TRAV_E_INVALID, "%s: holes but no mask", s->path);
    else if (s->nodata_mode == RASTER_NODATA_MASK && !(mask = malloc(n)))
        st = trav_error_set(err, TRAV_E_NOMEM, "out of memory for the hole mask");
    size_t nh = 0;
    if (st == TRAV_OK) {
        trav_dem_heights hp = trav_dem_heights_default();
        hp.name = s->path;
        hp.band = s->band;
        hp.full = s->geo.grid;
        hp.i0 = i0;
        hp.j0 = j0;
        hp.has_nodata = s->has_nd;
        hp.nodata = s->nd;
        hp.scale = s->scale;
        hp.offset = s->offset;
        hp.mask_holes = mask != NULL;
        hp.nodata_hint = s->nodata_hint;
        st = trav_dem_heights_prepare(&hp, z, nx, ny, mask, &nh, err);
    }
    if (st) {
        free(mask);
        trav_hmap_destroy(hm);
        return st;
    }
    if (mask && !nh) {
        free(mask);
        mask = NULL;
    }
    if (holes)
        *holes = mask;
    if (n_holes)
        *n_holes = nh;
    *out = hm;
    return TRAV_OK;
}

/* Rows per strip of the streamed pass: whole GDAL block rows, about 4 M
 * values (16 MB) at a time. */
static int64_t scan_rows(raster_src *s)
{
    const trav_grid *g = &s->geo.grid;
    int bx = 0, by = 0;
    GDALGetBlockSize(GDALGetRasterBand(s->ds, s->band), &bx, &by);
    int64_t rows = ((int64_t)1 << 22) / (g->nx > 0 ? g->nx : 1);
    if (by > 0)
        rows = (rows / by + 1) * by;
    rows = rows < 1 ? 1 : rows;
    return rows > g->ny ? g->ny : rows;
}

int raster_dem_scan(raster_src *s, raster_dem_info *info, trav_error *err)
{
    if (!s || !s->dem)
        return trav_error_set(err, TRAV_E_INVALID, "no DEM to scan");
    const trav_grid *g = &s->geo.grid;
    /* the head: what turns the stored values into these heights on this grid */
    char head[8192];
    int hn = snprintf(head, sizeof head, "grid=%lld,%lld,%.17g,%.17g,%.17g crs=%s band=%d "
                      "nodata=%d,%.17g scale=%.17g,%.17g values=all",
                      (long long)g->nx, (long long)g->ny, g->cell_m, g->x0_m, g->y0_m,
                      s->geo.crs_wkt, s->band, s->has_nd, s->has_nd ? s->nd : 0.0, s->scale,
                      s->offset);
    uint32_t crc = trav_crc32(0, head, (size_t)(hn < (int)sizeof head ? hn : (int)sizeof head - 1));
    const int64_t rows = scan_rows(s), nx = g->nx;
    /* one row more: the last row of the strip before, for the steps and
     * slopes across the seam */
    float *buf = malloc(sizeof(float) * (size_t)nx * (size_t)(rows + 1));
    float *prev = malloc(sizeof(float) * (size_t)nx);
    uint8_t *holes = malloc((size_t)nx * (size_t)(rows + 1));
    if (!buf || !prev || !holes) {
        free(buf);
        free(prev);
        free(holes);
        return trav_error_set(err, TRAV_E_NOMEM, "out of memory for a strip of %lld rows",
                              (long long)rows);
    }
    trav_dem_slope sl;
    trav_dem_slope_init(&sl);
    trav_dem_heights hp = trav_dem_heights_default();
    hp.name = s->path;
    hp.band = s->band;
    hp.full = *g;
    hp.has_nodata = s->has_nd;
    hp.nodata = s->nd;
    hp.scale = s->scale;
    hp.offset = s->offset;
    hp.mask_holes = 1; /* holes are judged where the heights are read (refused or masked) */
    int st = TRAV_OK;
    for (int64_t j = 0; st == TRAV_OK && j < g->ny; j += rows) {
        int64_t r = g->ny - j < rows ? g->ny - j : rows, top = j > 0;
        float *z = buf + (size_t)top * (size_t)nx;
        int has_nd;
        double nd;
        st = raster_read_window(s, s->band, 0, j, nx, r, z, &has_nd, &nd, err);
        if (st)
            break;
        const size_t n = (size_t)nx * (size_t)r;
        for (size_t k = 0; k < n; k++)
            if (isnan(z[k]))
                z[k] = NAN; /* one NaN pattern */
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
        for (size_t k = 0; k < n; k++) {
            uint32_t bits;
            memcpy(&bits, &z[k], 4);
            unsigned char le[4] = {(unsigned char)bits, (unsigned char)(bits >> 8),
                                   (unsigned char)(bits >> 16), (unsigned char)(bits >> 24)};
            crc = trav_crc32(crc, le, 4);
        }
#else
        crc = trav_crc32(crc, z, n * sizeof(float));
#endif
        if (top)
            memcpy(buf, prev, sizeof(float) * (size_t)nx);
        memcpy(prev, z + (size_t)(r - 1) * (size_t)nx, sizeof(float) * (size_t)nx);
        hp.j0 = j - top;
        size_t nh = 0;
        st = trav_dem_heights_prepare(&hp, buf, nx, r + top, holes, &nh, err);
        if (st == TRAV_OK)
            st = trav_dem_slope_add(&sl, buf, nh ? holes : NULL, nx, r + top, g->cell_m, err);
    }
    free(buf);
    free(prev);
    free(holes);
    if (st)
        return st;
    char warn[TRAV_DEM_WARN_MAX];
    st = trav_dem_slope_judge(&sl, s->path, warn, sizeof warn, err);
    if (st)
        return st;
    if (info) {
        dem_warn(info, warn);
        trav_dem_slope_get_summary(&sl, &info->slope);
        info->scanned = 1;
    }
    s->fp = crc;
    s->fp_done = 1;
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
    raster_dem_info local;
    if (!info)
        info = &local;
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
    if (st == TRAV_OK) {
        trav_dem_slope sl;
        trav_dem_slope_init(&sl);
        char warn[TRAV_DEM_WARN_MAX] = "";
        st = trav_dem_slope_add(&sl, trav_hmap_data(*out), NULL, g.grid.nx, g.grid.ny,
                                g.grid.cell_m, err);
        if (st == TRAV_OK)
            st = trav_dem_slope_judge(&sl, path, warn, sizeof warn, err);
        if (st == TRAV_OK) {
            dem_warn(info, warn);
            trav_dem_slope_get_summary(&sl, &info->slope);
        } else {
            trav_hmap_destroy(*out);
            *out = NULL;
        }
    }
    if (st == TRAV_OK && geo)
        *geo = g;
    return st;
}

int raster_dem_fingerprint(raster_src *s, uint32_t *crc_out, trav_error *err)
{
    if (!s || !crc_out || !s->dem)
        return trav_error_set(err, TRAV_E_INVALID, "no DEM to fingerprint");
    if (!s->fp_done) {
        int st = raster_dem_scan(s, NULL, err);
        if (st)
            return st;
    }
    *crc_out = s->fp;
    return TRAV_OK;
}
