/* Internal helpers shared by lib/ modules.  Not installed. */
#ifndef TRAV_INTERNAL_H
#define TRAV_INTERNAL_H

#include "trav/common.h"
#include "trav/error.h"

#include <stddef.h>
#include <stdint.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* Log through the user's callback, if any. */
void trav__log(trav_log_level level, const char *fmt, ...)
#ifdef __GNUC__
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* Number of threads to use for a parallel region: n_threads > 0 as given,
 * 0 = the OpenMP default, always 1 without OpenMP. */
static inline int trav__threads(int n_threads)
{
#ifdef _OPENMP
    return n_threads > 0 ? n_threads : omp_get_max_threads();
#else
    (void)n_threads;
    return 1;
#endif
}

/* The allocator of the C files of lib/ (lib/alloc.c): malloc, calloc, realloc, strdup,
 * aligned_alloc and posix_memalign with a fault-injection hook.  Freed with
 * free().  trav__alloc_fail_after(n) makes the n-th allocation from now fail
 * once (0: never) and resets trav__alloc_count(), the allocations since; for
 * tests only (tests/test_alloc_fail.c). */
void *trav__malloc(size_t n);
void *trav__calloc(size_t n, size_t size);
void *trav__realloc(void *p, size_t n);
char *trav__strdup(const char *s);
void *trav__aligned_alloc(size_t align, size_t n);
int trav__posix_memalign(void **p, size_t align, size_t n);
void trav__alloc_fail_after(long n);
long trav__alloc_count(void);

/* pi, for the modules that need it (M_PI is not ISO C). */
#define TRAV__PI 3.14159265358979323846

/* Programmer-error assertion (never for bad input). */
#include <assert.h>
#define TRAV_ASSERT(x) assert(x)

#ifdef __cplusplus
}
#endif
#endif
