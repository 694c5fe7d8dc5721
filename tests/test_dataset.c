/* Tests of the .trd dataset writer and reader: round trips, the byte layout,
 * header metadata, append/resume, and every kind of bad or damaged file. */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L /* mkdtemp, truncate, setenv (the Makefile builds tests without it) */
#endif
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "trav/dataset.h"

static char g_dir[256];

static int group_setup(void **state)
{
    (void)state;
    snprintf(g_dir, sizeof g_dir, "/tmp/test_dataset.XXXXXX");
    return mkdtemp(g_dir) ? 0 : -1;
}

static int group_teardown(void **state)
{
    (void)state;
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", g_dir);
    return system(cmd) == 0 ? 0 : -1;
}

static const char *tpath(const char *name)
{
    static char buf[4][512];
    static int k;
    k = (k + 1) & 3;
    snprintf(buf[k], sizeof buf[k], "%s/%s", g_dir, name);
    return buf[k];
}

/* Deterministic pseudo-random record i. */
static trav_dataset_record make_rec(uint64_t i)
{
    trav_dataset_record r;
    uint64_t s = i * 0x9E3779B97F4A7C15ull + 12345;
    double u[12];
    for (int k = 0; k < 12; k++) {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        u[k] = (double)(s >> 11) / 9007199254740992.0;
    }
    r.x_m = 50.0 * u[0];
    r.y_m = 50.0 * u[1];
    r.heading_rad = 6.283185307179586 * u[2] - 3.141592653589793;
    r.speed_mps = 0.07 + 2.62 * u[3];
    r.L = u[4];
    r.E = u[5];
    r.A = u[6];
    r.d_tau_m = 3.0 * u[7];
    r.work_j = 1e5 * u[8];
    r.a_peak_mps2 = 20.0 * u[9];
    r.t_s = (double)(i % 400) * 0.05;
    r.sim_time_s = (double)i * 0.05;
    r.vehicle_id = (int64_t)(i % 20);
    r.spawn_id = (int64_t)(i / 97);
    r.end_reason = (int64_t)(i % 6);
    r.flags = 0;
    return r;
}

static void write_file(const char *path, const char *header, uint64_t first, uint64_t n,
                       uint32_t chunk)
{
    trav_error err;
    trav_dataset_writer *w;
    assert_int_equal(trav_dataset_writer_open(path, header, 0, &w, &err), TRAV_OK);
    assert_int_equal(trav_dataset_writer_set_chunk(w, chunk, -1, &err), TRAV_OK);
    trav_dataset_record buf[333];
    for (uint64_t i = 0; i < n;) {
        size_t k = 0;
        while (k < 333 && i < n)
            buf[k++] = make_rec(first + i++);
        assert_int_equal(trav_dataset_writer_append(w, buf, k, &err), TRAV_OK);
    }
    assert_int_equal(trav_dataset_writer_count(w), n);
    assert_int_equal(trav_dataset_writer_close(w, &err), TRAV_OK);
}

/* Check that r's records are make_rec(idx[k]) for k = 0..n-1 (idx NULL: first+k). */
static void check_records(trav_dataset_reader *r, uint64_t first, uint64_t n)
{
    trav_error err;
    assert_int_equal(trav_dataset_reader_count(r), n);
    trav_dataset_record *all = malloc((n ? n : 1) * sizeof *all);
    assert_non_null(all);
    assert_int_equal(trav_dataset_reader_read(r, 0, n, all, &err), TRAV_OK);
    for (uint64_t i = 0; i < n; i++) {
        trav_dataset_record e = make_rec(first + i);
        if (memcmp(&e, &all[i], sizeof e) != 0) {
            const double *a = (const double *)&e, *b = (const double *)&all[i];
            for (size_t f = 0; f < sizeof e / 8; f++)
                if (memcmp(a + f, b + f, 8))
                    fprintf(stderr, "  field %zu: %.17g written, %.17g read\n", f, a[f], b[f]);
            fail_msg("record %llu differs", (unsigned long long)i);
        }
    }
    free(all);
}

static long fsize(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 ? (long)st.st_size : -1;
}

static void flip_byte(const char *path, long off, unsigned char mask)
{
    FILE *f = fopen(path, "r+b");
    assert_non_null(f);
    fseek(f, off, SEEK_SET);
    int c = fgetc(f);
    assert_true(c != EOF);
    fseek(f, off, SEEK_SET);
    fputc(c ^ mask, f);
    fclose(f);
}

static void cut_file(const char *path, long size)
{
    assert_int_equal(truncate(path, size), 0);
}

static void copy_file(const char *from, const char *to)
{
    FILE *a = fopen(from, "rb"), *b = fopen(to, "wb");
    assert_non_null(a);
    assert_non_null(b);
    char buf[65536];
    size_t k;
    while ((k = fread(buf, 1, sizeof buf, a)) > 0)
        assert_int_equal(fwrite(buf, 1, k, b), k);
    fclose(a);
    fclose(b);
}

