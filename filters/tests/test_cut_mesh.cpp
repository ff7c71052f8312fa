#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "cut_mesh.h"
#include "mesh_checks.h"
#include "smooth_regions.h"
#include "test_meshes.h"
#include "vec3.h"

using namespace featreg;

namespace {

double area(const std::vector<double>& V, const std::vector<int>& F, int f)
{
    const P3 a = at(V, F[3 * f]);
    return 0.5 * norm(cross(at(V, F[3 * f + 1]) - a, at(V, F[3 * f + 2]) - a));
}

double total_area(const std::vector<double>& V, const std::vector<int>& F)
{
    double s = 0;
    for (size_t f = 0; f < F.size() / 3; ++f) s += area(V, F, static_cast<int>(f));
    return s;
}

// The raw region of a jagged disc (spikes and notches one vertex wide), smoothed by stage 3.
SmoothRegions smoothed_disc(const test::Mesh& g, const EdgeTopology& topo, double cx, double cy, double R,
                            unsigned seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> noise(-0.6, 0.6);
    std::vector<int> raw(g.nv(), -1);
    for (int v = 0; v < g.nv(); ++v)
        if (std::hypot(g.V[3 * v] - cx, g.V[3 * v + 1] - cy) <= R + noise(rng)) raw[v] = 0;
    return compute_smooth_regions(g.V, g.F, topo, raw, SmoothRegionOptions{});
}

// Checks every invariant of a cut mesh against its source and contour.
void expect_valid_cut(const test::Mesh& g, const std::vector<int>& region, const std::vector<ContourLoop>& loops,
                      const CutMesh& c)
{
    const int nf = static_cast<int>(c.F.size() / 3);
    ASSERT_EQ(c.face_region.size(), static_cast<size_t>(nf));
    ASSERT_EQ(c.source_face.size(), static_cast<size_t>(nf));
    // Same area; no face of zero area.
    const double source_area = total_area(g.V, g.F);
    EXPECT_NEAR(total_area(c.V, c.F), source_area, 1e-12 * source_area);
    double min_area = 1e300;
    for (int f = 0; f < nf; ++f) min_area = std::min(min_area, area(c.V, c.F, f));
    EXPECT_GT(min_area, 1e-12 * source_area / (g.F.size() / 3));
    // A manifold, consistently oriented refinement.
    const EdgeTopology t = build_edge_topology(static_cast<int>(c.V.size() / 3), c.F);
    for (int e = 0; e < t.num_edges(); ++e) {
        EXPECT_LE(t.edge_face_count[e], 2);
        EXPECT_FALSE(t.edge_flipped[e]);
    }
    // Faces away from the contour keep their source face's region.
    for (int f = 0; f < nf; ++f) {
        const int s = c.source_face[f];
        const int r0 = region[g.F[3 * s]], r1 = region[g.F[3 * s + 1]], r2 = region[g.F[3 * s + 2]];
        if ((r0 >= 0) == (r1 >= 0) && (r1 >= 0) == (r2 >= 0)) EXPECT_EQ(c.face_region[f], r0);
    }
    // The boundary of the inside faces (away from the mesh border) is the contour, point for point.
    std::set<std::array<long long, 3>> contour, boundary;
    const double q = 1e9 / 60;  // positions rounded to 1e-9 of the grid's size
    auto key = [&](P3 p) {
        return std::array<long long, 3>{std::llround(p.x * q), std::llround(p.y * q), std::llround(p.z * q)};
    };
    for (const ContourLoop& l : loops)
        for (size_t i = 0; i < l.edges.size(); ++i)
            contour.insert(key(l.t[i] * at(g.V, l.inside_vertex[i]) + (1 - l.t[i]) * at(g.V, l.outside_vertex[i])));
    for (int e = 0; e < t.num_edges(); ++e) {
        if (t.edge_face_count[e] != 2) continue;
        if ((c.face_region[t.edge_faces[2 * e]] >= 0) == (c.face_region[t.edge_faces[2 * e + 1]] >= 0)) continue;
        boundary.insert(key(at(c.V, t.edge_vertices[2 * e])));
        boundary.insert(key(at(c.V, t.edge_vertices[2 * e + 1])));
    }
    // Every boundary vertex is a contour point; without snapped points, every contour point is on
    // the boundary too (a snapped point may leave a region touching a vertex only).
    for (const auto& p : boundary) EXPECT_TRUE(contour.count(p));
    if (c.snapped == 0) EXPECT_EQ(boundary, contour);
}

}  // namespace

