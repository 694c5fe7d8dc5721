/* Band descriptions of traversability maps: one writer and one parser for
 * every command (tools/maps.h, docs/maps.md). */
#include "maps.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int maps_measure_index(char m)
{
    return m == 'L' ? 0 : m == 'E' ? 1 : m == 'A' ? 2 : -1;
}

int maps_band_format(char *out, size_t n, char measure, int is_std, double heading_deg,
                     double speed_mps)
{
    if (maps_measure_index(measure) < 0)
        return -1;
    /* heading rounded to 1e-6 deg first (so that k * 360 / n prints the same on
     * every machine), then printed %g: 6 significant digits */
    return snprintf(out, n, "%c%s h=%gdeg v=%.2f", measure, is_std ? "_std" : "",
                    round(heading_deg * 1e6) / 1e6, speed_mps);
}

/* strtod of "<number>[suffix]" at p: the number, and the end after it. */
static int number_then(const char *p, const char *suffix, double *v, const char **end)
{
    char *e;
    *v = strtod(p, &e);
    if (e == p || !isfinite(*v))
        return 0;
    size_t k = strlen(suffix);
    if (k && !strncmp(e, suffix, k))
        e += k; /* the unit is optional: "h=45" reads as "h=45deg" */
    *end = e;
    return 1;
}

int maps_band_parse(const char *d, maps_band *out)
{
    if (!d)
        return 0;
    while (*d == ' ')
        d++;
    if (maps_measure_index(d[0]) < 0)
        return 0;
    maps_band b = {d[0], 0, 0, 0};
    const char *p = d + 1;
    if (!strncmp(p, "_std", 4)) {
        b.is_std = 1;
        p += 4;
    }
    if (strncmp(p, " h=", 3) != 0)
        return 0;
    const char *e;
    if (!number_then(p + 3, "deg", &b.heading_deg, &e) || fabs(b.heading_deg) > 36000)
        return 0;
    while (*e == ' ')
        e++;
    if (strncmp(e, "v=", 2) != 0 || !number_then(e + 2, "", &b.speed_mps, &e) || !(b.speed_mps > 0))
        return 0;
    while (*e == ' ')
        e++;
    if (*e)
        return 0; /* trailing words: not one of ours */
    *out = b;
    return 1;
}
