// The bending at scale (filters/core/bending_at_scale.h) and stage 1's weights at a scale.
#include <gtest/gtest.h>

#include <algorithm>
#include <iterator>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <random>
#include <set>
#include <array>

#include "bending_at_scale.h"
#include "feature_weights.h"
#include "mesh_checks.h"
#include "test_meshes.h"

using namespace featreg;

namespace {

const double kPi = std::acos(-1.0);

// The bending at the scale, in radians; the ball on noise-free CAD meshes too (these tests are
// about the ball: test_feature_weights.cpp tests eq1_on_clean_cad).
FeatureWeights bending(const test::Mesh& m, double scale, int threads = 1)
{
    FeatureWeightsOptions o;
    o.normalization = WeightNormalization::Radians;
    o.scale = scale;
    o.threads = threads;
    o.eq1_on_clean_cad = false;
    return compute_feature_weights(m.V, m.F, o);
}

// An L-prism 12 voxels high whose arms are 6 x 12: its reflex edge runs along x = y = 6.
test::Mesh big_l_prism()
{
    std::set<std::array<int, 3>> cells;
    for (int i = 0; i < 12; ++i)
        for (int j = 0; j < 12; ++j)
            for (int k = 0; k < 12; ++k)
                if (i < 6 || j < 6) cells.insert({i, j, k});
    return test::voxel_surface(cells);
}

int vertex_at(const test::Mesh& m, double x, double y, double z)
{
    for (int v = 0; v < m.nv(); ++v)
        if (m.V[3 * v] == x && m.V[3 * v + 1] == y && m.V[3 * v + 2] == z) return v;
    return -1;
}

}  // namespace

TEST(BendingAtScale, CreaseKeepsItsAngleAndFlatPartsHaveNone)
{
    const test::Mesh m = test::cube(12);
    for (double scale : {2.0, 2.5, 4.0}) {
        const FeatureWeights w = bending(m, scale);
        const int edge = vertex_at(m, 6, 0, 0), face = vertex_at(m, 6, 6, 0);
        // The crease through the vertex, sampled at its vertices: pi/2 up to the sampling of
        // the kernel along it (under 2% from two edge lengths on).
        EXPECT_NEAR(w.convex[edge], kPi / 2, 0.02 * kPi / 2) << scale;
        EXPECT_EQ(w.concave[edge], 0.0);
        EXPECT_NEAR(w.convex[face], 0.0, 1e-12) << scale;  // no hinge in the ball
        EXPECT_GT(w.radius, 0.0);
    }
    // The reflex edge of the L-prism is concave; at a distance from it the weight falls off.
    const test::Mesh l = big_l_prism();
    const FeatureWeights w = bending(l, 2.5);
    const int reflex = vertex_at(l, 6, 6, 6), near = vertex_at(l, 7, 6, 6), far = vertex_at(l, 9, 6, 6);
    EXPECT_NEAR(w.concave[reflex], kPi / 2, 0.02 * kPi / 2);
    EXPECT_LT(w.concave[near], w.concave[reflex]);
    EXPECT_GT(w.concave[near], 0.0);
    EXPECT_NEAR(w.concave[far], 0.0, 1e-12);  // farther than the radius
}

TEST(BendingAtScale, ConcaveCreaseKeepsItsWeightWhereItMeetsConvexRims)
{
    // The reflex edge of an L-prism ends at the top face, whose two convex rims meet it there:
    // within a ball's radius of the corner the bending b (the trace) cancels the crease against
    // the rims, while the curvature tensor keeps the crease as its negative part.
    const test::Mesh l = big_l_prism();
    const FeatureWeights w = bending(l, 2.5);
    // A small part, creases everywhere: the floor is the cap of its typical term.
    EXPECT_EQ(w.opposite_floor, kOppositeTypicalCap);
    // One edge below the corner b alone gives 0.11 rad; two edges below, 1.23.
    const int below = vertex_at(l, 6, 6, 11), lower = vertex_at(l, 6, 6, 10);
    EXPECT_GT(w.concave[below], 0.4 * kPi / 2);
    EXPECT_GT(w.convex[below], 0.0);  // the rims, which b cancelled too
    EXPECT_GT(w.concave[lower], 0.75 * kPi / 2);
    const int middle = vertex_at(l, 6, 6, 6);
    EXPECT_NEAR(w.concave[middle], kPi / 2, 0.02 * kPi / 2);
    EXPECT_EQ(w.convex[middle], 0.0);
}

