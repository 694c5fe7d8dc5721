/*
 * trav/outfile.h - crash-safe output files: written under a temporary name,
 * renamed over the final name when complete.
 *
 * Every file libtrav and its tools write goes through this one helper, so no
 * half-written file ever stands under its final name, whatever stops the
 * writer (an error, Ctrl-C, kill -9, a full disk, a power cut):
 *
 *     trav_outfile *o;
 *     if (trav_outfile_begin("maps.tif", NULL, &o, &err)) return ...;
 *     FILE *f = fopen(trav_outfile_tmp(o), "wb");     // or open(), or GDALCreate()
 *     ... write, fclose(f) ...
 *     if (ok) st = trav_outfile_commit(o, &err);      // fsync, rename, fsync the directory
 *     else trav_outfile_abort(o);                     // removes the temporary
 *
 * The temporary lies beside the final name (same directory, so the rename is
 * atomic) and is named PATH.tmp.PID.HOST.XXXXXX[SUFFIX]: the writer's process
 * id, its host's short name and six random characters.  begin() removes the
 * temporaries of the same PATH that a process of this host left when it died
 * (kill -9, a crash, a power cut), so a rerun cleans up after a killed one;
 * temporaries of live processes and of other hosts (a cluster's shared file
 * system) are left alone.  Anything whose name starts with the temporary's
 * name (GDAL's side files, PATH.tmp.PID.HOST.XXXXXX.ovr.tmp) counts as part
 * of it.
 *
 * Durability (the fsync policy): commit() fsyncs the temporary's data before
 * the rename and the directory after it, so once commit() returns TRAV_OK the
 * file survives a power cut under its final name; until then the old file
 * (if any) stands.  Appending writers (datasets) fsync what they append
 * themselves.
 *
 * The temporary is created with mode 0666 & ~umask, as fopen() would create
 * the final name.  Thread safety: a trav_outfile belongs to one thread; any
 * number may be in flight at once.  Ownership: begin() allocates, commit()
 * and abort() free (commit() also when it fails, after removing the
 * temporary).
 */
#ifndef TRAV_OUTFILE_H
#define TRAV_OUTFILE_H

#include "common.h"
#include "error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct trav_outfile trav_outfile;

/* Create an empty temporary file for `path` (suffix, e.g. ".gpkg" for a
 * writer that goes by the extension, may be NULL) and remove the stale
 * temporaries of `path` that dead processes of this host left.  Fails with
 * TRAV_E_IO naming the path when the directory is missing or not writable,
 * TRAV_E_INVALID for an empty path or one that names a directory. */
TRAV_API trav_status trav_outfile_begin(const char *path, const char *suffix, trav_outfile **out,
                                        trav_error *err);

/* The temporary file's name, to open, write and close before commit(). */
TRAV_API const char *trav_outfile_tmp(const trav_outfile *o);

/* The final name given to begin(). */
TRAV_API const char *trav_outfile_path(const trav_outfile *o);

/* fsync the temporary, rename it over the final name, fsync the directory;
 * frees o.  On failure the temporary is removed, the final name keeps what it
 * held, and err names the path and the reason.  NULL is TRAV_E_INVALID. */
TRAV_API trav_status trav_outfile_commit(trav_outfile *o, trav_error *err);

/* Remove the temporary (and its side files) and free o.  NULL is a no-op. */
TRAV_API void trav_outfile_abort(trav_outfile *o);

/* Remove the temporaries of `path` left by dead processes of this host;
 * returns how many files were removed (begin() calls it). */
TRAV_API int trav_outfile_clean_stale(const char *path);

#ifdef __cplusplus
}
#endif
#endif /* TRAV_OUTFILE_H */
