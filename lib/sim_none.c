/* The simulation in a build without Bullet (WITH_BULLET=0): every call says so.
 * Parameter defaults are zeroed; nothing can run without the engine anyway. */
#include "trav/sim.h"
#include "internal.h"
#include "sim_internal.h"

#include <string.h>

#define NO_BULLET(err) \
    trav_error_set(err, TRAV_E_UNSUPPORTED, "the simulation needs Bullet: rebuild with WITH_BULLET=1")

trav_status trav_sim_create(const trav_hmap *hm, const trav_vehicle *v, const trav_sim_params *p,
                            trav_sim **out, trav_error *err)
{
    (void)hm; (void)v; (void)p;
    if (out) *out = NULL;
    return NO_BULLET(err);
}
void trav_sim_destroy(trav_sim *s) { (void)s; }
trav_status trav_sim_spawn(trav_sim *s, const trav_pose *pose, trav_error *err) { (void)s; (void)pose; return NO_BULLET(err); }
trav_status trav_sim_set_anchor(trav_sim *s, int on, trav_error *err) { (void)s; (void)on; return NO_BULLET(err); }
trav_status trav_sim_relax(trav_sim *s, int *settled, trav_error *err) { (void)s; (void)settled; return NO_BULLET(err); }
trav_status trav_sim_set_speed(trav_sim *s, double v, trav_error *err) { (void)s; (void)v; return NO_BULLET(err); }
trav_status trav_sim_set_steer(trav_sim *s, double a, trav_error *err) { (void)s; (void)a; return NO_BULLET(err); }
trav_status trav_sim_kick(trav_sim *s, double v, trav_error *err) { (void)s; (void)v; return NO_BULLET(err); }
trav_status trav_sim_step(trav_sim *s, int n, trav_error *err) { (void)s; (void)n; return NO_BULLET(err); }
void trav_sim_get_state(const trav_sim *s, trav_sim_state *out) { (void)s; if (out) memset(out, 0, sizeof *out); }
trav_status trav_sim_collect(const trav_hmap *hm, const trav_vehicle *v, const trav_collect_params *p,
                             trav_record_fn on_records, void *ud, trav_progress_fn progress, void *pud,
                             trav_collect_stats *stats, trav_error *err)
{
    (void)hm; (void)v; (void)on_records; (void)ud; (void)progress; (void)pud; (void)stats;
    trav_status st = trav_collect_params_check(p, err); /* bad parameters first, as with Bullet */
    return st ? st : NO_BULLET(err);
}
trav_status trav_sim_truth_grid(const trav_hmap *hm, const trav_truth_params *p, trav_grid *out, trav_error *err)
{
    (void)hm; (void)p; (void)out;
    return NO_BULLET(err);
}
trav_status trav_sim_truth_run(const trav_hmap *hm, const trav_vehicle *v, const trav_truth_params *p,
                               const trav_truth_out *out, trav_progress_fn progress, void *pud,
                               trav_truth_stats *stats, trav_error *err)
{
    (void)hm; (void)v; (void)out; (void)progress; (void)pud; (void)stats;
    trav_status st = trav_truth_params_check(p, err);
    return st ? st : NO_BULLET(err);
}
trav_status trav_sim_truth(const trav_hmap *hm, const trav_vehicle *v, const trav_truth_params *p, float *L,
                           float *E, float *A, size_t n_cells, trav_progress_fn progress, void *pud,
                           trav_error *err)
{
    (void)hm; (void)v; (void)L; (void)E; (void)A; (void)n_cells; (void)progress; (void)pud;
    trav_status st = trav_truth_params_check(p, err);
    return st ? st : NO_BULLET(err);
}
trav_status trav_sim_drive(const trav_hmap *hm, const trav_vehicle *v, const trav_drive_params *p,
                           const double *xy, size_t n, trav_drive_row_fn on_row, void *ud, int *reached,
                           trav_error *err)
{
    (void)hm; (void)v; (void)xy; (void)n; (void)on_row; (void)ud; (void)reached;
    trav_status st = trav_drive_params_check(p, err);
    return st ? st : NO_BULLET(err);
}
trav_status trav_sim_drive_run(const trav_hmap *hm, const trav_vehicle *v, const trav_drive_params *p,
                               const double *xy, const double *speed, size_t n, trav_drive_row_fn on_row,
                               void *ud, trav_drive_summary *summary, trav_error *err)
{
    (void)hm; (void)v; (void)xy; (void)n; (void)on_row; (void)ud; (void)summary;
    trav_status st = trav_drive_params_check(p, err);
    if (st == TRAV_OK) st = trav_drive_profile_check(speed, n, err);
    return st ? st : NO_BULLET(err);
}
trav_status trav__sim_select_solver(trav_sim *s, int mode) { (void)s; (void)mode; return TRAV_E_UNSUPPORTED; }
trav_status trav__sim_set_wheel_split(trav_sim *s, int on) { (void)s; (void)on; return TRAV_E_UNSUPPORTED; }
