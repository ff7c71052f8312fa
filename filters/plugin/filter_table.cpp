#include "filter_table.h"

#include <array>
#include <cassert>

namespace featreg {
namespace {

// Stages 1 and 2 change only the current mesh; the table's glue takes the document for all.
FilterResult apply_stage1(MeshDocument&, MeshModel& mm, const RichParameterList& par, vcg::CallBackPos* cb,
                          const MeshLabPluginLogger& logger)
{
    return stage1::apply(mm, par, cb, logger);
}

FilterResult apply_stage2(MeshDocument&, MeshModel& mm, const RichParameterList& par, vcg::CallBackPos* cb,
                          const MeshLabPluginLogger& logger)
{
    return stage2::apply(mm, par, cb, logger);
}

const std::array<FilterSpec, kFilterCount> kFilters = {{
    {"Feature Regions 1: Feature Weights by Hinge Angle", "compute_scalar_feature_weights_by_hinge_angle", false,
     MeshModel::MM_VERTQUALITY, stage1::info, stage1::parameters, apply_stage1},
    {"Feature Regions 2: Raw Feature Regions (Level-Set Active Contour)", "compute_selection_raw_feature_regions",
     false, MeshModel::MM_VERTFLAGSELECT | MeshModel::MM_FACEFLAGSELECT, stage2::info, stage2::parameters,
     apply_stage2},
    {"Feature Regions 3: Smooth Feature Regions (Boundary Active Contour)", "compute_selection_smooth_feature_regions",
     false, MeshModel::MM_NONE, stage3::info, stage3::parameters, stage3::apply},
    {"Feature Regions 4: Feature Curves by Skeleton", "generate_feature_curves_by_skeleton", false, MeshModel::MM_NONE,
     stage4::info, stage4::parameters, stage4::apply},
    {"Feature Regions: All Stages, Convex and Concave", "compute_feature_regions_and_curves", true, MeshModel::MM_NONE,
     all_stages::info, all_stages::parameters, all_stages::apply},
}};

}  // namespace

const FilterSpec& filter_spec(int id)
{
    assert(id >= 0 && id < kFilterCount);
    return kFilters[id];
}

std::string filter_reference(int id)
{
    const FilterSpec& f = filter_spec(id);
    return std::string("\"") + f.menu + "\" (pymeshlab: " + f.python + ")";
}

}  // namespace featreg
