// A defence against a defect of MeshLab 2025.07's CMeshO copy, which pymeshlab's
// MeshSet.add_mesh(mesh) uses: the copy-and-swap assignment (common/ml_document/cmesh.h) swaps the
// vertex and face containers and their attribute sets between the mesh and a temporary, but each
// per-vertex or per-face attribute (vcg's SimpleTempData) keeps a reference to the container it
// was made for, the temporary's, which is gone when the assignment returns. Every access by
// element then indexes from a dead container: after a filter added an attribute to a mesh (ours,
// or MeshLab's own per-vertex attributes), adding that mesh to another MeshSet and running a
// filter that reads or writes the attribute again crashed the process, MeshLab's discrete
// curvature as well as ours. The values themselves are intact, element i at index i.
#pragma once

#include <common/ml_document/cmesh.h>

namespace featreg {

// Gives every per-vertex and per-face attribute of m that is bound to another container than
// m's own new storage bound to m's, with the same values, and returns how many it rebound. The
// copy makes only Scalarm and Point3m attributes (CMeshO::enableComponentsFromOtherMesh), so
// those are the types looked at. Safe on any mesh: an attribute bound to m is left as it is.
int rebind_stale_attributes(CMeshO& m);

}  // namespace featreg
