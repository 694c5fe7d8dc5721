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

/* trav-cnn-1: 3x3, padding 1 (the input has a zero border). */
static void KV(conv1)(const float *in, const float *w, const float *b, float *out)
{
    KV(conv_impl)(in, w, b, out, 1, TRAV__H0 + 2, TRAV__W0 + 2, 3, TRAV__H0 / 2, TRAV__W0 / 2, 1);
}
static void KV(conv2)(const float *in, const float *w, const float *b, float *out)
{
    KV(conv_impl)(in, w, b, out, TRAV__NF, TRAV__H0 / 2 + 2, TRAV__W0 / 2 + 2, 3, TRAV__H0 / 4,
                  TRAV__W0 / 4, 1);
}
static void KV(conv3)(const float *in, const float *w, const float *b, float *out)
{
    KV(conv_impl)(in, w, b, out, TRAV__NF, TRAV__H0 / 4 + 2, TRAV__W0 / 4 + 2, 3, TRAV__H0 / 8,
                  TRAV__W0 / 8, 0);
}

/* trav-cnn-2: valid convolutions (kernels 3, 2, 2), floor pooling:
 * 64x32 -> 62x30 -> 31x15 -> 30x14 -> 15x7 -> 14x6 -> 7x3. */
static void KV(vconv1)(const float *in, const float *w, const float *b, float *out)
{
    KV(conv_impl)(in, w, b, out, 1, TRAV__H0, TRAV__W0, 3, TRAV__V1H, TRAV__V1W, 0);
}
static void KV(vconv2)(const float *in, const float *w, const float *b, float *out)
{
    KV(conv_impl)(in, w, b, out, TRAV__NF, TRAV__V1H, TRAV__V1W, 2, TRAV__V2H, TRAV__V2W, 0);
}
static void KV(vconv3)(const float *in, const float *w, const float *b, float *out)
{
    KV(conv_impl)(in, w, b, out, TRAV__NF, TRAV__V2H, TRAV__V2W, 2, TRAV__V3H, TRAV__V3W, 0);
}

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
static inline __attribute__((always_inline)) void
KV(drow_impl)(const float *restrict in, const ptrdiff_t T, const size_t pi,
              const float *restrict w, float *restrict out, const size_t po, const int cin,
              const int K, const int d, const int B)
{
    for (int b = 0; b < B; b += VL) {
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

const trav__cnn_kernels KV(trav__cnn_kern) = {
    KV_NAME, KV(conv1), KV(conv2), KV(conv3), KV(fc),
    KV(vconv1), KV(vconv2), KV(vconv3), KV(drow1), KV(drow2), KV(drow3), KV(dpool),
};

#undef KL
