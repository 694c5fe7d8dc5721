/* 4-float vectors for the solver's packed rows and the contact code's block
 * maxima: SSE2 on x86-64, plain floats elsewhere (the same results). */
#ifndef TRAV_SIM_V4_H
#define TRAV_SIM_V4_H

#include <LinearMath/btScalar.h>
#include <cstring>

/* 4-float vectors: SSE2 on x86-64, plain floats elsewhere (the same
 * per-lane operations in the same order, so the same results). */
#if defined(__SSE2__) && !defined(TRAV_SIM_NO_SSE)
#include <emmintrin.h>
typedef __m128 v4;
static inline v4 v4_load(const float *p) { return _mm_loadu_ps(p); }
static inline void v4_store(float *p, v4 a) { _mm_storeu_ps(p, a); }
static inline v4 v4_add(v4 a, v4 b) { return _mm_add_ps(a, b); }
static inline v4 v4_mul(v4 a, v4 b) { return _mm_mul_ps(a, b); }
static inline v4 v4_set1(float x) { return _mm_set1_ps(x); }
static inline v4 v4_zero() { return _mm_setzero_ps(); }
/* per lane a > b ? a : b */
static inline v4 v4_max(v4 a, v4 b) { return _mm_max_ps(a, b); }
/* w lane cleared */
static inline v4 v4_xyz(v4 a)
{
    return _mm_and_ps(a, _mm_castsi128_ps(_mm_set_epi32(0, -1, -1, -1)));
}
/* dot3 of four products in btVector3::dot's order ((x + y) + z); returns
 * dot(p0) + dot(p1) and dot(p2) + dot(p3) */
static inline void v4_dots(v4 p0, v4 p1, v4 p2, v4 p3, float *s01, float *s23)
{
    _MM_TRANSPOSE4_PS(p0, p1, p2, p3);
    v4 d = _mm_add_ps(_mm_add_ps(p0, p1), p2);
    v4 dh = _mm_movehl_ps(d, d);
    *s01 = _mm_cvtss_f32(_mm_add_ss(d, _mm_shuffle_ps(d, d, 1)));
    *s23 = _mm_cvtss_f32(_mm_add_ss(dh, _mm_shuffle_ps(dh, dh, 1)));
}
/* dot(p0) + dot(p1), the same order */
static inline float v4_dots2(v4 p0, v4 p1)
{
    v4 t = _mm_unpacklo_ps(p0, p1); /* x0 x1 y0 y1 */
    v4 u = _mm_unpackhi_ps(p0, p1); /* z0 z1 .. .. */
    v4 d = _mm_add_ps(_mm_add_ps(t, _mm_movehl_ps(t, t)), u);
    return _mm_cvtss_f32(_mm_add_ss(d, _mm_shuffle_ps(d, d, 1)));
}
#else
struct alignas(16) v4 {
    float f[4];
};
static inline v4 v4_load(const float *p) { return v4{{p[0], p[1], p[2], p[3]}}; }
static inline void v4_store(float *p, v4 a) { memcpy(p, a.f, sizeof a.f); }
static inline v4 v4_add(v4 a, v4 b)
{
    return v4{{a.f[0] + b.f[0], a.f[1] + b.f[1], a.f[2] + b.f[2], a.f[3] + b.f[3]}};
}
static inline v4 v4_mul(v4 a, v4 b)
{
    return v4{{a.f[0] * b.f[0], a.f[1] * b.f[1], a.f[2] * b.f[2], a.f[3] * b.f[3]}};
}
static inline v4 v4_set1(float x) { return v4{{x, x, x, x}}; }
static inline v4 v4_zero() { return v4{{0, 0, 0, 0}}; }
static inline v4 v4_max(v4 a, v4 b)
{
    v4 r;
    for (int k = 0; k < 4; k++) r.f[k] = a.f[k] > b.f[k] ? a.f[k] : b.f[k];
    return r;
}
static inline v4 v4_xyz(v4 a)
{
    a.f[3] = 0;
    return a;
}
static inline void v4_dots(v4 p0, v4 p1, v4 p2, v4 p3, float *s01, float *s23)
{
    *s01 = (p0.f[0] + p0.f[1] + p0.f[2]) + (p1.f[0] + p1.f[1] + p1.f[2]);
    *s23 = (p2.f[0] + p2.f[1] + p2.f[2]) + (p3.f[0] + p3.f[1] + p3.f[2]);
}
static inline float v4_dots2(v4 p0, v4 p1)
{
    return (p0.f[0] + p0.f[1] + p0.f[2]) + (p1.f[0] + p1.f[1] + p1.f[2]);
}
#endif

#endif
