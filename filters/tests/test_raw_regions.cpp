#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>

#include "components.h"
#include "mesh_checks.h"
#include "mesh_geometry.h"
#include "raw_regions.h"
#include "test_meshes.h"

using namespace featreg;

namespace {

// Weights on a 40 x 40 grid: 1 inside the given discs (centre x, centre y, radius), 0 elsewhere,
// plus a small deterministic ripple so that the weights are not two-valued.
std::vector<double> discs(const test::Mesh& g, const std::vector<std::array<double, 3>>& d)
{
    std::vector<double> u(g.nv());
    for (int v = 0; v < g.nv(); ++v) {
        const double x = g.V[3 * v], y = g.V[3 * v + 1];
        u[v] = 0.05 * std::sin(0.7 * x + 1.3 * y);
        for (const auto& c : d)
            if (std::hypot(x - c[0], y - c[1]) <= c[2]) u[v] = 1.0 + 0.05 * std::cos(x);
    }
    return u;
}

RawRegions run(const test::Mesh& g, const std::vector<double>& u, RawRegionOptions o = {})
{
    return compute_raw_regions(g.V, g.F, check_triangle_mesh_graph(g.V, g.F), u, o);
}

}  // namespace

TEST(RawRegions, ThreeDiscsGiveThreeRegions)
{
    const test::Mesh g = test::grid(40, 40);
    const auto u = discs(g, {{{8, 8, 4}}, {{30, 10, 5}}, {{20, 30, 6}}});
    const RawRegions r = run(g, u);
    EXPECT_TRUE(r.converged);
    EXPECT_EQ(r.regions, 3);
    for (int v = 0; v < g.nv(); ++v) EXPECT_EQ(r.region[v] >= 0, u[v] > 0.5) << v;
    // Numbered by decreasing area: the disc of radius 6 first.
    EXPECT_EQ(r.region[30 * 41 + 20], 0);
    EXPECT_LE(r.energy_final, r.energy_initial + 1e-12);
    EXPECT_NEAR(r.c1, 1.0, 0.06);
    EXPECT_NEAR(r.c2, 0.0, 0.06);
}

TEST(RawRegions, GivenVertexAreasGiveTheSameRegions)
{
    // The all-stages filter passes one vertex_areas for all its stages: the same result as when
    // the stage computes them; an array of the wrong size is refused.
    const test::Mesh g = test::grid(40, 40);
    const auto u = discs(g, {{{8, 8, 4}}, {{30, 10, 5}}});
    const VertexGraph graph = check_triangle_mesh_graph(g.V, g.F);
    const std::vector<double> area = vertex_areas(g.V, g.F);
    const RawRegions own = compute_raw_regions(g.V, g.F, graph, u, {});
    const RawRegions given = compute_raw_regions(g.V, g.F, graph, u, {}, {}, &area);
    EXPECT_EQ(given.region, own.region);
    EXPECT_EQ(given.energy_final, own.energy_final);
    const std::vector<double> short_area(area.begin(), area.end() - 1);
    EXPECT_THROW(compute_raw_regions(g.V, g.F, graph, u, {}, {}, &short_area), InputError);
}

TEST(RawRegions, ThresholdAboveEveryWeightGivesNoRegion)
{
    const test::Mesh g = test::grid(20, 20);
    const auto u = discs(g, {{{10, 10, 4}}});
    RawRegionOptions o;
    o.T = 1.2;
    const RawRegions r = run(g, u, o);
    EXPECT_EQ(r.regions, 0);
    EXPECT_EQ(r.candidates, 0);
    EXPECT_TRUE(r.converged);
}

