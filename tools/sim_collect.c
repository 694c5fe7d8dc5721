/* trav sim collect: the paper's data collection (random spawns, straight
 * driving -> .trd), resumable (tools/sim_cli.h). */
#include "cli.h"
#include "cli_opts.h"
#include <trav/validate.h>
#include "raster.h"
#include "sim_cli.h"

#include <trav/dataset.h>
#include <trav/sim.h>
#include <trav/vehicle.h>

#include <ctype.h>
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

typedef struct {
    trav_dataset_writer *w;
    trav_error err;
    int failed;
    uint64_t records;
    double t0, last_print;
    int quiet;
    int n_vehicles;
    double checkpoint, next_checkpoint; /* simulated s per vehicle; 0 = none */
    double done0;                       /* simulated s per vehicle before this call */
} collect_ctx;

static int on_records(const trav_dataset_record *recs, size_t n, void *ud)
{
    collect_ctx *c = ud;
    if (trav_dataset_writer_append(c->w, recs, n, &c->err)) {
        c->failed = 1;
        return 1;
    }
    c->records += n;
    return 0;
}

static int on_progress(double done, double total, void *ud)
{
    collect_ctx *c = ud;
    /* checkpoints at fixed simulated times: the chunking, like the records,
     * does not depend on the machine or the thread count */
    if (c->checkpoint > 0 && done >= c->next_checkpoint - 1e-9) {
        if (trav_dataset_writer_flush(c->w, &c->err)) {
            c->failed = 1;
            return 1;
        }
        while (c->next_checkpoint <= done + 1e-9) c->next_checkpoint += c->checkpoint;
    }
    double now = cli_now();
    if (!c->quiet && (now - c->last_print > 2.0 || done >= total)) {
        double el = now - c->t0, run = done - c->done0; /* this call's part */
        double rate = el > 0 ? run * c->n_vehicles / el : 0;
        double eta = run > 0 && total > done ? el * (total - done) / run : 0;
        fprintf(stderr,
                "trav sim: %6.0f / %.0f s simulated, %llu records, %.0f vehicle-s/s, ETA %.0f s\n",
                done, total, (unsigned long long)c->records, rate, eta);
        c->last_print = now;
    }
    return cli_stop ? 1 : 0;
}

static char *build_header(const char *terrain, const trav_hmap *hm, const char *vpath,
                          const trav_vehicle *v, const trav_collect_params *cp,
                          const char *fingerprint)
{
    size_t n = 0;
    trav_vehicle_to_ini(v, NULL, 0, &n);
    char *ini = malloc(n + 1);
    if (!ini) return NULL;
    trav_vehicle_to_ini(v, ini, n + 1, NULL);
    size_t en = trav_dataset_escape(ini, NULL, 0);
    char *esc = malloc(en + 1);
    char *tesc = malloc(strlen(terrain) * 4 + 1);
    if (!esc || !tesc) {
        free(ini);
        free(esc);
        free(tesc);
        return NULL;
    }
    trav_dataset_escape(ini, esc, en + 1);
    trav_dataset_escape(terrain, tesc, strlen(terrain) * 4 + 1);
    const trav_grid *g = trav_hmap_grid(hm);
    size_t cap = en + strlen(tesc) + 4096;
    char *h = malloc(cap);
    if (h)
        snprintf(h, cap,
                 "generator=trav sim collect\n"
                 "terrain=%s\n"
                 "terrain_crc32=%08x\n"
                 "terrain_grid=%lld,%lld,%.17g,%.17g,%.17g\n"
                 "vehicle=%s\n"
                 "vehicle_name=%s\n"
                 "vehicle_crc32=%08x\n"
                 "vehicle_ini=%s\n"
                 "seed=%llu\n"
                 "n_vehicles=%d\n"
                 "duration_s=%.17g\n"
                 "speed_min_mps=%.17g\n"
                 "speed_max_mps=%.17g\n"
                 "max_spawn_s=%.17g\n"
                 "dt_s=%.17g\n"
                 "solver_iterations=%d\n"
                 "obs_rate_hz=%.17g\n"
                 "tau_s=%.17g\n"
                 "sim.fingerprint=%s\n",
                 tesc, trav_hmap_crc32(hm), (long long)g->nx, (long long)g->ny, g->cell_m,
                 g->x0_m, g->y0_m, vpath ? vpath : "(built-in)", v->name, trav_vehicle_crc32(v),
                 esc, (unsigned long long)cp->seed, cp->n_vehicles, cp->duration_s,
                 cp->speed_min_mps, cp->speed_max_mps, cp->max_spawn_s, cp->sim.dt_s,
                 cp->sim.solver_iterations, cp->measure.obs_rate_hz, cp->measure.tau_s,
                 fingerprint);
    free(ini);
    free(esc);
    free(tesc);
    /* reproducible files (reproducible-builds.org): SOURCE_DATE_EPOCH, when
     * set, is the header's creation time instead of the clock's */
    const char *sde = getenv("SOURCE_DATE_EPOCH");
    char *end = NULL;
    long long epoch = sde && *sde ? strtoll(sde, &end, 10) : -1;
    if (h && epoch >= 0 && end && !*end) {
        time_t t = (time_t)epoch;
        struct tm tmv;
        char created[64];
        if (gmtime_r(&t, &tmv) && strftime(created, sizeof created, "%Y-%m-%dT%H:%M:%SZ", &tmv)) {
            size_t l = strlen(h);
            snprintf(h + l, cap - l, "created=%s\n", created);
        }
    }
    return h;
}

