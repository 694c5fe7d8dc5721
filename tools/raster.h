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
 * write never leaves a half-written file under the final name.
 */
#ifndef TRAV_TOOLS_RASTER_H
#define TRAV_TOOLS_RASTER_H

#include <trav.h>

typedef struct raster_georef {
    trav_grid grid;       /* nodes = pixel centres */
    char crs_wkt[4096];   /* "" when the input had no CRS */
} raster_georef;

/* Read band `band` (1-based) of `path`.  On failure returns a trav_status and
 * fills err with a message that names the file and the problem. */
int raster_read(const char *path, int band, trav_hmap **out, raster_georef *geo,
                trav_error *err);

/* Read every band of `path` as float32 arrays (for maps written by
 * raster_write): *bands is nbands*nx*ny floats (band-major, free() it),
 * *names receives one malloc'd description per band (free each and the array),
 * nodata cells become NaN. */
int raster_read_all(const char *path, raster_georef *geo, int *nbands, float **bands,
                    char ***names, trav_error *err);

/* Write nbands bands of geo->grid.nx * geo->grid.ny floats each (band-major in
 * `data`).  descriptions may be NULL or hold nbands strings (NULL entries
 * allowed).  NaN cells are written as `nodata` when has_nodata. */
int raster_write(const char *path, const raster_georef *geo, int nbands,
                 const float *data, const char *const *descriptions, int has_nodata,
                 float nodata, trav_error *err);

/* A georeference for generated terrains: no CRS, north-west node at
 * (0 + cell/2 ... ) -- i.e. the grid as given. */
void raster_georef_local(raster_georef *geo, const trav_grid *g);

/* A one-line description of a CRS for humans: its name and authority code,
 * e.g. "SWEREF99 TM (EPSG:3006)", or "none" for "". */
void raster_crs_describe(const char *crs_wkt, char *buf, size_t n);

#endif
