/*
 * trav/common.h - status codes, version, logging and shared types of libtrav.
 *
 * Every libtrav function that can fail returns a trav_status: TRAV_OK (0) on
 * success, a negative code on failure.  trav_strerror() names a code; the
 * message with context (which file, which value, what was expected) goes into
 * the caller's trav_error (trav/error.h), when one is passed.  The library
 * never prints and never exits; install a log callback with
 * trav_set_log_fn() to receive its (rare) diagnostic messages.
 *
 * Units are SI throughout (metres, seconds, radians, kilograms, joules).
 * Angles: headings are radians, 0 = east (+x), counter-clockwise (towards +y).
 */
#ifndef TRAV_COMMON_H
#define TRAV_COMMON_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(TRAV_BUILD) && defined(__GNUC__)
#define TRAV_API __attribute__((visibility("default")))
#else
#define TRAV_API
#endif

#define TRAV_VERSION_MAJOR 0
#define TRAV_VERSION_MINOR 4
#define TRAV_VERSION_PATCH 0
#define TRAV_VERSION_STRING "0.4.0"

/* Status codes.  Append only; values never change. */
#define TRAV_STATUS_MAP(XX)                                              \
    XX(TRAV_OK, 0, "success")                                            \
    XX(TRAV_E_INVALID, -1, "invalid argument")                           \
    XX(TRAV_E_NOMEM, -2, "out of memory")                                \
    XX(TRAV_E_RANGE, -3, "position outside the terrain")                 \
    XX(TRAV_E_NONFINITE, -4, "non-finite value (NaN or infinity)")       \
    XX(TRAV_E_BUFSIZE, -5, "output buffer too small")                    \
    XX(TRAV_E_IO, -6, "input/output error")                              \
    XX(TRAV_E_FORMAT, -7, "malformed file")                              \
    XX(TRAV_E_VERSION, -8, "unsupported format version")                 \
    XX(TRAV_E_CHECKSUM, -9, "checksum mismatch")                         \
    XX(TRAV_E_SHAPE, -10, "shape mismatch")                              \
    XX(TRAV_E_UNSUPPORTED, -11, "not supported in this build")           \
    XX(TRAV_E_INTERNAL, -12, "internal error")                           \
    XX(TRAV_E_NOTFOUND, -13, "not found")                                \
    XX(TRAV_E_UNREACHABLE, -14, "goal unreachable")                      \
    XX(TRAV_E_CANCELLED, -15, "cancelled by callback")                  \
    XX(TRAV_E_REFUSED, -16, "refused: no route above the safety floor")

typedef enum trav_status {
#define TRAV__STATUS_ENUM(name, value, text) name = value,
    TRAV_STATUS_MAP(TRAV__STATUS_ENUM)
#undef TRAV__STATUS_ENUM
} trav_status;

/* Short English text for a status code ("unknown status" for others).
 * The returned string is static; thread-safe. */
TRAV_API const char *trav_strerror(int status);

/* Symbolic name of a status code, e.g. "TRAV_E_RANGE". Static; thread-safe. */
TRAV_API const char *trav_status_name(int status);

/* Version of the library actually linked (may differ from the header's). */
TRAV_API const char *trav_version(void);

/* CRC-32 (zlib / IEEE 802.3) of n bytes, continuing from crc (0 to start):
 * the checksum of every libtrav file format, and of terrains and vehicle
 * files recorded in a dataset header.  Any size (fed to zlib in pieces). */
TRAV_API uint32_t trav_crc32(uint32_t crc, const void *data, size_t n);

/* What this libtrav was built with: 1 when `name` is one of its features,
 * 0 otherwise.  Names: "bullet" (simulation: trav_sim_*), "openmp"
 * (parallel sweeps and data generation).  Like sqlite's compile options:
 * tests and tools skip what the build left out.  "osmesa" is always 0 here:
 * the core never links OSMesa; the 3-D renders are in libtrav-render, whose
 * trav_render_has_feature("osmesa") (trav_render.h) tells whether they draw. */
TRAV_API int trav_has_feature(const char *name);

/* sizeof the public struct named `type_name` ("trav_grid", "trav_plan_params",
 * ...) in this build of the library, 0 for an unknown name.  For bindings
 * that mirror the structs (python/libtrav checks every ctypes mirror against
 * it when it loads the library), so that a library and a binding of
 * different versions refuse to work together instead of corrupting memory.
 * ABI rule (docs/architecture.md): while the version is 0.x, the soname is
 * libtrav.so.0.MINOR and MINOR goes up with every change of a public
 * signature or struct. */
TRAV_API size_t trav_abi_sizeof(const char *type_name);

/* Log levels for the optional log callback. */
typedef enum trav_log_level {
    TRAV_LOG_DEBUG = 0,
    TRAV_LOG_INFO = 1,
    TRAV_LOG_WARN = 2,
    TRAV_LOG_ERROR = 3
} trav_log_level;

typedef void (*trav_log_fn)(trav_log_level level, const char *msg, void *ud);

/* Install a process-wide log callback (NULL to silence, the default).
 * Not thread-safe with respect to concurrent logging: set it once at start-up. */
TRAV_API void trav_set_log_fn(trav_log_fn fn, void *ud);

/* Largest n_threads any call accepts (0 = the OpenMP default). */
#define TRAV_MAX_THREADS 1024

/* Progress callback used by long operations (sweeps, simulations).
 * done/total are in the operation's own units (documented per call).
 * Return non-zero to cancel; the operation then returns TRAV_E_CANCELLED. */
typedef int (*trav_progress_fn)(double done, double total, void *ud);

/* A pose on the terrain: position in map coordinates (metres) and heading
 * (radians, 0 = east, counter-clockwise). */
typedef struct trav_pose {
    double x_m;
    double y_m;
    double heading_rad;
} trav_pose;

#ifdef __cplusplus
}
#endif
#endif /* TRAV_COMMON_H */