/* Where each vehicle slot of an interrupted run goes on (trav_collect_resume).
 * Records reach the file when their spawn has ended, each spawn's records
 * together, in a fixed order (by ~1 s block of the slots' clocks, then slot),
 * so the intact part of a file is a prefix of the run's record stream.  Slot
 * k's i-th spawn has the id i * n_vehicles + k, and each record tells when its
 * spawn was released (sim_time - t) and which window of it it is (t x the
 * observation rate).  So slot k goes on with its last spawn in the file,
 * simulated again from its start with its random stream replayed over the
 * spawns before, dropping the windows already stored; from its release on
 * its clock is the uninterrupted run's step for step, and the records it
 * makes after the stored ones, their order and the file's chunks are the
 * uninterrupted run's bytes (exact resume, docs/dataset.md).  A file of an
 * older trav whose spawn ids do not follow that numbering goes on with fresh
 * spawns from the estimated end of each slot's last spawn (time resume). */
typedef struct {
    int64_t max_spawn;
    uint64_t count;
    int aligned;              /* every spawn id is i * n_vehicles + slot */
    trav_collect_resume *at;  /* n_vehicles */
    double covered;           /* vehicle-s the file holds */
} resume_state;

typedef struct {
    int64_t spawn;            /* the slot's last spawn in the file (-1: none) */
    double release;           /* its release (slot time), from its first record */
    double t_max;             /* its latest window start since the release */
    double t_last;            /* its last record's sim_time */
    int64_t reason;
} slot_scan;

/* When a spawn ended, from its last record (window start t) and how it ended
 * (lib/sim_run.cpp: stuck and timeout end at the observation that completes
 * the window; boundary, overturn and unstable are noticed one observation
 * later, unstable at the latest then): the time resume's estimate and the
 * measure of how much a file holds. */
static double spawn_end(double t_last, int64_t reason, double tau, double rate, double duration)
{
    double t = t_last + tau;
    if (reason == TRAV_END_NONE)
        t = duration;
    else if (reason != TRAV_END_STUCK && reason != TRAV_END_TIMEOUT)
        t += 1.0 / rate;
    return t < duration ? t : duration;
}

