/* Dataset writer: creates or appends to a .trd file, chunk by chunk, with
 * crash-safe flushes and resume.  docs/dataset.md. */
#include "dataset_internal.h"
#include "trav/outfile.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>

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
    uint64_t file_bytes;  /* a resumed file's size (> good_end: a torn tail to cut) */
    int open_late;        /* resumed: f is opened at the first chunk written, so a
                             finished file resumes without write access */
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
    trav__ds_slots_free(w->slots, w->n_slots);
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
    if (trav__ds_slots_reserve(&w->slots, &w->n_slots, n))
        return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory", w->path);
    for (int t = 0; t < n; t++)
        if (trav__ds_slot_prepare(w->slots[t], 1, w->level, chunk_out_cap(w->chunk_records)))
            return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory for zlib", w->path);
    return TRAV_OK;
}

static trav_status writer_scratch(trav_dataset_writer *w, uint32_t chunk_records, trav_error *err)
{
    trav_dataset_record *b = trav__realloc(w->buf, (size_t)chunk_records * sizeof *b);
    if (!b)
        return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory for a %u-record chunk",
                              w->path, chunk_records);
    w->buf = b;
    w->chunk_records = chunk_records;
    return writer_slots(w, 1, err);
}

/* A resumed file, opened for appending when the first chunk goes out: its
 * torn tail cut, positioned after the last complete chunk. */
static trav_status open_for_append(trav_dataset_writer *w, trav_error *err)
{
    if (w->f || !w->open_late)
        return TRAV_OK;
    w->f = fopen(w->path, "r+b");
    if (!w->f)
        return trav_error_set(err, TRAV_E_IO, "%s: cannot open for appending: %s", w->path,
                              strerror(errno));
    w->open_late = 0;
    if (w->file_bytes > w->good_end && ftruncate(fileno(w->f), (off_t)w->good_end) != 0)
        return writer_fail(w, err, "cannot cut the broken tail", errno);
    if (fseeko(w->f, (off_t)w->good_end, SEEK_SET) != 0)
        return writer_fail(w, err, "cannot seek", errno);
    return TRAV_OK;
}

/* Write the chunks prepared in slots 0..n-1 in order. */
static trav_status write_slots(trav_dataset_writer *w, int n, trav_error *err)
{
    trav_status ost = open_for_append(w, err);
    if (ost)
        return ost;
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
    trav__ds_slot_compress(w->slots[0], w->buf, w->nbuf, w->next_first);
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
    char *s = trav__malloc(cap);
    if (!s)
        return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory", path);
    memcpy(s, header ? header : "", len);
    if (len && s[len - 1] != '\n')
        s[len++] = '\n';
    s[len] = '\0';
    trav_error e2;
    trav_status st = trav__ds_meta_parse(s, len, "dataset header", m, &e2);
    if (st != TRAV_OK) {
        free(s);
        return trav_error_set(err, st == TRAV_E_NOMEM ? st : TRAV_E_INVALID, "%s", e2.msg);
    }
    if (trav__ds_meta_find(m, "libtrav_version") < 0)
        len += (size_t)snprintf(s + len, cap - len, "libtrav_version=%s\n", TRAV_VERSION_STRING);
    if (trav__ds_meta_find(m, "created") < 0 && created[0])
        len += (size_t)snprintf(s + len, cap - len, "created=%s\n", created);
    trav__ds_meta_free(m);
    st = trav__ds_meta_parse(s, len, "dataset header", m, err);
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
        ptrdiff_t j = trav__ds_meta_find(file, now->keys[i]);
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
        if (strcmp(file->keys[j], "created") != 0 && trav__ds_meta_find(now, file->keys[j]) < 0)
            return trav_error_set(err, TRAV_E_FORMAT,
                                  "%s: cannot append: header key '%s' is in the file but not in "
                                  "this run", path, file->keys[j]);
    return TRAV_OK;
}

/* The header goes to a temporary (trav/outfile.h), fsynced and renamed over
 * the path; the chunks are then appended in place through the same FILE. */
static trav_status create_file(trav_dataset_writer *w, const char *text, trav_error *err)
{
    size_t tlen = strlen(text);
    trav_outfile *of;
    trav_status st = trav_outfile_begin(w->path, NULL, &of, err);
    if (st)
        return st;
    FILE *f = fopen(trav_outfile_tmp(of), "w+b");
    if (!f) {
        st = trav_error_set(err, TRAV_E_IO, "%s: cannot create: %s", w->path, strerror(errno));
        trav_outfile_abort(of);
        return st;
    }
    unsigned char fh[FILE_HEAD_FIXED], tail[4];
    memcpy(fh, FILE_MAGIC, 4);
    put_u32(fh + 4, TRAV_DATASET_VERSION);
    put_u32(fh + 8, (uint32_t)tlen);
    uint32_t crc = trav_crc32(trav_crc32(0, fh, sizeof fh), text, tlen);
    put_u32(tail, crc);
    errno = 0;
    int ok = fwrite(fh, 1, sizeof fh, f) == sizeof fh && fwrite(text, 1, tlen, f) == tlen &&
             fwrite(tail, 1, 4, f) == 4 && fflush(f) == 0;
    int e = errno ? errno : EIO;
    if (!ok) {
        fclose(f);
        trav_outfile_abort(of);
        return trav_error_set(err, TRAV_E_IO, "%s: cannot write the header: %s", w->path,
                              strerror(e));
    }
    if ((st = trav_outfile_commit(of, err))) {
        fclose(f);
        return st;
    }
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
    trav_dataset_writer *w = trav__calloc(1, sizeof *w);
    if (!w || !(w->path = trav__ds_dup_n(path, strlen(path)))) {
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
    const meta *file_meta;
    trav__ds_reader_resume_point(r, &file_meta, &w->next_first);
    st = compare_headers(path, file_meta, &now, err);
    trav_dataset_info info;
    trav_dataset_reader_get_info(r, &info);
    uint64_t valid_end = info.valid_end, file_bytes = info.file_bytes;
    w->resumed = info.n_records;
    trav_dataset_reader_close(r);
    if (st != TRAV_OK)
        goto done;
    /* opened for writing when the first chunk goes out (open_for_append):
     * a finished file that gets nothing needs no write access */
    w->open_late = 1;
    w->file_bytes = file_bytes;
    w->good_end = valid_end;
    w->count = w->resumed;
done:
    free(text);
    trav__ds_meta_free(&now);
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
                                      "batch was written)", w->path, i, n, trav__ds_field_names[k], d[k]);
    }
    size_t cr = w->chunk_records;
    for (size_t i = 0; i < n;) {
        if (w->nbuf == 0 && n - i >= 2 * cr) {
            /* whole chunks straight from the caller's array, several at once */
            int nt = trav__ds_pick_threads(w->n_threads, (n - i) / cr);
            if ((st = writer_slots(w, nt, err)) != TRAV_OK)
                return st;
            zslot **slots = w->slots;
            const trav_dataset_record *src = recs + i;
            uint64_t first = w->next_first;
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(nt) if (nt > 1)
#endif
            for (int t = 0; t < nt; t++)
                trav__ds_slot_compress(slots[t], src + (size_t)t * cr, cr, first + (uint64_t)t * cr);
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
    if (!w->f) /* a resumed file that got nothing */
        return TRAV_OK;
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
