/* trav plan --points / --gpx: the route as field-ready layers (issue 23): a
 * point layer with the maps' values at every vertex (CSV, or a GeoPackage
 * with the maps' CRS), and a GPX track in WGS 84 for field devices.  Each is
 * written under a temporary name and renamed. */
#include "cli.h"
#include "plan_layers.h"
#include "raster.h"
#include "raster_internal.h"
#include "trav/outfile.h"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal.h>
#include <ogr_api.h>
#include <ogr_srs_api.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static int ends_with(const char *s, const char *suffix)
{
    size_t a = strlen(s), b = strlen(suffix);
    return a >= b && !strcasecmp(s + a - b, suffix);
}

/* Heights along the path from the DEM (NaN where it has none); z[n]. */
static int path_heights(const char *dem, const trav_path *path, double *z)
{
    size_t n = trav_path_size(path);
    const trav_path_point *p = trav_path_points(path);
    for (size_t k = 0; k < n; k++) z[k] = NAN;
    if (!dem) return CLI_OK;
    trav_hmap *hm = NULL;
    trav_error err;
    if (raster_read_holes(dem, 1, &hm, NULL, NULL, &err) != TRAV_OK)
        return cli_error("--dem: %s", err.msg);
    size_t inside = 0;
    for (size_t k = 0; k < n; k++) {
        double h;
        if (trav_hmap_height(hm, p[k].x_m, p[k].y_m, &h) == TRAV_OK && isfinite(h)) {
            z[k] = h;
            inside++;
        }
    }
    trav_hmap_destroy(hm);
    if (!inside)
        return cli_error("--dem %s: no point of the route lies on it (another area or CRS?)", dem);
    return CLI_OK;
}

typedef struct {
    size_t k;
    double s_m, z_m;
    const trav_path_point *p;
} vertex;

/* The fields of one vertex, in the order of FIELDS. */
static const char *const FIELDS[] = {"seq", "s_m", "x", "y", "z_m", "heading_deg", "speed_mps",
                                     "L", "E", "A", "L_bound", "cost", "cum_cost"};
#define N_FIELDS (sizeof FIELDS / sizeof FIELDS[0])

static void vertex_values(const vertex *v, double out[N_FIELDS])
{
    const trav_path_point *p = v->p;
    double vals[N_FIELDS] = {(double)v->k, v->s_m, p->x_m, p->y_m, v->z_m, 45.0 * p->heading,
                             p->speed_mps, p->L, p->E, p->A, p->L_bound, p->cost, p->cum_cost};
    memcpy(out, vals, sizeof vals);
}

static int write_csv(const char *out, const trav_path *path, const double *z)
{
    cli_out o;
    if (cli_out_open(&o, out) != CLI_OK) return CLI_FAIL;
    for (size_t f = 0; f < N_FIELDS; f++) fprintf(o.f, "%s%s", f ? "," : "", FIELDS[f]);
    fputc('\n', o.f);
    const trav_path_point *p = trav_path_points(path);
    double s = 0;
    for (size_t k = 0; k < trav_path_size(path); k++) {
        if (k) s += hypot(p[k].x_m - p[k - 1].x_m, p[k].y_m - p[k - 1].y_m);
        vertex v = {k, s, z[k], &p[k]};
        double vals[N_FIELDS];
        vertex_values(&v, vals);
        for (size_t f = 0; f < N_FIELDS; f++) {
            if (f) fputc(',', o.f);
            if (isnan(vals[f])) continue; /* an empty field: no value (z without --dem) */
            fprintf(o.f, f == 0 ? "%.0f" : f < 4 || f == 4 ? "%.3f" : "%.6g", vals[f]);
        }
        fputc('\n', o.f);
    }
    return cli_out_close(&o, 1);
}

/* A new OGR data source of `driver` for `out`, under a temporary name ending
 * in `suffix` (trav/outfile.h; GDAL creates the file itself); CLI_OK or an
 * error printed. */
static int ogr_create(const char *driver, const char *out, const char *suffix, trav_outfile **of,
                      GDALDatasetH *ds)
{
    *ds = NULL;
    GDALDriverH drv = GDALGetDriverByName(driver);
    if (!drv) return cli_error("GDAL has no %s driver", driver);
    trav_error err;
    if (trav_outfile_begin(out, suffix, of, &err)) return cli_error("%s", err.msg);
    unlink(trav_outfile_tmp(*of)); /* the name is ours; the driver wants to create it */
    *ds = GDALCreate(drv, trav_outfile_tmp(*of), 0, 0, 0, GDT_Unknown, NULL);
    if (!*ds) {
        cli_error("%s: cannot create it (%s)", out, CPLGetLastErrorMsg());
        trav_outfile_abort(*of);
        *of = NULL;
        return CLI_FAIL;
    }
    return CLI_OK;
}

