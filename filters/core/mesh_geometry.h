// Geometric quantities shared by the stages.
#pragma once

#include <vector>

#include "mesh_topology.h"

namespace featreg {

// Area of each vertex: one third of the area of each incident triangle (the barycentric cell),
// so that integrals "dv" over vertices (docs/design.md#integrals-over-vertices-are-area-weighted) do not change when a
// mesh is refined unevenly. Unreferenced vertices have area 0.
std::vector<double> vertex_areas(const std::vector<double>& V, const std::vector<int>& F);

// Length of the diagonal of the axis-aligned bounding box of the vertices V (0 without vertices).
double bounding_box_diagonal(const std::vector<double>& V);

// Unit normal of each vertex: the sum of its triangles' area-weighted normals, normalised (0 for
// an unreferenced vertex or one whose triangles cancel).
std::vector<double> vertex_normals(const std::vector<double>& V, const std::vector<int>& F);

// How the triangles F enclose a volume, as ratios that do not depend on the mesh's size (so that
// any finite coordinates serve, 1e150 too): the signed volume they enclose, positive where their
// normals point out of it, over area^(3/2) (a sphere's ratio: 1 / (6 sqrt(pi)) = 0.094), with
// every border closed by a fan of triangles from the mean of its vertices, and the area of these
// fans over the surface's. `border_edges` holds two vertices per border edge, in the direction its
// face walks it (EdgeCheck::border_edges); a border is a connected component of these edges (a
// loop, or loops that touch at a vertex). A closed mesh has no fan and an exact volume; a mesh
// with small holes (a scan's) is closed by small fans; a disk-like patch (a height field, a scanned
// face) needs a fan as large as itself, and the sign of its volume then says whether it bulges
// towards its normals or away from them, not where its outside is. The pass over the faces runs
// in two fixed parts (on two threads where `threads` > 1), so the result does not depend on
// `threads`. Requires a mesh accepted by check_vertices_and_faces.
struct Enclosure {
    double volume_ratio = 0.0;  // signed enclosed volume / area^(3/2)
    double cap_share = 0.0;     // area of the fans that close the borders / area of the surface
};
Enclosure enclosure(const std::vector<double>& V, const std::vector<int>& F, const std::vector<int>& border_edges,
                    int threads = 1);

// The faces point into the volume they enclose: a volume ratio below -kInwardVolumeRatio (far
// above rounding, far below any solid: a flat plate of 1% thickness has 0.003), the borders closed
// by at most kInwardCapShare of the area (a closed mesh, or one with holes: lion-head, a mask open
// at the back, needs 0.18; a hemisphere 0.5). A disk-like patch, whose outside its shape cannot
// tell, never does.
constexpr double kInwardVolumeRatio = 1e-6;
constexpr double kInwardCapShare = 0.25;
inline bool points_inward(const Enclosure& e)
{
    return e.volume_ratio < -kInwardVolumeRatio && e.cap_share <= kInwardCapShare;
}

// points_inward of the mesh (V, F) with edge topology `topo` (check_triangle_mesh).
bool faces_point_inward(const std::vector<double>& V, const std::vector<int>& F, const EdgeTopology& topo,
                        int threads = 1);

// F with every face walked the other way (the mesh turned inside out).
std::vector<int> turned_faces(std::vector<int> F);

// Mean length of the edges of `topo` (the length unit of the scale-free energies of stage 3).
double mean_edge_length(const std::vector<double>& V, const EdgeTopology& topo);

}  // namespace featreg
