/* trav maps summary: one-band GIS layers of a sweep's maps that a forester
 * reads at a glance, each with a QGIS style file beside it (docs/maps.md,
 * "Summary layers"). */
#include "cli.h"
#include "cli_opts.h"
#include "maps.h"
#include "raster.h"

#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define E0_KJ_PER_M 700.0   /* E = W / (d E0), docs/measures.md */
#define A0_M_S2 100.0       /* A = max |a| / A0 */
#define CLIP 0.1            /* L~, E~ of the paper's cost (trav/plan.h) */
#define MAX_HEADINGS 64

enum { LY_L_WORST, LY_L_MEAN, LY_COST, LY_CLASS, LY_ENERGY, LY_ACCEL, N_LAYERS };
enum { CLASS_GOOD = 1, CLASS_DIFFICULT = 2, CLASS_IMPASSABLE = 3 };

typedef struct {
    const char *suffix;  /* file name: PREFIX_<suffix>.tif / .qml */
    const char *desc;    /* band description (speed appended) */
    const char *unit;    /* band unit type, "" = none */
    const char *what;    /* TRAV_SUMMARY_LAYER: how it is made */
} layer_def;

static const layer_def LAYERS[N_LAYERS] = {
    {"l_worst", "L worst over headings", "",
     "locomotion L (0 = stuck, 1 = drives at the target speed), the smallest over the headings"},
    {"l_mean", "L mean over headings", "", "locomotion L, the mean over the headings"},
    {"cost", "paper cost mean over headings", "",
     "the paper's cost per metre E~/L~ + A (L, E clipped to [0.1, 1]), the mean over the headings"},
    {"class", "trafficability class", "",
     "1 good: L >= GOOD in every heading; 3 impassable: L < IMPASSABLE in every heading; "
     "2 difficult: otherwise"},
    {"energy", "energy kJ/m mean over headings", "kJ/m",
     "energy per metre E x 700 kJ/m (the motor work per metre driven), the mean over the headings"},
    {"accel", "acceleration m/s2 worst over headings", "m/s2",
     "the largest acceleration at the seat A x 100 m/s2 in a 1 s window, the largest over the "
     "headings"},
};

typedef struct {
    raster_georef geo;
    int nbands;
    float *bands;
    char **names;
    int nh;                     /* headings at the chosen speed */
    double speed;
    const float *L[MAX_HEADINGS], *E[MAX_HEADINGS], *A[MAX_HEADINGS];
} summary_src;

static void usage(FILE *f)
{
    fprintf(f,
            "usage: trav maps summary MAPS.tif -o PREFIX [--speed V] [--good L] [--impassable L]\n"
            "\n"
            "One-band GeoTIFF layers of the maps of `trav sweep`, for GIS (QGIS, ArcGIS),\n"
            "each with a QGIS style PREFIX_<layer>.qml that QGIS applies when it opens\n"
            "PREFIX_<layer>.tif:\n"
            "  l_worst  L, the smallest over the headings (0 = stuck, 1 = full speed)\n"
            "  l_mean   L, the mean over the headings\n"
            "  cost     the paper's cost per metre E~/L~ + A, the mean over the headings\n"
            "  class    trafficability: 1 good (L >= --good in every heading), 3 impassable\n"
            "           (L < --impassable in every heading), 2 difficult (otherwise)\n"
            "  energy   energy per metre in kJ/m (E x 700), the mean over the headings\n"
            "  accel    acceleration in m/s2 (A x 100), the largest over the headings\n"
            "Headings without data at a point (the patch leaves the terrain) are left out\n"
            "there; a point without any is nodata (NaN).\n"
            "\n"
            "options:\n"
            "  -o, --output PREFIX  output names PREFIX_<layer>.tif and .qml\n"
            "  --speed V            which speed's maps (default: the first in the file)\n"
            "  --good L             class 'good' threshold (default 0.8)\n"
            "  --impassable L       class 'impassable' threshold (default 0.3)\n"
            "  -h, --help           this text\n");
}

static void src_free(summary_src *s) { raster_free_all(s->nbands, s->bands, s->names); }

