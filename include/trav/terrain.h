/*
 * trav/terrain.h - terrains for training and testing: procedural terrains,
 * the paper's synthetic test terrains, and resampling for the resolution study.
 *
 * Procedural terrains (training data, paper section "Terrains"): Perlin noise
 * for the unevenness plus Gaussian bumps and pits, steps (raised plateaus
 * with sharp edges), barriers (long narrow walls), semi-ellipsoid boulders and
 * ditches.  One number, the difficulty in [0, 1], scales every feature
 * between "mostly drivable for a 17 t, 9.3 m forwarder with 0.675 m wheels"
 * (difficulty 0: slopes below ~10 deg, bumps below 0.3 m, no steps, boulders
 * or ditches) and "many obstacles it cannot cross" (difficulty 1: steps up to
 * 1.3 m, boulders up to 2 m, ditches up to 2 m deep, dense bumps, pits and
 * boulders, local slopes over 30 deg).  By default the difficulty is derived
 * from the seed by the training schedule, 0.5 + 0.5 (u + sqrt u) / 2 of the
 * low-discrepancy sequence u = frac(seed * golden ratio), so the terrains of
 * seeds 1..40 spread over [0.5, 1), calibrated so that the collected data mix
 * good and poor traversability evenly (docs/terrains.md).
 *
 * For a fixed seed, the layout does not depend on the difficulty: a higher
 * difficulty keeps every feature of a lower one (same place, same shape,
 * taller) and adds more.
 *
 * Grid: size_m x size_m with cell_m spacing, n = round(size/cell) + 1 nodes
 * per side (50 m at 0.05 m = 1001 x 1001), south-west node at (0, 0), i.e.
 * x0_m = 0, y0_m = size (see trav/hmap.h for the grid convention).
 *
 * Determinism: a seed gives bit-identical heights for any thread count, with
 * or without OpenMP, and on any IEEE-754 machine (the generator uses its own
 * PRNG -- splitmix64 seeding xoshiro256** streams --, its own Perlin noise
 * with a seeded permutation, its own exp(), and only exactly rounded libm
 * calls: sqrt, floor).  Each feature type draws from its own stream, so
 * disabling one type leaves the others unchanged.
 *
 * Synthetic terrains (paper section "Model performance along example
 * paths"): flat, incline, Gaussian hill (2.5 m high, 12 m FWHM), circular
 * ring ditch (1 m deep, 2.3 m FWHM, radius 5 m) and step (1 m, 0.5 m cubic
 * smoothing), each parameter overridable.
 *
 * Resampling (paper section "Dependency on spatial resolution"): exact
 * area-weighted block averages of the bilinear surface onto a coarser grid,
 * and bilinear interpolation back onto the original grid.
 *
 * Example:
 *   trav_terrain_params p = trav_terrain_params_default();
 *   p.seed = 7;                        // difficulty: auto from the seed
 *   trav_hmap *hm;
 *   trav_error err;
 *   if (trav_terrain_procedural(&p, &hm, &err) != TRAV_OK) puts(err.msg);
 *   ...
 *   trav_hmap_destroy(hm);
 *
 * Thread safety: every function is reentrant; inputs are only read.
 */
#ifndef TRAV_TERRAIN_H
#define TRAV_TERRAIN_H

#include "common.h"
#include "error.h"
#include "hmap.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Generators refuse grids of more nodes than this (4 GiB of heights) before
 * allocating anything; trav_grid_check()'s limits apply as well. */
#define TRAV_TERRAIN_MAX_NODES ((int64_t)1 << 30)

/* trav_terrain_params.difficulty value meaning "derive it from the seed". */
#define TRAV_TERRAIN_DIFFICULTY_AUTO (-1.0)

/* Perlin noise layer: sum over `octaves` octaves k = 0.. of
 * amplitude * gain^k * perlin(x * lacunarity^k / wavelength, ...),
 * amplitude = lerp(amplitude_d0_m, amplitude_d1_m, difficulty). */
typedef struct trav_terrain_noise {
    int enable;             /* 0 = layer off */
    int octaves;            /* 1..16 */
    double wavelength_m;    /* lattice spacing of octave 0, > 0 */
    double gain;            /* amplitude ratio between octaves, [0, 1] */
    double lacunarity;      /* frequency ratio between octaves, [1, 8] */
    double amplitude_d0_m;  /* amplitude of octave 0 at difficulty 0, >= 0 */
    double amplitude_d1_m;  /* ... at difficulty 1 */
} trav_terrain_noise;

