// The MeshLab glue of each stage: its parameter list, its help text and its apply function.
// One stageN_*.cpp per stage; the plugin class in filter_featreg.cpp dispatches to them.
#pragma once

#include <common/ml_document/mesh_document.h>
#include <common/ml_document/mesh_model.h>
#include <common/parameters/rich_parameter_list.h>
#include <common/plugins/interfaces/meshlab_plugin_logger.h>

#include <cstdint>
#include <map>
#include <vector>
#include <string>

#include <QVariant>

#include "../core/feature_curves.h"
#include "../core/feature_weights.h"
#include "../core/mesh_topology.h"
#include "../core/raw_regions.h"
#include "../core/smooth_regions.h"
#include "mesh_arrays.h"
#include "palette.h"

namespace featreg {

using FilterResult = std::map<std::string, QVariant>;

// Names of the custom attributes and per-mesh values that chain the stages. Stable: users read
// them from pymeshlab (vertex_custom_scalar_attribute_array) and from saved PLY files.
namespace attr {
inline constexpr const char* kConvexWeight = "featreg_convex_weight";
inline constexpr const char* kConcaveWeight = "featreg_concave_weight";
inline constexpr const char* kFeatureKind = "featreg_feature_kind";  // per mesh: 0 convex, 1 concave
inline constexpr const char* kSpike = "featreg_spike";  // 1 on stage 1's spikes (present only where it found some)
inline constexpr const char* kRawRegion = "featreg_raw_region";            // region id, -1 outside
inline constexpr const char* kLevelSet = "featreg_level_set";              // stage 2's final phi
inline constexpr const char* kSmoothRegion = "featreg_smooth_region";      // region id, -1 outside
inline constexpr const char* kRegion = "featreg_region";                   // on polyline layers
inline constexpr const char* kCurve = "featreg_curve";                     // curve id, -1 off the skeleton
inline constexpr const char* kSkeletonWeight = "featreg_skeleton_weight";  // k of Eq. 20
// Written by the all-stages filter, one per kind (the stage filters write the names above).
inline constexpr const char* kConvexRawRegion = "featreg_convex_raw_region";
inline constexpr const char* kConcaveRawRegion = "featreg_concave_raw_region";
inline constexpr const char* kConvexRegion = "featreg_convex_region";
inline constexpr const char* kConcaveRegion = "featreg_concave_region";
inline constexpr const char* kConvexCurve = "featreg_convex_curve";
inline constexpr const char* kConcaveCurve = "featreg_concave_curve";
}  // namespace attr

// Reports progress through MeshLab's callback, which may be null.
inline void progress(vcg::CallBackPos* cb, int percent, const char* what)
{
    if (cb) cb(percent, what);
}

// Each stage: its help text, its parameters, the core options read from them (MLException for an
// invalid choice; the core checks the ranges), and the filter itself.
namespace stage1 {
QString info();
RichParameterList parameters();
FeatureWeightsOptions options(const RichParameterList& par);
FilterResult apply(MeshModel& mm, const RichParameterList& par, vcg::CallBackPos* cb,
                   const MeshLabPluginLogger& logger);
// What the filter returns for the weights `u` of the chosen kind (also the all-stages filter's),
// with the judgement of the tessellation.
FilterResult results(const FeatureWeights& w, const std::vector<double>& u, const Tessellation& t);
// The log lines on what stage 1 decided for this mesh (its orientation, Eq. 1 on a noise-free CAD
// mesh, the denoising) and on a coarse CAD tessellation, also the all-stages filter's.
void log_notes(const FeatureWeights& w, const FeatureWeightsOptions& opt, const Tessellation& t,
               const MeshLabPluginLogger& logger);
}  // namespace stage1

namespace stage2 {
QString info();
RichParameterList parameters();
RawRegionOptions options(const RichParameterList& par);
FilterResult apply(MeshModel& mm, const RichParameterList& par, vcg::CallBackPos* cb,
                   const MeshLabPluginLogger& logger);
FilterResult results(const RawRegions& r);
}  // namespace stage2

namespace stage3 {
QString info();
RichParameterList parameters();
SmoothRegionOptions options(const RichParameterList& par);
// The cut_mesh choice (false when a script saved before it lacks it).
bool cut_mesh(const RichParameterList& par);
// The faces stages 3 and 4 run on: where they point into the volume they enclose (`inward`:
// points_inward, the rule of stage 1's orientation), a.F turned and in the canonical order of the
// turned mesh, else empty (a.F itself). Its moves walk each boundary in the direction of the
// faces and break ties by face, so a mesh and the same mesh turned inside out give the same
// regions.
std::vector<int> outward_faces(const MeshArrays& a, bool inward);
// The faces and topology that the stage 3 and 4 filters run on, from the mesh's own (`given`):
// outward_faces judged by faces_point_inward, as the all-stages filter runs its stages 2-4.
struct OutwardMesh {
    std::vector<int> turned;   // outward_faces: a.F turned, or empty
    EdgeTopology turned_topo;  // the topology of `turned`
    bool turns() const { return !turned.empty(); }
    const std::vector<int>& F(const MeshArrays& a) const { return turns() ? turned : a.F; }
    const EdgeTopology& topo(const EdgeTopology& given) const { return turns() ? turned_topo : given; }
};
OutwardMesh outward_mesh(const MeshArrays& a, const EdgeTopology& given);
// The contour loops as polylines: point i at t_i v_i + (1 - t_i) w_i, the region id as id, the
// normals (one per vertex of `a`) interpolated.
std::vector<Polyline> loop_polylines(const MeshArrays& a, const std::vector<ContourLoop>& loops,
                                     const std::vector<double>& normals);
FilterResult apply(MeshDocument& md, MeshModel& mm, const RichParameterList& par, vcg::CallBackPos* cb,
                   const MeshLabPluginLogger& logger);
FilterResult results(const SmoothRegions& s);
}  // namespace stage3

namespace stage4 {
QString info();
RichParameterList parameters();
FeatureCurveOptions options(const RichParameterList& par);
// The curves as polylines with their index as id.
// Each point gets the normal (one per vertex of the mesh) of its skeleton vertex.
std::vector<Polyline> curve_polylines(const std::vector<FeatureCurve>& curves, const std::vector<double>& normals);
FilterResult apply(MeshDocument& md, MeshModel& mm, const RichParameterList& par, vcg::CallBackPos* cb,
                   const MeshLabPluginLogger& logger);
// `regions`: how many regions were skeletonised; `kind` 0 ridges, 1 ravines.
FilterResult results(const FeatureCurves& fc, int regions, int kind);
}  // namespace stage4

// The all-stages filter: stages 1-4 for convex and concave features with one parameter set and a
// preset of the paper's Table 2 (all_stages.cpp).
namespace all_stages {
QString info();
RichParameterList parameters();
FilterResult apply(MeshDocument& md, MeshModel& mm, const RichParameterList& par, vcg::CallBackPos* cb,
                   const MeshLabPluginLogger& logger);
}  // namespace all_stages

// The label of a layer that a stage adds to mesh `mm`: the mesh's name without its extension
// (MeshLab's layer panel cuts a label at its last dot, so "lion-head.off ridges" would read
// "lion-head"; other dots become '_') and what the layer holds: "lion-head convex boundaries",
// "lion-head ridges".
QString layer_label(const MeshModel& mm, const QString& what);

// "convex " or "concave " for the kind stage 1 stored on `m`, "" when stage 1 has not run.
QString stored_kind_prefix(const CMeshO& m);

// A parameter added after the first release: a .mlx script saved before it does not have it, and
// MeshLab desktop passes the script's list as it is (pymeshlab fills in defaults itself), so its
// default is used when it is absent.
inline Scalarm float_or_default(const RichParameterList& par, const char* name, double fallback)
{
    return par.hasParameter(name) ? par.getFloat(name) : static_cast<Scalarm>(fallback);
}
inline int int_or_default(const RichParameterList& par, const char* name, int fallback)
{
    return par.hasParameter(name) ? par.getInt(name) : fallback;
}

// The selected regions: the connected parts of the vertex selection, numbered by decreasing area
// (`areas`: vertex_areas of a, which the stage passes on to its core function too; -1 outside).
// Selected vertices that belong to no face are ignored, and their number logged. Throws
// MLException naming `what_for` when nothing (on a face) is selected.
std::vector<int> selected_regions(const CMeshO& m, const MeshArrays& a, const EdgeTopology& topo,
                                  const std::vector<double>& areas, const char* what_for, int& regions,
                                  const MeshLabPluginLogger& logger);

}  // namespace featreg
