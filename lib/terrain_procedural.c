/* Procedural terrains: Perlin relief and unevenness plus Gaussian bumps and
 * pits, plateaus (steps), barriers, semi-ellipsoid boulders and ditches.
 *
 * Determinism: the feature list is drawn serially from per-type xoshiro
 * streams; the heights are then computed row by row, every node summing the
 * same terms in the same order (noise, then features in list order), so the
 * result is bit-identical for any thread count.  Features are bucketed by
 * bands of rows and touch only their bounding boxes. */
#include "trav/terrain.h"
#include "internal.h"
#include "terrain_noise_internal.h"
#include "terrain_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define MAX_OCTAVES 16
#define MAX_DENSITY_PER_HA 2000.0 /* 0.2 per square metre */
#define GAUSS_CUT 8.0             /* Gaussians end at exp(-8) = 3.4e-4 of the peak */
#define BAND_ROWS 32
/* Lattice coordinates of the noise stay below 2^40 (exact floor, no overflow
 * converting them to integers, no 0 * inf). */
#define MAX_LATTICE 1099511627776.0
/* All feature instances of a terrain together (about 120 bytes each). */
#define MAX_FEATURES 10000000.0

/* Stream numbers: fixed forever (changing one changes every terrain). */
enum { STREAM_RELIEF = 1, STREAM_ROUGH, STREAM_BUMPS, STREAM_PITS, STREAM_STEPS,
       STREAM_BARRIERS, STREAM_BOULDERS, STREAM_DITCHES };

enum { F_GAUSS, F_BOX, F_BOULDER, F_DITCH };

typedef struct feat {
    int type;
    double cx, cy;   /* centre, map coordinates */
    double ca, sa;   /* local axis u = (cos, sin) */
    double h;        /* signed height */
    double a, b;     /* GAUSS: sqrt(2) sigma along u, v; BOX: half sides;
                        BOULDER: semi-axes; DITCH: half length, sqrt(2) sigma */
    double e;        /* BOX: edge width */
    int64_t i0, i1, j0, j1; /* node bounding box, clipped, inclusive */
} feat;

double trav_terrain_auto_difficulty(uint64_t seed)
{
    /* u = frac(seed * phi) = frac(seed * (phi - 1)); 2^64 (phi - 1) = 0x9E37...15,
     * spread evenly over [0, 1) for seeds 1..N; the training schedule maps it
     * to [0.5, 1), denser toward the hard end: 0.5 + 0.5 (u + sqrt u) / 2
     * (close to u^0.7, but only the exactly rounded sqrt, for bit-identical
     * terrains everywhere; docs/terrains.md) */
    uint64_t f = seed * 0x9E3779B97F4A7C15ull;
    double u = (double)(f >> 11) * 0x1.0p-53;
    return 0.5 + 0.25 * (u + sqrt(u));
}

double trav_terrain_difficulty(const trav_terrain_params *p)
{
    return p->difficulty == TRAV_TERRAIN_DIFFICULTY_AUTO
               ? trav_terrain_auto_difficulty(p->seed)
               : p->difficulty;
}

static trav_terrain_feature feature(double d0, double d1, double h0, double h1,
                                    double smin, double smax, double lmin, double lmax,
                                    double edge)
{
    trav_terrain_feature f = {1, d0, d1, h0, h1, smin, smax, lmin, lmax, edge};
    return f;
}

trav_terrain_params trav_terrain_params_default(void)
{
    trav_terrain_params p;
    memset(&p, 0, sizeof p);
    p.seed = 1;
    p.size_m = 50.0;
    p.cell_m = 0.05;
    p.difficulty = TRAV_TERRAIN_DIFFICULTY_AUTO;
    p.n_threads = 0;
    /* calibrated for an even mix of good and poor traversability in the
     * collected data (docs/terrains.md, "Calibration") */
    p.relief = (trav_terrain_noise){1, 2, 40.0, 0.5, 2.0, 0.8, 6.0};
    p.rough = (trav_terrain_noise){1, 5, 6.0, 0.5, 2.0, 0.10, 0.50};
    p.bumps = feature(40, 800, 0.25, 1.56, 1.0, 4.0, 1.0, 1.0, 0.0);
    p.pits = feature(20, 600, 0.20, 1.56, 1.0, 4.0, 1.0, 1.0, 0.0);
    p.steps = feature(0, 48, 0.15, 1.3, 3.0, 12.0, 4.0, 15.0, 0.5);
    p.barriers = feature(0, 80, 0.10, 1.04, 0.3, 1.0, 3.0, 12.0, 0.5);
    p.boulders = feature(0, 400, 0.20, 1.95, 0.4, 1.5, 1.0, 1.0, 0.0);
    p.ditches = feature(0, 32, 0.20, 1.95, 1.0, 3.0, 8.0, 30.0, 0.0);
    return p;
}