/* A population of discrete features.  The number placed is
 * floor(lerp(density_d0, density_d1, d) * area_ha + u) for a per-terrain
 * uniform u in [0, 1), at uniform positions over the terrain; each instance
 * draws its height as U(0.5, 1) * lerp(height_d0_m, height_d1_m, d) (a depth
 * for pits and ditches) and its sizes uniformly from the ranges below.  What
 * "size", "length" and "edge" mean depends on the type (see each field of
 * trav_terrain_params). */
typedef struct trav_terrain_feature {
    int enable;                  /* 0 = none of this type */
    double density_d0_per_ha;    /* instances per hectare at difficulty 0, >= 0 */
    double density_d1_per_ha;    /* ... at difficulty 1 */
    double height_d0_m;          /* largest height (depth) at difficulty 0, >= 0 */
    double height_d1_m;          /* ... at difficulty 1 */
    double size_min_m, size_max_m;     /* > 0, min <= max */
    double length_min_m, length_max_m; /* > 0, min <= max (elongated types) */
    double edge_m;               /* smoothing width of edges, >= 0 */
} trav_terrain_feature;

typedef struct trav_terrain_params {
    uint64_t seed;
    double size_m;      /* side length, default 50 */
    double cell_m;      /* node spacing, default 0.05 */
    double difficulty;  /* [0, 1] or TRAV_TERRAIN_DIFFICULTY_AUTO (the default) */
    int n_threads;      /* 0 = OpenMP default; the result never depends on it */

    /* Large-scale relief (hills and valleys): 2 octaves, 40 m wavelength,
     * amplitude 0.8 m -> 3.5 m. */
    trav_terrain_noise relief;
    /* Unevenness: 5 octaves from 6 m down to 0.375 m, amplitude
     * 0.10 m -> 0.35 m. */
    trav_terrain_noise rough;
    /* Gaussian bumps: size = full width at half maximum (each instance is
     * elliptic, the other axis drawn from [size, 2 size] capped at
     * size_max), length unused. */
    trav_terrain_feature bumps;
    /* Gaussian pits: as bumps, downward. */
    trav_terrain_feature pits;
    /* Steps: raised rectangular plateaus (size x length, any orientation)
     * whose sides rise over edge_m with a cubic smoothstep. */
    trav_terrain_feature steps;
    /* Barriers: walls of width size, length length, sides smoothed over edge_m. */
    trav_terrain_feature barriers;
    /* Boulders: semi-ellipsoids, size = the horizontal semi-axes, height the
     * vertical one; length unused. */
    trav_terrain_feature boulders;
    /* Ditches: straight trenches with rounded ends, Gaussian cross-section of
     * full width at half maximum size, length length. */
    trav_terrain_feature ditches;
} trav_terrain_params;

/* The defaults documented above and in docs/terrains.md. */
TRAV_API trav_terrain_params trav_terrain_params_default(void);

/* The difficulty a seed gets in auto mode (the training schedule):
 * 0.5 + 0.5 (u + sqrt u) / 2 (about 0.5 + 0.5 u^0.7) with
 * u = frac(seed * (1 + sqrt 5) / 2),
 * computed in 64-bit fixed point (seed * 0x9E3779B97F4A7C15 mod 2^64, top
 * 53 bits), so u of seeds 1..N is spread evenly over [0, 1) and the
 * difficulty over [0.5, 1). */
TRAV_API double trav_terrain_auto_difficulty(uint64_t seed);

/* The difficulty p will be generated with (p->difficulty or the auto value);
 * p may not be NULL. */
TRAV_API double trav_terrain_difficulty(const trav_terrain_params *p);

/* Validate p: TRAV_E_INVALID with a message naming the first bad field. */
TRAV_API trav_status trav_terrain_params_check(const trav_terrain_params *p,
                                               trav_error *err);

/* Generate a procedural terrain into a new heightmap (*out, release with
 * trav_hmap_destroy).  p NULL = defaults.  Errors: TRAV_E_INVALID (bad
 * parameters or grid), TRAV_E_NOMEM. */
TRAV_API trav_status trav_terrain_procedural(const trav_terrain_params *p,
                                             trav_hmap **out, trav_error *err);

/* ---- synthetic test terrains ---------------------------------------- */

/* Append-only. */
typedef enum trav_synth_kind {
    TRAV_SYNTH_FLAT = 0,
    TRAV_SYNTH_INCLINE = 1, /* plane rising at incline_deg toward azimuth_rad */
    TRAV_SYNTH_HILL = 2,    /* height * exp(-r^2 / 2 s^2), FWHM width_m */
    TRAV_SYNTH_DITCH = 3,   /* -depth * exp(-(r - radius)^2 / 2 s^2), FWHM width_m */
    TRAV_SYNTH_STEP = 4     /* height * smoothstep over smooth_m, edge through the centre */
} trav_synth_kind;
#define TRAV_SYNTH_COUNT 5

