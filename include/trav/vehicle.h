/*
 * trav/vehicle.h - the vehicle description: an 8-wheel bogie forwarder.
 *
 * Everything the simulation needs to know about the vehicle (masses,
 * inertias, geometry, tyres, friction, motors, contact points, accelerometer
 * placement, load) lives in one plain struct that is read from a documented
 * text file (vehicles/forwarder.ini), so another vehicle or a loaded forwarder
 * needs no code change.  trav_vehicle_default() is the built-in forwarder
 * (the paper's: 9.3 m, 16,950 kg unloaded, wheel radius 0.675 m, Komatsu
 * 845-like geometry but 0.6 m wider); docs/vehicle.md explains every number.
 *
 * Vehicle frame (used by every position below): x forward, y left, z up, the
 * origin on the ground directly below the waist (articulation) joint when the
 * vehicle stands on flat ground with undeflected tyres.  The front frame
 * carries the front bogie pair, the rear frame the rear pair; bogie i sits on
 * side y = +track/2 (left) or -track/2 (right) and pivots about a transverse
 * axis through (bogie_x, +-track/2, bogie_pivot_z); its two wheels sit at
 * bogie_x +- bogie_spacing/2 at axle height wheel_radius.
 *
 * File format (INI): `key = value` lines, `#` or `;` comments, optional
 * `[section]` headers that prefix the keys ("[front_frame]" + "mass_kg" is
 * the key "front_frame.mass_kg").  Vectors are comma-separated; contact
 * spheres are `x, y, z, r` groups separated by `;`.  Keys that a file does not
 * set keep the built-in value.  Unknown keys, missing values, unparsable or
 * non-finite numbers, and out-of-range values (a negative mass, say) are
 * errors whose message names the file, the line and the key.
 *
 * Example:
 *   trav_vehicle v;
 *   trav_error err;
 *   if (trav_vehicle_load("vehicles/forwarder.ini", &v, &err)) { puts(err.msg); ... }
 *   printf("%.0f kg\n", trav_vehicle_mass(&v));
 *
 * Thread safety: all functions are reentrant; the struct is plain data.
 */
#ifndef TRAV_VEHICLE_H
#define TRAV_VEHICLE_H

#include "common.h"
#include "error.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TRAV_VEHICLE_MAX_SPHERES 24
#define TRAV_VEHICLE_NAME_MAX 64
#define TRAV_VEHICLE_WHEELS 8

/* A contact sphere: centre in the body's frame axes (metres, vehicle-frame
 * orientation, origin as documented per list) and radius. */
typedef struct trav_vehicle_sphere {
    double x_m, y_m, z_m, r_m;
} trav_vehicle_sphere;

typedef struct trav_vehicle {
    char name[TRAV_VEHICLE_NAME_MAX];

    /* [geometry] */
    double length_m;            /* overall length (informational, checked > 0) */
    double waist_z_m;           /* height of the articulation joint */
    double track_m;             /* distance between left and right wheel centres */
    double front_bogie_x_m;     /* front bogie pivots, x (> 0) */
    double rear_bogie_x_m;      /* rear bogie pivots, x (< 0) */
    double bogie_spacing_m;     /* axle distance within a bogie */
    double bogie_pivot_z_m;     /* pivot height */
    double bogie_pitch_limit_rad; /* +- swing of a bogie relative to its frame */
    double waist_roll_limit_rad;  /* +- relative roll of the frames */
    double waist_yaw_limit_rad;   /* +- articulation (steering) angle */

    /* [front_frame], [rear_frame]: mass, centre of mass, inertia box */
    double front_mass_kg, rear_mass_kg;
    double front_com_m[3], rear_com_m[3];
    double front_box_m[3], rear_box_m[3]; /* full extents of the box whose
                                             inertia approximates the frame's */
    /* [load]: extra mass on the rear frame (0 = unloaded) */
    double load_mass_kg;
    double load_com_m[3];
    double load_box_m[3];

    /* [bogie] */
    double bogie_mass_kg;
    double bogie_box_m[3];      /* inertia box, centred on the pivot */

    /* [wheel] */
    double wheel_radius_m;
    double tyre_width_m;
    double wheel_mass_kg;
    double wheel_spin_inertia_kgm2; /* about the axle */
    double tyre_friction;       /* Coulomb coefficient tyre/ground */
    double tyre_stiffness_n_per_m;  /* radial, per tyre */
    double tyre_damping_ns_per_m;   /* radial, per tyre */
    int tyre_slices;            /* contact slices across the width (>= 2, edges included) */
    int tyre_rays;              /* rays per slice over the contact arc (>= 5) */
    double tyre_arc_rad;        /* half angle of the contact arc around "down" */

    /* [motor] */
    double motor_torque_max_nm; /* +- per wheel */
    double steer_torque_max_nm; /* waist steering actuator */
    double steer_rate_max_rad_s;

    /* [chassis]: the frames' flat undersides (belly plates) and contact
     * spheres (bumpers, bogie beams) */
    double chassis_friction;
    double chassis_stiffness_n_per_m; /* per sphere or plate sample point */
    double chassis_damping_ns_per_m;  /* per sphere or plate sample point */
    /* A frame's underside as a flat plate (the bottom of a box): x from
     * [0] to [1] (vehicle frame, either order), y within +-[2], at height
     * [3]; contacts at sample points at most belly_spacing_m apart along x,
     * three lines across (y = -[2], 0, +[2]).  Half width 0 = no plate. */
    double front_belly_m[4], rear_belly_m[4];
    double belly_spacing_m;
    int n_front_spheres, n_rear_spheres, n_bogie_spheres;
    trav_vehicle_sphere front_spheres[TRAV_VEHICLE_MAX_SPHERES]; /* vehicle frame */
    trav_vehicle_sphere rear_spheres[TRAV_VEHICLE_MAX_SPHERES];  /* vehicle frame */
    trav_vehicle_sphere bogie_spheres[TRAV_VEHICLE_MAX_SPHERES]; /* relative to the
                                      pivot of a left bogie; mirrored (y -> -y) for
                                      right bogies */

    /* [accelerometer]: offset from the rear frame's centre of mass */
    double accel_offset_m[3];
} trav_vehicle;

