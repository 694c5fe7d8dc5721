/* trav render --path: paths from GeoJSON ("coordinates" arrays) or text with
 * x,y per line, and their legend names (tools/render_cli.h). */
#include "cli.h"
#include "raster.h"
#include "render_cli.h"

#include <ogr_srs_api.h>

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>



static int path_push(path *p, double x, double y)
{
    if (p->n == p->cap) {
        size_t nc = p->cap ? 2 * p->cap : 256;
        double *q = realloc(p->xy, 2 * nc * sizeof *q);
        if (!q)
            return -1;
        p->xy = q;
        p->cap = nc;
    }
    p->xy[2 * p->n] = x;
    p->xy[2 * p->n + 1] = y;
    p->n++;
    return 0;
}


/* The next "coordinates" member at or after p (in text s): the key itself,
 * not those letters inside a string value -- a property or the command line
 * that quotes them (\"coordinates\"), where the quote is escaped by an odd
 * number of backslashes -- nor a string value "coordinates" (no ':' after
 * it).  NULL when there is none. */
static const char *next_coords(const char *s, const char *p)
{
    while ((p = strstr(p, "\"coordinates\""))) {
        size_t bs = 0;
        while (p - bs > s && p[-1 - (ptrdiff_t)bs] == '\\')
            bs++;
        const char *q = p + 13;
        q += strspn(q, " \t\r\n");
        if (bs % 2 == 0 && *q == ':')
            return p;
        p++;
    }
    return NULL;
}

/* Parse every "coordinates" array into paths (each one a path).  Inside an
 * array only numbers, brackets, commas and white space are accepted; every
 * position needs 2 (or 3, with an altitude) finite numbers.  -1 on junk. */
static int parse_geojson(const char *s, path *paths, int *np, int cap)
{
    const char *p = s;
    while ((p = next_coords(s, p))) {
        if (*np >= cap)
            return -2;
        p = strchr(p, '[');
        if (!p)
            return -1;
        path *cur = &paths[(*np)++];
        int depth = 0, k = 0;
        double pt[2] = {0, 0};
        for (; *p; p++) {
            if (*p == '[') {
                depth++;
                k = 0;
            } else if (*p == ']') {
                if (k > 3 || (k > 0 && k < 2))
                    return -1; /* a position of 1 or more than 3 numbers */
                if (k >= 2 && path_push(cur, pt[0], pt[1]))
                    return -1;
                k = -100; /* pushed */
                if (--depth == 0)
                    break;
            } else if (*p == '-' || *p == '+' || *p == '.' || isdigit((unsigned char)*p)) {
                char *end;
                double v = strtod(p, &end);
                if (end == p || !isfinite(v) || k < 0)
                    return -1;
                if (k < 2)
                    pt[k] = v;
                k++;
                p = end - 1;
            } else if (*p != ',' && !isspace((unsigned char)*p)) {
                return -1; /* nan, null, a string, ... */
            }
        }
        if (depth != 0)
            return -1;
    }
    return 0;
}

/* Text: "x,y" (or x y, x;y) per line; blank lines, '#' comments and a
 * non-numeric first line (a CSV header) are skipped.  Anything else is an
 * error naming the line in *bad_line. */
static int parse_text_path(char *s, path *p, int *bad_line)
{
    int line = 0, numeric = 0;
    for (char *l = s, *next; l; l = next) {
        next = strchr(l, '\n');
        if (next)
            *next++ = '\0';
        line++;
        char *h = strchr(l, '#');
        if (h)
            *h = '\0';
        for (char *c = l; *c; c++)
            if (*c == ',' || *c == ';' || *c == '\t' || *c == '\r')
                *c = ' ';
        char *q = l;
        while (*q == ' ')
            q++;
        if (!*q)
            continue;
        char *e1, *e2;
        double x = strtod(q, &e1);
        double y = e1 != q ? strtod(e1, &e2) : 0;
        if (e1 == q || e2 == e1) {
            if (!numeric && p->n == 0 && line == 1)
                continue; /* header line */
            *bad_line = line;
            return -1;
        }
        /* further numeric columns are allowed (x,y,z), junk is not */
        if (e2[strspn(e2, "0123456789+-.eE ")] != '\0' || !isfinite(x) || !isfinite(y)) {
            *bad_line = line;
            return -1;
        }
        numeric = 1;
        if (path_push(p, x, y))
            return -1;
    }
    return 0;
}

