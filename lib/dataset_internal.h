/* Internal to the dataset module (lib/dataset*.c): the .trd file's constants,
 * its little-endian fields, the header metadata and the chunk codec shared by
 * the reader (dataset_reader.c) and the writer (dataset_writer.c).
 * docs/dataset.md is the byte-level specification. */
#ifndef TRAV_DATASET_INTERNAL_H
#define TRAV_DATASET_INTERNAL_H

#include "trav/dataset.h"
#include "internal.h"

#include <stdio.h>
#include <zlib.h>

#define FILE_MAGIC "TRD1"
#define CHUNK_MAGIC "TRDC"
#define FILE_HEAD_FIXED 12u  /* magic, version, text_len */
#define CHUNK_HEAD 32u
#define N_DOUBLE_FIELDS 12

extern const char *const trav__ds_field_names[TRAV_DATASET_N_FIELDS];

/* ---- little-endian helpers -------------------------------------------- */

static inline void put_u32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)v;
    p[1] = (unsigned char)(v >> 8);
    p[2] = (unsigned char)(v >> 16);
    p[3] = (unsigned char)(v >> 24);
}
static inline void put_u64(unsigned char *p, uint64_t v)
{
    put_u32(p, (uint32_t)v);
    put_u32(p + 4, (uint32_t)(v >> 32));
}
static inline uint32_t get_u32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static inline uint64_t get_u64(const unsigned char *p)
{
    return (uint64_t)get_u32(p) | (uint64_t)get_u32(p + 4) << 32;
}

/* ---- header metadata (the text block: key=value lines) ------------------ */

typedef struct meta {
    size_t n;
    char **keys;    /* malloc'd */
    char **raw;     /* escaped values as stored, malloc'd */
    char **values;  /* unescaped, malloc'd */
} meta;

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

/* Free what meta_parse allocated (the struct itself is the caller's). */
void trav__ds_meta_free(meta *m);
/* A malloc'd NUL-terminated copy of n bytes of s (NULL when out of memory). */
char *trav__ds_dup_n(const char *s, size_t n);
/* Index of key in m, or -1. */
ptrdiff_t trav__ds_meta_find(const meta *m, const char *key);
/* Parse a header text block into m (keys checked, values unescaped). */
trav_status trav__ds_meta_parse(const char *text, size_t len, const char *what, meta *m, trav_error *err);
/* The size of an open file; 0 on success. */
int trav__ds_file_size(FILE *f, uint64_t *size);
/* Read n bytes at offset off; 0 on success. */
int trav__ds_read_at(FILE *f, uint64_t off, void *buf, size_t n);
/* Make a slot ready for one kind of job (1 deflate, 2 inflate); 0 on success. */
int trav__ds_slot_prepare(zslot *s, int kind, int level, size_t buf_cap);
/* Compress n records into the slot's buffer as one chunk (header + payload). */
void trav__ds_slot_compress(zslot *s, const trav_dataset_record *recs, size_t n, uint64_t first_record);
/* Inflate the slot's payload into n records, checking the raw CRC. */
void trav__ds_slot_decompress(zslot *s, size_t n, uint32_t raw_crc, trav_dataset_record *recs);
/* Grow *slots to n slots; 0 on success. */
int trav__ds_slots_reserve(zslot ***slots, int *n_slots, int n);
/* Free n slots and the array. */
void trav__ds_slots_free(zslot **slots, int n);
/* Threads for a call covering `jobs` chunks. */
int trav__ds_pick_threads(int n_threads, size_t jobs);

/* For a writer resuming a file: the reader's header metadata and the writer
 * numbering after its last valid chunk (first_record + n of that chunk). */
void trav__ds_reader_resume_point(const trav_dataset_reader *r, const meta **m, uint64_t *next_first);

#endif
