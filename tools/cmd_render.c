/* trav render - pictures: 2D maps with colour bars, hillshades, panels, 3D.
 * This file: the help, the options and main; each subcommand has its file
 * (tools/render_cli.h). */
#include "cli.h"
#include "cli_opts.h"
#include "render_cli.h"

#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>


static void usage(FILE *f)
{
    fprintf(f,
        "usage: trav render <subcommand> [options]\n"
        "\n"
        "subcommands:\n"
        "  map RASTER [--band N | --band-name NAME] -o OUT.png\n"
        "      one band as a map with a title and a colour bar.\n"
        "  hillshade DEM [--azimuth 315] [--altitude 45] [--z-factor 1] -o OUT.png\n"
        "      a grey hillshade of a heightmap (one pixel per node at --scale 1).\n"
        "  panel MAPS [--bands 1,2,... | --select PREFIX | --cost] [--cols C] -o OUT.png\n"
        "      several bands in a grid with one shared colour bar, per-panel titles\n"
        "      (the band descriptions) and heading arrows.  --select takes every band\n"
        "      whose description starts with PREFIX (e.g. 'L ' for the 8 locomotion\n"
        "      maps of a sweep); --cost computes the paper's cost (E~/L~ + A) u per\n"
        "      heading from a sweep's L, E, A bands ('X h=<deg>deg v=<speed>').\n"
        "  3d DEM [--values MAPS --band N | --band-name NAME] [--path FILE] -o OUT.png\n"
        "      an OSMesa off-screen 3D render of the terrain, lit, coloured by a band\n"
        "      of MAPS (e.g. a sweep's 'L h=0deg v=1.30') or by height, with paths\n"
        "      draped on it, a title and a colour bar.  --view-azimuth 200 (where the\n"
        "      viewer stands, compass degrees), --view-elevation 35, --z-scale 1,\n"
        "      --width 1200 --height 900, --heading DEG draws a driving-direction arrow.\n"
        "\n"
        "options (map and panel):\n"
        "  --cmap NAME       viridis, trav (red=poor..green=good, for L), trav_r (for E,\n"
        "                    A), cost, gray, diverging; default from the band name:\n"
        "                    L -> trav, E/A -> trav_r (range 0..1), cost -> cost (log)\n"
        "  --min V --max V   value range (default: the data's, or 0..1 for L, E, A)\n"
        "  --log             logarithmic colour scale (positive values)\n"
        "  --title T         title line (default: file name and band description)\n"
        "  --label T         a second line under the title\n"
        "  --units T         the colour bar's caption (default from the band name:\n"
        "                    L (0-1), E/A normalised with E0/A0, cost (per step),\n"
        "                    height (m); --units '' for none)\n"
        "  --no-colorbar     leave the colour bar out\n"
        "  --no-scale-bar    (map, panel, titled hillshade) no scale bar under the map\n"
        "  --no-north        (map, panel, titled hillshade) no north arrow (maps are\n"
        "                    drawn north up)\n"
        "  --hillshade DEM   shade the map with the relief of DEM (any grid; sampled\n"
        "                    at the output pixels) --shade-strength 0.5\n"
        "                    --shade-mode multiply|overlay\n"
        "  --azimuth A --altitude H --z-factor Z   hillshade light (315, 45, 1)\n"
        "  --scale K         output pixels per cell (default: automatic)\n"
        "  --font K          text scale (default: automatic)\n"
        "  --heading DEG     (map) draw a heading arrow (0 = east, counter-clockwise)\n"
        "  --headings LIST   (panel) auto (from 'h=<deg>deg' in descriptions, the\n"
        "                    default), none, or degrees per panel '0,45,...'\n"
        "  --path FILE       (map) overlay a path: GeoJSON (every \"coordinates\" array)\n"
        "                    or text with x,y per line; repeatable (up to 8 files).\n"
        "                    With several paths a legend names them: the feature's\n"
        "                    \"name\" property, else its cost (\"cost_kind\", as trav plan\n"
        "                    writes it, with the turning radius of a heading-aware\n"
        "                    path), else the file name\n"
        "  --no-legend       (map, 3d) no legend of the named routes\n"
        "  --start X,Y --goal X,Y   (map) start and goal markers\n"
        "  --threads N       threads for the hillshade (0 = default)\n"
        "  -o, --output OUT.png\n");
}

/* ------------------------------------------------------------------------ */

