/* trav dataset: inspect, export and (for tests) synthesise .trd datasets. */
#include "cli.h"
#include "cli_opts.h"
#include "trav/outfile.h"

#include <trav/dataset.h>

#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define BATCH 65536

static void usage(FILE *f)
{
    fprintf(f,
            "usage: trav dataset <subcommand> [options]\n"
            "\n"
            "subcommands:\n"
            "  info D.trd [--json] [--strict] [--bins N]\n"
            "      header metadata, chunks (valid, damaged, truncated), record, spawn and\n"
            "      end-reason counts, and the distributions of speed, L, E, A (min, quartiles,\n"
            "      mean, max, text histograms), and the difficulty mix: the share of\n"
            "      records with L < 0.5 (target 30-60 %%) and of each tenth of L (>= 3 %%).\n"
            "      --json prints the same as one JSON object.\n"
            "  mix D1.trd [D2.trd ...] [--json]\n"
            "      the difficulty mix pooled over several datasets (e.g. a training set).\n"
            "  export D.trd -o OUT.csv [--columns x,y,L,...] [--strict]\n"
            "      all recovered records as CSV (a header row with the column names; '-o -'\n"
            "      writes to stdout). Numbers are printed so that they read back exactly.\n"
            "  meta D.trd [KEY]\n"
            "      without KEY the header lines as stored (key=escaped value); with KEY the\n"
            "      unescaped value alone, e.g. 'trav dataset meta D.trd vehicle > v.ini'.\n"
            "  repair D.trd -o OUT.trd\n"
            "      a clean copy of a damaged dataset: the same header, every recovered\n"
            "      record in order, the damaged chunks and a torn tail dropped (counted on\n"
            "      stdout); OUT passes --strict, and `trav sim collect --resume` goes on\n"
            "      with it as with the original.\n"
            "  selftest-write D.trd N [--seed S] [--append] [--chunk C] [--set KEY=VALUE]...\n"
            "      (for tests) N synthetic records with a fixed pseudo-random pattern.\n"
            "\n"
            "A damaged dataset (truncated, or with corrupt chunks) is read up to what is\n"
            "intact, with a warning naming what was dropped; --strict makes that an error.\n"
            "Columns: x y heading speed L E A d_tau work a_peak t sim_time vehicle_id spawn_id\n"
            "end_reason flags (see docs/dataset.md).\n"
            "exit status: 0 ok, 1 bad or unreadable dataset, 2 usage error\n");
}

static int open_reader(const char *path, int strict, trav_dataset_reader **r)
{
    trav_error err;
    trav_error_clear(&err);
    if (trav_dataset_reader_open(path, strict ? TRAV_DATASET_STRICT : 0, r, &err) != TRAV_OK)
        return cli_error("%s", err.msg);
    trav_dataset_info info;
    trav_dataset_reader_get_info(*r, &info);
    if (info.n_damage)
        cli_warn("%s: damaged dataset: %s; recovered %" PRIu64 " records, %" PRIu64
                 " known lost", path, trav_dataset_reader_damage_text(*r), info.n_records,
                 info.records_lost);
    return CLI_OK;
}

static double field_value(const trav_dataset_record *rec, int k)
{
    if (k < 12)
        return (&rec->x_m)[k];
    return (double)(&rec->vehicle_id)[k - 12];
}

/* ---- the options of the subcommands ---------------------------------------- */

typedef struct {
    int json, strict, append;
    long bins, seed, chunk;
    const char *out, *columns;
    char header[8192]; /* selftest-write: the --set lines */
    size_t hl;
} dataset_opts;

/* --set KEY=VALUE: a header line */
static int add_header_line(const cli_arg *a, void *vo)
{
    dataset_opts *o = vo;
    int k = snprintf(o->header + o->hl, sizeof o->header - o->hl, "%s\n", a->value);
    if (k < 0 || (size_t)k >= sizeof o->header - o->hl)
        return cli_usage_error("dataset", "--set: header too long");
    o->hl += (size_t)k;
    return 0;
}

static void print_help(void) { usage(stdout); }

#define CLI_OPTS_OF dataset_opts
static const cli_opt INFO_OPTS[] = {
    {CLI_FLAG("json", 0, json, 1, NULL)},
    {CLI_FLAG("strict", 0, strict, 1, NULL)},
    {CLI_INT("bins", 0, bins, 1, 200, "N", NULL)},
    {CLI_HELP('h')},
    {CLI_END},
};
static const cli_opt MIX_OPTS[] = {{CLI_FLAG("json", 0, json, 1, NULL)}, {CLI_HELP('h')}, {CLI_END}};
static const cli_opt EXPORT_OPTS[] = {
    {CLI_STRING("output", 'o', out, "OUT.csv", NULL)},
    {CLI_STRING("columns", 'c', columns, "LIST", NULL)},
    {CLI_FLAG("strict", 0, strict, 1, NULL)},
    {CLI_HELP('h')},
    {CLI_END},
};
static const cli_opt META_OPTS[] = {{CLI_HELP('h')}, {CLI_END}};
static const cli_opt REPAIR_OPTS[] = {
    {CLI_STRING("output", 'o', out, "OUT.trd", NULL)}, {CLI_HELP('h')}, {CLI_END}};
