/* The vehicle description: defaults, INI parser, validation, canonical text.
 * The key table below is the single source of truth for the file format, the
 * canonical writer and the range checks. */
#include "trav/vehicle.h"
#include "internal.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <zlib.h>

#define DEG (3.14159265358979323846 / 180.0)

typedef enum { K_DBL, K_DEG, K_INT, K_VEC3, K_STR, K_SPHERES, K_PLATE } key_type;

typedef struct {
    const char *key;   /* "section.name" or "name" */
    key_type type;
    size_t off;        /* offset of the value in trav_vehicle */
    size_t off_n;      /* K_SPHERES: offset of the count */
    double lo, hi;     /* accepted range (K_DEG: in degrees) */
    const char *doc;   /* unit / meaning, for the canonical text */
} key_def;

#define OFF(f) offsetof(trav_vehicle, f)
#define BIG 1e9

static const key_def KEYS[] = {
    {"name", K_STR, OFF(name), 0, 0, 0, "free text"},
    {"geometry.length_m", K_DBL, OFF(length_m), 0, 0.5, 100, "overall length"},
    {"geometry.waist_z_m", K_DBL, OFF(waist_z_m), 0, 0.05, 10, "articulation joint height"},
    {"geometry.track_m", K_DBL, OFF(track_m), 0, 0.2, 20, "left-right wheel centre distance"},
    {"geometry.front_bogie_x_m", K_DBL, OFF(front_bogie_x_m), 0, 0.05, 50, "front bogie pivot x"},
    {"geometry.rear_bogie_x_m", K_DBL, OFF(rear_bogie_x_m), 0, -50, -0.05, "rear bogie pivot x"},
    {"geometry.bogie_spacing_m", K_DBL, OFF(bogie_spacing_m), 0, 0.1, 10, "axle distance in a bogie"},
    {"geometry.bogie_pivot_z_m", K_DBL, OFF(bogie_pivot_z_m), 0, 0.05, 10, "bogie pivot height"},
    {"geometry.bogie_pitch_limit_deg", K_DEG, OFF(bogie_pitch_limit_rad), 0, 1, 89, "+- bogie swing"},
    {"geometry.waist_roll_limit_deg", K_DEG, OFF(waist_roll_limit_rad), 0, 0, 89, "+- frame roll (0 = locked)"},
    {"geometry.waist_yaw_limit_deg", K_DEG, OFF(waist_yaw_limit_rad), 0, 0, 80, "+- articulation angle"},
    {"front_frame.mass_kg", K_DBL, OFF(front_mass_kg), 0, 1, BIG, "front frame mass"},
    {"front_frame.com_m", K_VEC3, OFF(front_com_m), 0, -100, 100, "centre of mass x, y, z"},
    {"front_frame.box_m", K_VEC3, OFF(front_box_m), 0, 0.01, 100, "inertia box extents"},
    {"rear_frame.mass_kg", K_DBL, OFF(rear_mass_kg), 0, 1, BIG, "rear frame mass"},
    {"rear_frame.com_m", K_VEC3, OFF(rear_com_m), 0, -100, 100, "centre of mass x, y, z"},
    {"rear_frame.box_m", K_VEC3, OFF(rear_box_m), 0, 0.01, 100, "inertia box extents"},
    {"load.mass_kg", K_DBL, OFF(load_mass_kg), 0, 0, BIG, "load on the rear frame (0 = unloaded)"},
    {"load.com_m", K_VEC3, OFF(load_com_m), 0, -100, 100, "load centre of mass"},
    {"load.box_m", K_VEC3, OFF(load_box_m), 0, 0.01, 100, "load inertia box"},
    {"bogie.mass_kg", K_DBL, OFF(bogie_mass_kg), 0, 1, BIG, "one bogie beam"},
    {"bogie.box_m", K_VEC3, OFF(bogie_box_m), 0, 0.01, 100, "inertia box, centred on the pivot"},
    {"wheel.radius_m", K_DBL, OFF(wheel_radius_m), 0, 0.05, 5, "tyre radius r"},
    {"wheel.width_m", K_DBL, OFF(tyre_width_m), 0, 0.02, 5, "tyre width"},
    {"wheel.mass_kg", K_DBL, OFF(wheel_mass_kg), 0, 1, BIG, "wheel + tyre"},
    {"wheel.spin_inertia_kgm2", K_DBL, OFF(wheel_spin_inertia_kgm2), 0, 0.01, BIG, "about the axle"},
    {"wheel.friction", K_DBL, OFF(tyre_friction), 0, 0, 5, "Coulomb coefficient"},
    {"wheel.stiffness_n_per_m", K_DBL, OFF(tyre_stiffness_n_per_m), 0, 1e3, 1e10, "radial, per tyre"},
    {"wheel.damping_ns_per_m", K_DBL, OFF(tyre_damping_ns_per_m), 0, 0, 1e9, "radial, per tyre"},
    {"wheel.slices", K_INT, OFF(tyre_slices), 0, 2, 16, "contact slices across the width"},
    {"wheel.rays", K_INT, OFF(tyre_rays), 0, 5, 128, "rays per slice"},
    {"wheel.arc_deg", K_DEG, OFF(tyre_arc_rad), 0, 45, 180, "half angle of the contact arc"},
    {"motor.torque_max_nm", K_DBL, OFF(motor_torque_max_nm), 0, 0, 1e8, "+- per wheel"},
    {"motor.steer_torque_max_nm", K_DBL, OFF(steer_torque_max_nm), 0, 0, 1e9, "waist actuator"},
    {"motor.steer_rate_max_deg_s", K_DEG, OFF(steer_rate_max_rad_s), 0, 0.1, 360, "waist actuator"},
    {"chassis.friction", K_DBL, OFF(chassis_friction), 0, 0, 5, "Coulomb coefficient"},
    {"chassis.stiffness_n_per_m", K_DBL, OFF(chassis_stiffness_n_per_m), 0, 1e3, 1e11,
     "per sphere or plate point"},
    {"chassis.damping_ns_per_m", K_DBL, OFF(chassis_damping_ns_per_m), 0, 0, 1e10,
     "per sphere or plate point"},
    {"chassis.front_belly_m", K_PLATE, OFF(front_belly_m), 0, -100, 100,
     "flat underside: x from, x to, half width, height (vehicle frame)"},
    {"chassis.rear_belly_m", K_PLATE, OFF(rear_belly_m), 0, -100, 100,
     "flat underside: x from, x to, half width, height (vehicle frame)"},
    {"chassis.belly_spacing_m", K_DBL, OFF(belly_spacing_m), 0, 0.05, 10,
     "largest distance between plate sample points along x"},
    {"chassis.front_spheres", K_SPHERES, OFF(front_spheres), OFF(n_front_spheres), -100, 100,
     "x, y, z, r; ... (vehicle frame)"},
    {"chassis.rear_spheres", K_SPHERES, OFF(rear_spheres), OFF(n_rear_spheres), -100, 100,
     "x, y, z, r; ... (vehicle frame)"},
    {"chassis.bogie_spheres", K_SPHERES, OFF(bogie_spheres), OFF(n_bogie_spheres), -100, 100,
     "x, y, z, r; ... (from a left bogie's pivot)"},
    {"accelerometer.offset_m", K_VEC3, OFF(accel_offset_m), 0, -100, 100,
     "from the rear frame's centre of mass"},
};
#define N_KEYS (sizeof KEYS / sizeof KEYS[0])

