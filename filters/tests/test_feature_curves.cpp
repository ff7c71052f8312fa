#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <random>
#include <set>

#include "feature_curves.h"
#include "mesh_checks.h"
#include "mesh_geometry.h"
#include "test_meshes.h"

using namespace featreg;

namespace {

struct Vec {
    double x, y, z;
};
Vec operator-(Vec a, Vec b)
{
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
Vec operator+(Vec a, Vec b)
{
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
Vec operator*(double s, Vec a)
{
    return {s * a.x, s * a.y, s * a.z};
}
double dot(Vec a, Vec b)
{
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
double len(Vec a)
{
    return std::sqrt(dot(a, a));
}
Vec vtx(const std::vector<double>& V, int i)
{
    return {V[3 * i], V[3 * i + 1], V[3 * i + 2]};
}
Vec pt(const FeatureCurve& c, int i)
{
    return {c.points[3 * i], c.points[3 * i + 1], c.points[3 * i + 2]};
}

// Distance from p to triangle (a, b, c), by the plane and the three edges.
double triangle_distance(Vec p, Vec a, Vec b, Vec c)
{
    const Vec n = {(b.y - a.y) * (c.z - a.z) - (b.z - a.z) * (c.y - a.y),
                   (b.z - a.z) * (c.x - a.x) - (b.x - a.x) * (c.z - a.z),
                   (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)};
    const double nn = len(n);
    const Vec un = (1 / nn) * n;
    const double h = dot(p - a, un);
    const Vec q = p - h * un;  // projection on the plane
    auto side = [&](Vec u, Vec v) {
        const Vec e = v - u, w = q - u;
        const Vec cr = {e.y * w.z - e.z * w.y, e.z * w.x - e.x * w.z, e.x * w.y - e.y * w.x};
        return dot(cr, n);
    };
    if (side(a, b) >= 0 && side(b, c) >= 0 && side(c, a) >= 0) return std::fabs(h);
    auto seg = [&](Vec u, Vec v) {
        const Vec e = v - u;
        const double s = std::clamp(dot(p - u, e) / dot(e, e), 0.0, 1.0);
        return len(p - (u + s * e));
    };
    return std::min({seg(a, b), seg(b, c), seg(c, a)});
}

double surface_distance(const test::Mesh& m, Vec p)
{
    double d = 1e300;
    for (size_t f = 0; f < m.F.size() / 3; ++f)
        d = std::min(d, triangle_distance(p, vtx(m.V, m.F[3 * f]), vtx(m.V, m.F[3 * f + 1]), vtx(m.V, m.F[3 * f + 2])));
    return d;
}

double curve_length(const FeatureCurve& c)
{
    const int n = static_cast<int>(c.vertices.size());
    double s = 0;
    for (int i = 0; i + 1 < n; ++i) s += len(pt(c, i + 1) - pt(c, i));
    if (c.closed && n > 2) s += len(pt(c, 0) - pt(c, n - 1));
    return s;
}

// I(C) of Eq. 17-19 for a polyline given as points.
double internal_energy(const std::vector<Vec>& p, bool closed)
{
    const int n = static_cast<int>(p.size());
    auto P = [&](int i) { return p[((i % n) + n) % n]; };
    double e = 0;
    for (int i = 0; i < (closed ? n : n - 1); ++i) e += dot(P(i) - P(i + 1), P(i) - P(i + 1));
    for (int i = closed ? 0 : 1; i < (closed ? n : n - 1); ++i) {
        const Vec k = P(i + 1) - 2.0 * P(i) + P(i - 1);
        e += dot(k, k);
    }
    return e;
}

// A flat grid lifted into a tent along the line y = c: z = h max(0, 1 - |y - c| / w).
test::Mesh tent(int n, int m, double c, double w, double h)
{
    test::Mesh g = test::grid(n, m);
    for (int v = 0; v < g.nv(); ++v) g.V[3 * v + 2] = h * std::max(0.0, 1 - std::fabs(g.V[3 * v + 1] - c) / w);
    return g;
}

double segment_distance_2d(double px, double py, double ax, double ay, double bx, double by)
{
    const double ex = bx - ax, ey = by - ay;
    const double s = std::clamp(((px - ax) * ex + (py - ay) * ey) / (ex * ex + ey * ey), 0.0, 1.0);
    return std::hypot(px - ax - s * ex, py - ay - s * ey);
}

struct Segment2 {
    double ax, ay, bx, by;
};

// Region = vertices within `half_width` of the union of the segments; u0 = 1 - d / (half_width + 1).
void strips(const test::Mesh& g, const std::vector<Segment2>& segs, double half_width, std::vector<int>& region,
            std::vector<double>& u0)
{
    region.assign(g.nv(), -1);
    u0.assign(g.nv(), 0.0);
    for (int v = 0; v < g.nv(); ++v) {
        double d = 1e300;
        for (const Segment2& s : segs)
            d = std::min(d, segment_distance_2d(g.V[3 * v], g.V[3 * v + 1], s.ax, s.ay, s.bx, s.by));
        if (d <= half_width + 1e-9) region[v] = 0;
        u0[v] = std::max(0.0, 1 - d / (half_width + 1));
    }
}

// Invariants of every result: the skeleton lies in the regions, is non-empty in every non-empty
// region, one vertex wide (no removable vertex left, no triangle at an ordinary point), every
// skeleton vertex has a curve id, consecutive curve vertices are mesh neighbours, points lie on
// the surface, and ends and junctions stay at their vertices.
void check_invariants(const test::Mesh& m, const std::vector<int>& region, const FeatureCurves& r)
{
    const int nv = m.nv();
    const EdgeTopology t = build_edge_topology(nv, m.F);
    const VertexAdjacency adj = build_vertex_adjacency(nv, t);
    const VertexRings rings = build_vertex_rings(nv, m.F);
    const double L = mean_edge_length(m.V, t);
    std::vector<double> reach(nv, 0.0);  // the longest edge at each vertex: the star's radius
    for (int e = 0; e < t.num_edges(); ++e) {
        const int a = t.edge_vertices[2 * e], b = t.edge_vertices[2 * e + 1];
        const double l = len(vtx(m.V, a) - vtx(m.V, b));
        reach[a] = std::max(reach[a], l);
        reach[b] = std::max(reach[b], l);
    }
    std::set<int> regions, skeleton_regions;
    for (int v = 0; v < nv; ++v) {
        if (region[v] >= 0) regions.insert(region[v]);
        if (r.skeleton[v]) {
            ASSERT_GE(region[v], 0) << v;
            skeleton_regions.insert(region[v]);
            EXPECT_GE(r.curve[v], 0) << v;
            EXPECT_LT(r.curve[v], static_cast<int>(r.curves.size()));
        } else {
            EXPECT_EQ(r.curve[v], -1) << v;
        }
        if (region[v] < 0) {
            EXPECT_EQ(r.skeleton_weight[v], 0.0);
        }
    }
    EXPECT_EQ(regions, skeleton_regions);
    auto in = [&](int v, int w) { return r.skeleton[w] && region[w] == region[v]; };
    for (int v = 0; v < nv; ++v) {
        if (!r.skeleton[v] || rings.kind[v] == VertexRings::Irregular) continue;
        // Not removable: the test of the peeling, written again here.
        const int b = rings.offsets[v], e = rings.offsets[v + 1];
        bool prev = rings.kind[v] == VertexRings::Closed ? in(v, rings.ring[e - 1]) : false;
        int n_in = 0, changes = 0;
        for (int j = b; j < e; ++j) {
            const bool cur = in(v, rings.ring[j]);
            n_in += cur;
            changes += cur != prev;
            prev = cur;
        }
        if (rings.kind[v] == VertexRings::Open) changes += prev;
        EXPECT_FALSE(n_in >= 2 && changes == 2) << "removable skeleton vertex " << v;
        // No triangle at a vertex with two skeleton neighbours.
        std::vector<int> nb;
        for (int j = adj.offsets[v]; j < adj.offsets[v + 1]; ++j)
            if (in(v, adj.adj[j])) nb.push_back(adj.adj[j]);
        if (nb.size() == 2) {
            EXPECT_LT(t.find_edge(nb[0], nb[1]), 0) << "skeleton triangle at ordinary vertex " << v;
        }
    }
    double total = 0;
    for (const FeatureCurve& c : r.curves) {
        const int n = static_cast<int>(c.vertices.size());
        ASSERT_GE(n, 1);
        ASSERT_EQ(c.points.size(), 3 * c.vertices.size());
        for (int i = 0; i < n; ++i) {
            EXPECT_TRUE(r.skeleton[c.vertices[i]]);
            EXPECT_EQ(region[c.vertices[i]], c.region);
            if (i + 1 < n) {
                EXPECT_GE(t.find_edge(c.vertices[i], c.vertices[i + 1]), 0);
            }
            if (rings.offsets[c.vertices[i]] < rings.offsets[c.vertices[i] + 1]) {  // not unreferenced
                EXPECT_LE(surface_distance(m, pt(c, i)), 1e-9 * L) << "point off the surface";
            }
            EXPECT_LE(len(pt(c, i) - vtx(m.V, c.vertices[i])), reach[c.vertices[i]] * (1 + 1e-12))
                << "point outside the star of its vertex";
        }
        if (c.closed && n > 2) {
            EXPECT_GE(t.find_edge(c.vertices[n - 1], c.vertices[0]), 0);
        }
        auto at_vertex = [&](int i) { EXPECT_LE(len(pt(c, i) - vtx(m.V, c.vertices[i])), 1e-12 * L); };
        if (!c.closed) {
            at_vertex(0);
            at_vertex(n - 1);
        } else if (c.start_junction >= 0) {
            at_vertex(0);
            EXPECT_EQ(c.start_junction, c.end_junction);
        }
        EXPECT_LT(c.start_junction, r.junctions);
        EXPECT_LT(c.end_junction, r.junctions);
        total += curve_length(c);
    }
    EXPECT_NEAR(total, r.total_length, 1e-9 * std::max(1.0, total));
}

std::vector<double> constant(int n, double value)
{
    return std::vector<double>(n, value);
}

}  // namespace

TEST(FeatureCurves, RidgeGivesOneCurveOnTheCrest)
{
    const double c = 10, w = 3, h = 2;
    const test::Mesh g = tent(40, 20, c, w, h);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    const double L = mean_edge_length(g.V, t);
    std::vector<int> region(g.nv(), -1);
    std::vector<double> u0(g.nv(), 0.0);
    for (int v = 0; v < g.nv(); ++v) {
        const double x = g.V[3 * v], y = g.V[3 * v + 1];
        u0[v] = std::max(0.0, 1 - std::fabs(y - c) / w);
        if (std::fabs(y - c) <= 2 && x >= 5 && x <= 35) region[v] = 0;
    }
    const FeatureCurves r = compute_feature_curves(g.V, g.F, t, region, u0, {});
    check_invariants(g, region, r);
    ASSERT_EQ(r.curves.size(), 1u);
    EXPECT_EQ(r.junctions, 0);
    const FeatureCurve& fc = r.curves[0];
    EXPECT_FALSE(fc.closed);
    EXPECT_EQ(fc.start_junction, -1);
    EXPECT_EQ(fc.end_junction, -1);
    for (size_t i = 0; i < fc.vertices.size(); ++i) {
        const Vec p = pt(fc, static_cast<int>(i));
        EXPECT_LE(std::hypot(p.y - c, p.z - h), 0.5 * L) << "point " << i;
    }
    const double x0 = pt(fc, 0).x, x1 = pt(fc, static_cast<int>(fc.vertices.size()) - 1).x;
    EXPECT_NEAR(std::min(x0, x1), 5.0, 1.0);
    EXPECT_NEAR(std::max(x0, x1), 35.0, 1.0);
    EXPECT_NEAR(r.total_length, 30.0, 2.0);
}

TEST(FeatureCurves, GivenVertexAreasGiveTheSameCurves)
{
    // vertex_area as the all-stages filter passes it: the curves of the stage's own areas (the
    // aspect rule reads them); a wrong size is refused.
    const test::Mesh g = tent(40, 20, 10, 3, 2);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    std::vector<int> region(g.nv(), -1);
    std::vector<double> u0(g.nv(), 0.0);
    for (int v = 0; v < g.nv(); ++v) {
        const double x = g.V[3 * v], y = g.V[3 * v + 1];
        u0[v] = std::max(0.0, 1 - std::fabs(y - 10) / 3);
        if (std::fabs(y - 10) <= 2 && x >= 5 && x <= 35) region[v] = 0;
    }
    const std::vector<double> area = vertex_areas(g.V, g.F);
    const FeatureCurves own = compute_feature_curves(g.V, g.F, t, region, u0, {});
    const FeatureCurves given = compute_feature_curves(g.V, g.F, t, region, u0, {}, {}, &area);
    EXPECT_EQ(given.curve, own.curve);
    ASSERT_EQ(given.curves.size(), own.curves.size());
    for (size_t i = 0; i < own.curves.size(); ++i) EXPECT_EQ(given.curves[i].points, own.curves[i].points);
    // and the mean edge length, the unit of the curves' minimum length: the stage's own gives the
    // same curves; one 20 times longer makes the curve too short to keep.
    const double mean_edge = mean_edge_length(g.V, t);
    const FeatureCurves with_unit = compute_feature_curves(g.V, g.F, t, region, u0, {}, {}, &area, mean_edge);
    EXPECT_EQ(with_unit.curve, own.curve);
    ASSERT_FALSE(own.curves.empty());
    EXPECT_TRUE(compute_feature_curves(g.V, g.F, t, region, u0, {}, {}, &area, 20 * mean_edge).curves.empty());
    const std::vector<double> short_area(area.begin(), area.end() - 1);
    EXPECT_THROW(compute_feature_curves(g.V, g.F, t, region, u0, {}, {}, &short_area), InputError);
}

TEST(FeatureCurves, DiagonalStripAgainstTheTriangulationIsSmoothed)
{
    // A strip along the anti-diagonal x + y = 40, which the grid's diagonals (i, j)-(i+1, j+1) do
    // not follow: the skeleton is a staircase, the smoothed curve is much closer to the line.
    const test::Mesh g = test::grid(40, 40);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    std::vector<int> region;
    std::vector<double> u0;
    strips(g, {{8, 32, 32, 8}}, 2.5, region, u0);
    const FeatureCurves r = compute_feature_curves(g.V, g.F, t, region, u0, {});
    check_invariants(g, region, r);
    ASSERT_EQ(r.curves.size(), 1u);
    const FeatureCurve& fc = r.curves[0];
    const int n = static_cast<int>(fc.vertices.size());
    // The spread of x + y over the middle half of the curve (away from its fixed end points):
    // the staircase alternates between two diagonals.
    auto spread = [&](bool smoothed) {
        double s1 = 0, s2 = 0;
        int count = 0;
        for (int i = n / 4; i < 3 * n / 4; ++i, ++count) {
            const Vec p = smoothed ? pt(fc, i) : vtx(g.V, fc.vertices[i]);
            s1 += p.x + p.y;
            s2 += (p.x + p.y) * (p.x + p.y);
        }
        const double m = s1 / count;
        return std::sqrt(std::max(0.0, s2 / count - m * m));
    };
    EXPECT_GT(spread(false), 0.4);
    EXPECT_LT(spread(true), 0.05) << "the smoothed curve is straight";
    std::vector<Vec> raw, smooth;
    for (int i = 0; i < n; ++i) {
        raw.push_back(vtx(g.V, fc.vertices[i]));
        smooth.push_back(pt(fc, i));
        EXPECT_LE(std::fabs(smooth.back().x + smooth.back().y - 40) / std::sqrt(2.0), 0.75);
    }
    EXPECT_LT(internal_energy(smooth, false), 0.8 * internal_energy(raw, false));
}

TEST(FeatureCurves, BandCurvesRunOnToTheEndsOfTheirRegions)
{
    // Bands 5 wide, along an axis and against the triangulation's diagonals, skeletonised by the
    // distance to the boundary alone (omega 0; as where the weights fade at a crease's end): the
    // peeling stops the skeleton about a half-width short of each tip, at the centre of the
    // capsule's round end; extended, each end reaches within an edge or two of the tip, still on
    // the band's axis.
    const test::Mesh g = test::grid(40, 40);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    struct Case {
        Segment2 s;
        double tip;  // the region's extent from the segment's middle along it: half its length + 2.5
    };
    for (const Case& c : {Case{{8, 20, 32, 20}, 14.5}, Case{{10, 30, 30, 10}, 14.142 + 2.5}}) {
        std::vector<int> region;
        std::vector<double> u0;
        strips(g, {c.s}, 2.5, region, u0);
        const double mx = (c.s.ax + c.s.bx) / 2, my = (c.s.ay + c.s.by) / 2;
        const double len = std::hypot(c.s.bx - c.s.ax, c.s.by - c.s.ay);
        const double dx = (c.s.bx - c.s.ax) / len, dy = (c.s.by - c.s.ay) / len;
        double reach[2] = {0, 0};
        for (bool extend : {false, true}) {
            FeatureCurveOptions o;
            o.omega = 0;
            o.extend_curve_ends = extend;
            const FeatureCurves r = compute_feature_curves(g.V, g.F, t, region, u0, o);
            check_invariants(g, region, r);
            ASSERT_EQ(r.curves.size(), 1u);
            double far = 0;
            for (size_t i = 0; i < r.curves[0].points.size() / 3; ++i) {
                const Vec p = pt(r.curves[0], static_cast<int>(i));
                far = std::max(far, std::fabs((p.x - mx) * dx + (p.y - my) * dy));
                EXPECT_LE(std::fabs(-(p.x - mx) * dy + (p.y - my) * dx), 0.75) << "on the axis";
            }
            reach[extend] = far;
        }
        // 13 -> 14 along the axis, 14.8 -> 16.3 against the diagonals
        EXPECT_GE(reach[1], reach[0] + 0.9);
        EXPECT_GT(reach[1], c.tip - 1.0);
        EXPECT_LE(reach[1], c.tip);
    }
}

TEST(FeatureCurves, YShapeGivesThreeCurvesAtOneJunction)
{
    const test::Mesh g = test::grid(60, 60);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    const double cx = 30.3, cy = 29.6, R = 22, pi = std::acos(-1.0);
    std::vector<Segment2> arms;
    std::vector<Vec> tips;
    for (double a : {90.0, 210.0, 330.0}) {
        const double x = cx + R * std::cos(a * pi / 180), y = cy + R * std::sin(a * pi / 180);
        arms.push_back({cx, cy, x, y});
        tips.push_back({x, y, 0});
    }
    std::vector<int> region;
    std::vector<double> u0;
    strips(g, arms, 2.5, region, u0);
    for (const std::vector<double>& weights : {u0, constant(g.nv(), 1.0)}) {  // crest-ness; medial axis only
        const FeatureCurves r = compute_feature_curves(g.V, g.F, t, region, weights, {});
        check_invariants(g, region, r);
        ASSERT_EQ(r.curves.size(), 3u);
        EXPECT_EQ(r.junctions, 1);
        std::set<int> tips_reached;
        for (const FeatureCurve& c : r.curves) {
            EXPECT_FALSE(c.closed);
            EXPECT_EQ(c.start_junction, 0);  // from the junction to an end point
            EXPECT_EQ(c.end_junction, -1);
            const Vec j = pt(c, 0);
            EXPECT_LE(std::hypot(j.x - cx, j.y - cy), 2.5);
            const Vec e = pt(c, static_cast<int>(c.vertices.size()) - 1);
            for (int a = 0; a < 3; ++a)
                if (std::hypot(e.x - tips[a].x, e.y - tips[a].y) <= 2.5) tips_reached.insert(a);
            EXPECT_NEAR(curve_length(c), R, 3.0);
        }
        EXPECT_EQ(tips_reached.size(), 3u);
    }
}

TEST(FeatureCurves, AnnulusGivesOneClosedLoop)
{
    const test::Mesh g = test::grid(50, 50);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    const double cx = 25.2, cy = 24.7, R = 15;
    std::vector<int> region(g.nv(), -1);
    std::vector<double> u0(g.nv(), 0.0);
    for (int v = 0; v < g.nv(); ++v) {
        const double d = std::fabs(std::hypot(g.V[3 * v] - cx, g.V[3 * v + 1] - cy) - R);
        if (d <= 2.5) region[v] = 0;
        u0[v] = 1 - d / 3.5;
    }
    for (const std::vector<double>& weights : {u0, constant(g.nv(), 0.5)}) {
        const FeatureCurves r = compute_feature_curves(g.V, g.F, t, region, weights, {});
        check_invariants(g, region, r);
        ASSERT_EQ(r.curves.size(), 1u);
        EXPECT_EQ(r.junctions, 0);
        const FeatureCurve& c = r.curves[0];
        EXPECT_TRUE(c.closed);
        for (size_t i = 0; i < c.vertices.size(); ++i) {
            const Vec p = pt(c, static_cast<int>(i));
            EXPECT_NEAR(std::hypot(p.x - cx, p.y - cy), R, 1.5);
        }
        // The squared lengths of Eq. 18 shrink a loop, by less than one edge length.
        const double circle = 2 * std::acos(-1.0) * R;
        EXPECT_GT(curve_length(c), 0.9 * circle);
        EXPECT_LT(curve_length(c), 1.05 * circle);
    }
}

TEST(FeatureCurves, CubeEdgesGiveTwelveCurvesMeetingAtEightJunctions)
{
    const int n = 8;
    const test::Mesh m = test::cube(n);
    const EdgeTopology t = check_triangle_mesh(m.V, m.F);
    std::vector<int> region(m.nv(), -1);
    std::vector<double> u0(m.nv(), 0.0);
    for (int v = 0; v < m.nv(); ++v) {
        double depth[3];
        for (int a = 0; a < 3; ++a) depth[a] = std::min(m.V[3 * v + a], n - m.V[3 * v + a]);
        std::sort(depth, depth + 3);  // depth[0] == 0: the vertex is on a face
        if (depth[1] <= 1) region[v] = 0;
        u0[v] = 1 - depth[1] / 2;
    }
    const FeatureCurves r = compute_feature_curves(m.V, m.F, t, region, u0, {});
    check_invariants(m, region, r);
    ASSERT_EQ(r.curves.size(), 12u);
    EXPECT_EQ(r.junctions, 8);
    std::vector<int> ends(r.junctions, 0);
    for (const FeatureCurve& c : r.curves) {
        EXPECT_FALSE(c.closed);
        ASSERT_GE(c.start_junction, 0);
        ASSERT_GE(c.end_junction, 0);
        EXPECT_NE(c.start_junction, c.end_junction);
        ++ends[c.start_junction];
        ++ends[c.end_junction];
        EXPECT_NEAR(curve_length(c), n, 1.0);
        // Junction points near the cube's corners (the region is widest one step from a corner,
        // so that is where the medial axis weight peaks), every point near a cube edge.
        for (int i : {0, static_cast<int>(c.vertices.size()) - 1})
            for (double x : {pt(c, i).x, pt(c, i).y, pt(c, i).z}) EXPECT_TRUE(x <= 1 || x >= n - 1) << x;
        for (size_t i = 0; i < c.vertices.size(); ++i) {
            double depth[3] = {pt(c, int(i)).x, pt(c, int(i)).y, pt(c, int(i)).z};
            for (double& d : depth) d = std::min(d, n - d);
            std::sort(depth, depth + 3);
            EXPECT_LE(depth[1], 1.0);
        }
    }
    for (int j = 0; j < r.junctions; ++j) EXPECT_EQ(ends[j], 3) << "junction " << j;
    // One connected network.
    const VertexAdjacency adj = build_vertex_adjacency(m.nv(), t);
    std::vector<int> seen(m.nv(), 0), stack;
    int start = -1, count = 0, total = 0;
    for (int v = 0; v < m.nv(); ++v)
        if (r.skeleton[v]) {
            ++total;
            if (start < 0) start = v;
        }
    stack.push_back(start);
    seen[start] = 1;
    while (!stack.empty()) {
        const int v = stack.back();
        stack.pop_back();
        ++count;
        for (int j = adj.offsets[v]; j < adj.offsets[v + 1]; ++j)
            if (r.skeleton[adj.adj[j]] && !seen[adj.adj[j]]) {
                seen[adj.adj[j]] = 1;
                stack.push_back(adj.adj[j]);
            }
    }
    EXPECT_EQ(count, total);
}

TEST(FeatureCurves, SpurPruningRemovesShortBranchesAndNothingLonger)
{
    // A long strip along y = 20 with side branches of lengths 3, 8 and 6 (edge lengths; the mean
    // edge length of the grid is (2 + sqrt 2) / 3 = 1.138, so 2.6, 7.0 and 5.3 mean edge lengths).
    const test::Mesh g = test::grid(60, 40);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    const double L = mean_edge_length(g.V, t);
    EXPECT_NEAR(L, (2 + std::sqrt(2.0)) / 3, 0.005);  // the border edges shift it a little
    const double xb[3] = {15, 30, 45}, lb[3] = {3, 8, 6};
    std::vector<Segment2> segs = {{3, 20, 57, 20}};
    for (int b = 0; b < 3; ++b) segs.push_back({xb[b], 20, xb[b], 20 + lb[b]});
    std::vector<int> region;
    std::vector<double> u0;
    strips(g, segs, 2.0, region, u0);
    auto tip = [&](int b) { return static_cast<int>(20 + lb[b]) * 61 + static_cast<int>(xb[b]); };
    struct Case {
        double min_spur;
        bool kept[3];
        size_t curves;
        int junctions;
    };
    for (const Case& k : {Case{0.0, {true, true, true}, 7, 3}, Case{3.5, {false, true, true}, 5, 2},
                          Case{6.0, {false, true, false}, 3, 1}, Case{7.5, {false, false, false}, 1, 0}}) {
        FeatureCurveOptions o;
        o.min_spur_length = k.min_spur;
        o.spur_width_factor = 0;  // the plain length test
        const FeatureCurves r = compute_feature_curves(g.V, g.F, t, region, u0, o);
        check_invariants(g, region, r);
        for (int b = 0; b < 3; ++b)
            EXPECT_EQ(r.skeleton[tip(b)] != 0, k.kept[b]) << "branch " << b << ", min " << k.min_spur;
        EXPECT_EQ(r.curves.size(), k.curves) << "min " << k.min_spur;
        EXPECT_EQ(r.junctions, k.junctions) << "min " << k.min_spur;
        // The strip's ends are never pruned (they are longer than every threshold here).
        EXPECT_TRUE(r.skeleton[20 * 61 + 3]);
        EXPECT_TRUE(r.skeleton[20 * 61 + 57]);
        for (const FeatureCurve& c : r.curves)
            if (c.start_junction >= 0 && c.end_junction < 0 && pt(c, int(c.vertices.size()) - 1).y > 20.5) {
                EXPECT_GE(curve_length(c), k.min_spur * L) << "a branch shorter than the threshold survived";
            }
    }
}

TEST(FeatureCurves, TwigsOfALongCurveGoBelowTheMinimumCurveLength)
{
    // A long strip along y = 20 with side branches of 5 and 8 edge lengths (4.4 and 7.0 mean edge
    // lengths): both stick out by more than min_spur_length (3), but the first is a twig of two
    // long curves, shorter than min_curve_length (5), so it goes and its junction's two curves
    // become one; min_curve_length 0 keeps it.
    const test::Mesh g = test::grid(60, 40);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    std::vector<int> region;
    std::vector<double> u0;
    strips(g, {{3, 20, 57, 20}, {20, 20, 20, 25}, {40, 20, 40, 28}}, 2.0, region, u0);
    FeatureCurveOptions o;
    o.spur_width_factor = 0;  // the plain length test
    for (const double min_length : {5.0, 0.0}) {
        o.min_curve_length = min_length;
        const FeatureCurves r = compute_feature_curves(g.V, g.F, t, region, u0, o);
        check_invariants(g, region, r);
        const bool twigs_go = min_length > 0;
        EXPECT_EQ(r.skeleton[25 * 61 + 20] != 0, !twigs_go) << "min " << min_length;
        EXPECT_TRUE(r.skeleton[28 * 61 + 40]);
        EXPECT_EQ(r.curves.size(), twigs_go ? 3u : 5u) << "min " << min_length;
        EXPECT_EQ(r.junctions, twigs_go ? 1 : 2) << "min " << min_length;
    }
}

TEST(FeatureCurves, JunctionsJoinedByAShortLinkAreOneCrossing)
{
    // Branches up at x = 30 and down at x = 32 off a strip along y = 20: two junctions two edges
    // apart. Below min_curve_length the link between them goes into one junction, where the
    // four curves meet; min_curve_length 0 keeps the link as a fifth curve.
    const test::Mesh g = test::grid(60, 40);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    const double L = mean_edge_length(g.V, t);
    std::vector<int> region;
    std::vector<double> u0;
    strips(g, {{3, 20, 57, 20}, {30, 20, 30, 34}, {32, 20, 32, 6}}, 2.0, region, u0);
    FeatureCurveOptions o;
    for (const double min_length : {5.0, 0.0}) {
        o.min_curve_length = min_length;
        const FeatureCurves r = compute_feature_curves(g.V, g.F, t, region, u0, o);
        check_invariants(g, region, r);
        if (min_length > 0) {
            ASSERT_EQ(r.curves.size(), 4u);
            EXPECT_EQ(r.junctions, 1);
            for (const FeatureCurve& c : r.curves) {
                EXPECT_GE(curve_length(c), 5 * L);
                EXPECT_EQ(c.start_junction, 0);  // each curve leaves the crossing
                EXPECT_EQ(c.end_junction, -1);
            }
        } else {
            EXPECT_EQ(r.curves.size(), 5u);
            EXPECT_EQ(r.junctions, 2);
        }
    }
}

TEST(FeatureCurves, WidthTermRemovesSpursInsideAWideRegion)
{
    // A wide disc with a linear u0 and omega = 0.5: the peeling front sweeps across the disc, and
    // every corner of the boundary staircase that becomes an end point grows a spur. They lie
    // inside the region's width (u1 drops along them by about their length), so the width term
    // removes them; the plain length test keeps them.
    const test::Mesh g = test::grid(60, 60);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    const double cx = 30.2, cy = 29.7;
    std::vector<int> region(g.nv(), -1);
    std::vector<double> u0(g.nv());
    for (int v = 0; v < g.nv(); ++v) {
        if (std::hypot(g.V[3 * v] - cx, g.V[3 * v + 1] - cy) < 25) region[v] = 0;
        u0[v] = g.V[3 * v] / 60;
    }
    FeatureCurveOptions o;
    o.omega = 0.5;
    o.spur_width_factor = 0;
    o.min_curve_aspect = 0;  // the disc is round: with the aspect rule it keeps no curve at all
    const FeatureCurves plain = compute_feature_curves(g.V, g.F, t, region, u0, o);
    o.spur_width_factor = 1;
    const FeatureCurves width = compute_feature_curves(g.V, g.F, t, region, u0, o);
    check_invariants(g, region, plain);
    check_invariants(g, region, width);
    EXPECT_GE(plain.curves.size(), 5u);
    EXPECT_LE(width.curves.size(), 2u);
    EXPECT_LT(width.total_length, 0.3 * plain.total_length);
    // What is left runs from the centre towards the side of larger u0, where k peaks.
    for (int v = 0; v < g.nv(); ++v)
        if (width.skeleton[v]) {
            EXPECT_GE(g.V[3 * v], cx - 2);
            EXPECT_NEAR(g.V[3 * v + 1], cy, 3);
        }
}

TEST(FeatureCurves, AWebInARoundRegionSpansADiameterAndGoes)
{
    // The disc of the test above without the width term grows a web of spurs (a tree): judged by
    // its longest path rather than its total length, it is as long as the disc is wide, and the
    // default min_curve_aspect drops it.
    const test::Mesh g = test::grid(60, 60);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    std::vector<int> region(g.nv(), -1);
    std::vector<double> u0(g.nv());
    for (int v = 0; v < g.nv(); ++v) {
        if (std::hypot(g.V[3 * v] - 30.2, g.V[3 * v + 1] - 29.7) < 25) region[v] = 0;
        u0[v] = g.V[3 * v] / 60;
    }
    FeatureCurveOptions o;
    o.omega = 0.5;
    o.spur_width_factor = 0;
    o.min_curve_aspect = 0;
    const FeatureCurves web = compute_feature_curves(g.V, g.F, t, region, u0, o);
    ASSERT_GE(web.curves.size(), 5u);
    double total = 0;
    for (const FeatureCurve& c : web.curves) total += curve_length(c);
    const double area = std::acos(-1.0) * 25 * 25;
    EXPECT_GT(2 * 25 * total, 2.5 * area) << "by its total length the web would stay";
    o.min_curve_aspect = FeatureCurveOptions{}.min_curve_aspect;
    const FeatureCurves r = compute_feature_curves(g.V, g.F, t, region, u0, o);
    EXPECT_EQ(r.curves.size(), 0u);
    EXPECT_EQ(std::count(r.skeleton.begin(), r.skeleton.end(), 1), 0);
    EXPECT_EQ(r.dropped_curves, static_cast<int>(web.curves.size()));
}

TEST(FeatureCurves, JunctionTrianglesAreOneJunctionAndThinOutWithTheirBranch)
{
    // A T on the grid: the branch x = 30 leaves the strip y = 20 where the grid's diagonal
    // (29, 20)-(30, 21) closes a triangle of three skeleton vertices, each with three skeleton
    // neighbours: none can go without cutting a branch off, so the three are one junction.
    const test::Mesh g = test::grid(60, 40);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    std::vector<int> region;
    std::vector<double> u0;
    strips(g, {{5, 20, 55, 20}, {30, 20, 30, 34}}, 2.0, region, u0);
    auto id = [](int x, int y) { return y * 61 + x; };
    auto skeleton_triangles = [&](const FeatureCurves& r) {
        int count = 0;
        for (size_t f = 0; f < g.F.size() / 3; ++f)
            count += r.skeleton[g.F[3 * f]] && r.skeleton[g.F[3 * f + 1]] && r.skeleton[g.F[3 * f + 2]];
        return count;
    };
    FeatureCurveOptions o;
    o.spur_width_factor = 0;
    const FeatureCurves r = compute_feature_curves(g.V, g.F, t, region, u0, o);
    check_invariants(g, region, r);
    EXPECT_EQ(skeleton_triangles(r), 1);
    EXPECT_TRUE(r.skeleton[id(29, 20)] && r.skeleton[id(30, 20)] && r.skeleton[id(30, 21)]);
    ASSERT_EQ(r.curves.size(), 3u);
    EXPECT_EQ(r.junctions, 1);
    for (const FeatureCurve& c : r.curves) {
        EXPECT_EQ(c.start_junction, 0);
        EXPECT_EQ(c.vertices.front(), id(30, 20));  // the cluster's centre: one junction point
    }
    for (int v : {id(29, 20), id(30, 20), id(30, 21)}) EXPECT_EQ(r.curve[v], 0);  // the smallest id there
    // Without the branch (pruned), the peeling resumes and the triangle loses a vertex.
    o.min_spur_length = 20;
    const FeatureCurves p = compute_feature_curves(g.V, g.F, t, region, u0, o);
    check_invariants(g, region, p);
    EXPECT_EQ(skeleton_triangles(p), 0);
    ASSERT_EQ(p.curves.size(), 1u);
    EXPECT_EQ(p.junctions, 0);
    EXPECT_EQ(p.pruned_spurs, 1);
    for (int v = 0; v < g.nv(); ++v)
        if (p.skeleton[v]) {
            EXPECT_LE(g.V[3 * v + 1], 21.0);
        }
}

TEST(FeatureCurves, LoopThroughAJunction)
{
    // A ring with a radial strip: a loop that starts and ends at the junction, and one branch.
    const test::Mesh g = test::grid(60, 60);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    const double cx = 25.2, cy = 29.7, R = 12;
    std::vector<int> region;
    std::vector<double> u0;
    strips(g, {{cx + R, cy, 56, cy}}, 2.0, region, u0);
    for (int v = 0; v < g.nv(); ++v) {
        const double d = std::fabs(std::hypot(g.V[3 * v] - cx, g.V[3 * v + 1] - cy) - R);
        if (d <= 2.0) region[v] = 0;
        u0[v] = std::max(u0[v], 1 - d / 3);
    }
    const FeatureCurves r = compute_feature_curves(g.V, g.F, t, region, u0, {});
    check_invariants(g, region, r);
    ASSERT_EQ(r.curves.size(), 2u);
    EXPECT_EQ(r.junctions, 1);
    const FeatureCurve& loop = r.curves[0];  // the longer
    EXPECT_TRUE(loop.closed);
    EXPECT_EQ(loop.start_junction, 0);
    EXPECT_EQ(loop.end_junction, 0);
    EXPECT_GT(curve_length(loop), 0.9 * 2 * std::acos(-1.0) * R);  // shrunk by less than an edge
    EXPECT_LT(curve_length(loop), 1.05 * 2 * std::acos(-1.0) * R);
    const FeatureCurve& branch = r.curves[1];
    EXPECT_FALSE(branch.closed);
    EXPECT_EQ(branch.start_junction, 0);
    EXPECT_EQ(branch.end_junction, -1);
    EXPECT_EQ(branch.vertices.front(), loop.vertices.front());
    EXPECT_NEAR(pt(branch, int(branch.vertices.size()) - 1).x, 56, 1.0);
}

TEST(FeatureCurves, NonManifoldAndUnreferencedVertices)
{
    // Two grids sharing one corner vertex (a bowtie: a non-manifold vertex), plus an unreferenced
    // vertex; everything is one region.
    int shared = -1;
    test::Mesh a = test::bowtie_grids(shared);
    a.V.insert(a.V.end(), {-5.0, -5.0, 0.0});  // unreferenced
    const EdgeTopology t = check_triangle_mesh(a.V, a.F);
    const VertexRings rings = build_vertex_rings(a.nv(), a.F);
    ASSERT_EQ(rings.kind[shared], VertexRings::Irregular);
    std::vector<int> region(a.nv(), 0);
    FeatureCurveOptions keep_all;
    keep_all.min_curve_length = 0;  // the one-point curve of the unreferenced vertex stays
    keep_all.min_curve_aspect = 0;
    const FeatureCurves r = compute_feature_curves(a.V, a.F, t, region, constant(a.nv(), 1.0), keep_all);
    check_invariants(a, region, r);
    EXPECT_EQ(r.skeleton[shared], 1);      // never removed
    EXPECT_EQ(r.skeleton[a.nv() - 1], 1);  // a region of its own component: kept
    bool single = false;
    for (const FeatureCurve& c : r.curves) single |= c.vertices == std::vector<int>{a.nv() - 1};
    EXPECT_TRUE(single);
}

TEST(FeatureCurves, WholeComponentIsNeverPruned)
{
    // A small plus sign: four arms of two vertices around a centre, every arm a short spur.
    const test::Mesh g = test::grid(20, 20);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    std::vector<int> region(g.nv(), -1);
    const int c = 10 * 21 + 10;
    region[c] = 0;
    for (int d : {1, 2}) region[c + d] = region[c - d] = region[c + 21 * d] = region[c - 21 * d] = 0;
    FeatureCurveOptions o;
    o.min_spur_length = 10;
    o.min_curve_length = 0;  // the curve is 4 edges long
    o.min_curve_aspect = 0;
    const FeatureCurves r = compute_feature_curves(g.V, g.F, t, region, constant(g.nv(), 1.0), o);
    check_invariants(g, region, r);
    // The two longest arms stay as one curve through the centre.
    ASSERT_EQ(r.curves.size(), 1u);
    EXPECT_EQ(r.curves[0].vertices.size(), 5u);
    EXPECT_EQ(r.junctions, 0);
}

TEST(FeatureCurves, InvariantUnderScalingRotationAndReordering)
{
    // A jittered grid and weights with a little noise (no ties in k), a T of strips and a ring.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> jitter(-0.2, 0.2), noise(0, 0.02);
    test::Mesh a = test::grid(40, 40);
    for (double& x : a.V) x += jitter(rng);
    for (int v = 0; v < a.nv(); ++v) a.V[3 * v + 2] = 0.3 * std::sin(0.2 * a.V[3 * v]) + 0.05 * jitter(rng);
    std::vector<int> region;
    std::vector<double> u0;
    strips(a, {{4, 10, 36, 10}, {20, 10, 20, 25}}, 2.0, region, u0);
    for (int v = 0; v < a.nv(); ++v) {
        const double d = std::fabs(std::hypot(a.V[3 * v] - 20, a.V[3 * v + 1] - 30) - 6);
        if (d <= 2) {
            region[v] = 1;
            u0[v] = 1 - d / 3;
        }
        u0[v] += noise(rng);
    }
    // b = a scaled, rotated, its vertices permuted, its faces shuffled and their corners rotated.
    const double s = 3.7, th = 0.7, ph = 0.3;
    const double R[3][3] = {{std::cos(th), -std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph)},
                            {std::sin(th), std::cos(th) * std::cos(ph), -std::cos(th) * std::sin(ph)},
                            {0, std::sin(ph), std::cos(ph)}};
    std::vector<int> perm(a.nv());
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), rng);  // a vertex v of a is perm[v] in b
    test::Mesh b;
    b.V.resize(a.V.size());
    std::vector<int> region_b(a.nv());
    std::vector<double> u0_b(a.nv());
    for (int v = 0; v < a.nv(); ++v) {
        for (int i = 0; i < 3; ++i)
            b.V[3 * perm[v] + i] = s * (R[i][0] * a.V[3 * v] + R[i][1] * a.V[3 * v + 1] + R[i][2] * a.V[3 * v + 2]);
        region_b[perm[v]] = region[v];
        u0_b[perm[v]] = u0[v];
    }
    std::vector<int> faces(a.F.size() / 3);
    std::iota(faces.begin(), faces.end(), 0);
    std::shuffle(faces.begin(), faces.end(), rng);
    for (int f : faces) {
        const int r0 = f % 3;
        for (int k = 0; k < 3; ++k) b.F.push_back(perm[a.F[3 * f + (k + r0) % 3]]);
    }
    const EdgeTopology ta = check_triangle_mesh(a.V, a.F), tb = check_triangle_mesh(b.V, b.F);
    FeatureCurveOptions o;
    o.min_curve_aspect = 0;  // the ring is thick: keep its loop
    const FeatureCurves ra = compute_feature_curves(a.V, a.F, ta, region, u0, o);
    const FeatureCurves rb = compute_feature_curves(b.V, b.F, tb, region_b, u0_b, o);
    check_invariants(a, region, ra);
    check_invariants(b, region_b, rb);
    for (int v = 0; v < a.nv(); ++v) {
        EXPECT_EQ(ra.skeleton[v], rb.skeleton[perm[v]]);
        EXPECT_NEAR(ra.skeleton_weight[v], rb.skeleton_weight[perm[v]], 1e-9);
    }
    EXPECT_EQ(ra.junctions, rb.junctions);
    EXPECT_NEAR(s * ra.total_length, rb.total_length, 1e-6 * rb.total_length);
    ASSERT_EQ(ra.curves.size(), rb.curves.size());
    EXPECT_GE(ra.curves.size(), 4u);  // the T: 3 branches; the ring: 1 loop
    // Every curve of a, transformed, lies on a curve of b with the same vertices.
    auto map = [&](Vec p) {
        Vec q;
        q.x = s * (R[0][0] * p.x + R[0][1] * p.y + R[0][2] * p.z);
        q.y = s * (R[1][0] * p.x + R[1][1] * p.y + R[1][2] * p.z);
        q.z = s * (R[2][0] * p.x + R[2][1] * p.y + R[2][2] * p.z);
        return q;
    };
    for (const FeatureCurve& ca : ra.curves) {
        std::multiset<int> va;
        for (int v : ca.vertices) va.insert(perm[v]);
        const FeatureCurve* match = nullptr;
        for (const FeatureCurve& cb : rb.curves)
            if (std::multiset<int>(cb.vertices.begin(), cb.vertices.end()) == va) match = &cb;
        ASSERT_NE(match, nullptr);
        EXPECT_EQ(match->closed, ca.closed);
        EXPECT_EQ(match->region, ca.region);
        for (size_t i = 0; i < ca.vertices.size(); ++i) {
            const Vec p = map(pt(ca, int(i)));
            double d = 1e300;
            for (size_t j = 0; j < match->vertices.size(); ++j) d = std::min(d, len(p - pt(*match, int(j))));
            EXPECT_LE(d, 1e-6 * s);
        }
    }
}

