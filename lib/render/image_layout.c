/* Colour bars, scale bars, north arrows, legends, and the map and panel
 * layouts that put them around maps (rasters and views: image_raster.c;
 * ticks: image_cmap.c). */
#include "image_internal.h"
#include "internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------------------------
 * Defaults
 * ------------------------------------------------------------------------ */

trav_render_map_desc trav_render_map_desc_default(void)
{
    trav_render_map_desc m;
    memset(&m, 0, sizeof m);
    m.shade_mode = TRAV_RENDER_BLEND_MULTIPLY;
    m.shade_strength = 0.5;
    m.heading_rad = NAN;
    return m;
}

trav_render_layout_params trav_render_layout_params_default(void)
{
    trav_render_layout_params p;
    memset(&p, 0, sizeof p);
    p.colorbar = 1;
    p.n_ticks = 6;
    p.background = (trav_render_rgba){255, 255, 255, 255};
    p.foreground = (trav_render_rgba){0, 0, 0, 255};
    p.arrow = (trav_render_rgba){0, 70, 255, 255};
    p.scale_bar = 1;
    p.north_arrow = 1;
    return p;
}

double trav_render_layout_scale(const trav_render_layout_params *lp, int64_t nx, int64_t ny,
                                int n_maps)
{
    if (lp && lp->scale > 0)
        return lp->scale;
    double lng = (double)(nx > ny ? nx : ny);
    if (!(lng >= 1))
        return 1.0;
    double lo = n_maps > 1 ? 200 : 400, hi = n_maps > 1 ? 600 : 1600;
    if (lng < lo)
        return ceil(lo / lng);
    if (lng > hi)
        return hi / lng;
    return 1.0;
}

/* ------------------------------------------------------------------------
 * Colour bar
 * ------------------------------------------------------------------------ */

#define MAX_TICKS 64

typedef struct cbar_geom {
    int bar_w;    /* the coloured strip */
    int tick_len;
    int gap;      /* tick to label */
    int label_w;  /* widest tick label */
    int fs;
    int n;
    double ticks[MAX_TICKS];
    char labels[MAX_TICKS][32];
} cbar_geom;

static void cbar_prepare(const trav_render_colorscale *cs, const trav_render_layout_params *lp,
                         int fs, int bar_w, cbar_geom *g)
{
    g->fs = fs;
    g->bar_w = bar_w;
    g->tick_len = 3 * fs;
    g->gap = 2 * fs;
    g->n = trav_render_colorscale_ticks(cs, lp->n_ticks, g->ticks, MAX_TICKS);
    g->label_w = 0;
    for (int k = 0; k < g->n; k++) {
        double step;
        if (cs->log_scale)
            step = g->ticks[k];
        else
            step = g->n > 1 ? g->ticks[1] - g->ticks[0] : g->ticks[0];
        trav_render_format_tick(g->ticks[k], step, g->labels[k], sizeof g->labels[k]);
        int w;
        trav_render_text_size(g->labels[k], fs, &w, NULL);
        if (w > g->label_w)
            g->label_w = w;
    }
}

static int cbar_width(const cbar_geom *g)
{
    return g->bar_w + g->tick_len + g->gap + g->label_w;
}

enum { CAPTION_NONE = 0, CAPTION_ABOVE = 1, CAPTION_ALONG = 2 };

/* Characters (code points) in s[0 .. n). */
static size_t utf8_len(const char *s, size_t n)
{
    size_t c = 0;
    for (size_t k = 0; k < n; k++)
        c += ((unsigned char)s[k] & 0xC0) != 0x80;
    return c;
}

/* Greedy word wrap of text into out[cap] at max_chars characters a line
 * (words longer than that get a line of their own). */
static void wrap_words(const char *text, size_t max_chars, char *out, size_t cap)
{
    size_t n = 0, line = 0;
    int force = 0;
    out[0] = '\0';
    for (const char *p = text; *p;) {
        if (*p == ' ' || *p == '\n') {
            force |= *p == '\n';
            p++;
            continue;
        }
        size_t wl = strcspn(p, " \n"), wc = utf8_len(p, wl);
        if (n + wl + 2 > cap)
            break;
        if (n > 0 && !force && line + 1 + wc <= max_chars) {
            out[n++] = ' ';
            line += 1 + wc;
        } else {
            if (n > 0)
                out[n++] = '\n';
            line = wc;
        }
        force = 0;
        memcpy(out + n, p, wl);
        n += wl;
        out[n] = '\0';
        p += wl;
    }
}

/* Lines of text wrapped at max_chars. */
static int count_lines(const char *s)
{
    int n = 1;
    for (; *s; s++)
        n += *s == '\n';
    return n;
}

/* wrap_words with the narrowest width that still needs no more lines than
 * max_chars does (balanced lines: "E (normalised," / "E0 = 700 kJ/m)").
 * Returns the number of lines. */
