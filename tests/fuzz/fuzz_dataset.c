/* Fuzz the .trd dataset files (include/trav/dataset.h):
 *   1. the reader on the input as a file: trav_dataset_reader_open (lenient
 *      and strict), info, damage list and text, every record, the header
 *      entries; then again on a copy whose CRCs the harness has repaired
 *      (file header, and each chunk's header, payload and raw CRC where the
 *      chunk inflates), so mutations get past the checksums into the
 *      chunk and header parsing;
 *   2. a writer round trip: records and a header value made from the
 *      input's bytes are written with trav_dataset_writer_* (the input picks
 *      the chunk size and zlib level), read back, and must come back exactly
 *      (bit for bit, and the value through the header's escaping). */
#include "fuzz.h"

#include <trav/dataset.h>

#include <math.h>
#include <zlib.h>

#define BATCH 1024

static void read_all(const char *fn, unsigned flags)
{
    trav_dataset_reader *r = NULL;
    trav_error err;
    if (trav_dataset_reader_open(fn, flags, &r, &err) != TRAV_OK) return;
    trav_dataset_info info;
    trav_dataset_reader_get_info(r, &info);
    uint64_t n = trav_dataset_reader_count(r);
    FUZZ_CHECK(n == info.n_records, "count %llu, info %llu", (unsigned long long)n,
               (unsigned long long)info.n_records);
    for (uint64_t i = 0; i < info.n_damage; i++) {
        trav_dataset_damage d;
        FUZZ_CHECK(trav_dataset_reader_damage(r, i, &d) == TRAV_OK, "damage %llu",
                   (unsigned long long)i);
    }
    trav_dataset_damage d;
    FUZZ_CHECK(trav_dataset_reader_damage(r, info.n_damage, &d) == TRAV_E_RANGE, "damage past end");
    (void)strlen(trav_dataset_reader_damage_text(r));
    (void)strlen(trav_dataset_reader_header(r));
    size_t nm = trav_dataset_reader_meta_count(r);
    for (size_t i = 0; i < nm; i++) {
        const char *k, *v;
        FUZZ_CHECK(trav_dataset_reader_meta_at(r, i, &k, &v) == TRAV_OK, "meta %zu", i);
        FUZZ_CHECK(trav_dataset_reader_meta(r, k) != NULL, "meta '%s' not found by key", k);
    }
    (void)trav_dataset_reader_meta(r, "vehicle");
    static trav_dataset_record recs[BATCH];
    for (uint64_t i = 0; i < n; i += BATCH) {
        size_t m = n - i < BATCH ? (size_t)(n - i) : BATCH;
        if (trav_dataset_reader_read(r, i, m, recs, &err) != TRAV_OK) break;
    }
    FUZZ_CHECK(trav_dataset_reader_read(r, n, 1, recs, &err) == TRAV_E_RANGE, "read past end");
    trav_dataset_reader_close(r);
}

/* Recompute the CRCs a mutation broke: the file header's, then chunk by
 * chunk (each where the previous one ends, as the writer lays them) the
 * payload's, the raw records' (when the payload inflates to n * 128 bytes)
 * and the chunk header's.  Returns 1 when something changed. */
static int repair(unsigned char *b, size_t size)
{
    int changed = 0;
    if (size < 16 || memcmp(b, "TRD1", 4) != 0) return 0;
    uint32_t tlen = fuzz_get_u32(b + 8);
    if ((uint64_t)tlen + 16 > size) return 0;
    uint32_t c = trav_crc32(0, b, 12 + tlen);
    if (fuzz_get_u32(b + 12 + tlen) != c) fuzz_put_u32(b + 12 + tlen, c), changed = 1;
    size_t p = 16 + (size_t)tlen;
    static unsigned char raw[16 * 65536 + 1];
    while (p + 32 <= size && !memcmp(b + p, "TRDC", 4)) {
        uint32_t n = fuzz_get_u32(b + p + 4), plen = fuzz_get_u32(b + p + 8);
        if (plen > size - p - 32) break;
        const unsigned char *pay = b + p + 32;
        c = trav_crc32(0, pay, plen);
        if (fuzz_get_u32(b + p + 16) != c) fuzz_put_u32(b + p + 16, c), changed = 1;
        uLongf rl = sizeof raw;
        if (n > 0 && (uint64_t)n * 128 < sizeof raw && uncompress(raw, &rl, pay, plen) == Z_OK &&
            rl == (uLongf)n * 128) {
            c = trav_crc32(0, raw, rl);
            if (fuzz_get_u32(b + p + 12) != c) fuzz_put_u32(b + p + 12, c), changed = 1;
        }
        c = trav_crc32(0, b + p, 28);
        if (fuzz_get_u32(b + p + 28) != c) fuzz_put_u32(b + p + 28, c), changed = 1;
        p += 32 + (size_t)plen;
    }
    return changed;
}

/* A finite double from 8 input bytes (non-finite ones are refused by the
 * writer: mapped to their mantissa, sign kept). */
static double finite_of(const unsigned char *p)
{
    double v;
    memcpy(&v, p, 8);
    if (!isfinite(v)) {
        uint64_t u;
        memcpy(&u, &v, 8);
        u &= 0x800fffffffffffffull;
        memcpy(&v, &u, 8);
    }
    return v;
}

/* Strict UTF-8 (what the header accepts, as Python decodes), written
 * independently of lib/dataset.c: each sequence decoded to its code point,
 * which must need that many bytes and be no surrogate nor above U+10FFFF. */
