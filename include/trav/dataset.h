/*
 * trav/dataset.h - simulation datasets (.trd files): writer, reader, recovery.
 *
 * A dataset is a sequence of observation records (one per 20 Hz observation
 * whose 1 s window completed) plus a header saying what produced them: the
 * terrain (path and CRC32 of its heights), the vehicle description (its full
 * text), the seed, the thread count and the collection parameters.  The 64x32
 * patch is not stored: training samples it from the terrain with
 * trav_patch_sample_batch() at the record's pose.
 *
 * File layout (all integers little-endian; docs/dataset.md is the full
 * byte-level specification):
 *   header  "TRD1", u32 version (1), u32 text_len, text_len bytes of
 *           key=value lines, u32 crc32 of everything before it
 *   chunks  repeated, 32-byte chunk header + zlib payload:
 *           "TRDC", u32 n_records, u32 payload_len, u32 raw_crc32,
 *           u32 payload_crc32, u64 first_record, u32 head_crc32;
 *           the payload inflates to n_records * 128 bytes: the 16 fields of
 *           trav_dataset_record column by column (all x_m, then all y_m, ...),
 *           each column byte-shuffled (all first bytes, then all second bytes,
 *           ...), which compresses doubles 2-4x better than rows.
 *
 * Robustness: a chunk is valid only when its magic, its header CRC, its
 * payload CRC, the inflate and the raw CRC all agree, so a half-written chunk
 * is never mistaken for a valid one.  The reader keeps every valid chunk of a
 * truncated or partly corrupt file (it resynchronises on the next valid chunk
 * header after a damaged region) and reports what it dropped; a writer opened
 * in append mode cuts a broken tail after the last valid chunk and goes on.
 *
 * Header text: one "key=value\n" line per entry.  Keys are [A-Za-z0-9_.-]+,
 * unique; values are escaped with trav_dataset_escape() (backslash, newline,
 * tab, CR and other control bytes), so a whole vehicle description fits in
 * one value.  The writer adds "libtrav_version" and "created" (UTC,
 * ISO 8601; from SOURCE_DATE_EPOCH when set) when the caller's header lacks
 * them.  Keys used by `trav sim collect` are listed in docs/dataset.md.
 *
 * Example (write, then read back):
 *   trav_dataset_writer *w;
 *   if (trav_dataset_writer_open("d.trd", "seed=7\nterrain=t.tif\n", 0, &w, &err)) ...
 *   trav_dataset_writer_append(w, recs, n, &err);
 *   trav_dataset_writer_close(w, &err);
 *
 *   trav_dataset_reader *r;
 *   if (trav_dataset_reader_open("d.trd", 0, &r, &err)) ... err.msg ...
 *   uint64_t n = trav_dataset_reader_count(r);
 *   trav_dataset_record *all = malloc(n * sizeof *all);
 *   trav_dataset_reader_read(r, 0, n, all, &err);
 *   const char *seed = trav_dataset_reader_meta(r, "seed");
 *   trav_dataset_reader_close(r);
 *
 * Thread safety: one thread per writer/reader handle; distinct handles are
 * independent.  The free functions are thread-safe.
 */
#ifndef TRAV_DATASET_H
#define TRAV_DATASET_H

#include "common.h"
#include "error.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TRAV_DATASET_VERSION 1
#define TRAV_DATASET_RECORD_BYTES 128
#define TRAV_DATASET_N_FIELDS 16
/* Records per chunk: default, and the largest a reader accepts. */
#define TRAV_DATASET_CHUNK_RECORDS 8192
#define TRAV_DATASET_MAX_CHUNK_RECORDS 65536
/* Largest header text accepted (bytes). */
#define TRAV_DATASET_MAX_HEADER (16u << 20)

/* Why a vehicle's run (spawn) ended; stored on every record of the spawn
 * once known, TRAV_END_NONE while it is still running. Append only. */
