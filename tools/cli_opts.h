/* Table-driven command-line options for the trav subcommands, in the house
 * pattern of lib/vehicle.c's KEYS[]: one row per option gives its names,
 * what its value is, where in the command's options struct it goes, the
 * accepted range and its --help line.  From the table cli_opts_parse builds
 * getopt_long's option array and short-option string, parses and checks
 * every value (the messages of cli_parse_double / cli_parse_int, usage
 * errors exit 2) and cli_opts_help prints the option lines of --help.
 *
 * A file writes its table with the row macros below after defining
 * CLI_OPTS_OF as its options struct; each macro gives the designators of
 * one row, inside the row's braces, so a row can add more:
 *
 *     #define CLI_OPTS_OF sweep_opts
 *     static const cli_opt OPTS[] = {
 *         {CLI_INT("band", 0, band, 1, 65535, "N", "band of the DEM")},
 *         {CLI_FLAG("exact", 0, sampling, TRAV_SWEEP_SAMPLING_PATCH, "..."),
 *          CLI_SEEN(n_sampling_opts)},
 *         {CLI_CUSTOM("part", 0, parse_part, "I/N", "...")},
 *         {CLI_HELP('h')},
 *         {CLI_END},
 *     };
 *     #undef CLI_OPTS_OF
 *
 * What stays in the command's file: the checks across options, the
 * required ones, and the callbacks of the values that are more than a
 * number in a range (--region, --part I/N, lists with a uniqueness check). */
#ifndef TRAV_TOOLS_CLI_OPTS_H
#define TRAV_TOOLS_CLI_OPTS_H

#include <stddef.h>
#include <stdio.h>

typedef enum {
    CLI_OPT_END = 0, /* ends the table */
    CLI_OPT_FLAG,    /* no value: the integer at off (an int, long or enum, by
                        size) becomes ival */
    CLI_OPT_INT,     /* cli_parse_int in [lo, hi] into the integer at off */
    CLI_OPT_DOUBLE,  /* cli_parse_double in [lo, hi] */
    CLI_OPT_STRING,  /* the argument itself (a const char *) */
    CLI_OPT_LIST,    /* "A,B,C": cli_parse_list into the double[max] at off, the
                        count into the int at off_n */
    CLI_OPT_XY,      /* "X,Y": cli_parse_xy into the double[2] at off */
    CLI_OPT_ENUM,    /* one of names[]: its value into the integer at off; another
                        word is the usage error `bad` (one %s: the word) */
    CLI_OPT_CUSTOM,  /* fn parses the value (arg NULL for an option without) */
    CLI_OPT_HELP,    /* the command's help printer; cli_opts_parse returns -1 */
    CLI_OPT_NOTE     /* no option: a line of --help only (label and help) */
} cli_opt_kind;

typedef struct {
    const char *name;
    int value;
} cli_enum;

typedef struct cli_opt cli_opt;
/* What a row's callback gets: the option's value (NULL for an option
 * without one), its row and the command ("sweep", for the messages). */
typedef struct {
    const char *value;
    const cli_opt *opt;
    const char *cmd;
} cli_arg;
/* A row's callback: a->value into opts.  0, or the exit status after
 * printing the error (CLI_USAGE, or CLI_FAIL for a file it could not read).
 * On a row that is not CLI_OPT_CUSTOM it runs after the value was parsed and
 * stored (a check across the values so far). */
typedef int (*cli_opt_fn)(const cli_arg *a, void *opts);

struct cli_opt {
    const char *name;     /* long name, "center|centre" for aliases; NULL: none */
    int shortc;           /* short option character; 0: none */
    cli_opt_kind kind;
    size_t off, size;     /* the destination in the options struct */
    double lo, hi;        /* accepted range (INT, DOUBLE, LIST elements) */
    const char *why;      /* INT, DOUBLE: NULL, or a usage error after the message
                             of a bad value ("--dt must be in [1e-4, 0.05] s") */
    const char *arg;      /* the value's name in --help ("N"); CUSTOM: NULL = no value */
    const char *help;     /* --help text ('\n' between lines); NULL: not listed */
    const char *label;    /* --help label instead of "-s, --name ARG" */
    long ival;            /* FLAG: the value set */
    int max;              /* LIST: most elements */
    size_t off_n;         /* LIST: the int count */
    size_t seen;          /* 1 + the offset of an int counting the option's
                             uses; 0: none (CLI_SEEN) */
    const cli_enum *names; /* ENUM: the words, ended by {NULL, 0} */
    const char *bad;       /* ENUM: the usage error for another word */
    cli_opt_fn fn;
    unsigned only;         /* the subcommands (cli_cmd.sub_bit) it applies to; 0: all.
                              Elsewhere it is the usage error "option '--x' does
                              not apply to 'CMD'" */
};

