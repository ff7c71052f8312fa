// The filters of the plugin, one row each: the one place where their menu texts, pymeshlab
// names, classes and glue are written. filter_featreg.cpp answers MeshLab from it, and messages
// that send the user to another filter name it with filter_reference.
#pragma once

#include <string>

#include "stages.h"

namespace featreg {

enum FilterId { kFeatureWeights, kRawRegions, kSmoothRegions, kFeatureCurves, kAllStages, kFilterCount };

struct FilterSpec {
    const char* menu;    // MeshLab's menu text, which .mlx scripts store: never rename it
    const char* python;  // pymeshlab's name (ms.<python>(), ms.apply_filter("<python>"))
    bool colours;        // also listed under Filters > Color Creation and Processing
    int post_condition;  // what MeshLab redraws (MM_NONE for a filter that adds layers)
    QString (*info)();
    RichParameterList (*parameters)();
    FilterResult (*apply)(MeshDocument& md, MeshModel& mm, const RichParameterList& par, vcg::CallBackPos* cb,
                          const MeshLabPluginLogger& logger);
};

// The row of filter `id` (0 <= id < kFilterCount).
const FilterSpec& filter_spec(int id);

// How a message names filter `id`: "\"<menu text>\" (pymeshlab: <python name>)".
std::string filter_reference(int id);

}  // namespace featreg