/* Close ds and put the file in place (ok) or remove it. */
static int finish(GDALDatasetH ds, trav_outfile *of, int ok)
{
    CPLErrorReset();
    GDALClose(ds);
    if (ok && CPLGetLastErrorType() >= CE_Failure)
        ok = 0, cli_error("%s: write failed (%s)", trav_outfile_path(of), CPLGetLastErrorMsg());
    if (!ok) {
        trav_outfile_abort(of);
        return CLI_FAIL;
    }
    trav_error err;
    if (trav_outfile_commit(of, &err)) return cli_error("%s", err.msg);
    return CLI_OK;
}

static int write_gpkg(const char *out, const char *crs_wkt, const trav_path *path,
                      const double *z)
{
    trav_outfile *of;
    GDALDatasetH ds;
    if (ogr_create("GPKG", out, ".gpkg", &of, &ds)) return CLI_FAIL;
    OGRSpatialReferenceH srs = NULL;
    if (crs_wkt && crs_wkt[0]) {
        srs = OSRNewSpatialReference(NULL);
        if (OSRSetFromUserInput(srs, crs_wkt) != OGRERR_NONE) {
            OSRDestroySpatialReference(srs);
            srs = NULL;
        }
    }
    OGRLayerH ly = GDALDatasetCreateLayer(ds, "route_points", srs, wkbPoint, NULL);
    if (srs) OSRDestroySpatialReference(srs);
    int ok = ly != NULL;
    for (size_t f = 0; ok && f < N_FIELDS; f++) {
        OGRFieldDefnH fd = OGR_Fld_Create(FIELDS[f], f == 0 ? OFTInteger : OFTReal);
        ok = OGR_L_CreateField(ly, fd, TRUE) == OGRERR_NONE;
        OGR_Fld_Destroy(fd);
    }
    const trav_path_point *p = trav_path_points(path);
    double s = 0;
    ok = ok && OGR_L_StartTransaction(ly) == OGRERR_NONE;
    for (size_t k = 0; ok && k < trav_path_size(path); k++) {
        if (k) s += hypot(p[k].x_m - p[k - 1].x_m, p[k].y_m - p[k - 1].y_m);
        vertex v = {k, s, z[k], &p[k]};
        double vals[N_FIELDS];
        vertex_values(&v, vals);
        OGRFeatureH ft = OGR_F_Create(OGR_L_GetLayerDefn(ly));
        for (size_t f = 0; f < N_FIELDS; f++)
            if (!isnan(vals[f])) {
                if (f == 0) OGR_F_SetFieldInteger(ft, 0, (int)vals[f]);
                else OGR_F_SetFieldDouble(ft, (int)f, vals[f]);
            }
        OGRGeometryH g = OGR_G_CreateGeometry(wkbPoint);
        OGR_G_SetPoint_2D(g, 0, p[k].x_m, p[k].y_m);
        OGR_F_SetGeometryDirectly(ft, g);
        ok = OGR_L_CreateFeature(ly, ft) == OGRERR_NONE;
        OGR_F_Destroy(ft);
    }
    ok = ok && OGR_L_CommitTransaction(ly) == OGRERR_NONE;
    if (!ok) cli_error("%s: cannot write the route's points (%s)", out, CPLGetLastErrorMsg());
    return finish(ds, of, ok);
}

