/* Dijkstra / A* planners on traversability maps (see trav/plan.h). */
#include "trav/plan.h"
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define SQRT2 1.41421356237309504880
#define MAX_STATES ((int64_t)1 << 28)
#define TRAV__PLAN_MAX_WEIGHT 1e12
#define MAX_RUN 1000 /* straight steps the heading-aware planner can count */

/* Direction k (k * 45 deg, counter-clockwise from east) as a grid step.
 * Rows run southward, so north is dj = -1. */
static const int DI[8] = {1, 1, 0, -1, -1, -1, 0, 1};
static const int DJ[8] = {0, -1, -1, -1, 0, 1, 1, 1};
static const double U[8] = {1, SQRT2, 1, SQRT2, 1, SQRT2, 1, SQRT2};

struct trav_path {
    size_t n;
    trav_path_point *pts;
    trav_path_stats stats;
};

trav_plan_params trav_plan_params_default(void)
{
    trav_plan_params p;
    memset(&p, 0, sizeof p);
    p.cost = TRAV_COST_PAPER;
    p.w_time = 1.0;
    p.w_energy = 1.0;
    p.w_wear = 1.0;
    p.clip_min = 0.1;
    p.e0_j_per_m = 700e3;
    p.astar = 0;
    p.turn_radius_m = 0.0;
    p.start_heading = -1;
    return p;
}

static double clipv(double v, double lo) { return v < lo ? lo : (v > 1.0 ? 1.0 : v); }

/* Per-point cost c_k; +inf where a value is missing. */
static double point_cost(const trav_plan_params *p, double L, double E, double A)
{
    if (!isfinite(L) || !isfinite(E) || !isfinite(A))
        return INFINITY;
    double Lc = clipv(L, p->clip_min), Ec = clipv(E, p->clip_min);
    double Ac = A < 0 ? 0 : (A > 1 ? 1 : A);
    switch (p->cost) {
    case TRAV_COST_PAPER: return Ec / Lc + Ac;
    case TRAV_COST_LOCOMOTION: return 1.0 / Lc;
    case TRAV_COST_WEIGHTED:
    default: return p->w_time / Lc + p->w_energy * Ec + p->w_wear * Ac;
    }
}

/* Index of heading k's value at point pt (pt = j * nx + i) in the maps. */
static size_t at(const trav_plan_maps *m, int k, size_t pt)
{
    size_t stride = m->heading_stride ? m->heading_stride : (size_t)m->grid.nx * (size_t)m->grid.ny;
    return (size_t)k * stride + pt;
}

trav_status trav_plan_maps_from_sweep(const float *maps, const trav_grid *points,
                                      const trav_sweep_params *sp, size_t speed_index,
                                      trav_plan_maps *out, trav_error *err)
{
    if (!maps || !points || !sp || !out)
        return trav_error_set(err, TRAV_E_INVALID, "NULL argument");
    trav_status st = trav_grid_check(points, err);
    if (st != TRAV_OK)
        return st;
    if (sp->n_headings != TRAV_PLAN_HEADINGS)
        return trav_error_set(err, TRAV_E_INVALID, "the planner needs a sweep of %d headings, "
                              "this one has %d", TRAV_PLAN_HEADINGS, sp->n_headings);
    for (int k = 0; k < TRAV_PLAN_HEADINGS; k++) {
        double h = trav_sweep_heading(sp, k), want = k * (TRAV__PI / 4);
        if (!(fabs(remainder(h - want, 2 * TRAV__PI)) < 1e-9))
            return trav_error_set(err, TRAV_E_INVALID, "sweep heading %d is %g deg; the planner "
                                  "needs k * 45 deg in order", k, h * 180 / TRAV__PI);
    }
    size_t ns = sp->n_speeds ? sp->n_speeds : 1;
    if (speed_index >= ns)
        return trav_error_set(err, TRAV_E_INVALID, "speed index %zu: the sweep has %zu speed(s)",
                              speed_index, ns);
    size_t plane = (size_t)points->nx * (size_t)points->ny;
    const float *L = maps + speed_index * TRAV_PLAN_HEADINGS * 3 * plane;
    *out = (trav_plan_maps){*points, L, L + plane, L + 2 * plane, trav_sweep_speed(sp, speed_index),
                            3 * plane};
    return TRAV_OK;
}

