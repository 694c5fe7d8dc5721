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

/* The maps between the grid and P3 are kept only as rings of rows: each
 * holds what its consumer reads (rows a and a + d) when the pipeline below
 * has just produced row a + d.  Rows of C1, P1, C2, P2, C3. */
static const int ring_rows[5] = {2, 3, 3, 5, 5};

/* A ring's plane: its rows plus a slack row. */
static size_t ring_plane(int R, int GB) { return ((size_t)R + 1) * stride_of(GB); }

size_t trav__cnn_dense_floats(int GA, int GB)
{
    size_t n = (1 + NF) * plane_of(GA, GB);
    for (int i = 0; i < 5; i++)
        n += NF * ring_plane(ring_rows[i], GB);
    return n;
}

typedef struct {
    float *base;
    int R;
    size_t ps; /* plane stride */
} ring;

static float *ring_row(const ring *r, int a, size_t S) { return r->base + (size_t)(a % r->R) * S; }

/* From row a of the ring to row a + d. */
static ptrdiff_t ring_tap(const ring *r, int a, int d, size_t S)
{
    return ((ptrdiff_t)((a + d) % r->R) - (ptrdiff_t)(a % r->R)) * (ptrdiff_t)S;
}

/* ---- what a set of windows needs ---- */

/* Widen q to hold [lo, hi) too (an empty q becomes it). */
static void span_join(trav__span *q, int lo, int hi)
{
    if (q->hi <= q->lo) {
        *q = (trav__span){lo, hi};
        return;
    }
    q->lo = lo < q->lo ? lo : q->lo;
    q->hi = hi > q->hi ? hi : q->hi;
}

void trav__cnn_dense_spans_init(trav__dense_spans *s, int GA)
{
    s->GA = GA;
    for (int a = 0; a < GA - 15; a++)
        s->p3[a] = (trav__span){0, 0};
}

void trav__cnn_dense_spans_add(trav__dense_spans *s, int m, int n)
{
    /* The features P3[o][m + 8r][n + 8c], r < 7, c < 3. */
    for (int r = 0; r < TRAV__V3H; r++)
        span_join(&s->p3[m + 8 * r], n, n + 8 * (TRAV__V3W - 1) + 1);
}

/* dst row a needs what src rows a - o (o in offs, within [0, nsrc)) need,
 * widened by `wide` columns: a map's row a feeds rows a - o of the next. */
static void span_down(trav__span *dst, int ndst, const trav__span *src, int nsrc,
                      const int *offs, int noffs, int wide)
{
    for (int a = 0; a < ndst; a++) {
        dst[a] = (trav__span){0, 0};
        for (int k = 0; k < noffs; k++) {
            const int r = a - offs[k];
            if (r >= 0 && r < nsrc && src[r].hi > src[r].lo)
                span_join(&dst[a], src[r].lo, src[r].hi + wide);
        }
    }
}

void trav__cnn_dense_spans_derive(trav__dense_spans *s)
{
    const int GA = s->GA;
    static const int o01[2] = {0, 1}, o02[2] = {0, 2}, o04[2] = {0, 4}, o012[3] = {0, 1, 2};
    /* A pool or a conv of dilation d reads rows a, a + d and columns b,
     * b + d of its input; conv 1 reads rows and columns +0, +1, +2. */
    span_down(s->c3, GA - 11, s->p3, GA - 15, o04, 2, 4);
    span_down(s->p2, GA - 7, s->c3, GA - 11, o04, 2, 4);
    span_down(s->c2, GA - 5, s->p2, GA - 7, o02, 2, 2);
    span_down(s->p1, GA - 3, s->c2, GA - 5, o02, 2, 2);
    span_down(s->c1, GA - 2, s->p1, GA - 3, o01, 2, 1);
    span_down(s->g, GA, s->c1, GA - 2, o012, 3, 2);
}

/* ---- the trunk ---- */

/* Columns [lo, hi) of row a (everything: [0, full)). */
static inline int span_of(const trav__span *sp, int a, int full, int *lo)
{
    if (!sp) {
        *lo = 0;
        return full;
    }
    *lo = sp[a].lo;
    return sp[a].hi - sp[a].lo;
}

/* The three stages as one pipeline over the rows: grid row a + 2 completes
 * C1 row a, which completes P1 row a - 1, then C2 row a - 3, P2 row a - 5,
 * C3 row a - 9 and P3 row a - 13.  Every intermediate row is read while it
 * is still in cache and only P3, which the gathers need, is kept whole
 * (whole-plane passes streamed 20 planes larger than L2 through memory).
 * With spans, each row is computed on the columns they name only (none:
 * skipped).  Element by element the same operations as whole-plane passes. */