TEST(FeatureCurves, TinyRegionsKeepTheirVertices)
{
    const test::Mesh g = test::grid(10, 10);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    std::vector<int> region(g.nv(), -1);
    region[3 * 11 + 3] = 0;                                            // one vertex
    region[6 * 11 + 6] = region[6 * 11 + 7] = 1;                       // two vertices
    region[8 * 11 + 2] = region[8 * 11 + 3] = region[9 * 11 + 3] = 2;  // a triangle
    FeatureCurveOptions keep_all;
    keep_all.min_curve_length = 0;
    keep_all.min_curve_aspect = 0;
    const FeatureCurves r = compute_feature_curves(g.V, g.F, t, region, constant(g.nv(), 1.0), keep_all);
    check_invariants(g, region, r);
    // One vertex: a one-point curve; two vertices: a two-point curve; a triangle: a two-point curve.
    ASSERT_EQ(r.curves.size(), 3u);
    EXPECT_EQ(r.curves[0].vertices, std::vector<int>{3 * 11 + 3});
    EXPECT_EQ(r.curves[0].points.size(), 3u);
    EXPECT_FALSE(r.curves[0].closed);
    EXPECT_EQ(r.curves[0].start_junction, -1);
    EXPECT_EQ(r.curves[1].vertices.size(), 2u);
    EXPECT_EQ(r.curves[2].vertices.size(), 2u);
    EXPECT_EQ(r.skeleton[3 * 11 + 3], 1);
    EXPECT_EQ(r.skeleton[6 * 11 + 6] + r.skeleton[6 * 11 + 7], 2);
    EXPECT_EQ(r.skeleton[8 * 11 + 2] + r.skeleton[8 * 11 + 3] + r.skeleton[9 * 11 + 3], 2);
    EXPECT_EQ(r.junctions, 0);
}

