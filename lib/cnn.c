/* The network's public API: loading, workspaces, the batched forward pass
 * (kernels in lib/cnn_kernels.c; the model, its metadata and the kernel
 * choice in lib/cnn_model.c; the file format in lib/cnn_weights.c).  Calls go
 * one way, from here down to lib/cnn_model.c. */
#include "cnn_internal.h"
#include "internal.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

trav_status trav_cnn_load_memory(const void *buf, size_t len, trav_cnn **out, trav_error *err)
{
    return trav__cnn_parse(buf, len, "weights", out, err);
}

trav_status trav_cnn_load(const char *path, trav_cnn **out, trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "NULL output pointer");
    *out = NULL;
    if (!path)
        return trav_error_set(err, TRAV_E_INVALID, "NULL path");
    FILE *f = fopen(path, "rb");
    if (!f)
        return trav_error_set(err, TRAV_E_IO, "%s: cannot open: %s", path, strerror(errno));
    struct stat sb;
    long size = -1;
    if (fstat(fileno(f), &sb) == 0 && S_ISREG(sb.st_mode) && fseek(f, 0, SEEK_END) == 0)
        size = ftell(f);
    if (size < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        return trav_error_set(err, TRAV_E_IO, "%s: cannot read (not a regular file?)", path);
    }
    if ((unsigned long)size > TRAV_CNN_MAX_FILE_BYTES) {
        fclose(f);
        return trav_error_set(err, TRAV_E_FORMAT,
                              "%s: %ld bytes, larger than any weights file (%zu)", path, size,
                              TRAV_CNN_MAX_FILE_BYTES);
    }
    unsigned char *buf = trav__malloc(size > 0 ? (size_t)size : 1);
    if (!buf) {
        fclose(f);
        return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory", path);
    }
    size_t got = fread(buf, 1, (size_t)size, f);
    int rerr = ferror(f);
    fclose(f);
    if (rerr || got != (size_t)size) {
        free(buf);
        return trav_error_set(err, TRAV_E_IO, "%s: read error", path);
    }
    trav_status st = trav__cnn_parse(buf, (size_t)size, path, out, err);
    free(buf);
    return st;
}

void trav_cnn_destroy(trav_cnn *cnn) { trav__cnn_free(cnn); }

void trav_cnn_get_info(const trav_cnn *cnn, trav_cnn_info *out)
{
    if (cnn && out)
        *out = cnn->info;
}

double trav_cnn_speed_norm(const trav_cnn *cnn, double speed_mps)
{
    return (speed_mps - cnn->speed_mean) / cnn->speed_std;
}

/* ---- workspaces ---- */

#define WS_FLOATS                                                                     \
    (TRAV__IN0_SIZE + TRAV__A1_SIZE + TRAV__A2_SIZE +                                 \
     TRAV__GROUPS * TRAV__LANES * (TRAV_CNN_FEATURES + TRAV__HIN + 2 * TRAV_CNN_HEAD_FC + \
                                   TRAV__FC_R))

trav_status trav_cnn_ws_create(const trav_cnn *cnn, trav_cnn_ws **out, trav_error *err)
{
    if (!cnn || !out)
        return trav_error_set(err, TRAV_E_INVALID, "NULL model or output pointer");
    *out = NULL;
    trav_cnn_ws *ws = trav__calloc(1, sizeof *ws);
    size_t bytes = (size_t)WS_FLOATS * sizeof(float);
    bytes = (bytes + 63) / 64 * 64;
    float *mem = ws ? trav__aligned_alloc(64, bytes) : NULL;
    if (!mem) {
        free(ws);
        return trav_error_set(err, TRAV_E_NOMEM, "out of memory for the network workspace");
    }
    /* Zero once: the padded borders of the activations are never written. */
    memset(mem, 0, bytes);
    ws->cnn = cnn;
    ws->mem = mem;
    float *p = mem;
    ws->in0 = p, p += TRAV__IN0_SIZE;
    ws->a1 = p, p += TRAV__A1_SIZE;
    ws->a2 = p, p += TRAV__A2_SIZE;
    const size_t G = (size_t)TRAV__GROUPS * TRAV__LANES;
    ws->feat = p, p += G * TRAV_CNN_FEATURES;
    ws->h = p, p += G * TRAV__HIN;
    ws->t1 = p, p += G * TRAV_CNN_HEAD_FC;
    ws->t2 = p, p += G * TRAV_CNN_HEAD_FC;
    ws->o = p;
    *out = ws;
    return TRAV_OK;
}