void trav__cnn_dense_trunk(const trav_cnn *cnn, float *buf, int GA, int GB,
                           const trav__dense_spans *sp)
{
    const trav__cnn_kernels *k = cnn->kern;
    const size_t S = stride_of(GB), PS = plane_of(GA, GB);
    const float *G = buf;
    float *P3 = buf + PS;
    ring rg[5];
    float *m = P3 + NF * PS;
    for (int i = 0; i < 5; i++) {
        rg[i] = (ring){m, ring_rows[i], ring_plane(ring_rows[i], GB)};
        m += NF * rg[i].ps;
    }
    const ring *c1 = &rg[0], *p1 = &rg[1], *c2 = &rg[2], *p2 = &rg[3], *c3 = &rg[4];
    const float(*w)[TRAV__NF * TRAV__NF * 9] = cnn->conv_w;
    const float(*bias)[TRAV__NF] = cnn->conv_b;
    const trav__span *sc1 = sp ? sp->c1 : NULL, *sp1 = sp ? sp->p1 : NULL,
                     *sc2 = sp ? sp->c2 : NULL, *sp2 = sp ? sp->p2 : NULL,
                     *sc3 = sp ? sp->c3 : NULL, *sp3 = sp ? sp->p3 : NULL;
    /* Rows and columns of C1, P1, C2, P2, C3, P3: each conv or pool needs
     * K - 1 (dilated) rows and columns more of its input. */
    const int AC1 = GA - 2, AP1 = GA - 3, AC2 = GA - 5, AP2 = GA - 7, AC3 = GA - 11,
              AP3 = GA - 15;
    int lo, n;
    for (int a = 0; a < AC1; a++) {
        if ((n = span_of(sc1, a, GB - 2, &lo)) > 0)
            k->drow1(G + (size_t)a * S + lo, (ptrdiff_t)S, PS, w[0], ring_row(c1, a, S) + lo,
                     c1->ps, n);
        const int p = a - 1; /* P1 row p: C1 rows p, p + 1 */
        if (p < 0 || p >= AP1)
            continue;
        if ((n = span_of(sp1, p, GB - 3, &lo)) > 0)
            k->dpool(ring_row(c1, p, S) + lo, ring_tap(c1, p, 1, S), c1->ps, bias[0],
                     ring_row(p1, p, S) + lo, p1->ps, 1, n);
        const int q = p - 2; /* C2 row q: P1 rows q, q + 2 */
        if (q < 0 || q >= AC2)
            continue;
        if ((n = span_of(sc2, q, GB - 5, &lo)) > 0)
            k->drow2(ring_row(p1, q, S) + lo, ring_tap(p1, q, 2, S), p1->ps, w[1],
                     ring_row(c2, q, S) + lo, c2->ps, n);
        const int r = q - 2; /* P2 row r: C2 rows r, r + 2 */
        if (r < 0 || r >= AP2)
            continue;
        if ((n = span_of(sp2, r, GB - 7, &lo)) > 0)
            k->dpool(ring_row(c2, r, S) + lo, ring_tap(c2, r, 2, S), c2->ps, bias[1],
                     ring_row(p2, r, S) + lo, p2->ps, 2, n);
        const int t = r - 4; /* C3 row t: P2 rows t, t + 4 */
        if (t < 0 || t >= AC3)
            continue;
        if ((n = span_of(sc3, t, GB - 11, &lo)) > 0)
            k->drow3(ring_row(p2, t, S) + lo, ring_tap(p2, t, 4, S), p2->ps, w[2],
                     ring_row(c3, t, S) + lo, c3->ps, n);
        const int u = t - 4; /* P3 row u: C3 rows u, u + 4 */
        if (u < 0 || u >= AP3)
            continue;
        if ((n = span_of(sp3, u, GB - 15, &lo)) > 0)
            k->dpool(ring_row(c3, u, S) + lo, ring_tap(c3, u, 4, S), c3->ps, bias[2],
                     P3 + (size_t)u * S + lo, PS, 4, n);
    }
}

void trav__cnn_dense_gather(const float *buf, int GA, int GB, int m, int n, trav_cnn_ws *ws,
                            int slot)
{
    const size_t S = stride_of(GB), PS = plane_of(GA, GB);
    const float *P3 = buf + PS;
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