TEST(CutMesh, SmoothedJaggedDiscsAreExactMeshRegions)
{
    const test::Mesh g = test::grid(60, 60);
    const EdgeTopology topo = check_triangle_mesh(g.V, g.F);
    for (unsigned seed = 1; seed <= 3; ++seed) {
        const SmoothRegions s = smoothed_disc(g, topo, 30, 30, 18, seed);
        const CutMesh c = cut_mesh_along_contour(g.V, g.F, topo, s.region, s.loops);
        EXPECT_GT(c.cut_faces, 100);
        EXPECT_EQ(c.source_vertices, g.nv());
        EXPECT_EQ(c.point_t.size() + g.nv(), c.V.size() / 3);
        expect_valid_cut(g, s.region, s.loops, c);
        // The cut points interpolate their edge.
        for (size_t i = 0; i < c.point_t.size(); ++i) {
            const P3 p = at(c.V, g.nv() + static_cast<int>(i));
            const P3 e = c.point_t[i] * at(g.V, c.point_inside[i]) + (1 - c.point_t[i]) * at(g.V, c.point_outside[i]);
            EXPECT_LT(norm(p - e), 1e-12);
        }
    }
}

TEST(CutMesh, RegionOnTheBorderGivesOpenChains)
{
    const test::Mesh g = test::grid(40, 40);
    const EdgeTopology topo = check_triangle_mesh(g.V, g.F);
    const SmoothRegions s = smoothed_disc(g, topo, 0, 20, 12, 7);
    ASSERT_FALSE(s.loops.empty());
    ASSERT_FALSE(s.loops[0].closed);
    expect_valid_cut(g, s.region, s.loops, cut_mesh_along_contour(g.V, g.F, topo, s.region, s.loops));
}

TEST(CutMesh, PointsAtTheEndsOfTheirEdgesAreSnapped)
{
    const test::Mesh g = test::grid(40, 40);
    const EdgeTopology topo = check_triangle_mesh(g.V, g.F);
    SmoothRegions s = smoothed_disc(g, topo, 20, 20, 10, 3);
    // Every third point at t = 1 (the inside vertex), every third at t = 0, one at 1 - 1e-12.
    int n = 0;
    for (ContourLoop& l : s.loops)
        for (double& t : l.t) t = (n++ % 3 == 0) ? 1.0 : (n % 3 == 0 ? 0.0 : t);
    s.loops[0].t[1] = 1 - 1e-12;
    const CutMesh c = cut_mesh_along_contour(g.V, g.F, topo, s.region, s.loops);
    EXPECT_GE(c.snapped, n / 3 * 2);
    for (double t : c.point_t) {
        EXPECT_GT(t, kCutSnap);
        EXPECT_LT(t, 1 - kCutSnap);
    }
    expect_valid_cut(g, s.region, s.loops, c);
}

TEST(CutMesh, ClosedSurfaceAndUncutRegions)
{
    const test::Mesh m = test::cube(6);
    const EdgeTopology topo = check_triangle_mesh(m.V, m.F);
    // No region: the source itself.
    std::vector<int> none(m.nv(), -1);
    const CutMesh c0 = cut_mesh_along_contour(m.V, m.F, topo, none, {});
    EXPECT_EQ(c0.F, m.F);
    EXPECT_EQ(c0.cut_faces, 0);
    // The top half of the cube as one region, smoothed.
    std::vector<int> raw(m.nv(), -1);
    double zmin = 1e300, zmax = -1e300;
    for (int v = 0; v < m.nv(); ++v) zmin = std::min(zmin, m.V[3 * v + 2]), zmax = std::max(zmax, m.V[3 * v + 2]);
    for (int v = 0; v < m.nv(); ++v)
        if (m.V[3 * v + 2] > 0.5 * (zmin + zmax)) raw[v] = 0;
    const SmoothRegions s = compute_smooth_regions(m.V, m.F, topo, raw, SmoothRegionOptions{});
    const CutMesh c = cut_mesh_along_contour(m.V, m.F, topo, s.region, s.loops);
    EXPECT_GT(c.cut_faces, 0);
    const double a = total_area(m.V, m.F);
    EXPECT_NEAR(total_area(c.V, c.F), a, 1e-12 * a);
}

TEST(CutMesh, LabelsWithoutTheirContourAreRefused)
{
    const test::Mesh g = test::grid(10, 10);
    const EdgeTopology topo = check_triangle_mesh(g.V, g.F);
    std::vector<int> region(g.nv(), -1);
    region[55] = 0;
    EXPECT_THROW(cut_mesh_along_contour(g.V, g.F, topo, region, {}), InputError);
    EXPECT_THROW(cut_mesh_along_contour(g.V, g.F, topo, std::vector<int>(3, -1), {}), InputError);
}
