/* The paper's synthetic test terrains (flat, incline, Gaussian hill, ring
 * ditch, step) and terrain statistics. */
#include "trav/terrain.h"
#include "internal.h"
#include "terrain_internal.h"

#include <math.h>
#include <string.h>

static const char *const kind_names[TRAV_SYNTH_COUNT] = {"flat", "incline", "hill", "ditch",
                                                         "step"};

const char *trav_synth_kind_name(int kind)
{
    return kind >= 0 && kind < TRAV_SYNTH_COUNT ? kind_names[kind] : NULL;
}

trav_status trav_synth_kind_parse(const char *name, trav_synth_kind *out, trav_error *err)
{
    if (name && out)
        for (int k = 0; k < TRAV_SYNTH_COUNT; k++)
            if (!strcmp(name, kind_names[k])) {
                *out = (trav_synth_kind)k;
                return TRAV_OK;
            }
    return trav_error_set(err, TRAV_E_INVALID,
                          "unknown synthetic terrain '%s' (flat, incline, hill, ditch, step)",
                          name ? name : "(null)");
}

trav_synth_params trav_synth_params_default(trav_synth_kind kind)
{
    trav_synth_params p;
    memset(&p, 0, sizeof p);
    p.size_m = 50.0;
    p.cell_m = 0.05;
    p.height_m = kind == TRAV_SYNTH_HILL ? 2.5 : 1.0;
    p.depth_m = 1.0;
    p.width_m = kind == TRAV_SYNTH_DITCH ? 2.3 : 12.0;
    p.radius_m = 5.0;
    p.smooth_m = 0.5;
    p.incline_deg = 10.0;
    p.azimuth_rad = 0.0;
    return p;
}

#define FWHM_PER_SIGMA 2.3548200450309493 /* 2 sqrt(2 ln 2) */

static trav_status check(trav_synth_kind kind, const trav_synth_params *p, trav_error *err)
{
    if ((int)kind < 0 || (int)kind >= TRAV_SYNTH_COUNT)
        return trav_error_set(err, TRAV_E_INVALID, "unknown synthetic terrain kind %d",
                              (int)kind);
    if (!isfinite(p->offset_x_m) || !isfinite(p->offset_y_m) ||
        fabs(p->offset_x_m) > 1e7 || fabs(p->offset_y_m) > 1e7)
        return trav_error_set(err, TRAV_E_INVALID, "feature offset (%g, %g) m is not finite",
                              p->offset_x_m, p->offset_y_m);
    switch (kind) {
    case TRAV_SYNTH_INCLINE:
        if (!(fabs(p->incline_deg) < 85.0))
            return trav_error_set(err, TRAV_E_INVALID, "incline %g deg is outside (-85, 85)",
                                  p->incline_deg);
        if (!isfinite(p->azimuth_rad))
            return trav_error_set(err, TRAV_E_INVALID, "azimuth is not finite");
        break;
    case TRAV_SYNTH_HILL:
        if (!(fabs(p->height_m) <= 1e4))
            return trav_error_set(err, TRAV_E_INVALID, "hill height %g m is outside [-1e4, 1e4]",
                                  p->height_m);
        /* a minimum, not just > 0: 1 / (2 sigma^2) must stay finite (0 * inf = NaN) */
        if (!(p->width_m >= 1e-6 && p->width_m <= 1e6))
            return trav_error_set(err, TRAV_E_INVALID, "hill width %g m is outside [1e-6, 1e6]",
                                  p->width_m);
        break;
    case TRAV_SYNTH_DITCH:
        if (!(fabs(p->depth_m) <= 1e4))
            return trav_error_set(err, TRAV_E_INVALID, "ditch depth %g m is outside [-1e4, 1e4]",
                                  p->depth_m);
        /* a minimum, not just > 0: 1 / (2 sigma^2) must stay finite (0 * inf = NaN) */
        if (!(p->width_m >= 1e-6 && p->width_m <= 1e6))
            return trav_error_set(err, TRAV_E_INVALID, "ditch width %g m is outside [1e-6, 1e6]",
                                  p->width_m);
        if (!(p->radius_m >= 0.0 && p->radius_m <= 1e6))
            return trav_error_set(err, TRAV_E_INVALID, "ditch radius %g m must be >= 0",
                                  p->radius_m);
        break;
    case TRAV_SYNTH_STEP:
        if (!(fabs(p->height_m) <= 1e4))
            return trav_error_set(err, TRAV_E_INVALID, "step height %g m is outside [-1e4, 1e4]",
                                  p->height_m);
        if (!(p->smooth_m >= 0.0 && p->smooth_m <= 1e6))
            return trav_error_set(err, TRAV_E_INVALID, "step smoothing %g m must be >= 0",
                                  p->smooth_m);
        if (!isfinite(p->azimuth_rad))
            return trav_error_set(err, TRAV_E_INVALID, "azimuth is not finite");
        break;
    default:
        break;
    }
    return TRAV_OK;
}