TEST(FeatureCurves, RegionOnAClosedSurfaceAndOnTheBorder)
{
    // The whole cube (a sphere: no boundary) gives a non-empty tree; a whole torus-free closed
    // region must be punched to be peeled at all.
    const test::Mesh m = test::cube(4);
    const EdgeTopology t = check_triangle_mesh(m.V, m.F);
    std::vector<int> all(m.nv(), 0);
    FeatureCurveOptions o;
    o.min_curve_aspect = 0;  // the whole cube is no band: keep its tree
    const FeatureCurves r = compute_feature_curves(m.V, m.F, t, all, constant(m.nv(), 1.0), o);
    check_invariants(m, all, r);
    int count = 0;
    for (int v = 0; v < m.nv(); ++v) count += r.skeleton[v];
    EXPECT_GE(count, 1);
    EXPECT_LT(count, m.nv() / 4);
    for (const FeatureCurve& c : r.curves) EXPECT_FALSE(c.closed);
    // A strip across a whole grid, ends on the mesh border: the curve reaches the border.
    const test::Mesh g = test::grid(30, 12);
    const EdgeTopology tg = check_triangle_mesh(g.V, g.F);
    std::vector<int> region;
    std::vector<double> u0;
    strips(g, {{-1, 6, 31, 6}}, 2.0, region, u0);
    const FeatureCurves s = compute_feature_curves(g.V, g.F, tg, region, u0, {});
    check_invariants(g, region, s);
    ASSERT_EQ(s.curves.size(), 1u);
    const FeatureCurve& c = s.curves[0];
    const double x0 = pt(c, 0).x, x1 = pt(c, int(c.vertices.size()) - 1).x;
    EXPECT_EQ(std::min(x0, x1), 0.0);
    EXPECT_EQ(std::max(x0, x1), 30.0);
    for (size_t i = 0; i < c.vertices.size(); ++i) EXPECT_NEAR(pt(c, int(i)).y, 6.0, 1e-9);
}