typedef enum trav_end_reason {
    TRAV_END_NONE = 0,       /* still running / end of collection */
    TRAV_END_UNSTABLE = 1,   /* could not stabilise after the drop */
    TRAV_END_BOUNDARY = 2,   /* reached the terrain boundary */
    TRAV_END_STUCK = 3,      /* the paper's stuck rule */
    TRAV_END_OVERTURN = 4,   /* rolled or pitched over */
    TRAV_END_TIMEOUT = 5     /* the maximal run time per spawn elapsed */
} trav_end_reason;
#define TRAV_END_COUNT 6

/* One observation. Fixed layout: 16 x 8 bytes = 128 bytes, no padding (a
 * static assertion in lib/dataset.c checks it).  The file stores the fields
 * in this order as IEEE-754 binary64 / two's-complement int64, little-endian,
 * independent of the host's struct layout. */
typedef struct trav_dataset_record {
    double x_m, y_m, heading_rad;  /* pose of the articulation joint at the window start */
    double speed_mps;              /* target speed */
    double L, E, A;                /* the measures over the following window */
    double d_tau_m;                /* travelled distance over the window */
    double work_j;                 /* motor work over the window */
    double a_peak_mps2;            /* peak acceleration over the window */
    double t_s;                    /* time since the spawn's release */
    double sim_time_s;             /* world time */
    int64_t vehicle_id;            /* vehicle slot 0..n-1 */
    int64_t spawn_id;              /* global spawn counter, unique per file */
    int64_t end_reason;            /* trav_end_reason of the spawn (see above) */
    int64_t flags;                 /* reserved, 0 */
} trav_dataset_record;

/* Column names in file order ("x", "y", "heading", "speed", "L", "E", "A",
 * "d_tau", "work", "a_peak", "t", "sim_time", "vehicle_id", "spawn_id",
 * "end_reason", "flags"); the same names as the Python reader's columns.
 * NULL when i is out of range. Static strings. */
TRAV_API const char *trav_dataset_field_name(int i);

/* "none", "unstable", "boundary", "stuck", "overturn", "timeout";
 * "unknown" for other values. Static strings. */
TRAV_API const char *trav_dataset_end_reason_name(int64_t reason);

/* Escape `value` for a header line: '\\' -> "\\\\", newline -> "\\n",
 * tab -> "\\t", CR -> "\\r", other bytes < 0x20 and 0x7f -> "\\xHH".
 * Writes at most cap bytes including the NUL (like snprintf) and returns the
 * length the full escaped string needs, excluding the NUL. */
TRAV_API size_t trav_dataset_escape(const char *value, char *out, size_t cap);

/* Inverse of trav_dataset_escape() (same buffer rules).  Unknown or broken
 * escapes are copied through verbatim. */
TRAV_API size_t trav_dataset_unescape(const char *value, char *out, size_t cap);

/* ---- Writer ------------------------------------------------------------ */

typedef struct trav_dataset_writer trav_dataset_writer;

/* Open for writing.  `header` is key=value lines (see above; a missing final
 * newline is added); TRAV_E_INVALID names a malformed line or duplicate key.
 *
 * append = 0: the file is created or replaced.  The header is written to a
 * temporary beside `path` (trav/outfile.h), synced and renamed over `path`
 * (the directory synced too), so `path` never holds
 * a partial header; chunks are then streamed in place (not renamed at the
 * end: the chunk structure keeps the file readable up to its last complete
 * chunk at any time).
 *
 * append = 1: a missing file is created as above.  An existing file must have
 * a valid header with the same entries as `header` (in any order, except
 * "created", which may differ); otherwise TRAV_E_FORMAT with the first
 * differing key.  A broken tail after the last valid chunk is cut off
 * (ftruncate) and writing goes on after it; damage before the last valid
 * chunk is left as is (a reader skips it).  An unreadable header is never
 * overwritten in append mode (TRAV_E_FORMAT / _VERSION / _CHECKSUM).  The
 * existing file is opened for writing only when the first chunk is written
 * (the cut happens then): resuming a finished file that gets nothing more
 * needs no write access, and a read-only one fails at that first chunk
 * (TRAV_E_IO).
 *
 * Errors: TRAV_E_IO (cannot create/open/write; names the path and errno
 * text), TRAV_E_INVALID, TRAV_E_NOMEM, and the reader's codes in append mode.
 * On success *out owns an open file; close it with trav_dataset_writer_close(). */