trav_status trav_terrain_synthetic(trav_synth_kind kind, const trav_synth_params *pin,
                                   trav_hmap **out, trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "output pointer is NULL");
    *out = NULL;
    trav_synth_params p = pin ? *pin : trav_synth_params_default(kind);
    trav_status st = check(kind, &p, err);
    if (st)
        return st;
    trav_grid g;
    if ((st = trav__terrain_grid(p.size_m, p.cell_m, &g, err)))
        return st;
    trav_hmap *hm;
    if ((st = trav_hmap_create(&g, NULL, &hm, err)))
        return st;
    float *z = trav_hmap_data_mut(hm);
    double half = 0.5 * (double)(g.nx - 1) * g.cell_m;
    double cx = g.x0_m + half + p.offset_x_m, cy = g.y0_m - half + p.offset_y_m;
    double ca = cos(p.azimuth_rad), sa = sin(p.azimuth_rad);
    double tn = tan(p.incline_deg * (TRAV__PI / 180.0));
    double sigma = p.width_m / FWHM_PER_SIGMA;
    double inv2s2 = 1.0 / (2.0 * sigma * sigma);

#ifdef _OPENMP
#pragma omp parallel for schedule(static)
#endif
    for (int64_t j = 0; j < g.ny; j++) {
        double dy = g.y0_m - (double)j * g.cell_m - cy;
        float *zr = z + (size_t)j * (size_t)g.nx;
        for (int64_t i = 0; i < g.nx; i++) {
            double dx = g.x0_m + (double)i * g.cell_m - cx;
            double h = 0.0;
            switch (kind) {
            case TRAV_SYNTH_INCLINE:
                h = tn * (dx * ca + dy * sa);
                break;
            case TRAV_SYNTH_HILL:
                h = p.height_m * exp(-(dx * dx + dy * dy) * inv2s2);
                break;
            case TRAV_SYNTH_DITCH: {
                double r = sqrt(dx * dx + dy * dy) - p.radius_m;
                h = -p.depth_m * exp(-r * r * inv2s2);
                break;
            }
            case TRAV_SYNTH_STEP: {
                double s = dx * ca + dy * sa;
                double t = p.smooth_m > 0.0 ? s / p.smooth_m + 0.5 : (s >= 0.0 ? 1.0 : 0.0);
                t = t < 0.0 ? 0.0 : t > 1.0 ? 1.0 : t;
                h = p.height_m * t * t * (3.0 - 2.0 * t);
                break;
            }
            default:
                break;
            }
            zr[i] = (float)h;
        }
    }
    *out = hm;
    return TRAV_OK;
}

trav_status trav_terrain_stats_compute(const trav_hmap *hm, trav_terrain_stats *out,
                                       trav_error *err)
{
    if (!hm || !out)
        return trav_error_set(err, TRAV_E_INVALID, "NULL heightmap or output");
    const trav_grid *g = trav_hmap_grid(hm);
    const float *z = trav_hmap_data(hm);
    size_t n = (size_t)g->nx * (size_t)g->ny, nf = 0;
    double zmin = INFINITY, zmax = -INFINITY, sum = 0.0;
    for (size_t k = 0; k < n; k++) {
        double h = z[k];
        if (!isfinite(h)) continue; /* holes (NaN) are left out */
        zmin = h < zmin ? h : zmin;
        zmax = h > zmax ? h : zmax;
        sum += h;
        nf++;
    }
    if (!nf)
        return trav_error_set(err, TRAV_E_NONFINITE, "the heightmap has no finite height");
    double mean = sum / (double)nf, var = 0.0;
    for (size_t k = 0; k < n; k++) {
        if (!isfinite(z[k])) continue;
        double e = (double)z[k] - mean;
        var += e * e;
    }
    const double t10 = tan(10.0 * TRAV__PI / 180.0), t20 = tan(20.0 * TRAV__PI / 180.0),
                 t30 = tan(30.0 * TRAV__PI / 180.0);
    double inv = 1.0 / (2.0 * g->cell_m), slope_sum = 0.0, gmax = 0.0;
    size_t c10 = 0, c20 = 0, c30 = 0, ncell = 0;
    for (int64_t j = 0; j + 1 < g->ny; j++) {
        const float *r0 = z + (size_t)j * (size_t)g->nx, *r1 = r0 + g->nx;
        for (int64_t i = 0; i + 1 < g->nx; i++) {
            double gx = ((double)r0[i + 1] - r0[i] + (double)r1[i + 1] - r1[i]) * inv;
            double gy = ((double)r1[i] - r0[i] + (double)r1[i + 1] - r0[i + 1]) * inv;
            double gm = sqrt(gx * gx + gy * gy);
            if (!isfinite(gm)) continue; /* a cell with a hole at a corner */
            slope_sum += atan(gm);
            gmax = gm > gmax ? gm : gmax;
            c10 += gm > t10;
            c20 += gm > t20;
            c30 += gm > t30;
            ncell++;
        }
    }
    double nc = ncell ? (double)ncell : NAN;
    out->zmin_m = zmin;
    out->zmax_m = zmax;
    out->zmean_m = mean;
    out->zstd_m = sqrt(var / (double)n);
    out->slope_mean_deg = slope_sum / nc * (180.0 / TRAV__PI);
    out->slope_max_deg = atan(gmax) * (180.0 / TRAV__PI);
    out->frac_slope_10 = (double)c10 / nc;
    out->frac_slope_20 = (double)c20 / nc;
    out->frac_slope_30 = (double)c30 / nc;
    return TRAV_OK;
}
