/* For tests/test_alloc_fail.c only: the global operator new and delete over
 * the library's allocator (lib/alloc.c), so that the allocations of lib/'s
 * C++ (the simulation's new and std::vector) are counted and failed by
 * trav__alloc_fail_after like those of its C files; a failure throws
 * std::bad_alloc, as the standard's operator new does.  (Bullet's own
 * allocations go through lib/alloc.c by lib/sim_alloc.cpp, in every
 * program.)  The library never replaces operator new: only this test's
 * executable does, with default visibility so that the shared libraries it
 * loads use it too. */
#include "internal.h"

#include <cstddef>
#include <cstdlib>
#include <new>

#define EXPORT __attribute__((visibility("default")))

static void *alloc(std::size_t n)
{
    return trav__malloc(n ? n : 1);
}

static void *alloc_aligned(std::size_t n, std::align_val_t a)
{
    std::size_t al = (std::size_t)a < sizeof(void *) ? sizeof(void *) : (std::size_t)a;
    void *p = nullptr;
    return trav__posix_memalign(&p, al, n ? n : 1) == 0 ? p : nullptr;
}

static void *or_throw(void *p)
{
    if (!p) throw std::bad_alloc();
    return p;
}

EXPORT void *operator new(std::size_t n) { return or_throw(alloc(n)); }
EXPORT void *operator new[](std::size_t n) { return or_throw(alloc(n)); }
EXPORT void *operator new(std::size_t n, const std::nothrow_t &) noexcept { return alloc(n); }
EXPORT void *operator new[](std::size_t n, const std::nothrow_t &) noexcept { return alloc(n); }
EXPORT void *operator new(std::size_t n, std::align_val_t a) { return or_throw(alloc_aligned(n, a)); }
EXPORT void *operator new[](std::size_t n, std::align_val_t a) { return or_throw(alloc_aligned(n, a)); }
EXPORT void *operator new(std::size_t n, std::align_val_t a, const std::nothrow_t &) noexcept
{
    return alloc_aligned(n, a);
}
EXPORT void *operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t &) noexcept
{
    return alloc_aligned(n, a);
}

EXPORT void operator delete(void *p) noexcept { free(p); }
EXPORT void operator delete[](void *p) noexcept { free(p); }
EXPORT void operator delete(void *p, std::size_t) noexcept { free(p); }
EXPORT void operator delete[](void *p, std::size_t) noexcept { free(p); }
EXPORT void operator delete(void *p, const std::nothrow_t &) noexcept { free(p); }
EXPORT void operator delete[](void *p, const std::nothrow_t &) noexcept { free(p); }
EXPORT void operator delete(void *p, std::align_val_t) noexcept { free(p); }
EXPORT void operator delete[](void *p, std::align_val_t) noexcept { free(p); }
EXPORT void operator delete(void *p, std::size_t, std::align_val_t) noexcept { free(p); }
EXPORT void operator delete[](void *p, std::size_t, std::align_val_t) noexcept { free(p); }
EXPORT void operator delete(void *p, std::align_val_t, const std::nothrow_t &) noexcept { free(p); }
EXPORT void operator delete[](void *p, std::align_val_t, const std::nothrow_t &) noexcept { free(p); }
