/*
 * trav/dem.h - the DEM input checks: is this raster a terrain in metres?
 *
 * A DEM that is wrong for the network gives maps that look plausible and are
 * wrong (heights in cm or ft, an orthophoto, degrees taken for metres, a Web
 * Mercator grid, undeclared -9999 holes).  These are the judgements, as pure
 * functions on what a reader found, so that every reader applies the same
 * rules with the same messages: `trav` reads rasters with GDAL
 * (tools/raster_dem.c), Python with rasterio (libtrav.HeightMap.from_rasterio);
 * this library reads no raster files and links no GDAL.  docs/inputs.md lists
 * every rule and its message.
 *
 * The steps, in the order a reader calls them:
 *   1. trav_dem_check_meta(): the metadata (CRS, bands, data type, band unit,
 *      scale, nodata, cell): refused (TRAV_E_FORMAT / TRAV_E_INVALID, a
 *      message naming the file, the problem and a fix) or accepted with
 *      warnings (trav_dem_verdict.warn[], for the caller to print: the
 *      library never prints) and the conversion to metres to apply;
 *   2. trav_dem_heights_prepare() on each window of stored values read: holes
 *      (nodata, NaN), stored -> metres, plausible heights, steps between
 *      neighbours;
 *   3. trav_dem_slope_add() over the heights (streamed: windows of rows, the
 *      last row of one window repeated as the first of the next), then
 *      trav_dem_slope_judge(): a slope distribution no ground has (heights in
 *      cm or ft, most likely) is refused or warned about.
 *
 * Helpers for readers: trav_dem_unit_parse() (the spellings of band length
 * units), trav_dem_scale_factors() (a projection's point scale factor from
 * three points' longitude and latitude), trav_dem_utm_zone().
 *
 * Example (a reader that has the values of a whole one-band DEM in z):
 *   trav_dem_meta m = trav_dem_meta_default();
 *   m.name = "dem.tif"; m.n_bands = 1; m.data_type = "Float32"; m.cell_m = 0.25;
 *   m.crs_kind = TRAV_DEM_CRS_PROJECTED; m.crs_unit_m = 1.0; ...
 *   trav_dem_verdict v;
 *   if (trav_dem_check_meta(&m, &v, &err)) { puts(err.msg); return 1; }
 *   for (int k = 0; k < v.n_warn; k++) fprintf(stderr, "warning: %s\n", v.warn[k]);
 *   trav_dem_heights h = trav_dem_heights_default();
 *   h.name = m.name; h.full = grid; h.scale = v.scale; h.offset = v.offset;
 *   if (trav_dem_heights_prepare(&h, z, nx, ny, NULL, NULL, &err)) ...
 *   trav_dem_slope s; trav_dem_slope_init(&s);
 *   trav_dem_slope_add(&s, z, NULL, nx, ny, grid.cell_m, &err);
 *   char warn[TRAV_DEM_WARN_MAX];
 *   if (trav_dem_slope_judge(&s, m.name, warn, sizeof warn, &err)) ...
 *
 * Thread safety: every function works on its arguments only.
 */
#ifndef TRAV_DEM_H
#define TRAV_DEM_H

#include "common.h"
#include "error.h"
#include "hmap.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Plausible heights and steps (metres). */
#define TRAV_DEM_MIN_M -500.0
#define TRAV_DEM_MAX_M 9000.0
#define TRAV_DEM_MAX_STEP_M 100.0
#define TRAV_DEM_COARSE_M 1.0     /* warn above: the network's patch spacing is 0.156 m */
#define TRAV_DEM_QUANT_OK_M 0.01  /* integer heights in steps up to this: no warning */
/* A projected CRS's point scale factor at the terrain, |k - 1|: warned above
 * the first, refused above the second (slopes and distances are off by it). */
#define TRAV_DEM_SCALE_WARN 0.005
#define TRAV_DEM_SCALE_REFUSE 0.02
/* The median slope of the DEM's cells (deg): warned above the first, refused
 * above the second (docs/inputs.md: the real scanned terrains have medians of
 * 5.7-29 deg, the procedural ones (0.05 m cells) 18-40.4 deg; the same in
 * feet 18-70 deg, in centimetres 84-89.4 deg). */
#define TRAV_DEM_SLOPE_WARN_DEG 45.0
#define TRAV_DEM_SLOPE_REFUSE_DEG 75.0

#define TRAV_DEM_MAX_WARN 6
#define TRAV_DEM_WARN_MAX 640

/* ---- band units ------------------------------------------------------- */

typedef enum trav_dem_unit_kind {
    TRAV_DEM_UNIT_NONE = 0,    /* no unit given: heights taken as metres */
    TRAV_DEM_UNIT_METRE = 1,   /* metres in one of its spellings */
    TRAV_DEM_UNIT_LENGTH = 2,  /* another length unit (cm, ft, ...): *metres_per_unit */
    TRAV_DEM_UNIT_UNKNOWN = 3  /* not a length unit this library knows */
} trav_dem_unit_kind;

