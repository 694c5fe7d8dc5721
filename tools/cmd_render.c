/* trav render - pictures: 2D maps with colour bars, hillshades, panels. */
#include "cli.h"
#include "raster.h"

#include <trav_render.h>

#include <ctype.h>
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI CLI_PI
#endif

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
        "  --no-legend       (map) no legend\n"
        "  --start X,Y --goal X,Y   (map) start and goal markers\n"
        "  --threads N       threads for the hillshade (0 = default)\n"
        "  -o, --output OUT.png\n");
}

/* ------------------------------------------------------------------------ */

typedef struct opts {
    const char *input, *output, *band_name, *cmap, *title, *label, *units, *dem;
    const char *bands, *select, *headings;
    const char *paths[8];
    int n_paths;
    long band, cols, font, threads;
    int cost, log_scale, no_colorbar, has_start, has_goal, shade_mode;
    int no_scale_bar, no_north, no_legend;
    double vmin, vmax, scale, heading_deg, strength, azimuth, altitude, zf;
    double start[2], goal[2];
    const char *values;             /* 3d */
    double view_az, view_el, z_scale;
    long width, height;
} opts;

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
               c == O_LOG || c == O_LABEL || c == O_UNITS || c == O_NOCB;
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

static int parse_opts(const char *sub, int argc, char **argv, opts *o)
{
    memset(o, 0, sizeof *o);
    o->vmin = o->vmax = NAN;
    o->heading_deg = NAN;
    o->strength = 0.5;
    o->azimuth = 315;
    o->altitude = 45;
    o->zf = 1;
    o->shade_mode = TRAV_BLEND_MULTIPLY;
    o->view_az = 200;
    o->view_el = 35;
    o->z_scale = 1;
    o->width = 1200;
    o->height = 900;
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
        switch (c) {
        case O_VALUES: o->values = optarg; continue;
        case O_VIEW_AZ:
            if (cli_parse_double("--view-azimuth", optarg, -360, 360, &o->view_az)) return CLI_USAGE;
            continue;
        case O_VIEW_EL:
            if (cli_parse_double("--view-elevation", optarg, 1, 90, &o->view_el)) return CLI_USAGE;
            continue;
        case O_ZSCALE:
            if (cli_parse_double("--z-scale", optarg, 0.01, 100, &o->z_scale)) return CLI_USAGE;
            continue;
        case O_WIDTH:
            if (cli_parse_int("--width", optarg, 64, 8192, &o->width)) return CLI_USAGE;
            continue;
        case O_HEIGHT:
            if (cli_parse_int("--height", optarg, 64, 8192, &o->height)) return CLI_USAGE;
            continue;
        default: break;
        }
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
                o->shade_mode = TRAV_BLEND_MULTIPLY;
            else if (!strcmp(optarg, "overlay"))
                o->shade_mode = TRAV_BLEND_OVERLAY;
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
    }
    if (optind >= argc)
        return cli_usage_error(cmd, "missing the input raster");
    o->input = argv[optind++];
    if (optind < argc)
        return cli_usage_error(cmd, "unexpected argument '%s'", argv[optind]);
    if (!o->output)
        return cli_usage_error(cmd, "missing -o OUT.png");
    if (o->band && o->band_name)
        return cli_usage_error(cmd, "--band and --band-name exclude each other");
    if ((o->bands != NULL) + (o->select != NULL) + o->cost > 1)
        return cli_usage_error(cmd, "--bands, --select and --cost exclude each other");
    if (!isnan(o->vmin) && !isnan(o->vmax) && !(o->vmin < o->vmax))
        return cli_usage_error(cmd, "--min %g must be below --max %g", o->vmin, o->vmax);
    if (o->log_scale && !isnan(o->vmin) && !(o->vmin > 0))
        return cli_usage_error(cmd, "--log needs a positive --min, got %g", o->vmin);
    if (o->cmap) {
        trav_cmap cm;
        trav_error err;
        if (trav_colormap_parse(o->cmap, &cm, &err))
            return cli_usage_error(cmd, "%s", err.msg);
    }
    return 0;
}

/* ------------------------------------------------------------------------ */

static const char *base_name(const char *p)
{
    const char *s = strrchr(p, '/');
    return s ? s + 1 : p;
}

/* Heading in degrees from a description such as "L h=45deg v=1.30";
 * NaN when there is none. */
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

/* Defaults from a band description: L -> trav 0..1, E/A -> trav_r 0..1,
 * cost -> cost (log), diff/err -> diverging. */
static void style_from_name(const char *d, trav_colorscale *cs, int *range01)
{
    *range01 = 0;
    if (!d)
        return;
    char first[32] = "";
    sscanf(d, "%31s", first);
    if (!strcmp(first, "L")) {
        cs->cmap = TRAV_CMAP_TRAV;
        *range01 = 1;
    } else if (!strcmp(first, "E") || !strcmp(first, "A")) {
        cs->cmap = TRAV_CMAP_TRAV_R;
        *range01 = 1;
    } else if (!strncmp(first, "cost", 4)) {
        cs->cmap = TRAV_CMAP_COST;
        cs->log_scale = 1;
    } else if (strstr(d, "diff") || strstr(d, "err")) {
        cs->cmap = TRAV_CMAP_DIVERGING;
    }
}

