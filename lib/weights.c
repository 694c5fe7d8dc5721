/* TRVW weights files: parse, verify, build a trav_cnn (format: docs/weights.md).
 *
 * The image is verified completely -- sizes, table bounds, CRCs, keys,
 * architecture, shapes, finite values -- in a first pass that allocates
 * nothing; only then is the model allocated and filled.  All reads are
 * bounds-checked against the image, with sizes compared by subtraction so
 * that no sum can overflow. */
#include "cnn_internal.h"
#include "internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FIXED_HEADER 40
#define MAX_KV 1024
#define MAX_TENSORS 256
#define MAX_NAME 256
#define MAX_STR (1u << 20)
#define MAX_ARRAY (1u << 16)
#define MAX_NDIM 4
#define ALIGN 32

static uint32_t rd_u32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static uint64_t rd_u64(const unsigned char *p)
{
    return (uint64_t)rd_u32(p) | (uint64_t)rd_u32(p + 4) << 32;
}
static double rd_f64(const unsigned char *p)
{
    uint64_t u = rd_u64(p);
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}

static uint32_t crc(const unsigned char *p, size_t n) { return trav__crc32(0, p, n); }

/* A bounded cursor over the header region. */
typedef struct {
    const unsigned char *p;
    size_t left;
} cur;

static int take(cur *c, size_t n, const unsigned char **out)
{
    if (c->left < n)
        return 0;
    *out = c->p;
    c->p += n;
    c->left -= n;
    return 1;
}

/* One parsed key/value entry (pointing into the image). */
typedef struct {
    const char *key;
    size_t key_len;
    uint32_t type;
    const unsigned char *val; /* i64/f64: 8 bytes; str: bytes; f64a: n*8 bytes */
    size_t n;                 /* string length or array count */
} kv_view;

typedef struct {
    const char *name;
    size_t name_len;
    uint32_t dtype, ndim;
    uint64_t dims[MAX_NDIM];
    uint64_t offset;  /* from data_offset */
    uint64_t count;   /* elements */
    uint32_t crc;
} tensor_view;

typedef struct {
    const unsigned char *buf;
    size_t len;
    const char *name;
    uint32_t header_bytes, n_kv, n_tensors;
    uint64_t data_offset, data_bytes;
    size_t kv_start, tensor_start; /* byte offsets of the two tables */
} image;

static int read_name(cur *c, const char **s, size_t *n)
{
    const unsigned char *p;
    if (!take(c, 4, &p))
        return 0;
    uint32_t len = rd_u32(p);
    if (len == 0 || len > MAX_NAME || !take(c, len, &p))
        return 0;
    for (uint32_t i = 0; i < len; i++)
        if (p[i] < 0x20 || p[i] == 0x7f)
            return 0; /* names are printable (UTF-8 allowed) */
    *s = (const char *)p;
    *n = len;
    return 1;
}

/* Parse the next key/value entry; 0 on malformed input (msg says why). */
static int next_kv(cur *c, kv_view *kv, const char **why)
{
    const unsigned char *p;
    if (!read_name(c, &kv->key, &kv->key_len)) {
        *why = "bad or truncated key";
        return 0;
    }
    if (!take(c, 4, &p)) {
        *why = "truncated entry";
        return 0;
    }
    kv->type = rd_u32(p);
    switch (kv->type) {
    case TRAV__KV_I64:
    case TRAV__KV_F64:
        kv->n = 1;
        if (!take(c, 8, &kv->val)) {
            *why = "truncated value";
            return 0;
        }
        return 1;
    case TRAV__KV_STR:
    case TRAV__KV_F64A: {
        if (!take(c, 4, &p)) {
            *why = "truncated length";
            return 0;
        }
        uint32_t n = rd_u32(p);
        size_t bytes;
        if (kv->type == TRAV__KV_STR) {
            if (n > MAX_STR) {
                *why = "string too long";
                return 0;
            }
            bytes = n;
        } else {
            if (n > MAX_ARRAY) {
                *why = "array too long";
                return 0;
            }
            bytes = (size_t)n * 8;
        }
        kv->n = n;
        if (!take(c, bytes, &kv->val)) {
            *why = "truncated value";
            return 0;
        }
        if (kv->type == TRAV__KV_STR && memchr(kv->val, 0, n)) {
            *why = "string contains a NUL byte";
            return 0;
        }
        return 1;
    }
    default:
        *why = "unknown value type";
        return 0;
    }
}

