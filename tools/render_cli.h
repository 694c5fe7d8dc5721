/* Internal to `trav render`: what tools/cmd_render.c (help, options, main)
 * and the files of its subcommands share.
 *   render_common.c  a band's style from its description, the hillshade
 *                    under a map, the band --band / --band-name picks
 *   render_paths.c   --path files: GeoJSON or x,y text, legend names
 *   render_map.c     trav render map, trav render hillshade
 *   render_panel.c   trav render panel
 *   render_3d.c      trav render 3d */
#ifndef TRAV_TOOLS_RENDER_CLI_H
#define TRAV_TOOLS_RENDER_CLI_H

#include <trav_render.h>

#include <stddef.h>

#ifndef M_PI
#define M_PI CLI_PI
#endif

/* The options of every subcommand (cmd_render.c parses them). */
typedef struct render_opts {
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
} render_opts;


/* ---- render_common.c ------------------------------------------------------- */
const char *base_name(const char *p);
/* Defaults from a band description: L -> trav 0..1, E/A -> trav_r 0..1,
 * cost -> cost (log), diff/err -> diverging. */
void style_from_name(const char *d, trav_render_colorscale *cs, int *range01);
/* The colour bar caption for a band description; NULL when unknown. */
const char *units_from_name(const char *d);
/* Text from a band description with "45deg" written "45\u00b0". */
const char *with_degrees(const char *in, char *buf, size_t cap);
/* --cmap, --log, --min, --max over the defaults of style_from_name. */
void apply_opts_scale(const render_opts *o, trav_render_colorscale *cs, int range01);
trav_render_hillshade_params shade_params(const render_opts *o);
/* The picture's layout from the common options (scale, font, colour bar, scale bar, north arrow). */
trav_render_layout_params layout_params(const render_opts *o);
/* Hillshade of --hillshade DEM at the output pixels of a map of grid g at
 * `scale`: *out, malloc'd; CLI_OK, or CLI_FAIL after printing the error. */
int make_shade(const render_opts *o, const trav_grid *g, double scale, float **out);
int write_png(trav_render_image *img, const char *out);
/* The band --band or --band-name picks (1-based), 0 after printing an error.
 * A name matches exactly first, then as a prefix. */
int select_band(const render_opts *o, const char *file, char **names, int nb);

/* ---- render_paths.c -------------------------------------------------------- */
typedef struct path {
    double *xy;
    size_t n, cap;
    char name[128];   /* for the legend: from the GeoJSON properties, else "" */
    char file[64];    /* the file's name (no directory) */
    char stem[64];    /* the same without its extension */
    int file_idx;     /* which --path option */
} path;

/* Append the paths of file fn (GeoJSON "coordinates" arrays, or x,y lines)
 * to paths[*np] (at most cap), in the coordinates of the map `map`: an RFC
 * 7946 GeoJSON (no "crs" member, longitude/latitude) is reprojected to the
 * map's CRS; a path with no point on the map is refused.  CLI_OK, or
 * CLI_FAIL after printing the error.  Free each paths[k].xy. */
struct raster_georef;
int load_paths(const char *fn, const struct raster_georef *map, path *paths, int *np, int cap);
/* Legend names for the paths that have none, and told apart when equal. */
void finish_names(path *paths, int np);

/* ---- the subcommands -------------------------------------------------------- */
int render_map(const render_opts *o);
int render_hillshade(const render_opts *o);
int render_panel(const render_opts *o);
int render_3d(const render_opts *o);

#endif
