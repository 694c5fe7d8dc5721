/* Crash-safe output files (trav/outfile.h): a temporary beside the final
 * name, fsync, rename, fsync of the directory; stale temporaries of dead
 * processes removed by the next writer of the same name. */
#include "internal.h"
#include "trav/outfile.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>

struct trav_outfile {
    char *path; /* the final name */
    char *tmp;  /* PATH.tmp.PID.HOST.XXXXXX[SUFFIX] */
};

#define HOST_MAX 32

/* This host's short name, reduced to [A-Za-z0-9-] (others become '_'), so it
 * is one '.'-free field of the temporary's name. */
static void host_name(char out[HOST_MAX + 1])
{
    char buf[256];
    if (gethostname(buf, sizeof buf) != 0)
        buf[0] = 0;
    buf[sizeof buf - 1] = 0;
    size_t n = 0;
    for (const char *c = buf; *c && *c != '.' && n < HOST_MAX; c++)
        out[n++] = ((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') ||
                    (*c >= '0' && *c <= '9') || *c == '-') ? *c : '_';
    if (n == 0)
        memcpy(out, "host", n = 4);
    out[n] = 0;
}

/* The directory of path ("." when it has none) and where its last component
 * starts. */
static char *dir_of(const char *path, const char **base)
{
    const char *slash = strrchr(path, '/');
    *base = slash ? slash + 1 : path;
    if (!slash)
        return trav__strdup(".");
    if (slash == path)
        return trav__strdup("/");
    size_t n = (size_t)(slash - path);
    char *d = trav__malloc(n + 1);
    if (d) {
        memcpy(d, path, n);
        d[n] = 0;
    }
    return d;
}

/* Parse "PID.HOST.R..." (what follows "BASE.tmp."); 1 when it is one of
 * ours: pid > 0 and host's field then at least 6 more characters. */
static int parse_tmp_tail(const char *s, long *pid, const char **host, size_t *host_len)
{
    char *end;
    errno = 0;
    long p = strtol(s, &end, 10);
    if (errno || end == s || p <= 0 || *end != '.' || s[0] < '0' || s[0] > '9')
        return 0;
    const char *h = end + 1, *dot = strchr(h, '.');
    if (!dot || dot == h || strlen(dot + 1) < 6)
        return 0;
    *pid = p;
    *host = h;
    *host_len = (size_t)(dot - h);
    return 1;
}

/* Unlink the entries of prefix's directory whose names start with prefix's
 * last component and whose remaining tail `doomed` accepts; returns how many
 * were removed. */
static int unlink_matching(const char *prefix, int (*doomed)(const char *tail, void *ud), void *ud)
{
    const char *base;
    char *dir = dir_of(prefix, &base);
    if (!dir || !*base) {
        free(dir);
        return 0;
    }
    size_t blen = strlen(base);
    int removed = 0;
    DIR *d = opendir(dir);
    if (d) {
        struct dirent *e;
        while ((e = readdir(d))) {
            const char *n = e->d_name;
            if (strncmp(n, base, blen) != 0 || !doomed(n + blen, ud))
                continue;
            size_t len = strlen(dir) + 1 + strlen(n) + 1;
            char *full = trav__malloc(len);
            if (!full)
                break;
            snprintf(full, len, "%s/%s", dir, n);
            removed += unlink(full) == 0;
            free(full);
        }
        closedir(d);
    }
    free(dir);
    return removed;
}

/* ".tmp.PID.HOST.R..." of a dead process of this host (ud: the host name). */
static int stale_tail(const char *tail, void *ud)
{
    const char *host = ud;
    long pid;
    const char *h;
    size_t hl;
    if (strncmp(tail, ".tmp.", 5) != 0 || !parse_tmp_tail(tail + 5, &pid, &h, &hl) ||
        hl != strlen(host) || memcmp(h, host, hl) != 0)
        return 0;
    /* alive (or not ours to signal: EPERM) -> keep */
    return !((pid_t)pid == getpid() || kill((pid_t)pid, 0) == 0 || errno != ESRCH);
}

int trav_outfile_clean_stale(const char *path)
{
    if (!path || !*path)
        return 0;
    char host[HOST_MAX + 1];
    host_name(host);
    return unlink_matching(path, stale_tail, host);
}

/* Six characters from [A-Za-z0-9] that differ between calls, processes and
 * threads (the name's uniqueness comes from O_EXCL; this only spreads it). */
static void random_tag(char out[7], unsigned attempt)
{
    static const char alnum[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    uint64_t x = ((uint64_t)ts.tv_nsec * 0x9E3779B97F4A7C15ull) ^ (uint64_t)ts.tv_sec ^
                 ((uint64_t)getpid() << 32) ^ (uint64_t)(uintptr_t)out ^
                 ((uint64_t)attempt * 0xBF58476D1CE4E5B9ull);
    for (int i = 0; i < 6; i++) {
        x ^= x >> 31;
        x *= 0x94D049BB133111EBull;
        x ^= x >> 29;
        out[i] = alnum[x % (sizeof alnum - 1)];
    }
    out[6] = 0;
}

trav_status trav_outfile_begin(const char *path, const char *suffix, trav_outfile **out,
                               trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "trav_outfile_begin: NULL out");
    *out = NULL;
    if (!path || !*path)
        return trav_error_set(err, TRAV_E_INVALID, "the output path is empty");
    if (path[strlen(path) - 1] == '/')
        return trav_error_set(err, TRAV_E_INVALID, "%s: names a directory, not a file", path);
    suffix = suffix ? suffix : "";
    trav_outfile_clean_stale(path);

    char host[HOST_MAX + 1];
    host_name(host);
    size_t n = strlen(path) + strlen(suffix) + HOST_MAX + 48;
    trav_outfile *o = trav__calloc(1, sizeof *o);
    if (o) {
        o->path = trav__strdup(path);
        o->tmp = trav__malloc(n);
    }
    if (!o || !o->path || !o->tmp) {
        if (o) {
            free(o->path);
            free(o->tmp);
        }
        free(o);
        return trav_error_set(err, TRAV_E_NOMEM, "%s: out of memory", path);
    }
    int fd = -1, e = 0;
    for (unsigned attempt = 0; attempt < 100 && fd < 0; attempt++) {
        char tag[7];
        random_tag(tag, attempt);
        snprintf(o->tmp, n, "%s.tmp.%ld.%s.%s%s", path, (long)getpid(), host, tag, suffix);
        fd = open(o->tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        e = errno;
        if (fd < 0 && e != EEXIST)
            break;
    }
    if (fd < 0) {
        free(o->path);
        free(o->tmp);
        free(o);
        return trav_error_set(err, TRAV_E_IO, "%s: cannot create a file there: %s", path,
                              strerror(e));
    }
    close(fd);
    *out = o;
    return TRAV_OK;
}

const char *trav_outfile_tmp(const trav_outfile *o)
{
    return o ? o->tmp : NULL;
}

const char *trav_outfile_path(const trav_outfile *o)
{
    return o ? o->path : NULL;
}

static int any_tail(const char *tail, void *ud)
{
    (void)tail;
    (void)ud;
    return 1;
}

/* Remove the temporary and the side files whose names start with it. */
static void remove_tmp(const trav_outfile *o)
{
    unlink(o->tmp);
    unlink_matching(o->tmp, any_tail, NULL);
}

static void outfile_free(trav_outfile *o)
{
    free(o->path);
    free(o->tmp);
    free(o);
}

void trav_outfile_abort(trav_outfile *o)
{
    if (!o)
        return;
    remove_tmp(o);
    outfile_free(o);
}

/* fsync a file or directory by name; 0 or an errno.  Directories on file
 * systems that cannot sync them (EINVAL) count as synced. */
static int sync_path(const char *p, int is_dir)
{
    int fd = open(p, O_RDONLY | O_CLOEXEC | (is_dir ? O_DIRECTORY : 0));
    if (fd < 0)
        return errno;
    int e = 0;
    while (fsync(fd) != 0) {
        if (errno == EINTR)
            continue;
        e = errno;
        break;
    }
    close(fd);
    return is_dir && (e == EINVAL || e == EROFS) ? 0 : e;
}

trav_status trav_outfile_commit(trav_outfile *o, trav_error *err)
{
    if (!o)
        return trav_error_set(err, TRAV_E_INVALID, "trav_outfile_commit: NULL");
    int e = sync_path(o->tmp, 0);
    trav_status st = TRAV_OK;
    if (e)
        st = trav_error_set(err, TRAV_E_IO, "%s: cannot sync the written file to disk: %s",
                            o->path, strerror(e));
    else if (rename(o->tmp, o->path) != 0)
        st = trav_error_set(err, TRAV_E_IO, "%s: cannot rename the temporary file over it: %s",
                            o->path, strerror(errno));
    if (st) {
        remove_tmp(o);
        outfile_free(o);
        return st;
    }
    /* the new name's directory entry: best effort, the file is in place */
    const char *base;
    char *dir = dir_of(o->path, &base);
    if (dir)
        sync_path(dir, 1);
    free(dir);
    outfile_free(o);
    return TRAV_OK;
}
