/* Simulation datasets (.trd): chunked, checksummed, zlib-compressed records.
 * docs/dataset.md is the byte-level specification this file implements. */
#include "trav/dataset.h"
#include "internal.h"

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

#define FILE_MAGIC "TRD1"
#define CHUNK_MAGIC "TRDC"
#define FILE_HEAD_FIXED 12u  /* magic, version, text_len */
#define CHUNK_HEAD 32u
#define N_DOUBLE_FIELDS 12

static const char *const field_names[TRAV_DATASET_N_FIELDS] = {
    "x", "y", "heading", "speed", "L", "E", "A", "d_tau",
    "work", "a_peak", "t", "sim_time", "vehicle_id", "spawn_id", "end_reason", "flags"};

const char *trav_dataset_field_name(int i)
{
    return (i >= 0 && i < TRAV_DATASET_N_FIELDS) ? field_names[i] : NULL;
}

const char *trav_dataset_end_reason_name(int64_t reason)
{
    static const char *const names[TRAV_END_COUNT] = {"none", "unstable", "boundary",
                                                      "stuck", "overturn", "timeout"};
    return (reason >= 0 && reason < TRAV_END_COUNT) ? names[reason] : "unknown";
}

uint32_t trav_dataset_crc32(uint32_t crc, const void *data, size_t n)
{
    return trav__crc32(crc, data, n);
}

/* ---- little-endian helpers -------------------------------------------- */

