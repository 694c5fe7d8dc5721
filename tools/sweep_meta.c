/* trav sweep: what the maps record -- band descriptions, provenance metadata,
 * the parts' fingerprints (for `trav sweep merge`) and the ensemble whose
 * members the uncertainty bands name (tools/sweep_cli.h). */
#include "cli.h"
#include "maps.h"
#include "sweep_cli.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char sweep_measures[3] = {'L', 'E', 'A'};

void kv_add(kvlist *l, const char *key, const char *fmt, ...)
{
    if (l->oom)
        return;
    if (l->n + 2 > l->cap) {
        size_t nc = l->cap ? 2 * l->cap : 32;
        char **nv = realloc(l->v, nc * sizeof *nv);
        if (!nv) {
            l->oom = 1;
            return;
        }
        l->v = nv;
        l->cap = nc;
    }
    va_list ap;
    va_start(ap, fmt);
    int len = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    size_t kl = strlen(key);
    char *e = len >= 0 ? malloc(kl + 2 + (size_t)len) : NULL;
    if (!e) {
        l->oom = 1;
        return;
    }
    memcpy(e, key, kl);
    e[kl] = '=';
    va_start(ap, fmt);
    vsnprintf(e + kl + 1, (size_t)len + 1, fmt, ap);
    va_end(ap);
    l->v[l->n++] = e;
    l->v[l->n] = NULL;
}

void kv_free(kvlist *l)
{
    for (size_t k = 0; k < l->n; k++)
        free(l->v[k]);
    free(l->v);
    memset(l, 0, sizeof *l);
}

/* The weights: file, SHA-256 of its bytes, and what it records about its
 * training (every train.* key, arch and exporter) as TRAV_WEIGHTS_<KEY>
 * (upper case, '.' -> '_': train.git_commit -> TRAV_WEIGHTS_TRAIN_GIT_COMMIT). */