/* The colour bar caption for a band description, from its measure letter
 * (the first word): L, E and A are dimensionless in [0, 1] (E and A
 * normalised by the constants of trav/measures.h), cost is the planner's
 * cost of a grid step, heights are metres.  NULL when unknown. */
static const char *units_from_name(const char *d)
{
    char first[32] = "";
    if (!d || sscanf(d, "%31s", first) != 1)
        return NULL;
    if (!strcmp(first, "L"))
        return "L (0-1)";
    if (!strcmp(first, "E"))
        return "E (normalised, E0 = 700 kJ/m)";
    if (!strcmp(first, "A"))
        return "A (normalised, A0 = 100 m/s\xc2\xb2)";
    if (!strncmp(first, "cost", 4))
        return "cost (per step)";
    if (!strncmp(first, "height", 6) || !strncmp(first, "elevation", 9))
        return "height (m)";
    return NULL;
}

/* The first word of a description (its measure), for comparing bands. */
static int same_measure(const char *a, const char *b)
{
    size_t la = strcspn(a, " "), lb = strcspn(b, " ");
    return la == lb && !strncmp(a, b, la);
}

/* Text from a band description with "45deg" written "45\u00b0". */
static const char *with_degrees(const char *in, char *buf, size_t cap)
{
    trav_text_degrees(in, buf, cap);
    return buf;
}

