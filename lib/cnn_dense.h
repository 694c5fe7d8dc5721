/* The shared convolution trunk of trav-cnn-2 over a grid (lib/cnn_dense.c),
 * used by the dense sweep (lib/sweep_dense.c). */
#ifndef TRAV_CNN_DENSE_H
#define TRAV_CNN_DENSE_H

#include "cnn_internal.h"

/* Row stride (floats) of a grid of GB columns in the dense buffer. */
size_t trav__cnn_dense_stride(int GB);

/* Floats of the dense buffer for a GA x GB grid (the grid, the last
 * stage's 10 channels, rings of rows for the maps between: about 11 GA GB
 * floats). */
size_t trav__cnn_dense_floats(int GA, int GB);

/* What each row of each map must hold for a set of windows: the last
 * stage's (p3) from the windows, the others derived from it, down to the
 * grid (g) itself.  A block whose points are a rotated square (the diagonal
 * headings) needs a diamond of its lattice, not the bounding box. */
#define TRAV__DENSE_MAX_ROWS 512
typedef struct trav__dense_spans {
    int GA;
    trav__span g[TRAV__DENSE_MAX_ROWS], c1[TRAV__DENSE_MAX_ROWS], p1[TRAV__DENSE_MAX_ROWS],
        c2[TRAV__DENSE_MAX_ROWS], p2[TRAV__DENSE_MAX_ROWS], c3[TRAV__DENSE_MAX_ROWS],
        p3[TRAV__DENSE_MAX_ROWS];
} trav__dense_spans;

/* Start a set for a grid of GA rows (GA <= TRAV__DENSE_MAX_ROWS): nothing needed. */
void trav__cnn_dense_spans_init(trav__dense_spans *s, int GA);
/* The window whose row 0, column 0 is node (m, n) is needed. */
void trav__cnn_dense_spans_add(trav__dense_spans *s, int m, int n);
/* Derive the other maps' rows from the last one's. */
void trav__cnn_dense_spans_derive(trav__dense_spans *s);

/* buf holds the grid: G[a * stride + b] for a < GA, b < GB (the columns past
 * GB and the slack zero or any finite value; they only reach outputs no window
 * uses).  Runs the three conv-pool stages over all of it (GA >= 64, GB >= 32),
 * or with spans (derived) over what the windows added to them need: their
 * features are the same bits either way. */
void trav__cnn_dense_trunk(const trav_cnn *cnn, float *buf, int GA, int GB,
                           const trav__dense_spans *spans);

/* Gather the 210 features of the window whose row 0, column 0 is grid node
 * (m, n) (0 <= m <= GA - 64, 0 <= n <= GB - 32) into slot `slot` of the
 * workspace's feature block (the layout trav__cnn_block_fc reads). */
void trav__cnn_dense_gather(const float *buf, int GA, int GB, int m, int n, trav_cnn_ws *ws,
                            int slot);

/* Zero the feature lanes past nb in the last lane group. */
void trav__cnn_dense_clear_lanes(trav_cnn_ws *ws, int nb);

#endif
