/* Status codes, version and the optional log callback. */
#include "trav/common.h"
#include "trav/error.h"
#include "internal.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

const char *trav_strerror(int status)
{
    switch (status) {
#define TRAV__STATUS_TEXT(name, value, text) case value: return text;
        TRAV_STATUS_MAP(TRAV__STATUS_TEXT)
#undef TRAV__STATUS_TEXT
    default: return "unknown status";
    }
}

const char *trav_status_name(int status)
{
    switch (status) {
#define TRAV__STATUS_NAME(name, value, text) case value: return #name;
        TRAV_STATUS_MAP(TRAV__STATUS_NAME)
#undef TRAV__STATUS_NAME
    default: return "TRAV_E_UNKNOWN";
    }
}

const char *trav_version(void) { return TRAV_VERSION_STRING; }

int trav_has_feature(const char *name)
{
    if (!name) return 0;
#ifdef TRAV_WITH_BULLET
    if (!strcmp(name, "bullet")) return 1;
#endif
#ifdef _OPENMP
    if (!strcmp(name, "openmp")) return 1;
#endif
    return 0;
}

static trav_log_fn g_log_fn;
static void *g_log_ud;

void trav_set_log_fn(trav_log_fn fn, void *ud)
{
    g_log_fn = fn;
    g_log_ud = ud;
}

void trav__log(trav_log_level level, const char *fmt, ...)
{
    if (!g_log_fn)
        return;
    char buf[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    g_log_fn(level, buf, g_log_ud);
}

void trav_error_clear(trav_error *err)
{
    if (!err)
        return;
    err->status = TRAV_OK;
    err->msg[0] = '\0';
}

int trav_error_set(trav_error *err, int status, const char *fmt, ...)
{
    if (!err)
        return status;
    err->status = status;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    va_end(ap);
    return status;
}
