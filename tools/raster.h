/* GDAL raster I/O for the tools (the core library has no GDAL dependency).
 *
 * Reading: any GDAL raster (GeoTIFF, ESRI ASCII grid, ...), band 1 (or the
 * band asked for), into a trav_hmap with the grid convention of trav/hmap.h
 * (pixel centres are the nodes).  Only north-up rasters with square pixels and
 * no rotation are accepted.  Nodata and NaN cells are refused with a message
 * naming the count and the first cell (fill them first, e.g. gdal_fillnodata).
 *
 * Writing: GeoTIFF (float32, DEFLATE, tiled), one or more bands with
 * descriptions, optional nodata, the georeference (CRS, origin, cell size)
 * carried over from the input, to a temporary name then renamed, so a failed
 * write never leaves a half-written file under the final name.  Every file
 * written carries its provenance as dataset metadata (default domain, read
 * with gdalinfo or `trav sweep --info FILE`): TRAV_VERSION (trav_version())
 * and TRAV_COMMAND (the command line) always, and the caller's TRAV_* items
 * (raster_dst_opts.prov).  Optionally a Cloud-Optimized GeoTIFF (GDAL's COG
 * driver, with overviews) and GDAL creation options given by the user.
 */
#ifndef TRAV_TOOLS_RASTER_H
#define TRAV_TOOLS_RASTER_H

#include <stdio.h>
#include <trav.h>

typedef struct raster_georef {
    trav_grid grid;       /* nodes = pixel centres */
    char crs_wkt[4096];   /* "" when the input had no CRS */
} raster_georef;

/* Read band `band` (1-based) of `path`.  On failure returns a trav_status and
 * fills err with a message that names the file and the problem. */
int raster_read(const char *path, int band, trav_hmap **out, raster_georef *geo,
                trav_error *err);

/* As raster_read, for commands that only show a raster (terrain info,
 * render hillshade, a hillshade underlay): holes (tagged nodata, NaN, inf)
 * are kept as NaN heights and counted in *n_holes instead of refused; a band
 * with no data at all is refused. */
int raster_read_holes(const char *path, int band, trav_hmap **out, raster_georef *geo,
                      int64_t *n_holes, trav_error *err);

/* Read every band of `path` as float32 arrays (for maps written by
 * raster_write): *bands is nbands*nx*ny floats (band-major, free() it),
 * *names receives one malloc'd description per band (free each and the array),
 * nodata cells become NaN. */
int raster_read_all(const char *path, raster_georef *geo, int *nbands, float **bands,
                    char ***names, trav_error *err);

/* Free what raster_read_all returned (any of it may be NULL). */
void raster_free_all(int nbands, float *bands, char **names);

/* Write nbands bands of geo->grid.nx * geo->grid.ny floats each (band-major in
 * `data`).  descriptions may be NULL or hold nbands strings (NULL entries
 * allowed).  NaN cells are written as `nodata` when has_nodata.  The whole
 * raster in one go through raster_dst_create / _write / _finish: the same
 * checks and the same file (a single row or column of pixels included). */
int raster_write(const char *path, const raster_georef *geo, int nbands,
                 const float *data, const char *const *descriptions, int has_nodata,
                 float nodata, trav_error *err);

struct raster_dst_opts;
/* raster_write with the options of raster_dst_create (provenance, COG,
 * creation options; opts may be NULL). */
int raster_write_ex(const char *path, const raster_georef *geo, int nbands,
                    const float *data, const char *const *descriptions, int has_nodata,
                    float nodata, const struct raster_dst_opts *opts, trav_error *err);

/* A georeference for generated terrains: no CRS, north-west node at
 * (0 + cell/2 ... ) -- i.e. the grid as given. */
void raster_georef_local(raster_georef *geo, const trav_grid *g);

/* A one-line description of a CRS for humans: its name and authority code,
 * e.g. "SWEREF99 TM (EPSG:3006)", or "none" for "". */
void raster_crs_describe(const char *crs_wkt, char *buf, size_t n);

