/* Internal to tools/raster*.c: the GDAL plumbing the reader, the writer, the
 * DEM checks and the provenance helpers share (the API is tools/raster.h).
 *   raster.c             GDAL set-up, georeferences, whole-raster reads, CRS
 *   raster_src.c         windowed reads (raster_src)
 *   raster_dst.c         writes: raster_dst (window by window, COG) and
 *                        raster_write, one window per band
 *   raster_dem.c         DEMs: the input checks of every command that reads one
 *   raster_provenance.c  creation options, the command line, SHA-256, --info */
#ifndef TRAV_TOOLS_RASTER_INTERNAL_H
#define TRAV_TOOLS_RASTER_INTERNAL_H

#include "raster.h"

#include <gdal.h>
#include <ogr_srs_api.h>

#include <stdint.h>

/* Rasters larger than this are refused before anything is allocated. */
#define RASTER_MAX_VALUES ((int64_t)1 << 31)

/* GDAL's own error printing is silenced between begin and end; its last
 * message is raster_gdal_msg() (never NULL). */
void raster_gdal_begin(void);
void raster_gdal_end(void);
const char *raster_gdal_msg(void);

/* Open for reading, with a plain message for the common file-system errors. */
int raster_open_ds(const char *path, GDALDatasetH *ds, trav_error *err);

/* The steps raster_src_open and raster_dem_open share, between
 * raster_gdal_begin and raster_src_finish: start makes *s (possibly NULL on
 * error) with its dataset and path; describe reads its georeference and
 * band count (at least one band); finish ends the GDAL section and hands s
 * out through *out and *geo (may be NULL), or closes it when st is an
 * error, returning st. */
int raster_src_start(const char *path, raster_src **s, trav_error *err);
int raster_src_describe(raster_src *s, trav_error *err);
int raster_src_finish(raster_src *s, int st, raster_src **out, raster_georef *geo);

/* windowed: the raster is only read in windows, so its size is not limited
 * by what one heightmap may hold (trav_grid_check), only by GDAL's int sizes
 * and the cell size range. */
int raster_georef_from_ds(GDALDatasetH ds, const char *path, raster_georef *geo, int windowed,
                          trav_error *err);

/* Count NaN/inf and nodata cells of a window (columns from i0, rows from j0
 * of the full raster geo); fill err naming the first by its full-raster row
 * and column. */
int raster_check_cells(const char *path, const trav_grid *full, int band, const float *z,
                       int64_t i0, int64_t j0, int64_t wnx, int64_t wny, int has_nd, double nd,
                       trav_error *err);

/* TRAV_E_INVALID unless the window lies inside grid g and is not too large. */
int raster_window_ok(const char *path, const trav_grid *g, int64_t i0, int64_t j0, int64_t nx,
                     int64_t ny, trav_error *err);

struct raster_src {
    GDALDatasetH ds;
    char *path;
    raster_georef geo;
    int nbands;
    /* set by raster_dem_open */
    int dem, band, nodata_mode, has_nd;
    double nd, scale, offset;
    char nodata_hint[160];
    /* set by raster_dem_scan */
    int fp_done;
    uint32_t fp;
};

/* Read a window of band `band` of s into buf[ny * nx], as stored (nodata
 * values as they are); *has_nd and *nd: the band's nodata value. */
int raster_read_window(raster_src *s, int band, int64_t i0, int64_t j0, int64_t nx, int64_t ny,
                       float *buf, int *has_nd, double *nd, trav_error *err);

/* raster_crs_describe of a parsed CRS: "NAME (AUTHORITY:CODE)" or "NAME". */
void raster_srs_describe(OGRSpatialReferenceH srs, char *buf, size_t n);

/* The window (i0, j0, nx, ny) of band `band` of s, as stored (no nodata or
 * range checks), in a heightmap window of the raster (trav_hmap_create_window:
 * it samples in the raster's frame), and the band's nodata value (*has_nd
 * 0: none); the window checked first.  *out is NULL on error. */
int raster_read_window_hmap(raster_src *s, int band, int64_t i0, int64_t j0, int64_t nx,
                            int64_t ny, trav_hmap **out, int *has_nd, double *nd,
                            trav_error *err);

/* "NAME=VALUE" -> name (into key[n]) and value; 0 when malformed. */
int raster_split_kv(const char *kv, char *key, size_t n, const char **val);

#endif
