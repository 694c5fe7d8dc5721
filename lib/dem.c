/* The DEM input checks (trav/dem.h, docs/inputs.md): pure judgements on what
 * a reader found, shared by the CLI (GDAL, tools/raster_dem.c) and Python
 * (rasterio, python/libtrav/hmap.py). */
#include "trav/dem.h"
#include "internal.h"

#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEG (180.0 / TRAV__PI)

/* ---- units --------------------------------------------------------------- */

typedef struct unit_row {
    const char *spelling; /* lower case, spaces, '-' and '_' removed */
    double m;
    const char *canonical;
} unit_row;

#define US_FT (1200.0 / 3937.0)
static const unit_row units[] = {
    {"m", 1.0, "m"}, {"metre", 1.0, "m"}, {"metres", 1.0, "m"}, {"meter", 1.0, "m"},
    {"meters", 1.0, "m"}, {"mtr", 1.0, "m"},
    {"dm", 0.1, "dm"}, {"decimetre", 0.1, "dm"}, {"decimetres", 0.1, "dm"},
    {"decimeter", 0.1, "dm"}, {"decimeters", 0.1, "dm"},
    {"cm", 0.01, "cm"}, {"centimetre", 0.01, "cm"}, {"centimetres", 0.01, "cm"},
    {"centimeter", 0.01, "cm"}, {"centimeters", 0.01, "cm"},
    {"mm", 0.001, "mm"}, {"millimetre", 0.001, "mm"}, {"millimetres", 0.001, "mm"},
    {"millimeter", 0.001, "mm"}, {"millimeters", 0.001, "mm"},
    {"km", 1000.0, "km"}, {"kilometre", 1000.0, "km"}, {"kilometres", 1000.0, "km"},
    {"kilometer", 1000.0, "km"}, {"kilometers", 1000.0, "km"},
    {"ft", 0.3048, "ft"}, {"foot", 0.3048, "ft"}, {"feet", 0.3048, "ft"},
    {"internationalfoot", 0.3048, "ft"}, {"internationalfeet", 0.3048, "ft"},
    {"intlft", 0.3048, "ft"}, {"ftintl", 0.3048, "ft"}, {"footintl", 0.3048, "ft"},
    {"usft", US_FT, "US survey ft"}, {"ftus", US_FT, "US survey ft"},
    {"ussurveyfoot", US_FT, "US survey ft"}, {"ussurveyfeet", US_FT, "US survey ft"},
    {"surveyfoot", US_FT, "US survey ft"}, {"surveyfeet", US_FT, "US survey ft"},
    {"usfoot", US_FT, "US survey ft"}, {"usfeet", US_FT, "US survey ft"},
    {"footus", US_FT, "US survey ft"}, {"feetus", US_FT, "US survey ft"},
    {"ussurveyft", US_FT, "US survey ft"},
    {"inch", 0.0254, "in"}, {"inches", 0.0254, "in"},
};

/* lower case, without ' ', '-', '_', '.' */
static void squash(const char *s, size_t len, char *out, size_t n)
{
    size_t k = 0;
    for (size_t i = 0; i < len && s[i] && k + 1 < n; i++) {
        unsigned char c = (unsigned char)s[i];
        if (c == ' ' || c == '-' || c == '_' || c == '.' || c == '\t')
            continue;
        out[k++] = (char)tolower(c);
    }
    out[k] = 0;
}

static const unit_row *unit_find(const char *s, size_t len)
{
    char q[64];
    squash(s, len, q, sizeof q);
    if (!q[0])
        return NULL;
    for (size_t k = 0; k < sizeof units / sizeof units[0]; k++)
        if (strcmp(q, units[k].spelling) == 0)
            return &units[k];
    return NULL;
}

