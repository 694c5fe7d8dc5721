/* Internals of the network module: the loaded model, workspaces, kernels.
 * Shared by lib/cnn.c, lib/cnn_model.c, lib/cnn_kernels.c, lib/cnn_dense.c
 * and the sweep (lib/sweep*.c). */
#ifndef TRAV_CNN_INTERNAL_H
#define TRAV_CNN_INTERNAL_H

#include "trav/cnn.h"

#include <stddef.h>

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "libtrav assumes a little-endian host (file formats are little-endian)"
#endif

/* Activation layout.  The forward pass runs 16 patches side by side: every
 * activation is stored [channel][row][col][lane] with 16 lanes, so each
 * multiply-add is a broadcast weight times 16 patches.  This vectorises every
 * layer the same way (any spatial size, padding by loop bounds), and each
 * lane sees exactly the same sequence of operations, whatever lane it is in. */
#define TRAV__LANES 16
#define TRAV__GROUPS (TRAV_CNN_BLOCK / TRAV__LANES) /* lane groups per block */
#define TRAV__FC_R 8 /* output rows interleaved in the packed FC weights */

/* Padded activation sizes (floats) for one lane group. */
#define TRAV__H0 TRAV_CNN_IN_ROWS
#define TRAV__W0 TRAV_CNN_IN_COLS
#define TRAV__NF TRAV_CNN_CONV_FILTERS
#define TRAV__IN0_SIZE ((TRAV__H0 + 2) * (TRAV__W0 + 2) * TRAV__LANES)
#define TRAV__A1_SIZE (TRAV__NF * (TRAV__H0 / 2 + 2) * (TRAV__W0 / 2 + 2) * TRAV__LANES)
#define TRAV__A2_SIZE (TRAV__NF * (TRAV__H0 / 4 + 2) * (TRAV__W0 / 4 + 2) * TRAV__LANES)
#define TRAV__HIN (TRAV_CNN_FC + 1) /* the widest FC output + the speed */

/* trav-cnn-2 (valid convolutions 3, 2, 2): pooled sizes after each stage. */
#define TRAV__V1H ((TRAV__H0 - 2) / 2) /* 31 */
#define TRAV__V1W ((TRAV__W0 - 2) / 2) /* 15 */
#define TRAV__V2H ((TRAV__V1H - 1) / 2) /* 15 */
#define TRAV__V2W ((TRAV__V1W - 1) / 2) /* 7 */
#define TRAV__V3H ((TRAV__V2H - 1) / 2) /* 7 */
#define TRAV__V3W ((TRAV__V2W - 1) / 2) /* 3 */
#define TRAV__V_FEATURES (TRAV__NF * TRAV__V3H * TRAV__V3W) /* 210 */
/* Columns [lo, hi) of one row of a map (empty when hi <= lo): the dense
 * trunk (lib/cnn_dense.h) and the lattice fill (lib/sweep_grid.c). */
typedef struct {
    int lo, hi;
} trav__span;

/* The architectures this library runs. */
enum { TRAV__ARCH_1 = 1, TRAV__ARCH_DENSE = 2 };

/* A fully connected layer with weights packed for the kernel:
 * wp[((jb * K) + k) * R + r] = W[jb * R + r][k], rows past J zero. */
typedef struct trav__fc {
    int K, J, Jp;   /* inputs, outputs, outputs padded to a multiple of R */
    float *wp;      /* Jp * K */
    float *b;       /* Jp */
} trav__fc;

/* Kernels: one table per instruction set (lib/cnn_kernels.c). */
typedef struct trav__cnn_kernels {
    const char *name;
    /* conv 3x3 pad 1 + bias + ReLU + max pool 2x2 of one lane group.
     * in: [cin][H+2][W+2][16] (zero border), out: [10][H/2+2p][W/2+2p][16]
     * with p = out_pad (its border is left untouched). */
    void (*conv1)(const float *in, const float *w, const float *b, float *out);
    void (*conv2)(const float *in, const float *w, const float *b, float *out);
    void (*conv3)(const float *in, const float *w, const float *b, float *out);
    /* y[g][j][16] = act(b[j] + sum_k W[j][k] x[g][k][16]) for ng groups,
     * x group stride K*16, y group stride ystride*16; rows j < Jp written. */
    void (*fc)(const float *x, int ng, const trav__fc *fc, float *y, int ystride,
               int relu);
    /* trav-cnn-2, per patch: valid conv (kernels 3, 2, 2) + bias + ReLU +
     * max pool of one lane group: in [cin][H][W][16] (no border), out
     * [10][H'][W'][16] (the TRAV__V* sizes). */
    void (*vconv1)(const float *in, const float *w, const float *b, float *out);
    void (*vconv2)(const float *in, const float *w, const float *b, float *out);
    void (*vconv3)(const float *in, const float *w, const float *b, float *out);
    /* trav-cnn-2, dense over a grid (lib/cnn_dense.c; see lib/cnn_kern.h): one
     * output row of B columns (+ vector slack) per call; T: input row to the
     * row d further, pi / po: input / output plane strides (floats). */
    void (*drow1)(const float *in, ptrdiff_t T, size_t pi, const float *w, float *out,
                  size_t po, int B);
    void (*drow2)(const float *in, ptrdiff_t T, size_t pi, const float *w, float *out,
                  size_t po, int B);
    void (*drow3)(const float *in, ptrdiff_t T, size_t pi, const float *w, float *out,
                  size_t po, int B);
    void (*dpool)(const float *in, ptrdiff_t T, size_t pi, const float *bias, float *out,
                  size_t po, int d, int B);
    /* The input of one lane group: sample (r, c) of patch src[l] (64 x 32,
     * l < 16) to in0[((r + pad) * (32 + 2 pad) + c + pad) * 16 + l] (the
     * border, pad 1, untouched). */
    void (*lanes)(const float *const *src, int pad, float *in0);
} trav__cnn_kernels;

