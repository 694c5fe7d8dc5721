/* The forward-pass kernels for each instruction set, from one template
 * (lib/cnn_kern.h).  The SIMD variants are compiled with GCC target pragmas,
 * so the library needs no -march flag and runs on any x86-64: lib/cnn_model.c picks
 * the best variant the CPU supports at load time.  All variants use fused
 * multiply-adds (the portable one through fmaf()), which keeps their results
 * bit-identical. */
#include "cnn_internal.h"

#include <math.h>

/* ---- Portable C: one float per "vector", fmaf() for the fused multiply-add.
 * (Slow where fmaf is emulated in software; used on non-x86 hosts and as the
 * reference in tests.) */
#define KV(name) name##_c
#define KV_NAME "c"
#define VEC float
#define VL 1
#define VLOAD(p) (*(p))
#define VSTORE(p, v) (*(p) = (v))
#define VLOADU(p) (*(p))
#define VSTOREU(p, v) (*(p) = (v))
#define VSET1(x) (x)
#define VZERO() 0.0f
#define VFMA(a, b, c) fmaf((a), (b), (c))
#define VADD(a, b) ((a) + (b))
#define VMAX(a, b) ((a) > (b) ? (a) : (b))
#define CONV_CP 10
#define FC_CV 4
#include "cnn_kern.h"
#undef KV
#undef KV_NAME
#undef VEC
#undef VL
#undef VLOAD
#undef VSTORE
#undef VLOADU
#undef VSTOREU
#undef VSET1
#undef VZERO
#undef VFMA
#undef VADD
#undef VMAX
#undef CONV_CP
#undef FC_CV

#ifdef TRAV__CNN_X86
#include <immintrin.h>

/* ---- AVX2 + FMA (8 floats, 16 ymm registers). */
#pragma GCC push_options
#pragma GCC target("avx2,fma")
/* v[i][j] -> v[j][i] for an 8 x 8 block of floats. */
static inline __attribute__((always_inline)) void transpose8_avx2(__m256 *v)
{
    __m256 t[8], s[8];
    for (int i = 0; i < 8; i += 2) {
        t[i] = _mm256_unpacklo_ps(v[i], v[i + 1]);
        t[i + 1] = _mm256_unpackhi_ps(v[i], v[i + 1]);
    }
    for (int i = 0; i < 8; i += 4) {
        s[i] = _mm256_shuffle_ps(t[i], t[i + 2], _MM_SHUFFLE(1, 0, 1, 0));
        s[i + 1] = _mm256_shuffle_ps(t[i], t[i + 2], _MM_SHUFFLE(3, 2, 3, 2));
        s[i + 2] = _mm256_shuffle_ps(t[i + 1], t[i + 3], _MM_SHUFFLE(1, 0, 1, 0));
        s[i + 3] = _mm256_shuffle_ps(t[i + 1], t[i + 3], _MM_SHUFFLE(3, 2, 3, 2));
    }
    for (int i = 0; i < 4; i++) {
        v[i] = _mm256_permute2f128_ps(s[i], s[i + 4], 0x20);
        v[i + 4] = _mm256_permute2f128_ps(s[i], s[i + 4], 0x31);
    }
}
#define KV(name) name##_avx2
#define KV_NAME "avx2"
#define VEC __m256
#define VL 8
#define VLOAD(p) _mm256_load_ps(p)
#define VSTORE(p, v) _mm256_store_ps((p), (v))
#define VLOADU(p) _mm256_loadu_ps(p)
#define VSTOREU(p, v) _mm256_storeu_ps((p), (v))
#define VSET1(x) _mm256_set1_ps(x)
#define VZERO() _mm256_setzero_ps()
#define VFMA(a, b, c) _mm256_fmadd_ps((a), (b), (c))
#define VADD(a, b) _mm256_add_ps((a), (b))
#define VMAX(a, b) _mm256_max_ps((a), (b))
/* Register blocks of 12 or 10 accumulators out of 16 registers (tuned on AMD
 * Zen 3, two 256-bit FMA pipes and two 256-bit loads per cycle: at most as
 * many loads as multiply-adds, and at least 8 independent accumulators for
 * the FMA latency of 4).  conv1: 4 pool positions x 2 channels (9 taps per
 * pass); conv2, conv3: 2 pool positions x 6, then x 4 channels; fc: 3
 * vectors x 4 rows; dense rows: 2 vectors x 5 channels. */
#define CONV_CP 2
#define CONV_PLAN {0, 6, 0, 2}, {0, 6, 2, 2}, {6, 4, 0, 2}, {6, 4, 2, 2}
#define FC_CV 3
#define FC_RB 4
#define DROW_BV 2
#define DROW_NQ 5
#define VTRANSPOSE8(v) transpose8_avx2(v)
#include "cnn_kern.h"
#undef KV
#undef KV_NAME
#undef VEC
#undef VL
#undef VLOAD
#undef VSTORE
#undef VLOADU
#undef VSTOREU
#undef VSET1
#undef VZERO
#undef VFMA
#undef VADD
#undef VMAX
#undef CONV_CP
#undef FC_CV
#undef CONV_PLAN
#undef FC_RB
#undef DROW_BV
#undef DROW_NQ
#undef VTRANSPOSE8
#pragma GCC pop_options

/* ---- AVX-512 (16 floats: one vector per lane group, 32 zmm registers). */
#pragma GCC push_options
#pragma GCC target("avx512f,fma")
#define KV(name) name##_avx512
#define KV_NAME "avx512"
#define VEC __m512
#define VL 16
#define VLOAD(p) _mm512_load_ps(p)
#define VSTORE(p, v) _mm512_store_ps((p), (v))
#define VLOADU(p) _mm512_loadu_ps(p)
#define VSTOREU(p, v) _mm512_storeu_ps((p), (v))
#define VSET1(x) _mm512_set1_ps(x)
#define VZERO() _mm512_setzero_ps()
#define VFMA(a, b, c) _mm512_fmadd_ps((a), (b), (c))
#define VADD(a, b) _mm512_add_ps((a), (b))
#define VMAX(a, b) _mm512_max_ps((a), (b))
#define CONV_CP 5
#define FC_CV 2
#include "cnn_kern.h"
#undef KV
#undef KV_NAME
#undef VEC
#undef VL
#undef VLOAD
#undef VSTORE
#undef VLOADU
#undef VSTOREU
#undef VSET1
#undef VZERO
#undef VFMA
#undef VADD
#undef VMAX
#undef CONV_CP
#undef FC_CV
#pragma GCC pop_options
#endif