static int scan_existing(const char *path, const trav_collect_params *cp, resume_state *rs)
{
    const int nv = cp->n_vehicles;
    const double tau = cp->measure.tau_s, rate = cp->measure.obs_rate_hz, dur = cp->duration_s;
    rs->max_spawn = -1;
    rs->count = 0;
    rs->aligned = 1;
    rs->covered = 0;
    memset(rs->at, 0, (size_t)nv * sizeof *rs->at);
    for (int k = 0; k < nv; k++) rs->at[k].release_s = -1;
    if (access(path, F_OK) != 0) return CLI_OK;
    slot_scan *sc = calloc((size_t)nv, sizeof *sc);
    if (!sc) return cli_error("out of memory");
    for (int k = 0; k < nv; k++) sc[k].spawn = -1;
    trav_dataset_reader *r;
    trav_error err;
    if (trav_dataset_reader_open(path, 0, &r, &err)) {
        free(sc);
        return cli_error("%s", err.msg);
    }
    trav_dataset_info info;
    trav_dataset_reader_get_info(r, &info);
    uint64_t n = trav_dataset_reader_count(r);
    if (info.truncated)
        cli_warn("%s: %s: the torn tail is cut off and the run resumes after the last complete "
                 "chunk (%llu records)",
                 path, trav_dataset_reader_damage_text(r), (unsigned long long)n);
    else if (info.n_damage)
        cli_warn("%s: %s: the damaged records are lost (%llu records kept)", path,
                 trav_dataset_reader_damage_text(r), (unsigned long long)n);
    trav_dataset_record buf[1024];
    for (uint64_t i = 0; i < n; i += 1024) {
        size_t k = n - i < 1024 ? (size_t)(n - i) : 1024;
        if (trav_dataset_reader_read(r, i, k, buf, &err)) {
            trav_dataset_reader_close(r);
            free(sc);
            return cli_error("%s", err.msg);
        }
        for (size_t q = 0; q < k; q++) {
            const trav_dataset_record *d = &buf[q];
            if (d->spawn_id > rs->max_spawn) rs->max_spawn = d->spawn_id;
            if (d->vehicle_id < 0 || d->vehicle_id >= nv || d->spawn_id < 0) {
                rs->aligned = 0;
                continue;
            }
            int v = (int)d->vehicle_id;
            if ((d->spawn_id - v) % nv) rs->aligned = 0;
            slot_scan *s = &sc[v];
            if (d->spawn_id != s->spawn) {
                s->spawn = d->spawn_id;
                s->release = d->sim_time_s - d->t_s;
                s->t_max = d->t_s;
            }
            if (d->t_s > s->t_max) s->t_max = d->t_s;
            s->t_last = d->sim_time_s;
            s->reason = d->end_reason;
        }
    }
    rs->count = n;
    trav_dataset_reader_close(r);
    for (int k = 0; k < nv; k++) {
        const slot_scan *s = &sc[k];
        trav_collect_resume *a = &rs->at[k];
        if (s->spawn < 0) continue; /* nothing stored: from the start */
        double end = spawn_end(s->t_last, s->reason, tau, rate, dur);
        rs->covered += end;
        if (rs->aligned) {
            a->n_spawns = (s->spawn - k) / nv;
            a->skip_records = llround(s->t_max * rate) + 1; /* its windows 0 .. t_max */
            a->release_s = s->release < 0 ? 0 : s->release;
        } else {
            a->t_s = end;
        }
    }
    free(sc);
    return CLI_OK;
}

/* The command line of `trav sim collect`. */
typedef struct {
    const char *terrain, *vpath, *out;
    trav_collect_params cp;
    double checkpoint;
    int resume, quiet, force;
} collect_opts;

/* --seed: any unsigned 64-bit number */
static int parse_seed(const cli_arg *a, void *vo)
{
    char *e;
    errno = 0;
    unsigned long long s = strtoull(a->value, &e, 10);
    if (!*a->value || *e || errno || a->value[0] == '-')
        return cli_usage_error("sim collect", "--seed: '%s' is not a non-negative integer", a->value);
    ((collect_opts *)vo)->cp.seed = s;
    return 0;
}

static void collect_usage(void);

/* The options, in the order of --help. */
#define CLI_OPTS_OF collect_opts
static const cli_opt COLLECT_OPTS[] = {
    {CLI_STRING("terrain", 't', terrain, "T", "heightmap (any GDAL raster)")},
    {CLI_STRING("output", 'o', out, "D.trd", "dataset (chunked, zlib, CRC per chunk)")},
    {CLI_STRING("vehicle", 'V', vpath, "F.ini",
                "vehicle description (default: built-in forwarder)")},
    {CLI_INT("vehicles", 'n', cp.n_vehicles, 1, 10000, "N", "vehicles on the terrain (20)")},
    {CLI_DOUBLE("duration", 'd', cp.duration_s, 0.05, 1e7, "S",
                "simulated seconds per vehicle (500)")},
    {CLI_CUSTOM("seed", 's', parse_seed, "S", "master seed (1)")},
    {CLI_DOUBLE("speed-min", 0, cp.speed_min_mps, 0.001, 20, "V",
                "target speeds U[min, max] (0.07, 2.69 m/s)")},
    {CLI_DOUBLE("speed-max", 0, cp.speed_max_mps, 0.001, 20, "V", "")},
    {CLI_DOUBLE("max-spawn", 0, cp.max_spawn_s, 0, 1e7, "S", "end a spawn after S s (0 = never)")},
    {CLI_INT("threads", 'j', cp.n_threads, 0, 1024, "N",
             "threads (0 = all cores); results do not depend on it")},
    {CLI_DOUBLE("checkpoint", 0, checkpoint, 0, 1e7, "S",
                "make the records so far crash-safe (flush + fsync)\n"
                "every S simulated s per vehicle (10; 0 = only\n"
                "full chunks); the records do not depend on it")},
    {CLI_FLAG("resume", 'r', resume, 1,
              "continue an interrupted run of the same command: each\n"
              "vehicle goes on, with fresh spawns, from the end of its\n"
              "last record in the file (a torn tail is cut off, with a\n"
              "warning); a finished file gets nothing added")},
    {CLI_FLAG("force", 0, force, 1,
              "overwrite an existing D.trd (without it, and without\n"
              "--resume, an existing dataset is refused)")},
    {CLI_FLAG("quiet", 'q', quiet, 1, "no progress on stderr")},
    {CLI_HELP('h')},
    {CLI_END},
};
#undef CLI_OPTS_OF