/* ---- Windowed I/O (rasters larger than memory) ----------------------------
 *
 * A raster_src is a raster opened once for reading windows of any band; a
 * raster_dst is a float32 GeoTIFF created empty at its full size (under a
 * temporary name next to the target) whose bands are written window by
 * window, then finished (closed and renamed) or aborted (closed and
 * removed).  Windows are in pixels: columns [i0, i0 + nx), rows [j0, j0 + ny)
 * of the full raster, row 0 = north. */

typedef struct raster_src raster_src;
typedef struct raster_dst raster_dst;

/* Open `path` for windowed reads; *geo receives the full raster's
 * georeference (the same checks as raster_read: north-up, square pixels). */
int raster_src_open(const char *path, raster_src **out, raster_georef *geo, trav_error *err);
void raster_src_close(raster_src *src); /* NULL: no-op */
int raster_src_nbands(const raster_src *src);
/* Band description ("" if none), valid until close. */
const char *raster_src_band_desc(const raster_src *src, int band);
/* Metadata item KEY of domain (NULL = default); NULL when absent. */
const char *raster_src_meta(const raster_src *src, const char *key, const char *domain);

/* Read a window of band `band` (1-based) into a new heightmap whose grid is
 * that window of the raster: x0 = geo.x0 + i0 * cell, y0 = geo.y0 - j0 *
 * cell.  Nodata/NaN cells and absurd heights are refused as by raster_read,
 * the message naming the cell's row and column in the full raster. */
int raster_src_read_hmap(raster_src *src, int band, int64_t i0, int64_t j0, int64_t nx,
                         int64_t ny, trav_hmap **out, trav_error *err);

/* Read a window of band `band` into buf[ny * nx] (row-major); nodata cells
 * become NaN. */
int raster_src_read(raster_src *src, int band, int64_t i0, int64_t j0, int64_t nx, int64_t ny,
                    float *buf, trav_error *err);

typedef struct raster_dst_opts {
    int block;   /* GeoTIFF tile side in pixels, a multiple of 16 (0 = 256) */
    int sparse;  /* 1: blocks never written take no space and read as nodata */
    const char *const *meta; /* NULL or "KEY=VALUE" strings, NULL-terminated,
                                stored in metadata domain `meta_domain` */
    const char *meta_domain; /* NULL = default domain */
    const char *const *prov; /* NULL or "KEY=VALUE" strings, NULL-terminated: the
                                provenance, in the default domain; TRAV_VERSION and
                                TRAV_COMMAND are added when absent */
    int cog;     /* 1: the final file is a Cloud-Optimized GeoTIFF: the GeoTIFF is
                    written under its temporary name as usual, then copied by
                    GDAL's COG driver (overviews, RESAMPLING=AVERAGE, DEFLATE with
                    the floating-point predictor, 512 x 512 blocks) into a second
                    temporary, which is renamed */
    const char *const *co; /* NULL or "NAME=VALUE" GDAL creation options,
                              NULL-terminated, overriding trav's defaults: of the
                              GTiff driver, or with cog of the COG driver (check
                              them first with raster_check_creation_options) */
    int (*stop)(void); /* NULL, or polled during the COG copy: non-zero stops it
                          (raster_dst_finish then fails with TRAV_E_CANCELLED) */
    const char *const *units; /* NULL or nbands band unit types (NULL or "" entries:
                                 none), e.g. "kJ/m": GIS tools show them */
} raster_dst_opts;

/* Create `path` (really a temporary next to it) with geo->grid's size,
 * nbands float32 bands, descriptions (NULL or nbands strings), nodata. */
int raster_dst_create(const char *path, const raster_georef *geo, int nbands,
                      const char *const *descriptions, int has_nodata, float nodata,
                      const raster_dst_opts *opts, raster_dst **out, trav_error *err);
/* Write buf[ny * nx] (row-major) into the window of band `band` (1-based);
 * NaN cells become the nodata value. */