static const cli_opt SELFTEST_OPTS[] = {
    {CLI_INT("seed", 0, seed, 0, 1L << 40, "S", NULL)},
    {CLI_FLAG("append", 0, append, 1, NULL)},
    {CLI_INT("chunk", 0, chunk, 1, TRAV_DATASET_MAX_CHUNK_RECORDS, "C", NULL)},
    {CLI_CUSTOM("set", 0, add_header_line, "KEY=VALUE", NULL)},
    {CLI_HELP('h')},
    {CLI_END},
};
#undef CLI_OPTS_OF

/* The options of a subcommand by its table t into *o: 0 to go on (optind at
 * the first operand), -1 after --help, else the exit status. */
static int parse_dataset_opts(const cli_opt *t, int argc, char **argv, dataset_opts *o)
{
    const cli_cmd cmd = {"dataset", NULL, t, print_help, 0};
    memset(o, 0, sizeof *o);
    o->bins = 10;
    o->seed = 1;
    o->chunk = TRAV_DATASET_CHUNK_RECORDS;
    return cli_opts_parse(&cmd, argc, argv, o);
}

/* ---- info ----------------------------------------------------------------- */

typedef struct col_stats {
    double min, q1, median, mean, q3, max;
} col_stats;

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int cmp_i64(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* numpy's default (linear) quantile of sorted v[0..n-1] */
static double quantile(const double *v, size_t n, double q)
{
    double pos = q * (double)(n - 1);
    size_t lo = (size_t)floor(pos);
    size_t hi = lo + 1 < n ? lo + 1 : lo;
    double f = pos - (double)lo;
    return v[lo] + f * (v[hi] - v[lo]);
}

static col_stats stats_of(double *v, size_t n)
{
    col_stats s = {0, 0, 0, 0, 0, 0};
    if (!n)
        return s;
    double sum = 0;
    for (size_t i = 0; i < n; i++)
        sum += v[i];
    qsort(v, n, sizeof *v, cmp_double);
    s.min = v[0];
    s.max = v[n - 1];
    s.mean = sum / (double)n;
    s.q1 = quantile(v, n, 0.25);
    s.median = quantile(v, n, 0.5);
    s.q3 = quantile(v, n, 0.75);
    return s;
}

static void json_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '"' || *p == '\\')
            fprintf(f, "\\%c", *p);
        else if (*p == '\n')
            fputs("\\n", f);
        else if (*p == '\t')
            fputs("\\t", f);
        else if (*p < 0x20 || *p == 0x7f)
            fprintf(f, "\\u%04x", *p);
        else
            fputc(*p, f);
    }
    fputc('"', f);
}

/* Short one-line form of a (possibly long, multi-line) metadata value. */
static void print_short(const char *v)
{
    size_t len = strlen(v), lines = 1;
    for (const char *p = v; *p; p++)
        lines += *p == '\n';
    if (len <= 60 && lines == 1) {
        printf("%s\n", v);
        return;
    }
    size_t k = 0;
    while (k < len && k < 48 && v[k] != '\n')
        k++;
    printf("%.*s... (%zu bytes, %zu lines)\n", (int)k, v, len, lines);
}

static void histogram(const char *name, const double *sorted, size_t n, double lo, double hi,
                      int bins)
{
    if (!n)
        return;
    size_t *cnt = calloc((size_t)bins, sizeof *cnt);
    if (!cnt)
        return;
    double w = (hi - lo) / bins;
    for (size_t i = 0; i < n; i++) {
        int b = w > 0 ? (int)floor((sorted[i] - lo) / w) : 0;
        if (b < 0) b = 0;
        if (b >= bins) b = bins - 1;
        cnt[b]++;
    }
    size_t mx = 1;
    for (int b = 0; b < bins; b++)
        if (cnt[b] > mx) mx = cnt[b];
    printf("%s:\n", name);
    for (int b = 0; b < bins; b++) {
        int bar = (int)((40.0 * (double)cnt[b]) / (double)mx + 0.5);
        printf("  [%8.4g, %8.4g%c %-40.*s %10zu  %5.1f%%\n", lo + b * w, lo + (b + 1) * w,
               b == bins - 1 ? ']' : ')', bar,
               "########################################", cnt[b], 100.0 * (double)cnt[b] / (double)n);
    }
    free(cnt);
}

