/* The TRVW weights container (lib/cnn_weights.c, docs/weights.md): a verified,
 * read-only view of a weights file in memory.  cnn_weights.c checks the container
 * (sizes, table bounds, names, duplicate keys and tensors, CRCs, finite
 * tensor values) and nothing about the network; lib/cnn_model.c checks the
 * architecture and builds the model from the view (as gguf and ggml divide
 * the work). */
#ifndef TRAV_CNN_WEIGHTS_INTERNAL_H
#define TRAV_CNN_WEIGHTS_INTERNAL_H

#include "internal.h"
#include "trav/cnn.h" /* TRAV_CNN_FORMAT_VERSION */

#include <stdint.h>
#include <string.h>

#define TRAV__TRVW_MAX_NDIM 4

/* Value types of the metadata table. */
typedef enum { TRAV__KV_I64 = 1, TRAV__KV_F64 = 2, TRAV__KV_STR = 3, TRAV__KV_F64A = 4 } trav__kv_type;

/* One key/value entry (pointing into the image). */
typedef struct trav__trvw_kv {
    const char *key;
    size_t key_len;
    uint32_t type;
    const unsigned char *val; /* i64/f64: 8 bytes; str: bytes; f64a: n*8 bytes */
    size_t n;                 /* string length or array count */
} trav__trvw_kv;

/* One tensor entry; its floats are at image + data_offset + offset. */
typedef struct trav__trvw_tensor {
    const char *name;
    size_t name_len;
    uint32_t dtype, ndim;
    uint64_t dims[TRAV__TRVW_MAX_NDIM];
    uint64_t offset;  /* from data_offset */
    uint64_t count;   /* elements */
    uint32_t crc;
} trav__trvw_tensor;

/* A verified image (filled by trav__trvw_open). */
typedef struct trav__trvw {
    const unsigned char *buf;
    size_t len;
    const char *name;
    uint32_t header_bytes, n_kv, n_tensors;
    uint64_t data_offset, data_bytes;
    size_t kv_start, tensor_start; /* byte offsets of the two tables */
} trav__trvw;

/* Verify the container of buf[len] (`name` in messages): TRAV_E_FORMAT,
 * TRAV_E_VERSION, TRAV_E_CHECKSUM with the reason, or TRAV_OK and *w set.
 * Nothing is allocated; w points into buf. */
trav_status trav__trvw_open(trav__trvw *w, const unsigned char *buf, size_t len, const char *name,
                            trav_error *err);
/* Entries of a verified image: by index (0 <= i < n_kv / n_tensors) or by
 * name; 1 when found. */
int trav__trvw_kv_at(const trav__trvw *w, uint32_t i, trav__trvw_kv *out);
int trav__trvw_find_kv(const trav__trvw *w, const char *key, trav__trvw_kv *out);
int trav__trvw_tensor_at(const trav__trvw *w, uint32_t i, trav__trvw_tensor *out);
int trav__trvw_find_tensor(const trav__trvw *w, const char *name, trav__trvw_tensor *out);
/* A numeric entry (i64 or f64) as a double; 0 for other types. */
int trav__trvw_kv_number(const trav__trvw_kv *kv, double *out);

/* Little-endian fields of the format. */
static inline uint32_t trav__rd_u32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static inline uint64_t trav__rd_u64(const unsigned char *p)
{
    return (uint64_t)trav__rd_u32(p) | (uint64_t)trav__rd_u32(p + 4) << 32;
}
static inline double trav__rd_f64(const unsigned char *p)
{
    uint64_t u = trav__rd_u64(p);
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}
static inline int trav__name_eq(const char *s, size_t n, const char *z)
{
    return strlen(z) == n && memcmp(s, z, n) == 0;
}

#endif
