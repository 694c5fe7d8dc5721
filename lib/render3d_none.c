/* 3D renders in a build without OSMesa (WITH_OSMESA=0). */
#include "trav/render3d.h"
#include "internal.h"

#include <math.h>
#include <string.h>

trav_render3d_params trav_render3d_params_default(void)
{
    trav_render3d_params p;
    memset(&p, 0, sizeof p);
    p.width_px = 1200;
    p.height_px = 900;
    p.arrow_heading_rad = NAN;
    return p;
}

trav_status trav_render3d(const trav_hmap *terrain, const float *values,
                          const trav_grid *values_grid, const trav_render3d_params *p,
                          const trav_render3d_path *paths, size_t n_paths, trav_image **out,
                          trav_error *err)
{
    (void)terrain; (void)values; (void)values_grid; (void)p; (void)paths; (void)n_paths;
    if (out) *out = NULL;
    return trav_error_set(err, TRAV_E_UNSUPPORTED,
                          "3D renders need OSMesa: rebuild with WITH_OSMESA=1");
}
