/* trav render: what the subcommands share (tools/render_cli.h). */
#include "cli.h"
#include "raster.h"
#include "render_cli.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *base_name(const char *p)
{
    const char *s = strrchr(p, '/');
    return s ? s + 1 : p;
}

/* Defaults from a band description: L -> trav 0..1, E/A -> trav_r 0..1,
 * cost -> cost (log), diff/err -> diverging. */
void style_from_name(const char *d, trav_render_colorscale *cs, int *range01)
{
    *range01 = 0;
    if (!d)
        return;
    char first[32] = "";
    sscanf(d, "%31s", first);
    if (!strcmp(first, "L")) {
        cs->cmap = TRAV_RENDER_CMAP_TRAV;
        *range01 = 1;
    } else if (!strcmp(first, "E") || !strcmp(first, "A")) {
        cs->cmap = TRAV_RENDER_CMAP_TRAV_R;
        *range01 = 1;
    } else if (!strncmp(first, "cost", 4)) {
        cs->cmap = TRAV_RENDER_CMAP_COST;
        cs->log_scale = 1;
    } else if (strstr(d, "diff") || strstr(d, "err")) {
        cs->cmap = TRAV_RENDER_CMAP_DIVERGING;
    }
}

/* The colour bar caption for a band description, from its measure (the
 * first word), in words a forester reads without the paper: L, E and A are
 * dimensionless in [0, 1] (E and A normalised by the constants of
 * trav/measures.h), *_std an ensemble's spread of them, cost the planner's
 * cost of a grid step, heights metres.  NULL when unknown. */
const char *units_from_name(const char *d)
{
    char first[32] = "";
    if (!d || sscanf(d, "%31s", first) != 1)
        return NULL;
    static const struct {
        const char *measure, *caption;
    } CAPTIONS[] = {
        {"L", "L: locomotion, the share of the target speed kept (0-1)"},
        {"E", "E: energy per metre (1 = 700 kJ/m)"},
        {"A", "A: shaking, the peak acceleration (1 = 100 m/s\xc2\xb2)"},
        {"L_std", "spread of L (ensemble std, 0-0.5)"},
        {"E_std", "spread of E (ensemble std; 1 = 700 kJ/m)"},
        {"A_std", "spread of A (ensemble std; 1 = 100 m/s\xc2\xb2)"},
    };
    for (size_t k = 0; k < sizeof CAPTIONS / sizeof CAPTIONS[0]; k++)
        if (!strcmp(first, CAPTIONS[k].measure))
            return CAPTIONS[k].caption;
    if (!strncmp(first, "cost", 4))
        return "cost of a grid step (E/L + A)";
    if (!strncmp(first, "height", 6) || !strncmp(first, "elevation", 9))
        return "height (m)";
    return NULL;
}

/* Text from a band description for a picture's title: the contract's
 * "L h=45deg v=1.30" (docs/maps.md) read as "L  45\u00b0  1.30 m/s" (the
 * heading as a direction, the speed with its unit), other text as given,
 * "45deg" written "45\u00b0" everywhere. */
const char *with_degrees(const char *in, char *buf, size_t cap)
{
    char tmp[1024];
    size_t n = 0;
    tmp[0] = 0;
    for (const char *p = in; *p && n + 16 < sizeof tmp;) {
        int at_word = p == in || p[-1] == ' ';
        if (at_word && p != in && (!strncmp(p, "h=", 2) || !strncmp(p, "v=", 2))) {
            int speed = p[0] == 'v';
            p += 2;
            const char *e = p;
            while (*e && *e != ' ')
                e++;
            int len = (int)(e - p);
            n += (size_t)snprintf(tmp + n, sizeof tmp - n, " %.*s%s", len, p, speed ? " m/s" : "");
            p = e;
            continue;
        }
        tmp[n++] = *p++;
        tmp[n] = 0;
    }
    trav_render_text_degrees(tmp, buf, cap);
    return buf;
}