static void set3(double *d, double a, double b, double c)
{
    d[0] = a;
    d[1] = b;
    d[2] = c;
}

static void add_sphere(trav_vehicle_sphere *s, int *n, double x, double y, double z, double r)
{
    s[*n].x_m = x;
    s[*n].y_m = y;
    s[*n].z_m = z;
    s[*n].r_m = r;
    (*n)++;
}

void trav_vehicle_default(trav_vehicle *v)
{
    memset(v, 0, sizeof *v);
    snprintf(v->name, sizeof v->name, "forwarder-8w");
    v->length_m = 9.3;
    v->waist_z_m = 1.0;
    v->track_m = 2.7;
    v->front_bogie_x_m = 1.8;
    v->rear_bogie_x_m = -3.0;
    v->bogie_spacing_m = 1.5;
    v->bogie_pivot_z_m = 0.675;
    v->bogie_pitch_limit_rad = 30 * DEG;
    v->waist_roll_limit_rad = 20 * DEG;
    v->waist_yaw_limit_rad = 42 * DEG;
    v->front_mass_kg = 7000;
    set3(v->front_com_m, 1.6, 0.0, 1.5);
    set3(v->front_box_m, 3.6, 2.4, 1.6);
    v->rear_mass_kg = 5350;
    set3(v->rear_com_m, -2.6, 0.0, 1.4);
    set3(v->rear_box_m, 5.0, 2.6, 1.2);
    v->load_mass_kg = 0;
    set3(v->load_com_m, -3.2, 0.0, 2.2);
    set3(v->load_box_m, 4.5, 2.5, 1.5);
    v->bogie_mass_kg = 550;
    set3(v->bogie_box_m, 2.0, 0.3, 0.5);
    v->wheel_radius_m = 0.675;
    v->tyre_width_m = 0.6;
    v->wheel_mass_kg = 300;
    v->wheel_spin_inertia_kgm2 = 95;
    v->tyre_friction = 0.5; /* net traction of forest soil, docs/vehicle.md */
    v->tyre_stiffness_n_per_m = 5e5;
    v->tyre_damping_ns_per_m = 2e4;
    v->tyre_slices = 3;
    v->tyre_rays = 25;
    v->tyre_arc_rad = 120 * DEG;
    v->motor_torque_max_nm = 40e3;
    v->steer_torque_max_nm = 300e3;
    v->steer_rate_max_rad_s = 20 * DEG;
    v->chassis_friction = 0.5;
    v->chassis_stiffness_n_per_m = 2e6;
    v->chassis_damping_ns_per_m = 5e4;
    /* Frame undersides: flat plates 0.6 m above the ground (the ground
     * clearance) ending within the tyres' outline, plus the bumpers at both
     * ends as spheres. */
    static const double fb[4] = {0.4, 3.2, 0.8, 0.6}, rb[4] = {-0.5, -4.4, 0.8, 0.6};
    static const double yb[] = {0.88, 0.0, -0.88};
    memcpy(v->front_belly_m, fb, sizeof fb);
    memcpy(v->rear_belly_m, rb, sizeof rb);
    v->belly_spacing_m = 1.4;
    for (int b = 0; b < 3; b++)
        add_sphere(v->front_spheres, &v->n_front_spheres, 3.6, yb[b], 1.2, 0.3);
    for (int b = 0; b < 3; b++)
        add_sphere(v->rear_spheres, &v->n_rear_spheres, -5.1, yb[b], 1.1, 0.3);
    add_sphere(v->bogie_spheres, &v->n_bogie_spheres, -0.35, 0.0, -0.05, 0.18);
    add_sphere(v->bogie_spheres, &v->n_bogie_spheres, 0.0, 0.0, -0.05, 0.18);
    add_sphere(v->bogie_spheres, &v->n_bogie_spheres, 0.35, 0.0, -0.05, 0.18);
    set3(v->accel_offset_m, -0.5, 0.0, 1.5);
}

