/* Seeded PRNG (splitmix64 + xoshiro256**) and improved Perlin noise.
 * No rand(), no transcendental libm calls: the terrain generators must give the same bits for a
 * seed on every machine, whatever the thread count. */
#include "terrain_noise_internal.h"

#include <math.h>

uint64_t trav__splitmix64(uint64_t *state)
{
    uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

void trav__rng_seed(trav__rng *r, uint64_t seed, uint64_t stream)
{
    /* Mix the stream in through a second splitmix pass so that (seed, stream)
     * pairs never share a state sequence. */
    uint64_t st = seed;
    uint64_t a = trav__splitmix64(&st);
    st = a ^ (stream * 0xD1B54A32D192ED03ull + 0x8CB92BA72F3D8DD7ull);
    for (int k = 0; k < 4; k++)
        r->s[k] = trav__splitmix64(&st);
    if (!(r->s[0] | r->s[1] | r->s[2] | r->s[3]))
        r->s[0] = 1; /* the all-zero state is a fixed point */
}

void trav__rng_seed_collect(trav__rng *r, uint64_t master, uint64_t stream)
{
    uint64_t x = master ^ (0xD1B54A32D192ED03ull * (stream + 1));
    for (int k = 0; k < 4; k++)
        r->s[k] = trav__splitmix64(&x);
}

static inline uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

uint64_t trav__rng_next(trav__rng *r)
{
    uint64_t *s = r->s;
    uint64_t result = rotl(s[1] * 5, 7) * 9;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

double trav__rng_uniform(trav__rng *r)
{
    return (double)(trav__rng_next(r) >> 11) * 0x1.0p-53;
}

double trav__rng_range(trav__rng *r, double lo, double hi)
{
    return lo + (hi - lo) * trav__rng_uniform(r);
}

void trav__perlin_init(trav__perlin *p, trav__rng *r)
{
    uint8_t t[256];
    for (int k = 0; k < 256; k++)
        t[k] = (uint8_t)k;
    /* Fisher-Yates with an unbiased bounded draw (Lemire's multiply-shift
     * would be faster; 255 draws do not matter). */
    for (int k = 255; k > 0; k--) {
        uint64_t bound = (uint64_t)k + 1;
        uint64_t lim = UINT64_MAX - UINT64_MAX % bound;
        uint64_t v;
        do
            v = trav__rng_next(r);
        while (v >= lim);
        int m = (int)(v % bound);
        uint8_t tmp = t[k];
        t[k] = t[m];
        t[m] = tmp;
    }
    for (int k = 0; k < 512; k++)
        p->perm[k] = t[k & 255];
    p->ox = 256.0 * trav__rng_uniform(r);
    p->oy = 256.0 * trav__rng_uniform(r);
}

static inline double fade(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }

/* Dot product of the lattice gradient selected by hash with (x, y): the 8
 * directions (+-1, +-1), (+-1, 0), (0, +-1) scaled to unit length would make
 * the range exactly [-1, 1]; the unnormalised set is the classic choice. */
static inline double grad(int hash, double x, double y)
{
    switch (hash & 7) {
    case 0: return x + y;
    case 1: return -x + y;
    case 2: return x - y;
    case 3: return -x - y;
    case 4: return x;
    case 5: return -x;
    case 6: return y;
    default: return -y;
    }
}

double trav__perlin2(const trav__perlin *p, double x, double y)
{
    x += p->ox;
    y += p->oy;
    double fx = floor(x), fy = floor(y);
    int xi = (int)((int64_t)fx & 255), yi = (int)((int64_t)fy & 255);
    x -= fx;
    y -= fy;
    double u = fade(x), v = fade(y);
    const uint8_t *P = p->perm;
    int a = P[xi] + yi, b = P[xi + 1] + yi;
    double n00 = grad(P[a], x, y);
    double n10 = grad(P[b], x - 1.0, y);
    double n01 = grad(P[a + 1], x, y - 1.0);
    double n11 = grad(P[b + 1], x - 1.0, y - 1.0);
    double nx0 = n00 + u * (n10 - n00);
    double nx1 = n01 + u * (n11 - n01);
    return nx0 + v * (nx1 - nx0);
}

double trav__fbm2(const trav__perlin *p, int octaves, double gain, double lacunarity,
                  double x, double y)
{
    double sum = 0.0, amp = 1.0, f = 1.0;
    for (int k = 0; k < octaves; k++) {
        sum += amp * trav__perlin2(&p[k], x * f, y * f);
        amp *= gain;
        f *= lacunarity;
    }
    return sum;
}
