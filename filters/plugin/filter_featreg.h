// MeshLab plugin "FeatReg": the four stages of "An Active Contour Approach to Extract Feature
// Regions from Triangular Meshes" as MeshLab filters. This class only answers MeshLab from the
// filter table (filter_table.h); each stage's glue is in its own stageN_*.cpp next to this file,
// and each algorithm in filters/core/.
#pragma once

#include <common/plugins/interfaces/filter_plugin.h>

class FilterFeatRegPlugin : public QObject, public FilterPlugin
{
    Q_OBJECT
    MESHLAB_PLUGIN_IID_EXPORTER(FILTER_PLUGIN_IID)
    Q_INTERFACES(FilterPlugin)

public:
    // The filters, their ids, names and glue: featreg::FilterId and the table in filter_table.cpp.
    FilterFeatRegPlugin();
    using FilterPlugin::filterInfo;
    using FilterPlugin::filterName;
    using FilterPlugin::pythonFilterName;

    QString pluginName() const override;
    QString filterName(ActionIDType filter) const override;
    QString pythonFilterName(ActionIDType filter) const override;
    QString filterInfo(ActionIDType filter) const override;
    FilterClass getClass(const QAction* a) const override;
    FilterArity filterArity(const QAction*) const override;
    int getPreConditions(const QAction*) const override;
    int getRequirements(const QAction*) override;
    int postCondition(const QAction*) const override;
    RichParameterList initParameterList(const QAction*, const MeshModel& m) override;
    std::map<std::string, QVariant> applyFilter(const QAction* action, const RichParameterList& parameters,
                                                MeshDocument& md, unsigned int& postConditionMask,
                                                vcg::CallBackPos* cb) override;

private:
    // The filter itself; applyFilter turns its failures into MLException (see pymeshlab_log.h
    // for what else a failure must do).
    std::map<std::string, QVariant> apply(const QAction* action, const RichParameterList& parameters, MeshDocument& md,
                                          vcg::CallBackPos* cb);
};
