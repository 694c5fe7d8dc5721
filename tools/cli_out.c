/* Text outputs of the trav subcommands, written crash-safe: to PATH.tmp.PID,
 * renamed over PATH only when everything was written, removed otherwise, so
 * no half-written file ever stands under the final name.  "-" is stdout. */
#include "cli.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

int cli_out_open(cli_out *o, const char *path)
{
    memset(o, 0, sizeof *o);
    if (!path || !strcmp(path, "-")) {
        o->f = stdout;
        return CLI_OK;
    }
    if (snprintf(o->path, sizeof o->path, "%s", path) >= (int)sizeof o->path ||
        snprintf(o->tmp, sizeof o->tmp, "%s.tmp.%ld", path, (long)getpid()) >= (int)sizeof o->tmp)
        return cli_error("%s: path too long", path);
    if (!(o->f = fopen(o->tmp, "w")))
        return cli_error("%s: cannot create: %s", path, strerror(errno));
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
    if (!ok || werr) {
        remove(o->tmp);
        return ok ? cli_error("%s: write failed: %s", o->path, strerror(e ? e : EIO)) : CLI_FAIL;
    }
    if (rename(o->tmp, o->path) != 0) {
        e = errno;
        remove(o->tmp);
        return cli_error("%s: cannot rename %s over it: %s", o->path, o->tmp, strerror(e));
    }
    return CLI_OK;
}