trav_status trav__terrain_grid(double size_m, double cell_m, trav_grid *g, trav_error *err)
{
    if (!isfinite(cell_m) || cell_m <= 0.0)
        return trav_error_set(err, TRAV_E_INVALID, "cell size %g m must be positive", cell_m);
    if (cell_m < TRAV_GRID_MIN_CELL_M || cell_m > TRAV_GRID_MAX_CELL_M)
        return trav_error_set(err, TRAV_E_INVALID, "cell size %g m is outside [%g, %g] m",
                              cell_m, TRAV_GRID_MIN_CELL_M, TRAV_GRID_MAX_CELL_M);
    if (!isfinite(size_m) || size_m <= 0.0)
        return trav_error_set(err, TRAV_E_INVALID, "terrain size %g m must be positive",
                              size_m);
    double cells = size_m / cell_m;
    if (cells < 2.0 - 1e-9)
        return trav_error_set(err, TRAV_E_INVALID,
                              "terrain size %g m is less than 2 cells of %g m", size_m, cell_m);
    if (cells + 1.0 > (double)TRAV_GRID_MAX_DIM)
        return trav_error_set(err, TRAV_E_INVALID,
                              "terrain size %g m at %g m cells needs %.0f nodes per side; "
                              "at most %lld are supported",
                              size_m, cell_m, floor(cells + 1.5), (long long)TRAV_GRID_MAX_DIM);
    int64_t n = (int64_t)floor(cells + 0.5) + 1;
    if (n * n > TRAV_TERRAIN_MAX_NODES)
        return trav_error_set(err, TRAV_E_INVALID,
                              "terrain of %lld x %lld nodes (%.1f GiB) is larger than the "
                              "limit of %lld nodes",
                              (long long)n, (long long)n,
                              (double)n * (double)n * 4.0 / 1073741824.0,
                              (long long)TRAV_TERRAIN_MAX_NODES);
    g->nx = n;
    g->ny = n;
    g->cell_m = cell_m;
    g->x0_m = 0.0;
    g->y0_m = (double)(n - 1) * cell_m;
    return trav_grid_check(g, err);
}

static trav_status check_noise(const char *name, const trav_terrain_noise *n, double size_m,
                               trav_error *err)
{
    if (!n->enable)
        return TRAV_OK;
    if (n->octaves < 1 || n->octaves > MAX_OCTAVES)
        return trav_error_set(err, TRAV_E_INVALID, "%s.octaves %d is outside [1, %d]", name,
                              n->octaves, MAX_OCTAVES);
    if (!(n->wavelength_m > 0.0) || !isfinite(n->wavelength_m))
        return trav_error_set(err, TRAV_E_INVALID, "%s.wavelength_m %g must be positive",
                              name, n->wavelength_m);
    if (!(n->gain >= 0.0 && n->gain <= 1.0))
        return trav_error_set(err, TRAV_E_INVALID, "%s.gain %g is outside [0, 1]", name,
                              n->gain);
    if (!(n->lacunarity >= 1.0 && n->lacunarity <= 8.0))
        return trav_error_set(err, TRAV_E_INVALID, "%s.lacunarity %g is outside [1, 8]", name,
                              n->lacunarity);
    if (!(n->amplitude_d0_m >= 0.0 && n->amplitude_d0_m <= 1e4) ||
        !(n->amplitude_d1_m >= 0.0 && n->amplitude_d1_m <= 1e4))
        return trav_error_set(err, TRAV_E_INVALID,
                              "%s amplitudes %g, %g m must be in [0, 1e4]", name,
                              n->amplitude_d0_m, n->amplitude_d1_m);
    /* the finest octave's lattice coordinate at the far edge of the terrain */
    double extent = size_m / n->wavelength_m;
    for (int k = 1; k < n->octaves; k++)
        extent *= n->lacunarity;
    if (!(extent <= MAX_LATTICE))
        return trav_error_set(err, TRAV_E_INVALID,
                              "%s.wavelength_m %g is too small for a %g m terrain with %d "
                              "octaves at lacunarity %g (finer than the noise can resolve)",
                              name, n->wavelength_m, size_m, n->octaves, n->lacunarity);
    return TRAV_OK;
}

