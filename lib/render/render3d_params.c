/* The 3-D render parameters' defaults: the same in builds with and without
 * OSMesa (render3d.c / render3d_none.c hold only trav_render_3d_draw itself). */
#include "trav/render3d.h"

#include <math.h>
#include <string.h>

trav_render_3d_params trav_render_3d_params_default(void)
{
    trav_render_3d_params p;
    memset(&p, 0, sizeof p);
    p.width_px = 1200;
    p.height_px = 900;
    p.azimuth_deg = 200.0;
    p.elevation_deg = 35.0;
    p.z_scale = 1.0;
    p.max_side_vertices = 800;
    p.scale = trav_render_colorscale_default();
    p.background = (trav_render_rgba){255, 255, 255, 255};
    p.height_low = (trav_render_rgba){70, 110, 60, 255};
    p.height_high = (trav_render_rgba){225, 215, 190, 255};
    p.path_width_px = 4.0;
    p.path_lift_m = 0.5;
    p.arrow_heading_rad = NAN;
    return p;
}
