/* What is built on one simulated vehicle: the paper's data collection and
 * path driving (ground-truth maps: sim_truth.cpp).  Every vehicle lives in its own world,
 * so each trajectory depends only on its own seed stream; OpenMP spreads the
 * vehicles over threads with a static partition and results
 * are merged in a fixed order, hence bit-identical for any thread count. */
#include "trav/sim.h"
#include "trav/patch.h"
#include "internal.h"
#include "sim_internal.h"
#include "terrain_noise_internal.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <new>
#include <vector>

namespace {

const double PI = TRAV__PI;

/* The vehicle's random stream (xoshiro256**, lib/terrain_noise.c), seeded as the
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
    int64_t steps = 0;      /* steps of this slot's clock (resumed: from where it went on) */
    double t_used = 0;      /* its time, steps * dt (never accumulated: a resumed
                               slot's clock is the uninterrupted run's, bit for bit) */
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

    Slot() = default;
    Slot(const Slot &) = delete;
    Slot &operator=(const Slot &) = delete;
    ~Slot()
    {
        trav_meter_destroy(meter);
        trav_sim_destroy(sim);
    }
};

/* A status of the simulation that is no outcome of the physics (a spawn
 * that does not fit, a state that became non-finite) but a failure of the
 * run: out of memory above all.  It ends the collection with its status. */
bool hard_failure(int st) { return st != TRAV_OK && st != TRAV_E_RANGE && st != TRAV_E_NONFINITE; }

/* The slot's status and message from a hard failure. */
void fail_slot(Slot &v, int st, const trav_error &e)
{
    v.status = trav_error_set(&v.err, st, "%s", e.msg[0] ? e.msg : trav_strerror(st));
}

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
 * is placed there; TRAV_E_RANGE when no pose fits, the simulation's status
 * for a hard failure.  Depends only on the stream, the
 * terrain and the vehicle, so resuming replays it without any physics. */
trav_status draw_spawn(Slot &v, const trav_hmap *hm, const trav_collect_params &p, trav_error *err)
{
    double xmin, xmax, ymin, ymax;
    trav_hmap_extent(hm, &xmin, &xmax, &ymin, &ymax);
    int ok = 0;
    for (int tries = 0; tries < 100 && !ok; tries++) {
        trav_pose pose;
        pose.x_m = xmin + p.margin_m + v.rng.uniform() * (xmax - xmin - 2 * p.margin_m);
        pose.y_m = ymin + p.margin_m + v.rng.uniform() * (ymax - ymin - 2 * p.margin_m);
        pose.heading_rad = v.rng.uniform() * 2 * PI - PI;
        trav_status st = trav_sim_spawn(v.sim, &pose, err);
        if (hard_failure(st)) return st;
        ok = st == TRAV_OK;
    }
    if (!ok)
        return (trav_status)trav_error_set(err, TRAV_E_RANGE,
                                           "collect: no spawn pose fits on the terrain");
    v.speed = p.speed_min_mps + v.rng.uniform() * (p.speed_max_mps - p.speed_min_mps);
    return TRAV_OK;
}

/* Advance one slot by n_steps steps (or until its time is up; until_release:
 * until its spawn is released, whatever the time). */