static void put_u32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)v;
    p[1] = (unsigned char)(v >> 8);
    p[2] = (unsigned char)(v >> 16);
    p[3] = (unsigned char)(v >> 24);
}
static void put_u64(unsigned char *p, uint64_t v)
{
    put_u32(p, (uint32_t)v);
    put_u32(p + 4, (uint32_t)(v >> 32));
}
static uint32_t get_u32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static uint64_t get_u64(const unsigned char *p)
{
    return (uint64_t)get_u32(p) | (uint64_t)get_u32(p + 4) << 32;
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

typedef struct meta {
    size_t n;
    char **keys;    /* malloc'd */
    char **raw;     /* escaped values as stored, malloc'd */
    char **values;  /* unescaped, malloc'd */
} meta;

static void meta_free(meta *m)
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

static char *dup_n(const char *s, size_t n)
{
    char *d = malloc(n + 1);
    if (d) {
        memcpy(d, s, n);
        d[n] = '\0';
    }
    return d;
}

static ptrdiff_t meta_find(const meta *m, const char *key)
{
    for (size_t i = 0; i < m->n; i++)
        if (!strcmp(m->keys[i], key))
            return (ptrdiff_t)i;
    return -1;
}

/* Parse key=value lines of `text` (len bytes; need not be NUL-terminated).
 * `what` names the source in messages. */
static trav_status meta_parse(const char *text, size_t len, const char *what, meta *m,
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
        if (st == TRAV_OK && memchr(p, '\0', (size_t)(le - p)))
            st = trav_error_set(err, TRAV_E_FORMAT, "%s: header line %zu contains a NUL byte",
                                what, line);
        if (st != TRAV_OK) {
            meta_free(m);
            return st;
        }
        if (m->n == cap) {
            size_t nc = cap ? 2 * cap : 16;
            char **k = realloc(m->keys, nc * sizeof *k);
            if (k) m->keys = k;
            char **r = realloc(m->raw, nc * sizeof *r);
            if (r) m->raw = r;
            char **v = realloc(m->values, nc * sizeof *v);
            if (v) m->values = v;
            if (!k || !r || !v) {
                meta_free(m);
                return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory parsing the header", what);
            }
            cap = nc;
        }
        char *key = dup_n(p, (size_t)(eq - p));
        char *raw = dup_n(eq + 1, (size_t)(le - eq - 1));
        char *val = raw ? malloc(strlen(raw) + 1) : NULL;
        if (!key || !raw || !val) {
            free(key); free(raw); free(val);
            meta_free(m);
            return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory parsing the header", what);
        }
        trav_dataset_unescape(raw, val, strlen(raw) + 1);
        if (meta_find(m, key) >= 0) {
            st = trav_error_set(err, TRAV_E_FORMAT, "%s: header key '%s' appears twice (line %zu)",
                                what, key, line);
            free(key); free(raw); free(val);
            meta_free(m);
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

static int file_size(FILE *f, uint64_t *size)
{
    if (fseeko(f, 0, SEEK_END) != 0)
        return -1;
    off_t s = ftello(f);
    if (s < 0)
        return -1;
    *size = (uint64_t)s;
    return 0;
}

static int read_at(FILE *f, uint64_t off, void *buf, size_t n)
{
    if (fseeko(f, (off_t)off, SEEK_SET) != 0)
        return -1;
    return fread(buf, 1, n, f) == n ? 0 : -1;
}

/* ---- zlib slots: one stream + scratch per thread ----------------------- */

/* Compression and decompression of whole chunks run on several threads when a
 * call covers several chunks (bulk appends, full reads).  Each thread owns a
 * slot; every allocation (buffers, zlib state) happens before the parallel
 * region, inside it only deflateReset/inflateReset and pure computation. */
typedef struct zslot {
    z_stream zs;
    int init;               /* 1 deflate, 2 inflate */
    unsigned char *raw;     /* TRAV_DATASET_MAX_CHUNK_RECORDS * 128 bytes */
    unsigned char *buf;     /* writer: chunk header + payload; reader: payload */
    size_t buf_cap;
    size_t len;             /* bytes used in buf */
    int status;             /* result of the last job, 0 = ok */
} zslot;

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
static int slot_prepare(zslot *s, int kind, int level, size_t buf_cap)
{
    if (!s->raw && !(s->raw = malloc((size_t)TRAV_DATASET_MAX_CHUNK_RECORDS *
                                     TRAV_DATASET_RECORD_BYTES)))
        return -1;
    if (buf_cap > s->buf_cap) {
        unsigned char *b = realloc(s->buf, buf_cap);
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
static void slot_compress(zslot *s, const trav_dataset_record *recs, size_t n,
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
    put_u32(h + 12, trav_dataset_crc32(0, s->raw, raw_len));
    put_u32(h + 16, trav_dataset_crc32(0, h + CHUNK_HEAD, plen));
    put_u64(h + 20, first_record);
    put_u32(h + 28, trav_dataset_crc32(0, h, 28));
    s->len = CHUNK_HEAD + plen;
    s->status = 0;
}

/* Inflate the payload in s->buf (s->len bytes) into n records, checking the
 * length and raw_crc.  status -1 inflate failed, -2 raw CRC mismatch. */
static void slot_decompress(zslot *s, size_t n, uint32_t raw_crc, trav_dataset_record *recs)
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
    if (trav_dataset_crc32(0, s->raw, raw_len) != raw_crc) {
        s->status = -2;
        return;
    }
    unpack_records(s->raw, n, recs);
    s->status = 0;
}

/* At least n slots.  Each slot is its own allocation and never moves: a
 * z_stream must stay at its address (zlib's state points back at it). */
static int slots_reserve(zslot ***slots, int *n_slots, int n)
{
    if (n <= *n_slots)
        return 0;
    zslot **p = realloc(*slots, (size_t)n * sizeof *p);
    if (!p)
        return -1;
    *slots = p;
    for (; *n_slots < n; (*n_slots)++)
        if (!(p[*n_slots] = calloc(1, sizeof **p)))
            return -1;
    return 0;
}

static void slots_free(zslot **slots, int n)
{
    for (int i = 0; i < n; i++)
        if (slots[i]) {
            slot_free(slots[i]);
            free(slots[i]);
        }
    free(slots);
}

static int pick_threads(int n_threads, size_t jobs)
{
    int t = trav__threads(n_threads);
    if (t < 1)
        t = 1;
    if ((size_t)t > jobs)
        t = (int)(jobs ? jobs : 1);
    return t;
}

/* ---- reader ------------------------------------------------------------- */

typedef struct chunk_ent {
    uint64_t offset;        /* of the chunk header */
    uint64_t first_record;  /* writer's numbering */
    uint64_t index;         /* recovered index of its first record */
    uint32_t n;
    uint32_t payload_len;
    uint32_t raw_crc;
} chunk_ent;

struct trav_dataset_reader {
    FILE *f;
    char *path;
    char *header;  /* NUL-terminated text */
    meta meta;
    chunk_ent *chunks;
    size_t n_chunks, cap_chunks;
    trav_dataset_damage *damage;
    size_t n_damage, cap_damage;
    char *damage_text;
    trav_dataset_info info;
    /* decoding scratch */
    unsigned char *comp;    /* scan buffer */
    size_t comp_cap;
    zslot **slots;
    int n_slots;
    int n_threads;
    uint32_t max_payload;   /* largest payload among the valid chunks */
    trav_dataset_record *cache;
    int64_t cached;  /* chunk index in cache, -1 none */
};

/* Largest payload a reader accepts: the biggest chunk's raw size plus 1/64
 * plus 4 KiB, above deflate's worst-case expansion (docs/dataset.md). */
static uint32_t payload_limit(void)
{
    uint32_t raw = (uint32_t)TRAV_DATASET_MAX_CHUNK_RECORDS * TRAV_DATASET_RECORD_BYTES;
    return raw + raw / 64 + 4096;
}

static int add_chunk(trav_dataset_reader *r, const chunk_ent *c)
{
    if (r->n_chunks == r->cap_chunks) {
        size_t nc = r->cap_chunks ? 2 * r->cap_chunks : 64;
        chunk_ent *p = realloc(r->chunks, nc * sizeof *p);
        if (!p)
            return -1;
        r->chunks = p;
        r->cap_chunks = nc;
    }
    r->chunks[r->n_chunks++] = *c;
    return 0;
}

static int add_damage(trav_dataset_reader *r, int kind, uint64_t off, uint64_t bytes,
                      uint64_t lost, uint64_t first)
{
    if (r->n_damage == r->cap_damage) {
        size_t nc = r->cap_damage ? 2 * r->cap_damage : 8;
        trav_dataset_damage *p = realloc(r->damage, nc * sizeof *p);
        if (!p)
            return -1;
        r->damage = p;
        r->cap_damage = nc;
    }
    trav_dataset_damage d = {kind, off, bytes, lost, first};
    r->damage[r->n_damage++] = d;
    r->info.records_lost += lost;
    r->info.bytes_dropped += bytes;
    if (kind == TRAV_DAMAGE_TRUNCATED)
        r->info.truncated = 1;
    if (kind == TRAV_DAMAGE_BAD_PAYLOAD)
        r->info.n_bad_chunks++;
    return 0;
}

/* Parse and check a 32-byte chunk header. 0 ok, -1 bad magic, -2 bad CRC,
 * -3 absurd sizes. */
static int parse_chunk_head(const unsigned char *h, chunk_ent *c, uint32_t *payload_crc)
{
    if (memcmp(h, CHUNK_MAGIC, 4) != 0)
        return -1;
    if (trav_dataset_crc32(0, h, 28) != get_u32(h + 28))
        return -2;
    c->n = get_u32(h + 4);
    c->payload_len = get_u32(h + 8);
    c->raw_crc = get_u32(h + 12);
    *payload_crc = get_u32(h + 16);
    c->first_record = get_u64(h + 20);
    if (c->n == 0 || c->n > TRAV_DATASET_MAX_CHUNK_RECORDS || c->payload_len == 0 ||
        c->payload_len > payload_limit())
        return -3;
    return 0;
}

static const char *chunk_head_problem(int code)
{
    return code == -1 ? "no chunk magic" : code == -2 ? "chunk header CRC mismatch"
                                                      : "impossible chunk sizes";
}

/* Find the next offset >= from holding a valid chunk header; *found = 0 when
 * none before EOF. */
static int resync(trav_dataset_reader *r, uint64_t from, uint64_t size, uint64_t *at, int *found)
{
    enum { BLK = 1 << 20 };
    unsigned char *buf = malloc(BLK + CHUNK_HEAD);
    if (!buf)
        return -1;
    *found = 0;
    uint64_t pos = from;
    while (pos + CHUNK_HEAD <= size) {
        size_t want = (size_t)((size - pos) < (uint64_t)BLK + CHUNK_HEAD ? (size - pos)
                                                                        : (uint64_t)BLK + CHUNK_HEAD);
        if (read_at(r->f, pos, buf, want) != 0) {
            free(buf);
            return -1;
        }
        size_t lim = want - CHUNK_HEAD + 1; /* candidate starts in [0, lim) */
        for (size_t i = 0; i < lim; i++) {
            if (buf[i] != 'T' || memcmp(buf + i, CHUNK_MAGIC, 4) != 0)
                continue;
            chunk_ent c;
            uint32_t pcrc;
            if (parse_chunk_head(buf + i, &c, &pcrc) == 0) {
                *at = pos + i;
                *found = 1;
                free(buf);
                return 0;
            }
        }
        pos += lim;
    }
    free(buf);
    return 0;
}

static trav_status scan_chunks(trav_dataset_reader *r, unsigned flags, trav_error *err)
{
    const char *path = r->path;
    uint64_t size = r->info.file_bytes, pos = r->info.header_bytes, expect = 0;
    int have_expect = 0;
    unsigned char h[CHUNK_HEAD];
    r->info.valid_end = pos;
    while (pos < size) {
        if (size - pos < CHUNK_HEAD) {
            if (flags & TRAV_DATASET_STRICT)
                return trav_error_set(err, TRAV_E_FORMAT,
                                      "%s: truncated: the file ends inside a chunk header at byte "
                                      "%llu", path, (unsigned long long)pos);
            if (add_damage(r, TRAV_DAMAGE_TRUNCATED, pos, size - pos, 0, 0))
                goto nomem;
            break;
        }
        if (read_at(r->f, pos, h, CHUNK_HEAD) != 0)
            return trav_error_set(err, TRAV_E_IO, "%s: read error at byte %llu", path,
                                  (unsigned long long)pos);
        chunk_ent c;
        uint32_t pcrc;
        int hc = parse_chunk_head(h, &c, &pcrc);
        if (hc != 0) {
            if (flags & TRAV_DATASET_STRICT)
                return trav_error_set(err, hc == -2 ? TRAV_E_CHECKSUM : TRAV_E_FORMAT,
                                      "%s: corrupt chunk header at byte %llu (%s)", path,
                                      (unsigned long long)pos, chunk_head_problem(hc));
            uint64_t at;
            int found;
            if (resync(r, pos + 1, size, &at, &found))
                return trav_error_set(err, TRAV_E_IO, "%s: read error while scanning", path);
            uint64_t stop = found ? at : size;
            if (add_damage(r, TRAV_DAMAGE_BAD_HEADER, pos, stop - pos, 0, 0))
                goto nomem;
            pos = stop;
            continue;
        }
        uint64_t end = pos + CHUNK_HEAD + c.payload_len;
        if (end > size) {
            if (flags & TRAV_DATASET_STRICT)
                return trav_error_set(err, TRAV_E_FORMAT,
                                      "%s: truncated: the chunk at byte %llu needs %u payload "
                                      "bytes, the file has %llu", path, (unsigned long long)pos,
                                      c.payload_len,
                                      (unsigned long long)(size - pos - CHUNK_HEAD));
            if (add_damage(r, TRAV_DAMAGE_TRUNCATED, pos, size - pos, c.n, c.first_record))
                goto nomem;
            break;
        }
        if (c.payload_len > r->comp_cap) {
            unsigned char *p = realloc(r->comp, c.payload_len);
            if (!p)
                goto nomem;
            r->comp = p;
            r->comp_cap = c.payload_len;
        }
        if (read_at(r->f, pos + CHUNK_HEAD, r->comp, c.payload_len) != 0)
            return trav_error_set(err, TRAV_E_IO, "%s: read error at byte %llu", path,
                                  (unsigned long long)(pos + CHUNK_HEAD));
        if (trav_dataset_crc32(0, r->comp, c.payload_len) != pcrc) {
            if (flags & TRAV_DATASET_STRICT)
                return trav_error_set(err, TRAV_E_CHECKSUM,
                                      "%s: chunk at byte %llu (%u records) fails its payload CRC "
                                      "(corrupt data)", path, (unsigned long long)pos, c.n);
            if (add_damage(r, TRAV_DAMAGE_BAD_PAYLOAD, pos, end - pos, c.n, c.first_record))
                goto nomem;
            /* its records are counted here: do not count them again as a gap */
            if (!have_expect || c.first_record + c.n > expect)
                expect = c.first_record + c.n;
            have_expect = 1;
            pos = end;
            continue;
        }
        if (have_expect && c.first_record > expect) {
            if (add_damage(r, TRAV_DAMAGE_GAP, pos, 0, c.first_record - expect, expect))
                goto nomem;
        }
        c.offset = pos;
        c.index = r->info.n_records;
        if (add_chunk(r, &c))
            goto nomem;
        r->info.n_records += c.n;
        r->info.n_chunks++;
        r->info.compressed_bytes += c.payload_len;
        if (c.payload_len > r->max_payload)
            r->max_payload = c.payload_len;
        r->info.valid_end = end;
        expect = c.first_record + c.n;
        have_expect = 1;
        pos = end;
    }
    r->info.n_damage = r->n_damage;
    return TRAV_OK;
nomem:
    return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory while scanning", path);
}

static void build_damage_text(trav_dataset_reader *r)
{
    size_t cap = 1 + r->n_damage * 160;
    r->damage_text = malloc(cap);
    if (!r->damage_text)
        return;
    size_t len = 0;
    r->damage_text[0] = '\0';
    for (size_t i = 0; i < r->n_damage && len < cap; i++) {
        const trav_dataset_damage *d = &r->damage[i];
        const char *sep = i ? "; " : "";
        int k = 0;
        switch (d->kind) {
        case TRAV_DAMAGE_TRUNCATED:
            k = snprintf(r->damage_text + len, cap - len,
                         "%sfile truncated inside a chunk at byte %llu (%llu bytes, %llu records "
                         "dropped)", sep, (unsigned long long)d->offset,
                         (unsigned long long)d->bytes, (unsigned long long)d->records_lost);
            break;
        case TRAV_DAMAGE_BAD_HEADER:
            k = snprintf(r->damage_text + len, cap - len,
                         "%scorrupt chunk header at byte %llu (%llu bytes skipped)", sep,
                         (unsigned long long)d->offset, (unsigned long long)d->bytes);
            break;
        case TRAV_DAMAGE_BAD_PAYLOAD:
            k = snprintf(r->damage_text + len, cap - len,
                         "%sdropped chunk at byte %llu (payload CRC mismatch, %llu records)", sep,
                         (unsigned long long)d->offset, (unsigned long long)d->records_lost);
            break;
        default:
            k = snprintf(r->damage_text + len, cap - len,
                         "%s%llu records missing before the chunk at byte %llu", sep,
                         (unsigned long long)d->records_lost, (unsigned long long)d->offset);
            break;
        }
        if (k > 0)
            len += (size_t)k;
    }
}

trav_status trav_dataset_reader_open(const char *path, unsigned flags, trav_dataset_reader **out,
                                     trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "trav_dataset_reader_open: out is NULL");
    *out = NULL;
    if (!path || !*path)
        return trav_error_set(err, TRAV_E_INVALID, "trav_dataset_reader_open: empty path");
    trav_dataset_reader *r = calloc(1, sizeof *r);
    if (!r || !(r->path = dup_n(path, strlen(path)))) {
        free(r);
        return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory", path);
    }
    r->cached = -1;
    trav_status st = TRAV_OK;
    r->f = fopen(path, "rb");
    if (!r->f) {
        st = trav_error_set(err, TRAV_E_IO, "%s: cannot open: %s", path, strerror(errno));
        goto fail;
    }
    struct stat sb;
    if (fstat(fileno(r->f), &sb) == 0 && S_ISDIR(sb.st_mode)) {
        st = trav_error_set(err, TRAV_E_IO, "%s: is a directory, not a dataset file", path);
        goto fail;
    }
    if (file_size(r->f, &r->info.file_bytes) != 0) {
        st = trav_error_set(err, TRAV_E_IO, "%s: cannot seek: %s", path, strerror(errno));
        goto fail;
    }
    unsigned char fh[FILE_HEAD_FIXED];
    uint64_t size = r->info.file_bytes;
    if (size < 4 || read_at(r->f, 0, fh, size < FILE_HEAD_FIXED ? (size_t)size : FILE_HEAD_FIXED)) {
        st = trav_error_set(err, TRAV_E_FORMAT, "%s: not a dataset (%s)", path,
                            size == 0 ? "empty file" : "too short for the TRD1 magic");
        goto fail;
    }
    if (memcmp(fh, FILE_MAGIC, 4) != 0) {
        st = trav_error_set(err, TRAV_E_FORMAT,
                            "%s: not a dataset: wrong magic (expected TRD1, found %02x %02x %02x "
                            "%02x)", path, fh[0], fh[1], fh[2], fh[3]);
        goto fail;
    }
    if (size < FILE_HEAD_FIXED) {
        st = trav_error_set(err, TRAV_E_FORMAT, "%s: truncated header (%llu bytes)", path,
                            (unsigned long long)size);
        goto fail;
    }
    r->info.version = get_u32(fh + 4);
    if (r->info.version != TRAV_DATASET_VERSION) {
        st = trav_error_set(err, TRAV_E_VERSION,
                            "%s: unsupported dataset version %u (this libtrav reads version %d)",
                            path, r->info.version, TRAV_DATASET_VERSION);
        goto fail;
    }
    uint32_t tlen = get_u32(fh + 8);
    if (tlen > TRAV_DATASET_MAX_HEADER) {
        st = trav_error_set(err, TRAV_E_FORMAT, "%s: header length %u exceeds the limit of %u bytes",
                            path, tlen, TRAV_DATASET_MAX_HEADER);
        goto fail;
    }
    uint64_t hend = FILE_HEAD_FIXED + (uint64_t)tlen + 4;
    if (size < hend) {
        st = trav_error_set(err, TRAV_E_FORMAT,
                            "%s: truncated header: it needs %llu bytes, the file has %llu", path,
                            (unsigned long long)hend, (unsigned long long)size);
        goto fail;
    }
    r->header = malloc((size_t)tlen + 5);
    if (!r->header) {
        st = trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory", path);
        goto fail;
    }
    if (read_at(r->f, FILE_HEAD_FIXED, r->header, (size_t)tlen + 4)) {
        st = trav_error_set(err, TRAV_E_IO, "%s: read error in the header", path);
        goto fail;
    }
    uint32_t stored = get_u32((unsigned char *)r->header + tlen);
    uint32_t crc = trav_dataset_crc32(0, fh, FILE_HEAD_FIXED);
    crc = trav_dataset_crc32(crc, r->header, tlen);
    if (crc != stored) {
        st = trav_error_set(err, TRAV_E_CHECKSUM,
                            "%s: header CRC mismatch (stored %08x, computed %08x): the header is "
                            "corrupt", path, stored, crc);
        goto fail;
    }
    r->header[tlen] = '\0';
    if ((st = meta_parse(r->header, tlen, path, &r->meta, err)) != TRAV_OK)
        goto fail;
    r->info.header_bytes = hend;
    if ((st = scan_chunks(r, flags, err)) != TRAV_OK)
        goto fail;
    build_damage_text(r);
    if (!r->damage_text) {
        st = trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory", path);
        goto fail;
    }
    *out = r;
    return TRAV_OK;
fail:
    trav_dataset_reader_close(r);
    return st;
}

void trav_dataset_reader_close(trav_dataset_reader *r)
{
    if (!r)
        return;
    if (r->f)
        fclose(r->f);
    slots_free(r->slots, r->n_slots);
    meta_free(&r->meta);
    free(r->path);
    free(r->header);
    free(r->chunks);
    free(r->damage);
    free(r->damage_text);
    free(r->comp);
    free(r->cache);
    free(r);
}

void trav_dataset_reader_info(const trav_dataset_reader *r, trav_dataset_info *out)
{
    if (!out)
        return;
    if (!r) {
        memset(out, 0, sizeof *out);
        return;
    }
    *out = r->info;
}

uint64_t trav_dataset_reader_count(const trav_dataset_reader *r)
{
    return r ? r->info.n_records : 0;
}

trav_status trav_dataset_reader_damage(const trav_dataset_reader *r, uint64_t i,
                                       trav_dataset_damage *out)
{
    if (!r || !out || i >= r->n_damage)
        return TRAV_E_RANGE;
    *out = r->damage[i];
    return TRAV_OK;
}

const char *trav_dataset_reader_header(const trav_dataset_reader *r)
{
    return r ? r->header : NULL;
}

size_t trav_dataset_reader_meta_count(const trav_dataset_reader *r)
{
    return r ? r->meta.n : 0;
}

trav_status trav_dataset_reader_meta_at(const trav_dataset_reader *r, size_t i, const char **key,
                                        const char **value)
{
    if (!r || i >= r->meta.n)
        return TRAV_E_RANGE;
    if (key)
        *key = r->meta.keys[i];
    if (value)
        *value = r->meta.values[i];
    return TRAV_OK;
}

const char *trav_dataset_reader_meta(const trav_dataset_reader *r, const char *key)
{
    if (!r || !key)
        return NULL;
    ptrdiff_t i = meta_find(&r->meta, key);
    return i >= 0 ? r->meta.values[i] : NULL;
}

const char *trav_dataset_reader_damage_text(const trav_dataset_reader *r)
{
    return r && r->damage_text ? r->damage_text : "";
}

static trav_status decode_error(const trav_dataset_reader *r, const chunk_ent *c, int code,
                                trav_error *err)
{
    if (code == -2)
        return trav_error_set(err, TRAV_E_CHECKSUM, "%s: chunk at byte %llu fails its raw CRC",
                              r->path, (unsigned long long)c->offset);
    return trav_error_set(err, TRAV_E_CHECKSUM,
                          "%s: chunk at byte %llu does not inflate to %u records", r->path,
                          (unsigned long long)c->offset, c->n);
}

/* Decode chunks ci .. ci+nc-1 into out (their records back to back), on up to
 * n_threads threads: payloads are read sequentially, inflated in parallel. */
static trav_status decode_chunks(trav_dataset_reader *r, size_t ci, size_t nc,
                                 trav_dataset_record *out, trav_error *err)
{
    int nt = pick_threads(r->n_threads, nc);
    if (slots_reserve(&r->slots, &r->n_slots, nt))
        return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory", r->path);
    for (int t = 0; t < nt; t++)
        if (slot_prepare(r->slots[t], 2, 0, r->max_payload))
            return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory for zlib", r->path);
    for (size_t done = 0; done < nc; done += (size_t)nt) {
        int batch = (int)(nc - done < (size_t)nt ? nc - done : (size_t)nt);
        for (int t = 0; t < batch; t++) {
            const chunk_ent *c = &r->chunks[ci + done + (size_t)t];
            zslot *s = r->slots[t];
            if (read_at(r->f, c->offset + CHUNK_HEAD, s->buf, c->payload_len) != 0)
                return trav_error_set(err, TRAV_E_IO, "%s: read error at byte %llu (was the "
                                      "file changed while open?)", r->path,
                                      (unsigned long long)c->offset);
            s->len = c->payload_len;
        }
        const chunk_ent *c0 = &r->chunks[ci + done];
        trav_dataset_record *dst = out + (c0->index - r->chunks[ci].index);
        zslot **slots = r->slots;
        const chunk_ent *chunks = r->chunks + ci + done;
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(batch) if (batch > 1)
#endif
        for (int t = 0; t < batch; t++)
            slot_decompress(slots[t], chunks[t].n, chunks[t].raw_crc,
                            dst + (chunks[t].index - c0->index));
        for (int t = 0; t < batch; t++)
            if (slots[t]->status != 0)
                return decode_error(r, &chunks[t], slots[t]->status, err);
    }
    return TRAV_OK;
}

static size_t find_chunk(const trav_dataset_reader *r, uint64_t idx)
{
    size_t lo = 0, hi = r->n_chunks; /* chunks[lo].index <= idx < chunks[hi].index */
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        if (r->chunks[mid].index <= idx)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

trav_status trav_dataset_reader_read(trav_dataset_reader *r, uint64_t first, size_t n,
                                     trav_dataset_record *out, trav_error *err)
{
    if (!r || (!out && n))
        return trav_error_set(err, TRAV_E_INVALID, "trav_dataset_reader_read: NULL argument");
    if (first > r->info.n_records || n > r->info.n_records - first)
        return trav_error_set(err, TRAV_E_RANGE,
                              "%s: records %llu..%llu requested, the file has %llu", r->path,
                              (unsigned long long)first, (unsigned long long)(first + n),
                              (unsigned long long)r->info.n_records);
    size_t done = 0;
    trav_status st;
    while (done < n) {
        uint64_t idx = first + done;
        size_t ci = find_chunk(r, idx);
        const chunk_ent *c = &r->chunks[ci];
        size_t off = (size_t)(idx - c->index);
        if (off == 0 && n - done >= c->n && (int64_t)ci != r->cached) {
            /* a run of whole chunks: decode straight into the caller's buffer */
            size_t nc = 1, recs = c->n;
            while (ci + nc < r->n_chunks && n - done - recs >= r->chunks[ci + nc].n)
                recs += r->chunks[ci + nc++].n;
            if ((st = decode_chunks(r, ci, nc, out + done, err)) != TRAV_OK)
                return st;
            done += recs;
            continue;
        }
        size_t take = c->n - off;
        if (take > n - done)
            take = n - done;
        if ((int64_t)ci != r->cached) {
            if (!r->cache) {
                r->cache = malloc((size_t)TRAV_DATASET_MAX_CHUNK_RECORDS * sizeof *r->cache);
                if (!r->cache)
                    return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory", r->path);
            }
            r->cached = -1;
            if ((st = decode_chunks(r, ci, 1, r->cache, err)) != TRAV_OK)
                return st;
            r->cached = (int64_t)ci;
        }
        memcpy(out + done, r->cache + off, take * sizeof *out);
        done += take;
    }
    return TRAV_OK;
}

void trav_dataset_reader_set_threads(trav_dataset_reader *r, int n_threads)
{
    if (r)
        r->n_threads = n_threads > 0 ? (n_threads > TRAV_MAX_THREADS ? TRAV_MAX_THREADS : n_threads)
                                     : 0;
}

/* ---- writer ------------------------------------------------------------- */

struct trav_dataset_writer {
    FILE *f;
    char *path;
    trav_dataset_record *buf;  /* records of the chunk being filled */
    uint32_t nbuf, chunk_records;
    int level;
    int n_threads;
    uint64_t count;       /* records in the file + buffered */
    uint64_t resumed;
    uint64_t next_first;  /* first_record of the next chunk */
    uint64_t good_end;    /* file offset after the last completely written chunk */
    zslot **slots;
    int n_slots;
    int failed;
    char failmsg[256];
};

static void writer_free(trav_dataset_writer *w)
{
    if (!w)
        return;
    if (w->f)
        fclose(w->f);
    slots_free(w->slots, w->n_slots);
    free(w->path);
    free(w->buf);
    free(w);
}

static trav_status writer_fail(trav_dataset_writer *w, trav_error *err, const char *what, int e)
{
    w->failed = 1;
    snprintf(w->failmsg, sizeof w->failmsg, "%s: %s: %s", w->path, what, strerror(e));
    /* Cut off whatever part of the chunk made it to the file, best effort:
     * readers would drop it anyway, but an appender is cleaner without it. */
    if (w->f) {
        fflush(w->f);
        if (ftruncate(fileno(w->f), (off_t)w->good_end) != 0) { /* nothing more to do */ }
    }
    return trav_error_set(err, TRAV_E_IO, "%s", w->failmsg);
}

static size_t chunk_out_cap(uint32_t chunk_records)
{
    return CHUNK_HEAD + compressBound((uLong)chunk_records * TRAV_DATASET_RECORD_BYTES) + 64;
}

/* n ready deflate slots for the current chunk size and level. */
static trav_status writer_slots(trav_dataset_writer *w, int n, trav_error *err)
{
    if (slots_reserve(&w->slots, &w->n_slots, n))
        return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory", w->path);
    for (int t = 0; t < n; t++)
        if (slot_prepare(w->slots[t], 1, w->level, chunk_out_cap(w->chunk_records)))
            return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory for zlib", w->path);
    return TRAV_OK;
}

static trav_status writer_scratch(trav_dataset_writer *w, uint32_t chunk_records, trav_error *err)
{
    trav_dataset_record *b = realloc(w->buf, (size_t)chunk_records * sizeof *b);
    if (!b)
        return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory for a %u-record chunk",
                              w->path, chunk_records);
    w->buf = b;
    w->chunk_records = chunk_records;
    return writer_slots(w, 1, err);
}

/* Write the chunks prepared in slots 0..n-1 in order. */
static trav_status write_slots(trav_dataset_writer *w, int n, trav_error *err)
{
    for (int t = 0; t < n; t++)
        if (w->slots[t]->status != 0)
            return trav_error_set(err, TRAV_E_INTERNAL, "%s: deflate failed", w->path);
    for (int t = 0; t < n; t++) {
        zslot *s = w->slots[t];
        errno = 0;
        if (fwrite(s->buf, 1, s->len, w->f) != s->len)
            return writer_fail(w, err, "write failed", errno ? errno : EIO);
        w->good_end += s->len;
        w->next_first += get_u32(s->buf + 4);
    }
    errno = 0;
    if (fflush(w->f) != 0)
        return writer_fail(w, err, "write failed", errno ? errno : EIO);
    return TRAV_OK;
}

static trav_status write_chunk(trav_dataset_writer *w, trav_error *err)
{
    if (w->nbuf == 0)
        return TRAV_OK;
    trav_status st = writer_slots(w, 1, err);
    if (st != TRAV_OK)
        return st;
    slot_compress(w->slots[0], w->buf, w->nbuf, w->next_first);
    if ((st = write_slots(w, 1, err)) != TRAV_OK)
        return st;
    w->nbuf = 0;
    return TRAV_OK;
}

/* Normalise the caller's header: validate, add the final newline and the
 * writer's own keys.  *full is malloc'd. */
static trav_status build_header(const char *path, const char *header, char **full, meta *m,
                                trav_error *err)
{
    size_t len = header ? strlen(header) : 0;
    if (len > TRAV_DATASET_MAX_HEADER - 256)
        return trav_error_set(err, TRAV_E_INVALID, "%s: header of %zu bytes is too long", path, len);
    char created[64] = "";
    const char *sde = getenv("SOURCE_DATE_EPOCH");
    time_t now = time(NULL);
    if (sde && *sde) {
        char *e;
        long long v = strtoll(sde, &e, 10);
        if (*e == '\0' && v >= 0)
            now = (time_t)v;
    }
    struct tm tmv;
    if (gmtime_r(&now, &tmv))
        strftime(created, sizeof created, "%Y-%m-%dT%H:%M:%SZ", &tmv);
    size_t cap = len + 2 + 64 + 64 + strlen(TRAV_VERSION_STRING);
    char *s = malloc(cap);
    if (!s)
        return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory", path);
    memcpy(s, header ? header : "", len);
    if (len && s[len - 1] != '\n')
        s[len++] = '\n';
    s[len] = '\0';
    trav_error e2;
    trav_status st = meta_parse(s, len, "dataset header", m, &e2);
    if (st != TRAV_OK) {
        free(s);
        return trav_error_set(err, st == TRAV_E_NOMEM ? st : TRAV_E_INVALID, "%s", e2.msg);
    }
    if (meta_find(m, "libtrav_version") < 0)
        len += (size_t)snprintf(s + len, cap - len, "libtrav_version=%s\n", TRAV_VERSION_STRING);
    if (meta_find(m, "created") < 0 && created[0])
        len += (size_t)snprintf(s + len, cap - len, "created=%s\n", created);
    meta_free(m);
    st = meta_parse(s, len, "dataset header", m, err);
    if (st != TRAV_OK) {
        free(s);
        return st;
    }
    *full = s;
    return TRAV_OK;
}

/* Compare this run's header with the file's; "created" may differ. */
static trav_status compare_headers(const char *path, const meta *file, const meta *now,
                                   trav_error *err)
{
    for (size_t i = 0; i < now->n; i++) {
        if (!strcmp(now->keys[i], "created"))
            continue;
        ptrdiff_t j = meta_find(file, now->keys[i]);
        if (j < 0)
            return trav_error_set(err, TRAV_E_FORMAT,
                                  "%s: cannot append: header key '%s' is new in this run (not in "
                                  "the file)", path, now->keys[i]);
        if (strcmp(file->raw[j], now->raw[i]) != 0)
            return trav_error_set(err, TRAV_E_FORMAT,
                                  "%s: cannot append: header key '%s' is '%.60s%s' in the file "
                                  "but '%.60s%s' in this run", path, now->keys[i], file->raw[j],
                                  strlen(file->raw[j]) > 60 ? "..." : "", now->raw[i],
                                  strlen(now->raw[i]) > 60 ? "..." : "");
    }
    for (size_t j = 0; j < file->n; j++)
        if (strcmp(file->keys[j], "created") != 0 && meta_find(now, file->keys[j]) < 0)
            return trav_error_set(err, TRAV_E_FORMAT,
                                  "%s: cannot append: header key '%s' is in the file but not in "
                                  "this run", path, file->keys[j]);
    return TRAV_OK;
}

static trav_status create_file(trav_dataset_writer *w, const char *text, trav_error *err)
{
    size_t tlen = strlen(text);
    size_t plen = strlen(w->path);
    char *tmp = malloc(plen + 32);
    if (!tmp)
        return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory", w->path);
    snprintf(tmp, plen + 32, "%s.tmp.%ld", w->path, (long)getpid());
    FILE *f = fopen(tmp, "w+b");
    if (!f) {
        trav_status st = trav_error_set(err, TRAV_E_IO, "%s: cannot create: %s", tmp,
                                        strerror(errno));
        free(tmp);
        return st;
    }
    unsigned char fh[FILE_HEAD_FIXED], tail[4];
    memcpy(fh, FILE_MAGIC, 4);
    put_u32(fh + 4, TRAV_DATASET_VERSION);
    put_u32(fh + 8, (uint32_t)tlen);
    uint32_t crc = trav_dataset_crc32(trav_dataset_crc32(0, fh, sizeof fh), text, tlen);
    put_u32(tail, crc);
    errno = 0;
    int ok = fwrite(fh, 1, sizeof fh, f) == sizeof fh && fwrite(text, 1, tlen, f) == tlen &&
             fwrite(tail, 1, 4, f) == 4 && fflush(f) == 0 && fsync(fileno(f)) == 0;
    int e = errno ? errno : EIO;
    if (ok && rename(tmp, w->path) != 0) {
        ok = 0;
        e = errno;
    }
    if (!ok) {
        fclose(f);
        remove(tmp);
        trav_status st = trav_error_set(err, TRAV_E_IO, "%s: cannot write the header: %s",
                                        w->path, strerror(e));
        free(tmp);
        return st;
    }
    free(tmp);
    w->f = f;
    w->good_end = FILE_HEAD_FIXED + tlen + 4;
    return TRAV_OK;
}

trav_status trav_dataset_writer_open(const char *path, const char *header, int append,
                                     trav_dataset_writer **out, trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "trav_dataset_writer_open: out is NULL");
    *out = NULL;
    if (!path || !*path)
        return trav_error_set(err, TRAV_E_INVALID, "trav_dataset_writer_open: empty path");
    trav_dataset_writer *w = calloc(1, sizeof *w);
    if (!w || !(w->path = dup_n(path, strlen(path)))) {
        free(w);
        return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory", path);
    }
    w->level = 1;
    char *text = NULL;
    meta now = {0};
    trav_status st = build_header(path, header, &text, &now, err);
    if (st == TRAV_OK)
        st = writer_scratch(w, TRAV_DATASET_CHUNK_RECORDS, err);
    if (st != TRAV_OK)
        goto done;
    FILE *probe = append ? fopen(path, "rb") : NULL;
    if (!probe) {
        st = create_file(w, text, err);
        goto done;
    }
    fclose(probe);
    /* Resume: scan the existing file, compare headers, cut the broken tail. */
    trav_dataset_reader *r;
    if ((st = trav_dataset_reader_open(path, 0, &r, err)) != TRAV_OK)
        goto done;
    st = compare_headers(path, &r->meta, &now, err);
    uint64_t valid_end = r->info.valid_end, file_bytes = r->info.file_bytes;
    w->resumed = r->info.n_records;
    w->next_first = r->n_chunks ? r->chunks[r->n_chunks - 1].first_record +
                                      r->chunks[r->n_chunks - 1].n
                                : 0;
    trav_dataset_reader_close(r);
    if (st != TRAV_OK)
        goto done;
    w->f = fopen(path, "r+b");
    if (!w->f) {
        st = trav_error_set(err, TRAV_E_IO, "%s: cannot open for appending: %s", path,
                            strerror(errno));
        goto done;
    }
    if (file_bytes > valid_end && ftruncate(fileno(w->f), (off_t)valid_end) != 0) {
        st = trav_error_set(err, TRAV_E_IO, "%s: cannot cut the broken tail: %s", path,
                            strerror(errno));
        goto done;
    }
    if (fseeko(w->f, (off_t)valid_end, SEEK_SET) != 0) {
        st = trav_error_set(err, TRAV_E_IO, "%s: cannot seek: %s", path, strerror(errno));
        goto done;
    }
    w->good_end = valid_end;
    w->count = w->resumed;
done:
    free(text);
    meta_free(&now);
    if (st != TRAV_OK) {
        writer_free(w);
        return st;
    }
    *out = w;
    return TRAV_OK;
}

static trav_status check_failed(const trav_dataset_writer *w, trav_error *err)
{
    if (!w)
        return trav_error_set(err, TRAV_E_INVALID, "dataset writer is NULL");
    if (w->failed)
        return trav_error_set(err, TRAV_E_IO, "writer failed earlier: %s", w->failmsg);
    return TRAV_OK;
}

trav_status trav_dataset_writer_set_chunk(trav_dataset_writer *w, uint32_t chunk_records,
                                          int level, trav_error *err)
{
    trav_status st = check_failed(w, err);
    if (st != TRAV_OK)
        return st;
    if (chunk_records < 1 || chunk_records > TRAV_DATASET_MAX_CHUNK_RECORDS)
        return trav_error_set(err, TRAV_E_INVALID, "chunk size %u is outside [1, %d]",
                              chunk_records, TRAV_DATASET_MAX_CHUNK_RECORDS);
    if (level < -1 || level > 9)
        return trav_error_set(err, TRAV_E_INVALID, "zlib level %d is outside [0, 9]", level);
    if ((st = write_chunk(w, err)) != TRAV_OK)
        return st;
    if (level >= 0 && level != w->level) {
        w->level = level;
        for (int t = 0; t < w->n_slots; t++)
            if (w->slots[t]->init == 1) { /* re-initialised at the new level when next used */
                deflateEnd(&w->slots[t]->zs);
                w->slots[t]->init = 0;
            }
    }
    if (chunk_records != w->chunk_records)
        return writer_scratch(w, chunk_records, err);
    return TRAV_OK;
}

trav_status trav_dataset_writer_append(trav_dataset_writer *w, const trav_dataset_record *recs,
                                       size_t n, trav_error *err)
{
    trav_status st = check_failed(w, err);
    if (st != TRAV_OK)
        return st;
    if (n && !recs)
        return trav_error_set(err, TRAV_E_INVALID, "trav_dataset_writer_append: recs is NULL");
    for (size_t i = 0; i < n; i++) {
        const double *d = &recs[i].x_m;
        for (int k = 0; k < N_DOUBLE_FIELDS; k++)
            if (!isfinite(d[k]))
                return trav_error_set(err, TRAV_E_NONFINITE,
                                      "%s: record %zu of %zu: field %s is %g (nothing of this "
                                      "batch was written)", w->path, i, n, field_names[k], d[k]);
    }
    size_t cr = w->chunk_records;
    for (size_t i = 0; i < n;) {
        if (w->nbuf == 0 && n - i >= 2 * cr) {
            /* whole chunks straight from the caller's array, several at once */
            int nt = pick_threads(w->n_threads, (n - i) / cr);
            if ((st = writer_slots(w, nt, err)) != TRAV_OK)
                return st;
            zslot **slots = w->slots;
            const trav_dataset_record *src = recs + i;
            uint64_t first = w->next_first;
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(nt) if (nt > 1)
#endif
            for (int t = 0; t < nt; t++)
                slot_compress(slots[t], src + (size_t)t * cr, cr, first + (uint64_t)t * cr);
            if ((st = write_slots(w, nt, err)) != TRAV_OK)
                return st;
            i += (size_t)nt * cr;
            w->count += (uint64_t)nt * cr;
            continue;
        }
        size_t take = cr - w->nbuf;
        if (take > n - i)
            take = n - i;
        memcpy(w->buf + w->nbuf, recs + i, take * sizeof *recs);
        w->nbuf += (uint32_t)take;
        w->count += take;
        i += take;
        if (w->nbuf == cr && (st = write_chunk(w, err)) != TRAV_OK)
            return st;
    }
    return TRAV_OK;
}

void trav_dataset_writer_set_threads(trav_dataset_writer *w, int n_threads)
{
    if (w)
        w->n_threads = n_threads > 0 ? (n_threads > TRAV_MAX_THREADS ? TRAV_MAX_THREADS : n_threads)
                                     : 0;
}

trav_status trav_dataset_writer_flush(trav_dataset_writer *w, trav_error *err)
{
    trav_status st = check_failed(w, err);
    if (st != TRAV_OK)
        return st;
    if ((st = write_chunk(w, err)) != TRAV_OK)
        return st;
    if (fsync(fileno(w->f)) != 0)
        return writer_fail(w, err, "fsync failed", errno);
    return TRAV_OK;
}

uint64_t trav_dataset_writer_count(const trav_dataset_writer *w)
{
    return w ? w->count : 0;
}

uint64_t trav_dataset_writer_resumed(const trav_dataset_writer *w)
{
    return w ? w->resumed : 0;
}

trav_status trav_dataset_writer_close(trav_dataset_writer *w, trav_error *err)
{
    if (!w)
        return TRAV_OK;
    trav_status st = w->failed ? check_failed(w, err) : trav_dataset_writer_flush(w, err);
    if (w->f) {
        FILE *f = w->f;
        w->f = NULL;
        if (fclose(f) != 0 && st == TRAV_OK)
            st = trav_error_set(err, TRAV_E_IO, "%s: close failed: %s", w->path, strerror(errno));
    }
    writer_free(w);
    return st;
}
