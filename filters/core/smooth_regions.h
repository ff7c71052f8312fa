// Stage 3: smooth feature regions by an active contour on the mesh edges (paper §5, Eq. 13-19).
//
// For a vertex set S (the current region), the candidate edges are the edges (v, w) with v in S
// and w outside. The active contour C passes through one point per candidate edge (Eq. 13),
//   p = t v + (1 - t) w,  t in [0, 1],
// joined across every triangle that has vertices on both sides; the points form closed loops
// and, where S reaches the mesh border, open chains. Its internal energy (Eq. 17-19) is
//   I(C) = sum_i |p_i - p_{i+1}|^2 + sum_i |p_{i+1} - 2 p_i + p_{i-1}|^2,
// a convex quadratic in the t's (the curvature sum runs over the inner points of an open chain).
// The external energy against the raw region R (Eq. 15) is the area of the symmetric difference
// of S and R, and J = alpha I + (1 - alpha) E (Eq. 14).
//
// Algorithm: S starts as R (step a). For a fixed S, the t's minimising I are found exactly (a
// box-constrained quadratic programme: active set on banded factorisations, banded_qp.h; step b).
// Then the greedy moves of steps (c)-(e): boundary vertices of S are tried for removal in
// decreasing order of their local internal energy (Eq. 16: the terms of the contour points on
// their edges), outside neighbours for addition in increasing order, and a move is kept when it
// lowers J; rounds repeat, over the vertices near the moves of the previous round only, until no
// move lowers J. A trial move is evaluated locally: the contour changes only in the star of the
// moved vertex; the t's of the points there and of `window` points on either side are
// re-optimised with the others fixed (two projected Gauss-Seidel sweeps), and only the terms that
// involve them are recomputed. A move that could not lower J even with the unconstrained optimum
// of those t's (a lower bound of the relaxed energy, from one banded solve) is rejected before
// the relaxation: the same decisions, and most trial moves end there. (The moves: the class
// BoundaryOptimiser in smooth_regions.cpp; the contour, its energies, the stretch of a trial move
// and the bound: active_contour.h.)
//
// Deviations and decisions (docs/design.md):
//  - Units (docs/design.md#units-of-stage-3): lengths in mean edge lengths and areas in units of 4 mean vertex
//    areas, so that alpha means the same on every mesh and the result does not change under
//    uniform scaling; the factor 4 calibrates Table 2's alphas (see kAreaUnit in the .cpp).
//  - Moves keep the topology of each region: only "simple" vertices move (an interior manifold
//    vertex whose one-ring has exactly one run of neighbours inside and one outside). Regions are
//    therefore never split, merged, pierced or emptied, which also smooths every raw region
//    separately as the paper asks. Vertices on the mesh border never move; the contour's open
//    chains still end on border edges and their points are optimised. The end vertex of a band
//    one or two vertices wide (at most two inside neighbours, with a path of four thin inside
//    vertices behind it) is never removed, so that such bands keep their length, and no removal may leave a region with
//    less than 75% of its raw area (kMinKeptArea) or fewer vertices than stage 2's floor
//    (RawRegionOptions::min_region_vertices; or than its raw count, if smaller): J favours short boundaries, and a band
//    two vertices wide is mostly boundary, so without the floors such bands shrink to dots.
//  - Minimising the squared lengths pulls the contour points of a thin region towards its inside
//    vertices (a shrink bias of Eq. 18 itself); the region's vertices do not change because of it.
//  - The local internal energy of Eq. 16 is taken with the squared terms of Eq. 18-19, so that it
//    is the share of I(C) of the points on the vertex's edges.
#pragma once

#include <cstdint>
#include <vector>

#include "mesh_topology.h"
#include "progress.h"

namespace featreg {

struct SmoothRegionOptions {
    double alpha = 0.2;    // weight of the internal energy (Table 2, Buddha row)
    int max_rounds = 100;  // cap on the rounds of greedy moves
    int window = 4;        // contour points re-optimised on either side of a trial move
};

// One boundary curve: the candidate edge of each point in order, the point's parameter t (the
// point is t * inside vertex + (1 - t) * outside vertex), closed or open, and its region.
struct ContourLoop {
    std::vector<int> edges;
    std::vector<int> inside_vertex;
    std::vector<int> outside_vertex;
    std::vector<double> t;
    bool closed = true;
    int region = -1;
};

struct SmoothRegions {
    std::vector<int> region;         // smooth region of each vertex (the raw region's id), -1 outside
    std::vector<ContourLoop> loops;  // the optimised boundaries of the smooth regions
    int regions = 0;
    // Energies in the scale-free units: before = the raw region with its optimal contour.
    double internal_before = 0, external_before = 0, energy_before = 0;
    double internal_after = 0, external_after = 0, energy_after = 0;
    int removed = 0, added = 0, rounds = 0;
    bool converged = false;
};

// The contour of the vertex set `inside` (one flag per vertex) with every t = 0.5, loops ordered
// with the inside on a consistent side. Requires a consistently oriented manifold mesh.
std::vector<ContourLoop> trace_contour(const std::vector<int>& F, const EdgeTopology& topo,
                                       const std::vector<std::uint8_t>& inside);

// I(C) of a loop for its current t's, in the units of V (Eq. 17-19).
double internal_energy(const std::vector<double>& V, const ContourLoop& loop);

// Sets the t's of `loop` to the exact minimiser of I(C) over [0, 1]^n; returns the minimum.
double optimize_contour(const std::vector<double>& V, ContourLoop& loop);

// Throws InputError for options that compute_smooth_regions refuses (checked there too).
void check_smooth_region_options(const SmoothRegionOptions& options);

// Smooth regions for the raw regions given as one label per vertex (-1 outside, labels 0..k-1).
// Throws InputError for invalid options or labels. `adjacency`: build_vertex_adjacency(nv, topo)
// if the caller has it (runs for two kinds of features at once share one): the vertex rings are
// then found through the edges; else null, and a table of the faces' corners is built for them;
// `vertex_area` likewise, vertex_areas(V, F), and `mean_edge`, mean_edge_length(V, topo), else 0.
SmoothRegions compute_smooth_regions(const std::vector<double>& V, const std::vector<int>& F, const EdgeTopology& topo,
                                     const std::vector<int>& raw_region, const SmoothRegionOptions& options,
                                     const Progress& progress = {}, const VertexAdjacency* adjacency = nullptr,
                                     const std::vector<double>* vertex_area = nullptr, double mean_edge = 0);

}  // namespace featreg