trav_dem_unit_kind trav_dem_unit_parse(const char *unit, double *metres_per_unit,
                                       const char **canonical)
{
    if (metres_per_unit)
        *metres_per_unit = 1.0;
    if (canonical)
        *canonical = "";
    if (!unit)
        return TRAV_DEM_UNIT_NONE;
    while (isspace((unsigned char)*unit))
        unit++;
    size_t len = strlen(unit);
    while (len && isspace((unsigned char)unit[len - 1]))
        len--;
    if (!len)
        return TRAV_DEM_UNIT_NONE;
    /* the whole string ("US survey foot"), else with the words in brackets
     * first ("foot (US survey)"), else its first word ("m a.s.l.",
     * "metre (EGM2008)", "ft, NAVD88") */
    const unit_row *r = unit_find(unit, len);
    if (!r) {
        /* "foot (US survey)", "feet (international)": the words reordered */
        const char *p = strchr(unit, '(');
        if (p) {
            char both[96];
            size_t a = (size_t)(p - unit), b = strcspn(p + 1, ")");
            if (a + b < sizeof both - 1) {
                memcpy(both, p + 1, b);
                memcpy(both + b, unit, a);
                r = unit_find(both, a + b);
            }
        }
    }
    if (!r) {
        size_t w = strcspn(unit, " \t(,;[/");
        if (w < len)
            r = unit_find(unit, w);
    }
    if (!r)
        return TRAV_DEM_UNIT_UNKNOWN;
    if (metres_per_unit)
        *metres_per_unit = r->m;
    if (canonical)
        *canonical = r->canonical;
    return r->m == 1.0 ? TRAV_DEM_UNIT_METRE : TRAV_DEM_UNIT_LENGTH;
}

/* ---- metadata ------------------------------------------------------------ */

trav_dem_meta trav_dem_meta_default(void)
{
    trav_dem_meta m;
    memset(&m, 0, sizeof m);
    m.n_bands = 1;
    m.scale = 1.0;
    m.crs_unit_m = 1.0;
    return m;
}

