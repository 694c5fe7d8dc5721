/* The weights' physics fingerprint against this simulator's (tools/fingerprint_state.c). */
#ifndef TRAV_TOOLS_FINGERPRINT_STATE_H
#define TRAV_TOOLS_FINGERPRINT_STATE_H

#include <stddef.h>
#include <trav/validate.h>

typedef enum {
    FP_CURRENT = 0,      /* the weights carry this simulator's fingerprint */
    FP_REGENERATING = 1, /* they do not, and REGENERATING next to them names this one */
    FP_STALE = 2,        /* they do not, and nothing records their regeneration */
    FP_NO_SIM = 3        /* no simulator in this build (or it failed): not compared */
} fp_state;

/* weights_fp: the weights' sim.fingerprint (NULL when they have none);
 * current receives this simulator's; note a line for the user. */
fp_state fingerprint_state(const char *weights_path, const char *weights_fp,
                           char current[TRAV_SIM_FINGERPRINT_LEN + 1], char *note, size_t n);

#endif
