/* The shared ("dense") convolution trunk of trav-cnn-2 over a whole grid.
 *
 * A trav-cnn-2 patch is a 64 x 32 window of a grid G (the rotated grid of a
 * sweep, lib/sweep_grid.c).  Its convolutions are valid (no padding) and its
 * first kernels sum to zero (the patch's height offset drops out), so every
 * activation of the window is an activation of G.  Pooling halves the
 * resolution three times; computing each stage at full resolution with the
 * per-patch path's stride as dilation (1, 2, 4) gives every offset's
 * activations at once ("a trous" evaluation, the dense form of
 * shift-and-stitch):
 *
 *   C1 = conv3x3(G)            P1[a][b] = relu(max C1[a..a+1][b..b+1] + b1)
 *   C2 = conv2x2 dil 2 (P1)    P2[a][b] = relu(max C2[a, a+2][b, b+2] + b2)
 *   C3 = conv2x2 dil 4 (P2)    P3[a][b] = relu(max C3[a, a+4][b, b+4] + b3)
 *
 * and the features of the window at (m, n) are P3[o][m + 8r][n + 8c], r < 7,
 * c < 3: exactly the per-patch ones (same fused operations in the same order,
 * lib/cnn_kern.h).  Cost per grid cell: 890 multiply-adds, against 369,000
 * per patch on the per-patch path, so the trunk becomes negligible next to
 * the fc layers and heads (which still run per point). */
#include "cnn_dense.h"

#include <string.h>

#define NF TRAV__NF

/* Row stride: the kernels compute whole vectors (up to 15 columns past the
 * valid ones) and read up to 4 columns further. */
static size_t stride_of(int GB) { return ((size_t)GB + 15) / 16 * 16 + 32; }

size_t trav__cnn_dense_stride(int GB) { return stride_of(GB); }

/* One plane: GA rows plus a slack row. */
static size_t plane_of(int GA, int GB) { return ((size_t)GA + 1) * stride_of(GB); }

size_t trav__cnn_dense_floats(int GA, int GB) { return (1 + 2 * NF) * plane_of(GA, GB); }

/* One stage, row by row: conv row a, then pool row a - d, whose inputs (conv
 * rows a - d and a) are then still in cache -- the conv planes of a block
 * are larger than L2, and a separate pool pass streamed them back from
 * memory.  The pool may overwrite its own input plane's rows (Y) behind the
 * conv: pool row a - d lands in input row a - d, which conv rows > a never
 * read (they read rows >= a + 1).  Element by element the same operations as
 * whole-plane passes. */
static void stage(const trav__cnn_kernels *k,
                  void (*conv)(const float *, const float *, float *, int, int, size_t, size_t),
                  const float *in, const float *w, const float *bias, float *X, float *Y, int d,
                  int AC, int BC, int AP, int BP, size_t S, size_t PS)
{
    for (int a = 0; a < AC; a++) {
        conv(in + (size_t)a * S, w, X + (size_t)a * S, 1, BC, S, PS);
        if (a - d >= 0 && a - d < AP)
            k->dpool(X + (size_t)(a - d) * S, bias, Y + (size_t)(a - d) * S, d, 1, BP, S, PS);
    }
}

void trav__cnn_dense_trunk(const trav_cnn *cnn, float *buf, int GA, int GB)
{
    const trav__cnn_kernels *k = cnn->kern;
    const size_t S = stride_of(GB), PS = plane_of(GA, GB);
    const float *G = buf;
    float *X = buf + PS, *Y = X + NF * PS;
    /* Pool rows AP = AC - d: the last one needs conv row AC - 1. */
    stage(k, k->dconv1, G, cnn->conv_w[0], cnn->conv_b[0], X, Y, 1, GA - 2, GB - 2, GA - 3,
          GB - 3, S, PS);
    stage(k, k->dconv2, Y, cnn->conv_w[1], cnn->conv_b[1], X, Y, 2, GA - 5, GB - 5, GA - 7,
          GB - 7, S, PS);
    stage(k, k->dconv3, Y, cnn->conv_w[2], cnn->conv_b[2], X, Y, 4, GA - 11, GB - 11, GA - 15,
          GB - 15, S, PS);
}

void trav__cnn_dense_gather(const float *buf, int GA, int GB, int m, int n, trav_cnn_ws *ws,
                            int slot)
{
    const size_t S = stride_of(GB), PS = plane_of(GA, GB);
    const float *P3 = buf + (1 + NF) * PS;
    const int g = slot / TRAV__LANES, l = slot % TRAV__LANES;
    float *f = ws->feat + (size_t)g * TRAV__V_FEATURES * TRAV__LANES + l;
    int q = 0;
    for (int o = 0; o < NF; o++)
        for (int r = 0; r < TRAV__V3H; r++) {
            const float *row = P3 + (size_t)o * PS + (size_t)(m + 8 * r) * S + n;
            for (int c = 0; c < TRAV__V3W; c++, q++)
                f[(size_t)q * TRAV__LANES] = row[8 * c];
        }
}

void trav__cnn_dense_clear_lanes(trav_cnn_ws *ws, int nb)
{
    /* Lanes past nb of the last group: zeros, as the per-patch path feeds. */
    const int ng = (nb + TRAV__LANES - 1) / TRAV__LANES;
    for (int slot = nb; slot < ng * TRAV__LANES; slot++) {
        const int g = slot / TRAV__LANES, l = slot % TRAV__LANES;
        float *f = ws->feat + (size_t)g * TRAV__V_FEATURES * TRAV__LANES + l;
        for (int q = 0; q < TRAV__V_FEATURES; q++)
            f[(size_t)q * TRAV__LANES] = 0.0f;
    }
}