double trav_vehicle_mass(const trav_vehicle *v)
{
    return v->front_mass_kg + v->rear_mass_kg + v->load_mass_kg + 4 * v->bogie_mass_kg +
           8 * v->wheel_mass_kg;
}

/* ---- parsing ---- */

static char *trim(char *s)
{
    while (*s && isspace((unsigned char)*s)) s++;
    char *e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1])) *--e = 0;
    return s;
}

/* Parse one finite number from [s, end-of-token); returns the pointer after it
 * or NULL. */
static const char *parse_num(const char *s, double *out)
{
    while (*s && isspace((unsigned char)*s)) s++;
    if (!*s) return NULL;
    char *end;
    errno = 0;
    double d = strtod(s, &end);
    if (end == s || errno == ERANGE || !isfinite(d)) return NULL;
    *out = d;
    while (*end && isspace((unsigned char)*end)) end++;
    return end;
}

/* Parse n comma-separated numbers that make up the whole string. */
static int parse_list(const char *s, double *out, int n)
{
    for (int k = 0; k < n; k++) {
        s = parse_num(s, &out[k]);
        if (!s) return -1;
        if (k < n - 1) {
            if (*s != ',') return -1;
            s++;
        }
    }
    return *s ? -1 : 0;
}

static int set_value(const key_def *kd, trav_vehicle *v, char *val, const char *src, int line,
                     trav_error *err)
{
    char *base = (char *)v + kd->off;
    switch (kd->type) {
    case K_STR:
        if (strlen(val) >= TRAV_VEHICLE_NAME_MAX)
            return trav_error_set(err, TRAV_E_FORMAT, "%s:%d: %s: value longer than %d characters",
                                  src, line, kd->key, TRAV_VEHICLE_NAME_MAX - 1);
        memcpy(base, val, strlen(val) + 1);
        return TRAV_OK;
    case K_DBL:
    case K_DEG: {
        double d;
        if (parse_list(val, &d, 1))
            return trav_error_set(err, TRAV_E_FORMAT, "%s:%d: %s: '%s' is not a finite number",
                                  src, line, kd->key, val);
        if (d < kd->lo || d > kd->hi)
            return trav_error_set(err, TRAV_E_INVALID, "%s:%d: %s = %g is outside [%g, %g]", src,
                                  line, kd->key, d, kd->lo, kd->hi);
        *(double *)base = kd->type == K_DEG ? d * DEG : d;
        return TRAV_OK;
    }
    case K_INT: {
        double d;
        if (parse_list(val, &d, 1) || d != floor(d))
            return trav_error_set(err, TRAV_E_FORMAT, "%s:%d: %s: '%s' is not an integer", src,
                                  line, kd->key, val);
        if (d < kd->lo || d > kd->hi)
            return trav_error_set(err, TRAV_E_INVALID, "%s:%d: %s = %g is outside [%g, %g]", src,
                                  line, kd->key, d, kd->lo, kd->hi);
        *(int *)base = (int)d;
        return TRAV_OK;
    }
    case K_VEC3: {
        double d[3];
        if (parse_list(val, d, 3))
            return trav_error_set(err, TRAV_E_FORMAT,
                                  "%s:%d: %s: '%s' is not three comma-separated numbers", src,
                                  line, kd->key, val);
        for (int k = 0; k < 3; k++)
            if (d[k] < kd->lo || d[k] > kd->hi)
                return trav_error_set(err, TRAV_E_INVALID,
                                      "%s:%d: %s: component %d = %g is outside [%g, %g]", src,
                                      line, kd->key, k + 1, d[k], kd->lo, kd->hi);
        memcpy(base, d, sizeof d);
        return TRAV_OK;
    }
    case K_PLATE: {
        double d[4] = {0, 0, 0, 0};
        if (strcmp(val, "none") && parse_list(val, d, 4))
            return trav_error_set(err, TRAV_E_FORMAT,
                                  "%s:%d: %s: '%s' is not 'x from, x to, half width, height' or "
                                  "'none'",
                                  src, line, kd->key, val);
        for (int k = 0; k < 4; k++)
            if (d[k] < kd->lo || d[k] > kd->hi)
                return trav_error_set(err, TRAV_E_INVALID,
                                      "%s:%d: %s: component %d = %g is outside [%g, %g]", src,
                                      line, kd->key, k + 1, d[k], kd->lo, kd->hi);
        if (d[2] < 0)
            return trav_error_set(err, TRAV_E_INVALID, "%s:%d: %s: half width %g is negative",
                                  src, line, kd->key, d[2]);
        memcpy(base, d, sizeof d);
        return TRAV_OK;
    }
    case K_SPHERES: {
        trav_vehicle_sphere *sp = (trav_vehicle_sphere *)base;
        int *n = (int *)((char *)v + kd->off_n);
        int count = 0;
        char *save = NULL;
        if (!strcmp(val, "none")) {
            *n = 0;
            return TRAV_OK;
        }
        for (char *tok = strtok_r(val, ";", &save); tok; tok = strtok_r(NULL, ";", &save)) {
            char *t = trim(tok);
            if (!*t) continue;
            if (count >= TRAV_VEHICLE_MAX_SPHERES)
                return trav_error_set(err, TRAV_E_INVALID, "%s:%d: %s: more than %d spheres", src,
                                      line, kd->key, TRAV_VEHICLE_MAX_SPHERES);
            double d[4];
            if (parse_list(t, d, 4))
                return trav_error_set(err, TRAV_E_FORMAT,
                                      "%s:%d: %s: sphere %d '%s' is not 'x, y, z, r'", src, line,
                                      kd->key, count + 1, t);
            if (!(d[3] > 0.0 && d[3] < 10.0))
                return trav_error_set(err, TRAV_E_INVALID,
                                      "%s:%d: %s: sphere %d radius %g is not in (0, 10)", src,
                                      line, kd->key, count + 1, d[3]);
            for (int k = 0; k < 3; k++)
                if (fabs(d[k]) > 100)
                    return trav_error_set(err, TRAV_E_INVALID,
                                          "%s:%d: %s: sphere %d is more than 100 m away", src,
                                          line, kd->key, count + 1);
            sp[count].x_m = d[0];
            sp[count].y_m = d[1];
            sp[count].z_m = d[2];
            sp[count].r_m = d[3];
            count++;
        }
        *n = count;
        return TRAV_OK;
    }
    }
    return trav_error_set(err, TRAV_E_INTERNAL, "bad key type");
}

