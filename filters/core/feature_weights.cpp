#include "feature_weights.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mesh_checks.h"
#include "vec3.h"

namespace featreg {
namespace {


// Signed hinge angle of the interior edge a -> b between the faces (a, b, c0) and (b, a, c1).
// atan2 keeps full precision near 0 and pi where acos of a dot product would not; the angle is
// positive when the normals turn away from each other around a -> b (a convex edge).
inline double hinge_angle(const double* V, int a, int b, int c0, int c1)
{
    const P3 pa = at(V, a);
    const P3 ab = at(V, b) - pa;
    const P3 n0 = cross(ab, at(V, c0) - pa);
    const P3 n1 = cross(at(V, c1) - pa, ab);
    const P3 x = cross(n0, n1);
    const double angle = std::atan2(std::sqrt(dot(x, x)), dot(n0, n1));
    return dot(x, ab) >= 0 ? angle : -angle;
}

}  // namespace

std::vector<double> hinge_angles(const std::vector<double>& V, const std::vector<int>&,
                                 const EdgeTopology& topo)
{
    const int ne = topo.num_edges();
    std::vector<double> d(ne, std::numeric_limits<double>::quiet_NaN());
    for (int e = 0; e < ne; ++e)
        if (topo.edge_face_count[e] == 2 && !topo.edge_flipped[e])
            d[e] = hinge_angle(V.data(), topo.edge_vertices[2 * e], topo.edge_vertices[2 * e + 1],
                               topo.edge_opposite[2 * e], topo.edge_opposite[2 * e + 1]);
    return d;
}

FeatureWeights compute_feature_weights(const std::vector<double>& V, const std::vector<int>& F,
                                       const FeatureWeightsOptions& options)
{
    if (!(options.percentile > 0.0 && options.percentile <= 100.0))
        throw InputError("The percentile of the robust scale must be in (0, 100]; got " +
                         std::to_string(options.percentile) + ".");
    check_vertices_and_faces(V, F);
    const int nv = static_cast<int>(V.size() / 3);
    const double lowest = -std::numeric_limits<double>::infinity();

    // One pass over the edges checks them and folds every hinge angle into its two vertices:
    // max(d) and max(-d) side by side, so that each end of an edge costs one cache miss. The
    // edge topology is never stored (stage 1 is a single pass; see for_each_edge).
    std::vector<double> best(2 * static_cast<size_t>(nv), lowest);
    EdgeCheck check;
    for_each_edge(nv, F, [&](const EdgeRecord& e) {
        check.add(e);
        if (e.count != 2 || e.flipped) return;
        const double d = hinge_angle(V.data(), e.a, e.b, e.opposite[0], e.opposite[1]);
        best[2 * e.a] = std::max(best[2 * e.a], d);
        best[2 * e.a + 1] = std::max(best[2 * e.a + 1], 0.0 - d);  // 0.0 - d: no negative zero
        best[2 * e.b] = std::max(best[2 * e.b], d);
        best[2 * e.b + 1] = std::max(best[2 * e.b + 1], 0.0 - d);
    });
    check_edges(V, check);

    FeatureWeights w;
    w.interior_edges = static_cast<int>(check.interior);
    w.border_edges = static_cast<int>(check.border);
    w.convex.resize(nv);
    w.concave.resize(nv);
    for (int v = 0; v < nv; ++v) {
        w.convex[v] = best[2 * v];
        w.concave[v] = best[2 * v + 1];
    }
    std::vector<double> mag;  // max(|convex|, |concave|) of the vertices that have a hinge angle
    mag.reserve(nv);
    for (int v = 0; v < nv; ++v) {
        if (w.convex[v] == lowest) {
            w.convex[v] = w.concave[v] = 0.0;
            ++w.vertices_without_hinge;
        } else {
            mag.push_back(std::max(std::abs(w.convex[v]), std::abs(w.concave[v])));
        }
    }

    if (options.normalization == WeightNormalization::RobustScale && !mag.empty()) {
        // Nearest-rank percentile: invariant under vertex reordering.
        const size_t k = std::min(mag.size() - 1,
                                  static_cast<size_t>(std::ceil(options.percentile / 100.0 * mag.size())) - 1);
        std::nth_element(mag.begin(), mag.begin() + static_cast<long>(k), mag.end());
        const double s = mag[k];
        // A flat mesh (every hinge angle 0) has no feature scale: keep radians (all zeros anyway).
        w.scale = s > 0 ? s : 1.0;
        for (int v = 0; v < nv; ++v) {
            w.convex[v] = std::clamp(w.convex[v] / w.scale, -1.0, 1.0);
            w.concave[v] = std::clamp(w.concave[v] / w.scale, -1.0, 1.0);
        }
    }
    return w;
}

}  // namespace featreg