TEST(BendingAtScale, NoiseDoesNotSplitIntoBothKinds)
{
    // On a noisy flat grid the opposite parts of the tensor stay under the floor: a vertex has a
    // convex or a concave weight, as with b alone, almost never both.
    test::Mesh m = test::grid(60, 60);
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0.0, 0.2);
    for (int v = 0; v < m.nv(); ++v) m.V[3 * v + 2] = noise(rng);
    const FeatureWeights w = bending(m, 2.5);
    EXPECT_GT(w.opposite_floor, 0.0);
    int both = 0;
    for (int v = 0; v < m.nv(); ++v) both += w.convex[v] > 0 && w.concave[v] > 0;
    EXPECT_LT(both, m.nv() / 100);
}

TEST(BendingAtScale, TensorPartsOfKnownTensors)
{
    double P, N;
    // diag(1, -2, 0.5) rotated by 0.3 rad about z
    const double c = std::cos(0.3), s = std::sin(0.3);
    const double xx = c * c * 1 + s * s * -2, yy = s * s * 1 + c * c * -2, xy = c * s * (1 - -2);
    const double t[kTensorComponents] = {xx, yy, 0.5, xy, 0, 0};
    tensor_parts(t, P, N);
    EXPECT_NEAR(P, 1.5, 1e-14);
    EXPECT_NEAR(N, 2.0, 1e-14);
    // a crease of angle 0.7 along u: 0.7 u u^T
    const double u[3] = {0.6, 0.0, 0.8};
    const double r[kTensorComponents] = {0.7 * u[0] * u[0], 0.0, 0.7 * u[2] * u[2], 0.0, 0.7 * u[0] * u[2], 0.0};
    tensor_parts(r, P, N);
    EXPECT_NEAR(P, 0.7, 1e-14);
    EXPECT_NEAR(N, 0.0, 1e-14);
}

TEST(BendingAtScale, TheEigenvalueBoundOfStage1Holds)
{
    // Stage 1 (split_bending) skips the eigenvalues of a tensor whose squared Frobenius norm S is
    // below f^2 + (f + |b|)^2 / 2, b its trace, for then min(P, N) < f: the bound holds on random
    // tensors with eigenvalues of both signs (with one sign only, min(P, N) = 0 and the bound does
    // not hold, nor is it needed) and is reached by eigenvalues (M / 2, M / 2, -m), M = m + |b|.
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> any(-2.0, 2.0);
    int mixed = 0;
    for (int i = 0; i < 20000; ++i) {
        const double l[3] = {any(rng), any(rng), any(rng)};
        const double a = any(rng), c = std::cos(a), s = std::sin(a);  // rotated about z, then x
        const double b2 = any(rng), c2 = std::cos(b2), s2 = std::sin(b2);
        double R[3][3] = {{c, -s, 0}, {s * c2, c * c2, -s2}, {s * s2, c * s2, c2}};
        double A[3][3] = {};
        for (int r = 0; r < 3; ++r)
            for (int q = 0; q < 3; ++q)
                for (int k = 0; k < 3; ++k) A[r][q] += R[r][k] * l[k] * R[q][k];
        const double t[kTensorComponents] = {A[0][0], A[1][1], A[2][2], A[0][1], A[0][2], A[1][2]};
        double P, N;
        tensor_parts(t, P, N);
        const double S = l[0] * l[0] + l[1] * l[1] + l[2] * l[2], b = l[0] + l[1] + l[2];
        const double f = std::min(P, N), reach = f + std::abs(b);
        if (f == 0) continue;
        EXPECT_GE(S * (1 + 1e-12), f * f + 0.5 * reach * reach) << i;
        ++mixed;
    }
    EXPECT_GT(mixed, 10000);
    const double m = 0.3, M = 1.1;
    const double t[kTensorComponents] = {M / 2, M / 2, -m, 0, 0, 0};
    double P, N;
    tensor_parts(t, P, N);
    EXPECT_NEAR(M * M / 2 + m * m, N * N + 0.5 * (N + std::abs(P - N)) * (N + std::abs(P - N)), 1e-14);
}

