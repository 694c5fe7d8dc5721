/* Ground-truth maps (trav/sim.h, docs/truth.md): for every grid point, one
 * window of the target speed started by one of three protocols.
 *
 *   run-up  spawned runup_m before the point, settled free, driven at the
 *           target speed as collect drives; the window starts at the step
 *           in which the articulation joint crosses the line through the
 *           point perpendicular to the heading.  Where the grid has lines
 *           along the heading (headings on multiples of 45 deg) one drive
 *           serves every point of a line, and is spawned anew, runup_m
 *           before the first point it has not served, where it ends early.
 *   rest    anchored drop, settle, release, target speed: the paper's.
 *   kick    anchored drop, trav_sim_relax, release with trav_sim_kick.
 *
 * Units of work are lines of points (a line of one point where there are
 * no lines); OpenMP spreads them over threads with a static partition, each
 * writes only its own points, and the offsets of the repeats come from the
 * stream of (line, repeat), so the maps do not depend on the thread count. */
#include "trav/sim.h"
#include "trav/patch.h"
#include "internal.h"
#include "sim_internal.h"
#include "terrain_noise_internal.h"

#include <cmath>
#include <cstring>
#include <new>
#include <stdexcept>
#include <vector>

namespace {

const double PI = TRAV__PI;

double wrap(double a)
{
    while (a > PI) a -= 2 * PI;
    while (a < -PI) a += 2 * PI;
    return a;
}

int steps_per_obs(const trav_sim_params &sp, const trav_measure_params &mp, trav_error *err)
{
    double n = 1.0 / (sp.dt_s * mp.obs_rate_hz);
    int k = (int)llround(n);
    if (k < 1 || fabs(n - k) > 1e-6) {
        trav_error_set(err, TRAV_E_INVALID,
                       "truth: the observation period 1/%g s is not a whole number of steps of "
                       "%g s", mp.obs_rate_hz, sp.dt_s);
        return 0;
    }
    return k;
}

/* A status of the simulation that is no outcome of the physics (those are
 * OK, a spawn that does not fit: RANGE, an explosion: NONFINITE) is a
 * failure of the whole map: thrown (out of memory as std::bad_alloc) to the
 * line's catch in the parallel loop, which reports it. */
int check_sim(int st)
{
    if (st == TRAV_OK || st == TRAV_E_RANGE || st == TRAV_E_NONFINITE) return st;
    if (st == TRAV_E_NOMEM) throw std::bad_alloc();
    throw std::runtime_error(trav_status_name(st));
}

/* One simulation's outcome. */
struct Run {
    float v[3] = {NAN, NAN, NAN};
    int reason = TRAV_TRUTH_VALID;
    double drift_m = 0, heading_err_rad = 0, along_m = 0;
};

/* What one thread owns: a vehicle, meters (one per open window, grown on
 * demand) and its share of the statistics. */
struct Worker {
    trav_sim *sim = nullptr;
    std::vector<trav_meter *> meters;
    double sim_time_s = 0;
    uint64_t spawns = 0;
    Worker() = default;
    Worker(const Worker &) = delete;
    Worker &operator=(const Worker &) = delete;
    ~Worker()
    {
        trav_sim_destroy(sim);
        for (trav_meter *m : meters) trav_meter_destroy(m);
    }
    trav_meter *meter(size_t k, const trav_measure_params &mp, double v)
    {
        while (meters.size() <= k) {
            /* the slot first: a meter created and then not stored (the
             * push_back throwing) would leak */
            meters.push_back(nullptr);
            if (trav_meter_create(&mp, v, &meters.back(), nullptr) != TRAV_OK) {
                meters.pop_back();
                throw std::bad_alloc();
            }
        }
        return meters[k];
    }
};

struct Ctx {
    const trav_hmap *hm;
    const trav_truth_params *p;
    int spo;  /* steps per observation */
    int win;  /* observations per window */
};

/* One step with the failure checks every protocol shares. */
int step_checked(Worker &w, const Ctx &c, trav_sim_state *s)
{
    int st = check_sim(trav_sim_step(w.sim, 1, nullptr));
    w.sim_time_s += c.p->sim.dt_s;
    trav_sim_get_state(w.sim, s);
    if (st != TRAV_OK || !(s->max_body_speed_mps <= c.p->sim.max_speed_mps)) return TRAV_TRUTH_UNSTABLE;
    return TRAV_TRUTH_VALID;
}

/* Settle (run-up and rest): every body that bears on the ground slower than
 * relax_speed_mps for relax_hold_s, within relax_max_s (docs/truth.md). */
int settle(Worker &w, const Ctx &c)
{
    const trav_sim_params &sp = c.p->sim;
    int n_max = (int)ceil(sp.relax_max_s / sp.dt_s), n_hold = (int)ceil(sp.relax_hold_s / sp.dt_s);
    int calm = 0;
    for (int i = 0; i < n_max; i++) {
        trav_sim_state s;
        int r = step_checked(w, c, &s);
        if (r != TRAV_TRUTH_VALID) return r;
        if (s.overturned) return TRAV_TRUTH_OVERTURN;
        calm = s.settle_speed_mps < sp.relax_speed_mps && s.n_contacts > 0 ? calm + 1 : 0;
        if (calm >= n_hold && i >= 10) return TRAV_TRUTH_VALID;
    }
    return TRAV_TRUTH_UNSETTLED;
}

/* The window from the vehicle's present state (kick and rest). */
void window_from_here(Worker &w, const Ctx &c, Run &out)
{
    const trav_truth_params &p = *c.p;
    trav_meter *m = w.meter(0, p.measure, p.speed_mps);
    trav_meter_reset(m, p.speed_mps);
    trav_sim_state s;
    trav_sim_get_state(w.sim, &s);
    trav_meter_obs o = trav__meter_obs(&s);
    trav_meter_record r0;
    int ready0 = 0;
    trav_meter_observe(m, &o, &r0, &ready0);
    for (int k = 0; k < c.win; k++) {
        for (int q = 0; q < c.spo; q++) {
            int st = check_sim(trav_sim_step(w.sim, 1, nullptr));
            w.sim_time_s += p.sim.dt_s;
            if (st != TRAV_OK) {
                out.reason = TRAV_TRUTH_UNSTABLE;
                return;
            }
            trav_sim_get_state(w.sim, &s);
            trav_meter_step(m, p.sim.dt_s, s.power_w, s.accel_mps2);
        }
        if (s.off_terrain) {
            out.reason = TRAV_TRUTH_BOUNDARY;
            return;
        }
        o = trav__meter_obs(&s);
        trav_meter_record r;
        int ready = 0;
        trav_meter_observe(m, &o, &r, &ready);
        if (ready) {
            out.v[0] = (float)r.m.L;
            out.v[1] = (float)r.m.E;
            out.v[2] = (float)r.m.A;
        }
    }
}

/* kick (the protocol before run-up, kept step for step) and rest. */
void run_anchored(Worker &w, const Ctx &c, const trav_pose &pose, Run &out)
{
    const trav_truth_params &p = *c.p;
    if (!trav_patch_valid(c.hm, &pose) || check_sim(trav_sim_spawn(w.sim, &pose, nullptr)) != TRAV_OK) {
        out.reason = TRAV_TRUTH_NOFIT;
        return;
    }
    w.spawns++;
    check_sim(trav_sim_set_anchor(w.sim, 1, nullptr));
    if (p.start == TRAV_TRUTH_KICK) {
        int settled = 0;
        trav_sim_state s0;
        trav_sim_get_state(w.sim, &s0);
        int st = check_sim(trav_sim_relax(w.sim, &settled, nullptr));
        trav_sim_state s1;
        trav_sim_get_state(w.sim, &s1);
        w.sim_time_s += s1.t_s - s0.t_s;
        if (st != TRAV_OK) {
            out.reason = TRAV_TRUTH_UNSTABLE;
            return;
        }
        if (!settled) {
            out.reason = TRAV_TRUTH_UNSETTLED;
            return;
        }
        check_sim(trav_sim_set_anchor(w.sim, 0, nullptr));
        trav_sim_set_speed(w.sim, p.speed_mps, nullptr);
        trav_sim_kick(w.sim, p.speed_mps, nullptr);
    } else {
        int r = settle(w, c);
        if (r != TRAV_TRUTH_VALID) {
            out.reason = r;
            return;
        }
        check_sim(trav_sim_set_anchor(w.sim, 0, nullptr));
        trav_sim_set_speed(w.sim, p.speed_mps, nullptr);
    }
    window_from_here(w, c, out);
}

/* An open run-up window. */
struct Open {
    size_t point;  /* index in the line */
    trav_meter *m;
    int steps, obs;
};

/* Run-up along a line of points (pts: map positions in driving order, one
 * or more).  Fills runs[k] for every point. */
void run_line(Worker &w, const Ctx &c, const std::vector<trav_pose> &pts, trav__rng *rng,
              std::vector<Run> &runs)
{
    const trav_truth_params &p = *c.p;
    const double h = p.heading_rad, ux = cos(h), uy = sin(h), v = p.speed_mps, dt = p.sim.dt_s;
    const size_t m = pts.size();
    size_t k = 0; /* first point not served yet */
    while (k < m) {
        if (!trav_patch_valid(c.hm, &pts[k])) {
            runs[k++].reason = TRAV_TRUTH_NOFIT;
            continue;
        }
        /* spawn runup_m before point k, offset by the jitter */
        double jx = 0, jy = 0;
        if (p.jitter_m > 0) {
            double r = p.jitter_m * sqrt(trav__rng_uniform(rng)), a = 2 * PI * trav__rng_uniform(rng);
            jx = r * cos(a);
            jy = r * sin(a);
        }
        trav_pose sp = {pts[k].x_m - p.runup_m * ux + jx, pts[k].y_m - p.runup_m * uy + jy, h};
        if (check_sim(trav_sim_spawn(w.sim, &sp, nullptr)) != TRAV_OK) {
            runs[k++].reason = TRAV_TRUTH_RUNUP_OFF;
            continue;
        }
        w.spawns++;
        int r = settle(w, c);
        if (r != TRAV_TRUTH_VALID) {
            runs[k++].reason = r;
            continue;
        }
        /* drive as collect does: the target speed on every wheel, waist
         * locked straight; its meter runs the stuck rule */
        const size_t k_first = k;
        trav_sim_set_speed(w.sim, v, nullptr);
        trav_meter *dm = w.meter(0, p.measure, v);
        trav_meter_reset(dm, v);
        trav_sim_state s;
        trav_sim_get_state(w.sim, &s);
        trav_meter_obs o = trav__meter_obs(&s);
        trav_meter_record rec;
        int ready = 0;
        trav_meter_observe(dm, &o, &rec, &ready);
        std::vector<Open> open;
        int end = TRAV_TRUTH_VALID; /* why this drive stops serving points */
        bool hard = false;          /* ... and its open windows are lost too */
        long step = 0;
        double t_event = 0, gap = p.runup_m;
        while (true) {
            int st = step_checked(w, c, &s);
            step++;
            double t = step * dt;
            if (st != TRAV_TRUTH_VALID) {
                end = st;
                hard = true;
                break;
            }
            if (s.off_terrain) {
                end = TRAV_TRUTH_BOUNDARY;
                hard = true;
                break;
            }
            trav_meter_step(dm, dt, s.power_w, s.accel_mps2);
            for (Open &q : open) {
                trav_meter_step(q.m, dt, s.power_w, s.accel_mps2);
                if (++q.steps % c.spo) continue;
                trav_meter_obs oq = trav__meter_obs(&s);
                trav_meter_record rq;
                int rdy = 0;
                trav_meter_observe(q.m, &oq, &rq, &rdy);
                if (rdy) {
                    Run &out = runs[q.point];
                    out.v[0] = (float)rq.m.L;
                    out.v[1] = (float)rq.m.E;
                    out.v[2] = (float)rq.m.A;
                    q.obs = -1; /* done */
                }
            }
            for (size_t i = 0; i < open.size();)
                if (open[i].obs < 0) {
                    open[i] = open.back();
                    open.pop_back();
                } else {
                    i++;
                }
            if (end != TRAV_TRUTH_VALID) { /* ending: only the open windows go on */
                if (open.empty()) break;
                continue;
            }
            if (step % c.spo == 0) {
                o = trav__meter_obs(&s);
                ready = 0;
                if (trav_meter_observe(dm, &o, &rec, &ready) == TRAV_OK && ready && rec.stuck)
                    end = TRAV_TRUTH_STUCK;
            }
            if (s.overturned) end = TRAV_TRUTH_OVERTURN;
            /* points crossed in this step */
            while (end == TRAV_TRUTH_VALID && k < m &&
                   (s.pose.x_m - pts[k].x_m) * ux + (s.pose.y_m - pts[k].y_m) * uy >= 0) {
                if (!trav_patch_valid(c.hm, &pts[k])) {
                    runs[k++].reason = TRAV_TRUTH_NOFIT;
                    continue;
                }
                double along = (s.pose.x_m - pts[k].x_m) * ux + (s.pose.y_m - pts[k].y_m) * uy;
                double lat = -(s.pose.x_m - pts[k].x_m) * uy + (s.pose.y_m - pts[k].y_m) * ux;
                double dh = wrap(s.pose.heading_rad - h);
                if (fabs(lat) > p.drift_tol_m || fabs(dh) > p.drift_tol_rad) {
                    end = TRAV_TRUTH_DRIFT;
                    break;
                }
                Run &out = runs[k];
                out.drift_m = fabs(lat);
                out.heading_err_rad = fabs(dh);
                out.along_m = along;
                Open q = {k, nullptr, 0, 0};
                for (size_t j = 1; !q.m; j++) { /* a meter no open window uses */
                    trav_meter *mj = w.meter(j, p.measure, v);
                    bool used = false;
                    for (const Open &x : open) used = used || x.m == mj;
                    if (!used) q.m = mj;
                }
                trav_meter_reset(q.m, v);
                trav_meter_obs oq = trav__meter_obs(&s);
                trav_meter_record rq;
                int rdy = 0;
                trav_meter_observe(q.m, &oq, &rq, &rdy);
                open.push_back(q);
                k++;
                t_event = t;
                if (k < m)
                    gap = (pts[k].x_m - pts[k - 1].x_m) * ux + (pts[k].y_m - pts[k - 1].y_m) * uy;
            }
            if (end == TRAV_TRUTH_VALID && k >= m && open.empty()) break; /* line done */
            if (end == TRAV_TRUTH_VALID && k < m && t - t_event > 3 * gap / v + 5)
                end = TRAV_TRUTH_STUCK;
            if (end != TRAV_TRUTH_VALID && open.empty()) break;
        }
        if (hard)
            for (const Open &q : open) {
                Run &out = runs[q.point];
                out.v[0] = out.v[1] = out.v[2] = NAN;
                out.reason = end;
            }
        /* a drive that served no point: its first point has the reason; else
         * the next drive starts runup_m before the first point not served */
        if (end != TRAV_TRUTH_VALID && k == k_first && k < m) runs[k++].reason = end;
    }
}

/* The points of the grid in lines along the heading: for a heading on a
 * multiple of 45 deg (within 1e-9 rad) the grid step (di, dj) along it, else
 * lines of one point. */
void grid_lines(const trav_grid &g, const trav_truth_params &p, bool along,
                std::vector<std::vector<int64_t>> &lines)
{
    int di = 0, dj = 0;
    if (along) {
        double q = p.heading_rad / (PI / 4);
        double qr = nearbyint(q);
        if (fabs(q - qr) * PI / 4 < 1e-9) {
            int oct = (int)(((long long)qr % 8 + 8) % 8);
            static const int DI[8] = {1, 1, 0, -1, -1, -1, 0, 1};
            static const int DJ[8] = {0, -1, -1, -1, 0, 1, 1, 1}; /* row j grows southwards */
            di = DI[oct];
            dj = DJ[oct];
        }
    }
    if (!di && !dj) {
        for (int64_t c = 0; c < g.nx * g.ny; c++) lines.push_back({c});
        return;
    }
    /* starts: points whose predecessor is off the grid, in row-major order */
    for (int64_t j = 0; j < g.ny; j++)
        for (int64_t i = 0; i < g.nx; i++) {
            int64_t pi = i - di, pj = j - dj;
            if (pi >= 0 && pi < g.nx && pj >= 0 && pj < g.ny) continue;
            std::vector<int64_t> line;
            for (int64_t a = i, b = j; a >= 0 && a < g.nx && b >= 0 && b < g.ny; a += di, b += dj)
                line.push_back(b * g.nx + a);
            lines.push_back(line);
        }
}

} // namespace

