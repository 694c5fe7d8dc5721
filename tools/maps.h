/* The band contract of traversability maps (docs/maps.md): what `trav sweep`
 * and `trav sim truth` write and what plan, compare and render read.  One
 * band = one measure at one heading and one target speed, described as
 *     "<measure> h=<heading>deg v=<speed>"      e.g. "L h=45deg v=1.30"
 * measure: L, E, A, or their standard deviation L_std, E_std, A_std (an
 * ensemble sweep, --uncertainty; trav sim truth --repeats); heading in degrees (0 = east, counter-
 * clockwise; %g after rounding to 1e-6: 6 significant digits); speed in m/s
 * (%.2f).  Readers match headings to 1e-3 deg and speeds to 0.005 m/s. */
#ifndef TRAV_TOOLS_MAPS_H
#define TRAV_TOOLS_MAPS_H

#include <stddef.h>

typedef struct maps_band {
    char measure;        /* 'L', 'E' or 'A' */
    int is_std;          /* 1: the "_std" band of that measure */
    double heading_deg;  /* as written (not reduced modulo 360) */
    double speed_mps;    /* > 0 */
} maps_band;

/* Write the description of a band into out[n] (n >= 48 always suffices).
 * Returns the length, or -1 when the measure is not L, E or A. */
int maps_band_format(char *out, size_t n, char measure, int is_std, double heading_deg,
                     double speed_mps);

/* Parse a band description.  1 when it is a maps band (the measure is the
 * first word exactly, heading and speed finite, |heading| <= 36000 deg,
 * speed > 0; the "deg" unit may be left out), else 0 (other bands, e.g. a terrain's, are not an error). */
int maps_band_parse(const char *desc, maps_band *out);

/* Index of measure letter in "LEA" (0, 1, 2), -1 otherwise. */
int maps_measure_index(char measure);

#endif