/* The difficulty mix of a set of L values: share below 0.5 and of each tenth
 * of [0, 1] (the targets of docs/terrains.md: 30-60 % below 0.5, >= 3 % in every tenth). */
typedef struct {
    uint64_t n, low, tenth[10];
} l_mix;

static void mix_add(l_mix *m, double L)
{
    if (!(L == L)) return; /* NaN */
    int b = (int)(L * 10.0);
    if (b < 0) b = 0;
    if (b > 9) b = 9;
    m->tenth[b]++;
    m->low += L < 0.5;
    m->n++;
}

static double mix_min_tenth(const l_mix *m)
{
    double lo = 1.0;
    for (int b = 0; b < 10; b++)
        if (m->n && (double)m->tenth[b] / (double)m->n < lo) lo = (double)m->tenth[b] / (double)m->n;
    return m->n ? lo : 0.0;
}

static int mix_ok(const l_mix *m)
{
    double low = m->n ? (double)m->low / (double)m->n : 0;
    return m->n && low >= 0.30 && low <= 0.60 && mix_min_tenth(m) >= 0.03;
}

static void mix_print(const l_mix *m)
{
    double low = m->n ? (double)m->low / (double)m->n : 0;
    printf("mix         L < 0.5: %.1f %% of %" PRIu64 " records (target 30-60 %%); smallest tenth of L: "
           "%.1f %% (target >= 3 %%): %s\n            tenths of L, %%:",
           100 * low, m->n, 100 * mix_min_tenth(m), mix_ok(m) ? "meets the targets" : "MISSES the targets");
    for (int b = 0; b < 10; b++) printf(" %.1f", m->n ? 100.0 * (double)m->tenth[b] / (double)m->n : 0.0);
    printf("\n");
}

static void mix_json(const l_mix *m)
{
    printf("{\"records\": %" PRIu64 ", \"share_L_below_0.5\": %.6g, \"min_tenth_share\": %.6g, "
           "\"meets_targets\": %s, \"tenths\": [",
           m->n, m->n ? (double)m->low / (double)m->n : 0.0, mix_min_tenth(m), mix_ok(m) ? "true" : "false");
    for (int b = 0; b < 10; b++)
        printf("%s%.6g", b ? ", " : "", m->n ? (double)m->tenth[b] / (double)m->n : 0.0);
    printf("]}");
}

enum { NC = 4 };
static const int info_cols[NC] = {3, 4, 5, 6}; /* speed, L, E, A */

/* What `dataset info` reports of a dataset's records. */
typedef struct {
    size_t n;
    double *v[NC];  /* the columns of info_cols, sorted (stats_of) */
    col_stats st[NC];
    uint64_t rec_by_reason[TRAV_END_COUNT + 1], spawn_by_reason[TRAV_END_COUNT + 1];
    uint64_t n_spawns, n_veh;
    double t_min, t_max;
    l_mix mix;
} info_summary;

/* spawns: distinct spawn ids; a spawn's end reason is that of its records
 * (they share it; the largest wins if a file disagrees).  spawn[]: n pairs
 * (spawn_id, end_reason), sorted here. */
static void count_spawns(int64_t *spawn, size_t n, info_summary *s)
{
    qsort(spawn, n, 2 * sizeof *spawn, cmp_i64);
    for (size_t i = 0; i < n;) {
        size_t j = i;
        int64_t e = spawn[2 * i + 1];
        while (j < n && spawn[2 * j] == spawn[2 * i]) {
            if (spawn[2 * j + 1] > e) e = spawn[2 * j + 1];
            j++;
        }
        s->n_spawns++;
        s->spawn_by_reason[(e >= 0 && e < TRAV_END_COUNT) ? e : TRAV_END_COUNT]++;
        i = j;
    }
}

/* The n records of r into *s (s->v[] allocated: the caller frees them, also
 * on an error).  CLI_OK, or CLI_FAIL after printing the error. */
