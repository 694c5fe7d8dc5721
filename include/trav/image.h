/*
 * trav/image.h - pictures: RGBA images, PNG, colour maps, hillshade, map
 * layouts with titles and colour bars, and drawing (paths, markers, arrows).
 *
 * Part of libtrav-render, the pictures library (link -ltrav-render -ltrav,
 * or `pkg-config --libs libtrav-render`; umbrella header <trav_render.h>),
 * not of the core libtrav.  Everything here is plain C on zlib and the core's
 * heightmaps; there is no other dependency.
 *
 *   trav_render_image  an RGBA8 image, row-major, top row first (stride 4*w)
 *   PNG                trav_render_image_write_png() /
 *                      trav_render_image_encode_png(): the library's own
 *                      encoder (IHDR/IDAT/IEND, a CRC per chunk, the PNG
 *                      filter picked per row by the minimum-sum-of-absolute-
 *                      differences rule, zlib deflate); images whose pixels
 *                      are all opaque are written as RGB (or grey when
 *                      r = g = b everywhere), so files stay small
 *   colour maps        trav_render_colormap_lookup(cmap, t), t in [0, 1]
 *   colour scale       trav_render_colorscale: map + value range (+ log) +
 *                      nodata
 *   rasters            trav_render_image_from_raster(): a float grid (row 0 =
 *                      north, as trav/hmap.h) to an image, NaN cells in the
 *                      nodata colour
 *   hillshade          trav_render_hillshade(): Horn-gradient hillshade in
 *                      [0, 1]; trav_render_image_shade() blends it under a
 *                      coloured map
 *   layout             trav_render_image_render_map(): title, label line, the
 *                      map, a vertical colour bar with ticks, numeric labels
 *                      and a caption (units), a scale bar and a north arrow
 *                      under the map, a legend (paths, markers);
 *                      trav_render_image_render_panel(): rows x cols maps
 *                      with a shared colour bar, per-panel titles and heading
 *                      arrows, one scale bar and north arrow for the figure
 *   drawing            lines, polylines, filled circles, arrows, text (a
 *                      built-in 5x7 font: ASCII and the degree sign etc.,
 *                      UTF-8), in pixels or in map coordinates through a
 *                      trav_render_map_view
 *
 * Every name of this library, functions, types and macros alike, starts
 * with trav_render_ / TRAV_RENDER_ (the core's are trav_* without it).
 *
 * Colours are straight (non-premultiplied) sRGB bytes.  Drawing composites
 * with "source over" alpha blending and anti-aliased edges.
 *
 * Example (a locomotion map of nx*ny floats with a colour bar):
 *   trav_render_map_desc m = trav_render_map_desc_default();
 *   m.values = L; m.grid = grid;               // grid of the map raster
 *   trav_render_colorscale cs = trav_render_colorscale_default();
 *   cs.cmap = TRAV_RENDER_CMAP_TRAV; cs.vmin = 0; cs.vmax = 1;
 *   trav_render_layout_params lp = trav_render_layout_params_default();
 *   lp.title = "L, heading 0 deg, 1.3 m/s";
 *   trav_render_image *img; trav_render_map_view view;
 *   if (trav_render_image_render_map(&m, &cs, &lp, &img, &view, &err)) ... err.msg ...
 *   double path[4] = { 5, 5, 40, 45 };         // x, y pairs in metres
 *   trav_render_image_draw_path(img, &view, path, 2, 3.0,
 *                               (trav_render_rgba){0, 90, 255, 255});
 *   trav_render_image_write_png(img, "L.png", &err);
 *   trav_render_image_destroy(img);
 *
 * Thread safety: every function is reentrant; an image is modified by one
 * thread at a time.  Nothing keeps a pointer to caller data after a call.
 */
#ifndef TRAV_RENDER_IMAGE_H
#define TRAV_RENDER_IMAGE_H

#include "common.h"
#include "error.h"
#include "hmap.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------------
 * Images
 * ------------------------------------------------------------------------ */

typedef struct trav_render_rgba {
    uint8_t r, g, b, a; /* a = 255 opaque, 0 transparent */
} trav_render_rgba;

typedef struct trav_render_image trav_render_image;

/* Largest width or height accepted (the PNG format allows 2^31-1; this keeps
 * w * h * 4 far from overflow). */
#define TRAV_RENDER_IMAGE_MAX_DIM 32768

