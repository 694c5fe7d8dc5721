/* Tests of the crash-safe output helper (trav/outfile.h): the temporary's
 * name and place, commit and abort, an old file standing until the commit,
 * failures that leave nothing behind, and the clean-up of what dead
 * processes left (kept: live processes' and other hosts' temporaries). */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L /* mkdtemp, gethostname (the Makefile builds tests without it) */
#endif
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "trav/outfile.h"

static char g_dir[256];

static int setup(void **state)
{
    (void)state;
    snprintf(g_dir, sizeof g_dir, "/tmp/test_outfile.XXXXXX");
    return mkdtemp(g_dir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", g_dir);
    return system(cmd) == 0 ? 0 : -1;
}

static const char *tpath(const char *name)
{
    static char buf[4][512];
    static int k;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", g_dir, name);
    return buf[k];
}

static int count_entries(void)
{
    int n = 0;
    DIR *d = opendir(g_dir);
    struct dirent *e;
    while (d && (e = readdir(d)))
        n += strcmp(e->d_name, ".") && strcmp(e->d_name, "..");
    if (d)
        closedir(d);
    return n;
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

static void read_text(const char *path, char *buf, size_t n)
{
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    size_t got = fread(buf, 1, n - 1, f);
    buf[got] = 0;
    fclose(f);
}

static void short_host(char *out, size_t n)
{
    char h[256] = "";
    gethostname(h, sizeof h);
    h[255] = 0;
    char *dot = strchr(h, '.');
    if (dot)
        *dot = 0;
    for (char *c = h; *c; c++)
        if (!((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9') ||
              *c == '-'))
            *c = '_';
    snprintf(out, n, "%s", h[0] ? h : "host");
}

/* The pid of a process that has exited (and been reaped). */
static long dead_pid(void)
{
    pid_t p = fork();
    assert_true(p >= 0);
    if (p == 0)
        _exit(0);
    int status;
    assert_int_equal(waitpid(p, &status, 0), p);
    return (long)p;
}

static void test_commit_replaces_atomically(void **state)
{
    (void)state;
    const char *path = tpath("maps.txt");
    write_text(path, "old");
    trav_outfile *o;
    trav_error err;
    assert_int_equal(trav_outfile_begin(path, NULL, &o, &err), TRAV_OK);
    const char *tmp = trav_outfile_tmp(o);
    /* beside the final name, named PATH.tmp.PID.HOST.XXXXXX */
    char host[64], prefix[600];
    short_host(host, sizeof host);
    snprintf(prefix, sizeof prefix, "%s.tmp.%ld.%s.", path, (long)getpid(), host);
    assert_memory_equal(tmp, prefix, strlen(prefix));
    assert_int_equal(strlen(tmp), strlen(prefix) + 6);
    assert_string_equal(trav_outfile_path(o), path);
    struct stat st;
    assert_int_equal(stat(tmp, &st), 0);
    assert_int_equal(st.st_size, 0);
    mode_t um = umask(0);
    umask(um);
    assert_int_equal(st.st_mode & 0777, 0666 & ~um);
    write_text(tmp, "new");
    char buf[16];
    read_text(path, buf, sizeof buf);
    assert_string_equal(buf, "old"); /* the old file stands until the commit */
    assert_int_equal(trav_outfile_commit(o, &err), TRAV_OK);
    read_text(path, buf, sizeof buf);
    assert_string_equal(buf, "new");
    assert_int_equal(count_entries(), 1);
    unlink(path);
}

static void test_abort_removes_side_files(void **state)
{
    (void)state;
    const char *path = tpath("a.tif");
    trav_outfile *o;
    assert_int_equal(trav_outfile_begin(path, ".tif", &o, NULL), TRAV_OK);
    const char *tmp = trav_outfile_tmp(o);
    assert_string_equal(tmp + strlen(tmp) - 4, ".tif");
    char side[700];
    snprintf(side, sizeof side, "%s.cog.ovr.tmp", tmp); /* what GDAL's COG driver leaves */
    write_text(side, "x");
    assert_int_equal(count_entries(), 2);
    trav_outfile_abort(o);
    assert_int_equal(count_entries(), 0);
    trav_outfile_abort(NULL);
}

static void test_two_in_flight(void **state)
{
    (void)state;
    const char *path = tpath("same.txt");
    trav_outfile *a, *b;
    assert_int_equal(trav_outfile_begin(path, NULL, &a, NULL), TRAV_OK);
    assert_int_equal(trav_outfile_begin(path, NULL, &b, NULL), TRAV_OK);
    assert_string_not_equal(trav_outfile_tmp(a), trav_outfile_tmp(b));
    write_text(trav_outfile_tmp(a), "a");
    write_text(trav_outfile_tmp(b), "b");
    assert_int_equal(trav_outfile_commit(a, NULL), TRAV_OK);
    assert_int_equal(trav_outfile_commit(b, NULL), TRAV_OK);
    char buf[8];
    read_text(path, buf, sizeof buf);
    assert_string_equal(buf, "b"); /* the last commit wins, whole */
    assert_int_equal(count_entries(), 1);
    unlink(path);
}

static void test_failures_leave_nothing(void **state)
{
    (void)state;
    trav_outfile *o = (trav_outfile *)1;
    trav_error err;
    assert_int_equal(trav_outfile_begin("", NULL, &o, &err), TRAV_E_INVALID);
    assert_null(o);
    assert_int_equal(trav_outfile_begin(tpath("dir/"), NULL, &o, &err), TRAV_E_INVALID);
    assert_non_null(strstr(err.msg, "names a directory"));
    assert_int_equal(trav_outfile_begin(tpath("missing/x.txt"), NULL, &o, &err), TRAV_E_IO);
    assert_non_null(strstr(err.msg, "missing/x.txt"));
    assert_non_null(strstr(err.msg, "No such file or directory"));
    assert_int_equal(trav_outfile_commit(NULL, &err), TRAV_E_INVALID);

    /* the final name is a directory: the rename fails, the temporary goes */
    const char *dir = tpath("taken");
    assert_int_equal(mkdir(dir, 0755), 0);
    assert_int_equal(trav_outfile_begin(dir, NULL, &o, &err), TRAV_OK);
    write_text(trav_outfile_tmp(o), "data");
    assert_int_equal(trav_outfile_commit(o, &err), TRAV_E_IO);
    assert_non_null(strstr(err.msg, "cannot rename"));
    assert_int_equal(count_entries(), 1);
    rmdir(dir);

    /* the temporary vanished before the commit: an error, not a success */
    assert_int_equal(trav_outfile_begin(tpath("gone.txt"), NULL, &o, &err), TRAV_OK);
    unlink(trav_outfile_tmp(o));
    assert_int_equal(trav_outfile_commit(o, &err), TRAV_E_IO);
    assert_int_equal(count_entries(), 0);
}

static void test_stale_cleanup(void **state)
{
    (void)state;
    const char *path = tpath("out.tif");
    char host[64], name[700];
    short_host(host, sizeof host);
    long dead = dead_pid();
    /* a killed writer's temporary and its COG side file: removed */
    snprintf(name, sizeof name, "%s.tmp.%ld.%s.Ab3xYz", path, dead, host);
    write_text(name, "stale");
    snprintf(name, sizeof name, "%s.tmp.%ld.%s.Ab3xYz.cog", path, dead, host);
    write_text(name, "stale");
    /* kept: a live process's (pid 1), another host's, this process's own,
     * another output's, and names that are not ours */
    snprintf(name, sizeof name, "%s.tmp.1.%s.Qw7eRt", path, host);
    write_text(name, "live");
    snprintf(name, sizeof name, "%s.tmp.%ld.%s-other.Ab3xYz", path, dead, host);
    write_text(name, "other host");
    snprintf(name, sizeof name, "%s.tmp.%ld.%s.Zz9zZz", path, (long)getpid(), host);
    write_text(name, "mine");
    snprintf(name, sizeof name, "%s.tmp.%ld.%s.Ab3xYz", tpath("other.tif"), dead, host);
    write_text(name, "another output");
    snprintf(name, sizeof name, "%s.tmp.%ld", path, dead);
    write_text(name, "old naming");
    snprintf(name, sizeof name, "%s.tmp.x%ld.%s.Ab3xYz", path, dead, host);
    write_text(name, "not a pid");
    assert_int_equal(count_entries(), 8);

    trav_outfile *o;
    assert_int_equal(trav_outfile_begin(path, NULL, &o, NULL), TRAV_OK);
    assert_int_equal(count_entries(), 7); /* 8 - 2 stale + the new temporary */
    assert_int_equal(trav_outfile_clean_stale(path), 0);
    trav_outfile_abort(o);
    assert_int_equal(count_entries(), 6);
    assert_int_equal(trav_outfile_clean_stale(""), 0);
    assert_int_equal(trav_outfile_clean_stale(NULL), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_commit_replaces_atomically, setup, teardown),
        cmocka_unit_test_setup_teardown(test_abort_removes_side_files, setup, teardown),
        cmocka_unit_test_setup_teardown(test_two_in_flight, setup, teardown),
        cmocka_unit_test_setup_teardown(test_failures_leave_nothing, setup, teardown),
        cmocka_unit_test_setup_teardown(test_stale_cleanup, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