TEST(FeatureCurves, TwoAdjacentRegionsAreSeparate)
{
    // Two strips side by side, touching: each region gets its own curve.
    const test::Mesh g = test::grid(30, 20);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    std::vector<int> region(g.nv(), -1);
    std::vector<double> u0(g.nv(), 0.0);
    for (int v = 0; v < g.nv(); ++v) {
        const double x = g.V[3 * v], y = g.V[3 * v + 1];
        if (x < 3 || x > 27) continue;
        if (y >= 4 && y <= 8) region[v] = 0, u0[v] = 1 - std::fabs(y - 6) / 3;
        if (y >= 9 && y <= 13) region[v] = 1, u0[v] = 1 - std::fabs(y - 11) / 3;
    }
    const FeatureCurves r = compute_feature_curves(g.V, g.F, t, region, u0, {});
    check_invariants(g, region, r);
    ASSERT_EQ(r.curves.size(), 2u);
    EXPECT_EQ(r.curves[0].region, 0);
    EXPECT_EQ(r.curves[1].region, 1);
    for (const FeatureCurve& c : r.curves)
        for (size_t i = 0; i < c.vertices.size(); ++i) EXPECT_NEAR(pt(c, int(i)).y, c.region == 0 ? 6.0 : 11.0, 1e-9);
}