/* The L, E, A bands of one speed (the first, or want_speed), by heading. */
static int src_load(const char *path, double want_speed, summary_src *s)
{
    trav_error err;
    memset(s, 0, sizeof *s);
    if (raster_read_all(path, &s->geo, &s->nbands, &s->bands, &s->names, &err) != TRAV_OK)
        return cli_error("%s", err.msg);
    const size_t n = (size_t)s->geo.grid.nx * (size_t)s->geo.grid.ny;
    double speeds[64];
    int ns = 0;
    s->speed = NAN;
    double head[MAX_HEADINGS];
    for (int b = 0; b < s->nbands; b++) {
        maps_band mb;
        if (!maps_band_parse(s->names[b], &mb) || mb.is_std) continue;
        int seen = 0;
        for (int k = 0; k < ns; k++) seen |= fabs(speeds[k] - mb.speed_mps) < 0.0051;
        if (!seen && ns < 64) speeds[ns++] = mb.speed_mps;
        if (isnan(s->speed) && (isnan(want_speed) || fabs(mb.speed_mps - want_speed) < 0.0051))
            s->speed = mb.speed_mps;
        if (isnan(s->speed) || fabs(mb.speed_mps - s->speed) >= 0.0051) continue;
        int h = 0;
        while (h < s->nh && fabs(head[h] - mb.heading_deg) > 1e-6) h++;
        if (h == s->nh) {
            if (s->nh == MAX_HEADINGS) {
                src_free(s);
                return cli_error("%s: more than %d headings", path, MAX_HEADINGS);
            }
            head[s->nh++] = mb.heading_deg;
        }
        const float *v = s->bands + (size_t)b * n;
        if (mb.measure == 'L') s->L[h] = v;
        else if (mb.measure == 'E') s->E[h] = v;
        else s->A[h] = v;
    }
    if (!ns) {
        src_free(s);
        return cli_error("%s: no bands described as 'L|E|A h=<deg>deg v=<speed>'; is it a map "
                         "from `trav sweep`?", path);
    }
    if (isnan(s->speed)) {
        char list[512] = "";
        size_t u = 0;
        for (int k = 0; k < ns && u < sizeof list; k++)
            u += (size_t)snprintf(list + u, sizeof list - u, "%s%.2f", k ? ", " : "", speeds[k]);
        double w = want_speed;
        src_free(s);
        return cli_error("%s: no maps at --speed %.2f m/s (the file has %s m/s)", path, w, list);
    }
    for (int h = 0; h < s->nh; h++)
        if (!s->L[h] || !s->E[h] || !s->A[h]) {
            double hd = head[h];
            src_free(s);
            return cli_error("%s: heading %g deg at %.2f m/s lacks one of its L, E, A bands",
                             path, hd, s->speed);
        }
    return CLI_OK;
}

/* The six layers at point k. */
static void summarise(const summary_src *s, size_t k, double good, double bad, float out[N_LAYERS])
{
    double lmin = INFINITY, lmax = -INFINITY, lsum = 0, csum = 0, esum = 0, amax = -INFINITY;
    int n = 0;
    for (int h = 0; h < s->nh; h++) {
        double L = s->L[h][k], E = s->E[h][k], A = s->A[h][k];
        if (!isfinite(L) || !isfinite(E) || !isfinite(A)) continue;
        double Lc = fmin(fmax(L, CLIP), 1.0), Ec = fmin(fmax(E, CLIP), 1.0);
        lmin = fmin(lmin, L);
        lmax = fmax(lmax, L);
        lsum += L;
        csum += Ec / Lc + A;
        esum += E;
        amax = fmax(amax, A);
        n++;
    }
    if (!n) {
        for (int l = 0; l < N_LAYERS; l++) out[l] = NAN;
        return;
    }
    out[LY_L_WORST] = (float)lmin;
    out[LY_L_MEAN] = (float)(lsum / n);
    out[LY_COST] = (float)(csum / n);
    out[LY_CLASS] = (float)(lmin >= good ? CLASS_GOOD : lmax < bad ? CLASS_IMPASSABLE : CLASS_DIFFICULT);
    out[LY_ENERGY] = (float)(esum / n * E0_KJ_PER_M);
    out[LY_ACCEL] = (float)(amax * A0_M_S2);
}

/* ---- QGIS styles ---- */

static void qml_head(FILE *f)
{
    fprintf(f, "<!DOCTYPE qgis PUBLIC 'http://mrcc.com/qgis.dtd' 'SYSTEM'>\n"
               "<qgis version=\"3.22.0\" styleCategories=\"AllStyleCategories\">\n  <pipe>\n");
}

static void qml_tail(FILE *f)
{
    fprintf(f, "    <brightnesscontrast brightness=\"0\" contrast=\"0\"/>\n"
               "    <huesaturation saturation=\"0\" colorizeOn=\"0\" grayscaleMode=\"0\"/>\n"
               "    <rasterresampler maxOversampling=\"2\"/>\n  </pipe>\n"
               "  <blendMode>0</blendMode>\n</qgis>\n");
}

typedef struct { double value; const char *color, *label; } ramp_stop;

