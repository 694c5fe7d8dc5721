/* Resampling the terrain onto a rotated lattice (lib/sweep_grid.c) for the
 * rows that lie inside the terrain: 8 nodes at a time with AVX-512 or 4 with
 * AVX2 where the CPU has them (chosen at run time, like the network's
 * kernels), else one at a time.  All compute, node by node, exactly
 * lib/patch.c's bilinear formula (coordinates in double, floor, the fraction
 * rounded to float, the interpolation in float, no fused multiply-adds; then
 * minus zsub), so they give the same bits as each other and as height_f in
 * lib/sweep_grid.c (tested). */
#include "sweep_internal.h"

#include <math.h>

#define DS TRAV_PATCH_SPACING_M

static void fill_row_c(const float *base, int64_t nx, double us, double vs, double lu,
                       double lv, int64_t nlo, int64_t b0, int64_t GB, float zsub, float *row)
{
    for (int64_t b = b0; b < GB; b++) {
        const double t = (15.5 - (double)(b + nlo)) * DS;
        const double u = us + t * lu, v = vs + t * lv;
        const double fi = floor(u), fj = floor(v);
        const float *p0 = base + (int64_t)fj * nx + (int64_t)fi;
        const float *p1 = p0 + nx;
        const float fu = (float)(u - fi), fv = (float)(v - fj);
        const float top = p0[0] + fu * (p0[1] - p0[0]);
        const float bot = p1[0] + fu * (p1[1] - p1[0]);
        row[b] = (top + fv * (bot - top)) - zsub;
    }
}

#if defined(TRAV__CNN_X86) && defined(__x86_64__)
#define HAVE_AVX512_FILL 1
#include <immintrin.h>

