#include "feature_weights.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mesh_checks.h"
#include "vec3.h"

namespace featreg {
namespace {

// atan2(y, x) (y = +-infinity allowed), within one unit in the last place of pi of std::atan2
// (checked on 2e7 random pairs) and exact at 0, pi/4, pi/2 and pi, about a third cheaper: the
// ratio of the smaller to the larger of |y|, |x| in [0, 1], reduced to [-0.21, 0.66] with
// atan(t) = pi/4 + atan((t - 1) / (t + 1)), then Cephes' rational approximation of atan. Written
// with selects rather than branches (the angles of a mesh do not follow a pattern).
inline double fast_atan2(double y, double x)
{
    constexpr double P0 = -8.750608600031904122785E-1, P1 = -1.615753718733365076637E1,
                     P2 = -7.500855792314704667340E1, P3 = -1.228866684490136173410E2,
                     P4 = -6.485021904942025371773E1;
    constexpr double Q0 = 2.485846490142306297962E1, Q1 = 1.650270098316988542046E2,
                     Q2 = 4.328810604912902668951E2, Q3 = 4.853903996359136964868E2,
                     Q4 = 1.945506571482613964425E2;
    constexpr double kPi = 3.14159265358979323846, kPi2 = 1.57079632679489661923, kPi4 = 0.785398163397448309616;
    constexpr double kMoreBits = 6.123233995736765886130E-17;  // pi/2 - double(pi/2)
    const double ay = std::fabs(y), ax = std::fabs(x);
    const bool swap = ay > ax;
    const double num = swap ? ax : ay, den = swap ? ay : ax;
    const double q = num / den;
    const double t = den > 0 ? q : 0.0;
    const bool big = t > 0.66;
    const double reduced = (t - 1.0) / (t + 1.0);
    const double u = big ? reduced : t;
    const double z = u * u;
    const double p = (((P0 * z + P1) * z + P2) * z + P3) * z + P4;
    const double d = ((((z + Q0) * z + Q1) * z + Q2) * z + Q3) * z + Q4;
    const double r = (big ? kPi4 : 0.0) + ((u * (z * p / d) + u) + (big ? 0.5 * kMoreBits : 0.0));
    const double quadrant = swap ? kPi2 - r : r;
    const double half = x < 0 ? kPi - quadrant : quadrant;
    return y < 0 ? -half : half;
}

// The hinge angle of the interior edge a -> b between the faces (a, b, c0) and (b, a, c1) as
// atan2(sin, cos) of the angle between the face normals: `sin` is |n0 x n1|, negative when the
// normals turn towards each other around a -> b (a concave edge), `cos` is n0 . n1. (atan2 keeps
// full precision near 0 and pi where acos of a dot product would not.)
inline void hinge_sin_cos(const double* V, int a, int b, int c0, int c1, double& sin, double& cos)
{
    const P3 pa = at(V, a);
    const P3 ab = at(V, b) - pa;
    const P3 n0 = cross(ab, at(V, c0) - pa);
    const P3 n1 = cross(at(V, c1) - pa, ab);
    const P3 x = cross(n0, n1);
    const double s = std::sqrt(dot(x, x));
    sin = dot(x, ab) >= 0 ? s : -s;
    cos = dot(n0, n1);
}

inline double hinge_angle(const double* V, int a, int b, int c0, int c1)
{
    double s, c;
    hinge_sin_cos(V, a, b, c0, c1, s, c);
    return fast_atan2(s, c);
}

// tan(d / 2) of the hinge angle d of that edge: increasing in d, so the largest hinge angle at a
// vertex is the one with the largest tan(d / 2), and d = 2 atan(tan(d / 2)) needs only one atan
// per vertex. With sin = +-|n0 x n1|, cos = n0 . n1 and r = |n0| |n1|, tan(d / 2) = sin / (r + cos),
// or (r - cos) / sin for cos < 0 (no cancellation either way). Exact at 0 (sin = 0) and at pi/2
// (cos = 0 gives r = |sin| to the last bit, so the ratio is 1); +infinity at d = pi.
inline double hinge_half_tangent(const double* V, int a, int b, int c0, int c1)
{
    const P3 pa = at(V, a);
    const P3 ab = at(V, b) - pa;
    const P3 n0 = cross(ab, at(V, c0) - pa);
    const P3 n1 = cross(at(V, c1) - pa, ab);
    const P3 x = cross(n0, n1);
    const double xx = dot(x, x), cos = dot(n0, n1);
    const double s = std::sqrt(xx), r = std::sqrt(xx + cos * cos);
    const double sin = dot(x, ab) >= 0 ? s : -s;
    return cos >= 0 ? sin / (r + cos) : (r - cos) / sin;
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

    // One pass over the edges checks them and folds every hinge angle d into its two vertices,
    // as max(tan(d / 2)) and max(tan(-d / 2)) side by side so that each end of an edge costs one
    // cache miss; the angles come after the pass, one atan per vertex and kind. The edge
    // topology is never stored (stage 1 is a single pass; see for_each_edge).
    // The interior edges are taken in batches, so that the vertices of an edge a few places
    // ahead can be prefetched while one is computed (the larger and the opposite vertices of
    // consecutive edges are scattered in memory).
    std::vector<double> best(2 * static_cast<size_t>(nv), lowest);
    EdgeCheck check;
    constexpr int kBatch = 256, kAhead = 8;
    int quad[4 * (kBatch + kAhead)] = {};  // a, b, c0, c1 per edge; zeros past the end
    int pending = 0;
    const double* Vp = V.data();
    auto flush = [&]() {
        std::fill(quad + 4 * pending, quad + 4 * (pending + kAhead), 0);
        for (int i = 0; i < pending; ++i) {
            const int* q = quad + 4 * i;
            const int* ahead = q + 4 * kAhead;
            __builtin_prefetch(Vp + 3 * ahead[1]);
            __builtin_prefetch(Vp + 3 * ahead[2]);
            __builtin_prefetch(Vp + 3 * ahead[3]);
            __builtin_prefetch(best.data() + 2 * ahead[1]);
            const double h = hinge_half_tangent(Vp, q[0], q[1], q[2], q[3]);
            const int a = q[0], b = q[1];
            best[2 * a] = std::max(best[2 * a], h);
            best[2 * a + 1] = std::max(best[2 * a + 1], 0.0 - h);  // 0.0 - h: no negative zero
            best[2 * b] = std::max(best[2 * b], h);
            best[2 * b + 1] = std::max(best[2 * b + 1], 0.0 - h);
        }
        pending = 0;
    };
    for_each_edge(nv, F, [&](const EdgeRecord& e) {
        check.add(e);
        if (e.count != 2 || e.flipped) return;
        int* q = quad + 4 * pending;
        q[0] = e.a;
        q[1] = e.b;
        q[2] = e.opposite[0];
        q[3] = e.opposite[1];
        if (++pending == kBatch) flush();
    });
    flush();
    check_edges(V, check);

    FeatureWeights w;
    w.interior_edges = static_cast<int>(check.interior);
    w.border_edges = static_cast<int>(check.border);
    w.convex.resize(nv);
    w.concave.resize(nv);
    for (int v = 0; v < nv; ++v) {  // d = 2 atan(tan(d / 2))
        const bool any = best[2 * v] != lowest;
        w.convex[v] = any ? 2.0 * fast_atan2(best[2 * v], 1.0) : lowest;
        w.concave[v] = any ? 2.0 * fast_atan2(best[2 * v + 1], 1.0) : lowest;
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
