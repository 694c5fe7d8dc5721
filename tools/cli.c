/* Shared helpers for the trav subcommands. */
#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

int cli_error(const char *fmt, ...)
{
    va_list ap;
    fputs("trav: error: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    return CLI_FAIL;
}

void cli_warn(const char *fmt, ...)
{
    va_list ap;
    fputs("trav: warning: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

int cli_usage_error(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "trav %s: usage error: ", cmd);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\n(see 'trav %s --help')\n", cmd);
    return CLI_USAGE;
}

int cli_parse_double(const char *flag, const char *s, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end != '\0' || errno == ERANGE || !isfinite(v)) {
        fprintf(stderr, "trav: error: %s expects a number, got '%s'\n", flag, s);
        return -1;
    }
    if (v < lo || v > hi) {
        fprintf(stderr, "trav: error: %s %s is outside [%g, %g]\n", flag, s, lo, hi);
        return -1;
    }
    *out = v;
    return 0;
}

int cli_parse_int(const char *flag, const char *s, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (end == s || *end != '\0' || errno == ERANGE) {
        fprintf(stderr, "trav: error: %s expects an integer, got '%s'\n", flag, s);
        return -1;
    }
    if (v < lo || v > hi) {
        fprintf(stderr, "trav: error: %s %s is outside [%ld, %ld]\n", flag, s, lo, hi);
        return -1;
    }
    *out = v;
    return 0;
}

int cli_parse_xy(const char *flag, const char *s, double *x, double *y)
{
    const char *comma = strchr(s, ',');
    if (!comma) {
        fprintf(stderr, "trav: error: %s expects X,Y, got '%s'\n", flag, s);
        return -1;
    }
    char buf[128];
    size_t n = (size_t)(comma - s);
    if (n >= sizeof buf) n = sizeof buf - 1;
    memcpy(buf, s, n);
    buf[n] = '\0';
    if (cli_parse_double(flag, buf, -1e12, 1e12, x) != 0) return -1;
    return cli_parse_double(flag, comma + 1, -1e12, 1e12, y);
}

double cli_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- data files: weights and vehicles ----------------------------------- */

#ifndef TRAV_SHARE_DIR
#define TRAV_SHARE_DIR "/usr/local/share/libtrav"
#endif

const char *cli_share_dir(void) { return TRAV_SHARE_DIR; }

static int is_file(const char *p)
{
    struct stat sb;
    return p && *p && stat(p, &sb) == 0 && S_ISREG(sb.st_mode);
}

/* The directory above the executable's (PREFIX for PREFIX/bin/trav, the
 * source tree for bin/trav); "" when unknown. */
static void exe_prefix(char *buf, size_t n)
{
    char exe[4096];
    buf[0] = 0;
    ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (len <= 0)
        return;
    exe[len] = 0;
    for (int up = 0; up < 2; up++) {
        char *sl = strrchr(exe, '/');
        if (!sl)
            return;
        *sl = 0;
    }
    snprintf(buf, n, "%s", exe[0] ? exe : "/");
}

typedef struct {
    char list[8192];
    size_t used;
} searched;

static void searched_add(searched *s, const char *fmt, const char *a)
{
    if (s->used >= sizeof s->list)
        return;
    int w = snprintf(s->list + s->used, sizeof s->list - s->used, "%s", s->used ? "\n    " : "    ");
    if (w > 0)
        s->used += (size_t)w;
    if (s->used >= sizeof s->list)
        return;
    w = snprintf(s->list + s->used, sizeof s->list - s->used, fmt, a);
    if (w > 0)
        s->used += (size_t)w;
}

/* subdir/name(ext) in ./, PREFIX/share/libtrav, PREFIX (a source tree) and
 * the compiled-in share directory. */
static int search_data(const char *subdir, const char *name, const char *ext, searched *sr,
                       char *out, size_t n)
{
    char pre[4096], dirs[4][4400];
    exe_prefix(pre, sizeof pre);
    int nd = 0;
    snprintf(dirs[nd++], sizeof dirs[0], "./%s", subdir);
    if (pre[0]) {
        snprintf(dirs[nd++], sizeof dirs[0], "%s/share/libtrav/%s", pre, subdir);
        snprintf(dirs[nd++], sizeof dirs[0], "%s/%s", pre, subdir);
    }
    snprintf(dirs[nd++], sizeof dirs[0], "%s/%s", TRAV_SHARE_DIR, subdir);
    size_t ln = strlen(name), le = strlen(ext);
    int has_ext = ln >= le && strcmp(name + ln - le, ext) == 0;
    for (int d = 0; d < nd; d++) {
        /* NAME.ext, then NAME as it is */
        for (int e = has_ext ? 1 : 0; e < 2; e++) {
            char p[8192];
            if (snprintf(p, sizeof p, "%s/%s%s", dirs[d], name, e == 0 ? ext : "") >=
                (int)sizeof p)
                continue;
            if (is_file(p) && strlen(p) < n) {
                strcpy(out, p);
                return 1;
            }
            if (e == 0 || has_ext)
                searched_add(sr, "%s", p);
        }
    }
    return 0;
}

static int bare_name(const char *s) { return s && *s && !strchr(s, '/'); }

int cli_find_weights(const char *given, char *out, size_t n)
{
    searched sr = {{0}, 0};
    if (given) {
        if (!bare_name(given) || is_file(given)) {
            snprintf(out, n, "%s", given);
            return 0;
        }
        searched_add(&sr, "%s (--weights: no such file)", given);
        if (search_data("weights", given, ".trvw", &sr, out, n))
            return 0;
        return cli_error("cannot find the network weights '%s'; searched:\n%s\n"
                         "(give --weights PATH/TO/W.trvw)",
                         given, sr.list);
    }
    const char *env = getenv("TRAV_WEIGHTS");
    if (env && *env) {
        snprintf(out, n, "%s", env);
        return 0;
    }
    searched_add(&sr, "%s", "--weights: not given");
    searched_add(&sr, "%s", "$TRAV_WEIGHTS: not set");
    if (search_data("weights", "trav-default", ".trvw", &sr, out, n))
        return 0;
    return cli_error("cannot find the network weights (trav-default.trvw); searched:\n%s\n"
                     "(give --weights W.trvw, set TRAV_WEIGHTS, or `make install` them)",
                     sr.list);
}

int cli_find_vehicle(const char *given, char *out, size_t n)
{
    searched sr = {{0}, 0};
    if (!given || !*given)
        return cli_error("no vehicle description given");
    if (!bare_name(given) || is_file(given)) {
        snprintf(out, n, "%s", given);
        return 0;
    }
    searched_add(&sr, "%s (no such file)", given);
    if (search_data("vehicles", given, ".ini", &sr, out, n))
        return 0;
    return cli_error("cannot find the vehicle description '%s'; searched:\n%s\n"
                     "(give a path, e.g. --vehicle vehicles/forwarder.ini)",
                     given, sr.list);
}

/* ---- GeoJSON: the first LineString ---------------------------------------- */

const char *cli_skip_bom(const char *text)
{
    return text && !strncmp(text, "\xEF\xBB\xBF", 3) ? text + 3 : text;
}

typedef struct {
    const char *p;
    const char *ls_coords; /* the first LineString's coordinates value */
    const char *ls_props;  /* the properties value of the Feature whose geometry it is */
    char types[160];       /* geometry types seen, for the message */
    int depth;
    int bad;
    int foreign; /* > 0 inside a member that is not GeoJSON structure (properties,
                    foreign members): LineStrings there are not the path */
} json_walk;

static void jw_ws(json_walk *w)
{
    while (*w->p == ' ' || *w->p == '\t' || *w->p == '\n' || *w->p == '\r')
        w->p++;
}

/* A string: *s, *len receive its raw contents. */
static int jw_string(json_walk *w, const char **s, size_t *len)
{
    if (*w->p != '"')
        return -1;
    const char *a = ++w->p;
    while (*w->p && *w->p != '"') {
        if (*w->p == '\\' && w->p[1])
            w->p++;
        w->p++;
    }
    if (*w->p != '"')
        return -1;
    if (s)
        *s = a;
    if (len)
        *len = (size_t)(w->p - a);
    w->p++;
    return 0;
}

static int jw_value(json_walk *w);

static int jw_object(json_walk *w)
{
    const char *type = NULL, *coords = NULL, *props = NULL, *ls_before = w->ls_coords;
    size_t tlen = 0;
    int has_geometry = 0;
    w->p++; /* { */
    jw_ws(w);
    if (*w->p == '}') {
        w->p++;
        return 0;
    }
    for (;;) {
        const char *k;
        size_t kl;
        jw_ws(w);
        if (jw_string(w, &k, &kl))
            return -1;
        jw_ws(w);
        if (*w->p++ != ':')
            return -1;
        jw_ws(w);
        if (kl == 4 && !memcmp(k, "type", 4) && *w->p == '"') {
            if (jw_string(w, &type, &tlen))
                return -1;
        } else {
            if (kl == 11 && !memcmp(k, "coordinates", 11))
                coords = w->p;
            if (kl == 10 && !memcmp(k, "properties", 10))
                props = w->p;
            if (kl == 8 && !memcmp(k, "geometry", 8))
                has_geometry = 1;
            /* RFC 7946 structure: a FeatureCollection's features, a Feature's
             * geometry, a GeometryCollection's geometries */
            int structural = (kl == 8 && (!memcmp(k, "features", 8) || !memcmp(k, "geometry", 8))) ||
                             (kl == 10 && !memcmp(k, "geometries", 10)) ||
                             (kl == 11 && !memcmp(k, "coordinates", 11));
            w->foreign += !structural;
            int rc = jw_value(w);
            w->foreign -= !structural;
            if (rc)
                return -1;
        }
        jw_ws(w);
        if (*w->p == ',') {
            w->p++;
            continue;
        }
        if (*w->p == '}') {
            w->p++;
            break;
        }
        return -1;
    }
    if (w->foreign)
        return 0;
    if (has_geometry && !ls_before && w->ls_coords && !w->ls_props)
        w->ls_props = props ? props : "null"; /* the Feature of the LineString */
    if (type && coords && !w->ls_coords) {
        if (tlen == 10 && !memcmp(type, "LineString", 10)) {
            w->ls_coords = coords;
        } else {
            size_t u = strlen(w->types);
            if (u + tlen + 3 < sizeof w->types && !strstr(w->types, type))
                snprintf(w->types + u, sizeof w->types - u, "%s%.*s", u ? ", " : "", (int)tlen,
                         type);
        }
    }
    return 0;
}

static int jw_value(json_walk *w)
{
    if (++w->depth > 200)
        return -1;
    int rc = 0;
    jw_ws(w);
    char c = *w->p;
    if (c == '{') {
        rc = jw_object(w);
    } else if (c == '[') {
        w->p++;
        jw_ws(w);
        if (*w->p == ']') {
            w->p++;
        } else {
            for (;;) {
                if (jw_value(w)) {
                    rc = -1;
                    break;
                }
                jw_ws(w);
                if (*w->p == ',') {
                    w->p++;
                    continue;
                }
                if (*w->p == ']') {
                    w->p++;
                    break;
                }
                rc = -1;
                break;
            }
        }
    } else if (c == '"') {
        rc = jw_string(w, NULL, NULL);
    } else if (c == '-' || (c >= '0' && c <= '9')) {
        char *e;
        strtod(w->p, &e);
        if (e == w->p)
            rc = -1;
        w->p = e;
    } else if (!strncmp(w->p, "true", 4)) {
        w->p += 4;
    } else if (!strncmp(w->p, "false", 5)) {
        w->p += 5;
    } else if (!strncmp(w->p, "null", 4)) {
        w->p += 4;
    } else {
        rc = -1;
    }
    w->depth--;
    return rc;
}

int cli_geojson_linestring(const char *text, double **xy, size_t *n, char *why, size_t why_n)
{
    *xy = NULL;
    *n = 0;
    json_walk w;
    memset(&w, 0, sizeof w);
    w.p = cli_skip_bom(text);
    if (jw_value(&w) != 0) {
        snprintf(why, why_n, "not valid JSON (near byte %ld)", (long)(w.p - text));
        return -1;
    }
    jw_ws(&w);
    if (*w.p) {
        snprintf(why, why_n, "not valid JSON (text after the end, byte %ld)", (long)(w.p - text));
        return -1;
    }
    if (!w.ls_coords) {
        if (w.types[0])
            snprintf(why, why_n, "no LineString geometry (found %s)", w.types);
        else
            snprintf(why, why_n, "no LineString geometry");
        return -1;
    }
    const char *p = w.ls_coords;
    size_t cap = 64, cnt = 0;
    double *pts = malloc(cap * 2 * sizeof *pts);
    if (!pts) {
        snprintf(why, why_n, "out of memory");
        return -1;
    }
#define SKIPWS() while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') p++
    SKIPWS();
    if (*p++ != '[')
        goto malformed;
    SKIPWS();
    if (*p == ']')
        goto done;
    for (;;) {
        SKIPWS();
        if (*p++ != '[')
            goto malformed;
        double v[3];
        int k = 0;
        for (;;) {
            SKIPWS();
            if (!(*p == '-' || (*p >= '0' && *p <= '9')))
                goto malformed;
            char *e;
            double x = strtod(p, &e);
            if (e == p || !isfinite(x) || k >= 3)
                goto malformed;
            v[k++] = x;
            p = e;
            SKIPWS();
            if (*p == ',') {
                p++;
                continue;
            }
            if (*p == ']') {
                p++;
                break;
            }
            goto malformed;
        }
        if (k < 2)
            goto malformed;
        if (cnt == cap) {
            double *np = realloc(pts, cap * 4 * sizeof *pts);
            if (!np) {
                free(pts);
                snprintf(why, why_n, "out of memory");
                return -1;
            }
            pts = np;
            cap *= 2;
        }
        pts[2 * cnt] = v[0];
        pts[2 * cnt + 1] = v[1];
        cnt++;
        SKIPWS();
        if (*p == ',') {
            p++;
            continue;
        }
        if (*p == ']')
            break;
        goto malformed;
    }
#undef SKIPWS
done:
    *xy = pts;
    *n = cnt;
    return 0;
malformed:
    free(pts);
    snprintf(why, why_n, "malformed LineString coordinates (each position needs 2 or 3 finite "
                         "numbers)");
    return -1;
}

/* The numbers of the array at w->p into *vals (malloc'd), *n; -1 if it is
 * not an array of numbers. */
static int jw_number_array(json_walk *w, double **vals, size_t *n)
{
    size_t cap = 64, cnt = 0;
    double *v = malloc(cap * sizeof *v);
    if (!v || *w->p++ != '[')
        goto bad;
    jw_ws(w);
    if (*w->p == ']') {
        w->p++;
        goto done;
    }
    for (;;) {
        jw_ws(w);
        char *e;
        double x = strtod(w->p, &e);
        if (e == w->p || !(*w->p == '-' || (*w->p >= '0' && *w->p <= '9')))
            goto bad;
        w->p = e;
        if (cnt == cap) {
            double *nv = realloc(v, cap * 2 * sizeof *v);
            if (!nv)
                goto bad;
            v = nv;
            cap *= 2;
        }
        v[cnt++] = x;
        jw_ws(w);
        if (*w->p == ',') {
            w->p++;
            continue;
        }
        if (*w->p++ == ']')
            break;
        goto bad;
    }
done:
    *vals = v;
    *n = cnt;
    return 0;
bad:
    free(v);
    return -1;
}

int cli_geojson_linestring_numbers(const char *text, const char *key, double **vals, size_t *n,
                                   char *why, size_t why_n)
{
    *vals = NULL;
    *n = 0;
    json_walk w;
    memset(&w, 0, sizeof w);
    w.p = cli_skip_bom(text);
    if (jw_value(&w) != 0 || !w.ls_coords) {
        snprintf(why, why_n, "no LineString geometry");
        return -1;
    }
    if (!w.ls_props || *w.ls_props != '{')
        return 1;
    w.p = w.ls_props + 1;
    size_t want = strlen(key);
    for (;;) {
        const char *k;
        size_t kl;
        jw_ws(&w);
        if (*w.p == '}' || jw_string(&w, &k, &kl))
            return 1;
        jw_ws(&w);
        if (*w.p++ != ':')
            return 1;
        jw_ws(&w);
        if (kl == want && !memcmp(k, key, kl)) {
            if (jw_number_array(&w, vals, n) != 0) {
                snprintf(why, why_n, "properties.%s is not an array of numbers", key);
                return -1;
            }
            return 0;
        }
        if (jw_value(&w))
            return 1;
        jw_ws(&w);
        if (*w.p == ',')
            w.p++;
    }
}

char *cli_slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t cap = 1 << 16, n = 0, got;
    char *buf = malloc(cap + 1);
    while (buf && (got = fread(buf + n, 1, cap - n, f)) > 0) {
        n += got;
        if (n == cap) {
            char *nb = cap < ((size_t)1 << 30) ? realloc(buf, cap * 2 + 1) : NULL;
            if (!nb) {
                free(buf);
                buf = NULL;
                errno = ENOMEM;
                break;
            }
            buf = nb;
            cap *= 2;
        }
    }
    fclose(f);
    if (!buf) return NULL;
    buf[n] = 0;
    if (len) *len = n;
    return buf;
}
