#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>
#include <array>

#include "canonical_order.h"
#include "components.h"
#include "feature_weights.h"
#include "mesh_checks.h"
#include "raw_regions.h"
#include "test_meshes.h"

using namespace featreg;

namespace {

const double kPi = std::acos(-1.0);

FeatureWeights radians(const test::Mesh& m)
{
    FeatureWeightsOptions o;
    o.normalization = WeightNormalization::Radians;
    o.scale = 0;  // Eq. 1 as printed
    return compute_feature_weights(m.V, m.F, o);
}

// A flat strip of 200 x 20 cells folded by 5 degrees at x = 100 and by 90 at x = 150 (both folds
// concave: they turn towards the normal).
test::Mesh folded_strip()
{
    test::Mesh m = test::grid(200, 20);
    const double weak = 5 * kPi / 180, strong = kPi / 2;
    for (size_t v = 0; v < m.V.size() / 3; ++v) {
        const double x = m.V[3 * v];
        double px = std::min(x, 100.0), pz = 0;
        if (x > 100) {
            const double a = std::min(x, 150.0) - 100;
            px += a * std::cos(weak);
            pz += a * std::sin(weak);
        }
        if (x > 150) {
            px += (x - 150) * std::cos(weak + strong);
            pz += (x - 150) * std::sin(weak + strong);
        }
        m.V[3 * v] = px;
        m.V[3 * v + 2] = pz;
    }
    return m;
}

}  // namespace

TEST(FeatureWeights, CubeVerticesHaveConvexWeightHalfPi)
{
    const test::Mesh m = test::cube(1);
    const FeatureWeights w = radians(m);
    ASSERT_EQ(w.convex.size(), 8u);
    for (int v = 0; v < 8; ++v) {
        EXPECT_NEAR(w.convex[v], kPi / 2, 1e-12);
        EXPECT_NEAR(w.concave[v], 0.0, 1e-12);  // face diagonals are flat: -min = 0
    }
    EXPECT_EQ(w.border_edges, 0);
    EXPECT_EQ(w.vertices_without_hinge, 0);
}

TEST(FeatureWeights, SubdividedCubeFlatInteriorVerticesAreZero)
{
    const int n = 4;
    const test::Mesh m = test::cube(n);
    const FeatureWeights w = radians(m);
    for (int v = 0; v < m.nv(); ++v) {
        int on_boundary = 0;  // coordinates at 0 or n: 1 on a face, 2 on a cube edge, 3 at a corner
        for (int k = 0; k < 3; ++k) on_boundary += m.V[3 * v + k] == 0 || m.V[3 * v + k] == n;
        EXPECT_NEAR(w.convex[v], on_boundary >= 2 ? kPi / 2 : 0.0, 1e-12) << "vertex " << v;
        EXPECT_NEAR(w.concave[v], 0.0, 1e-12);
    }
}

TEST(FeatureWeights, ReflexEdgeOfLPrismIsConcaveHalfPi)
{
    const test::Mesh m = test::l_prism();
    const FeatureWeights w = radians(m);
    int reflex = 0;
    for (int v = 0; v < m.nv(); ++v) {
        const bool on_reflex_edge = m.V[3 * v] == 1 && m.V[3 * v + 1] == 1;
        if (on_reflex_edge) {
            ++reflex;
            EXPECT_NEAR(w.concave[v], kPi / 2, 1e-12);
        } else {
            EXPECT_LE(w.concave[v], 1e-12);
        }
    }
    EXPECT_EQ(reflex, 2);
}

TEST(FeatureWeights, HingeAngleSignOnATent)
{
    // Two triangles folded along the x axis, once as a ridge and once as a valley.
    for (double z : {-1.0, 1.0}) {
        const std::vector<double> V = {0, 0, 0, 1, 0, 0, 0.5, 1, z, 0.5, -1, z};
        const std::vector<int> F = {0, 1, 2, 1, 0, 3};
        const EdgeTopology t = build_edge_topology(4, F);
        const std::vector<double> d = hinge_angles(V, F, t);
        int interior = 0;
        for (int e = 0; e < t.num_edges(); ++e) {
            if (t.edge_face_count[e] != 2) {
                EXPECT_TRUE(std::isnan(d[e]));
                continue;
            }
            ++interior;
            EXPECT_NEAR(d[e], z < 0 ? kPi / 2 : -kPi / 2, 1e-12);  // z < 0: wings down = ridge
        }
        EXPECT_EQ(interior, 1);
    }
}

