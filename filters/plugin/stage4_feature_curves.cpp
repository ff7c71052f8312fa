// Glue of stage 4 (feature curves); the algorithm is filters/core/feature_curves.h.
#include <common/mlexception.h>
#include <vcg/complex/allocate.h>
#include <vcg/complex/algorithms/update/selection.h>

#include "../core/feature_curves.h"
#include "../core/mesh_checks.h"
#include "../core/mesh_geometry.h"
#include "mesh_arrays.h"
#include "filter_table.h"
#include "stages.h"

namespace featreg::stage4 {

QString info()
{
    return "Stage 4 of the feature-region pipeline (paper §6, Eq. 20): feature curves. Each connected "
           "part of the current <b>vertex selection</b> (the smooth regions of stage 3, or any "
           "selection) is peeled down to its skeleton: its vertices are removed in ascending order of "
           "the skeleton weight k = omega u0 + (1 - omega) u1 (u0 = vertex <b>quality</b>, the feature "
           "weight; u1 = distance to the region's boundary; both normalised per region) as long as "
           "removing them keeps the region's topology, with curve end points protected. The skeleton "
           "is traced into curves split at junctions, spurs shorter than the minimum length are "
           "removed, and each curve is smoothed with the internal energy of Eq. 17-19 while its points "
           "stay on the surface. Curves of convex regions are ridges (red), of concave regions ravines "
           "(blue): the kind is the one stage 1 computed on this mesh."
           "<br>Writes: vertex <b>selection</b> = the skeleton vertices; custom vertex attributes "
           "<i>featreg_curve</i> (curve id, -1 off the skeleton) and <i>featreg_skeleton_weight</i> (k); "
           "a new layer with the smoothed curves (coloured, curve id in vertex quality and in attribute "
           "<i>featreg_curve</i>). Returns curves, junctions, total length.";
}

RichParameterList parameters()
{
    const FeatureCurveOptions d;
    RichParameterList p;
    p.addParam(RichFloat("omega", d.omega, "omega (feature weight share)",
                         "omega of Eq. 20, in [0, 1]: the share of the feature weight u0 in the skeleton "
                         "weight, the rest being the distance to the region's boundary. 0.9 is the "
                         "paper's value."));
    p.addParam(RichFloat("min_spur_length", d.min_spur_length, "Minimum spur length (edge lengths)",
                         "Branches from a junction to an end point that stick out by less than this, in "
                         "mean edge lengths, are removed (see the spur width allowance). 0 keeps every "
                         "branch."));
    p.addParam(RichFloat("spur_width_factor", d.spur_width_factor, "Spur width allowance",
                         "A spur is judged by how far it sticks out of the region: its length minus this "
                         "factor times the drop of the distance to the region's boundary from its junction "
                         "to its end. 1 ignores the part of a spur that only crosses the region's width, "
                         "the default 2 also branches that cross a widening region; 0 judges spurs by "
                         "their plain length. >= 0."));
    p.addParam(RichInt("smoothing_iterations", d.smoothing_iterations, "Smoothing sweeps",
                       "At most this many sweeps of the curve smoothing (0: the curves follow the "
                       "skeleton's vertices). >= 0."));
    p.addParam(RichFloat("min_curve_length", d.min_curve_length, "Minimum curve length (edge lengths)",
                         "Curves joined at junctions that are shorter in all than this, in mean edge "
                         "lengths, are dropped with their skeleton vertices: on scans, the small regions "
                         "that noise leaves give curves of a few edges. So are side branches shorter "
                         "than this off two longer curves, and two junctions this close become one. 0 "
                         "keeps every curve. >= 0."));
    p.addParam(RichFloat("min_curve_aspect", d.min_curve_aspect, "Minimum curve aspect",
                         "Curves joined at junctions whose extent (the diagonal of their bounding box) is "
                         "below this many times their region's mean width (its area over their length, "
                         "for curves that form a tree their longest path) "
                         "are dropped, and so is a tree of curves whose diameter squared is below this "
                         "many times its region's area: a round region gives no curve, even with a "
                         "ragged border, a band longer than this many widths its axis. 0 keeps them. "
                         ">= 0."));
    p.addParam(RichBool("extend_curve_ends", d.extend_curve_ends, "Extend curves to their region's end",
                        "The peeling of the skeleton eats a band's tips back to about its half-width; with "
                        "this on, each end of a band's curve runs on straight through the region to its "
                        "end, so that a ridge reaches the end of its crease. Off: the skeleton's ends, as "
                        "in the paper."));
    return p;
}

// The curves as polylines with their index as id.
std::vector<Polyline> curve_polylines(const std::vector<FeatureCurve>& curves, const std::vector<double>& normals)
{
    std::vector<Polyline> lines;
    for (size_t ci = 0; ci < curves.size(); ++ci) {
        Polyline p{curves[ci].points, curves[ci].closed, static_cast<int>(ci), {}};
        for (const int v : curves[ci].vertices) p.normals.insert(p.normals.end(), &normals[3 * v], &normals[3 * v] + 3);
        lines.push_back(std::move(p));
    }
    return lines;
}

FeatureCurveOptions options(const RichParameterList& par)
{
    FeatureCurveOptions o;
    o.omega = par.getFloat("omega");
    o.min_spur_length = par.getFloat("min_spur_length");
    o.spur_width_factor = par.getFloat("spur_width_factor");
    o.smoothing_iterations = par.getInt("smoothing_iterations");
    o.min_curve_length = float_or_default(par, "min_curve_length", FeatureCurveOptions{}.min_curve_length);
    o.min_curve_aspect = float_or_default(par, "min_curve_aspect", FeatureCurveOptions{}.min_curve_aspect);
    // absent in scripts saved before it
    if (par.hasParameter("extend_curve_ends")) o.extend_curve_ends = par.getBool("extend_curve_ends");
    return o;
}

FilterResult apply(MeshDocument& md, MeshModel& mm, const RichParameterList& par, vcg::CallBackPos* cb,
                   const MeshLabPluginLogger& logger)
{
    const FeatureCurveOptions o = options(par);

    CMeshO& m = mm.cm;
    if (!mm.hasDataMask(MeshModel::MM_VERTQUALITY))
        throw MLException(QString::fromStdString(
            "The mesh has no vertex quality, which this stage reads as the feature weights. Run " +
            filter_reference(kFeatureWeights) + " first."));
    progress(cb, 0, "Feature curves: reading the mesh");
    MeshArrays a = read_mesh_arrays(m);
    // The mesh checked as given (as stage 1 checked it), then its spikes moved along its edges.
    const EdgeTopology topo = check_triangle_mesh(a.V, a.F);
    if (const int spikes = place_spikes_on_surface(m, a, topo.edge_vertices))
        logger.log("Feature curves: %d spikes that stage 1 found taken on the surface of their neighbours", spikes);
    int regions = 0;
    const std::string what_for = "this stage skeletonises the selected regions. Run " +
                                 filter_reference(kSmoothRegions) + " (or stage 2) first, or select the regions.";
    const std::vector<double> areas = vertex_areas(a.V, a.F);
    const std::vector<int> region = selected_regions(m, a, topo, areas, what_for.c_str(), regions, logger);
    std::vector<double> u0(a.vertex.size());
    for (size_t i = 0; i < a.vertex.size(); ++i) u0[i] = m.vert[a.vertex[i]].cQ();

    // The kind (ridges or ravines) is the one stage 1 stored on this mesh.
    auto kind_handle = vcg::tri::Allocator<CMeshO>::FindPerMeshAttribute<int>(m, attr::kFeatureKind);
    const bool known_kind = vcg::tri::Allocator<CMeshO>::IsValidHandle(m, kind_handle);
    const int kind = known_kind ? kind_handle() : 0;
    if (!known_kind) logger.log("Feature curves: stage 1 has not run on this mesh, so the curves are taken as ridges.");

    // On the faces the all-stages filter gives stage 4 (stage3::outward_mesh): the same curves.
    const stage3::OutwardMesh outward = stage3::outward_mesh(a, topo);
    const FeatureCurves fc = compute_feature_curves(
        a.V, outward.F(a), outward.topo(topo), region, u0, o,
        [cb](int pc, const char* what) { progress(cb, pc, what); }, &areas);

    vcg::tri::UpdateSelection<CMeshO>::VertexClear(m);
    vcg::tri::UpdateSelection<CMeshO>::FaceClear(m);
    for (size_t i = 0; i < a.vertex.size(); ++i)
        if (fc.skeleton[i] != 0) m.vert[a.vertex[i]].SetS();
    write_vertex_attribute(m, a, attr::kCurve, fc.curve);
    write_vertex_attribute(m, a, attr::kSkeletonWeight, fc.skeleton_weight);
    add_polyline_layer(md, layer_label(mm, kind == 1 ? "ravines" : "ridges"),
                       curve_polylines(fc.curves, vertex_normals(a.V, a.F)), attr::kCurve, palette::kCurve[kind == 1]);

    logger.log(
        "Feature curves (%s): %d regions, %zu curves, %d junctions, total length %.6g; %d spurs removed, "
        "%d curves shorter than %.3g edge lengths dropped",
        kind == 1 ? "ravines" : "ridges", regions, fc.curves.size(), fc.junctions, fc.total_length, fc.pruned_spurs,
        fc.dropped_curves, o.min_curve_length);
    return results(fc, regions, kind);
}

FilterResult results(const FeatureCurves& fc, int regions, int kind)
{
    FilterResult out;
    out["curves"] = QVariant(static_cast<int>(fc.curves.size()));
    out["junctions"] = QVariant(fc.junctions);
    out["total_length"] = QVariant(fc.total_length);
    out["regions"] = QVariant(regions);
    out["pruned_spurs"] = QVariant(fc.pruned_spurs);
    out["dropped_curves"] = QVariant(fc.dropped_curves);
    out["feature_kind"] = QVariant(kind);  // 0 convex (ridges), 1 concave (ravines)
    return out;
}

}  // namespace featreg::stage4