TEST(BendingAtScale, SphereBendsInProportionToTheRadius)
{
    // A sphere of radius R gives about 1.96 r / R (the kernel's share of the mean curvature),
    // and scale 0 is Eq. 1 (the hinge angles of a vertex's own edges).
    test::Mesh m = test::cube(16);
    for (int v = 0; v < m.nv(); ++v) {  // project the cube's grid onto the sphere of radius 8
        double* p = &m.V[3 * v];
        const double x = p[0] - 8, y = p[1] - 8, z = p[2] - 8, n = std::sqrt(x * x + y * y + z * z);
        p[0] = 8 * x / n, p[1] = 8 * y / n, p[2] = 8 * z / n;
    }
    const FeatureWeights w = bending(m, 3.0);
    std::vector<double> c = w.convex;
    std::nth_element(c.begin(), c.begin() + c.size() / 2, c.end());
    EXPECT_NEAR(c[c.size() / 2], 1.96 * w.radius / 8, 0.1 * 1.96 * w.radius / 8);
    for (double x : w.concave) EXPECT_EQ(x, 0.0);
}

TEST(BendingAtScale, NoiseAveragesOut)
{
    // A flat grid with normal noise of 0.2 edge lengths: Eq. 1 sees hinge angles of about
    // 0.5 rad, the bending at scale 3 a small fraction of that.
    test::Mesh m = test::grid(60, 60);
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0.0, 0.2);
    for (int v = 0; v < m.nv(); ++v) m.V[3 * v + 2] = noise(rng);
    auto median_of = [](std::vector<double> a, std::vector<double> b) {
        for (size_t i = 0; i < a.size(); ++i) a[i] = std::max(a[i], b[i]);
        std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
        return a[a.size() / 2];
    };
    const FeatureWeights eq1 = bending(m, 0.0), at3 = bending(m, 3.0);
    const double before = median_of(eq1.convex, eq1.concave), after = median_of(at3.convex, at3.concave);
    EXPECT_GT(before, 0.3);
    EXPECT_LT(after, before / 6);
}

TEST(BendingAtScale, InvariantUnderScalingRotationReorderingAndThreads)
{
    test::Mesh m = test::cube(8);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> jitter(-0.1, 0.1);
    for (double& x : m.V) x += jitter(rng);
    const FeatureWeights w0 = bending(m, 2.5);
    const FeatureWeights w2 = bending(m, 2.5, 2);
    EXPECT_EQ(w0.convex, w2.convex);  // the threads split the work, not the sums
    test::Mesh r = m;
    const double c = std::cos(0.4), s = std::sin(0.4);
    for (int v = 0; v < r.nv(); ++v) {
        double* p = &r.V[3 * v];
        const double x = p[0], y = p[1];
        p[0] = 3.5 * (c * x - s * y);
        p[1] = 3.5 * (s * x + c * y);
        p[2] *= 3.5;
    }
    const FeatureWeights w1 = bending(r, 2.5);
    std::vector<int> perm;
    const test::Mesh p = test::permuted(m, perm, 9);
    const FeatureWeights w3 = bending(p, 2.5);
    for (int v = 0; v < m.nv(); ++v) {
        EXPECT_NEAR(w0.convex[v], w1.convex[v], 1e-9);
        EXPECT_NEAR(w0.concave[v], w1.concave[v], 1e-9);
        EXPECT_NEAR(w0.convex[v], w3.convex[perm[v]], 1e-12);
        EXPECT_NEAR(w0.concave[v], w3.concave[perm[v]], 1e-12);
    }
}