static trav_status check_inputs(const trav_plan_maps *m, const trav_plan_params *p,
                                trav_error *err)
{
    if (!m || !p)
        return trav_error_set(err, TRAV_E_INVALID, "NULL maps or parameters");
    trav_status st = trav_grid_check(&m->grid, err);
    if (st != TRAV_OK)
        return st;
    if (!m->L || !m->E || !m->A)
        return trav_error_set(err, TRAV_E_INVALID, "the L, E and A maps are all required");
    if (!isfinite(m->speed_mps) || m->speed_mps <= 0)
        return trav_error_set(err, TRAV_E_INVALID, "map speed %g m/s must be positive",
                              m->speed_mps);
    if (p->cost != TRAV_COST_PAPER && p->cost != TRAV_COST_LOCOMOTION &&
        p->cost != TRAV_COST_WEIGHTED)
        return trav_error_set(err, TRAV_E_INVALID, "unknown cost kind %d", (int)p->cost);
    if (!isfinite(p->clip_min) || p->clip_min <= 0 || p->clip_min >= 1)
        return trav_error_set(err, TRAV_E_INVALID, "clip minimum %g must be in (0, 1)",
                              p->clip_min);
    /* Costs are stored as float: c <= w_time / clip_min + w_energy + w_wear must
     * stay far below FLT_MAX, hence the upper bound on the weights. */
    if (p->cost == TRAV_COST_WEIGHTED &&
        (!(p->w_time >= 0 && p->w_time <= TRAV__PLAN_MAX_WEIGHT) ||
         !(p->w_energy >= 0 && p->w_energy <= TRAV__PLAN_MAX_WEIGHT) ||
         !(p->w_wear >= 0 && p->w_wear <= TRAV__PLAN_MAX_WEIGHT) ||
         p->w_time + p->w_energy + p->w_wear <= 0))
        return trav_error_set(err, TRAV_E_INVALID,
                              "weights (time %g, energy %g, wear %g) must be in [0, %g] and "
                              "not all 0",
                              p->w_time, p->w_energy, p->w_wear, TRAV__PLAN_MAX_WEIGHT);
    if (!isfinite(p->turn_radius_m) || p->turn_radius_m < 0)
        return trav_error_set(err, TRAV_E_INVALID, "turn radius %g m must be >= 0",
                              p->turn_radius_m);
    if (p->start_heading < -1 || p->start_heading > 7)
        return trav_error_set(err, TRAV_E_INVALID, "start heading %d must be -1 or 0..7",
                              p->start_heading);
    if (!isfinite(p->e0_j_per_m) || p->e0_j_per_m <= 0)
        return trav_error_set(err, TRAV_E_INVALID, "E0 must be positive");
    return TRAV_OK;
}

/* Snap map coordinates to the nearest grid point. */
static int snap(const trav_grid *g, double x, double y, int64_t *i, int64_t *j)
{
    double u = (x - g->x0_m) / g->cell_m, v = (g->y0_m - y) / g->cell_m;
    if (!(u > -0.5 && v > -0.5 && u < (double)g->nx - 0.5 && v < (double)g->ny - 0.5))
        return 0;
    *i = (int64_t)floor(u + 0.5);
    *j = (int64_t)floor(v + 0.5);
    if (*i >= g->nx) *i = g->nx - 1;
    if (*j >= g->ny) *j = g->ny - 1;
    return 1;
}

/* ---- indexed binary heap keyed by f = g + h ---- */
typedef struct {
    uint32_t *heap; /* state ids */
    uint32_t *pos;  /* position + 1 in heap, 0 = not in heap */
    double *key;    /* per state */
    size_t n;
} heap_t;