void trav_cnn_ws_destroy(trav_cnn_ws *ws)
{
    if (!ws)
        return;
    free(ws->mem);
    free(ws);
}

/* ---- the forward pass ---- */

/* The patches of lane group g in the lane layout, by the kernel's lanes():
 * sample (r, c) of lane l at in0[((r + pad) * (W + 2 pad) + c + pad) * 16 + l]
 * (pad 1: trav-cnn-1's zero border, never written; pad 0: trav-cnn-2's valid
 * input).  Lanes past nb get zeros. */
static void to_lanes(const trav__cnn_kernels *k, const float *patches, int g, int nb, int pad,
                     float *in0)
{
    static const float zeros[TRAV_CNN_IN_ROWS * TRAV_CNN_IN_COLS];
    const float *src[TRAV__LANES];
    for (int l = 0; l < TRAV__LANES; l++) {
        const int i = g * TRAV__LANES + l;
        src[l] = i < nb ? patches + (size_t)i * TRAV_CNN_IN_ROWS * TRAV_CNN_IN_COLS : zeros;
    }
    k->lanes(src, pad, in0);
}

void trav__cnn_block_fc(const trav_cnn *cnn, trav_cnn_ws *ws, int nb)
{
    const int ng = (nb + TRAV__LANES - 1) / TRAV__LANES;
    cnn->kern->fc(ws->feat, ng, &cnn->fc, ws->h, cnn->fc_width + 1, 1);
}

void trav__cnn_block_trunk(const trav_cnn *cnn, trav_cnn_ws *ws, const float *patches, int nb)
{
    const trav__cnn_kernels *k = cnn->kern;
    const int ng = (nb + TRAV__LANES - 1) / TRAV__LANES;
    const int dense = cnn->arch == TRAV__ARCH_DENSE;
    for (int g = 0; g < ng; g++) {
        float *feat = ws->feat + (size_t)g * cnn->n_features * TRAV__LANES;
        to_lanes(k, patches, g, nb, dense ? 0 : 1, ws->in0);
        if (dense) {
            k->vconv1(ws->in0, cnn->conv_w[0], cnn->conv_b[0], ws->a1);
            k->vconv2(ws->a1, cnn->conv_w[1], cnn->conv_b[1], ws->a2);
            k->vconv3(ws->a2, cnn->conv_w[2], cnn->conv_b[2], feat);
        } else {
            k->conv1(ws->in0, cnn->conv_w[0], cnn->conv_b[0], ws->a1);
            k->conv2(ws->a1, cnn->conv_w[1], cnn->conv_b[1], ws->a2);
            k->conv3(ws->a2, cnn->conv_w[2], cnn->conv_b[2], feat);
        }
    }
    trav__cnn_block_fc(cnn, ws, nb);
}

void trav__cnn_block_heads(const trav_cnn *cnn, trav_cnn_ws *ws, const float *speed_n, int nb,
                           float *out, size_t out_stride)
{
    const trav__cnn_kernels *k = cnn->kern;
    const int ng = (nb + TRAV__LANES - 1) / TRAV__LANES;
    for (int g = 0; g < ng; g++) {
        float *row = ws->h + ((size_t)g * (cnn->fc_width + 1) + cnn->fc_width) * TRAV__LANES;
        for (int l = 0; l < TRAV__LANES; l++) {
            int i = g * TRAV__LANES + l;
            row[l] = i < nb ? speed_n[i] : 0.0f;
        }
    }
    for (int h = 0; h < 3; h++) {
        k->fc(ws->h, ng, &cnn->head[h][0], ws->t1, cnn->head_width, 1);
        k->fc(ws->t1, ng, &cnn->head[h][1], ws->t2, cnn->head_width, 1);
        k->fc(ws->t2, ng, &cnn->head[h][2], ws->o, TRAV__FC_R, 0);
        for (int i = 0; i < nb; i++) {
            int g = i / TRAV__LANES, l = i % TRAV__LANES;
            out[(size_t)i * out_stride + h] = ws->o[(size_t)g * TRAV__FC_R * TRAV__LANES + l];
        }
    }
}

