/* Simulation datasets (.trd): field names, value escaping, the header
 * metadata and the chunk codec (record packing, zlib slots) that the reader
 * (dataset_reader.c) and the writer (dataset_writer.c) share.
 * docs/dataset.md is the byte-level specification. */
#include "dataset_internal.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>
#include <zlib.h>

/* The file layout never depends on the struct layout, but pack/unpack copy
 * field k from offset 8k, so the struct must be exactly 16 packed 8-byte fields. */
_Static_assert(sizeof(trav_dataset_record) == TRAV_DATASET_RECORD_BYTES,
               "trav_dataset_record must be 128 bytes without padding");
_Static_assert(sizeof(double) == 8 && sizeof(int64_t) == 8, "8-byte fields");
_Static_assert(offsetof(trav_dataset_record, vehicle_id) == 12 * 8, "field order");
_Static_assert(offsetof(trav_dataset_record, flags) == 15 * 8, "field order");

const char *const trav__ds_field_names[TRAV_DATASET_N_FIELDS] = {
    "x", "y", "heading", "speed", "L", "E", "A", "d_tau",
    "work", "a_peak", "t", "sim_time", "vehicle_id", "spawn_id", "end_reason", "flags"};

const char *trav_dataset_field_name(int i)
{
    return (i >= 0 && i < TRAV_DATASET_N_FIELDS) ? trav__ds_field_names[i] : NULL;
}

const char *trav_dataset_end_reason_name(int64_t reason)
{
    static const char *const names[TRAV_END_COUNT] = {"none", "unstable", "boundary",
                                                      "stuck", "overturn", "timeout"};
    return (reason >= 0 && reason < TRAV_END_COUNT) ? names[reason] : "unknown";
}

/* ---- escaping ----------------------------------------------------------- */

static void emit(char *out, size_t cap, size_t *len, char c)
{
    if (*len + 1 < cap)
        out[*len] = c;
    (*len)++;
}

static size_t finish(char *out, size_t cap, size_t len)
{
    if (cap > 0)
        out[len < cap ? len : cap - 1] = '\0';
    return len;
}

size_t trav_dataset_escape(const char *value, char *out, size_t cap)
{
    static const char hex[] = "0123456789abcdef";
    size_t len = 0;
    if (!value)
        return finish(out, cap, 0);
    for (const unsigned char *p = (const unsigned char *)value; *p; p++) {
        unsigned char c = *p;
        if (c == '\\') { emit(out, cap, &len, '\\'); emit(out, cap, &len, '\\'); }
        else if (c == '\n') { emit(out, cap, &len, '\\'); emit(out, cap, &len, 'n'); }
        else if (c == '\t') { emit(out, cap, &len, '\\'); emit(out, cap, &len, 't'); }
        else if (c == '\r') { emit(out, cap, &len, '\\'); emit(out, cap, &len, 'r'); }
        else if (c < 0x20 || c == 0x7f) {
            emit(out, cap, &len, '\\');
            emit(out, cap, &len, 'x');
            emit(out, cap, &len, hex[c >> 4]);
            emit(out, cap, &len, hex[c & 15]);
        } else
            emit(out, cap, &len, (char)c);
    }
    return finish(out, cap, len);
}

