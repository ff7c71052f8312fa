// Stage 1: feature weights from hinge angles (paper §4.1, Eq. 1).
//
//   d(e)       signed hinge angle of an interior edge e: the angle between the normals of its two
//              faces, in [-pi, pi], positive where the edge is convex, negative where concave;
//   convex(v)  = max_{e incident to v} d(e)           (Eq. 1, first case);
//   concave(v) = -min_{e incident to v} d(e)          (Eq. 1, second case, negated).
//
// Deviations and decisions (README, "Design decisions"):
//  - The concave weight is negated (DESIGN.md point 5) so that for both kinds a larger weight
//    means "more of this feature", and one threshold T and the later stages serve both kinds.
//  - Border edges have one face and no hinge angle; they are skipped. A vertex with no interior
//    edge (an isolated or unreferenced vertex, a corner touched by a single face) gets weight 0,
//    the weight of a flat vertex. Non-manifold edges and inconsistent orientations are refused by
//    check_triangle_mesh.
//  - Normalisation (DESIGN.md point 6): Eq. 1 gives radians, and a hinge angle shrinks with the
//    edge length (about curvature x edge length), so a fixed T in radians means different things
//    on a coarse and a dense mesh. The default divides both kinds by one robust scale, the given
//    percentile of the per-vertex values max(|convex|, |concave|), and clamps to [-1, 1]; the
//    paper's T = 0.4 is then a fraction of the mesh's strong features. Radians remain available.
#pragma once

#include <vector>

#include "mesh_topology.h"

namespace featreg {

enum class WeightNormalization {
    Radians = 0,      // Eq. 1 as printed
    RobustScale = 1,  // divided by a percentile of max(|convex|, |concave|), clamped to [-1, 1]
};

struct FeatureWeightsOptions {
    WeightNormalization normalization = WeightNormalization::RobustScale;
    double percentile = 95.0;  // in (0, 100], used by RobustScale
};

struct FeatureWeights {
    std::vector<double> convex;   // per vertex
    std::vector<double> concave;  // per vertex
    double scale = 1.0;           // weights = radians / scale (then clamped for RobustScale)
    int interior_edges = 0;
    int border_edges = 0;
    int vertices_without_hinge = 0;  // vertices with no interior edge (weight 0)
};

// Signed hinge angle of every edge of `topo` over the triangles F of the vertices V, NaN for
// border edges. Requires a mesh accepted by check_triangle_mesh.
std::vector<double> hinge_angles(const std::vector<double>& V, const std::vector<int>& F,
                                 const EdgeTopology& topo);

// Per-vertex convex and concave feature weights (Eq. 1 with the decisions above) of the mesh
// (V, F). Checks the mesh as check_triangle_mesh does and throws InputError for the same bad
// meshes, and for a percentile outside (0, 100]. One pass over the edges, no stored topology.
FeatureWeights compute_feature_weights(const std::vector<double>& V, const std::vector<int>& F,
                                       const FeatureWeightsOptions& options);

}  // namespace featreg