static int read_summary(trav_dataset_reader *r, const char *path, size_t n, info_summary *s)
{
    memset(s, 0, sizeof *s);
    s->n = n;
    s->t_min = INFINITY;
    s->t_max = -INFINITY;
    int rc = CLI_OK;
    int64_t *spawn = malloc((n ? n : 1) * 2 * sizeof *spawn); /* pairs (spawn_id, end_reason) */
    int64_t *veh = malloc((n ? n : 1) * sizeof *veh);
    trav_dataset_record *buf = malloc(BATCH * sizeof *buf);
    int ok = spawn && veh && buf;
    for (int k = 0; k < NC; k++)
        ok = ok && (s->v[k] = malloc((n ? n : 1) * sizeof(double)));
    if (!ok) {
        rc = cli_error("%s: out of memory for %zu records", path, n);
        goto done;
    }
    for (size_t i = 0; i < n; i += BATCH) {
        size_t m = n - i < BATCH ? n - i : BATCH;
        trav_error err;
        if (trav_dataset_reader_read(r, i, m, buf, &err) != TRAV_OK) {
            rc = cli_error("%s", err.msg);
            goto done;
        }
        for (size_t j = 0; j < m; j++) {
            for (int k = 0; k < NC; k++)
                s->v[k][i + j] = field_value(&buf[j], info_cols[k]);
            spawn[2 * (i + j)] = buf[j].spawn_id;
            spawn[2 * (i + j) + 1] = buf[j].end_reason;
            veh[i + j] = buf[j].vehicle_id;
            int64_t e = buf[j].end_reason;
            s->rec_by_reason[(e >= 0 && e < TRAV_END_COUNT) ? e : TRAV_END_COUNT]++;
            if (buf[j].sim_time_s < s->t_min) s->t_min = buf[j].sim_time_s;
            if (buf[j].sim_time_s > s->t_max) s->t_max = buf[j].sim_time_s;
        }
    }
    count_spawns(spawn, n, s);
    qsort(veh, n, sizeof *veh, cmp_i64);
    for (size_t i = 0; i < n; i++)
        s->n_veh += i == 0 || veh[i] != veh[i - 1];
    for (int k = 0; k < NC; k++)
        s->st[k] = stats_of(s->v[k], n);
    for (size_t i = 0; i < n; i++) mix_add(&s->mix, s->v[1][i]);
done:
    free(spawn);
    free(veh);
    free(buf);
    return rc;
}

static void print_info_json(const char *path, trav_dataset_reader *r,
                            const trav_dataset_info *info, const info_summary *s)
{
    size_t nmeta = trav_dataset_reader_meta_count(r);
    printf("{\n  \"file\": ");
    json_str(stdout, path);
    printf(",\n  \"version\": %u,\n  \"file_bytes\": %" PRIu64 ",\n  \"header\": {",
           info->version, info->file_bytes);
    for (size_t i = 0; i < nmeta; i++) {
        const char *key, *val;
        trav_dataset_reader_meta_at(r, i, &key, &val);
        printf("%s\n    ", i ? "," : "");
        json_str(stdout, key);
        printf(": ");
        json_str(stdout, val);
    }
    printf("\n  },\n  \"chunks\": %" PRIu64 ",\n  \"damaged_chunks\": %" PRIu64
           ",\n  \"truncated\": %s,\n  \"records_lost\": %" PRIu64
           ",\n  \"bytes_dropped\": %" PRIu64 ",\n  \"damage\": ",
           info->n_chunks, info->n_bad_chunks, info->truncated ? "true" : "false",
           info->records_lost, info->bytes_dropped);
    json_str(stdout, trav_dataset_reader_damage_text(r));
    printf(",\n  \"records\": %" PRIu64 ",\n  \"spawns\": %" PRIu64 ",\n  \"vehicles\": %" PRIu64
           ",\n  \"end_reasons\": {",
           info->n_records, s->n_spawns, s->n_veh);
    for (int e = 0; e <= TRAV_END_COUNT; e++)
        printf("%s\n    \"%s\": {\"spawns\": %" PRIu64 ", \"records\": %" PRIu64 "}",
               e ? "," : "", e < TRAV_END_COUNT ? trav_dataset_end_reason_name(e) : "unknown",
               s->spawn_by_reason[e], s->rec_by_reason[e]);
    printf("\n  },\n  \"columns\": {");
    for (int k = 0; k < NC; k++) {
        const col_stats *st = &s->st[k];
        printf("%s\n    \"%s\": ", k ? "," : "", trav_dataset_field_name(info_cols[k]));
        if (s->n)
            printf("{\"min\": %.17g, \"q1\": %.17g, \"median\": %.17g, \"mean\": %.17g, "
                   "\"q3\": %.17g, \"max\": %.17g}", st->min, st->q1, st->median,
                   st->mean, st->q3, st->max);
        else
            printf("null");
    }
    printf("\n  },\n  \"mix\": ");
    mix_json(&s->mix);
    printf("\n}\n");
}

