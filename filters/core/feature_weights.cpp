#include "feature_weights.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mesh_checks.h"

namespace featreg {
namespace {

struct Vec3 {
    double x, y, z;
};
inline Vec3 sub(const double* a, const double* b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 cross(const Vec3& a, const Vec3& b)
{
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

}  // namespace

std::vector<double> hinge_angles(const std::vector<double>& V, const std::vector<int>& F,
                                 const EdgeTopology& topo)
{
    const int nf = static_cast<int>(F.size() / 3);
    std::vector<Vec3> n(nf);  // unnormalised face normals
    for (int f = 0; f < nf; ++f) {
        const double* p = &V[3 * F[3 * f]];
        n[f] = cross(sub(&V[3 * F[3 * f + 1]], p), sub(&V[3 * F[3 * f + 2]], p));
    }
    const int ne = topo.num_edges();
    std::vector<double> d(ne, std::numeric_limits<double>::quiet_NaN());
    for (int e = 0; e < ne; ++e) {
        if (topo.edge_face_count[e] != 2) continue;
        const int f0 = topo.edge_faces[2 * e], f1 = topo.edge_faces[2 * e + 1];
        // Direction a -> b in which f0 walks the edge.
        int a = topo.edge_vertices[2 * e], b = topo.edge_vertices[2 * e + 1];
        const int* c = &F[3 * f0];
        const bool forward = (c[0] == a && c[1] == b) || (c[1] == a && c[2] == b) || (c[2] == a && c[0] == b);
        if (!forward) std::swap(a, b);
        const Vec3 x = cross(n[f0], n[f1]);
        // atan2 keeps full precision near 0 and pi where acos of a dot product would not; the
        // angle is positive when the normals turn away from each other around a -> b (convex).
        const double s = std::sqrt(dot(x, x)), cth = dot(n[f0], n[f1]);
        const double angle = std::atan2(s, cth);
        d[e] = dot(x, sub(&V[3 * b], &V[3 * a])) >= 0 ? angle : -angle;
    }
    return d;
}

FeatureWeights compute_feature_weights(const std::vector<double>& V, const std::vector<int>& F,
                                       const EdgeTopology& topo, const FeatureWeightsOptions& options)
{
    if (!(options.percentile > 0.0 && options.percentile <= 100.0))
        throw InputError("The percentile of the robust scale must be in (0, 100]; got " +
                         std::to_string(options.percentile) + ".");
    const int nv = static_cast<int>(V.size() / 3);
    const std::vector<double> d = hinge_angles(V, F, topo);
    const double lowest = -std::numeric_limits<double>::infinity();

    FeatureWeights w;
    w.convex.assign(nv, lowest);
    w.concave.assign(nv, lowest);
    const int ne = topo.num_edges();
    for (int e = 0; e < ne; ++e) {
        if (std::isnan(d[e])) {
            ++w.border_edges;
            continue;
        }
        ++w.interior_edges;
        for (int k = 0; k < 2; ++k) {
            const int v = topo.edge_vertices[2 * e + k];
            w.convex[v] = std::max(w.convex[v], d[e]);
            w.concave[v] = std::max(w.concave[v], 0.0 - d[e]);  // 0.0 - d: no negative zero
        }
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
