/* trav render panel: several bands in a grid with one colour bar, and the
 * paper's cost per heading (--cost; tools/render_cli.h). */
#include "cli.h"
#include "raster.h"
#include "render_cli.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Heading in degrees from a description such as "L h=45deg v=1.30";
 * NaN when there is none.  Not maps_band_parse (tools/maps.h): the panel's
 * heading arrows also go on bands that are no maps bands, such as trav
 * compare --diff's "dL h=45deg v=1.30". */
static double desc_heading_deg(const char *d)
{
    const char *p = d ? strstr(d, "h=") : NULL;
    if (!p)
        return NAN;
    char *end;
    double v = strtod(p + 2, &end);
    if (end == p + 2 || !isfinite(v))
        return NAN;
    return v;
}

/* The first word of a description (its measure), for comparing bands. */
static int same_measure(const char *a, const char *b)
{
    size_t la = strcspn(a, " "), lb = strcspn(b, " ");
    return la == lb && !strncmp(a, b, la);
}

/* The paper's step cost for a heading: u = 1 along the axes, sqrt 2 on the
 * diagonals; in general the length of the 8-connected step closest to the
 * heading, 1 / max(|cos|, |sin|). */
static double heading_u(double deg)
{
    double h = deg * M_PI / 180.0;
    return 1.0 / fmax(fabs(cos(h)), fabs(sin(h)));
}

static double clip01(double v) { return v < 0.1 ? 0.1 : v > 1 ? 1 : v; }

/* The panels: band indices sel[n] and, with --cost, their cost maps and
 * titles. */
typedef struct {
    int sel[256], n;
    float *costs;       /* --cost: n maps of cells values */
    char (*ctitle)[96]; /* --cost: their titles */
} panel_set;

/* --bands 1,2,...  CLI_OK, CLI_USAGE or CLI_FAIL (printed). */
static int select_listed(const render_opts *o, int nb, panel_set *p)
{
    char *s = strdup(o->bands);
    for (char *t = strtok(s, ","); t; t = strtok(NULL, ",")) {
        long v;
        if (p->n == 256 || cli_parse_int("--bands", t, 1, 1 << 20, &v)) {
            free(s);
            return CLI_USAGE;
        }
        if (v > nb) {
            cli_error("%s: band %ld out of range (the file has %d band%s)", o->input, v, nb,
                      nb == 1 ? "" : "s");
            free(s);
            return CLI_FAIL;
        }
        p->sel[p->n++] = (int)v - 1;
    }
    free(s);
    return CLI_OK;
}

/* --cost: pair each "L <rest>" band with "E <rest>" and "A <rest>" and
 * compute the paper's cost of each triple.  CLI_OK or CLI_FAIL (printed). */
static int select_cost(const render_opts *o, int nb, char **names, const float *bands,
                       size_t cells, panel_set *p)
{
    p->costs = malloc(sizeof(float) * cells * (nb > 0 ? nb : 1));
    p->ctitle = malloc(sizeof *p->ctitle * (nb > 0 ? nb : 1));
    if (!p->costs || !p->ctitle)
        return cli_error("out of memory");
    for (int k = 0; k < nb && p->n < 256; k++) {
        if (strncmp(names[k], "L ", 2))
            continue;
        const char *rest = names[k] + 2;
        int e = -1, a = -1;
        for (int q = 0; q < nb; q++) {
            if (!names[q][0] || strcmp(names[q] + 1, names[k] + 1))
                continue;
            if (names[q][0] == 'E')
                e = q;
            else if (names[q][0] == 'A')
                a = q;
        }
        if (e < 0 || a < 0)
            continue;
        double hd = desc_heading_deg(rest);
        double u = isnan(hd) ? 1.0 : heading_u(hd);
        float *c = p->costs + (size_t)p->n * cells;
        const float *L = bands + (size_t)k * cells, *E = bands + (size_t)e * cells,
                    *A = bands + (size_t)a * cells;
        for (size_t i = 0; i < cells; i++)
            c[i] = (float)((clip01(E[i]) / clip01(L[i]) + A[i]) * u);
        snprintf(p->ctitle[p->n], sizeof p->ctitle[p->n], "cost %s", rest);
        p->sel[p->n++] = k;
    }
    if (!p->n)
        return cli_error("%s: --cost needs bands described 'L <h/v>', 'E <h/v>', 'A <h/v>' "
                         "(as trav sweep writes them)", o->input);
    return CLI_OK;
}

/* The panels of --bands, --select or --cost, else every band.  CLI_OK,
 * CLI_USAGE or CLI_FAIL (printed). */
static int select_panels(const render_opts *o, int nb, char **names, const float *bands,
                         size_t cells, panel_set *p)
{
    if (o->bands)
        return select_listed(o, nb, p);
    if (o->select) {
        for (int k = 0; k < nb && p->n < 256; k++)
            if (!strncmp(names[k], o->select, strlen(o->select)))
                p->sel[p->n++] = k;
        if (!p->n)
            return cli_error("%s: no band description starts with '%s'", o->input, o->select);
        return CLI_OK;
    }
    if (o->cost)
        return select_cost(o, nb, names, bands, cells, p);
    for (int k = 0; k < nb && p->n < 256; k++)
        p->sel[p->n++] = k;
    return CLI_OK;
}