extern const trav__cnn_kernels trav__cnn_kern_c;
#if defined(__GNUC__) && !defined(__clang__) && (defined(__x86_64__) || defined(__i386__))
#define TRAV__CNN_X86 1
extern const trav__cnn_kernels trav__cnn_kern_avx2;
extern const trav__cnn_kernels trav__cnn_kern_avx512;
#endif

/* Typed metadata of the file (a copy owned by the model; the types are
 * trav__kv_type of cnn_weights_internal.h: 1 i64, 2 f64, 3 str, 4 f64 array). */
typedef struct trav__kv {
    char *key;
    int type;
    int64_t i;
    double f;
    char *s;          /* TRAV__KV_STR */
    double *fa;       /* TRAV__KV_F64A */
    size_t n;         /* array length */
} trav__kv;

struct trav_cnn {
    int arch;             /* TRAV__ARCH_1 or TRAV__ARCH_DENSE */
    int n_features;       /* 320 or 210: the fc layer's input */
    int fc_width;         /* the fc layer's outputs (256; trav-cnn-2 may narrow) */
    int head_width;       /* each head's hidden layers (256; likewise) */
    float conv_w[3][TRAV__NF * TRAV__NF * 9];  /* [out][in][k][k], k = 3 or 2 */
    float conv_b[3][TRAV__NF];
    trav__fc fc;          /* n_features -> fc_width */
    trav__fc head[3][3];  /* [L,E,A][fc1, fc2, out] */
    double speed_mean, speed_std, speed_min, speed_max;
    trav_cnn_info info;
    trav__kv *kv;
    size_t n_kv;
    size_t n_params;
    float *mem;           /* one allocation for all packed weights */
    const trav__cnn_kernels *kern;
};

struct trav_cnn_ws {
    const trav_cnn *cnn;
    float *in0, *a1, *a2;      /* one lane group */
    float *feat;               /* [GROUPS][320][16] */
    float *h;                  /* [GROUPS][fc_width + 1][16] trunk output + speed */
    float *t1, *t2;            /* [GROUPS][head_width][16] */
    float *o;                  /* [GROUPS][R][16] */
    float *mem;
};

/* Verify a TRVW image (container: lib/cnn_weights.c; architecture: here) and
 * build the model (lib/cnn_model.c); on success *out is complete (kernels
 * chosen).  `name` is used in messages. */
trav_status trav__cnn_parse(const unsigned char *buf, size_t len, const char *name,
                            trav_cnn **out, trav_error *err);
/* Free a model and everything it owns (NULL is fine). */
void trav__cnn_free(trav_cnn *cnn);
/* The fastest kernel table this CPU runs (lib/cnn_model.c). */
const trav__cnn_kernels *trav__cnn_best_kernels(void);

/* Block-level forward pass used by trav_cnn_run and the sweep: first the
 * speed-independent trunk of nb <= TRAV_CNN_BLOCK patches (finite, checked
 * by the caller), then the heads for normalised speeds speed_n[nb], writing
 * out[i * out_stride + m] for m = 0..2.  The heads may run several times on
 * one trunk (a sweep over speeds). */
void trav__cnn_block_trunk(const trav_cnn *cnn, trav_cnn_ws *ws, const float *patches,
                           int nb);
void trav__cnn_block_heads(const trav_cnn *cnn, trav_cnn_ws *ws, const float *speed_n,
                           int nb, float *out, size_t out_stride);
/* The fc layer alone, on features already in ws->feat ([group][n_features]
 * [16]): the trunk's last step, for callers that computed the features
 * themselves (the dense sweep). */
void trav__cnn_block_fc(const trav_cnn *cnn, trav_cnn_ws *ws, int nb);

/* Tests: force a kernel table ("avx512", "avx2", "c"); TRAV_E_UNSUPPORTED when
 * this CPU or build lacks it. */
trav_status trav__cnn_set_kernel(trav_cnn *cnn, const char *name);

#endif
