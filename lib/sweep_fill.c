/* Resampling the terrain onto a rotated lattice (lib/sweep_grid.c) for the
 * rows that lie inside the terrain: 8 nodes at a time with AVX-512 where the
 * CPU has it (chosen at run time, like the network's kernels), else one at a
 * time.  Both compute, node by node, exactly lib/patch.c's bilinear formula
 * (coordinates in double, floor, the fraction rounded to float, the
 * interpolation in float, no fused multiply-adds; then minus zsub), so they
 * give the same bits as each other and as height_f in lib/sweep_grid.c
 * (tested). */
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
#endif

/* 1: the AVX-512 rows, where the network runs its AVX-512 kernels (so
 * TRAV_CNN_KERNEL=c or avx2 selects the portable rows too) and the CPU has
 * AVX512DQ; 0: the portable ones. */
#ifdef HAVE_AVX512_FILL
static int use_avx512(void)
{
    static int cached = -1;
    int c;
#ifdef _OPENMP
#pragma omp atomic read
#endif
    c = cached;
    if (c < 0) {
        c = trav__cnn_best_kernels() == &trav__cnn_kern_avx512 &&
            __builtin_cpu_supports("avx512dq");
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
    if (simd && use_avx512()) {
        fill_row_avx512(base, nx, us, vs, lu, lv, nlo, b0, b1, zsub, row);
        return;
    }
#else
    (void)simd;
#endif
    fill_row_c(base, nx, us, vs, lu, lv, nlo, b0, b1, zsub, row);
}
