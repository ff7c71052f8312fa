// Connected components of a vertex subset along mesh edges.
//
// Written here rather than taken from vcg::tri::Clean::ConnectedComponents because the core works
// on index arrays without MeshLab types, and vcg's version labels face components, not vertex
// subsets.
#pragma once

#include <cstdint>
#include <vector>

#include "mesh_topology.h"

namespace featreg {

// Labels the connected components of the vertices v with member[v] != 0, two members being
// connected when an edge joins them. Returns one label per vertex (-1 for non-members), labels
// 0..count-1 numbered in the order of their smallest vertex index; `count` receives the number.
std::vector<int> label_components(const VertexAdjacency& adj, const std::vector<std::uint8_t>& member, int& count);

// Like label_components, with the labels numbered by decreasing total `weight` of their
// vertices (ties: smallest vertex index first), which does not depend on the vertex order.
std::vector<int> label_components_by_weight(const VertexAdjacency& adj, const std::vector<std::uint8_t>& member,
                                            const std::vector<double>& weight, int& count);

// Renumbers a labelling of connected components (labels >= 0, -1 for non-members, any numbering)
// as label_components_by_weight numbers them: by decreasing total `weight` of their vertices,
// ties by smallest vertex index. `count` receives the number of labels in use.
void number_components_by_weight(std::vector<int>& label, const std::vector<double>& weight, int& count);

// The connected components of the triangles F over nv vertices (two vertices connected when a
// face holds both), by union-find over the faces: per vertex, the number of vertices of its
// component (1 for a vertex of no face). O(nf) and no adjacency, for stage 1, which has none.
std::vector<int> component_sizes(int nv, const std::vector<int>& F);

}  // namespace featreg