static int wrap_balanced(const char *text, size_t max_chars, char *out, size_t cap)
{
    if (max_chars < 1)
        max_chars = 1;
    wrap_words(text, max_chars, out, cap);
    int lines = count_lines(out);
    for (size_t t = 1; t < max_chars; t++) {
        wrap_words(text, t, out, cap);
        if (count_lines(out) <= lines)
            return lines;
    }
    wrap_words(text, max_chars, out, cap);
    return lines;
}

/* Where a colour bar caption goes: above the bar when it is no wider than
 * `room`; else along the bar (turned, right of the tick labels), wrapped at
 * spaces into at most 2 balanced lines no longer than the bar; else above,
 * wrapped to `room` (at least 12 characters; a long word widens the
 * column).  *shown: the text to draw (text itself or buf[cap]); *w, *h: its
 * upright size. */
static int caption_mode(const char *text, int fs, int room, int bar_h, char *buf, size_t cap,
                        const char **shown, int *w, int *h)
{
    *w = *h = 0;
    *shown = text;
    if (!text || !*text)
        return CAPTION_NONE;
    trav_render_text_size(text, fs, w, h);
    if (*w <= room)
        return CAPTION_ABOVE;
    int adv = TRAV_RENDER_FONT_ADVANCE * fs;
    *shown = buf;
    if (wrap_balanced(text, (size_t)((bar_h + fs) / adv), buf, cap) <= 2) {
        trav_render_text_size(buf, fs, w, h);
        if (*w <= bar_h)
            return CAPTION_ALONG;
    }
    int room_chars = (room + fs) / adv;
    wrap_balanced(text, (size_t)(room_chars > 12 ? room_chars : 12), buf, cap);
    trav_render_text_size(buf, fs, w, h);
    return CAPTION_ABOVE;
}

/* Draw the bar with its top-left corner at (x, y), bar_h tall. */
static void cbar_draw(trav_render_image *img, int x, int y, int bar_h,
                      const trav_render_colorscale *cs, const trav_render_layout_params *lp,
                      const cbar_geom *g)
{
    for (int r = 0; r < bar_h; r++) {
        double t = 1.0 - (r + 0.5) / bar_h;
        trav_render_rgba c = trav_render_colormap_lookup(cs->cmap, t);
        trav_render_image_fill_rect(img, x, y + r, g->bar_w, 1, c);
    }
    trav_render_rgba fg = lp->foreground;
    /* frame */
    trav_render_image_fill_rect(img, x - 1, y - 1, g->bar_w + 2, 1, fg);
    trav_render_image_fill_rect(img, x - 1, y + bar_h, g->bar_w + 2, 1, fg);
    trav_render_image_fill_rect(img, x - 1, y - 1, 1, bar_h + 2, fg);
    trav_render_image_fill_rect(img, x + g->bar_w, y - 1, 1, bar_h + 2, fg);
    int th = TRAV_RENDER_FONT_H * g->fs;
    int tw = g->fs > 1 ? g->fs / 2 + 1 : 1; /* tick thickness */
    for (int k = 0; k < g->n; k++) {
        double t = trav_render_colorscale_norm(cs, g->ticks[k]);
        if (isnan(t))
            continue;
        int ty = y + (int)lrint((1.0 - t) * bar_h);
        if (ty > y + bar_h - 1)
            ty = y + bar_h - 1;
        trav_render_image_fill_rect(img, x + g->bar_w, ty - tw / 2, g->tick_len + 1, tw, fg);
        trav_render_image_draw_text(img, x + g->bar_w + 1 + g->tick_len + g->gap, ty - th / 2,
                                    g->labels[k], g->fs, fg);
    }
}

trav_status trav_render_image_render_colorbar(const trav_render_colorscale *cs, int bar_w,
                                              int bar_h, const trav_render_layout_params *lp_in,
                                              trav_render_image **out, trav_error *err)
{
    if (!cs || !out)
        return trav_error_set(err, TRAV_E_INVALID, "colour bar: NULL argument");
    *out = NULL;
    if (!(cs->vmin < cs->vmax) || !isfinite(cs->vmin) || !isfinite(cs->vmax) ||
        (cs->log_scale && !(cs->vmin > 0)))
        return trav_error_set(err, TRAV_E_INVALID,
                              "colour bar: the scale is not resolved ([%g, %g])", cs->vmin,
                              cs->vmax);
    if (bar_w < 1 || bar_h < 2 || bar_w > TRAV_RENDER_IMAGE_MAX_DIM / 2 ||
        bar_h > TRAV_RENDER_IMAGE_MAX_DIM / 2)
        return trav_error_set(err, TRAV_E_INVALID, "colour bar: bad size %d x %d", bar_w, bar_h);
    trav_render_layout_params lp = lp_in ? *lp_in : trav_render_layout_params_default();
    int fs = lp.font_scale > 0 ? lp.font_scale : (bar_h >= 300 ? 2 : 1);
    cbar_geom g;
    cbar_prepare(cs, &lp, fs, bar_w, &g);
    int m = 4 * fs;
    int top = m, lw = 0, lh = 0;
    char capbuf[512];
    const char *cap;
    int mode = caption_mode(lp.colorbar_label, fs, cbar_width(&g) + m, bar_h, capbuf,
                            sizeof capbuf, &cap, &lw, &lh);
    if (mode == CAPTION_ABOVE)
        top += lh + m;
    int col = cbar_width(&g);
    if (mode == CAPTION_ABOVE && lw > col)
        col = lw;
    if (mode == CAPTION_ALONG)
        col += m + lh;
    int w = m + col + m + 1;
    int h = top + bar_h + m;
    trav_status st = trav_render_image_create(w, h, lp.background, out, err);
    if (st)
        return st;
    if (mode == CAPTION_ABOVE)
        trav_render_image_draw_text(*out, m, m, cap, fs, lp.foreground);
    else if (mode == CAPTION_ALONG)
        trav__draw_text_up(*out, m + cbar_width(&g) + m, top + (bar_h - lw) / 2, cap, fs,
                           lp.foreground);
    cbar_draw(*out, m, top, bar_h, cs, &lp, &g);
    return TRAV_OK;
}

