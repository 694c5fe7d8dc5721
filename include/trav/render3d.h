/*
 * trav/render3d.h - off-screen 3D renders of a terrain coloured by a map.
 *
 * OSMesa (Mesa's software rasteriser, no display, no GPU) draws the terrain
 * surface as a lit triangle mesh, coloured by any raster on the terrain (a
 * sweep band: L, E, A or a cost for one heading) or by height, with optional
 * paths draped on the surface and a heading arrow, into a trav_render_image that
 * trav_render_image_write_png() saves.  Part of libtrav-render (<trav_render.h>),
 * the only libtrav library that links OSMesa.  A libtrav-render built without
 * OSMesa (WITH_OSMESA=0) returns TRAV_E_UNSUPPORTED;
 * trav_render_has_feature("osmesa") tells beforehand.
 *
 * Camera: looks at the terrain's centre from the compass bearing azimuth_deg
 * (where the viewer stands, seen from the centre: 180 = in the south looking
 * north, 270 = in the west looking east) and elevation_deg above the
 * horizon; the whole terrain is fitted into the picture.  The sun (for the
 * shading) is in the north-west at 45 degrees, as in a classic hillshade.
 *
 * Thread safety: one render at a time per thread (an OSMesa context is
 * created, made current and destroyed inside the call).
 */
#ifndef TRAV_RENDER_3D_H
#define TRAV_RENDER_3D_H

#include "common.h"
#include "error.h"
#include "hmap.h"
#include "image.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct trav_render_3d_params {
    int width_px, height_px;      /* picture size, 1200 x 900 */
    double azimuth_deg;           /* viewer bearing from the centre, 200 (south-south-west) */
    double elevation_deg;         /* above the horizon, 35 */
    double z_scale;               /* vertical exaggeration, 1 */
    int max_side_vertices;        /* mesh decimation: at most this many vertices per side, 800 */
    trav_render_colorscale scale; /* colours of the values (resolved automatically if needed) */
    trav_render_rgba background;  /* white */
    trav_render_rgba height_low, height_high; /* colours by height when no values are given */
    double path_width_px;         /* 4 */
    double path_lift_m;           /* paths drawn this high above the surface, 0.5 */
    double arrow_heading_rad;     /* NaN = no arrow; else a driving-direction arrow */
} trav_render_3d_params;

TRAV_API trav_render_3d_params trav_render_3d_params_default(void);

typedef struct trav_render_3d_path {
    const double *xy;             /* n points (x0, y0, x1, y1, ...) in map coordinates */
    size_t n;
    trav_render_rgba color;
} trav_render_3d_path;

/* Render `terrain` coloured by `values` (nx*ny floats on `values_grid`,
 * sampled bilinearly at each mesh vertex; NaN = nodata colour) or by height
 * when values is NULL.  *out receives a new image (destroy it).
 * Errors: TRAV_E_INVALID (sizes, parameters), TRAV_E_UNSUPPORTED (no OSMesa
 * in this libtrav-render), TRAV_E_INTERNAL (OSMesa could not create a context). */
TRAV_API trav_status trav_render_3d_draw(const trav_hmap *terrain, const float *values,
                                         const trav_grid *values_grid,
                                         const trav_render_3d_params *p,
                                         const trav_render_3d_path *paths, size_t n_paths,
                                         trav_render_image **out, trav_error *err);

#ifdef __cplusplus
}
#endif
#endif /* TRAV_RENDER_3D_H */
