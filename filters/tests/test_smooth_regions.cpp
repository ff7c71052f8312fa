#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "mesh_checks.h"
#include "mesh_geometry.h"
#include "smooth_regions.h"
#include "test_meshes.h"

using namespace featreg;

namespace {

// A jagged disc on a grid: the vertices within R + noise of the centre, the noise uniform in
// [-amplitude, amplitude] edge lengths per vertex, so that the boundary has one-vertex spikes and notches.
std::vector<int> jagged_disc(const test::Mesh& g, double cx, double cy, double R, unsigned seed, double amplitude = 0.6)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> noise(-amplitude, amplitude);
    std::vector<int> region(g.nv(), -1);
    for (int v = 0; v < g.nv(); ++v) {
        const double r = std::hypot(g.V[3 * v] - cx, g.V[3 * v + 1] - cy);
        if (r <= R + noise(rng)) region[v] = 0;
    }
    return region;
}

double turning(const std::vector<double>& V, const ContourLoop& l)
{
    const int n = static_cast<int>(l.edges.size());
    auto P = [&](int i, int k) {
        i = (i + n) % n;
        return l.t[i] * V[3 * l.inside_vertex[i] + k] + (1 - l.t[i]) * V[3 * l.outside_vertex[i] + k];
    };
    double s = 0;
    for (int i = 0; i < n; ++i) {
        const double ax = P(i, 0) - P(i - 1, 0), ay = P(i, 1) - P(i - 1, 1);
        const double bx = P(i + 1, 0) - P(i, 0), by = P(i + 1, 1) - P(i, 1);
        const double a = std::atan2(ax * by - ay * bx, ax * bx + ay * by);
        s += a * a;
    }
    return s;
}

}  // namespace

const ContourLoop& longest(const std::vector<ContourLoop>& loops)
{
    return *std::max_element(loops.begin(), loops.end(), [](const ContourLoop& a, const ContourLoop& b) {
        return a.edges.size() < b.edges.size();
    });
}

TEST(SmoothRegions, JaggedDiscIsSmoothedAndStaysClose)
{
    const test::Mesh g = test::grid(60, 60);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    for (unsigned seed = 1; seed <= 3; ++seed) {
        const auto raw = jagged_disc(g, 30, 30, 18, seed);
        std::vector<std::uint8_t> in(g.nv());
        double raw_area = 0;
        for (int v = 0; v < g.nv(); ++v) raw_area += in[v] = raw[v] >= 0;
        const double before = turning(g.V, longest(trace_contour(g.F, t, in)));  // all t = 0.5
        double previous_internal = 1e300;
        for (double alpha : {0.0, 0.1, 0.2, 0.3, 0.5}) {
            SmoothRegionOptions o;
            o.alpha = alpha;
            const SmoothRegions s = compute_smooth_regions(g.V, g.F, t, raw, o);
            int diff = 0;
            for (int v = 0; v < g.nv(); ++v) diff += (s.region[v] >= 0) != in[v];
            const double after = turning(g.V, longest(s.loops));
            if (alpha == 0.2) {  // the paper's default (Table 2, Buddha row)
                EXPECT_GE(before / after, 5.0) << "seed " << seed;
                EXPECT_LT(diff / raw_area, 0.05) << "seed " << seed;
            }
            EXPECT_LE(s.internal_after, previous_internal * (1 + 1e-9)) << "alpha " << alpha;
            previous_internal = s.internal_after;
            EXPECT_TRUE(s.converged);
        }
    }
}

TEST(Contour, SingleVertexRegionHasOneClosedLoop)
{
    const test::Mesh g = test::grid(6, 6);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    std::vector<std::uint8_t> in(g.nv(), 0);
    in[3 * 7 + 3] = 1;  // an interior vertex of valence 6
    const auto loops = trace_contour(g.F, t, in);
    ASSERT_EQ(loops.size(), 1u);
    EXPECT_TRUE(loops[0].closed);
    EXPECT_EQ(loops[0].edges.size(), 6u);
    for (int v : loops[0].inside_vertex) EXPECT_EQ(v, 3 * 7 + 3);
}

TEST(Contour, RegionOnTheBorderGivesAnOpenChain)
{
    const test::Mesh g = test::grid(6, 6);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    std::vector<std::uint8_t> in(g.nv(), 0);
    for (int v = 0; v < g.nv(); ++v) in[v] = g.V[3 * v] <= 2;  // a band along x = 0
    const auto loops = trace_contour(g.F, t, in);
    ASSERT_EQ(loops.size(), 1u);
    EXPECT_FALSE(loops[0].closed);
}

TEST(Contour, AnnulusGivesTwoLoops)
{
    const test::Mesh g = test::grid(12, 12);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    std::vector<std::uint8_t> in(g.nv(), 0);
    for (int v = 0; v < g.nv(); ++v) {
        const double r = std::hypot(g.V[3 * v] - 6, g.V[3 * v + 1] - 6);
        in[v] = r >= 2 && r <= 4.5;
    }
    const auto loops = trace_contour(g.F, t, in);
    ASSERT_EQ(loops.size(), 2u);
    EXPECT_TRUE(loops[0].closed && loops[1].closed);
}

