/* libtrav-render's version, build features and struct sizes (see trav_render.h). */
#include "trav_render.h"

#include <string.h>

const char *trav_render_version(void) { return TRAV_VERSION_STRING; }

int trav_render_has_feature(const char *name)
{
    if (!name) return 0;
#ifdef TRAV_WITH_OSMESA
    if (!strcmp(name, "osmesa")) return 1;
#endif
    return 0;
}

#define TRAV__ABI(T) {#T, sizeof(T)}

static const struct {
    const char *name;
    size_t size;
} ABI[] = {
    TRAV__ABI(trav_render_rgba),           TRAV__ABI(trav_render_colorscale),
    TRAV__ABI(trav_render_map_desc),       TRAV__ABI(trav_render_layout_params),
    TRAV__ABI(trav_render_map_view),       TRAV__ABI(trav_render_legend_entry),
    TRAV__ABI(trav_render_hillshade_params), TRAV__ABI(trav_render_3d_params),
    TRAV__ABI(trav_render_3d_path),
};

size_t trav_render_abi_sizeof(const char *type_name)
{
    for (size_t k = 0; type_name && k < sizeof ABI / sizeof ABI[0]; k++)
        if (!strcmp(ABI[k].name, type_name)) return ABI[k].size;
    return 0;
}
