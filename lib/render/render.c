/* libtrav-render's version and build features (see trav_render.h). */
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
