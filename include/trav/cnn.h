/*
 * trav/cnn.h - the traversability network: TRVW weights and a fast forward pass.
 *
 * The network is the paper's ("Model training and architecture"), fixed at
 * compile time; a weights file only supplies its parameters:
 *
 *   patch 64 x 32 (trav/patch.h: row 0 = front, col 0 = left, centre = 0)
 *   3 x [conv 3x3, 10 filters, padding 1, ReLU, max pool 2x2 stride 2]
 *        64x32 -> 32x16 -> 16x8 -> 8x4        (flatten: 10*8*4 = 320, c-major)
 *   fc 320 -> 256, ReLU; append the normalised speed -> 257
 *   three heads L, E, A, each: fc 257 -> 256, ReLU, fc 256 -> 256, ReLU,
 *        fc 256 -> 1 (linear)                 (dropout is training-only)
 *
 * The normalised speed is (v - speed_mean) / speed_std with the constants of
 * the weights file.  2.47 MFLOP per patch.  The file format is documented in
 * docs/weights.md; python/libtrav/weights.py is its only writer.
 *
 * Outputs are the raw linear outputs of the heads (not clamped: the measures
 * live in [0, 1] but a regression may overshoot slightly; trav_sweep clamps).
 *
 * Determinism: every patch is computed with the same sequence of
 * single-precision fused multiply-adds whatever its position in the batch,
 * the batch size, the thread count or the instruction set used (AVX-512,
 * AVX2+FMA, or the portable C fallback with fmaf()), so results are
 * bit-identical across all of them.
 *
 * Thread safety: a loaded trav_cnn is immutable and may be shared read-only
 * by any number of threads; a trav_cnn_ws (scratch buffers) is used by one
 * thread at a time.  trav_cnn_run() never allocates.
 *
 * Example:
 *   trav_cnn *cnn; trav_cnn_ws *ws; trav_error err;
 *   if (trav_cnn_load("weights/trav-default.trvw", &cnn, &err)) ... err.msg ...
 *   trav_cnn_ws_create(cnn, &ws, &err);
 *   float out[3];                              // L, E, A
 *   trav_cnn_run(cnn, ws, patch, &speed_mps, 1, out, NULL, &err);
 *   trav_cnn_ws_destroy(ws); trav_cnn_destroy(cnn);
 */
#ifndef TRAV_CNN_H
#define TRAV_CNN_H

#include "common.h"
#include "error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The architectures this library runs (a weights file must match one of them
 * exactly).  trav-cnn-1 is the paper's network above.  trav-cnn-2, the dense
 * variant, differs only in its trunk: valid convolutions with kernels 3, 2, 2
 * (64x32 -> 62x30 -> 31x15 -> 30x14 -> 15x7 -> 14x6 -> 7x3, flatten 210) and
 * zero-sum first kernels, so that a sweep can run the convolutions once over a
 * whole rotated grid and share them between neighbouring points
 * (docs/model.md, docs/sweeps.md).  The rest is the same, except that a
 * trav-cnn-2 file may narrow the fc layer ("arch.fc") and the heads' hidden
 * layers ("arch.head_fc"): a multiple of TRAV_CNN_WIDTH_STEP up to 256 each,
 * which is most of a shared-convolution sweep's work per point. */
#define TRAV_CNN_ARCH "trav-cnn-1"
#define TRAV_CNN_ARCH_DENSE "trav-cnn-2"
#define TRAV_CNN_IN_ROWS 64
#define TRAV_CNN_IN_COLS 32
#define TRAV_CNN_CONV_LAYERS 3
#define TRAV_CNN_CONV_FILTERS 10
#define TRAV_CNN_CONV_KERNEL 3
#define TRAV_CNN_FC 256      /* trav-cnn-1's widths, and the widest trav-cnn-2 */
#define TRAV_CNN_HEAD_FC 256
#define TRAV_CNN_WIDTH_STEP 8 /* trav-cnn-2's widths: multiples of this, <= 256 */
#define TRAV_CNN_HEAD_LAYERS 2
#define TRAV_CNN_N_OUT 3 /* L, E, A, in this order */
#define TRAV_CNN_FEATURES (TRAV_CNN_CONV_FILTERS * (TRAV_CNN_IN_ROWS / 8) * (TRAV_CNN_IN_COLS / 8))
/* TRVW format version this library reads and writes. */
#define TRAV_CNN_FORMAT_VERSION 1
/* Largest weights file accepted (the network needs about 1.9 MB). */
#define TRAV_CNN_MAX_FILE_BYTES ((size_t)64 << 20)

typedef struct trav_cnn trav_cnn;
typedef struct trav_cnn_ws trav_cnn_ws;

/* What the weights file says about itself.  Strings are owned by the model
 * and valid until trav_cnn_destroy; "" when the file did not record them;
 * numbers NaN when not recorded. */