static int next_tensor(cur *c, const image *im, tensor_view *t, const char **why)
{
    const unsigned char *p;
    if (!read_name(c, &t->name, &t->name_len)) {
        *why = "bad or truncated tensor name";
        return 0;
    }
    if (!take(c, 8, &p)) {
        *why = "truncated tensor entry";
        return 0;
    }
    t->dtype = rd_u32(p);
    t->ndim = rd_u32(p + 4);
    if (t->dtype != 0) {
        *why = "unsupported dtype (only 0 = float32 is defined)";
        return 0;
    }
    if (t->ndim < 1 || t->ndim > MAX_NDIM) {
        *why = "ndim outside 1..4";
        return 0;
    }
    uint64_t count = 1;
    const uint64_t max_count = im->data_bytes / 4;
    for (uint32_t d = 0; d < t->ndim; d++) {
        if (!take(c, 8, &p)) {
            *why = "truncated dims";
            return 0;
        }
        t->dims[d] = rd_u64(p);
        if (t->dims[d] == 0 || t->dims[d] > max_count || count > max_count / t->dims[d]) {
            *why = "dimension zero or larger than the payload";
            return 0;
        }
        count *= t->dims[d];
    }
    if (!take(c, 12, &p)) {
        *why = "truncated tensor entry";
        return 0;
    }
    t->offset = rd_u64(p);
    t->crc = rd_u32(p + 8);
    t->count = count;
    if (t->offset % ALIGN != 0) {
        *why = "data offset not aligned to 32 bytes";
        return 0;
    }
    if (t->offset > im->data_bytes || count * 4 > im->data_bytes - t->offset) {
        *why = "data extends past the payload";
        return 0;
    }
    return 1;
}

static int name_eq(const char *s, size_t n, const char *z)
{
    return strlen(z) == n && memcmp(s, z, n) == 0;
}

/* Find a key (the table was validated by verify()). */
static int find_kv(const image *im, const char *key, kv_view *out)
{
    cur c = {im->buf + im->kv_start, im->tensor_start - im->kv_start};
    const char *why;
    for (uint32_t i = 0; i < im->n_kv; i++) {
        kv_view kv;
        if (!next_kv(&c, &kv, &why))
            return 0;
        if (name_eq(kv.key, kv.key_len, key)) {
            *out = kv;
            return 1;
        }
    }
    return 0;
}

static int find_tensor(const image *im, const char *name, tensor_view *out)
{
    cur c = {im->buf + im->tensor_start, im->header_bytes - 4 - im->tensor_start};
    const char *why;
    for (uint32_t i = 0; i < im->n_tensors; i++) {
        tensor_view t;
        if (!next_tensor(&c, im, &t, &why))
            return 0;
        if (name_eq(t.name, t.name_len, name)) {
            *out = t;
            return 1;
        }
    }
    return 0;
}

/* The tensors of the compiled architecture, in a fixed order. */
#define N_TENSORS 26
typedef struct {
    char name[32];
    uint32_t ndim;
    uint64_t dims[4];
} tensor_spec;

static void arch_tensors(tensor_spec spec[N_TENSORS])
{
    int k = 0;
    for (int l = 0; l < 3; l++) {
        tensor_spec w = {"", 4, {TRAV__NF, l == 0 ? 1 : TRAV__NF, 3, 3}};
        snprintf(w.name, sizeof w.name, "conv%d.weight", l + 1);
        spec[k++] = w;
        tensor_spec b = {"", 1, {TRAV__NF, 0, 0, 0}};
        snprintf(b.name, sizeof b.name, "conv%d.bias", l + 1);
        spec[k++] = b;
    }
    spec[k++] = (tensor_spec){"fc.weight", 2, {TRAV_CNN_FC, TRAV_CNN_FEATURES, 0, 0}};
    spec[k++] = (tensor_spec){"fc.bias", 1, {TRAV_CNN_FC, 0, 0, 0}};
    static const char heads[3] = {'L', 'E', 'A'};
    for (int h = 0; h < 3; h++) {
        const uint64_t in[3] = {TRAV__HIN, TRAV_CNN_HEAD_FC, TRAV_CNN_HEAD_FC};
        const uint64_t outn[3] = {TRAV_CNN_HEAD_FC, TRAV_CNN_HEAD_FC, 1};
        static const char *const layer[3] = {"fc1", "fc2", "out"};
        for (int l = 0; l < 3; l++) {
            tensor_spec w = {"", 2, {outn[l], in[l], 0, 0}};
            snprintf(w.name, sizeof w.name, "%c.%s.weight", heads[h], layer[l]);
            spec[k++] = w;
            tensor_spec b = {"", 1, {outn[l], 0, 0, 0}};
            snprintf(b.name, sizeof b.name, "%c.%s.bias", heads[h], layer[l]);
            spec[k++] = b;
        }
    }
}