/* Create a width x height image filled with `fill`.  TRAV_E_INVALID for a
 * size < 1 or > TRAV_RENDER_IMAGE_MAX_DIM, TRAV_E_NOMEM. */
TRAV_API trav_status trav_render_image_create(int width, int height, trav_render_rgba fill,
                                              trav_render_image **out, trav_error *err);

/* Free. NULL is a no-op. */
TRAV_API void trav_render_image_destroy(trav_render_image *img);

TRAV_API int trav_render_image_width(const trav_render_image *img);
TRAV_API int trav_render_image_height(const trav_render_image *img);

/* The pixels: width*height RGBA quadruples, row-major, top row first
 * (owned by the image, valid until destroy). */
TRAV_API uint8_t *trav_render_image_pixels(trav_render_image *img);
TRAV_API const uint8_t *trav_render_image_pixels_const(const trav_render_image *img);

/* One pixel ({0,0,0,0} outside the image). */
TRAV_API trav_render_rgba trav_render_image_get(const trav_render_image *img, int x, int y);

/* Composite `src` onto `dst` with its top-left corner at (x, y) (source over;
 * clipped to dst). */
TRAV_API void trav_render_image_blit(trav_render_image *dst, const trav_render_image *src, int x,
                                     int y);

/* ------------------------------------------------------------------------
 * PNG
 * ------------------------------------------------------------------------ */

/* An upper bound of the encoded size of img (bytes), for
 * trav_render_image_encode_png's buffer. */
TRAV_API size_t trav_render_image_png_bound(const trav_render_image *img);

/* Encode img as PNG into buf[cap]; *len receives the size written.
 * TRAV_E_BUFSIZE when cap is too small (cap >= trav_render_image_png_bound() always
 * suffices), TRAV_E_INVALID for NULL arguments, TRAV_E_NOMEM. */
TRAV_API trav_status trav_render_image_encode_png(const trav_render_image *img, uint8_t *buf,
                                                  size_t cap, size_t *len, trav_error *err);

/* Write img as a PNG file: to "<path>.tmp.<pid>" first, then renamed over
 * path, so a failed write never leaves a partial file under the final name.
 * TRAV_E_IO (the message names the file and the reason). */
TRAV_API trav_status trav_render_image_write_png(const trav_render_image *img, const char *path,
                                                 trav_error *err);

/* ------------------------------------------------------------------------
 * Colour maps
 * ------------------------------------------------------------------------ */

typedef enum trav_render_cmap {
    TRAV_RENDER_CMAP_VIRIDIS = 0,   /* dark blue -> green -> yellow, perceptually uniform */
    TRAV_RENDER_CMAP_TRAV = 1,      /* red (0, poor) -> yellow -> green (1, good): L */
    TRAV_RENDER_CMAP_TRAV_R = 2,    /* green (0, good) -> red (1, poor): E, A */
    TRAV_RENDER_CMAP_COST = 3,      /* magma reversed: pale (cheap) -> dark purple (expensive) */
    TRAV_RENDER_CMAP_GRAY = 4,      /* black -> white: hillshades, heights */
    TRAV_RENDER_CMAP_DIVERGING = 5  /* blue (<0) -> white (0) -> red (>0): differences */
} trav_render_cmap;
#define TRAV_RENDER_CMAP_COUNT 6

/* Colour of t in [0, 1] (clamped); NaN gives {0,0,0,0}, so does an unknown
 * cmap.  Opaque otherwise. */
TRAV_API trav_render_rgba trav_render_colormap_lookup(trav_render_cmap cmap, double t);

/* "viridis", "trav", "trav_r", "cost", "gray", "diverging"; NULL if unknown. */
TRAV_API const char *trav_render_colormap_name(trav_render_cmap cmap);

/* Parse a name as above ("grey" too).  TRAV_E_INVALID lists the names. */
TRAV_API trav_status trav_render_colormap_parse(const char *name, trav_render_cmap *out,
                                                trav_error *err);

/* How values become colours. */
typedef struct trav_render_colorscale {
    trav_render_cmap cmap;
    double vmin, vmax;       /* value range; NaN or vmin >= vmax: automatic (below) */
    int log_scale;           /* 1: logarithmic between vmin and vmax (both > 0);
                                values <= 0 are drawn as nodata */
    trav_render_rgba nodata; /* colour of NaN cells (default light grey 200,200,200) */
} trav_render_colorscale;

/* viridis, automatic range, linear, light grey nodata. */
TRAV_API trav_render_colorscale trav_render_colorscale_default(void);