TRAV_API trav_status trav_dataset_writer_open(const char *path, const char *header,
                                              int append, trav_dataset_writer **out,
                                              trav_error *err);

/* Records per chunk for the following chunks (1..TRAV_DATASET_MAX_CHUNK_RECORDS,
 * default TRAV_DATASET_CHUNK_RECORDS) and zlib level (0..9, default 1; -1
 * keeps the current one).  Flushes buffered records first if needed. */
TRAV_API trav_status trav_dataset_writer_set_chunk(trav_dataset_writer *w,
                                                   uint32_t chunk_records, int level,
                                                   trav_error *err);

/* Threads used to compress when one append covers several chunks (bulk
 * writes); 0 = the OpenMP default (OMP_NUM_THREADS), 1 = none.  The file is
 * byte-identical for any thread count. */
TRAV_API void trav_dataset_writer_set_threads(trav_dataset_writer *w, int n_threads);

/* Buffer n records (copied); a full chunk is compressed and written (without
 * fsync) every chunk_records.  Records with a non-finite double field are
 * refused (TRAV_E_NONFINITE naming the record and field; none of the n is
 * written).  A write error leaves the writer failed: every later call
 * returns TRAV_E_IO. */
TRAV_API trav_status trav_dataset_writer_append(trav_dataset_writer *w,
                                                const trav_dataset_record *recs,
                                                size_t n, trav_error *err);

/* Write buffered records as a (possibly short) chunk and fsync: after it
 * returns TRAV_OK every record appended so far survives a crash. */
TRAV_API trav_status trav_dataset_writer_flush(trav_dataset_writer *w, trav_error *err);

/* Records written or buffered so far, including the valid records already in
 * the file when appending. 0 for NULL. */
TRAV_API uint64_t trav_dataset_writer_count(const trav_dataset_writer *w);

/* Records that were already in the file when it was opened in append mode. */
TRAV_API uint64_t trav_dataset_writer_resumed(const trav_dataset_writer *w);

/* Flush, fsync and close; always frees (NULL is a no-op returning TRAV_OK). */
TRAV_API trav_status trav_dataset_writer_close(trav_dataset_writer *w, trav_error *err);

/* ---- Reader ------------------------------------------------------------ */

typedef struct trav_dataset_reader trav_dataset_reader;

/* Reader flags. */
#define TRAV_DATASET_STRICT 1u  /* fail on any damaged or truncated chunk */

/* Kinds of damage a reader skips over. Append only. */
typedef enum trav_dataset_damage_kind {
    TRAV_DAMAGE_TRUNCATED = 1,    /* the file ends inside a chunk */
    TRAV_DAMAGE_BAD_HEADER = 2,   /* bytes that are no valid chunk header (skipped to the next one) */
    TRAV_DAMAGE_BAD_PAYLOAD = 3,  /* valid chunk header, payload CRC / inflate / raw CRC failed */
    TRAV_DAMAGE_GAP = 4           /* records missing between two valid chunks (from first_record) */
} trav_dataset_damage_kind;

typedef struct trav_dataset_damage {
    int kind;                 /* trav_dataset_damage_kind */
    uint64_t offset;          /* byte offset in the file where it starts */
    uint64_t bytes;           /* bytes skipped (0 for a gap) */
    uint64_t records_lost;    /* records known lost there (0 when unknown) */
    uint64_t first_record;    /* index of the first lost record in the writer's numbering, when known */
} trav_dataset_damage;