typedef struct trav_cnn_info {
    int format_version;
    const char *arch;          /* TRAV_CNN_ARCH or TRAV_CNN_ARCH_DENSE */
    double speed_mean_mps;     /* normalisation: (v - mean) / std */
    double speed_std_mps;
    double speed_min_mps;      /* trained speed range; outside it -> warning */
    double speed_max_mps;
    double val_loss;           /* validation MAE, the 3 measures averaged */
    double val_mae[3];         /* validation MAE of L, E, A */
    const char *dataset;       /* training data provenance */
    const char *git_commit;    /* exporter's git commit */
    const char *date;          /* ISO 8601 export date */
    size_t n_params;           /* number of float parameters */
    int fc_width;              /* outputs of the fc layer (256, or a narrower trav-cnn-2) */
    int head_fc_width;         /* units of each head's two hidden layers (likewise) */
} trav_cnn_info;

/* Per-call statistics of trav_cnn_run (all counts over the call). */
typedef struct trav_cnn_stats {
    size_t n_items;            /* patches evaluated */
    size_t n_speed_outside;    /* speeds outside [speed_min, speed_max]: the
                                  network extrapolates there (a warning the
                                  caller should report, never an error) */
    size_t n_nonfinite;        /* patches or speeds with NaN/inf (outputs NaN) */
} trav_cnn_stats;

/* Load a TRVW file.  Every check runs before the model is allocated:
 *   TRAV_E_IO        file missing or unreadable
 *   TRAV_E_FORMAT    not a TRVW file, truncated, trailing bytes, bad table,
 *                    missing key or tensor, NaN/inf in a tensor
 *   TRAV_E_VERSION   a format version this library does not read
 *   TRAV_E_CHECKSUM  CRC32 mismatch (header, a tensor, or the payload)
 *   TRAV_E_SHAPE     another architecture (arch key or a tensor's shape)
 *   TRAV_E_INVALID   bad speed normalisation (std <= 0, min > max)
 * err->msg names the file and what is wrong, e.g.
 * "w.trvw: CRC mismatch in tensor conv2.weight". */
TRAV_API trav_status trav_cnn_load(const char *path, trav_cnn **out, trav_error *err);

/* The same from a memory image of the file (copied; buf may be freed after). */
TRAV_API trav_status trav_cnn_load_memory(const void *buf, size_t len, trav_cnn **out,
                                          trav_error *err);

/* Free. NULL is a no-op. */
TRAV_API void trav_cnn_destroy(trav_cnn *cnn);

/* Metadata (never fails for a loaded model). */
TRAV_API void trav_cnn_get_info(const trav_cnn *cnn, trav_cnn_info *out);

/* Any metadata key of the file.  TRAV_E_NOTFOUND when absent, TRAV_E_SHAPE
 * when it has another type (an integer key reads as f64 too). */
TRAV_API trav_status trav_cnn_meta_str(const trav_cnn *cnn, const char *key,
                                       const char **out);
TRAV_API trav_status trav_cnn_meta_f64(const trav_cnn *cnn, const char *key,
                                       double *out);
/* Number of metadata keys and the i-th key (NULL when out of range). */
TRAV_API size_t trav_cnn_meta_count(const trav_cnn *cnn);
TRAV_API const char *trav_cnn_meta_key(const trav_cnn *cnn, size_t i);

/* Normalised speed input for v (m/s), as the network sees it. */
TRAV_API double trav_cnn_speed_norm(const trav_cnn *cnn, double speed_mps);

/* Scratch buffers for one thread (about 1 MB).  They fit any batch size: the
 * batch is processed in blocks of TRAV_CNN_BLOCK patches. */
#define TRAV_CNN_BLOCK 64
TRAV_API trav_status trav_cnn_ws_create(const trav_cnn *cnn, trav_cnn_ws **out,
                                        trav_error *err);
TRAV_API void trav_cnn_ws_destroy(trav_cnn_ws *ws);

/* Evaluate n patches (n * TRAV_PATCH_SIZE floats, patch-major, each 64 x 32
 * row-major as trav_patch_sample writes them) at speeds[n] (m/s) into
 * out[n * 3] = L, E, A per patch.  Single-threaded; uses ws (created for this
 * cnn) and allocates nothing.  stats may be NULL.
 *
 * A patch or speed with NaN/inf gets NaN outputs; the other patches are still
 * evaluated and the call returns TRAV_E_NONFINITE naming the first bad one.
 * A speed outside the trained range is evaluated (extrapolation) and counted
 * in stats->n_speed_outside.  TRAV_E_INVALID for NULL arguments or a ws of
 * another model. */
TRAV_API trav_status trav_cnn_run(const trav_cnn *cnn, trav_cnn_ws *ws,
                                  const float *patches, const float *speeds_mps,
                                  size_t n, float *out, trav_cnn_stats *stats,
                                  trav_error *err);

/* The same, in parallel with OpenMP (n_threads: 0 = default) over blocks of
 * patches, with its own workspaces (allocated once per call).  Results are
 * bit-identical to trav_cnn_run for any thread count. */
TRAV_API trav_status trav_cnn_predict(const trav_cnn *cnn, const float *patches,
                                      const float *speeds_mps, size_t n, float *out,
                                      int n_threads, trav_cnn_stats *stats,
                                      trav_error *err);

/* Which kernel the forward pass uses on this CPU: "avx512", "avx2" or "c". */
TRAV_API const char *trav_cnn_kernel_name(void);

#ifdef __cplusplus
}
#endif
#endif /* TRAV_CNN_H */