void run_slot(Slot &v, int slot, const trav_hmap *hm, const trav_collect_params &p, int spo,
              int64_t n_steps, double t_end, bool until_release = false)
{
    const trav_sim_params &sp = p.sim;
    const double dt = sp.dt_s;
    int relax_max = (int)ceil(sp.relax_max_s / dt), hold = (int)ceil(sp.relax_hold_s / dt);
    for (int64_t i = 0; i < n_steps && (until_release || v.t_used < t_end - 1e-9) &&
                        v.status == TRAV_OK;
         i++) {
        if (v.phase == SPAWN) {
            trav_error e;
            e.msg[0] = 0;
            trav_status sst = draw_spawn(v, hm, p, &e);
            if (sst != TRAV_OK) {
                fail_slot(v, sst, e);
                return;
            }
            v.spawn_id = p.spawn_id_base + v.n_spawns * p.n_vehicles + slot;
            v.n_spawns++;
            v.phase = RELAX;
            v.relax_steps = 0;
            v.calm = 0;
        }
        trav_error e;
        e.msg[0] = 0;
        int st = trav_sim_step(v.sim, 1, &e);
        if (hard_failure(st)) {
            fail_slot(v, st, e);
            return;
        }
        v.steps++;
        v.t_used = (double)v.steps * dt;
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
                if (until_release) return;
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
            const double dt = p->sim.dt_s;
            v.steps = r.release_s >= 0 ? 0 : llround(r.t_s / dt);
            v.t_start = v.t_used = (double)v.steps * dt;
            v.skip = r.skip_records;
            for (int64_t i = 0; i < r.n_spawns && st == TRAV_OK; i++)
                st = draw_spawn(v, hm, *p, err);
            v.n_spawns = r.n_spawns;
            if (st == TRAV_OK && r.release_s >= 0) {
                /* exact resume: that spawn again up to its release (physics only
                 * depends on its pose and speed), then the slot's clock where
                 * the uninterrupted run had it */
                const int64_t relax_max = (int64_t)ceil(p->sim.relax_max_s / dt);
                run_slot(v, k, hm, *p, spo, relax_max + 2, 0, true);
                if (hard_failure(v.status))
                    st = (trav_status)trav_error_set(err, v.status, "%s", v.err.msg);
                else if (v.status != TRAV_OK || v.phase != DRIVE || v.n_spawns != r.n_spawns + 1)
                    st = (trav_status)trav_error_set(
                        err, TRAV_E_INTERNAL,
                        "collect: resuming vehicle %d: its spawn %lld did not settle as it did "
                        "(a dataset of another simulator?)", k, (long long)r.n_spawns);
                int64_t rel = llround(r.release_s / dt);
                v.t_start = (double)(v.steps < rel ? rel - v.steps : 0) * dt;
                v.steps = rel;
                v.t_used = v.t_release = (double)rel * dt;
            }
        }
    }
    trav_collect_stats S;
    memset(&S, 0, sizeof S);
    /* ~1 s of simulated time per block; blocks are aligned on the slots' clocks
     * (block m ends at step (m + 1) x block), so a resumed run hands records
     * over in the uninterrupted run's order */
    const int64_t block = llround(1.0 / p->sim.dt_s);
    /* slots that start later (resumed runs) finish earlier and idle */
    auto all_done = [&]() {
        for (const Slot &v : slots)
            if (v.t_used < p->duration_s - 1e-9) return false;
        return true;
    };
    int64_t m = INT64_MAX; /* the first block a slot still has to run */
    for (const Slot &v : slots) m = std::min(m, v.steps / block);
    auto block_time = [&](int64_t b) { return std::min((double)(b * block) * p->sim.dt_s, p->duration_s); };
    int nt = trav__threads(p->n_threads);
    if (nt > nv) nt = nv;
    bool last = all_done();
    if (st == TRAV_OK && !last && progress && progress(block_time(m), p->duration_s, pud))
        st = (trav_status)trav_error_set(err, TRAV_E_CANCELLED, "collect: cancelled");
    while (st == TRAV_OK && !last) {
        double t_end = p->duration_s;
        const int64_t target = (m + 1) * block;
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(nt)
#endif
        for (int k = 0; k < nv; k++) {
            Slot &v = slots[(size_t)k];
            if (v.steps >= target) continue; /* resumed further on: idles */
            /* no exception leaves the parallel region */
            try {
                run_slot(v, k, hm, *p, spo, target - v.steps, t_end);
            } catch (const std::bad_alloc &) {
                v.status = trav_error_set(&v.err, TRAV_E_NOMEM, "collect: out of memory");
            } catch (...) {
                v.status = trav_error_set(&v.err, TRAV_E_INTERNAL, "collect: internal error");
            }
        }
        m++;
        double t_done = block_time(m);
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
    } /* the slots' sims and meters go with them (~Slot), also on a throw */
    if (stats) *stats = S;
    return st;
    TRY_END
}

} /* extern "C" */

