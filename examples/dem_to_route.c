/* dem_to_route: a GeoTIFF DEM -> traversability maps -> an optimal route,
 * with the libtrav C API (GDAL reads the DEM; libtrav never does I/O of
 * rasters itself).  Run by `make test` (tests/cli/test_examples.sh).
 *
 *   cc dem_to_route.c $(pkg-config --cflags --libs libtrav gdal) -o dem_to_route
 *   ./dem_to_route DEM.tif WEIGHTS.trvw X0,Y0 X1,Y1
 *
 * Prints the route's length, energy, time and smallest L, and its points. */
#include <trav.h>

#include <gdal.h>
#include <stdio.h>
#include <stdlib.h>

/* Band 1 of a north-up GeoTIFF with square pixels as a libtrav heightmap
 * (its nodes at the pixel centres, as trav's own reader places them). */
static int read_dem(const char *path, trav_hmap **hm, trav_error *err)
{
    GDALAllRegister();
    GDALDatasetH ds = GDALOpen(path, GA_ReadOnly);
    if (!ds) return fprintf(stderr, "%s: cannot open\n", path), 1;
    double gt[6];
    int nx = GDALGetRasterXSize(ds), ny = GDALGetRasterYSize(ds), rc = 1;
    float *z = malloc(sizeof *z * (size_t)nx * (size_t)ny);
    if (GDALGetGeoTransform(ds, gt) != CE_None || gt[2] != 0 || gt[4] != 0 || gt[1] != -gt[5])
        fprintf(stderr, "%s: not a north-up raster with square pixels\n", path);
    else if (!z || GDALRasterIO(GDALGetRasterBand(ds, 1), GF_Read, 0, 0, nx, ny, z, nx, ny,
                                GDT_Float32, 0, 0) != CE_None)
        fprintf(stderr, "%s: cannot read band 1\n", path);
    else {
        trav_grid g = {nx, ny, gt[1], gt[0] + 0.5 * gt[1], gt[3] + 0.5 * gt[5]};
        if (trav_hmap_create(&g, z, hm, err) == TRAV_OK) rc = 0; /* refuses NaN heights */
        else fprintf(stderr, "%s: %s\n", path, err->msg);
    }
    free(z);
    GDALClose(ds);
    return rc;
}

int main(int argc, char **argv)
{
    double x0, y0, x1, y1;
    if (argc != 5 || sscanf(argv[3], "%lf,%lf", &x0, &y0) != 2 ||
        sscanf(argv[4], "%lf,%lf", &x1, &y1) != 2) {
        fprintf(stderr, "usage: %s DEM.tif WEIGHTS.trvw X0,Y0 X1,Y1\n", argv[0]);
        return 2;
    }
    trav_error err;
    trav_hmap *hm = NULL;
    trav_cnn *cnn = NULL;
    trav_path *path = NULL;
    float *maps = NULL;
    int rc = 1;
    if (read_dem(argv[1], &hm, &err)) goto done;
    if (trav_cnn_load(argv[2], &cnn, &err) != TRAV_OK) {
        fprintf(stderr, "%s\n", err.msg);
        goto done;
    }
    /* the sweep: 8 headings at 1.3 m/s on a 1 m grid of points, pixel edges on whole metres
     * (target-aligned, as trav sweep lays them) */
    trav_grid pts;
    trav_sweep_params sp = trav_sweep_params_default();
    if (trav_hmap_sample_grid_tap(hm, 1.0, &pts, &err) != TRAV_OK) {
        fprintf(stderr, "%s\n", err.msg);
        goto done;
    }
    size_t n = trav_sweep_out_size(&pts, &sp);
    trav_sweep_stats st;
    if (!(maps = malloc(n * sizeof *maps)) ||
        trav_sweep_run(cnn, hm, &pts, &sp, maps, n, &st, &err) != TRAV_OK) {
        fprintf(stderr, "sweep: %s\n", maps ? err.msg : "out of memory");
        goto done;
    }
    printf("maps: %lld x %lld points x 8 headings in %.2f s\n", (long long)pts.nx,
           (long long)pts.ny, st.seconds);
    /* the planner on the sweep's output in place, the paper's cost */
    trav_plan_maps pm;
    trav_plan_params pp = trav_plan_params_default();
    if (trav_plan_maps_from_sweep(maps, &pts, &sp, 0, &pm, &err) != TRAV_OK ||
        trav_plan_run(&pm, &pp, x0, y0, x1, y1, &path, &err) != TRAV_OK) {
        fprintf(stderr, "plan: %s\n", err.msg);
        goto done;
    }
    const trav_path_stats *ps = trav_path_get_stats(path);
    printf("route: %zu points, %.1f m, energy %.0f kJ, time %.0f s, min L %.2f\n",
           trav_path_size(path), ps->length_m, ps->energy_j / 1e3, ps->time_s, ps->min_L);
    const trav_path_point *p = trav_path_points(path);
    for (size_t k = 0; k < trav_path_size(path); k++)
        printf("%.2f,%.2f\n", p[k].x_m, p[k].y_m);
    rc = 0;
done:
    trav_path_destroy(path);
    free(maps);
    trav_cnn_destroy(cnn);
    trav_hmap_destroy(hm);
    return rc;
}