/* --headings '0,45,...': one per panel into list[], *nlist of them.  CLI_OK
 * or CLI_USAGE. */
static int panel_headings(const render_opts *o, int n, double list[256], int *nlist)
{
    char *s = strdup(o->headings);
    for (char *t = strtok(s, ","); t && *nlist < 256; t = strtok(NULL, ",")) {
        if (cli_parse_double("--headings", t, -3600, 3600, &list[*nlist])) {
            free(s);
            return CLI_USAGE;
        }
        (*nlist)++;
    }
    free(s);
    if (*nlist != n)
        return cli_usage_error("render panel", "--headings has %d values for %d panels", *nlist, n);
    return CLI_OK;
}

/* The layout of the options (title[] holds the default title), scaled for
 * the panels. */
static trav_render_layout_params panel_layout(const render_opts *o, char **names,
                                              const panel_set *p, const trav_grid *grid,
                                              char *title, size_t title_n)
{
    const int n = p->n;
    const int *sel = p->sel;
    trav_render_layout_params lp = layout_params(o);
    lp.cols = (int)o->cols;
    if (o->title)
        lp.title = o->title;
    else {
        snprintf(title, title_n, "%s%s", base_name(o->input),
                 o->cost ? ": cost (E~/L~ + A) u" : "");
        lp.title = title;
    }
    lp.label = o->label;
    /* Units on the shared colour bar when every panel shows one measure. */
    int one_measure = 1;
    for (int k = 1; k < n && !o->cost; k++)
        one_measure &= same_measure(names[sel[k]], names[sel[0]]);
    lp.colorbar_label = o->units ? o->units
                        : one_measure ? units_from_name(o->cost ? "cost" : names[sel[0]]) : NULL;
    lp.scale = trav_render_layout_scale(&lp, grid->nx, grid->ny, n);
    return lp;
}

int render_panel(const render_opts *o)
{
    trav_error err;
    raster_georef geo;
    int nb = 0;
    float *bands = NULL;
    char **names = NULL;
    if (raster_read_all(o->input, &geo, &nb, &bands, &names, &err))
        return cli_error("%s", err.msg);
    int rc = CLI_FAIL;
    size_t cells = (size_t)(geo.grid.nx * geo.grid.ny);
    panel_set p = {.n = 0, .costs = NULL, .ctitle = NULL};
    const int *sel = p.sel;
    float *shade = NULL;
    char (*ptitle)[128] = NULL;
    trav_render_image *img = NULL;
    trav_render_map_desc *m = NULL;
    int st = select_panels(o, nb, names, bands, cells, &p);
    if (st != CLI_OK) {
        rc = st;
        goto done;
    }
    const int n = p.n;
    m = calloc((size_t)n, sizeof *m);
    if (!m) {
        cli_error("out of memory");
        goto done;
    }
    trav_render_colorscale cs = trav_render_colorscale_default();
    int range01 = 0;
    style_from_name(o->cost ? "cost" : names[sel[0]], &cs, &range01);
    if (o->cost)
        cs.vmin = 0.1;
    apply_opts_scale(o, &cs, range01);
    if (o->cost && !o->log_scale && o->cmap == NULL)
        cs.log_scale = 1;

    double list[256];
    int nlist = 0, auto_h = !o->headings || !strcmp(o->headings, "auto");
    int no_h = o->headings && !strcmp(o->headings, "none");
    if (o->headings && !auto_h && !no_h && (st = panel_headings(o, n, list, &nlist)) != CLI_OK) {
        rc = st;
        goto done;
    }
    char title[512];
    trav_render_layout_params lp = panel_layout(o, names, &p, &geo.grid, title, sizeof title);
    ptitle = malloc(sizeof *ptitle * (size_t)n);
    if (!ptitle) {
        cli_error("out of memory");
        goto done;
    }
    if (o->dem && make_shade(o, &geo.grid, lp.scale, &shade))
        goto done;
    for (int k = 0; k < n; k++) {
        m[k] = trav_render_map_desc_default();
        m[k].values = o->cost ? p.costs + (size_t)k * cells : bands + (size_t)sel[k] * cells;
        m[k].grid = geo.grid;
        m[k].title = with_degrees(o->cost ? p.ctitle[k] : names[sel[k]], ptitle[k], sizeof ptitle[k]);
        m[k].shade = shade;
        m[k].shade_mode = (trav_render_blend)o->shade_mode;
        m[k].shade_strength = o->strength;
        double hd = nlist ? list[k] : (auto_h ? desc_heading_deg(names[sel[k]]) : NAN);
        m[k].heading_rad = isnan(hd) ? NAN : hd * M_PI / 180.0;
    }
    if (trav_render_image_render_panel(m, n, &cs, &lp, &img, NULL, &err)) {
        cli_error("%s: %s", o->input, err.msg);
        goto done;
    }
    rc = write_png(img, o->output);
done:
    trav_render_image_destroy(img);
    free(m);
    free(p.costs);
    free(p.ctitle);
    free(ptitle);
    free(shade);
    raster_free_all(nb, bands, names);
    return rc;
}