static int hexval(char c)
{
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

size_t trav_dataset_unescape(const char *value, char *out, size_t cap)
{
    size_t len = 0;
    if (!value)
        return finish(out, cap, 0);
    for (const char *p = value; *p; p++) {
        if (*p != '\\') { emit(out, cap, &len, *p); continue; }
        char n = p[1];
        if (n == '\\') { emit(out, cap, &len, '\\'); p++; }
        else if (n == 'n') { emit(out, cap, &len, '\n'); p++; }
        else if (n == 't') { emit(out, cap, &len, '\t'); p++; }
        else if (n == 'r') { emit(out, cap, &len, '\r'); p++; }
        else if (n == 'x' && hexval(p[2]) >= 0 && hexval(p[3]) >= 0 &&
                 (hexval(p[2]) << 4 | hexval(p[3])) != 0) {
            emit(out, cap, &len, (char)(hexval(p[2]) << 4 | hexval(p[3])));
            p += 3;
        } else
            emit(out, cap, &len, '\\'); /* broken escape: verbatim */
    }
    return finish(out, cap, len);
}

/* ---- header text -------------------------------------------------------- */


void trav__ds_meta_free(meta *m)
{
    for (size_t i = 0; i < m->n; i++) {
        free(m->keys[i]);
        free(m->raw[i]);
        free(m->values[i]);
    }
    free(m->keys);
    free(m->raw);
    free(m->values);
    memset(m, 0, sizeof *m);
}

static int key_char(unsigned char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
           c == '_' || c == '.' || c == '-';
}

char *trav__ds_dup_n(const char *s, size_t n)
{
    char *d = trav__malloc(n + 1);
    if (d) {
        memcpy(d, s, n);
        d[n] = '\0';
    }
    return d;
}

ptrdiff_t trav__ds_meta_find(const meta *m, const char *key)
{
    for (size_t i = 0; i < m->n; i++)
        if (!strcmp(m->keys[i], key))
            return (ptrdiff_t)i;
    return -1;
}

/* Parse key=value lines of `text` (len bytes; need not be NUL-terminated).
 * `what` names the source in messages. */
/* Length of the valid UTF-8 sequence at p (strict, as Python decodes: no
 * overlong forms, no surrogates, nothing above U+10FFFF), 0 if invalid. */
static size_t utf8_seq(const unsigned char *p, const unsigned char *end)
{
    unsigned c = p[0];
    if (c < 0x80) return 1;
    size_t n = c >= 0xC2 && c <= 0xDF ? 2 : c >= 0xE0 && c <= 0xEF ? 3 : c >= 0xF0 && c <= 0xF4 ? 4 : 0;
    if (!n || (size_t)(end - p) < n) return 0;
    for (size_t k = 1; k < n; k++)
        if ((p[k] & 0xC0) != 0x80) return 0;
    if (c == 0xE0 && p[1] < 0xA0) return 0; /* overlong */
    if (c == 0xED && p[1] >= 0xA0) return 0; /* surrogates */
    if (c == 0xF0 && p[1] < 0x90) return 0; /* overlong */
    if (c == 0xF4 && p[1] >= 0x90) return 0; /* above U+10FFFF */
    return n;
}

trav_status trav__ds_meta_parse(const char *text, size_t len, const char *what, meta *m,
                              trav_error *err)
{
    memset(m, 0, sizeof *m);
    size_t cap = 0, line = 0;
    const char *p = text, *end = text + len;
    while (p < end) {
        line++;
        const char *nl = memchr(p, '\n', (size_t)(end - p));
        const char *le = nl ? nl : end;
        const char *eq = memchr(p, '=', (size_t)(le - p));
        trav_status st = TRAV_OK;
        if (!eq || eq == p) {
            st = trav_error_set(err, TRAV_E_FORMAT, "%s: header line %zu is not key=value: '%.*s'",
                                what, line, (int)(le - p < 40 ? le - p : 40), p);
        } else {
            for (const char *q = p; q < eq && st == TRAV_OK; q++)
                if (!key_char((unsigned char)*q))
                    st = trav_error_set(err, TRAV_E_FORMAT,
                                        "%s: header line %zu: key '%.*s' has a character "
                                        "outside [A-Za-z0-9_.-]", what, line, (int)(eq - p), p);
            for (const char *q = eq + 1; q < le && st == TRAV_OK; q++)
                if ((unsigned char)*q < 0x20 || *q == 0x7f)
                    st = trav_error_set(err, TRAV_E_FORMAT,
                                        "%s: header line %zu (%.*s): the value has a raw "
                                        "control byte 0x%02x (escape it with "
                                        "trav_dataset_escape())", what, line, (int)(eq - p), p,
                                        (unsigned char)*q);
        }
        for (const unsigned char *q = (const unsigned char *)p; st == TRAV_OK && q < (const unsigned char *)le;) {
            size_t n = utf8_seq(q, (const unsigned char *)le);
            if (!n)
                st = trav_error_set(err, TRAV_E_FORMAT, "%s: header line %zu is not UTF-8 (byte "
                                    "0x%02x at column %zu)", what, line, *q,
                                    (size_t)(q - (const unsigned char *)p) + 1);
            q += n ? n : 1;
        }
        if (st == TRAV_OK && memchr(p, '\0', (size_t)(le - p)))
            st = trav_error_set(err, TRAV_E_FORMAT, "%s: header line %zu contains a NUL byte",
                                what, line);
        if (st != TRAV_OK) {
            trav__ds_meta_free(m);
            return st;
        }
        if (m->n == cap) {
            size_t nc = cap ? 2 * cap : 16;
            char **k = trav__realloc(m->keys, nc * sizeof *k);
            if (k) m->keys = k;
            char **r = trav__realloc(m->raw, nc * sizeof *r);
            if (r) m->raw = r;
            char **v = trav__realloc(m->values, nc * sizeof *v);
            if (v) m->values = v;
            if (!k || !r || !v) {
                trav__ds_meta_free(m);
                return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory parsing the header", what);
            }
            cap = nc;
        }
        char *key = trav__ds_dup_n(p, (size_t)(eq - p));
        char *raw = trav__ds_dup_n(eq + 1, (size_t)(le - eq - 1));
        char *val = raw ? trav__malloc(strlen(raw) + 1) : NULL;
        if (!key || !raw || !val) {
            free(key); free(raw); free(val);
            trav__ds_meta_free(m);
            return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory parsing the header", what);
        }
        trav_dataset_unescape(raw, val, strlen(raw) + 1);
        if (trav__ds_meta_find(m, key) >= 0) {
            st = trav_error_set(err, TRAV_E_FORMAT, "%s: header key '%s' appears twice (line %zu)",
                                what, key, line);
            free(key); free(raw); free(val);
            trav__ds_meta_free(m);
            return st;
        }
        m->keys[m->n] = key;
        m->raw[m->n] = raw;
        m->values[m->n] = val;
        m->n++;
        p = nl ? nl + 1 : end;
    }
    return TRAV_OK;
}

/* ---- record packing: columns, byte-shuffled ---------------------------- */

/* raw[(k*8 + b)*n + i] = byte b (little-endian) of field k of record i. */
static void pack_records(const trav_dataset_record *recs, size_t n, unsigned char *raw)
{
    for (int k = 0; k < TRAV_DATASET_N_FIELDS; k++) {
        unsigned char *col = raw + (size_t)k * 8 * n;
        for (size_t i = 0; i < n; i++) {
            uint64_t v;
            memcpy(&v, (const unsigned char *)&recs[i] + 8 * k, 8);
            col[i] = (unsigned char)v;
            col[n + i] = (unsigned char)(v >> 8);
            col[2 * n + i] = (unsigned char)(v >> 16);
            col[3 * n + i] = (unsigned char)(v >> 24);
            col[4 * n + i] = (unsigned char)(v >> 32);
            col[5 * n + i] = (unsigned char)(v >> 40);
            col[6 * n + i] = (unsigned char)(v >> 48);
            col[7 * n + i] = (unsigned char)(v >> 56);
        }
    }
}

static void unpack_records(const unsigned char *raw, size_t n, trav_dataset_record *recs)
{
    for (int k = 0; k < TRAV_DATASET_N_FIELDS; k++) {
        const unsigned char *col = raw + (size_t)k * 8 * n;
        for (size_t i = 0; i < n; i++) {
            uint64_t v = (uint64_t)col[i] | (uint64_t)col[n + i] << 8 |
                         (uint64_t)col[2 * n + i] << 16 | (uint64_t)col[3 * n + i] << 24 |
                         (uint64_t)col[4 * n + i] << 32 | (uint64_t)col[5 * n + i] << 40 |
                         (uint64_t)col[6 * n + i] << 48 | (uint64_t)col[7 * n + i] << 56;
            memcpy((unsigned char *)&recs[i] + 8 * k, &v, 8);
        }
    }
}

/* ---- file helpers ------------------------------------------------------- */

int trav__ds_file_size(FILE *f, uint64_t *size)
{
    if (fseeko(f, 0, SEEK_END) != 0)
        return -1;
    off_t s = ftello(f);
    if (s < 0)
        return -1;
    *size = (uint64_t)s;
    return 0;
}

int trav__ds_read_at(FILE *f, uint64_t off, void *buf, size_t n)
{
    if (fseeko(f, (off_t)off, SEEK_SET) != 0)
        return -1;
    return fread(buf, 1, n, f) == n ? 0 : -1;
}

/* ---- zlib slots: one stream + scratch per thread ----------------------- */


static void slot_free(zslot *s)
{
    if (s->init == 1)
        deflateEnd(&s->zs);
    else if (s->init == 2)
        inflateEnd(&s->zs);
    free(s->raw);
    free(s->buf);
    memset(s, 0, sizeof *s);
}

/* Make slot s ready: raw scratch, buf of at least buf_cap bytes, a zlib stream
 * of the given kind (1 deflate at `level`, 2 inflate).  0 ok, -1 no memory. */
int trav__ds_slot_prepare(zslot *s, int kind, int level, size_t buf_cap)
{
    if (!s->raw && !(s->raw = trav__malloc((size_t)TRAV_DATASET_MAX_CHUNK_RECORDS *
                                     TRAV_DATASET_RECORD_BYTES)))
        return -1;
    if (buf_cap > s->buf_cap) {
        unsigned char *b = trav__realloc(s->buf, buf_cap);
        if (!b)
            return -1;
        s->buf = b;
        s->buf_cap = buf_cap;
    }
    if (s->init != kind) {
        if (s->init == 1)
            deflateEnd(&s->zs);
        else if (s->init == 2)
            inflateEnd(&s->zs);
        s->init = 0;
        memset(&s->zs, 0, sizeof s->zs);
        int zr = kind == 1 ? deflateInit(&s->zs, level) : inflateInit(&s->zs);
        if (zr != Z_OK)
            return -1;
        s->init = kind;
    }
    return 0;
}

/* Pack and compress n records into s->buf as a complete chunk (header +
 * payload); s->len is its size.  Pure computation: safe in a parallel region. */
void trav__ds_slot_compress(zslot *s, const trav_dataset_record *recs, size_t n,
                          uint64_t first_record)
{
    size_t raw_len = n * TRAV_DATASET_RECORD_BYTES;
    pack_records(recs, n, s->raw);
    deflateReset(&s->zs);
    s->zs.next_in = s->raw;
    s->zs.avail_in = (uInt)raw_len;
    s->zs.next_out = s->buf + CHUNK_HEAD;
    s->zs.avail_out = (uInt)(s->buf_cap - CHUNK_HEAD);
    if (deflate(&s->zs, Z_FINISH) != Z_STREAM_END) {
        s->status = -1;
        return;
    }
    uint32_t plen = (uint32_t)(s->buf_cap - CHUNK_HEAD - s->zs.avail_out);
    unsigned char *h = s->buf;
    memcpy(h, CHUNK_MAGIC, 4);
    put_u32(h + 4, (uint32_t)n);
    put_u32(h + 8, plen);
    put_u32(h + 12, trav_crc32(0, s->raw, raw_len));
    put_u32(h + 16, trav_crc32(0, h + CHUNK_HEAD, plen));
    put_u64(h + 20, first_record);
    put_u32(h + 28, trav_crc32(0, h, 28));
    s->len = CHUNK_HEAD + plen;
    s->status = 0;
}

/* Inflate the payload in s->buf (s->len bytes) into n records, checking the
 * length and raw_crc.  status -1 inflate failed, -2 raw CRC mismatch. */
void trav__ds_slot_decompress(zslot *s, size_t n, uint32_t raw_crc, trav_dataset_record *recs)
{
    size_t raw_len = n * TRAV_DATASET_RECORD_BYTES;
    inflateReset(&s->zs);
    s->zs.next_in = s->buf;
    s->zs.avail_in = (uInt)s->len;
    s->zs.next_out = s->raw;
    s->zs.avail_out = (uInt)raw_len;
    int zr = inflate(&s->zs, Z_FINISH);
    if (zr != Z_STREAM_END || s->zs.avail_out != 0 || s->zs.avail_in != 0) {
        s->status = -1;
        return;
    }
    if (trav_crc32(0, s->raw, raw_len) != raw_crc) {
        s->status = -2;
        return;
    }
    unpack_records(s->raw, n, recs);
    s->status = 0;
}

/* At least n slots.  Each slot is its own allocation and never moves: a
 * z_stream must stay at its address (zlib's state points back at it). */
int trav__ds_slots_reserve(zslot ***slots, int *n_slots, int n)
{
    if (n <= *n_slots)
        return 0;
    zslot **p = trav__realloc(*slots, (size_t)n * sizeof *p);
    if (!p)
        return -1;
    *slots = p;
    for (; *n_slots < n; (*n_slots)++)
        if (!(p[*n_slots] = trav__calloc(1, sizeof **p)))
            return -1;
    return 0;
}

void trav__ds_slots_free(zslot **slots, int n)
{
    for (int i = 0; i < n; i++)
        if (slots[i]) {
            slot_free(slots[i]);
            free(slots[i]);
        }
    free(slots);
}

int trav__ds_pick_threads(int n_threads, size_t jobs)
{
    int t = trav__threads(n_threads);
    if (t < 1)
        t = 1;
    if ((size_t)t > jobs)
        t = (int)(jobs ? jobs : 1);
    return t;
}