static void apply_opts_scale(const opts *o, trav_colorscale *cs, int range01)
{
    if (o->cmap)
        trav_colormap_parse(o->cmap, &cs->cmap, NULL);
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

static trav_hillshade_params shade_params(const opts *o)
{
    trav_hillshade_params p = trav_hillshade_params_default();
    p.azimuth_deg = o->azimuth;
    p.altitude_deg = o->altitude;
    p.z_factor = o->zf;
    p.n_threads = (int)o->threads;
    return p;
}

/* Hillshade of DEM at the output pixels of a map of grid g at `scale`. */
static int make_shade(const opts *o, const trav_grid *g, double scale, float **out)
{
    trav_error err;
    trav_hmap *hm = NULL;
    raster_georef geo;
    *out = NULL;
    if (raster_read(o->dem, 1, &hm, &geo, &err))
        return cli_error("%s", err.msg);
    trav_grid pg;
    if (trav_map_pixel_grid(g, scale, &pg, &err)) {
        trav_hmap_destroy(hm);
        return cli_error("%s", err.msg);
    }
    size_t n = (size_t)(pg.nx * pg.ny);
    float *s = malloc(n * sizeof *s);
    if (!s) {
        trav_hmap_destroy(hm);
        return cli_error("out of memory");
    }
    trav_hillshade_params p = shade_params(o);
    int st = trav_hillshade_grid(hm, &p, &pg, s, n, &err);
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

/* ------------------------------------------------------------------------
 * Paths: GeoJSON ("coordinates" arrays) or text with x,y per line.
 * ------------------------------------------------------------------------ */

typedef struct path {
    double *xy;
    size_t n, cap;
    char name[128];   /* for the legend: from the GeoJSON properties, else "" */
    char file[64];    /* the file's name (no directory) */
    char stem[64];    /* the same without its extension */
    int file_idx;     /* which --path option */
} path;

static int path_push(path *p, double x, double y)
{
    if (p->n == p->cap) {
        size_t nc = p->cap ? 2 * p->cap : 256;
        double *q = realloc(p->xy, 2 * nc * sizeof *q);
        if (!q)
            return -1;
        p->xy = q;
        p->cap = nc;
    }
    p->xy[2 * p->n] = x;
    p->xy[2 * p->n + 1] = y;
    p->n++;
    return 0;
}

static char *slurp(const char *fn, size_t *len)
{
    FILE *f = fopen(fn, "rb");
    if (!f)
        return NULL;
    size_t cap = 1 << 16, n = 0;
    char *b = malloc(cap + 1);
    size_t r;
    while (b && (r = fread(b + n, 1, cap - n, f)) > 0) {
        n += r;
        if (n == cap) {
            char *nb = cap < ((size_t)1 << 30) ? realloc(b, 2 * cap + 1) : NULL;
            if (!nb) {
                free(b);
                b = NULL;
                break;
            }
            b = nb;
            cap *= 2;
        }
    }
    fclose(f);
    if (b) {
        b[n] = 0;
        *len = n;
    }
    return b;
}

/* Parse every "coordinates" array into paths (each one a path).  Inside an
 * array only numbers, brackets, commas and white space are accepted; every
 * position needs 2 (or 3, with an altitude) finite numbers.  -1 on junk. */
static int parse_geojson(const char *s, path *paths, int *np, int cap)
{
    const char *p = s;
    while ((p = strstr(p, "\"coordinates\""))) {
        if (*np >= cap)
            return -2;
        p = strchr(p, '[');
        if (!p)
            return -1;
        path *cur = &paths[(*np)++];
        int depth = 0, k = 0;
        double pt[2] = {0, 0};
        for (; *p; p++) {
            if (*p == '[') {
                depth++;
                k = 0;
            } else if (*p == ']') {
                if (k > 3 || (k > 0 && k < 2))
                    return -1; /* a position of 1 or more than 3 numbers */
                if (k >= 2 && path_push(cur, pt[0], pt[1]))
                    return -1;
                k = -100; /* pushed */
                if (--depth == 0)
                    break;
            } else if (*p == '-' || *p == '+' || *p == '.' || isdigit((unsigned char)*p)) {
                char *end;
                double v = strtod(p, &end);
                if (end == p || !isfinite(v) || k < 0)
                    return -1;
                if (k < 2)
                    pt[k] = v;
                k++;
                p = end - 1;
            } else if (*p != ',' && !isspace((unsigned char)*p)) {
                return -1; /* nan, null, a string, ... */
            }
        }
        if (depth != 0)
            return -1;
    }
    return 0;
}

/* Text: "x,y" (or x y, x;y) per line; blank lines, '#' comments and a
 * non-numeric first line (a CSV header) are skipped.  Anything else is an
 * error naming the line in *bad_line. */
static int parse_text_path(char *s, path *p, int *bad_line)
{
    int line = 0, numeric = 0;
    for (char *l = s, *next; l; l = next) {
        next = strchr(l, '\n');
        if (next)
            *next++ = '\0';
        line++;
        char *h = strchr(l, '#');
        if (h)
            *h = '\0';
        for (char *c = l; *c; c++)
            if (*c == ',' || *c == ';' || *c == '\t' || *c == '\r')
                *c = ' ';
        char *q = l;
        while (*q == ' ')
            q++;
        if (!*q)
            continue;
        char *e1, *e2;
        double x = strtod(q, &e1);
        double y = e1 != q ? strtod(e1, &e2) : 0;
        if (e1 == q || e2 == e1) {
            if (!numeric && p->n == 0 && line == 1)
                continue; /* header line */
            *bad_line = line;
            return -1;
        }
        /* further numeric columns are allowed (x,y,z), junk is not */
        if (e2[strspn(e2, "0123456789+-.eE ")] != '\0' || !isfinite(x) || !isfinite(y)) {
            *bad_line = line;
            return -1;
        }
        numeric = 1;
        if (path_push(p, x, y))
            return -1;
    }
    return 0;
}

/* --- Just enough JSON to name a feature: values are skipped string-aware,
 * an object's members are walked at its own level. --------------------- */

static const char *json_ws(const char *p) { return p + strspn(p, " \t\r\n"); }

/* The end of the JSON value at p, or NULL when it is cut off. */
static const char *json_skip(const char *p)
{
    p = json_ws(p);
    if (*p == '"') {
        for (p++; *p && *p != '"'; p++)
            if (*p == '\\' && p[1])
                p++;
        return *p ? p + 1 : NULL;
    }
    if (*p == '{' || *p == '[') {
        int depth = 0;
        for (; *p; p++) {
            if (*p == '"') {
                const char *q = json_skip(p);
                if (!q)
                    return NULL;
                p = q - 1;
            } else if (*p == '{' || *p == '[') {
                depth++;
            } else if ((*p == '}' || *p == ']') && --depth == 0) {
                return p + 1;
            }
        }
        return NULL;
    }
    const char *q = p + strcspn(p, ",}] \t\r\n");
    return q > p ? q : NULL;
}

/* The value of member `key` of the object at obj ('{'), or NULL. */
static const char *json_member(const char *obj, const char *key)
{
    obj = json_ws(obj);
    if (*obj != '{')
        return NULL;
    size_t kl = strlen(key);
    const char *p = json_ws(obj + 1);
    while (*p == '"') {
        const char *k0 = p + 1, *ke = json_skip(p);
        if (!ke)
            return NULL;
        int match = (size_t)(ke - 1 - k0) == kl && !strncmp(k0, key, kl);
        p = json_ws(ke);
        if (*p != ':')
            return NULL;
        p = json_ws(p + 1);
        if (match)
            return p;
        if (!(p = json_skip(p)))
            return NULL;
        p = json_ws(p);
        if (*p != ',')
            return NULL;
        p = json_ws(p + 1);
    }
    return NULL;
}

static void utf8_put(char *buf, size_t cap, size_t *n, unsigned long cp)
{
    char t[4];
    size_t k = 0;
    if (cp < 0x80) {
        t[k++] = (char)cp;
    } else if (cp < 0x800) {
        t[k++] = (char)(0xC0 | cp >> 6);
        t[k++] = (char)(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
        t[k++] = (char)(0xE0 | cp >> 12);
        t[k++] = (char)(0x80 | ((cp >> 6) & 0x3F));
        t[k++] = (char)(0x80 | (cp & 0x3F));
    } else {
        t[k++] = (char)(0xF0 | cp >> 18);
        t[k++] = (char)(0x80 | ((cp >> 12) & 0x3F));
        t[k++] = (char)(0x80 | ((cp >> 6) & 0x3F));
        t[k++] = (char)(0x80 | (cp & 0x3F));
    }
    if (*n + k < cap) {
        memcpy(buf + *n, t, k);
        *n += k;
    }
}

/* Four hex digits at p, or -1. */
static long hex4(const char *p)
{
    long v = 0;
    for (int k = 0; k < 4; k++) {
        char c = p[k];
        int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10
              : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
        if (d < 0)
            return -1;
        v = v * 16 + d;
    }
    return v;
}

/* A JSON string value into buf (escapes decoded, control characters as
 * spaces); 0 when v is not a string. */
static int json_string(const char *v, char *buf, size_t cap)
{
    size_t n = 0;
    buf[0] = '\0';
    if (!v || *v != '"' || cap < 2)
        return 0;
    for (const char *p = v + 1; *p && *p != '"'; p++) {
        if (*p == '\\' && p[1]) {
            p++;
            if (*p == 'u') {
                long c = hex4(p + 1);
                if (c < 0) {
                    buf[0] = '\0';
                    return 0;
                }
                p += 4;
                if (c >= 0xD800 && c <= 0xDBFF && p[1] == '\\' && p[2] == 'u') {
                    long lo = hex4(p + 3);
                    if (lo >= 0xDC00 && lo <= 0xDFFF) {
                        c = 0x10000 + ((c - 0xD800) << 10) + (lo - 0xDC00);
                        p += 6;
                    }
                }
                if (c >= 0xD800 && c <= 0xDFFF)
                    c = '?';
                if (c < 0x20)
                    c = ' ';
                utf8_put(buf, cap, &n, (unsigned long)c);
            } else {
                char c = strchr("ntrbf", *p) ? ' ' : *p; /* \" \\ \/ as themselves */
                if (n + 1 < cap)
                    buf[n++] = c;
            }
        } else if (n + 1 < cap) {
            buf[n++] = (unsigned char)*p < 0x20 ? ' ' : *p; /* raw UTF-8 bytes pass */
        }
    }
    buf[n] = '\0';
    return 1;
}

/* A path's name from a GeoJSON feature's properties: "name"; else the cost
 * trav plan planned it with ("cost_kind", or a string "cost"), and for a
 * heading-aware path its turning radius.  "" when there is none. */
static void feature_name(const char *feat, char *buf, size_t cap)
{
    buf[0] = '\0';
    const char *props = json_member(feat, "properties"), *v;
    if (!props || *props != '{')
        return;
    if ((v = json_member(props, "name")) && json_string(v, buf, cap) && *buf)
        return;
    char kind[64] = "", planner[64] = "";
    if (!((v = json_member(props, "cost_kind")) && json_string(v, kind, sizeof kind) && *kind) &&
        !((v = json_member(props, "cost")) && json_string(v, kind, sizeof kind) && *kind))
        return;
    if ((v = json_member(props, "planner")))
        json_string(v, planner, sizeof planner);
    double r = (v = json_member(props, "turn_radius_m")) ? strtod(v, NULL) : NAN;
    if (!strcmp(planner, "heading-aware") && isfinite(r) && r > 0)
        snprintf(buf, cap, "%s cost, turning radius %g m", kind,
                 r >= 10 ? round(r) : round(r * 10) / 10);
    else if (!strcmp(planner, "heading-aware"))
        snprintf(buf, cap, "%s cost, heading-aware", kind);
    else
        snprintf(buf, cap, "%s cost", kind);
}

/* Occurrences of "coordinates" in [a, b). */
static int count_coords(const char *a, const char *b)
{
    int n = 0;
    for (const char *p = a; (p = strstr(p, "\"coordinates\"")) && p < b; p++)
        n++;
    return n;
}

/* Name paths[first ..] (in parse_geojson's order) by their features. */
static void geojson_names(const char *s, path *paths, int first, int np)
{
    const char *top = json_ws(s), *f = json_member(top, "features");
    int k = first;
    if (f && *f == '[') {
        const char *p = json_ws(f + 1);
        while (*p == '{' && k < np) {
            const char *e = json_skip(p);
            if (!e)
                return;
            int c = count_coords(p, e);
            char name[128];
            feature_name(p, name, sizeof name);
            for (int q = 0; q < c && k < np; q++, k++)
                snprintf(paths[k].name, sizeof paths[k].name, "%s", name);
            p = json_ws(e);
            if (*p != ',')
                break;
            p = json_ws(p + 1);
        }
    } else if (*top == '{' && count_coords(top, top + strlen(top)) == np - first) {
        /* A single Feature (or bare geometry: no properties, no name). */
        char name[128];
        feature_name(top, name, sizeof name);
        for (; k < np; k++)
            snprintf(paths[k].name, sizeof paths[k].name, "%s", name);
    }
}

/* Legend names: a path without one gets its file's stem (numbered when the
 * file has several such paths).  Equal names are told apart by the file:
 * file-named ones take the whole file name ("path.csv", "path.geojson"),
 * property-named ones the stem in brackets; a number when still equal. */
static void finish_names(path *paths, int np)
{
    int from_file[64] = {0}, idx[64] = {0}, total[64] = {0};
    if (np > 64)
        np = 64;
    for (int k = 0; k < np; k++)
        from_file[k] = !paths[k].name[0];
    for (int k = 0; k < np; k++)
        for (int q = 0; q < np; q++)
            if (from_file[k] && from_file[q] && paths[q].file_idx == paths[k].file_idx) {
                total[k]++;
                idx[k] += q < k;
            }
    for (int pass = 0; pass < 3; pass++) {
        int dup[64] = {0}, ord[64] = {0};
        for (int k = 0; k < np; k++)
            for (int q = 0; q < np; q++)
                if (q != k && !strcmp(paths[q].name, paths[k].name)) {
                    dup[k] = 1;
                    ord[k] += q < k;
                }
        for (int k = 0; k < np; k++) {
            char t[200];
            if (pass == 0 && from_file[k]) {
                snprintf(t, sizeof t, "%s", paths[k].stem);
            } else if (pass == 0 || !dup[k]) {
                continue;
            } else if (pass == 1 && from_file[k]) {
                snprintf(t, sizeof t, "%s", paths[k].file);
            } else if (pass == 1) {
                snprintf(t, sizeof t, "%s (%s)", paths[k].name, paths[k].stem);
            } else {
                snprintf(t, sizeof t, "%s #%d", paths[k].name, ord[k] + 1);
            }
            if (from_file[k] && pass < 2 && total[k] > 1) {
                size_t l = strlen(t);
                snprintf(t + l, sizeof t - l, " %d", idx[k] + 1);
            }
            snprintf(paths[k].name, sizeof paths[k].name, "%.127s", t);
        }
    }
}

static void file_stem(const char *fn, char *buf, size_t cap)
{
    snprintf(buf, cap, "%s", base_name(fn));
    char *dot = strrchr(buf, '.');
    if (dot && dot != buf)
        *dot = '\0';
}

static int load_paths(const char *fn, path *paths, int *np, int cap)
{
    size_t len;
    errno = 0;
    char *s = slurp(fn, &len);
    if (!s)
        return cli_error("%s: cannot read the path file: %s", fn,
                         errno ? strerror(errno) : "out of memory");
    int before = *np, rc, bad_line = 0;
    if (strstr(s, "\"coordinates\"")) {
        rc = parse_geojson(s, paths, np, cap);
        if (rc == 0)
            geojson_names(s, paths, before, *np);
    } else {
        if (*np >= cap) {
            free(s);
            return cli_error("too many paths (at most %d)", cap);
        }
        rc = parse_text_path(s, &paths[(*np)++], &bad_line);
    }
    free(s);
    if (rc == -2)
        return cli_error("%s: too many paths (at most %d)", fn, cap);
    if (rc && bad_line)
        return cli_error("%s:%d: expected 'x,y' with two finite numbers", fn, bad_line);
    if (rc)
        return cli_error("%s: malformed path file (GeoJSON coordinates must be arrays of "
                         "finite numbers)", fn);
    size_t pts = 0;
    for (int k = before; k < *np; k++) {
        pts += paths[k].n;
        snprintf(paths[k].file, sizeof paths[k].file, "%s", base_name(fn));
        file_stem(fn, paths[k].stem, sizeof paths[k].stem);
        paths[k].file_idx = before == 0 ? 0 : paths[before - 1].file_idx + 1;
    }
    if (pts == 0)
        return cli_error("%s: no points (expected GeoJSON coordinates or x,y lines)", fn);
    return CLI_OK;
}

/* ------------------------------------------------------------------------ */

static int write_png(trav_image *img, const char *out)
{
    trav_error err;
    if (trav_image_write_png(img, out, &err))
        return cli_error("%s", err.msg);
    return CLI_OK;
}

/* The band --band or --band-name picks (1-based), 0 after printing an error.
 * A name matches exactly first, then as a prefix. */
static int select_band(const opts *o, const char *file, char **names, int nb)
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

static int render_map(const opts *o)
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
    trav_image *img = NULL;
    path paths[64];
    int np = 0;
    memset(paths, 0, sizeof paths);
    int b = select_band(o, o->input, names, nb);
    if (!b)
        goto done;
    const char *desc = names[b - 1];
    trav_colorscale cs = trav_colorscale_default();
    int range01;
    style_from_name(desc, &cs, &range01);
    apply_opts_scale(o, &cs, range01);

    trav_map_desc m = trav_map_desc_default();
    m.values = bands + (size_t)(b - 1) * geo.grid.nx * geo.grid.ny;
    m.grid = geo.grid;
    if (!isnan(o->heading_deg))
        m.heading_rad = o->heading_deg * M_PI / 180.0;
    trav_layout_params lp = trav_layout_params_default();
    lp.scale = o->scale;
    lp.font_scale = (int)o->font;
    lp.colorbar = !o->no_colorbar;
    lp.scale_bar = !o->no_scale_bar;
    lp.north_arrow = !o->no_north;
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
    double scale = trav_layout_scale(&lp, geo.grid.nx, geo.grid.ny, 1);
    lp.scale = scale;
    if (o->dem) {
        if (make_shade(o, &geo.grid, scale, &shade))
            goto done;
        m.shade = shade;
        m.shade_mode = (trav_blend)o->shade_mode;
        m.shade_strength = o->strength;
    }
    for (int k = 0; k < o->n_paths; k++)
        if (load_paths(o->paths[k], paths, &np, 64))
            goto done;
    finish_names(paths, np);
    /* Blue, cyan, magenta, near-black, each over a white halo. */
    static const trav_rgba path_colours[4] = {
        {0, 90, 255, 255}, {0, 200, 255, 255}, {255, 0, 200, 255}, {25, 25, 25, 255}};
    const trav_rgba start_colour = {40, 220, 40, 255}, goal_colour = {230, 30, 30, 255};
    /* The path width from the map's size in pixels (as the view will have). */
    int mpw = trav_image_scaled_size(geo.grid.nx, scale), mph = trav_image_scaled_size(geo.grid.ny, scale);
    double wpx = fmax(2.0, fmin(mpw, mph) / 150.0);
    /* A legend when there are several paths. */
    trav_legend_entry legend[66];
    int n_drawn = 0, nl = 0;
    for (int k = 0; k < np; k++)
        n_drawn += paths[k].n > 0;
    if (n_drawn >= 2 && !o->no_legend) {
        for (int k = 0; k < np; k++)
            if (paths[k].n > 0)
                legend[nl++] = (trav_legend_entry){paths[k].name, path_colours[k % 4],
                                                   TRAV_LEGEND_LINE, wpx};
        if (o->has_start)
            legend[nl++] = (trav_legend_entry){"start", start_colour, TRAV_LEGEND_MARKER, 0};
        if (o->has_goal)
            legend[nl++] = (trav_legend_entry){"goal", goal_colour, TRAV_LEGEND_MARKER, 0};
        lp.legend = legend;
        lp.n_legend = nl;
    }
    trav_map_view view;
    if (trav_image_render_map(&m, &cs, &lp, &img, &view, &err)) {
        cli_error("%s: %s", o->input, err.msg);
        goto done;
    }
    for (int k = 0; k < np; k++) {
        trav_rgba halo = {255, 255, 255, 200};
        if (paths[k].n == 0)
            continue;
        trav_image_draw_path(img, &view, paths[k].xy, paths[k].n, wpx + 2, halo);
        trav_image_draw_path(img, &view, paths[k].xy, paths[k].n, wpx, path_colours[k % 4]);
    }
    if (o->has_start)
        trav_image_draw_marker(img, &view, o->start[0], o->start[1], 2 * wpx + 2, start_colour);
    if (o->has_goal)
        trav_image_draw_marker(img, &view, o->goal[0], o->goal[1], 2 * wpx + 2, goal_colour);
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
    trav_image_destroy(img);
    free(shade);
    for (int k = 0; k < nb; k++)
        free(names[k]);
    free(names);
    free(bands);
    return rc;
}

static int render_hillshade(const opts *o)
{
    trav_error err;
    trav_hmap *hm = NULL;
    raster_georef geo;
    if (raster_read(o->input, 1, &hm, &geo, &err))
        return cli_error("%s", err.msg);
    int rc = CLI_FAIL;
    float *s = NULL;
    trav_image *img = NULL;
    const trav_grid *g = trav_hmap_grid(hm);
    double scale = o->scale > 0 ? o->scale : 1.0;
    trav_grid pg;
    if (trav_map_pixel_grid(g, scale, &pg, &err)) {
        cli_error("%s: %s", o->input, err.msg);
        goto done;
    }
    size_t n = (size_t)(pg.nx * pg.ny);
    s = malloc(n * sizeof *s);
    if (!s) {
        cli_error("out of memory");
        goto done;
    }
    trav_hillshade_params p = shade_params(o);
    /* At scale 1 the pixel grid is the heightmap's own: the exact Horn
     * hillshade at the nodes. */
    int st = scale == 1.0 ? trav_hillshade(hm, &p, s, n, &err)
                          : trav_hillshade_grid(hm, &p, &pg, s, n, &err);
    if (st) {
        cli_error("%s: %s", o->input, err.msg);
        goto done;
    }
    trav_colorscale cs = trav_colorscale_default();
    cs.cmap = TRAV_CMAP_GRAY;
    cs.vmin = 0;
    cs.vmax = 1;
    if (o->title) {
        trav_map_desc m = trav_map_desc_default();
        m.values = s;
        m.grid = pg;
        trav_layout_params lp = trav_layout_params_default();
        lp.scale = 1;
        lp.colorbar = 0;
        lp.scale_bar = !o->no_scale_bar;
        lp.north_arrow = !o->no_north;
        lp.title = o->title;
        lp.font_scale = (int)o->font;
        st = trav_image_render_map(&m, &cs, &lp, &img, NULL, &err);
    } else {
        st = trav_image_from_raster(s, pg.nx, pg.ny, &cs, 1.0, &img, &err);
    }
    if (st) {
        cli_error("%s: %s", o->input, err.msg);
        goto done;
    }
    rc = write_png(img, o->output);
done:
    trav_image_destroy(img);
    free(s);
    trav_hmap_destroy(hm);
    return rc;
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

static int render_panel(const opts *o)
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
    int sel[256], n = 0;
    float *costs = NULL, *shade = NULL;
    char (*ctitle)[96] = NULL, (*ptitle)[128] = NULL;
    trav_image *img = NULL;
    trav_map_desc *m = NULL;
    if (o->bands) {
        char *s = strdup(o->bands);
        for (char *t = strtok(s, ","); t; t = strtok(NULL, ",")) {
            long v;
            if (n == 256 || cli_parse_int("--bands", t, 1, 1 << 20, &v)) {
                free(s);
                rc = CLI_USAGE;
                goto done;
            }
            if (v > nb) {
                cli_error("%s: band %ld out of range (the file has %d band%s)", o->input, v, nb,
                          nb == 1 ? "" : "s");
                free(s);
                goto done;
            }
            sel[n++] = (int)v - 1;
        }
        free(s);
    } else if (o->select) {
        for (int k = 0; k < nb && n < 256; k++)
            if (!strncmp(names[k], o->select, strlen(o->select)))
                sel[n++] = k;
        if (!n) {
            cli_error("%s: no band description starts with '%s'", o->input, o->select);
            goto done;
        }
    } else if (o->cost) {
        /* Pair each "L <rest>" band with "E <rest>" and "A <rest>". */
        costs = malloc(sizeof(float) * cells * (nb > 0 ? nb : 1));
        ctitle = malloc(sizeof *ctitle * (nb > 0 ? nb : 1));
        if (!costs || !ctitle) {
            cli_error("out of memory");
            goto done;
        }
        for (int k = 0; k < nb && n < 256; k++) {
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
            float *c = costs + (size_t)n * cells;
            const float *L = bands + (size_t)k * cells, *E = bands + (size_t)e * cells,
                        *A = bands + (size_t)a * cells;
            for (size_t i = 0; i < cells; i++)
                c[i] = (float)((clip01(E[i]) / clip01(L[i]) + A[i]) * u);
            snprintf(ctitle[n], sizeof ctitle[n], "cost %s", rest);
            sel[n++] = k;
        }
        if (!n) {
            cli_error("%s: --cost needs bands described 'L <h/v>', 'E <h/v>', 'A <h/v>' "
                      "(as trav sweep writes them)", o->input);
            goto done;
        }
    } else {
        for (int k = 0; k < nb && n < 256; k++)
            sel[n++] = k;
    }
    m = calloc((size_t)n, sizeof *m);
    if (!m) {
        cli_error("out of memory");
        goto done;
    }
    trav_colorscale cs = trav_colorscale_default();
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
    if (o->headings && !auto_h && !no_h) {
        char *s = strdup(o->headings);
        for (char *t = strtok(s, ","); t && nlist < 256; t = strtok(NULL, ",")) {
            if (cli_parse_double("--headings", t, -3600, 3600, &list[nlist])) {
                free(s);
                rc = CLI_USAGE;
                goto done;
            }
            nlist++;
        }
        free(s);
        if (nlist != n) {
            rc = cli_usage_error("render panel", "--headings has %d values for %d panels", nlist, n);
            goto done;
        }
    }
    trav_layout_params lp = trav_layout_params_default();
    lp.scale = o->scale;
    lp.font_scale = (int)o->font;
    lp.colorbar = !o->no_colorbar;
    lp.scale_bar = !o->no_scale_bar;
    lp.north_arrow = !o->no_north;
    lp.cols = (int)o->cols;
    char title[512];
    if (o->title)
        lp.title = o->title;
    else {
        snprintf(title, sizeof title, "%s%s", base_name(o->input),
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
    lp.scale = trav_layout_scale(&lp, geo.grid.nx, geo.grid.ny, n);
    ptitle = malloc(sizeof *ptitle * (size_t)n);
    if (!ptitle) {
        cli_error("out of memory");
        goto done;
    }
    if (o->dem && make_shade(o, &geo.grid, lp.scale, &shade))
        goto done;
    for (int k = 0; k < n; k++) {
        m[k] = trav_map_desc_default();
        m[k].values = o->cost ? costs + (size_t)k * cells : bands + (size_t)sel[k] * cells;
        m[k].grid = geo.grid;
        m[k].title = with_degrees(o->cost ? ctitle[k] : names[sel[k]], ptitle[k], sizeof ptitle[k]);
        m[k].shade = shade;
        m[k].shade_mode = (trav_blend)o->shade_mode;
        m[k].shade_strength = o->strength;
        double hd = nlist ? list[k] : (auto_h ? desc_heading_deg(names[sel[k]]) : NAN);
        m[k].heading_rad = isnan(hd) ? NAN : hd * M_PI / 180.0;
    }
    if (trav_image_render_panel(m, n, &cs, &lp, &img, NULL, &err)) {
        cli_error("%s: %s", o->input, err.msg);
        goto done;
    }
    rc = write_png(img, o->output);
done:
    trav_image_destroy(img);
    free(m);
    free(costs);
    free(ctitle);
    free(ptitle);
    free(shade);
    for (int k = 0; k < nb; k++)
        free(names[k]);
    free(names);
    free(bands);
    return rc;
}

/* 3D render of the terrain, coloured by a band of --values or by height. */
static int render_3d(const opts *o)
{
    trav_error err;
    raster_georef geo, vgeo;
    trav_hmap *hm = NULL;
    if (raster_read(o->input, 1, &hm, &geo, &err))
        return cli_error("%s", err.msg);
    int rc = CLI_FAIL, nb = 0;
    float *bands = NULL;
    char **names = NULL;
    trav_image *scene = NULL, *bar = NULL, *img = NULL;
    path paths[64];
    int np = 0;
    memset(paths, 0, sizeof paths);
    trav_render3d_params p = trav_render3d_params_default();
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
        if (trav_colorscale_resolve(&p.scale, values, (size_t)vgeo.grid.nx * vgeo.grid.ny, &err)) {
            cli_error("%s", err.msg);
            goto done;
        }
    }
    for (int k = 0; k < o->n_paths; k++)
        if (load_paths(o->paths[k], paths, &np, 64))
            goto done;
    static const trav_rgba colours[4] = {
        {0, 90, 255, 255}, {255, 0, 200, 255}, {0, 200, 255, 255}, {20, 20, 20, 255}};
    trav_render3d_path rp[64];
    for (int k = 0; k < np; k++)
        rp[k] = (trav_render3d_path){paths[k].xy, paths[k].n, colours[k % 4]};
    double t0 = cli_now();
    if (trav_render3d(hm, values, values ? &vgeo.grid : NULL, &p, rp, (size_t)np, &scene, &err)) {
        cli_error("%s: %s", o->input, err.msg);
        goto done;
    }
    /* Title above, colour bar on the right (when coloured by values). */
    trav_layout_params lp = trav_layout_params_default();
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
    trav_text_size(title, font, &tw, &th);
    int bar_w = 0, bar_h = 0;
    if (values && !o->no_colorbar) {
        lp.font_scale = font > 1 ? font - 1 : 1;
        if (trav_image_render_colorbar(&p.scale, 24 * font / 2, p.height_px * 2 / 3, &lp, &bar, &err)) {
            cli_error("%s", err.msg);
            goto done;
        }
        bar_w = trav_image_width(bar);
        bar_h = trav_image_height(bar);
    }
    int pad = 4 * font, lh = 0;
    if (o->label) {
        int lw;
        trav_text_size(o->label, font > 1 ? font - 1 : 1, &lw, &lh);
        lh += pad / 2;
    }
    int W = p.width_px + (bar_w ? bar_w + 2 * pad : 0), H = p.height_px + th + lh + 2 * pad;
    if (trav_image_create(W, H, (trav_rgba){255, 255, 255, 255}, &img, &err)) {
        cli_error("%s", err.msg);
        goto done;
    }
    trav_image_draw_text(img, pad, pad, title, font, (trav_rgba){20, 20, 20, 255});
    if (o->label)
        trav_image_draw_text(img, pad, pad + th + pad / 2, o->label, font > 1 ? font - 1 : 1,
                             (trav_rgba){60, 60, 60, 255});
    trav_image_blit(img, scene, 0, th + lh + 2 * pad);
    if (bar)
        trav_image_blit(img, bar, p.width_px + pad, th + lh + 2 * pad + (p.height_px - bar_h) / 2);
    rc = write_png(img, o->output);
    if (rc == CLI_OK)
        fprintf(stderr, "trav render 3d: %s (%d x %d) in %.2f s\n", o->output, W, H, cli_now() - t0);
done:
    for (int k = 0; k < np; k++)
        free(paths[k].xy);
    trav_image_destroy(scene);
    trav_image_destroy(bar);
    trav_image_destroy(img);
    for (int k = 0; k < nb; k++)
        free(names[k]);
    free(names);
    free(bands);
    trav_hmap_destroy(hm);
    return rc;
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
    opts o;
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