/* Fill in an automatic range from values[n]: the finite minimum and maximum
 * (positive ones only for a log scale); for the diverging map the range is
 * made symmetric about 0 (+-max |v|); a constant field v gets [v - 0.5,
 * v + 0.5] (log: [v/2, 2v]); no finite value at all gives [0, 1] (log:
 * [0.1, 1]).  A given valid range is kept.  TRAV_E_INVALID for a log scale
 * with a given range that is not positive, for an unknown cmap or
 * infinite vmin/vmax. */
TRAV_API trav_status trav_render_colorscale_resolve(trav_render_colorscale *cs, const float *values,
                                                    size_t n, trav_error *err);

/* Normalised position of v in a resolved scale, in [0, 1] (clamped), NaN
 * for NaN (or v <= 0 on a log scale). */
TRAV_API double trav_render_colorscale_norm(const trav_render_colorscale *cs, double v);

/* The colour of v in a resolved scale (nodata colour for NaN). */
TRAV_API trav_render_rgba trav_render_colorscale_color(const trav_render_colorscale *cs, double v);

/* ------------------------------------------------------------------------
 * Rasters to images
 * ------------------------------------------------------------------------ */

/* Colour an nx x ny float grid (row-major, row 0 = north = top of the
 * image) with cs (resolved on a copy first, so an automatic range works).
 * scale = output pixels per cell: the image is max(1, round(nx * scale)) x
 * max(1, round(ny * scale)); scale >= 1 replicates cells (nearest), scale < 1
 * averages the finite values of the cells under each pixel (all-NaN boxes
 * are nodata).  TRAV_E_INVALID for bad sizes or scale, TRAV_E_NOMEM. */
TRAV_API trav_status trav_render_image_from_raster(const float *values, int64_t nx, int64_t ny,
                                                   const trav_render_colorscale *cs, double scale,
                                                   trav_render_image **out, trav_error *err);

/* Output size of trav_render_image_from_raster for nx cells at `scale`. */
TRAV_API int trav_render_image_scaled_size(int64_t n, double scale);

/* ------------------------------------------------------------------------
 * Hillshade
 * ------------------------------------------------------------------------ */

typedef struct trav_render_hillshade_params {
    double azimuth_deg;  /* direction the light comes FROM, compass degrees
                            clockwise from north (default 315 = north-west) */
    double altitude_deg; /* sun elevation above the horizon, (0, 90] (default 45) */
    double z_factor;     /* vertical exaggeration, > 0 (default 1) */
    int n_threads;       /* 0 = OpenMP default; the result is the same for any count */
} trav_render_hillshade_params;

TRAV_API trav_render_hillshade_params trav_render_hillshade_params_default(void);

/* Classic hillshade of the heightmap at its nodes, out[ny * nx] (row-major as
 * the heightmap): the cosine of the angle between the surface normal and the
 * sun, clamped to [0, 1], with the normal from Horn's 3x3 gradient
 * (dz/dx = ((c + 2f + i) - (a + 2d + g)) / (8 cell), likewise dz/dy; at the
 * edges one-sided: the missing neighbours replicated and the difference
 * divided by the distance actually spanned), in true metres so the cell size
 * matters.  A flat terrain gives
 * sin(altitude) everywhere.  TRAV_E_BUFSIZE when out_len < nx * ny,
 * TRAV_E_INVALID for bad parameters. */
TRAV_API trav_status trav_render_hillshade(const trav_hmap *hm,
                                           const trav_render_hillshade_params *p, float *out,
                                           size_t out_len, trav_error *err);

/* The same on another grid (e.g. the pixel centres of a rendered map, see
 * trav_render_map_pixel_grid): the heightmap is sampled bilinearly at the target
 * nodes (clamped to its extent), and Horn's gradient taken with the target's
 * cell size.  Target nodes outside the heightmap's extent get NaN (blending
 * leaves those pixels unshaded).  out[target->ny * target->nx]. */
TRAV_API trav_status trav_render_hillshade_grid(const trav_hmap *hm,
                                                const trav_render_hillshade_params *p,
                                                const trav_grid *target, float *out, size_t out_len,
                                                trav_error *err);

typedef enum trav_render_blend {
    TRAV_RENDER_BLEND_MULTIPLY = 0, /* c * (1 - strength * (1 - s)): shadows darken */
    TRAV_RENDER_BLEND_OVERLAY = 1   /* overlay (s = 0.5 neutral), mixed by strength:
                                       keeps colours brighter, lit slopes lighten */
} trav_render_blend;