// A disk of `sectors` x `rings` polar cells (radius 2, a fan at the centre), flat inside radius
// 1 and, when `slope` > 0, falling away outside it with that slope: a circular crease along the
// ring of radius 1, exactly on mesh edges.
test::Mesh polar_mesa(int sectors, int rings, double slope)
{
    test::Mesh m;
    m.V = {0.0, 0.0, 0.0};
    const double pi = std::acos(-1.0);
    for (int k = 1; k <= rings; ++k) {
        const double r = 2.0 * k / rings;
        for (int j = 0; j < sectors; ++j) {
            const double t = 2 * pi * j / sectors;
            m.V.insert(m.V.end(), {r * std::cos(t), r * std::sin(t), -slope * std::max(r - 1.0, 0.0)});
        }
    }
    auto at = [sectors](int k, int j) { return 1 + (k - 1) * sectors + (j % sectors); };
    for (int j = 0; j < sectors; ++j) m.F.insert(m.F.end(), {0, at(1, j), at(1, j + 1)});
    for (int k = 1; k < rings; ++k)
        for (int j = 0; j < sectors; ++j)
            m.F.insert(m.F.end(), {at(k, j), at(k + 1, j), at(k + 1, j + 1), at(k, j), at(k + 1, j + 1), at(k, j + 1)});
    return m;
}