static int range_ok(double lo, double hi, double max)
{
    return lo > 0.0 && hi >= lo && hi <= max; /* false for NaN */
}

static trav_status check_feature(const char *name, const trav_terrain_feature *f,
                                 trav_error *err)
{
    if (!f->enable)
        return TRAV_OK;
    if (!(f->density_d0_per_ha >= 0.0 && f->density_d0_per_ha <= MAX_DENSITY_PER_HA) ||
        !(f->density_d1_per_ha >= 0.0 && f->density_d1_per_ha <= MAX_DENSITY_PER_HA))
        return trav_error_set(err, TRAV_E_INVALID,
                              "%s densities %g, %g per ha must be in [0, %g]", name,
                              f->density_d0_per_ha, f->density_d1_per_ha, MAX_DENSITY_PER_HA);
    if (!(f->height_d0_m >= 0.0 && f->height_d0_m <= 1e4) ||
        !(f->height_d1_m >= 0.0 && f->height_d1_m <= 1e4))
        return trav_error_set(err, TRAV_E_INVALID, "%s heights %g, %g m must be in [0, 1e4]",
                              name, f->height_d0_m, f->height_d1_m);
    if (!range_ok(f->size_min_m, f->size_max_m, 1e4))
        return trav_error_set(err, TRAV_E_INVALID,
                              "%s size range [%g, %g] m must satisfy 0 < min <= max <= 1e4",
                              name, f->size_min_m, f->size_max_m);
    if (!range_ok(f->length_min_m, f->length_max_m, 1e4))
        return trav_error_set(err, TRAV_E_INVALID,
                              "%s length range [%g, %g] m must satisfy 0 < min <= max <= 1e4",
                              name, f->length_min_m, f->length_max_m);
    if (!(f->edge_m >= 0.0 && f->edge_m <= 1e4))
        return trav_error_set(err, TRAV_E_INVALID, "%s.edge_m %g must be in [0, 1e4]", name,
                              f->edge_m);
    return TRAV_OK;
}

trav_status trav_terrain_params_check(const trav_terrain_params *p, trav_error *err)
{
    if (!p)
        return trav_error_set(err, TRAV_E_INVALID, "terrain parameters are NULL");
    if (p->difficulty != TRAV_TERRAIN_DIFFICULTY_AUTO &&
        !(p->difficulty >= 0.0 && p->difficulty <= 1.0))
        return trav_error_set(err, TRAV_E_INVALID,
                              "difficulty %g is outside [0, 1] (or TRAV_TERRAIN_DIFFICULTY_AUTO)",
                              p->difficulty);
    if (p->n_threads < 0 || p->n_threads > 4096)
        return trav_error_set(err, TRAV_E_INVALID, "n_threads %d is outside [0, 4096]",
                              p->n_threads);
    trav_grid g;
    trav_status st = trav__terrain_grid(p->size_m, p->cell_m, &g, err);
    if (st) return st;
    if ((st = check_noise("relief", &p->relief, p->size_m, err))) return st;
    if ((st = check_noise("rough", &p->rough, p->size_m, err))) return st;
    if ((st = check_feature("bumps", &p->bumps, err))) return st;
    if ((st = check_feature("pits", &p->pits, err))) return st;
    if ((st = check_feature("steps", &p->steps, err))) return st;
    if ((st = check_feature("barriers", &p->barriers, err))) return st;
    if ((st = check_feature("boulders", &p->boulders, err))) return st;
    if ((st = check_feature("ditches", &p->ditches, err))) return st;
    /* the instance count is density x area: bound it before drawing any */
    const trav_terrain_feature *fs[6] = {&p->bumps, &p->pits, &p->steps,
                                         &p->barriers, &p->boulders, &p->ditches};
    double d = trav_terrain_difficulty(p);
    double area_ha = (double)(g.nx - 1) * g.cell_m * (double)(g.ny - 1) * g.cell_m / 1e4;
    double total = 0.0;
    for (int k = 0; k < 6; k++)
        if (fs[k]->enable)
            total += trav__lerp(fs[k]->density_d0_per_ha, fs[k]->density_d1_per_ha, d) * area_ha;
    if (total > MAX_FEATURES)
        return trav_error_set(err, TRAV_E_INVALID,
                              "%.3g features on %.3g ha at difficulty %g exceed the limit of "
                              "%.0f; lower the densities or the terrain size",
                              total, area_ha, d, MAX_FEATURES);
    return TRAV_OK;
}