/* Shade an image in place with shade[w * h] (values in [0, 1]; NaN leaves
 * the pixel as it is).  strength in [0, 1].  Alpha is not changed. */
TRAV_API trav_status trav_render_image_shade(trav_render_image *img, const float *shade, size_t n,
                                             trav_render_blend mode, double strength,
                                             trav_error *err);

/* ------------------------------------------------------------------------
 * Drawing (pixel coordinates: x to the right, y down, pixel (0,0)'s centre
 * at (0.5, 0.5)).  Everything is clipped to the image.
 * ------------------------------------------------------------------------ */

/* Fill the pixels of [x, x + w) x [y, y + h) (source over). */
TRAV_API void trav_render_image_fill_rect(trav_render_image *img, int x, int y, int w, int h,
                                          trav_render_rgba c);

/* A line segment of the given width (px) with round caps, anti-aliased. */
TRAV_API void trav_render_image_draw_line(trav_render_image *img, double x0, double y0, double x1,
                                          double y1, double width_px, trav_render_rgba c);

/* A polyline through n points xy[2n] (x, y pairs), round joins; each pixel is
 * blended once, so translucent lines have no darker joints. */
TRAV_API trav_status trav_render_image_draw_polyline(trav_render_image *img, const double *xy,
                                                     size_t n, double width_px, trav_render_rgba c);

/* A filled disc; outline_px > 0 adds a ring of colour `outline` around it. */
TRAV_API void trav_render_image_draw_circle(trav_render_image *img, double cx, double cy,
                                            double radius_px, trav_render_rgba fill,
                                            double outline_px, trav_render_rgba outline);

/* An arrow from (x0, y0) to its tip (x1, y1): a shaft of width_px and a
 * filled triangular head head_px long. */
TRAV_API void trav_render_image_draw_arrow(trav_render_image *img, double x0, double y0, double x1,
                                           double y1, double width_px, double head_px,
                                           trav_render_rgba c);

/* ------------------------------------------------------------------------
 * Text: UTF-8, drawn in a built-in 5x7 font with ASCII 32..126 and the
 * symbols TRAV_RENDER_FONT_DEGREE (U+00B0), U+00B2 and U+00B3 (superscript 2, 3),
 * U+00B5 (micro), U+00B1 (plus-minus), U+00D7 (times) and U+2212 (minus);
 * other characters draw as '?'.  A byte that is not valid UTF-8 is read as
 * Latin-1 (a lone 0xB0 is a degree sign too).  A glyph cell is 6 x 8 font
 * pixels (one column and one row of spacing); at scale k each font pixel is
 * k x k image pixels.  '\n' starts a new line.
 * ------------------------------------------------------------------------ */

#define TRAV_RENDER_FONT_W 5
#define TRAV_RENDER_FONT_H 7
#define TRAV_RENDER_FONT_ADVANCE 6
#define TRAV_RENDER_FONT_LINE 8
#define TRAV_RENDER_FONT_DEGREE 0x00B0 /* the degree sign's code point ("\xc2\xb0" in UTF-8) */

/* Bitmap of the character with Unicode code point ch: bit (4 - col) of
 * row[r] is the pixel at (col, r), r = 0 the top row.  Returns 0 for
 * characters the font does not have (the rows are then the '?' glyph). */
TRAV_API int trav_render_font_glyph(int ch, uint8_t rows[TRAV_RENDER_FONT_H]);

/* Size in image pixels of text at scale (the widest line, the lines); one
 * glyph per character (code point). */
TRAV_API void trav_render_text_size(const char *text, int scale, int *w, int *h);

/* Draw text with its top-left corner at (x, y). scale >= 1. */
TRAV_API void trav_render_image_draw_text(trav_render_image *img, int x, int y, const char *text,
                                          int scale, trav_render_rgba c);

/* Copy text to out[cap] with angles in degrees written with the degree
 * sign: "deg" right after a digit, or after a digit and one space, and not
 * followed by a letter, becomes U+00B0 ("L h=45deg v=1.30" -> "L h=45\xc2\xb0
 * v=1.30", "90 deg" -> "90\xc2\xb0"; "degrees" and "deg" after a letter stay).
 * Like snprintf: always NUL-terminated (when cap > 0, and never in the middle
 * of a UTF-8 character), returns the length the whole result needs. */
