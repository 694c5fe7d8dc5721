/* Table-driven command-line options (tools/cli_opts.h). */
#include "cli_opts.h"
#include "cli.h"

#include <getopt.h>
#include <stdio.h>
#include <string.h>

#define MAX_ROWS 96      /* rows of one table */
#define MAX_LONG 128     /* long names, aliases included */
#define LONG_VAL0 256    /* getopt_long's value of row k: LONG_VAL0 + k */

/* "--name" of row d (its first alias), or "-c" for one without a long name. */
static const char *flag_of(const cli_opt *d, char *buf, size_t n)
{
    if (!d->name) {
        snprintf(buf, n, "-%c", d->shortc);
    } else {
        size_t len = strcspn(d->name, "|");
        snprintf(buf, n, "--%.*s", (int)len, d->name);
    }
    return buf;
}

typedef struct {
    struct option lo[MAX_LONG + 1];
    char shorts[2 * MAX_ROWS + 2];
    char names[2048]; /* the aliases of "a|b" names, split */
} getopt_tables;

/* getopt_long's tables from the rows: -1 when they do not fit. */
static int build(const cli_opt *t, getopt_tables *g)
{
    size_t nl = 0, ns = 0, used = 0;
    g->shorts[ns++] = ':'; /* ':' for a missing value, no messages of getopt's own */
    for (int k = 0; t[k].kind != CLI_OPT_END; k++) {
        const cli_opt *d = &t[k];
        if (k >= MAX_ROWS)
            return -1;
        if (d->kind == CLI_OPT_NOTE)
            continue;
        /* a value: every kind but FLAG and HELP; CUSTOM when it names one */
        int has_arg = d->kind == CLI_OPT_FLAG || d->kind == CLI_OPT_HELP ||
                              (d->kind == CLI_OPT_CUSTOM && !d->arg)
                          ? no_argument
                          : required_argument;
        if (d->shortc) {
            g->shorts[ns++] = (char)d->shortc;
            if (has_arg == required_argument)
                g->shorts[ns++] = ':';
        }
        for (const char *p = d->name; p && *p;) {
            size_t len = strcspn(p, "|");
            if (nl >= MAX_LONG || used + len + 1 > sizeof g->names)
                return -1;
            char *nm = g->names + used;
            memcpy(nm, p, len);
            nm[len] = '\0';
            used += len + 1;
            g->lo[nl++] = (struct option){nm, has_arg, NULL, LONG_VAL0 + k};
            p += len + (p[len] == '|');
        }
    }
    g->shorts[ns] = '\0';
    g->lo[nl] = (struct option){NULL, 0, NULL, 0};
    return 0;
}

/* v into the integer of `size` bytes at dst (an int, a long, an int64_t, an
 * enum); -1 for another size. */
static int store_int(char *dst, size_t size, long v)
{
    if (size == sizeof(int)) {
        int i = (int)v;
        memcpy(dst, &i, sizeof i);
    } else if (size == sizeof(long)) {
        memcpy(dst, &v, sizeof v);
    } else if (size == sizeof(long long)) {
        long long l = v;
        memcpy(dst, &l, sizeof l);
    } else {
        return -1;
    }
    return 0;
}

/* Parse and store the value of row d. */
static int apply(const cli_cmd *c, const cli_opt *d, const char *arg, void *opts)
{
    char flag[80];
    flag_of(d, flag, sizeof flag);
    char *dst = (char *)opts + d->off;
    long lv;
    int rc = 0;
    switch (d->kind) {
    case CLI_OPT_FLAG:
        rc = store_int(dst, d->size, d->ival);
        break;
    case CLI_OPT_INT:
        if (cli_parse_int(flag, arg, (long)d->lo, (long)d->hi, &lv))
            return d->why ? cli_usage_error(c->cmd, "%s", d->why) : CLI_USAGE;
        rc = store_int(dst, d->size, lv);
        break;
    case CLI_OPT_DOUBLE:
        if (cli_parse_double(flag, arg, d->lo, d->hi, (double *)(void *)dst))
            return d->why ? cli_usage_error(c->cmd, "%s", d->why) : CLI_USAGE;
        break;
    case CLI_OPT_STRING:
        memcpy(dst, &arg, sizeof arg);
        break;
    case CLI_OPT_LIST:
        if (cli_parse_list(c->cmd, flag, arg, d->lo, d->hi, (double *)(void *)dst, d->max,
                           (int *)(void *)((char *)opts + d->off_n)))
            return CLI_USAGE;
        break;
    case CLI_OPT_XY: {
        double *xy = (double *)(void *)dst;
        if (cli_parse_xy(flag, arg, &xy[0], &xy[1]))
            return CLI_USAGE;
        break;
    }
    case CLI_OPT_ENUM: {
        const cli_enum *e = d->names;
        while (e->name && strcmp(e->name, arg))
            e++;
        if (!e->name)
            return cli_usage_error(c->cmd, d->bad, arg);
        rc = store_int(dst, d->size, e->value);
        break;
    }
    case CLI_OPT_CUSTOM:
        if ((rc = d->fn(&(cli_arg){arg, d, c->cmd}, opts)) != 0)
            return rc;
        break;
    case CLI_OPT_HELP:
        c->help();
        return -1;
    default:
        rc = -1;
    }
    if (rc)
        return cli_error("internal: option %s of 'trav %s': bad table row", flag, c->cmd);
    if (d->seen)
        ((int *)(void *)((char *)opts + d->seen - 1))[0]++;
    if (d->fn && d->kind != CLI_OPT_CUSTOM)
        return d->fn(&(cli_arg){arg, d, c->cmd}, opts);
    return 0;
}