static void add_warn(trav_dem_verdict *v, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
static void add_warn(trav_dem_verdict *v, const char *fmt, ...)
{
    if (v->n_warn >= TRAV_DEM_MAX_WARN)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(v->warn[v->n_warn++], sizeof v->warn[0], fmt, ap);
    va_end(ap);
}

static const char *nz(const char *s) { return s ? s : ""; }

/* Data type names of GDAL and numpy: bits, integer, complex. */
static int type_info(const char *t, int *bits, int *integer, int *cplx)
{
    char q[32];
    squash(t, strlen(t), q, sizeof q);
    static const struct { const char *n; int bits, integer, cplx; } tab[] = {
        {"byte", 8, 1, 0},     {"uint8", 8, 1, 0},    {"int8", 8, 1, 0},
        {"uint16", 16, 1, 0},  {"int16", 16, 1, 0},   {"uint32", 32, 1, 0},
        {"int32", 32, 1, 0},   {"uint64", 64, 1, 0},  {"int64", 64, 1, 0},
        {"float16", 16, 0, 0}, {"float32", 32, 0, 0}, {"float64", 64, 0, 0},
        {"cint16", 32, 1, 1},  {"cint32", 64, 1, 1},  {"cfloat32", 64, 0, 1},
        {"cfloat64", 128, 0, 1}, {"complex64", 64, 0, 1}, {"complex128", 128, 0, 1},
        {"complexint16", 32, 1, 1}, {"bool", 1, 1, 0},
    };
    for (size_t k = 0; k < sizeof tab / sizeof tab[0]; k++)
        if (strcmp(q, tab[k].n) == 0) {
            *bits = tab[k].bits;
            *integer = tab[k].integer;
            *cplx = tab[k].cplx;
            return 1;
        }
    return 0;
}

int trav_dem_utm_zone(double lon, double lat, int *epsg)
{
    if (epsg)
        *epsg = 0;
    if (!isfinite(lon) || !isfinite(lat))
        return 0;
    lon = fmod(lon + 180.0, 360.0);
    if (lon < 0)
        lon += 360.0;
    int zone = (int)floor(lon / 6.0) + 1;
    zone = zone < 1 ? 1 : (zone > 60 ? 60 : zone);
    if (epsg)
        *epsg = (lat >= 0 ? 32600 : 32700) + zone;
    return zone;
}

/* "EPSG:32633 = WGS 84 / UTM zone 33N, the zone of the DEM's centre at ..." */
static void utm_hint(const trav_dem_meta *m, char *code, size_t cn, char *why, size_t wn)
{
    snprintf(code, cn, "EPSG:326xx");
    snprintf(why, wn, "xx = the UTM zone");
    int epsg;
    if (!m->has_lonlat || fabs(m->lat_deg) > 90)
        return;
    int zone = trav_dem_utm_zone(m->lon_deg, m->lat_deg, &epsg);
    if (!zone)
        return;
    snprintf(code, cn, "EPSG:%d", epsg);
    snprintf(why, wn,
             "%s = WGS 84 / UTM zone %d%c, the zone of the DEM's centre at longitude %.4f, "
             "latitude %.4f",
             code, zone, m->lat_deg >= 0 ? 'N' : 'S', m->lon_deg, m->lat_deg);
}

static trav_status check_crs(const trav_dem_meta *m, trav_dem_verdict *v, trav_error *err)
{
    const char *name = nz(m->name), *crs = m->crs_desc && *m->crs_desc ? m->crs_desc : "?";
    char code[16], why[200];
    switch (m->crs_kind) {
    case TRAV_DEM_CRS_NONE:
        add_warn(v,
                 "%s has no CRS: its coordinates are taken as metres, and the outputs will "
                 "carry no CRS either (assign the right one if you know it: gdal_edit.py "
                 "-a_srs EPSG:XXXX %s)",
                 name, name);
        return TRAV_OK;
    case TRAV_DEM_CRS_GEOGRAPHIC:
        utm_hint(m, code, sizeof code, why, sizeof why);
        return trav_error_set(err, TRAV_E_FORMAT,
                              "%s: the CRS %s is geographic: its coordinates and cell size are "
                              "degrees, but trav works in metres; reproject the DEM to a "
                              "projected CRS in metres first, e.g. gdalwarp -t_srs %s -r bilinear "
                              "-tr C C %s DEM_m.tif (%s, or use your national grid; C = the "
                              "cell in metres)",
                              name, crs, code, name, why);
    case TRAV_DEM_CRS_GEOCENTRIC:
        return trav_error_set(err, TRAV_E_FORMAT,
                              "%s: the CRS %s is geocentric: reproject the DEM to a projected "
                              "CRS in metres first (gdalwarp -t_srs EPSG:326xx)",
                              name, crs);
    case TRAV_DEM_CRS_PROJECTED:
    case TRAV_DEM_CRS_LOCAL:
        break;
    default:
        return trav_error_set(err, TRAV_E_INVALID, "%s: unknown CRS kind %d", name,
                              m->crs_kind);
    }
    double f = m->crs_unit_m;
    if (!(fabs(f - 1.0) <= 1e-9)) {
        const char *un = m->crs_unit_name && *m->crs_unit_name ? m->crs_unit_name
                                                               : "another unit";
        if (!(f > 0) || !isfinite(f))
            return trav_error_set(err, TRAV_E_FORMAT,
                                  "%s: the CRS %s measures in %s, of unknown length: trav needs "
                                  "metres; reproject the DEM to a CRS in metres first "
                                  "(gdalwarp -t_srs EPSG:XXXX)",
                                  name, crs, un);
        return trav_error_set(err, TRAV_E_FORMAT,
                              "%s: the CRS %s measures in %s (%.10g m): trav needs metres; "
                              "reproject the DEM to a CRS in metres first (gdalwarp -t_srs "
                              "EPSG:XXXX)",
                              name, crs, un, f);
    }
    if (m->crs_kind != TRAV_DEM_CRS_PROJECTED)
        return TRAV_OK;
    /* the scale factor: a projection that stretches the ground (Web Mercator:
     * 1 / cos(latitude)) makes the cells larger than they are and the slopes
     * gentler by the same factor */
    double ke = m->k_east, kn = m->k_north;
    if (!(ke > 0) || !(kn > 0) || !isfinite(ke) || !isfinite(kn))
        return TRAV_OK; /* unknown: nothing to judge */
    double de = fabs(ke - 1.0), dn = fabs(kn - 1.0), worst = de > dn ? ke : kn;
    double off = fabs(worst - 1.0);
    if (off <= TRAV_DEM_SCALE_WARN)
        return TRAV_OK;
    utm_hint(m, code, sizeof code, why, sizeof why);
    char where[80] = "";
    if (m->has_lonlat)
        snprintf(where, sizeof where, " (longitude %.4f, latitude %.4f)", m->lon_deg,
                 m->lat_deg);
    char zone[64] = "the UTM zone of the DEM's centre";
    int epsg, z = m->has_lonlat ? trav_dem_utm_zone(m->lon_deg, m->lat_deg, &epsg) : 0;
    if (z)
        snprintf(zone, sizeof zone, "WGS 84 / UTM zone %d%c, the zone of the DEM's centre", z,
                 m->lat_deg >= 0 ? 'N' : 'S');
    if (off > TRAV_DEM_SCALE_REFUSE)
        return trav_error_set(err, TRAV_E_FORMAT,
                              "%s: the CRS %s does not keep ground distances at the terrain: "
                              "its scale factor at the DEM's centre%s is %.4f east and %.4f "
                              "north (more than %g %% off 1: slopes read %.1f %% %s); reproject "
                              "the DEM first, e.g. gdalwarp -t_srs %s -r bilinear -tr C C %s "
                              "DEM_utm.tif (%s; or your national grid)",
                              name, crs, where, ke, kn, TRAV_DEM_SCALE_REFUSE * 100.0,
                              off * 100.0, worst > 1 ? "gentler" : "steeper", code, name, zone);
    add_warn(v,
             "%s: the CRS %s distorts ground distances at the terrain by %.2f %% (scale factor "
             "%.5f east, %.5f north at the DEM's centre%s): slopes and distances are off by "
             "as much; reproject to %s if that matters (%s)",
             name, crs, off * 100.0, ke, kn, where, code, zone);
    return TRAV_OK;
}

static trav_status check_bands(const trav_dem_meta *m, trav_dem_verdict *v, trav_error *err)
{
    const char *name = nz(m->name);
    int nb = m->n_bands;
    if (nb < 1)
        return trav_error_set(err, TRAV_E_FORMAT, "%s has no raster band", name);
    if (m->image_band > 0)
        return trav_error_set(
            err, TRAV_E_FORMAT,
            "%s is an image, not a DEM: %d band%s of %s, band %d is %s; trav needs a heightmap "
            "(one band of heights in metres, float32); was an orthophoto given as the terrain?",
            name, nb, nb == 1 ? "" : "s",
            m->image_type && *m->image_type ? m->image_type : nz(m->data_type), m->image_band,
            m->image_what && *m->image_what ? m->image_what : "a colour band");
    if (m->band <= 0 && nb > 1) {
        const char *list = m->band_list && *m->band_list ? m->band_list : "";
        if (m->band_hint)
            return trav_error_set(err, TRAV_E_INVALID,
                                  "%s has %d bands%s%s%s: say which one holds the heights with %s",
                                  name, nb, *list ? " (" : "", list, *list ? ")" : "",
                                  m->band_hint);
        return trav_error_set(err, TRAV_E_INVALID,
                              "%s has %d bands%s%s%s: this command reads one band of heights; "
                              "extract it first, e.g. gdal_translate -b N %s dem.tif",
                              name, nb, *list ? " (" : "", list, *list ? ")" : "", name);
    }
    int band = m->band > 0 ? m->band : 1;
    if (band > nb)
        return trav_error_set(err, TRAV_E_INVALID, "%s: band %d does not exist (the file has %d)",
                              name, band, nb);
    v->band = band;
    const char *type = nz(m->data_type);
    int bits = 32, integer = 0, cplx = 0;
    if (*type && !type_info(type, &bits, &integer, &cplx))
        return trav_error_set(err, TRAV_E_FORMAT, "%s: band %d has the data type '%s', which "
                              "is not a type of heights", name, band, type);
    if (cplx)
        return trav_error_set(err, TRAV_E_FORMAT, "%s: band %d is complex-valued (%s), not heights",
                              name, band, type);
    if (bits <= 8)
        return trav_error_set(err, TRAV_E_FORMAT,
                              "%s: band %d holds 8-bit values (%s): an image or a classification, "
                              "not heights (0..255 in steps of 1); a DEM needs heights in metres "
                              "as float32 (or at least 16-bit integers with a scale)",
                              name, band, type);
    double sc = m->scale, of = m->offset;
    if (!isfinite(sc) || sc == 0.0 || !isfinite(of))
        return trav_error_set(err, TRAV_E_FORMAT, "%s: band %d has a scale of %g and an offset "
                              "of %g: not usable heights", name, band, sc, of);
    int has_scale = sc != 1.0 || of != 0.0;
    double f = 1.0;
    const char *canon = "";
    trav_dem_unit_kind uk = trav_dem_unit_parse(m->unit, &f, &canon);
    if (uk == TRAV_DEM_UNIT_LENGTH)
        add_warn(v,
                 "%s: band %d holds heights in %s (unit '%s'): converted to metres (x %.10g)",
                 name, band, canon, nz(m->unit), f);
    else if (uk == TRAV_DEM_UNIT_UNKNOWN)
        add_warn(v,
                 "%s: band %d has the unit '%s', which is no length unit trav knows: its "
                 "heights are taken as metres (set the unit if it is wrong: gdal_edit.py "
                 "-units m %s)",
                 name, band, nz(m->unit), name);
    v->unit_m = f;
    v->scale = sc * f;
    v->offset = of * f;
    if (integer) {
        v->step_m = fabs(v->scale);
        if (v->step_m > TRAV_DEM_QUANT_OK_M)
            add_warn(v,
                     "%s: the heights are %s integers%s, quantised in steps of %g m: the network "
                     "sees the steps as terraces and small walls (smooth ground stored in 1 m "
                     "steps gives many poor cells); use a floating-point (float32) DEM if you "
                     "have one",
                     name, type, has_scale ? " with a scale" : " without a scale", v->step_m);
    }
    return TRAV_OK;
}

trav_status trav_dem_check_meta(const trav_dem_meta *m, trav_dem_verdict *out, trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "NULL verdict");
    memset(out, 0, sizeof *out);
    out->scale = 1.0;
    out->unit_m = 1.0;
    out->band = 1;
    if (!m)
        return trav_error_set(err, TRAV_E_INVALID, "NULL metadata");
    /* the CRS first: a 0.1 m DEM in degrees has a cell of ~1e-6, which any
     * grid check would refuse with no hint at the real problem */
    trav_status st = check_crs(m, out, err);
    if (st == TRAV_OK)
        st = check_bands(m, out, err);
    if (st == TRAV_OK && m->cell_m > TRAV_DEM_COARSE_M)
        add_warn(out,
                 "%s: the cell of %g m is much coarser than the 0.156 m spacing of the network's "
                 "local heightmap: the maps lose the small features the network uses (the "
                 "paper: errors below 10 %% need a cell of 0.25 m or finer)",
                 nz(m->name), m->cell_m);
    return st;
}