trav_status trav_vehicle_parse(const char *text, const char *source, trav_vehicle *out,
                               trav_error *err)
{
    if (!text || !out) return trav_error_set(err, TRAV_E_INVALID, "vehicle: NULL argument");
    const char *src = source ? source : "<string>";
    trav_vehicle v;
    trav_vehicle_default(&v);
    char section[64] = "";
    const char *p = text;
    int line = 0;
    size_t lbuf_n = 4096;
    char *lbuf = trav__malloc(lbuf_n);
    if (!lbuf) return trav_error_set(err, TRAV_E_NOMEM, "out of memory");
    int st = TRAV_OK, n_keys = 0;
    while (*p && st == TRAV_OK) {
        line++;
        const char *e = strchr(p, '\n');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        if (len + 1 > lbuf_n) {
            st = trav_error_set(err, TRAV_E_FORMAT, "%s:%d: line longer than %zu characters", src,
                                line, lbuf_n - 1);
            break;
        }
        memcpy(lbuf, p, len);
        lbuf[len] = 0;
        p = e ? e + 1 : p + len;
        char *hash = strchr(lbuf, '#');
        if (hash) *hash = 0;
        char *s = trim(lbuf);
        if (!*s || *s == ';') continue;
        if (*s == '[') {
            char *close = strchr(s, ']');
            if (!close || trim(close + 1)[0]) {
                st = trav_error_set(err, TRAV_E_FORMAT, "%s:%d: malformed section header '%s'",
                                    src, line, s);
                break;
            }
            *close = 0;
            char *name = trim(s + 1);
            if (!*name || strlen(name) >= sizeof section) {
                st = trav_error_set(err, TRAV_E_FORMAT, "%s:%d: bad section name", src, line);
                break;
            }
            snprintf(section, sizeof section, "%s", name);
            continue;
        }
        char *eq = strchr(s, '=');
        if (!eq) {
            st = trav_error_set(err, TRAV_E_FORMAT, "%s:%d: expected 'key = value', got '%s'", src,
                                line, s);
            break;
        }
        *eq = 0;
        char *key = trim(s), *val = trim(eq + 1);
        char full[160];
        if (section[0] && !strchr(key, '.'))
            snprintf(full, sizeof full, "%s.%s", section, key);
        else
            snprintf(full, sizeof full, "%s", key);
        const key_def *kd = NULL;
        for (size_t k = 0; k < N_KEYS; k++)
            if (!strcmp(KEYS[k].key, full)) kd = &KEYS[k];
        if (!kd) {
            st = trav_error_set(err, TRAV_E_FORMAT, "%s:%d: unknown key '%s'", src, line, full);
            break;
        }
        if (!*val) {
            st = trav_error_set(err, TRAV_E_FORMAT, "%s:%d: missing value for '%s'", src, line,
                                full);
            break;
        }
        st = set_value(kd, &v, val, src, line, err);
        n_keys++;
    }
    free(lbuf);
    if (st != TRAV_OK) return st;
    /* an empty file is no vehicle (e.g. -V /dev/null, a truncated download):
     * taking it as the built-in forwarder would say nothing of the mistake */
    if (!n_keys)
        return trav_error_set(err, TRAV_E_FORMAT,
                              "%s: no vehicle keys (empty, or only comments): give at least one "
                              "key (e.g. name = my-forwarder; vehicles/forwarder.ini lists them "
                              "all), or no vehicle file for the built-in forwarder",
                              src);
    trav_error e2;
    if ((st = trav_vehicle_check(&v, &e2)) != TRAV_OK)
        return trav_error_set(err, st, "%s: %s", src, e2.msg);
    *out = v;
    return TRAV_OK;
}

