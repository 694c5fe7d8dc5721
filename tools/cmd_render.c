/* trav render - pictures: 2D maps with colour bars, hillshades, panels, 3D.
 * This file: the help, the options and main; each subcommand has its file
 * (tools/render_cli.h). */
#include "cli.h"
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

enum {
    O_BAND = 256, O_BAND_NAME, O_CMAP, O_MIN, O_MAX, O_LOG, O_TITLE, O_LABEL, O_UNITS,
    O_NOCB, O_HILL, O_STRENGTH, O_MODE, O_AZ, O_ALT, O_ZF, O_SCALE, O_FONT, O_HEADING,
    O_HEADINGS, O_PATH, O_START, O_GOAL, O_THREADS, O_BANDS, O_SELECT, O_COLS, O_COST,
    O_VALUES, O_VIEW_AZ, O_VIEW_EL, O_ZSCALE, O_WIDTH, O_HEIGHT, O_NOSB, O_NONORTH, O_NOLEGEND
};

static const struct option long_opts[] = {
    {"band", required_argument, 0, O_BAND},         {"band-name", required_argument, 0, O_BAND_NAME},
    {"cmap", required_argument, 0, O_CMAP},         {"min", required_argument, 0, O_MIN},
    {"max", required_argument, 0, O_MAX},           {"log", no_argument, 0, O_LOG},
    {"title", required_argument, 0, O_TITLE},       {"label", required_argument, 0, O_LABEL},
    {"units", required_argument, 0, O_UNITS},       {"no-colorbar", no_argument, 0, O_NOCB},
    {"hillshade", required_argument, 0, O_HILL},    {"shade-strength", required_argument, 0, O_STRENGTH},
    {"shade-mode", required_argument, 0, O_MODE},   {"azimuth", required_argument, 0, O_AZ},
    {"altitude", required_argument, 0, O_ALT},      {"z-factor", required_argument, 0, O_ZF},
    {"scale", required_argument, 0, O_SCALE},       {"font", required_argument, 0, O_FONT},
    {"heading", required_argument, 0, O_HEADING},   {"headings", required_argument, 0, O_HEADINGS},
    {"path", required_argument, 0, O_PATH},         {"start", required_argument, 0, O_START},
    {"goal", required_argument, 0, O_GOAL},         {"threads", required_argument, 0, O_THREADS},
    {"bands", required_argument, 0, O_BANDS},       {"select", required_argument, 0, O_SELECT},
    {"cols", required_argument, 0, O_COLS},         {"cost", no_argument, 0, O_COST},
    {"values", required_argument, 0, O_VALUES},     {"view-azimuth", required_argument, 0, O_VIEW_AZ},
    {"view-elevation", required_argument, 0, O_VIEW_EL}, {"z-scale", required_argument, 0, O_ZSCALE},
    {"width", required_argument, 0, O_WIDTH},       {"height", required_argument, 0, O_HEIGHT},
    {"no-scale-bar", no_argument, 0, O_NOSB},       {"no-north", no_argument, 0, O_NONORTH},
    {"no-legend", no_argument, 0, O_NOLEGEND},
    {"output", required_argument, 0, 'o'},          {"help", no_argument, 0, 'h'},
    {0, 0, 0, 0}};

/* Which options each subcommand takes (others are usage errors). */
static int allowed(const char *sub, int c)
{
    if (c == 'o' || c == 'h' || c == O_SCALE || c == O_AZ || c == O_ALT || c == O_ZF ||
        c == O_THREADS || c == O_TITLE || c == O_FONT)
        return 1;
    if (!strcmp(sub, "hillshade"))
        return c == O_NOSB || c == O_NONORTH;
    if (!strcmp(sub, "3d"))
        return c == O_VALUES || c == O_VIEW_AZ || c == O_VIEW_EL || c == O_ZSCALE ||
               c == O_WIDTH || c == O_HEIGHT || c == O_BAND || c == O_BAND_NAME ||
               c == O_PATH || c == O_HEADING || c == O_CMAP || c == O_MIN || c == O_MAX ||
               c == O_LOG || c == O_LABEL || c == O_UNITS || c == O_NOCB || c == O_NOLEGEND;
    if (c == O_VALUES || c == O_VIEW_AZ || c == O_VIEW_EL || c == O_ZSCALE || c == O_WIDTH ||
        c == O_HEIGHT)
        return 0;
    switch (c) {
    case O_BAND: case O_BAND_NAME: case O_HEADING: case O_PATH: case O_START: case O_GOAL:
    case O_NOLEGEND:
        return !strcmp(sub, "map");
    case O_BANDS: case O_SELECT: case O_COLS: case O_COST: case O_HEADINGS:
        return !strcmp(sub, "panel");
    default:
        return 1;
    }
}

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

/* An option of the 3D view (render 3d): 1 when c is one, *rc then 0 or
 * CLI_USAGE; 0 when it is another option. */
