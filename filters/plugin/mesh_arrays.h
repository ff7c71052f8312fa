// Conversion between MeshLab's CMeshO and the plain arrays of filters/core.
#pragma once

#include <common/ml_document/cmesh.h>

#include <vector>

namespace featreg {

// The live (not deleted) vertices and faces of a CMeshO as compact arrays.
struct MeshArrays {
    std::vector<double> V;     // 3 per live vertex
    std::vector<int> F;        // 3 per live face, indices into the compact vertices
    std::vector<int> vertex;   // compact vertex i is m.vert[vertex[i]]
};

// Reads the live vertices and faces of m. Faces that reference a deleted vertex are a broken mesh
// and raise MLException.
MeshArrays read_mesh_arrays(const CMeshO& m);

// Per-vertex scalar attribute `name` of type Scalarm, created when missing, set from `values`
// (one per compact vertex); deleted vertices get 0.
void write_vertex_attribute(CMeshO& m, const MeshArrays& a, const char* name, const std::vector<double>& values);

// Per-vertex quality set from `values` (one per compact vertex), quality enabled in the mesh.
void write_vertex_quality(CMeshO& m, const MeshArrays& a, const std::vector<double>& values);

}  // namespace featreg
