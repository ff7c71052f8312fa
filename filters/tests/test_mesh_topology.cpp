#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <memory>
#include <utility>

#include "mesh_checks.h"
#include "mesh_topology.h"
#include "scratch.h"
#include "test_meshes.h"

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

using namespace featreg;

TEST(EdgeTopology, TetrahedronHasSixInteriorEdges)
{
    const test::Mesh m = test::tetrahedron();
    const EdgeTopology t = build_edge_topology(4, m.F);
    ASSERT_EQ(t.num_edges(), 6);
    for (int e = 0; e < 6; ++e) {
        EXPECT_EQ(t.edge_face_count[e], 2);
        EXPECT_LT(t.edge_vertices[2 * e], t.edge_vertices[2 * e + 1]);
        EXPECT_FALSE(t.edge_flipped[e]);
    }
    const std::vector<int> fe = face_edge_table(t, m.F);
    for (int h = 0; h < 12; ++h) {
        ASSERT_GE(fe[h], 0);
        const int a = m.F[h], b = m.F[h - h % 3 + (h % 3 + 1) % 3];
        EXPECT_EQ(std::min(a, b), t.edge_vertices[2 * fe[h]]);
        EXPECT_EQ(std::max(a, b), t.edge_vertices[2 * fe[h] + 1]);
    }
    EXPECT_EQ(t.find_edge(3, 0), t.find_edge(0, 3));
}

TEST(EdgeTopology, BorderAndFlippedEdges)
{
    // Two triangles sharing edge (1, 2): consistent, then with the second one flipped.
    std::vector<int> F = {0, 1, 2, 2, 1, 3};
    EdgeTopology t = build_edge_topology(4, F);
    ASSERT_EQ(t.num_edges(), 5);
    int interior = 0;
    for (int e = 0; e < 5; ++e) interior += t.edge_face_count[e] == 2;
    EXPECT_EQ(interior, 1);
    F = {0, 1, 2, 1, 2, 3};
    t = build_edge_topology(4, F);
    int flipped = 0;
    for (int e = 0; e < t.num_edges(); ++e) flipped += t.edge_flipped[e];
    EXPECT_EQ(flipped, 1);
}

TEST(EdgeTopology, EdgesInPartsAreTheEdgesOfOnePass)
{
    // Large meshes enumerate their edges in parts of the smaller vertex's range, one after the
    // other (for_each_edge_in_parts), to bound the sort's memory: the same edges, in the same
    // order, with the same records, for any number of parts and for ranges of a part of the mesh.
    std::vector<int> perm;
    const test::Mesh m = test::permuted(test::grid(60, 40), perm, 3);
    const int nv = m.nv(), mid = nv / 2 + 5;
    auto records = [&](edge_sort::HalfEdgeRange range, int parts) {
        std::vector<std::array<int, 8>> out;
        auto keep = [&](const EdgeRecord& e) {
            out.push_back({e.a, e.b, e.face[0], e.face[1], e.opposite[0], e.opposite[1], e.count, e.flipped});
        };
        if (parts == 0)
            for_each_edge(nv, m.F, range, keep);
        else
            for_each_edge_in_parts(nv, m.F, range, parts, keep);
        return out;
    };
    const edge_sort::HalfEdgeRange ranges[] = {{}, {0, mid, 0}, {mid, nv, 0}, {0, mid, mid}};
    for (const edge_sort::HalfEdgeRange& range : ranges) {
        const auto one_pass = records(range, 0);
        EXPECT_FALSE(one_pass.empty());
        for (int parts : {1, 2, 3, 7, 64}) EXPECT_EQ(records(range, parts), one_pass) << parts;
    }
    EXPECT_EQ(edge_sort_parts(0), 1);
    EXPECT_EQ(edge_sort_parts(kEdgeSortBytes / edge_sort::kStagedBytes - 1), 1);
    EXPECT_EQ(edge_sort_parts(kEdgeSortBytes / edge_sort::kStagedBytes), 2);
}