/* ---- drive (docs/driving.md) ---- */

namespace {

/* The polyline to drive: repeated points dropped, arc lengths, and the
 * per-point speeds (the segment starting at a point; empty: none). */
struct Path {
    std::vector<double> x, y, s, v;
    double total = 0;

    trav_status build(const trav_hmap *hm, const double *xy, const double *speed, size_t n,
                      trav_error *err)
    {
        for (size_t k = 0; k < n; k++) {
            double qx = xy[2 * k], qy = xy[2 * k + 1];
            if (!std::isfinite(qx) || !std::isfinite(qy))
                return (trav_status)trav_error_set(err, TRAV_E_NONFINITE, "drive: point %zu is not finite", k + 1);
            if (!trav_hmap_contains(hm, qx, qy))
                return (trav_status)trav_error_set(err, TRAV_E_RANGE,
                                                   "drive: point %zu (%.2f, %.2f) is off the terrain", k + 1, qx, qy);
            if (!x.empty() && hypot(qx - x.back(), qy - y.back()) < 1e-6) {
                if (speed) v.back() = speed[k]; /* the segment that starts here is the next one */
                continue;
            }
            s.push_back(x.empty() ? 0 : s.back() + hypot(qx - x.back(), qy - y.back()));
            x.push_back(qx);
            y.push_back(qy);
            if (speed) v.push_back(speed[k]);
        }
        if (x.size() < 2) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "drive: the path has zero length");
        total = s.back();
        return TRAV_OK;
    }

    /* the segment k (from point k - 1 to k) that holds arc length a */
    size_t segment(double a) const
    {
        size_t k = (size_t)(std::upper_bound(s.begin(), s.end(), a) - s.begin());
        return k < 1 ? 1 : k > s.size() - 1 ? s.size() - 1 : k;
    }

    void point_at(double a, double *qx, double *qy) const
    {
        if (a <= 0) { *qx = x[0]; *qy = y[0]; return; }
        if (a >= total) { *qx = x.back(); *qy = y.back(); return; }
        size_t k = segment(a);
        double f = (a - s[k - 1]) / (s[k] - s[k - 1]);
        *qx = x[k - 1] + f * (x[k] - x[k - 1]);
        *qy = y[k - 1] + f * (y[k] - y[k - 1]);
    }

    double heading_of(size_t k) const { return atan2(y[k] - y[k - 1], x[k] - x[k - 1]); }

    /* nearest arc length, searched forward from s_prev up to reach beyond it (no
     * jumping back: a point behind s_prev on its segment counts as s_prev, so a
     * vehicle that stands or rolls back a little does not skip to the next
     * segment); *dist: the distance to it */
    double project(double qx, double qy, double s_prev, double reach, double *dist) const
    {
        double best = s_prev, bd = 1e300;
        for (size_t k = 1; k < s.size(); k++) {
            if (s[k] < s_prev - 1e-9) continue;
            double ax = x[k - 1], ay = y[k - 1], bx = x[k] - ax, by = y[k] - ay;
            double f = ((qx - ax) * bx + (qy - ay) * by) / (bx * bx + by * by);
            f = f < 0 ? 0 : f > 1 ? 1 : f;
            double a = s[k - 1] + f * (s[k] - s[k - 1]);
            double cx = ax + f * bx, cy = ay + f * by;
            if (a < s_prev) {
                a = s_prev;
                point_at(s_prev, &cx, &cy);
            }
            double d = hypot(cx - qx, cy - qy);
            if (d < bd) { bd = d; best = a; }
            if (s[k - 1] > s_prev + reach) break;
        }
        *dist = bd;
        return best;
    }

    /* signed turn (rad) at vertex k, 0 < k < n - 1 */
    double turn_at(size_t k) const
    {
        double d = heading_of(k + 1) - heading_of(k);
        while (d > PI) d -= 2 * PI;
        while (d < -PI) d += 2 * PI;
        return d;
    }