trav_status trav_dem_scale_factors(double lon0, double lat0, double lon_e, double lat_e,
                                   double lon_n, double lat_n, double d_m, double *k_east,
                                   double *k_north, trav_error *err)
{
    if (!k_east || !k_north)
        return trav_error_set(err, TRAV_E_INVALID, "NULL output");
    *k_east = *k_north = 0.0;
    double v[] = {lon0, lat0, lon_e, lat_e, lon_n, lat_n, d_m};
    for (size_t k = 0; k < sizeof v / sizeof v[0]; k++)
        if (!isfinite(v[k]))
            return trav_error_set(err, TRAV_E_INVALID, "non-finite coordinate");
    if (!(d_m > 0) || fabs(lat0) > 90)
        return trav_error_set(err, TRAV_E_INVALID, "bad point or distance");
    /* WGS 84: the radii of curvature at lat0 */
    const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2.0 - f);
    double phi = lat0 / DEG, s = sin(phi), w = sqrt(1.0 - e2 * s * s);
    double N = a / w, M = a * (1.0 - e2) / (w * w * w);
    double c = cos(phi);
    double dist[2];
    const double lon[2] = {lon_e, lon_n}, lat[2] = {lat_e, lat_n};
    for (int k = 0; k < 2; k++) {
        double dl = lon[k] - lon0;
        dl -= 360.0 * floor((dl + 180.0) / 360.0); /* across the antimeridian */
        double dx = N * c * dl / DEG, dy = M * (lat[k] - lat0) / DEG;
        dist[k] = sqrt(dx * dx + dy * dy);
    }
    if (!(dist[0] > 0) || !(dist[1] > 0))
        return trav_error_set(err, TRAV_E_INVALID, "the points coincide");
    *k_east = d_m / dist[0];
    *k_north = d_m / dist[1];
    return TRAV_OK;
}