TEST(VertexAdjacency, CubeVertexDegrees)
{
    const test::Mesh m = test::cube(1);
    const EdgeTopology t = build_edge_topology(m.nv(), m.F);
    const VertexAdjacency a = build_vertex_adjacency(m.nv(), t);
    EXPECT_EQ(a.adj.size(), 2u * t.num_edges());
    EXPECT_EQ(t.num_edges(), 18);  // 12 cube edges + 6 face diagonals
}

TEST(MeshChecks, RejectsBadInput)
{
    test::Mesh m = test::tetrahedron();
    EXPECT_NO_THROW(check_triangle_mesh(m.V, m.F));
    EXPECT_THROW(check_triangle_mesh({}, {}), InputError);
    EXPECT_THROW(check_triangle_mesh(m.V, {}), InputError);  // point cloud
    test::Mesh nan = m;
    nan.V[4] = std::nan("");
    EXPECT_THROW(check_triangle_mesh(nan.V, nan.F), InputError);
    test::Mesh flat = m;  // vertex 3 moved onto vertex 0: faces through both have zero area
    for (int k = 0; k < 3; ++k) flat.V[9 + k] = flat.V[k];
    EXPECT_THROW(check_triangle_mesh(flat.V, flat.F), InputError);
    EXPECT_THROW(check_triangle_mesh(m.V, {0, 1, 2}), InputError);  // single triangle: no interior edge
    std::vector<int> nonmanifold = {0, 1, 2, 1, 0, 3, 0, 1, 3};
    EXPECT_THROW(check_triangle_mesh(m.V, nonmanifold), InputError);
}

TEST(MeshChecks, TheSameErrorOnAnyNumberOfThreads)
{
    // A grid of 8,192 faces, split between two threads: errors in either half, or in both, give
    // the message of a single pass (the count and the first face).
    auto message = [](const test::Mesh& m, int threads) {
        try {
            check_vertices_and_faces(m.V, m.F, threads);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    const test::Mesh grid = test::grid(64, 64);
    const int nf = static_cast<int>(grid.F.size() / 3);
    EXPECT_EQ(message(grid, 2), "no error");
    for (const std::vector<int>& zero : {std::vector<int>{nf - 5}, {7, nf - 5}, {nf / 2 - 1, nf / 2, nf - 1}}) {
        test::Mesh m = grid;
        for (int f : zero) m.F[3 * f + 1] = m.F[3 * f];  // a repeated corner: zero area
        const std::string single = message(m, 1);
        EXPECT_NE(single.find("face " + std::to_string(zero[0])), std::string::npos) << single;
        EXPECT_NE(single.find(std::to_string(zero.size()) + " face"), std::string::npos) << single;
        EXPECT_EQ(message(m, 2), single);
        m.F[3 * (nf - 3)] = m.nv() + 1;  // and a vertex out of range, after them
        EXPECT_EQ(message(m, 2), message(m, 1));
        EXPECT_NE(message(m, 2).find("Face " + std::to_string(nf - 3) + " references"), std::string::npos);
    }
}

TEST(MeshChecks, ZeroAreaTestIsScaleFree)
{
    for (double s : {1e-6, 1.0, 1e6}) {
        test::Mesh m = test::tetrahedron();
        for (double& x : m.V) x *= s;
        EXPECT_NO_THROW(check_triangle_mesh(m.V, m.F)) << "scale " << s;
    }
}

TEST(MeshChecks, CoordinatesOutOfRangeAreNamed)
{
    // Coordinates of 1e150 overflow the squared areas, 1e-150 underflows them: both are refused
    // as out of range (not as zero-area faces), with the filter that rescales the mesh; 1e60 and
    // 1e-60 work.
    for (double scale : {1e150, 1e-150, 1e60, 1e-60}) {
        test::Mesh m = test::cube(2);
        for (double& x : m.V) x *= scale;
        if (scale > 1e100 || scale < 1e-100) {
            try {
                check_triangle_mesh(m.V, m.F);
                ADD_FAILURE() << scale;
            } catch (const InputError& e) {
                EXPECT_NE(std::string(e.what()).find("out of the range"), std::string::npos) << e.what();
                EXPECT_NE(std::string(e.what()).find("Transform: Scale"), std::string::npos);
            }
        } else {
            EXPECT_NO_THROW(check_triangle_mesh(m.V, m.F)) << scale;
        }
    }
}

TEST(MeshChecks, DuplicatedBorderVerticesAreReported)
{
    // A square of two triangles whose shared diagonal uses two copies of each end point.
    std::vector<double> V = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 0, 1, 1, 0};
    std::vector<int> F = {0, 1, 2, 4, 5, 3};
    try {
        check_triangle_mesh(V, F);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("Duplicate"), std::string::npos) << e.what();
    }
}