TEST(FeatureCurves, ALoopAlongASharpCreaseStaysOnIt)
{
    // A band around the ring of radius 1, u0 peaked on it: the skeleton is that ring. The
    // smoothing's length term pulls a loop inwards (on the flat disk, by a good part of an edge);
    // on the crease (a hinge of atan(2) = 63 degrees, its neighbours at most 3), every point stays
    // at its vertex.
    for (const double slope : {0.0, 2.0}) {
        const test::Mesh m = polar_mesa(96, 20, slope);
        const EdgeTopology t = check_triangle_mesh(m.V, m.F);
        std::vector<int> region(m.nv(), -1);
        std::vector<double> u0(m.nv(), 0.0);
        for (int v = 0; v < m.nv(); ++v) {
            const double off = std::abs(std::hypot(m.V[3 * v], m.V[3 * v + 1]) - 1.0);
            if (off < 0.25) region[v] = 0;
            u0[v] = 1 - off;
        }
        const FeatureCurves r = compute_feature_curves(m.V, m.F, t, region, u0, {});
        check_invariants(m, region, r);
        ASSERT_EQ(r.curves.size(), 1u) << slope;
        const FeatureCurve& c = r.curves[0];
        EXPECT_TRUE(c.closed);
        double inside = 0;  // the largest distance inside the ring
        for (size_t i = 0; i < c.vertices.size(); ++i) {
            const Vec p = pt(c, int(i));
            EXPECT_NEAR(std::hypot(vtx(m.V, c.vertices[i]).x, vtx(m.V, c.vertices[i]).y), 1.0, 1e-12);
            inside = std::max(inside, 1.0 - std::hypot(p.x, p.y));
        }
        if (slope > 0)
            EXPECT_LT(inside, 1e-12);  // at the ring's vertices
        else
            EXPECT_GT(inside, 0.01);  // an edge is 0.065 along the ring, 0.1 across it
    }
}

