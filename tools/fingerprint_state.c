/* The shipped weights' physics fingerprint against this simulator's
 * (docs/validation.md, Fingerprint): current, stale, or stale with their
 * regeneration recorded in REGENERATING next to the weights. */
#include "cli.h"
#include "fingerprint_state.h"

#include <trav/sim.h>
#include <trav/validate.h>
#include <trav/vehicle.h>

#include <stdio.h>
#include <string.h>

/* "key=value" of a small text file, the value without its newline */
static int read_key(const char *path, const char *key, char *out, size_t n)
{
    FILE *f = fopen(path, "r");
    if (!f) return 0;
    char line[1024];
    size_t kl = strlen(key);
    int found = 0;
    while (!found && fgets(line, sizeof line, f)) {
        if (strncmp(line, key, kl) == 0 && line[kl] == '=') {
            char *v = line + kl + 1;
            v[strcspn(v, "\r\n")] = 0;
            snprintf(out, n, "%s", v);
            found = 1;
        }
    }
    fclose(f);
    return found;
}

fp_state fingerprint_state(const char *weights_path, const char *weights_fp,
                           char current[TRAV_SIM_FINGERPRINT_LEN + 1], char *note, size_t n)
{
    current[0] = 0;
    note[0] = 0;
    if (!trav_has_feature("bullet")) {
        snprintf(note, n, "this build has no simulator (WITH_BULLET=0): not compared");
        return FP_NO_SIM;
    }
    trav_vehicle v;
    trav_vehicle_default(&v);
    trav_sim_params sp = trav_sim_params_default();
    trav_error err;
    if (trav_sim_fingerprint(&v, &sp, current, NULL, 0, &err)) {
        snprintf(note, n, "the simulator's fingerprint failed: %s", err.msg);
        return FP_NO_SIM;
    }
    if (weights_fp && strcmp(weights_fp, current) == 0) {
        snprintf(note, n, "current: made with this simulator");
        return FP_CURRENT;
    }
    /* REGENERATING in the weights' directory names the new fingerprint */
    char dir[4096], rec[4200], fp[64], why[600];
    snprintf(dir, sizeof dir, "%s", weights_path);
    char *slash = strrchr(dir, '/');
    if (slash)
        slash[1] = 0;
    else
        snprintf(dir, sizeof dir, "./");
    snprintf(rec, sizeof rec, "%sREGENERATING", dir);
    if (read_key(rec, "fingerprint", fp, sizeof fp) && strcmp(fp, current) == 0) {
        if (!read_key(rec, "why", why, sizeof why)) snprintf(why, sizeof why, "(no reason given)");
        snprintf(note, n, "STALE, regeneration under way (%s): %s", rec, why);
        return FP_REGENERATING;
    }
    snprintf(note, n,
             "STALE: made with another simulator; retrain them (docs/validation.md, Fingerprint) "
             "or record their regeneration in %s (fingerprint=%s)",
             rec, current);
    return FP_STALE;
}
