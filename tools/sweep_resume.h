/* Resumable split sweeps (trav sweep --part I/N --resume): is a part already
 * done?
 *
 * A part is written under a temporary name and renamed when complete, so a
 * file under its final name is a finished part -- of *some* sweep.  Before a
 * rerun skips it, sweep_part_done() checks that it is this sweep's part and
 * that it is intact:
 *   - its TRAV_SWEEP metadata (PART, TILE_SIZE, TILES, POINTS,
 *     TERRAIN_FINGERPRINT, OPTIONS_FINGERPRINT) and TRAV_VERSION are what this
 *     run would write;
 *   - its grid, CRS, band count and band descriptions are this run's;
 *   - every band of every one of its own tiles reads back (every block
 *     decodes: a truncated or damaged file fails here).
 * Cost: one read of the part's own pixels, a small fraction of the sweep. */
#ifndef TRAV_TOOLS_SWEEP_RESUME_H
#define TRAV_TOOLS_SWEEP_RESUME_H

#include "raster.h"
#include "sweep_tiles.h"

#include <stddef.h>

typedef struct sweep_part_id {
    long part_i, part_n;          /* --part I/N */
    const sweep_tiling *tiling;   /* the run's tiling (tile size, tiles, points) */
    const raster_georef *maps;    /* the output's georeference (grid = the points) */
    int nbands;
    const char *const *desc;      /* nbands band descriptions */
    const char *terrain_fp;       /* TERRAIN_FINGERPRINT, 8 hex digits */
    const char *options_fp;       /* OPTIONS_FINGERPRINT */
} sweep_part_id;

/* 1: `path` holds part id->part_i/part_n of this sweep, verified as above
 * (*ntiles_read: its tiles read back); 0: it must be computed: the file is
 * absent (why = "") or is not this sweep's intact part (why[n] says what
 * differs, naming the item or the tile and band). */
int sweep_part_done(const char *path, const sweep_part_id *id, long long *ntiles_read,
                    char *why, size_t n);

#endif
