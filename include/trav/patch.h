/*
 * trav/patch.h - the heading-aligned local heightmap ("patch") the model sees.
 *
 * A patch is TRAV_PATCH_ROWS x TRAV_PATCH_COLS = 64 x 32 heights covering
 * 10 m along the heading by 5 m across it, centred on the pose (the
 * articulation joint).  Exact placement, for pose (x, y, heading h):
 *
 *   forward unit vector  f = ( cos h, sin h)
 *   left unit vector     l = (-sin h, cos h)
 *   spacing              ds = 10/64 = 0.15625 m (both directions)
 *   row r (0..63):       s_r = (31.5 - r) * ds     r = 0 is the FRONT (+4.92 m),
 *                                                   r = 63 the rear (-4.92 m)
 *   column c (0..31):    t_c = (15.5 - c) * ds     c = 0 is the LEFT (+2.42 m),
 *                                                   c = 31 the right (-2.42 m)
 *   point                p = (x, y) + s_r f + t_c l
 *   value                patch[r * 32 + c] = h(p) - h(x, y)
 *
 * i.e. sample points sit at the centres of a 64 x 32 tiling of the 10 x 5 m
 * rectangle, heights are bilinear (trav_hmap_height), and the offset makes
 * the height at the rectangle's midpoint -- the pose itself -- zero.  Seen as
 * an image (row 0 at the top) the vehicle drives "up" and its left is on the
 * left.  Mirroring left-right (the vehicle's symmetry) is reversing each row.
 *
 * Points outside the terrain: a pose is valid only when all of its sample
 * points lie on the terrain (it is enough to test the four corner points, the
 * rectangle being convex).  Invalid poses are never extrapolated: their patch
 * is filled with NaN and they are reported (see trav_patch_sample_batch).
 * The largest distance from the pose to a sample point is
 * TRAV_PATCH_HALF_DIAG_M; a pose at least that far from every edge is valid.
 *
 * The same function serves training (Python via ctypes) and inference
 * (sweeps), so the two can never disagree.
 *
 * Thread safety: all functions are reentrant; the heightmap is only read.
 */
#ifndef TRAV_PATCH_H
#define TRAV_PATCH_H

#include "common.h"
#include "error.h"
#include "hmap.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TRAV_PATCH_ROWS 64       /* along the heading, front first */
#define TRAV_PATCH_COLS 32       /* across the heading, left first */
#define TRAV_PATCH_SIZE (TRAV_PATCH_ROWS * TRAV_PATCH_COLS)
#define TRAV_PATCH_LENGTH_M 10.0
#define TRAV_PATCH_WIDTH_M 5.0
#define TRAV_PATCH_SPACING_M (TRAV_PATCH_LENGTH_M / TRAV_PATCH_ROWS)
/* Half diagonal of the outermost sample points' rectangle, sqrt(4.921875^2 +
 * 2.421875^2) = 5.485 m; the halo a tiled sweep needs is at most 5.6 m, the
 * half diagonal of the full 10 x 5 m rectangle. */
#define TRAV_PATCH_HALF_DIAG_M 5.4854

/* Forward/left offsets (metres) of the sample point (r, c) from the pose. */
TRAV_API void trav_patch_offset(int r, int c, double *s_fwd_m, double *t_left_m);

/* 1 if every sample point of the pose lies on the terrain, else 0. */
TRAV_API int trav_patch_valid(const trav_hmap *hm, const trav_pose *pose);

/* Sample one patch into out[TRAV_PATCH_SIZE].
 * TRAV_E_RANGE (out filled with NaN) when the pose is not valid;
 * TRAV_E_NONFINITE for a non-finite pose. */
TRAV_API trav_status trav_patch_sample(const trav_hmap *hm, const trav_pose *pose,
                                       float *out);

/* Sample n patches into out[n * TRAV_PATCH_SIZE], in parallel with OpenMP
 * (n_threads: 0 = OpenMP default, results are identical for any count).
 *
 * valid (n bytes, may be NULL) receives 1 for each sampled pose and 0 for a
 * pose that is invalid (outside the terrain or non-finite), whose patch is
 * then NaN.  With valid != NULL the call returns TRAV_OK even when some poses
 * are invalid (n_invalid, if non-NULL, counts them); with valid == NULL an
 * invalid pose makes the call return TRAV_E_RANGE, naming the first one in err.
 * The poses array is n consecutive trav_pose (an (n, 3) float64 array). */
TRAV_API trav_status trav_patch_sample_batch(const trav_hmap *hm,
                                             const trav_pose *poses, size_t n,
                                             float *out, uint8_t *valid,
                                             size_t *n_invalid, int n_threads,
                                             trav_error *err);

#ifdef __cplusplus
}
#endif
#endif /* TRAV_PATCH_H */