TEST(FeatureCurves, SmoothingIsOptionalAndLowersTheEnergy)
{
    const test::Mesh g = test::grid(50, 50);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    std::vector<int> region(g.nv(), -1);
    for (int v = 0; v < g.nv(); ++v)
        if (std::fabs(std::hypot(g.V[3 * v] - 25, g.V[3 * v + 1] - 25) - 15) <= 2.0) region[v] = 0;
    std::vector<double> u0 = constant(g.nv(), 1.0);
    FeatureCurveOptions o;
    o.smoothing_iterations = 0;
    const FeatureCurves r0 = compute_feature_curves(g.V, g.F, t, region, u0, o);
    const FeatureCurves r1 = compute_feature_curves(g.V, g.F, t, region, u0, {});
    check_invariants(g, region, r1);
    ASSERT_EQ(r0.curves.size(), 1u);
    ASSERT_EQ(r1.curves.size(), 1u);
    EXPECT_EQ(r0.skeleton, r1.skeleton);
    std::vector<Vec> p0, p1;
    for (size_t i = 0; i < r0.curves[0].vertices.size(); ++i) {
        EXPECT_EQ(pt(r0.curves[0], int(i)).x, g.V[3 * r0.curves[0].vertices[i]]);
        p0.push_back(pt(r0.curves[0], int(i)));
        p1.push_back(pt(r1.curves[0], int(i)));
    }
    EXPECT_LT(internal_energy(p1, true), 0.8 * internal_energy(p0, true));
}

TEST(FeatureCurves, RandomRegionsKeepTheInvariants)
{
    // Random blobs (unions of random balls, several regions, pinholes, ragged borders) with random
    // weights and options, on a grid and on a closed surface.
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> uni(0, 1);
    const test::Mesh meshes[2] = {test::grid(30, 30), test::cube(7)};
    for (int trial = 0; trial < 24; ++trial) {
        const test::Mesh& m = meshes[trial % 2];
        const EdgeTopology t = check_triangle_mesh(m.V, m.F);
        std::vector<int> region(m.nv(), -1);
        std::vector<double> u0(m.nv());
        const int blobs = 1 + trial % 4;
        for (int b = 0; b < blobs; ++b) {
            const int c = static_cast<int>(uni(rng) * m.nv());
            const double R = 1 + 6 * uni(rng);
            for (int v = 0; v < m.nv(); ++v)
                if (len(vtx(m.V, v) - vtx(m.V, c)) < R + 0.8 * uni(rng)) region[v] = b % 3;
        }
        for (int v = 0; v < m.nv(); ++v) {
            u0[v] = trial % 3 == 0 ? uni(rng) : std::sin(0.3 * m.V[3 * v]) + 0.2 * uni(rng);
            if (region[v] >= 0 && uni(rng) < 0.03) region[v] = -1;  // pinholes
        }
        FeatureCurveOptions o;
        o.omega = uni(rng);
        o.min_spur_length = 6 * uni(rng);
        o.spur_width_factor = trial % 4 == 0 ? 0.0 : 2 * uni(rng);
        o.smoothing_iterations = trial % 5 == 0 ? 0 : 50;
        o.min_curve_length = 0;  // check_invariants expects a curve in every region
        o.min_curve_aspect = 0;
        const FeatureCurves r = compute_feature_curves(m.V, m.F, t, region, u0, o);
        SCOPED_TRACE("trial " + std::to_string(trial));
        check_invariants(m, region, r);
    }
}

TEST(FeatureCurves, ShortCurveGroupsAreDroppedAndTheRestRenumbered)
{
    // Three strips on one grid: 2, 8 and 14 edges long. With min_curve_length 5 the shortest goes
    // with its skeleton vertices, the others keep their curves, renumbered from 0.
    const test::Mesh g = test::grid(30, 30);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    std::vector<int> region(g.nv(), -1);
    auto strip = [&](int row, int from, int to, int id) {
        for (int x = from; x <= to; ++x) region[row * 31 + x] = id;
    };
    strip(5, 3, 5, 0);    // 2 edges
    strip(15, 3, 11, 1);  // 8 edges
    strip(25, 3, 17, 2);  // 14 edges
    FeatureCurveOptions o;
    o.min_curve_length = 0;
    o.min_curve_aspect = 0;
    const FeatureCurves all = compute_feature_curves(g.V, g.F, t, region, constant(g.nv(), 1.0), o);
    ASSERT_EQ(all.curves.size(), 3u);
    o.min_curve_length = 5;
    const FeatureCurves r = compute_feature_curves(g.V, g.F, t, region, constant(g.nv(), 1.0), o);
    ASSERT_EQ(r.curves.size(), 2u);
    EXPECT_EQ(r.dropped_curves, 1);
    EXPECT_EQ(r.curves[0].region, 1);
    EXPECT_EQ(r.curves[1].region, 2);
    for (int x = 3; x <= 5; ++x) {
        EXPECT_EQ(r.skeleton[5 * 31 + x], 0);
        EXPECT_EQ(r.curve[5 * 31 + x], -1);
    }
    EXPECT_EQ(r.curve[15 * 31 + 7], 0);
    EXPECT_EQ(r.curve[25 * 31 + 7], 1);
    EXPECT_NEAR(r.total_length, all.total_length - 2.0, 1e-9);
    o.min_curve_length = -1;
    EXPECT_THROW(compute_feature_curves(g.V, g.F, t, region, constant(g.nv(), 1.0), o), InputError);
}