static int write_gpx(const char *out, const char *crs_wkt, const trav_path *path, const double *z)
{
    if (!crs_wkt || !crs_wkt[0])
        return cli_error("--gpx %s: the maps have no CRS, and GPX holds WGS 84 longitude, latitude; "
                         "assign the CRS to the maps (gdal_edit.py -a_srs EPSG:XXXX)", out);
    OGRSpatialReferenceH src = OSRNewSpatialReference(NULL), dst = OSRNewSpatialReference(NULL);
    OGRCoordinateTransformationH ct = NULL;
    if (OSRSetFromUserInput(src, crs_wkt) == OGRERR_NONE && OSRSetWellKnownGeogCS(dst, "WGS84") == OGRERR_NONE) {
        OSRSetAxisMappingStrategy(src, OAMS_TRADITIONAL_GIS_ORDER);
        OSRSetAxisMappingStrategy(dst, OAMS_TRADITIONAL_GIS_ORDER);
        ct = OCTNewCoordinateTransformation(src, dst);
    }
    int ok = ct != NULL;
    trav_outfile *of = NULL;
    GDALDatasetH ds = NULL;
    OGRLayerH ly = NULL;
    if (!ok)
        cli_error("--gpx %s: cannot transform the maps' CRS to WGS 84", out);
    else if (ogr_create("GPX", out, ".gpx", &of, &ds))
        ok = 0;
    else if (!(ly = GDALDatasetCreateLayer(ds, "track_points", dst,
                                           isnan(z[0]) ? wkbPoint : wkbPoint25D, NULL)))
        ok = 0;
    const trav_path_point *p = trav_path_points(path);
    for (size_t k = 0; ok && k < trav_path_size(path); k++) {
        double x = p[k].x_m, y = p[k].y_m;
        int good = 0;
        if (!OCTTransformEx(ct, 1, &x, &y, NULL, &good) || !good) {
            ok = 0;
            break;
        }
        OGRFeatureH ft = OGR_F_Create(OGR_L_GetLayerDefn(ly));
        OGR_F_SetFieldInteger(ft, OGR_F_GetFieldIndex(ft, "track_fid"), 0);
        OGR_F_SetFieldInteger(ft, OGR_F_GetFieldIndex(ft, "track_seg_id"), 0);
        char desc[96];
        snprintf(desc, sizeof desc, "L %.2f E %.2f A %.2f v %.2f m/s", p[k].L, p[k].E, p[k].A,
                 p[k].speed_mps);
        OGR_F_SetFieldString(ft, OGR_F_GetFieldIndex(ft, "desc"), desc);
        if (!isnan(z[k])) OGR_F_SetFieldDouble(ft, OGR_F_GetFieldIndex(ft, "ele"), z[k]);
        OGRGeometryH g = OGR_G_CreateGeometry(isnan(z[k]) ? wkbPoint : wkbPoint25D);
        if (isnan(z[k])) OGR_G_SetPoint_2D(g, 0, x, y);
        else OGR_G_SetPoint(g, 0, x, y, z[k]);
        OGR_F_SetGeometryDirectly(ft, g);
        ok = OGR_L_CreateFeature(ly, ft) == OGRERR_NONE;
        OGR_F_Destroy(ft);
    }
    if (ct) OCTDestroyCoordinateTransformation(ct);
    OSRDestroySpatialReference(src);
    OSRDestroySpatialReference(dst);
    if (!ok && ds) cli_error("%s: cannot write the GPX track (%s)", out, CPLGetLastErrorMsg());
    return ds ? finish(ds, of, ok) : CLI_FAIL;
}

int plan_write_layers(const plan_layers *o, const char *crs_wkt, const trav_path *path)
{
    if (!o->points && !o->gpx) return CLI_OK;
    size_t n = trav_path_size(path);
    double *z = malloc((n ? n : 1) * sizeof *z);
    if (!z) return cli_error("out of memory");
    int rc = path_heights(o->dem, path, z);
    raster_gdal_begin();
    CPLPushErrorHandler(CPLQuietErrorHandler);
    if (rc == CLI_OK && o->points)
        rc = ends_with(o->points, ".gpkg") ? write_gpkg(o->points, crs_wkt, path, z)
                                           : write_csv(o->points, path, z);
    if (rc == CLI_OK && o->gpx) rc = write_gpx(o->gpx, crs_wkt, path, z);
    CPLPopErrorHandler();
    raster_gdal_end();
    free(z);
    return rc;
}

int plan_check_layers(const plan_layers *o, const char *maps)
{
    const char *ins[] = {maps, o->dem};
    if (o->points && (cli_check_output("--points", o->points, ins, 2) != CLI_OK))
        return CLI_FAIL;
    if (o->points && !ends_with(o->points, ".csv") && !ends_with(o->points, ".gpkg"))
        return cli_usage_error("plan", "--points %s: give a .csv or a .gpkg file", o->points);
    if (o->gpx && cli_check_output("--gpx", o->gpx, ins, 2) != CLI_OK) return CLI_FAIL;
    if (o->dem && access(o->dem, R_OK) != 0)
        return cli_error("--dem %s: cannot read it", o->dem);
    return CLI_OK;
}
