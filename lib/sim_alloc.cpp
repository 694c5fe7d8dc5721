/* Bullet's allocations through the library's allocator (lib/alloc.c), so
 * that an allocation failure in the simulation, real or injected by
 * tests/test_alloc_fail.c, ends in a clean TRAV_E_NOMEM (docs/architecture.md,
 * Allocation).
 *
 * Bullet allocates everything through btAlignedAlloc and never checks for
 * NULL.  Its default aligned allocator over-allocates with a raw allocator
 * (malloc), keeps the raw pointer in front of the aligned block and frees it
 * with the raw free (free).  We replace that raw pair with
 * btAlignedAllocSetCustom, not the aligned pair: our blocks are malloc
 * blocks like the default's, so blocks allocated before the hook is set
 * and freed after it (or the reverse) stay interchangeable, and a program
 * that uses Bullet's default allocator beside libtrav is not affected
 * (only, out of memory, it gets std::bad_alloc where it dereferenced NULL).
 * The aligned layer, its zeroing included, stays Bullet's own, so the bytes
 * Bullet sees are the same (the simulator fingerprints do not move).
 *
 * Bullet's allocator is process-global: the hook is set once, on the first
 * trav_sim_create (std::call_once: thread-safe among libtrav's callers; a
 * Bullet allocation that another thread makes at that very moment gets one
 * of two interchangeable functions), and set back to Bullet's default when
 * libtrav is unloaded.  A program that installs its own raw allocator with
 * btAlignedAllocSetCustom conflicts with libtrav (the last one wins; blocks
 * would be freed by the other's function): it should use
 * btAlignedAllocSetCustomAligned, whose functions are called instead of the
 * raw pair (Bullet's allocations then bypass libtrav's allocator: not
 * counted, not failed by the injection, NULL not turned into an exception).
 *
 * On failure the hook throws std::bad_alloc (Bullet would dereference a
 * NULL); every extern "C" entry of the simulation catches it
 * (sim_internal.h, TRY_END).  Unwinding through Bullet frees what Bullet's
 * objects own (its arrays are RAII), except in constructors that allocate
 * several blocks into raw pointers (btDefaultCollisionConfiguration: 17
 * besides its own; btDiscreteDynamicsWorld: its island manager, then its
 * island callback): a failure half-way leaks the blocks already allocated.
 * SimBulletBuild (sim_world.h, bt_new) records the blocks allocated while
 * one object is constructed on this thread and frees those still live when
 * the constructor throws: a Bullet constructor touches no other object, so
 * everything it allocated belongs to the failed object. */
#include "internal.h"
#include "sim_world.h"

#include <LinearMath/btAlignedAllocator.h>

#include <cstdlib>
#include <mutex>
#include <new>

namespace {

thread_local SimBulletBuild *t_build = nullptr;

void *bt_alloc(size_t n)
{
    /* calloc: Bullet's default raw allocator zeroes its blocks too */
    void *p = trav__calloc(1, n);
    if (!p) throw std::bad_alloc();
    if (SimBulletBuild *b = t_build) b->record(p);
    return p;
}

void bt_free(void *p)
{
    if (SimBulletBuild *b = t_build) b->forget(p);
    free(p);
}

std::once_flag g_once;
bool g_installed = false;

/* libtrav unloaded (dlclose) while Bullet stays: Bullet's default again,
 * rather than pointers into unmapped code (the blocks are malloc blocks). */
struct Uninstall {
    ~Uninstall()
    {
        if (g_installed) btAlignedAllocSetCustom(nullptr, nullptr);
    }
} g_uninstall;

} // namespace

void sim_bullet_alloc_install()
{
    std::call_once(g_once, [] {
        btAlignedAllocSetCustom(bt_alloc, bt_free);
        g_installed = true;
    });
}

SimBulletBuild::SimBulletBuild()
{
    /* nested (a Bullet constructor that builds another through bt_new):
     * the outer scope records for both */
    if (!t_build) {
        t_build = this;
        active_ = true;
    }
}

SimBulletBuild::~SimBulletBuild()
{
    if (!active_) return;
    t_build = nullptr;
    /* not committed: the constructor threw; what it allocated and did not
     * free while unwinding (its members' and storage's destructors ran) is
     * the orphans' */
    for (int k = 0; k < n_; k++) free(blocks_[k]);
}

void SimBulletBuild::record(void *p)
{
    /* beyond MAX blocks (no Bullet constructor comes near) the rest would
     * leak on a failure */
    if (n_ < MAX) blocks_[n_++] = p;
}

void SimBulletBuild::forget(void *p)
{
    for (int k = n_; k-- > 0;)
        if (blocks_[k] == p) {
            blocks_[k] = blocks_[--n_];
            return;
        }
}
