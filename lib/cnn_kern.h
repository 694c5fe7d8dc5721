/* Forward-pass kernels, written once for every instruction set.
 *
 * Included by lib/cnn_kernels.c once per variant, with these defined:
 *   KV(name)        the variant's symbol suffix, e.g. name##_avx512
 *   VEC             vector type of VL floats
 *   VL              floats per vector (16, 8 or 1)
 *   VLOAD(p) VSTORE(p, v) VSET1(x) VZERO()
 *   VFMA(a, b, c)   a * b + c with ONE rounding (fused)
 *   VADD(a, b) VMAX(a, b)   VMAX(a, b) = a > b ? a : b, lane-wise
 *   CONV_CP         output channels per conv pass (divides 10)
 *   FC_CV           vectors per FC register block
 * and optionally (register blocks for 16 registers, AVX2):
 *   FC_RB           FC rows per register block (divides TRAV__FC_R; FC_CV <= 3)
 *   CONV_PLAN       the conv blocks of a pooled pixel (see conv_blk)
 *   DROW_BV DROW_NQ column vectors x output channels per dense-row block
 *   VTRANSPOSE8(v)  transpose 8 vectors of 8 floats in place (lanes())
 * Which outputs a register block computes together may differ between the
 * variants; what each output is computed from, and in what order, may not.
 *
 * Every lane executes the same operations in the same order in every
 * variant -- conv: acc = 0, then fma over (c, ky, kx); max over the 2x2
 * window as max(max(p00, p01), max(p10, p11)); + bias; ReLU -- fc: acc =
 * bias, then fma over k in order; ReLU -- so the variants agree bit for bit.
 * (Adding the bias after the max equals PyTorch's order conv+bias, ReLU,
 * pool exactly: rounding x + b is monotonic in x.) */

#define KL TRAV__LANES

static inline __attribute__((always_inline)) void
KV(conv_impl)(const float *restrict in, const float *restrict w,
              const float *restrict bias, float *restrict out, const int cin,
              const int Hp, const int Wp, const int K, const int Ho, const int Wo,
              const int opad)
{
    const int Hop = Ho + 2 * opad, Wop = Wo + 2 * opad;
    for (int s = 0; s < KL / VL; s++) {
        for (int py = 0; py < Ho; py++) {
            for (int px = 0; px < Wo; px++) {
                for (int cb = 0; cb < TRAV__NF / CONV_CP; cb++) {
                    VEC acc[4][CONV_CP];
#pragma GCC unroll 16
                    for (int p = 0; p < 4; p++)
#pragma GCC unroll 16
                        for (int q = 0; q < CONV_CP; q++)
                            acc[p][q] = VZERO();
                    for (int c = 0; c < cin; c++) {
                        const float *ib =
                            in + ((size_t)(c * Hp + 2 * py) * Wp + 2 * px) * KL + s * VL;
                        const float *wb = w + ((size_t)(cb * CONV_CP) * cin + c) * K * K;
#pragma GCC unroll 3
                        for (int ky = 0; ky < K; ky++) {
#pragma GCC unroll 3
                            for (int kx = 0; kx < K; kx++) {
                                VEC wv[CONV_CP];
#pragma GCC unroll 16
                                for (int q = 0; q < CONV_CP; q++)
                                    wv[q] = VSET1(wb[(size_t)q * cin * K * K + ky * K + kx]);
#pragma GCC unroll 4
                                for (int p = 0; p < 4; p++) {
                                    const int dy = p >> 1, dx = p & 1;
                                    VEC v = VLOAD(ib + ((dy + ky) * Wp + dx + kx) * KL);
#pragma GCC unroll 16
                                    for (int q = 0; q < CONV_CP; q++)
                                        acc[p][q] = VFMA(wv[q], v, acc[p][q]);
                                }
                            }
                        }
                    }
#pragma GCC unroll 16
                    for (int q = 0; q < CONV_CP; q++) {
                        const int o = cb * CONV_CP + q;
                        VEC m = VMAX(VMAX(acc[0][q], acc[1][q]), VMAX(acc[2][q], acc[3][q]));
                        m = VADD(m, VSET1(bias[o]));
                        m = VMAX(m, VZERO());
                        VSTORE(out + ((size_t)(o * Hop + py + opad) * Wop + px + opad) * KL +
                                   s * VL,
                               m);
                    }
                }
            }
        }
    }
}