/* The file, its header and its chunks, as text. */
static void print_info_head(const char *path, trav_dataset_reader *r,
                            const trav_dataset_info *info)
{
    size_t nmeta = trav_dataset_reader_meta_count(r);
    printf("file        %s (%.1f MB, format version %u)\n", path, (double)info->file_bytes / 1e6,
           info->version);
    printf("header      %zu entries\n", nmeta);
    for (size_t i = 0; i < nmeta; i++) {
        const char *key, *val;
        trav_dataset_reader_meta_at(r, i, &key, &val);
        printf("  %-22s ", key);
        print_short(val);
    }
    printf("chunks      %" PRIu64 " valid, %" PRIu64 " damaged, truncated: %s\n", info->n_chunks,
           info->n_bad_chunks, info->truncated ? "yes" : "no");
    if (info->n_damage)
        printf("damage      %s\n            %" PRIu64 " records and %" PRIu64
               " bytes dropped\n", trav_dataset_reader_damage_text(r), info->records_lost,
               info->bytes_dropped);
    printf("records     %" PRIu64 " recovered", info->n_records);
    if (info->n_records)
        printf(" (%.1f bytes each on disk, %.2fx compression)",
               (double)info->compressed_bytes / (double)info->n_records,
               (double)info->n_records * TRAV_DATASET_RECORD_BYTES /
                   (double)info->compressed_bytes);
    printf("\n");
}

/* The records' spawns, end reasons, distributions and mix, as text. */
static void print_info_records(const info_summary *s, long bins)
{
    const size_t n = s->n;
    const col_stats *st = s->st;
    printf("spawns      %" PRIu64 " (vehicles: %" PRIu64 ", sim time %.2f .. %.2f s)\n",
           s->n_spawns, s->n_veh, s->t_min, s->t_max);
    printf("end reasons %10s %12s\n", "spawns", "records");
    for (int e = 0; e <= TRAV_END_COUNT; e++) {
        if (e == TRAV_END_COUNT && !s->spawn_by_reason[e])
            continue;
        printf("  %-9s %10" PRIu64 " %12" PRIu64 "\n",
               e < TRAV_END_COUNT ? trav_dataset_end_reason_name(e) : "unknown",
               s->spawn_by_reason[e], s->rec_by_reason[e]);
    }
    printf("\n%-8s %10s %10s %10s %10s %10s %10s\n", "column", "min", "q1", "median", "mean", "q3",
           "max");
    for (int k = 0; k < NC; k++)
        printf("%-8s %10.4g %10.4g %10.4g %10.4g %10.4g %10.4g\n",
               trav_dataset_field_name(info_cols[k]), st[k].min, st[k].q1, st[k].median,
               st[k].mean, st[k].q3, st[k].max);
    printf("\n");
    for (int k = 0; k < NC; k++) {
        double lo = k == 0 ? st[k].min : 0.0, hi = k == 0 ? st[k].max : 1.0;
        if (k > 0 && (st[k].min < 0 || st[k].max > 1)) { /* measures outside [0, 1]: show all */
            lo = fmin(lo, st[k].min);
            hi = fmax(hi, st[k].max);
        }
        histogram(trav_dataset_field_name(info_cols[k]), s->v[k], n, lo, hi, (int)bins);
    }
    printf("\n");
    mix_print(&s->mix);
}

static int dataset_info(int argc, char **argv)
{
    dataset_opts opt;
    int prc = parse_dataset_opts(INFO_OPTS, argc, argv, &opt);
    if (prc)
        return prc < 0 ? CLI_OK : prc;
    const int json = opt.json, strict = opt.strict;
    const long bins = opt.bins;
    if (optind != argc - 1)
        return cli_usage_error("dataset", "info takes one dataset file");
    const char *path = argv[optind];
    trav_dataset_reader *r;
    int rc = open_reader(path, strict, &r);
    if (rc != CLI_OK)
        return rc;
    trav_dataset_info info;
    trav_dataset_reader_get_info(r, &info);
    info_summary s;
    rc = read_summary(r, path, (size_t)info.n_records, &s);
    if (rc == CLI_OK && json) {
        print_info_json(path, r, &info, &s);
    } else if (rc == CLI_OK) {
        print_info_head(path, r, &info);
        if (s.n)
            print_info_records(&s, bins);
    }
    for (int k = 0; k < NC; k++)
        free(s.v[k]);
    trav_dataset_reader_close(r);
    return rc;
}

/* ---- export --------------------------------------------------------------- */

/* A %g form that reads back to the same double: 15 significant digits when
 * they suffice (short, e.g. 0.1), else 17 (always exact). */
static int fmt_double(char *out, size_t cap, double x)
{
    int k = snprintf(out, cap, "%.15g", x);
    if (strtod(out, NULL) == x)
        return k;
    return snprintf(out, cap, "%.17g", x);
}