static void prov_weights(kvlist *l, const char *wpath, const char *sha, const trav_cnn *cnn)
{
    kv_add(l, "TRAV_WEIGHTS", "%s", wpath);
    kv_add(l, "TRAV_WEIGHTS_SHA256", "%s", sha);
    trav_cnn_info in;
    trav_cnn_get_info(cnn, &in);
    size_t n = trav_cnn_meta_count(cnn);
    for (size_t i = 0; i < n; i++) {
        const char *k = trav_cnn_meta_key(cnn, i), *sv;
        if (!k || !(strncmp(k, "train.", 6) == 0 || !strcmp(k, "arch") || !strcmp(k, "exporter")))
            continue;
        char name[128] = "TRAV_WEIGHTS_";
        size_t u = strlen(name);
        for (const char *p = k; *p && u + 1 < sizeof name; p++)
            name[u++] = (*p >= 'a' && *p <= 'z') ? (char)(*p - 'a' + 'A')
                        : ((*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9')) ? *p : '_';
        name[u] = 0;
        double d;
        if (trav_cnn_meta_str(cnn, k, &sv) == TRAV_OK)
            kv_add(l, name, "%s", sv);
        else if (trav_cnn_meta_f64(cnn, k, &d) == TRAV_OK)
            kv_add(l, name, "%.10g", d);
        else if (!strcmp(k, "train.val_mae"))
            kv_add(l, name, "%.6g,%.6g,%.6g", in.val_mae[0], in.val_mae[1], in.val_mae[2]);
    }
}

char **make_descs(const trav_sweep_params *sp, const double *speeds, size_t nbands,
                  int with_std)
{
    size_t total = with_std ? 2 * nbands : nbands;
    char **desc = calloc(total, sizeof *desc);
    if (!desc)
        return NULL;
    for (size_t bb = 0; bb < total; bb++) {
        size_t b = bb % nbands;
        size_t s = b / (3 * (size_t)sp->n_headings), h = (b / 3) % (size_t)sp->n_headings;
        double deg = trav_sweep_heading(sp, (int)h) * (180.0 / CLI_PI);
        desc[bb] = malloc(64);
        if (!desc[bb]) {
            for (size_t k = 0; k < bb; k++)
                free(desc[k]);
            free(desc);
            return NULL;
        }
        maps_band_format(desc[bb], 64, sweep_measures[b % 3], bb >= nbands, deg, speeds[s]);
    }
    return desc;
}

/* --uncertainty: the ensemble of the main weights wpath.  Its members are
 * --ensemble LIST (file paths, comma-separated) or else the ensemble.members
 * the main file records (python -m libtrav.ensemble), next to it; the spread's
 * calibration is the main file's ensemble.std_scale_L/E/A (1 when it has
 * none: the raw spread, with a warning).  members[0] is the main network. */
static char member_paths[TRAV_SWEEP_MAX_MEMBERS][4096];
static int ensemble_calibrated;

int load_ensemble(const char *wpath, trav_cnn *main_cnn, const char *list,
                  trav_cnn **members, int *n, double scale[3])
{
    trav_error err;
    members[0] = main_cnn;
    snprintf(member_paths[0], sizeof member_paths[0], "%s", wpath);
    *n = 1;
    const char *rec = NULL;
    int recorded = !list;
    if (recorded) {
        if (trav_cnn_meta_str(main_cnn, "ensemble.members", &rec) != TRAV_OK || !rec || !*rec)
            return cli_error("%s records no ensemble (no ensemble.members): give --ensemble "
                             "W2.trvw,W3.trvw,... or calibrate one with python -m "
                             "libtrav.ensemble (docs/uncertainty.md)", wpath);
        list = rec;
    }
    char dir[4096] = ".";
    const char *slash = strrchr(wpath, '/');
    if (slash)
        snprintf(dir, sizeof dir, "%.*s", (int)(slash - wpath), wpath);
    trav_cnn_info mi;
    trav_cnn_get_info(main_cnn, &mi);
    const char *p = list;
    while (*p) {
        while (*p == ' ' || *p == ',')
            p++;
        size_t k = strcspn(p, ",");
        while (k && p[k - 1] == ' ')
            k--;
        if (!k)
            break;
        if (*n >= TRAV_SWEEP_MAX_MEMBERS)
            return cli_error("--uncertainty: more than %d networks", TRAV_SWEEP_MAX_MEMBERS);
        char *dst = member_paths[*n];
        if (recorded && p[0] != '/')
            snprintf(dst, sizeof member_paths[0], "%s/%.*s", dir, (int)k, p);
        else
            snprintf(dst, sizeof member_paths[0], "%.*s", (int)k, p);
        if (trav_cnn_load(dst, &members[*n], &err) != TRAV_OK)
            return cli_error("ensemble member: %s", err.msg);
        trav_cnn_info in;
        trav_cnn_get_info(members[*n], &in);
        (*n)++;
        if (strcmp(in.arch, mi.arch) != 0 || in.n_params != mi.n_params)
            return cli_error("ensemble member %s is a %s network, %s is a %s one", dst, in.arch,
                             wpath, mi.arch);
        p += strcspn(p, ",");
    }
    if (*n < 2)
        return cli_error("--uncertainty: the ensemble of %s has no other network", wpath);
    int calibrated = 1;
    for (int m = 0; m < 3; m++) {
        char key[64];
        snprintf(key, sizeof key, "ensemble.std_scale_%c", sweep_measures[m]);
        double v;
        if (trav_cnn_meta_f64(main_cnn, key, &v) == TRAV_OK && isfinite(v) && v > 0)
            scale[m] = v;
        else
            calibrated = 0;
    }
    ensemble_calibrated = calibrated;
    if (!calibrated) {
        scale[0] = scale[1] = scale[2] = 1;
        cli_warn("%s has no ensemble.std_scale_* calibration: the *_std bands are the raw "
                 "spread of the %d networks (python -m libtrav.ensemble calibrates it)", wpath, *n);
    }
    return CLI_OK;
}

/* CRC-32 of a file's bytes. */
static int file_crc32(const char *path, uint32_t *out)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    unsigned char buf[65536];
    uint32_t crc = 0;
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, f)) > 0)
        crc = trav_crc32(crc, buf, n);
    int bad = ferror(f);
    fclose(f);
    *out = crc;
    return bad ? -1 : 0;
}

int sweep_part_fingerprints(const sweep_origin *o, char tfp[16], char ofp[16], char *opts,
                            size_t n)
{
    trav_error err;
    uint32_t tcrc = 0, wcrc = 0;
    if (raster_dem_fingerprint(o->src, &tcrc, &err) != TRAV_OK) {
        cli_error("%s", err.msg);
        return CLI_FAIL;
    }
    if (file_crc32(o->wpath, &wcrc) != 0) {
        cli_error("%s: cannot read: %s", o->wpath, strerror(errno));
        return CLI_FAIL;
    }
    snprintf(tfp, 16, "%08x", tcrc);
    size_t u = (size_t)snprintf(opts, n,
                                "weights=%08x band=%ld nodata=%s raw=%d spacing=%.17g speeds=",
                                wcrc, o->band, o->nodata == RASTER_NODATA_MASK ? "mask" : "refuse",
                                o->raw, o->spacing);
    for (int k = 0; k < o->nspeeds && u < n; k++)
        u += (size_t)snprintf(opts + u, n - u, "%s%.17g", k ? "," : "",
                              o->speeds[k]);
    if (u < n)
        u += (size_t)snprintf(opts + u, n - u, " headings=");
    for (int k = 0; k < o->sp->n_headings && u < n; k++)
        u += (size_t)snprintf(opts + u, n - u, "%s%.17g", k ? "," : "",
                              trav_sweep_heading(o->sp, k));
    /* the default sampling adds nothing: a default sweep keeps one fingerprint */
    if (o->sampling != TRAV_SWEEP_SAMPLING_AUTO && u < n)
        u += (size_t)snprintf(opts + u, n - u, " sampling=%s",
                              o->sampling == TRAV_SWEEP_SAMPLING_SNAP ? "snap" : "exact");
    snprintf(ofp, 16, "%08x",
             trav_crc32(0, opts, strlen(opts)));
    return CLI_OK;
}

