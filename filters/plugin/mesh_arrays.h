// Conversion between MeshLab's CMeshO and the plain arrays of filters/core.
#pragma once

#include <common/ml_document/cmesh.h>
#include <common/ml_document/mesh_document.h>

#include <vector>

#include "../core/cut_mesh.h"

namespace featreg {

// The live (not deleted) vertices and faces of a CMeshO as arrays in the canonical order of
// filters/core/canonical_order.h, so that no result depends on the mesh's numbering.
struct MeshArrays {
    std::vector<double> V;    // 3 per live vertex
    std::vector<int> F;       // 3 per live face, indices into V
    std::vector<int> vertex;  // vertex i is m.vert[vertex[i]]
    // Vertex i is the compact_index(i)-th live vertex of m (its index in an export, in pymeshlab's
    // vertex_matrix). Stored only where m has deleted vertices: otherwise it is `vertex`, and a
    // copy would hold 4 bytes a vertex through every stage.
    std::vector<int> compact;
    int compact_index(size_t i) const { return compact.empty() ? vertex[i] : compact[i]; }

    MeshArrays() = default;
    MeshArrays(MeshArrays&&) = default;
    MeshArrays& operator=(MeshArrays&&) = default;
    // Gives V, F and vertex back for the next read_mesh_arrays (scratch_pool::recycle: on a
    // 35K-vertex mesh they took some 400 of the 450 page faults left in a stage 1 run).
    ~MeshArrays();
};

// Reads the live vertices and faces of m. Faces that reference a deleted vertex are a broken mesh
// and raise MLException.
MeshArrays read_mesh_arrays(const CMeshO& m);

// Stage 1's spikes (vertices of a, core/spikes.h) as the attribute attr::kSpike, or no such
// attribute where there are none (a mesh without spikes keeps no stale one).
void write_spikes(CMeshO& m, const MeshArrays& a, const std::vector<int>& spikes);
// For stages 2-4: the vertices that attr::kSpike marks moved in a.V onto the surface of their
// neighbours (with_spikes_on_surface), as stage 1 measured them, so that regions and curves do
// not run up a spike; the mesh itself is not changed. `edges`: the edge list of a.F (2 vertices
// per edge), from the stage's own checked topology. Returns how many.
int place_spikes_on_surface(const CMeshO& m, MeshArrays& a, const std::vector<int>& edges);

// Per-vertex scalar attribute `name` of type Scalarm, created when missing, set from `values`
// (one per compact vertex); deleted vertices get 0.
void write_vertex_attribute(CMeshO& m, const MeshArrays& a, const char* name, const std::vector<double>& values);
void write_vertex_attribute(CMeshO& m, const MeshArrays& a, const char* name, const std::vector<int>& values);

// The selection of the stages that output regions: vertex selection = `selected` (one flag per
// compact vertex), faces selected where their three vertices are, as vcg's VertexClear, the
// vertices set and FaceFromVertexStrict leave it, in one pass over the vertices and one over the
// faces (four passes over MeshLab's large records before), each split between two threads.
void write_vertex_and_face_selection(CMeshO& m, const MeshArrays& a, const std::vector<std::uint8_t>& selected);

// Per-vertex quality set from `values` (one per compact vertex), quality enabled in the mesh.
void write_vertex_quality(CMeshO& m, const MeshArrays& a, const std::vector<double>& values);

// A polyline for a new layer: its points (3 doubles each), closed or open, an id written to the
// quality and to a custom attribute of its vertices, and the surface normal at each point (3
// doubles each, or empty).
struct Polyline {
    std::vector<double> points;
    bool closed = false;
    int id = -1;
    std::vector<double> normals;
};

// Adds an edge-mesh layer labelled `label` (not made current) holding the polylines: one vertex
// per point, one edge per consecutive pair (and a closing edge for closed ones), the polyline's id
// in vertex quality and in the Scalarm attribute `id_attribute`, the normals as vertex normals,
// and `colour` on every vertex and as the layer's colour. MeshLab desktop draws a new edge layer
// as points (in their vertex colour, lit by their normals) and lines in its fixed wire colour:
// the lines take the layer's colour only when the user picks "Mesh" as the wire colour ("Vert"
// there acts on the triangle wireframe and leaves the edges white)
// (MLPoliciesStandAloneFunctions::suggestedDefaultPerViewRenderingData gives a new edge layer's
// wire no colour attribute, whatever the layer holds; README, "Using it in MeshLab desktop").
void add_polyline_layer(MeshDocument& md, const QString& label, const std::vector<Polyline>& lines,
                        const char* id_attribute, const vcg::Color4b& colour);

// Adds a triangle-mesh layer labelled `label` (not made current) holding `cut` (stage 3's mesh
// cut along the smooth contour): face selection = the faces inside a region, vertex selection =
// their corners, the face's region id in the Scalarm face attribute `region_attribute`, face
// colour `inside` / palette::kSurface, and per-vertex quality interpolated from `quality` (one
// value per source vertex) when it is not empty.
// The layer's first vertices are the source's, in the source's order (`a` maps them).
void add_cut_layer(MeshDocument& md, const QString& label, const MeshArrays& a, const CutMesh& cut,
                   const std::vector<double>& quality, const char* region_attribute, const vcg::Color4b& inside);

// The quality of the live vertices of mm (one per compact vertex), empty when it has none.
std::vector<double> read_vertex_quality(const MeshModel& mm, const MeshArrays& a);

}  // namespace featreg