/* --path FILE, repeatable */
static int add_path(const cli_arg *a, void *vo)
{
    render_opts *o = vo;
    if (o->n_paths == 8)
        return cli_usage_error(a->cmd, "at most 8 --path options");
    o->paths[o->n_paths++] = a->value;
    return 0;
}

static void print_help(void) { usage(stdout); }

static const cli_enum SHADE_MODES[] = {{"multiply", TRAV_RENDER_BLEND_MULTIPLY},
                                       {"overlay", TRAV_RENDER_BLEND_OVERLAY},
                                       {NULL, 0}};

/* The subcommands, as bits of the rows' `only` (0: every subcommand). */
enum { MAP = 1, HILLSHADE = 2, PANEL = 4, R3D = 8 };
static const char *const SUBS[] = {"map", "hillshade", "panel", "3d"};

/* The options of every subcommand (the help text is usage()'s). */
#define CLI_OPTS_OF render_opts
static const cli_opt OPTS[] = {
    {CLI_INT("band", 0, band, 1, 1 << 20, "N", NULL), .only = MAP | R3D},
    {CLI_STRING("band-name", 0, band_name, "NAME", NULL), .only = MAP | R3D},
    {CLI_STRING("cmap", 0, cmap, "NAME", NULL), .only = MAP | PANEL | R3D},
    {CLI_DOUBLE("min", 0, vmin, -1e30, 1e30, "V", NULL), .only = MAP | PANEL | R3D},
    {CLI_DOUBLE("max", 0, vmax, -1e30, 1e30, "V", NULL), .only = MAP | PANEL | R3D},
    {CLI_FLAG("log", 0, log_scale, 1, NULL), .only = MAP | PANEL | R3D},
    {CLI_STRING("title", 0, title, "T", NULL)},
    {CLI_STRING("label", 0, label, "T", NULL), .only = MAP | PANEL | R3D},
    {CLI_STRING("units", 0, units, "T", NULL), .only = MAP | PANEL | R3D},
    {CLI_FLAG("no-colorbar", 0, no_colorbar, 1, NULL), .only = MAP | PANEL | R3D},
    {CLI_STRING("hillshade", 0, dem, "DEM", NULL), .only = MAP | PANEL},
    {CLI_DOUBLE("shade-strength", 0, strength, 0, 1, "S", NULL), .only = MAP | PANEL},
    {CLI_ENUM("shade-mode", 0, shade_mode, SHADE_MODES,
              "--shade-mode is multiply or overlay, not '%s'", "MODE", NULL),
     .only = MAP | PANEL},
    {CLI_DOUBLE("azimuth", 0, azimuth, -360, 720, "A", NULL)},
    {CLI_DOUBLE("altitude", 0, altitude, 0.001, 90, "H", NULL)},
    {CLI_DOUBLE("z-factor", 0, zf, 1e-6, 1e5, "Z", NULL)},
    {CLI_DOUBLE("scale", 0, scale, 1e-3, 1000, "K", NULL)},
    {CLI_INT("font", 0, font, 1, 16, "K", NULL)},
    {CLI_DOUBLE("heading", 0, heading_deg, -3600, 3600, "DEG", NULL), .only = MAP | R3D},
    {CLI_STRING("headings", 0, headings, "LIST", NULL), .only = PANEL},
    {CLI_CUSTOM("path", 0, add_path, "FILE", NULL), .only = MAP | R3D},
    {CLI_XY("start", 0, start, "X,Y", NULL), CLI_SEEN(has_start), .only = MAP},
    {CLI_XY("goal", 0, goal, "X,Y", NULL), CLI_SEEN(has_goal), .only = MAP},
    {CLI_INT("threads", 0, threads, 0, 1024, "N", NULL)},
    {CLI_STRING("bands", 0, bands, "LIST", NULL), .only = PANEL},
    {CLI_STRING("select", 0, select, "PREFIX", NULL), .only = PANEL},
    {CLI_INT("cols", 0, cols, 1, 64, "C", NULL), .only = PANEL},
    {CLI_FLAG("cost", 0, cost, 1, NULL), .only = PANEL},
    {CLI_STRING("values", 0, values, "MAPS", NULL), .only = R3D},
    {CLI_DOUBLE("view-azimuth", 0, view_az, -360, 360, "A", NULL), .only = R3D},
    {CLI_DOUBLE("view-elevation", 0, view_el, 1, 90, "E", NULL), .only = R3D},
    {CLI_DOUBLE("z-scale", 0, z_scale, 0.01, 100, "Z", NULL), .only = R3D},
    {CLI_INT("width", 0, width, 64, 8192, "W", NULL), .only = R3D},
    {CLI_INT("height", 0, height, 64, 8192, "H", NULL), .only = R3D},
    {CLI_FLAG("no-scale-bar", 0, no_scale_bar, 1, NULL), .only = MAP | HILLSHADE | PANEL},
    {CLI_FLAG("no-north", 0, no_north, 1, NULL), .only = MAP | HILLSHADE | PANEL},
    {CLI_FLAG("no-legend", 0, no_legend, 1, NULL), .only = MAP | R3D},
    {CLI_STRING("output", 'o', output, "OUT.png", NULL)},
    {CLI_HELP('h')},
    {CLI_END},
};
#undef CLI_OPTS_OF