/* Byte offset of chunk number ci (0-based) of an intact file. */
static long chunk_offset(const char *path, int ci)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    unsigned char h[32];
    assert_int_equal(fread(h, 1, 12, f), 12);
    long off = 12 + (long)(h[8] | h[9] << 8 | h[10] << 16 | (long)h[11] << 24) + 4;
    for (int k = 0; k < ci; k++) {
        fseek(f, off, SEEK_SET);
        assert_int_equal(fread(h, 1, 32, f), 32);
        assert_memory_equal(h, "TRDC", 4);
        off += 32 + (long)(h[8] | h[9] << 8 | h[10] << 16 | (long)h[11] << 24);
    }
    fclose(f);
    return off;
}

/* ---- tests -------------------------------------------------------------- */

static void test_layout(void **state)
{
    (void)state;
    assert_int_equal(sizeof(trav_dataset_record), 128);
    assert_string_equal(trav_dataset_field_name(0), "x");
    assert_string_equal(trav_dataset_field_name(4), "L");
    assert_string_equal(trav_dataset_field_name(15), "flags");
    assert_null(trav_dataset_field_name(16));
    assert_null(trav_dataset_field_name(-1));
    assert_string_equal(trav_dataset_end_reason_name(TRAV_END_STUCK), "stuck");
    assert_string_equal(trav_dataset_end_reason_name(99), "unknown");
    assert_int_equal(trav_crc32(0, "123456789", 9), 0xCBF43926u);
}

static void test_roundtrip(void **state)
{
    (void)state;
    const char *p = tpath("rt.trd");
    write_file(p, "terrain=t.tif\nseed=7\ncreated=2024-01-01T00:00:00Z", 0, 20000, 1000);
    trav_error err;
    trav_dataset_reader *r;
    assert_int_equal(trav_dataset_reader_open(p, TRAV_DATASET_STRICT, &r, &err), TRAV_OK);
    trav_dataset_info info;
    trav_dataset_reader_get_info(r, &info);
    assert_int_equal(info.version, 1);
    assert_int_equal(info.n_chunks, 20);
    assert_int_equal(info.n_damage, 0);
    assert_int_equal(info.truncated, 0);
    assert_int_equal(info.valid_end, (uint64_t)fsize(p));
    assert_string_equal(trav_dataset_reader_damage_text(r), "");
    check_records(r, 0, 20000);
    /* random access across chunk boundaries, reusing the cache */
    trav_dataset_record rec[5];
    uint64_t starts[] = {0, 998, 999, 1000, 19995, 7321, 7322};
    for (size_t s = 0; s < sizeof starts / sizeof *starts; s++) {
        assert_int_equal(trav_dataset_reader_read(r, starts[s], 5, rec, &err), TRAV_OK);
        for (int k = 0; k < 5; k++) {
            trav_dataset_record e = make_rec(starts[s] + (uint64_t)k);
            assert_memory_equal(&e, &rec[k], sizeof e);
        }
    }
    assert_int_equal(trav_dataset_reader_read(r, 19996, 5, rec, &err), TRAV_E_RANGE);
    assert_int_equal(trav_dataset_reader_read(r, UINT64_MAX, 1, rec, &err), TRAV_E_RANGE);
    assert_int_equal(trav_dataset_reader_read(r, 20000, 0, rec, &err), TRAV_OK);
    /* metadata */
    assert_string_equal(trav_dataset_reader_meta(r, "seed"), "7");
    assert_string_equal(trav_dataset_reader_meta(r, "terrain"), "t.tif");
    assert_string_equal(trav_dataset_reader_meta(r, "libtrav_version"), trav_version());
    assert_string_equal(trav_dataset_reader_meta(r, "created"), "2024-01-01T00:00:00Z");
    assert_null(trav_dataset_reader_meta(r, "nope"));
    assert_int_equal(trav_dataset_reader_meta_count(r), 4);
    const char *k, *v;
    assert_int_equal(trav_dataset_reader_meta_at(r, 0, &k, &v), TRAV_OK);
    assert_string_equal(k, "terrain");
    assert_int_equal(trav_dataset_reader_meta_at(r, 4, &k, &v), TRAV_E_RANGE);
    assert_non_null(strstr(trav_dataset_reader_header(r), "seed=7\n"));
    trav_dataset_reader_close(r);
    trav_dataset_reader_close(NULL);
    assert_int_equal(trav_dataset_writer_close(NULL, NULL), TRAV_OK);
}

