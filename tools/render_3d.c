/* trav render 3d: an OSMesa off-screen render of the terrain (tools/render_cli.h). */
#include "cli.h"
#include "raster.h"
#include "render_cli.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* 3D render of the terrain, coloured by a band of --values or by height. */
int render_3d(const render_opts *o)
{
    trav_error err;
    raster_georef geo, vgeo;
    trav_hmap *hm = NULL;
    if (raster_read(o->input, 1, &hm, &geo, &err))
        return cli_error("%s", err.msg);
    int rc = CLI_FAIL, nb = 0;
    float *bands = NULL;
    char **names = NULL;
    trav_render_image *scene = NULL, *bar = NULL, *img = NULL;
    path paths[64];
    int np = 0;
    memset(paths, 0, sizeof paths);
    trav_render_3d_params p = trav_render_3d_params_default();
    p.width_px = (int)o->width;
    p.height_px = (int)o->height;
    p.azimuth_deg = o->view_az;
    p.elevation_deg = o->view_el;
    p.z_scale = o->z_scale;
    if (!isnan(o->heading_deg))
        p.arrow_heading_rad = o->heading_deg * M_PI / 180.0;
    const float *values = NULL;
    const char *desc = "height";
    if (o->values) {
        if (raster_read_all(o->values, &vgeo, &nb, &bands, &names, &err)) {
            cli_error("%s", err.msg);
            goto done;
        }
        int b = select_band(o, o->values, names, nb);
        if (!b)
            goto done;
        values = bands + (size_t)(b - 1) * vgeo.grid.nx * vgeo.grid.ny;
        desc = names[b - 1][0] ? names[b - 1] : "values";
        int range01;
        style_from_name(desc, &p.scale, &range01);
        apply_opts_scale(o, &p.scale, range01);
        if (trav_render_colorscale_resolve(&p.scale, values, (size_t)vgeo.grid.nx * vgeo.grid.ny,
                                           &err)) {
            cli_error("%s", err.msg);
            goto done;
        }
    }
    for (int k = 0; k < o->n_paths; k++)
        if (load_paths(o->paths[k], &geo, paths, &np, 64))
            goto done;
    static const trav_render_rgba colours[4] = {
        {0, 90, 255, 255}, {255, 0, 200, 255}, {0, 200, 255, 255}, {20, 20, 20, 255}};
    trav_render_3d_path rp[64];
    for (int k = 0; k < np; k++)
        rp[k] = (trav_render_3d_path){paths[k].xy, paths[k].n, colours[k % 4]};
    double t0 = cli_now();
    if (trav_render_3d_draw(hm, values, values ? &vgeo.grid : NULL, &p, rp, (size_t)np, &scene,
                            &err)) {
        cli_error("%s: %s", o->input, err.msg);
        goto done;
    }
    /* Title above, colour bar on the right (when coloured by values). */
    trav_render_layout_params lp = trav_render_layout_params_default();
    lp.colorbar_label = o->units ? o->units : values ? units_from_name(desc) : NULL;
    int font = o->font > 0 ? (int)o->font : (p.height_px >= 600 ? 3 : 2);
    char title[512];
    if (o->title)
        snprintf(title, sizeof title, "%s", o->title);
    else {
        char raw[512];
        snprintf(raw, sizeof raw, "%s: %s", base_name(o->values ? o->values : o->input), desc);
        with_degrees(raw, title, sizeof title);
    }
    int tw, th;
    trav_render_text_size(title, font, &tw, &th);
    int bar_w = 0, bar_h = 0;
    if (values && !o->no_colorbar) {
        lp.font_scale = font > 1 ? font - 1 : 1;
        if (trav_render_image_render_colorbar(&p.scale, 24 * font / 2, p.height_px * 2 / 3, &lp,
                                              &bar, &err)) {
            cli_error("%s", err.msg);
            goto done;
        }
        bar_w = trav_render_image_width(bar);
        bar_h = trav_render_image_height(bar);
    }
    int pad = 4 * font, lh = 0;
    if (o->label) {
        int lw;
        trav_render_text_size(o->label, font > 1 ? font - 1 : 1, &lw, &lh);
        lh += pad / 2;
    }
    /* A legend under the scene naming the routes drawn (their colours). */
    trav_render_legend_entry legend[64];
    int nl = 0, lg_w = 0, lg_h = 0, lfont = font > 2 ? font - 1 : font;
    for (int k = 0; k < np && !o->no_legend; k++)
        if (paths[k].n > 0)
            legend[nl++] = (trav_render_legend_entry){paths[k].name, colours[k % 4],
                                                      TRAV_RENDER_LEGEND_LINE, p.path_width_px};
    if (nl && !trav_render_legend_size(legend, nl, lfont, p.width_px - 2 * pad, &lg_w, &lg_h))
        nl = 0;
    int W = p.width_px + (bar_w ? bar_w + 2 * pad : 0);
    int H = p.height_px + th + lh + 2 * pad + (nl ? lg_h + pad + pad / 2 : 0);
    if (trav_render_image_create(W, H, (trav_render_rgba){255, 255, 255, 255}, &img, &err)) {
        cli_error("%s", err.msg);
        goto done;
    }
    trav_render_image_draw_text(img, pad, pad, title, font, (trav_render_rgba){20, 20, 20, 255});
    if (o->label)
        trav_render_image_draw_text(img, pad, pad + th + pad / 2, o->label, font > 1 ? font - 1 : 1,
                                    (trav_render_rgba){60, 60, 60, 255});
    trav_render_image_blit(img, scene, 0, th + lh + 2 * pad);
    if (bar)
        trav_render_image_blit(img, bar, p.width_px + pad,
                               th + lh + 2 * pad + (p.height_px - bar_h) / 2);
    if (nl)
        trav_render_image_draw_legend(img, pad, th + lh + 2 * pad + p.height_px + pad / 2, legend,
                                      nl, lfont, p.width_px - 2 * pad, (trav_render_rgba){20, 20,
                                      20, 255});
    rc = write_png(img, o->output);
    if (rc == CLI_OK)
        fprintf(stderr, "trav render 3d: %s (%d x %d) in %.2f s\n", o->output, W, H, cli_now() - t0);
done:
    for (int k = 0; k < np; k++)
        free(paths[k].xy);
    trav_render_image_destroy(scene);
    trav_render_image_destroy(bar);
    trav_render_image_destroy(img);
    raster_free_all(nb, bands, names);
    trav_hmap_destroy(hm);
    return rc;
}
