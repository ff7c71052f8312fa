// Edge topology of a triangle mesh given as plain index arrays, shared by every stage.
//
// Conventions used by the whole core (filters/core):
//   V  : 3 * nv doubles, vertex i at V[3i], V[3i+1], V[3i+2];
//   F  : 3 * nf ints, triangle f = (F[3f], F[3f+1], F[3f+2]), counter-clockwise seen from outside;
//   "edge k of face f" joins corners k and (k+1) % 3 of that face.
//
// Why our own code and not vcg::tri::UpdateTopology: the core is free of MeshLab types so that it
// can be unit-tested and reused on plain arrays, and a bucket-by-smaller-vertex build is linear in
// the mesh size (vcg sorts all 3 * nf half-edges).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "edge_sort.h"

namespace featreg {

struct EdgeTopology {
    // Undirected edges, each stored once with edge_vertices[2e] < edge_vertices[2e+1].
    std::vector<int> edge_vertices;
    // The first two faces on each edge; -1 where there is none (a border edge has one face).
    // When a face walks the edge from edge_vertices[2e] to edge_vertices[2e+1], it is
    // edge_faces[2e] (so on a consistently oriented edge the second face walks it backwards).
    std::vector<int> edge_faces;
    // How many faces use each edge: 1 border, 2 interior, more than 2 non-manifold (a byte,
    // saturated at 255).
    std::vector<std::uint8_t> edge_face_count;
    // Per edge: true when the two faces traverse it in the same direction (inconsistent orientation).
    std::vector<std::uint8_t> edge_flipped;
    // The edges whose smaller vertex is v are [vertex_edge_start[v], vertex_edge_start[v+1]).
    std::vector<int> vertex_edge_start;

