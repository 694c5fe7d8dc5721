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

/* pi, for the modules that need it (M_PI is not ISO C). */
#define TRAV__PI 3.14159265358979323846

/* Programmer-error assertion (never for bad input). */
#include <assert.h>
#define TRAV_ASSERT(x) assert(x)

#ifdef __cplusplus
}
#endif
#endif