static void heap_swap(heap_t *h, size_t a, size_t b)
{
    uint32_t sa = h->heap[a], sb = h->heap[b];
    h->heap[a] = sb;
    h->heap[b] = sa;
    h->pos[sb] = (uint32_t)a + 1;
    h->pos[sa] = (uint32_t)b + 1;
}

/* Ties broken by state id so results never depend on insertion order. */
static int heap_less(const heap_t *h, size_t a, size_t b)
{
    double ka = h->key[h->heap[a]], kb = h->key[h->heap[b]];
    return ka < kb || (ka == kb && h->heap[a] < h->heap[b]);
}

static void heap_up(heap_t *h, size_t k)
{
    while (k > 0) {
        size_t parent = (k - 1) / 2;
        if (!heap_less(h, k, parent))
            break;
        heap_swap(h, k, parent);
        k = parent;
    }
}

static void heap_down(heap_t *h, size_t k)
{
    for (;;) {
        size_t l = 2 * k + 1, r = l + 1, m = k;
        if (l < h->n && heap_less(h, l, m)) m = l;
        if (r < h->n && heap_less(h, r, m)) m = r;
        if (m == k)
            break;
        heap_swap(h, k, m);
        k = m;
    }
}

static void heap_push_or_decrease(heap_t *h, uint32_t s, double key)
{
    h->key[s] = key;
    if (h->pos[s]) {
        heap_up(h, h->pos[s] - 1);
        return;
    }
    h->heap[h->n] = s;
    h->pos[s] = (uint32_t)h->n + 1;
    h->n++;
    heap_up(h, h->n - 1);
}

static uint32_t heap_pop(heap_t *h)
{
    uint32_t s = h->heap[0];
    h->n--;
    if (h->n > 0) {
        h->heap[0] = h->heap[h->n];
        h->pos[h->heap[0]] = 1;
        heap_down(h, 0);
    }
    h->pos[s] = 0;
    return s;
}

/* Octile distance in steps. */
static double octile(int64_t di, int64_t dj)
{
    int64_t a = di < 0 ? -di : di, b = dj < 0 ? -dj : dj;
    int64_t lo = a < b ? a : b, hi = a < b ? b : a;
    return (double)(hi - lo) + SQRT2 * (double)lo;
}

typedef struct {
    const trav_plan_maps *m;
    const trav_plan_params *p;
    int64_t nx, ny, np;
    int nrun;          /* run states per (point, heading): 1 for the grid planner */
    int heading_aware;
    float *cost;       /* [8][np] c_k, +inf where missing */
    double cmin;
} search_t;

static trav_status build_costs(search_t *s, trav_error *err)
{
    size_t np = (size_t)s->np, n = np * 8;
    s->cost = malloc(n * sizeof(float));
    if (!s->cost)
        return trav_error_set(err, TRAV_E_NOMEM, "out of memory for the cost maps");
    double cmin = INFINITY;
    for (int k = 0; k < 8; k++)
        for (size_t q = 0; q < np; q++) {
            size_t a = at(s->m, k, q);
            double c = point_cost(s->p, s->m->L[a], s->m->E[a], s->m->A[a]);
            s->cost[(size_t)k * np + q] = (float)c;
            if (c < cmin) cmin = c;
        }
    /* float rounding may put a stored cost below the double minimum */
    s->cmin = isfinite(cmin) ? cmin * (1.0 - 1e-6) : 0.0;
    return TRAV_OK;
}