TEST(BendingAtScale, TypicalBendingNormalisation)
{
    // U is the largest of kTypicalFactor x the median bending, kCreaseShare x the 99th
    // percentile of the vertices that bend (at least kFlatAngle) and kNoiseFactor x the median
    // Eq. 1 magnitude / scale^2, within [kMinimumUnit, kMaximumUnit] (no cap where that
    // percentile is at most kAlikeSpread times the median); the weights are tanh(bending / U).
    auto magnitudes = [](const FeatureWeights& w) {
        std::vector<double> m(w.convex.size());
        for (size_t i = 0; i < m.size(); ++i) m[i] = std::max(w.convex[i], w.concave[i]);
        return m;
    };
    auto rank = [](std::vector<double> x, double p) {
        const size_t k = static_cast<size_t>(std::ceil(p / 100.0 * x.size())) - 1;
        std::nth_element(x.begin(), x.begin() + k, x.end());
        return x[k];
    };
    test::Mesh noisy = test::cube(10);
    std::mt19937 rng(4);
    std::normal_distribution<double> noise(0.0, 0.15);
    for (double& x : noisy.V) x += noise(rng);
    for (const test::Mesh& m : {test::cube(12), test::cube(4), noisy}) {
        const FeatureWeights b = bending(m, 2.5), eq1 = bending(m, 0.0);
        const std::vector<double> mb = magnitudes(b), me = magnitudes(eq1);
        std::vector<double> bends;
        std::copy_if(mb.begin(), mb.end(), std::back_inserter(bends), [](double x) { return x >= kFlatAngle; });
        // No cap where the mesh bends alike everywhere (cube(4): every vertex within the ball of an edge).
        const bool alike = rank(bends, 99) <= kAlikeSpread * rank(mb, 50);
        EXPECT_EQ(alike, m.V.size() == test::cube(4).V.size());
        const double expected =
            std::clamp(std::max({kTypicalFactor * rank(mb, 50), kCreaseShare * rank(bends, 99),
                                 kNoiseFactor * rank(me, 50) / 6.25}),
                       kMinimumUnit, alike ? std::numeric_limits<double>::infinity() : kMaximumUnit);
        FeatureWeightsOptions ball;  // the defaults, with the ball on these noise-free boxes too
        ball.eq1_on_clean_cad = false;
        const FeatureWeights w = compute_feature_weights(m.V, m.F, ball);
        EXPECT_NEAR(w.scale, expected, 1e-12);
        for (size_t i = 0; i < w.convex.size(); ++i) EXPECT_NEAR(w.convex[i], std::tanh(b.convex[i] / w.scale), 1e-12);
    }
    FeatureWeightsOptions bad;
    bad.scale = -1;
    const test::Mesh m = test::cube(4);
    EXPECT_THROW(compute_feature_weights(m.V, m.F, bad), InputError);
    bad.scale = kMaximumScale * 2;
    EXPECT_THROW(compute_feature_weights(m.V, m.F, bad), InputError);
}

TEST(BendingAtScale, MortonOrderIsAPermutation)
{
    const test::Mesh m = test::cube(5);
    std::vector<int> order = morton_order(m.V);
    std::sort(order.begin(), order.end());
    for (int i = 0; i < m.nv(); ++i) EXPECT_EQ(order[i], i);
}

// NaN, infinite and huge coordinates reach morton_order before the mesh checks refuse them: a
// permutation still, with no float-to-integer conversion out of range (undefined behaviour that
// the sanitizer build reports), and the same positions in the same order for any numbering.
TEST(BendingAtScale, MortonOrderOfNonFiniteAndHugeCoordinates)
{
    const double inf = std::numeric_limits<double>::infinity();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const std::vector<std::vector<double>> cases = {
        {0, 0, 0, 1, 0, 0, 0, nan, 0, 0, 0, 1},
        {nan, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1},  // NaN on the first vertex, once the box's start
        {0, 0, 0, inf, 0, 0, 0, 1, 0, 0, 0, -inf},
        {-1e308, 0, 0, 1e308, 0, 0, 0, 1e308, 0, 0, 0, -1e308},  // offsets past DBL_MAX
        {nan, nan, nan, inf, inf, inf, -inf, -inf, -inf, nan, nan, nan},
        {1e-300, 0, 0, 0, 0, 0, 0, 2e-300, 0, 0, 0, 0},
    };
    for (const std::vector<double>& V : cases) {
        const int nv = static_cast<int>(V.size() / 3);
        std::vector<int> order = morton_order(V);
        ASSERT_EQ(static_cast<int>(order.size()), nv);
        std::vector<double> positions;
        for (int v : order) positions.insert(positions.end(), V.begin() + 3 * v, V.begin() + 3 * v + 3);
        std::sort(order.begin(), order.end());
        for (int i = 0; i < nv; ++i) EXPECT_EQ(order[i], i);
        // Reversed numbering: the same positions in the same order (NaN equal to NaN).
        std::vector<double> R;
        for (int v = nv - 1; v >= 0; --v) R.insert(R.end(), V.begin() + 3 * v, V.begin() + 3 * v + 3);
        std::vector<double> reversed;
        for (int v : morton_order(R)) reversed.insert(reversed.end(), R.begin() + 3 * v, R.begin() + 3 * v + 3);
        for (size_t i = 0; i < positions.size(); ++i)
            EXPECT_TRUE(positions[i] == reversed[i] || (std::isnan(positions[i]) && std::isnan(reversed[i]))) << i;
    }
}