static int parse_columns(const char *spec, int *cols, int *ncols)
{
    *ncols = 0;
    char buf[512];
    snprintf(buf, sizeof buf, "%s", spec);
    for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        int found = -1;
        for (int k = 0; k < TRAV_DATASET_N_FIELDS; k++)
            if (!strcmp(tok, trav_dataset_field_name(k)))
                found = k;
        if (found < 0) {
            cli_error("--columns: unknown column '%s' (columns: x y heading speed L E A d_tau "
                      "work a_peak t sim_time vehicle_id spawn_id end_reason flags)", tok);
            return -1;
        }
        if (*ncols == TRAV_DATASET_N_FIELDS) {
            cli_error("--columns: too many columns");
            return -1;
        }
        cols[(*ncols)++] = found;
    }
    if (!*ncols) {
        cli_error("--columns: no column given");
        return -1;
    }
    return 0;
}

static int dataset_export(int argc, char **argv)
{
    dataset_opts opt;
    int prc = parse_dataset_opts(EXPORT_OPTS, argc, argv, &opt);
    if (prc)
        return prc < 0 ? CLI_OK : prc;
    const char *out = opt.out, *colspec = opt.columns;
    const int strict = opt.strict;
    if (optind != argc - 1)
        return cli_usage_error("dataset", "export takes one dataset file");
    if (!out)
        return cli_usage_error("dataset", "export needs -o OUT.csv (or -o - for stdout)");
    int cols[TRAV_DATASET_N_FIELDS], ncols = TRAV_DATASET_N_FIELDS;
    for (int k = 0; k < ncols; k++)
        cols[k] = k;
    if (colspec && parse_columns(colspec, cols, &ncols))
        return CLI_USAGE;
    const char *path = argv[optind];
    trav_dataset_reader *r;
    int rc = open_reader(path, strict, &r);
    if (rc != CLI_OK)
        return rc;
    cli_out o;
    if ((rc = cli_out_open(&o, out)) != CLI_OK) {
        trav_dataset_reader_close(r);
        return rc;
    }
    FILE *f = o.f;
    static char iobuf[1 << 16];
    setvbuf(f, iobuf, _IOFBF, sizeof iobuf);
    for (int k = 0; k < ncols; k++)
        fprintf(f, "%s%s", k ? "," : "", trav_dataset_field_name(cols[k]));
    fputc('\n', f);
    trav_dataset_record *buf = malloc(BATCH * sizeof *buf);
    uint64_t n = trav_dataset_reader_count(r);
    if (!buf)
        rc = cli_error("out of memory");
    char num[64];
    for (uint64_t i = 0; rc == CLI_OK && i < n; i += BATCH) {
        size_t m = (size_t)(n - i < BATCH ? n - i : BATCH);
        trav_error err;
        if (trav_dataset_reader_read(r, i, m, buf, &err) != TRAV_OK) {
            rc = cli_error("%s", err.msg);
            break;
        }
        for (size_t j = 0; j < m; j++) {
            for (int k = 0; k < ncols; k++) {
                if (k)
                    fputc(',', f);
                int fk = cols[k];
                if (fk < 12) {
                    fmt_double(num, sizeof num, (&buf[j].x_m)[fk]);
                    fputs(num, f);
                } else
                    fprintf(f, "%" PRId64, (&buf[j].vehicle_id)[fk - 12]);
            }
            fputc('\n', f);
        }
    }
    free(buf);
    trav_dataset_reader_close(r);
    int rc2 = cli_out_close(&o, rc == CLI_OK);
    return rc != CLI_OK ? rc : rc2;
}

/* ---- meta ----------------------------------------------------------------- */

static int dataset_meta(int argc, char **argv)
{
    dataset_opts opt;
    int prc = parse_dataset_opts(META_OPTS, argc, argv, &opt);
    if (prc)
        return prc < 0 ? CLI_OK : prc;
    if (optind != argc - 1 && optind != argc - 2)
        return cli_usage_error("dataset", "meta takes a dataset file and optionally a key");
    trav_dataset_reader *r;
    int rc = open_reader(argv[optind], 0, &r);
    if (rc != CLI_OK)
        return rc;
    if (optind == argc - 1) {
        fputs(trav_dataset_reader_header(r), stdout);
    } else {
        const char *v = trav_dataset_reader_meta(r, argv[optind + 1]);
        if (!v)
            rc = cli_error("%s: no header key '%s'", argv[optind], argv[optind + 1]);
        else
            fputs(v, stdout);
    }
    trav_dataset_reader_close(r);
    return rc;
}

/* ---- repair --------------------------------------------------------------- */