TRAV_API size_t trav_render_text_degrees(const char *in, char *out, size_t cap);

/* ------------------------------------------------------------------------
 * Map layouts
 * ------------------------------------------------------------------------ */

/* Where a map sits in an image and how map coordinates map to its pixels:
 * the map area is the px x py .. (px + pw) x (py + ph) pixel rectangle, its
 * top-left corner is the outer (north-west) edge of cell (0, 0), i.e. map
 * point (x_left_m, y_top_m), and one pixel is m_per_px metres. */
typedef struct trav_render_map_view {
    int px, py, pw, ph;
    double x_left_m, y_top_m;
    double m_per_px;
} trav_render_map_view;

/* Pixel coordinates of map point (x_m, y_m). */
TRAV_API void trav_render_map_view_to_px(const trav_render_map_view *v, double x_m, double y_m,
                                         double *px, double *py);

/* The grid of pixel centres of a map of grid g drawn at `scale` pixels per
 * cell (for trav_render_hillshade_grid).  Cells are the areas around g's nodes. */
TRAV_API trav_status trav_render_map_pixel_grid(const trav_grid *g, double scale, trav_grid *out,
                                                trav_error *err);

/* A path in map coordinates (xy_m[2n], metres), clipped to the view's map
 * area. */
TRAV_API trav_status trav_render_image_draw_path(trav_render_image *img,
                                                 const trav_render_map_view *v, const double *xy_m,
                                                 size_t n, double width_px, trav_render_rgba c);

/* A marker disc (radius_px) with a dark outline at map point (x_m, y_m). */
TRAV_API void trav_render_image_draw_marker(trav_render_image *img, const trav_render_map_view *v,
                                            double x_m, double y_m, double radius_px,
                                            trav_render_rgba fill);

/* A legend entry: a swatch and a label. */
typedef enum trav_render_legend_kind {
    TRAV_RENDER_LEGEND_LINE = 0,  /* a short line (paths), over a grey halo */
    TRAV_RENDER_LEGEND_MARKER = 1 /* a disc with a dark ring (trav_render_image_draw_marker) */
} trav_render_legend_kind;

typedef struct trav_render_legend_entry {
    const char *label;            /* UTF-8; entries with a NULL or empty label are left out */
    trav_render_rgba color;
    trav_render_legend_kind kind;
    double width_px;              /* line width (LINE) or disc radius (MARKER); 0 = automatic */
} trav_render_legend_entry;

/* Size of a legend of n entries at font scale font_scale (>= 1): entries in
 * reading order, left to right, a new row when the next would pass max_w
 * pixels (max_w <= 0: one row).  Returns the number of entries shown. */
TRAV_API int trav_render_legend_size(const trav_render_legend_entry *entries, int n, int font_scale,
                                     int max_w, int *w, int *h);

/* Draw that legend with its top-left corner at (x, y), text and rings in
 * colour fg.  Returns the number of entries drawn. */
TRAV_API int trav_render_image_draw_legend(trav_render_image *img, int x, int y,
                                           const trav_render_legend_entry *entries, int n,
                                           int font_scale, int max_w, trav_render_rgba fg);

/* The scale bar's length for a map width_m metres wide: the round length
 * (1, 2 or 5 x 10^k m) nearest, on a log scale, to fraction * width_m
 * (fraction <= 0 or > 1: 0.2, "about a fifth of the map"), so it lies
 * between 0.63 and 1.58 times that.  0 for a width that is not positive
 * and finite. */
TRAV_API double trav_render_scale_bar_length(double width_m, double fraction);

/* The scale bar's label for a length in metres: "500 m", "0.5 m", "2 km". */
TRAV_API void trav_render_format_length(double length_m, char *buf, size_t cap);

/* One map to lay out. */
typedef struct trav_render_map_desc {
    const float *values;          /* grid.nx * grid.ny, row-major, row 0 = north */
    trav_grid grid;               /* size and georeference (for trav_render_map_view) */
    const float *shade;           /* optional hillshade at the map's output pixels
                                     (trav_render_map_pixel_grid at the layout's
                                     scale), NULL = none */
    trav_render_blend shade_mode; /* default multiply */
    double shade_strength;        /* default 0.5 */
    const char *title;            /* panel title (render_panel); NULL = none */
    double heading_rad;           /* NaN = none: a heading arrow in the map's top-left
                                     corner (0 = east = right, counter-clockwise) */
} trav_render_map_desc;