/* The bytes on disk follow docs/dataset.md, independent of the host. */
static void test_byte_layout(void **state)
{
    (void)state;
    const char *p = tpath("bytes.trd");
    trav_error err;
    trav_dataset_writer *w;
    assert_int_equal(trav_dataset_writer_open(p, "a=1\ncreated=x", 0, &w, &err), TRAV_OK);
    trav_dataset_record rec[2];
    memset(rec, 0, sizeof rec);
    rec[0].x_m = 1.0;       /* 0x3ff0000000000000 */
    rec[1].x_m = -2.0;      /* 0xc000000000000000 */
    rec[1].spawn_id = 0x0102030405060708;
    assert_int_equal(trav_dataset_writer_append(w, rec, 2, &err), TRAV_OK);
    assert_int_equal(trav_dataset_writer_close(w, &err), TRAV_OK);

    FILE *f = fopen(p, "rb");
    unsigned char buf[4096];
    size_t n = fread(buf, 1, sizeof buf, f);
    fclose(f);
    const char *text = "a=1\ncreated=x\nlibtrav_version=" TRAV_VERSION_STRING "\n";
    size_t tl = strlen(text);
    assert_memory_equal(buf, "TRD1", 4);
    assert_int_equal(buf[4] | buf[5] << 8, 1);
    assert_int_equal(buf[8] | buf[9] << 8, tl);
    assert_memory_equal(buf + 12, text, tl);
    uint32_t crc = (uint32_t)crc32(0, buf, (uInt)(12 + tl));
    assert_int_equal(buf[12 + tl] | buf[13 + tl] << 8 | buf[14 + tl] << 16 |
                         (uint32_t)buf[15 + tl] << 24, crc);
    unsigned char *c = buf + 16 + tl;
    assert_memory_equal(c, "TRDC", 4);
    assert_int_equal(c[4], 2);
    uint32_t plen = c[8] | c[9] << 8 | c[10] << 16 | (uint32_t)c[11] << 24;
    assert_int_equal(n, 16 + tl + 32 + plen);
    unsigned char raw[256];
    uLongf rl = sizeof raw;
    assert_int_equal(uncompress(raw, &rl, c + 32, plen), Z_OK);
    assert_int_equal(rl, 256);
    /* column 0 (x), byte plane 7 holds the top bytes of both records */
    assert_int_equal(raw[7 * 2 + 0], 0x3f);
    assert_int_equal(raw[7 * 2 + 1], 0xc0);
    assert_int_equal(raw[6 * 2 + 0], 0xf0);
    /* column 13 (spawn_id), byte plane b of record 1 = 8 - b */
    for (int b = 0; b < 8; b++)
        assert_int_equal(raw[(13 * 8 + b) * 2 + 1], 8 - b);
    assert_int_equal((uint32_t)crc32(0, raw, 256),
                     c[12] | c[13] << 8 | c[14] << 16 | (uint32_t)c[15] << 24);
}

static void test_escape(void **state)
{
    (void)state;
    const char *vehicle = "# forwarder\n[body]\nmass = 16950\t; kg\r\npath=C:\\x\\y\x01\x7f end=";
    char esc[512], back[512];
    size_t n = trav_dataset_escape(vehicle, esc, sizeof esc);
    assert_int_equal(n, strlen(esc));
    assert_null(strchr(esc, '\n'));
    assert_null(strchr(esc, '\t'));
    assert_non_null(strstr(esc, "\\x01"));
    assert_non_null(strstr(esc, "\\x7f"));
    assert_non_null(strstr(esc, "C:\\\\x\\\\y"));
    trav_dataset_unescape(esc, back, sizeof back);
    assert_string_equal(back, vehicle);
    /* size query and truncation like snprintf */
    char small[8];
    assert_int_equal(trav_dataset_escape(vehicle, small, sizeof small), n);
    assert_int_equal(strlen(small), 7);
    assert_int_equal(trav_dataset_escape(vehicle, NULL, 0), n);
    /* broken escapes pass through */
    trav_dataset_unescape("a\\qb\\x0z\\", back, sizeof back);
    assert_string_equal(back, "a\\qb\\x0z\\");

    /* a whole vehicle file survives a dataset header */
    const char *p = tpath("esc.trd");
    char header[700];
    snprintf(header, sizeof header, "vehicle=%s\nvehicle_crc32=1234\n", esc);
    write_file(p, header, 0, 10, 100);
    trav_error err;
    trav_dataset_reader *r;
    assert_int_equal(trav_dataset_reader_open(p, 0, &r, &err), TRAV_OK);
    assert_string_equal(trav_dataset_reader_meta(r, "vehicle"), vehicle);
    trav_dataset_reader_close(r);
}

static void test_bad_header_text(void **state)
{
    (void)state;
    const char *p = tpath("badhdr.trd");
    const char *bad[] = {"seed=1\nnoequals\n", "=value\n", "bad key=1\n", "a=1\na=2\n",
                         "a=tab\there\n", "ok=1\n\n",
                         /* not UTF-8 (the Python reader refuses these too): Latin-1, a
                          * broken sequence, an overlong '/', a surrogate */
                         "terrain=H\xe4meenlinna.tif\n", "a=\xc3\x28\n", "a=\xc0\xaf\n",
                         "a=\xed\xa0\x80\n"};
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        trav_error err;
        trav_dataset_writer *w = (void *)1;
        assert_int_equal(trav_dataset_writer_open(p, bad[i], 0, &w, &err), TRAV_E_INVALID);
        assert_null(w);
        assert_true(strlen(err.msg) > 10);
    }
    trav_error err;
    trav_dataset_writer *w;
    assert_int_equal(trav_dataset_writer_open(p, "a=1\na=2\n", 0, &w, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "'a' appears twice"));
    assert_int_equal(fsize(p), -1); /* nothing created */
    assert_int_equal(trav_dataset_writer_open(p, "a=\xff\n", 0, &w, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "is not UTF-8 (byte 0xff at column 3)"));
    /* UTF-8 is fine: a Finnish place name, a CJK one, an emoji */
    assert_int_equal(trav_dataset_writer_open(p, "terrain=H\xc3\xa4meenlinna \xe5\x8c\x97 "
                                                 "\xf0\x9f\x8c\xb2.tif\n", 0, &w, &err), TRAV_OK);
    assert_int_equal(trav_dataset_writer_close(w, &err), TRAV_OK);
    remove(p);
    /* NULL and empty headers are fine */
    assert_int_equal(trav_dataset_writer_open(p, NULL, 0, &w, &err), TRAV_OK);
    assert_int_equal(trav_dataset_writer_close(w, &err), TRAV_OK);
    assert_int_equal(trav_dataset_writer_open(p, "", 0, &w, &err), TRAV_OK);
    assert_int_equal(trav_dataset_writer_close(w, &err), TRAV_OK);
    trav_dataset_reader *r;
    assert_int_equal(trav_dataset_reader_open(p, TRAV_DATASET_STRICT, &r, &err), TRAV_OK);
    assert_int_equal(trav_dataset_reader_count(r), 0);
    assert_int_equal(trav_dataset_reader_meta_count(r), 2);
    trav_dataset_reader_close(r);
}