TEST(FeatureWeights, InvariantUnderScalingRotationAndReordering)
{
    const test::Mesh m = test::l_prism();
    const FeatureWeights w0 = compute_feature_weights(m.V, m.F, {});

    // Uniform scaling and a rotation about an arbitrary axis.
    test::Mesh r = m;
    const double c = std::cos(0.7), s = std::sin(0.7);
    for (int v = 0; v < r.nv(); ++v) {
        double* p = &r.V[3 * v];
        const double x = p[0], y = p[1], z = p[2];
        p[0] = 37.5 * (c * x - s * z);
        p[1] = 37.5 * y;
        p[2] = 37.5 * (s * x + c * z);
    }
    const FeatureWeights w1 = compute_feature_weights(r.V, r.F, {});
    for (int v = 0; v < m.nv(); ++v) {
        EXPECT_NEAR(w0.convex[v], w1.convex[v], 1e-9);
        EXPECT_NEAR(w0.concave[v], w1.concave[v], 1e-9);
    }

    // Vertex reordering by a random permutation.
    std::vector<int> perm;
    const test::Mesh p = test::permuted(m, perm, 42);
    const FeatureWeights w2 = compute_feature_weights(p.V, p.F, {});
    for (int v = 0; v < m.nv(); ++v) {
        EXPECT_DOUBLE_EQ(w0.convex[v], w2.convex[perm[v]]);
        EXPECT_DOUBLE_EQ(w0.concave[v], w2.concave[perm[v]]);
    }
}

TEST(FeatureWeights, RobustScaleClampsToOne)
{
    const test::Mesh m = test::cube(3);
    FeatureWeightsOptions robust;
    robust.normalization = WeightNormalization::RobustScale;
    robust.scale = 0;
    const FeatureWeights w = compute_feature_weights(m.V, m.F, robust);
    EXPECT_NEAR(w.scale, kPi / 2, 1e-12);  // more than 5% of the vertices lie on cube edges
    for (double x : w.convex) EXPECT_TRUE(x == 0.0 || std::abs(x - 1.0) < 1e-12);
    FeatureWeightsOptions bad;
    bad.percentile = 0;
    EXPECT_THROW(compute_feature_weights(m.V, m.F, bad), InputError);
}

TEST(FeatureWeights, UnreferencedVertexGetsZero)
{
    test::Mesh m = test::tetrahedron();
    m.V.insert(m.V.end(), {5, 5, 5});
    const FeatureWeights w = radians(m);
    EXPECT_EQ(w.vertices_without_hinge, 1);
    EXPECT_EQ(w.convex[4], 0.0);
    EXPECT_EQ(w.concave[4], 0.0);
}

TEST(FeatureWeights, NoiseFreeCadMeshesGetEq1AtAnyScale)
{
    // A cube of 6 x 6 cells a face: the 150 of its 218 vertices inside the faces have hinge
    // angles of 0, far above kFlatShare.
    const test::Mesh m = test::cube(6);
    FeatureWeightsOptions o;  // the defaults: scale 2.5, typical bending, eq1_on_clean_cad
    ASSERT_TRUE(o.eq1_on_clean_cad);
    ASSERT_GT(o.scale, 0.0);
    const FeatureWeights w = compute_feature_weights(m.V, m.F, o);
    FeatureWeightsOptions eq1 = o;
    eq1.scale = 0;
    const FeatureWeights e = compute_feature_weights(m.V, m.F, eq1);
    EXPECT_EQ(w.scale_used, 0.0);
    EXPECT_EQ(w.radius, 0.0);
    EXPECT_NEAR(w.flat_share, 150.0 / 218.0, 1e-12);
    EXPECT_EQ(w.convex, e.convex);  // Eq. 1 exactly, normalised alike
    EXPECT_EQ(w.concave, e.concave);
    EXPECT_EQ(w.scale, e.scale);

    // Off, the ball applies.
    FeatureWeightsOptions ball = o;
    ball.eq1_on_clean_cad = false;
    const FeatureWeights b = compute_feature_weights(m.V, m.F, ball);
    EXPECT_EQ(b.scale_used, o.scale);
    EXPECT_GT(b.radius, 0.0);
    EXPECT_NE(b.convex, e.convex);

    // Noise of a thousandth of an edge bends every edge: not a noise-free CAD mesh.
    test::Mesh noisy = m;
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0.0, 1e-3);
    for (double& x : noisy.V) x += noise(rng);
    const FeatureWeights n = compute_feature_weights(noisy.V, noisy.F, o);
    EXPECT_EQ(n.scale_used, o.scale);
    EXPECT_GT(n.radius, 0.0);
    EXPECT_LT(n.flat_share, kFlatShare);
}

