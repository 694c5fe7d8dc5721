/* Dataset reader: scans the chunks of a .trd file (recovering what a damaged
 * file still holds) and decodes records on demand.  docs/dataset.md. */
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
        chunk_ent *p = trav__realloc(r->chunks, nc * sizeof *p);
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
        trav_dataset_damage *p = trav__realloc(r->damage, nc * sizeof *p);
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
    if (trav_crc32(0, h, 28) != get_u32(h + 28))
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
    unsigned char *buf = trav__malloc(BLK + CHUNK_HEAD);
    if (!buf)
        return -1;
    *found = 0;
    uint64_t pos = from;
    while (pos + CHUNK_HEAD <= size) {
        size_t want = (size_t)((size - pos) < (uint64_t)BLK + CHUNK_HEAD ? (size - pos)
                                                                        : (uint64_t)BLK + CHUNK_HEAD);
        if (trav__ds_read_at(r->f, pos, buf, want) != 0) {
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
        if (trav__ds_read_at(r->f, pos, h, CHUNK_HEAD) != 0)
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
            unsigned char *p = trav__realloc(r->comp, c.payload_len);
            if (!p)
                goto nomem;
            r->comp = p;
            r->comp_cap = c.payload_len;
        }
        if (trav__ds_read_at(r->f, pos + CHUNK_HEAD, r->comp, c.payload_len) != 0)
            return trav_error_set(err, TRAV_E_IO, "%s: read error at byte %llu", path,
                                  (unsigned long long)(pos + CHUNK_HEAD));
        if (trav_crc32(0, r->comp, c.payload_len) != pcrc) {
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
    r->damage_text = trav__malloc(cap);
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
    trav_dataset_reader *r = trav__calloc(1, sizeof *r);
    if (!r || !(r->path = trav__ds_dup_n(path, strlen(path)))) {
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
    if (trav__ds_file_size(r->f, &r->info.file_bytes) != 0) {
        st = trav_error_set(err, TRAV_E_IO, "%s: cannot seek: %s", path, strerror(errno));
        goto fail;
    }
    unsigned char fh[FILE_HEAD_FIXED];
    uint64_t size = r->info.file_bytes;
    if (size < 4 || trav__ds_read_at(r->f, 0, fh, size < FILE_HEAD_FIXED ? (size_t)size : FILE_HEAD_FIXED)) {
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
    r->header = trav__malloc((size_t)tlen + 5);
    if (!r->header) {
        st = trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory", path);
        goto fail;
    }
    if (trav__ds_read_at(r->f, FILE_HEAD_FIXED, r->header, (size_t)tlen + 4)) {
        st = trav_error_set(err, TRAV_E_IO, "%s: read error in the header", path);
        goto fail;
    }
    uint32_t stored = get_u32((unsigned char *)r->header + tlen);
    uint32_t crc = trav_crc32(0, fh, FILE_HEAD_FIXED);
    crc = trav_crc32(crc, r->header, tlen);
    if (crc != stored) {
        st = trav_error_set(err, TRAV_E_CHECKSUM,
                            "%s: header CRC mismatch (stored %08x, computed %08x): the header is "
                            "corrupt", path, stored, crc);
        goto fail;
    }
    r->header[tlen] = '\0';
    if ((st = trav__ds_meta_parse(r->header, tlen, path, &r->meta, err)) != TRAV_OK)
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
    trav__ds_slots_free(r->slots, r->n_slots);
    trav__ds_meta_free(&r->meta);
    free(r->path);
    free(r->header);
    free(r->chunks);
    free(r->damage);
    free(r->damage_text);
    free(r->comp);
    free(r->cache);
    free(r);
}

void trav_dataset_reader_get_info(const trav_dataset_reader *r, trav_dataset_info *out)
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
    ptrdiff_t i = trav__ds_meta_find(&r->meta, key);
    return i >= 0 ? r->meta.values[i] : NULL;
}

void trav__ds_reader_resume_point(const trav_dataset_reader *r, const meta **m, uint64_t *next_first)
{
    *m = &r->meta;
    *next_first = r->n_chunks ? r->chunks[r->n_chunks - 1].first_record + r->chunks[r->n_chunks - 1].n : 0;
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
    int nt = trav__ds_pick_threads(r->n_threads, nc);
    if (trav__ds_slots_reserve(&r->slots, &r->n_slots, nt))
        return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory", r->path);
    for (int t = 0; t < nt; t++)
        if (trav__ds_slot_prepare(r->slots[t], 2, 0, r->max_payload))
            return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory for zlib", r->path);
    for (size_t done = 0; done < nc; done += (size_t)nt) {
        int batch = (int)(nc - done < (size_t)nt ? nc - done : (size_t)nt);
        for (int t = 0; t < batch; t++) {
            const chunk_ent *c = &r->chunks[ci + done + (size_t)t];
            zslot *s = r->slots[t];
            if (trav__ds_read_at(r->f, c->offset + CHUNK_HEAD, s->buf, c->payload_len) != 0)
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
            trav__ds_slot_decompress(slots[t], chunks[t].n, chunks[t].raw_crc,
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
                r->cache = trav__malloc((size_t)TRAV_DATASET_MAX_CHUNK_RECORDS * sizeof *r->cache);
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