TRAV_API trav_render_map_desc trav_render_map_desc_default(void);

typedef struct trav_render_layout_params {
    const char *title;           /* first line, above the map(s); NULL = none */
    const char *label;           /* a second, smaller line; NULL = none */
    const char *colorbar_label;  /* the colour bar's caption (units), e.g. "m" or
                                    "L (0-1)"; NULL = none.  Above the bar when it
                                    fits the bar's width, else along the bar, to its
                                    right, read bottom to top */
    int colorbar;                /* 1 (default) draws the colour bar */
    double scale;                /* output pixels per cell; 0 (default) = automatic:
                                    integer zoom to at least 400 px on the long side
                                    (panels: 200 px), shrink above 1600 px (panels: 600) */
    int font_scale;              /* 0 = automatic (1 for small maps, 2 from 300 px) */
    int n_ticks;                 /* about this many colour bar ticks (default 6) */
    int cols;                    /* panel columns; 0 = ceil(n / floor(sqrt(n))), 8 -> 4 */
    trav_render_rgba background; /* default white */
    trav_render_rgba foreground; /* text, ticks, frames; default black */
    trav_render_rgba arrow;      /* heading arrows; default blue (0, 70, 255) */
    int scale_bar;               /* 1 (default): a scale bar under the (first) map's
                                    left edge, trav_render_scale_bar_length(map width, 0.2)
                                    long (grid units are metres); once per figure */
    int north_arrow;             /* 1 (default): a north arrow under the right edge
                                    (maps are drawn north up: row 0 = north) */
    const trav_render_legend_entry *legend; /* n_legend entries under the map(s), e.g. the
                                    paths drawn afterwards; NULL = none */
    int n_legend;
} trav_render_layout_params;

TRAV_API trav_render_layout_params trav_render_layout_params_default(void);

/* Size in pixels of a map of n cells drawn at lp->scale (0 = automatic) in a
 * panel of n_maps maps (1 for render_map). */
TRAV_API double trav_render_layout_scale(const trav_render_layout_params *lp, int64_t nx,
                                         int64_t ny, int n_maps);

/* Render one map: [title] [label] above, the map, and a colour bar with
 * ticks and labels to the right; under the map the scale bar (left), the
 * north arrow (right) and the legend.  cs is resolved from the map's values (the
 * range actually used is written back to *cs when it was automatic).  view
 * (nullable) receives the map's placement for drawing paths.  The caller
 * destroys *out.  TRAV_E_INVALID for bad sizes, a shade without values etc. */
TRAV_API trav_status trav_render_image_render_map(const trav_render_map_desc *map,
                                                  trav_render_colorscale *cs,
                                                  const trav_render_layout_params *lp,
                                                  trav_render_image **out,
                                                  trav_render_map_view *view, trav_error *err);

/* Render n maps (same size; row-major order) in a grid of lp->cols columns
 * with one shared colour bar (automatic range over all maps), per-panel
 * titles and heading arrows.  views (nullable) receives n placements. */
TRAV_API trav_status trav_render_image_render_panel(const trav_render_map_desc *maps, int n,
                                                    trav_render_colorscale *cs,
                                                    const trav_render_layout_params *lp,
                                                    trav_render_image **out,
                                                    trav_render_map_view *views, trav_error *err);

/* A stand-alone vertical colour bar of bar_w x bar_h pixels with ticks and
 * labels (for custom layouts); cs must be resolved. */
TRAV_API trav_status trav_render_image_render_colorbar(const trav_render_colorscale *cs, int bar_w,
                                                       int bar_h,
                                                       const trav_render_layout_params *lp,
                                                       trav_render_image **out, trav_error *err);

/* Colour bar tick values for a resolved scale: "nice" steps (1, 2, 5 x 10^k)
 * inside [vmin, vmax] (log scale: decades, with 2 and 5 when few), about
 * n_target of them, into ticks[cap]; returns the count (<= cap). */
TRAV_API int trav_render_colorscale_ticks(const trav_render_colorscale *cs, int n_target,
                                          double *ticks, int cap);

/* Format tick value v for a tick spacing `step` (enough decimals to tell
 * neighbours apart, no "-0"). */
TRAV_API void trav_render_format_tick(double v, double step, char *buf, size_t cap);

#ifdef __cplusplus
}
#endif
#endif /* TRAV_RENDER_IMAGE_H */
