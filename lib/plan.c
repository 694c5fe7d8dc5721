/* Dijkstra / A* planners on traversability maps (see trav/plan.h). */
#if defined(__linux__) && !defined(_DEFAULT_SOURCE)
#define _DEFAULT_SOURCE /* madvise */
#endif
#include "trav/plan.h"
#include "trav/vehicle.h"
#include "internal.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#if defined(__linux__)
#include <sys/mman.h>
#endif

#define SQRT2 1.41421356237309504880
#define MAX_STATES ((int64_t)1 << 28)
#define TRAV__PLAN_MAX_WEIGHT 1e12
#define MAX_RUN 1000 /* straight steps the heading-aware planner can count */
#define TRAV__PLAN_MAX_RISK 100.0
#define TRAV__PLAN_MAX_SPEEDS 64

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
    p.risk_k = 0.0;
    p.min_l = 0.0;
    p.speed_change = TRAV_SPEED_STEP;
    p.turn_j_per_rad = TRAV_VEHICLE_TURN_J_PER_RAD; /* the built-in forwarder's (trav/vehicle.h) */
    return p;
}

/* A large array (the search's per-state arrays, the costs): 2 MiB aligned
 * and, on Linux, in transparent huge pages where the system allows them on
 * request (fewer TLB misses in the search's scattered reads, fewer page
 * faults).  Free with free(). */
static void *big_alloc(size_t bytes)
{
    void *p = NULL;
    if (bytes < ((size_t)4 << 20))
        return trav__malloc(bytes ? bytes : 1);
    if (trav__posix_memalign(&p, (size_t)2 << 20, bytes) != 0)
        return NULL;
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    madvise(p, bytes, MADV_HUGEPAGE); /* a hint: failure changes nothing */
#endif
    return p;
}

static double clipv(double v, double lo) { return v < lo ? lo : (v > 1.0 ? 1.0 : v); }

/* One pose's values as the cost sees them: the risk bounds L - K sL,
 * E + K sE, A + K sA (the values themselves when K = 0). */
typedef struct {
    double L, E, A;
} lea_t;

/* Index of heading k's value at point pt (pt = j * nx + i) in the maps. */
static size_t at(const trav_plan_maps *m, int k, size_t pt)
{
    size_t stride = m->heading_stride ? m->heading_stride : (size_t)m->grid.nx * (size_t)m->grid.ny;
    return (size_t)k * stride + pt;
}

static lea_t bounds(const trav_plan_maps *m, double K, size_t idx)
{
    lea_t b = {m->L[idx], m->E[idx], m->A[idx]};
    if (K > 0) {
        b.L -= K * m->L_std[idx];
        b.E += K * m->E_std[idx];
        b.A += K * m->A_std[idx];
    }
    return b;
}

/* Per-point cost c of the bounds b at time factor r = v_max / v; +inf where
 * a value is missing, and where the L bound is below the floor (floor = 1). */
static inline double point_cost(const trav_plan_params *p, lea_t b, double r, int use_floor)
{
    if (!isfinite(b.L) || !isfinite(b.E) || !isfinite(b.A))
        return INFINITY;
    if (use_floor && p->min_l > 0 && b.L < p->min_l)
        return INFINITY;
    double Lc = clipv(b.L, p->clip_min), Ec = clipv(b.E, p->clip_min);
    double Ac = b.A < 0 ? 0 : (b.A > 1 ? 1 : b.A);
    switch (p->cost) {
    case TRAV_COST_PAPER: return Ec / Lc + Ac;
    case TRAV_COST_LOCOMOTION: return r / Lc;
    case TRAV_COST_WEIGHTED:
    default: return p->w_time * r / Lc + p->w_energy * Ec + p->w_wear * Ac;
    }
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
    memset(out, 0, sizeof *out); /* no std maps */
    out->grid = *points;
    out->L = L;
    out->E = L + plane;
    out->A = L + 2 * plane;
    out->speed_mps = trav_sweep_speed(sp, speed_index);
    out->heading_stride = 3 * plane;
    return TRAV_OK;
}