/* ---- heights ------------------------------------------------------------- */

trav_dem_heights trav_dem_heights_default(void)
{
    trav_dem_heights h;
    memset(&h, 0, sizeof h);
    h.band = 1;
    h.scale = 1.0;
    return h;
}

static int is_typical_nodata(double v)
{
    return v == -9999.0 || v == -32768.0 || v == -32767.0 || v == 32767.0 || v == 65535.0 ||
           v == -99999.0 || v == -999.0 || fabs(v) > 3e38;
}

trav_status trav_dem_heights_prepare(const trav_dem_heights *p, float *z, int64_t nx, int64_t ny,
                                     uint8_t *holes, size_t *n_holes, trav_error *err)
{
    if (n_holes)
        *n_holes = 0;
    if (!p || !z || nx < 1 || ny < 1)
        return trav_error_set(err, TRAV_E_INVALID, "NULL heights or an empty window");
    if (p->mask_holes && !holes)
        return trav_error_set(err, TRAV_E_INVALID, "mask_holes without a hole buffer");
    const char *name = nz(p->name);
    const trav_grid *fg = &p->full;
    const int partial = !(nx == fg->nx && ny == fg->ny);
    const size_t n = (size_t)nx * (size_t)ny;
    const float ndf = (float)p->nodata;
    const int nd_cmp = p->has_nodata && !isnan(p->nodata);
    size_t nh = 0, first = 0;
    for (size_t k = 0; k < n; k++) {
        int hole = !isfinite(z[k]) || (nd_cmp && z[k] == ndf);
        if (hole && !nh++)
            first = k;
        if (p->mask_holes)
            holes[k] = (uint8_t)hole;
    }
    if (nh && !p->mask_holes) {
        size_t row = first / (size_t)nx + (size_t)p->j0, col = first % (size_t)nx + (size_t)p->i0;
        float v = z[first];
        const char *hint = nz(p->nodata_hint);
        return trav_error_set(
            err, TRAV_E_NONFINITE,
            "%s: band %d has %zu nodata/NaN cell%s%s (first at row %zu, col %zu, x %.3f, y %.3f: "
            "%s); fill them first, e.g. with gdal_fillnodata.py%s%s",
            name, p->band, nh, nh == 1 ? "" : "s", partial ? " in the window read" : "", row,
            col, fg->x0_m + (double)col * fg->cell_m, fg->y0_m - (double)row * fg->cell_m,
            isnan(v) ? "NaN" : isinf(v) ? "infinite" : "nodata", *hint ? ", " : "", hint);
    }
    const uint8_t *mask = nh ? holes : NULL;
    /* stored values -> metres */
    if (p->scale != 1.0 || p->offset != 0.0)
        for (size_t k = 0; k < n; k++)
            if (!mask || !mask[k])
                z[k] = (float)((double)z[k] * p->scale + p->offset);
    /* plausible heights */
    for (size_t k = 0; k < n; k++) {
        if (mask && mask[k])
            continue;
        double v = z[k];
        if (v >= TRAV_DEM_MIN_M && v <= TRAV_DEM_MAX_M)
            continue;
        size_t row = k / (size_t)nx + (size_t)p->j0, col = k % (size_t)nx + (size_t)p->i0;
        char why[320];
        if (v < TRAV_DEM_MIN_M || is_typical_nodata(v))
            snprintf(why, sizeof why,
                     "if %g marks missing data, tag it as nodata (gdal_edit.py -a_nodata %g %s, "
                     "or gdal_translate -a_nodata %g in.tif out.tif)",
                     v, v, name, v);
        else
            snprintf(why, sizeof why, "heights in another unit, or missing data without a "
                                      "nodata tag?");
        return trav_error_set(err, TRAV_E_RANGE,
                              "%s: band %d: height %g m at row %zu, col %zu (x %.3f, y %.3f) is "
                              "outside the plausible range [%g, %g] m; %s",
                              name, p->band, v, row, col, fg->x0_m + (double)col * fg->cell_m,
                              fg->y0_m - (double)row * fg->cell_m, TRAV_DEM_MIN_M,
                              TRAV_DEM_MAX_M, why);
    }
    /* steps between neighbours */
    for (int64_t j = 0; j < ny; j++)
        for (int64_t i = 0; i < nx; i++) {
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
                if (!(fabs(dz) > TRAV_DEM_MAX_STEP_M))
                    continue;
                long long r1 = j + p->j0, c1 = i + p->i0, r2 = j2 + p->j0, c2 = i2 + p->i0;
                return trav_error_set(
                    err, TRAV_E_RANGE,
                    "%s: band %d: the height jumps by %.2f m between row %lld, col %lld (x %.3f, "
                    "y %.3f, %.2f m) and row %lld, col %lld (%.2f m): more than %g m between "
                    "neighbouring cells is not ground (a spike, or missing data without a nodata "
                    "tag?); fix those cells, or tag them as nodata",
                    name, p->band, fabs(dz), r1, c1, fg->x0_m + (double)c1 * fg->cell_m,
                    fg->y0_m - (double)r1 * fg->cell_m, (double)z[k], r2, c2, (double)z[k2],
                    TRAV_DEM_MAX_STEP_M);
            }
        }
    if (mask) {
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
    if (n_holes)
        *n_holes = nh;
    return TRAV_OK;
}