/* Classify a band unit string: GDAL's unit types and the usual spellings,
 * case-insensitive, trailing text after a space or '(' ignored ("m a.s.l.",
 * "metre (EGM2008)"): m metre(s) meter(s); dm cm mm km and their long forms;
 * ft foot feet international foot; us-ft ftUS US survey foot/feet survey
 * foot; inch(es).  *metres_per_unit (may be NULL) receives the factor (1 for
 * NONE and UNKNOWN); *canonical (may be NULL) a short name ("m", "cm", "ft",
 * "US survey ft", ...; "" for NONE and UNKNOWN), a static string. */
TRAV_API trav_dem_unit_kind trav_dem_unit_parse(const char *unit, double *metres_per_unit,
                                                const char **canonical);

/* ---- metadata --------------------------------------------------------- */

typedef enum trav_dem_crs_kind {
    TRAV_DEM_CRS_NONE = 0,       /* no CRS: coordinates taken as metres (warning) */
    TRAV_DEM_CRS_PROJECTED = 1,
    TRAV_DEM_CRS_GEOGRAPHIC = 2, /* degrees: refused */
    TRAV_DEM_CRS_GEOCENTRIC = 3, /* refused */
    TRAV_DEM_CRS_LOCAL = 4       /* engineering / local: its linear unit is judged */
} trav_dem_crs_kind;

/* What a reader found.  Strings are borrowed for the call; NULL = "". */
typedef struct trav_dem_meta {
    const char *name;          /* the file, as messages name it */
    int n_bands;               /* >= 1 */
    int band;                  /* the band asked for, 1-based; 0 = none asked (band 1;
                                  several bands are then refused) */
    const char *band_hint;     /* how the caller chooses a band ("--band N", "band=N");
                                  NULL: one band only */
    const char *band_list;     /* for that message: "1 'dtm', 2 'dsm'" (may be NULL) */
    int image_band;            /* 0, or a band (1-based) that is an image band: colour
                                  interpretation red/green/blue/alpha/palette/CMYK/HSL/
                                  YCbCr, or a colour table; refused whatever band */
    const char *image_what;    /* e.g. "Red", "a palette (colour table)" */
    const char *image_type;    /* that band's data type name */
    /* the band read */
    const char *data_type;     /* GDAL's type name (Byte, Int8, UInt16, Int16, UInt32,
                                  Int32, UInt64, Int64, Float32, Float64, CInt16, CFloat32,
                                  ...) or numpy's (uint8, int16, float32, complex64, ...) */
    const char *unit;          /* the band's unit string ("" none) */
    double scale, offset;      /* stored -> the band's unit (1 and 0 when none) */
    int has_nodata;
    double nodata;
    /* the CRS */
    int crs_kind;              /* trav_dem_crs_kind */
    const char *crs_desc;      /* "WGS 84 / UTM zone 33N (EPSG:32633)" */
    const char *crs_unit_name; /* the linear unit's name (projected, local) */
    double crs_unit_m;         /* metres per CRS unit (projected, local); 0 = unknown */
    int has_lonlat;            /* 1: lon_deg, lat_deg hold the terrain's centre */
    double lon_deg, lat_deg;   /* WGS 84 (or the CRS's own datum: close enough here) */
    double k_east, k_north;    /* projected: the point scale factor at the centre along
                                  x and y (trav_dem_scale_factors); 0 = unknown */
    double cell_m;             /* the cell in CRS units (metres once accepted) */
} trav_dem_meta;

/* All zero except scale 1, n_bands 1, crs_unit_m 1. */
TRAV_API trav_dem_meta trav_dem_meta_default(void);

typedef struct trav_dem_verdict {
    double scale, offset;      /* metres = stored * scale + offset (unit included) */
    double unit_m;             /* metres per band unit (1 for metres or none) */
    double step_m;             /* quantisation of integer heights in metres, 0 floats */
    int band;                  /* the band to read (1-based) */
    int n_warn;
    char warn[TRAV_DEM_MAX_WARN][TRAV_DEM_WARN_MAX];
} trav_dem_verdict;

/* Judge the metadata (the rules of docs/inputs.md, in order: CRS, bands,
 * data type, scale, unit, cell).  Refusals: TRAV_E_FORMAT (not a DEM in
 * metres: geographic / geocentric CRS, a CRS not in metres, a projected CRS
 * whose scale factor at the terrain is off by more than TRAV_DEM_SCALE_REFUSE,
 * an image, 8-bit or complex data, unusable scale), TRAV_E_INVALID (several
 * bands and none chosen, a band that does not exist).  Warnings: no CRS, a
 * scale factor off by more than TRAV_DEM_SCALE_WARN, heights converted from
 * another length unit, a unit it does not know, quantised integer heights, a
 * cell coarser than TRAV_DEM_COARSE_M.  *out is filled in any case. */
TRAV_API trav_status trav_dem_check_meta(const trav_dem_meta *m, trav_dem_verdict *out,
                                         trav_error *err);