int cli_opts_parse(const cli_cmd *c, int argc, char **argv, void *opts)
{
    getopt_tables g;
    if (build(c->opts, &g) != 0)
        return cli_error("internal: the option table of 'trav %s' is too large", c->cmd);
    const char *pre = c->sub ? c->sub : "", *sep = c->sub ? ": " : "";
    optind = 0; /* GNU: full re-initialisation */
    opterr = 0;
    int ch;
    while ((ch = getopt_long(argc, argv, g.shorts, g.lo, NULL)) != -1) {
        /* optopt: the short option at fault, or the row's value of a long one
         * (0 for an unknown or ambiguous long name: argv[optind - 1]) */
        int is_short = optopt > 0 && optopt < LONG_VAL0;
        if (ch == '?' && is_short)
            return cli_usage_error(c->cmd, "%s%sunknown option '-%c'", pre, sep, optopt);
        if (ch == '?')
            return cli_usage_error(c->cmd, "%s%sunknown option '%s'", pre, sep, argv[optind - 1]);
        if (ch == ':' && is_short)
            return cli_usage_error(c->cmd, "%s%soption '-%c' needs a value", pre, sep, optopt);
        if (ch == ':')
            return cli_usage_error(c->cmd, "%s%soption '%s' needs a value", pre, sep,
                                   argv[optind - 1]);
        const cli_opt *d = NULL;
        if (ch >= LONG_VAL0) {
            d = &c->opts[ch - LONG_VAL0];
        } else {
            for (d = c->opts; d->kind != CLI_OPT_END && d->shortc != ch; d++)
                ;
        }
        char flag[80];
        if (d->only && !(d->only & c->sub_bit))
            return cli_usage_error(c->cmd, "option '%s' does not apply to '%s'",
                                   flag_of(d, flag, sizeof flag), c->cmd);
        int rc = apply(c, d, optarg, opts);
        if (rc)
            return rc;
    }
    return 0;
}

void cli_opts_help(FILE *f, const cli_opt *t, int col, int short_col)
{
    for (const cli_opt *d = t; d->kind != CLI_OPT_END; d++) {
        if (!d->help)
            continue;
        if (d->kind == CLI_OPT_NOTE && !d->label) {
            fprintf(f, "%s\n", d->help);
            continue;
        }
        char label[256], flag[80];
        if (d->label)
            snprintf(label, sizeof label, "  %s", d->label);
        else if (d->shortc && d->name)
            snprintf(label, sizeof label, "  -%c, %s%s%s", d->shortc, flag_of(d, flag, sizeof flag),
                     d->arg ? " " : "", d->arg ? d->arg : "");
        else
            snprintf(label, sizeof label, "  %s%s%s%s", short_col && !d->shortc ? "    " : "",
                     flag_of(d, flag, sizeof flag), d->arg ? " " : "", d->arg ? d->arg : "");
        int len = (int)strlen(label);
        fputs(label, f);
        if (d->help[0])
            fprintf(f, "%*s", len + 2 <= col ? col - len : 2, "");
        for (const char *p = d->help; *p;) {
            size_t n = strcspn(p, "\n");
            fwrite(p, 1, n, f);
            p += n;
            if (*p == '\n' && *++p && *p != '\n')
                fprintf(f, "\n%*s", col, "");
            else if (*p)
                fputc('\n', f);
        }
        fputc('\n', f);
    }
}

int cli_parse_list(const char *cmd, const char *flag, const char *s, double lo, double hi,
                   double *out, int max, int *n)
{
    char buf[2048];
    if (strlen(s) >= sizeof buf)
        return cli_usage_error(cmd, "%s: list too long", flag), -1;
    strcpy(buf, s);
    *n = 0;
    char *t = buf;
    for (;;) {
        char *comma = strchr(t, ',');
        if (comma)
            *comma = 0;
        if (!*t)
            return cli_usage_error(cmd, "%s '%s': empty element (%s)", flag, s,
                                   *n == 0 && !comma ? "no value" : "two commas, or a comma at "
                                                                    "an end"),
                   -1;
        if (*n >= max)
            return cli_usage_error(cmd, "%s: at most %d values", flag, max), -1;
        if (cli_parse_double(flag, t, lo, hi, &out[*n]) != 0)
            return -1;
        (*n)++;
        if (!comma)
            break;
        t = comma + 1;
    }
    return 0;
}
