// The signed bending of a surface across a ball around each vertex: stage 1's weight at a
// geometric scale (issue "robust features on real scans"; docs/robust_weights.md compares it with
// the alternative that was tried).
//
// This is the mean-curvature measure of the normal cycle (Cohen-Steiner and Morvan, "Restricted
// Delaunay triangulations and normal cycle", SoCG 2003): the integral of the signed dihedral
// angle along the edges inside a ball B(v, r),
//
//     H_B(v) = sum over edges e of  beta(e) * |e| * k(|m(e) - x_v| / r),
//
// with beta(e) the signed hinge angle of Eq. 1, |e| the edge length, m(e) its midpoint, and a
// smooth radial kernel k(t) = (1 - t^2)^2 for t < 1 (0 beyond) instead of the ball's indicator:
// with the indicator the noise of a rough surface enters through the ball's rim and falls only
// as r^(-1/2); with a kernel whose slope vanishes at the rim it falls as r^(-2). The result is
// divided by the integral of k along a diameter, 16 r / 15, so that
//  - a straight crease of angle theta through x_v gives theta, whatever r and whatever the
//    triangulation (the crease edges lie on the diameter; the kernel is sampled at the crease's
//    vertices, which costs under 2% from r = 2 edge lengths on), and a crease at distance d gives
//    theta * (1 - d^2 / r^2)^(5/2) (the kernel integrated along the chord, over 16 r / 15);
//  - a smooth surface of mean curvature H gives about (pi / 1.6) r H (a sphere of radius R: 1.96 r / R);
//  - noise of amplitude sigma along the normals gives a residue of order sigma * h / r^2 radians
//    (h the edge length), since the measure of a normal displacement is the displacement tested
//    against the Laplacian of the kernel.
// The ball is the set of vertices reachable from v through mesh edges without leaving B(v, r)
// (so that a thin wall, the other lip of a mouth or a nearby sheet does not count, and the result
// does not depend on the vertex order or on a rotation). The measure of an edge is located at
// its ends, half at each (so the kernel is read at vertices, not at midpoints: one search over
// vertices per ball instead of one over edges, and the same sums to second order in |e| / r).
//
// The anisotropic curvature measure of the normal cycle (the same paper, its Theorem 3) over the
// same ball with the same kernel,
//
//     T_B(v) = sum over edges e of  beta(e) * |e| * (u(e) u(e)^T) * k(|m(e) - x_v| / r),
//
// u(e) the unit direction of e, is a symmetric 3 x 3 tensor whose trace is H_B(v). A crease is a
// rank-one term along its direction, so where a concave crease meets convex ones (the reflex
// corner of an L, where a groove ends at a rim) the tensor keeps both, as eigenvalues of both
// signs, while their sum H_B cancels within a ball's radius of the corner. tensor_parts gives the
// sums of its positive and of its negative eigenvalues; stage 1 (feature_weights.h) uses them
// only where both stand above the noise and the mesh's typical bending.
#pragma once

#include <vector>

#include "scratch.h"

namespace featreg {

// The values per vertex of the tensor measures: xx, yy, zz, xy, xz, yz.
constexpr int kTensorComponents = 6;

// T_B(v) / (16 r / 15) for every vertex of a mesh with vertices V (3 doubles each) and the edges
// edge_vertices (2 indices per edge, the whole array; border edges too, which connect the ball),
// kTensorComponents values each; measure[measure_stride * v, + kTensorComponents) holds the
// vertex's share of the edges' tensor measure (half of beta(e) |e| u u^T summed over its edges),
// likewise. Its trace is H_B(v) / (16 r / 15), the bending at scale. radius > 0. `threads` > 1
// splits the work (the result does not depend on it). `order` may pass morton_order(V), computed
// beforehand (e.g. while the edges are enumerated); otherwise it is computed here. The edges are
// taken over and freed once the search's adjacency is built, before the search's memory; the
// measure is taken over too, and searched in place where `order` is the identity (a mesh in the
// canonical numbering, canonical_order.h), else copied into the Morton order and freed.
// O(sum over v of the edges in its ball).
ScratchArray<double> curvature_tensor_at_scale(const std::vector<double>& V, ScratchArray<int> edge_vertices,
                                               ScratchArray<double> measure, int measure_stride, double radius,
                                               int threads = 1, std::vector<int> order = {});

// The sums of the positive and of the negative eigenvalues (the latter as a magnitude, >= 0) of
// the symmetric tensor t (kTensorComponents values as above); positive - negative is its trace.
void tensor_parts(const double* t, double& positive, double& negative);

// The vertices in the order of a Morton (Z-order) curve through their positions (ties by
// position, then by index), the renumbering under which curvature_tensor_at_scale searches its
// balls. A radix sort, its keys computed on two threads where the machine has them (the same order).
std::vector<int> morton_order(const std::vector<double>& V);
// The same for nv vertices at V[0, 3 nv).
std::vector<int> morton_order(const double* V, int nv);

}  // namespace featreg