static void render_opts_default(render_opts *o)
{
    memset(o, 0, sizeof *o);
    o->vmin = o->vmax = NAN;
    o->heading_deg = NAN;
    o->strength = 0.5;
    o->azimuth = 315;
    o->altitude = 45;
    o->zf = 1;
    o->shade_mode = TRAV_RENDER_BLEND_MULTIPLY;
    o->view_az = 200;
    o->view_el = 35;
    o->z_scale = 1;
    o->width = 1200;
    o->height = 900;
}

/* The operands and the checks across options (argv[optind] on: the
 * operands); the output before the work.  0 or the exit status. */
static int check_opts(const char *cmd, int argc, char **argv, render_opts *o)
{
    if (optind >= argc)
        return cli_usage_error(cmd, "missing the input raster");
    o->input = argv[optind++];
    if (optind < argc)
        return cli_usage_error(cmd, "unexpected argument '%s'", argv[optind]);
    if (!o->output)
        return cli_usage_error(cmd, "missing -o OUT.png");
    {
        const char *ins[] = {o->input, o->dem, o->values, o->paths[0], o->paths[1],
                             o->paths[2], o->paths[3]};
        if (cli_check_output("-o", o->output, ins, sizeof ins / sizeof ins[0]) != CLI_OK)
            return CLI_FAIL;
    }
    if (o->band && o->band_name)
        return cli_usage_error(cmd, "--band and --band-name exclude each other");
    if ((o->bands != NULL) + (o->select != NULL) + o->cost > 1)
        return cli_usage_error(cmd, "--bands, --select and --cost exclude each other");
    if (!isnan(o->vmin) && !isnan(o->vmax) && !(o->vmin < o->vmax))
        return cli_usage_error(cmd, "--min %g must be below --max %g", o->vmin, o->vmax);
    if (o->log_scale && !isnan(o->vmin) && !(o->vmin > 0))
        return cli_usage_error(cmd, "--log needs a positive --min, got %g", o->vmin);
    if (o->cmap) {
        trav_render_cmap cm;
        trav_error err;
        if (trav_render_colormap_parse(o->cmap, &cm, &err))
            return cli_usage_error(cmd, "%s", err.msg);
    }
    return 0;
}

static int parse_opts(const char *sub, int argc, char **argv, render_opts *o)
{
    render_opts_default(o);
    char cmd[32];
    snprintf(cmd, sizeof cmd, "render %s", sub);
    cli_cmd c = {cmd, NULL, OPTS, print_help, 0};
    for (int k = 0; k < 4; k++)
        if (!strcmp(sub, SUBS[k]))
            c.sub_bit = 1u << k;
    int rc = cli_opts_parse(&c, argc, argv, o);
    if (rc)
        return rc;
    return check_opts(cmd, argc, argv, o);
}

int cmd_render(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return CLI_USAGE;
    }
    const char *sub = argv[1];
    if (!strcmp(sub, "-h") || !strcmp(sub, "--help") || !strcmp(sub, "help")) {
        usage(stdout);
        return CLI_OK;
    }
    if (strcmp(sub, "map") && strcmp(sub, "hillshade") && strcmp(sub, "panel") && strcmp(sub, "3d"))
        return cli_usage_error("render", "unknown subcommand '%s' (map, hillshade, panel, 3d)", sub);
    render_opts o;
    int rc = parse_opts(sub, argc - 1, argv + 1, &o);
    if (rc < 0)
        return CLI_OK; /* --help */
    if (rc)
        return rc;
    if (!strcmp(sub, "map"))
        return render_map(&o);
    if (!strcmp(sub, "hillshade"))
        return render_hillshade(&o);
    if (!strcmp(sub, "3d"))
        return render_3d(&o);
    return render_panel(&o);
}