// A curve of `n` points from `from` to `to`, zigzagging `amplitude` to either side (0: straight).
FeatureCurve zigzag_curve(std::array<double, 2> from, std::array<double, 2> to, int n, double amplitude, int start,
                          int end)
{
    FeatureCurve c;
    c.region = 0;
    c.start_junction = start;
    c.end_junction = end;
    const double dx = to[0] - from[0], dy = to[1] - from[1], l = std::hypot(dx, dy);
    c.vertices.assign(n, 0);  // no mesh: the points alone matter here
    for (int i = 0; i < n; ++i) {
        const double t = static_cast<double>(i) / (n - 1), side = (i % 2 ? 1.0 : -1.0) * (i > 0 && i + 1 < n);
        c.points.insert(c.points.end(), {from[0] + t * dx - side * amplitude * dy / l,
                                         from[1] + t * dy + side * amplitude * dx / l, 0});
    }
    return c;
}

TEST(FeatureCurves, AStarThatWindsThroughACompactRegionGoesByItsDiameter)
{
    // On a noisy bump the skeleton of the round top winds between the lobes of its ragged border:
    // a star of zigzag arms whose longest path is twice the region's diameter. Region area A = 100,
    // three arms of chord 7 from the centre, zigzagging 2.5 to either side: e l >= 2.5 A (kept by
    // that rule alone), but its points' diameter D has D^2 < 2.5 A, so the star goes. The same
    // arms 20 long (a Y of three bands) stay, and so does one zigzag curve without junction.
    const double pi = std::acos(-1.0), area = 100;
    auto star = [&](double arm, double amplitude) {
        FeatureCurves out;
        out.junctions = 1;
        for (int a = 0; a < 3; ++a) {
            const double t = 2 * pi * a / 3;
            out.curves.push_back(zigzag_curve({0, 0}, {arm * std::cos(t), arm * std::sin(t)}, 12, amplitude, 0, -1));
        }
        return out;
    };
    FeatureCurves wound = star(7, 2.5);
    double longest = 0;
    for (const FeatureCurve& c : wound.curves) longest = std::max(longest, curve_length(c));
    const double extent = 2 * 7 * std::sin(pi / 3) + 1;  // at least the box of two arm tips
    ASSERT_GT(extent * 2 * longest, 2.5 * area) << "the e l rule alone would keep the wound star";
    drop_short_curves(wound, 5, {area}, 2.5);
    EXPECT_EQ(wound.curves.size(), 0u);
    EXPECT_EQ(wound.dropped_curves, 3);
    EXPECT_EQ(wound.junctions, 0);

    FeatureCurves y = star(20, 0);
    drop_short_curves(y, 5, {3 * 20 * 2.0}, 2.5);
    EXPECT_EQ(y.curves.size(), 3u);
    EXPECT_EQ(y.junctions, 1);

    FeatureCurves single;
    single.curves.push_back(zigzag_curve({0, 0}, {14, 0}, 24, 2.5, -1, -1));
    ASSERT_GT(14 * curve_length(single.curves[0]), 2.5 * area);
    drop_short_curves(single, 5, {area}, 2.5);
    EXPECT_EQ(single.curves.size(), 1u) << "a single curve is judged by its length";
    drop_short_curves(wound = star(7, 2.5), 5, {area}, 0);
    EXPECT_EQ(wound.curves.size(), 3u) << "aspect 0 turns the compactness rule off too";
}

TEST(FeatureCurves, RoundRegionsGiveNoCurveAndBandsTheirAxis)
{
    // A disc of radius 8 and a band 5 wide and 30 long: with min_curve_aspect 4 the disc's
    // skeleton goes, the band keeps its axis.
    const test::Mesh g = test::grid(60, 40);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    std::vector<int> region(g.nv(), -1);
    for (int v = 0; v < g.nv(); ++v) {
        const double x = g.V[3 * v], y = g.V[3 * v + 1];
        if (std::hypot(x - 12, y - 20) <= 8) region[v] = 0;
        if (x >= 25 && x <= 55 && y >= 18 && y <= 22) region[v] = 1;
    }
    std::vector<double> u0(g.nv());
    for (int v = 0; v < g.nv(); ++v) u0[v] = g.V[3 * v] / 60;  // a slope: the disc's skeleton is a line
    FeatureCurveOptions o;
    o.omega = 0.5;
    o.min_curve_length = 0;  // the aspect rule alone
    o.min_curve_aspect = 0;
    const FeatureCurves all = compute_feature_curves(g.V, g.F, t, region, u0, o);
    o.min_curve_aspect = 4;
    const FeatureCurves r = compute_feature_curves(g.V, g.F, t, region, u0, o);
    bool disc_before = false, disc_after = false, band_after = false;
    for (const FeatureCurve& c : all.curves) disc_before |= c.region == 0;
    for (const FeatureCurve& c : r.curves) {
        disc_after |= c.region == 0;
        band_after |= c.region == 1;
    }
    EXPECT_TRUE(disc_before);
    EXPECT_FALSE(disc_after);
    EXPECT_TRUE(band_after);
    o.min_curve_aspect = -1;
    EXPECT_THROW(compute_feature_curves(g.V, g.F, t, region, constant(g.nv(), 1.0), o), InputError);
}

TEST(FeatureCurves, RejectsBadInput)
{
    const test::Mesh g = test::grid(4, 4);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    std::vector<int> region(g.nv(), 0);
    std::vector<double> u0(g.nv(), 1.0);
    auto run = [&](const FeatureCurveOptions& o) { compute_feature_curves(g.V, g.F, t, region, u0, o); };
    FeatureCurveOptions o;
    o.omega = 1.5;
    EXPECT_THROW(run(o), InputError);
    o.omega = std::nan("");
    EXPECT_THROW(run(o), InputError);
    o = {};
    o.min_spur_length = -1;
    EXPECT_THROW(run(o), InputError);
    o.min_spur_length = INFINITY;
    EXPECT_THROW(run(o), InputError);
    o = {};
    o.smoothing_iterations = -1;
    EXPECT_THROW(run(o), InputError);
    EXPECT_NO_THROW(run({}));
    region.pop_back();
    EXPECT_THROW(run({}), InputError);
    region.push_back(-2);
    EXPECT_THROW(run({}), InputError);
    region.back() = 0;
    u0[3] = std::nan("");
    EXPECT_THROW(run({}), InputError);
    region[3] = -1;  // a NaN outside the regions is ignored
    EXPECT_NO_THROW(run({}));
    u0.pop_back();
    EXPECT_THROW(run({}), InputError);
}

TEST(FeatureCurves, FourRegionsOnA400By400Grid)
{
    const test::Mesh g = test::grid(400, 400);
    const EdgeTopology t = check_triangle_mesh(g.V, g.F);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> noise(0, 0.1);
    std::vector<int> region(g.nv(), -1);
    std::vector<double> u0(g.nv(), 0.0);
    for (int v = 0; v < g.nv(); ++v) {
        const double x = g.V[3 * v], y = g.V[3 * v + 1];
        const double disc = std::hypot(x - 100, y - 100), ring = std::fabs(std::hypot(x - 300, y - 100) - 70);
        if (disc < 80)
            region[v] = 0;  // a big disc
        else if (ring < 12)
            region[v] = 1;  // a thick ring
        else if (y > 200 && y < 380 && std::fabs(x - 100) < 40)
            region[v] = 2;  // a thick bar
        else if (y > 220 && x > 220 && x + y < 700)
            region[v] = 3;  // a triangle
        u0[v] = 0.5 + 0.3 * std::sin(0.05 * x) * std::cos(0.07 * y) + noise(rng);
    }
    // Its time is measured by benchmarks/bench_stages.py (stage 4), not here.
    const FeatureCurves r = compute_feature_curves(g.V, g.F, t, region, u0, {});
    int skeleton = 0, in = 0;
    for (int v = 0; v < g.nv(); ++v) {
        skeleton += r.skeleton[v];
        in += region[v] >= 0;
    }
    EXPECT_GT(skeleton, 0);
    EXPECT_LT(skeleton, in);
    EXPECT_GT(r.curves.size(), 3u);
}
