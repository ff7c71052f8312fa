// Input validation shared by every stage: the core refuses, with a message that says what is wrong
// and which MeshLab filter fixes it, any mesh on which its results would be undefined.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "mesh_topology.h"

namespace featreg {

// Thrown by the core for input it cannot process. The MeshLab glue rethrows it as MLException,
// so the message is what the user reads in MeshLab's dialog or in PyMeshLabException.
class InputError : public std::runtime_error
{
public:
    using std::runtime_error::runtime_error;
};

// The range of coordinates the core computes in: products of four coordinates (squared areas)
// must stay finite and above the smallest normal double.
constexpr double kMaxCoordinate = 1e75;
constexpr double kMinExtent = 1e-70;

// Throws InputError when a coordinate's magnitude exceeds kMaxCoordinate or the mesh's extent is
// below kMinExtent (saying so, and which MeshLab filter rescales the mesh). V must be finite.
void check_coordinate_range(const std::vector<double>& V);

// The checks of check_triangle_mesh that need no edges: sizes, finite coordinates within
// check_coordinate_range, valid indices, no zero-area face. Throws InputError (the same one
// whatever `threads`, which splits the pass over the faces).
void check_vertices_and_faces(const std::vector<double>& V, const std::vector<int>& F, int threads = 1);

// The `vertex_area` input of stages 2-4 (the caller's vertex_areas, or null for the stage's own):
// throws InputError unless it is null or holds one area for each of the nv vertices.
void check_vertex_area(const std::vector<double>* vertex_area, std::size_t nv);

// The edge checks of check_triangle_mesh, accumulated one edge at a time (so that they can run
// inside a pass of for_each_edge) and then judged by check_edges, which throws InputError.
struct EdgeCheck {
    long nonmanifold = 0, flipped = 0, border = 0, interior = 0;
    std::vector<int> border_edges;  // two vertices per border edge, in the direction its face walks it
    void add(const EdgeRecord& e)   // inline: called once per edge
    {
        if (e.count > 2) {
            ++nonmanifold;
        } else if (e.count == 1) {
            ++border;
            border_edges.push_back(e.forward ? e.a : e.b);
            border_edges.push_back(e.forward ? e.b : e.a);
        } else if (e.flipped) {
            ++flipped;
        } else {
            ++interior;
        }
    }
    void add(const EdgeCheck& other)  // the edges of another part of the same mesh, after these
    {
        nonmanifold += other.nonmanifold;
        flipped += other.flipped;
        border += other.border;
        interior += other.interior;
        border_edges.insert(border_edges.end(), other.border_edges.begin(), other.border_edges.end());
    }
};
void check_edges(const std::vector<double>& V, const EdgeCheck& check);

// Unstitched patches: the border vertices (those of `border_edges`, two per border edge as
// EdgeCheck holds them) that lie within `tolerance` of another border vertex to which no border
// edge joins them. A surface made of patches whose shared outlines carry separate copies of their
// vertices, off by rounding (a CAD export face by face, meshes written in single precision), is
// cut open along those outlines: its creases there are borders, without hinge angle or weight.
// Exactly coincident ones are counted too (check_edges refuses them). O(b log b) for b border
// vertices (each compared with those in the cells of side `tolerance` around it); 0 for a
// tolerance that is not above 0.
long close_border_vertices(const std::vector<double>& V, const std::vector<int>& border_edges, double tolerance);
// The tolerance stage 1 gives it, in mean lengths of the border edges: rounding to single precision
// moves a vertex by some 1e-7 of its coordinates, far less; a border edge shorter than this joins
// its two vertices and does not count.
constexpr double kSeamTolerance = 1e-3;

// Checks a triangle mesh and returns its edge topology. Throws InputError when:
//  - there are no vertices, or no faces (a point cloud);
//  - a vertex has a NaN or infinite coordinate;
//  - a face references a vertex out of range or repeats a vertex;
//  - a face has (numerically) zero area: |cross| <= 1e-12 * (longest edge)^2, a test that does
//    not depend on the mesh's scale;
//  - an edge is shared by more than two faces (non-manifold);
//  - two faces on an edge disagree on orientation;
//  - border edges run through duplicated vertices (two indices at the same position, which cut
//    the surface open where it should be connected).
// Unreferenced vertices are allowed. O(nv + nf), plus a sort of the border vertices.
EdgeTopology check_triangle_mesh(const std::vector<double>& V, const std::vector<int>& F);

// The edge checks of check_triangle_mesh and its edge topology, for a mesh that
// check_vertices_and_faces (or stage 1, compute_feature_weights) has accepted already.
EdgeTopology checked_edge_topology(const std::vector<double>& V, const std::vector<int>& F);

// The checks of check_triangle_mesh, returning only the vertex adjacency and the border vertices
// (the vertices of edges with one face): what stage 2 needs, without storing the edge topology.
// `edges`, where given, gets the edge list the adjacency is built from (2 vertices per edge, the
// smaller first, in the order of for_each_edge).
struct VertexGraph {
    VertexAdjacency adjacency;
    std::vector<std::uint8_t> border;
};
VertexGraph check_triangle_mesh_graph(const std::vector<double>& V, const std::vector<int>& F,
                                      std::vector<int>* edges = nullptr);

}  // namespace featreg
