/* Internal to `trav sweep`: what tools/cmd_sweep.c (options, main) and the
 * files of the work share.
 *   sweep_meta.c   what the maps record: band descriptions, provenance
 *                  metadata, the parts' fingerprints, the ensemble's members
 *   sweep_run.c    the output grid, the untiled and the tiled sweep, --resume
 *   sweep_mask.c   --nodata mask: the poses whose patch touches a DEM hole
 *   sweep_raw.c    --dump-raw: the floats as computed, for bit-exact checks
 *   sweep_merge.c  trav sweep merge */
#ifndef TRAV_TOOLS_SWEEP_CLI_H
#define TRAV_TOOLS_SWEEP_CLI_H

#include "raster.h"

#include <trav/cnn.h>
#include <trav/sweep.h>

#include <stddef.h>
#include <stdint.h>

#define MB (1024.0 * 1024.0)
/* Network workspaces and patch buffers: about 1.5 MB per thread (sweep.h);
 * a fixed allowance for 16 threads keeps the automatic tile size the same on
 * every machine, so that the parts of a cluster job agree. */
#define WS_ALLOWANCE (16 * 2.0e6)

/* "--co NAME=VALUE" options, at most MAX_CO (cmd_sweep.c). */
#define MAX_CO 64
int sweep_add_co(const char *cmd, const char **co, int *nco, const char *arg);

/* ---- provenance: "KEY=VALUE" metadata items, NULL-terminated (sweep_meta.c) */
typedef struct {
    char **v;
    size_t n, cap;
    int oom; /* an allocation failed: the list is incomplete */
} kvlist;

