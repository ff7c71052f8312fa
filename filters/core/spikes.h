// Spikes: single vertices that stand out of the surface around them, as a scan's outliers do (a
// depth sample thrown off by a reflection, a stray point stitched into the surface). Stage 1
// measures the bending of a copy on which they lie on the surface of their neighbours
// (feature_weights.h, ignore_spikes).
//
// Why: the ball sums the hinge angles around it, and a spike of h mean edge lengths, e, bends its
// fan by about 3 h e (the mean-curvature measure of its own edges, in units of e), more than any
// crease vertex (a cube's corner: 2.4). Forty spikes of 3 e on a scan of 38K vertices (0.1% of
// them) made 7 convex and 4 concave regions of their own and raised the unit of the weights (a
// share of the 99th percentile of the bending) by a third, so that the real concave regions lost
// 10-55% of their vertices (docs/robust_weights.md#spikes).
//
// A vertex v is a candidate where the mean-curvature measure of its own edges,
//     m(v) = sum over its interior edges e of 1/2 d(e) |e|     (d the signed hinge angle),
// has |m(v)| >= kSpikeCandidate e. Of the other vertices that are not candidates, R1 are its
// neighbours and R2 theirs outside R1 and v (at least kSpikeRingPoints of them). v is a spike
// where its distance r from the least-squares plane of R2 is at least kSpikeRatio times the
// root-mean-square distance of R2 from that plane and at least kSpikeHeight e, while R1 rises
// above that plane, on v's side, by at most kSpikeLift r on average: the surface around it is flat
// at its scale, v is not on it, and its neighbours do not follow it. The copy has v moved onto
// the quadric height field over that plane fitted to R1 and R2 (at least kSpikeQuadricPoints
// points; else to the mean height of R1), R1 and R2 then taken without the other spikes
// (with_spikes_on_surface). A spike of two or three vertices raised together hides its last
// vertex behind the others (its first ring rises with it): stage 1 judges the candidates of the
// copy again, up to kSpikeRounds times.
//
// What is not a spike: a crease or a corner (R2 lies on two or three planes, r is of the order of
// their spread); a cone's apex or a sculpt's horn, whose first ring rises with it (half of r on a
// cone; 0.28-0.30 on the mannequin-devil's horns, which the spread alone took for spikes, against
// at most 0.18 for spikes of 2-6 e on the registry's meshes with noise of 0.1 e); noise (no
// candidate on the registry's scans at 0.1 e, at most 3 vertices judged spikes at 0.3 e). A coarse CAD cone's apex,
// whose one ring of rim and the centre of its base are coplanar, would be: the caller does not look for spikes on
// meshes with exactly flat edges (kNoiselessFlatEdgeShare, feature_weights.h), which scans do not have.
//
// Written here: the test is a plane fit per candidate on the rings gathered from stage 1's edge
// list, two passes over it and no adjacency for the other vertices; vcglib's cleaning has no
// filter for single-vertex outliers of a surface (its point-cloud outlier selection works on
// point neighbourhoods, not on a mesh's rings).
#pragma once

#include <cstddef>
#include <vector>

namespace featreg {

constexpr double kSpikeCandidate = 4.0;          // |m(v)| in mean edge lengths (spikes of 1.3 e and more)
constexpr double kSpikeRatio = 6.0;              // r against the spread of R2 about its plane
constexpr double kSpikeHeight = 0.5;             // r in mean edge lengths at least
constexpr double kSpikeLift = 0.2;               // the first ring's rise against r at most
constexpr int kSpikeRingPoints = 5;              // the fewest points of R2 for a plane
constexpr std::size_t kSpikeQuadricPoints = 10;  // the fewest points of R1 and R2 for the quadric
constexpr int kSpikeRounds = 3;                  // stage 1 looks again on the copy, for spikes of a few vertices

// The spikes among `candidates` (vertices of the mesh whose edges are `edges`, two vertex
// indices per edge, edge_count edges, each once) of the positions V, mean_edge the mean edge
// length, in increasing order. Every judgement reads V alone, so the result does not depend on
// the order of the candidates or of the edges.
std::vector<int> find_spikes(const std::vector<double>& V, const int* edges, std::size_t edge_count,
                             const std::vector<int>& candidates, double mean_edge);

// V with each of `spikes` moved onto the surface of its neighbours: the quadric height field
// fitted to its two rings (or its first ring's mean height, see above), the other spikes left out
// of both rings; a vertex whose rings are too small stays. Stage 1 measures this copy; the stages
// after it, which read the spikes it found from the mesh, move them so on the mesh they are given.
std::vector<double> with_spikes_on_surface(const std::vector<double>& V, const int* edges, std::size_t edge_count,
                                           const std::vector<int>& spikes);

}  // namespace featreg