/* A uniformly distributed unit vector by rejection from the square (no
 * trigonometry, so no libm dependence). */
static void rng_direction(trav__rng *r, double *c, double *s)
{
    for (;;) {
        double x = trav__rng_range(r, -1.0, 1.0), y = trav__rng_range(r, -1.0, 1.0);
        double r2 = x * x + y * y;
        if (r2 <= 1.0 && r2 > 1e-6) {
            double inv = 1.0 / sqrt(r2);
            *c = x * inv;
            *s = y * inv;
            return;
        }
    }
}

/* Clip the node bounding box of a feature of radius rad around (cx, cy);
 * returns 0 when it misses the grid. */
static int feat_bbox(feat *f, double rad, const trav_grid *g)
{
    double c = g->cell_m;
    double imin = ceil((f->cx - rad - g->x0_m) / c), imax = floor((f->cx + rad - g->x0_m) / c);
    double jmin = ceil((g->y0_m - (f->cy + rad)) / c), jmax = floor((g->y0_m - (f->cy - rad)) / c);
    if (imin < 0) imin = 0;
    if (jmin < 0) jmin = 0;
    if (imax > (double)(g->nx - 1)) imax = (double)(g->nx - 1);
    if (jmax > (double)(g->ny - 1)) jmax = (double)(g->ny - 1);
    if (imin > imax || jmin > jmax)
        return 0;
    f->i0 = (int64_t)imin;
    f->i1 = (int64_t)imax;
    f->j0 = (int64_t)jmin;
    f->j1 = (int64_t)jmax;
    return 1;
}

typedef struct feat_list {
    feat *v;
    size_t n, cap;
} feat_list;

static int feat_push(feat_list *l, const feat *f)
{
    if (l->n == l->cap) {
        size_t cap = l->cap ? 2 * l->cap : 64;
        feat *v = trav__realloc(l->v, cap * sizeof *v);
        if (!v)
            return -1;
        l->v = v;
        l->cap = cap;
    }
    l->v[l->n++] = *f;
    return 0;
}

/* Draw one feature population.  Every instance consumes the same random
 * draws whatever the difficulty, so a higher difficulty only adds instances
 * at the end of the sequence and scales heights. */
static int draw_features(feat_list *l, int type, int sign, const trav_terrain_feature *fp,
                         uint64_t seed, int stream, double d, const trav_grid *g)
{
    if (!fp->enable)
        return 0;
    trav__rng r;
    trav__rng_seed(&r, seed, (uint64_t)stream);
    double W = (double)(g->nx - 1) * g->cell_m, H = (double)(g->ny - 1) * g->cell_m;
    double area_ha = W * H / 1e4;
    double u0 = trav__rng_uniform(&r);
    double dens = trav__lerp(fp->density_d0_per_ha, fp->density_d1_per_ha, d);
    double hcap = trav__lerp(fp->height_d0_m, fp->height_d1_m, d);
    int64_t count = (int64_t)floor(dens * area_ha + u0);
    for (int64_t k = 0; k < count; k++) {
        feat f;
        memset(&f, 0, sizeof f);
        f.type = type;
        f.cx = g->x0_m + W * trav__rng_uniform(&r);
        f.cy = g->y0_m - H + H * trav__rng_uniform(&r);
        rng_direction(&r, &f.ca, &f.sa);
        double hf = trav__rng_range(&r, 0.5, 1.0);
        double s1 = trav__rng_range(&r, fp->size_min_m, fp->size_max_m);
        double s2 = trav__rng_uniform(&r); /* second size, meaning per type */
        double len = trav__rng_range(&r, fp->length_min_m, fp->length_max_m);
        f.h = sign * hf * hcap;
        double rad;
        switch (type) {
        case F_GAUSS: {
            /* size = FWHM = 2 sqrt(2 ln 2) sigma; a = sqrt(2) sigma */
            double other = s1 * (1.0 + s2);
            if (other > fp->size_max_m && fp->size_max_m >= s1)
                other = fp->size_max_m;
            const double fwhm_to_a = 1.4142135623730951 / 2.3548200450309493;
            f.a = s1 * fwhm_to_a;
            f.b = other * fwhm_to_a;
            rad = sqrt(GAUSS_CUT) * (f.a > f.b ? f.a : f.b);
            break;
        }
        case F_BOX: {
            f.a = 0.5 * len; /* along u */
            f.b = 0.5 * s1;  /* across */
            f.e = fp->edge_m;
            double ea = f.a + 0.5 * f.e, eb = f.b + 0.5 * f.e;
            rad = sqrt(ea * ea + eb * eb);
            break;
        }
        case F_BOULDER:
            f.a = s1;
            f.b = trav__lerp(fp->size_min_m, fp->size_max_m, s2);
            rad = f.a > f.b ? f.a : f.b;
            break;
        default: /* F_DITCH */
            f.a = 0.5 * len;
            f.b = s1 * (1.4142135623730951 / 2.3548200450309493);
            rad = f.a + sqrt(GAUSS_CUT) * f.b;
            break;
        }
        if (f.h == 0.0 || !feat_bbox(&f, rad, g))
            continue;
        if (feat_push(l, &f))
            return -1;
    }
    return 0;
}

