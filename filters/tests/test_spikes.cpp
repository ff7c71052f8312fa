#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "feature_weights.h"
#include "mesh_topology.h"
#include "spikes.h"
#include "test_meshes.h"

using namespace featreg;

namespace {

// A 30 x 30 grid of unit cells (mean edge length about 1.14), bent gently about its centre
// (z = 0.01 (x^2 + y^2) + 0.005 x y: with the twist, no cell is planar and no edge exactly flat),
// with the given vertices raised by `height`.
test::Mesh bent_grid(const std::vector<int>& raised, double height)
{
    test::Mesh m = test::grid(30, 30);
    for (int v = 0; v < m.nv(); ++v) {
        const double x = m.V[3 * v] - 15, y = m.V[3 * v + 1] - 15;
        m.V[3 * v + 2] = 0.01 * (x * x + y * y) + 0.005 * x * y;
    }
    for (int v : raised) m.V[3 * v + 2] += height;
    return m;
}

// The spikes among the candidates, and `moved` the mesh with them on the surface (empty where
// there is none).
std::vector<int> spikes_of(const test::Mesh& m, const std::vector<int>& candidates, std::vector<double>& moved)
{
    const EdgeTopology t = build_edge_topology(m.nv(), m.F);
    const std::vector<int> found =
        find_spikes(m.V, t.edge_vertices.data(), t.num_edges(), candidates, mean_edge_length(m.V, t));
    moved = found.empty() ? std::vector<double>{}
                          : with_spikes_on_surface(m.V, t.edge_vertices.data(), t.num_edges(), found);
    return found;
}

const std::vector<int> kRaised = {31 * 8 + 8, 31 * 8 + 22, 31 * 15 + 15, 31 * 22 + 8, 31 * 22 + 22};

}  // namespace

TEST(Spikes, ARaisedVertexGoesBackToTheSurfaceAndNothingElseMoves)
{
    for (double height : {3.0, -3.0}) {
        const test::Mesh m = bent_grid({kRaised[2]}, height);
        const test::Mesh clean = bent_grid({}, 0);
        std::vector<double> moved;
        // Its neighbours as candidates too: their own fans bend, but their rings hold the spike.
        const int v = kRaised[2];
        const std::vector<int> found = spikes_of(m, {v, v + 1, v - 31, v + 31}, moved);
        ASSERT_EQ(found, std::vector<int>{v}) << height;
        ASSERT_EQ(moved.size(), m.V.size());
        for (int u = 0; u < m.nv(); ++u)
            if (u != v)
                for (int k = 0; k < 3; ++k) ASSERT_EQ(moved[3 * u + k], m.V[3 * u + k]);
        // On the bent surface (a quadric, which the rings' height field fits exactly), near where
        // it was.
        const double x = moved[3 * v] - 15, y = moved[3 * v + 1] - 15;
        EXPECT_NEAR(moved[3 * v + 2], 0.01 * (x * x + y * y) + 0.005 * x * y, 1e-9) << height;
        EXPECT_NEAR(moved[3 * v], clean.V[3 * v], 0.05);
        EXPECT_NEAR(moved[3 * v + 1], clean.V[3 * v + 1], 0.05);
    }
}

TEST(Spikes, ABumpWhoseRingRisesWithItIsNoSpike)
{
    // A cone-like bump: the vertex raised by 3, its first ring by 1.5 (a horn's tip, a cone's apex).
    test::Mesh m = bent_grid({kRaised[2]}, 3.0);
    const int v = kRaised[2];
    for (int u : {v - 1, v + 1, v - 31, v + 31, v + 32, v - 32}) m.V[3 * u + 2] += 1.5;
    std::vector<double> moved;
    EXPECT_TRUE(spikes_of(m, {v}, moved).empty());
    EXPECT_TRUE(moved.empty());
}

TEST(Spikes, NoiseAndCreasesAreNoSpikes)
{
    // Every vertex of a noisy grid (noise of 0.1 edge lengths along z), judged one at a time.
    test::Mesh m = bent_grid({}, 0);
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0.0, 0.1);
    for (int v = 0; v < m.nv(); ++v) m.V[3 * v + 2] += noise(rng);
    std::vector<double> moved;
    for (int v = 0; v < m.nv(); ++v) ASSERT_TRUE(spikes_of(m, {v}, moved).empty()) << v;
    // The corners and edges of a cube of 4 x 4 cells a side.
    const test::Mesh cube = test::cube(4);
    for (int v = 0; v < cube.nv(); ++v) ASSERT_TRUE(spikes_of(cube, {v}, moved).empty()) << v;
}

TEST(Spikes, TheWeightsOfASpikyMeshAreThoseWithoutItsSpikes)
{
    const test::Mesh spiky = bent_grid(kRaised, 3.0), clean = bent_grid({}, 0);
    FeatureWeightsOptions o;
    o.normalization = WeightNormalization::Radians;
    const FeatureWeights w = compute_feature_weights(spiky.V, spiky.F, o);
    const FeatureWeights c = compute_feature_weights(clean.V, clean.F, o);
    EXPECT_EQ(w.spikes, kRaised);
    EXPECT_TRUE(c.spikes.empty());
    const double clean_max = *std::max_element(c.convex.begin(), c.convex.end());
    const double max = *std::max_element(w.convex.begin(), w.convex.end());
    EXPECT_LT(max, clean_max + 0.05);
    o.ignore_spikes = false;
    const FeatureWeights as_is = compute_feature_weights(spiky.V, spiky.F, o);
    EXPECT_TRUE(as_is.spikes.empty());
    EXPECT_GT(*std::max_element(as_is.convex.begin(), as_is.convex.end()), 5 * clean_max);
    // Not at scale 0 (Eq. 1 exactly as printed).
    o.ignore_spikes = true;
    o.scale = 0;
    EXPECT_TRUE(compute_feature_weights(spiky.V, spiky.F, o).spikes.empty());
}
