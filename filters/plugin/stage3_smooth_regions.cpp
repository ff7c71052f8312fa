// Glue of stage 3 (smooth feature regions); the algorithm is filters/core/smooth_regions.h.
#include <common/mlexception.h>
#include <vcg/complex/allocate.h>

#include "../core/canonical_order.h"
#include "../core/mesh_checks.h"
#include "../core/mesh_geometry.h"
#include "../core/smooth_regions.h"
#include "mesh_arrays.h"
#include "filter_table.h"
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
           "<i>featreg_region</i>); with <i>cut_mesh</i>, before it, a layer with the mesh cut along the "
           "boundaries, whose face selection is exactly the smooth regions. Returns regions, loops, J before "
           "and after.";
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
    p.addParam(RichBool("cut_mesh", false, "Cut the mesh along the boundaries",
                        "Also add a layer \"<mesh> <kind> regions (cut)\": the mesh with every face that a "
                        "smooth boundary crosses split at the boundary's points, so that its face selection "
                        "is exactly the smooth regions (its border is the boundary polyline, point for "
                        "point). Per-face attribute featreg_smooth_region = the face's region (-1 "
                        "outside), faces coloured by region, vertex quality interpolated. The source mesh "
                        "is not changed and stays current."));
    return p;
}

// The loops as polylines: each point at t * inside vertex + (1 - t) * outside vertex, its
// normal interpolated the same way.
std::vector<Polyline> loop_polylines(const MeshArrays& a, const std::vector<ContourLoop>& loops,
                                     const std::vector<double>& normals)
{
    std::vector<Polyline> lines;
    for (const ContourLoop& l : loops) {
        Polyline p;
        p.closed = l.closed;
        p.id = l.region;
        for (size_t i = 0; i < l.edges.size(); ++i) {
            const int in = l.inside_vertex[i], out = l.outside_vertex[i];
            for (int k = 0; k < 3; ++k) {
                p.points.push_back(l.t[i] * a.V[3 * in + k] + (1 - l.t[i]) * a.V[3 * out + k]);
                p.normals.push_back(l.t[i] * normals[3 * in + k] + (1 - l.t[i]) * normals[3 * out + k]);
            }
        }
        lines.push_back(std::move(p));
    }
    return lines;
}

bool cut_mesh(const RichParameterList& par)
{
    return par.hasParameter("cut_mesh") && par.getBool("cut_mesh");  // absent in scripts saved before it
}

SmoothRegionOptions options(const RichParameterList& par)
{
    SmoothRegionOptions o;
    o.alpha = par.getFloat("alpha");
    o.max_rounds = par.getInt("max_rounds");
    o.window = par.getInt("window");
    return o;
}

std::vector<int> outward_faces(const MeshArrays& a, bool inward)
{
    return inward ? canonical_faces(static_cast<int>(a.vertex.size()), turned_faces(a.F)) : std::vector<int>{};
}

OutwardMesh outward_mesh(const MeshArrays& a, const EdgeTopology& given)
{
    OutwardMesh out;
    out.turned = outward_faces(a, faces_point_inward(a.V, a.F, given));
    if (out.turns()) out.turned_topo = checked_edge_topology(a.V, out.turned);  // checked as a.F
    return out;
}

FilterResult apply(MeshDocument& md, MeshModel& mm, const RichParameterList& par, vcg::CallBackPos* cb,
                   const MeshLabPluginLogger& logger)
{
    const SmoothRegionOptions o = options(par);

    CMeshO& m = mm.cm;
    progress(cb, 0, "Smooth regions: reading the mesh");
    MeshArrays a = read_mesh_arrays(m);
    // The mesh checked as given (as stage 1 checked it), then its spikes moved along its edges.
    const EdgeTopology given = check_triangle_mesh(a.V, a.F);
    if (const int spikes = place_spikes_on_surface(m, a, given.edge_vertices))
        logger.log("Smooth regions: %d spikes that stage 1 found taken on the surface of their neighbours", spikes);
    const OutwardMesh outward = outward_mesh(a, given);
    const std::vector<int>& F = outward.F(a);
    const EdgeTopology& topo = outward.topo(given);
    int regions = 0;
    const std::string what_for = "this stage smooths the selected regions. Run " + filter_reference(kRawRegions) +
                                 " first, or select the regions to smooth.";
    const std::vector<double> areas = vertex_areas(a.V, a.F);
    const std::vector<int> raw = selected_regions(m, a, topo, areas, what_for.c_str(), regions, logger);
    const SmoothRegions s = compute_smooth_regions(
        a.V, F, topo, raw, o, [cb](int pc, const char* what) { progress(cb, pc, what); }, nullptr, &areas);
    if (outward.turns())
        logger.log(
            "Smooth regions: the faces point inward, so the boundaries are walked as on the faces turned outward");

    std::vector<std::uint8_t> smooth(s.region.size());
    for (size_t i = 0; i < s.region.size(); ++i) smooth[i] = s.region[i] >= 0;
    write_vertex_and_face_selection(m, a, smooth);
    write_vertex_attribute(m, a, attr::kSmoothRegion, s.region);
    const int kind = stored_kind_prefix(m).startsWith("concave") ? 1 : 0;
    if (cut_mesh(par)) {
        progress(cb, 98, "Smooth regions: cutting the mesh along the boundaries");
        CutMesh cut = cut_mesh_along_contour(a.V, F, topo, s.region, s.loops);
        if (outward.turns()) cut.F = turned_faces(std::move(cut.F));  // as the source mesh's faces
        add_cut_layer(md, layer_label(mm, stored_kind_prefix(m) + "regions (cut)"), a, cut, read_vertex_quality(mm, a),
                      attr::kSmoothRegion, palette::kRegion[kind]);
        logger.log("Smooth regions: cut layer with %d faces (%d faces cut, %d boundary points on vertices)",
                   static_cast<int>(cut.F.size() / 3), cut.cut_faces, cut.snapped);
    }
    add_polyline_layer(md, layer_label(mm, stored_kind_prefix(m) + "boundaries"),
                       loop_polylines(a, s.loops, vertex_normals(a.V, a.F)), attr::kRegion, palette::kBoundary[kind]);
    const int loops = static_cast<int>(s.loops.size());

    if (loops == 0)
        logger.log(
            "Smooth regions: the selection has no boundary (the whole mesh is selected), so there "
            "is nothing to smooth.");
    logger.log(
        "Smooth regions: %d regions, %d boundary loops; %d vertices removed, %d added in %d rounds%s; "
        "J %.6g -> %.6g (I %.6g -> %.6g, E %.6g -> %.6g)",
        s.regions, loops, s.removed, s.added, s.rounds, s.converged ? "" : " (round cap reached)", s.energy_before,
        s.energy_after, s.internal_before, s.internal_after, s.external_before, s.external_after);

    return results(s);
}

FilterResult results(const SmoothRegions& s)
{
    FilterResult out;
    out["regions"] = QVariant(s.regions);
    out["loops"] = QVariant(static_cast<int>(s.loops.size()));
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
