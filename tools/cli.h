/* Shared helpers for the trav subcommands (tools/ uses only the public API). */
#ifndef TRAV_TOOLS_CLI_H
#define TRAV_TOOLS_CLI_H

#include <trav.h>

/* Exit codes of every subcommand. */
#define CLI_OK 0
#define CLI_FAIL 1   /* the operation failed (bad input file, no path, ...) */
#define CLI_USAGE 2  /* bad command line */

/* Print "trav: error: ..." to stderr. Returns CLI_FAIL. */
int cli_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
/* Print "trav <cmd>: usage error: ...\n(see trav <cmd> --help)". Returns CLI_USAGE. */
int cli_usage_error(const char *cmd, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
/* Print a non-fatal warning. */
void cli_warn(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* Parse a number for option `flag`; rejects trailing junk, NaN, inf and
 * values outside [lo, hi] with a message. Return 0 on success, -1 on error. */
int cli_parse_double(const char *flag, const char *s, double lo, double hi, double *out);
int cli_parse_int(const char *flag, const char *s, long lo, long hi, long *out);
/* Parse "X,Y". */
int cli_parse_xy(const char *flag, const char *s, double *x, double *y);

/* Wall-clock seconds (monotonic). */
double cli_now(void);

/* Subcommands: each lives in tools/cmd_<name>.c.  They are weak so that the
 * program links while a command is not built (trav then says so). */
#define CLI_CMD(name) int cmd_##name(int argc, char **argv) __attribute__((weak))
CLI_CMD(terrain);
CLI_CMD(render);
CLI_CMD(sim);
CLI_CMD(dataset);
CLI_CMD(sweep);
CLI_CMD(plan);
CLI_CMD(compare);
/* trav sim validate (tools/cmd_sim_validate.c) */
int cmd_sim_validate(int argc, char **argv);
#undef CLI_CMD

#endif