TEST(RawRegions, SpecksRemovedAndHolesFilled)
{
    const test::Mesh g = test::grid(40, 40);
    // A large disc with a one-vertex hole, and a one-vertex speck far away.
    auto u = discs(g, {{{20, 20, 10}}});
    u[20 * 41 + 20] = 0.0;  // hole
    u[3 * 41 + 36] = 1.0;   // speck
    RawRegionOptions o;
    o.min_region_area = 0.002;  // a vertex is 1/1600 of the area
    o.max_hole_area = 0.002;
    RawRegions r = run(g, u, o);
    EXPECT_EQ(r.regions, 1);
    EXPECT_EQ(r.region[20 * 41 + 20], 0);  // filled
    EXPECT_EQ(r.region[3 * 41 + 36], -1);  // removed
    EXPECT_EQ(r.removed_regions, 1);
    EXPECT_EQ(r.filled_holes, 1);
    EXPECT_LT(r.phi[20 * 41 + 20], 0);  // the level set itself is the raw evolution result

    o.min_region_area = o.max_hole_area = 0;  // no noise removal by area: the vertex floor alone
    r = run(g, u, o);
    EXPECT_EQ(r.regions, 1);               // the one-vertex speck is below 10 vertices
    EXPECT_EQ(r.region[20 * 41 + 20], 0);  // and so is the one-vertex hole

    o.min_region_vertices = 0;  // no noise removal at all
    r = run(g, u, o);
    EXPECT_EQ(r.regions, 2);
    EXPECT_EQ(r.region[20 * 41 + 20], -1);

    // The floor is absolute: a 9-vertex speck goes, a 10-vertex one stays, at any area share.
    auto w = discs(g, {{{20, 20, 10}}});
    for (int x = 0; x < 9; ++x) w[2 * 41 + 30 + x] = 1.0;   // 9 vertices in a row
    for (int x = 0; x < 10; ++x) w[37 * 41 + 5 + x] = 1.0;  // 10 vertices in a row
    o = RawRegionOptions{};
    o.min_region_area = o.max_hole_area = 0;
    r = run(g, w, o);
    EXPECT_EQ(r.regions, 2);
    EXPECT_EQ(r.region[2 * 41 + 30], -1);
    EXPECT_GE(r.region[37 * 41 + 5], 0);
}

TEST(RawRegions, HoleReachingTheBorderIsNotFilled)
{
    const test::Mesh g = test::grid(20, 20);
    std::vector<double> u(g.nv(), 1.0);
    u[0] = 0.0;  // a corner vertex: outside, touching the mesh border
    u[1] = 0.01;
    RawRegionOptions o;
    o.max_hole_area = 0.5;
    const RawRegions r = run(g, u, o);
    EXPECT_EQ(r.region[0], -1);
    EXPECT_EQ(r.filled_holes, 0);
}

TEST(RawRegions, OnlyHolesOfOneRegionBelowTheLimitAreFilled)
{
    // A ring (radius 8 to 11) with a one-vertex hole, around an island (radius 3) or not.
    const test::Mesh g = test::grid(40, 40);
    const int c = 20 * 41 + 20, gap = 20 * 41 + 25, pin = 20 * 41 + 29;
    auto weights = [&](bool island) {
        std::vector<double> u(g.nv());
        for (int v = 0; v < g.nv(); ++v) {
            const double x = g.V[3 * v], y = g.V[3 * v + 1], r = std::hypot(x - 20, y - 20);
            u[v] = 0.05 * std::sin(0.7 * x + 1.3 * y);
            if ((r >= 8 && r <= 11) || (island && r <= 3)) u[v] = 1.0 + 0.05 * std::cos(x);
        }
        u[pin] = 0.0;
        return u;
    };
    RawRegionOptions o;
    o.min_region_area = 0;
    o.max_hole_area = 0.5;
    // The gap between the ring and the island touches both: never filled. The background reaches
    // the border: never filled either.
    RawRegions r = run(g, weights(true), o);
    EXPECT_EQ(r.regions, 2);
    EXPECT_EQ(r.filled_holes, 1);
    EXPECT_EQ(r.region[pin], 0);  // the ring, the larger region
    EXPECT_EQ(r.region[c], 1);
    EXPECT_EQ(r.region[gap], -1);
    EXPECT_EQ(r.region[0], -1);

    // Without the island, the gap is a hole of the ring: filled when its area is below the limit.
    const std::vector<double> u = weights(false);
    const std::vector<double> area = vertex_areas(g.V, g.F);
    double total = 0, hole = 0;
    for (int v = 0; v < g.nv(); ++v) {
        total += area[v];
        if (std::hypot(g.V[3 * v] - 20, g.V[3 * v + 1] - 20) < 8) hole += area[v];
    }
    r = run(g, u, o);
    EXPECT_EQ(r.regions, 1);
    EXPECT_EQ(r.filled_holes, 2);
    EXPECT_EQ(r.region[c], 0);
    EXPECT_EQ(r.region[gap], 0);
    o.max_hole_area = hole / total * (1 + 1e-9);
    r = run(g, u, o);
    EXPECT_EQ(r.filled_holes, 2);
    EXPECT_EQ(r.region[gap], 0);
    o.max_hole_area = hole / total * (1 - 1e-9);
    r = run(g, u, o);
    EXPECT_EQ(r.filled_holes, 1);  // only the one-vertex hole
    EXPECT_EQ(r.region[pin], 0);
    EXPECT_EQ(r.region[gap], -1);
    EXPECT_EQ(r.region[c], -1);
}

