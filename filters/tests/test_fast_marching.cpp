// fast_marching and front_update (filters/core/fast_marching.h) against exact distances.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>
#include <vector>

#include "fast_marching.h"
#include "mesh_topology.h"
#include "test_meshes.h"

using namespace featreg;

namespace {

const double kInf = std::numeric_limits<double>::infinity();

std::vector<P3> positions(const test::Mesh& m)
{
    std::vector<P3> pos(m.nv());
    for (int v = 0; v < m.nv(); ++v) pos[v] = at(m.V, v);
    return pos;
}

// fast_marching over the whole mesh m from the given seeds.
std::vector<double> march(const test::Mesh& m, std::vector<double> seeds)
{
    const EdgeTopology topo = build_edge_topology(m.nv(), m.F);
    return fast_marching(positions(m), build_vertex_adjacency(m.nv(), topo), build_vertex_rings(m.nv(), m.F),
                         std::move(seeds));
}

// Dijkstra along the edges only, for comparison: what the triangle updates improve on.
std::vector<double> edge_distances(const test::Mesh& m, int source)
{
    const EdgeTopology topo = build_edge_topology(m.nv(), m.F);
    VertexRings none = build_vertex_rings(m.nv(), m.F);
    std::fill(none.ring_face.begin(), none.ring_face.end(), -1);  // no triangle updates
    std::vector<double> seeds(m.nv(), kInf);
    seeds[source] = 0;
    return fast_marching(positions(m), build_vertex_adjacency(m.nv(), topo), none, seeds);
}

// The unit icosphere: an icosahedron with each triangle split into four `subdivisions` times.
test::Mesh icosphere(int subdivisions)
{
    const double t = (1 + std::sqrt(5.0)) / 2;
    test::Mesh m;
    m.V = {-1, t,  0,  1, t, 0,  -1, -t, 0,  1, -t, 0, 0,  -1, t,  0,  1, t,
           0,  -1, -t, 0, 1, -t, t,  0,  -1, t, 0,  1, -t, 0,  -1, -t, 0, 1};
    m.F = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4,  11, 10, 2,  10, 7, 6, 7, 1, 8,
           3, 9,  4, 3, 4, 2, 3, 2, 6, 3, 6, 8,  3, 8,  9,  4, 9, 5, 2, 4,  11, 6,  2,  10, 8,  6, 7, 9, 8, 1};
    for (int s = 0; s < subdivisions; ++s) {
        std::map<std::pair<int, int>, int> mid;
        auto midpoint = [&](int a, int b) {
            const auto key = std::minmax(a, b);
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            const int i = m.nv();
            for (int k = 0; k < 3; ++k) m.V.push_back(0.5 * (m.V[3 * a + k] + m.V[3 * b + k]));
            mid[key] = i;
            return i;
        };
        std::vector<int> F;
        for (size_t f = 0; f < m.F.size(); f += 3) {
            const int a = m.F[f], b = m.F[f + 1], c = m.F[f + 2];
            const int ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
            F.insert(F.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
        }
        m.F = std::move(F);
    }
    for (int v = 0; v < m.nv(); ++v) {
        const double r = norm(at(m.V, v));
        for (int k = 0; k < 3; ++k) m.V[3 * v + k] /= r;
    }
    return m;
}

}  // namespace

TEST(FrontUpdate, PlanarFrontThroughATriangle)
{
    // The front d(x) = n . x with n at 60 degrees reaches w = (1, 1) through the triangle
    // ((0, 0), (1, 0), w), from inside it.
    const P3 n{std::cos(M_PI / 3), std::sin(M_PI / 3), 0};
    const P3 a{0, 0, 0}, b{1, 0, 0}, w{1, 1, 0};
    EXPECT_NEAR(front_update(w, a, b, dot(n, a), dot(n, b)), dot(n, w), 1e-14);
    // The front d(x) = x arrives at w along the edge b -> w, from outside the triangle: none.
    EXPECT_EQ(front_update(w, a, b, a.x, b.x), kInf);
    // Nor does a degenerate triangle give one.
    EXPECT_EQ(front_update(P3{2, 0, 0}, a, b, 0.0, 1.0), kInf);
}

TEST(FastMarching, PlanarFrontOnAGridIsExact)
{
    // Seeds on the left and bottom sides of a grid, at the distance from a line at 30 degrees:
    // every other vertex gets that planar front's distance to rounding.
    const int n = 30;
    const test::Mesh m = test::grid(n, n);
    const P3 dir{std::cos(M_PI / 6), std::sin(M_PI / 6), 0};
    std::vector<double> seeds(m.nv(), kInf);
    for (int v = 0; v < m.nv(); ++v)
        if (m.V[3 * v] == 0 || m.V[3 * v + 1] == 0) seeds[v] = dot(dir, at(m.V, v));
    const std::vector<double> d = march(m, seeds);
    for (int v = 0; v < m.nv(); ++v) EXPECT_NEAR(d[v], dot(dir, at(m.V, v)), 1e-9) << v;
}