static void qml_ramp(FILE *f, const ramp_stop *st, int n)
{
    double lo = st[0].value, hi = st[n - 1].value;
    fprintf(f, "    <rasterrenderer type=\"singlebandpseudocolor\" band=\"1\" opacity=\"1\" "
               "alphaBand=\"-1\" classificationMin=\"%g\" classificationMax=\"%g\">\n"
               "      <rastershader>\n"
               "        <colorrampshader colorRampType=\"INTERPOLATED\" classificationMode=\"1\" "
               "clip=\"0\" minimumValue=\"%g\" maximumValue=\"%g\">\n", lo, hi, lo, hi);
    for (int k = 0; k < n; k++)
        fprintf(f, "          <item alpha=\"255\" value=\"%g\" label=\"%s\" color=\"%s\"/>\n",
                st[k].value, st[k].label, st[k].color);
    fprintf(f, "        </colorrampshader>\n      </rastershader>\n    </rasterrenderer>\n");
}

static void qml_classes(FILE *f, double good, double bad)
{
    fprintf(f, "    <rasterrenderer type=\"paletted\" band=\"1\" opacity=\"1\" alphaBand=\"-1\">\n"
               "      <colorPalette>\n"
               "        <paletteEntry value=\"1\" color=\"#1a9641\" alpha=\"255\" "
               "label=\"good (L &gt;= %g in every heading)\"/>\n"
               "        <paletteEntry value=\"2\" color=\"#fdae61\" alpha=\"255\" "
               "label=\"difficult\"/>\n"
               "        <paletteEntry value=\"3\" color=\"#d7191c\" alpha=\"255\" "
               "label=\"impassable (L &lt; %g in every heading)\"/>\n"
               "      </colorPalette>\n    </rasterrenderer>\n", good, bad);
}

static int write_qml(const char *path, int layer, double good, double bad)
{
    static const ramp_stop l_ramp[] = {{0.0, "#d7191c", "0 stuck"}, {0.5, "#fdae61", "0.5"},
                                       {0.8, "#a6d96a", "0.8"}, {1.0, "#1a9641", "1 full speed"}};
    static const ramp_stop c_ramp[] = {{0.1, "#1a9641", "0.1 easy"}, {1.0, "#a6d96a", "1"},
                                       {3.0, "#fdae61", "3"}, {11.0, "#d7191c", "11 hardest"}};
    static const ramp_stop e_ramp[] = {{0.0, "#ffffcc", "0 kJ/m"}, {50.0, "#fd8d3c", "50"},
                                       {150.0, "#bd0026", "150"}, {700.0, "#49006a", "700 kJ/m"}};
    static const ramp_stop a_ramp[] = {{0.0, "#f7fcf5", "0 m/s2"}, {10.0, "#74c476", "10"},
                                       {30.0, "#238b45", "30"}, {100.0, "#00441b", "100 m/s2"}};
    cli_out o;
    if (cli_out_open(&o, path) != CLI_OK) return CLI_FAIL;
    qml_head(o.f);
    switch (layer) {
    case LY_CLASS: qml_classes(o.f, good, bad); break;
    case LY_COST: qml_ramp(o.f, c_ramp, 4); break;
    case LY_ENERGY: qml_ramp(o.f, e_ramp, 4); break;
    case LY_ACCEL: qml_ramp(o.f, a_ramp, 4); break;
    default: qml_ramp(o.f, l_ramp, 4); break;
    }
    qml_tail(o.f);
    return cli_out_close(&o, 1);
}

/* ---- the layers' files ---- */

static int write_layer(const char *prefix, int layer, const summary_src *s, const float *v,
                       const char *maps_path, const char *sha, double good, double bad)
{
    char tif[4200], qml[4200], desc[128], kv[6][600];
    snprintf(tif, sizeof tif, "%s_%s.tif", prefix, LAYERS[layer].suffix);
    snprintf(qml, sizeof qml, "%s_%s.qml", prefix, LAYERS[layer].suffix);
    snprintf(desc, sizeof desc, "%s v=%.2f", LAYERS[layer].desc, s->speed);
    snprintf(kv[0], sizeof kv[0], "TRAV_PRODUCT=traversability summary layer (trav maps summary)");
    snprintf(kv[1], sizeof kv[1], "TRAV_SUMMARY_LAYER=%s: %s", LAYERS[layer].suffix,
             LAYERS[layer].what);
    snprintf(kv[2], sizeof kv[2], "TRAV_SUMMARY_OF=%s", maps_path);
    snprintf(kv[3], sizeof kv[3], "TRAV_SUMMARY_OF_SHA256=%s", sha);
    snprintf(kv[4], sizeof kv[4], "TRAV_SPEED_MPS=%.17g", s->speed);
    snprintf(kv[5], sizeof kv[5], "TRAV_CLASS_THRESHOLDS=good %g, impassable %g", good, bad);
    const char *prov[] = {kv[0], kv[1], kv[2], kv[3], kv[4], kv[5], NULL};
    const char *descs[] = {desc};
    const char *units[] = {LAYERS[layer].unit};
    raster_dst_opts o = {0, 0, NULL, NULL, prov, 0, NULL, NULL, units};
    trav_error err;
    if (raster_write_ex(tif, &s->geo, 1, v, descs, 1, NAN, &o, &err) != TRAV_OK)
        return cli_error("%s", err.msg);
    return write_qml(qml, layer, good, bad);
}