/* --- Just enough JSON to name a feature: values are skipped string-aware,
 * an object's members are walked at its own level. --------------------- */

static const char *json_ws(const char *p) { return p + strspn(p, " \t\r\n"); }

/* The end of the JSON value at p, or NULL when it is cut off. */
static const char *json_skip(const char *p)
{
    p = json_ws(p);
    if (*p == '"') {
        for (p++; *p && *p != '"'; p++)
            if (*p == '\\' && p[1])
                p++;
        return *p ? p + 1 : NULL;
    }
    if (*p == '{' || *p == '[') {
        int depth = 0;
        for (; *p; p++) {
            if (*p == '"') {
                const char *q = json_skip(p);
                if (!q)
                    return NULL;
                p = q - 1;
            } else if (*p == '{' || *p == '[') {
                depth++;
            } else if ((*p == '}' || *p == ']') && --depth == 0) {
                return p + 1;
            }
        }
        return NULL;
    }
    const char *q = p + strcspn(p, ",}] \t\r\n");
    return q > p ? q : NULL;
}

/* The value of member `key` of the object at obj ('{'), or NULL. */
static const char *json_member(const char *obj, const char *key)
{
    obj = json_ws(obj);
    if (*obj != '{')
        return NULL;
    size_t kl = strlen(key);
    const char *p = json_ws(obj + 1);
    while (*p == '"') {
        const char *k0 = p + 1, *ke = json_skip(p);
        if (!ke)
            return NULL;
        int match = (size_t)(ke - 1 - k0) == kl && !strncmp(k0, key, kl);
        p = json_ws(ke);
        if (*p != ':')
            return NULL;
        p = json_ws(p + 1);
        if (match)
            return p;
        if (!(p = json_skip(p)))
            return NULL;
        p = json_ws(p);
        if (*p != ',')
            return NULL;
        p = json_ws(p + 1);
    }
    return NULL;
}