TEST(RawRegions, RegionsAreTheNumberedComponentsOfTheSelection)
{
    // The all-stages filter gives stage 3 stage 2's regions as they are, where the stage 3 filter
    // numbers the components of the selection it reads (label_components_by_weight): the two must
    // be the same. Random weights: many regions, small ones removed, holes filled, some regions
    // touching the border.
    const test::Mesh g = test::grid(60, 50);
    const VertexGraph graph = check_triangle_mesh_graph(g.V, g.F);
    const std::vector<double> area = vertex_areas(g.V, g.F);
    std::mt19937 rng(11);
    int removed = 0, filled = 0;
    for (int trial = 0; trial < 6; ++trial) {
        // Discs and rings (whose holes the hole filling takes) at random, some over the border or
        // touching each other, with noise, which makes small regions for the noise removal.
        std::uniform_real_distribution<double> unit(0, 1);
        std::vector<double> u(g.nv());
        for (double& x : u) x = 0.45 * unit(rng);
        for (int d = 0; d < 10; ++d) {
            const double cx = 60 * unit(rng), cy = 50 * unit(rng), R = 2 + 4 * unit(rng);
            const double hole = d % 3 == 0 ? 0.5 * R : -1;
            for (int v = 0; v < g.nv(); ++v) {
                const double t = std::hypot(g.V[3 * v] - cx, g.V[3 * v + 1] - cy);
                if (t <= R && t > hole) u[v] = 0.8 + 0.2 * unit(rng);
            }
        }
        RawRegionOptions o;
        o.max_hole_area = 0.002 * (trial + 1);
        const RawRegions r = compute_raw_regions(g.V, g.F, graph, u, o, {}, &area);
        std::vector<std::uint8_t> selected(g.nv());
        for (int v = 0; v < g.nv(); ++v) selected[v] = r.region[v] >= 0;
        int count = 0;
        EXPECT_EQ(label_components_by_weight(graph.adjacency, selected, area, count), r.region) << trial;
        EXPECT_EQ(count, r.regions) << trial;
        EXPECT_GT(r.regions, 3) << trial;
        removed += r.removed_regions;
        filled += r.filled_holes;
    }
    EXPECT_GT(removed, 0);
    EXPECT_GT(filled, 0);
}

TEST(Components, NumberingByWeightDoesNotDependOnTheLabels)
{
    const test::Mesh g = test::grid(30, 20);
    const VertexAdjacency adj = build_vertex_adjacency(g.nv(), check_triangle_mesh(g.V, g.F));
    std::mt19937 rng(5);
    std::vector<std::uint8_t> member(g.nv());
    std::vector<double> weight(g.nv());
    for (int v = 0; v < g.nv(); ++v) {
        member[v] = rng() % 3 == 0;
        weight[v] = 1.0 + rng() % 2;  // small integers: components with equal totals
    }
    int count = 0;
    const std::vector<int> expected = label_components_by_weight(adj, member, weight, count);
    EXPECT_GT(count, 20);
    // The same components under other labels, with gaps.
    int n = 0;
    std::vector<int> label = label_components(adj, member, n);
    std::vector<int> other(n);
    std::iota(other.begin(), other.end(), 0);
    std::shuffle(other.begin(), other.end(), rng);
    for (int& l : label)
        if (l >= 0) l = 3 * other[l] + 1;
    int renumbered = 0;
    number_components_by_weight(label, weight, renumbered);
    EXPECT_EQ(renumbered, count);
    EXPECT_EQ(label, expected);
}

TEST(RawRegions, RejectsBadOptionsAndWeights)
{
    const test::Mesh g = test::grid(5, 5);
    const VertexGraph t = check_triangle_mesh_graph(g.V, g.F);
    const auto u = discs(g, {{{2, 2, 1}}});
    auto with = [&](auto change) {
        RawRegionOptions o;
        change(o);
        return o;
    };
    EXPECT_THROW(compute_raw_regions(g.V, g.F, t, u, with([](auto& o) { o.dt = 0; })), InputError);
    EXPECT_THROW(compute_raw_regions(g.V, g.F, t, u, with([](auto& o) { o.lambda1 = -1; })), InputError);
    EXPECT_THROW(compute_raw_regions(g.V, g.F, t, u, with([](auto& o) { o.max_iterations = 0; })), InputError);
    EXPECT_THROW(compute_raw_regions(g.V, g.F, t, std::vector<double>(g.nv(), 0.3), {}), InputError);
    std::vector<double> nan = u;
    nan[3] = std::nan("");
    EXPECT_THROW(compute_raw_regions(g.V, g.F, t, nan, {}), InputError);
}

TEST(VertexAreas, SumToMeshArea)
{
    const test::Mesh g = test::grid(7, 3);
    double sum = 0;
    for (double a : vertex_areas(g.V, g.F)) sum += a;
    EXPECT_NEAR(sum, 21.0, 1e-12);
}