int sweep_provenance(const sweep_origin *o, const char *tfp, kvlist *prov)
{
    trav_error err;
    char wsha[65];
    if (raster_file_sha256(o->wpath, wsha) != 0) {
        cli_error("%s: cannot read: %s", o->wpath, strerror(errno));
        return CLI_FAIL;
    }
    uint32_t tcrc = 0;
    char list[8192];
    size_t u = 0;
    kv_add(prov, "TRAV_VERSION", "%s", trav_version());
    kv_add(prov, "TRAV_PRODUCT", "traversability maps (trav sweep)");
    kv_add(prov, "TRAV_BANDS", "for each speed, for each heading: L, E, A (band "
           "descriptions 'L h=45deg v=1.30'); NaN = nodata: the 10 x 5 m patch leaves the "
           "terrain%s", o->nodata == RASTER_NODATA_MASK ? " or touches a DEM hole" : "");
    kv_add(prov, "TRAV_MEASURES", "L locomotion (1 = drives at the target speed, 0 = does "
           "not move), E energy per metre / 700 kJ/m, A peak acceleration / 100 m/s^2; "
           "each in [0, 1]%s", o->raw ? " (--raw: not clamped)" : "");
    for (int k = 0; k < o->nspeeds && u < sizeof list; k++)
        u += (size_t)snprintf(list + u, sizeof list - u, "%s%g", k ? "," : "", o->speeds[k]);
    kv_add(prov, "TRAV_SPEEDS", "%s", list);
    kv_add(prov, "TRAV_SPEED_UNIT", "m/s");
    u = 0;
    for (int k = 0; k < o->sp->n_headings && u < sizeof list; k++)
        u += (size_t)snprintf(list + u, sizeof list - u, "%s%g", k ? "," : "",
                              round(trav_sweep_heading(o->sp, k) *
                                    (180.0 / CLI_PI) * 1e6) / 1e6);
    kv_add(prov, "TRAV_HEADINGS_DEG", "%s", list);
    kv_add(prov, "TRAV_HEADING_CONVENTION", "degrees, 0 = east (+x), counter-clockwise, "
           "90 = north (+y)");
    kv_add(prov, "TRAV_SPACING_M", "%.17g", o->spacing);
    kv_add(prov, "TRAV_CLAMPED", "%s", o->raw ? "no" : "yes");
    kv_add(prov, "TRAV_SAMPLING", "%s",
           o->sampling == TRAV_SWEEP_SAMPLING_SNAP
               ? "snap: rotated grid, points moved to the nearest grid pose (<= 0.078 m)"
               : o->sampling == TRAV_SWEEP_SAMPLING_PATCH
                     ? "exact: per-patch sampling"
                     : "auto: rotated grid where exact, per-patch elsewhere");
    kv_add(prov, "TRAV_NODATA_MODE", "%s", o->nodata == RASTER_NODATA_MASK ? "mask" : "refuse");
    if (o->n_members) {
        size_t w = 0;
        for (int k = 0; k < o->n_members && w < sizeof list; k++) {
            const char *slash = strrchr(member_paths[k], '/');
            w += (size_t)snprintf(list + w, sizeof list - w, "%s%s", k ? "," : "",
                                  slash ? slash + 1 : member_paths[k]);
        }
        kv_add(prov, "TRAV_UNCERTAINTY", "the *_std bands: sample standard deviation of %d "
               "networks (deep ensemble) x %s", o->n_members,
               ensemble_calibrated ? "the calibration scale of the main weights (+-2 std "
                                     "covers 90 % of their validation records: python -m "
                                     "libtrav.ensemble)"
                                   : "1 (not calibrated: the raw spread)");
        kv_add(prov, "TRAV_ENSEMBLE", "%s", list);
        kv_add(prov, "TRAV_ENSEMBLE_STD_SCALE", "%.6g,%.6g,%.6g", o->std_scale[0],
               o->std_scale[1], o->std_scale[2]);
    }
    kv_add(prov, "TRAV_TERRAIN", "%s", o->terrain);
    kv_add(prov, "TRAV_TERRAIN_BAND", "%ld", o->band);
    if (tfp[0])
        kv_add(prov, "TRAV_TERRAIN_FINGERPRINT", "%s", tfp);
    else if (raster_dem_fingerprint(o->src, &tcrc, &err) == TRAV_OK)
        kv_add(prov, "TRAV_TERRAIN_FINGERPRINT", "%08x", tcrc);
    prov_weights(prov, o->wpath, wsha, o->cnn);
    if (prov->oom) {
        cli_error("out of memory");
        return CLI_FAIL;
    }
    return CLI_OK;
}
