// Glue of stage 3 (smooth feature regions); the algorithm is filters/core/smooth_regions.h.
#include <common/mlexception.h>
#include <vcg/complex/allocate.h>

#include "../core/mesh_checks.h"
#include "../core/smooth_regions.h"
#include "mesh_arrays.h"
#include "stages.h"

namespace featreg::stage3 {

QString info()
{
    return "Stage 3 of the feature-region pipeline (paper §5, Eq. 13-19): smooth feature regions. "
           "Each connected part of the current <b>vertex selection</b> is a raw region (select or "
           "deselect regions after stage 2 to choose which ones to smooth). An active contour through "
           "the edges that cross each region's boundary is optimised for smoothness: its points slide "
           "along their edges to minimise the internal energy I (squared lengths plus squared second "
           "differences, Eq. 17-19), and boundary vertices are removed or added one at a time while "
           "J = alpha I + (1 - alpha) E drops, E being the area by which the region departs from the raw "
           "one (Eq. 14-15). Moves keep each region's topology. Quality is not changed."
           "<br>Writes: vertex and face <b>selection</b> = the smooth regions; custom vertex attribute "
           "<i>featreg_smooth_region</i> (the raw region's id, -1 outside); a new layer with the smooth "
           "boundary polylines (points on the mesh edges, region id in vertex quality and in attribute "
           "<i>featreg_region</i>). Returns regions, loops, J before and after.";
}

RichParameterList parameters()
{
    const SmoothRegionOptions d;
    RichParameterList p;
    p.addParam(RichFloat("alpha", d.alpha, "alpha (smoothness weight)",
                         "alpha of Eq. 14, in [0, 1]: 0 keeps the raw regions exactly (only the contour "
                         "points slide along their edges), larger values trade fidelity to the raw "
                         "regions for smoother boundaries. 0.2 is Table 2's Buddha value."));
    p.addParam(RichInt("max_rounds", d.max_rounds, "Round cap",
                       "At most this many rounds of boundary moves (each round tries every boundary "
                       "vertex near the previous round's moves). >= 0."));
    p.addParam(RichInt("window", d.window, "Optimisation window",
                       "Contour points re-optimised on either side of a trial move when its energy "
                       "change is evaluated. Larger is more accurate and slower. 0-64."));
    return p;
}

namespace {

// A new layer holding the loops as an edge mesh: one vertex per contour point, one edge per
// consecutive pair (closing edge for closed loops), region id in quality and in an attribute.
int add_boundary_layer(MeshDocument& md, const MeshModel& source, const MeshArrays& a,
                       const std::vector<ContourLoop>& loops)
{
    MeshModel* layer = md.addNewMesh("", source.label() + " smooth boundaries", false);
    CMeshO& m = layer->cm;
    size_t nverts = 0, nedges = 0;
    for (const ContourLoop& l : loops) {
        nverts += l.edges.size();
        nedges += l.closed ? l.edges.size() : l.edges.size() - 1;
    }
    layer->updateDataMask(MeshModel::MM_VERTQUALITY);
    if (nverts == 0) return 0;
    auto vi = vcg::tri::Allocator<CMeshO>::AddVertices(m, nverts);
    auto ei = vcg::tri::Allocator<CMeshO>::AddEdges(m, nedges);
    auto region = vcg::tri::Allocator<CMeshO>::GetPerVertexAttribute<Scalarm>(m, attr::kRegion);
    CVertexO* base = &*vi;
    size_t at = 0;
    for (const ContourLoop& l : loops) {
        const size_t first = at;
        for (size_t i = 0; i < l.edges.size(); ++i, ++at) {
            const double t = l.t[i];
            const double* p = &a.V[3 * l.inside_vertex[i]];
            const double* q = &a.V[3 * l.outside_vertex[i]];
            base[at].P() = Point3m(t * p[0] + (1 - t) * q[0], t * p[1] + (1 - t) * q[1], t * p[2] + (1 - t) * q[2]);
            base[at].Q() = l.region;
            region[base[at]] = l.region;
        }
        const size_t n = at - first;
        for (size_t i = 0; i + 1 < n || (l.closed && i < n && n > 1); ++i, ++ei) {
            ei->V(0) = base + first + i;
            ei->V(1) = base + first + (i + 1) % n;
        }
    }
    vcg::tri::UpdateBounding<CMeshO>::Box(m);
    return static_cast<int>(loops.size());
}

}  // namespace

FilterResult apply(MeshDocument& md, MeshModel& mm, const RichParameterList& par, vcg::CallBackPos* cb,
                   const MeshLabPluginLogger& logger)
{
    SmoothRegionOptions o;
    o.alpha = par.getFloat("alpha");
    o.max_rounds = par.getInt("max_rounds");
    o.window = par.getInt("window");

    CMeshO& m = mm.cm;
    progress(cb, 0, "Smooth regions: reading the mesh");
    const MeshArrays a = read_mesh_arrays(m);
    const EdgeTopology topo = check_triangle_mesh(a.V, a.F);
    int regions = 0;
    const std::vector<int> raw = selected_regions(
        m, a, topo,
        "this stage smooths the selected regions. Run \"Feature Regions 2: Raw Feature Regions\" first "
        "(pymeshlab: compute_selection_raw_feature_regions), or select the regions to smooth.",
        regions);
    const SmoothRegions s = compute_smooth_regions(a.V, a.F, topo, raw, o,
                                                   [cb](int pc, const char* what) { progress(cb, pc, what); });

    std::vector<std::uint8_t> smooth(s.region.size());
    std::vector<double> region(s.region.size());
    for (size_t i = 0; i < s.region.size(); ++i) {
        smooth[i] = s.region[i] >= 0;
        region[i] = s.region[i];
    }
    write_vertex_and_face_selection(m, a, smooth);
    write_vertex_attribute(m, a, attr::kSmoothRegion, region);
    const int loops = add_boundary_layer(md, mm, a, s.loops);

    if (loops == 0)
        logger.log("Smooth regions: the selection has no boundary (the whole mesh is selected), so there "
                   "is nothing to smooth.");
    logger.log("Smooth regions: %d regions, %d boundary loops; %d vertices removed, %d added in %d rounds%s; "
               "J %.6g -> %.6g (I %.6g -> %.6g, E %.6g -> %.6g)",
               s.regions, loops, s.removed, s.added, s.rounds, s.converged ? "" : " (round cap reached)",
               s.energy_before, s.energy_after, s.internal_before, s.internal_after, s.external_before,
               s.external_after);

    FilterResult out;
    out["regions"] = QVariant(s.regions);
    out["loops"] = QVariant(loops);
    out["energy_before"] = QVariant(s.energy_before);
    out["energy_after"] = QVariant(s.energy_after);
    out["internal_before"] = QVariant(s.internal_before);
    out["internal_after"] = QVariant(s.internal_after);
    out["external_after"] = QVariant(s.external_after);
    out["removed"] = QVariant(s.removed);
    out["added"] = QVariant(s.added);
    out["rounds"] = QVariant(s.rounds);
    out["converged"] = QVariant(s.converged);
    return out;
}

}  // namespace featreg::stage3
