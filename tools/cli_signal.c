/* SIGINT / SIGTERM for the long-running subcommands (sweep, sim): the handler
 * only records the signal; the work polls cli_stop through its progress
 * callback and stops cleanly (temporary outputs removed, datasets flushed).
 * SA_RESETHAND: a second Ctrl-C kills at once. */
#include "cli.h"

#include <signal.h>
#include <string.h>

volatile sig_atomic_t cli_stop;

static void on_signal(int sig) { cli_stop = sig; }

void cli_signals_install(struct sigaction old[2])
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    cli_stop = 0;
    sigaction(SIGINT, &sa, old ? &old[0] : NULL);
    sigaction(SIGTERM, &sa, old ? &old[1] : NULL);
}

void cli_signals_restore(const struct sigaction old[2])
{
    sigaction(SIGINT, &old[0], NULL);
    sigaction(SIGTERM, &old[1], NULL);
}

int cli_stop_requested(void) { return cli_stop != 0; }
