/* Fuzz the TRVW weights loader (trav_cnn_load_memory, include/trav/cnn.h:
 * lib/cnn_weights.c, the container; lib/cnn_model.c, the architecture checks)
 * on the input, and on a copy whose CRCs the harness has repaired (every
 * tensor's, the payload's and the header's, found by walking the tables as
 * docs/weights.md lays them out), so mutations of sizes, shapes, names and
 * metadata get past the checksums into the checks behind them.  A network
 * that loads is queried (info, every metadata key) and run on one patch:
 * the shape checks must make the forward pass safe. */
#include "fuzz.h"

#include <trav/cnn.h>
#include <trav/patch.h>

#include <math.h>

static void use(const uint8_t *data, size_t size)
{
    trav_cnn *cnn = NULL;
    trav_error err;
    if (trav_cnn_load_memory(data, size, &cnn, &err) != TRAV_OK) return;
    trav_cnn_info info;
    trav_cnn_get_info(cnn, &info);
    size_t nk = trav_cnn_meta_count(cnn);
    for (size_t i = 0; i < nk; i++) {
        const char *k = trav_cnn_meta_key(cnn, i), *s;
        double v;
        FUZZ_CHECK(k != NULL, "key %zu of %zu", i, nk);
        /* (an array reads as neither) */
        if (trav_cnn_meta_str(cnn, k, &s) == TRAV_OK) (void)strlen(s);
        (void)trav_cnn_meta_f64(cnn, k, &v);
    }
    FUZZ_CHECK(trav_cnn_meta_key(cnn, nk) == NULL, "key past the end");
    (void)trav_cnn_speed_norm(cnn, 1.3);
    static float patch[TRAV_PATCH_SIZE];
    float speed = 1.3f, out[3];
    trav_cnn_ws *ws = NULL;
    if (trav_cnn_ws_create(cnn, &ws, &err) == TRAV_OK) {
        (void)trav_cnn_run(cnn, ws, patch, &speed, 1, out, NULL, &err);
        trav_cnn_ws_destroy(ws);
    }
    trav_cnn_destroy(cnn);
}

/* A bounded cursor for the repair walk. */
typedef struct {
    unsigned char *p;
    size_t left;
} walk;

static unsigned char *take(walk *w, size_t n)
{
    if (w->left < n) return NULL;
    unsigned char *p = w->p;
    w->p += n;
    w->left -= n;
    return p;
}

static int skip_name(walk *w)
{
    unsigned char *p = take(w, 4);
    return p && take(w, fuzz_get_u32(p)) != NULL;
}

/* Recompute the CRCs; 1 when something changed. */
static int repair(unsigned char *b, size_t size)
{
    if (size < 44 || memcmp(b, "TRVW", 4) != 0) return 0;
    uint32_t hb = fuzz_get_u32(b + 8), n_kv = fuzz_get_u32(b + 12), n_t = fuzz_get_u32(b + 16);
    uint64_t doff = fuzz_get_u64(b + 20), dbytes = fuzz_get_u64(b + 28);
    if (hb < 44 || hb > size || doff > size || dbytes > size - doff) return 0;
    unsigned char *data = b + doff;
    int changed = 0;
    walk w = {b + 40, hb - 44};
    int ok = 1;
    for (uint32_t i = 0; ok && i < n_kv && i < 4096; i++) {
        unsigned char *p;
        if (!skip_name(&w) || !(p = take(&w, 4))) { ok = 0; break; }
        uint32_t type = fuzz_get_u32(p);
        if (type == 1 || type == 2) {
            ok = take(&w, 8) != NULL;
        } else if (type == 3 || type == 4) {
            ok = (p = take(&w, 4)) && take(&w, (size_t)fuzz_get_u32(p) * (type == 4 ? 8 : 1));
        } else {
            ok = 0;
        }
    }
    for (uint32_t i = 0; ok && i < n_t && i < 4096; i++) {
        unsigned char *p;
        if (!skip_name(&w) || !(p = take(&w, 8))) break;
        uint32_t ndim = fuzz_get_u32(p + 4);
        if (ndim > 8 || !(p = take(&w, 8 * (size_t)ndim))) break;
        uint64_t count = 1;
        for (uint32_t d = 0; d < ndim; d++) {
            uint64_t dim = fuzz_get_u64(p + 8 * d);
            count = dim && count <= dbytes / dim ? count * dim : UINT64_MAX;
        }
        if (!(p = take(&w, 12))) break;
        uint64_t off = fuzz_get_u64(p);
        if (count > dbytes / 4 || off > dbytes || count * 4 > dbytes - off) continue;
        uint32_t c = trav_crc32(0, data + off, (size_t)count * 4);
        if (fuzz_get_u32(p + 8) != c) fuzz_put_u32(p + 8, c), changed = 1;
    }
    uint32_t c = trav_crc32(0, data, (size_t)dbytes);
    if (fuzz_get_u32(b + 36) != c) fuzz_put_u32(b + 36, c), changed = 1;
    c = trav_crc32(0, b, hb - 4);
    if (fuzz_get_u32(b + hb - 4) != c) fuzz_put_u32(b + hb - 4, c), changed = 1;
    return changed;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > (4u << 20)) return 0;
    use(data, size);
    unsigned char *copy = malloc(size ? size : 1);
    if (!copy) abort();
    if (size) memcpy(copy, data, size);
    if (repair(copy, size)) use(copy, size);
    free(copy);
    return 0;
}