TEST(MeshChecks, CloseBorderVerticesAreThoseOfUnstitchedPatches)
{
    // Two 4 x 3 grids side by side along x = 4, the second with its own copies of the 4 vertices
    // on that line, moved by 1e-6 (rounding): those 8 are close, the other border vertices not,
    // nor the vertices of a border edge shorter than the tolerance.
    const test::Mesh a = test::grid(4, 3);
    test::Mesh m = a;
    const int na = a.nv();
    for (int v = 0; v < na; ++v)
        m.V.insert(m.V.end(), {a.V[3 * v] + 4.0 + (a.V[3 * v] == 0 ? 1e-6 : 0.0), a.V[3 * v + 1] - 1e-6, 0.0});
    for (int k : a.F) m.F.push_back(k + na);
    EdgeCheck check;
    build_edge_topology(m.nv(), m.F, [&](const EdgeRecord& e) { check.add(e); });
    EXPECT_EQ(check.border, 2 * (2 * 4 + 2 * 3));
    EXPECT_EQ(close_border_vertices(m.V, check.border_edges, 1e-3), 8);
    EXPECT_EQ(close_border_vertices(m.V, check.border_edges, 1e-7), 0);
    // One grid alone: no seam, whatever the tolerance below its spacing.
    EdgeCheck one;
    build_edge_topology(a.nv(), a.F, [&](const EdgeRecord& e) { one.add(e); });
    EXPECT_EQ(close_border_vertices(a.V, one.border_edges, 0.5), 0);
    // A grid whose first border edge is shorter than the tolerance: its two vertices are joined.
    test::Mesh short_edge = a;
    short_edge.V[3 * 1] = 1e-4;  // vertex (1, 0) next to (0, 0)
    EdgeCheck s;
    build_edge_topology(short_edge.nv(), short_edge.F, [&](const EdgeRecord& e) { s.add(e); });
    EXPECT_EQ(close_border_vertices(short_edge.V, s.border_edges, 1e-3), 0);
}

TEST(VertexCorners, EachVertexHasItsCornersInFaceOrder)
{
    int shared = -1;
    test::Mesh a = test::bowtie_grids(shared);
    a.V.insert(a.V.end(), {-5.0, -5.0, 0.0});  // unreferenced
    const VertexCorners c = vertex_corners(a.nv(), a.F);
    ASSERT_EQ(c.start.size(), static_cast<size_t>(a.nv()) + 1);
    ASSERT_EQ(c.corners.size(), a.F.size());
    EXPECT_EQ(c.start[a.nv()] - c.start[a.nv() - 1], 0);
    for (int v = 0; v < a.nv(); ++v) {
        std::vector<int> expected;
        for (size_t h = 0; h < a.F.size(); ++h)
            if (a.F[h] == v) expected.push_back(static_cast<int>(h));
        const std::vector<int> got(c.corners.begin() + c.start[v], c.corners.begin() + c.start[v + 1]);
        EXPECT_EQ(got, expected) << "vertex " << v;
    }
}