trav_status trav_vehicle_load(const char *path, trav_vehicle *out, trav_error *err)
{
    if (!path || !out) return trav_error_set(err, TRAV_E_INVALID, "vehicle: NULL argument");
    FILE *f = fopen(path, "rb");
    if (!f) return trav_error_set(err, TRAV_E_IO, "%s: cannot open: %s", path, strerror(errno));
    struct stat sb;
    if (fstat(fileno(f), &sb) == 0 && S_ISDIR(sb.st_mode)) {
        fclose(f);
        return trav_error_set(err, TRAV_E_IO, "%s: is a directory, not a vehicle file", path);
    }
    size_t cap = 1 << 16, n = 0;
    char *buf = trav__malloc(cap + 1);
    if (!buf) {
        fclose(f);
        return trav_error_set(err, TRAV_E_NOMEM, "out of memory");
    }
    size_t got;
    while ((got = fread(buf + n, 1, cap - n, f)) > 0) {
        n += got;
        if (n == cap) {
            fclose(f);
            free(buf);
            return trav_error_set(err, TRAV_E_FORMAT, "%s: larger than %zu bytes", path, cap);
        }
    }
    int rd_err = ferror(f);
    fclose(f);
    if (rd_err) {
        free(buf);
        return trav_error_set(err, TRAV_E_IO, "%s: read error", path);
    }
    buf[n] = 0;
    if (memchr(buf, 0, n)) {
        free(buf);
        return trav_error_set(err, TRAV_E_FORMAT, "%s: not a text file (NUL byte)", path);
    }
    trav_status st = trav_vehicle_parse(buf, path, out, err);
    free(buf);
    return st;
}

