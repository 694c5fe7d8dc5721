/* Shared helpers for the trav subcommands. */
#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

int cli_error(const char *fmt, ...)
{
    va_list ap;
    fputs("trav: error: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    return CLI_FAIL;
}

void cli_warn(const char *fmt, ...)
{
    va_list ap;
    fputs("trav: warning: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

int cli_usage_error(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "trav %s: usage error: ", cmd);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\n(see 'trav %s --help')\n", cmd);
    return CLI_USAGE;
}

int cli_parse_double(const char *flag, const char *s, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end != '\0' || errno == ERANGE || !isfinite(v)) {
        fprintf(stderr, "trav: error: %s expects a number, got '%s'\n", flag, s);
        return -1;
    }
    if (v < lo || v > hi) {
        fprintf(stderr, "trav: error: %s %s is outside [%g, %g]\n", flag, s, lo, hi);
        return -1;
    }
    *out = v;
    return 0;
}

int cli_parse_int(const char *flag, const char *s, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (end == s || *end != '\0' || errno == ERANGE) {
        fprintf(stderr, "trav: error: %s expects an integer, got '%s'\n", flag, s);
        return -1;
    }
    if (v < lo || v > hi) {
        fprintf(stderr, "trav: error: %s %s is outside [%ld, %ld]\n", flag, s, lo, hi);
        return -1;
    }
    *out = v;
    return 0;
}

int cli_parse_xy(const char *flag, const char *s, double *x, double *y)
{
    const char *comma = strchr(s, ',');
    if (!comma) {
        fprintf(stderr, "trav: error: %s expects X,Y, got '%s'\n", flag, s);
        return -1;
    }
    char buf[128];
    size_t n = (size_t)(comma - s);
    if (n >= sizeof buf) n = sizeof buf - 1;
    memcpy(buf, s, n);
    buf[n] = '\0';
    if (cli_parse_double(flag, buf, -1e12, 1e12, x) != 0) return -1;
    return cli_parse_double(flag, comma + 1, -1e12, 1e12, y);
}

double cli_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