/* A command: its table and how its usage errors read. */
typedef struct {
    const char *cmd;        /* "sweep", "sim truth": "trav CMD: usage error: ..." */
    const char *sub;        /* NULL, or a prefix of the messages ("procedural") */
    const cli_opt *opts;
    void (*help)(void);     /* what CLI_OPT_HELP rows print */
    unsigned sub_bit;       /* this subcommand's bit of the rows' `only` masks */
} cli_cmd;

#define CLI_DST_(f) .off = offsetof(CLI_OPTS_OF, f), .size = sizeof(((CLI_OPTS_OF *)0)->f)
/* 0, and a compile error unless field f has type `type` */
#define CLI_TYPED_(type, f) (0 * sizeof((type *){0} = &((CLI_OPTS_OF *)0)->f))
#define CLI_TYPED_XY_(f) (0 * sizeof((double(*)[2]){0} = &((CLI_OPTS_OF *)0)->f))

#define CLI_FLAG(nm, sc, f, v, hp) \
    .name = nm, .shortc = sc, .kind = CLI_OPT_FLAG, CLI_DST_(f), .ival = v, .help = hp
#define CLI_INT(nm, sc, f, l, h, a, hp) \
    .name = nm, .shortc = sc, .kind = CLI_OPT_INT, CLI_DST_(f), .lo = l, .hi = h, .arg = a, \
    .help = hp
#define CLI_DOUBLE(nm, sc, f, l, h, a, hp) \
    .name = nm, .shortc = sc, .kind = CLI_OPT_DOUBLE, CLI_DST_(f) + CLI_TYPED_(double, f), \
    .lo = l, .hi = h, .arg = a, .help = hp
#define CLI_STRING(nm, sc, f, a, hp) \
    .name = nm, .shortc = sc, .kind = CLI_OPT_STRING, CLI_DST_(f) + CLI_TYPED_(const char *, f), \
    .arg = a, .help = hp
#define CLI_LIST(nm, sc, f, n, mx, l, h, a, hp) \
    .name = nm, .shortc = sc, .kind = CLI_OPT_LIST, CLI_DST_(f) + CLI_TYPED_(double, f[0]), \
    .off_n = offsetof(CLI_OPTS_OF, n) + CLI_TYPED_(int, n), .max = mx, .lo = l, .hi = h, \
    .arg = a, .help = hp
#define CLI_XY(nm, sc, f, a, hp) \
    .name = nm, .shortc = sc, .kind = CLI_OPT_XY, CLI_DST_(f) + CLI_TYPED_XY_(f), \
    .arg = a, .help = hp
#define CLI_ENUM(nm, sc, f, words, why, a, hp) \
    .name = nm, .shortc = sc, .kind = CLI_OPT_ENUM, CLI_DST_(f), .names = words, .bad = why, \
    .arg = a, .help = hp
#define CLI_CUSTOM(nm, sc, cb, a, hp) \
    .name = nm, .shortc = sc, .kind = CLI_OPT_CUSTOM, .fn = cb, .arg = a, .help = hp
#define CLI_HELP(sc) .name = "help", .shortc = sc, .kind = CLI_OPT_HELP
/* a --help line that is no option of its own (lb NULL: hp as it is) */
#define CLI_NOTE(lb, hp) .kind = CLI_OPT_NOTE, .label = lb, .help = hp
#define CLI_END .kind = CLI_OPT_END
/* count the uses of the row's option in the int field f */
#define CLI_SEEN(f) .seen = 1 + offsetof(CLI_OPTS_OF, f) + CLI_TYPED_(int, f)

/* Parse argv's options into opts by c's table (getopt_long, GNU argument
 * order: the operands are moved after the options).  0 to go on, with
 * optind at the first operand; -1 after --help was printed; else the exit
 * status after printing the error: CLI_USAGE ("unknown option '--x'",
 * "option '--x' needs a value", a value out of range, ...) or what a
 * callback returned. */
int cli_opts_parse(const cli_cmd *c, int argc, char **argv, void *opts);

/* The option lines of --help: every row with a help text (and every NOTE)
 * in table order, as "  -s, --name ARG" (short_col: "      --name ARG" for
 * a row without a short option; else "  --name ARG"), the text from column
 * col (two spaces after a longer label), its further lines indented to col. */
void cli_opts_help(FILE *f, const cli_opt *t, int col, int short_col);

/* "A,B,C" for option `flag` of command cmd: every element a number in [lo,
 * hi] (cli_parse_double), at most max of them, into out[], their count into
 * *n; an empty element ("1,,2") is a usage error.  0, or -1 after the
 * message. */
int cli_parse_list(const char *cmd, const char *flag, const char *s, double lo, double hi,
                   double *out, int max, int *n);

#endif
