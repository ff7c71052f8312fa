// Stage 1: feature weights from hinge angles (paper §4.1, Eq. 1), at a geometric scale.
//
//   d(e)       signed hinge angle of an interior edge e: the angle between the normals of its two
//              faces, in [-pi, pi], positive where the edge is convex, negative where concave;
//   scale 0:   convex(v)  = max_{e incident to v} d(e)    (Eq. 1, first case, exactly as printed);
//              concave(v) = -min_{e incident to v} d(e)   (Eq. 1, second case, negated);
//   scale s>0: b(v) = the signed bending across the ball of radius r = s mean edge lengths (or the
//              given radius, in the mesh's units) around v (bending_at_scale.h: the hinge angles integrated along the
//              edges with a smooth kernel, divided by the kernel's diameter, so that a crease through v gives its full
//              angle), the trace of the curvature tensor T(v) over the same ball, whose positive and negative
//              eigenvalues sum to P(v) and N(v) (P - N = b); convex(v) = max(b(v), P(v) - f, 0), concave(v) =
//              max(-b(v), N(v) - f, 0), f the floor of the opposite parts (kOppositeNoiseFactor, kTypicalFactor): where
//              a concave crease meets convex ones within the ball, b cancels them and T keeps both.
//
// Deviation from the paper: Eq. 1 reads one edge, so on a scan its weights are the noise (a normal
// displacement of 0.1 edge lengths already gives hinge angles of 0.3 rad) and they follow the
// triangulation (long thin triangles have large hinge angles on a smooth surface). The default is
// scale 2.5 (docs/robust_weights.md measures the choice), where noise averages out and a crease
// keeps its angle. Scale 0 is Eq. 1.
//
// Denoising (denoise_iterations, automatic by default): at scale s > 0 on a mesh that is not a
// noise-free CAD mesh, the bending is measured on a copy denoised by bilateral normal filtering
// and vertex updating (normal_filtering.h), with the radius and the noise level (roughness) of the
// mesh as given. Automatic (kAutoDenoise), by the mesh's normal noise level (normal_noise_level,
// measured where the roughness is at least kNoiseRoughness), in mean edge lengths:
// kAutoDenoiseIterations from kAutoDenoiseLevel on, where the ball alone no longer averages the
// noise out below the bending of smooth features; else none.
// docs/robust_weights.md#denoising-before-the-ball measures what it gains on noisy scans and
// costs on noisy CAD parts.
//
// Spikes (ignore_spikes, on by default): at scale s > 0 on a mesh without exactly flat edges, single
// vertices that stand out of the surface around them, as a scan's outliers do, are measured as if
// they lay on the plane of their two rings (spikes.h): on a copy, before the denoising, and only
// where there are some. The mesh's own positions are not changed.
//
// Noise-free CAD meshes (eq1_on_clean_cad, on by default): when at least kFlatShare of the vertices
// lie inside exactly flat faces (every hinge angle of their edges below kFlatAngle: a CAD model as
// modelled or remeshed, which no scan or sculpt has: their noise and curvature bend every edge),
// the weights are Eq. 1 whatever the scale. There is no noise to average out there, and the ball
// would blur creases closer than its radius (the two rims of a thin wall) into one band and widen
// every band in proportion to the edge length (docs/robust_weights.md#noise-free-cad-meshes).
//
// Face orientation (orientation, Outward by default; docs/design.md#convex-and-concave-are-those-of-the-outside): the
// paper's convex and concave are those of the outward side of the surface, and scans often come with their faces turned
// inward (then the nose of a face reads as a ravine). Where the faces point into the volume they enclose (enclosure()
// in mesh_geometry.h: a volume ratio below -kInwardVolumeRatio, its borders, if any, closed by fans of at most
// kInwardCapShare of the surface's area: a closed mesh, or one with holes), the two kinds are swapped, which is exactly
// what turning every face does (every hinge angle, and the bending, changes sign). A disk-like patch, whose outside its
// shape cannot tell, keeps its orientation, as does every mesh with AsGiven (Eq. 1 exactly as printed, on any mesh).
//
// Deviations and decisions (docs/design.md):
//  - The concave weight is negated (docs/design.md#concave-weights-are-negated) so that for both kinds a larger weight
//    means "more of this feature", and one threshold T and the later stages serve both kinds.
//  - Border edges have one face and no hinge angle; they are skipped. A vertex with no interior
//    edge (an isolated or unreferenced vertex, a corner touched by a single face) gets weight 0,
//    the weight of a flat vertex. Non-manifold edges and inconsistent orientations are refused by
//    check_triangle_mesh.
//  - Normalisation (docs/design.md#weights-at-a-scale-and-their-normalisation): Eq. 1 gives radians, and a hinge angle
//  shrinks with the
//    edge length (about curvature x edge length), so a fixed T in radians means different things
//    on a coarse and a dense mesh. RobustScale divides both kinds by one robust scale, the given
//    percentile of the per-vertex values max(|convex|, |concave|), and clamps to [-1, 1]; the
//    paper's T = 0.4 is then a fraction of the mesh's strong features, but the top few percent of
//    any surface, a smooth torus included, become features. The default, TypicalBending, maps the
//    bending b to tanh(b / U), the unit U the largest of three levels, each in radians: well
//    above the mesh's typical bending (kTypicalFactor x the median of max(|convex|, |concave|):
//    a torus, bent alike everywhere, has no feature), a share of its strongest bending
//    (kCreaseShare x the 99th percentile of the vertices that bend at all, kFlatAngle or more: on a
//    CAD part, its creases, however few of its vertices they hold, so that its fillets and
//    curved faces are not features), and above the noise (kNoiseFactor x the median Eq. 1
//    magnitude / scale^2, the noise left in the bending at that scale); all within
//    [kMinimumUnit, kMaximumUnit], the cap for small parts whose creases are everywhere (none where
//    the mesh bends alike everywhere, kAlikeSpread). On
//    smooth surfaces all three levels grow with the ball like the bending itself, so a dense
//    smooth scan keeps its features. tanh instead of a clamp keeps the crest of a strong crease,
//    which stage 4 follows. Radians remain available.
#pragma once