static int dataset_repair(int argc, char **argv)
{
    dataset_opts opt;
    int prc = parse_dataset_opts(REPAIR_OPTS, argc, argv, &opt);
    if (prc)
        return prc < 0 ? CLI_OK : prc;
    const char *out = opt.out;
    if (optind != argc - 1)
        return cli_usage_error("dataset", "repair takes one dataset file");
    if (!out || !strcmp(out, "-"))
        return cli_usage_error("dataset", "repair needs -o OUT.trd (a file)");
    const char *path = argv[optind];
    const char *ins[] = {path};
    if (cli_check_output("-o", out, ins, 1))
        return CLI_FAIL;
    trav_dataset_reader *r;
    trav_error err;
    if (trav_dataset_reader_open(path, 0, &r, &err) != TRAV_OK)
        return cli_error("%s", err.msg);
    trav_dataset_info info;
    trav_dataset_reader_get_info(r, &info);
    uint64_t n = trav_dataset_reader_count(r);
    /* the whole copy under a temporary name: OUT appears complete or not at all */
    trav_outfile *of;
    if (trav_outfile_begin(out, ".trd", &of, &err)) {
        trav_dataset_reader_close(r);
        return cli_error("%s", err.msg);
    }
    trav_dataset_writer *w = NULL;
    int rc = CLI_OK;
    trav_dataset_record *buf = malloc(BATCH * sizeof *buf);
    if (!buf)
        rc = cli_error("out of memory");
    else if (trav_dataset_writer_open(trav_outfile_tmp(of), trav_dataset_reader_header(r), 0, &w,
                                      &err))
        rc = cli_error("%s", err.msg);
    for (uint64_t i = 0; rc == CLI_OK && i < n; i += BATCH) {
        size_t m = (size_t)(n - i < BATCH ? n - i : BATCH);
        if (trav_dataset_reader_read(r, i, m, buf, &err) ||
            trav_dataset_writer_append(w, buf, m, &err))
            rc = cli_error("%s", err.msg);
    }
    if (w && trav_dataset_writer_close(w, &err) && rc == CLI_OK)
        rc = cli_error("%s", err.msg);
    free(buf);
    char damage[512];
    snprintf(damage, sizeof damage, "%s", info.n_damage ? trav_dataset_reader_damage_text(r) : "");
    trav_dataset_reader_close(r);
    if (rc != CLI_OK) {
        trav_outfile_abort(of);
        return rc;
    }
    if (trav_outfile_commit(of, &err))
        return cli_error("%s", err.msg);
    if (info.n_damage)
        printf("%s: %" PRIu64 " records kept, %" PRIu64 " known lost, %" PRIu64
               " bytes dropped (%s)\n", out, n, info.records_lost, info.bytes_dropped,
               damage);
    else
        printf("%s: %" PRIu64 " records kept; %s had no damage\n", out, n, path);
    return CLI_OK;
}

/* ---- selftest-write ------------------------------------------------------- */

static uint64_t rng_next(uint64_t *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return *s;
}

static int dataset_selftest_write(int argc, char **argv)
{
    dataset_opts opt;
    int prc = parse_dataset_opts(SELFTEST_OPTS, argc, argv, &opt);
    if (prc)
        return prc < 0 ? CLI_OK : prc;
    const long seed = opt.seed, chunk = opt.chunk;
    const int append = opt.append;
    long count;
    char *header = opt.header;
    const size_t hl = opt.hl, header_n = sizeof opt.header;
    if (optind != argc - 2)
        return cli_usage_error("dataset", "selftest-write takes a file and a record count");
    if (cli_parse_int("N", argv[optind + 1], 0, 100000000, &count))
        return CLI_USAGE;
    snprintf(header + hl, header_n - hl, "generator=selftest\nseed=%ld\n", seed);
    const char *path = argv[optind];
    trav_error err;
    trav_dataset_writer *w;
    if (trav_dataset_writer_open(path, header, append, &w, &err) != TRAV_OK)
        return cli_error("%s", err.msg);
    if (trav_dataset_writer_set_chunk(w, (uint32_t)chunk, -1, &err) != TRAV_OK) {
        trav_dataset_writer_close(w, NULL);
        return cli_error("%s", err.msg);
    }
    /* Records continue the pattern after those already in the file, so an
     * interrupted-and-resumed file equals an uninterrupted one. */
    uint64_t first = trav_dataset_writer_resumed(w);
    trav_dataset_record *buf = malloc(BATCH * sizeof *buf);
    int rc = buf ? CLI_OK : cli_error("out of memory");
    for (uint64_t i = 0; rc == CLI_OK && i < (uint64_t)count; i += BATCH) {
        size_t m = (size_t)((uint64_t)count - i < BATCH ? (uint64_t)count - i : BATCH);
        for (size_t j = 0; j < m; j++) {
            uint64_t g = first + i + j, s = (g + 1) * 0x9E3779B97F4A7C15ull ^ (uint64_t)seed;
            double u[8];
            for (int k = 0; k < 8; k++)
                u[k] = (double)(rng_next(&s) >> 11) / 9007199254740992.0;
            trav_dataset_record *rec = &buf[j];
            int64_t veh = (int64_t)(g % 20), step = (int64_t)(g / 20);
            rec->x_m = 2.0 + 46.0 * u[0];
            rec->y_m = 2.0 + 46.0 * u[1];
            rec->heading_rad = 6.283185307179586 * u[2] - 3.141592653589793;
            rec->speed_mps = 0.07 + 2.62 * u[3];
            rec->L = u[4];
            rec->E = u[5] * u[5];
            rec->A = u[6] * 0.5;
            rec->d_tau_m = rec->L * rec->speed_mps;
            rec->work_j = 4e4 * rec->E;
            rec->a_peak_mps2 = 10.0 * rec->A;
            rec->t_s = 0.05 * (double)(step % 100);
            rec->sim_time_s = 0.05 * (double)step;
            rec->vehicle_id = veh;
            rec->spawn_id = (step / 100) * 20 + veh;
            rec->end_reason = (int64_t)((step / 100 + veh) % TRAV_END_COUNT);
            rec->flags = 0;
        }
        if (trav_dataset_writer_append(w, buf, m, &err) != TRAV_OK)
            rc = cli_error("%s", err.msg);
    }
    free(buf);
    uint64_t total = trav_dataset_writer_count(w);
    if (trav_dataset_writer_close(w, &err) != TRAV_OK && rc == CLI_OK)
        rc = cli_error("%s", err.msg);
    if (rc == CLI_OK)
        fprintf(stderr, "trav dataset: %s: %" PRIu64 " records (%" PRIu64 " resumed)\n", path,
                total, first);
    return rc;
}