extern "C" {

trav_status trav_sim_truth_grid(const trav_hmap *hm, const trav_truth_params *p, trav_grid *out,
                                trav_error *err)
{
    if (!hm || !p || !out) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "truth: NULL");
    return p->tap ? trav_hmap_sample_grid_tap(hm, p->spacing_m, out, err)
                  : trav_hmap_sample_grid(hm, p->spacing_m, out, err);
}

trav_status trav_sim_truth_run(const trav_hmap *hm, const trav_vehicle *veh,
                               const trav_truth_params *p, const trav_truth_out *out,
                               trav_progress_fn progress, void *pud, trav_truth_stats *stats,
                               trav_error *err)
{
    if (stats) memset(stats, 0, sizeof *stats);
    if (!hm || !veh || !p || !out)
        return (trav_status)trav_error_set(err, TRAV_E_INVALID, "truth: NULL");
    trav_status st = trav_truth_params_check(p, err);
    if (st != TRAV_OK) return st;
    trav_grid g;
    if ((st = trav_sim_truth_grid(hm, p, &g, err)) != TRAV_OK) return st;
    const size_t n = (size_t)(g.nx * g.ny);
    if (out->n_cells < n)
        return (trav_status)trav_error_set(err, TRAV_E_BUFSIZE,
                                           "truth: buffers of %zu cells, the grid has %zu",
                                           out->n_cells, n);
    Ctx c = {hm, p, steps_per_obs(p->sim, p->measure, err), 0};
    if (!c.spo) return TRAV_E_INVALID;
    c.win = (int)llround(p->measure.tau_s * p->measure.obs_rate_hz);
    TRY_BEGIN
    std::vector<std::vector<int64_t>> lines;
    grid_lines(g, *p, p->start == TRAV_TRUTH_RUNUP && p->line_drives, lines);
    const int K = p->repeats;
    int nt = trav__threads(p->n_threads);
    if ((size_t)nt > lines.size()) nt = (int)lines.size();
    if (nt < 1) nt = 1;
    std::vector<Worker> workers((size_t)nt);
    for (int t = 0; t < nt && st == TRAV_OK; t++)
        st = trav_sim_create(hm, veh, &p->sim, &workers[(size_t)t].sim, err);
    if (st != TRAV_OK) return st;
    /* per point and repeat, filled by the line that holds the point */
    std::vector<Run> runs(n * (size_t)K);
    size_t batch = (size_t)(4 * (g.nx > g.ny ? g.nx : g.ny));
    size_t done_pts = 0;
    for (size_t l0 = 0; l0 < lines.size() && st == TRAV_OK; l0 += batch) {
        size_t l1 = l0 + batch < lines.size() ? l0 + batch : lines.size();
        int fail = 0;
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(nt)
#endif
        for (int64_t li = (int64_t)l0; li < (int64_t)l1; li++) {
#ifdef _OPENMP
            Worker &w = workers[(size_t)omp_get_thread_num()];
#else
            Worker &w = workers[0];
#endif
            try {
                const std::vector<int64_t> &line = lines[(size_t)li];
                std::vector<trav_pose> pts(line.size());
                for (size_t a = 0; a < line.size(); a++) {
                    int64_t cc = line[a], i = cc % g.nx, j = cc / g.nx;
                    pts[a] = {g.x0_m + (double)i * g.cell_m, g.y0_m - (double)j * g.cell_m,
                              p->heading_rad};
                }
                std::vector<Run> lr(line.size());
                for (int r = 0; r < K; r++) {
                    trav__rng rng;
                    trav__rng_seed(&rng, p->seed, (uint64_t)li * (uint64_t)K + (uint64_t)r);
                    for (Run &x : lr) x = Run();
                    if (p->start == TRAV_TRUTH_RUNUP) {
                        run_line(w, c, pts, &rng, lr);
                    } else {
                        trav_pose pose = pts[0];
                        if (p->jitter_m > 0) {
                            double rr = p->jitter_m * sqrt(trav__rng_uniform(&rng));
                            double a = 2 * PI * trav__rng_uniform(&rng);
                            pose.x_m += rr * cos(a);
                            pose.y_m += rr * sin(a);
                        }
                        run_anchored(w, c, pose, lr[0]);
                    }
                    for (size_t a = 0; a < line.size(); a++) {
                        Run &x = lr[a];
                        if (x.reason != TRAV_TRUTH_VALID || !std::isfinite(x.v[0]))
                            x.v[0] = x.v[1] = x.v[2] = NAN;
                        if (x.reason == TRAV_TRUTH_VALID && !std::isfinite(x.v[0]))
                            x.reason = TRAV_TRUTH_UNSTABLE; /* no window completed */
                        runs[(size_t)line[a] * (size_t)K + (size_t)r] = x;
                    }
                }
            } catch (const std::bad_alloc &) {
#ifdef _OPENMP
#pragma omp atomic write
#endif
                fail = TRAV_E_NOMEM;
            } catch (...) {
#ifdef _OPENMP
#pragma omp atomic write
#endif
                fail = TRAV_E_INTERNAL;
            }
        }
        if (fail == TRAV_E_NOMEM)
            st = (trav_status)trav_error_set(err, TRAV_E_NOMEM, "truth: out of memory");
        else if (fail)
            st = (trav_status)trav_error_set(err, TRAV_E_INTERNAL, "truth: internal error");
        for (size_t li = l0; li < l1; li++) done_pts += lines[li].size();
        if (st == TRAV_OK && progress && progress((double)done_pts, (double)n, pud))
            st = (trav_status)trav_error_set(err, TRAV_E_CANCELLED, "truth: cancelled");
    }
    if (st != TRAV_OK) return st;
    /* means, standard deviations, reasons, statistics */
    trav_truth_stats S;
    memset(&S, 0, sizeof S);
    S.points = n;
    S.runs = n * (uint64_t)K;
    uint64_t n_drift = 0;
    float *mean[3] = {out->L, out->E, out->A}, *sd[3] = {out->L_std, out->E_std, out->A_std};
    for (size_t cc = 0; cc < n; cc++) {
        const Run *x = &runs[cc * (size_t)K];
        int cnt = 0;
        double sum[3] = {0, 0, 0};
        for (int r = 0; r < K; r++) {
            S.reasons[x[r].reason]++;
            if (x[r].reason != TRAV_TRUTH_VALID) continue;
            cnt++;
            for (int q = 0; q < 3; q++) sum[q] += x[r].v[q];
            if (p->start == TRAV_TRUTH_RUNUP) {
                n_drift++;
                S.drift_mean_m += x[r].drift_m;
                S.heading_err_mean_rad += x[r].heading_err_rad;
                if (x[r].drift_m > S.drift_max_m) S.drift_max_m = x[r].drift_m;
                if (x[r].heading_err_rad > S.heading_err_max_rad)
                    S.heading_err_max_rad = x[r].heading_err_rad;
                if (x[r].along_m > S.start_offset_max_m) S.start_offset_max_m = x[r].along_m;
            }
        }
        if (cnt) S.valid++;
        for (int q = 0; q < 3; q++) {
            double mu = cnt ? sum[q] / cnt : NAN, ss = 0;
            for (int r = 0; r < K && cnt >= 2; r++)
                if (x[r].reason == TRAV_TRUTH_VALID) ss += (x[r].v[q] - mu) * (x[r].v[q] - mu);
            if (mean[q]) mean[q][cc] = (float)mu;
            if (sd[q]) sd[q][cc] = cnt >= 2 ? (float)sqrt(ss / (cnt - 1)) : NAN;
        }
        if (out->reason) {
            int why = TRAV_TRUTH_VALID;
            for (int r = 0; r < K && !cnt && why == TRAV_TRUTH_VALID; r++) why = x[r].reason;
            out->reason[cc] = (uint8_t)why;
        }
    }
    if (n_drift) {
        S.drift_mean_m /= (double)n_drift;
        S.heading_err_mean_rad /= (double)n_drift;
    }
    for (const Worker &w : workers) {
        S.sim_time_s += w.sim_time_s;
        S.spawns += w.spawns;
    }
    if (stats) *stats = S;
    return TRAV_OK;
    TRY_END
}

trav_status trav_sim_truth(const trav_hmap *hm, const trav_vehicle *v, const trav_truth_params *p,
                           float *L, float *E, float *A, size_t n_cells, trav_progress_fn progress,
                           void *pud, trav_error *err)
{
    trav_truth_out o;
    memset(&o, 0, sizeof o);
    o.L = L;
    o.E = E;
    o.A = A;
    o.n_cells = n_cells;
    return trav_sim_truth_run(hm, v, p, &o, progress, pud, nullptr, err);
}

} /* extern "C" */