namespace {

// morton_order(V) orders the vertices by the Morton order of their cells, those of the
// straightforward (x - lo) * (2^21 - 1) / extent: of every two consecutive vertices, the first's
// cell comes first (or it is the same cell).
void expect_morton_order_of_cells(const std::vector<double>& V)
{
    const int nv = static_cast<int>(V.size() / 3);
    double lo[3], hi[3];
    for (int k = 0; k < 3; ++k) lo[k] = hi[k] = V[k];
    for (int v = 0; v < nv; ++v)
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], V[3 * v + k]);
            hi[k] = std::max(hi[k], V[3 * v + k]);
        }
    const double q = 2097151.0 / std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    auto cell = [&](int v, int k) { return static_cast<std::uint64_t>((V[3 * v + k] - lo[k]) * q); };
    auto morton_less = [](std::uint64_t a, std::uint64_t b) {  // a's highest differing bit is b's
        return a < b && a < (a ^ b);
    };
    const std::vector<int> order = morton_order(V);
    ASSERT_EQ(static_cast<int>(order.size()), nv);
    for (int i = 0; i + 1 < nv; ++i) {
        const int a = order[i], b = order[i + 1];
        int top = 0;  // the axis with the highest differing bit decides, z before y before x
        for (int k = 1; k < 3; ++k)
            if (!morton_less(cell(a, k) ^ cell(b, k), cell(a, top) ^ cell(b, top))) top = k;
        if (cell(a, top) != cell(b, top)) {
            EXPECT_LT(cell(a, top), cell(b, top)) << i;
        } else {  // the same cell: by position, then by index
            const std::vector<double> pa(V.begin() + 3 * a, V.begin() + 3 * a + 3);
            const std::vector<double> pb(V.begin() + 3 * b, V.begin() + 3 * b + 3);
            EXPECT_TRUE(pa < pb || (pa == pb && a < b)) << i;
        }
    }
}

}  // namespace

TEST(BendingAtScale, MortonOrderCellsOfOrdinaryMeshes)
{
    std::vector<int> perm;
    expect_morton_order_of_cells(test::permuted(test::cube(6), perm, 3).V);
}

// The radix sort orders by the codes' top digits first and sorts runs that share them: points
// crowded into a few top cells by one far point (long runs), coincident points (runs that only
// the position and the index order), and enough random points for the keys' two threads.
TEST(BendingAtScale, MortonOrderOfCrowdedCoincidentAndManyPoints)
{
    std::vector<int> perm;
    std::vector<double> crowded = test::permuted(test::cube(8), perm, 5).V;
    for (double& x : crowded) x *= 1e-5;
    crowded.insert(crowded.end(), {1.0, 1.0, 1.0});
    expect_morton_order_of_cells(crowded);

    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<double> many;
    for (int i = 0; i < 20000; ++i)
        for (int k = 0; k < 3; ++k) many.push_back(u(rng));
    for (int i = 0; i < 300; ++i) {  // copies of earlier points
        const size_t from = 3 * (rng() % 20000);
        many.insert(many.end(), many.begin() + from, many.begin() + from + 3);
    }
    expect_morton_order_of_cells(many);
    std::vector<int> order = morton_order(many);
    std::sort(order.begin(), order.end());
    for (int i = 0; i < static_cast<int>(order.size()); ++i) ASSERT_EQ(order[i], i);
}

