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

#include <cstdint>
#include <vector>

namespace featreg {

struct EdgeTopology {
    // Undirected edges, each stored once with edge_vertices[2e] < edge_vertices[2e+1].
    std::vector<int> edge_vertices;
    // The first two faces on each edge; -1 where there is none (a border edge has one face).
    // When a face walks the edge from edge_vertices[2e] to edge_vertices[2e+1], it is
    // edge_faces[2e] (so on a consistently oriented edge the second face walks it backwards).
    std::vector<int> edge_faces;
    // The corner opposite the edge in edge_faces[2e] and edge_faces[2e+1]; -1 where no face.
    std::vector<int> edge_opposite;
    // How many faces use each edge: 1 border, 2 interior, more than 2 non-manifold.
    std::vector<int> edge_face_count;
    // Per edge: true when the two faces traverse it in the same direction (inconsistent orientation).
    std::vector<std::uint8_t> edge_flipped;
    // The edges whose smaller vertex is v are [vertex_edge_start[v], vertex_edge_start[v+1]).
    std::vector<int> vertex_edge_start;

    int num_edges() const { return static_cast<int>(edge_face_count.size()); }
    // The edge joining vertices a and b, or -1. O(degree).
    int find_edge(int a, int b) const;
};

// Builds the edge topology of the triangles F over nv vertices. Faces must reference vertices in
// [0, nv) and have three distinct corners (check_triangle_mesh enforces both).
// Edges are numbered in increasing order of (smaller vertex, larger vertex). O(nv + nf).
EdgeTopology build_edge_topology(int nv, const std::vector<int>& F);

// face_edges[3f + k] = the edge joining corners k and k+1 of face f.
std::vector<int> face_edge_table(const EdgeTopology& topo, const std::vector<int>& F);

// Vertex-to-vertex adjacency in compressed rows: the neighbours of v are
// adj[offsets[v] .. offsets[v+1]). Built from the edge list of `topo`.
struct VertexAdjacency {
    std::vector<int> offsets;
    std::vector<int> adj;
};
VertexAdjacency build_vertex_adjacency(int nv, const EdgeTopology& topo);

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

}  // namespace featreg