void kv_add(kvlist *l, const char *key, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
void kv_free(kvlist *l);

/* L, E, A: the measures in the order of the sweep's bands */
extern const char sweep_measures[3];

/* Band descriptions (tools/maps.h): nbands maps bands in the sweep's order
 * [speed][heading][measure], then, with_std, the same again as "_std" bands.
 * NULL when out of memory. */
char **make_descs(const trav_sweep_params *sp, const double *speeds, size_t nbands,
                  int with_std);

/* What a sweep is computed from: the inputs of its provenance and of a
 * part's fingerprints. */
typedef struct {
    const char *terrain, *wpath;
    raster_src *src;     /* the DEM */
    const trav_cnn *cnn; /* the main network */
    long band;
    int nodata;          /* RASTER_NODATA_REFUSE or _MASK */
    int raw, sampling;
    double spacing;
    const double *speeds;
    int nspeeds;
    const trav_sweep_params *sp;
    int n_members;       /* 0: no --uncertainty */
    const double *std_scale;
} sweep_origin;

/* A part records what it was computed from, for `trav sweep merge`: the
 * terrain's fingerprint tfp[16], the options' string opts[n] and its
 * fingerprint ofp[16].  CLI_OK, or CLI_FAIL after printing the error. */
int sweep_part_fingerprints(const sweep_origin *o, char tfp[16], char ofp[16], char *opts,
                            size_t n);

/* The provenance items of the maps' default metadata domain (docs/sweeps.md)
 * into prov; tfp: the part's terrain fingerprint ("" when none).  CLI_OK, or
 * CLI_FAIL after printing the error. */
int sweep_provenance(const sweep_origin *o, const char *tfp, kvlist *prov);

/* --uncertainty: load the ensemble of the main weights wpath into members[]
 * (members[0] = main_cnn), *n of them, and the spread's calibration scale[3].
 * CLI_OK, or CLI_FAIL after printing the error (members[1 .. *n - 1] are
 * loaded and the caller's to destroy in either case). */
int load_ensemble(const char *wpath, trav_cnn *main_cnn, const char *list, trav_cnn **members,
                  int *n, double scale[3]);

/* ---- raw dump (--dump-raw, sweep_raw.c) ---------------------------------- */
typedef struct {
    int fd;
    char *path;              /* the final name */
    struct trav_outfile *of; /* its temporary (trav/outfile.h) */
    int64_t nx, ny;
    int nbands;
} raw_out;

int raw_open(raw_out *r, const char *path, int64_t nx, int64_t ny, int nbands);
/* One band's window buf[ny * nx] at (i0, j0). */
int raw_write(raw_out *r, int band, int64_t i0, int64_t j0, int64_t nx, int64_t ny,
              const float *buf);
/* ok: rename into place; else remove.  Frees r's names in either case. */
int raw_finish(raw_out *r, int ok);

/* ---- --nodata mask (sweep_mask.c) ------------------------------------------
 * Every pose of the points `tile` of pts (NULL: all of them) whose patch
 * touches a hole of hm (holes[] over hm's nodes; hm may be a window of the
 * DEM) becomes NaN in all bands of its heading in out (the layout of
 * trav_sweep_run_tile); *n_masked (may be NULL) grows by the points newly
 * masked. */
int mask_holes(const trav_hmap *hm, const uint8_t *holes, const trav_grid *pts,
               const trav_rect *tile, const trav_sweep_params *sp, float *out, size_t *n_masked,
               trav_error *err);

/* ---- the sweep (sweep_run.c) ----------------------------------------------- */
typedef struct {
    const char *terrain, *outp, *dump_raw;
    long band;
    int nspeeds;
    const double *speeds;
    int quiet, verbose;
    long tile;          /* 0 = automatic */
    double budget;      /* bytes */
    long part_i, part_n; /* part_n = 0: no --part */
    int nodata_mask;     /* --nodata mask */
    const char *meta_terrain, *meta_tfp, *meta_options, *meta_ofp; /* parts' fingerprints */
    const char *const *prov; /* provenance metadata (default domain) */
    int cog;                 /* --cog */
    const char *const *co;   /* --co NAME=VALUE ..., NULL-terminated */
    const trav_cnn *const *members; /* --uncertainty: the ensemble (members[0] = the main network) */
    int n_members;                  /* 0 = no uncertainty bands */
    const double *std_scale;        /* calibration of the spread, per measure */
} sweep_cfg;

/* SIGINT / SIGTERM: "interrupted by ...: no output written"; CLI_FAIL. */
int interrupted_error(void);

/* GDAL's block cache for a memory budget (bytes). */
double cache_bytes_for(double budget);
/* GeoTIFF block side for tiles of T points: aligned with the tiles when
 * possible, so that every block is written once, whole. */
int block_for_tile(int64_t T);

/* The output grid: the whole terrain's, or the region's (node or pixel-edge
 * bounds), aligned to multiples of the spacing with --tap.  *use_region says
 * whether it is a region (the library's trav_grid_region) and region[] its
 * final bounds.  Errors print the coordinates in full with the CRS. */
int sweep_points(const char *terrain, const raster_georef *geo, int have_region, int edges,
                 int tap, double region[4], int *use_region, double s, trav_grid *pts);

/* --resume: 1 when c->outp already holds this part, verified (sweep_resume.h);
 * *rc is then the exit status. */
int resume_skip(const sweep_cfg *c, const raster_georef *geo, const trav_grid *pts, int64_t T,
                char **desc, size_t nbands, int *rc);

/* The whole terrain in memory, one sweep, one write (the untiled sweep). */
int run_single(const sweep_cfg *c, const trav_cnn *cnn, raster_src *src,
               const raster_georef *geo, const trav_grid *pts_replica, const double region[4],
               int have_region, double spacing, trav_sweep_params *sp, char **desc,
               size_t nbands);
/* Tiles of T points: each reads its DEM window (+ halo), is swept, and written. */
int run_tiled(const sweep_cfg *c, const trav_cnn *cnn, raster_src *src,
              const raster_georef *geo, const trav_grid *pts, int64_t T,
              trav_sweep_params *sp, char **desc, size_t nbands);

/* ---- trav sweep merge (sweep_merge.c) -------------------------------------- */
int sweep_merge(int argc, char **argv);

#endif
