// Glue of stage 2 (raw feature regions); the algorithm is filters/core/raw_regions.h.
#include <common/mlexception.h>

#include "../core/mesh_checks.h"
#include "../core/raw_regions.h"
#include "mesh_arrays.h"
#include "filter_table.h"
#include "stages.h"

namespace featreg {

namespace stage2 {

QString info()
{
    return "Stage 2 of the feature-region pipeline (paper §4.2-4.4, Eq. 2-12): raw feature regions "
           "from a level-set active contour on the vertex <b>quality</b> (the feature weights of "
           "stage 1, or any scalar you put in quality). It minimises the Chan-Vese energy of Eq. 9: "
           "regions as homogeneous as possible inside (lambda1) and outside (lambda2), plus a "
           "threshold term (nu) that favours vertices whose weight exceeds T; only those can be "
           "inside. The threshold term is used in its signed form nu (T - u0) (the printed "
           "|T - u0| would favour an empty region). The level set starts at quality - T and evolves "
           "by Eq. 12 with area-weighted means. Then regions smaller than the minimum size are "
           "dropped and holes smaller than the maximum size, enclosed by one region, are filled."
           "<br>Writes: vertex and face <b>selection</b> = the raw regions; custom vertex attributes "
           "<i>featreg_raw_region</i> (region id, -1 outside) and <i>featreg_level_set</i> (the final "
           "level set, before noise removal). Returns iterations, converged, regions, c1, c2.";
}

RichParameterList parameters()
{
    const RawRegionOptions d;
    RichParameterList p;
    p.addParam(RichFloat("threshold", d.T, "Threshold T",
                         "T of Eq. 8: only vertices whose quality exceeds T can be in a region, and the "
                         "threshold term favours them in proportion to quality - T. 0.4 is the paper's "
                         "value (Table 2) for stage 1's default weights (typical bending, in [0, 1))."));
    p.addParam(RichFloat("lambda1", d.lambda1, "lambda1 (inside homogeneity)",
                         "Weight of the inside term of Eq. 9: how strongly a region rejects vertices "
                         "whose weight differs from its mean c1. >= 0."));
    p.addParam(RichFloat("lambda2", d.lambda2, "lambda2 (outside homogeneity)",
                         "Weight of the outside term of Eq. 9: how strongly the background rejects "
                         "vertices whose weight differs from its mean c2. >= 0."));
    p.addParam(RichFloat("nu", d.nu, "nu (threshold weight)",
                         "Weight of the threshold term of Eq. 9. Larger values make the result closer "
                         "to a plain threshold at T. >= 0."));
    p.addParam(RichFloat("dt", d.dt, "Time step dt", "Time step of the level-set update (Eq. 12). > 0."));
    p.addParam(RichInt("max_iterations", d.max_iterations, "Iteration cap",
                       "At most this many level-set iterations (Eq. 12). The evolution stops earlier "
                       "when it has converged: no vertex changed side and every vertex is on the side "
                       "its force points to. >= 1."));
    p.addParam(RichFloat("min_region_percent", 100 * d.min_region_area, "Minimum region size (% of area)",
                         "Regions smaller than this percentage of the mesh area are noise and are "
                         "dropped. 0 keeps every region."));
    p.addParam(RichFloat("max_hole_percent", 100 * d.max_hole_area, "Maximum hole size (% of area)",
                         "Holes (parts outside every region, enclosed by one region, not reaching the "
                         "mesh border) smaller than this percentage of the mesh area are filled. 0 "
                         "fills none."));
    p.addParam(RichInt("min_region_vertices", d.min_region_vertices, "Minimum region size (vertices)",
                       "Regions with fewer vertices than this are dropped, and holes with fewer vertices "
                       "are filled, whatever their share of the area (on a dense scan a share of the "
                       "area can be a few vertices of noise). 0 or 1: no floor. >= 0."));
    return p;
}

RawRegionOptions options(const RichParameterList& par)
{
    RawRegionOptions o;
    o.T = par.getFloat("threshold");
    o.lambda1 = par.getFloat("lambda1");
    o.lambda2 = par.getFloat("lambda2");
    o.nu = par.getFloat("nu");
    o.dt = par.getFloat("dt");
    o.max_iterations = par.getInt("max_iterations");
    o.min_region_area = par.getFloat("min_region_percent") / 100.0;
    o.max_hole_area = par.getFloat("max_hole_percent") / 100.0;
    o.min_region_vertices = int_or_default(par, "min_region_vertices", RawRegionOptions{}.min_region_vertices);
    return o;
}

FilterResult apply(MeshModel& mm, const RichParameterList& par, vcg::CallBackPos* cb, const MeshLabPluginLogger& logger)
{
    const RawRegionOptions o = options(par);
    CMeshO& m = mm.cm;
    if (!mm.hasDataMask(MeshModel::MM_VERTQUALITY))
        throw MLException(QString::fromStdString(
            "The mesh has no vertex quality, which this stage reads as the feature weights. Run " +
            filter_reference(kFeatureWeights) + " first, or put any per-vertex scalar in quality."));
    progress(cb, 0, "Raw regions: reading the mesh");
    MeshArrays a = read_mesh_arrays(m);
    // The mesh checked as given (as stage 1 checked it), then its spikes moved along its edges.
    std::vector<int> edges;
    const VertexGraph graph = check_triangle_mesh_graph(a.V, a.F, &edges);
    if (const int spikes = place_spikes_on_surface(m, a, edges))
        logger.log("Raw regions: %d spikes that stage 1 found taken on the surface of their neighbours", spikes);
    std::vector<int>().swap(edges);
    std::vector<double> u0(a.vertex.size());
    for (size_t i = 0; i < a.vertex.size(); ++i) u0[i] = m.vert[a.vertex[i]].cQ();

    const RawRegions r =
        compute_raw_regions(a.V, a.F, graph, u0, o, [cb](int pc, const char* what) { progress(cb, pc, what); });

    std::vector<std::uint8_t> selected(r.region.size());
    for (size_t i = 0; i < r.region.size(); ++i) selected[i] = r.region[i] >= 0;
    write_vertex_and_face_selection(m, a, selected);
    write_vertex_attribute(m, a, attr::kRawRegion, r.region);
    write_vertex_attribute(m, a, attr::kLevelSet, r.phi);

    if (r.candidates == 0)
        logger.log(
            "Raw regions: no vertex has a quality above T = %g, so there is no region. Lower T "
            "(the quality ranges up to the maximum of the weights).",
            o.T);
    logger.log(
        "Raw regions: %d regions (%d small regions dropped, %d holes filled); %d iterations, %s; "
        "c1 = %.6g, c2 = %.6g; energy %.6g -> %.6g",
        r.regions, r.removed_regions, r.filled_holes, r.iterations,
        r.converged ? "converged" : "NOT converged (raise the iteration cap)", r.c1, r.c2, r.energy_initial,
        r.energy_final);

    return results(r);
}

FilterResult results(const RawRegions& r)
{
    FilterResult out;
    out["regions"] = QVariant(r.regions);
    out["iterations"] = QVariant(r.iterations);
    out["converged"] = QVariant(r.converged);
    out["c1"] = QVariant(r.c1);
    out["c2"] = QVariant(r.c2);
    out["candidates"] = QVariant(r.candidates);
    out["removed_regions"] = QVariant(r.removed_regions);
    out["filled_holes"] = QVariant(r.filled_holes);
    out["energy_initial"] = QVariant(r.energy_initial);
    out["energy_final"] = QVariant(r.energy_final);
    return out;
}

}  // namespace stage2
}  // namespace featreg