/* Gaussian with exp(-q), shifted and rescaled so that it reaches 0 exactly
 * at q = GAUSS_CUT (no seam at the bounding box). */
static inline double gauss_cut(double q)
{
    static const double ec = 3.3546262790251185e-4; /* exp(-8) */
    if (q >= GAUSS_CUT)
        return 0.0;
    return (trav__exp_neg(-q) - ec) * (1.0 / (1.0 - ec));
}

/* Cubic smoothstep of a box side: 1 inside, 0 outside, over width e centred
 * on the side at distance `half` from the axis. */
static inline double box_side(double t, double half, double e)
{
    double a = fabs(t);
    if (e <= 0.0)
        return a <= half ? 1.0 : 0.0;
    double s = (half - a) / e + 0.5;
    if (s <= 0.0) return 0.0;
    if (s >= 1.0) return 1.0;
    return s * s * (3.0 - 2.0 * s);
}

static void feat_apply_row(const feat *f, int64_t j, const trav_grid *g, double *row)
{
    double y = g->y0_m - (double)j * g->cell_m;
    double dy = y - f->cy;
    for (int64_t i = f->i0; i <= f->i1; i++) {
        double dx = g->x0_m + (double)i * g->cell_m - f->cx;
        double u = dx * f->ca + dy * f->sa;
        double v = -dx * f->sa + dy * f->ca;
        double z;
        switch (f->type) {
        case F_GAUSS: {
            double qu = u / f->a, qv = v / f->b;
            z = gauss_cut(qu * qu + qv * qv);
            break;
        }
        case F_BOX:
            z = box_side(u, f->a, f->e);
            if (z > 0.0)
                z *= box_side(v, f->b, f->e);
            break;
        case F_BOULDER: {
            double qu = u / f->a, qv = v / f->b;
            double q = 1.0 - qu * qu - qv * qv;
            z = q > 0.0 ? sqrt(q) : 0.0;
            break;
        }
        default: { /* F_DITCH: distance to the segment u in [-a, a], v = 0 */
            double du = fabs(u) - f->a;
            if (du < 0.0) du = 0.0;
            double q = (du * du + v * v) / (f->b * f->b);
            z = gauss_cut(q);
            break;
        }
        }
        row[i] += f->h * z;
    }
}

