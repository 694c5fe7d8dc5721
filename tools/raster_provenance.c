/* Output options and provenance (tools/raster.h): the check of --co creation
 * options, the command line, SHA-256 of a file, and what --info prints. */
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
        if (!raster_split_kv(co[k], key, sizeof key, &val))
            return trav_error_set(err, TRAV_E_INVALID,
                                  "--co '%s': give a creation option as NAME=VALUE (e.g. "
                                  "COMPRESS=ZSTD)", co[k]);
    }
    raster_gdal_begin();
    GDALDriverH drv = GDALGetDriverByName(dn);
    int st = TRAV_OK;
    if (!drv) {
        st = trav_error_set(err, TRAV_E_UNSUPPORTED, "GDAL %s has no %s driver%s",
                            GDALVersionInfo("RELEASE_NAME"), dn,
                            cog ? " (GDAL >= 3.1 writes Cloud-Optimized GeoTIFFs)" : "");
        raster_gdal_end();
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
    raster_gdal_end();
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
    raster_gdal_begin();
    GDALDatasetH ds;
    int st = raster_open_ds(path, &ds, err);
    if (st) {
        raster_gdal_end();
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
    raster_gdal_end();
    return TRAV_OK;
}