    /* |net turn| of the vertices in (a, b] */
    double net_turn(double a, double b) const
    {
        double sum = 0;
        for (size_t k = 1; k + 1 < s.size(); k++)
            if (s[k] > a && s[k] <= b) sum += turn_at(k);
        return fabs(sum);
    }

    /* the turning near a, for the adaptive look-ahead: the largest |turn| of
     * the vertices within (a - back, a + ahead], each weighted by how near it
     * is (1 from a - back / 2 to a + fade, falling linearly to 0 at
     * a + ahead and at a - back), so that the look-ahead changes continuously
     * along the path */
    double turn_near(double a, double back, double fade, double ahead) const
    {
        double worst = 0;
        for (size_t k = 1; k + 1 < s.size(); k++) {
            double e = s[k] - a;
            if (e <= -back || e > ahead) continue;
            double w = e > fade ? (ahead - e) / (ahead - fade) : e < -back / 2 ? (e + back) / (back / 2) : 1;
            worst = std::max(worst, w * fabs(turn_at(k)));
        }
        return worst;
    }
};

/* The speed limit along the path on a grid of DS: each cell's planned speed
 * (the slowest segment overlapping it), in the adaptive mode also
 * sqrt(a_lat R) in turns, then lowered ahead of every slower cell so that
 * decelerating at accel_mps2 reaches it there. */
struct SpeedLimit {
    static constexpr double DS = 0.25;
    std::vector<double> lim;

    void build(const Path &P, const trav_drive_params &p, double v_const, double r_min)
    {
        size_t nc = (size_t)ceil(P.total / DS) + 1;
        lim.assign(nc, v_const);
        for (size_t i = 0; i < nc; i++) {
            double a = i * DS, b = a + DS;
            if (!P.v.empty()) {
                double v = 1e300; /* the slowest segment overlapping [a, b) */
                for (size_t k = P.segment(a); k < P.s.size() && P.s[k - 1] < b; k++)
                    v = std::min(v, P.v[k - 1]);
                lim[i] = v;
            }
            if (p.steer == TRAV_STEER_ADAPTIVE) {
                /* the path's radius: its net turn over a window of the
                 * vehicle's turning radius centred on the cell */
                double w = std::max(r_min, 2.0);
                double turn = P.net_turn(a - w / 2, a + w / 2);
                double R = turn > 1e-9 ? std::max(r_min, w / turn) : 1e300;
                lim[i] = std::min(lim[i], sqrt(p.lat_accel_mps2 * R));
            }
        }
        for (size_t i = nc - 1; i-- > 0;)
            lim[i] = std::min(lim[i], sqrt(lim[i + 1] * lim[i + 1] + 2 * p.accel_mps2 * DS));
    }

    double at(double a) const
    {
        long i = (long)floor(a / DS);
        return lim[(size_t)(i < 0 ? 0 : i >= (long)lim.size() ? (long)lim.size() - 1 : i)];
    }

    /* time to drive the path at the limit */
    double nominal_time(double total) const
    {
        double t = 0;
        for (size_t i = 0; i < lim.size(); i++) {
            double len = std::min(DS, total - i * DS);
            if (lim[i] > 0 && len > 0) t += len / lim[i];
        }
        return t;
    }
};

/* The route energy (trav_drive_summary): net motor work per window of tau from
 * the brake release, negative windows counting 0. */
struct EnergyMeter {
    int steps_per_window = 60, in_window = 0;
    double closed = 0, open = 0, positive = 0;

    void step(double power_w, double dt)
    {
        open += power_w * dt;
        if (power_w > 0) positive += power_w * dt;
        if (++in_window == steps_per_window) {
            closed += std::max(0.0, open);
            open = 0;
            in_window = 0;
        }
    }
    double energy() const { return closed + std::max(0.0, open); }
};

class Drive {
  public:
    Drive(const trav_hmap *hm, const trav_vehicle *veh, const trav_drive_params &p, const Path &P,
          trav_drive_row_fn on_row, void *ud)
        : hm_(hm), veh_(veh), p_(p), P_(P), on_row_(on_row), ud_(ud)
    {
    }
    ~Drive()
    {
        trav_meter_destroy(m_);
        trav_sim_destroy(sim_);
    }
    trav_status run(trav_drive_summary *out, trav_error *err);