/* ---- slopes -------------------------------------------------------------- */

void trav_dem_slope_init(trav_dem_slope *s)
{
    if (s)
        memset(s, 0, sizeof *s);
}

/* A cell's bin without an atan per cell (a streamed pass over a large raster
 * bins 1e8 cells): t = g / (1 + g) of the gradient g lies in [0, 1), a table
 * of 4096 equal steps of t gives the bin of each step's lower end, and one
 * comparison with tan^2 of the next edge corrects it (a step spans at most
 * 0.028 deg, less than a bin, so it crosses at most one edge). */
#define T_STEPS 4096
static double edge_t2[TRAV_DEM_SLOPE_BINS]; /* tan^2 of bin b's upper edge */
static uint16_t step_bin[T_STEPS];
static int tables_ready;

static void tables_init(void)
{
    if (tables_ready)
        return;
    for (int b = 0; b < TRAV_DEM_SLOPE_BINS; b++) {
        double t = tan((b + 1) * (90.0 / TRAV_DEM_SLOPE_BINS) / DEG);
        edge_t2[b] = b + 1 == TRAV_DEM_SLOPE_BINS ? INFINITY : t * t;
    }
    for (int k = 0; k < T_STEPS; k++) {
        double t = (double)k / T_STEPS, g = t / (1.0 - t), g2 = g * g;
        int b = 0;
        while (b + 1 < TRAV_DEM_SLOPE_BINS && g2 >= edge_t2[b])
            b++;
        step_bin[k] = (uint16_t)b;
    }
    tables_ready = 1; /* idempotent: a race writes the same values */
}