/* ------------------------------------------------------------------------
 * Map and panel layouts
 * ------------------------------------------------------------------------ */

static void frame(trav_render_image *img, int x, int y, int w, int h, trav_render_rgba c)
{
    trav_render_image_fill_rect(img, x - 1, y - 1, w + 2, 1, c);
    trav_render_image_fill_rect(img, x - 1, y + h, w + 2, 1, c);
    trav_render_image_fill_rect(img, x - 1, y, 1, h, c);
    trav_render_image_fill_rect(img, x + w, y, 1, h, c);
}

/* A heading arrow in the top-left corner of a map area, with a white halo
 * so it reads on any colour. */
static void heading_arrow(trav_render_image *img, const trav_render_map_view *v, double heading,
                          trav_render_rgba c)
{
    double side = fmin(v->pw, v->ph);
    double len = fmin(fmax(0.14 * side, 14.0), 64.0);
    double cx = v->px + 0.12 * side + 0.5 * len, cy = v->py + 0.12 * side + 0.5 * len;
    if (0.12 * side + len > side)
        cx = v->px + 0.5 * v->pw, cy = v->py + 0.5 * v->ph;
    double ux = cos(heading), uy = -sin(heading); /* image y points south */
    double x0 = cx - 0.5 * len * ux, y0 = cy - 0.5 * len * uy;
    double x1 = cx + 0.5 * len * ux, y1 = cy + 0.5 * len * uy;
    double wd = fmax(2.0, len / 9.0), head = len * 0.45;
    trav__clip clip = trav__view_clip(v);
    trav_render_rgba halo = {255, 255, 255, 220};
    trav__arrow(img, x0 - ux * 1.5, y0 - uy * 1.5, x1 + ux * 2.0, y1 + uy * 2.0, wd + 3.0,
                head + 3.0, halo, clip);
    trav__arrow(img, x0, y0, x1, y1, wd, head, c, clip);
}

/* The coloured, shaded map of one desc at pw x ph pixels. */
static trav_status map_image(const trav_render_map_desc *m, const trav_render_colorscale *cs,
                             int pw, int ph, trav_render_image **out, trav_error *err)
{
    trav_status st = trav_render_image_create(pw, ph, cs->nodata, out, err);
    if (st)
        return st;
    if ((st = trav__colour_raster(m->values, m->grid.nx, m->grid.ny, cs, *out, err)))
        goto fail;
    if (m->shade &&
        (st = trav_render_image_shade(*out, m->shade, (size_t)pw * ph, m->shade_mode,
                                      m->shade_strength, err)))
        goto fail;
    return TRAV_OK;
fail:
    trav_render_image_destroy(*out);
    *out = NULL;
    return st;
}

static trav_status check_desc(const trav_render_map_desc *m, int k, trav_error *err)
{
    if (!m->values)
        return trav_error_set(err, TRAV_E_INVALID, "map %d: NULL values", k);
    const trav_grid *g = &m->grid;
    if (g->nx < 1 || g->ny < 1 || g->nx > TRAV_GRID_MAX_DIM || g->ny > TRAV_GRID_MAX_DIM ||
        g->nx * g->ny > TRAV_GRID_MAX_CELLS)
        return trav_error_set(err, TRAV_E_INVALID, "map %d: bad size %lld x %lld", k,
                              (long long)g->nx, (long long)g->ny);
    if (!(g->cell_m > 0) || !isfinite(g->cell_m) || !isfinite(g->x0_m) || !isfinite(g->y0_m))
        return trav_error_set(err, TRAV_E_INVALID,
                              "map %d: the grid needs a positive cell size and a finite origin",
                              k);
    if (!(m->shade_strength >= 0 && m->shade_strength <= 1))
        return trav_error_set(err, TRAV_E_INVALID, "map %d: shade strength %g outside [0, 1]", k,
                              m->shade_strength);
    return TRAV_OK;
}

/* ------------------------------------------------------------------------
 * Scale bar, north arrow, legend
 * ------------------------------------------------------------------------ */