static void collect_usage(void)
{
    printf("usage: trav sim collect --terrain T.tif -o D.trd [options]\n");
    cli_opts_help(stdout, COLLECT_OPTS, 23, 1);
    printf("Ctrl-C stops cleanly: the file keeps every record written so far.  After a\n"
           "crash or kill the file holds the records up to the last checkpoint.\n");
}

/* The options into *o and the checks that need no file: 0 to go on, -1
 * after --help, else the exit status. */
static int parse_collect_opts(int argc, char **argv, collect_opts *o)
{
    static const cli_cmd cmd = {"sim collect", NULL, COLLECT_OPTS, collect_usage, 0};
    memset(o, 0, sizeof *o);
    trav_collect_params *cp = &o->cp;
    *cp = trav_collect_params_default();
    o->checkpoint = 10.0;
    int rc = cli_opts_parse(&cmd, argc, argv, o);
    if (rc) return rc;
    if (optind < argc) return cli_usage_error("sim collect", "unexpected argument '%s'", argv[optind]);
    if (!o->out) return cli_usage_error("sim collect", "-o/--output is required");
    if (!o->terrain) return cli_usage_error("sim collect", "--terrain is required");
    if (cp->speed_min_mps > cp->speed_max_mps)
        return cli_usage_error("sim collect", "--speed-min is larger than --speed-max");
    if (o->resume && o->force)
        return cli_usage_error("sim collect", "--resume and --force exclude each other");
    /* hours of simulation are not overwritten by a repeated command */
    if (!o->resume && !o->force && access(o->out, F_OK) == 0)
        return cli_error("sim collect: %s exists: --resume continues it, --force overwrites it",
                         o->out);
    return 0;
}

/* --resume of a file that holds `existing` records (rs: what it holds): how
 * the run goes on (cp->resume, and for an older trav's file fresh spawn ids
 * and seed).  1 when there is simulation left to do, 0 when it is complete. */
static int plan_resume(const char *out, int quiet, uint64_t existing, resume_state *rs,
                       trav_collect_params *cp)
{
    int todo = 1;
    double left = cp->duration_s * cp->n_vehicles - rs->covered;
    /* finished: every slot's last spawn was cut by the end (or reaches it) */
    if (left < 0.05 * cp->n_vehicles) todo = 0;
    if (todo && rs->aligned) {
        /* the slots go on where they were, with the spawns the
         * uninterrupted run makes */
        cp->resume = rs->at;
    } else if (todo) {
        /* spawn ids of an older trav's resume: go on from the same times
         * with fresh spawns (new ids, a seed stream of their own) */
        cli_warn("%s: spawn ids do not follow this trav's numbering (an older resume): "
                 "the run goes on with fresh spawns", out);
        for (int k = 0; k < cp->n_vehicles; k++) {
            rs->at[k].n_spawns = 0;
            rs->at[k].skip_records = 0;
            rs->at[k].release_s = -1;
        }
        cp->resume = rs->at;
        cp->spawn_id_base = rs->max_spawn + 1;
        cp->seed = cp->seed ^ (0x9E3779B97F4A7C15ull * (existing + 1));
    }
    if (todo && !quiet)
        fprintf(stderr,
                "trav sim: resuming after %llu records (%.0f of %.0f vehicle-s simulated, "
                "%.0f left)\n",
                (unsigned long long)existing, rs->covered, cp->duration_s * cp->n_vehicles,
                left);
    return todo;
}

static void print_collect_summary(const trav_collect_stats *st, double t0, const char *out)
{
    fprintf(stderr,
            "trav sim: %llu records, %llu spawns (unstable %llu, boundary %llu, stuck %llu, "
            "overturn %llu, timeout %llu, running %llu), %.0f vehicle-s in %.1f s -> %s\n",
            (unsigned long long)st->records, (unsigned long long)st->spawns,
            (unsigned long long)st->end_counts[1], (unsigned long long)st->end_counts[2],
            (unsigned long long)st->end_counts[3], (unsigned long long)st->end_counts[4],
            (unsigned long long)st->end_counts[5], (unsigned long long)st->end_counts[0],
            st->sim_time_s, cli_now() - t0, out);
}