TEST(FastMarching, PointSourceOnAGridAgainstEuclideanDistance)
{
    // First order: from a point source the front starts planar across the first triangles (the
    // vertex at (1, -1) gets 1 + 1 / sqrt(2), not sqrt(2)) and that error of about one edge
    // length is carried along, so the relative error falls with the distance.
    const int n = 40;
    const test::Mesh m = test::grid(n, n);
    const int source = (n / 2) * (n + 1) + n / 2;
    std::vector<double> seeds(m.nv(), kInf);
    seeds[source] = 0;
    const std::vector<double> d = march(m, seeds), edges = edge_distances(m, source);
    double worst = 0, worst_far = 0, worst_edges = 0;
    for (int v = 0; v < m.nv(); ++v) {
        const double exact = norm(at(m.V, v) - at(m.V, source));
        EXPECT_GE(d[v], exact - 1e-9);  // the planar updates never undercut a point source
        worst = std::max(worst, d[v] - exact);
        if (exact < 15) continue;
        worst_far = std::max(worst_far, (d[v] - exact) / exact);
        worst_edges = std::max(worst_edges, (edges[v] - exact) / exact);
    }
    EXPECT_LT(worst, 1.5);  // edge lengths
    EXPECT_LT(worst_far, 0.07);
    EXPECT_GT(worst_edges, 0.35);  // edges alone: up to 41% across the grid's diagonals
}

TEST(FastMarching, SphereAgainstArcLengthConvergesUnderRefinement)
{
    double previous = kInf;
    for (int subdivisions = 3; subdivisions <= 5; ++subdivisions) {
        const test::Mesh m = icosphere(subdivisions);
        std::vector<double> seeds(m.nv(), kInf);
        seeds[0] = 0;
        const std::vector<double> d = march(m, seeds);
        const P3 s = at(m.V, 0);
        const double edge = 1.1 / (1 << subdivisions);  // about the mean edge length
        double worst = 0;
        for (int v = 0; v < m.nv(); ++v) {
            const double arc = std::acos(std::clamp(dot(at(m.V, v), s), -1.0, 1.0));
            worst = std::max(worst, std::abs(d[v] - arc));
        }
        EXPECT_LT(worst, 0.6 * edge) << subdivisions;
        EXPECT_LT(worst, previous) << subdivisions;
        previous = worst;
    }
}

TEST(FastMarching, UnreachedVerticesStayInfiniteAndOutsideNeighboursAreSkipped)
{
    // Two separate grids: the seeds in the first do not reach the second.
    test::Mesh m = test::grid(3, 3);
    const int first = m.nv();
    const test::Mesh other = test::grid(3, 3);
    for (size_t i = 0; i < other.V.size(); ++i) m.V.push_back(other.V[i] + (i % 3 == 0 ? 10.0 : 0.0));
    for (int x : other.F) m.F.push_back(x + first);
    std::vector<double> seeds(m.nv(), kInf);
    seeds[0] = 0;
    const std::vector<double> d = march(m, seeds);
    for (int v = 0; v < first; ++v) EXPECT_LT(d[v], kInf);
    for (int v = first; v < m.nv(); ++v) EXPECT_EQ(d[v], kInf);

    // Ring entries < 0 (neighbours outside the domain) give no triangle update. In one square
    // (diagonal from (0, 0) to (1, 1)), from (1, 0): (0, 1) is 1 + 1 / sqrt(2) away through the
    // triangle ((0, 0), (1, 1), (0, 1)), and 2 along the edges only.
    const test::Mesh sq = test::grid(1, 1);
    const EdgeTopology topo = build_edge_topology(sq.nv(), sq.F);
    VertexRings rings = build_vertex_rings(sq.nv(), sq.F);
    std::vector<double> s(sq.nv(), kInf);
    s[1] = 0;
    const std::vector<double> through = fast_marching(positions(sq), build_vertex_adjacency(sq.nv(), topo), rings, s);
    EXPECT_NEAR(through[2], 1 + std::sqrt(0.5), 1e-12);
    for (int& x : rings.ring) x = -1;
    const std::vector<double> edges_only =
        fast_marching(positions(sq), build_vertex_adjacency(sq.nv(), topo), rings, s);
    EXPECT_EQ(edges_only[2], 2.0);
}