/* The point scale factors of a projection at a point, from the longitude and
 * latitude (deg, WGS 84) of the point (lon0, lat0) and of the points d_m
 * metres (of the projection: d CRS units times the unit) east (x + d) and
 * north (y + d) of it: k = d_m / the ground distance on the WGS 84 ellipsoid
 * (exact to ~1e-6 for d_m of 1-100 m).  Errors: TRAV_E_INVALID. */
TRAV_API trav_status trav_dem_scale_factors(double lon0, double lat0, double lon_e,
                                            double lat_e, double lon_n, double lat_n,
                                            double d_m, double *k_east, double *k_north,
                                            trav_error *err);

/* The UTM zone (1..60) of a longitude, and its EPSG code for a latitude
 * (WGS 84 / UTM: 326zz north, 327zz south); 0 for non-finite input. */
TRAV_API int trav_dem_utm_zone(double lon_deg, double lat_deg, int *epsg);

/* ---- heights ---------------------------------------------------------- */

typedef struct trav_dem_heights {
    const char *name;          /* the file */
    int band;                  /* for messages */
    trav_grid full;            /* the whole raster's grid: messages name the full-raster
                                  row, column and map coordinates */
    int64_t i0, j0;            /* the window's first column and row in it */
    int has_nodata;
    double nodata;             /* compared with the stored values (as float) */
    double scale, offset;      /* trav_dem_verdict's */
    int mask_holes;            /* 0: holes are refused; 1: marked in holes[] and filled */
    const char *nodata_hint;   /* appended to the hole refusal ("or give --nodata mask") */
} trav_dem_heights;

/* Zero, scale 1, band 1. */
TRAV_API trav_dem_heights trav_dem_heights_default(void);

/* Check and convert a window z[ny * nx] (row-major) of stored values in
 * place: nodata and NaN/inf cells are holes (refused with their count and the
 * first one, TRAV_E_NONFINITE, unless mask_holes: then holes[k] = 1 where a
 * hole is and 0 elsewhere, holes[] being the caller's nx * ny bytes, and the
 * count goes to *n_holes); the others become metres (stored * scale +
 * offset) and must lie in [TRAV_DEM_MIN_M, TRAV_DEM_MAX_M] with steps of at
 * most TRAV_DEM_MAX_STEP_M between neighbours (TRAV_E_RANGE naming the first
 * offending cell and a likely cause).  With holes, the holes are then filled
 * with the mean of the other heights (a finite height no masked patch
 * reads).  z is unspecified on error. */
TRAV_API trav_status trav_dem_heights_prepare(const trav_dem_heights *p, float *z, int64_t nx,
                                              int64_t ny, uint8_t *holes, size_t *n_holes,
                                              trav_error *err);

/* ---- slopes ----------------------------------------------------------- */

/* A histogram of cell slopes, 1/4 degree bins.  The slope of a cell (the
 * square between four nodes) is atan of the gradient at its centre (as
 * trav_terrain_stats_compute), cells touching a hole left out. */
#define TRAV_DEM_SLOPE_BINS 360
typedef struct trav_dem_slope {
    uint64_t n;                          /* cells counted */
    double sum_deg;                      /* of the bins' centres (the mean to 0.125 deg) */
    double max_deg;
    uint64_t hist[TRAV_DEM_SLOPE_BINS];  /* bin b: [b / 4, (b + 1) / 4) deg */
} trav_dem_slope;

typedef struct trav_dem_slope_summary {
    uint64_t n;
    double mean_deg, median_deg, p90_deg, max_deg;
    double frac_over_45;                 /* share of cells steeper than 45 deg */
} trav_dem_slope_summary;

TRAV_API void trav_dem_slope_init(trav_dem_slope *s);

/* Add the (nx - 1) x (ny - 1) cells of heights z[ny * nx] (metres, cell_m
 * apart; holes NULL or nx * ny bytes, 1 = hole).  Stream a large raster as
 * windows of full rows, each starting with the last row of the one before.
 * Errors: TRAV_E_INVALID. */
TRAV_API trav_status trav_dem_slope_add(trav_dem_slope *s, const float *z, const uint8_t *holes,
                                        int64_t nx, int64_t ny, double cell_m,
                                        trav_error *err);

/* Mean, median and 90th percentile (to the bin: within 0.125 deg), max. */
TRAV_API void trav_dem_slope_get_summary(const trav_dem_slope *s, trav_dem_slope_summary *out);

/* Judge the slopes: a median above TRAV_DEM_SLOPE_REFUSE_DEG is refused
 * (TRAV_E_RANGE: "heights in cm or ft?"), above TRAV_DEM_SLOPE_WARN_DEG it
 * is a warning, written to warn[n] ("" when none; warn may be NULL).  No
 * cells (a 1-row DEM): nothing to judge. */
TRAV_API trav_status trav_dem_slope_judge(const trav_dem_slope *s, const char *name, char *warn,
                                          size_t n, trav_error *err);

#ifdef __cplusplus
}
#endif

#endif
