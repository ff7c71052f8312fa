// Glue of the all-stages filter: stages 1-4 (filters/core/feature_weights.h, raw_regions.h,
// smooth_regions.h, feature_curves.h) for convex and concave features in one filter, with the
// parameters of the paper's Table 2 as presets. It computes exactly what the chain of the four
// stage filters computes for each kind (stage 1 with that kind, then stages 2, 3 and 4 with the
// same parameters): the regions passed from stage to stage are the connected parts of the previous
// stage's selection, as when the stages chain through the vertex selection, and the feature
// weights are read at the precision of vertex quality. Only the outputs differ: one attribute per
// kind, vertex colours as in the paper's Fig. 8 and the layers of both kinds.
#include <common/mlexception.h>
#include <vcg/complex/allocate.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <future>
#include <optional>
#include <string>
#include <type_traits>

#include "../core/components.h"
#include "../core/mesh_checks.h"
#include "../core/mesh_geometry.h"
#include "../core/spikes.h"
#include "stages.h"

namespace featreg::all_stages {
namespace {

// One row of Table 2. The order is the order of the "preset" choice; kCustom follows the rows.
struct Preset {
    const char* name;
    double T, lambda1, lambda2, nu, dt, alpha, omega;
};
constexpr std::array<Preset, 4> kPresets = {{
    {"Buddha head", 0.4, 1.0, 1.0, 2.0, 0.1, 0.2, 0.9},
    {"Venus", 0.6, 1.0, 1.0, 4.5, 0.1, 0.25, 0.9},
    {"Female", 0.4, 1.0, 1.0, 2.0, 0.1, 0.15, 0.9},
    {"Male", 0.4, 1.0, 1.0, 2.0, 0.1, 0.15, 0.9},
}};
constexpr int kCustom = static_cast<int>(kPresets.size());

enum Kinds { kBoth = 0, kConvexOnly = 1, kConcaveOnly = 2 };

// A Table 2 value that the user set differs from both the field's default and the preset's value:
// the preset would silently override the user's choice, so this is refused.
void check_not_overridden(const char* name, double given, double field_default, double preset_value,
                          const Preset& preset)
{
    auto same = [](double x, double y) { return std::abs(x - y) <= 1e-6 * std::max(1.0, std::abs(y)); };
    if (same(given, field_default) || same(given, preset_value)) return;
    throw MLException(QString("The preset \"%1\" sets %2 = %3, but %2 = %4 was given. Choose the preset "
                              "\"Custom\" (preset=%5 in pymeshlab) to use your own values, or leave %2 "
                              "at its default.")
                          .arg(preset.name)
                          .arg(name)
                          .arg(preset_value)
                          .arg(given)
                          .arg(kCustom));
}

// The vertex graph of stage 2 from an edge topology that is already built.
VertexGraph vertex_graph(int nv, const EdgeTopology& topo)
{
    VertexGraph g;
    g.adjacency = build_vertex_adjacency(nv, topo);
    g.border.assign(nv, 0);
    for (size_t e = 0; e < topo.edge_face_count.size(); ++e)
        if (topo.edge_face_count[e] == 1)
            g.border[topo.edge_vertices[2 * e]] = g.border[topo.edge_vertices[2 * e + 1]] = 1;
    return g;
}

double seconds_since(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// What only stages 2 and 3 read: the vertex graph (stage 2, the numbering of the raw and smooth
// regions, and with the edge topology stage 3's vertex rings, rather than a table of the faces'
// corners, which took 64 MiB more at 2.4M vertices). Each kind calls release() once past its
// stage 3 (or when it stops earlier), and the last one frees it, so that stage 4 of both kinds
// runs without it (with it and the table, at 2.4M vertices, stage 4 was the filter's peak memory,
// 130 MiB higher).
class Stage23Arrays
{
public:
    Stage23Arrays(VertexGraph graph, int kinds) : graph_(std::move(graph)), users_(kinds) {}
    const VertexGraph& graph() const { return graph_; }
    void release()
    {
        if (users_.fetch_sub(1, std::memory_order_acq_rel) != 1) return;
        std::vector<int>().swap(graph_.adjacency.offsets);
        std::vector<int>().swap(graph_.adjacency.adj);
        std::vector<std::uint8_t>().swap(graph_.border);
    }

private:
    VertexGraph graph_;
    std::atomic<int> users_;
};

// What stages 2-4 share for both kinds: the mesh, the faces they run on (stage3::outward_faces),
// their topology and the options.
struct Stages {
    const MeshArrays& a;
    const std::vector<int>& F;  // a.F, or a.F turned (the cut mesh then turns back)
    const EdgeTopology& topo;
    Stage23Arrays& stage23;
    const std::vector<double>& areas;  // vertex areas, the weights that number the regions
    double mean_edge;                  // mean_edge_length(a.V, topo), the unit of stages 3 and 4
    const RawRegionOptions& o2;
    const SmoothRegionOptions& o3;
    const FeatureCurveOptions& o4;
    bool cut_mesh;  // also cut the mesh along the smooth contour (stage 3's cut_mesh)
};

// Stages 2-4 of one kind; the log lines are kept for the caller to write.
struct KindResult {
    std::vector<int> raw_id, smooth_id, curve_id;  // per vertex, -1 outside
    std::vector<ContourLoop> loops;                // the smooth regions' boundaries
    std::vector<FeatureCurve> curves;              // the feature curves
    std::optional<CutMesh> cut;
    int raw_regions = 0, regions = 0, junctions = 0;
    double energy_before = 0, energy_after = 0;
    double seconds_raw = 0, seconds_smooth = 0, seconds_curves = 0;
    // What the filters of stages 2, 3 and 4 return (empty for a stage that did not run).
    FilterResult raw_stats, smooth_stats, curve_stats;
    std::vector<std::string> log;
};

// run_kind without the id arrays of the stages that did not run.
KindResult run_stages(const Stages& s, int kind, const std::vector<double>& weights, const Progress& report)
{
    const int nv = static_cast<int>(s.a.vertex.size());
    auto part = [&report](double from, double to) -> Progress {
        if (!report) return {};
        return [&report, from, to](int pc, const char* what) {
            report(static_cast<int>(from + (to - from) * pc / 100.0), what);
        };
    };
    KindResult r;
    // The graph goes once this kind is past its stage 3, however it ends.
    struct Release {
        Stage23Arrays& arrays;
        bool done = false;
        void operator()()
        {
            if (!done) arrays.release();
            done = true;
        }
        ~Release() { (*this)(); }
    } release{s.stage23};
    const VertexGraph& graph = s.stage23.graph();
    // The weights as vertex quality holds them (where Scalarm is double, the weights themselves).
    std::vector<double> rounded;
    if constexpr (!std::is_same_v<Scalarm, double>) {
        rounded.resize(nv);
        for (int i = 0; i < nv; ++i) rounded[i] = static_cast<Scalarm>(weights[i]);
    }
    const std::vector<double>& u0 = std::is_same_v<Scalarm, double> ? weights : rounded;
    const auto [lo, hi] = std::minmax_element(u0.begin(), u0.end());
    if (*lo == *hi) {
        r.log.push_back("every weight is " + std::to_string(*lo) + ", so there is no feature of this kind.");
        return r;
    }
    // Each stage's arrays go once the next stage's input is made: while both kinds run side by
    // side, a kind holds one stage's working arrays at a time (its stage 3 nothing of its stage 2).
    // (At 2.4M vertices the filter's peak after stage 1 is not stage 3 of both kinds at once: run
    // one after the other, they left it as it was; docs/benchmarks.md.)
    auto t0 = std::chrono::steady_clock::now();
    {
        // Stage 3's input is stage 2's own regions: they are the components of its selection,
        // numbered by decreasing area (compute_raw_regions), which is how the stage 3 filter
        // numbers the selection it reads, so they need no second numbering here.
        RawRegions raw = compute_raw_regions(s.a.V, s.F, graph, u0, s.o2, part(0, 30), &s.areas);
        r.raw_stats = stage2::results(raw);
        r.raw_id = std::move(raw.region);
        r.raw_regions = raw.regions;
        r.seconds_raw = seconds_since(t0);
        if (!raw.converged)
            r.log.push_back("the level set did NOT converge in " + std::to_string(raw.iterations) +
                            " iterations (raise the iteration cap).");
        if (r.raw_regions == 0) {
            r.log.push_back("no raw region (" + std::to_string(raw.candidates) +
                            " vertices have a weight above T = " + std::to_string(s.o2.T) + ").");
            return r;
        }
    }

    std::vector<int> regions;  // stage 4's input
    t0 = std::chrono::steady_clock::now();
    {
        SmoothRegions smooth = compute_smooth_regions(s.a.V, s.F, s.topo, r.raw_id, s.o3, part(30, 75),
                                                      &graph.adjacency, &s.areas, s.mean_edge);
        r.smooth_stats = stage3::results(smooth);
        if (s.cut_mesh) {
            r.cut = cut_mesh_along_contour(s.a.V, s.F, s.topo, smooth.region, smooth.loops);
            if (&s.F != &s.a.F) r.cut->F = turned_faces(std::move(r.cut->F));  // as the source mesh's faces
        }
        r.energy_before = smooth.energy_before;
        r.energy_after = smooth.energy_after;
        std::vector<std::uint8_t> selected(nv);
        for (int i = 0; i < nv; ++i) selected[i] = smooth.region[i] >= 0;
        regions = label_components_by_weight(graph.adjacency, selected, s.areas, r.regions);
        r.smooth_id = std::move(smooth.region);
        r.loops = std::move(smooth.loops);
        r.seconds_smooth = seconds_since(t0);
    }
    release();

    t0 = std::chrono::steady_clock::now();
    if (r.regions > 0) {
        FeatureCurves fc =
            compute_feature_curves(s.a.V, s.F, s.topo, regions, u0, s.o4, part(75, 100), &s.areas, s.mean_edge);
        r.curve_stats = stage4::results(fc, r.regions, kind);
        r.junctions = fc.junctions;
        r.curve_id = std::move(fc.curve);
        r.curves = std::move(fc.curves);
    }
    r.seconds_curves = seconds_since(t0);
    return r;
}

// Stages 2, 3 and 4 on the weights of one kind, as the stage filters chain them: the weights at
// the precision of vertex quality, and each stage's regions = the connected parts of the
// previous stage's selection. Progress goes to `report` (0-100 over the three stages).
KindResult run_kind(const Stages& s, int kind, const std::vector<double>& weights, const Progress& report)
{
    KindResult r = run_stages(s, kind, weights, report);
    for (std::vector<int>* ids : {&r.raw_id, &r.smooth_id, &r.curve_id})
        if (ids->empty()) ids->assign(s.a.vertex.size(), -1);
    return r;
}

}  // namespace

QString info()
{
    // Kept short: MeshLab's filter dialog grows with this text, and the Apply button must stay on
    // a 1200-pixel screen (the README has the details).
    return "Stages 1-4 (paper §4-6) for <b>convex</b> and <b>concave</b> features with one parameter set, as the "
           "four stage filters one after the other. <b>Preset</b>: a row of Table 2, or Custom for the values below."
           "<br>Writes vertex <b>colour</b> (Fig. 8: red convex, blue concave, purple both), <b>selection</b> (the "
           "smooth regions), <b>quality</b> (the first kind's weight), attributes <i>featreg_&lt;kind&gt;_*</i> "
           "and per kind a boundary and a ridge or ravine layer; the source mesh stays current. The README has the "
           "rest.";
}

RichParameterList parameters()
{
    RichParameterList p;
    QStringList presets;
    for (const Preset& r : kPresets) presets << QString("%1 (Table 2)").arg(r.name);
    presets << "Custom (the values below)";
    p.addParam(RichEnum("preset", kCustom, presets, "Preset (Table 2)",
                        "A row of the paper's Table 2 sets T, lambda1, lambda2, nu, dt, alpha and omega "
                        "(Buddha head: the paper's defaults, also the defaults of the fields below; Venus: "
                        "higher T and nu, only the strongest features of a detailed surface; Female and "
                        "Male: smaller alpha, boundaries closer to the raw regions). Custom (default) uses "
                        "the values below."));
    p.addParam(RichEnum("feature_kinds", kBoth,
                        {"Convex and concave", "Convex only (ridges)", "Concave only (ravines)"}, "Feature kinds",
                        "Which kinds of features to extract."));
    for (const RichParameter& r : stage1::parameters())
        if (r.name() != "feature_kind") p.addParam(r);
    p.join(stage2::parameters());
    p.join(stage3::parameters());
    p.join(stage4::parameters());
    return p;
}

namespace {

const char* const kKindName[2] = {"convex", "concave"};

// The options of the four stages from the parameters, with the preset's Table 2 row applied, and
// the kinds to run (0 convex, 1 concave). Every value is checked here, before any work: a kind
// without regions would never reach the checks of stages 3 and 4.
struct AllOptions {
    FeatureWeightsOptions o1;
    RawRegionOptions o2;
    SmoothRegionOptions o3;
    FeatureCurveOptions o4;
    int preset = kCustom;
    std::vector<int> run;
};

AllOptions read_options(const RichParameterList& par)
{
    AllOptions o;
    o.preset = par.getEnum("preset");
    const int kinds = par.getEnum("feature_kinds");
    if (o.preset < 0 || o.preset > kCustom)
        throw MLException(QString("preset must be 0-%1 (Buddha head, Venus, Female, Male, Custom).").arg(kCustom));
    if (kinds < 0 || kinds > 2)
        throw MLException("feature_kinds must be 0 (convex and concave), 1 (convex only) or 2 (concave only).");
    o.o1 = stage1::options(par);
    o.o2 = stage2::options(par);
    o.o3 = stage3::options(par);
    o.o4 = stage4::options(par);
    if (o.preset != kCustom) {
        const Preset& row = kPresets[o.preset];
        const RawRegionOptions d2;
        const SmoothRegionOptions d3;
        const FeatureCurveOptions d4;
        check_not_overridden("threshold", o.o2.T, d2.T, row.T, row);
        check_not_overridden("lambda1", o.o2.lambda1, d2.lambda1, row.lambda1, row);
        check_not_overridden("lambda2", o.o2.lambda2, d2.lambda2, row.lambda2, row);
        check_not_overridden("nu", o.o2.nu, d2.nu, row.nu, row);
        check_not_overridden("dt", o.o2.dt, d2.dt, row.dt, row);
        check_not_overridden("alpha", o.o3.alpha, d3.alpha, row.alpha, row);
        check_not_overridden("omega", o.o4.omega, d4.omega, row.omega, row);
        o.o2.T = row.T;
        o.o2.lambda1 = row.lambda1;
        o.o2.lambda2 = row.lambda2;
        o.o2.nu = row.nu;
        o.o2.dt = row.dt;
        o.o3.alpha = row.alpha;
        o.o4.omega = row.omega;
    }
    check_smooth_region_options(o.o3);
    check_feature_curve_options(o.o4);
    if (kinds != kConcaveOnly) o.run.push_back(0);
    if (kinds != kConvexOnly) o.run.push_back(1);
    return o;
}

// Stage 1 (which checks the mesh, InputError), then the edge topology that stages 2-4 share. The
// topology is built after stage 1 rather than beside it: at 662K vertices the two side by side
// raised the filter's peak memory by 85 MB (a third of the mesh's own), for a few percent of
// its time.
// The share of the filter's progress (percent) that stage 1 and the topology take: about half of
// its time, both kinds, at 250K-1M vertices (stage 1 0.43-0.50x discrete curvature, the filter
// 0.83-0.90x, benchmarks/bench_stages.py); stages 2-4 the rest.
constexpr int kStage1Progress = 45;

struct Weighted {
    FeatureWeights w;
    std::vector<int> outward;  // a.F turned, where the faces point inward; else empty
    EdgeTopology topo;         // of the faces stages 2-4 run on
    double seconds = 0;        // stage 1 and the topology
    const std::vector<int>& faces(const MeshArrays& a) const { return outward.empty() ? a.F : outward; }
};

Weighted weights_and_topology(const MeshArrays& a, const FeatureWeightsOptions& o1, vcg::CallBackPos* cb)
{
    const auto t0 = std::chrono::steady_clock::now();
    Weighted out;
    out.w = compute_feature_weights(a.V, a.F, o1,
                                    [cb](int pc, const char* what) { progress(cb, kStage1Progress * pc / 100, what); });
    // Stages 2-4 walk the regions' boundaries in the direction of the faces: they run on the
    // faces turned outward where they point inward (stage3::outward_faces), judged from stage 1's
    // enclosure whatever its orientation.
    out.outward = stage3::outward_faces(a, points_inward(Enclosure{out.w.volume_ratio, out.w.cap_share}));
    out.topo = checked_edge_topology(a.V, out.faces(a));  // checked by stage 1
    out.seconds = seconds_since(t0);
    return out;
}

// Stages 2-4 of the kinds in `run`. The kinds are independent: with both, the concave one runs in
// a second thread (without progress reports, which MeshLab only accepts from its own thread)
// while this thread runs the convex one. Each writes only its own KindResult.
std::array<KindResult, 2> run_kinds(const Stages& stages, const FeatureWeights& w, const std::vector<int>& run,
                                    vcg::CallBackPos* cb)
{
    auto report = [cb](double from, double to) {
        return [cb, from, to](int pc, const char* what) {
            progress(cb, static_cast<int>(from + (to - from) * pc / 100.0), what);
        };
    };
    std::array<KindResult, 2> result;
    if (run.size() == 2) {
        auto concave = std::async(std::launch::async, [&] { return run_kind(stages, 1, w.concave, Progress{}); });
        try {
            result[0] = run_kind(stages, 0, w.convex, report(kStage1Progress, 98));
        } catch (...) {
            concave.wait();  // never leave the worker running on the arrays of this frame
            throw;
        }
        result[1] = concave.get();
    } else {
        for (const int kind : run)
            result[kind] = run_kind(stages, kind, kind == 0 ? w.convex : w.concave, report(kStage1Progress, 98));
    }
    return result;
}

// One kind's attributes on the mesh, its layers and its returned values (`kinds`: how many ran,
// to share stage 1's time).
void write_kind(MeshDocument& md, MeshModel& mm, const MeshArrays& a, const FeatureWeights& w, const Tessellation& tess,
                double seconds1, int kind, int kinds, const KindResult& r, const std::vector<double>& normals,
                const MeshLabPluginLogger& logger, FilterResult& out)
{
    CMeshO& m = mm.cm;
    const char* name = kKindName[kind];
    const std::vector<double>& u = kind == 0 ? w.convex : w.concave;
    for (const std::string& line : r.log) logger.log("Feature regions (%s): %s", name, line.c_str());
    write_vertex_attribute(m, a, kind == 0 ? attr::kConvexRawRegion : attr::kConcaveRawRegion, r.raw_id);
    write_vertex_attribute(m, a, kind == 0 ? attr::kConvexRegion : attr::kConcaveRegion, r.smooth_id);
    write_vertex_attribute(m, a, kind == 0 ? attr::kConvexCurve : attr::kConcaveCurve, r.curve_id);
    if (r.cut)
        add_cut_layer(md, layer_label(mm, QString(name) + " regions (cut)"), a, *r.cut, u, attr::kSmoothRegion,
                      palette::kRegion[kind]);
    add_polyline_layer(md, layer_label(mm, QString(name) + " boundaries"), stage3::loop_polylines(a, r.loops, normals),
                       attr::kRegion, palette::kBoundary[kind]);
    add_polyline_layer(md, layer_label(mm, kind == 0 ? "ridges" : "ravines"),
                       stage4::curve_polylines(r.curves, normals), attr::kCurve, palette::kCurve[kind]);
    logger.log("Feature regions (%s): %d raw regions -> %d smooth regions (%zu boundaries, J %.6g -> %.6g), %d %s",
               name, r.raw_regions, r.regions, r.loops.size(), r.energy_before, r.energy_after,
               static_cast<int>(r.curves.size()), kind == 0 ? "ridges" : "ravines");
    const std::string prefix = std::string(name) + "_";
    out[prefix + "raw_regions"] = QVariant(r.raw_regions);
    out[prefix + "regions"] = QVariant(r.regions);
    out[prefix + "loops"] = QVariant(static_cast<int>(r.loops.size()));
    out[prefix + "curves"] = QVariant(static_cast<int>(r.curves.size()));
    out[prefix + "junctions"] = QVariant(r.junctions);
    out[prefix + "energy_before"] = QVariant(r.energy_before);
    out[prefix + "energy_after"] = QVariant(r.energy_after);
    // Everything each stage filter would have returned, as "<kind>.<stage>.<value>", and the
    // seconds of each stage for this kind (stage 1 is computed once for both kinds: each gets its
    // share, so that the kinds' seconds add up to the stage's).
    const std::pair<const char*, FilterResult> stats[] = {{"weights", stage1::results(w, u, tess)},
                                                          {"raw_regions", r.raw_stats},
                                                          {"smooth_regions", r.smooth_stats},
                                                          {"curves", r.curve_stats}};
    for (const auto& [stage, values] : stats)
        for (const auto& [key, value] : values) out[std::string(name) + "." + stage + "." + key] = value;
    out[std::string(name) + ".seconds.weights"] = QVariant(seconds1 / static_cast<double>(kinds));
    out[std::string(name) + ".seconds.raw_regions"] = QVariant(r.seconds_raw);
    out[std::string(name) + ".seconds.smooth_regions"] = QVariant(r.seconds_smooth);
    out[std::string(name) + ".seconds.curves"] = QVariant(r.seconds_curves);
}

// The source mesh as stage 1 of the first kind leaves it (quality, the weight attributes, the kind
// marker), so that a single stage filter afterwards works on this kind, plus the Fig. 8 colours
// and the selection of both kinds' regions.
void write_mesh(MeshModel& mm, const MeshArrays& a, const FeatureWeights& w, const std::vector<int>& run,
                const std::array<KindResult, 2>& result)
{
    CMeshO& m = mm.cm;
    const size_t nv = a.vertex.size();
    mm.updateDataMask(MeshModel::MM_VERTQUALITY | MeshModel::MM_VERTCOLOR);
    write_vertex_quality(m, a, run[0] == 0 ? w.convex : w.concave);
    write_vertex_attribute(m, a, attr::kConvexWeight, w.convex);
    write_vertex_attribute(m, a, attr::kConcaveWeight, w.concave);
    vcg::tri::Allocator<CMeshO>::GetPerMeshAttribute<int>(m, attr::kFeatureKind)() = run[0];
    write_spikes(m, a, w.spikes);
    auto in = [&](int kind, size_t i) {
        return std::find(run.begin(), run.end(), kind) != run.end() && result[kind].smooth_id[i] >= 0;
    };
    std::vector<std::uint8_t> union_selection(nv, 0);
    for (size_t i = 0; i < nv; ++i) {
        const bool cx = in(0, i), cc = in(1, i);
        m.vert[a.vertex[i]].C() = cx && cc ? palette::kBoth
                                  : cx     ? palette::kRegion[0]
                                  : cc     ? palette::kRegion[1]
                                           : palette::kSurface;
        union_selection[i] = cx || cc;
    }
    write_vertex_and_face_selection(m, a, union_selection);
}

}  // namespace

FilterResult apply(MeshDocument& md, MeshModel& mm, const RichParameterList& par, vcg::CallBackPos* cb,
                   const MeshLabPluginLogger& logger)
{
    const AllOptions o = read_options(par);
    progress(cb, 0, "Feature regions: reading and checking the mesh");
    MeshArrays a = read_mesh_arrays(mm.cm);
    Weighted weighted = weights_and_topology(a, o.o1, cb);
    const Tessellation tess = judge_tessellation(a.V, a.F, weighted.w, o.o1, o.o2.T);
    // Stages 2-4 on the positions stage 1 measured, its spikes on the surface of their neighbours,
    // as the stage filters take them (place_spikes_on_surface).
    if (!weighted.w.spikes.empty())
        a.V = with_spikes_on_surface(a.V, weighted.topo.edge_vertices.data(), weighted.topo.edge_vertices.size() / 2,
                                     weighted.w.spikes);
    stage1::log_notes(weighted.w, o.o1, tess, logger);
    logger.log("Feature regions: preset %s; T %g, lambda1 %g, lambda2 %g, nu %g, dt %g, alpha %g, omega %g",
               o.preset == kCustom ? "Custom" : kPresets[o.preset].name, o.o2.T, o.o2.lambda1, o.o2.lambda2, o.o2.nu,
               o.o2.dt, o.o3.alpha, o.o4.omega);

    std::array<KindResult, 2> result;
    {
        // What only stages 2-4 use goes before the layers and attributes are written (the peak
        // memory of a large mesh is in stages 2-4).
        // (The areas are built after the graph, not beside it on a second thread: that saved 1 ms
        // at 35K vertices but raised the peak memory at 662K by 3-6%, from that thread's own heap.)
        EdgeTopology topo = std::move(weighted.topo);
        const int nv = static_cast<int>(a.vertex.size());
        const std::vector<int>& F = weighted.faces(a);
        Stage23Arrays stage23(vertex_graph(nv, topo), static_cast<int>(o.run.size()));
        // Stages 2-4 read the edges' vertices and faces only: the face counts (read into the
        // graph's border) and the orientation flags, which stage 1 checked, go (14 MB at 2.4M
        // vertices).
        std::vector<std::uint8_t>().swap(topo.edge_face_count);
        std::vector<std::uint8_t>().swap(topo.edge_flipped);
        const std::vector<double> areas = vertex_areas(a.V, a.F);
        const Stages stages{
            a, F, topo, stage23, areas, mean_edge_length(a.V, topo), o.o2, o.o3, o.o4, stage3::cut_mesh(par)};
        result = run_kinds(stages, weighted.w, o.run, cb);
    }

    const std::vector<double> normals = vertex_normals(a.V, a.F);  // for the layers' points
    FilterResult out;
    double time_raw = 0, time_smooth = 0, time_curves = 0;
    for (const int kind : o.run) {
        const KindResult& r = result[kind];
        write_kind(md, mm, a, weighted.w, tess, weighted.seconds, kind, static_cast<int>(o.run.size()), r, normals,
                   logger, out);
        time_raw += r.seconds_raw;
        time_smooth += r.seconds_smooth;
        time_curves += r.seconds_curves;
    }
    progress(cb, 99, "Feature regions: writing colours, selection and attributes");
    write_mesh(mm, a, weighted.w, o.run, result);

    out["threshold"] = QVariant(o.o2.T);
    out["lambda1"] = QVariant(o.o2.lambda1);
    out["lambda2"] = QVariant(o.o2.lambda2);
    out["nu"] = QVariant(o.o2.nu);
    out["dt"] = QVariant(o.o2.dt);
    out["alpha"] = QVariant(o.o3.alpha);
    out["omega"] = QVariant(o.o4.omega);
    out["seconds_weights"] = QVariant(weighted.seconds);
    out["seconds_raw_regions"] = QVariant(time_raw);
    out["seconds_smooth_regions"] = QVariant(time_smooth);
    out["seconds_curves"] = QVariant(time_curves);
    logger.log("Feature regions: %.3f s (weights %.3f, raw regions %.3f, smooth regions %.3f, curves %.3f)",
               weighted.seconds + time_raw + time_smooth + time_curves, weighted.seconds, time_raw, time_smooth,
               time_curves);
    progress(cb, 100, "Feature regions: done");
    return out;
}

}  // namespace featreg::all_stages
