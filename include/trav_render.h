/*
 * trav_render.h - libtrav-render, the pictures library: umbrella header.
 *
 * The core library (libtrav, <trav.h>) computes: terrains, the simulation,
 * the measures, datasets, the network, sweeps and plans.  Everything that
 * makes pictures of the results lives in this second library, so that the
 * core depends only on Bullet, zlib, OpenMP and libm and a program that only
 * computes never loads Mesa:
 *
 *   trav/image.h     RGBA images, the PNG encoder, colour maps, hillshade,
 *                    the built-in font, map and panel layouts, drawing
 *   trav/render3d.h  OSMesa off-screen 3D renders of a terrain
 *
 * libtrav-render links libtrav (heightmaps, trav_error) and, when built with
 * it, OSMesa.  pkg-config: `pkg-config --cflags --libs libtrav-render` gives
 * both libraries.
 *
 * Thread safety: as documented in each header.
 */
#ifndef TRAV_RENDER_H
#define TRAV_RENDER_H

#include "trav.h"
#include "trav/image.h"
#include "trav/render3d.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Version of the pictures library actually linked (the same numbering as
 * trav_version(); the two are built and installed together). */
TRAV_API const char *trav_render_version(void);

/* What this libtrav-render was built with: 1 when `name` is one of its
 * features, 0 otherwise.  Names: "osmesa" (trav_render_3d_draw() draws; without
 * it trav_render_3d_draw() returns TRAV_E_UNSUPPORTED).  The 2-D pictures (PNG,
 * colour maps, layouts) need nothing and are always there.  The core's
 * trav_has_feature() answers for the core only and never has "osmesa". */
TRAV_API int trav_render_has_feature(const char *name);

/* sizeof the pictures library's public struct `type_name` ("trav_render_rgba",
 * "trav_render_3d_params", ...), 0 for an unknown name: trav_abi_sizeof()'s
 * counterpart, for bindings that mirror these structs. */
TRAV_API size_t trav_render_abi_sizeof(const char *type_name);

#ifdef __cplusplus
}
#endif
#endif /* TRAV_RENDER_H */