/* trav dataset mix D1.trd D2.trd ...: the difficulty mix pooled over files */
static int dataset_mix(int argc, char **argv)
{
    dataset_opts opt;
    int prc = parse_dataset_opts(MIX_OPTS, argc, argv, &opt);
    if (prc)
        return prc < 0 ? CLI_OK : prc;
    const int json = opt.json;
    if (optind >= argc) return cli_usage_error("dataset", "mix takes one or more dataset files");
    l_mix all = {0, 0, {0}};
    trav_dataset_record *buf = malloc(BATCH * sizeof *buf);
    if (!buf) return cli_error("out of memory");
    int rc = CLI_OK;
    for (int a = optind; a < argc && rc == CLI_OK; a++) {
        trav_dataset_reader *r;
        rc = open_reader(argv[a], 0, &r);
        if (rc != CLI_OK) break;
        trav_dataset_info info;
        trav_dataset_reader_get_info(r, &info);
        l_mix one = {0, 0, {0}};
        for (uint64_t i = 0; i < info.n_records && rc == CLI_OK; i += BATCH) {
            size_t m = info.n_records - i < BATCH ? (size_t)(info.n_records - i) : BATCH;
            trav_error err;
            if (trav_dataset_reader_read(r, i, m, buf, &err) != TRAV_OK) {
                rc = cli_error("%s", err.msg);
                break;
            }
            for (size_t j = 0; j < m; j++) {
                mix_add(&one, buf[j].L);
                mix_add(&all, buf[j].L);
            }
        }
        trav_dataset_reader_close(r);
        if (rc == CLI_OK && !json)
            printf("%-40s %9" PRIu64 " records, L < 0.5: %5.1f %%\n", argv[a], one.n,
                   one.n ? 100.0 * (double)one.low / (double)one.n : 0.0);
    }
    free(buf);
    if (rc != CLI_OK) return rc;
    if (json) {
        mix_json(&all);
        printf("\n");
    } else {
        printf("pooled over %d files:\n", argc - optind);
        mix_print(&all);
    }
    return CLI_OK;
}

int cmd_dataset(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return CLI_USAGE;
    }
    const char *sub = argv[1];
    if (!strcmp(sub, "-h") || !strcmp(sub, "--help") || !strcmp(sub, "help")) {
        usage(stdout);
        return CLI_OK;
    }
    if (!strcmp(sub, "mix")) return dataset_mix(argc - 1, argv + 1);
    if (!strcmp(sub, "info"))
        return dataset_info(argc - 1, argv + 1);
    if (!strcmp(sub, "export"))
        return dataset_export(argc - 1, argv + 1);
    if (!strcmp(sub, "meta"))
        return dataset_meta(argc - 1, argv + 1);
    if (!strcmp(sub, "repair"))
        return dataset_repair(argc - 1, argv + 1);
    if (!strcmp(sub, "selftest-write"))
        return dataset_selftest_write(argc - 1, argv + 1);
    return cli_usage_error("dataset", "unknown subcommand '%s'", sub);
}