  private:
    const trav_hmap *hm_;
    const trav_vehicle *veh_;
    const trav_drive_params &p_;
    const Path &P_;
    trav_drive_row_fn on_row_;
    void *ud_;
    trav_sim *sim_ = nullptr;
    trav_meter *m_ = nullptr;
    SpeedLimit limit_;
    EnergyMeter energy_;
    std::vector<trav_drive_row> rows_;
    std::vector<double> dist_;  /* integral of the target up to each row */
    size_t qhead_ = 0;
    double r_min_ = 0, t0_ = 0, tmax_ = 0, base_ = 0, v_cmd_ = 0, target_dist_ = 0, s_cur_ = 0;
    int slow_ = 0, spo_ = 0, stop_ = -1;
    mutable double goal_d_min_ = INFINITY; /* closest to the goal once past the path's end */
    trav_drive_summary S_;

    trav_status start(trav_error *err);
    double ramp_factor(double t) const;
    double target(double t, double dt);
    void add_row(const trav_sim_state &s, double t);
    trav_status complete_window(const trav_meter_record &r, trav_error *err);
    trav_status emit(trav_drive_row &q, trav_error *err);
    double adaptive_lookahead() const;
    void lookahead_point(double la, double *lx, double *ly) const;
    void steer(const trav_sim_state &s, double t);
    int why_stop(const trav_sim_state &s, double t) const;
    void finish(trav_drive_summary *out);
};

double Drive::ramp_factor(double t) const
{
    if (t < p_.hold_s) return 0;
    if (t < p_.hold_s + p_.ramp_s) return (t - p_.hold_s) / p_.ramp_s;
    return 1;
}

/* the target for the step that starts at t: the start's ramp times the
 * profile command, which follows the speed limit at the joint and rises at
 * most at accel_mps2 */
double Drive::target(double t, double dt)
{
    double lim = limit_.at(s_cur_);
    v_cmd_ = std::min(lim, v_cmd_ + p_.accel_mps2 * dt);
    return ramp_factor(t) * v_cmd_;
}

trav_status Drive::start(trav_error *err)
{
    const trav_measure_params &mp = p_.measure;
    if (!(spo_ = steps_per_obs(p_.sim, mp, err))) return TRAV_E_INVALID;
    if (p_.steer == TRAV_STEER_ADAPTIVE && trav_vehicle_turn_radius(veh_, &r_min_) != TRAV_OK)
        r_min_ = 0; /* a vehicle that cannot turn: the path's own radius */
    limit_.build(P_, p_, p_.speed_mps, r_min_);
    double tn = limit_.nominal_time(P_.total);
    tmax_ = p_.max_time_s > 0 ? p_.max_time_s : p_.hold_s + p_.ramp_s + 30.0 + 3.0 * tn;
    energy_.steps_per_window = (int)llround(mp.tau_s / p_.sim.dt_s);
    base_ = veh_->front_bogie_x_m - veh_->rear_bogie_x_m;
    trav_status st = trav_sim_create(hm_, veh_, &p_.sim, &sim_, err);
    /* the meter gives d_tau, work and A; L, E and the stuck rule are computed
     * here from the target profile (its own speed is only a placeholder) */
    if (st == TRAV_OK) st = trav_meter_create(&mp, p_.speed_mps > 0 ? p_.speed_mps : 1.0, &m_, err);
    trav_pose pose = {P_.x[0], P_.y[0], atan2(P_.y[1] - P_.y[0], P_.x[1] - P_.x[0])};
    int settled = 0;
    if (st == TRAV_OK) st = trav_sim_spawn(sim_, &pose, err);
    /* anchored relaxation (as the rest and kick truth maps): the vehicle settles in place,
     * also on a slope, then the anchor lets go with the wheels braked */
    if (st == TRAV_OK) st = trav_sim_set_anchor(sim_, 1, err);
    if (st == TRAV_OK) st = trav_sim_relax(sim_, &settled, err);
    if (st == TRAV_OK) st = trav_sim_set_anchor(sim_, 0, err);
    if (st != TRAV_OK) return st;
    trav_sim_state s;
    trav_sim_get_state(sim_, &s);
    t0_ = s.t_s;
    v_cmd_ = limit_.at(0);
    trav_sim_set_steer(sim_, 0, nullptr);
    memset(&S_, 0, sizeof S_);
    S_.path_length_m = P_.total;
    S_.min_L = S_.first_stuck_t_s = NAN;
    return TRAV_OK;
}