TEST(VertexRingCache, SameRingsAsBuildVertexRings)
{
    // A grid (closed and open fans) joined at one corner to a second grid (a bowtie: a
    // non-manifold vertex), a vertex of valence 70 (a fan wider than the cache's fast path) and
    // an unreferenced vertex.
    int shared = -1;
    test::Mesh a = test::bowtie_grids(shared);
    const int hub = a.nv();
    a.V.insert(a.V.end(), {20.0, 0.0, 0.0});
    const int n = 70;
    for (int k = 0; k < n; ++k) a.V.insert(a.V.end(), {20 + std::cos(k * 0.0897), std::sin(k * 0.0897), 0.0});
    for (int k = 0; k < n; ++k) a.F.insert(a.F.end(), {hub, hub + 1 + k, hub + 1 + (k + 1) % n});
    a.V.insert(a.V.end(), {-5.0, -5.0, 0.0});  // unreferenced

    const VertexRings rings = build_vertex_rings(a.nv(), a.F);
    ASSERT_EQ(rings.kind[shared], VertexRings::Irregular);
    ASSERT_EQ(rings.kind[hub], VertexRings::Closed);
    const VertexCorners corners = vertex_corners(a.nv(), a.F);
    const EdgeTopology topo = build_edge_topology(a.nv(), a.F);
    const VertexAdjacency adjacency = build_vertex_adjacency(a.nv(), topo);
    // The faces of each vertex from the table of corners, and through the vertex's edges.
    for (const bool by_edges : {false, true}) {
        SCOPED_TRACE(by_edges ? "through the edges" : "from the corners");
        VertexRingCache cache = by_edges ? VertexRingCache(adjacency, topo, a.F) : VertexRingCache(corners, a.F);
        for (int v = a.nv() - 1; v >= 0; --v) {  // out of order, and each vertex twice
            for (int again = 0; again < 2; ++again) {
                const VertexRingCache::Ring r = cache.get(v);
                const int b0 = rings.offsets[v], d = rings.offsets[v + 1] - b0;
                ASSERT_EQ(r.size, d) << "vertex " << v;
                EXPECT_EQ(r.kind, rings.kind[v]) << "vertex " << v;
                for (int k = 0; k < d; ++k) {
                    EXPECT_EQ(r.ring[k], rings.ring[b0 + k]) << "vertex " << v;
                    EXPECT_EQ(r.corner[k] < 0 ? -1 : r.corner[k] / 3, rings.ring_face[b0 + k]) << "vertex " << v;
                    if (r.corner[k] >= 0) EXPECT_EQ(a.F[r.corner[k]], v);
                }
            }
        }
        EXPECT_EQ(cache.faces(hub), n);
        EXPECT_EQ(cache.faces(a.nv() - 1), 0);
    }
}

TEST(ScratchArray, MovingHandsTheMemoryOver)
{
    for (const size_t n : {size_t(1000), size_t(1) << 20}) {  // from the heap; a mapping of its own
        ScratchArray<std::uint64_t> a(n);
        for (size_t i = 0; i < n; ++i) a[i] = i * 7;
        const std::uint64_t* data = a.data();
        ScratchArray<std::uint64_t> b(std::move(a));
        EXPECT_EQ(a.data(), nullptr);
        EXPECT_EQ(a.size(), 0u);
        ASSERT_EQ(b.data(), data);
        ASSERT_EQ(b.size(), n);
        for (size_t i = 0; i < n; i += 97) ASSERT_EQ(b[i], i * 7);
        a.release();  // a moved-from array frees nothing
        b.release();
        EXPECT_EQ(b.data(), nullptr);
    }
}

#if defined(__linux__)
TEST(ScratchArray, SparseArraysTakeOnlyThePagesTouched)
{
    // A Sparse array (stage 3's tables over the edges, read at the contour's edges only) takes
    // memory for the pages written, not for the whole array (nor for a huge page per entry).
    const size_t n = size_t(32) << 20;  // 32 MB of bytes
    const size_t stride = size_t(2) << 20;
    for (const auto use : {ScratchArray<char>::Use::Sparse, ScratchArray<char>::Use::Dense}) {
        ScratchArray<char> a(n, use);
        for (size_t i = 0; i < n; i += stride) a[i] = 1;
        const long page = sysconf(_SC_PAGESIZE);
        std::vector<unsigned char> resident((n + page - 1) / page);
        ASSERT_EQ(mincore(a.data(), n, resident.data()), 0);
        size_t pages = 0;
        for (unsigned char r : resident) pages += r & 1;
        if (use == ScratchArray<char>::Use::Sparse)
            EXPECT_LE(pages, n / stride) << "resident pages of a sparse array";
        else
            EXPECT_GE(pages, n / stride);  // at least the pages written
    }
}
#endif
