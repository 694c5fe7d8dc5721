/* Deterministic pseudo-random numbers and Perlin noise for the terrain
 * generators.  Everything here is integer arithmetic or plain IEEE double
 * arithmetic (only the exact floor() from libm), so a seed gives the same
 * bits on every machine. */
#ifndef TRAV_TERRAIN_NOISE_INTERNAL_H
#define TRAV_TERRAIN_NOISE_INTERNAL_H

#include <math.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* splitmix64: one step of the seeding generator (Steele, Lea, Flood 2014). */
uint64_t trav__splitmix64(uint64_t *state);

/* xoshiro256** (Blackman, Vigna 2018), seeded from (seed, stream) through
 * splitmix64 so that distinct streams are independent. */
typedef struct trav__rng {
    uint64_t s[4];
} trav__rng;

void trav__rng_seed(trav__rng *r, uint64_t seed, uint64_t stream);
/* The seeding `trav sim collect` uses for vehicle `stream` of a run with
 * master seed `master` (4 splitmix64 steps from master ^ C (stream + 1)).  It
 * differs from trav__rng_seed only in the mixing, and is kept as it is so that
 * the published datasets stay reproducible bit for bit. */
void trav__rng_seed_collect(trav__rng *r, uint64_t master, uint64_t stream);
uint64_t trav__rng_next(trav__rng *r);
/* Uniform double in [0, 1) with 53 random bits. */
double trav__rng_uniform(trav__rng *r);
/* Uniform double in [lo, hi). */
double trav__rng_range(trav__rng *r, double lo, double hi);

/* Improved Perlin noise (Perlin 2002) in 2D with a seeded permutation of
 * 0..255 (period 256 in each axis) and an offset that decorrelates octaves
 * sharing a table.  The result lies in about [-1, 1]; it is 0 at integer
 * lattice points. */
typedef struct trav__perlin {
    uint8_t perm[512];
    double ox, oy; /* lattice offset */
} trav__perlin;

void trav__perlin_init(trav__perlin *p, trav__rng *r);
double trav__perlin2(const trav__perlin *p, double x, double y);

/* Fractal (fBm) sum of `octaves` Perlin octaves: sum_k g^k noise_k(l^k x,
 * l^k y) with gain g and lacunarity l, octave k using table p[k]. */
double trav__fbm2(const trav__perlin *p, int octaves, double gain, double lacunarity,
                  double x, double y);

/* exp(x) for x <= 0 from IEEE arithmetic only (Cody-Waite reduction and a
 * degree-13 Taylor polynomial, relative error < 1e-15), so Gaussian features
 * do not depend on the platform's libm.  Returns 0 below -708. */
static inline double trav__exp_neg(double x)
{
    if (!(x > -708.0))
        return 0.0;
    if (x > 0.0)
        x = 0.0;
    const double inv_ln2 = 1.4426950408889634074;
    const double ln2_hi = 6.93147180369123816490e-01; /* 32 significant bits */
    const double ln2_lo = 1.90821492927058770002e-10;
    double k = floor(x * inv_ln2 + 0.5);
    double r = (x - k * ln2_hi) - k * ln2_lo; /* |r| <= 0.3466 */
    double p = 1.0 / 6227020800.0;            /* 1/13! */
    p = p * r + 1.0 / 479001600.0;
    p = p * r + 1.0 / 39916800.0;
    p = p * r + 1.0 / 3628800.0;
    p = p * r + 1.0 / 362880.0;
    p = p * r + 1.0 / 40320.0;
    p = p * r + 1.0 / 5040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    return ldexp(p, (int)k); /* exact scaling by 2^k */
}

#ifdef __cplusplus
}
#endif
#endif
