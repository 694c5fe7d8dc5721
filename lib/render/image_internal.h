/* Internals of the image module (lib/image*.c).  Not installed. */
#ifndef TRAV_RENDER_IMAGE_INTERNAL_H
#define TRAV_RENDER_IMAGE_INTERNAL_H

#include "trav/image.h"

struct trav_render_image {
    int w, h;
    uint8_t *px; /* w * h * 4 bytes, RGBA, top row first */
};

/* A clip rectangle [x0, x1) x [y0, y1) in pixels. */
typedef struct trav__clip {
    int x0, y0, x1, y1;
} trav__clip;

/* The whole image as a clip rectangle. */
trav__clip trav__clip_image(const trav_render_image *img);

/* Composite colour c onto pixel (x, y) with coverage cov in [0, 1]
 * (no bounds check). */
void trav__blend_px(trav_render_image *img, int x, int y, trav_render_rgba c, double cov);

/* Polyline with round joins and caps, each pixel blended once, clipped. */
trav_status trav__polyline(trav_render_image *img, const double *xy, size_t n, double width_px,
                           trav_render_rgba c, trav__clip clip);

/* Filled disc clipped to clip. */
void trav__disc(trav_render_image *img, double cx, double cy, double r, trav_render_rgba c,
                trav__clip clip);

/* Filled triangle clipped to clip. */
void trav__triangle(trav_render_image *img, const double p[6], trav_render_rgba c, trav__clip clip);

/* Arrow clipped to clip. */
void trav__arrow(trav_render_image *img, double x0, double y0, double x1, double y1,
                 double width_px, double head_px, trav_render_rgba c, trav__clip clip);

/* Colour values (nx x ny, row-major) into img, already sized (image_raster.c;
 * the maps of the layouts). */
trav_status trav__colour_raster(const float *values, int64_t nx, int64_t ny,
                                const trav_render_colorscale *cs, trav_render_image *img,
                                trav_error *err);

/* The pixel box a map view draws in (image_raster.c). */
trav__clip trav__view_clip(const trav_render_map_view *v);

/* trav_render_colorscale_resolve over several arrays at once (shared colour bars). */
trav_status trav__colorscale_resolve_multi(trav_render_colorscale *cs, const float *const *vals,
                                          const size_t *ns, int k_arrays, trav_error *err);

/* The next code point of UTF-8 text, advancing *text (not past the NUL: 0
 * at the end).  A byte that does not start a valid sequence counts as one
 * Latin-1 character (0xA0..0xFF) or '?'. */
uint32_t trav__utf8_next(const char **text);

/* Text turned a quarter counter-clockwise (read bottom to top, the first
 * line on the left),
 * its ink box (trav_render_text_size's h wide, w tall) with the top-left corner
 * at (x, y). */
void trav__draw_text_up(trav_render_image *img, int x, int y, const char *text, int scale,
                        trav_render_rgba c);

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#endif
