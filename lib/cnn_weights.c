/* TRVW weights files: the container (format: docs/weights.md).
 *
 * The image is verified completely -- sizes, table bounds, names, duplicates,
 * CRCs, finite tensor values -- without allocating anything; the network's
 * architecture is lib/cnn_model.c's business.  All reads are bounds-checked
 * against the image, with sizes compared by subtraction so that no sum can
 * overflow. */
#include "cnn_weights_internal.h"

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
#define MAX_NDIM TRAV__TRVW_MAX_NDIM
#define ALIGN 32

#define rd_u32 trav__rd_u32
#define rd_u64 trav__rd_u64
#define rd_f64 trav__rd_f64
#define name_eq trav__name_eq
typedef trav__trvw_kv kv_view;
typedef trav__trvw_tensor tensor_view;
typedef trav__trvw image;

static uint32_t crc(const unsigned char *p, size_t n) { return trav_crc32(0, p, n); }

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


/* Find a key (the table was validated by verify()). */
int trav__trvw_find_kv(const image *im, const char *key, kv_view *out)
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

int trav__trvw_find_tensor(const image *im, const char *name, tensor_view *out)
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

int trav__trvw_kv_at(const image *im, uint32_t i, kv_view *out)
{
    cur c = {im->buf + im->kv_start, im->tensor_start - im->kv_start};
    const char *why;
    for (uint32_t k = 0; k < im->n_kv; k++) {
        if (!next_kv(&c, out, &why))
            return 0;
        if (k == i)
            return 1;
    }
    return 0;
}

int trav__trvw_tensor_at(const image *im, uint32_t i, tensor_view *out)
{
    cur c = {im->buf + im->tensor_start, im->header_bytes - 4 - im->tensor_start};
    const char *why;
    for (uint32_t k = 0; k < im->n_tensors; k++) {
        if (!next_tensor(&c, im, out, &why))
            return 0;
        if (k == i)
            return 1;
    }
    return 0;
}

int trav__trvw_kv_number(const kv_view *kv, double *out)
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

trav_status trav__trvw_open(image *im, const unsigned char *buf, size_t len, const char *name,
                            trav_error *err)
{
    *im = (image){buf, len, name, 0, 0, 0, 0, 0, 0, 0};
    if (!buf && len)
        return trav_error_set(err, TRAV_E_INVALID, "NULL buffer");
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

    /* Every tensor element finite. */
    c = (cur){b + im->tensor_start, im->header_bytes - 4 - im->tensor_start};
    for (uint32_t i = 0; i < im->n_tensors; i++) {
        tensor_view t;
        next_tensor(&c, im, &t, &why);
        const unsigned char *p = data + t.offset;
        for (uint64_t e = 0; e < t.count; e++) {
            uint32_t u = rd_u32(p + 4 * e);
            if ((u & 0x7f800000u) == 0x7f800000u)
                return trav_error_set(err, TRAV_E_FORMAT,
                                      "%s: tensor %.*s element %llu is not finite", nm,
                                      (int)t.name_len, t.name, (unsigned long long)e);
        }
    }
    return TRAV_OK;
}

