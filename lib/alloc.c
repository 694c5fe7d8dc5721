/* The library's allocator (lib/internal.h): every allocation of the C files of lib/ goes
 * through these, so a test can make the N-th one fail (SQLite's habit) and
 * check that each failure gives a clean TRAV_E_NOMEM, no leak (ASan) and no
 * partial output: tests/test_alloc_fail.c.  Disarmed (the default) the cost
 * is one relaxed atomic load and add per allocation. */
#include "internal.h"

#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

static atomic_long g_countdown; /* > 0: the allocation that brings it to 0 fails */
static atomic_long g_count;     /* allocations since the last trav__alloc_fail_after */

void trav__alloc_fail_after(long n)
{
    atomic_store(&g_count, 0);
    atomic_store(&g_countdown, n > 0 ? n : 0);
}

long trav__alloc_count(void)
{
    return atomic_load(&g_count);
}

/* 1 when this allocation is the one to fail. */
static int fail_now(void)
{
    atomic_fetch_add_explicit(&g_count, 1, memory_order_relaxed);
    if (atomic_load_explicit(&g_countdown, memory_order_relaxed) <= 0)
        return 0;
    return atomic_fetch_sub(&g_countdown, 1) == 1;
}

void *trav__malloc(size_t n)
{
    return fail_now() ? NULL : malloc(n);
}

void *trav__calloc(size_t n, size_t size)
{
    return fail_now() ? NULL : calloc(n, size);
}

void *trav__realloc(void *p, size_t n)
{
    return fail_now() ? NULL : realloc(p, n);
}

char *trav__strdup(const char *s)
{
    if (fail_now())
        return NULL;
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d)
        memcpy(d, s, n);
    return d;
}

void *trav__aligned_alloc(size_t align, size_t n)
{
    /* aligned_alloc wants a size that is a multiple of the alignment */
    return fail_now() ? NULL : aligned_alloc(align, (n + align - 1) / align * align);
}

int trav__posix_memalign(void **p, size_t align, size_t n)
{
    if (fail_now()) {
        *p = NULL;
        return 12; /* ENOMEM */
    }
    return posix_memalign(p, align, n);
}