static void test_writer_errors(void **state)
{
    (void)state;
    trav_error err;
    trav_dataset_writer *w;
    assert_int_equal(trav_dataset_writer_open("/nonexistent-dir/x.trd", "a=1", 0, &w, &err),
                     TRAV_E_IO);
    assert_non_null(strstr(err.msg, "/nonexistent-dir/x.trd"));
    assert_int_equal(trav_dataset_writer_open("", "a=1", 0, &w, &err), TRAV_E_INVALID);
    assert_int_equal(trav_dataset_writer_open("x", "a=1", 0, NULL, &err), TRAV_E_INVALID);

    const char *p = tpath("nan.trd");
    assert_int_equal(trav_dataset_writer_open(p, "a=1", 0, &w, &err), TRAV_OK);
    trav_dataset_record rec[3] = {make_rec(0), make_rec(1), make_rec(2)};
    rec[2].E = NAN;
    assert_int_equal(trav_dataset_writer_append(w, rec, 3, &err), TRAV_E_NONFINITE);
    assert_non_null(strstr(err.msg, "field E"));
    assert_non_null(strstr(err.msg, "record 2"));
    assert_int_equal(trav_dataset_writer_count(w), 0);
    rec[2].E = INFINITY;
    assert_int_equal(trav_dataset_writer_append(w, rec, 3, &err), TRAV_E_NONFINITE);
    assert_int_equal(trav_dataset_writer_append(w, rec, 2, &err), TRAV_OK);
    assert_int_equal(trav_dataset_writer_append(w, NULL, 2, &err), TRAV_E_INVALID);
    assert_int_equal(trav_dataset_writer_set_chunk(w, 0, -1, &err), TRAV_E_INVALID);
    assert_int_equal(trav_dataset_writer_set_chunk(w, 70000, -1, &err), TRAV_E_INVALID);
    assert_int_equal(trav_dataset_writer_set_chunk(w, 100, 10, &err), TRAV_E_INVALID);
    assert_int_equal(trav_dataset_writer_set_chunk(w, 100, 9, &err), TRAV_OK);
    assert_int_equal(trav_dataset_writer_count(w), 2);
    assert_int_equal(trav_dataset_writer_close(w, &err), TRAV_OK);
    trav_dataset_reader *r;
    assert_int_equal(trav_dataset_reader_open(p, TRAV_DATASET_STRICT, &r, &err), TRAV_OK);
    check_records(r, 0, 2);
    trav_dataset_reader_close(r);
}

static void expect_open_error(const char *path, int status, const char *needle)
{
    trav_error err;
    trav_dataset_reader *r = (void *)1;
    int st = trav_dataset_reader_open(path, 0, &r, &err);
    if (st != status || !strstr(err.msg, needle))
        fail_msg("open %s: got %s '%s', expected %s '%s'", path, trav_status_name(st), err.msg,
                 trav_status_name(status), needle);
    assert_null(r);
}

static void test_bad_files(void **state)
{
    (void)state;
    const char *good = tpath("good.trd");
    write_file(good, "seed=1", 0, 3000, 1000);
    const char *p = tpath("bad.trd");

    expect_open_error(tpath("missing.trd"), TRAV_E_IO, "cannot open");

    FILE *f = fopen(p, "wb");
    fclose(f);
    expect_open_error(p, TRAV_E_FORMAT, "empty file");

    f = fopen(p, "wb");
    fputs("x,y,L\n1,2,3\n", f);
    fclose(f);
    expect_open_error(p, TRAV_E_FORMAT, "wrong magic");

    copy_file(good, p);
    flip_byte(p, 4, 0x02); /* version 1 -> 3 */
    expect_open_error(p, TRAV_E_VERSION, "unsupported dataset version 3");

    copy_file(good, p);
    flip_byte(p, 13, 0x01); /* a header text byte */
    expect_open_error(p, TRAV_E_CHECKSUM, "header CRC mismatch");

    copy_file(good, p);
    flip_byte(p, 11, 0x40); /* header length -> huge */
    expect_open_error(p, TRAV_E_FORMAT, "exceeds the limit");

    copy_file(good, p);
    cut_file(p, 9);
    expect_open_error(p, TRAV_E_FORMAT, "truncated header");
    copy_file(good, p);
    cut_file(p, 20);
    expect_open_error(p, TRAV_E_FORMAT, "truncated header");
}