void Drive::add_row(const trav_sim_state &s, double t)
{
    double off = 0;
    s_cur_ = P_.project(s.pose.x_m, s.pose.y_m, s_cur_, 3 * p_.lookahead_m, &off);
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
    row.s_m = s_cur_;
    row.L = row.E = row.A = NAN;
    row.power_w = s.power_w;
    row.target_speed_mps = ramp_factor(t) * v_cmd_;
    row.energy_j = energy_.energy();
    row.offline_m = off;
    if (!rows_.empty() && t > p_.hold_s + 1e-9) {
        const trav_drive_row &b = rows_.back();
        S_.distance_m += sqrt((row.x_m - b.x_m) * (row.x_m - b.x_m) +
                              (row.y_m - b.y_m) * (row.y_m - b.y_m) + (row.z_m - b.z_m) * (row.z_m - b.z_m));
    }
    if (off > S_.offline_max_m) S_.offline_max_m = off;
    rows_.push_back(row);
    dist_.push_back(target_dist_);
}

trav_status Drive::emit(trav_drive_row &q, trav_error *err)
{
    S_.rows++;
    if (on_row_ && on_row_(&q, ud_))
        return (trav_status)trav_error_set(err, TRAV_E_CANCELLED, "drive: cancelled");
    return TRAV_OK;
}

/* the window that started at row qhead_ is complete: its L, E, A and the stuck rule */
trav_status Drive::complete_window(const trav_meter_record &r, trav_error *err)
{
    const trav_measure_params &mp = p_.measure;
    trav_drive_row &q = rows_[qhead_];
    /* nominal distance: what the target profile asked for */
    double d = target_dist_ - dist_[qhead_];
    double dt = r.m.d_tau_m;
    qhead_++;
    if (d > 1e-9 && trav_measure_L(d, dt, mp.sigma, &q.L) == TRAV_OK &&
        trav_measure_E(r.work_j, dt, mp.e0_j_per_m, mp.motor_efficiency, &q.E) == TRAV_OK) {
        /* windows that start in the hold or the ramp (the vehicle still
         * getting going) do not count towards the stuck rule */
        slow_ = q.t_s >= p_.hold_s + p_.ramp_s - 1e-9 && dt < mp.stuck_ratio * d ? slow_ + 1 : 0;
        if (q.t_s >= p_.hold_s + p_.ramp_s - 1e-9 && (std::isnan(S_.min_L) || q.L < S_.min_L))
            S_.min_L = q.L; /* the start's hold and ramp excluded */
    } else {
        q.L = q.E = NAN; /* no distance asked for: undefined */
        slow_ = 0;
    }
    q.A = r.m.A;
    q.stuck = slow_ >= mp.stuck_count;
    if (q.stuck && std::isnan(S_.first_stuck_t_s)) S_.first_stuck_t_s = q.t_s;
    if (q.stuck && !p_.keep_going && stop_ < 0) stop_ = TRAV_DRIVE_STUCK;
    return emit(q, err);
}

/* adaptive: shorter near a turn, from lookahead_m on a straight to
 * lookahead_min_m within lookahead_min_m of a vertex turning 45 degrees or
 * more (Path::turn_near; equal by default: docs/driving.md) */
double Drive::adaptive_lookahead() const
{
    double la = p_.lookahead_m, lmin = std::min(p_.lookahead_min_m, la);
    if (lmin < la) {
        double turn = P_.turn_near(s_cur_, lmin, lmin, 2 * la);
        la -= (la - lmin) * std::min(1.0, turn / (PI / 4));
    }
    return la;
}

