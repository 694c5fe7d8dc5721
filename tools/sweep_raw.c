/* trav sweep --dump-raw (for bit-exact comparisons; tools/sweep_cli.h).
 * The output as float32, band-major [band][row][col], native (little-endian)
 * order, NaN where the maps are nodata: exactly the floats the sweep
 * computed.  Written in place at its full size (sparse), renamed at the end. */
#include "cli.h"
#include "sweep_cli.h"
#include "trav/outfile.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int raw_open(raw_out *r, const char *path, int64_t nx, int64_t ny, int nbands)
{
    memset(r, 0, sizeof *r);
    r->fd = -1;
    if (!(r->path = strdup(path)))
        return cli_error("out of memory");
    trav_error err;
    if (trav_outfile_begin(path, NULL, &r->of, &err))
        return cli_error("%s", err.msg);
    if ((r->fd = open(trav_outfile_tmp(r->of), O_RDWR | O_CLOEXEC)) < 0)
        return cli_error("%s: cannot open a file there: %s", path, strerror(errno));
    r->nx = nx;
    r->ny = ny;
    r->nbands = nbands;
    if (ftruncate(r->fd, (off_t)(nx * ny * nbands * (int64_t)sizeof(float))) != 0)
        return cli_error("%s: %s", path, strerror(errno));
    return CLI_OK;
}

int raw_write(raw_out *r, int band, int64_t i0, int64_t j0, int64_t nx, int64_t ny,
              const float *buf)
{
    for (int64_t j = 0; j < ny; j++) {
        off_t off = (off_t)((((int64_t)band * r->ny + j0 + j) * r->nx + i0) * (int64_t)sizeof(float));
        size_t len = (size_t)nx * sizeof(float);
        const char *p = (const char *)(buf + j * nx);
        while (len > 0) {
            ssize_t w = pwrite(r->fd, p, len, off);
            if (w < 0 && errno == EINTR)
                continue;
            if (w <= 0)
                return cli_error("%s: write failed: %s", r->path, strerror(errno));
            p += w;
            off += w;
            len -= (size_t)w;
        }
    }
    return CLI_OK;
}

int raw_finish(raw_out *r, int ok)
{
    int rc = CLI_OK;
    if (r->fd >= 0) {
        if (close(r->fd) != 0 && ok)
            rc = cli_error("%s: %s", r->path, strerror(errno));
        r->fd = -1;
    } else if (ok)
        rc = CLI_FAIL; /* never opened */
    if (r->of) {
        trav_error err;
        if (ok && rc == CLI_OK) {
            if (trav_outfile_commit(r->of, &err))
                rc = cli_error("%s", err.msg);
        } else
            trav_outfile_abort(r->of);
        r->of = NULL;
    }
    free(r->path);
    r->path = NULL;
    return rc;
}
