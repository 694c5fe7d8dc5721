/* The sizes of the public structs, for bindings that mirror them (the
 * Python package checks its ctypes mirrors at import, trav/common.h). */
#include "trav.h"

#include <string.h>

#define TRAV__ABI(T) {#T, sizeof(T)}

static const struct {
    const char *name;
    size_t size;
} ABI[] = {
    TRAV__ABI(trav_error),          TRAV__ABI(trav_grid),
    TRAV__ABI(trav_pose),           TRAV__ABI(trav_measure_params),
    TRAV__ABI(trav_window),         TRAV__ABI(trav_measures),
    TRAV__ABI(trav_meter_obs),      TRAV__ABI(trav_meter_record),
    TRAV__ABI(trav_terrain_params), TRAV__ABI(trav_terrain_stats),
    TRAV__ABI(trav_synth_params),   TRAV__ABI(trav_dataset_record),
    TRAV__ABI(trav_dataset_info),   TRAV__ABI(trav_plan_maps),
    TRAV__ABI(trav_plan_params),    TRAV__ABI(trav_path_point),
    TRAV__ABI(trav_path_stats),     TRAV__ABI(trav_vehicle),
    TRAV__ABI(trav_sim_params),     TRAV__ABI(trav_collect_params),
    TRAV__ABI(trav_truth_params),   TRAV__ABI(trav_drive_params),
    TRAV__ABI(trav_drive_row),      TRAV__ABI(trav_drive_summary),
    TRAV__ABI(trav_cnn_info),       TRAV__ABI(trav_cnn_stats),
    TRAV__ABI(trav_sweep_params),   TRAV__ABI(trav_sweep_stats),
    TRAV__ABI(trav_validate_params), TRAV__ABI(trav_dem_meta),
    TRAV__ABI(trav_dem_verdict),    TRAV__ABI(trav_dem_heights),
    TRAV__ABI(trav_dem_slope),      TRAV__ABI(trav_dem_slope_summary),
};

size_t trav_abi_sizeof(const char *type_name)
{
    for (size_t k = 0; type_name && k < sizeof ABI / sizeof ABI[0]; k++)
        if (!strcmp(ABI[k].name, type_name)) return ABI[k].size;
    return 0;
}