double trav_render_scale_bar_length(double width_m, double fraction)
{
    if (!(width_m > 0) || !isfinite(width_m))
        return 0;
    if (!(fraction > 0 && fraction <= 1))
        fraction = 0.2;
    double target = width_m * fraction;
    int k = (int)floor(log10(target));
    static const double f[4] = {1, 2, 5, 10};
    double best = 0, bd = INFINITY;
    for (int q = 0; q < 4; q++) {
        /* a division by an exact power of ten keeps 0.5, 0.02, ... exact */
        double c = k >= 0 ? f[q] * pow(10.0, k) : f[q] / pow(10.0, -k);
        double d = fabs(log(c / target));
        if (d < bd) {
            bd = d;
            best = c;
        }
    }
    return best;
}

void trav_render_format_length(double length_m, char *buf, size_t cap)
{
    if (!buf || cap == 0)
        return;
    if (length_m >= 1000)
        snprintf(buf, cap, "%g km", length_m / 1000);
    else
        snprintf(buf, cap, "%g m", length_m);
}

/* Scale bar: a bar of alternating dark and light segments, "0" under its
 * left end and the length under its right end.  Its size with the labels
 * (the right label may reach past the bar); 0 if it would be under 4 px. */
static int scale_bar_size(double len_m, double mpp, int fs, int *w, int *h)
{
    long lpx = lrint(len_m / mpp);
    if (lpx < 4)
        return 0;
    char lab[32];
    trav_render_format_length(len_m, lab, sizeof lab);
    int lw;
    trav_render_text_size(lab, fs, &lw, NULL);
    *w = (int)lpx + (lw + 1) / 2;
    *h = (2 * fs + 2) + 2 * fs + TRAV_RENDER_FONT_H * fs;
    return 1;
}

static void draw_scale_bar(trav_render_image *img, int x, int y, double len_m, double mpp, int fs,
                           trav_render_rgba fg, trav_render_rgba bg)
{
    int lpx = (int)lrint(len_m / mpp), bh = 2 * fs + 2;
    int nseg = lpx >= 24 * fs ? 4 : 2;
    trav_render_image_fill_rect(img, x - 1, y - 1, lpx + 2, bh + 2, fg);
    for (int k = 0; k < nseg; k++) {
        int a = (int)lrint((double)k * lpx / nseg), b = (int)lrint((double)(k + 1) * lpx / nseg);
        trav_render_image_fill_rect(img, x + a, y, b - a, bh, k % 2 ? bg : fg);
    }
    /* Ticks down from the ends. */
    trav_render_image_fill_rect(img, x - 1, y + bh, 1, fs, fg);
    trav_render_image_fill_rect(img, x + lpx, y + bh, 1, fs, fg);
    char lab[32];
    trav_render_format_length(len_m, lab, sizeof lab);
    int lw, zw;
    trav_render_text_size(lab, fs, &lw, NULL);
    trav_render_text_size("0", fs, &zw, NULL);
    int ty = y + bh + 2 * fs;
    trav_render_image_draw_text(img, x - zw / 2, ty, "0", fs, fg);
    trav_render_image_draw_text(img, x + lpx - lw / 2, ty, lab, fs, fg);
}

/* North arrow: "N" over an arrowhead split in a filled and an outlined
 * half, pointing up. */
static void north_arrow_size(int fs, int *w, int *h)
{
    int len = 9 * fs + 5, aw = (int)lrint(0.6 * len), nw;
    trav_render_text_size("N", fs, &nw, NULL);
    *w = aw > nw ? aw : nw;
    *h = TRAV_RENDER_FONT_H * fs + fs + len;
}

static void draw_north_arrow(trav_render_image *img, int x, int y, int fs, trav_render_rgba fg,
                             trav_render_rgba bg)
{
    int w, h, nw;
    north_arrow_size(fs, &w, &h);
    trav_render_text_size("N", fs, &nw, NULL);
    double len = 9 * fs + 5, aw = 0.6 * len, xc = x + 0.5 * w;
    trav_render_image_draw_text(img, x + (w - nw) / 2, y, "N", fs, fg);
    double tip = y + TRAV_RENDER_FONT_H * fs + fs, base = tip + len, notch = base - 0.3 * len;
    trav__clip clip = trav__clip_image(img);
    double left[6] = {xc, tip, xc - 0.5 * aw, base, xc, notch};
    double right[6] = {xc, tip, xc, notch, xc + 0.5 * aw, base};
    trav__triangle(img, right, bg, clip);
    trav__triangle(img, left, fg, clip);
    double edge[8] = {xc, tip, xc + 0.5 * aw, base, xc, notch, xc, tip};
    (void)trav__polyline(img, edge, 4, fs > 1 ? 1.5 : 1.0, fg, clip);
}