#include <vector>

#include "mesh_geometry.h"
#include "mesh_topology.h"
#include "progress.h"

namespace featreg {

enum class WeightNormalization {
    Radians = 0,         // Eq. 1 as printed (or the bending at scale, in radians)
    RobustScale = 1,     // divided by a percentile of max(|convex|, |concave|), clamped to [-1, 1]
    TypicalBending = 2,  // tanh(b / U), U = kTypicalFactor x median within [kMinimumUnit, kMaximumUnit]
};

// TypicalBending: the unit U is the largest of kTypicalFactor times the median bending of the
// mesh, kCreaseShare times the 99th percentile of its vertices that bend (at least kFlatAngle),
// and the noise level kNoiseFactor x roughness /
// scale^2, kept within [kMinimumUnit, kMaximumUnit] radians (docs/robust_weights.md shows how
// they were chosen).
constexpr double kTypicalFactor = 4.0;
constexpr double kCreaseShare = 0.9;
constexpr double kNoiseFactor = 11.0;
// On a denoised copy the noise level of the unit is kDenoisedNoiseShare times the mesh's: the
// copy's noise bends the ball 0.19-0.23 times as much as the mesh's (noisy spheres and grids at
// 0.1-0.3 mean edge lengths); the share keeps a margin over that, for the roughness grows more
// slowly than the noise's bending (docs/robust_weights.md#normalisation).
constexpr double kDenoisedNoiseShare = 0.6;
// The unit's statistics (the median and the 99th percentile) are those of the vertices in
// connected components of at least kUnitComponentShare of the vertices, where these hold at least
// half of them (else of all): a scan's floating debris, small blobs bent strongly all over, raised
// its 99th percentile, and 30 blobs of 12 vertices (1% of bunny00's vertices) halved its concave
// regions (docs/robust_weights.md#debris).
constexpr double kUnitComponentShare = 0.01;
constexpr double kMinimumUnit = 0.1;
constexpr double kMaximumUnit = 2.4;
// With the ball, a mesh bent alike everywhere (the 99th percentile of the crease share at most
// kAlikeSpread times the median) has no cap: kMaximumUnit would make all of a coarse mesh of a
// smooth shape a feature (a revolved cylinder with filleted rims of 900 vertices, whose ball of
// 2.5 mean edge lengths spans its fillets, bends 2.1-2.3 rad across it everywhere; a torus of
// 64 x 24 vertices 0.8-1.0). Sculpts and scans spread 4-20 times, noise alone about 4, a small
// CAD part whose creases are everywhere not at all: it is a coarse tessellation, which Eq. 1
// judges (with the cap) and extract refines.
constexpr double kAlikeSpread = 2.0;
// The floor of the opposite parts of the curvature tensor: the largest of kOppositeNoiseFactor x
// roughness / scale (their noise, which falls as 1 / scale) and kTypicalFactor x the median
// bending (the saddles of smooth surfaces), the latter at most kOppositeTypicalCap radians (on a
// small CAD part creases are everywhere and its median bending is a crease's);
// docs/robust_weights.md measures them.
constexpr double kOppositeNoiseFactor = 2.0;
constexpr double kOppositeTypicalCap = 0.5;
// eq1_on_clean_cad: a vertex lies inside a flat face when all its hinge angles are below
// kFlatAngle radians; Eq. 1 replaces the ball when at least kFlatShare of the vertices do.
constexpr double kFlatAngle = 1e-3;
constexpr double kFlatShare = 0.2;
// Coarse CAD tessellations (judge_tessellation): a CAD model tessellated with vertices only on the
// curves that bound its faces (a faceted cylinder, a plane triangulated from its outline) has a
// crease at nearly every vertex, so a region of vertices cannot be narrower than a face: stage 2's
// regions cover whole faces, and stage 4's curves cross them instead of following the creases
// (docs/design.md#coarse-cad-tessellations). Such a mesh has at least kCoarseFlatEdgeShare of its
// interior edges exactly flat (below kFlatAngle: the diagonals of its planar facets; scans and
// sculpts have at most 0.06, noise of 0.01 mean edge lengths leaves 0.03) and at least
// kCoarseSpanningShare of its faces with all three corners at or above stage 2's threshold in one
// kind by Eq. 1 (remeshed CAD parts 0-0.03; as modelled: rotor 0.17, couplingdown 0.09, fandisk,
// anchor_dense and blade, which have vertices inside their faces, 0-0.03; extruded polygons of
// one cell 0.75-1; a cube of n x n cells a face about 1 / n^2), or at least
// kCoarseCreaseVertexShare of its vertices at or above it: a cone whose faces are fans from its
// apex and from the centre of its base has no face with three such corners, but all its vertices
// except those two are on its rim (remeshed CAD parts 0.05-0.18; as modelled: rotor 0.50,
// couplingdown 0.35, anchor_dense 0.23, fandisk 0.11), or such faces over at least
// kCoarseSpanningAreaShare of its area. A mesh with fewer flat edges is judged too where faces
// with an edge longer than kCoarseRefinePercent of the diagonal cover at least
// kCoarseLongFaceShare of its area and at least kCoarseFlatEdgeShare of its edges' length is
// flat: a CAD box of 12 triangles united with a finely tessellated sphere has 3% of its edges
// flat but most of their length, and faces from crease to crease over 80% of its area (scans
// and sculpts: at most 6% of their edges flat, none with noise; up to 0.99 of their area in long
// faces, and their spanning faces 0-3% of it). Splitting the edges longer than
// kCoarseRefinePercent of the bounding box diagonal (MeshLab's Subdivision Surfaces: Midpoint,
// which keeps every vertex and the surface exactly) resolves it; meshlab_featreg.extract does so
// on its own copy of such a mesh.
constexpr double kCoarseFlatEdgeShare = 0.2;
constexpr double kCoarseSpanningShare = 0.05;
constexpr double kCoarseCreaseVertexShare = 0.5;
constexpr double kCoarseSpanningAreaShare = 0.5;
constexpr double kCoarseLongFaceShare = 0.5;
constexpr double kCoarseRefinePercent = 1.5;
// The largest scale accepted, in mean edge lengths (the ball then holds about 2,000 vertices).
constexpr double kMaximumScale = 25.0;
// The most iterations of denoise_iterations accepted (the filter has converged long before).
constexpr int kMaximumDenoiseIterations = 100;
// denoise_iterations = kAutoDenoise (see above): kAutoDenoiseIterations where normal_noise_level
// is at least kAutoDenoiseLevel (about noise of 0.08 mean edge lengths; twice the level of any
// clean mesh measured, 0.036 at most), else 0. The level is measured only where the roughness
// (the median Eq. 1 magnitude) is at least kNoiseRoughness radians: every mesh measured with
// noise of 0.08 mean edge lengths had 0.28 rad or more (the clean ones up to 0.37: measured,
// and left as they are).
constexpr int kAutoDenoise = -1;
constexpr int kAutoDenoiseIterations = 10;
constexpr double kAutoDenoiseLevel = 0.07;
constexpr double kNoiseRoughness = 0.2;
// Nor where at least kNoiselessFlatEdgeShare of the interior edges are exactly flat (below
// kFlatAngle): normal noise of 0.01 mean edge lengths already turns every edge by some 0.02 rad.
// The coarse facets of a CAD model read as a level of noise (rotor and couplingdown as modelled:
// 0.12, with 32% and 37% of their edges flat), and were denoised though noise-free.
constexpr double kNoiselessFlatEdgeShare = 0.05;

// How stage 1 reads the orientation of the faces (see above).
enum class FaceOrientation {
    Outward = 0,  // the kinds of the outward side: a mesh whose faces point inward is read turned
    AsGiven = 1,  // the kinds of the side the faces point to
};
// Outward: the faces point inward where points_inward (mesh_geometry.h) says so.

struct FeatureWeightsOptions {
    WeightNormalization normalization = WeightNormalization::TypicalBending;
    double percentile = 95.0;      // in (0, 100], used by RobustScale
    double scale = 2.5;            // ball radius in mean edge lengths; 0 = Eq. 1 (one edge)
    double radius = 0.0;           // > 0: the ball radius in the mesh's units instead (with scale > 0), at most
                                   // kMaximumScale mean edge lengths: one ball for one surface at several
                                   // resolutions
    bool eq1_on_clean_cad = true;  // Eq. 1 instead of the ball on noise-free CAD meshes (see above)
    bool ignore_spikes = true;     // measure spikes (spikes.h) on the surface of their neighbours (see above)
    FaceOrientation orientation = FaceOrientation::Outward;  // see above
    int denoise_iterations = kAutoDenoise;                   // > 0: the bending of a copy denoised by that many
                                                             // iterations of bilateral normal filtering and vertex
                                                             // updating (normal_filtering.h), at the mesh's own radius
                                                             // and roughness; 0: off; kAutoDenoise: see above; not at
                                                             // scale 0 nor where Eq. 1 replaces the ball
    bool canonical = false;  // V and F are in the canonical order (canonical_order.h), as every filter has them:
                             // the search of the bending at scale then needs no renumbering of its own
    int threads = 2;         // for the mesh checks' pass over the faces, the bending at scale
                             // (its pass over the edges in two parts, its ball sums, the split
                             // of its tensors), the denoising and the normalisation; the
                             // result does not depend on it
};

struct FeatureWeights {
    std::vector<double> convex;       // per vertex
    std::vector<double> concave;      // per vertex
    double scale = 1.0;               // weights = radians / scale (then clamped unless Radians)
    double radius = 0.0;              // the ball radius of the bending at scale (0: Eq. 1)
    double scale_used = 0.0;          // the scale applied: options.scale (radius / the mean edge length with
                                      // options.radius), or 0 where Eq. 1 replaced it
    double flat_share = 0.0;          // share of the vertices inside flat faces (computed at scale > 0)
    double flat_edge_share = 0.0;     // share of the interior edges with |hinge angle| < kFlatAngle
    double longest_edge = -1.0;       // the length of the mesh's longest edge (computed at scale > 0), else -1
    double roughness = 0.0;           // the median Eq. 1 magnitude (computed at scale > 0 only)
    double opposite_floor = 0.0;      // the floor of the tensor's opposite parts, radians (scale > 0)
    double noise_level = -1.0;        // normal_noise_level of the mesh where kAutoDenoise measured it, else -1
    int denoise_iterations_used = 0;  // the iterations applied (kAutoDenoise resolved), else 0
    std::vector<int> spikes;          // the vertices measured on the surface of their neighbours (ignore_spikes)
    int unit_left_out = 0;            // vertices of small components left out of the unit (kUnitComponentShare)
    int small_components = 0;         // and the number of those components
    double volume_ratio = 0.0;        // enclosure() of the mesh: its signed volume / area^(3/2)
    double cap_share = 0.0;           // and the share of its area that closes its borders
    bool turned = false;              // the faces point inward, so the kinds were swapped (Outward)
    int interior_edges = 0;
    int border_edges = 0;
    int seam_vertices = 0;           // close_border_vertices (mesh_checks.h) at seam_tolerance: unstitched patches
    double seam_tolerance = 0;       // kSeamTolerance x the mean border edge length (0 without border)
    int vertices_without_hinge = 0;  // vertices with no interior edge (weight 0)
};

// Whether the mesh (V, F), whose weights with `options` are w, is a coarse CAD tessellation (see
// kCoarseFlatEdgeShare). The corners are judged by their Eq. 1 weights (w where Eq. 1 gave it,
// else computed at scale 0 with the same options): the ball's bands are wider than a face on any
// mesh. Only where at least kCoarseFlatEdgeShare of the edges, or of their length with the long
// faces over kCoarseLongFaceShare of the area, are flat; the shares of the faces and vertices are 0
// elsewhere.
struct Tessellation {
    double flat_edge_share = 0.0;         // w.flat_edge_share
    double spanning_share = 0.0;          // share of the faces with all three corners >= threshold, the larger kind's
    double crease_vertex_share = 0.0;     // share of the vertices >= threshold in either kind
    double spanning_area_share = 0.0;     // the spanning faces' share of the area, the larger kind's
    double long_face_share = 0.0;         // area share of the faces with an edge > kCoarseRefinePercent of the
                                          // diagonal (measured where the flat edges are too few)
    double flat_edge_length_share = 0.0;  // the flat edges' share of the length (measured where the long
                                          // faces reach kCoarseLongFaceShare)
    bool coarse = false;  // the flat edges, and the spanning faces or the crease vertices, at their kCoarse* levels
};
Tessellation judge_tessellation(const std::vector<double>& V, const std::vector<int>& F, const FeatureWeights& w,
                                const FeatureWeightsOptions& options, double threshold);

// Signed hinge angle of every edge of `topo` over the triangles F of the vertices V, NaN for
// border edges. Requires a mesh accepted by check_triangle_mesh.
std::vector<double> hinge_angles(const std::vector<double>& V, const std::vector<int>& F, const EdgeTopology& topo);

// Per-vertex convex and concave feature weights (Eq. 1 with the decisions above) of the mesh
// (V, F). Checks the mesh as check_triangle_mesh does and throws InputError for the same bad
// meshes, for a percentile outside (0, 100] and for a scale outside [0, kMaximumScale]. At scale 0,
// one pass over the edges and no stored topology; at scale s, that pass stores the edges and
// curvature_tensor_at_scale runs on them, unless eq1_on_clean_cad finds a noise-free CAD mesh,
// which then gets the pass of scale 0 instead. Reports progress (0-100) at its steps, from the
// calling thread.
FeatureWeights compute_feature_weights(const std::vector<double>& V, const std::vector<int>& F,
                                       const FeatureWeightsOptions& options, const Progress& progress = {});

}  // namespace featreg