namespace {

void expect_near(const std::vector<double>& a, const std::vector<double>& b, double tolerance)
{
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], tolerance) << i;
}

}  // namespace

TEST(FeatureWeights, InsideOutMeshesAreReadForTheirOutside)
{
    // An L prism (both kinds) turned inside out: by default its weights are the outward prism's,
    // at scale 0 (exactly: Eq. 1 swaps max and -min) and at a scale (up to the rounding of the
    // tensors' eigenvalues); as given, the kinds are swapped.
    const test::Mesh prism = test::voxel_surface({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}, {0, 2, 0}});
    const test::Mesh inward = test::inside_out(prism);
    FeatureWeightsOptions eq1;
    eq1.scale = 0;
    const FeatureWeights out = compute_feature_weights(prism.V, prism.F, eq1);
    const FeatureWeights in = compute_feature_weights(inward.V, inward.F, eq1);
    EXPECT_FALSE(out.turned);
    EXPECT_TRUE(in.turned);
    EXPECT_LT(in.volume_ratio, 0.0);
    EXPECT_EQ(in.convex, out.convex);
    EXPECT_EQ(in.concave, out.concave);
    FeatureWeightsOptions given = eq1;
    given.orientation = FaceOrientation::AsGiven;
    const FeatureWeights as_given = compute_feature_weights(inward.V, inward.F, given);
    EXPECT_FALSE(as_given.turned);
    EXPECT_EQ(as_given.convex, out.concave);
    EXPECT_EQ(as_given.concave, out.convex);
    EXPECT_EQ(compute_feature_weights(prism.V, prism.F, given).convex, out.convex);  // outward: as given

    FeatureWeightsOptions ball;  // the default scale, on the ball
    ball.eq1_on_clean_cad = false;
    const FeatureWeights b_out = compute_feature_weights(prism.V, prism.F, ball);
    const FeatureWeights b_in = compute_feature_weights(inward.V, inward.F, ball);
    EXPECT_TRUE(b_in.turned);
    expect_near(b_in.convex, b_out.convex, 1e-9);
    expect_near(b_in.concave, b_out.concave, 1e-9);
}

TEST(FeatureWeights, OnlyMeshesThatEncloseAVolumeAreTurned)
{
    // A box without its lid, inside out: its hole takes a fifth of its area to close, so it is
    // turned. A bowl (a grid bent upwards) is a patch whose outside its shape cannot tell: either
    // way up it keeps its faces' orientation.
    const test::Mesh open = test::without_lid(test::cube(3), 3.0);
    FeatureWeightsOptions eq1;
    eq1.scale = 0;
    const test::Mesh open_inward = test::inside_out(open);
    const FeatureWeights open_in = compute_feature_weights(open_inward.V, open_inward.F, eq1);
    EXPECT_TRUE(open_in.turned);
    EXPECT_NEAR(open_in.cap_share, 0.2, 1e-12);
    EXPECT_EQ(open_in.convex, compute_feature_weights(open.V, open.F, eq1).convex);

    test::Mesh bowl = test::grid(8, 8);
    for (int v = 0; v < bowl.nv(); ++v) {
        const double x = bowl.V[3 * v] - 4, y = bowl.V[3 * v + 1] - 4;
        bowl.V[3 * v + 2] = 0.1 * (x * x + y * y);
    }
    for (const test::Mesh& m : {bowl, test::inside_out(bowl)}) {
        const FeatureWeights w = compute_feature_weights(m.V, m.F, eq1);
        EXPECT_FALSE(w.turned);
        EXPECT_GT(w.cap_share, kInwardCapShare);
    }
}

