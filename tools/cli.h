/* Shared helpers for the trav subcommands (tools/ uses only the public API). */
#ifndef TRAV_TOOLS_CLI_H
#define TRAV_TOOLS_CLI_H

#include <stddef.h>
#include <signal.h>
#include <stdio.h>
#include <trav.h>

/* pi (M_PI is not ISO C) */
#define CLI_PI 3.14159265358979323846

/* Exit codes of every subcommand. */
#define CLI_OK 0
#define CLI_FAIL 1   /* the operation failed (bad input file, no path, ...) */
#define CLI_USAGE 2  /* bad command line */
#define CLI_REFUSED 3 /* trav plan: no route above the safety floor (--min-l) */

/* Print "trav: error: ..." to stderr. Returns CLI_FAIL. */
int cli_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
/* Print "trav <cmd>: usage error: ...\n(see trav <cmd> --help)". Returns CLI_USAGE. */
int cli_usage_error(const char *cmd, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
/* Print a non-fatal warning. */
void cli_warn(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* Parse a number for option `flag`; rejects trailing junk, NaN, inf and
 * values outside [lo, hi] with a message. Return 0 on success, -1 on error.
 * (The commands' option tables call them: tools/cli_opts.h.) */
int cli_parse_double(const char *flag, const char *s, double lo, double hi, double *out);
int cli_parse_int(const char *flag, const char *s, long lo, long hi, long *out);
/* Parse "X,Y". */
int cli_parse_xy(const char *flag, const char *s, double *x, double *y);

/* Data files shipped with libtrav (docs/inputs.md): the network weights and
 * the vehicle descriptions, installed under PREFIX/share/libtrav/ by `make
 * install` (weights/NAME.trvw, vehicles/NAME.ini).
 *
 * cli_find_weights: `given` (--weights) when not NULL: a path is used as
 * it is; a bare NAME that is no file is searched as weights/NAME(.trvw).
 * Else $TRAV_WEIGHTS when set, else weights/trav-default.trvw searched in
 * ./, next to the executable (BIN/../share/libtrav/, then BIN/../ for a
 * source tree) and in the compiled-in TRAV_SHARE_DIR.
 * cli_find_vehicle: a path as it is; a bare NAME that is no file is searched
 * as vehicles/NAME(.ini) in the same places.
 * Both write the file to use into out[n] and return 0, or print an error
 * listing every place searched and return CLI_FAIL. */
int cli_find_weights(const char *given, char *out, size_t n);
int cli_find_vehicle(const char *given, char *out, size_t n);
/* The compiled-in share directory (TRAV_SHARE_DIR, PREFIX/share/libtrav). */
const char *cli_share_dir(void);

/* The first LineString of a GeoJSON text (a geometry, a Feature or a
 * FeatureCollection; MultiPoint, Polygon, ... features are skipped): *xy
 * receives 2 * *n malloc'd doubles (x, y; a third coordinate is dropped).
 * 0 on success; -1 with why[] filled (no LineString, naming the geometry
 * types found; malformed coordinates; out of memory). */
int cli_geojson_linestring(const char *text, double **xy, size_t *n, char *why, size_t why_n);
/* The whole file, NUL-terminated (malloc'd; *len its size, may be NULL), or
 * NULL with errno set (ENOMEM: larger than 1 GB or out of memory). */
char *cli_slurp(const char *path, size_t *len);
/* text past a UTF-8 byte-order mark (editors on Windows write one). */
const char *cli_skip_bom(const char *text);
/* The number array properties.KEY of the Feature whose geometry is that first
 * LineString: *vals receives *n malloc'd doubles.  0 found; 1 absent (no
 * such key, no properties, a bare geometry); -1 with why[] filled (not an
 * array of numbers, no LineString). */
int cli_geojson_linestring_numbers(const char *text, const char *key, double **vals, size_t *n,
                                   char *why, size_t why_n);

/* Wall-clock seconds (monotonic). */
double cli_now(void);

/* A text output written crash-safe (tools/cli_out.c): cli_out_open creates
 * a temporary beside PATH (trav/outfile.h; "-" or NULL: stdout); write to
 * o.f; cli_out_close(&o, ok) flushes and, when ok and every write succeeded,
 * fsyncs and renames it over PATH, else removes it.  Both return CLI_OK or
 * print the error and return CLI_FAIL
 * (cli_out_close with ok = 0 prints nothing: the caller reported why). */
/* SIGINT / SIGTERM (tools/cli_signal.c): cli_signals_install records either
 * in cli_stop (the signal number; 0 = none), saving the old handlers in old[2]
 * (NULL: not saved) for cli_signals_restore; cli_stop_requested() polls it. */
extern volatile sig_atomic_t cli_stop;
void cli_signals_install(struct sigaction old[2]);
void cli_signals_restore(const struct sigaction old[2]);
int cli_stop_requested(void);

typedef struct cli_out {
    FILE *f;
    struct trav_outfile *of; /* the temporary (trav/outfile.h); NULL for stdout */
} cli_out;
int cli_out_open(cli_out *o, const char *path);
int cli_out_close(cli_out *o, int ok);

/* Check an output path before any work (tools/cli_out.c): its directory
 * exists and is writable, the path is no directory and not one of the
 * n inputs (the same file, by device and inode).  `what` names the option
 * ("-o", "--dump-raw").  CLI_OK, or prints the problem and returns CLI_FAIL.
 * "-" (stdout) passes. */
int cli_check_output(const char *what, const char *path, const char *const *inputs, size_t n);

/* Subcommands: each lives in tools/cmd_<name>.c.  They are weak so that the
 * program links while a command is not built (trav then says so). */
#define CLI_CMD(name) int cmd_##name(int argc, char **argv) __attribute__((weak))
CLI_CMD(terrain);
CLI_CMD(render);
CLI_CMD(sim);
CLI_CMD(dataset);
CLI_CMD(sweep);
CLI_CMD(plan);
CLI_CMD(maps);
CLI_CMD(compare);
/* trav sim validate (tools/cmd_sim_validate.c) */
int cmd_sim_validate(int argc, char **argv);
int cmd_sim_fingerprint(int argc, char **argv); /* trav sim fingerprint, same file */
#undef CLI_CMD

#endif