/* Lay out (img NULL) or draw a legend; returns the entries shown. */
static int legend_pass(trav_render_image *img, int x, int y, const trav_render_legend_entry *e,
                       int n, int fs, int max_w, trav_render_rgba fg, int *w_out, int *h_out)
{
    if (fs < 1)
        fs = 1;
    int text_h = TRAV_RENDER_FONT_H * fs, row_h = text_h + 2 * fs, pitch = row_h + 2 * fs;
    int sw = 10 * fs + 8, gap = 2 * fs + 2, sep = 8 * fs + 4;
    int cx = 0, cy = 0, maxw = 0, shown = 0, in_row = 0;
    for (int k = 0; e && k < n; k++) {
        if (!e[k].label || !*e[k].label)
            continue;
        int tw;
        trav_render_text_size(e[k].label, fs, &tw, NULL);
        int ew = sw + gap + tw;
        if (in_row && max_w > 0 && cx + sep + ew > max_w) {
            cx = 0;
            cy += pitch;
            in_row = 0;
        } else if (in_row) {
            cx += sep;
        }
        if (img) {
            int ex = x + cx, ey = y + cy;
            double yc = ey + 0.5 * row_h;
            trav__clip clip = trav__clip_image(img);
            if (e[k].kind == TRAV_RENDER_LEGEND_MARKER) {
                double r = e[k].width_px > 0 ? e[k].width_px : 0.35 * text_h + 1;
                double ow = fmax(1.0, r * 0.25);
                if (r + ow > 0.5 * row_h)
                    r = 0.5 * row_h - ow;
                double mx = ex + 0.5 * sw;
                trav__disc(img, mx, yc, r + ow, (trav_render_rgba){20, 20, 20, 255}, clip);
                trav__disc(img, mx, yc, r, e[k].color, clip);
            } else {
                double lw = e[k].width_px > 0 ? e[k].width_px : (fs + 1 > 2 ? fs + 1 : 2);
                if (lw + 2 > row_h)
                    lw = row_h - 2;
                double xy[4] = {ex + 0.5 * lw + 1, yc, ex + sw - 0.5 * lw - 1, yc};
                (void)trav__polyline(img, xy, 2, lw + 2, (trav_render_rgba){150, 150, 150, 255},
                                     clip);
                (void)trav__polyline(img, xy, 2, lw, e[k].color, clip);
            }
            trav_render_image_draw_text(img, ex + sw + gap, ey + fs, e[k].label, fs, fg);
        }
        cx += ew;
        if (cx > maxw)
            maxw = cx;
        shown++;
        in_row++;
    }
    if (w_out)
        *w_out = maxw;
    if (h_out)
        *h_out = shown ? cy + row_h : 0;
    return shown;
}

int trav_render_legend_size(const trav_render_legend_entry *entries, int n, int font_scale,
                            int max_w, int *w, int *h)
{
    return legend_pass(NULL, 0, 0, entries, n, font_scale, max_w, (trav_render_rgba){0, 0, 0, 255},
                       w, h);
}

int trav_render_image_draw_legend(trav_render_image *img, int x, int y,
                                  const trav_render_legend_entry *entries, int n, int font_scale,
                                  int max_w, trav_render_rgba fg)
{
    if (!img)
        return 0;
    return legend_pass(img, x, y, entries, n, font_scale, max_w, fg, NULL, NULL);
}

/* The geometry of a map or panel picture, in pixels: what render_grid lays
 * out before it draws.  cbl may point into cbl_buf: keep it in place. */
typedef struct {
    int64_t nx, ny;       /* cells of every map */
    int pw, ph;           /* one map's pixels */
    int cols, rows;
    int fs, m, gapx, ts;  /* text scale, outer margin, gap between panels, title scale */
    int ptitle_h, cell_w, cell_h, grid_w, grid_h, bar_h;
    cbar_geom g;          /* the colour bar (lp.colorbar) */
    int cb_w, cbl_w, cbl_h, cbl_mode, cbl_room;
    char cbl_buf[512];
    const char *cbl;      /* its caption */
    int title_h, title_w, label_h, label_w, header;
    double mpp, sb_len;   /* metres per pixel; the scale bar's length (0: none) */
    int sb_w, sb_h, na_w, na_h, na_x, foot_gap, foot_h, foot_y;
    int lg_max, lg_w, lg_h, n_lg, lg_y;
    int w, h;             /* the picture */
} grid_layout;

/* The arguments' checks: every map valid and of map 0's shape.  TRAV_OK or
 * the error. */
static trav_status check_maps(const trav_render_map_desc *maps, int n, trav_error *err)
{
    trav_status st;
    for (int k = 0; k < n; k++) {
        if ((st = check_desc(&maps[k], k, err)))
            return st;
        if (maps[k].grid.nx != maps[0].grid.nx || maps[k].grid.ny != maps[0].grid.ny)
            return trav_error_set(err, TRAV_E_SHAPE,
                                  "panel: map %d is %lld x %lld, map 0 is %lld x %lld", k,
                                  (long long)maps[k].grid.nx, (long long)maps[k].grid.ny,
                                  (long long)maps[0].grid.nx, (long long)maps[0].grid.ny);
    }
    return TRAV_OK;
}