trav_status trav_dem_slope_add(trav_dem_slope *s, const float *z, const uint8_t *holes,
                               int64_t nx, int64_t ny, double cell_m, trav_error *err)
{
    if (!s || !z || nx < 1 || ny < 1 || !(cell_m > 0) || !isfinite(cell_m))
        return trav_error_set(err, TRAV_E_INVALID, "bad slope input");
    tables_init();
    const double inv = 1.0 / (2.0 * cell_m);
    double g2max = tan(s->max_deg / DEG);
    g2max *= g2max;
    for (int64_t j = 0; j + 1 < ny; j++) {
        const float *r0 = z + (size_t)j * (size_t)nx, *r1 = r0 + nx;
        const uint8_t *h0 = holes ? holes + (size_t)j * (size_t)nx : NULL, *h1 = h0 ? h0 + nx : NULL;
        for (int64_t i = 0; i + 1 < nx; i++) {
            if (h0 && (h0[i] | h0[i + 1] | h1[i] | h1[i + 1]))
                continue;
            double gx = ((double)r0[i + 1] - r0[i] + (double)r1[i + 1] - r1[i]) * inv;
            double gy = ((double)r1[i] - r0[i] + (double)r1[i + 1] - r0[i + 1]) * inv;
            double g2 = gx * gx + gy * gy;
            if (!(g2 >= 0)) /* NaN heights: not a slope */
                continue;
            double g = sqrt(g2), t = g / (1.0 + g);
            int k = (int)(t * T_STEPS);
            int lo = step_bin[k < T_STEPS ? k : T_STEPS - 1];
            lo += lo + 1 < TRAV_DEM_SLOPE_BINS && g2 >= edge_t2[lo];
            s->hist[lo]++;
            s->n++;
            s->sum_deg += (lo + 0.5) * (90.0 / TRAV_DEM_SLOPE_BINS);
            g2max = g2 > g2max ? g2 : g2max;
        }
    }
    s->max_deg = atan(sqrt(g2max)) * DEG;
    return TRAV_OK;
}