/* ---- validation ---- */

trav_status trav_vehicle_check(const trav_vehicle *v, trav_error *err)
{
    if (!v) return trav_error_set(err, TRAV_E_INVALID, "vehicle: NULL");
    for (size_t k = 0; k < N_KEYS; k++) {
        const key_def *kd = &KEYS[k];
        const char *base = (const char *)v + kd->off;
        if (kd->type == K_DBL || kd->type == K_DEG) {
            double d = *(const double *)base;
            if (kd->type == K_DEG) d /= DEG;
            if (!isfinite(d) || d < kd->lo - 1e-9 || d > kd->hi + 1e-9)
                return trav_error_set(err, TRAV_E_INVALID, "%s = %g is outside [%g, %g]", kd->key,
                                      d, kd->lo, kd->hi);
        } else if (kd->type == K_INT) {
            int d = *(const int *)base;
            if (d < kd->lo || d > kd->hi)
                return trav_error_set(err, TRAV_E_INVALID, "%s = %d is outside [%g, %g]", kd->key,
                                      d, kd->lo, kd->hi);
        } else if (kd->type == K_VEC3) {
            const double *d = (const double *)base;
            for (int c = 0; c < 3; c++)
                if (!isfinite(d[c]) || d[c] < kd->lo || d[c] > kd->hi)
                    return trav_error_set(err, TRAV_E_INVALID,
                                          "%s: component %d = %g is outside [%g, %g]", kd->key,
                                          c + 1, d[c], kd->lo, kd->hi);
        } else if (kd->type == K_PLATE) {
            const double *d = (const double *)base;
            for (int c = 0; c < 4; c++)
                if (!isfinite(d[c]) || d[c] < kd->lo || d[c] > kd->hi)
                    return trav_error_set(err, TRAV_E_INVALID,
                                          "%s: component %d = %g is outside [%g, %g]", kd->key,
                                          c + 1, d[c], kd->lo, kd->hi);
            if (d[2] < 0)
                return trav_error_set(err, TRAV_E_INVALID, "%s: half width %g is negative",
                                      kd->key, d[2]);
        } else if (kd->type == K_SPHERES) {
            int n = *(const int *)((const char *)v + kd->off_n);
            if (n < 0 || n > TRAV_VEHICLE_MAX_SPHERES)
                return trav_error_set(err, TRAV_E_INVALID, "%s: bad sphere count %d", kd->key, n);
            const trav_vehicle_sphere *s = (const trav_vehicle_sphere *)base;
            for (int i = 0; i < n; i++)
                if (!(isfinite(s[i].x_m) && isfinite(s[i].y_m) && isfinite(s[i].z_m) &&
                      s[i].r_m > 0 && s[i].r_m < 10))
                    return trav_error_set(err, TRAV_E_INVALID, "%s: sphere %d is invalid",
                                          kd->key, i + 1);
        } else if (kd->type == K_STR) {
            if (!memchr(base, 0, TRAV_VEHICLE_NAME_MAX))
                return trav_error_set(err, TRAV_E_INVALID, "name is not terminated");
            for (const char *c = base; *c; c++)
                if ((unsigned char)*c < 0x20)
                    return trav_error_set(err, TRAV_E_INVALID, "name has control characters");
        }
    }
    /* Consistency. */
    if (v->bogie_spacing_m < 2.0 * v->wheel_radius_m + 0.02)
        return trav_error_set(err, TRAV_E_INVALID,
                              "wheel.radius_m = %g: the two wheels of a bogie (spacing %g m) "
                              "overlap",
                              v->wheel_radius_m, v->bogie_spacing_m);
    if (v->track_m < v->tyre_width_m + 0.05)
        return trav_error_set(err, TRAV_E_INVALID,
                              "geometry.track_m = %g is narrower than the tyres (%g m)", v->track_m,
                              v->tyre_width_m);
    double gap = (v->front_bogie_x_m - v->bogie_spacing_m / 2) -
                 (v->rear_bogie_x_m + v->bogie_spacing_m / 2);
    if (gap < 2.0 * v->wheel_radius_m + 0.02)
        return trav_error_set(err, TRAV_E_INVALID,
                              "front and rear bogie wheels overlap (inner axles %g m apart)", gap);
    if (v->waist_z_m > v->length_m)
        return trav_error_set(err, TRAV_E_INVALID, "geometry.waist_z_m is above the vehicle");
    return TRAV_OK;
}