static void test_truncated(void **state)
{
    (void)state;
    const char *good = tpath("tr_good.trd");
    write_file(good, "seed=1", 0, 3500, 1000);
    long c3 = chunk_offset(good, 3), size = fsize(good);
    const char *p = tpath("tr.trd");
    trav_error err;
    trav_dataset_reader *r;
    /* cut inside the last chunk's payload, inside a chunk header, right at a chunk end */
    long cuts[] = {size - 1, c3 + 100, c3 + 10, c3};
    uint64_t lost[] = {500, 500, 0, 0};
    for (int k = 0; k < 4; k++) {
        copy_file(good, p);
        cut_file(p, cuts[k]);
        assert_int_equal(trav_dataset_reader_open(p, 0, &r, &err), TRAV_OK);
        trav_dataset_info info;
        trav_dataset_reader_get_info(r, &info);
        assert_int_equal(info.n_chunks, 3);
        assert_int_equal(info.truncated, k < 3);
        assert_int_equal(info.n_damage, k < 3 ? 1 : 0);
        assert_int_equal(info.records_lost, lost[k]);
        assert_int_equal(info.valid_end, (uint64_t)c3);
        check_records(r, 0, 3000);
        if (k < 3) {
            trav_dataset_damage d;
            assert_int_equal(trav_dataset_reader_damage(r, 0, &d), TRAV_OK);
            assert_int_equal(d.kind, TRAV_DAMAGE_TRUNCATED);
            assert_int_equal(d.offset, (uint64_t)c3);
            assert_int_equal(d.bytes, (uint64_t)(cuts[k] - c3));
            assert_non_null(strstr(trav_dataset_reader_damage_text(r), "truncated"));
            assert_int_equal(trav_dataset_reader_damage(r, 1, &d), TRAV_E_RANGE);
        }
        trav_dataset_reader_close(r);
        if (k < 3) {
            r = (void *)1;
            assert_int_equal(trav_dataset_reader_open(p, TRAV_DATASET_STRICT, &r, &err),
                             TRAV_E_FORMAT);
            assert_non_null(strstr(err.msg, "truncated"));
            assert_null(r);
        }
    }
}

static void test_bitflip(void **state)
{
    (void)state;
    const char *good = tpath("bf_good.trd");
    write_file(good, "seed=1", 0, 5000, 1000);
    const char *p = tpath("bf.trd");
    trav_error err;
    trav_dataset_reader *r;
    trav_dataset_info info;
    trav_dataset_damage d;

    /* payload bit flip in chunk 2: chunk dropped, chunks 3 and 4 recovered */
    long c2 = chunk_offset(good, 2), c3 = chunk_offset(good, 3);
    copy_file(good, p);
    flip_byte(p, c2 + 32 + 50, 0x10);
    assert_int_equal(trav_dataset_reader_open(p, 0, &r, &err), TRAV_OK);
    trav_dataset_reader_get_info(r, &info);
    assert_int_equal(info.n_chunks, 4);
    assert_int_equal(info.n_bad_chunks, 1);
    assert_int_equal(info.records_lost, 1000);
    assert_int_equal(info.n_damage, 1);
    assert_int_equal(info.truncated, 0);
    assert_int_equal(trav_dataset_reader_damage(r, 0, &d), TRAV_OK);
    assert_int_equal(d.kind, TRAV_DAMAGE_BAD_PAYLOAD);
    assert_int_equal(d.offset, (uint64_t)c2);
    assert_int_equal(d.first_record, 2000);
    assert_non_null(strstr(trav_dataset_reader_damage_text(r), "payload CRC mismatch"));
    trav_dataset_record *all = malloc(4000 * sizeof *all);
    assert_int_equal(trav_dataset_reader_read(r, 0, 4000, all, &err), TRAV_OK);
    for (uint64_t i = 0; i < 4000; i++) {
        trav_dataset_record e = make_rec(i < 2000 ? i : i + 1000);
        assert_memory_equal(&e, &all[i], sizeof e);
    }
    trav_dataset_reader_close(r);
    assert_int_equal(trav_dataset_reader_open(p, TRAV_DATASET_STRICT, &r, &err), TRAV_E_CHECKSUM);
    assert_non_null(strstr(err.msg, "payload CRC"));

    /* chunk header bit flip (its length field): resync on chunk 3, a gap */
    copy_file(good, p);
    flip_byte(p, c2 + 9, 0x01);
    assert_int_equal(trav_dataset_reader_open(p, 0, &r, &err), TRAV_OK);
    trav_dataset_reader_get_info(r, &info);
    assert_int_equal(info.n_chunks, 4);
    assert_int_equal(info.n_damage, 2);
    assert_int_equal(info.records_lost, 1000);
    assert_int_equal(trav_dataset_reader_damage(r, 0, &d), TRAV_OK);
    assert_int_equal(d.kind, TRAV_DAMAGE_BAD_HEADER);
    assert_int_equal(d.offset, (uint64_t)c2);
    assert_int_equal(d.bytes, (uint64_t)(c3 - c2));
    assert_int_equal(trav_dataset_reader_damage(r, 1, &d), TRAV_OK);
    assert_int_equal(d.kind, TRAV_DAMAGE_GAP);
    assert_int_equal(d.records_lost, 1000);
    assert_int_equal(d.first_record, 2000);
    assert_non_null(strstr(trav_dataset_reader_damage_text(r), "corrupt chunk header"));
    assert_int_equal(trav_dataset_reader_read(r, 0, 4000, all, &err), TRAV_OK);
    for (uint64_t i = 0; i < 4000; i++) {
        trav_dataset_record e = make_rec(i < 2000 ? i : i + 1000);
        assert_memory_equal(&e, &all[i], sizeof e);
    }
    trav_dataset_reader_close(r);
    assert_int_equal(trav_dataset_reader_open(p, TRAV_DATASET_STRICT, &r, &err), TRAV_E_CHECKSUM);
    assert_non_null(strstr(err.msg, "corrupt chunk header"));

    /* garbage appended after a clean end: reported, all records kept */
    copy_file(good, p);
    {
        FILE *f = fopen(p, "ab");
        for (int k = 0; k < 100; k++)
            fputc(k * 7, f);
        fclose(f);
    }
    assert_int_equal(trav_dataset_reader_open(p, 0, &r, &err), TRAV_OK);
    trav_dataset_reader_get_info(r, &info);
    assert_int_equal(info.n_records, 5000);
    assert_int_equal(info.n_damage, 1);
    assert_int_equal(info.bytes_dropped, 100);
    trav_dataset_reader_close(r);
    free(all);
}

