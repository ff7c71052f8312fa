// Stage 4: feature curves by skeletonising the smooth feature regions (paper §6, Eq. 20), smoothed
// with the internal energy of §5.3 (Eq. 17-19).
//
// Skeleton weight (Eq. 20), per region vertex v:
//   k(v) = omega * u0n(v) + (1 - omega) * u1n(v),
// u0 the feature weight, u1 the medial axis weight (the distance along the surface from v to the
// boundary of its region), u0n and u1n their normalised values (below). The region's vertices are
// peeled in ascending k until the rest is a set of curves one vertex wide (the skeleton), which
// is traced into polylines split at junctions, pruned of short spurs and smoothed by minimising
//   I(C) = sum_i |p_i - p_{i+1}|^2 + sum_i |p_{i+1} - 2 p_i + p_{i-1}|^2     (Eq. 17-19)
// with the points kept on the surface.
//
// Deviations and decisions (docs/design.md):
//  - u1, the distance to the region's boundary: multi-source fast marching inside the region
//    (fast_marching.h; Dijkstra's order; each accepted vertex updates its neighbours along their edges and, in every
//    triangle of the region, from the planar front through the triangle's two accepted corners,
//    Kimmel and Sethian's update, used where the front arrives through the triangle), seeded with
//    the exact distance from each boundary vertex to the region's contour (stage 3's contour with
//    t = 0.5: in each triangle with corners inside and outside the region, the segment joining the
//    midpoints of its two crossing edges), and with 0 at vertices on the mesh border (or
//    non-manifold): the border of an open mesh bounds the region too. Other regions count as
//    outside. Plain Dijkstra along edges overestimates distances across the diagonals of a regular
//    grid by up to 41%, which turns the medial axis of a disc into a long segment; with fast
//    marching it is a point. A region component with no boundary at all (a whole closed surface)
//    gets u1 = 0 and is punched at its vertex of lowest k, so that peeling can start.
//  - Normalisation: u0 and u1 are each mapped affinely to [0, 1] over the vertices of each region
//    (min-max; a constant gives 0), so that omega means the same in every region and on every
//    mesh, and k does not change under uniform scaling (u1 scales, its normalised value does not).
//  - Peeling: a priority queue in ascending k (ties: smaller vertex index) with lazy re-insertion:
//    a vertex is queued when it is removable, re-tested when popped, and offered again whenever a
//    neighbour is removed. Removable ("simple", docs/design.md#peeling-and-junctions): a manifold vertex whose one-ring
//    (cyclic for an interior vertex; for a mesh-border vertex the open fan closed by one virtual
//    outside neighbour, the outside of the mesh) has exactly one run of neighbours still in the
//    same region's skeleton and one run of the others, and at least two inside neighbours: one
//    inside neighbour makes it an end point, which is protected. Removing a simple vertex changes
//    neither the topology of the region nor that of its complement, so a region with a hole gives
//    a loop, a region of one vertex keeps it and a region of two keeps both. Non-manifold vertices
//    are never removed.
//  - What the peeling keeps are the ridges of k (as the paper's order implies). Feature regions
//    are bands around a crest where u0 peaks, and there the skeleton follows the crest. Where u0
//    is largest on a region's boundary the skeleton follows that boundary, and on wide regions
//    with noisy u0 every ridge of the noise that the peeling front passes grows a branch; a lower
//    omega (or smoothing u0) helps there. A component whose skeleton is a single path is never
//    trimmed (it is a whole component), so a round blob with flat u0 can keep a radius.
//  - Triangles and clumps: at the end of peeling every vertex of a triangle of skeleton vertices
//    has at least three skeleton neighbours (a vertex whose inside neighbours all lie in one run of
//    its ring is simple, so it would have been removed): such triangles, and any other clump of
//    adjacent vertices with >= 3 skeleton neighbours, are junctions whose removal would disconnect
//    a branch. Adjacent junction vertices form one junction (a cluster); the curves that meet there
//    all start or end at one point, the cluster's centre vertex (the one nearest the centroid of the
//    cluster, ties: larger k, then smaller index), reached from the branch through the cluster.
//    When pruning removes branches, peeling resumes around them, which thins the clusters that are
//    no longer needed (a triangle left with two branches loses its third vertex).
//  - Spurs (a branch from a junction to an end point) that stick out of the region by less than
//    min_spur_length (in mean edge lengths) are removed. A spur's length is that of its curve
//    before smoothing (the skeleton path from the junction point through the cluster to the end
//    point); it sticks out by that length minus spur_width_factor * (u1(junction) - u1(end point)),
//    the part of it that lies within the inscribed disc at the junction. With the factor 0 this is
//    the plain length test. Why the default 1: end points are protected from the moment they
//    appear, so on a wide region every corner of the boundary staircase that becomes an end point
//    can grow a spur all the way to the skeleton (a wide disc with a linear u0 and omega = 0.5
//    gives a comb of parallel spurs); those spurs lie inside the region's width and the width term
//    removes them, while the branches of a thin region (u1 at most its half-width) are judged by
//    their length almost alone. After each round of removals the peeling resumes and the skeleton
//    is traced again, so that a junction left with two branches becomes an ordinary point and its
//    two curves merge, and a branch that becomes a spur is judged by its new length; rounds repeat
//    until no spur is removed. When every branch of a junction is a short spur (the whole component
//    is a small star), the two longest stay, so a component never disappears.
//  - Twigs and short links (min_curve_length, the length below which no curve is drawn): where two
//    branches of at least min_curve_length meet, a spur that sticks out by less than it is a twig
//    and goes as a spur does (on scans, the dense parts of a mesh grow side branches a few edges
//    long that pass min_spur_length, and each left a curve of a few edges and split the curve it
//    hangs on in two). Once no spur goes, two junctions joined by a branch shorter than
//    min_curve_length become one (Tracer::absorb_short_links: the branch's vertices join the
//    junction's cluster), so that a crossing traced as two junctions and a short link is one
//    crossing where its curves meet; the twigs of the merged junctions then go too, and the rounds
//    go on until neither removes anything. min_curve_length 0 turns both off; with min_spur_length
//    and spur_width_factor 0 (no pruning) the junctions still merge, and no twig goes.
//  - Short curves: a group of curves joined at junctions (an isolated curve, or a small web) whose
//    smoothed length is below min_curve_length mean edge lengths is dropped at the end, with its
//    skeleton vertices (default 5: on scans, the regions of noise that survive stages 2 and 3 are
//    a few vertices wide and give curves of one to four edges, which no user draws), and so is a
//    group whose extent e (its bounding box's diagonal) is below min_curve_aspect (default 2.5)
//    times its region's mean width, the region's area A over the group's length l: the skeleton
//    of a round region (a bump's top, an eye socket) is a short line or a star of no meaning (a
//    line through a disc of radius R: e l = 4 R^2 < 2.5 pi R^2). For a group whose curves form a
//    tree, l is its longest path, not its total length: a star or a web of any number of arms in
//    a disc spans at most a diameter and goes (with the total length a star of k arms has
//    e l <= 2.83 k R^2, so the noisy, ragged tops of bumps kept webs of three arms and more),
//    while a Y of three bands keeps its arms (its longest path is two of them). A tree of two
//    curves or more also goes when the diameter D of its points has D^2 < min_curve_aspect x A:
//    on noisy scans the skeleton of a bump's ragged top winds between the lobes of its border, a
//    star whose longest path was twice the region's diameter (kCompact in feature_curves.cpp;
//    it took the ridges of noisy bumpy spheres from 9-13 to 0). A band of length
//    l and width w keeps its axis when
//    l > 2.5 w (4, measured, dropped the short ravines at the reflex corners of extruded parts),
//    and a network of thin bands around a part (a cube's edges) is far longer than wide. The area rather than the
//    distance to the boundary: the boundary of a region on a scan is ragged, and its largest distance to the boundary
//    is then far below its half-width.
//  - Ends (extend_curve_ends): the peeling eats a band's tip back to about its half-width, so a
//    ridge stopped that far short of the end of its crease (the ravines of clean extruded parts
//    covered 0.95-0.97 of their creases within one edge length, 1.00 with the extension). Each end
//    point of a curve longer than 3 times the end's u1 (a band's, not a round region's) is
//    extended straight on through the region, vertex by vertex, nearest the ray along its last 8
//    skeleton vertices, to the region's boundary or 1.5 u1 + one edge length, whichever comes
//    first, without touching the skeleton elsewhere (extend_open_ends in feature_curves.cpp).
//  - Smoothing: each curve's points start at their skeleton vertices; end points, junction points
//    (and the first point of a loop through a junction) and points at non-manifold vertices stay
//    put; each other point moves within the star of its skeleton vertex (the union of its incident
//    triangles). Projected block Gauss-Seidel: I is an isotropic quadratic in each point, so the
//    exact minimiser of I over the star with the other points fixed is the nearest point of the
//    star to the unconstrained minimiser; sweeps alternate direction and stop after
//    smoothing_iterations or when no point moves more than 1e-4 mean edge lengths. I never
//    increases, and every point lies on a triangle of the mesh. Like stage 3, the squared lengths
//    pull curved curves towards their chords (a loop shrinks), by less than one edge length.
//    Except on sharp creases (kSharpEdgeAngle, kSharpEdgeContrast): on a noise-free CAD mesh the
//    skeleton runs exactly along a crease's edges, and a point between two such edges of its
//    curve stays at its vertex (the loops along the rims of a faceted cylinder were pulled a third
//    of an edge inside them; on the clean CAD remeshes the median offsets fell to 0.01-0.07 mean
//    edge lengths from up to 0.35: docs/design.md#curve-smoothing).
//    Gauss-Seidel converges slowly along long curves (100 sweeps leave the points on average 0.006
//    mean edge lengths from the converged ones, mostly sliding along the curve).
//  - Output conventions: a skeleton vertex with no skeleton neighbour (a one-vertex region, or an
//    unreferenced vertex in a region: the only point not on a triangle) gives a one-point curve; a
//    clump of junction vertices with no branch gives a one-point curve at its centre (not a
//    junction). Every skeleton vertex has a curve id; the vertices of a junction cluster get the
//    smallest id of the curves that meet there. Curves are numbered by region, then by decreasing
//    length; junctions in the order in which the curves reach them. Each curve has a canonical
//    start and direction that does not depend on the vertex numbering: a junction before an end
//    point, otherwise the end of larger k; a loop without junction starts at its vertex of largest
//    k; loops run towards the neighbour of larger k. Only exact ties in k (broken by vertex index,
//    in the peeling too) make a result depend on the vertex order.
#pragma once