/* the look-ahead point la ahead of the joint's arc length; adaptive: past the
 * end it goes on along the last segment (a point closing in on the joint, as
 * pursuit's clamped one does, makes the waist swing the joint aside) */
void Drive::lookahead_point(double la, double *lx, double *ly) const
{
    P_.point_at(s_cur_ + la, lx, ly);
    if (p_.steer != TRAV_STEER_ADAPTIVE || s_cur_ + la <= P_.total) return;
    size_t k = P_.s.size() - 1;
    double e = s_cur_ + la - P_.total, len = P_.s[k] - P_.s[k - 1];
    *lx += e * (P_.x[k] - P_.x[k - 1]) / len;
    *ly += e * (P_.y[k] - P_.y[k - 1]) / len;
}

void Drive::steer(const trav_sim_state &s, double t)
{
    if (p_.steer == TRAV_STEER_FIXED) return; /* the waist stays at its target 0 */
    /* adaptive: no steering on the spot; while braked the waist stays where it
     * is asked to be (0 at the start): turning it would swing the joint aside */
    if (p_.steer == TRAV_STEER_ADAPTIVE && ramp_factor(t) * v_cmd_ <= 0) return;
    double la = p_.steer == TRAV_STEER_ADAPTIVE ? adaptive_lookahead() : p_.lookahead_m;
    double lx, ly;
    lookahead_point(la, &lx, &ly);
    /* pure pursuit: the arc from the joint through the look-ahead point */
    double g = p_.steer == TRAV_STEER_ADAPTIVE
                   ? trav__pursuit_steer_articulated(&s, lx, ly, veh_->front_bogie_x_m,
                                                     -veh_->rear_bogie_x_m, veh_->waist_yaw_limit_rad)
                   : trav__pursuit_steer(&s, lx, ly, base_);
    trav_sim_set_steer(sim_, g, nullptr);
}

int Drive::why_stop(const trav_sim_state &s, double t) const
{
    double gx = P_.x.back(), gy = P_.y.back();
    double dg = hypot(gx - s.pose.x_m, gy - s.pose.y_m);
    if (dg < p_.goal_tol_m && s_cur_ > P_.total - 2 * p_.goal_tol_m)
        return TRAV_DRIVE_GOAL;
    if (s_cur_ >= P_.total - 1e-6) { /* past the end: missed once it moves away from the goal */
        goal_d_min_ = std::min(goal_d_min_, dg);
        if (dg > goal_d_min_ + 1.0) return TRAV_DRIVE_MISSED;
    }
    if (s.overturned) return TRAV_DRIVE_OVERTURN;
    if (s.off_terrain || !trav_hmap_contains(hm_, s.pose.x_m, s.pose.y_m)) return TRAV_DRIVE_BOUNDARY;
    if (s.max_body_speed_mps > p_.sim.max_speed_mps) return TRAV_DRIVE_UNSTABLE;
    if (stop_ >= 0) return stop_;
    if (t > tmax_ - 1e-9) return TRAV_DRIVE_TIMEOUT;
    return -1;
}

void Drive::finish(trav_drive_summary *out)
{
    const trav_drive_row &e = rows_.back();
    S_.stop = stop_;
    S_.reached = stop_ == TRAV_DRIVE_GOAL;
    S_.t_s = e.t_s;
    S_.x_m = e.x_m;
    S_.y_m = e.y_m;
    S_.heading_rad = e.heading_rad;
    S_.s_m = e.s_m;
    S_.time_s = std::max(0.0, e.t_s - p_.hold_s);
    S_.energy_j = energy_.energy();
    S_.positive_work_j = energy_.positive;
    /* the steering in the last 5 s */
    double travel = 0, t_first = e.t_s;
    for (size_t k = rows_.size(); k-- > 0 && rows_[k].t_s >= e.t_s - 5 - 1e-9;) {
        S_.waist_max_rad = std::max(S_.waist_max_rad, fabs(rows_[k].waist_yaw_rad));
        if (k + 1 < rows_.size()) travel += fabs(rows_[k + 1].waist_yaw_rad - rows_[k].waist_yaw_rad);
        t_first = rows_[k].t_s;
    }
    S_.steer_rate_rad_s = e.t_s - t_first > 1e-9 ? travel / (e.t_s - t_first) : 0;
    if (out) *out = S_;
}

