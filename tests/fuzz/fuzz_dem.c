/* Fuzz the CLI's DEM reader (tools/raster_dem.c over tools/raster_src.c and
 * raster.c: the DEM checks of every terrain reader) with GDAL's drivers
 * parsing the input: the input is a file in GDAL's /vsimem/.  Only the
 * drivers of the rasters a DEM usually comes in are kept (GeoTIFF, ESRI
 * ASCII grid, XYZ, Surfer grids, USGS DEM): the others parse files libtrav
 * never meant to hand them, and VRT would open other files by name.
 * raster_dem_open, then -- for rasters of at most 4096 cells, to keep every
 * run fast -- the scan, the fingerprint and the read of the whole DEM (with
 * holes refused or, for an odd-sized input, masked), and the whole-raster
 * reader of tools/raster.c.  What comes back must be consistent: a
 * heightmap of the opened grid, finite heights, a hole mask that counts. */
#include "fuzz.h"

#include "raster.h"
#include "raster_internal.h"

#include <cpl_conv.h>
#include <cpl_vsi.h>
#include <gdal.h>
#include <math.h>

#define MAX_CELLS 4096

static const char *const KEEP[] = {"GTiff", "AAIGrid", "XYZ", "GSAG", "GSBG", "GS7BG", "USGSDEM"};

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    raster_gdal_begin(); /* registers every driver, once */
    raster_gdal_end();
    for (int i = GDALGetDriverCount() - 1; i >= 0; i--) {
        GDALDriverH d = GDALGetDriver(i);
        const char *name = GDALGetDriverShortName(d);
        int keep = 0;
        for (size_t k = 0; k < sizeof KEEP / sizeof *KEEP; k++) keep |= !strcmp(name, KEEP[k]);
        if (!keep) {
            GDALDeregisterDriver(d);
            GDALDestroyDriver(d);
        }
    }
    GDALSetCacheMax64(16 << 20); /* the block cache: RSS stays small */
    CPLSetConfigOption("GDAL_PAM_ENABLED", "NO"); /* no .aux.xml beside the input */
    CPLSetConfigOption("GDAL_DISABLE_READDIR_ON_OPEN", "EMPTY_DIR");
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 262144) return 0;
    const char *fn = "/vsimem/fuzz_dem";
    GByte *copy = VSIMalloc(size ? size : 1);
    if (!copy) abort();
    if (size) memcpy(copy, data, size);
    VSILFILE *vf = VSIFileFromMemBuffer(fn, copy, size, TRUE /* GDAL frees it */);
    if (!vf) abort();
    VSIFCloseL(vf);

    raster_dem_opts opts;
    memset(&opts, 0, sizeof opts);
    opts.nodata = size % 2 ? RASTER_NODATA_MASK : RASTER_NODATA_REFUSE;
    raster_src *src = NULL;
    raster_georef geo;
    raster_dem_info info;
    trav_error err;
    if (raster_dem_open(fn, &opts, &src, &geo, &info, &err) == TRAV_OK) {
        const trav_grid *g = &geo.grid;
        FUZZ_CHECK(g->nx > 0 && g->ny > 0 && isfinite(g->cell_m) && g->cell_m > 0,
                   "opened grid %lld x %lld, cell %g", (long long)g->nx, (long long)g->ny, g->cell_m);
        FUZZ_CHECK(info.nwarn >= 0 && info.nwarn <= RASTER_DEM_MAX_WARN, "%d warnings", info.nwarn);
        if (g->nx * g->ny <= MAX_CELLS) {
            uint32_t crc;
            (void)raster_dem_scan(src, &info, &err);
            (void)raster_dem_fingerprint(src, &crc, &err);
            trav_hmap *hm = NULL;
            uint8_t *holes = NULL;
            size_t nh = 0;
            int st = raster_dem_read(src, 0, 0, g->nx, g->ny, &hm,
                                     opts.nodata == RASTER_NODATA_MASK ? &holes : NULL, &nh, &err);
            if (st == TRAV_OK) {
                const trav_grid *hg = trav_hmap_grid(hm);
                FUZZ_CHECK(hg->nx == g->nx && hg->ny == g->ny, "heightmap of another grid");
                const float *z = trav_hmap_data(hm);
                size_t n = (size_t)(g->nx * g->ny), count = 0;
                for (size_t k = 0; k < n; k++) {
                    FUZZ_CHECK(isfinite(z[k]), "height %zu is %g", k, z[k]);
                    count += holes && holes[k];
                }
                FUZZ_CHECK(count == nh && (nh == 0) == (holes == NULL), "holes %zu, mask counts %zu",
                           nh, count);
                trav_hmap_destroy(hm);
                free(holes);
            }
            /* the whole-raster reader (trav terrain, trav render) */
            raster_georef g2;
            trav_hmap *hm2 = NULL;
            if (raster_read(fn, 1, &hm2, &g2, &err) == TRAV_OK) trav_hmap_destroy(hm2);
        }
        raster_src_close(src);
    }
    VSIUnlink(fn);
    return 0;
}