#ifdef CONV_PLAN
/* Register blocks for 16 registers (AVX2): CONV_PLAN lists 4 blocks
 * {o0, NQ, p0, NP} that cover each pooled pixel and sub-vector: output
 * channels o0 .. o0 + NQ - 1 at pool positions p0 .. p0 + NP - 1 (NP = 4:
 * all; NP = 2: the first pair, whose max waits in tmp, then the second).
 * Each accumulator takes the same fused multiply-adds in the same order as
 * in conv_impl, and the pool the same maxima: only which outputs share a
 * pass over the input changes (12 accumulators per pass instead of 8). */
static inline __attribute__((always_inline)) void
KV(conv_blk)(const float *restrict in, const float *restrict w, const float *restrict bias,
             float *restrict out, VEC *restrict tmp, const int cin, const int Hp, const int Wp,
             const int K, const int Hop, const int Wop, const int opad, const int s,
             const int py, const int px, const int o0, const int NQ, const int p0, const int NP)
{
    VEC acc[4][TRAV__NF];
#pragma GCC unroll 4
    for (int p = 0; p < NP; p++)
#pragma GCC unroll 10
        for (int q = 0; q < NQ; q++)
            acc[p][q] = VZERO();
    for (int c = 0; c < cin; c++) {
        const float *ib = in + ((size_t)(c * Hp + 2 * py) * Wp + 2 * px) * KL + s * VL;
        const float *wb = w + ((size_t)o0 * cin + c) * K * K;
#pragma GCC unroll 3
        for (int ky = 0; ky < K; ky++) {
#pragma GCC unroll 3
            for (int kx = 0; kx < K; kx++) {
                VEC v[4];
#pragma GCC unroll 4
                for (int p = 0; p < NP; p++) {
                    const int dy = (p0 + p) >> 1, dx = (p0 + p) & 1;
                    v[p] = VLOAD(ib + ((dy + ky) * Wp + dx + kx) * KL);
                }
#pragma GCC unroll 10
                for (int q = 0; q < NQ; q++) {
                    const VEC wv = VSET1(wb[(size_t)q * cin * K * K + ky * K + kx]);
#pragma GCC unroll 4
                    for (int p = 0; p < NP; p++)
                        acc[p][q] = VFMA(wv, v[p], acc[p][q]);
                }
            }
        }
    }
#pragma GCC unroll 10
    for (int q = 0; q < NQ; q++) {
        const int o = o0 + q;
        VEC m;
        if (NP == 4) {
            m = VMAX(VMAX(acc[0][q], acc[1][q]), VMAX(acc[2][q], acc[3][q]));
        } else if (p0 == 0) {
            tmp[q] = VMAX(acc[0][q], acc[1][q]);
            continue;
        } else {
            m = VMAX(tmp[q], VMAX(acc[0][q], acc[1][q]));
        }
        m = VADD(m, VSET1(bias[o]));
        m = VMAX(m, VZERO());
        VSTORE(out + ((size_t)(o * Hop + py + opad) * Wop + px + opad) * KL + s * VL, m);
    }
}

/* Block i of layer L as a function of its own: GCC allocates each block's
 * registers well alone, and spills when several are inlined together. */