trav_status Drive::run(trav_drive_summary *out, trav_error *err)
{
    trav_status st = start(err);
    if (st != TRAV_OK) return st;
    const double dt = p_.sim.dt_s;
    double cur = -1;
    trav_sim_state s;
    trav_sim_get_state(sim_, &s);
    for (int step = 0;; step++) {
        double t = s.t_s - t0_;
        if (step % spo_ == 0) {
            add_row(s, t);
            trav_meter_obs o = make_obs(s);
            trav_meter_record r;
            int ready = 0;
            trav_meter_observe(m_, &o, &r, &ready);
            if (ready && qhead_ < rows_.size() && (st = complete_window(r, err)) != TRAV_OK) return st;
            steer(s, t);
            if ((stop_ = why_stop(s, t)) >= 0) break;
        }
        double tv = target(t, dt);
        if (tv != cur) trav_sim_set_speed(sim_, cur = tv, nullptr);
        target_dist_ += tv * dt;
        trav_error e;
        e.msg[0] = 0;
        trav_status sst = trav_sim_step(sim_, 1, &e);
        if (hard_failure(sst)) /* out of memory: no summary */
            return (trav_status)trav_error_set(err, sst, "%s", e.msg[0] ? e.msg : trav_strerror(sst));
        if (sst != TRAV_OK) {
            stop_ = TRAV_DRIVE_UNSTABLE; /* the state is gone: the summary keeps the last row */
            break;
        }
        trav_sim_get_state(sim_, &s);
        trav_meter_step(m_, dt, s.power_w, s.accel_mps2);
        if (t >= p_.hold_s - 1e-9) energy_.step(s.power_w, dt);
    }
    /* rows whose window did not complete */
    for (; qhead_ < rows_.size(); qhead_++)
        if ((st = emit(rows_[qhead_], err)) != TRAV_OK) return st;
    finish(out);
    return TRAV_OK;
}

} // namespace

extern "C" {

trav_status trav_sim_drive_run(const trav_hmap *hm, const trav_vehicle *veh, const trav_drive_params *p,
                               const double *xy, const double *speed, size_t n, trav_drive_row_fn on_row,
                               void *ud, trav_drive_summary *summary, trav_error *err)
{
    if (!hm || !veh || !p || !xy)
        return (trav_status)trav_error_set(err, TRAV_E_INVALID, "drive: NULL argument");
    if (n < 2) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "drive: the path needs >= 2 points");
    trav_status st;
    if ((st = trav_drive_params_check(p, err)) != TRAV_OK) return st;
    if ((st = trav_drive_profile_check(speed, n, err)) != TRAV_OK) return st;
    TRY_BEGIN
    Path P;
    if ((st = P.build(hm, xy, speed, n, err)) != TRAV_OK) return st;
    Drive d(hm, veh, *p, P, on_row, ud);
    return d.run(summary, err);
    TRY_END
}

trav_status trav_sim_drive(const trav_hmap *hm, const trav_vehicle *veh, const trav_drive_params *p,
                           const double *xy, size_t n, trav_drive_row_fn on_row, void *ud,
                           int *reached, trav_error *err)
{
    if (reached) *reached = 0;
    if (!on_row) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "drive: NULL argument");
    trav_drive_summary S;
    trav_status st = trav_sim_drive_run(hm, veh, p, xy, nullptr, n, on_row, ud, &S, err);
    if (st != TRAV_OK) return st;
    if (reached) *reached = S.reached;
    if (S.stop == TRAV_DRIVE_UNSTABLE)
        return (trav_status)trav_error_set(err, TRAV_E_NONFINITE,
                                           "drive: the simulation became unstable at t = %.2f s", S.t_s);
    return TRAV_OK;
}

} /* extern "C" */
