// Geodesic distance on a triangle mesh by fast marching (Kimmel and Sethian, "Computing geodesic
// paths on manifolds", PNAS 1998): stage 4's distance from each region vertex to the region's
// boundary (u1 of Eq. 20; filters/core/feature_curves.h, docs/design.md#stage-4s-distance).
//
// Vertices are accepted in increasing distance (Dijkstra's order; ties: smaller index, see
// VertexHeap). An accepted vertex v updates each neighbour w along their edge (d(v) + |w - v|)
// and, in every triangle (v, a, w) of its ring whose corner a is accepted too, from the planar
// front through v and a (front_update), which applies where the front arrives through the inside
// of the triangle. On a regular grid, edges alone overestimate distances across the diagonals by
// up to 41%; the triangle updates make the distance exact for a planar front and first-order
// accurate for others.
#pragma once

#include <vector>

#include "mesh_topology.h"
#include "vec3.h"

namespace featreg {

// The distance at w from a planar front that reaches a at time da and b at time db (the fast
// marching update of Kimmel and Sethian), or +infinity when the front does not reach w through the
// inside of the triangle (a, b, w) (then the edge updates apply), or the triangle is degenerate.
double front_update(P3 w, P3 a, P3 b, double da, double db);

// Distances along the surface from the seeds, by fast marching. `dist` holds one value per vertex
// of `pos`: the distance given at a seed (a finite value, e.g. 0 at a source or the exact distance
// to a nearby contour), +infinity elsewhere; vertices the seeds do not reach stay at +infinity.
// The distance travels along the edges of `adjacency` and through the triangles of `rings`
// (build_vertex_rings gives the rings of a whole mesh; a ring entry < 0 is a neighbour outside the
// domain, and a triangle with such a corner, or with ring_face < 0, gives no update). Only the
// offsets, ring and ring_face of `rings` are read. O(n log n).
std::vector<double> fast_marching(const std::vector<P3>& pos, const VertexAdjacency& adjacency,
                                  const VertexRings& rings, std::vector<double> dist);

}  // namespace featreg