TEST(FeatureWeights, RefusesAnUnknownOrientation)
{
    const test::Mesh m = test::cube(1);
    FeatureWeightsOptions o;
    o.orientation = static_cast<FaceOrientation>(2);
    EXPECT_THROW(compute_feature_weights(m.V, m.F, o), InputError);
}

TEST(FeatureWeights, FlatEdgeShareIsTheShareOfExactlyFlatInteriorEdges)
{
    // cube(1): the 6 diagonals of its 18 edges are flat; it has no vertex inside a flat face, so
    // the default scale measures it with the ball's pass. cube(6): all but the 72 segments of its
    // 12 creases, of 648 edges; the default scale takes Eq. 1's pass (a noise-free CAD mesh).
    const std::pair<test::Mesh, double> cases[] = {{test::cube(1), 6.0 / 18.0}, {test::cube(6), 576.0 / 648.0}};
    for (const auto& [m, share] : cases) {
        FeatureWeightsOptions ball;
        FeatureWeightsOptions eq1;
        eq1.scale = 0;
        EXPECT_NEAR(compute_feature_weights(m.V, m.F, ball).flat_edge_share, share, 1e-12);
        EXPECT_NEAR(compute_feature_weights(m.V, m.F, eq1).flat_edge_share, share, 1e-12);
    }
    // Noise of a hundredth of an edge bends nearly every edge.
    test::Mesh noisy = test::cube(6);
    std::mt19937 rng(5);
    std::normal_distribution<double> noise(0.0, 1e-2);
    for (double& x : noisy.V) x += noise(rng);
    EXPECT_LT(compute_feature_weights(noisy.V, noisy.F, FeatureWeightsOptions{}).flat_edge_share, 0.1);
}

TEST(FeatureWeights, CreaseShareIsOfTheVerticesThatBend)
{
    // A flat strip folded by 5 degrees at x = 100 and by 90 at x = 150: each fold holds 21 of its
    // 4,221 vertices, so the 99th percentile of all of them is a flat vertex's 0 (then the unit
    // fell to its minimum and the weak fold became a feature, as the seams of a finely refined
    // faceted cylinder did); of the 42 that bend it is the strong fold.
    test::Mesh m = folded_strip();
    const double strong = kPi / 2;
    const FeatureWeights w = compute_feature_weights(m.V, m.F, {});
    ASSERT_EQ(w.scale_used, 0.0);  // a noise-free CAD mesh: Eq. 1
    EXPECT_NEAR(w.scale, kCreaseShare * strong, 1e-9);
    const double T = RawRegionOptions{}.T;
    for (int j = 0; j <= 20; ++j) {
        EXPECT_LT(w.concave[j * 201 + 100], 0.1) << j;  // the folds turn towards the normal: concave
        EXPECT_GT(w.concave[j * 201 + 150], T) << j;
    }
}

TEST(FeatureWeights, SmallComponentsDoNotSetTheUnit)
{
    // The folded strip above (strong fold 90 degrees) with 20 corner tetrahedra floating beside
    // it, a scan's debris: their edges turn by 1.57-2.19 rad, and their 80 vertices are two thirds
    // of those that bend, so they set the 99th percentile; each holds 4 of the 4,301 vertices,
    // under kUnitComponentShare, and the unit is the strip's alone.
    test::Mesh m = folded_strip();
    const double strong = kPi / 2;
    const int strip = m.nv();
    const test::Mesh t = test::tetrahedron();
    for (int k = 0; k < 20; ++k) {
        const int base = m.nv();
        for (int v = 0; v < t.nv(); ++v)
            m.V.insert(m.V.end(), {t.V[3 * v] + 10.0 * k, t.V[3 * v + 1] - 30.0, t.V[3 * v + 2]});
        for (int c : t.F) m.F.push_back(base + c);
    }
    const std::vector<int> sizes = component_sizes(m.nv(), m.F);
    for (int v = 0; v < m.nv(); ++v) ASSERT_EQ(sizes[v], v < strip ? strip : 4) << v;
    const FeatureWeights w = compute_feature_weights(m.V, m.F, {});
    EXPECT_NEAR(w.scale, kCreaseShare * strong, 1e-9);
    EXPECT_EQ(w.unit_left_out, 80);
    EXPECT_EQ(w.small_components, 20);
    // Where the small components hold most of the vertices, all of them count.
    const test::Mesh few = test::tetrahedron();
    EXPECT_EQ(compute_feature_weights(few.V, few.F, {}).unit_left_out, 0);
}

