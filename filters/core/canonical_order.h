// A numbering of a mesh that depends on its geometry alone, so that every stage gives the same
// result, up to relabelling, whatever the order of the input's vertices and faces and the first
// corner of each face (the field report's "results depend on vertex order").
//
// The greedy steps of stages 3 and 4 visit candidates in order and break ties; sums over the
// mesh run in order, so that even the last bits of a result followed the input's numbering, and a
// near-tie could go either way. Running every stage on this numbering removes all of that at
// once, instead of chasing each tie: vertices along a Morton curve of their positions (ties by
// position, so only coincident vertices keep their input order), each face from its corner of
// smallest new index (orientation kept), the faces by their new corners. The Morton order also
// keeps neighbours close in memory.
#pragma once

#include <vector>

namespace featreg {

struct CanonicalMesh {
    std::vector<double> V;    // 3 per vertex, in the canonical order
    std::vector<int> F;       // 3 per face, canonical indices, canonical order
    std::vector<int> vertex;  // canonical vertex i is input vertex vertex[i]
    std::vector<int> face;    // canonical face f is input face face[f]
};

// The canonical numbering of the triangles F over the vertices V (faces must reference vertices
// in range). O(n log n) for the vertices, O(n) for the faces; on two threads where the machine has them.
CanonicalMesh canonical_mesh(const std::vector<double>& V, const std::vector<int>& F);
// The same for nv vertices at V[0, 3 nv) and nf triangles at F[0, 3 nf); without `face_map`,
// CanonicalMesh::face stays empty.
CanonicalMesh canonical_mesh(const double* V, int nv, const int* F, int nf, bool face_map = true);

// The faces part of it: the triangles F over nv vertices, their vertices renumbered by `rank`
// (input vertex v is vertex (*rank)[v]; null: as they are), each from its corner of smallest index
// (orientation kept), in the canonical face order; `face`, if not null, gets output face f's input
// face. Faces of a canonical mesh turned inside out (turned_faces, mesh_geometry.h) come out as
// the canonical faces of the turned mesh. `threads` > 1 splits the work (the result does not
// depend on it). O(n).
std::vector<int> canonical_faces(int nv, const std::vector<int>& F, const std::vector<int>* rank = nullptr,
                                 std::vector<int>* face = nullptr, int threads = 1);
// The same for nf triangles at F[0, 3 nf) and `rank` null or nv values.
std::vector<int> canonical_faces(int nv, const int* F, int nf, const int* rank = nullptr,
                                 std::vector<int>* face = nullptr, int threads = 1);

}  // namespace featreg
