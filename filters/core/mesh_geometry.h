// Geometric quantities shared by the stages.
#pragma once

#include <vector>

#include "mesh_topology.h"

namespace featreg {

// Area of each vertex: one third of the area of each incident triangle (the barycentric cell),
// so that integrals "dv" over vertices (docs/design.md#integrals-over-vertices-are-area-weighted) do not change when a
// mesh is refined unevenly. Unreferenced vertices have area 0.
std::vector<double> vertex_areas(const std::vector<double>& V, const std::vector<int>& F);

// Unit normal of each vertex: the sum of its triangles' area-weighted normals, normalised (0 for
// an unreferenced vertex or one whose triangles cancel).
std::vector<double> vertex_normals(const std::vector<double>& V, const std::vector<int>& F);

// Mean length of the edges of `topo` (the length unit of the scale-free energies of stage 3).
double mean_edge_length(const std::vector<double>& V, const EdgeTopology& topo);

}  // namespace featreg