static const struct {
    const char *key;
    int64_t value;
} arch_ints[] = {
    {"arch.input_rows", TRAV_CNN_IN_ROWS},   {"arch.input_cols", TRAV_CNN_IN_COLS},
    {"arch.conv_layers", TRAV_CNN_CONV_LAYERS}, {"arch.conv_filters", TRAV_CNN_CONV_FILTERS},
    {"arch.conv_kernel", TRAV_CNN_CONV_KERNEL}, {"arch.conv_padding", 1},
    {"arch.pool", 2},                          {"arch.fc", TRAV_CNN_FC},
    {"arch.head_fc", TRAV_CNN_HEAD_FC},        {"arch.head_layers", TRAV_CNN_HEAD_LAYERS},
};

static const char *const speed_keys[4] = {"speed.mean_mps", "speed.std_mps", "speed.min_mps",
                                          "speed.max_mps"};

static int kv_number(const kv_view *kv, double *out)
{
    if (kv->type == TRAV__KV_F64) {
        *out = rd_f64(kv->val);
        return 1;
    }
    if (kv->type == TRAV__KV_I64) {
        *out = (double)(int64_t)rd_u64(kv->val);
        return 1;
    }
    return 0;
}

/* Pass 1: verify everything, allocate nothing. */
static trav_status verify(image *im, trav_error *err)
{
    const unsigned char *b = im->buf;
    const char *nm = im->name;
    if (im->len < 4 || memcmp(b, "TRVW", 4) != 0)
        return trav_error_set(err, TRAV_E_FORMAT, "%s: not a TRVW weights file (bad magic)", nm);
    if (im->len < FIXED_HEADER + 4)
        return trav_error_set(err, TRAV_E_FORMAT, "%s: truncated header (%zu bytes)", nm,
                              im->len);
    uint32_t version = rd_u32(b + 4);
    if (version != TRAV_CNN_FORMAT_VERSION)
        return trav_error_set(err, TRAV_E_VERSION,
                              "%s: TRVW format version %u, this library reads version %d", nm,
                              version, TRAV_CNN_FORMAT_VERSION);
    im->header_bytes = rd_u32(b + 8);
    im->n_kv = rd_u32(b + 12);
    im->n_tensors = rd_u32(b + 16);
    im->data_offset = rd_u64(b + 20);
    im->data_bytes = rd_u64(b + 28);
    uint32_t data_crc = rd_u32(b + 36);
    if (im->header_bytes < FIXED_HEADER + 4)
        return trav_error_set(err, TRAV_E_FORMAT, "%s: header size %u too small", nm,
                              im->header_bytes);
    if (im->header_bytes > im->len)
        return trav_error_set(err, TRAV_E_FORMAT,
                              "%s: truncated: %zu bytes, the header alone needs %u", nm,
                              im->len, im->header_bytes);
    if (im->data_offset % ALIGN != 0 || im->data_offset < im->header_bytes)
        return trav_error_set(err, TRAV_E_FORMAT, "%s: bad data offset %llu", nm,
                              (unsigned long long)im->data_offset);
    if (im->data_offset > im->len || im->data_bytes > im->len - im->data_offset)
        return trav_error_set(err, TRAV_E_FORMAT,
                              "%s: truncated: %zu bytes, the header says %llu", nm, im->len,
                              (unsigned long long)(im->data_offset + im->data_bytes));
    if (im->data_bytes != im->len - im->data_offset)
        return trav_error_set(err, TRAV_E_FORMAT,
                              "%s: %llu trailing bytes after the payload", nm,
                              (unsigned long long)(im->len - im->data_offset - im->data_bytes));
    for (uint64_t i = im->header_bytes; i < im->data_offset; i++)
        if (b[i] != 0)
            return trav_error_set(err, TRAV_E_FORMAT,
                                  "%s: non-zero padding before the payload (byte %llu)", nm,
                                  (unsigned long long)i);
    uint32_t hcrc = rd_u32(b + im->header_bytes - 4);
    if (crc(b, im->header_bytes - 4) != hcrc)
        return trav_error_set(err, TRAV_E_CHECKSUM,
                              "%s: CRC mismatch in the header and tensor table", nm);
    if (im->n_kv > MAX_KV || im->n_tensors > MAX_TENSORS)
        return trav_error_set(err, TRAV_E_FORMAT, "%s: %u keys / %u tensors: too many", nm,
                              im->n_kv, im->n_tensors);

    /* Key/value table. */
    cur c = {b + FIXED_HEADER, im->header_bytes - 4 - FIXED_HEADER};
    im->kv_start = FIXED_HEADER;
    const char *why = "";
    for (uint32_t i = 0; i < im->n_kv; i++) {
        kv_view kv;
        size_t at = (size_t)(c.p - b);
        if (!next_kv(&c, &kv, &why))
            return trav_error_set(err, TRAV_E_FORMAT, "%s: metadata entry %u (byte %zu): %s",
                                  nm, i, at, why);
        /* Duplicate keys make lookups ambiguous. */
        cur c2 = {b + FIXED_HEADER, at - FIXED_HEADER};
        for (uint32_t k = 0; k < i; k++) {
            kv_view o;
            next_kv(&c2, &o, &why);
            if (o.key_len == kv.key_len && !memcmp(o.key, kv.key, kv.key_len))
                return trav_error_set(err, TRAV_E_FORMAT, "%s: duplicate metadata key '%.*s'",
                                      nm, (int)kv.key_len, kv.key);
        }
    }
    im->tensor_start = (size_t)(c.p - b);
    for (uint32_t i = 0; i < im->n_tensors; i++) {
        tensor_view t;
        size_t at = (size_t)(c.p - b);
        if (!next_tensor(&c, im, &t, &why))
            return trav_error_set(err, TRAV_E_FORMAT, "%s: tensor entry %u (byte %zu): %s", nm,
                                  i, at, why);
        cur c2 = {b + im->tensor_start, at - im->tensor_start};
        for (uint32_t k = 0; k < i; k++) {
            tensor_view o;
            next_tensor(&c2, im, &o, &why);
            if (o.name_len == t.name_len && !memcmp(o.name, t.name, t.name_len))
                return trav_error_set(err, TRAV_E_FORMAT, "%s: duplicate tensor '%.*s'", nm,
                                      (int)t.name_len, t.name);
        }
    }
    if (c.left != 0)
        return trav_error_set(err, TRAV_E_FORMAT,
                              "%s: %zu unexplained bytes after the tensor table", nm, c.left);

    /* Checksums of the payload: each tensor, then the whole (padding included). */
    const unsigned char *data = b + im->data_offset;
    c = (cur){b + im->tensor_start, im->header_bytes - 4 - im->tensor_start};
    for (uint32_t i = 0; i < im->n_tensors; i++) {
        tensor_view t;
        next_tensor(&c, im, &t, &why);
        if (crc(data + t.offset, t.count * 4) != t.crc)
            return trav_error_set(err, TRAV_E_CHECKSUM, "%s: CRC mismatch in tensor %.*s", nm,
                                  (int)t.name_len, t.name);
    }
    if (crc(data, im->data_bytes) != data_crc)
        return trav_error_set(err, TRAV_E_CHECKSUM,
                              "%s: CRC mismatch in the payload (between tensors)", nm);

    /* Architecture. */
    kv_view kv;
    if (!find_kv(im, "arch", &kv) || kv.type != TRAV__KV_STR)
        return trav_error_set(err, TRAV_E_FORMAT, "%s: no 'arch' string key", nm);
    if (!name_eq((const char *)kv.val, kv.n, TRAV_CNN_ARCH))
        return trav_error_set(err, TRAV_E_SHAPE,
                              "%s: architecture '%.*s', this library runs '%s'", nm,
                              (int)(kv.n > 64 ? 64 : kv.n), (const char *)kv.val, TRAV_CNN_ARCH);
    for (size_t i = 0; i < sizeof arch_ints / sizeof arch_ints[0]; i++) {
        if (!find_kv(im, arch_ints[i].key, &kv) || kv.type != TRAV__KV_I64)
            return trav_error_set(err, TRAV_E_FORMAT, "%s: no integer key '%s'", nm,
                                  arch_ints[i].key);
        int64_t v = (int64_t)rd_u64(kv.val);
        if (v != arch_ints[i].value)
            return trav_error_set(err, TRAV_E_SHAPE,
                                  "%s: %s = %lld, this library's network has %lld", nm,
                                  arch_ints[i].key, (long long)v, (long long)arch_ints[i].value);
    }
    if (!find_kv(im, "arch.heads", &kv) || kv.type != TRAV__KV_STR)
        return trav_error_set(err, TRAV_E_FORMAT, "%s: no string key 'arch.heads'", nm);
    if (!name_eq((const char *)kv.val, kv.n, "L,E,A"))
        return trav_error_set(err, TRAV_E_SHAPE, "%s: heads '%.*s', expected 'L,E,A'", nm,
                              (int)(kv.n > 64 ? 64 : kv.n), (const char *)kv.val);

    /* Speed normalisation. */
    double sp[4];
    for (int i = 0; i < 4; i++) {
        if (!find_kv(im, speed_keys[i], &kv) || !kv_number(&kv, &sp[i]))
            return trav_error_set(err, TRAV_E_FORMAT, "%s: no numeric key '%s'", nm,
                                  speed_keys[i]);
        if (!isfinite(sp[i]))
            return trav_error_set(err, TRAV_E_INVALID, "%s: %s is not finite", nm,
                                  speed_keys[i]);
    }
    if (!(sp[1] > 0))
        return trav_error_set(err, TRAV_E_INVALID, "%s: speed.std_mps = %g must be > 0", nm,
                              sp[1]);
    if (!(sp[2] <= sp[3]))
        return trav_error_set(err, TRAV_E_INVALID,
                              "%s: trained speed range [%g, %g] is empty", nm, sp[2], sp[3]);

    /* Tensors: exactly the architecture's, with its shapes, finite. */
    tensor_spec spec[N_TENSORS];
    arch_tensors(spec);
    for (int i = 0; i < N_TENSORS; i++) {
        tensor_view t;
        if (!find_tensor(im, spec[i].name, &t))
            return trav_error_set(err, TRAV_E_FORMAT, "%s: missing tensor %s", nm,
                                  spec[i].name);
        int same = t.ndim == spec[i].ndim;
        for (uint32_t d = 0; same && d < t.ndim; d++)
            same = t.dims[d] == spec[i].dims[d];
        if (!same) {
            char got[96] = "", want[96] = "";
            for (uint32_t d = 0; d < t.ndim; d++)
                snprintf(got + strlen(got), sizeof got - strlen(got), "%s%llu", d ? "x" : "",
                         (unsigned long long)t.dims[d]);
            for (uint32_t d = 0; d < spec[i].ndim; d++)
                snprintf(want + strlen(want), sizeof want - strlen(want), "%s%llu",
                         d ? "x" : "", (unsigned long long)spec[i].dims[d]);
            return trav_error_set(err, TRAV_E_SHAPE,
                                  "%s: tensor %s has shape %s, this network needs %s", nm,
                                  spec[i].name, got, want);
        }
        const unsigned char *p = data + t.offset;
        for (uint64_t e = 0; e < t.count; e++) {
            uint32_t u = rd_u32(p + 4 * e);
            if ((u & 0x7f800000u) == 0x7f800000u)
                return trav_error_set(err, TRAV_E_FORMAT,
                                      "%s: tensor %s element %llu is not finite", nm,
                                      spec[i].name, (unsigned long long)e);
        }
    }
    if (im->n_tensors != N_TENSORS) {
        /* Find the first tensor that is not part of the architecture. */
        c = (cur){b + im->tensor_start, im->header_bytes - 4 - im->tensor_start};
        for (uint32_t i = 0; i < im->n_tensors; i++) {
            tensor_view t;
            next_tensor(&c, im, &t, &why);
            int known = 0;
            for (int k = 0; k < N_TENSORS && !known; k++)
                known = name_eq(t.name, t.name_len, spec[k].name);
            if (!known)
                return trav_error_set(err, TRAV_E_SHAPE,
                                      "%s: unexpected tensor %.*s (another architecture?)", nm,
                                      (int)t.name_len, t.name);
        }
    }
    return TRAV_OK;
}

