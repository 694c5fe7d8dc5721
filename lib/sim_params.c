/* Simulation parameters: defaults and checks.  Feature-free (no Bullet), so
 * a build without the simulator still gives the real defaults and validates
 * parameters (trav_has_feature("bullet") tells whether it can run them). */
#include "trav/sim.h"
#include "internal.h"

#include <math.h>

#define SIM_PI 3.14159265358979323846

trav_sim_params trav_sim_params_default(void)
{
    trav_sim_params p;
    p.dt_s = 1.0 / 60.0;
    p.substeps = 1;
#ifdef TRAV_SIM_BULLET_SOLVER
    p.solver_iterations = 50;
#else
    p.solver_iterations = 30; /* with warm-started joints: see build() */
#endif
    p.gravity_mps2 = 9.81;
    p.drop_clearance_m = 0.05;
    p.relax_max_s = 4.0;
    p.relax_speed_mps = 0.03;
    p.relax_hold_s = 0.5;
    p.overturn_tilt_rad = 60.0 * SIM_PI / 180.0;
    p.max_speed_mps = 30.0;
    return p;
}

trav_status trav_sim_params_check(const trav_sim_params *p, trav_error *err)
{
    if (!p) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "sim params: NULL");
#define CHK(c, ...)                                                                             \
    if (!(c)) return (trav_status)trav_error_set(err, TRAV_E_INVALID, __VA_ARGS__)
    CHK(isfinite(p->dt_s) && p->dt_s >= 1e-4 && p->dt_s <= 0.05,
        "sim: dt_s = %g is outside [1e-4, 0.05]", p->dt_s);
    CHK(p->substeps >= 1 && p->substeps <= 64, "sim: substeps = %d is outside [1, 64]",
        p->substeps);
    CHK(p->solver_iterations >= 1 && p->solver_iterations <= 1000,
        "sim: solver_iterations = %d is outside [1, 1000]", p->solver_iterations);
    CHK(isfinite(p->gravity_mps2) && p->gravity_mps2 >= 0 && p->gravity_mps2 <= 100,
        "sim: gravity = %g is outside [0, 100]", p->gravity_mps2);
    CHK(isfinite(p->drop_clearance_m) && p->drop_clearance_m >= 0 &&
            p->drop_clearance_m <= 10,
        "sim: drop clearance %g is outside [0, 10] m", p->drop_clearance_m);
    CHK(isfinite(p->relax_max_s) && p->relax_max_s > 0 && p->relax_max_s <= 600,
        "sim: relax_max_s = %g is outside (0, 600]", p->relax_max_s);
    CHK(isfinite(p->relax_speed_mps) && p->relax_speed_mps > 0,
        "sim: relax_speed_mps must be > 0");
    CHK(isfinite(p->relax_hold_s) && p->relax_hold_s >= 0 && p->relax_hold_s < p->relax_max_s,
        "sim: relax_hold_s must be in [0, relax_max_s)");
    CHK(isfinite(p->overturn_tilt_rad) && p->overturn_tilt_rad > 0 &&
            p->overturn_tilt_rad <= SIM_PI,
        "sim: overturn tilt must be in (0, pi]");
    CHK(isfinite(p->max_speed_mps) && p->max_speed_mps > 0, "sim: max_speed_mps must be > 0");
#undef CHK
    return TRAV_OK;
}
