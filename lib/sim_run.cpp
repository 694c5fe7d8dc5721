/* What is built on one simulated vehicle: the paper's data collection and
 * path driving (ground-truth maps: sim_truth.cpp).  Every vehicle lives in its own world,
 * so each trajectory depends only on its own seed stream; OpenMP spreads the
 * vehicles over threads with a static partition and results
 * are merged in a fixed order, hence bit-identical for any thread count. */
#include "trav/sim.h"
#include "trav/patch.h"
#include "internal.h"
#include "sim_internal.h"
#include "noise_internal.h"

#include <cmath>
#include <cstring>
#include <new>
#include <vector>

namespace {

const double PI = TRAV__PI;

/* The vehicle's random stream (xoshiro256**, lib/noise.c), seeded as the
 * collection always has been (trav__rng_seed_collect). */
struct Rng {
    trav__rng r;
    void seed(uint64_t master, uint64_t stream) { trav__rng_seed_collect(&r, master, stream); }
    double uniform() { return trav__rng_uniform(&r); }
};

int steps_per_obs(const trav_sim_params &sp, const trav_measure_params &mp, trav_error *err)
{
    double n = 1.0 / (sp.dt_s * mp.obs_rate_hz);
    int k = (int)llround(n);
    if (k < 1 || fabs(n - k) > 1e-6) {
        trav_error_set(err, TRAV_E_INVALID,
                       "sim: the observation period 1/%g s is not a whole number of steps of "
                       "%g s", mp.obs_rate_hz, sp.dt_s);
        return 0;
    }
    return k;
}

trav_meter_obs make_obs(const trav_sim_state &st) { return trav__meter_obs(&st); }

/* Inside the margin: the pose's patch is on the terrain with room to spare. */
bool inside(const trav_hmap *hm, double x, double y, double margin)
{
    double xmin, xmax, ymin, ymax;
    trav_hmap_extent(hm, &xmin, &xmax, &ymin, &ymax);
    return x >= xmin + margin && x <= xmax - margin && y >= ymin + margin && y <= ymax - margin;
}

enum Phase { SPAWN, RELAX, DRIVE };

struct Slot {
    trav_sim *sim = nullptr;
    trav_meter *meter = nullptr;
    Rng rng;
    Phase phase = SPAWN;
    double speed = 0;
    double t_used = 0;      /* simulated seconds of this slot (from t_start) */
    double t_start = 0;     /* where this call started it (resumed runs) */
    double t_release = 0;   /* slot time at the release */
    double t_release_sim = 0; /* the sim's own clock at the release */
    int64_t spawn_id = 0;
    int64_t n_spawns = 0;   /* of this slot */
    int64_t skip = 0;       /* records still to drop (resumed runs) */
    int skipping = 0;       /* this spawn dropped some */
    int relax_steps = 0, calm = 0, step_in_drive = 0;
    std::vector<trav_dataset_record> recs; /* [0, done) finished spawns; [done, n) current */
    size_t n = 0, done = 0;
    uint64_t end_counts[TRAV_END_COUNT] = {};
    uint64_t spawns_total = 0;
    int status = TRAV_OK;
    trav_error err;
};

void end_spawn(Slot &v, trav_end_reason why)
{
    if (v.skipping) v.skip = v.skipping = 0; /* skipping stays inside its spawn */
    for (size_t k = v.done; k < v.n; k++) v.recs[k].end_reason = why;
    v.done = v.n;
    v.end_counts[why]++;
    v.spawns_total++;
    v.phase = SPAWN;
}

/* The next spawn of a slot from its random stream: a pose inside the margin
 * (poses the vehicle does not fit are drawn again) and a speed.  The vehicle
 * is placed there; false when no pose fits.  Depends only on the stream, the
 * terrain and the vehicle, so resuming replays it without any physics. */
bool draw_spawn(Slot &v, const trav_hmap *hm, const trav_collect_params &p)
{
    double xmin, xmax, ymin, ymax;
    trav_hmap_extent(hm, &xmin, &xmax, &ymin, &ymax);
    int ok = 0;
    for (int tries = 0; tries < 100 && !ok; tries++) {
        trav_pose pose;
        pose.x_m = xmin + p.margin_m + v.rng.uniform() * (xmax - xmin - 2 * p.margin_m);
        pose.y_m = ymin + p.margin_m + v.rng.uniform() * (ymax - ymin - 2 * p.margin_m);
        pose.heading_rad = v.rng.uniform() * 2 * PI - PI;
        ok = trav_sim_spawn(v.sim, &pose, nullptr) == TRAV_OK;
    }
    if (!ok) return false;
    v.speed = p.speed_min_mps + v.rng.uniform() * (p.speed_max_mps - p.speed_min_mps);
    return true;
}

/* Advance one slot by n_steps steps (or until its time is up). */
void run_slot(Slot &v, int slot, const trav_hmap *hm, const trav_collect_params &p, int spo,
              int n_steps, double t_end)
{
    const trav_sim_params &sp = p.sim;
    const double dt = sp.dt_s;
    int relax_max = (int)ceil(sp.relax_max_s / dt), hold = (int)ceil(sp.relax_hold_s / dt);
    for (int i = 0; i < n_steps && v.t_used < t_end - 1e-9 && v.status == TRAV_OK; i++) {
        if (v.phase == SPAWN) {
            if (!draw_spawn(v, hm, p)) {
                v.status = trav_error_set(&v.err, TRAV_E_RANGE,
                                          "collect: no spawn pose fits on the terrain");
                return;
            }
            v.spawn_id = p.spawn_id_base + v.n_spawns * p.n_vehicles + slot;
            v.n_spawns++;
            v.phase = RELAX;
            v.relax_steps = 0;
            v.calm = 0;
        }
        int st = trav_sim_step(v.sim, 1, nullptr);
        v.t_used += dt;
        trav_sim_state s;
        trav_sim_get_state(v.sim, &s);
        if (st != TRAV_OK || s.max_body_speed_mps > sp.max_speed_mps) {
            end_spawn(v, TRAV_END_UNSTABLE);
            continue;
        }
        if (v.phase == RELAX) {
            v.relax_steps++;
            if (s.max_body_speed_mps < sp.relax_speed_mps && s.n_contacts > 0)
                v.calm++;
            else
                v.calm = 0;
            if (s.overturned) {
                end_spawn(v, TRAV_END_OVERTURN);
            } else if (v.calm >= hold && v.relax_steps > 10) {
                v.phase = DRIVE;
                v.step_in_drive = 0;
                v.t_release = v.t_used;
                trav_meter_reset(v.meter, v.speed);
                trav_sim_set_speed(v.sim, v.speed, nullptr);
                v.t_release_sim = s.t_s;
                trav_meter_obs o0 = make_obs(s);
                trav_meter_record r0;
                int ready0 = 0;
                trav_meter_observe(v.meter, &o0, &r0, &ready0);
            } else if (v.relax_steps >= relax_max) {
                end_spawn(v, TRAV_END_UNSTABLE);
            }
            continue;
        }
        /* DRIVE */
        trav_meter_step(v.meter, dt, s.power_w, s.accel_mps2);
        v.step_in_drive++;
        if (v.step_in_drive % spo) continue;
        if (s.overturned) {
            end_spawn(v, TRAV_END_OVERTURN);
            continue;
        }
        if (s.off_terrain || !inside(hm, s.pose.x_m, s.pose.y_m, p.margin_m)) {
            end_spawn(v, TRAV_END_BOUNDARY);
            continue;
        }
        trav_meter_obs o = make_obs(s);
        trav_meter_record r;
        int ready = 0;
        if (trav_meter_observe(v.meter, &o, &r, &ready) != TRAV_OK) {
            end_spawn(v, TRAV_END_UNSTABLE);
            continue;
        }
        if (ready && v.skip > 0) {
            v.skip--; /* already stored by the interrupted run */
            v.skipping = 1;
            if (r.stuck) {
                end_spawn(v, TRAV_END_STUCK);
                continue;
            }
        } else if (ready && v.n < v.recs.size()) {
            trav_dataset_record &d = v.recs[v.n++];
            memset(&d, 0, sizeof d);
            d.x_m = r.x_m;
            d.y_m = r.y_m;
            d.heading_rad = r.heading_rad;
            d.speed_mps = r.target_speed_mps;
            d.L = r.m.L;
            d.E = r.m.E;
            d.A = r.m.A;
            d.d_tau_m = r.m.d_tau_m;
            d.work_j = r.work_j;
            d.a_peak_mps2 = r.a_peak_mps2;
            d.t_s = r.t_s - v.t_release_sim;                 /* since the release */
            d.sim_time_s = v.t_used - (s.t_s - r.t_s);       /* this slot's world time */
            d.vehicle_id = slot;
            d.spawn_id = v.spawn_id;
            d.end_reason = TRAV_END_NONE;
            if (r.stuck) {
                end_spawn(v, TRAV_END_STUCK);
                continue;
            }
        }
        if (p.max_spawn_s > 0 && v.t_used - v.t_release >= p.max_spawn_s) end_spawn(v, TRAV_END_TIMEOUT);
    }
}

} // namespace