static int patch_finite(const float *p)
{
    /* Branch-free over the patch: an exponent of all ones (inf, NaN) plus
     * one exponent step carries into the sign bit. */
    uint32_t m = 0;
    for (int k = 0; k < TRAV_CNN_IN_ROWS * TRAV_CNN_IN_COLS; k++) {
        uint32_t u;
        memcpy(&u, p + k, sizeof u);
        m |= (u & 0x7f800000u) + 0x00800000u;
    }
    return !(m & 0x80000000u);
}

/* Evaluate items [i0, i1) with one workspace; counts into *st; returns the
 * index of the first non-finite item or (size_t)-1. */
static size_t run_range(const trav_cnn *cnn, trav_cnn_ws *ws, const float *patches,
                        const float *speeds, size_t i0, size_t i1, float *out,
                        trav_cnn_stats *st)
{
    const size_t P = (size_t)TRAV_CNN_IN_ROWS * TRAV_CNN_IN_COLS;
    size_t first_bad = (size_t)-1;
    float sn[TRAV_CNN_BLOCK];
    unsigned char bad[TRAV_CNN_BLOCK];
    for (size_t b0 = i0; b0 < i1; b0 += TRAV_CNN_BLOCK) {
        int nb = (int)(i1 - b0 < TRAV_CNN_BLOCK ? i1 - b0 : TRAV_CNN_BLOCK);
        for (int i = 0; i < nb; i++) {
            double v = speeds[b0 + i];
            bad[i] = !isfinite(v) || !patch_finite(patches + (b0 + i) * P);
            if (bad[i]) {
                st->n_nonfinite++;
                if (first_bad == (size_t)-1)
                    first_bad = b0 + i;
                v = cnn->speed_mean;
            } else if (v < cnn->speed_min || v > cnn->speed_max) {
                st->n_speed_outside++;
            }
            sn[i] = (float)trav_cnn_speed_norm(cnn, v);
        }
        /* A non-finite patch only poisons its own lane: lanes never mix. */
        trav__cnn_block_trunk(cnn, ws, patches + b0 * P, nb);
        trav__cnn_block_heads(cnn, ws, sn, nb, out + b0 * 3, 3);
        for (int i = 0; i < nb; i++)
            if (bad[i])
                out[(b0 + i) * 3] = out[(b0 + i) * 3 + 1] = out[(b0 + i) * 3 + 2] = NAN;
        st->n_items += (size_t)nb;
    }
    return first_bad;
}

static trav_status bad_item(const float *patches, const float *speeds, size_t i,
                            trav_error *err)
{
    if (!isfinite(speeds[i]))
        return trav_error_set(err, TRAV_E_NONFINITE, "speed of item %zu is not finite", i);
    const float *p = patches + i * (size_t)TRAV_CNN_IN_ROWS * TRAV_CNN_IN_COLS;
    for (int k = 0; k < TRAV_CNN_IN_ROWS * TRAV_CNN_IN_COLS; k++)
        if (!isfinite(p[k]))
            return trav_error_set(err, TRAV_E_NONFINITE,
                                  "patch %zu: height at row %d, col %d is not finite", i,
                                  k / TRAV_CNN_IN_COLS, k % TRAV_CNN_IN_COLS);
    return trav_error_set(err, TRAV_E_NONFINITE, "item %zu is not finite", i);
}

