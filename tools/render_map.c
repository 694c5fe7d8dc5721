/* trav render map (one band with a title, colour bar, paths) and trav
 * render hillshade (tools/render_cli.h). */
#include "cli.h"
#include "raster.h"
#include "render_cli.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int render_map(const render_opts *o)
{
    trav_error err;
    raster_georef geo;
    int nb = 0;
    float *bands = NULL;
    char **names = NULL;
    if (raster_read_all(o->input, &geo, &nb, &bands, &names, &err))
        return cli_error("%s", err.msg);
    int rc = CLI_FAIL;
    float *shade = NULL;
    trav_render_image *img = NULL;
    path paths[64];
    int np = 0;
    memset(paths, 0, sizeof paths);
    int b = select_band(o, o->input, names, nb);
    if (!b)
        goto done;
    const char *desc = names[b - 1];
    trav_render_colorscale cs = trav_render_colorscale_default();
    int range01;
    style_from_name(desc, &cs, &range01);
    apply_opts_scale(o, &cs, range01);

    trav_render_map_desc m = trav_render_map_desc_default();
    m.values = bands + (size_t)(b - 1) * geo.grid.nx * geo.grid.ny;
    m.grid = geo.grid;
    if (!isnan(o->heading_deg))
        m.heading_rad = o->heading_deg * M_PI / 180.0;
    trav_render_layout_params lp = layout_params(o);
    char title[512], title_deg[600];
    if (o->title)
        lp.title = o->title;
    else {
        if (desc[0])
            snprintf(title, sizeof title, "%s: %s", base_name(o->input), desc);
        else if (nb > 1)
            snprintf(title, sizeof title, "%s, band %d", base_name(o->input), b);
        else
            snprintf(title, sizeof title, "%s", base_name(o->input));
        lp.title = with_degrees(title, title_deg, sizeof title_deg);
    }
    lp.label = o->label;
    lp.colorbar_label = o->units ? o->units : units_from_name(desc);
    double scale = trav_render_layout_scale(&lp, geo.grid.nx, geo.grid.ny, 1);
    lp.scale = scale;
    if (o->dem) {
        if (make_shade(o, &geo.grid, scale, &shade))
            goto done;
        m.shade = shade;
        m.shade_mode = (trav_render_blend)o->shade_mode;
        m.shade_strength = o->strength;
    }
    for (int k = 0; k < o->n_paths; k++)
        if (load_paths(o->paths[k], &geo, paths, &np, 64))
            goto done;
    finish_names(paths, np);
    /* Blue, cyan, magenta, near-black, each over a white halo. */
    static const trav_render_rgba path_colours[4] = {
        {0, 90, 255, 255}, {0, 200, 255, 255}, {255, 0, 200, 255}, {25, 25, 25, 255}};
    const trav_render_rgba start_colour = {40, 220, 40, 255}, goal_colour = {230, 30, 30, 255};
    /* The path width from the map's size in pixels (as the view will have). */
    int mpw = trav_render_image_scaled_size(geo.grid.nx, scale),
        mph = trav_render_image_scaled_size(geo.grid.ny, scale);
    double wpx = fmax(2.0, fmin(mpw, mph) / 150.0);
    /* A legend when there are several paths. */
    trav_render_legend_entry legend[66];
    int n_drawn = 0, nl = 0;
    for (int k = 0; k < np; k++)
        n_drawn += paths[k].n > 0;
    if (n_drawn >= 2 && !o->no_legend) {
        for (int k = 0; k < np; k++)
            if (paths[k].n > 0)
                legend[nl++] = (trav_render_legend_entry){paths[k].name, path_colours[k % 4],
                                                          TRAV_RENDER_LEGEND_LINE, wpx};
        if (o->has_start)
            legend[nl++] =
                (trav_render_legend_entry){"start", start_colour, TRAV_RENDER_LEGEND_MARKER, 0};
        if (o->has_goal)
            legend[nl++] =
                (trav_render_legend_entry){"goal", goal_colour, TRAV_RENDER_LEGEND_MARKER, 0};
        lp.legend = legend;
        lp.n_legend = nl;
    }
    trav_render_map_view view;
    if (trav_render_image_render_map(&m, &cs, &lp, &img, &view, &err)) {
        cli_error("%s: %s", o->input, err.msg);
        goto done;
    }
    for (int k = 0; k < np; k++) {
        trav_render_rgba halo = {255, 255, 255, 200};
        if (paths[k].n == 0)
            continue;
        trav_render_image_draw_path(img, &view, paths[k].xy, paths[k].n, wpx + 2, halo);
        trav_render_image_draw_path(img, &view, paths[k].xy, paths[k].n, wpx, path_colours[k % 4]);
    }
    if (o->has_start)
        trav_render_image_draw_marker(img, &view, o->start[0], o->start[1], 2 * wpx + 2,
                                      start_colour);
    if (o->has_goal)
        trav_render_image_draw_marker(img, &view, o->goal[0], o->goal[1], 2 * wpx + 2, goal_colour);
    rc = write_png(img, o->output);
    if (rc == CLI_OK && nl) {
        fprintf(stderr, "trav render map: %s: legend:", o->output);
        for (int k = 0; k < nl; k++)
            fprintf(stderr, "%s \"%s\"", k ? "," : "", legend[k].label);
        fprintf(stderr, "\n");
    }
done:
    for (int k = 0; k < np; k++)
        free(paths[k].xy);
    trav_render_image_destroy(img);
    free(shade);
    raster_free_all(nb, bands, names);
    return rc;
}