/* Reconstruct and fill points and statistics. */
static trav_status make_path(search_t *s, const uint32_t *pred, const double *g,
                             uint32_t goal_state, int64_t expanded, trav_path **out,
                             trav_error *err)
{
    const int per_point = s->heading_aware ? 8 * s->nrun : 1;
    size_t n = 0;
    for (uint32_t st = goal_state;; st = pred[st]) {
        n++;
        if (pred[st] == st)
            break;
    }
    trav_path *path = calloc(1, sizeof *path);
    if (!path || !(path->pts = calloc(n, sizeof *path->pts))) {
        free(path);
        return trav_error_set(err, TRAV_E_NOMEM, "out of memory for the path");
    }
    path->n = n;
    size_t k = n;
    for (uint32_t st = goal_state;; st = pred[st]) {
        trav_path_point *pt = &path->pts[--k];
        int64_t pidx = st / per_point;
        pt->i = pidx % s->nx;
        pt->j = pidx / s->nx;
        pt->heading = s->heading_aware ? (int)((st / s->nrun) % 8) : 0;
        pt->cum_cost = g[st];
        if (pred[st] == st)
            break;
    }
    /* The grid planner's state has no heading: take it from the moves. */
    for (size_t q = 1; q < n; q++) {
        int64_t di = path->pts[q].i - path->pts[q - 1].i, dj = path->pts[q].j - path->pts[q - 1].j;
        for (int d = 0; d < 8; d++)
            if (DI[d] == di && DJ[d] == dj)
                path->pts[q].heading = d;
    }
    if (n > 1)
        path->pts[0].heading = path->pts[1].heading;
    const trav_grid *gr = &s->m->grid;
    for (size_t q = 0; q < n; q++) {
        trav_path_point *pt = &path->pts[q];
        size_t q0 = (size_t)(pt->j * s->nx + pt->i), idx = at(s->m, pt->heading, q0);
        pt->x_m = gr->x0_m + (double)pt->i * gr->cell_m;
        pt->y_m = gr->y0_m - (double)pt->j * gr->cell_m;
        pt->L = s->m->L[idx];
        pt->E = s->m->E[idx];
        pt->A = s->m->A[idx];
        pt->cost = s->cost[(size_t)pt->heading * (size_t)s->np + q0];
    }
    trav_status st = trav_path_evaluate(s->m, s->p, path, &path->stats, err);
    if (st != TRAV_OK) {
        trav_path_destroy(path);
        return st;
    }
    path->stats.total_cost = g[goal_state];
    path->stats.expanded = expanded;
    *out = path;
    return TRAV_OK;
}

trav_status trav_plan_run(const trav_plan_maps *m, const trav_plan_params *p, double x0_m,
                          double y0_m, double x1_m, double y1_m, trav_path **out, trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "output pointer is NULL");
    *out = NULL;
    trav_status st = check_inputs(m, p, err);
    if (st != TRAV_OK)
        return st;
    const trav_grid *gr = &m->grid;
    int64_t si, sj, gi, gj;
    if (!isfinite(x0_m) || !isfinite(y0_m) || !snap(gr, x0_m, y0_m, &si, &sj))
        return trav_error_set(err, TRAV_E_RANGE, "start (%g, %g) is outside the maps", x0_m, y0_m);
    if (!isfinite(x1_m) || !isfinite(y1_m) || !snap(gr, x1_m, y1_m, &gi, &gj))
        return trav_error_set(err, TRAV_E_RANGE, "goal (%g, %g) is outside the maps", x1_m, y1_m);

    search_t s = {.m = m, .p = p, .nx = gr->nx, .ny = gr->ny, .np = gr->nx * gr->ny};
    s.heading_aware = p->turn_radius_m > 0;
    int nmin = 0;
    if (s.heading_aware) {
        /* in double first: a huge radius must not reach the int conversion */
        double runs = ceil(2.0 * p->turn_radius_m * tan(0.39269908169872415) / gr->cell_m - 1e-9);
        if (!(runs <= MAX_RUN))
            return trav_error_set(err, TRAV_E_INVALID,
                                  "turn radius %g m needs %.3g straight steps at %g m spacing "
                                  "(at most %d); use coarser maps or a smaller radius",
                                  p->turn_radius_m, runs, gr->cell_m, MAX_RUN);
        nmin = runs < 1 ? 1 : (int)runs;
        s.nrun = nmin + 1;
    } else {
        s.nrun = 1;
    }
    const int per_point = s.heading_aware ? 8 * s.nrun : 1;
    int64_t nstates = s.np * per_point;
    if (nstates > MAX_STATES)
        return trav_error_set(err, TRAV_E_INVALID,
                              "%lld search states exceed the limit %lld; plan on coarser maps",
                              (long long)nstates, (long long)MAX_STATES);
    if ((st = build_costs(&s, err)) != TRAV_OK)
        return st;

    const int64_t spt = sj * s.nx + si, gpt = gj * s.nx + gi;
    int start_ok = 0, goal_ok = 0;
    for (int k = 0; k < 8; k++) {
        start_ok |= isfinite(s.cost[(size_t)k * s.np + spt]);
        goal_ok |= isfinite(s.cost[(size_t)k * s.np + gpt]);
    }
    if (!start_ok || !goal_ok) {
        free(s.cost);
        return trav_error_set(err, TRAV_E_NONFINITE, "%s (%g, %g) lies on a point without map data",
                              !start_ok ? "start" : "goal", !start_ok ? x0_m : x1_m,
                              !start_ok ? y0_m : y1_m);
    }

    double *g = malloc((size_t)nstates * sizeof *g);
    uint32_t *pred = malloc((size_t)nstates * sizeof *pred);
    uint32_t *pos = calloc((size_t)nstates, sizeof *pos);
    uint32_t *hp = malloc((size_t)nstates * sizeof *hp);
    double *key = malloc((size_t)nstates * sizeof *key);
    unsigned char *closed = calloc((size_t)nstates, 1);
    if (!g || !pred || !pos || !hp || !key || !closed) {
        free(g); free(pred); free(pos); free(hp); free(key); free(closed); free(s.cost);
        return trav_error_set(err, TRAV_E_NOMEM, "out of memory for %lld search states",
                              (long long)nstates);
    }
    for (int64_t k = 0; k < nstates; k++)
        g[k] = INFINITY;
    heap_t h = {hp, pos, key, 0};
    const double hw = p->astar ? s.cmin : 0.0;
