/* Shared helpers of the libFuzzer harnesses (tests/fuzz/fuzz_*.c,
 * docs/fuzzing.md): a private scratch directory for the readers that take a
 * file name, and the check that aborts on a broken invariant (libFuzzer
 * reports the abort as a crash and keeps the input). */
#ifndef TRAV_FUZZ_H
#define TRAV_FUZZ_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* An invariant of the code under test: print and abort when it fails. */
#define FUZZ_CHECK(cond, ...)                                                   \
    do {                                                                        \
        if (!(cond)) {                                                          \
            fprintf(stderr, "fuzz: %s:%d: check failed: %s: ", __FILE__,        \
                    __LINE__, #cond);                                           \
            fprintf(stderr, __VA_ARGS__);                                       \
            fputc('\n', stderr);                                                \
            abort();                                                            \
        }                                                                       \
    } while (0)

/* A directory of this process's own (in /dev/shm when there is one: the
 * readers' fsyncs cost nothing there), made once; removed at exit with what
 * the harness left in it. */
static char fuzz_dir_buf[256];

static inline void fuzz_dir_remove(void)
{
    char cmd[300];
    if (fuzz_dir_buf[0]) {
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", fuzz_dir_buf);
        if (system(cmd) != 0) { /* nothing to do about it at exit */ }
    }
}

static inline const char *fuzz_dir(void)
{
    if (!fuzz_dir_buf[0]) {
        const char *base = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
        snprintf(fuzz_dir_buf, sizeof fuzz_dir_buf, "%s/trav-fuzz.XXXXXX", base);
        if (!mkdtemp(fuzz_dir_buf)) {
            perror("fuzz: mkdtemp");
            abort();
        }
        atexit(fuzz_dir_remove);
    }
    return fuzz_dir_buf;
}

/* fuzz_dir()/name into buf. */
static inline const char *fuzz_path(char *buf, size_t n, const char *name)
{
    snprintf(buf, n, "%s/%s", fuzz_dir(), name);
    return buf;
}

/* Write data[size] to the file (replaced); aborts when it cannot. */
static inline void fuzz_write_file(const char *path, const void *data, size_t size)
{
    FILE *f = fopen(path, "wb");
    if (!f || (size && fwrite(data, 1, size, f) != size) || fclose(f) != 0) {
        perror(path);
        abort();
    }
}

/* A NUL-terminated copy of the input (malloc'd). */
static inline char *fuzz_text(const uint8_t *data, size_t size)
{
    char *t = malloc(size + 1);
    if (!t) abort();
    if (size) memcpy(t, data, size);
    t[size] = 0;
    return t;
}

/* Little-endian reads and writes for building and patching files. */
static inline uint32_t fuzz_get_u32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static inline uint64_t fuzz_get_u64(const unsigned char *p)
{
    return (uint64_t)fuzz_get_u32(p) | (uint64_t)fuzz_get_u32(p + 4) << 32;
}
static inline void fuzz_put_u32(unsigned char *p, uint32_t v)
{
    for (int k = 0; k < 4; k++) p[k] = (unsigned char)(v >> (8 * k));
}

#endif