static void test_append_resume(void **state)
{
    (void)state;
    const char *p = tpath("resume.trd");
    const char *hdr = "terrain=a.tif\nseed=3\n";
    trav_error err;
    trav_dataset_writer *w;
    /* append to a missing file creates it */
    assert_int_equal(trav_dataset_writer_open(p, hdr, 1, &w, &err), TRAV_OK);
    assert_int_equal(trav_dataset_writer_resumed(w), 0);
    assert_int_equal(trav_dataset_writer_set_chunk(w, 1000, -1, &err), TRAV_OK);
    trav_dataset_record buf[2500];
    for (int i = 0; i < 2500; i++)
        buf[i] = make_rec((uint64_t)i);
    assert_int_equal(trav_dataset_writer_append(w, buf, 2500, &err), TRAV_OK);
    /* "crash": the file holds 2 chunks; simulate a half-written third */
    assert_int_equal(trav_dataset_writer_flush(w, &err), TRAV_OK);
    long end3 = fsize(p);
    assert_int_equal(trav_dataset_writer_close(w, &err), TRAV_OK);
    cut_file(p, end3 - 17);

    /* a header that differs is refused and the file is untouched */
    assert_int_equal(trav_dataset_writer_open(p, "terrain=a.tif\nseed=4\n", 1, &w, &err),
                     TRAV_E_FORMAT);
    assert_non_null(strstr(err.msg, "'seed'"));
    assert_int_equal(trav_dataset_writer_open(p, "terrain=a.tif\n", 1, &w, &err), TRAV_E_FORMAT);
    assert_non_null(strstr(err.msg, "'seed' is in the file but not in this run"));
    assert_int_equal(trav_dataset_writer_open(p, "terrain=a.tif\nseed=3\nx=1", 1, &w, &err),
                     TRAV_E_FORMAT);
    assert_non_null(strstr(err.msg, "'x' is new"));
    assert_int_equal(fsize(p), end3 - 17);

    /* resume: the broken tail is cut, writing goes on (created may differ) */
    setenv("SOURCE_DATE_EPOCH", "86400", 1);
    assert_int_equal(trav_dataset_writer_open(p, hdr, 1, &w, &err), TRAV_OK);
    unsetenv("SOURCE_DATE_EPOCH");
    assert_int_equal(trav_dataset_writer_resumed(w), 2000);
    assert_int_equal(trav_dataset_writer_count(w), 2000);
    for (int i = 0; i < 2500; i++)
        buf[i] = make_rec((uint64_t)(2000 + i));
    assert_int_equal(trav_dataset_writer_append(w, buf, 2500, &err), TRAV_OK);
    assert_int_equal(trav_dataset_writer_count(w), 4500);
    assert_int_equal(trav_dataset_writer_close(w, &err), TRAV_OK);

    trav_dataset_reader *r;
    assert_int_equal(trav_dataset_reader_open(p, TRAV_DATASET_STRICT, &r, &err), TRAV_OK);
    check_records(r, 0, 4500);
    trav_dataset_reader_close(r);

    /* append never overwrites something that is not a dataset */
    const char *q = tpath("notds.trd");
    FILE *f = fopen(q, "wb");
    fputs("precious data\n", f);
    fclose(f);
    assert_int_equal(trav_dataset_writer_open(q, hdr, 1, &w, &err), TRAV_E_FORMAT);
    assert_non_null(strstr(err.msg, "wrong magic"));
    assert_int_equal(fsize(q), 14);
    /* ... nor one with a corrupt header */
    copy_file(p, q);
    flip_byte(q, 14, 0x01);
    assert_int_equal(trav_dataset_writer_open(q, hdr, 1, &w, &err), TRAV_E_CHECKSUM);
    /* without append the file is replaced */
    assert_int_equal(trav_dataset_writer_open(q, hdr, 0, &w, &err), TRAV_OK);
    assert_int_equal(trav_dataset_writer_close(w, &err), TRAV_OK);
    assert_int_equal(trav_dataset_reader_open(q, TRAV_DATASET_STRICT, &r, &err), TRAV_OK);
    assert_int_equal(trav_dataset_reader_count(r), 0);
    trav_dataset_reader_close(r);
    /* no temporary files are left behind */
    char cmd[600];
    snprintf(cmd, sizeof cmd, "ls '%s' | grep -q '\\.tmp\\.'", g_dir);
    assert_int_not_equal(system(cmd), 0);
}

