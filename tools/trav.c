/* trav - the libtrav command-line program: `trav <command> [args]`.
 * Each command lives in its own tools/cmd_<name>.c.  `trav render` runs the
 * program trav-render beside this one (tools/trav_render.c), so that no
 * other command loads the pictures library, OSMesa or LLVM. */
#include "cli.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* `trav render ARGS`: exec DIR/trav-render ARGS, DIR the directory of the
 * running trav (/proc/self/exe: also a trav called through a symlink or
 * PATH); returns only when it cannot. */
static int render_exec(int argc, char **argv)
{
    (void)argc;
    char exe[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0 || (size_t)n >= sizeof exe - 16)
        return cli_error("render: cannot find the running trav (/proc/self/exe: %s)",
                         n < 0 ? strerror(errno) : "path too long");
    exe[n] = '\0';
    char *slash = strrchr(exe, '/');
    if (!slash) return cli_error("render: cannot find the running trav's directory");
    strcpy(slash + 1, "trav-render");
    char prog[] = "trav-render";
    argv[0] = prog;
    execv(exe, argv);
    return cli_error("render: cannot run %s: %s (`trav render` draws with the program "
                     "trav-render, built and installed beside trav: run make, or make install)",
                     exe, strerror(errno));
}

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
    {"render", render_exec, "pictures: 2D map PNGs with colour bars, hillshades, 3D renders"},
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
#ifdef TRAV_WITH_OSMESA
               " osmesa" /* trav-render's 3-D renders (trav_render_has_feature) */
#else
               ""
#endif
    );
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