/* Summary of an opened file. */
typedef struct trav_dataset_info {
    uint32_t version;
    uint64_t file_bytes;
    uint64_t header_bytes;     /* bytes of the file header (offset of the first chunk) */
    uint64_t valid_end;        /* offset just after the last valid chunk */
    uint64_t n_records;        /* records recovered (readable) */
    uint64_t n_chunks;         /* valid chunks */
    uint64_t n_bad_chunks;     /* chunks with a valid header but a damaged payload */
    uint64_t n_damage;         /* entries of trav_dataset_reader_damage() */
    uint64_t records_lost;     /* sum of the damage entries' records_lost */
    uint64_t bytes_dropped;    /* sum of the damage entries' bytes */
    int truncated;             /* 1 when the file ends inside a chunk */
    uint64_t compressed_bytes; /* payload bytes of the valid chunks */
} trav_dataset_info;

/* Open and verify a dataset: the header is checked (magic, version, length,
 * CRC) and every chunk is scanned and checked (header CRC, payload CRC); each
 * payload is inflated and raw-CRC checked when first read.  Damaged chunks are
 * skipped and listed (see trav_dataset_reader_damage()) unless flags has
 * TRAV_DATASET_STRICT, which fails on the first one.
 * Errors, each with its own message naming the file:
 *   TRAV_E_IO        missing or unreadable file
 *   TRAV_E_FORMAT    not a dataset (wrong magic), truncated or malformed header,
 *                    (strict) truncated file or bad chunk header
 *   TRAV_E_VERSION   unsupported version
 *   TRAV_E_CHECKSUM  header CRC mismatch, (strict) chunk CRC mismatch
 *   TRAV_E_NOMEM */
TRAV_API trav_status trav_dataset_reader_open(const char *path, unsigned flags,
                                              trav_dataset_reader **out, trav_error *err);

/* Free. NULL is a no-op. */
TRAV_API void trav_dataset_reader_close(trav_dataset_reader *r);

/* Summary (counts refer to what the scan found; a chunk whose inflate fails
 * on reading is counted then). */
TRAV_API void trav_dataset_reader_get_info(const trav_dataset_reader *r, trav_dataset_info *out);

/* Recovered records, 0 for NULL. */
TRAV_API uint64_t trav_dataset_reader_count(const trav_dataset_reader *r);

/* Damage entry i (0 <= i < info.n_damage); TRAV_E_RANGE otherwise. */
TRAV_API trav_status trav_dataset_reader_damage(const trav_dataset_reader *r, uint64_t i,
                                                trav_dataset_damage *out);

/* Copy n recovered records starting at index `first` (0..count-1, in file
 * order, damaged chunks left out) into out.  TRAV_E_RANGE when
 * first + n > count.  A payload that passes its CRC but fails to inflate
 * gives TRAV_E_CHECKSUM (it cannot happen with files written by libtrav). */
TRAV_API trav_status trav_dataset_reader_read(trav_dataset_reader *r, uint64_t first,
                                              size_t n, trav_dataset_record *out,
                                              trav_error *err);

/* Threads used to inflate when one read covers several chunks; 0 = the
 * OpenMP default, 1 = none.  Results do not depend on it. */
TRAV_API void trav_dataset_reader_set_threads(trav_dataset_reader *r, int n_threads);

/* The header text exactly as stored (owned by the reader). */
TRAV_API const char *trav_dataset_reader_header(const trav_dataset_reader *r);

/* Number of header entries, and entry i: key and unescaped value (owned by
 * the reader, valid until close). TRAV_E_RANGE for a bad index. */
TRAV_API size_t trav_dataset_reader_meta_count(const trav_dataset_reader *r);
TRAV_API trav_status trav_dataset_reader_meta_at(const trav_dataset_reader *r, size_t i,
                                                 const char **key, const char **value);

/* Unescaped value of `key`, NULL when absent (owned by the reader). */
TRAV_API const char *trav_dataset_reader_meta(const trav_dataset_reader *r, const char *key);

/* One line describing all damage found ("" for an intact file), e.g.
 * "dropped chunk at byte 1234 (payload CRC mismatch, 8192 records);
 *  file truncated inside a chunk at byte 99999 (512 bytes)".  Owned by the
 * reader. */
TRAV_API const char *trav_dataset_reader_damage_text(const trav_dataset_reader *r);

#ifdef __cplusplus
}
#endif
#endif /* TRAV_DATASET_H */