/* Appending after a mid-file corrupt chunk keeps the writer's numbering. */
static void test_append_after_damage(void **state)
{
    (void)state;
    const char *p = tpath("dmg_append.trd");
    write_file(p, "seed=9", 0, 3000, 1000);
    flip_byte(p, chunk_offset(p, 1) + 40, 0x01);
    trav_error err;
    trav_dataset_writer *w;
    assert_int_equal(trav_dataset_writer_open(p, "seed=9", 1, &w, &err), TRAV_OK);
    assert_int_equal(trav_dataset_writer_resumed(w), 2000);
    trav_dataset_record rec = make_rec(3000);
    assert_int_equal(trav_dataset_writer_append(w, &rec, 1, &err), TRAV_OK);
    assert_int_equal(trav_dataset_writer_close(w, &err), TRAV_OK);
    trav_dataset_reader *r;
    assert_int_equal(trav_dataset_reader_open(p, 0, &r, &err), TRAV_OK);
    trav_dataset_info info;
    trav_dataset_reader_get_info(r, &info);
    assert_int_equal(info.n_records, 2001);
    assert_int_equal(info.n_damage, 1); /* the bad chunk, no gap */
    trav_dataset_record last;
    assert_int_equal(trav_dataset_reader_read(r, 2000, 1, &last, &err), TRAV_OK);
    assert_memory_equal(&last, &rec, sizeof rec);
    trav_dataset_reader_close(r);
}

/* Same records give the same bytes, for any thread count and any batching. */
/* Resuming a finished file that gets nothing more opens it for reading only
 * (a read-only file or directory is fine) and leaves its bytes and mtime as
 * they were; the first chunk appended opens it for writing. */
static void test_resume_finished_read_only(void **state)
{
    (void)state;
    const char *p = tpath("done.trd");
    const char *hdr = "terrain=a.tif\nseed=5\n";
    write_file(p, hdr, 0, 2000, 1000);
    struct stat st0, st1;
    assert_int_equal(stat(p, &st0), 0);
    assert_int_equal(chmod(p, 0444), 0);
    trav_error err;
    trav_dataset_writer *w;
    assert_int_equal(trav_dataset_writer_open(p, hdr, 1, &w, &err), TRAV_OK);
    assert_int_equal(trav_dataset_writer_resumed(w), 2000);
    assert_int_equal(trav_dataset_writer_flush(w, &err), TRAV_OK);
    assert_int_equal(trav_dataset_writer_close(w, &err), TRAV_OK);
    assert_int_equal(stat(p, &st1), 0);
    assert_int_equal(st1.st_size, st0.st_size);
    assert_true(st1.st_mtim.tv_sec == st0.st_mtim.tv_sec &&
                st1.st_mtim.tv_nsec == st0.st_mtim.tv_nsec);
    if (geteuid() != 0) { /* root writes anyway */
        assert_int_equal(trav_dataset_writer_open(p, hdr, 1, &w, &err), TRAV_OK);
        trav_dataset_record r = make_rec(2000);
        trav_status a = trav_dataset_writer_append(w, &r, 1, &err);
        trav_status c = trav_dataset_writer_close(w, &err);
        assert_true(a == TRAV_E_IO || c == TRAV_E_IO);
        assert_non_null(strstr(err.msg, "cannot open for appending"));
    }
    assert_int_equal(chmod(p, 0644), 0);
    /* writable again: the next record goes after the last chunk */
    assert_int_equal(trav_dataset_writer_open(p, hdr, 1, &w, &err), TRAV_OK);
    trav_dataset_record r = make_rec(2000);
    assert_int_equal(trav_dataset_writer_append(w, &r, 1, &err), TRAV_OK);
    assert_int_equal(trav_dataset_writer_close(w, &err), TRAV_OK);
    trav_dataset_reader *rd;
    assert_int_equal(trav_dataset_reader_open(p, 0, &rd, &err), TRAV_OK);
    check_records(rd, 0, 2001);
    trav_dataset_reader_close(rd);
}

