/* trav - the libtrav command-line program: `trav <command> [args]`.
 * Each command lives in its own tools/cmd_<name>.c. */
#include "cli.h"

#include <trav_render.h>

#include <stdio.h>
#include <string.h>

typedef struct {
    const char *name;
    int (*fn)(int argc, char **argv);
    const char *summary;
} command;

static const command commands[] = {
    {"terrain", cmd_terrain, "make terrains: procedural, synthetic (flat, incline, hill, ditch, step), resample"},
    {"sim", cmd_sim, "simulate the forwarder: collect datasets, ground-truth maps, drive a path"},
    {"dataset", cmd_dataset, "inspect simulation datasets (.trd)"},
    {"sweep", cmd_sweep, "traversability maps: run the network over a terrain"},
    {"maps", cmd_maps, "GIS summary layers of the maps (worst L, cost, classes, kJ/m, m/s2) with QGIS styles"},
    {"plan", cmd_plan, "optimal paths on traversability maps"},
    {"compare", cmd_compare, "predicted maps against ground truth: errors per measure"},
    {"render", cmd_render, "pictures: 2D map PNGs with colour bars, hillshades, 3D renders"},
};
#define N_COMMANDS (sizeof commands / sizeof commands[0])

static void usage(FILE *f)
{
    fprintf(f, "usage: trav <command> [options]   (trav <command> --help for details)\n\ncommands:\n");
    for (size_t k = 0; k < N_COMMANDS; k++)
        if (commands[k].fn)
            fprintf(f, "  %-10s %s\n", commands[k].name, commands[k].summary);
    fprintf(f, "  %-10s %s\n", "version", "print the version");
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return CLI_USAGE;
    }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "-h") || !strcmp(cmd, "--help") || !strcmp(cmd, "help")) {
        usage(stdout);
        return CLI_OK;
    }
    if (!strcmp(cmd, "version") || !strcmp(cmd, "--version")) {
        printf("trav %s (libtrav %s)\n", TRAV_VERSION_STRING, trav_version());
        /* what this build can do (tests and scripts read this line) */
        printf("features:%s%s%s\n", trav_has_feature("bullet") ? " bullet" : "",
               trav_has_feature("openmp") ? " openmp" : "",
               trav_render_has_feature("osmesa") ? " osmesa" : "");
        return CLI_OK;
    }
    for (size_t k = 0; k < N_COMMANDS; k++)
        if (!strcmp(cmd, commands[k].name)) {
            if (!commands[k].fn) {
                fprintf(stderr, "trav: error: command '%s' is not part of this build\n", cmd);
                return CLI_USAGE;
            }
            return commands[k].fn(argc - 1, argv + 1);
        }
    fprintf(stderr, "trav: error: unknown command '%s'\n", cmd);
    usage(stderr);
    return CLI_USAGE;
}
