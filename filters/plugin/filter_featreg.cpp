#include "filter_featreg.h"

#include <common/mlexception.h>

#include <stdexcept>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "../core/scratch.h"
#include "filter_table.h"
#include "pymeshlab_log.h"
#include "stale_attributes.h"

using featreg::filter_spec;

FilterFeatRegPlugin::FilterFeatRegPlugin()
{
    for (int id = 0; id < featreg::kFilterCount; ++id) typeList.push_back(id);
    for (ActionIDType t : types()) actionList.push_back(new QAction(filterName(t), this));
}

QString FilterFeatRegPlugin::pluginName() const
{
    return "FilterFeatReg";
}

QString FilterFeatRegPlugin::filterName(ActionIDType f) const
{
    return filter_spec(f).menu;
}

QString FilterFeatRegPlugin::pythonFilterName(ActionIDType f) const
{
    return filter_spec(f).python;
}

QString FilterFeatRegPlugin::filterInfo(ActionIDType f) const
{
    return filter_spec(f).info();
}

FilterPlugin::FilterClass FilterFeatRegPlugin::getClass(const QAction* a) const
{
    // One class for all stages so that they sit together in Filters > Quality Measure and Computations.
    // A filter that colours the mesh is VertexColoring too: MeshLab then redraws the colours (its
    // postCondition must stay MM_NONE because it adds layers) and lists it under Color as well.
    return filter_spec(ID(a)).colours ? FilterPlugin::FilterClass(FilterPlugin::Quality | FilterPlugin::VertexColoring)
                                      : FilterPlugin::Quality;
}

FilterPlugin::FilterArity FilterFeatRegPlugin::filterArity(const QAction*) const
{
    return SINGLE_MESH;
}

int FilterFeatRegPlugin::getPreConditions(const QAction*) const
{
    return MeshModel::MM_NONE;
}

int FilterFeatRegPlugin::getRequirements(const QAction*)
{
    return MeshModel::MM_NONE;
}

int FilterFeatRegPlugin::postCondition(const QAction* a) const
{
    return filter_spec(ID(a)).post_condition;
}

RichParameterList FilterFeatRegPlugin::initParameterList(const QAction* a, const MeshModel&)
{
    return filter_spec(ID(a)).parameters();
}

std::map<std::string, QVariant> FilterFeatRegPlugin::applyFilter(const QAction* action, const RichParameterList& par,
                                                                 MeshDocument& md, unsigned int&, vcg::CallBackPos* cb)
{
    try {
        try {
            return apply(action, par, md, cb);
        } catch (const MLException&) {
            throw;
        } catch (const std::bad_alloc&) {
            throw MLException("Out of memory while running " + filterName(action) + ".");
        } catch (const std::exception& e) {
            // vcg's Require* checks and the standard library throw std:: exceptions, which MeshLab
            // desktop does not catch: report them as a filter error instead of ending the program.
            throw MLException(filterName(action) + ": " + e.what());
        }
    } catch (...) {
        featreg::forget_log_of_failed_filter(cb, &md.Log, *this);
        throw;
    }
}

std::map<std::string, QVariant> FilterFeatRegPlugin::apply(const QAction* action, const RichParameterList& par,
                                                           MeshDocument& md, vcg::CallBackPos* cb)
{
    MeshModel* mm = md.mm();
    if (mm == nullptr) throw MLException("No current mesh: load a mesh first.");
    const int id = ID(action);
    if (id < 0 || id >= featreg::kFilterCount) wrongActionCalled(action);
    // On a large mesh, the heap memory that the filter freed goes back to the system when it
    // ends, failed or not: glibc keeps freed memory in its arenas (the all-stages filter's, with
    // its second thread's, held 150 MB after the filter at 2.4M vertices, which then added to the
    // peak of whatever ran next: meshlab_featreg.extract reading the results, 1159 -> 1070 MiB).
    // Not on smaller meshes, where the next filter's page faults on that memory cost more than it
    // is worth (1.5 ms, 9% of stage 1 at 35K vertices). The blocks the core's scratch pool keeps
    // (at most scratch_pool::kPoolMaxBytes, core/scratch.h) go back with it.
    constexpr int kTrimVertices = 1000000;
    struct ReturnFreedMemory {
        bool large;
        ~ReturnFreedMemory()
        {
#if defined(__GLIBC__)
            if (large) {
                featreg::scratch_pool::clear();
                malloc_trim(0);
            }
#else
            if (large) featreg::scratch_pool::clear();
#endif
        }
    } return_freed_memory{mm->cm.vn >= kTrimVertices};
    // Before anything reads or writes an attribute: a mesh copied by pymeshlab's add_mesh may
    // carry attributes bound to a container that no longer exists (stale_attributes.h).
    for (MeshModel& m : md.meshIterator()) featreg::rebind_stale_attributes(m.cm);
    return filter_spec(id).apply(md, *mm, par, cb, *this);
}

MESHLAB_PLUGIN_NAME_EXPORTER(FilterFeatRegPlugin)