trav_status trav_terrain_procedural(const trav_terrain_params *pin, trav_hmap **out,
                                    trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "output pointer is NULL");
    *out = NULL;
    trav_terrain_params p = pin ? *pin : trav_terrain_params_default();
    trav_status st = trav_terrain_params_check(&p, err);
    if (st)
        return st;
    trav_grid g;
    st = trav__terrain_grid(p.size_m, p.cell_m, &g, err);
    if (st)
        return st;
    double d = trav_terrain_difficulty(&p);

    /* Noise tables. */
    trav__perlin relief[MAX_OCTAVES], rough[MAX_OCTAVES];
    trav__rng r;
    trav__rng_seed(&r, p.seed, STREAM_RELIEF);
    for (int k = 0; k < (p.relief.enable ? p.relief.octaves : 0); k++)
        trav__perlin_init(&relief[k], &r);
    trav__rng_seed(&r, p.seed, STREAM_ROUGH);
    for (int k = 0; k < (p.rough.enable ? p.rough.octaves : 0); k++)
        trav__perlin_init(&rough[k], &r);
    double amp_relief = trav__lerp(p.relief.amplitude_d0_m, p.relief.amplitude_d1_m, d);
    double amp_rough = trav__lerp(p.rough.amplitude_d0_m, p.rough.amplitude_d1_m, d);
    int relief_on = p.relief.enable && amp_relief > 0.0;
    int rough_on = p.rough.enable && amp_rough > 0.0;

    /* Features, in a fixed order. */
    feat_list fl = {0};
    size_t *band_start = NULL, *band_idx = NULL, *fill = NULL;
    double *scratch = NULL;
    trav_hmap *hm = NULL;
    int nt = trav__threads(p.n_threads);
    if (draw_features(&fl, F_GAUSS, +1, &p.bumps, p.seed, STREAM_BUMPS, d, &g) ||
        draw_features(&fl, F_GAUSS, -1, &p.pits, p.seed, STREAM_PITS, d, &g) ||
        draw_features(&fl, F_BOX, +1, &p.steps, p.seed, STREAM_STEPS, d, &g) ||
        draw_features(&fl, F_BOX, +1, &p.barriers, p.seed, STREAM_BARRIERS, d, &g) ||
        draw_features(&fl, F_BOULDER, +1, &p.boulders, p.seed, STREAM_BOULDERS, d, &g) ||
        draw_features(&fl, F_DITCH, -1, &p.ditches, p.seed, STREAM_DITCHES, d, &g))
        goto nomem;

    /* Bucket features by bands of BAND_ROWS rows (CSR), keeping list order. */
    int64_t nb = (g.ny + BAND_ROWS - 1) / BAND_ROWS;
    band_start = trav__calloc((size_t)nb + 1, sizeof *band_start);
    fill = trav__calloc((size_t)nb, sizeof *fill);
    if (!band_start || !fill)
        goto nomem;
    for (size_t k = 0; k < fl.n; k++)
        for (int64_t b = fl.v[k].j0 / BAND_ROWS; b <= fl.v[k].j1 / BAND_ROWS; b++)
            band_start[b + 1]++;
    for (int64_t b = 0; b < nb; b++)
        band_start[b + 1] += band_start[b];
    band_idx = trav__malloc((band_start[nb] ? band_start[nb] : 1) * sizeof *band_idx);
    if (!band_idx)
        goto nomem;
    for (size_t k = 0; k < fl.n; k++)
        for (int64_t b = fl.v[k].j0 / BAND_ROWS; b <= fl.v[k].j1 / BAND_ROWS; b++)
            band_idx[band_start[b] + fill[b]++] = k;

    st = trav_hmap_create(&g, NULL, &hm, err);
    if (st)
        goto fail;
    if (nt > g.ny)
        nt = (int)g.ny;
    scratch = trav__malloc((size_t)nt * (size_t)g.nx * sizeof *scratch);
    if (!scratch)
        goto nomem;
    float *z = trav_hmap_data_mut(hm);
    const feat *fv = fl.v;
    double inv_lr = p.relief.enable ? 1.0 / p.relief.wavelength_m : 0.0;
    double inv_lu = p.rough.enable ? 1.0 / p.rough.wavelength_m : 0.0;

#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(nt)
#endif
    for (int64_t j = 0; j < g.ny; j++) {
#ifdef _OPENMP
        double *row = scratch + (size_t)omp_get_thread_num() * (size_t)g.nx;
#else
        double *row = scratch;
#endif
        double y = g.y0_m - (double)j * g.cell_m;
        for (int64_t i = 0; i < g.nx; i++) {
            double x = g.x0_m + (double)i * g.cell_m;
            double h = 0.0;
            if (relief_on)
                h += amp_relief * trav__fbm2(relief, p.relief.octaves, p.relief.gain,
                                             p.relief.lacunarity, x * inv_lr, y * inv_lr);
            if (rough_on)
                h += amp_rough * trav__fbm2(rough, p.rough.octaves, p.rough.gain,
                                            p.rough.lacunarity, x * inv_lu, y * inv_lu);
            row[i] = h;
        }
        int64_t b = j / BAND_ROWS;
        for (size_t k = band_start[b]; k < band_start[b + 1]; k++) {
            const feat *f = &fv[band_idx[k]];
            if (j >= f->j0 && j <= f->j1)
                feat_apply_row(f, j, &g, row);
        }
        float *zr = z + (size_t)j * (size_t)g.nx;
        for (int64_t i = 0; i < g.nx; i++)
            zr[i] = (float)row[i];
    }
    free(scratch);
    free(band_idx);
    free(band_start);
    free(fill);
    free(fl.v);
    *out = hm;
    return TRAV_OK;

nomem:
    st = trav_error_set(err, TRAV_E_NOMEM, "out of memory generating a %lld x %lld terrain",
                        (long long)g.nx, (long long)g.ny);
fail:
    trav_hmap_destroy(hm);
    free(scratch);
    free(band_idx);
    free(band_start);
    free(fill);
    free(fl.v);
    return st;
}
