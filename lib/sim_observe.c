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