static int utf8_valid(const unsigned char *s)
{
    while (*s) {
        unsigned c = *s, n = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
        if (!n) return 0;
        uint32_t cp = n == 1 ? c : c & (0x7f >> n);
        for (unsigned k = 1; k < n; k++) {
            if ((s[k] & 0xc0) != 0x80) return 0;
            cp = cp << 6 | (s[k] & 0x3f);
        }
        static const uint32_t least[5] = {0, 0, 0x80, 0x800, 0x10000};
        if (cp < least[n] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return 0;
        s += n;
    }
    return 1;
}

static void round_trip(const uint8_t *data, size_t size)
{
    if (size < 4) return;
    uint32_t chunk = 1 + data[0] % 7;
    int level = data[1] % 10;
    /* the header value: up to 64 input bytes, cut at a NUL */
    size_t vlen = size - 2 < 64 ? size - 2 : 64;
    char value[65];
    memcpy(value, data + 2, vlen);
    value[vlen] = 0;
    size_t esc_n = trav_dataset_escape(value, NULL, 0);
    char *header = malloc(esc_n + 64);
    if (!header) abort();
    memcpy(header, "note=", 5);
    FUZZ_CHECK(trav_dataset_escape(value, header + 5, esc_n + 1) == esc_n, "escape length");
    memcpy(header + 5 + esc_n, "\nseed=7\n", 9);
    /* the records: 128 bytes each from the rest of the input */
    const uint8_t *rp = data + 2 + vlen;
    size_t rest = size - 2 - vlen, n = rest / 128;
    if (n > 40) n = 40;
    trav_dataset_record recs[40], back[40];
    for (size_t k = 0; k < n; k++) {
        const unsigned char *q = rp + 128 * k;
        double *d = &recs[k].x_m;
        for (int f = 0; f < 12; f++) d[f] = finite_of(q + 8 * f);
        memcpy(&recs[k].vehicle_id, q + 96, 8);
        memcpy(&recs[k].spawn_id, q + 104, 8);
        memcpy(&recs[k].end_reason, q + 112, 8);
        memcpy(&recs[k].flags, q + 120, 8);
    }
    char fn[300];
    fuzz_path(fn, sizeof fn, "rt.trd");
    trav_dataset_writer *w;
    trav_error err;
    trav_status st = trav_dataset_writer_open(fn, header, 0, &w, &err);
    int utf8 = utf8_valid((const unsigned char *)value);
    FUZZ_CHECK((st == TRAV_OK) == utf8, "writer_open of a%s UTF-8 value: %s", utf8 ? "" : " non",
               st == TRAV_OK ? "accepted" : err.msg);
    if (st != TRAV_OK) {
        free(header);
        return;
    }
    FUZZ_CHECK(trav_dataset_writer_set_chunk(w, chunk, level, &err) == TRAV_OK, "set_chunk: %s",
               err.msg);
    trav_dataset_writer_set_threads(w, 1);
    /* in two appends, to cross a chunk boundary inside one */
    size_t half = n / 2;
    FUZZ_CHECK(trav_dataset_writer_append(w, recs, half, &err) == TRAV_OK, "append: %s", err.msg);
    FUZZ_CHECK(trav_dataset_writer_append(w, recs + half, n - half, &err) == TRAV_OK, "append: %s",
               err.msg);
    FUZZ_CHECK(trav_dataset_writer_count(w) == n, "writer count");
    FUZZ_CHECK(trav_dataset_writer_close(w, &err) == TRAV_OK, "close: %s", err.msg);

    trav_dataset_reader *r;
    st = trav_dataset_reader_open(fn, TRAV_DATASET_STRICT, &r, &err);
    FUZZ_CHECK(st == TRAV_OK, "reading back: %s", err.msg);
    FUZZ_CHECK(trav_dataset_reader_count(r) == n, "read back %llu records of %zu",
               (unsigned long long)trav_dataset_reader_count(r), n);
    if (n) {
        FUZZ_CHECK(trav_dataset_reader_read(r, 0, n, back, &err) == TRAV_OK, "read: %s", err.msg);
        FUZZ_CHECK(!memcmp(recs, back, n * sizeof *recs), "records differ after the round trip");
    }
    const char *v = trav_dataset_reader_meta(r, "note");
    FUZZ_CHECK(v && !strcmp(v, value), "header value '%s' came back as '%s'", value, v ? v : "(none)");
    v = trav_dataset_reader_meta(r, "seed");
    FUZZ_CHECK(v && !strcmp(v, "7"), "seed");
    trav_dataset_info info;
    trav_dataset_reader_get_info(r, &info);
    FUZZ_CHECK(info.n_damage == 0 && !info.truncated, "damage in a fresh file");
    trav_dataset_reader_close(r);
    free(header);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 262144) return 0;
    char fn[300];
    fuzz_path(fn, sizeof fn, "in.trd");
    fuzz_write_file(fn, data, size);
    read_all(fn, 0);
    read_all(fn, TRAV_DATASET_STRICT);
    unsigned char *copy = malloc(size ? size : 1);
    if (!copy) abort();
    if (size) memcpy(copy, data, size);
    if (repair(copy, size)) {
        fuzz_write_file(fn, copy, size);
        read_all(fn, 0);
        read_all(fn, TRAV_DATASET_STRICT);
    }
    free(copy);
    round_trip(data, size);
    return 0;
}