/* The command line of `trav maps summary`. */
typedef struct {
    const char *out;
    double speed, good, bad;
} summary_opts;

static void print_help(void) { usage(stdout); }

#define CLI_OPTS_OF summary_opts
static const cli_opt SUMMARY_OPTS[] = {
    {CLI_STRING("output", 'o', out, "PREFIX", NULL)},
    {CLI_DOUBLE("speed", 0, speed, 0.001, 20, "V", NULL)},
    {CLI_DOUBLE("good", 0, good, 0, 1, "L", NULL)},
    {CLI_DOUBLE("impassable", 0, bad, 0, 1, "L", NULL)},
    {CLI_HELP('h')},
    {CLI_END},
};
#undef CLI_OPTS_OF

static int summary(int argc, char **argv)
{
    static const cli_cmd cmd = {"maps summary", NULL, SUMMARY_OPTS, print_help, 0};
    summary_opts o = {NULL, NAN, 0.8, 0.3};
    int rc = cli_opts_parse(&cmd, argc, argv, &o);
    if (rc)
        return rc < 0 ? CLI_OK : rc;
    const char *out = o.out;
    const double speed = o.speed, good = o.good, bad = o.bad;
    if (optind >= argc) return cli_usage_error("maps summary", "missing the maps (MAPS.tif)");
    const char *maps = argv[optind++];
    if (optind < argc)
        return cli_usage_error("maps summary", "unexpected argument '%s'", argv[optind]);
    if (!out) return cli_usage_error("maps summary", "missing -o PREFIX");
    if (!(bad <= good))
        return cli_usage_error("maps summary", "--impassable %g must not exceed --good %g", bad,
                               good);
    char prefix[4096];
    snprintf(prefix, sizeof prefix, "%s", out);
    size_t pl = strlen(prefix);
    if (pl > 4 && !strcmp(prefix + pl - 4, ".tif")) prefix[pl - 4] = '\0';
    for (int l = 0; l < N_LAYERS; l++) {
        char name[4200];
        snprintf(name, sizeof name, "%s_%s.tif", prefix, LAYERS[l].suffix);
        if (cli_check_output("-o", name, &maps, 1) != CLI_OK) return CLI_FAIL;
    }
    char sha[65] = "";
    if (raster_file_sha256(maps, sha)) return cli_error("%s: cannot read it to hash it", maps);
    summary_src s;
    if (src_load(maps, speed, &s)) return CLI_FAIL;
    const size_t n = (size_t)s.geo.grid.nx * (size_t)s.geo.grid.ny;
    float *v = malloc((size_t)N_LAYERS * n * sizeof *v);
    if (!v) {
        src_free(&s);
        return cli_error("out of memory for %zu summary values", (size_t)N_LAYERS * n);
    }
    for (size_t k = 0; k < n; k++) {
        float px[N_LAYERS];
        summarise(&s, k, good, bad, px);
        for (int l = 0; l < N_LAYERS; l++) v[(size_t)l * n + k] = px[l];
    }
    rc = CLI_OK;
    for (int l = 0; l < N_LAYERS && rc == CLI_OK; l++)
        rc = write_layer(prefix, l, &s, v + (size_t)l * n, maps, sha, good, bad);
    if (rc == CLI_OK)
        fprintf(stderr, "trav maps summary: %d layers of %d headings at %.2f m/s -> %s_*.tif "
                        "(+ .qml styles)\n", N_LAYERS, s.nh, s.speed, prefix);
    free(v);
    src_free(&s);
    return rc;
}

int cmd_maps(int argc, char **argv)
{
    if (argc < 2 || !strcmp(argv[1], "-h") || !strcmp(argv[1], "--help")) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? CLI_USAGE : CLI_OK;
    }
    if (!strcmp(argv[1], "summary")) return summary(argc - 1, argv + 1);
    return cli_usage_error("maps", "unknown subcommand '%s' (summary)", argv[1]);
}