#define KV_CONV_BLK(L, i, cin, Hp, Wp, K, Ho, Wo, opad)                                      \
    static __attribute__((noinline)) void KV(L##_b##i)(                                     \
        const float *restrict in, const float *restrict w, const float *restrict bias,      \
        float *restrict out, VEC *restrict tmp, int s, int py, int px)                      \
    {                                                                                       \
        static const int plan[4][4] = {CONV_PLAN};                                          \
        KV(conv_blk)(in, w, bias, out, tmp, cin, Hp, Wp, K, (Ho) + 2 * (opad),              \
                     (Wo) + 2 * (opad), opad, s, py, px, plan[i][0], plan[i][1], plan[i][2], \
                     plan[i][3]);                                                           \
    }
#define KV_CONV(L, cin, Hp, Wp, K, Ho, Wo, opad)                                             \
    KV_CONV_BLK(L, 0, cin, Hp, Wp, K, Ho, Wo, opad)                                          \
    KV_CONV_BLK(L, 1, cin, Hp, Wp, K, Ho, Wo, opad)                                          \
    KV_CONV_BLK(L, 2, cin, Hp, Wp, K, Ho, Wo, opad)                                          \
    KV_CONV_BLK(L, 3, cin, Hp, Wp, K, Ho, Wo, opad)                                          \
    static void KV(L)(const float *in, const float *w, const float *b, float *out)          \
    {                                                                                       \
        for (int py = 0; py < (Ho); py++)                                                   \
            for (int px = 0; px < (Wo); px++)                                               \
                for (int s = 0; s < KL / VL; s++) {                                         \
                    VEC tmp[TRAV__NF];                                                      \
                    KV(L##_b0)(in, w, b, out, tmp, s, py, px);                              \
                    KV(L##_b1)(in, w, b, out, tmp, s, py, px);                              \
                    KV(L##_b2)(in, w, b, out, tmp, s, py, px);                              \
                    KV(L##_b3)(in, w, b, out, tmp, s, py, px);                              \
                }                                                                           \
    }
#endif
/* A layer through conv_impl (the first layers everywhere: with one input
 * channel a pass is 9 taps, too short for the blocks above). */
#define KV_CONV_IMPL(L, cin, Hp, Wp, K, Ho, Wo, opad)                                        \
    static void KV(L)(const float *in, const float *w, const float *b, float *out)          \
    {                                                                                       \
        KV(conv_impl)(in, w, b, out, cin, Hp, Wp, K, Ho, Wo, opad);                         \
    }
#ifndef CONV_PLAN
#define KV_CONV KV_CONV_IMPL
#endif

/* trav-cnn-1: 3x3, padding 1 (the input has a zero border). */
KV_CONV_IMPL(conv1, 1, TRAV__H0 + 2, TRAV__W0 + 2, 3, TRAV__H0 / 2, TRAV__W0 / 2, 1)
KV_CONV(conv2, TRAV__NF, TRAV__H0 / 2 + 2, TRAV__W0 / 2 + 2, 3, TRAV__H0 / 4, TRAV__W0 / 4, 1)
KV_CONV(conv3, TRAV__NF, TRAV__H0 / 4 + 2, TRAV__W0 / 4 + 2, 3, TRAV__H0 / 8, TRAV__W0 / 8, 0)

/* trav-cnn-2: valid convolutions (kernels 3, 2, 2), floor pooling:
 * 64x32 -> 62x30 -> 31x15 -> 30x14 -> 15x7 -> 14x6 -> 7x3. */
KV_CONV_IMPL(vconv1, 1, TRAV__H0, TRAV__W0, 3, TRAV__V1H, TRAV__V1W, 0)
KV_CONV(vconv2, TRAV__NF, TRAV__V1H, TRAV__V1W, 2, TRAV__V2H, TRAV__V2W, 0)
KV_CONV(vconv3, TRAV__NF, TRAV__V2H, TRAV__V2W, 2, TRAV__V3H, TRAV__V3W, 0)

/* The shared (dense) trunk of trav-cnn-2 over a whole grid (lib/cnn_dense.c),
 * one output row per call, planes [channel][row][col] with the vector along
 * the columns:
 *
 *   drow:  out[o][b] = sum over (c, ky, kx) of w[o][c][ky][kx] *
 *          in[c][ky T + d kx + b]                 for b < B (+ VL slack)
 *   dpool: out[o][b] = ReLU(max(max(in[o][b], in[o][b + d]),
 *                               max(in[o][T + b], in[o][T + b + d])) + bias[o])
 *
 * T is the offset from an input row to the row d rows further (d times the
 * row stride in a whole plane; in a ring buffer of rows it may be negative);
 * pi and po are the input and output plane strides.  d is the dilation, the
 * stride the per-patch path has reached at this layer (1, 2, 4): a window of
 * the dense maps at any offset is the per-patch activation map (the "a trous"
 * form of shift-and-stitch).  Accumulation starts at 0 and runs over
 * (c, ky, kx) in conv_impl's order, the pool takes the maxima in its order
 * and adds the bias after it: the same fused operations, so a window equals
 * the per-patch activations bit for bit. */
#ifdef DROW_NQ
/* DROW_BV vectors of columns times DROW_NQ output channels per register
 * block (16 registers: 2 x 5, 2 + 5 loads per 10 multiply-adds instead of
 * 1 + 10 per 10), the same fused multiply-adds into each accumulator. */
static inline __attribute__((always_inline)) void
KV(drow_blk)(const float *restrict in, const ptrdiff_t T, const size_t pi,
             const float *restrict w, float *restrict out, const size_t po, const int cin,
             const int K, const int d, const int b, const int q0)
{
    VEC acc[DROW_BV][DROW_NQ];
#pragma GCC unroll 4
    for (int u = 0; u < DROW_BV; u++)
#pragma GCC unroll 10
        for (int q = 0; q < DROW_NQ; q++)
            acc[u][q] = VZERO();
    for (int c = 0; c < cin; c++) {
        const float *ib = in + (size_t)c * pi + b;
#pragma GCC unroll 3
        for (int ky = 0; ky < K; ky++)
#pragma GCC unroll 3
            for (int kx = 0; kx < K; kx++) {
                VEC v[DROW_BV];
#pragma GCC unroll 4
                for (int u = 0; u < DROW_BV; u++)
                    v[u] = VLOADU(ib + ky * T + d * kx + u * VL);
#pragma GCC unroll 10
                for (int q = 0; q < DROW_NQ; q++) {
                    const VEC wv = VSET1(w[((size_t)(q0 + q) * cin + c) * K * K + ky * K + kx]);
#pragma GCC unroll 4
                    for (int u = 0; u < DROW_BV; u++)
                        acc[u][q] = VFMA(wv, v[u], acc[u][q]);
                }
            }
    }
#pragma GCC unroll 4
    for (int u = 0; u < DROW_BV; u++)
#pragma GCC unroll 10
        for (int q = 0; q < DROW_NQ; q++)
            VSTOREU(out + (size_t)(q0 + q) * po + b + u * VL, acc[u][q]);
}
#endif

static inline __attribute__((always_inline)) void
KV(drow_impl)(const float *restrict in, const ptrdiff_t T, const size_t pi,
              const float *restrict w, float *restrict out, const size_t po, const int cin,
              const int K, const int d, const int B)
{
    int b0 = 0;
#ifdef DROW_NQ
    for (; b0 + DROW_BV * VL <= B; b0 += DROW_BV * VL)
#pragma GCC unroll 10
        for (int q0 = 0; q0 < TRAV__NF; q0 += DROW_NQ)
            KV(drow_blk)(in, T, pi, w, out, po, cin, K, d, b0, q0);
#endif
    for (int b = b0; b < B; b += VL) {
        VEC acc[TRAV__NF];
#pragma GCC unroll 16
        for (int q = 0; q < TRAV__NF; q++)
            acc[q] = VZERO();
        for (int c = 0; c < cin; c++) {
            const float *ib = in + (size_t)c * pi + b;
#pragma GCC unroll 3
            for (int ky = 0; ky < K; ky++)
#pragma GCC unroll 3
                for (int kx = 0; kx < K; kx++) {
                    VEC v = VLOADU(ib + ky * T + d * kx);
#pragma GCC unroll 16
                    for (int q = 0; q < TRAV__NF; q++)
                        acc[q] = VFMA(VSET1(w[((size_t)q * cin + c) * K * K + ky * K + kx]), v,
                                      acc[q]);
                }
        }
#pragma GCC unroll 16
        for (int q = 0; q < TRAV__NF; q++)
            VSTOREU(out + (size_t)q * po + b, acc[q]);
    }
}

static void KV(drow1)(const float *in, ptrdiff_t T, size_t pi, const float *w, float *out,
                      size_t po, int B)
{
    KV(drow_impl)(in, T, pi, w, out, po, 1, 3, 1, B);
}
static void KV(drow2)(const float *in, ptrdiff_t T, size_t pi, const float *w, float *out,
                      size_t po, int B)
{
    KV(drow_impl)(in, T, pi, w, out, po, TRAV__NF, 2, 2, B);
}
static void KV(drow3)(const float *in, ptrdiff_t T, size_t pi, const float *w, float *out,
                      size_t po, int B)
{
    KV(drow_impl)(in, T, pi, w, out, po, TRAV__NF, 2, 4, B);
}

static void KV(dpool)(const float *in, ptrdiff_t T, size_t pi, const float *bias, float *out,
                      size_t po, int d, int B)
{
    for (int o = 0; o < TRAV__NF; o++) {
        const float *r0 = in + (size_t)o * pi;
        const float *r1 = r0 + T;
        float *dst = out + (size_t)o * po;
        const VEC bv = VSET1(bias[o]);
        for (int b = 0; b < B; b += VL) {
            VEC m = VMAX(VMAX(VLOADU(r0 + b), VLOADU(r0 + b + d)),
                         VMAX(VLOADU(r1 + b), VLOADU(r1 + b + d)));
            m = VMAX(VADD(m, bv), VZERO());
            VSTOREU(dst + b, m);
        }
    }
}

/* FC over nv vectors (nv <= FC_CV, constant after inlining) starting at
 * vector index v0 of the block; vector v lives in group v / (KL/VL), sub-vector
 * v % (KL/VL). */
static inline __attribute__((always_inline)) void
KV(fc_impl)(const float *restrict x, const int v0, const int nv, const trav__fc *fc,
            float *restrict y, const int ystride, const int relu)
{
    const int K = fc->K;
    const float *restrict wp = fc->wp;
    const float *restrict bias = fc->b;
    const float *xb[FC_CV];
    float *yb[FC_CV];
#pragma GCC unroll 16
    for (int u = 0; u < FC_CV; u++) {
        int v = v0 + (u < nv ? u : 0);
        int g = v / (KL / VL), sv = v % (KL / VL);
        xb[u] = x + (size_t)g * K * KL + sv * VL;
        yb[u] = y + (size_t)g * ystride * KL + sv * VL;
    }
    for (int jb = 0; jb < fc->Jp / TRAV__FC_R; jb++) {
        VEC acc[FC_CV][TRAV__FC_R];
#pragma GCC unroll 16
        for (int u = 0; u < FC_CV; u++)
#pragma GCC unroll 8
            for (int r = 0; r < TRAV__FC_R; r++)
                if (u < nv)
                    acc[u][r] = VSET1(bias[jb * TRAV__FC_R + r]);
        const float *wk = wp + (size_t)jb * K * TRAV__FC_R;
        for (int k = 0; k < K; k++) {
            VEC wv[TRAV__FC_R];
#pragma GCC unroll 8
            for (int r = 0; r < TRAV__FC_R; r++)
                wv[r] = VSET1(wk[k * TRAV__FC_R + r]);
#pragma GCC unroll 16
            for (int u = 0; u < FC_CV; u++) {
                if (u < nv) {
                    VEC xv = VLOAD(xb[u] + (size_t)k * KL);
#pragma GCC unroll 8
                    for (int r = 0; r < TRAV__FC_R; r++)
                        acc[u][r] = VFMA(wv[r], xv, acc[u][r]);
                }
            }
        }
#pragma GCC unroll 16
        for (int u = 0; u < FC_CV; u++) {
            if (u < nv) {
#pragma GCC unroll 8
                for (int r = 0; r < TRAV__FC_R; r++) {
                    VEC a = acc[u][r];
                    if (relu)
                        a = VMAX(a, VZERO());
                    VSTORE(yb[u] + (size_t)(jb * TRAV__FC_R + r) * KL, a);
                }
            }
        }
    }
}

#ifdef FC_RB
/* The register block for 16 registers (AVX2): FC_CV vectors times FC_RB of
 * the TRAV__FC_R interleaved rows (FC_CV + FC_RB loads per FC_CV * FC_RB
 * multiply-adds: 3 + 4 per 12 instead of 1 + 8 per 8).  Each accumulator
 * still starts at the bias and takes k in order. */
static inline __attribute__((always_inline)) void
KV(fc_rb)(const float *restrict x, const int v0, const int nv, const trav__fc *fc,
          float *restrict y, const int ystride, const int relu)
{
    const int K = fc->K;
    const float *restrict wp = fc->wp;
    const float *restrict bias = fc->b;
    const float *xb[FC_CV];
    float *yb[FC_CV];
#pragma GCC unroll 16
    for (int u = 0; u < FC_CV; u++) {
        int v = v0 + (u < nv ? u : 0);
        int g = v / (KL / VL), sv = v % (KL / VL);
        xb[u] = x + (size_t)g * K * KL + sv * VL;
        yb[u] = y + (size_t)g * ystride * KL + sv * VL;
    }
    for (int jr = 0; jr < fc->Jp / FC_RB; jr++) {
        const int jb = jr / (TRAV__FC_R / FC_RB), r0 = jr % (TRAV__FC_R / FC_RB) * FC_RB;
        VEC acc[FC_CV][FC_RB];
#pragma GCC unroll 16
        for (int u = 0; u < FC_CV; u++)
#pragma GCC unroll 8
            for (int r = 0; r < FC_RB; r++)
                if (u < nv)
                    acc[u][r] = VSET1(bias[jb * TRAV__FC_R + r0 + r]);
        const float *wk = wp + (size_t)jb * K * TRAV__FC_R + r0;
        for (int k = 0; k < K; k++) {
            VEC xv[FC_CV];
#pragma GCC unroll 16
            for (int u = 0; u < FC_CV; u++)
                if (u < nv)
                    xv[u] = VLOAD(xb[u] + (size_t)k * KL);
#pragma GCC unroll 8
            for (int r = 0; r < FC_RB; r++) {
                const VEC wv = VSET1(wk[k * TRAV__FC_R + r]);
#pragma GCC unroll 16
                for (int u = 0; u < FC_CV; u++)
                    if (u < nv)
                        acc[u][r] = VFMA(wv, xv[u], acc[u][r]);
            }
        }
#pragma GCC unroll 16
        for (int u = 0; u < FC_CV; u++) {
            if (u < nv) {
#pragma GCC unroll 8
                for (int r = 0; r < FC_RB; r++) {
                    VEC a = acc[u][r];
                    if (relu)
                        a = VMAX(a, VZERO());
                    VSTORE(yb[u] + (size_t)(jb * TRAV__FC_R + r0 + r) * KL, a);
                }
            }
        }
    }
}

_Static_assert(FC_CV <= 3, "fc() instantiates blocks of FC_CV, 2 and 1 vectors");
static void KV(fc)(const float *x, int ng, const trav__fc *fc, float *y, int ystride,
                   int relu)
{
    const int nvec = ng * (KL / VL);
    for (int v = 0; v < nvec;) {
        /* Blocks of FC_CV vectors; a remainder of 1 borrows one from the
         * block before (4 = 2 + 2, 8 = 3 + 3 + 2). */
        const int left = nvec - v;
        const int nv = left < FC_CV ? left : left > FC_CV && left % FC_CV == 1 ? 2 : FC_CV;
        if (nv == FC_CV) {
            if (relu)
                KV(fc_rb)(x, v, FC_CV, fc, y, ystride, 1);
            else
                KV(fc_rb)(x, v, FC_CV, fc, y, ystride, 0);
        } else if (nv == 2) {
            if (relu)
                KV(fc_rb)(x, v, 2, fc, y, ystride, 1);
            else
                KV(fc_rb)(x, v, 2, fc, y, ystride, 0);
        } else {
            if (relu)
                KV(fc_rb)(x, v, 1, fc, y, ystride, 1);
            else
                KV(fc_rb)(x, v, 1, fc, y, ystride, 0);
        }
        v += nv;
    }
}
#else
static void KV(fc)(const float *x, int ng, const trav__fc *fc, float *y, int ystride,
                   int relu)
{
    const int nvec = ng * (KL / VL);
    int v = 0;
    for (; v + FC_CV <= nvec; v += FC_CV) {
        if (relu)
            KV(fc_impl)(x, v, FC_CV, fc, y, ystride, 1);
        else
            KV(fc_impl)(x, v, FC_CV, fc, y, ystride, 0);
    }
    /* Remainder (small batches): one vector at a time. */
    for (; v < nvec; v++) {
        if (relu)
            KV(fc_impl)(x, v, 1, fc, y, ystride, 1);
        else
            KV(fc_impl)(x, v, 1, fc, y, ystride, 0);
    }
}
#endif

static void KV(lanes)(const float *const *src, const int pad, float *in0)
{
    const int Wp = TRAV__W0 + 2 * pad;
#ifdef VTRANSPOSE8
    /* 8 x 8 blocks: 8 samples of a row of 8 patches in, each sample's 8
     * lanes out (one pass over in0, in order). */
    for (int r = 0; r < TRAV__H0; r++) {
        float *dst = in0 + ((size_t)(r + pad) * Wp + pad) * KL;
        for (int c = 0; c < TRAV__W0; c += 8)
            for (int h = 0; h < KL; h += 8) {
                VEC v[8];
#pragma GCC unroll 8
                for (int i = 0; i < 8; i++)
                    v[i] = VLOADU(src[h + i] + r * TRAV__W0 + c);
                VTRANSPOSE8(v);
#pragma GCC unroll 8
                for (int j = 0; j < 8; j++)
                    VSTORE(dst + (size_t)(c + j) * KL + h, v[j]);
            }
    }
#else
    for (int l = 0; l < KL; l++)
        for (int r = 0; r < TRAV__H0; r++) {
            float *dst = in0 + ((size_t)(r + pad) * Wp + pad) * KL + l;
            for (int c = 0; c < TRAV__W0; c++)
                dst[c * KL] = src[l][r * TRAV__W0 + c];
        }
#endif
}

const trav__cnn_kernels KV(trav__cnn_kern) = {
    KV_NAME, KV(conv1), KV(conv2), KV(conv3), KV(fc),
    KV(vconv1), KV(vconv2), KV(vconv3), KV(drow1), KV(drow2), KV(drow3), KV(dpool),
    KV(lanes),
};

#undef KL
#undef KV_CONV
#undef KV_CONV_IMPL
#ifdef KV_CONV_BLK
#undef KV_CONV_BLK
#endif