#define HEUR(pt) (hw * octile((pt) % s.nx - gi, (pt) / s.nx - gj))

    if (s.heading_aware) {
        for (int k = 0; k < 8; k++) {
            if (p->start_heading >= 0 && k != p->start_heading)
                continue;
            uint32_t st0 = (uint32_t)((spt * 8 + k) * s.nrun + nmin);
            g[st0] = 0.0;
            pred[st0] = st0;
            heap_push_or_decrease(&h, st0, HEUR(spt));
        }
    } else {
        g[spt] = 0.0;
        pred[spt] = (uint32_t)spt;
        heap_push_or_decrease(&h, (uint32_t)spt, HEUR(spt));
    }

    int64_t expanded = 0;
    int64_t goal_state = -1;
    while (h.n > 0) {
        uint32_t cur = heap_pop(&h);
        closed[cur] = 1;
        expanded++;
        int64_t pt = cur / per_point;
        if (pt == gpt) {
            goal_state = cur;
            break;
        }
        int64_t ci = pt % s.nx, cj = pt / s.nx;
        int hk = s.heading_aware ? (int)((cur / s.nrun) % 8) : 0;
        int run = s.heading_aware ? (int)(cur % s.nrun) : 0;
        for (int d = 0; d < 8; d++) {
            int newrun = 0;
            if (s.heading_aware) {
                int turn = (d - hk + 8) % 8;
                if (turn == 0)
                    newrun = run < nmin ? run + 1 : nmin;
                else if ((turn == 1 || turn == 7) && run >= nmin)
                    newrun = 1;
                else
                    continue;
            }
            int64_t ni = ci + DI[d], nj = cj + DJ[d];
            if (ni < 0 || nj < 0 || ni >= s.nx || nj >= s.ny)
                continue;
            int64_t npt = nj * s.nx + ni;
            double c0 = s.cost[(size_t)d * s.np + pt], c1 = s.cost[(size_t)d * s.np + npt];
            if (!isfinite(c0) || !isfinite(c1))
                continue;
            uint32_t nst = s.heading_aware ? (uint32_t)((npt * 8 + d) * s.nrun + newrun)
                                           : (uint32_t)npt;
            if (closed[nst])
                continue;
            double ng = g[cur] + U[d] * 0.5 * (c0 + c1);
            if (ng < g[nst]) {
                g[nst] = ng;
                pred[nst] = cur;
                heap_push_or_decrease(&h, nst, ng + HEUR(npt));
            }
        }
    }