/* Shared colour scale over every map (of nx * ny cells each). */
static trav_status resolve_shared_scale(const trav_render_map_desc *maps, int n, int64_t nx,
                                        int64_t ny, trav_render_colorscale *cs, trav_error *err)
{
    const float **vals = malloc(sizeof *vals * n);
    size_t *ns = malloc(sizeof *ns * n);
    if (!vals || !ns) {
        free(vals);
        free(ns);
        return trav_error_set(err, TRAV_E_NOMEM, "render: out of memory");
    }
    for (int k = 0; k < n; k++) {
        vals[k] = maps[k].values;
        ns[k] = (size_t)(nx * ny);
    }
    trav_status st = trav__colorscale_resolve_multi(cs, vals, ns, n, err);
    free(vals);
    free(ns);
    return st;
}

/* The grid of panels, the text scale and the colour bar with its caption. */
static void layout_body(const trav_render_map_desc *maps, int n, const trav_render_colorscale *cs,
                        const trav_render_layout_params *lp, int panel, grid_layout *L)
{
    const int pw = L->pw, ph = L->ph;
    /* Default: floor(sqrt n) rows, as many columns as needed (8 -> 4 x 2). */
    int cols = 1;
    if (panel) {
        int rows0 = (int)floor(sqrt((double)n));
        cols = lp->cols > 0 ? lp->cols : (n + rows0 - 1) / rows0;
    }
    if (cols > n)
        cols = n;
    int rows = (n + cols - 1) / cols;
    int side = pw > ph ? pw : ph;
    /* text size from the picture's size: a panel of small maps is a large
     * picture, and its titles, ticks and captions are read at its scale */
    int fig = panel ? (cols * pw > rows * ph ? cols * pw : rows * ph) : side;
    int fs = lp->font_scale > 0 ? lp->font_scale : (fig >= 300 ? 2 : 1);
    if (fs > 16)
        fs = 16;
    L->cols = cols;
    L->rows = rows;
    L->fs = fs;
    L->m = 6 * fs;           /* outer margin */
    L->gapx = 5 * fs;        /* between panels */
    L->ts = fs + 1;          /* main title scale */

    /* Panel titles. */
    L->ptitle_h = 0;
    if (panel)
        for (int k = 0; k < n; k++)
            if (maps[k].title && *maps[k].title) {
                trav_render_text_size(maps[k].title, fs, NULL, &L->ptitle_h);
                L->ptitle_h += fs * 3;
                break;
            }
    L->cell_w = pw;
    L->cell_h = L->ptitle_h + ph;
    L->grid_w = cols * L->cell_w + (cols - 1) * L->gapx;
    L->grid_h = rows * L->cell_h + (rows - 1) * L->gapx;
    L->bar_h = L->grid_h - (panel ? L->ptitle_h : 0);

    /* Colour bar and its caption. */
    L->cb_w = L->cbl_w = L->cbl_h = 0;
    L->cbl_mode = CAPTION_NONE;
    L->cbl = NULL;
    if (lp->colorbar) {
        const int m = L->m;
        cbar_prepare(cs, lp, fs, 7 * fs + 4, &L->g);
        L->cbl_mode = caption_mode(lp->colorbar_label, fs, cbar_width(&L->g) + m, L->bar_h,
                                   L->cbl_buf, sizeof L->cbl_buf, &L->cbl, &L->cbl_w, &L->cbl_h);
        L->cb_w = 3 * m + cbar_width(&L->g);
        if (L->cbl_mode == CAPTION_ALONG)
            L->cb_w += m + L->cbl_h;
        if (L->cbl_mode == CAPTION_ABOVE && L->cbl_w > L->cb_w - 2 * m)
            L->cb_w = L->cbl_w + 2 * m;
    }
}

/* Header: title, label. */
static void layout_header(const trav_render_layout_params *lp, grid_layout *L)
{
    const int m = L->m, fs = L->fs;
    L->title_h = L->title_w = L->label_h = L->label_w = 0;
    if (lp->title && *lp->title)
        trav_render_text_size(lp->title, L->ts, &L->title_w, &L->title_h);
    if (lp->label && *lp->label)
        trav_render_text_size(lp->label, fs, &L->label_w, &L->label_h);
    int header = m;
    if (L->title_h)
        header += L->title_h + m / 2;
    if (L->label_h)
        header += L->label_h + m / 2;
    /* A caption above the bar sits above the top tick label (half a text
     * line above the bar), beside the title, or under it when the title or
     * label reaches over the colour bar. */
    L->cbl_room =
        L->cbl_mode == CAPTION_ABOVE ? L->cbl_h + (TRAV_RENDER_FONT_H * fs) / 2 + m / 2 : 0;
    int bar_x = m + L->grid_w + 2 * m;
    if (L->cbl_room && (m + L->title_w > bar_x - m || m + L->label_w > bar_x - m))
        header += L->cbl_room;
    else if (header < m + L->cbl_room)
        header = m + L->cbl_room;
    header += m / 2;
    L->header = header;
}