TEST(JudgeTessellation, ACoarseConeIsCoarseByItsVerticesOnTheRim)
{
    // 48 triangles from the apex and a base fanned from its centre: no face has three corners on
    // the rim, but 48 of its 50 vertices are on it.
    const int n = 48;
    test::Mesh cone;
    for (int i = 0; i < n; ++i)
        cone.V.insert(cone.V.end(), {std::cos(2 * kPi * i / n), std::sin(2 * kPi * i / n), 0.0});
    cone.V.insert(cone.V.end(), {0.0, 0.0, 2.0, 0.0, 0.0, 0.0});
    for (int i = 0; i < n; ++i) cone.F.insert(cone.F.end(), {i, (i + 1) % n, n, (i + 1) % n, i, n + 1});
    const FeatureWeightsOptions o;
    const Tessellation t =
        judge_tessellation(cone.V, cone.F, compute_feature_weights(cone.V, cone.F, o), o, RawRegionOptions{}.T);
    EXPECT_EQ(t.spanning_share, 0.0);
    EXPECT_NEAR(t.crease_vertex_share, 48.0 / 50.0, 1e-12);
    EXPECT_TRUE(t.coarse);
}

// The hint that the mesh is in the canonical order (as every filter has it) spares the check of
// its Morton order and changes nothing; the longest edge, which spares judge_tessellation its pass
// over the faces on dense meshes, is that of the mesh.
TEST(FeatureWeights, TheCanonicalHintAndTheLongestEdge)
{
    test::Mesh m = folded_strip();
    std::mt19937 rng(11);
    std::normal_distribution<double> noise(0.0, 0.05);
    for (double& x : m.V) x += noise(rng);  // no flat face: the ball
    const CanonicalMesh c = canonical_mesh(m.V, m.F);
    FeatureWeightsOptions o;
    const FeatureWeights plain = compute_feature_weights(c.V, c.F, o);
    o.canonical = true;
    const FeatureWeights hinted = compute_feature_weights(c.V, c.F, o);
    ASSERT_GT(plain.scale_used, 0);
    EXPECT_EQ(plain.convex, hinted.convex);
    EXPECT_EQ(plain.concave, hinted.concave);
    double longest = 0;
    for (size_t f = 0; f < c.F.size(); f += 3)
        for (int k = 0; k < 3; ++k) {
            const int a = c.F[f + k], b = c.F[f + (k + 1) % 3];
            longest = std::max(longest, std::hypot(c.V[3 * a] - c.V[3 * b], c.V[3 * a + 1] - c.V[3 * b + 1],
                                                   c.V[3 * a + 2] - c.V[3 * b + 2]));
        }
    EXPECT_DOUBLE_EQ(hinted.longest_edge, longest);
    // Every edge is shorter than kCoarseRefinePercent of the diagonal: no long face, unjudged.
    const Tessellation t = judge_tessellation(c.V, c.F, hinted, o, RawRegionOptions{}.T);
    EXPECT_EQ(t.long_face_share, 0.0);
    EXPECT_FALSE(t.coarse);
}

TEST(JudgeTessellation, LongFacesWithoutFlatEdgesAreNotCoarse)
{
    // cube(1) with noise: faces across the whole cube and from corner to corner, but no flat edge
    // (a coarse scan): measured by length too, and not coarse.
    test::Mesh m = test::cube(1);
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0.0, 1e-2);
    for (double& x : m.V) x += noise(rng);
    const FeatureWeightsOptions o;
    const FeatureWeights w = compute_feature_weights(m.V, m.F, o);
    ASSERT_LT(w.flat_edge_share, kCoarseFlatEdgeShare);
    const Tessellation t = judge_tessellation(m.V, m.F, w, o, RawRegionOptions{}.T);
    EXPECT_EQ(t.long_face_share, 1.0);
    EXPECT_EQ(t.flat_edge_length_share, 0.0);
    EXPECT_EQ(t.spanning_share, 0.0);  // not judged further
    EXPECT_FALSE(t.coarse);
}