int raster_dst_write(raster_dst *dst, int band, int64_t i0, int64_t j0, int64_t nx, int64_t ny,
                     const float *buf, trav_error *err);
/* Flush, close and rename to the final name; dst is freed in any case. */
int raster_dst_finish(raster_dst *dst, trav_error *err);
/* Close and remove the temporary file; NULL: no-op. */
void raster_dst_abort(raster_dst *dst);
/* The temporary file name (for signal handlers: unlink it). */
const char *raster_dst_tmpname(const raster_dst *dst);

/* NULL-terminated "KEY=VALUE" metadata items of `domain` (NULL = default),
 * owned by the raster, valid until close; NULL when there are none. */
const char *const *raster_src_meta_list(const raster_src *src, const char *domain);

/* ---- Output options and provenance ----------------------------------------- */

/* Check user creation options ("NAME=VALUE" each) against the GTiff driver, or
 * the COG driver when cog: TRAV_E_INVALID with GDAL's message for an unknown
 * option or value, a missing '=' or an empty name. */
int raster_check_creation_options(int cog, const char *const *co, trav_error *err);

/* The command line of this process (/proc/self/cmdline), shell-quoted where
 * needed, into buf[n] (truncated with "..."); "" when unavailable. */
void raster_command_line(char *buf, size_t n);

/* SHA-256 of a file's bytes as 64 lower-case hex digits (hex[65]); 0 on
 * success, -1 with errno set when it cannot be read. */
int raster_file_sha256(const char *path, char hex[65]);

/* What `trav sweep --info FILE` prints about a raster: size, bands, CRS,
 * block layout, compression, predictor, COG layout, overviews, and every
 * metadata item of the default and TRAV_SWEEP domains, to f. */
int raster_print_info(const char *path, FILE *f, trav_error *err);

/* Cap GDAL's block cache (bytes) -- bounded memory for windowed I/O. */
void raster_set_cache_max(int64_t bytes);

/* ---- DEMs: the input checks of every command that reads a terrain ---------
 *
 * (docs/inputs.md.)  The judgements are the core library's (trav/dem.h), the
 * same that Python's HeightMap.from_rasterio applies; these functions read
 * what GDAL knows and hand it over.  raster_dem_open() opens a DEM for
 * windowed reads and checks what its metadata tells (trav_dem_check_meta):
 *   refused (a message with a hint):
 *     a geographic or geocentric CRS, a CRS whose unit is not the metre, a
 *     projected CRS whose scale factor at the terrain is off by more than
 *     TRAV_DEM_SCALE_REFUSE (Web Mercator), 8-bit data and bands of an RGB /
 *     palette image (an orthophoto), several bands when no band was chosen;
 *   warned (info->warn[]):
 *     heights in another length unit (cm, ft, US ft, ...: converted), a unit
 *     that is no length, integer heights (quantised), no CRS, a scale factor
 *     off by more than TRAV_DEM_SCALE_WARN, a cell coarser than
 *     TRAV_DEM_COARSE_M.
 * raster_dem_scan() then reads the whole band once, streamed in strips of
 * rows: the terrain fingerprint of every value, the height
 * checks below on every cell, and the slope plausibility check
 * (trav_dem_slope_judge: refused or warned, "heights in cm or ft?").
 * raster_dem_read() checks the heights it reads (trav_dem_heights_prepare:
 * scale, offset and unit applied): nodata/NaN cells are refused or, with
 * RASTER_NODATA_MASK, returned as a hole mask (and filled with a finite
 * height in the heightmap); heights outside [TRAV_DEM_MIN_M, TRAV_DEM_MAX_M]
 * and steps of more than TRAV_DEM_MAX_STEP_M between neighbouring cells are
 * refused naming the first offending pixel (row, column and map
 * coordinates). */

