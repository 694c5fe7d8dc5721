/* trav-render - the pictures of `trav render` (tools/cmd_render.c) as a
 * program of their own, so that only drawing loads the pictures library,
 * OSMesa and LLVM (issue 26): `trav render ARGS` runs `trav-render ARGS`
 * from the directory of the trav that was called (tools/trav.c), and
 * `trav-render ARGS` is the same command run directly. */
#include "cli.h"

int main(int argc, char **argv)
{
    char name[] = "render"; /* as trav passes it: argv[0] is the command's name */
    argv[0] = name;
    return cmd_render(argc, argv);
}
