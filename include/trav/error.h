/*
 * trav/error.h - optional error detail for fallible calls.
 *
 * Calls whose failure needs context (which file, which cell, which pose) take
 * a trav_error *err as their last argument.  It may be NULL.  On failure the
 * call fills it with the status and a one-line message such as
 * "height at row 12, col 40 is NaN"; on success it is left untouched.
 * The struct is caller-owned, so this is thread-safe without any global state.
 */
#ifndef TRAV_ERROR_H
#define TRAV_ERROR_H

#include "common.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TRAV_ERRMSG_MAX 512

typedef struct trav_error {
    int status;                 /* a trav_status, TRAV_OK when cleared */
    char msg[TRAV_ERRMSG_MAX];  /* NUL-terminated, never longer */
} trav_error;

/* Reset to TRAV_OK with an empty message. NULL is a no-op. */
TRAV_API void trav_error_clear(trav_error *err);

/* Fill err (if non-NULL) with status and a printf-style message; returns status
 * so that library code can write `return trav_error_set(err, TRAV_E_RANGE, ...)`.
 * Exposed for tools and bindings that report errors the same way. */
TRAV_API int trav_error_set(trav_error *err, int status, const char *fmt, ...)
#ifdef __GNUC__
    __attribute__((format(printf, 3, 4)))
#endif
    ;

#ifdef __cplusplus
}
#endif
#endif /* TRAV_ERROR_H */