TEST(JudgeTessellation, CoarseWhereFlatEdgesAndFacesOfCreaseVerticesAbound)
{
    const test::Mesh m = test::cube(1);
    FeatureWeights w;
    w.convex.assign(m.V.size() / 3, 0.5);
    w.concave.assign(m.V.size() / 3, 0.0);
    w.flat_edge_share = kCoarseFlatEdgeShare;
    Tessellation t = judge_tessellation(m.V, m.F, w, {}, 0.4);
    EXPECT_EQ(t.spanning_share, 1.0);
    EXPECT_TRUE(t.coarse);
    // Too few flat edges by count: then by length, where long faces cover the area (the cube's
    // diagonals are flat and long: still coarse; LongFacesWithoutFlatEdgesAreNotCoarse has a
    // scan's), or the corners below the threshold: not coarse.
    w.flat_edge_share = 0.9 * kCoarseFlatEdgeShare;
    t = judge_tessellation(m.V, m.F, w, {}, 0.4);
    EXPECT_EQ(t.long_face_share, 1.0);
    EXPECT_NEAR(t.flat_edge_length_share, 6 * std::sqrt(2.0) / (6 * std::sqrt(2.0) + 12), 1e-12);
    EXPECT_TRUE(t.coarse);
    w.flat_edge_share = 1.0;
    EXPECT_FALSE(judge_tessellation(m.V, m.F, w, {}, 0.6).coarse);
    // The larger kind's share counts: one corner of each face below in one kind only.
    std::swap(w.convex, w.concave);
    w.concave[0] = 0.0;
    t = judge_tessellation(m.V, m.F, w, {}, 0.4);
    size_t with0 = 0;
    for (size_t f = 0; f < m.F.size() / 3; ++f) with0 += m.F[3 * f] == 0 || m.F[3 * f + 1] == 0 || m.F[3 * f + 2] == 0;
    EXPECT_NEAR(t.spanning_share, 1.0 - static_cast<double>(with0) / (m.F.size() / 3), 1e-12);
    EXPECT_TRUE(t.coarse);
    // The real thing: cube(1) at the defaults (every vertex a corner) is coarse, cube(6) not.
    EXPECT_TRUE(judge_tessellation(m.V, m.F, compute_feature_weights(m.V, m.F, {}), {}, RawRegionOptions{}.T).coarse);
    // The corners are judged by Eq. 1 at any scale: a wall two cells thick measured with the ball
    // (whose bands span its top) is not coarse; one cell thick, its top has no vertex off the rims.
    for (const int thick : {1, 2}) {
        std::set<std::array<int, 3>> cells;
        for (int i = 0; i < 12; ++i)
            for (int j = 0; j < thick; ++j)
                for (int k = 0; k < 6; ++k) cells.insert({i, j, k});
        const test::Mesh wall = test::voxel_surface(cells);
        FeatureWeightsOptions ball;
        ball.eq1_on_clean_cad = false;
        const FeatureWeights bw = compute_feature_weights(wall.V, wall.F, ball);
        ASSERT_GT(bw.scale_used, 0.0);
        EXPECT_EQ(judge_tessellation(wall.V, wall.F, bw, ball, RawRegionOptions{}.T).coarse, thick == 1) << thick;
    }
    const test::Mesh fine = test::cube(6);
    EXPECT_FALSE(
        judge_tessellation(fine.V, fine.F, compute_feature_weights(fine.V, fine.F, {}), {}, RawRegionOptions{}.T)
            .coarse);
}

TEST(FeatureWeights, CountsTheSeamOfUnstitchedPatches)
{
    // The same two grids, folded by 90 degrees along the seam: stage 1 reports the 8 seam
    // vertices and a tolerance of kSeamTolerance mean border edge lengths.
    const test::Mesh a = test::grid(4, 3);
    test::Mesh m = a;
    const int na = a.nv();
    for (int v = 0; v < na; ++v) m.V.insert(m.V.end(), {4.0 + 1e-6, a.V[3 * v + 1], -a.V[3 * v]});
    for (int k : a.F) m.F.push_back(k + na);
    const FeatureWeights w = compute_feature_weights(m.V, m.F, FeatureWeightsOptions{});
    EXPECT_EQ(w.seam_vertices, 8);
    EXPECT_NEAR(w.seam_tolerance, kSeamTolerance * 1.0, 1e-12);
    const FeatureWeights alone = compute_feature_weights(a.V, a.F, FeatureWeightsOptions{});
    EXPECT_EQ(alone.seam_vertices, 0);
}
