// The mesh cut along the smooth contour of stage 3 (paper §5, Eq. 13): the smooth regions as exact
// mesh regions.
//
// Stage 3's contour passes through one point p = t v + (1 - t) w on every edge (v inside, w
// outside) that crosses a region's boundary. Cutting every face that the contour crosses at those
// points splits it into a triangle on one side and a quadrilateral (two triangles) on the other;
// every other face is kept. The faces inside are then exactly the smooth regions: their boundary
// is the contour, point for point. This is not in the paper, whose regions are vertex sets; it is
// what shows them with their smooth boundaries (MeshLab's face selection, pictures, other tools).
//
// Decisions:
//  - A point with t within kCutSnap of 0 or 1 is the edge's end vertex itself (no new vertex), so
//    that no face of (almost) zero area is made; the pieces that would be degenerate are dropped.
//    The contour then passes through that vertex, within kCutSnap of an edge length.
//  - The quadrilateral is split by the diagonal whose smaller triangle is larger (never a
//    degenerate one next to a snapped point); the choice depends on the geometry only.
//  - The cut mesh is a refinement of the source: the source's vertices first (same order), the
//    new points after them, one per cut edge, shared by the edge's faces. A manifold source gives
//    a manifold cut mesh with the same area (up to round-off) and the same orientation.
#pragma once

#include <cstdint>
#include <vector>

#include "mesh_topology.h"
#include "smooth_regions.h"

namespace featreg {

// Relative distance (in t) below which a contour point is its edge's end vertex.
inline constexpr double kCutSnap = 1e-9;

struct CutMesh {
    std::vector<double> V;         // 3 per vertex: the source's vertices, then the cut points
    std::vector<int> F;            // 3 per face, oriented as the source face it lies in
    std::vector<int> face_region;  // per face: the smooth region it belongs to, -1 outside
    std::vector<int> source_face;  // per face: the source face it lies in
    // Per cut point (vertex source_vertices + i): the edge's inside and outside vertex and t, the
    // point being t * inside + (1 - t) * outside (for interpolating per-vertex values).
    std::vector<int> point_inside, point_outside;
    std::vector<double> point_t;
    int source_vertices = 0;
    int cut_faces = 0;  // source faces that the contour crosses
    int snapped = 0;    // contour points that are a source vertex (t in {0, 1})
};

// Cuts the mesh (V, F) with edge topology `topo` along `loops` (stage 3's contour of the vertex
// labels `region`: smooth region id per vertex, -1 outside; compute_smooth_regions gives both).
// Every edge with one end inside a region and the other outside must carry a point of a loop;
// throws InputError when one does not (labels and loops that do not belong together).
// O(V + F).
CutMesh cut_mesh_along_contour(const std::vector<double>& V, const std::vector<int>& F, const EdgeTopology& topo,
                               const std::vector<int>& region, const std::vector<ContourLoop>& loops);

}  // namespace featreg