TEST(BendingAtScale, RadiusInTheMeshsUnits)
{
    // radius = scale x the mean edge length gives the ball of that scale; scale_used reports the
    // scale a radius amounts to; a radius beyond kMaximumScale mean edge lengths, a negative or a
    // non-finite one is refused; at scale 0 the radius is not used.
    const test::Mesh m = big_l_prism();
    FeatureWeightsOptions o;
    o.normalization = WeightNormalization::Radians;
    o.eq1_on_clean_cad = false;
    const FeatureWeights at25 = compute_feature_weights(m.V, m.F, o);
    o.radius = at25.radius;
    const FeatureWeights same = compute_feature_weights(m.V, m.F, o);
    EXPECT_EQ(same.radius, at25.radius);
    EXPECT_NEAR(same.scale_used, 2.5, 1e-12);
    for (int v = 0; v < m.nv(); ++v) EXPECT_NEAR(same.concave[v], at25.concave[v], 1e-9);
    o.radius = 2 * at25.radius;
    EXPECT_NEAR(compute_feature_weights(m.V, m.F, o).scale_used, 5.0, 1e-12);
    o.radius = at25.radius / 2.5 * (kMaximumScale + 1);
    EXPECT_THROW(compute_feature_weights(m.V, m.F, o), InputError);
    for (const double bad : {-1.0, std::numeric_limits<double>::infinity(), std::nan("")}) {
        o.radius = bad;
        EXPECT_THROW(compute_feature_weights(m.V, m.F, o), InputError);
    }
    o.radius = 2 * at25.radius;
    o.scale = 0;
    const FeatureWeights eq1 = compute_feature_weights(m.V, m.F, o);
    EXPECT_EQ(eq1.radius, 0.0);
    EXPECT_EQ(eq1.scale_used, 0.0);
}

TEST(BendingAtScale, PackedRowsOfALargeMeshGiveTheSameTensors)
{
    // From about 1M vertices (kPackRowsBytes) a measure in rows of 8 values a vertex, searched in
    // place, is packed to 6 values a vertex and the rest of its memory freed before the search. A
    // 64 x 64 patch of a rough grid and, beyond it, vertices without edges (balls of one vertex,
    // so that the test stays quick) make 2^20 vertices.
    const int side = 64, nv = 1 << 20;
    std::vector<double> V(3 * static_cast<size_t>(nv));
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int v = 0; v < nv; ++v) {
        V[3 * v] = v % side;
        V[3 * v + 1] = v / side;
        V[3 * v + 2] = v < side * side ? 0.2 * u(rng) : 0.0;
    }
    std::vector<int> F;
    for (int j = 0; j + 1 < side; ++j)
        for (int i = 0; i + 1 < side; ++i) {
            const int a = j * side + i, b = a + 1, c = a + side, d = c + 1;
            F.insert(F.end(), {a, b, d, a, d, c});
        }
    const std::vector<int> E = build_edge_topology(nv, F).edge_vertices;
    auto edges = [&]() {
        ScratchArray<int> e(E.size());
        std::copy(E.begin(), E.end(), e.data());
        return e;
    };
    ScratchArray<double> rows(8 * static_cast<size_t>(nv)), packed(kTensorComponents * static_cast<size_t>(nv));
    for (int v = 0; v < nv; ++v)
        for (int k = 0; k < 8; ++k) {
            const double x = k < kTensorComponents ? u(rng) : 99.0;  // values that the search must not read
            rows[8 * static_cast<size_t>(v) + k] = x;
            if (k < kTensorComponents) packed[kTensorComponents * static_cast<size_t>(v) + k] = x;
        }
    std::vector<int> identity(nv);
    std::iota(identity.begin(), identity.end(), 0);
    const ScratchArray<double> a = curvature_tensor_at_scale(V, edges(), std::move(rows), 8, 2.5, 2, identity);
    const ScratchArray<double> b =
        curvature_tensor_at_scale(V, edges(), std::move(packed), kTensorComponents, 2.5, 2, identity);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_TRUE(std::equal(a.data(), a.data() + a.size(), b.data()));
    // The patch's balls hold their neighbours' measure; a vertex without edges only its own.
    EXPECT_NE(a[kTensorComponents * static_cast<size_t>(side + 1)], 0.0);
}
