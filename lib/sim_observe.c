/* What the simulation tools share about a vehicle's state, feature-free:
 * the meter observation of a state and pure-pursuit steering (used by
 * lib/sim_run.cpp's path driving and lib/sim_validate.c's steered runs). */
#include "sim_internal.h"

#include <math.h>

trav_meter_obs trav__meter_obs(const trav_sim_state *st)
{
    trav_meter_obs o;
    o.t_s = st->t_s;
    o.x_m = st->pose.x_m;
    o.y_m = st->pose.y_m;
    o.vx_mps = st->vel_mps[0];
    o.vy_mps = st->vel_mps[1];
    o.heading_rad = st->pose.heading_rad;
    /* d_tau is 3-D (trav/measures.h).  trav_sim_state's pitch is Bullet's ZYX
     * Euler pitch of the rear frame, + = nose down; the meter's is the
     * elevation of the forward axis, + = nose up. */
    o.z_m = st->z_m;
    o.vz_mps = st->vel_mps[2];
    o.pitch_rad = -st->pitch_rad;
    return o;
}

double trav__pursuit_steer(const trav_sim_state *st, double lx, double ly, double base_m)
{
    const double pi = 3.14159265358979323846;
    double alpha = atan2(ly - st->pose.y_m, lx - st->pose.x_m) - st->front_heading_rad;
    while (alpha > pi) alpha -= 2 * pi;
    while (alpha < -pi) alpha += 2 * pi;
    double ld = hypot(lx - st->pose.x_m, ly - st->pose.y_m);
    double kappa = ld > 1e-3 ? 2 * sin(alpha) / ld : 0;
    return atan(kappa * base_m);
}

/* Joint radius of an articulated vehicle at waist angle g > 0 (front bogie
 * pivots a ahead of the joint, rear b behind; trav_vehicle_turn_radius). */
static double joint_radius(double g, double a, double b)
{
    double rf = (a * cos(g) + b) / sin(g);
    return sqrt(rf * rf + a * a);
}

double trav__pursuit_steer_articulated(const trav_sim_state *st, double lx, double ly, double a,
                                       double b, double lock)
{
    const double pi = 3.14159265358979323846;
    /* the joint's direction of motion: the rear frame's heading turned by
     * atan(b sin g / (a + b cos g)) (perpendicular to the line from the
     * instantaneous centre) */
    double g = st->waist_yaw_rad;
    double hj = st->rear_heading_rad + atan2(b * sin(g), a + b * cos(g));
    double alpha = atan2(ly - st->pose.y_m, lx - st->pose.x_m) - hj;
    while (alpha > pi) alpha -= 2 * pi;
    while (alpha < -pi) alpha += 2 * pi;
    double ld = hypot(lx - st->pose.x_m, ly - st->pose.y_m);
    double kappa = ld > 1e-3 ? 2 * sin(alpha) / ld : 0;
    if (fabs(kappa) < 1e-9) return 0;
    /* the waist angle whose joint radius is 1 / |kappa| (bisection: the
     * radius falls monotonically with the angle), at most the lock */
    double r = 1 / fabs(kappa), lo = 0, hi = lock;
    if (joint_radius(hi, a, b) >= r) return kappa > 0 ? lock : -lock;
    for (int it = 0; it < 40; it++) {
        double mid = 0.5 * (lo + hi);
        if (mid > 0 && joint_radius(mid, a, b) > r)
            lo = mid;
        else
            hi = mid;
    }
    return kappa > 0 ? hi : -hi;
}