/* ---- canonical text ---- */

/* The text goes to buf (NULL: only counted), or with crc_on through crc32
 * piece by piece, so the checksum needs no allocation. */
typedef struct {
    char *buf;
    size_t len, cap;
    int crc_on;
    uLong crc;
} sbuf;

static void sb_printf(sbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void sb_printf(sbuf *b, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    if (b->crc_on) {
        /* one key's line or part of it: the strings are the struct's fixed
         * arrays, the numbers %.17g, so a piece always fits */
        char piece[2048];
        int n = vsnprintf(piece, sizeof piece, fmt, ap);
        va_end(ap);
        if (n > 0) {
            size_t m = (size_t)n < sizeof piece ? (size_t)n : sizeof piece - 1;
            b->crc = crc32(b->crc, (const Bytef *)piece, (uInt)m);
            b->len += (size_t)n;
        }
        return;
    }
    size_t room = b->cap > b->len ? b->cap - b->len : 0;
    int n = vsnprintf(b->buf ? b->buf + b->len : NULL, b->buf ? room : 0, fmt, ap);
    va_end(ap);
    if (n > 0) b->len += (size_t)n;
}

static void ini_emit(const trav_vehicle *v, sbuf *bp)
{
    char cur[64] = "";
    sb_printf(bp, "# libtrav vehicle description (canonical form)\n");
    for (size_t k = 0; k < N_KEYS; k++) {
        const key_def *kd = &KEYS[k];
        const char *dot = strchr(kd->key, '.');
        const char *name = kd->key;
        if (dot) {
            size_t sl = (size_t)(dot - kd->key);
            if (strncmp(cur, kd->key, sl) || cur[sl]) {
                memcpy(cur, kd->key, sl);
                cur[sl] = 0;
                sb_printf(bp, "\n[%s]\n", cur);
            }
            name = dot + 1;
        }
        const char *base = (const char *)v + kd->off;
        switch (kd->type) {
        case K_STR: sb_printf(bp, "%s = %s\n", name, base); break;
        case K_DBL: sb_printf(bp, "%s = %.17g\n", name, *(const double *)base); break;
        case K_DEG: sb_printf(bp, "%s = %.17g\n", name, *(const double *)base / DEG); break;
        case K_INT: sb_printf(bp, "%s = %d\n", name, *(const int *)base); break;
        case K_VEC3: {
            const double *d = (const double *)base;
            sb_printf(bp, "%s = %.17g, %.17g, %.17g\n", name, d[0], d[1], d[2]);
            break;
        }
        case K_PLATE: {
            const double *d = (const double *)base;
            if (d[0] != 0 || d[1] != 0 || d[2] != 0 || d[3] != 0)
                sb_printf(bp, "%s = %.17g, %.17g, %.17g, %.17g\n", name, d[0], d[1], d[2], d[3]);
            else
                sb_printf(bp, "%s = none\n", name);
            break;
        }
        case K_SPHERES: {
            int n = *(const int *)((const char *)v + kd->off_n);
            const trav_vehicle_sphere *s = (const trav_vehicle_sphere *)base;
            sb_printf(bp, "%s =%s", name, n ? "" : " none");
            for (int i = 0; i < n; i++)
                sb_printf(bp, "%s %.17g, %.17g, %.17g, %.17g", i ? ";" : "", s[i].x_m, s[i].y_m,
                          s[i].z_m, s[i].r_m);
            sb_printf(bp, "\n");
            break;
        }
        }
    }
}

trav_status trav_vehicle_to_ini(const trav_vehicle *v, char *buf, size_t buflen, size_t *needed)
{
    if (!v) return TRAV_E_INVALID;
    sbuf b = {buf, 0, buf ? buflen : 0, 0, 0};
    ini_emit(v, &b);
    if (needed) *needed = b.len;
    if (!buf || buflen <= b.len) return TRAV_E_BUFSIZE;
    return TRAV_OK;
}

uint32_t trav_vehicle_crc32(const trav_vehicle *v)
{
    if (!v) return 0;
    sbuf b = {NULL, 0, 0, 1, crc32(0L, Z_NULL, 0)};
    ini_emit(v, &b);
    return (uint32_t)b.crc;
}

trav_status trav_vehicle_turn_radius(const trav_vehicle *v, double *radius_m)
{
    if (!v || !radius_m)
        return TRAV_E_INVALID;
    double a = v->front_bogie_x_m, b = -v->rear_bogie_x_m, g = v->waist_yaw_limit_rad;
    if (!(a > 0) || !(b > 0) || !(g > 1e-6) || !(g < 1.5707963267948966) || !isfinite(a + b + g))
        return TRAV_E_INVALID;
    double rf = (a * cos(g) + b) / sin(g);
    *radius_m = sqrt(rf * rf + a * a);
    return TRAV_OK;
}

/* Coulomb's bound on a turn's scrub per radian, mu m g (d + w/2) (d half the
 * bogie spacing, w the tyre width: docs/validation.md, turns). */
static double scrub_bound(const trav_vehicle *v)
{
    return v->tyre_friction * trav_vehicle_mass(v) * 9.81 * (v->bogie_spacing_m + v->tyre_width_m) / 2;
}

trav_status trav_vehicle_turn_energy(const trav_vehicle *v, double *j_per_rad)
{
    if (!v || !j_per_rad)
        return TRAV_E_INVALID;
    trav_vehicle b;
    trav_vehicle_default(&b);
    double sv = scrub_bound(v), sb = scrub_bound(&b);
    if (!(sv > 0) || !isfinite(sv) || !(sb > 0))
        return TRAV_E_INVALID;
    *j_per_rad = TRAV_VEHICLE_TURN_J_PER_RAD * sv / sb;
    return TRAV_OK;
}