/* Footer: the scale bar under the (first) map's left edge, the north
 * arrow under the right edge, then the legend. */
static void layout_footer(const trav_render_map_desc *maps, const trav_render_layout_params *lp,
                          grid_layout *L)
{
    const int fs = L->fs;
    L->mpp = maps[0].grid.cell_m * (double)L->nx / L->pw;
    L->sb_len = lp->scale_bar ? trav_render_scale_bar_length(L->pw * L->mpp, 0.2) : 0;
    L->sb_w = L->sb_h = L->na_w = L->na_h = L->lg_w = L->lg_h = 0;
    if (L->sb_len > 0 && !scale_bar_size(L->sb_len, L->mpp, fs, &L->sb_w, &L->sb_h))
        L->sb_len = 0;
    if (lp->north_arrow)
        north_arrow_size(fs, &L->na_w, &L->na_h);
    L->foot_gap = 4 * fs;
    L->na_x = L->grid_w - L->na_w; /* relative to the grid's left edge */
    if (L->sb_w && L->na_w && L->sb_w + L->foot_gap > L->na_x)
        L->na_x = L->sb_w + L->foot_gap;
    if (L->na_x < 0)
        L->na_x = 0;
    L->foot_h = L->sb_h > L->na_h ? L->sb_h : L->na_h;
    L->lg_max = L->grid_w + L->cb_w;
    L->n_lg = lp->legend && lp->n_legend > 0
                  ? trav_render_legend_size(lp->legend, lp->n_legend, fs, L->lg_max, &L->lg_w,
                                            &L->lg_h)
                  : 0;
}

/* The picture's size from its parts. */
static void layout_size(grid_layout *L)
{
    const int m = L->m;
    int foot_w = L->na_w ? L->na_x + L->na_w : L->sb_w;
    int content_w = m + L->grid_w + L->cb_w + m;
    int w = content_w;
    if (L->title_w + 2 * m > w)
        w = L->title_w + 2 * m;
    if (L->label_w + 2 * m > w)
        w = L->label_w + 2 * m;
    if (m + foot_w + m > w)
        w = m + foot_w + m;
    if (m + L->lg_w + m > w)
        w = m + L->lg_w + m;
    int h = L->header + L->grid_h + m + (L->fs * TRAV_RENDER_FONT_H) / 2;
    L->foot_y = L->header + L->grid_h + L->foot_gap;
    L->lg_y = L->foot_y;
    if (L->foot_h)
        L->lg_y += L->foot_h + 2 * L->foot_gap;
    if (L->n_lg && L->lg_y + L->lg_h + m > h)
        h = L->lg_y + L->lg_h + m;
    else if (L->foot_h && L->foot_y + L->foot_h + m > h)
        h = L->foot_y + L->foot_h + m;
    L->w = w;
    L->h = h;
}

/* Every map in its cell, with its title, frame and heading arrow; views[k]
 * (when not NULL) where map k went. */
static trav_status draw_maps(trav_render_image *img, const trav_render_map_desc *maps, int n,
                             const trav_render_colorscale *cs, const trav_render_layout_params *lp,
                             const grid_layout *L, trav_render_map_view *views, int panel,
                             trav_error *err)
{
    const int pw = L->pw, ph = L->ph, fs = L->fs;
    int gx = L->m, gy = L->header;
    for (int k = 0; k < n; k++) {
        int r = k / L->cols, c = k % L->cols;
        int cx = gx + c * (L->cell_w + L->gapx), cy = gy + r * (L->cell_h + L->gapx);
        if (panel && maps[k].title && *maps[k].title) {
            int tw;
            trav_render_text_size(maps[k].title, fs, &tw, NULL);
            int tx = cx + (pw - tw) / 2;
            if (tx < cx)
                tx = cx;
            trav_render_image_draw_text(img, tx, cy, maps[k].title, fs, lp->foreground);
        }
        trav_render_map_view v;
        v.px = cx;
        v.py = cy + L->ptitle_h;
        v.pw = pw;
        v.ph = ph;
        v.m_per_px = maps[k].grid.cell_m * (double)L->nx / pw;
        v.x_left_m = maps[k].grid.x0_m - 0.5 * maps[k].grid.cell_m;
        v.y_top_m = maps[k].grid.y0_m + 0.5 * maps[k].grid.cell_m;
        trav_render_image *mi;
        trav_status st;
        if ((st = map_image(&maps[k], cs, pw, ph, &mi, err)))
            return st;
        trav_render_image_blit(img, mi, v.px, v.py);
        trav_render_image_destroy(mi);
        frame(img, v.px, v.py, pw, ph, lp->foreground);
        if (!isnan(maps[k].heading_rad) && isfinite(maps[k].heading_rad))
            heading_arrow(img, &v, maps[k].heading_rad, lp->arrow);
        if (views)
            views[k] = v;
    }
    return TRAV_OK;
}

/* The colour bar and its caption, the scale bar, the north arrow and the
 * legend. */