/* Lower-case name ("flat", "incline", "hill", "ditch", "step"), or NULL. */
TRAV_API const char *trav_synth_kind_name(int kind);
/* Parse a name; TRAV_E_INVALID (listing the names) when unknown. */
TRAV_API trav_status trav_synth_kind_parse(const char *name, trav_synth_kind *out,
                                           trav_error *err);

typedef struct trav_synth_params {
    double size_m;      /* side length, default 50 */
    double cell_m;      /* default 0.05 */
    double offset_x_m;  /* feature centre relative to the terrain centre */
    double offset_y_m;  /*   (size/2, size/2); default 0, 0 */
    double height_m;    /* hill peak 2.5, step height 1.0 (may be negative) */
    double depth_m;     /* ditch depth 1.0 (positive = below the ground) */
    double width_m;     /* full width at half maximum: hill 12, ditch 2.3; [1e-6, 1e6] */
    double radius_m;    /* ring radius of the ditch, 5 */
    double smooth_m;    /* step transition width, 0.5 (0 = a sharp step) */
    double incline_deg; /* incline slope, 10, in (-85, 85) */
    double azimuth_rad; /* direction of rise (incline, step), 0 = +x, CCW */
} trav_synth_params;

/* Defaults of the paper for one kind (the other fields get the same values
 * whatever the kind; only height_m differs: 2.5 for the hill, 1.0 otherwise). */
TRAV_API trav_synth_params trav_synth_params_default(trav_synth_kind kind);

/* Generate a synthetic terrain (p NULL = the kind's defaults).  Heights are
 * 0 on the flat ground; the incline is 0 at the centre; the step rises from
 * 0 to height_m, its middle at the centre line.  Errors: TRAV_E_INVALID. */
TRAV_API trav_status trav_terrain_synthetic(trav_synth_kind kind,
                                            const trav_synth_params *p,
                                            trav_hmap **out, trav_error *err);

/* ---- statistics ----------------------------------------------------- */

typedef struct trav_terrain_stats {
    double zmin_m, zmax_m, zmean_m, zstd_m;
    double slope_mean_deg;   /* over grid cells, gradient at the cell centre */
    double slope_max_deg;
    double frac_slope_10;    /* fraction of cells steeper than 10 deg */
    double frac_slope_20;
    double frac_slope_30;
} trav_terrain_stats;

/* Height and slope statistics of a heightmap (any heightmap).  Holes (NaN
 * heights) are left out: of the heights, and of the slopes every cell with a
 * hole at a corner (the slope figures are NaN when no cell is whole).
 * TRAV_E_NONFINITE when no height is finite. */
TRAV_API trav_status trav_terrain_stats_compute(const trav_hmap *hm,
                                                trav_terrain_stats *out,
                                                trav_error *err);

/* ---- resampling (resolution study) ---------------------------------- */

/* Block-average src onto square pixels of cell_m (>= src's cell) covering the
 * same extent: the pixels are laid centred on the extent, n = ceil(W / cell)
 * per axis (W = (nx - 1) * src cell, a small tolerance absorbs rounding), and
 * each coarse node (a pixel centre) is the exact mean of the bilinear surface
 * over the part of its pixel inside the extent.  An axis with a single pixel
 * (cell larger than the extent) gets two equal nodes, cell apart, around the
 * middle, so a cell larger than the whole terrain gives a flat 2 x 2 grid at
 * the mean height.  Constant terrains are preserved exactly; planar ones up
 * to rounding when the cell divides the extent.  *coarse is new
 * (trav_hmap_destroy).  Runs on the OpenMP default thread count; the result
 * does not depend on it. */
TRAV_API trav_status trav_hmap_resample(const trav_hmap *src, double cell_m,
                                        trav_hmap **coarse, trav_error *err);

/* Bilinear interpolation of `coarse` at the nodes of grid `fine`, positions
 * outside the coarse nodes' hull clamped to it (constant extrapolation). */
TRAV_API trav_status trav_hmap_resample_back(const trav_hmap *coarse,
                                             const trav_grid *fine, trav_hmap **out,
                                             trav_error *err);

/* Both: src averaged to cell_m and interpolated back onto src's own grid. */
TRAV_API trav_status trav_hmap_resample_roundtrip(const trav_hmap *src, double cell_m,
                                                  trav_hmap **out, trav_error *err);

#ifdef __cplusplus
}
#endif
#endif /* TRAV_TERRAIN_H */