static int parse_view_opt(int c, render_opts *o, int *rc)
{
    *rc = 0;
    switch (c) {
    case O_VALUES: o->values = optarg; return 1;
    case O_VIEW_AZ:
        if (cli_parse_double("--view-azimuth", optarg, -360, 360, &o->view_az)) *rc = CLI_USAGE;
        return 1;
    case O_VIEW_EL:
        if (cli_parse_double("--view-elevation", optarg, 1, 90, &o->view_el)) *rc = CLI_USAGE;
        return 1;
    case O_ZSCALE:
        if (cli_parse_double("--z-scale", optarg, 0.01, 100, &o->z_scale)) *rc = CLI_USAGE;
        return 1;
    case O_WIDTH:
        if (cli_parse_int("--width", optarg, 64, 8192, &o->width)) *rc = CLI_USAGE;
        return 1;
    case O_HEIGHT:
        if (cli_parse_int("--height", optarg, 64, 8192, &o->height)) *rc = CLI_USAGE;
        return 1;
    default: return 0;
    }
}

/* Any other option (optarg its value): 0, -1 after --help, or CLI_USAGE. */
static int parse_map_opt(const char *cmd, int c, render_opts *o)
{
    switch (c) {
    case 'h': usage(stdout); return -1;
    case 'o': o->output = optarg; break;
    case O_BAND:
        if (cli_parse_int("--band", optarg, 1, 1 << 20, &o->band)) return CLI_USAGE;
        break;
    case O_BAND_NAME: o->band_name = optarg; break;
    case O_CMAP: o->cmap = optarg; break;
    case O_MIN:
        if (cli_parse_double("--min", optarg, -1e30, 1e30, &o->vmin)) return CLI_USAGE;
        break;
    case O_MAX:
        if (cli_parse_double("--max", optarg, -1e30, 1e30, &o->vmax)) return CLI_USAGE;
        break;
    case O_LOG: o->log_scale = 1; break;
    case O_TITLE: o->title = optarg; break;
    case O_LABEL: o->label = optarg; break;
    case O_UNITS: o->units = optarg; break;
    case O_NOCB: o->no_colorbar = 1; break;
    case O_NOSB: o->no_scale_bar = 1; break;
    case O_NONORTH: o->no_north = 1; break;
    case O_NOLEGEND: o->no_legend = 1; break;
    case O_HILL: o->dem = optarg; break;
    case O_STRENGTH:
        if (cli_parse_double("--shade-strength", optarg, 0, 1, &o->strength)) return CLI_USAGE;
        break;
    case O_MODE:
        if (!strcmp(optarg, "multiply"))
            o->shade_mode = TRAV_RENDER_BLEND_MULTIPLY;
        else if (!strcmp(optarg, "overlay"))
            o->shade_mode = TRAV_RENDER_BLEND_OVERLAY;
        else
            return cli_usage_error(cmd, "--shade-mode is multiply or overlay, not '%s'", optarg);
        break;
    case O_AZ:
        if (cli_parse_double("--azimuth", optarg, -360, 720, &o->azimuth)) return CLI_USAGE;
        break;
    case O_ALT:
        if (cli_parse_double("--altitude", optarg, 0.001, 90, &o->altitude)) return CLI_USAGE;
        break;
    case O_ZF:
        if (cli_parse_double("--z-factor", optarg, 1e-6, 1e5, &o->zf)) return CLI_USAGE;
        break;
    case O_SCALE:
        if (cli_parse_double("--scale", optarg, 1e-3, 1000, &o->scale)) return CLI_USAGE;
        break;
    case O_FONT:
        if (cli_parse_int("--font", optarg, 1, 16, &o->font)) return CLI_USAGE;
        break;
    case O_HEADING:
        if (cli_parse_double("--heading", optarg, -3600, 3600, &o->heading_deg)) return CLI_USAGE;
        break;
    case O_HEADINGS: o->headings = optarg; break;
    case O_PATH:
        if (o->n_paths == 8)
            return cli_usage_error(cmd, "at most 8 --path options");
        o->paths[o->n_paths++] = optarg;
        break;
    case O_START:
        if (cli_parse_xy("--start", optarg, &o->start[0], &o->start[1])) return CLI_USAGE;
        o->has_start = 1;
        break;
    case O_GOAL:
        if (cli_parse_xy("--goal", optarg, &o->goal[0], &o->goal[1])) return CLI_USAGE;
        o->has_goal = 1;
        break;
    case O_THREADS:
        if (cli_parse_int("--threads", optarg, 0, 1024, &o->threads)) return CLI_USAGE;
        break;
    case O_BANDS: o->bands = optarg; break;
    case O_SELECT: o->select = optarg; break;
    case O_COLS:
        if (cli_parse_int("--cols", optarg, 1, 64, &o->cols)) return CLI_USAGE;
        break;
    case O_COST: o->cost = 1; break;
    }
    return 0;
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
    optind = 1;
    opterr = 0;
    int c;
    while ((c = getopt_long(argc, argv, ":o:h", long_opts, NULL)) != -1) {
        if (c == '?')
            return cli_usage_error(cmd, "unknown option '%s'", argv[optind - 1]);
        if (c == ':')
            return cli_usage_error(cmd, "option '%s' needs a value", argv[optind - 1]);
        if (!allowed(sub, c)) {
            const char *name = "?";
            for (const struct option *q = long_opts; q->name; q++)
                if (q->val == c)
                    name = q->name;
            return cli_usage_error(cmd, "option '--%s' does not apply to 'render %s'", name,
                                   sub);
        }
        int rc;
        if (parse_view_opt(c, o, &rc)) {
            if (rc)
                return rc;
            continue;
        }
        if ((rc = parse_map_opt(cmd, c, o)) != 0)
            return rc;
    }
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