static void copy_f32(float *dst, const unsigned char *src, uint64_t n)
{
    memcpy(dst, src, (size_t)n * 4); /* little-endian host (cnn_internal.h) */
}

static size_t fc_floats(int K, int J)
{
    size_t Jp = (size_t)((J + TRAV__FC_R - 1) / TRAV__FC_R) * TRAV__FC_R;
    return Jp * (size_t)K + Jp;
}

/* Pack W[J][K] (row-major, as PyTorch stores nn.Linear.weight) for the kernel. */
static float *fc_pack(trav__fc *fc, float *mem, const unsigned char *w, const unsigned char *b,
                      int K, int J)
{
    fc->K = K;
    fc->J = J;
    fc->Jp = (J + TRAV__FC_R - 1) / TRAV__FC_R * TRAV__FC_R;
    fc->wp = mem;
    mem += (size_t)fc->Jp * K;
    fc->b = mem;
    mem += fc->Jp;
    for (int jb = 0; jb < fc->Jp / TRAV__FC_R; jb++)
        for (int k = 0; k < K; k++)
            for (int r = 0; r < TRAV__FC_R; r++) {
                int j = jb * TRAV__FC_R + r;
                float v = 0.0f;
                if (j < J)
                    memcpy(&v, w + ((size_t)j * K + k) * 4, 4);
                fc->wp[((size_t)jb * K + k) * TRAV__FC_R + r] = v;
            }
    for (int j = 0; j < fc->Jp; j++) {
        float v = 0.0f;
        if (j < J)
            memcpy(&v, b + (size_t)j * 4, 4);
        fc->b[j] = v;
    }
    return mem;
}