int render_hillshade(const render_opts *o)
{
    trav_error err;
    trav_hmap *hm = NULL;
    raster_georef geo;
    if (raster_read_holes(o->input, 1, &hm, &geo, NULL, &err)) /* holes: not drawn */
        return cli_error("%s", err.msg);
    int rc = CLI_FAIL;
    float *s = NULL;
    trav_render_image *img = NULL;
    const trav_grid *g = trav_hmap_grid(hm);
    double scale = o->scale > 0 ? o->scale : 1.0;
    trav_grid pg;
    if (trav_render_map_pixel_grid(g, scale, &pg, &err)) {
        cli_error("%s: %s", o->input, err.msg);
        goto done;
    }
    size_t n = (size_t)(pg.nx * pg.ny);
    s = malloc(n * sizeof *s);
    if (!s) {
        cli_error("out of memory");
        goto done;
    }
    trav_render_hillshade_params p = shade_params(o);
    /* At scale 1 the pixel grid is the heightmap's own: the exact Horn
     * hillshade at the nodes. */
    int st = scale == 1.0 ? trav_render_hillshade(hm, &p, s, n, &err)
                          : trav_render_hillshade_grid(hm, &p, &pg, s, n, &err);
    if (st) {
        cli_error("%s: %s", o->input, err.msg);
        goto done;
    }
    trav_render_colorscale cs = trav_render_colorscale_default();
    cs.cmap = TRAV_RENDER_CMAP_GRAY;
    cs.vmin = 0;
    cs.vmax = 1;
    cs.nodata = (trav_render_rgba){255, 255, 255, 0}; /* DEM holes: transparent, as in a GIS */
    if (o->title) {
        trav_render_map_desc m = trav_render_map_desc_default();
        m.values = s;
        m.grid = pg;
        trav_render_layout_params lp = trav_render_layout_params_default();
        lp.scale = 1;
        lp.colorbar = 0;
        lp.scale_bar = !o->no_scale_bar;
        lp.north_arrow = !o->no_north;
        lp.title = o->title;
        lp.font_scale = (int)o->font;
        st = trav_render_image_render_map(&m, &cs, &lp, &img, NULL, &err);
    } else {
        st = trav_render_image_from_raster(s, pg.nx, pg.ny, &cs, 1.0, &img, &err);
    }
    if (st) {
        cli_error("%s: %s", o->input, err.msg);
        goto done;
    }
    rc = write_png(img, o->output);
done:
    trav_render_image_destroy(img);
    free(s);
    trav_hmap_destroy(hm);
    return rc;
}
