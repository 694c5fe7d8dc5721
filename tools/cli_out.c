/* Text outputs of the trav subcommands, written crash-safe through the
 * library's one helper (trav/outfile.h): to a temporary beside PATH, fsynced
 * and renamed over PATH only when everything was written, removed otherwise,
 * so no half-written file ever stands under the final name.  "-" is stdout. */
#include "cli.h"
#include "trav/outfile.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int cli_out_open(cli_out *o, const char *path)
{
    memset(o, 0, sizeof *o);
    if (!path || !strcmp(path, "-")) {
        o->f = stdout;
        return CLI_OK;
    }
    trav_error err;
    if (trav_outfile_begin(path, NULL, &o->of, &err))
        return cli_error("%s", err.msg);
    if (!(o->f = fopen(trav_outfile_tmp(o->of), "w"))) {
        int e = errno;
        trav_outfile_abort(o->of);
        o->of = NULL;
        return cli_error("%s: cannot create: %s", path, strerror(e));
    }
    return CLI_OK;
}

int cli_out_close(cli_out *o, int ok)
{
    if (!o->f)
        return ok ? CLI_OK : CLI_FAIL;
    int werr = fflush(o->f) != 0 || ferror(o->f);
    int e = errno;
    if (o->f == stdout) {
        o->f = NULL;
        if (werr && ok)
            return cli_error("stdout: write failed: %s", strerror(e));
        return ok ? CLI_OK : CLI_FAIL;
    }
    werr |= fclose(o->f) != 0;
    o->f = NULL;
    trav_outfile *of = o->of;
    o->of = NULL;
    if (!ok || werr) {
        const char *path = trav_outfile_path(of);
        int rc = ok ? cli_error("%s: write failed: %s", path, strerror(e ? e : EIO)) : CLI_FAIL;
        trav_outfile_abort(of);
        return rc;
    }
    trav_error err;
    if (trav_outfile_commit(of, &err))
        return cli_error("%s", err.msg);
    return CLI_OK;
}

/* The directory part of path into buf ("." when there is none). */
static void dir_of(const char *path, char *buf, size_t n)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        snprintf(buf, n, ".");
    else if (slash == path)
        snprintf(buf, n, "/");
    else
        snprintf(buf, n, "%.*s", (int)(slash - path), path);
}

int cli_check_output(const char *what, const char *path, const char *const *inputs, size_t n)
{
    what = what && *what ? what : "-o";
    if (!path || !*path)
        return cli_error("%s: the output path is empty", what);
    if (strcmp(path, "-") == 0)
        return CLI_OK; /* stdout, where the command allows it */
    size_t len = strlen(path);
    if (path[len - 1] == '/')
        return cli_error("%s %s: names a directory; give a file name (e.g. %sout.tif)", what,
                         path, path);
    char dir[4096];
    dir_of(path, dir, sizeof dir);
    struct stat st;
    if (stat(dir, &st) != 0)
        return cli_error("%s %s: the directory %s %s (create it first: mkdir -p %s)", what, path,
                         dir, errno == ENOENT ? "does not exist" : strerror(errno), dir);
    if (!S_ISDIR(st.st_mode))
        return cli_error("%s %s: %s is not a directory", what, path, dir);
    if (access(dir, W_OK | X_OK) != 0)
        return cli_error("%s %s: cannot write in the directory %s: %s", what, path, dir,
                         strerror(errno));
    struct stat so;
    int exists = stat(path, &so) == 0;
    if (exists && S_ISDIR(so.st_mode))
        return cli_error("%s %s: is a directory; give a file name", what, path);
    for (size_t k = 0; exists && k < n; k++) {
        struct stat si;
        if (inputs[k] && stat(inputs[k], &si) == 0 && si.st_dev == so.st_dev &&
            si.st_ino == so.st_ino)
            return cli_error("%s %s: is the input %s; write the output to another file", what,
                             path, inputs[k]);
    }
    return CLI_OK;
}