static void draw_furniture(trav_render_image *img, const trav_render_colorscale *cs,
                           const trav_render_layout_params *lp, const grid_layout *L, int panel)
{
    const int m = L->m, fs = L->fs;
    int gx = m, gy = L->header;
    if (lp->colorbar) {
        int bx = gx + L->grid_w + 2 * m, by = gy + (panel ? L->ptitle_h : 0);
        if (L->cbl_mode == CAPTION_ABOVE)
            trav_render_image_draw_text(img, bx, by - L->cbl_room, L->cbl, fs, lp->foreground);
        else if (L->cbl_mode == CAPTION_ALONG)
            trav__draw_text_up(img, bx + cbar_width(&L->g) + m, by + (L->bar_h - L->cbl_w) / 2,
                               L->cbl, fs, lp->foreground);
        cbar_draw(img, bx, by, L->bar_h, cs, lp, &L->g);
    }
    if (L->sb_len > 0)
        draw_scale_bar(img, gx, L->foot_y + (L->foot_h - L->sb_h), L->sb_len, L->mpp, fs,
                       lp->foreground, lp->background);
    if (L->na_w)
        draw_north_arrow(img, gx + L->na_x, L->foot_y, fs, lp->foreground, lp->background);
    if (L->n_lg)
        trav_render_image_draw_legend(img, gx, L->lg_y, lp->legend, lp->n_legend, fs, L->lg_max,
                                      lp->foreground);
}

/* Layout shared by render_map (n = 1) and render_panel. */
static trav_status render_grid(const trav_render_map_desc *maps, int n, trav_render_colorscale *cs,
                               const trav_render_layout_params *lp_in, trav_render_image **out,
                               trav_render_map_view *views, int panel, trav_error *err)
{
    if (!maps || !cs || !out)
        return trav_error_set(err, TRAV_E_INVALID, "render: NULL argument");
    *out = NULL;
    if (n < 1 || n > 1024)
        return trav_error_set(err, TRAV_E_INVALID, "render: %d maps (1 .. 1024)", n);
    trav_render_layout_params lp = lp_in ? *lp_in : trav_render_layout_params_default();
    if (lp.n_ticks < 2)
        lp.n_ticks = 6;
    trav_status st;
    if ((st = check_maps(maps, n, err)))
        return st;
    grid_layout L;
    L.nx = maps[0].grid.nx;
    L.ny = maps[0].grid.ny;
    if (!(lp.scale >= 0) || !isfinite(lp.scale))
        return trav_error_set(err, TRAV_E_INVALID, "render: scale %g must be >= 0", lp.scale);
    double scale = trav_render_layout_scale(&lp, L.nx, L.ny, n);
    L.pw = trav_render_image_scaled_size(L.nx, scale);
    L.ph = trav_render_image_scaled_size(L.ny, scale);
    if (L.pw > TRAV_RENDER_IMAGE_MAX_DIM || L.ph > TRAV_RENDER_IMAGE_MAX_DIM)
        return trav_error_set(err, TRAV_E_INVALID, "render: %lld x %lld cells at scale %g are too large",
                              (long long)L.nx, (long long)L.ny, scale);
    if ((st = resolve_shared_scale(maps, n, L.nx, L.ny, cs, err)))
        return st;
    layout_body(maps, n, cs, &lp, panel, &L);
    layout_header(&lp, &L);
    layout_footer(maps, &lp, &L);
    layout_size(&L);
    if ((double)L.w > TRAV_RENDER_IMAGE_MAX_DIM || (double)L.h > TRAV_RENDER_IMAGE_MAX_DIM)
        return trav_error_set(err, TRAV_E_INVALID, "render: layout of %d x %d pixels is too large",
                              L.w, L.h);
    trav_render_image *img;
    if ((st = trav_render_image_create(L.w, L.h, lp.background, &img, err)))
        return st;

    int y = L.m;
    if (L.title_h) {
        trav_render_image_draw_text(img, L.m, y, lp.title, L.ts, lp.foreground);
        y += L.title_h + L.m / 2;
    }
    if (L.label_h)
        trav_render_image_draw_text(img, L.m, y, lp.label, L.fs, lp.foreground);
    if ((st = draw_maps(img, maps, n, cs, &lp, &L, views, panel, err))) {
        trav_render_image_destroy(img);
        return st;
    }
    draw_furniture(img, cs, &lp, &L, panel);
    *out = img;
    return TRAV_OK;
}

trav_status trav_render_image_render_map(const trav_render_map_desc *map,
                                         trav_render_colorscale *cs,
                                         const trav_render_layout_params *lp,
                                         trav_render_image **out, trav_render_map_view *view,
                                         trav_error *err)
{
    return render_grid(map, 1, cs, lp, out, view, 0, err);
}

trav_status trav_render_image_render_panel(const trav_render_map_desc *maps, int n,
                                           trav_render_colorscale *cs,
                                           const trav_render_layout_params *lp,
                                           trav_render_image **out, trav_render_map_view *views,
                                           trav_error *err)
{
    return render_grid(maps, n, cs, lp, out, views, 1, err);
}
