/* 3D renders in a build without OSMesa (WITH_OSMESA=0). */
#include "trav/render3d.h"
#include "internal.h"

trav_status trav_render_3d_draw(const trav_hmap *terrain, const float *values,
                                const trav_grid *values_grid, const trav_render_3d_params *p,
                                const trav_render_3d_path *paths, size_t n_paths,
                                trav_render_image **out, trav_error *err)
{
    (void)terrain; (void)values; (void)values_grid; (void)p; (void)paths; (void)n_paths;
    if (out) *out = NULL;
    return trav_error_set(err, TRAV_E_UNSUPPORTED,
                          "3D renders need OSMesa: rebuild libtrav-render with WITH_OSMESA=1");
}