static char *dup_n(const void *s, size_t n)
{
    char *d = malloc(n + 1);
    if (d) {
        memcpy(d, s, n);
        d[n] = '\0';
    }
    return d;
}

void trav__cnn_free(trav_cnn *cnn);
void trav__cnn_free(trav_cnn *cnn)
{
    if (!cnn)
        return;
    for (size_t i = 0; i < cnn->n_kv; i++) {
        free(cnn->kv[i].key);
        free(cnn->kv[i].s);
        free(cnn->kv[i].fa);
    }
    free(cnn->kv);
    free(cnn->mem);
    free(cnn);
}

const trav__cnn_kernels *trav__cnn_best_kernels(void);

static const char *kv_str(const trav_cnn *cnn, const char *key)
{
    const char *s = "";
    trav_cnn_meta_str(cnn, key, &s);
    return s;
}

trav_status trav__cnn_parse(const unsigned char *buf, size_t len, const char *name,
                            trav_cnn **out, trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "NULL output pointer");
    *out = NULL;
    if (!buf && len)
        return trav_error_set(err, TRAV_E_INVALID, "NULL buffer");
    image im = {buf, len, name, 0, 0, 0, 0, 0, 0, 0};
    trav_status st = verify(&im, err);
    if (st != TRAV_OK)
        return st;

    /* Pass 2: allocate and fill. */
    trav_cnn *cnn = calloc(1, sizeof *cnn);
    if (!cnn)
        return trav_error_set(err, TRAV_E_NOMEM, "out of memory loading %s", name);
    size_t nfl = fc_floats(TRAV_CNN_FEATURES, TRAV_CNN_FC) +
                 3 * (fc_floats(TRAV__HIN, TRAV_CNN_HEAD_FC) +
                      fc_floats(TRAV_CNN_HEAD_FC, TRAV_CNN_HEAD_FC) +
                      fc_floats(TRAV_CNN_HEAD_FC, 1));
    cnn->mem = malloc(nfl * sizeof(float));
    cnn->kv = calloc(im.n_kv ? im.n_kv : 1, sizeof *cnn->kv);
    if (!cnn->mem || !cnn->kv) {
        trav__cnn_free(cnn);
        return trav_error_set(err, TRAV_E_NOMEM, "out of memory loading %s", name);
    }
    cur c = {buf + im.kv_start, im.tensor_start - im.kv_start};
    const char *why;
    for (uint32_t i = 0; i < im.n_kv; i++) {
        kv_view v;
        next_kv(&c, &v, &why);
        trav__kv *k = &cnn->kv[i];
        cnn->n_kv = i + 1;
        k->type = (int)v.type;
        k->key = dup_n(v.key, v.key_len);
        int ok = k->key != NULL;
        if (v.type == TRAV__KV_I64) {
            k->i = (int64_t)rd_u64(v.val);
            k->f = (double)k->i;
        } else if (v.type == TRAV__KV_F64) {
            k->f = rd_f64(v.val);
        } else if (v.type == TRAV__KV_STR) {
            k->s = dup_n(v.val, v.n);
            ok = ok && k->s;
        } else {
            k->n = v.n;
            k->fa = malloc((v.n ? v.n : 1) * sizeof(double));
            ok = ok && k->fa;
            for (size_t e = 0; ok && e < v.n; e++)
                k->fa[e] = rd_f64(v.val + 8 * e);
        }
        if (!ok) {
            trav__cnn_free(cnn);
            return trav_error_set(err, TRAV_E_NOMEM, "out of memory loading %s", name);
        }
    }

    const unsigned char *data = buf + im.data_offset;
    tensor_view t, tb;
    for (int l = 0; l < 3; l++) {
        char wn[32], bn[32];
        snprintf(wn, sizeof wn, "conv%d.weight", l + 1);
        snprintf(bn, sizeof bn, "conv%d.bias", l + 1);
        find_tensor(&im, wn, &t);
        find_tensor(&im, bn, &tb);
        copy_f32(cnn->conv_w[l], data + t.offset, t.count);
        copy_f32(cnn->conv_b[l], data + tb.offset, tb.count);
    }
    float *m = cnn->mem;
    find_tensor(&im, "fc.weight", &t);
    find_tensor(&im, "fc.bias", &tb);
    m = fc_pack(&cnn->fc, m, data + t.offset, data + tb.offset, TRAV_CNN_FEATURES, TRAV_CNN_FC);
    static const char heads[3] = {'L', 'E', 'A'};
    static const char *const layer[3] = {"fc1", "fc2", "out"};
    const int K[3] = {TRAV__HIN, TRAV_CNN_HEAD_FC, TRAV_CNN_HEAD_FC};
    const int J[3] = {TRAV_CNN_HEAD_FC, TRAV_CNN_HEAD_FC, 1};
    for (int h = 0; h < 3; h++)
        for (int l = 0; l < 3; l++) {
            char wn[32], bn[32];
            snprintf(wn, sizeof wn, "%c.%s.weight", heads[h], layer[l]);
            snprintf(bn, sizeof bn, "%c.%s.bias", heads[h], layer[l]);
            find_tensor(&im, wn, &t);
            find_tensor(&im, bn, &tb);
            m = fc_pack(&cnn->head[h][l], m, data + t.offset, data + tb.offset, K[l], J[l]);
        }
    cnn->n_params = 0;
    {
        tensor_spec spec[N_TENSORS];
        arch_tensors(spec);
        for (int i = 0; i < N_TENSORS; i++) {
            find_tensor(&im, spec[i].name, &t);
            cnn->n_params += (size_t)t.count;
        }
    }

    trav_cnn_meta_f64(cnn, "speed.mean_mps", &cnn->speed_mean);
    trav_cnn_meta_f64(cnn, "speed.std_mps", &cnn->speed_std);
    trav_cnn_meta_f64(cnn, "speed.min_mps", &cnn->speed_min);
    trav_cnn_meta_f64(cnn, "speed.max_mps", &cnn->speed_max);

    trav_cnn_info *in = &cnn->info;
    in->format_version = TRAV_CNN_FORMAT_VERSION;
    in->arch = kv_str(cnn, "arch");
    in->speed_mean_mps = cnn->speed_mean;
    in->speed_std_mps = cnn->speed_std;
    in->speed_min_mps = cnn->speed_min;
    in->speed_max_mps = cnn->speed_max;
    in->val_loss = NAN;
    trav_cnn_meta_f64(cnn, "train.val_loss", &in->val_loss);
    for (int i = 0; i < 3; i++)
        in->val_mae[i] = NAN;
    for (size_t i = 0; i < cnn->n_kv; i++)
        if (!strcmp(cnn->kv[i].key, "train.val_mae") && cnn->kv[i].type == TRAV__KV_F64A)
            for (size_t e = 0; e < 3 && e < cnn->kv[i].n; e++)
                in->val_mae[e] = cnn->kv[i].fa[e];
    in->dataset = kv_str(cnn, "train.dataset");
    in->git_commit = kv_str(cnn, "train.git_commit");
    in->date = kv_str(cnn, "train.date");
    in->n_params = cnn->n_params;
    cnn->kern = trav__cnn_best_kernels();
    *out = cnn;
    return TRAV_OK;
}