trav_status trav_plan_params_check(const trav_plan_params *p, trav_error *err)
{
    if (!p)
        return trav_error_set(err, TRAV_E_INVALID, "NULL parameters");
    if (p->cost != TRAV_COST_PAPER && p->cost != TRAV_COST_LOCOMOTION &&
        p->cost != TRAV_COST_WEIGHTED)
        return trav_error_set(err, TRAV_E_INVALID, "unknown cost kind %d", (int)p->cost);
    if (!isfinite(p->clip_min) || p->clip_min <= 0 || p->clip_min >= 1)
        return trav_error_set(err, TRAV_E_INVALID, "clip minimum %g must be in (0, 1)",
                              p->clip_min);
    /* Costs are stored as float: c <= w_time r / clip_min + w_energy + w_wear must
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
    if (!(p->risk_k >= 0 && p->risk_k <= TRAV__PLAN_MAX_RISK))
        return trav_error_set(err, TRAV_E_INVALID, "risk K = %g must be in [0, %g]", p->risk_k,
                              TRAV__PLAN_MAX_RISK);
    if (!(p->min_l >= 0 && p->min_l <= 1))
        return trav_error_set(err, TRAV_E_INVALID, "L floor %g must be in [0, 1] (0 = none)",
                              p->min_l);
    if (!(p->turn_j_per_rad >= 0 && p->turn_j_per_rad <= 1e9))
        return trav_error_set(err, TRAV_E_INVALID,
                              "turning energy %g J/rad must be in [0, 1e9] (0 = none)",
                              p->turn_j_per_rad);
    if (p->speed_change != TRAV_SPEED_STEP && p->speed_change != TRAV_SPEED_FREE &&
        p->speed_change != TRAV_SPEED_FIXED)
        return trav_error_set(err, TRAV_E_INVALID, "unknown speed change rule %d",
                              (int)p->speed_change);
    return TRAV_OK;
}

static int same_grid(const trav_grid *a, const trav_grid *b)
{
    return a->nx == b->nx && a->ny == b->ny && a->cell_m == b->cell_m && a->x0_m == b->x0_m &&
           a->y0_m == b->y0_m;
}

/* The map sets of trav_plan_run_speeds and the parameters. */
static trav_status check_inputs(const trav_plan_maps *maps, size_t ns, const trav_plan_params *p,
                                trav_error *err)
{
    if (!maps || !p)
        return trav_error_set(err, TRAV_E_INVALID, "NULL maps or parameters");
    if (ns < 1 || ns > TRAV__PLAN_MAX_SPEEDS)
        return trav_error_set(err, TRAV_E_INVALID, "%zu map sets: the planner takes 1 to %d speeds",
                              ns, TRAV__PLAN_MAX_SPEEDS);
    trav_status st = trav_plan_params_check(p, err);
    if (st != TRAV_OK)
        return st;
    for (size_t s = 0; s < ns; s++) {
        const trav_plan_maps *m = &maps[s];
        if ((st = trav_grid_check(&m->grid, err)) != TRAV_OK)
            return st;
        if (!m->L || !m->E || !m->A)
            return trav_error_set(err, TRAV_E_INVALID, "the L, E and A maps are all required");
        if (!isfinite(m->speed_mps) || m->speed_mps <= 0)
            return trav_error_set(err, TRAV_E_INVALID, "map speed %g m/s must be positive",
                                  m->speed_mps);
        if (s > 0 && !same_grid(&m->grid, &maps[0].grid))
            return trav_error_set(err, TRAV_E_SHAPE, "the maps of %g m/s are on another grid "
                                  "than those of %g m/s", m->speed_mps, maps[0].speed_mps);
        if (s > 0 && !(m->speed_mps > maps[s - 1].speed_mps))
            return trav_error_set(err, TRAV_E_INVALID, "map speeds must increase (%g m/s after "
                                  "%g m/s)", m->speed_mps, maps[s - 1].speed_mps);
        if (p->risk_k > 0 && (!m->L_std || !m->E_std || !m->A_std))
            return trav_error_set(err, TRAV_E_INVALID,
                                  "risk K = %g needs the standard deviations of L, E and A (an "
                                  "ensemble sweep: trav sweep --uncertainty); the maps of %g m/s "
                                  "have none", p->risk_k, m->speed_mps);
    }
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

/* ---- radix heap of (key, state), lazy deletion ----
 * Dijkstra pops its keys f = g in order, and so does A* with a consistent
 * heuristic (f = g + h never decreases along a move): a monotone priority
 * queue suffices.  The keys are non-negative doubles, ordered as their bit
 * patterns (uint64); bucket i > 0 holds the keys whose highest bit differing
 * from the last popped key is bit i - 1, bucket 0 the keys equal to it.  A
 * pop empties bucket 0 first; else it takes the first non-empty bucket, whose
 * minimum becomes the last key, and spreads it over the buckets below: each
 * entry moves at most 64 times, in sequential runs (no sift through a heap).
 * A state whose g improves is pushed again; its older entries come out after
 * it and are skipped (the state is closed by then).  A key below the last
 * popped one (A*'s sum rounded one ulp down) is raised to it.  Equal keys
 * come out in a fixed order (the last pushed first), so results do not
 * depend on anything but the maps and the parameters. */
typedef struct {
    uint64_t key;
    uint32_t id;
} rent_t;

typedef struct {
    rent_t *a;
    size_t n, cap;
} rbucket_t;

typedef struct {
    rbucket_t b[65];
    uint64_t last;
    size_t n;
} heap_t;

static int bucket_of(uint64_t last, uint64_t key)
{
    return key == last ? 0 : 64 - __builtin_clzll(key ^ last);
}

/* 0, or -1 out of memory */
static int bucket_add(rbucket_t *b, rent_t e)
{
    if (b->n == b->cap) {
        size_t cap = b->cap ? 2 * b->cap : 256;
        rent_t *a = trav__realloc(b->a, cap * sizeof *a);
        if (!a)
            return -1;
        b->a = a;
        b->cap = cap;
    }
    b->a[b->n++] = e;
    return 0;
}

static int heap_push(heap_t *h, uint32_t id, double f)
{
    uint64_t key;
    memcpy(&key, &f, sizeof key); /* f >= 0: the bits order as the values */
    if (key < h->last)
        key = h->last;
    h->n++;
    return bucket_add(&h->b[bucket_of(h->last, key)], (rent_t){key, id});
}

/* the state with the smallest key (h->n > 0); -1 out of memory */
static int64_t heap_pop(heap_t *h)
{
    if (h->b[0].n == 0) {
        int i = 1;
        while (h->b[i].n == 0)
            i++;
        rbucket_t *B = &h->b[i];
        uint64_t mn = B->a[0].key;
        for (size_t q = 1; q < B->n; q++)
            if (B->a[q].key < mn) mn = B->a[q].key;
        h->last = mn;
        for (size_t q = 0; q < B->n; q++)
            if (bucket_add(&h->b[bucket_of(mn, B->a[q].key)], B->a[q]))
                return -1;
        B->n = 0;
    }
    h->n--;
    return h->b[0].a[--h->b[0].n].id;
}

static void heap_free(heap_t *h)
{
    for (int i = 0; i < 65; i++)
        free(h->b[i].a);
}

/* Octile distance in steps. */
static double octile(int64_t di, int64_t dj)
{
    int64_t a = di < 0 ? -di : di, b = dj < 0 ? -dj : dj;
    int64_t lo = a < b ? a : b, hi = a < b ? b : a;
    return (double)(hi - lo) + SQRT2 * (double)lo;
}

/* The search: its state is (point, heading, straight run, speed), numbered
 *     state = ((point * nh + heading) * nrun + run) * ns + speed
 * with nh = 8, nrun = n_min + 1 for the heading-aware planner and nh = nrun = 1
 * for the grid planner (whose moves take their heading from the direction). */
typedef struct {
    const trav_plan_maps *m; /* [ns] */
    int ns;
    const trav_plan_params *p;
    int64_t nx, ny, np;
    int nh, nrun, nmin;
    int heading_aware;
    float *cost;             /* [np][ns][8] c (point-major: one move reads two
                                runs of ns x 8 floats), +inf where missing or
                                below the floor */
    double cmin;
    double vmax;             /* the time factor of speed s is vmax / v_s */
} search_t;

static double time_factor(const search_t *s, int v) { return s->vmax / s->m[v].speed_mps; }

static size_t cost_at(const search_t *s, int v, int k, int64_t pt)
{
    return ((size_t)pt * (size_t)s->ns + (size_t)v) * 8 + (size_t)k;
}

/* The per-point costs of every speed and heading, in blocks of points so
 * that the maps are read in runs and the (point-major) costs written within
 * a block that stays in cache. */
#define COST_BLOCK 2048
static trav_status build_costs(search_t *s, int use_floor, trav_error *err)
{
    const size_t np = (size_t)s->np, row = (size_t)s->ns * 8;
    if (!s->cost && !(s->cost = big_alloc(row * np * sizeof(float))))
        return trav_error_set(err, TRAV_E_NOMEM, "out of memory for the cost maps");
    const double K = s->p->risk_k;
    double cmin = INFINITY;
    for (size_t q0 = 0; q0 < np; q0 += COST_BLOCK) {
        const size_t q1 = q0 + COST_BLOCK < np ? q0 + COST_BLOCK : np;
        for (int v = 0; v < s->ns; v++) {
            const trav_plan_maps *m = &s->m[v];
            const double r = time_factor(s, v);
            for (int k = 0; k < 8; k++) {
                const size_t base = at(m, k, 0);
                const float *L = m->L + base, *E = m->E + base, *A = m->A + base;
                float *out = s->cost + cost_at(s, v, k, 0);
                for (size_t q = q0; q < q1; q++) {
                    lea_t b = {L[q], E[q], A[q]};
                    if (K > 0) {
                        b.L -= K * m->L_std[base + q];
                        b.E += K * m->E_std[base + q];
                        b.A += K * m->A_std[base + q];
                    }
                    double c = point_cost(s->p, b, r, use_floor);
                    out[q * row] = (float)c;
                    if (c < cmin) cmin = c;
                }
            }
        }
    }
    /* float rounding may put a stored cost below the double minimum */
    s->cmin = isfinite(cmin) ? cmin * (1.0 - 1e-6) : 0.0;
    return TRAV_OK;
}

/* A point with data: L, E, A (and their std, with risk) finite for some
 * heading and speed; the floor does not count here. */
static int point_has_data(const search_t *s, int64_t pt)
{
    for (int v = 0; v < s->ns; v++)
        for (int k = 0; k < 8; k++) {
            lea_t b = bounds(&s->m[v], s->p->risk_k, at(&s->m[v], k, (size_t)pt));
            if (isfinite(b.L) && isfinite(b.E) && isfinite(b.A))
                return 1;
        }
    return 0;
}

typedef struct {
    double *g;
    uint32_t *pred;
    unsigned char *closed;
    heap_t h;
} work_t;

static void work_free(work_t *w)
{
    free(w->g); free(w->pred); free(w->closed);
    heap_free(&w->h);
}

static trav_status work_alloc(work_t *w, int64_t nstates, trav_error *err)
{
    memset(w, 0, sizeof *w);
    size_t n = (size_t)nstates;
    w->g = big_alloc(n * sizeof *w->g);
    w->pred = big_alloc(n * sizeof *w->pred);
    w->closed = big_alloc(n);
    if (!w->g || !w->pred || !w->closed) {
        work_free(w);
        return trav_error_set(err, TRAV_E_NOMEM, "out of memory for %lld search states",
                              (long long)nstates);
    }
    for (size_t k = 0; k < n; k++)
        w->g[k] = INFINITY;
    memset(w->closed, 0, n);
    return TRAV_OK;
}

/* Decoded state. */
typedef struct {
    int64_t pt;
    int k, run, v;
} state_t;

static state_t decode(const search_t *s, uint32_t st)
{
    state_t d;
    d.v = (int)(st % (uint32_t)s->ns);
    st /= (uint32_t)s->ns;
    d.run = (int)(st % (uint32_t)s->nrun);
    st /= (uint32_t)s->nrun;
    d.k = (int)(st % (uint32_t)s->nh);
    d.pt = st / (uint32_t)s->nh;
    return d;
}

static uint32_t encode(const search_t *s, int64_t pt, int k, int run, int v)
{
    return (uint32_t)((((int64_t)pt * s->nh + k) * s->nrun + run) * s->ns + v);
}

/* The speeds a move after one at speed v may take. */
static void speed_range(const search_t *s, int v, int *lo, int *hi)
{
    switch (s->p->speed_change) {
    case TRAV_SPEED_FIXED: *lo = *hi = v; break;
    case TRAV_SPEED_FREE: *lo = 0; *hi = s->ns - 1; break;
    case TRAV_SPEED_STEP:
    default:
        *lo = v > 0 ? v - 1 : 0;
        *hi = v < s->ns - 1 ? v + 1 : s->ns - 1;
    }
}

/* Dijkstra / A* from point spt to point gpt on the costs built: the goal's
 * state, -1 when it is unreachable, -2 out of memory; w holds g and the
 * predecessors. */
static int64_t search_run(const search_t *s, work_t *w, int64_t spt, int64_t gpt,
                          int64_t *expanded)
{
    const double hw = s->p->astar ? s->cmin : 0.0;
    const int64_t gi = gpt % s->nx, gj = gpt / s->nx;
#define HEUR(pt) (hw * octile((pt) % s->nx - gi, (pt) / s->nx - gj))
    for (int k = 0; k < s->nh; k++) {
        if (s->heading_aware && s->p->start_heading >= 0 && k != s->p->start_heading)
            continue;
        for (int v = 0; v < s->ns; v++) {
            /* the start counts as a finished straight run: the first move may turn */
            uint32_t st0 = encode(s, spt, k, s->heading_aware ? s->nmin : 0, v);
            w->g[st0] = 0.0;
            w->pred[st0] = st0;
            if (heap_push(&w->h, st0, HEUR(spt)))
                return -2;
        }
    }
    *expanded = 0;
    while (w->h.n > 0) {
        int64_t popped = heap_pop(&w->h);
        if (popped < 0)
            return -2;
        uint32_t cur = (uint32_t)popped;
        if (w->closed[cur])
            continue; /* an older entry of a state improved since */
        w->closed[cur] = 1;
        ++*expanded;
        state_t c = decode(s, cur);
        if (c.pt == gpt)
            return cur;
        const double gcur = w->g[cur];
        const int64_t ci = c.pt % s->nx, cj = c.pt / s->nx;
        int vlo, vhi;
        speed_range(s, c.v, &vlo, &vhi);
        const float *cp = &s->cost[cost_at(s, 0, 0, c.pt)];
        for (int d = 0; d < 8; d++) {
            int newrun = 0;
            if (s->heading_aware) {
                int turn = (d - c.k + 8) % 8;
                if (turn == 0)
                    newrun = c.run < s->nmin ? c.run + 1 : s->nmin;
                else if ((turn == 1 || turn == 7) && c.run >= s->nmin)
                    newrun = 1;
                else
                    continue;
            }
            int64_t ni = ci + DI[d], nj = cj + DJ[d];
            if (ni < 0 || nj < 0 || ni >= s->nx || nj >= s->ny)
                continue;
            int64_t npt = nj * s->nx + ni;
            const float *cq = &s->cost[cost_at(s, 0, 0, npt)];
            const uint32_t nst0 = encode(s, npt, s->heading_aware ? d : 0, newrun, 0);
            double hn = -1;
            for (int v = vlo; v <= vhi; v++) {
                float c0 = cp[v * 8 + d], c1 = cq[v * 8 + d];
                if (!(c0 <= FLT_MAX) || !(c1 <= FLT_MAX))
                    continue; /* +inf: missing, or below the floor */
                uint32_t nst = nst0 + (uint32_t)v;
                if (w->closed[nst])
                    continue;
                double ng = gcur + U[d] * 0.5 * ((double)c0 + (double)c1);
                if (ng < w->g[nst]) {
                    w->g[nst] = ng;
                    w->pred[nst] = cur;
                    if (hn < 0)
                        hn = HEUR(npt);
                    if (heap_push(&w->h, nst, ng + hn))
                        return -2;
                }
            }
        }
    }
#undef HEUR
    return -1;
}

/* Reconstruct and fill points and statistics. */
static trav_status make_path(const search_t *s, const work_t *w, uint32_t goal_state,
                             int64_t expanded, trav_path **out, trav_error *err)
{
    size_t n = 0;
    for (uint32_t st = goal_state;; st = w->pred[st]) {
        n++;
        if (w->pred[st] == st)
            break;
    }
    trav_path *path = trav__calloc(1, sizeof *path);
    if (!path || !(path->pts = trav__calloc(n, sizeof *path->pts))) {
        free(path);
        return trav_error_set(err, TRAV_E_NOMEM, "out of memory for the path");
    }
    path->n = n;
    size_t k = n;
    for (uint32_t st = goal_state;; st = w->pred[st]) {
        trav_path_point *pt = &path->pts[--k];
        state_t d = decode(s, st);
        pt->i = d.pt % s->nx;
        pt->j = d.pt / s->nx;
        pt->heading = d.k;
        pt->speed_index = d.v;
        pt->cum_cost = w->g[st];
        if (w->pred[st] == st)
            break;
    }
    /* The grid planner's state has no heading: take it from the moves. */
    for (size_t q = 1; q < n; q++) {
        int64_t di = path->pts[q].i - path->pts[q - 1].i, dj = path->pts[q].j - path->pts[q - 1].j;
        for (int d = 0; d < 8; d++)
            if (DI[d] == di && DJ[d] == dj)
                path->pts[q].heading = d;
    }
    /* the start: the heading and speed of the first move */
    if (n > 1) {
        path->pts[0].heading = path->pts[1].heading;
        path->pts[0].speed_index = path->pts[1].speed_index;
    }
    const trav_grid *gr = &s->m[0].grid;
    for (size_t q = 0; q < n; q++) {
        trav_path_point *pt = &path->pts[q];
        const trav_plan_maps *m = &s->m[pt->speed_index];
        size_t q0 = (size_t)(pt->j * s->nx + pt->i), idx = at(m, pt->heading, q0);
        pt->x_m = gr->x0_m + (double)pt->i * gr->cell_m;
        pt->y_m = gr->y0_m - (double)pt->j * gr->cell_m;
        pt->L = m->L[idx];
        pt->E = m->E[idx];
        pt->A = m->A[idx];
        pt->L_bound = (float)bounds(m, s->p->risk_k, idx).L;
        pt->speed_mps = m->speed_mps;
        pt->cost = s->cost[cost_at(s, pt->speed_index, pt->heading, (int64_t)q0)];
    }
    trav_status st = trav_path_evaluate_speeds(s->m, (size_t)s->ns, s->p, path, &path->stats, err);
    if (st != TRAV_OK) {
        trav_path_destroy(path);
        return st;
    }
    path->stats.total_cost = w->g[goal_state];
    path->stats.expanded = expanded;
    *out = path;
    return TRAV_OK;
}

/* Build the costs (with or without the floor), search, and make the path;
 * TRAV_E_UNREACHABLE (no message) when there is none. */
static trav_status plan_once(search_t *s, int use_floor, int64_t nstates, int64_t spt, int64_t gpt,
                             trav_path **out, trav_error *err)
{
    trav_status st = build_costs(s, use_floor, err);
    if (st != TRAV_OK)
        return st;
    work_t w;
    if ((st = work_alloc(&w, nstates, err)) != TRAV_OK)
        return st;
    int64_t expanded;
    int64_t goal = search_run(s, &w, spt, gpt, &expanded);
    if (goal == -2)
        st = trav_error_set(err, TRAV_E_NOMEM, "out of memory for the search's queue");
    else
        st = goal < 0 ? TRAV_E_UNREACHABLE : make_path(s, &w, (uint32_t)goal, expanded, out, err);
    work_free(&w);
    return st;
}

/* No route above the floor: plan without it and say what that route needs. */
static trav_status refuse(search_t *s, int64_t nstates, int64_t spt, int64_t gpt,
                          const double xy[4], trav_error *err)
{
    trav_path *best = NULL;
    trav_status st = plan_once(s, 0, nstates, spt, gpt, &best, err);
    if (st == TRAV_E_UNREACHABLE)
        return trav_error_set(err, TRAV_E_UNREACHABLE,
                              "no path from (%.3f, %.3f) to (%.3f, %.3f): the goal is unreachable%s, "
                              "even without the L floor %g", xy[0], xy[1], xy[2], xy[3],
                              s->heading_aware ? " within the turning radius" : "",
                              s->p->min_l);
    if (st != TRAV_OK)
        return st;
    const trav_path_stats *bs = &best->stats;
    const trav_path_point *w = &best->pts[bs->min_L_bound_at];
    char what[64];
    if (s->p->risk_k > 0)
        snprintf(what, sizeof what, "L bound (L - %g sL)", s->p->risk_k);
    else
        snprintf(what, sizeof what, "L");
    char need[96];
    if (bs->min_L_bound > 0)
        snprintf(need, sizeof need, "a floor of at most %.3f lets it through",
                 floor(bs->min_L_bound * 1000) / 1000);
    else
        snprintf(need, sizeof need, "no floor lets it through");
    st = trav_error_set(err, TRAV_E_REFUSED,
                        "refused: no route from (%.3f, %.3f) to (%.3f, %.3f) keeps its %s at or above "
                        "the floor %g; the best route without the floor has its lowest %s, "
                        "%.3f, at (%.3f, %.3f) heading %d deg at %.2f m/s (%s)",
                        xy[0], xy[1], xy[2], xy[3], what, s->p->min_l, what, bs->min_L_bound,
                        w->x_m, w->y_m, w->heading * 45, w->speed_mps, need);
    trav_path_destroy(best);
    return st;
}

trav_status trav_plan_run_speeds(const trav_plan_maps *m, size_t n_speeds,
                                 const trav_plan_params *p, double x0_m, double y0_m,
                                 double x1_m, double y1_m, trav_path **out, trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "output pointer is NULL");
    *out = NULL;
    trav_status st = check_inputs(m, n_speeds, p, err);
    if (st != TRAV_OK)
        return st;
    const trav_grid *gr = &m[0].grid;
    int64_t si, sj, gi, gj;
    if (!isfinite(x0_m) || !isfinite(y0_m) || !snap(gr, x0_m, y0_m, &si, &sj))
        return trav_error_set(err, TRAV_E_RANGE, "start (%.3f, %.3f) is outside the maps", x0_m, y0_m);
    if (!isfinite(x1_m) || !isfinite(y1_m) || !snap(gr, x1_m, y1_m, &gi, &gj))
        return trav_error_set(err, TRAV_E_RANGE, "goal (%.3f, %.3f) is outside the maps", x1_m, y1_m);

    search_t s = {.m = m, .ns = (int)n_speeds, .p = p, .nx = gr->nx, .ny = gr->ny,
                  .np = gr->nx * gr->ny, .nh = 1, .nrun = 1};
    s.vmax = m[n_speeds - 1].speed_mps;
    s.heading_aware = p->turn_radius_m > 0;
    if (s.heading_aware) {
        /* in double first: a huge radius must not reach the int conversion */
        double runs = ceil(2.0 * p->turn_radius_m * tan(0.39269908169872415) / gr->cell_m - 1e-9);
        if (!(runs <= MAX_RUN))
            return trav_error_set(err, TRAV_E_INVALID,
                                  "turn radius %g m needs %.3g straight steps at %g m spacing "
                                  "(at most %d); use coarser maps or a smaller radius",
                                  p->turn_radius_m, runs, gr->cell_m, MAX_RUN);
        s.nmin = runs < 1 ? 1 : (int)runs;
        s.nrun = s.nmin + 1;
        s.nh = 8;
    }
    int64_t nstates = s.np * s.nh * s.nrun * s.ns;
    if (nstates > MAX_STATES)
        return trav_error_set(err, TRAV_E_INVALID,
                              "%lld search states exceed the limit %lld; plan on coarser maps",
                              (long long)nstates, (long long)MAX_STATES);
    const int64_t spt = sj * s.nx + si, gpt = gj * s.nx + gi;
    int start_ok = point_has_data(&s, spt), goal_ok = point_has_data(&s, gpt);
    if (!start_ok || !goal_ok)
        return trav_error_set(err, TRAV_E_NONFINITE, "%s (%g, %g) lies on a point without map data",
                              !start_ok ? "start" : "goal", !start_ok ? x0_m : x1_m,
                              !start_ok ? y0_m : y1_m);
    const double xy[4] = {x0_m, y0_m, x1_m, y1_m};
    st = plan_once(&s, 1, nstates, spt, gpt, out, err);
    if (st == TRAV_OK && p->min_l > 0 && (*out)->stats.min_L_bound < p->min_l) {
        /* the floor holds at every pose the route enters; the start (or a
         * route that never leaves it) is not entered: refuse it there too */
        const trav_path_stats *bs = &(*out)->stats;
        const trav_path_point *w = &(*out)->pts[bs->min_L_bound_at];
        st = trav_error_set(err, TRAV_E_REFUSED,
                            "refused: the route from (%.3f, %.3f) to (%.3f, %.3f) %s at (%.3f, "
                            "%.3f), whose L%s is %.3f there (heading %d deg), below the floor %g",
                            x0_m, y0_m, x1_m, y1_m,
                            bs->min_L_bound_at == 0 ? "starts" : "passes", w->x_m, w->y_m,
                            p->risk_k > 0 ? " bound" : "", bs->min_L_bound, w->heading * 45,
                            p->min_l);
        trav_path_destroy(*out);
        *out = NULL;
    } else if (st == TRAV_E_UNREACHABLE && p->min_l > 0)
        st = refuse(&s, nstates, spt, gpt, xy, err);
    else if (st == TRAV_E_UNREACHABLE)
        st = trav_error_set(err, TRAV_E_UNREACHABLE,
                            "no path from (%.3f, %.3f) to (%.3f, %.3f): the goal is unreachable%s",
                            x0_m, y0_m, x1_m, y1_m,
                            s.heading_aware ? " within the turning radius" : "");
    free(s.cost);
    return st;
}

trav_status trav_plan_run(const trav_plan_maps *m, const trav_plan_params *p, double x0_m,
                          double y0_m, double x1_m, double y1_m, trav_path **out, trav_error *err)
{
    return trav_plan_run_speeds(m, 1, p, x0_m, y0_m, x1_m, y1_m, out, err);
}

/* The heading change of a polyline as a follower with a look-ahead of
 * TURN_CHORD_M drives it: the polyline resampled every TURN_STEP_M along its
 * length, the heading of each chord TURN_CHORD_M long, and the total
 * variation of that heading (radians).  A grid path's zig-zags shorter than
 * the chord cancel; a route shorter than the chord has none. */
#define TURN_STEP_M 1.0
#define TURN_CHORD_M 6.0

/* the point at arc length t (s[] the cumulative lengths of the n points) */
static void point_at(const trav_path_point *pts, const double *s, size_t n, double t, double *x,
                     double *y, size_t *k)
{
    while (*k + 2 < n && s[*k + 1] < t) (*k)++;
    double seg = s[*k + 1] - s[*k], u = seg > 0 ? (t - s[*k]) / seg : 0;
    if (u < 0) u = 0;
    if (u > 1) u = 1;
    *x = pts[*k].x_m + u * (pts[*k + 1].x_m - pts[*k].x_m);
    *y = pts[*k].y_m + u * (pts[*k + 1].y_m - pts[*k].y_m);
}

static double path_turning(const trav_path *path)
{
    size_t n = path->n;
    if (n < 3) return 0;
    double *s = trav__malloc(n * sizeof *s);
    if (!s) return NAN;
    s[0] = 0;
    for (size_t q = 1; q < n; q++)
        s[q] = s[q - 1] + hypot(path->pts[q].x_m - path->pts[q - 1].x_m,
                                path->pts[q].y_m - path->pts[q - 1].y_m);
    double total = s[n - 1], turn = 0, prev = NAN;
    size_t ka = 0, kb = 0;
    for (double t = 0; t + TURN_CHORD_M <= total + 1e-9; t += TURN_STEP_M) {
        double xa, ya, xb, yb;
        point_at(path->pts, s, n, t, &xa, &ya, &ka);
        point_at(path->pts, s, n, t + TURN_CHORD_M, &xb, &yb, &kb);
        double h = atan2(yb - ya, xb - xa);
        if (!isnan(prev)) {
            double d = h - prev;
            while (d > TRAV__PI) d -= 2 * TRAV__PI;
            while (d < -TRAV__PI) d += 2 * TRAV__PI;
            turn += fabs(d);
        }
        prev = h;
    }
    free(s);
    return turn;
}

trav_status trav_path_evaluate_speeds(const trav_plan_maps *maps, size_t ns,
                                      const trav_plan_params *p, const trav_path *path,
                                      trav_path_stats *out, trav_error *err)
{
    trav_status st = check_inputs(maps, ns, p, err);
    if (st != TRAV_OK)
        return st;
    if (!path || !out || path->n == 0)
        return trav_error_set(err, TRAV_E_INVALID, "empty path");
    const trav_grid *gr = &maps[0].grid;
    const int64_t nx = gr->nx;
    /* the path may come from other maps: every point must index these */
    for (size_t q = 0; q < path->n; q++) {
        const trav_path_point *pt = &path->pts[q];
        if (pt->i < 0 || pt->j < 0 || pt->i >= gr->nx || pt->j >= gr->ny ||
            pt->heading < 0 || pt->heading >= TRAV_PLAN_HEADINGS)
            return trav_error_set(err, TRAV_E_SHAPE,
                                  "path point %zu (grid point %lld, %lld) is outside the %lld x "
                                  "%lld maps; was the path planned on other maps?",
                                  q, (long long)pt->i, (long long)pt->j, (long long)gr->nx,
                                  (long long)gr->ny);
        if (ns > 1 && (pt->speed_index < 0 || (size_t)pt->speed_index >= ns))
            return trav_error_set(err, TRAV_E_SHAPE, "path point %zu has speed index %d; the "
                                  "maps have %zu speeds", q, pt->speed_index, ns);
    }
    const double vmax = maps[ns - 1].speed_mps, K = p->risk_k;
    trav_path_stats s;
    memset(&s, 0, sizeof s);
    s.min_L = INFINITY;
    s.min_L_bound = INFINITY;
    for (size_t q = 0; q < path->n; q++) {
        const trav_path_point *pt = &path->pts[q];
        const trav_plan_maps *m = &maps[ns > 1 ? pt->speed_index : 0];
        const double r = vmax / m->speed_mps;
        size_t idx = at(m, pt->heading, (size_t)(pt->j * nx + pt->i));
        lea_t b1 = bounds(m, K, idx);
        double c = point_cost(p, b1, r, 0);
        if (c > s.max_cost) s.max_cost = c;
        if (m->L[idx] < s.min_L) s.min_L = m->L[idx];
        if (b1.L < s.min_L_bound) {
            s.min_L_bound = b1.L;
            s.min_L_bound_at = (int64_t)q;
        }
        if (q == 0)
            continue;
        /* the step from the previous point: this point's heading and speed at both ends */
        const trav_path_point *pr = &path->pts[q - 1];
        int d = pt->heading;
        if (q >= 2 && d != pr->heading) s.n_turns++;
        size_t i0 = at(m, d, (size_t)(pr->j * nx + pr->i));
        double u = (pt->i != pr->i && pt->j != pr->j) ? SQRT2 : 1.0;
        double len = u * gr->cell_m;
        double L0 = clipv(m->L[i0], p->clip_min), L1 = clipv(m->L[idx], p->clip_min);
        double E0v = m->E[i0] < 0 ? 0 : m->E[i0], E1v = m->E[idx] < 0 ? 0 : m->E[idx];
        s.total_cost += u * 0.5 * (point_cost(p, bounds(m, K, i0), r, 0) + c);
        s.length_m += len;
        s.energy_j += 0.5 * (E0v + E1v) * p->e0_j_per_m * len;
        s.time_s += 0.5 * (len / (m->speed_mps * L0) + len / (m->speed_mps * L1));
    }
    if (path->n == 1) {
        s.min_L = path->pts[0].L;
        s.min_L_bound = path->pts[0].L_bound;
    }
    s.turn_rad = path_turning(path);
    if (isnan(s.turn_rad)) return trav_error_set(err, TRAV_E_NOMEM, "path statistics: out of memory");
    s.energy_turn_j = p->turn_j_per_rad * s.turn_rad;
    s.energy_j += s.energy_turn_j;
    s.expanded = path->stats.expanded;
    *out = s;
    return TRAV_OK;
}

trav_status trav_path_evaluate(const trav_plan_maps *m, const trav_plan_params *p,
                               const trav_path *path, trav_path_stats *out, trav_error *err)
{
    return trav_path_evaluate_speeds(m, 1, p, path, out, err);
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