static void utf8_put(char *buf, size_t cap, size_t *n, unsigned long cp)
{
    char t[4];
    size_t k = 0;
    if (cp < 0x80) {
        t[k++] = (char)cp;
    } else if (cp < 0x800) {
        t[k++] = (char)(0xC0 | cp >> 6);
        t[k++] = (char)(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
        t[k++] = (char)(0xE0 | cp >> 12);
        t[k++] = (char)(0x80 | ((cp >> 6) & 0x3F));
        t[k++] = (char)(0x80 | (cp & 0x3F));
    } else {
        t[k++] = (char)(0xF0 | cp >> 18);
        t[k++] = (char)(0x80 | ((cp >> 12) & 0x3F));
        t[k++] = (char)(0x80 | ((cp >> 6) & 0x3F));
        t[k++] = (char)(0x80 | (cp & 0x3F));
    }
    if (*n + k < cap) {
        memcpy(buf + *n, t, k);
        *n += k;
    }
}

/* Four hex digits at p, or -1. */
static long hex4(const char *p)
{
    long v = 0;
    for (int k = 0; k < 4; k++) {
        char c = p[k];
        int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10
              : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
        if (d < 0)
            return -1;
        v = v * 16 + d;
    }
    return v;
}

/* A JSON string value into buf (escapes decoded, control characters as
 * spaces); 0 when v is not a string. */
static int json_string(const char *v, char *buf, size_t cap)
{
    size_t n = 0;
    buf[0] = '\0';
    if (!v || *v != '"' || cap < 2)
        return 0;
    for (const char *p = v + 1; *p && *p != '"'; p++) {
        if (*p == '\\' && p[1]) {
            p++;
            if (*p == 'u') {
                long c = hex4(p + 1);
                if (c < 0) {
                    buf[0] = '\0';
                    return 0;
                }
                p += 4;
                if (c >= 0xD800 && c <= 0xDBFF && p[1] == '\\' && p[2] == 'u') {
                    long lo = hex4(p + 3);
                    if (lo >= 0xDC00 && lo <= 0xDFFF) {
                        c = 0x10000 + ((c - 0xD800) << 10) + (lo - 0xDC00);
                        p += 6;
                    }
                }
                if (c >= 0xD800 && c <= 0xDFFF)
                    c = '?';
                if (c < 0x20)
                    c = ' ';
                utf8_put(buf, cap, &n, (unsigned long)c);
            } else {
                char c = strchr("ntrbf", *p) ? ' ' : *p; /* \" \\ \/ as themselves */
                if (n + 1 < cap)
                    buf[n++] = c;
            }
        } else if (n + 1 < cap) {
            buf[n++] = (unsigned char)*p < 0x20 ? ' ' : *p; /* raw UTF-8 bytes pass */
        }
    }
    buf[n] = '\0';
    return 1;
}

/* A path's name from a GeoJSON feature's properties: "name"; else the cost
 * trav plan planned it with ("cost_kind", or a string "cost"), and for a
 * heading-aware path its turning radius.  "" when there is none. */
static void feature_name(const char *feat, char *buf, size_t cap)
{
    buf[0] = '\0';
    const char *props = json_member(feat, "properties"), *v;
    if (!props || *props != '{')
        return;
    if ((v = json_member(props, "name")) && json_string(v, buf, cap) && *buf)
        return;
    char kind[64] = "", planner[64] = "";
    if (!((v = json_member(props, "cost_kind")) && json_string(v, kind, sizeof kind) && *kind) &&
        !((v = json_member(props, "cost")) && json_string(v, kind, sizeof kind) && *kind))
        return;
    if ((v = json_member(props, "planner")))
        json_string(v, planner, sizeof planner);
    double r = (v = json_member(props, "turn_radius_m")) ? strtod(v, NULL) : NAN;
    if (!strcmp(planner, "heading-aware") && isfinite(r) && r > 0)
        snprintf(buf, cap, "%s cost, turning radius %g m", kind,
                 r >= 10 ? round(r) : round(r * 10) / 10);
    else if (!strcmp(planner, "heading-aware"))
        snprintf(buf, cap, "%s cost, heading-aware", kind);
    else
        snprintf(buf, cap, "%s cost", kind);
}

/* "coordinates" members in [a, b) of text s. */
static int count_coords(const char *s, const char *a, const char *b)
{
    int n = 0;
    for (const char *p = a; (p = next_coords(s, p)) && p < b; p++)
        n++;
    return n;
}

/* Name paths[first ..] (in parse_geojson's order) by their features. */
static void geojson_names(const char *s, path *paths, int first, int np)
{
    const char *top = json_ws(s), *f = json_member(top, "features");
    int k = first;
    if (f && *f == '[') {
        const char *p = json_ws(f + 1);
        while (*p == '{' && k < np) {
            const char *e = json_skip(p);
            if (!e)
                return;
            int c = count_coords(s, p, e);
            char name[128];
            feature_name(p, name, sizeof name);
            for (int q = 0; q < c && k < np; q++, k++)
                snprintf(paths[k].name, sizeof paths[k].name, "%s", name);
            p = json_ws(e);
            if (*p != ',')
                break;
            p = json_ws(p + 1);
        }
    } else if (*top == '{' && count_coords(s, top, top + strlen(top)) == np - first) {
        /* A single Feature (or bare geometry: no properties, no name). */
        char name[128];
        feature_name(top, name, sizeof name);
        for (; k < np; k++)
            snprintf(paths[k].name, sizeof paths[k].name, "%s", name);
    }
}

/* Legend names: a path without one gets its file's stem (numbered when the
 * file has several such paths).  Equal names are told apart by the file:
 * file-named ones take the whole file name ("path.csv", "path.geojson"),
 * property-named ones the stem in brackets; a number when still equal. */
void finish_names(path *paths, int np)
{
    int from_file[64] = {0}, idx[64] = {0}, total[64] = {0};
    if (np > 64)
        np = 64;
    for (int k = 0; k < np; k++)
        from_file[k] = !paths[k].name[0];
    for (int k = 0; k < np; k++)
        for (int q = 0; q < np; q++)
            if (from_file[k] && from_file[q] && paths[q].file_idx == paths[k].file_idx) {
                total[k]++;
                idx[k] += q < k;
            }
    for (int pass = 0; pass < 3; pass++) {
        int dup[64] = {0}, ord[64] = {0};
        for (int k = 0; k < np; k++)
            for (int q = 0; q < np; q++)
                if (q != k && !strcmp(paths[q].name, paths[k].name)) {
                    dup[k] = 1;
                    ord[k] += q < k;
                }
        for (int k = 0; k < np; k++) {
            char t[200];
            if (pass == 0 && from_file[k]) {
                snprintf(t, sizeof t, "%s", paths[k].stem);
            } else if (pass == 0 || !dup[k]) {
                continue;
            } else if (pass == 1 && from_file[k]) {
                snprintf(t, sizeof t, "%s", paths[k].file);
            } else if (pass == 1) {
                snprintf(t, sizeof t, "%s (%s)", paths[k].name, paths[k].stem);
            } else {
                snprintf(t, sizeof t, "%s #%d", paths[k].name, ord[k] + 1);
            }
            if (from_file[k] && pass < 2 && total[k] > 1) {
                size_t l = strlen(t);
                snprintf(t + l, sizeof t - l, " %d", idx[k] + 1);
            }
            snprintf(paths[k].name, sizeof paths[k].name, "%.127s", t);
        }
    }
}

static void file_stem(const char *fn, char *buf, size_t cap)
{
    snprintf(buf, cap, "%s", base_name(fn));
    char *dot = strrchr(buf, '.');
    if (dot && dot != buf)
        *dot = '\0';
}

/* Whether a point of p lies within the grid's pixel edges. */
static int path_overlaps(const path *p, const trav_grid *g)
{
    double h = 0.5 * g->cell_m, x0 = g->x0_m - h, x1 = g->x0_m + (double)(g->nx - 1) * g->cell_m + h;
    double y1 = g->y0_m + h, y0 = g->y0_m - (double)(g->ny - 1) * g->cell_m - h;
    for (size_t k = 0; k < p->n; k++) {
        double x = p->xy[2 * k], y = p->xy[2 * k + 1];
        if (x >= x0 && x <= x1 && y >= y0 && y <= y1)
            return 1;
    }
    return 0;
}

static int lonlat_range(const path *p)
{
    for (size_t k = 0; k < p->n; k++)
        if (fabs(p->xy[2 * k]) > 180.0 || fabs(p->xy[2 * k + 1]) > 90.0)
            return 0;
    return 1;
}

/* WGS 84 longitude, latitude -> the map's CRS, in place; 0 or -1. */
static int from_lonlat(path *p, const char *crs_wkt)
{
    OGRSpatialReferenceH src = OSRNewSpatialReference(NULL), dst = OSRNewSpatialReference(NULL);
    OGRCoordinateTransformationH ct = NULL;
    int rc = -1;
    if (src && dst && OSRImportFromEPSG(src, 4326) == OGRERR_NONE &&
        OSRImportFromWkt(dst, &(char *){(char *)crs_wkt}) == OGRERR_NONE) {
        OSRSetAxisMappingStrategy(src, OAMS_TRADITIONAL_GIS_ORDER); /* lon, lat */
        OSRSetAxisMappingStrategy(dst, OAMS_TRADITIONAL_GIS_ORDER);
        ct = OCTNewCoordinateTransformation(src, dst);
    }
    if (ct) {
        rc = 0;
        for (size_t k = 0; k < p->n && !rc; k++) {
            int ok = 0;
            if (!OCTTransformEx(ct, 1, &p->xy[2 * k], &p->xy[2 * k + 1], NULL, &ok) || !ok ||
                !isfinite(p->xy[2 * k]) || !isfinite(p->xy[2 * k + 1]))
                rc = -1;
        }
        OCTDestroyCoordinateTransformation(ct);
    }
    if (src) OSRDestroySpatialReference(src);
    if (dst) OSRDestroySpatialReference(dst);
    return rc;
}

/* Each path of file fn in the map's coordinates: as given when it overlaps
 * the map; a GeoJSON without a "crs" member in the longitude/latitude range
 * (RFC 7946, e.g. `trav plan --rfc7946`) reprojected to the map's CRS; a path
 * that still misses the map is refused (it would draw nothing). */
static int paths_on_map(const char *fn, int geojson_no_crs, path *paths, int first, int np,
                        const raster_georef *map)
{
    const trav_grid *g = &map->grid;
    for (int k = first; k < np; k++) {
        path *p = &paths[k];
        if (path_overlaps(p, g))
            continue;
        if (geojson_no_crs && lonlat_range(p)) {
            if (!map->crs_wkt[0])
                return cli_error("%s: the path is in longitude/latitude (RFC 7946 GeoJSON) and "
                                 "the map has no CRS to reproject it to; write the path in the "
                                 "map's coordinates (trav plan without --rfc7946)", fn);
            if (from_lonlat(p, map->crs_wkt))
                return cli_error("%s: cannot reproject the longitude/latitude path to the "
                                 "map's CRS", fn);
            if (path_overlaps(p, g))
                continue;
        }
        double h = 0.5 * g->cell_m;
        return cli_error("%s: the path (first point %.3f, %.3f) lies entirely outside the map "
                         "(x %.3f to %.3f, y %.3f to %.3f); is it in another coordinate "
                         "system?",
                         fn, p->xy[0], p->xy[1], g->x0_m - h,
                         g->x0_m + (double)(g->nx - 1) * g->cell_m + h,
                         g->y0_m - (double)(g->ny - 1) * g->cell_m - h, g->y0_m + h);
    }
    return CLI_OK;
}

int load_paths(const char *fn, const raster_georef *map, path *paths, int *np, int cap)
{
    size_t len;
    errno = 0;
    char *s = cli_slurp(fn, &len);
    if (!s)
        return cli_error("%s: cannot read the path file: %s", fn,
                         errno ? strerror(errno) : "out of memory");
    if (cli_skip_bom(s) != s) /* a UTF-8 byte-order mark */
        memmove(s, s + 3, len - 2), len -= 3;
    int before = *np, rc, bad_line = 0, geojson_no_crs = 0;
    if (next_coords(s, s)) {
        geojson_no_crs = !strstr(s, "\"crs\"");
        rc = parse_geojson(s, paths, np, cap);
        if (rc == 0)
            geojson_names(s, paths, before, *np);
    } else {
        if (*np >= cap) {
            free(s);
            return cli_error("too many paths (at most %d)", cap);
        }
        rc = parse_text_path(s, &paths[(*np)++], &bad_line);
    }
    free(s);
    if (rc == -2)
        return cli_error("%s: too many paths (at most %d)", fn, cap);
    if (rc && bad_line)
        return cli_error("%s:%d: expected 'x,y' with two finite numbers", fn, bad_line);
    if (rc)
        return cli_error("%s: malformed path file (GeoJSON coordinates must be arrays of "
                         "finite numbers)", fn);
    /* An empty geometry ("coordinates": []) draws nothing: dropped, so that
     * every path kept has a first point (the messages below name it). */
    int kept = before;
    for (int k = before; k < *np; k++) {
        if (paths[k].n == 0) {
            free(paths[k].xy);
        } else {
            if (kept != k) paths[kept] = paths[k];
            kept++;
        }
    }
    for (int k = kept; k < *np; k++) memset(&paths[k], 0, sizeof paths[k]);
    *np = kept;
    size_t pts = 0;
    for (int k = before; k < *np; k++) {
        pts += paths[k].n;
        snprintf(paths[k].file, sizeof paths[k].file, "%s", base_name(fn));
        file_stem(fn, paths[k].stem, sizeof paths[k].stem);
        paths[k].file_idx = before == 0 ? 0 : paths[before - 1].file_idx + 1;
    }
    if (pts == 0)
        return cli_error("%s: no points (expected GeoJSON coordinates or x,y lines)", fn);
    return paths_on_map(fn, geojson_no_crs, paths, before, *np, map);
}
