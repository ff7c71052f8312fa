#include "filter_featreg.h"

#include <common/mlexception.h>

#include <stdexcept>

#include "stages.h"

FilterFeatRegPlugin::FilterFeatRegPlugin()
{
    typeList = {FP_FEATURE_WEIGHTS, FP_RAW_REGIONS, FP_SMOOTH_REGIONS, FP_FEATURE_CURVES, FP_ALL_STAGES};
    for (ActionIDType t : types()) actionList.push_back(new QAction(filterName(t), this));
}

QString FilterFeatRegPlugin::pluginName() const { return "FilterFeatReg"; }

QString FilterFeatRegPlugin::filterName(ActionIDType f) const
{
    switch (f) {
    case FP_FEATURE_WEIGHTS: return "Feature Regions 1: Feature Weights by Hinge Angle";
    case FP_RAW_REGIONS: return "Feature Regions 2: Raw Feature Regions (Level-Set Active Contour)";
    case FP_SMOOTH_REGIONS: return "Feature Regions 3: Smooth Feature Regions (Boundary Active Contour)";
    case FP_FEATURE_CURVES: return "Feature Regions 4: Feature Curves by Skeleton";
    case FP_ALL_STAGES: return "Feature Regions: All Stages, Convex and Concave";
    default: assert(0); return QString();
    }
}

QString FilterFeatRegPlugin::pythonFilterName(ActionIDType f) const
{
    switch (f) {
    case FP_FEATURE_WEIGHTS: return "compute_scalar_feature_weights_by_hinge_angle";
    case FP_RAW_REGIONS: return "compute_selection_raw_feature_regions";
    case FP_SMOOTH_REGIONS: return "compute_selection_smooth_feature_regions";
    case FP_FEATURE_CURVES: return "generate_feature_curves_by_skeleton";
    case FP_ALL_STAGES: return "compute_feature_regions_and_curves";
    default: assert(0); return QString();
    }
}

QString FilterFeatRegPlugin::filterInfo(ActionIDType f) const
{
    switch (f) {
    case FP_FEATURE_WEIGHTS: return featreg::stage1::info();
    case FP_RAW_REGIONS: return featreg::stage2::info();
    case FP_SMOOTH_REGIONS: return featreg::stage3::info();
    case FP_FEATURE_CURVES: return featreg::stage4::info();
    case FP_ALL_STAGES: return featreg::all_stages::info();
    default: assert(0); return QString();
    }
}

FilterPlugin::FilterClass FilterFeatRegPlugin::getClass(const QAction* a) const
{
    // One class for all stages so that they sit together in Filters > Quality Measure and Computations.
    // The all-stages filter colours the mesh: VertexColoring also makes MeshLab redraw the colours
    // (its postCondition must stay MM_NONE because it adds layers) and lists it under Color too.
    if (ID(a) == FP_ALL_STAGES) return FilterPlugin::FilterClass(FilterPlugin::Quality | FilterPlugin::VertexColoring);
    return FilterPlugin::Quality;
}

FilterPlugin::FilterArity FilterFeatRegPlugin::filterArity(const QAction*) const { return SINGLE_MESH; }

int FilterFeatRegPlugin::getPreConditions(const QAction*) const { return MeshModel::MM_NONE; }

int FilterFeatRegPlugin::getRequirements(const QAction*) { return MeshModel::MM_NONE; }

int FilterFeatRegPlugin::postCondition(const QAction* a) const
{
    switch (ID(a)) {
    case FP_FEATURE_WEIGHTS: return MeshModel::MM_VERTQUALITY;
    case FP_RAW_REGIONS: return MeshModel::MM_VERTFLAGSELECT | MeshModel::MM_FACEFLAGSELECT;
    case FP_SMOOTH_REGIONS: return MeshModel::MM_NONE;  // it adds a layer
    case FP_FEATURE_CURVES: return MeshModel::MM_NONE;  // it adds a layer
    case FP_ALL_STAGES: return MeshModel::MM_NONE;      // it adds layers
    default: return MeshModel::MM_ALL;
    }
}

RichParameterList FilterFeatRegPlugin::initParameterList(const QAction* a, const MeshModel&)
{
    switch (ID(a)) {
    case FP_FEATURE_WEIGHTS: return featreg::stage1::parameters();
    case FP_RAW_REGIONS: return featreg::stage2::parameters();
    case FP_SMOOTH_REGIONS: return featreg::stage3::parameters();
    case FP_FEATURE_CURVES: return featreg::stage4::parameters();
    case FP_ALL_STAGES: return featreg::all_stages::parameters();
    default: return RichParameterList();
    }
}

std::map<std::string, QVariant> FilterFeatRegPlugin::applyFilter(
    const QAction* action, const RichParameterList& par, MeshDocument& md, unsigned int&,
    vcg::CallBackPos* cb)
{
    MeshModel* mm = md.mm();
    if (mm == nullptr) throw MLException("No current mesh: load a mesh first.");
    try {
        switch (ID(action)) {
        case FP_FEATURE_WEIGHTS: return featreg::stage1::apply(*mm, par, cb, *this);
        case FP_RAW_REGIONS: return featreg::stage2::apply(*mm, par, cb, *this);
        case FP_SMOOTH_REGIONS: return featreg::stage3::apply(md, *mm, par, cb, *this);
        case FP_FEATURE_CURVES: return featreg::stage4::apply(md, *mm, par, cb, *this);
        case FP_ALL_STAGES: return featreg::all_stages::apply(md, *mm, par, cb, *this);
        default: wrongActionCalled(action);
        }
    } catch (const MLException&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw MLException("Out of memory while running " + filterName(action) + ".");
    } catch (const std::exception& e) {
        // vcg's Require* checks and the standard library throw std:: exceptions, which MeshLab
        // desktop does not catch: report them as a filter error instead of ending the program.
        throw MLException(filterName(action) + ": " + e.what());
    }
    return {};
}

MESHLAB_PLUGIN_NAME_EXPORTER(FilterFeatRegPlugin)