static void test_deterministic(void **state)
{
    (void)state;
    const char *a = tpath("det_a.trd"), *b = tpath("det_b.trd"), *c = tpath("det_c.trd");
    write_file(a, "seed=5\ncreated=fixed", 0, 9000, 1000);
    size_t n = 9000;
    trav_dataset_record *recs = malloc(n * sizeof *recs), *back = malloc(n * sizeof *back);
    for (size_t i = 0; i < n; i++)
        recs[i] = make_rec(i);
    const char *paths[2] = {b, c};
    int threads[2] = {1, 3};
    trav_error err;
    for (int k = 0; k < 2; k++) {
        trav_dataset_writer *w;
        assert_int_equal(trav_dataset_writer_open(paths[k], "seed=5\ncreated=fixed", 0, &w, &err),
                         TRAV_OK);
        trav_dataset_writer_set_threads(w, threads[k]);
        assert_int_equal(trav_dataset_writer_set_chunk(w, 1000, -1, &err), TRAV_OK);
        assert_int_equal(trav_dataset_writer_append(w, recs, 10, &err), TRAV_OK);
        assert_int_equal(trav_dataset_writer_append(w, recs + 10, n - 10, &err), TRAV_OK);
        assert_int_equal(trav_dataset_writer_close(w, &err), TRAV_OK);
    }
    char cmd[900];
    snprintf(cmd, sizeof cmd, "cmp -s '%s' '%s' && cmp -s '%s' '%s'", a, b, a, c);
    assert_int_equal(system(cmd), 0);
    for (int k = 0; k < 2; k++) {
        trav_dataset_reader *r;
        assert_int_equal(trav_dataset_reader_open(a, TRAV_DATASET_STRICT, &r, &err), TRAV_OK);
        trav_dataset_reader_set_threads(r, threads[k]);
        memset(back, 0, n * sizeof *back);
        /* a partial first chunk, then runs of whole chunks, then a partial last one */
        assert_int_equal(trav_dataset_reader_read(r, 0, 500, back, &err), TRAV_OK);
        assert_int_equal(trav_dataset_reader_read(r, 500, n - 700, back + 500, &err), TRAV_OK);
        assert_int_equal(trav_dataset_reader_read(r, n - 200, 200, back + n - 200, &err), TRAV_OK);
        assert_memory_equal(recs, back, n * sizeof *recs);
        trav_dataset_reader_close(r);
    }
    free(recs);
    free(back);
}

/* Random bit flips and truncations: the reader never crashes, and every
 * record it returns is one that was written. */
static void test_fuzz(void **state)
{
    (void)state;
    const char *good = tpath("fz_good.trd"), *p = tpath("fz.trd");
    write_file(good, "seed=2\nvehicle=abc", 0, 400, 100);
    long size = fsize(good);
    FILE *f = fopen(good, "rb");
    unsigned char *orig = malloc((size_t)size);
    assert_int_equal(fread(orig, 1, (size_t)size, f), (size_t)size);
    fclose(f);
    uint64_t s = 42;
    trav_dataset_record recs[400];
    for (int it = 0; it < 600; it++) {
        s ^= s << 13; s ^= s >> 7; s ^= s << 17;
        unsigned char *b = malloc((size_t)size);
        memcpy(b, orig, (size_t)size);
        long len = size;
        int nflip = 1 + (int)(s % 3);
        for (int k = 0; k < nflip; k++) {
            s ^= s << 13; s ^= s >> 7; s ^= s << 17;
            b[s % (uint64_t)size] ^= (unsigned char)(1u << (s >> 60 & 7));
        }
        if (it % 3 == 0)
            len = (long)((s >> 20) % (uint64_t)size);
        f = fopen(p, "wb");
        assert_int_equal(fwrite(b, 1, (size_t)len, f), (size_t)len);
        fclose(f);
        free(b);
        trav_error err;
        trav_dataset_reader *r;
        if (trav_dataset_reader_open(p, 0, &r, &err) != TRAV_OK)
            continue;
        uint64_t n = trav_dataset_reader_count(r);
        assert_true(n <= 400);
        int st = trav_dataset_reader_read(r, 0, n, recs, &err);
        assert_true(st == TRAV_OK || st == TRAV_E_CHECKSUM);
        for (uint64_t i = 0; st == TRAV_OK && i < n; i++) {
            uint64_t idx = (uint64_t)llround(recs[i].sim_time_s / 0.05);
            assert_true(idx < 400);
            trav_dataset_record e = make_rec(idx);
            assert_memory_equal(&e, &recs[i], sizeof e);
        }
        trav_dataset_reader_close(r);
    }
    free(orig);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_layout),
        cmocka_unit_test(test_roundtrip),
        cmocka_unit_test(test_byte_layout),
        cmocka_unit_test(test_escape),
        cmocka_unit_test(test_bad_header_text),
        cmocka_unit_test(test_writer_errors),
        cmocka_unit_test(test_bad_files),
        cmocka_unit_test(test_truncated),
        cmocka_unit_test(test_bitflip),
        cmocka_unit_test(test_append_resume),
        cmocka_unit_test(test_append_after_damage),
        cmocka_unit_test(test_resume_finished_read_only),
        cmocka_unit_test(test_deterministic),
        cmocka_unit_test(test_fuzz),
    };
    return cmocka_run_group_tests(tests, group_setup, group_teardown);
}