#define RASTER_DEM_MIN_M TRAV_DEM_MIN_M
#define RASTER_DEM_MAX_M TRAV_DEM_MAX_M
#define RASTER_DEM_MAX_STEP_M TRAV_DEM_MAX_STEP_M
#define RASTER_DEM_COARSE_M TRAV_DEM_COARSE_M
#define RASTER_DEM_QUANT_OK_M TRAV_DEM_QUANT_OK_M
#define RASTER_DEM_MAX_WARN 8

enum { RASTER_NODATA_REFUSE = 0, RASTER_NODATA_MASK = 1 };

typedef struct raster_dem_opts {
    int band;               /* 1-based; 0 = not chosen: band 1, several bands refused */
    int nodata;             /* RASTER_NODATA_REFUSE or RASTER_NODATA_MASK */
    const char *band_hint;  /* how this command chooses a band ("--band N"); NULL: none */
    const char *nodata_hint;/* appended to the nodata refusal ("or give --nodata mask") */
} raster_dem_opts;

typedef struct raster_dem_info {
    int band;                /* the band read */
    int nbands;
    char type[32];           /* GDAL data type name, e.g. "Float32" */
    char unit[64];           /* the band's unit ("" none) */
    double unit_m;           /* metres per band unit (1: metres or none) */
    double scale, offset;    /* applied to the stored values (the unit included) */
    double step_m;           /* quantisation step of integer heights, 0 for floats */
    int has_nodata;
    double nodata;           /* the stored nodata value */
    char crs[256];           /* raster_crs_describe() */
    int scanned;             /* slope holds the whole DEM's slopes (scan, raster_read_dem) */
    trav_dem_slope_summary slope;
    int nwarn;
    char warn[RASTER_DEM_MAX_WARN][TRAV_DEM_WARN_MAX];
} raster_dem_info;

/* Open and check a DEM (above); *geo is its georeference, *info what was
 * found and the warnings to print (the caller prints them: cli_warn). */
int raster_dem_open(const char *path, const raster_dem_opts *opts, raster_src **out,
                    raster_georef *geo, raster_dem_info *info, trav_error *err);

/* Read a window of the DEM's band (raster_src_read_hmap's grid) with the
 * value checks above.  holes: NULL with RASTER_NODATA_REFUSE; else *holes
 * receives NULL when the window has no hole, or a malloc'd mask of wnx * wny
 * bytes (1 = hole, free() it), and *n_holes their count (may be NULL). */
int raster_dem_read(raster_src *src, int64_t i0, int64_t j0, int64_t nx, int64_t ny,
                    trav_hmap **out, uint8_t **holes, size_t *n_holes, trav_error *err);

/* The whole DEM as one heightmap (raster_dem_open + raster_dem_read + close,
 * then the slope check on it): the terrain loader of the commands that need
 * it in memory (trav sim). */
int raster_read_dem(const char *path, const raster_dem_opts *opts, trav_hmap **out,
                    raster_georef *geo, raster_dem_info *info, trav_error *err);

/* One streamed pass over the DEM's band (strips of whole rows, ~16 MB each,
 * one row carried over the seam): the fingerprint of every stored value, the
 * height checks of raster_dem_read on every cell (holes counted, not
 * judged), the slope histogram and its judgement (a refusal is an error, a
 * warning goes to info->warn).  info may be NULL.  Cost: one read of the
 * band (docs/sweeps.md). */
int raster_dem_scan(raster_src *src, raster_dem_info *info, trav_error *err);

/* The terrain fingerprint: a CRC-32 of the DEM's grid, CRS, band, nodata,
 * scale and offset (the unit included) and of every stored value in row
 * order (NaN in one pattern), as raster_dem_scan computed it (it runs the
 * scan when it has not run).  Two files of the same values (copies, other
 * compression or block layout) agree; any edited value changes it (CRC-32:
 * a change of up to 32 consecutive bits always, any other change with
 * probability 1 - 2^-32). */
int raster_dem_fingerprint(raster_src *src, uint32_t *crc, trav_error *err);

/* 1 when the two CRS are the same (both none, or equivalent definitions). */
int raster_crs_same(const char *wkt_a, const char *wkt_b);

#endif
