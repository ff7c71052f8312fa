// Stage 2: raw feature regions by a level-set active contour (paper §4.2-4.4, Eq. 2-12), with
// the noise removal of step 2 of the paper's overview (small regions dropped, small holes filled).
//
// Energy (Eq. 9, with the threshold term signed, docs/design.md#threshold-term-signed):
//   F(phi) = l1 * sum_v a_v (u0_v - c1)^2 H(phi_v) + l2 * sum_v a_v (u0_v - c2)^2 (1 - H(phi_v))
//          + nu * sum_v a_v (T - u0_v) H(phi_v),
// a_v the vertex area (docs/design.md#integrals-over-vertices-are-area-weighted), c1 and c2 the area-weighted means of
// u0 inside and outside (Eq. 7), H(x) = 1 for x > 0. Level-set evolution (Eq. 12 with the signs derived from this
// energy, docs/design.md#threshold-term-signed):
//   phi_v += dt * delta_eps(phi_v) * [ -l1 (u0_v - c1)^2 + l2 (u0_v - c2)^2 + nu (u0_v - T) ],
// delta_eps(x) = eps / (pi (eps^2 + x^2)) with eps = 1 (Chan and Vese's regularised delta),
// c1 and c2 recomputed at every iteration.
//
// Deviations and decisions (docs/design.md):
//  - Threshold term signed: the printed nu |T - u0| is minimised by the empty region and cannot
//    "mark the vertices whose weights are greater than T" as the paper says; nu (T - u0) can.
//  - Only vertices with u0 > T are candidates: the others stay outside. This is the paper's
//    reading of the threshold ("the domain inside C consists of vertices whose feature values are
//    greater than T"); without it the Chan-Vese terms alone would still split a mesh whose
//    weights are all below T into two classes. So T above every weight gives no region, and
//    raising T never adds a vertex.
//  - Initial level set (no user initialisation): phi_0 = u0 - T, whose inside is the minimiser
//    of the threshold term alone; the evolution then trades it against homogeneity.
//  - Converged when the partition is stationary: no vertex changed side in an iteration and the
//    force of every candidate points to the side it is on (from then on nothing can change).
//  - The paper's domain is closed; on open meshes nothing changes in this stage (there is no
//    spatial term), and a hole that reaches the mesh border is not a hole.
#pragma once

#include <cstdint>
#include <vector>

#include "mesh_checks.h"
#include "mesh_topology.h"
#include "progress.h"

namespace featreg {

struct RawRegionOptions {
    double T = 0.4;                 // threshold (Table 2, Buddha row)
    double lambda1 = 1.0;           // weight of the inside homogeneity term
    double lambda2 = 1.0;           // weight of the outside homogeneity term
    double nu = 2.0;                // weight of the threshold term
    double dt = 0.1;                // time step of Eq. 12
    int max_iterations = 10000;     // time steps of Eq. 12 (quiet phases are skipped, see the .cpp)
    double min_region_area = 3e-4;  // regions smaller than this fraction of the mesh area are dropped
    double max_hole_area = 2e-4;    // holes smaller than this fraction of the mesh area are filled
                                    // (5e-4 until a noisy band along a small circular crease, its
                                    // inside narrowed to 13-17 vertices, was filled into a disk
                                    // without a curve: docs/design.md "Holes")
    int min_region_vertices = 10;   // and regions with fewer vertices are dropped, holes with fewer
                                    // vertices filled, whatever their area (an absolute floor: on a
                                    // dense scan 0.03% of the area is a few vertices of noise)
};

struct RawRegions {
    std::vector<double> phi;  // final level set (before noise removal): inside where phi > 0
    std::vector<int> region;  // region of each vertex after noise removal, -1 outside; regions
                              // are numbered by decreasing area
    int regions = 0;
    int iterations = 0;
    bool converged = false;
    double c1 = 0, c2 = 0;      // final means inside and outside (Eq. 7)
    double energy_initial = 0;  // F of the initial level set
    double energy_final = 0;    // F of the final level set (before noise removal)
    int removed_regions = 0;    // small regions dropped
    int filled_holes = 0;       // small holes filled
    int candidates = 0;         // vertices with u0 > T
};

// Eq. 9 for the partition `inside` (one flag per vertex), with c1 and c2 its area-weighted means
// (an empty side contributes nothing).
double raw_region_energy(const std::vector<double>& u0, const std::vector<double>& area,
                         const std::vector<std::uint8_t>& inside, const RawRegionOptions& options);

// The level-set part of compute_raw_regions (Eq. 9-12, with the decisions above): fills phi,
// iterations, converged, c1, c2, the energies and candidates of `r`, and `inside` (one flag per
// vertex, phi > 0). `area` holds the vertex areas. Options are not checked.
void evolve_level_set(const std::vector<double>& u0, const std::vector<double>& area, const RawRegionOptions& options,
                      RawRegions& r, std::vector<std::uint8_t>& inside, const Progress& progress = {});

// The noise removal of compute_raw_regions: drops the components of `inside` (connected in
// graph's adjacency) that are smaller than min_region_area of the total area or have fewer than
// min_region_vertices vertices, then fills the holes (components of the outside that touch one
// region and not the mesh border) below max_hole_area of the area or below min_region_vertices
// vertices. Fills region (numbered by decreasing area), regions, removed_regions and filled_holes
// of `r`, and updates `inside`.
void remove_noise(const VertexGraph& graph, const std::vector<double>& area, std::vector<std::uint8_t>& inside,
                  const RawRegionOptions& options, RawRegions& r);

// Raw feature regions of the mesh (V, F) with vertex graph `graph` (from
// check_triangle_mesh_graph) for the per-vertex weights u0. Throws InputError for invalid
// options or weights (non-finite, all equal, wrong length). `vertex_area`: vertex_areas(V, F) if
// the caller has it (the stages of both kinds of features share one), else null and it is
// computed here.
RawRegions compute_raw_regions(const std::vector<double>& V, const std::vector<int>& F, const VertexGraph& graph,
                               const std::vector<double>& u0, const RawRegionOptions& options,
                               const Progress& progress = {}, const std::vector<double>* vertex_area = nullptr);

}  // namespace featreg