int sim_collect(int argc, char **argv)
{
    collect_opts o;
    int rc = parse_collect_opts(argc, argv, &o);
    if (rc)
        return rc < 0 ? CLI_OK : rc;
    const char *terrain = o.terrain, *vpath = o.vpath, *out = o.out;
    trav_collect_params cp = o.cp;
    const int resume = o.resume, quiet = o.quiet;
    trav_hmap *hm = NULL;
    raster_georef geo;
    trav_vehicle v;
    rc = sim_load_common("sim collect", terrain, vpath, out, &hm, &geo, &v);
    if (rc) return rc;
    /* the physics fingerprint of this simulator, vehicle and step (a resumed
     * run made by another physics then differs in its header and is refused) */
    char fingerprint[TRAV_SIM_FINGERPRINT_LEN + 1];
    {
        trav_error ferr;
        if (trav_sim_fingerprint(&v, &cp.sim, fingerprint, NULL, 0, &ferr)) {
            trav_hmap_destroy(hm);
            return cli_error("sim collect: %s", ferr.msg);
        }
    }
    char *header = build_header(terrain, hm, vpath, &v, &cp, fingerprint);
    if (!header) {
        trav_hmap_destroy(hm);
        return cli_error("out of memory");
    }
    resume_state rs;
    memset(&rs, 0, sizeof rs);
    rs.at = calloc((size_t)cp.n_vehicles, sizeof *rs.at);
    if (!rs.at) {
        free(header);
        trav_hmap_destroy(hm);
        return cli_error("out of memory");
    }
    if (resume && (rc = scan_existing(out, &cp, &rs))) {
        free(rs.at);
        free(header);
        trav_hmap_destroy(hm);
        return rc;
    }
    uint64_t existing = rs.count;
    trav_error err;
    collect_ctx ctx;
    memset(&ctx, 0, sizeof ctx);
    if (trav_dataset_writer_open(out, header, resume, &ctx.w, &err)) {
        free(rs.at);
        free(header);
        trav_hmap_destroy(hm);
        return cli_error("%s", err.msg);
    }
    free(header);
    int todo = 1;
    if (resume && existing)
        todo = plan_resume(out, quiet, existing, &rs, &cp);
    if (todo && resume && existing && access(out, W_OK) != 0) {
        int e = errno;
        free(rs.at);
        trav_dataset_writer_close(ctx.w, NULL);
        trav_hmap_destroy(hm);
        return cli_error("%s: cannot resume it: %s", out, strerror(e));
    }
    trav_collect_stats st;
    memset(&st, 0, sizeof st);
    int status = TRAV_OK;
    if (todo) {
        cli_signals_install(NULL);
        ctx.t0 = cli_now();
        ctx.quiet = quiet;
        ctx.n_vehicles = cp.n_vehicles;
        ctx.checkpoint = o.checkpoint;
        ctx.next_checkpoint = o.checkpoint;
        ctx.done0 = cp.resume ? rs.covered / cp.n_vehicles : 0;
        status = trav_sim_collect(hm, &v, &cp, on_records, &ctx, on_progress, &ctx, &st, &err);
    } else if (!quiet) {
        fprintf(stderr, "trav sim: %s is already complete (%llu records)\n", out,
                (unsigned long long)existing);
    }
    free(rs.at);
    trav_error cerr;
    int cst = trav_dataset_writer_close(ctx.w, &cerr);
    trav_hmap_destroy(hm);
    /* A new file that got no record because the run failed (bad parameters,
     * terrain too small, ...) is only a header: do not leave it behind. */
    if ((status || ctx.failed) && !(status == TRAV_E_CANCELLED && cli_stop) &&
        !(resume && existing) && ctx.records == 0)
        unlink(out);
    if (ctx.failed) return cli_error("%s", ctx.err.msg);
    if (cst) return cli_error("%s", cerr.msg);
    if (status == TRAV_E_CANCELLED && cli_stop) {
        fprintf(stderr, "trav sim: interrupted; %s holds %llu records (continue with --resume)\n",
                out, (unsigned long long)(existing + ctx.records));
        return CLI_FAIL;
    }
    if (status) return cli_error("%s", err.msg);
    if (!quiet && todo)
        print_collect_summary(&st, ctx.t0, out);
    return CLI_OK;
}