extern "C" {


trav_status trav_sim_collect(const trav_hmap *hm, const trav_vehicle *veh,
                             const trav_collect_params *p, trav_record_fn on_records, void *ud,
                             trav_progress_fn progress, void *pud, trav_collect_stats *stats,
                             trav_error *err)
{
    if (!hm || !veh || !p || !on_records)
        return (trav_status)trav_error_set(err, TRAV_E_INVALID, "collect: NULL argument");
    trav_status st;
    if ((st = trav_collect_params_check(p, err)) != TRAV_OK) return st;
    int spo = steps_per_obs(p->sim, p->measure, err);
    if (!spo) return TRAV_E_INVALID;
    double xmin, xmax, ymin, ymax;
    trav_hmap_extent(hm, &xmin, &xmax, &ymin, &ymax);
    if (xmax - xmin <= 2 * p->margin_m + 0.1 || ymax - ymin <= 2 * p->margin_m + 0.1)
        return (trav_status)trav_error_set(
            err, TRAV_E_INVALID,
            "collect: the terrain (%.1f x %.1f m) is too small: poses must stay %.1f m inside",
            xmax - xmin, ymax - ymin, p->margin_m);
    TRY_BEGIN
    const int nv = p->n_vehicles;
    std::vector<Slot> slots((size_t)nv);
    size_t cap = (size_t)ceil(p->duration_s * p->measure.obs_rate_hz) + 64;
    st = TRAV_OK;
    for (int k = 0; k < nv && st == TRAV_OK; k++) {
        Slot &v = slots[(size_t)k];
        v.rng.seed(p->seed, (uint64_t)k);
        v.recs.resize(cap);
        trav_error_clear(&v.err);
        st = trav_sim_create(hm, veh, &p->sim, &v.sim, err);
        if (st == TRAV_OK) st = trav_meter_create(&p->measure, 1.0, &v.meter, err);
        if (st == TRAV_OK && p->resume) {
            /* go on where the interrupted run was: the stream replayed over
             * the slot's first n_spawns spawns */
            const trav_collect_resume &r = p->resume[k];
            v.t_start = v.t_used = r.t_s;
            v.skip = r.skip_records;
            for (int64_t i = 0; i < r.n_spawns && st == TRAV_OK; i++)
                if (!draw_spawn(v, hm, *p))
                    st = (trav_status)trav_error_set(err, TRAV_E_RANGE,
                                                     "collect: no spawn pose fits on the terrain");
            v.n_spawns = r.n_spawns;
        }
    }
    trav_collect_stats S;
    memset(&S, 0, sizeof S);
    const int block = (int)llround(1.0 / p->sim.dt_s); /* ~1 s of simulated time per block */
    /* slots that start later (resumed runs) finish earlier and idle */
    auto all_done = [&]() {
        for (const Slot &v : slots)
            if (v.t_used < p->duration_s - 1e-9) return false;
        return true;
    };
    auto mean_time = [&]() {
        double sum = 0;
        for (const Slot &v : slots) sum += v.t_used;
        return sum / nv;
    };
    double t_done = mean_time();
    int nt = trav__threads(p->n_threads);
    if (nt > nv) nt = nv;
    bool last = all_done();
    while (st == TRAV_OK && !last) {
        double t_end = p->duration_s;
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(nt)
#endif
        for (int k = 0; k < nv; k++) {
            try {
                run_slot(slots[(size_t)k], k, hm, *p, spo, block, t_end);
            } catch (...) {
                slots[(size_t)k].status = TRAV_E_INTERNAL;
            }
        }
        t_done = mean_time();
        last = all_done();
        for (int k = 0; k < nv && st == TRAV_OK; k++) {
            Slot &v = slots[(size_t)k];
            if (v.status != TRAV_OK) {
                st = (trav_status)trav_error_set(err, v.status, "%s",
                                                 v.err.msg[0] ? v.err.msg
                                                              : "collect: vehicle failed");
                break;
            }
            if (last) v.done = v.n; /* spawns cut by the end: end_reason NONE */
            if (v.done) {
                if (on_records(v.recs.data(), v.done, ud)) {
                    st = (trav_status)trav_error_set(err, TRAV_E_CANCELLED, "collect: cancelled");
                    break;
                }
                S.records += v.done;
                memmove(v.recs.data(), v.recs.data() + v.done,
                        (v.n - v.done) * sizeof(trav_dataset_record));
                v.n -= v.done;
                v.done = 0;
            }
        }
        if (st == TRAV_OK && progress && progress(t_done, p->duration_s, pud))
            st = (trav_status)trav_error_set(err, TRAV_E_CANCELLED, "collect: cancelled");
    }
    for (auto &v : slots) {
        S.spawns += v.spawns_total + (v.phase != SPAWN ? 1 : 0);
        for (int r = 0; r < TRAV_END_COUNT; r++) S.end_counts[r] += v.end_counts[r];
        if (v.phase != SPAWN) S.end_counts[TRAV_END_NONE]++;
        S.sim_time_s += v.t_used - v.t_start;
        trav_meter_destroy(v.meter);
        trav_sim_destroy(v.sim);
    }
    if (stats) *stats = S;
    return st;
    TRY_END
}

/* ---- drive ---- */


trav_status trav_sim_drive(const trav_hmap *hm, const trav_vehicle *veh, const trav_drive_params *p,
                           const double *xy, size_t n, trav_drive_row_fn on_row, void *ud,
                           int *reached, trav_error *err)
{
    if (reached) *reached = 0;
    if (!hm || !veh || !p || !xy || !on_row)
        return (trav_status)trav_error_set(err, TRAV_E_INVALID, "drive: NULL argument");
    if (n < 2) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "drive: the path needs >= 2 points");
    trav_status st;
    if ((st = trav_drive_params_check(p, err)) != TRAV_OK) return st;
    int spo = steps_per_obs(p->sim, p->measure, err);
    if (!spo) return TRAV_E_INVALID;
    /* arc lengths; drop repeated points */
    std::vector<double> px, py, ps;
    for (size_t k = 0; k < n; k++) {
        double x = xy[2 * k], y = xy[2 * k + 1];
        if (!std::isfinite(x) || !std::isfinite(y))
            return (trav_status)trav_error_set(err, TRAV_E_NONFINITE, "drive: point %zu is not finite", k + 1);
        if (!trav_hmap_contains(hm, x, y))
            return (trav_status)trav_error_set(err, TRAV_E_RANGE,
                                               "drive: point %zu (%.2f, %.2f) is off the terrain", k + 1, x, y);
        if (!px.empty() && hypot(x - px.back(), y - py.back()) < 1e-6) continue;
        ps.push_back(px.empty() ? 0 : ps.back() + hypot(x - px.back(), y - py.back()));
        px.push_back(x);
        py.push_back(y);
    }
    if (px.size() < 2) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "drive: the path has zero length");
    double total = ps.back();
    const double v = p->speed_mps, hold = p->hold_s, ramp = p->ramp_s;
    double tmax = p->max_time_s > 0 ? p->max_time_s
                                    : hold + ramp + 30.0 + (v > 0 ? 3.0 * total / v : 0.0);
    /* the target speed at time t since the start, and its integral from 0 */
    auto target = [&](double t) {
        if (t < hold || v == 0) return 0.0;
        if (t < hold + ramp) return v * (t - hold) / ramp;
        return v;
    };
    auto target_dist = [&](double t) {
        if (t <= hold || v == 0) return 0.0;
        if (t < hold + ramp) return 0.5 * v * (t - hold) * (t - hold) / ramp;
        return 0.5 * v * ramp + v * (t - hold - ramp);
    };
    auto point_at = [&](double s, double *x, double *y) {
        if (s <= 0) { *x = px[0]; *y = py[0]; return; }
        if (s >= total) { *x = px.back(); *y = py.back(); return; }
        size_t k = 1;
        while (k < ps.size() - 1 && ps[k] < s) k++;
        double f = (s - ps[k - 1]) / (ps[k] - ps[k - 1]);
        *x = px[k - 1] + f * (px[k] - px[k - 1]);
        *y = py[k - 1] + f * (py[k] - py[k - 1]);
    };
    /* nearest arc length, searched forward from the last one (no jumping back:
     * a point behind s_prev on its segment counts as s_prev, so a vehicle that
     * stands or rolls back a little does not skip to the next segment) */
    auto project = [&](double x, double y, double s_prev) {
        double best = s_prev, bd = 1e300;
        for (size_t k = 1; k < ps.size(); k++) {
            if (ps[k] < s_prev - 1e-9) continue;
            double ax = px[k - 1], ay = py[k - 1], bx = px[k] - ax, by = py[k] - ay;
            double L2 = bx * bx + by * by;
            double f = ((x - ax) * bx + (y - ay) * by) / L2;
            if (f < 0) f = 0;
            if (f > 1) f = 1;
            double s = ps[k - 1] + f * (ps[k] - ps[k - 1]);
            double qx = ax + f * bx, qy = ay + f * by;
            if (s < s_prev) {
                s = s_prev;
                point_at(s_prev, &qx, &qy);
            }
            double d = hypot(qx - x, qy - y);
            if (d < bd) { bd = d; best = s; }
            if (ps[k - 1] > s_prev + 3 * p->lookahead_m) break;
        }
        return best;
    };
    const trav_measure_params &mp = p->measure;
    TRY_BEGIN
    trav_sim *sim = nullptr;
    trav_meter *m = nullptr;
    st = trav_sim_create(hm, veh, &p->sim, &sim, err);
    /* the meter gives d_tau, work and A; L, E and the stuck rule are computed
     * here from the target profile (its own speed is only a placeholder) */
    if (st == TRAV_OK) st = trav_meter_create(&mp, v > 0 ? v : 1.0, &m, err);
    trav_pose pose = {px[0], py[0], atan2(py[1] - py[0], px[1] - px[0])};
    int settled = 0;
    if (st == TRAV_OK) st = trav_sim_spawn(sim, &pose, err);
    /* anchored relaxation (as the rest and kick truth maps): the vehicle settles in place,
     * also on a slope, then the anchor lets go with the wheels braked */
    if (st == TRAV_OK) st = trav_sim_set_anchor(sim, 1, err);
    if (st == TRAV_OK) st = trav_sim_relax(sim, &settled, err);
    if (st == TRAV_OK) st = trav_sim_set_anchor(sim, 0, err);
    std::vector<trav_drive_row> queue;
    size_t qhead = 0;
    double t0 = 0;
    if (st == TRAV_OK) {
        trav_sim_state s;
        trav_sim_get_state(sim, &s);
        t0 = s.t_s;
        double cur_target = target(0.0);
        trav_sim_set_speed(sim, cur_target, nullptr);
        trav_sim_set_steer(sim, 0, nullptr);
        const trav_vehicle &vv = *veh;
        double base = vv.front_bogie_x_m - vv.rear_bogie_x_m;
        double s_cur = 0;
        int stop = 0, step = 0, slow = 0;
        while (!stop) {
            trav_sim_get_state(sim, &s);
            double t = s.t_s - t0;
            if (step % spo == 0) {
                s_cur = project(s.pose.x_m, s.pose.y_m, s_cur);
                trav_drive_row row;
                memset(&row, 0, sizeof row);
                row.t_s = t;
                row.x_m = s.pose.x_m;
                row.y_m = s.pose.y_m;
                row.z_m = s.z_m;
                row.heading_rad = s.pose.heading_rad;
                row.speed_mps = sqrt(s.vel_mps[0] * s.vel_mps[0] + s.vel_mps[1] * s.vel_mps[1] +
                                     s.vel_mps[2] * s.vel_mps[2]);
                row.waist_yaw_rad = s.waist_yaw_rad;
                row.s_m = s_cur;
                row.L = row.E = row.A = NAN;
                row.power_w = s.power_w;
                row.target_speed_mps = target(t);
                row.stuck = 0;
                queue.push_back(row);
                trav_meter_obs o = make_obs(s);
                trav_meter_record r;
                int ready = 0;
                trav_meter_observe(m, &o, &r, &ready);
                if (ready && qhead < queue.size()) {
                    trav_drive_row &q = queue[qhead++];
                    /* nominal distance: what the target profile asked for */
                    double d = target_dist(q.t_s + mp.tau_s) - target_dist(q.t_s);
                    double dt = r.m.d_tau_m;
                    if (d > 1e-9 && trav_measure_L(d, dt, mp.sigma, &q.L) == TRAV_OK &&
                        trav_measure_E(r.work_j, dt, mp.e0_j_per_m, mp.motor_efficiency, &q.E) ==
                            TRAV_OK) {
                        slow = dt < mp.stuck_ratio * d ? slow + 1 : 0;
                    } else {
                        q.L = q.E = NAN; /* no distance asked for: undefined */
                        slow = 0;
                    }
                    q.A = r.m.A;
                    q.stuck = slow >= mp.stuck_count;
                    if (on_row(&q, ud)) {
                        st = (trav_status)trav_error_set(err, TRAV_E_CANCELLED, "drive: cancelled");
                        break;
                    }
                    if (q.stuck && !p->keep_going) stop = 1;
                }
                if (p->steer == TRAV_STEER_PURSUIT) {
                    /* pure pursuit: the look-ahead point seen from the joint, steering
                     * the articulation to the curvature of the arc through it */
                    double lx, ly;
                    point_at(s_cur + p->lookahead_m, &lx, &ly);
                    trav_sim_set_steer(sim, trav__pursuit_steer(&s, lx, ly, base), nullptr);
                } /* fixed: the waist stays at its target 0 */
                double gx = px.back(), gy = py.back();
                if (hypot(gx - s.pose.x_m, gy - s.pose.y_m) < p->goal_tol_m && s_cur > total - 2 * p->goal_tol_m) {
                    if (reached) *reached = 1;
                    stop = 1;
                }
                if (t > tmax - 1e-9 || s.overturned || s.off_terrain ||
                    !trav_hmap_contains(hm, s.pose.x_m, s.pose.y_m))
                    stop = 1;
            }
            if (stop) break;
            double tv = target(t);
            if (tv != cur_target) trav_sim_set_speed(sim, cur_target = tv, nullptr);
            if ((st = trav_sim_step(sim, 1, err)) != TRAV_OK) break;
            trav_sim_get_state(sim, &s);
            trav_meter_step(m, p->sim.dt_s, s.power_w, s.accel_mps2);
            step++;
        }
        /* rows whose window did not complete */
        for (; st == TRAV_OK && qhead < queue.size(); qhead++)
            if (on_row(&queue[qhead], ud))
                st = (trav_status)trav_error_set(err, TRAV_E_CANCELLED, "drive: cancelled");
    }
    trav_meter_destroy(m);
    trav_sim_destroy(sim);
    return st;
    TRY_END
}

} /* extern "C" */