#undef HEUR
    trav_status result;
    if (goal_state < 0)
        result = trav_error_set(err, TRAV_E_UNREACHABLE,
                                "no path from (%g, %g) to (%g, %g): the goal is unreachable%s",
                                x0_m, y0_m, x1_m, y1_m,
                                s.heading_aware ? " within the turning radius" : "");
    else
        result = make_path(&s, pred, g, (uint32_t)goal_state, expanded, out, err);
    free(g); free(pred); free(pos); free(hp); free(key); free(closed); free(s.cost);
    return result;
}

trav_status trav_path_evaluate(const trav_plan_maps *m, const trav_plan_params *p,
                               const trav_path *path, trav_path_stats *out, trav_error *err)
{
    trav_status st = check_inputs(m, p, err);
    if (st != TRAV_OK)
        return st;
    if (!path || !out || path->n == 0)
        return trav_error_set(err, TRAV_E_INVALID, "empty path");
    const int64_t nx = m->grid.nx;
    /* the path may come from other maps: every point must index these */
    for (size_t q = 0; q < path->n; q++) {
        const trav_path_point *pt = &path->pts[q];
        if (pt->i < 0 || pt->j < 0 || pt->i >= m->grid.nx || pt->j >= m->grid.ny ||
            pt->heading < 0 || pt->heading >= TRAV_PLAN_HEADINGS)
            return trav_error_set(err, TRAV_E_SHAPE,
                                  "path point %zu (grid point %lld, %lld) is outside the %lld x "
                                  "%lld maps; was the path planned on other maps?",
                                  q, (long long)pt->i, (long long)pt->j, (long long)m->grid.nx,
                                  (long long)m->grid.ny);
    }
    trav_path_stats s;
    memset(&s, 0, sizeof s);
    s.min_L = INFINITY;
    for (size_t q = 0; q < path->n; q++) {
        const trav_path_point *pt = &path->pts[q];
        size_t idx = at(m, pt->heading, (size_t)(pt->j * nx + pt->i));
        double c = point_cost(p, m->L[idx], m->E[idx], m->A[idx]);
        if (c > s.max_cost) s.max_cost = c;
        if (m->L[idx] < s.min_L) s.min_L = m->L[idx];
        if (q == 0)
            continue;
        const trav_path_point *pr = &path->pts[q - 1];
        int d = pt->heading;
        if (q >= 2 && d != pr->heading) s.n_turns++;
        size_t i0 = at(m, d, (size_t)(pr->j * nx + pr->i));
        double u = (pt->i != pr->i && pt->j != pr->j) ? SQRT2 : 1.0;
        double len = u * m->grid.cell_m;
        double L0 = clipv(m->L[i0], p->clip_min), L1 = clipv(m->L[idx], p->clip_min);
        double E0v = m->E[i0] < 0 ? 0 : m->E[i0], E1v = m->E[idx] < 0 ? 0 : m->E[idx];
        s.total_cost += u * 0.5 * (point_cost(p, m->L[i0], m->E[i0], m->A[i0]) + c);
        s.length_m += len;
        s.energy_j += 0.5 * (E0v + E1v) * p->e0_j_per_m * len;
        s.time_s += 0.5 * (len / (m->speed_mps * L0) + len / (m->speed_mps * L1));
    }
    if (path->n == 1) s.min_L = path->pts[0].L;
    s.expanded = path->stats.expanded;
    *out = s;
    return TRAV_OK;
}

void trav_path_destroy(trav_path *path)
{
    if (!path)
        return;
    free(path->pts);
    free(path);
}

size_t trav_path_size(const trav_path *path) { return path ? path->n : 0; }
const trav_path_point *trav_path_points(const trav_path *path) { return path ? path->pts : NULL; }
const trav_path_stats *trav_path_get_stats(const trav_path *path) { return path ? &path->stats : NULL; }