#pragma GCC push_options
#pragma GCC target("avx512f,avx512dq")
static void fill_row_avx512(const float *base, int64_t nx, double us, double vs, double lu,
                            double lv, int64_t nlo, int64_t b0, int64_t GB, float zsub, float *row)
{
    const __m512d vus = _mm512_set1_pd(us), vvs = _mm512_set1_pd(vs);
    const __m512d vlu = _mm512_set1_pd(lu), vlv = _mm512_set1_pd(lv);
    const __m512d c155 = _mm512_set1_pd(15.5), cds = _mm512_set1_pd(DS);
    const __m512d iota = _mm512_set_pd(7, 6, 5, 4, 3, 2, 1, 0);
    const __m512i vnx = _mm512_set1_epi64(nx), one = _mm512_set1_epi64(1);
    const __m256 vz = _mm256_set1_ps(zsub);
    int64_t b = b0;
    for (; b + 8 <= GB; b += 8) {
        const __m512d bb = _mm512_add_pd(_mm512_set1_pd((double)(b + nlo)), iota);
        const __m512d t = _mm512_mul_pd(_mm512_sub_pd(c155, bb), cds);
        const __m512d u = _mm512_add_pd(vus, _mm512_mul_pd(t, vlu));
        const __m512d v = _mm512_add_pd(vvs, _mm512_mul_pd(t, vlv));
        const __m512d fi = _mm512_roundscale_pd(u, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
        const __m512d fj = _mm512_roundscale_pd(v, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
        const __m512i i0 = _mm512_add_epi64(_mm512_mullo_epi64(_mm512_cvttpd_epi64(fj), vnx),
                                            _mm512_cvttpd_epi64(fi));
        const __m512i i1 = _mm512_add_epi64(i0, vnx);
        const __m256 p00 = _mm512_i64gather_ps(i0, base, 4);
        const __m256 p01 = _mm512_i64gather_ps(_mm512_add_epi64(i0, one), base, 4);
        const __m256 p10 = _mm512_i64gather_ps(i1, base, 4);
        const __m256 p11 = _mm512_i64gather_ps(_mm512_add_epi64(i1, one), base, 4);
        const __m256 fu = _mm512_cvtpd_ps(_mm512_sub_pd(u, fi));
        const __m256 fv = _mm512_cvtpd_ps(_mm512_sub_pd(v, fj));
        const __m256 top = _mm256_add_ps(p00, _mm256_mul_ps(fu, _mm256_sub_ps(p01, p00)));
        const __m256 bot = _mm256_add_ps(p10, _mm256_mul_ps(fu, _mm256_sub_ps(p11, p10)));
        const __m256 z = _mm256_add_ps(top, _mm256_mul_ps(fv, _mm256_sub_ps(bot, top)));
        _mm256_storeu_ps(row + b, _mm256_sub_ps(z, vz));
    }
    fill_row_c(base, nx, us, vs, lu, lv, nlo, b, GB, zsub, row);
}
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx2")
/* Exact for the integers of (-2^51, 2^51): x + 1.5 * 2^52 has x in its low
 * mantissa bits (double to int64 without AVX-512). */
static inline __attribute__((always_inline)) __m256i floor_to_i64(__m256d x)
{
    const __m256d magic = _mm256_set1_pd(6755399441055744.0);
    return _mm256_sub_epi64(_mm256_castpd_si256(_mm256_add_pd(x, magic)),
                            _mm256_castpd_si256(magic));
}

/* 4 nodes at a time: each node's two horizontal neighbours are one 8-byte
 * gather of the pair (p[0], p[1]), split into the two lanes after it. */
static void fill_row_avx2(const float *base, int64_t nx, double us, double vs, double lu,
                          double lv, int64_t nlo, int64_t b0, int64_t GB, float zsub, float *row)
{
    const __m256d vus = _mm256_set1_pd(us), vvs = _mm256_set1_pd(vs);
    const __m256d vlu = _mm256_set1_pd(lu), vlv = _mm256_set1_pd(lv);
    const __m256d c155 = _mm256_set1_pd(15.5), cds = _mm256_set1_pd(DS);
    const __m256d iota = _mm256_set_pd(3, 2, 1, 0), vnx = _mm256_set1_pd((double)nx);
    const __m256i inx = _mm256_set1_epi64x(nx);
    const __m256i split = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
    const __m128 vz = _mm_set1_ps(zsub);
    const double *bd = (const double *)(const void *)base; /* gathered at 4-byte scale */
    int64_t b = b0;
    for (; b + 4 <= GB; b += 4) {
        const __m256d bb = _mm256_add_pd(_mm256_set1_pd((double)(b + nlo)), iota);
        const __m256d t = _mm256_mul_pd(_mm256_sub_pd(c155, bb), cds);
        const __m256d u = _mm256_add_pd(vus, _mm256_mul_pd(t, vlu));
        const __m256d v = _mm256_add_pd(vvs, _mm256_mul_pd(t, vlv));
        const __m256d fi = _mm256_round_pd(u, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
        const __m256d fj = _mm256_round_pd(v, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
        /* fj * nx + fi: integers well below 2^51, exact in double */
        const __m256i i0 = floor_to_i64(_mm256_add_pd(_mm256_mul_pd(fj, vnx), fi));
        const __m256i i1 = _mm256_add_epi64(i0, inx);
        const __m256 q0 = _mm256_permutevar8x32_ps(
            _mm256_castpd_ps(_mm256_i64gather_pd(bd, i0, 4)), split);
        const __m256 q1 = _mm256_permutevar8x32_ps(
            _mm256_castpd_ps(_mm256_i64gather_pd(bd, i1, 4)), split);
        const __m128 p00 = _mm256_castps256_ps128(q0), p01 = _mm256_extractf128_ps(q0, 1);
        const __m128 p10 = _mm256_castps256_ps128(q1), p11 = _mm256_extractf128_ps(q1, 1);
        const __m128 fu = _mm256_cvtpd_ps(_mm256_sub_pd(u, fi));
        const __m128 fv = _mm256_cvtpd_ps(_mm256_sub_pd(v, fj));
        const __m128 top = _mm_add_ps(p00, _mm_mul_ps(fu, _mm_sub_ps(p01, p00)));
        const __m128 bot = _mm_add_ps(p10, _mm_mul_ps(fu, _mm_sub_ps(p11, p10)));
        const __m128 z = _mm_add_ps(top, _mm_mul_ps(fv, _mm_sub_ps(bot, top)));
        _mm_storeu_ps(row + b, _mm_sub_ps(z, vz));
    }
    fill_row_c(base, nx, us, vs, lu, lv, nlo, b, GB, zsub, row);
}
#pragma GCC pop_options
#endif

/* 2: the AVX-512 rows, where the network runs its AVX-512 kernels and the
 * CPU has AVX512DQ; 1: the AVX2 rows, where it runs its AVX2 kernels (so
 * TRAV_CNN_KERNEL picks the rows too); 0: the portable ones. */
#ifdef HAVE_AVX512_FILL
static int simd_rows(void)
{
    static int cached = -1;
    int c;
#ifdef _OPENMP
#pragma omp atomic read
#endif
    c = cached;
    if (c < 0) {
        const trav__cnn_kernels *k = trav__cnn_best_kernels();
        c = k == &trav__cnn_kern_avx512 && __builtin_cpu_supports("avx512dq")
                ? 2
                : k == &trav__cnn_kern_avx2 || k == &trav__cnn_kern_avx512;
#ifdef _OPENMP
#pragma omp atomic write
#endif
        cached = c;
    }
    return c;
}
#endif

void trav__sweep_fill_row(const float *base, int64_t nx, double us, double vs, double lu,
                          double lv, int64_t nlo, int64_t b0, int64_t b1, float zsub, float *row,
                          int simd)
{
#ifdef HAVE_AVX512_FILL
    const int rows = simd ? simd_rows() : 0;
    if (rows == 2) {
        fill_row_avx512(base, nx, us, vs, lu, lv, nlo, b0, b1, zsub, row);
        return;
    }
    if (rows == 1) {
        fill_row_avx2(base, nx, us, vs, lu, lv, nlo, b0, b1, zsub, row);
        return;
    }
#else
    (void)simd;
#endif
    fill_row_c(base, nx, us, vs, lu, lv, nlo, b0, b1, zsub, row);
}