static double quantile(const trav_dem_slope *s, double q)
{
    if (!s->n)
        return 0.0;
    uint64_t want = (uint64_t)ceil(q * (double)s->n), c = 0;
    want = want < 1 ? 1 : want;
    for (int b = 0; b < TRAV_DEM_SLOPE_BINS; b++) {
        c += s->hist[b];
        if (c >= want)
            return (b + 0.5) * (90.0 / TRAV_DEM_SLOPE_BINS);
    }
    return 90.0;
}

void trav_dem_slope_get_summary(const trav_dem_slope *s, trav_dem_slope_summary *out)
{
    if (!out)
        return;
    memset(out, 0, sizeof *out);
    if (!s || !s->n)
        return;
    out->n = s->n;
    out->mean_deg = s->sum_deg / (double)s->n;
    out->median_deg = quantile(s, 0.5);
    out->p90_deg = quantile(s, 0.9);
    out->max_deg = s->max_deg;
    uint64_t over = 0;
    for (int b = 45 * TRAV_DEM_SLOPE_BINS / 90; b < TRAV_DEM_SLOPE_BINS; b++)
        over += s->hist[b];
    out->frac_over_45 = (double)over / (double)s->n;
}

trav_status trav_dem_slope_judge(const trav_dem_slope *s, const char *name, char *warn, size_t n,
                                 trav_error *err)
{
    if (warn && n)
        warn[0] = 0;
    if (!s)
        return trav_error_set(err, TRAV_E_INVALID, "NULL slope histogram");
    if (!s->n)
        return TRAV_OK;
    trav_dem_slope_summary m;
    trav_dem_slope_get_summary(s, &m);
    name = nz(name);
    /* what the same ground would show in metres if the heights were in cm or
     * ft: the tangent shrinks by 100 or 3.28 */
    double t = tan(m.median_deg / DEG);
    double as_cm = atan(t / 100.0) * DEG, as_ft = atan(t * 0.3048) * DEG;
    if (m.median_deg > TRAV_DEM_SLOPE_REFUSE_DEG)
        return trav_error_set(
            err, TRAV_E_RANGE,
            "%s: half of the DEM's cells are steeper than %.1f deg (mean slope %.1f deg, %.0f "
            "%% of the cells over 45 deg): no ground is that steep; heights in cm or ft? "
            "(if they are cm, the ground's median slope is %.1f deg; if ft, %.1f deg); convert the heights "
            "to metres (gdal_calc.py -A %s --calc=\"A*0.01\" --outfile=dem_m.tif) or set the "
            "band's unit (gdal_edit.py -units cm %s); trav refuses a median slope over %g deg",
            name, m.median_deg, m.mean_deg, 100.0 * m.frac_over_45, as_cm, as_ft, name, name,
            TRAV_DEM_SLOPE_REFUSE_DEG);
    if (m.median_deg > TRAV_DEM_SLOPE_WARN_DEG && warn && n)
        snprintf(warn, n,
                 "%s: half of the DEM's cells are steeper than %.1f deg (mean slope %.1f deg): "
                 "steeper than the ground a forwarder drives on, and than any terrain trav was "
                 "checked on; heights in ft? (if they are, the ground's median slope is %.1f deg; "
                 "set the band's unit if so: gdal_edit.py -units ft %s)",
                 name, m.median_deg, m.mean_deg, as_ft, name);
    return TRAV_OK;
}
