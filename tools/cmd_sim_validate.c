/* trav sim validate: the physics validation suite (placeholder until the suite lands). */
#include <stdio.h>
#include "cli.h"

int cmd_sim_validate(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return cli_error("sim validate: not built yet");
}