    int num_edges() const { return static_cast<int>(edge_vertices.size() / 2); }
    // The edge joining vertices a and b, or -1. O(degree).
    int find_edge(int a, int b) const;
};

// One undirected edge, as enumerated by for_each_edge.
struct EdgeRecord {
    int a, b;         // the two vertices, a < b
    int face[2];      // the first two faces on the edge (-1 for none); when a face walks the edge
                      // from a to b, it is face[0]
    int opposite[2];  // the corners opposite the edge in face[0] and face[1] (-1 for none)
    int count;        // how many faces use the edge
    bool flipped;     // face[0] and face[1] walk the edge in the same direction
    bool forward;     // face[0] walks the edge from a to b (a border edge's one face may walk it back)
};

// Calls visit(const EdgeRecord&) once for every edge of the triangles F over nv vertices, in
// increasing order of (a, b). Faces must reference vertices in [0, nv) and have three distinct
// corners. O(nv + nf) time; the enumeration itself stores nothing per edge, so a caller that
// needs only a pass over the edges (stage 1) never materialises the topology.
template <class Visit>
void for_each_edge(int nv, const std::vector<int>& F, Visit&& visit);
// The same for the edges of a range (edge_sort.h: smaller vertex in [small_lo, small_hi), larger
// at least large_lo), in the same order; disjoint ranges can run in parallel.
template <class Visit>
void for_each_edge(int nv, const std::vector<int>& F, edge_sort::HalfEdgeRange range, Visit&& visit);

// for_each_edge over the range in `parts` consecutive ranges of its smaller vertex, one after the
// other: the same edges in the same order, while the sort holds only one part's half-edges at a
// time (edge_sort::kStagedBytes each), for two more passes over the faces per part. edge_sort_parts gives the
// parts that keep the sort of `half_edges` half-edges within kEdgeSortBytes.
template <class Visit>
void for_each_edge_in_parts(int nv, const std::vector<int>& F, edge_sort::HalfEdgeRange range, int parts,
                            Visit&& visit);
// When the sort staged whole half-edges (16 bytes), it held 230 MB for the 14.4M half-edges of a
// mesh of 2.4M vertices, a fifth of the all-stages filter's peak memory, at its pass over the
// edges and at the topology of stages 2-4. With corners, one part holds up to 25M half-edges
// (about 4M vertices).
constexpr std::size_t kEdgeSortBytes = std::size_t(96) << 20;
inline int edge_sort_parts(std::size_t half_edges)
{
    return static_cast<int>(std::min<std::size_t>(half_edges * edge_sort::kStagedBytes / kEdgeSortBytes + 1, 16));
}

// Builds the edge topology of the triangles F over nv vertices. Faces must reference vertices in
// [0, nv) and have three distinct corners (check_triangle_mesh enforces both).
// Edges are numbered in increasing order of (smaller vertex, larger vertex). O(nv + nf).
EdgeTopology build_edge_topology(int nv, const std::vector<int>& F);
// The same, calling also(const EdgeRecord&) for every edge on the way (one pass for both).
template <class Also>
EdgeTopology build_edge_topology(int nv, const std::vector<int>& F, Also&& also);

// face_edges[3f + k] = the edge joining corners k and k+1 of face f.
std::vector<int> face_edge_table(const EdgeTopology& topo, const std::vector<int>& F);

// Vertex-to-vertex adjacency in compressed rows: the neighbours of v are
// adj[offsets[v] .. offsets[v+1]). Built from the edge list of `topo`.
struct VertexAdjacency {
    std::vector<int> offsets;
    std::vector<int> adj;
};
VertexAdjacency build_vertex_adjacency(int nv, const EdgeTopology& topo);
// The same from a plain edge list (2 vertex indices per edge).
VertexAdjacency adjacency_from_edges(int nv, const std::vector<int>& edge_vertices);

// The one-ring of every vertex in counter-clockwise order (seen from outside), with the face
// between consecutive neighbours: for vertex v, neighbours ring[offsets[v] .. offsets[v+1]) and
// ring_face[k] = the face (v, ring[k], ring[k+1]) (cyclically for a closed ring; an open fan has
// one face fewer than neighbours and ring_face of its last entry is -1).
struct VertexRings {
    enum Kind : std::uint8_t { Closed = 0, Open = 1, Irregular = 2 };  // Irregular: non-manifold vertex
    std::vector<int> offsets;
    std::vector<int> ring;
    std::vector<int> ring_face;
    std::vector<std::uint8_t> kind;  // per vertex; isolated vertices are Irregular
};
VertexRings build_vertex_rings(int nv, const std::vector<int>& F);

// The rings of build_vertex_rings (the same order, kinds and faces), computed one vertex at a
// time when first asked for and then kept: for algorithms that visit a small part of a large
// mesh. Construction stores one index per vertex; the faces of each vertex come from a table of
// the corners (vertex_corners: one pass over F, a table several caches can share), or from the
// vertex's edges where the caller has the vertex adjacency and the edge topology anyway. Each ring
// then costs O(degree^2) once.
// The corners of each vertex of the triangles F over nv vertices: vertex v's are
// corners[start[v] .. start[v + 1]), each 3 * face + (corner of v in it), by increasing face. One
// pass over F; the table VertexRingCache reads, which several caches can share.
struct VertexCorners {
    std::vector<int> start, corners;
};
VertexCorners vertex_corners(int nv, const std::vector<int>& F);

class VertexRingCache
{
public:
    // `corners` = vertex_corners(nv, F), which must outlive the cache.
    VertexRingCache(const VertexCorners& corners, const std::vector<int>& F);
    // The same rings, each vertex's faces found through its edges instead of a table of the corners
    // (4 bytes per corner and per vertex: 64 MiB at 2.4M vertices): `adjacency` =
    // build_vertex_adjacency(nv, topo) and `topo` the edge topology of F, which must outlive the
    // cache. Every edge must have at most two faces (check_triangle_mesh); O(degree^2) more per ring.
    VertexRingCache(const VertexAdjacency& adjacency, const EdgeTopology& topo, const std::vector<int>& F);
    struct Ring {
        const int* ring;    // the neighbours, as VertexRings::ring
        const int* corner;  // 3 * face + (corner of the vertex in it) for each ring_face; -1 for none
        int size;
        VertexRings::Kind kind;
    };
    // The ring of v; the pointers stay valid for the life of the cache.
    Ring get(int v)
    {
        if (first_[v] < 0) compute(v);
        const int* p = ptr_[first_[v]];
        return {p + 2, p + 2 + p[1], p[1], static_cast<VertexRings::Kind>(p[0])};
    }
    // The number of faces that use v.
    int faces(int v);

private:
    // v's corners (3 * face + its corner there) by increasing face, as vertex_corners has them;
    // `d` their number. From the table, or gathered into corners_of_ through the edges.
    const int* corners(int v, int& d);
    void compute(int v);
    static constexpr int kChunk = 1 << 16;
    const std::vector<int>& F_;
    const VertexCorners* c_ = nullptr;      // the table, or
    const VertexAdjacency* adj_ = nullptr;  // the vertex graph and
    const EdgeTopology* topo_ = nullptr;    // the edges
    std::vector<int> corners_of_;
    std::vector<int> first_;  // per vertex: its entry in ptr_, -1 not computed yet
    std::vector<const int*> ptr_;
    std::vector<std::unique_ptr<int[]>> chunks_;  // never moved, so that the pointers stay valid
    int chunk_used_ = 0, chunk_capacity_ = 0;
    std::vector<int> ring_, tag_, a_, b_;
    std::vector<std::uint8_t> used_;
};

// ---- implementation of for_each_edge -------------------------------------------------------------
//
// The half-edges come sorted by (smaller vertex, larger vertex, corner) from edge_sort.h; each run
// of one (smaller, larger) pair is an edge, its first two half-edges its first two faces.
template <class Visit>
void for_each_edge(int nv, const std::vector<int>& F, Visit&& visit)
{
    for_each_edge(nv, F, edge_sort::HalfEdgeRange{}, std::forward<Visit>(visit));
}

template <class Visit>
void for_each_edge(int nv, const std::vector<int>& F, edge_sort::HalfEdgeRange range, Visit&& visit)
{
    using edge_sort::HalfEdge;
    const auto group = [&](int v, const HalfEdge* lo, const HalfEdge* hi) {
        for (const HalfEdge* h = lo; h != hi;) {
            EdgeRecord e{v, h->other(), {-1, -1}, {-1, -1}, 0, false, false};
            bool forward[2] = {false, false};
            for (; h != hi && h->other() == e.b; ++h, ++e.count)
                if (e.count < 2) {
                    e.face[e.count] = h->face();
                    e.opposite[e.count] = h->opposite >> 1;
                    forward[e.count] = h->opposite & 1;  // this face walks a -> b
                }
            if (e.count >= 2 && !forward[0] && forward[1]) {
                std::swap(e.face[0], e.face[1]);
                std::swap(e.opposite[0], e.opposite[1]);
                std::swap(forward[0], forward[1]);
            }
            e.flipped = e.count >= 2 && forward[0] == forward[1];
            e.forward = forward[0];
            visit(static_cast<const EdgeRecord&>(e));
        }
    };
    edge_sort::sort_half_edges(nv, F, group, edge_sort::direct_scatter_bytes(), range);
}

template <class Visit>
void for_each_edge_in_parts(int nv, const std::vector<int>& F, edge_sort::HalfEdgeRange range, int parts, Visit&& visit)
{
    const long lo = std::max(range.small_lo, 0), hi = range.small_hi < 0 ? nv : std::min(range.small_hi, nv);
    parts = std::max(parts, 1);
    for (long p = 0; p < parts; ++p) {
        edge_sort::HalfEdgeRange part = range;
        part.small_lo = static_cast<int>(lo + (hi - lo) * p / parts);
        part.small_hi = static_cast<int>(lo + (hi - lo) * (p + 1) / parts);
        for_each_edge(nv, F, part, visit);
    }
}

template <class Also>
EdgeTopology build_edge_topology(int nv, const std::vector<int>& F, Also&& also)
{
    EdgeTopology t;
    const size_t guess = 3 * (F.size() / 3) / 2 + 16;
    t.edge_vertices.reserve(2 * guess);
    t.edge_faces.reserve(2 * guess);
    t.edge_face_count.reserve(guess);
    t.edge_flipped.reserve(guess);
    t.vertex_edge_start.assign(static_cast<size_t>(nv) + 1, 0);
    auto add = [&](const EdgeRecord& e) {
        also(e);
        ++t.vertex_edge_start[e.a + 1];
        t.edge_vertices.push_back(e.a);
        t.edge_vertices.push_back(e.b);
        t.edge_faces.push_back(e.face[0]);
        t.edge_faces.push_back(e.face[1]);
        t.edge_face_count.push_back(static_cast<std::uint8_t>(std::min(e.count, 255)));
        t.edge_flipped.push_back(e.flipped ? 1 : 0);
    };
    for_each_edge_in_parts(nv, F, {}, edge_sort_parts(F.size()), add);
    for (int v = 0; v < nv; ++v) t.vertex_edge_start[v + 1] += t.vertex_edge_start[v];
    return t;
}

}  // namespace featreg