trav_status trav_cnn_run(const trav_cnn *cnn, trav_cnn_ws *ws, const float *patches,
                         const float *speeds_mps, size_t n, float *out, trav_cnn_stats *stats,
                         trav_error *err)
{
    if (!cnn || !ws)
        return trav_error_set(err, TRAV_E_INVALID, "NULL model or workspace");
    if (ws->cnn != cnn)
        return trav_error_set(err, TRAV_E_INVALID, "workspace was created for another model");
    if (n > 0 && (!patches || !speeds_mps || !out))
        return trav_error_set(err, TRAV_E_INVALID, "NULL patches, speeds or output");
    trav_cnn_stats st = {0, 0, 0};
    size_t first_bad = run_range(cnn, ws, patches, speeds_mps, 0, n, out, &st);
    if (stats)
        *stats = st;
    if (first_bad != (size_t)-1)
        return bad_item(patches, speeds_mps, first_bad, err);
    return TRAV_OK;
}

trav_status trav_cnn_predict(const trav_cnn *cnn, const float *patches, const float *speeds_mps,
                             size_t n, float *out, int n_threads, trav_cnn_stats *stats,
                             trav_error *err)
{
    if (!cnn)
        return trav_error_set(err, TRAV_E_INVALID, "NULL model");
    if (n > 0 && (!patches || !speeds_mps || !out))
        return trav_error_set(err, TRAV_E_INVALID, "NULL patches, speeds or output");
    const size_t nblocks = (n + TRAV_CNN_BLOCK - 1) / TRAV_CNN_BLOCK;
    int nt = trav__threads(n_threads);
    if ((size_t)nt > nblocks)
        nt = nblocks > 0 ? (int)nblocks : 1;
    trav_cnn_ws **ws = trav__calloc((size_t)nt, sizeof *ws);
    trav_cnn_stats *st = trav__calloc((size_t)nt, sizeof *st);
    size_t *bad = trav__malloc((size_t)nt * sizeof *bad);
    trav_status rc = TRAV_OK;
    if (!ws || !st || !bad)
        rc = trav_error_set(err, TRAV_E_NOMEM, "out of memory");
    for (int t = 0; rc == TRAV_OK && t < nt; t++) {
        rc = trav_cnn_ws_create(cnn, &ws[t], err);
        bad[t] = (size_t)-1;
    }
    if (rc == TRAV_OK) {
        /* Static contiguous partition of whole blocks: deterministic, and
         * each item's result does not depend on it anyway. */
        const long long nbl = (long long)nblocks;
        (void)nbl;
#ifdef _OPENMP
#pragma omp parallel num_threads(nt)
#endif
        {
            int t = 0, T = 1;
#ifdef _OPENMP
            t = omp_get_thread_num();
            T = omp_get_num_threads();
#endif
            size_t b0 = nblocks * (size_t)t / (size_t)T, b1 = nblocks * (size_t)(t + 1) / (size_t)T;
            size_t i0 = b0 * TRAV_CNN_BLOCK, i1 = b1 * TRAV_CNN_BLOCK;
            if (i1 > n)
                i1 = n;
            if (i0 < i1)
                bad[t] = run_range(cnn, ws[t], patches, speeds_mps, i0, i1, out, &st[t]);
        }
        trav_cnn_stats tot = {0, 0, 0};
        size_t first_bad = (size_t)-1;
        for (int t = 0; t < nt; t++) {
            tot.n_items += st[t].n_items;
            tot.n_speed_outside += st[t].n_speed_outside;
            tot.n_nonfinite += st[t].n_nonfinite;
            if (bad[t] < first_bad)
                first_bad = bad[t];
        }
        if (stats)
            *stats = tot;
        if (first_bad != (size_t)-1)
            rc = bad_item(patches, speeds_mps, first_bad, err);
    }
    for (int t = 0; ws && t < nt; t++)
        trav_cnn_ws_destroy(ws[t]);
    free(ws);
    free(st);
    free(bad);
    return rc;
}