/* The built-in forwarder (identical to vehicles/forwarder.ini). */
TRAV_API void trav_vehicle_default(trav_vehicle *out);

/* Parse INI text over the built-in defaults.  `source` names the text in
 * messages (a file name; NULL = "<string>").  Errors: TRAV_E_FORMAT (syntax,
 * unknown key, missing value, bad number; message "file:line: ..."; no key at
 * all: an empty text is no vehicle), TRAV_E_INVALID (a value out of range, or
 * an inconsistent vehicle). */
TRAV_API trav_status trav_vehicle_parse(const char *text, const char *source,
                                        trav_vehicle *out, trav_error *err);

/* Read and parse a file.  TRAV_E_IO when it cannot be read. */
TRAV_API trav_status trav_vehicle_load(const char *path, trav_vehicle *out,
                                       trav_error *err);

/* Validate ranges and consistency (positive masses and sizes, limits,
 * wheels that do not overlap, ...).  TRAV_E_INVALID naming the key. */
TRAV_API trav_status trav_vehicle_check(const trav_vehicle *v, trav_error *err);

/* Total mass: frames + load + 4 bogies + 8 wheels (kg). */
TRAV_API double trav_vehicle_mass(const trav_vehicle *v);

/* Turning radius of the articulation joint's path at full steering lock
 * (waist_yaw_limit), from the articulated-steering kinematics with each
 * frame's bogie pivots as its axle: the instantaneous centre lies on both
 * axle lines, r_front = (a cos g + b) / sin g with a = front_bogie_x,
 * b = -rear_bogie_x, g the lock angle, and the joint runs on
 * sqrt(r_front^2 + a^2).  TRAV_E_INVALID when the lock angle is 0 (the
 * vehicle cannot turn) or the geometry is not that of an articulated
 * vehicle.  The planner's heading-aware mode uses it (trav plan --vehicle). */
TRAV_API trav_status trav_vehicle_turn_radius(const trav_vehicle *v, double *radius_m);

/* The energy a route's turns cost this vehicle beyond straight driving, J per
 * radian of heading change (the route energy's turning term: trav/plan.h,
 * trav_plan_params.turn_j_per_rad).  The built-in forwarder's is measured:
 * TRAV_VEHICLE_TURN_J_PER_RAD, routes planned and driven on procedural
 * calibration terrains that neither the network nor the route benchmark
 * uses (scripts/measure_turn_energy.py --terrains; docs/planning.md, "The
 * turns' energy"; on level ground alone a turn costs twice that); another
 * vehicle's is
 * that scaled by Coulomb's bound on the scrub, mu m g (d + w/2) (d half the
 * bogie spacing, w the tyre width), over the built-in one's.  TRAV_E_INVALID
 * for a NULL argument or a vehicle whose bound is not positive. */
#define TRAV_VEHICLE_TURN_J_PER_RAD 31e3
TRAV_API trav_status trav_vehicle_turn_energy(const trav_vehicle *v, double *j_per_rad);

/* Canonical INI text of the description (every key, sections, full
 * precision), NUL-terminated, into buf[buflen]; *needed (if non-NULL)
 * receives the length without the NUL.  TRAV_E_BUFSIZE when buflen <=
 * needed (call with buf = NULL, buflen = 0 to query).  Parsing the text gives
 * back the same struct. */
TRAV_API trav_status trav_vehicle_to_ini(const trav_vehicle *v, char *buf, size_t buflen,
                                         size_t *needed);

/* CRC-32 of the canonical text: identifies the vehicle in dataset headers. */
TRAV_API uint32_t trav_vehicle_crc32(const trav_vehicle *v);

#ifdef __cplusplus
}
#endif
#endif /* TRAV_VEHICLE_H */