TEST(SmoothRegions, AlphaZeroKeepsTheRawRegion)
{
    const test::Mesh g = test::grid(30, 30);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    const auto raw = jagged_disc(g, 15, 15, 8, 1);
    SmoothRegionOptions o;
    o.alpha = 0;
    const SmoothRegions s = compute_smooth_regions(g.V, g.F, t, raw, o);
    EXPECT_EQ(s.region, raw);
    EXPECT_EQ(s.removed + s.added, 0);
    EXPECT_NEAR(s.internal_before, s.internal_after, 1e-9 * s.internal_before);
}

TEST(SmoothRegions, GivenVertexAreasAndAdjacencyGiveTheSameRegions)
{
    // vertex_area as the all-stages filter passes it: the result of the stage's own; a wrong size
    // is refused.
    const test::Mesh g = test::grid(40, 40);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    const auto raw = jagged_disc(g, 20, 20, 11, 2, 1.2);
    const std::vector<double> area = vertex_areas(g.V, g.F);
    const SmoothRegions own = compute_smooth_regions(g.V, g.F, t, raw, {});
    const SmoothRegions given = compute_smooth_regions(g.V, g.F, t, raw, {}, {}, nullptr, &area);
    EXPECT_EQ(given.region, own.region);
    EXPECT_EQ(given.energy_after, own.energy_after);
    // and the vertex adjacency, through which the vertex rings are then found
    const VertexAdjacency adjacency = build_vertex_adjacency(g.nv(), t);
    const SmoothRegions with_graph = compute_smooth_regions(g.V, g.F, t, raw, {}, {}, &adjacency, &area);
    EXPECT_EQ(with_graph.region, own.region);
    EXPECT_EQ(with_graph.energy_after, own.energy_after);
    EXPECT_EQ(with_graph.rounds, own.rounds);
    // and the mean edge length, the unit of the energies
    const double mean_edge = mean_edge_length(g.V, t);
    const SmoothRegions with_unit = compute_smooth_regions(g.V, g.F, t, raw, {}, {}, &adjacency, &area, mean_edge);
    EXPECT_EQ(with_unit.region, own.region);
    EXPECT_EQ(with_unit.energy_after, own.energy_after);
    EXPECT_NE(compute_smooth_regions(g.V, g.F, t, raw, {}, {}, &adjacency, &area, 2 * mean_edge).internal_before,
              own.internal_before);
    const std::vector<double> short_area(area.begin(), area.end() - 1);
    EXPECT_THROW(compute_smooth_regions(g.V, g.F, t, raw, {}, {}, nullptr, &short_area), InputError);
}

TEST(SmoothRegions, SmoothingLowersTheInternalEnergy)
{
    const test::Mesh g = test::grid(40, 40);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    const auto raw = jagged_disc(g, 20, 20, 11, 2, 1.2);  // strong noise: spikes worth removing
    const SmoothRegions s = compute_smooth_regions(g.V, g.F, t, raw, {});
    EXPECT_TRUE(s.converged);
    EXPECT_LT(s.energy_after, s.energy_before);
    EXPECT_LT(s.internal_after, s.internal_before);
    EXPECT_GT(s.removed + s.added, 0);
    ASSERT_GE(s.loops.size(), 1u);  // the disc, and the specks and holes that the noise made
    for (const ContourLoop& l : s.loops) EXPECT_EQ(l.region, 0);
}

TEST(SmoothRegions, ThinBandsKeepTheirLengthAndMostOfTheirArea)
{
    // Bands one and two vertices wide, a small blob and a diagonal band: no region loses more
    // than 25% of its area or goes below 10 vertices, and every band keeps both of its ends.
    const test::Mesh g = test::grid(50, 50);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    std::vector<int> raw(g.nv(), -1);
    auto at = [](int x, int y) { return y * 51 + x; };
    for (int x = 5; x <= 40; ++x) raw[at(x, 10)] = 0;                                   // one vertex wide
    for (int x = 5; x <= 40; ++x) raw[at(x, 20)] = raw[at(x, 21)] = 1;                  // two wide
    for (int x = 5; x <= 35; ++x) raw[at(x, x / 3 + 30)] = raw[at(x, x / 3 + 31)] = 2;  // stepped
    for (int y = 44; y <= 46; ++y)
        for (int x = 20; x <= 23; ++x) raw[at(x, y)] = 3;  // 12 vertices
    SmoothRegionOptions o;
    o.alpha = 1.0;  // all smoothness, no fidelity: the strongest pull to shrink
    const SmoothRegions s = compute_smooth_regions(g.V, g.F, t, raw, o);
    std::vector<int> before(4, 0), after(4, 0);
    for (int v = 0; v < g.nv(); ++v) {
        if (raw[v] >= 0) ++before[raw[v]];
        if (s.region[v] >= 0) ++after[s.region[v]];
    }
    for (int r = 0; r < 4; ++r) {
        EXPECT_GE(after[r], 0.75 * before[r]) << r;  // a grid's interior vertices have equal areas
        EXPECT_GE(after[r], 10) << r;
    }
    for (int r : {0, 1}) {
        const int y = r == 0 ? 10 : 20;
        EXPECT_EQ(s.region[at(5, y)] == r || s.region[at(5, y + 1)] == r, true) << r;
        EXPECT_EQ(s.region[at(40, y)] == r || s.region[at(40, y + 1)] == r, true) << r;
    }
}