void apply_opts_scale(const render_opts *o, trav_render_colorscale *cs, int range01)
{
    if (o->cmap)
        trav_render_colormap_parse(o->cmap, &cs->cmap, NULL);
    if (o->log_scale)
        cs->log_scale = 1;
    if (range01 && !cs->log_scale) {
        cs->vmin = 0;
        cs->vmax = 1;
    }
    if (!isnan(o->vmin))
        cs->vmin = o->vmin;
    if (!isnan(o->vmax))
        cs->vmax = o->vmax;
    if (cs->log_scale && !(cs->vmin > 0))
        cs->vmin = NAN;
}

trav_render_hillshade_params shade_params(const render_opts *o)
{
    trav_render_hillshade_params p = trav_render_hillshade_params_default();
    p.azimuth_deg = o->azimuth;
    p.altitude_deg = o->altitude;
    p.z_factor = o->zf;
    p.n_threads = (int)o->threads;
    return p;
}

trav_render_layout_params layout_params(const render_opts *o)
{
    trav_render_layout_params lp = trav_render_layout_params_default();
    lp.scale = o->scale;
    lp.font_scale = (int)o->font;
    lp.colorbar = !o->no_colorbar;
    lp.scale_bar = !o->no_scale_bar;
    lp.north_arrow = !o->no_north;
    return lp;
}

/* Hillshade of DEM at the output pixels of a map of grid g at `scale`. */
int make_shade(const render_opts *o, const trav_grid *g, double scale, float **out)
{
    trav_error err;
    trav_hmap *hm = NULL;
    raster_georef geo;
    *out = NULL;
    if (raster_read_holes(o->dem, 1, &hm, &geo, NULL, &err)) /* holes: no shade there */
        return cli_error("%s", err.msg);
    trav_grid pg;
    if (trav_render_map_pixel_grid(g, scale, &pg, &err)) {
        trav_hmap_destroy(hm);
        return cli_error("%s", err.msg);
    }
    size_t n = (size_t)(pg.nx * pg.ny);
    float *s = malloc(n * sizeof *s);
    if (!s) {
        trav_hmap_destroy(hm);
        return cli_error("out of memory");
    }
    trav_render_hillshade_params p = shade_params(o);
    int st = trav_render_hillshade_grid(hm, &p, &pg, s, n, &err);
    trav_hmap_destroy(hm);
    if (st) {
        free(s);
        return cli_error("%s: %s", o->dem, err.msg);
    }
    /* A DEM that does not overlap the map at all is almost certainly the
     * wrong file (another CRS or origin). */
    size_t finite = 0;
    for (size_t k = 0; k < n; k++)
        finite += !isnan(s[k]);
    if (finite == 0) {
        free(s);
        return cli_error("%s does not overlap %s (check the georeference)", o->dem, o->input);
    }
    *out = s;
    return CLI_OK;
}

int write_png(trav_render_image *img, const char *out)
{
    trav_error err;
    if (trav_render_image_write_png(img, out, &err))
        return cli_error("%s", err.msg);
    return CLI_OK;
}

/* The band --band or --band-name picks (1-based), 0 after printing an error.
 * A name matches exactly first, then as a prefix. */
int select_band(const render_opts *o, const char *file, char **names, int nb)
{
    int b = o->band ? (int)o->band : 1;
    if (o->band_name) {
        b = 0;
        for (int k = 0; k < nb && !b; k++)
            if (!strcmp(names[k], o->band_name))
                b = k + 1;
        for (int k = 0; k < nb && !b; k++)
            if (!strncmp(names[k], o->band_name, strlen(o->band_name)))
                b = k + 1;
        if (!b) {
            cli_error("%s: no band named '%s' (%d bands)", file, o->band_name, nb);
            return 0;
        }
    }
    if (b > nb) {
        cli_error("%s: band %d out of range (the file has %d band%s)", file, b, nb,
                  nb == 1 ? "" : "s");
        return 0;
    }
    return b;
}
