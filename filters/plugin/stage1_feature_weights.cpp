// Glue of stage 1 (feature weights from hinge angles); the algorithm is filters/core/feature_weights.h.
#include <common/mlexception.h>
#include <vcg/complex/allocate.h>

#include <algorithm>

#include "../core/feature_weights.h"
#include "../core/spikes.h"
#include "mesh_arrays.h"
#include "stages.h"

namespace featreg::stage1 {

QString info()
{
    return "Stage 1 of the feature-region pipeline (Kim et al., <i>An Active Contour Approach to "
           "Extract Feature Regions from Triangular Meshes</i>, Eq. 1). For every vertex, the largest "
           "signed hinge angle of its edges (<b>convex</b> weight) and minus the smallest "
           "(<b>concave</b> weight), so that for both kinds a larger weight means a stronger feature. "
           "The hinge angle of an edge is the angle between the normals of its two faces, positive "
           "on convex edges. Border edges have no hinge angle; a vertex without any interior edge gets 0."
           "<br>With a <b>scale</b> above 0 (the default), the weight is the signed bending of the surface "
           "across a ball of that many mean edge lengths around the vertex (the hinge angles integrated "
           "along the edges with a smooth kernel): a crease keeps its full angle, while the noise of a scan "
           "and the shape of its triangles average out. Scale 0 is Eq. 1 as printed."
           "<br>Writes: vertex <b>quality</b> = the chosen kind's weight (input of the next stage); "
           "custom vertex attributes <i>featreg_convex_weight</i> and <i>featreg_concave_weight</i> "
           "with both kinds. Returns min, max and mean weight.<br>The mesh must be a manifold, "
           "coherently oriented triangle mesh without zero-area faces; the error message names the "
           "MeshLab filter that repairs a mesh that is not.";
}

RichParameterList parameters()
{
    RichParameterList p;
    p.addParam(RichEnum("feature_kind", 0, {"Convex (ridges)", "Concave (ravines)"}, "Feature kind",
                        "Which weight goes to vertex quality: convex = largest hinge angle at the "
                        "vertex, concave = minus the smallest. Both are always stored as attributes."));
    const FeatureWeightsOptions defaults;
    p.addParam(RichEnum(
        "normalization", static_cast<int>(defaults.normalization),
        {"Radians (Eq. 1 as printed)", "Robust scale, clamped to [-1, 1]", "Typical bending, tanh to [0, 1)"},
        "Normalization",
        QString(
            "Radians: the angles themselves. Robust scale: both kinds divided by the "
            "chosen percentile of max(|convex|, |concave|) over the vertices (the top "
            "few percent of any surface reach 1), clamped to [-1, 1]. Typical bending "
            "(default): tanh(weight / U), with U the largest of %1 times the median of "
            "max(|convex|, |concave|), %2 times its 99th percentile over the vertices that bend, and the noise level "
            "(%3 times the median hinge angle / scale^2), kept within [%4, %5] rad (no upper bound where that "
            "percentile is at most %6 times the median), so "
            "that a surface bent alike everywhere (a torus) has no feature, the fillets "
            "of a CAD part stay below its creases, noise stays out, and the paper's "
            "thresholds (T = 0.4) mean the same on coarse and dense meshes. The percentiles are those of "
            "the connected components of at least %7% of the vertices, where these hold half of them, so "
            "that a scan's floating debris does not change the unit.")
            .arg(kTypicalFactor)
            .arg(kCreaseShare)
            .arg(kNoiseFactor)
            .arg(kMinimumUnit)
            .arg(kMaximumUnit)
            .arg(kAlikeSpread)
            .arg(100 * kUnitComponentShare)));
    p.addParam(RichFloat("percentile", 95.0, "Robust scale percentile",
                         "Percentile (0, 100] of the per-vertex weight magnitudes that becomes weight 1 "
                         "with the robust scale. Used only by the robust scale."));
    p.addParam(RichFloat("scale", defaults.scale, "Scale (mean edge lengths)",
                         QString("Radius of the neighbourhood over which the weight measures the bending "
                                 "of the surface, in mean edge lengths (0 to %1). 0: Eq. 1 as printed, the "
                                 "hinge angles of the vertex's own edges. Above 0: the hinge angles "
                                 "integrated over a ball of that radius with a smooth kernel, so that a "
                                 "crease through the vertex keeps its full angle while noise and the "
                                 "triangulation average out. Raise it on noisier scans; a feature narrower "
                                 "than the scale is blurred into its neighbours.")
                             .arg(kMaximumScale)));
    p.addParam(RichFloat("radius", defaults.radius, "Radius (mesh units)",
                         QString("0 (the default): the ball's radius is scale x the mean edge length. Above 0, "
                                 "with a scale above 0: the radius in the mesh's own units instead, at most %1 "
                                 "mean edge lengths of the mesh. The features found depend on the radius in "
                                 "the mesh's units, so give one radius to meshes of one surface at several "
                                 "resolutions or triangulations (a scan and its decimation) for the same "
                                 "regions. Not used at scale 0 nor where Eq. 1 replaces the ball.")
                             .arg(kMaximumScale)));
    p.addParam(RichBool("eq1_on_clean_cad", defaults.eq1_on_clean_cad, "Eq. 1 on noise-free CAD meshes",
                        QString("When at least %1% of the vertices lie inside exactly flat faces (all their "
                                "hinge angles below %2 rad: a CAD model as modelled or remeshed; no scan or "
                                "sculpt has them), use Eq. 1 (scale 0) whatever the scale: there is no noise "
                                "to average out, and the ball would blur creases closer than its radius "
                                "into one band. Off: the scale always applies.")
                            .arg(100 * kFlatShare)
                            .arg(kFlatAngle)));
    p.addParam(RichBool("ignore_spikes", defaults.ignore_spikes, "Ignore spikes",
                        QString("With a scale above 0, on a mesh without exactly flat edges: a vertex that "
                                "stands out of the surface around it alone, as a scan's outliers do (at least %1 "
                                "mean edge lengths from the plane of its two rings, and %2 times as far as they "
                                "spread about it), is measured as if it lay on that plane, so that it makes no "
                                "region of its own and does not raise the unit of the weights. The mesh itself is "
                                "not changed. Off: spikes are measured as they are.")
                            .arg(kSpikeHeight)
                            .arg(kSpikeRatio)));
    p.addParam(RichEnum("orientation", static_cast<int>(defaults.orientation),
                        {"Outward (read inward-facing meshes turned)", "As given"}, "Face orientation",
                        QString("Outward (the default): convex and concave are those of the outside of the "
                                "surface. When the faces point into the volume they enclose (a closed mesh, or "
                                "one whose holes take at most %1% of its area to close, turned inside out, as "
                                "scans often are), the two kinds are swapped, as turning every face would. A "
                                "disk-like patch keeps its orientation. As given: the kinds of the side the "
                                "faces point to (Eq. 1 as printed, on any mesh).")
                            .arg(100 * kInwardCapShare)));
    p.addParam(
        RichInt("denoise_iterations", defaults.denoise_iterations, "Denoising iterations",
                QString("%1 (the default): automatic, %2 iterations where the mesh's normal noise "
                        "level is at least %3 mean edge lengths (about noise of 0.08 edge lengths, "
                        "twice the level of a clean mesh: the ball alone leaves the noise in the "
                        "borders of smooth features), else none. 0: off. 1 to %4: with a scale above 0, the bending is "
                        "measured on a copy of the mesh denoised by that many iterations of bilateral "
                        "normal filtering and vertex updating, which keeps creases and averages the "
                        "noise out: cleaner and fuller regions on noisy scans, at some cost in time. "
                        "The mesh itself is not changed. Not used at scale 0 nor where Eq. 1 replaces "
                        "the ball.")
                    .arg(kAutoDenoise)
                    .arg(kAutoDenoiseIterations)
                    .arg(kAutoDenoiseLevel)
                    .arg(kMaximumDenoiseIterations)));
    return p;
}

namespace {

// Quality and both weight attributes in one pass over the vertices (as write_vertex_quality and
// write_vertex_attribute do one at a time): deleted vertices get attribute 0.
void write_weights(CMeshO& m, const MeshArrays& a, const std::vector<double>& quality, const FeatureWeights& w)
{
    auto convex = vcg::tri::Allocator<CMeshO>::GetPerVertexAttribute<Scalarm>(m, attr::kConvexWeight);
    auto concave = vcg::tri::Allocator<CMeshO>::GetPerVertexAttribute<Scalarm>(m, attr::kConcaveWeight);
    if (a.vertex.size() != m.vert.size())
        for (auto& v : m.vert) convex[v] = concave[v] = 0;
    for (size_t i = 0; i < a.vertex.size(); ++i) {
        CVertexO& v = m.vert[a.vertex[i]];
        v.Q() = static_cast<Scalarm>(quality[i]);
        convex[v] = static_cast<Scalarm>(w.convex[i]);
        concave[v] = static_cast<Scalarm>(w.concave[i]);
    }
}

}  // namespace

FeatureWeightsOptions options(const RichParameterList& par)
{
    const int norm = par.getEnum("normalization");
    if (norm < 0 || norm > 2)
        throw MLException(
            "normalization: must be 0 (radians), 1 (robust scale) or 2 (typical bending); "
            "got " +
            QString::number(norm) + ".");
    FeatureWeightsOptions opt;
    opt.canonical = true;  // the filters run on read_mesh_arrays' arrays, in the canonical order
    opt.normalization = static_cast<WeightNormalization>(norm);
    opt.percentile = par.getFloat("percentile");
    opt.scale = float_or_default(par, "scale", FeatureWeightsOptions{}.scale);  // range checked by the core
    opt.radius = float_or_default(par, "radius", opt.radius);                   // checked by the core
    if (par.hasParameter("eq1_on_clean_cad")) opt.eq1_on_clean_cad = par.getBool("eq1_on_clean_cad");
    if (par.hasParameter("ignore_spikes")) opt.ignore_spikes = par.getBool("ignore_spikes");
    if (par.hasParameter("orientation"))  // absent in scripts saved before it; checked by the core
        opt.orientation = static_cast<FaceOrientation>(par.getEnum("orientation"));
    opt.denoise_iterations = int_or_default(par, "denoise_iterations", opt.denoise_iterations);  // checked by the core
    return opt;
}

void log_notes(const FeatureWeights& w, const FeatureWeightsOptions& opt, const Tessellation& t,
               const MeshLabPluginLogger& logger)
{
    if (t.coarse)
        logger.log(
            "Feature weights: a coarse CAD tessellation (%.0f%% of the edges exactly flat, %.0f%% of the faces with "
            "all three corners and %.0f%% of the vertices above the threshold): its faces span from crease to "
            "crease, so the regions will cover whole faces and the curves cross them. Split its long edges first: "
            "Filters > Remeshing, Simplification and Reconstruction > Subdivision Surfaces: Midpoint, Edge "
            "Threshold %.3g%% of the diagonal (it keeps every vertex and the surface), then run the stages again",
            100 * t.flat_edge_share, 100 * t.spanning_share, 100 * t.crease_vertex_share, kCoarseRefinePercent);
    if (w.seam_vertices > 0)
        logger.log(
            "Feature weights: %d border vertices lie within %.3g (%.3g mean border edge lengths) of another border "
            "vertex: the mesh looks like patches that are not stitched together, and its creases along their "
            "outlines are borders, without weight. Merge them first: Filters > Cleaning and Repairing > Merge Close "
            "Vertices (pymeshlab: meshing_merge_close_vertices), Merging distance %.3g, then run the stages again",
            w.seam_vertices, w.seam_tolerance, kSeamTolerance, w.seam_tolerance);
    if (!w.spikes.empty())
        logger.log(
            "Feature weights: %d spikes (vertices that stand out of the surface around them alone) measured as if "
            "on the surface of their neighbours (ignore_spikes)",
            static_cast<int>(w.spikes.size()));
    if (w.unit_left_out > 0)
        logger.log(
            "Feature weights: %d vertices in %d small components (each under %.3g%% of the vertices) left out of the "
            "weights' unit, so that they do not change the features of the rest. If they are debris, remove them: "
            "Filters > Cleaning and Repairing > Remove Isolated pieces (wrt Face Num.) (pymeshlab: "
            "meshing_remove_connected_component_by_face_number)",
            w.unit_left_out, w.small_components, 100 * kUnitComponentShare);
    if (w.turned)
        logger.log(
            "Feature weights: the faces point inward (enclosed volume %.3g x area^1.5, borders closed by %.1f%% of "
            "the area), so convex and concave are read for the outside; orientation 'as given' keeps them",
            w.volume_ratio, 100 * w.cap_share);
    if (opt.scale > 0 && w.scale_used == 0)
        logger.log(
            "Feature weights: a noise-free CAD mesh (%.1f%% of the vertices inside flat faces), so Eq. 1 "
            "instead of scale %.3g (eq1_on_clean_cad)",
            100 * w.flat_share, opt.scale);
    if (w.denoise_iterations_used > 0)
        logger.log(
            "Feature weights: the bending of a copy denoised by %d iterations (denoise_iterations%s; noise "
            "level %.3g mean edge lengths)",
            w.denoise_iterations_used, opt.denoise_iterations == kAutoDenoise ? " automatic" : "", w.noise_level);
    else if (w.scale_used > 0 && w.noise_level >= 0)
        logger.log("Feature weights: noise level %.3g mean edge lengths, below the automatic denoising's %.3g",
                   w.noise_level, kAutoDenoiseLevel);
    else if (w.scale_used > 0 && opt.denoise_iterations == kAutoDenoise)
        logger.log(
            "Feature weights: no denoising, the median hinge angle %.3g rad is below the %.3g of noise to "
            "denoise",
            w.roughness, kNoiseRoughness);
}

FilterResult apply(MeshModel& mm, const RichParameterList& par, vcg::CallBackPos* cb, const MeshLabPluginLogger& logger)
{
    const int kind = par.getEnum("feature_kind");
    if (kind < 0 || kind > 1) throw MLException("feature_kind must be 0 (convex) or 1 (concave).");
    const FeatureWeightsOptions opt = options(par);
    const int norm = static_cast<int>(opt.normalization);

    CMeshO& m = mm.cm;
    progress(cb, 0, "Feature weights: reading the mesh");
    const MeshArrays a = read_mesh_arrays(m);
    progress(cb, 10, "Feature weights: checking the mesh and computing hinge angles");
    // InputError: reported by the plugin
    const FeatureWeights w = compute_feature_weights(
        a.V, a.F, opt, [cb](int pc, const char* what) { progress(cb, 10 + 7 * pc / 10, what); });

    progress(cb, 80, "Feature weights: writing quality and attributes");
    mm.updateDataMask(MeshModel::MM_VERTQUALITY);
    const std::vector<double>& u = kind == 0 ? w.convex : w.concave;
    write_weights(m, a, u, w);
    write_spikes(m, a, w.spikes);
    auto kindHandle = vcg::tri::Allocator<CMeshO>::GetPerMeshAttribute<int>(m, attr::kFeatureKind);
    kindHandle() = kind;

    // Judged at stage 2's default threshold, which the stage does not know otherwise.
    const Tessellation t = judge_tessellation(a.V, a.F, w, opt, RawRegionOptions{}.T);
    FilterResult r = results(w, u, t);
    static const char* const kNormNames[] = {"radians", "robust scale", "typical bending"};
    log_notes(w, opt, t, logger);
    logger.log(
        "Feature weights (%s, %s, scale %.3g = radius %.6g): min %.6g, max %.6g, mean %.6g; "
        "weight 1 = %.6g rad; %d interior and %d border edges; %d vertices without hinge angle",
        kind == 0 ? "convex" : "concave", kNormNames[norm], w.scale_used, w.radius, r["min_weight"].toDouble(),
        r["max_weight"].toDouble(), r["mean_weight"].toDouble(), w.scale, w.interior_edges, w.border_edges,
        w.vertices_without_hinge);
    progress(cb, 100, "Feature weights: done");
    return r;
}

FilterResult results(const FeatureWeights& w, const std::vector<double>& u, const Tessellation& t)
{
    double lo = u.empty() ? 0 : u[0], hi = lo, sum = 0;
    for (double x : u) {
        lo = std::min(lo, x);
        hi = std::max(hi, x);
        sum += x;
    }
    FilterResult r;
    r["min_weight"] = QVariant(lo);
    r["max_weight"] = QVariant(hi);
    r["mean_weight"] = QVariant(u.empty() ? 0 : sum / u.size());
    r["scale"] = QVariant(w.scale);
    r["radius"] = QVariant(w.radius);
    r["scale_used"] = QVariant(w.scale_used);
    r["flat_share"] = QVariant(w.flat_share);
    r["flat_edge_share"] = QVariant(t.flat_edge_share);
    r["spanning_share"] = QVariant(t.spanning_share);
    r["crease_vertex_share"] = QVariant(t.crease_vertex_share);
    r["spanning_area_share"] = QVariant(t.spanning_area_share);
    r["long_face_share"] = QVariant(t.long_face_share);
    r["flat_edge_length_share"] = QVariant(t.flat_edge_length_share);
    r["coarse_tessellation"] = QVariant(t.coarse);
    r["refine_percent"] = QVariant(kCoarseRefinePercent);
    r["noise_level"] = QVariant(w.noise_level);
    r["denoise_iterations_used"] = QVariant(w.denoise_iterations_used);
    r["spike_vertices"] = QVariant(static_cast<int>(w.spikes.size()));
    r["unit_left_out_vertices"] = QVariant(w.unit_left_out);
    r["small_components"] = QVariant(w.small_components);
    r["turned"] = QVariant(w.turned);
    r["volume_ratio"] = QVariant(w.volume_ratio);
    r["cap_share"] = QVariant(w.cap_share);
    r["interior_edges"] = QVariant(w.interior_edges);
    r["border_edges"] = QVariant(w.border_edges);
    r["seam_vertices"] = QVariant(w.seam_vertices);
    r["seam_tolerance"] = QVariant(w.seam_tolerance);
    r["vertices_without_hinge"] = QVariant(w.vertices_without_hinge);
    return r;
}

}  // namespace featreg::stage1