#include <vector>

#include "mesh_topology.h"
#include "progress.h"

namespace featreg {

// Smoothing: a point of a curve whose two edges along the curve are both sharp crease edges of
// the mesh (a noise-free CAD mesh, where the skeleton runs exactly along a crease) stays at its
// vertex. An edge is sharp when its hinge angle is at least kSharpEdgeAngle radians and
// kSharpEdgeContrast times that of every other edge of its two faces (noise of 0.1 mean edge
// lengths gives hinge angles of about 0.3 rad, so a noisy crease is not sharp).
constexpr double kSharpEdgeAngle = 0.35;
constexpr double kSharpEdgeContrast = 10.0;

struct FeatureCurveOptions {
    double omega = 0.9;              // weight of u0 against u1 in Eq. 20 (paper: 0.9), in [0, 1]
    double min_spur_length = 3.0;    // spurs that stick out less than this are removed, in mean edge
                                     // lengths (>= 0); see spur_width_factor
    double spur_width_factor = 2.0;  // >= 0; a spur sticks out by its length minus this factor times
                                     // u1(junction) - u1(end point), the part of it inside the region's
                                     // width at the junction (0: a spur is judged by its length alone)
    int smoothing_iterations = 30;   // cap on the sweeps of the smoothing (0: no smoothing)
    double min_curve_length = 5.0;   // a group of curves joined at junctions, shorter in all than
                                     // this many mean edge lengths, is dropped, and so are twigs
                                     // and links shorter than it (see above; >= 0; 0 keeps all)
    double min_curve_aspect = 2.5;   // and so is a group whose extent e (its bounding box diagonal)
                                     // is below this many times its region's mean width (area A
                                     // over the group's length l): e l < aspect A, or a tree of
                                     // curves whose diameter D has D^2 < aspect A. A round region
                                     // gives no curve, a band longer than 2.5 widths its axis (>= 0)
    bool extend_curve_ends = true;   // curves of bands run on to their region's end (see above);
                                     // false: the skeleton's ends, as the paper's peeling leaves them
};

// One feature curve.
struct FeatureCurve {
    std::vector<double> points;  // 3 per point, smoothed, on the surface; for a closed curve the
                                 // last point joins the first (not repeated)
    std::vector<int> vertices;   // the skeleton vertex of each point (the point before smoothing)
    bool closed = false;         // a loop: without junction, or through one (then it starts there)
    int region = -1;             // the region it belongs to
    int start_junction = -1;     // junction at the first point, -1 for an end point
    int end_junction = -1;       // junction at the last point, -1 for an end point (a loop through
                                 // a junction has start_junction == end_junction)
};

struct FeatureCurves {
    std::vector<int> skeleton;            // per vertex: 1 if on the skeleton, else 0
    std::vector<int> curve;               // per vertex: curve id of a skeleton vertex (junction
                                          // cluster vertices: the smallest id meeting there), else -1
    std::vector<double> skeleton_weight;  // per vertex: k of Eq. 20 (0 outside the regions)
    std::vector<FeatureCurve> curves;
    int junctions = 0;        // number of junctions (clusters with at least one branch)
    double total_length = 0;  // sum of the smoothed curve lengths, in the units of V
    int pruned_spurs = 0;     // spurs removed
    int pruning_rounds = 0;   // rounds of spur removal that removed something
    int dropped_curves = 0;   // curves of the groups shorter than min_curve_length
};

// Throws InputError for options that compute_feature_curves refuses (checked there too).
void check_feature_curve_options(const FeatureCurveOptions& options);

// Drops every group of curves (curves joined at junctions) whose total length is below
// `min_length` (in the units of V), or whose extent e (the diagonal of the bounding box of its
// points) and length l (of a tree of curves: its longest path) have e l < aspect x
// region_area[r] for the largest region r of the group
// (e below aspect times the region's mean width A / l), or that is a tree of two curves or more
// whose points' diameter D has D^2 < aspect x region_area[r]: their curves, junctions and skeleton vertices go, the
// other curves and junctions are renumbered in their order, and total_length and dropped_curves are updated. This is
// the last step of compute_feature_curves (its min_curve_length and min_curve_aspect, with the regions' areas as sums
// of vertex areas).
void drop_short_curves(FeatureCurves& curves, double min_length, const std::vector<double>& region_area = {},
                       double aspect = 0.0);

// Feature curves of the regions given as one label per vertex (-1 outside; labels in [0, nv)),
// with u0 the feature weight of each vertex (only the regions' values are used). `topo` is the
// edge topology of (V, F) (check_triangle_mesh). Throws InputError for invalid options, sizes,
// labels or non-finite weights in a region. `vertex_area`: vertex_areas(V, F) if the caller has it
// (the stages of both kinds of features share one), else null and it is computed here;
// `mean_edge` likewise, mean_edge_length(V, topo), else 0. O(n log n).
FeatureCurves compute_feature_curves(const std::vector<double>& V, const std::vector<int>& F, const EdgeTopology& topo,
                                     const std::vector<int>& region, const std::vector<double>& u0,
                                     const FeatureCurveOptions& options, const Progress& progress = {},
                                     const std::vector<double>* vertex_area = nullptr, double mean_edge = 0);

}  // namespace featreg
