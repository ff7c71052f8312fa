// Crease-preserving denoising of a mesh and its noise level, for stage 1's `denoise_iterations`
// (docs/robust_weights.md#denoising-before-the-ball): the mesh's own positions are not changed,
// stage 1 measures the bending of the denoised copy.
//
//  1. Bilateral filtering of the face normals (Zheng, Fu, Au and Tai, "Bilateral normal filtering
//     for mesh denoising", IEEE TVCG 2011, its local iterative scheme, Eq. 4-5): each iteration
//     replaces the unit normal n_i of face i by the normalised sum over the faces j that share a
//     vertex with i (i itself included) of
//         A_j * exp(-|c_i - c_j|^2 / (2 sigma_s^2)) * exp(-|n_i - n_j|^2 / (2 sigma_r^2)) * n_j,
//     A_j the area of face j, c its centroid, sigma_s the mean distance between the centroids of
//     such pairs (i != j), sigma_r a distance between unit normals (default 0.35). Across a crease
//     the normals differ by more than sigma_r and hardly mix; the noise, which tilts neighbouring
//     normals by less, averages out.
//  2. Vertex updating to the filtered normals (Sun, Rosin, Martin and Langbein, "Fast and
//     effective feature-preserving mesh denoising", IEEE TVCG 2007, Eq. 7, as Zheng et al. use it):
//     each iteration moves every vertex x_v by the mean over its faces f of
//         n_f (n_f . (c_f - x_v)),
//     the centroids c_f of the current positions, so that the faces turn towards their filtered
//     normals.
// Both steps are Jacobi iterations (every value from the previous iteration's), so the result
// does not depend on the number of threads; it does not depend on a rotation, a uniform scaling
// or a translation either (sigma_s scales with the mesh, sigma_r is on unit normals).
//
// Written here rather than taken from vcglib: the core works on index arrays without MeshLab
// types (as components.h and mesh_topology.h), and vcglib's nearest relative,
// vcg::tri::Smooth::VertexCoordPasoDoble (Sun et al.'s scheme), weighs the neighbouring normals
// by a threshold on their dot product instead of the bilateral weight measured here
// (docs/robust_weights.md).
#pragma once

#include <vector>

#include "progress.h"

namespace featreg {

struct DenoiseOptions {
    int iterations = 10;    // of the normal filtering, and as many of the vertex update; >= 0
    double sigma_r = 0.35;  // the range sigma, a distance between unit normals; > 0
    int threads = 2;        // the result does not depend on it
};

// The positions (3 doubles per vertex, as V) of the mesh (V, F) after options.iterations of
// bilateral normal filtering and as many of vertex updating (above). A vertex that belongs to no
// face keeps its position; a face of area 0 has normal 0 and adds nothing. V unchanged for 0
// iterations; progress (0-100) between iterations, from the calling thread. O(iterations x the sum over faces of the
// faces around their vertices) time; the neighbour lists of the faces, about 13 per face on a regular mesh, are stored.
std::vector<double> bilateral_denoised(const std::vector<double>& V, const std::vector<int>& F,
                                       const DenoiseOptions& options, const Progress& progress = {});

// The level of the mesh's high-frequency normal noise, in units of `mean_edge` (> 0): the median
// over the vertices that belong to a face of |h(v) - mean of h over v's neighbours|, where h(v) =
// m(v) . (x_v - mean of v's neighbours' positions) is the umbrella offset along m(v), the
// normalised sum of the area-weighted vertex normals of v and its neighbours, each neighbour
// counted once per face they share. A smooth surface bends alike across neighbouring vertices,
// so the second difference cancels its curvature; noise does not cancel. Measured on generated
// Gaussian noise of standard deviation sigma mean edge lengths along the normals: about 0.9 sigma
// up to sigma = 0.2 and 0.8 sigma at 0.3; below 0.04 on the registry's scans and sculpts as
// given (docs/robust_weights.md#denoising-before-the-ball). 0 for a mesh without faces. O(faces)
// time, in `threads` parts (at most 2); independent of their number, of the order of the vertices
// and faces (up to rounding), of a rotation, a translation and a uniform scaling.
double normal_noise_level(const std::vector<double>& V, const std::vector<int>& F, double mean_edge, int threads = 2);

}  // namespace featreg
