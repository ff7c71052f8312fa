#include "smooth_regions.h"

#include "raw_regions.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "active_contour.h"
#include "mesh_checks.h"
#include "mesh_geometry.h"
#include "scratch.h"
#include "vec3.h"

namespace featreg {
namespace {

using namespace contour;

// E is measured in units of kAreaUnit mean vertex areas (and I in mean edge lengths squared).
// The paper gives no units; with one vertex area per unit, Table 2's alpha = 0.15-0.25 would
// never remove a one-vertex spike of a boundary (that lowers I by at most about 1.5 after the
// t-optimisation), while the paper's figures show such spikes smoothed away. With 4, those alphas
// remove the worst spikes and notches: the squared turning angles of a jagged disc drop 7-8x and
// the region stays within 1% of its area (tests/test_stage3_smooth_regions.py), and on the
// registry meshes, whose regions are often one to three vertices wide, 10-15% of the raw
// region's vertices change; 8 smooths more (a disc with stronger noise also drops 7-8x) but
// reshapes thin regions: 25-30% of their vertices change and V-shaped regions become blobs.
constexpr double kAreaUnit = 4.0;
// No region is left with less than this share of its raw area (see BoundaryOptimiser::region_area_).
constexpr double kMinKeptArea = 0.75;

LoopQP loop_qp(const std::vector<double>& V, const ContourLoop& loop)
{
    LoopQP q;
    q.n = static_cast<int>(loop.edges.size());
    q.closed = loop.closed;
    for (int i = 0; i < q.n; ++i) {
        q.o.push_back(at(V, loop.outside_vertex[i]));
        q.d.push_back(at(V, loop.inside_vertex[i]) - at(V, loop.outside_vertex[i]));
    }
    return q;
}

// The loops of the contour of `inside`: each walked from the start of its chain, or for a closed
// loop from the successor of its first edge in edge order; the loops in the order of their first
// edges. The contour enters each triangle with vertices on both sides through the edge that its
// corners (counter-clockwise) walk from outside to inside and leaves through the edge they walk
// from inside to outside.
struct TracedLoop {
    std::vector<int> edges;
    bool closed = true;
};

std::vector<TracedLoop> trace_loops(const std::vector<int>& F, const EdgeTopology& topo,
                                    const std::vector<std::uint8_t>& inside)
{
    const int ne = topo.num_edges();
    const std::vector<int>& ev = topo.edge_vertices;
    std::vector<int> cand;  // the candidate edges, increasing
    for (int e = 0; e < ne; ++e)
        if (inside[ev[2 * e]] != inside[ev[2 * e + 1]]) cand.push_back(e);
    const int nc = static_cast<int>(cand.size());
    ScratchArray<int> slot(ne, ScratchArray<int>::Use::Sparse);  // read only at candidate edges
    for (int c = 0; c < nc; ++c) slot[cand[c]] = c;
    std::vector<int> succ(nc, -1), pred(nc, -1);
    for (int c = 0; c < nc; ++c) {
        const int e = cand[c], a = ev[2 * e], b = ev[2 * e + 1];
        const int in = inside[a] ? a : b, out = inside[a] ? b : a;
        for (int s = 0; s < 2; ++s) {
            const int f = topo.edge_faces[2 * e + s];
            if (f < 0) continue;
            bool enters = false;  // does f walk this edge from outside to inside?
            for (int k = 0; k < 3; ++k) enters |= F[3 * f + k] == out && F[3 * f + (k + 1) % 3] == in;
            if (!enters) continue;
            for (int k = 0; k < 3; ++k) {
                const int x = F[3 * f + k], y = F[3 * f + (k + 1) % 3];
                if (inside[x] && !inside[y]) {
                    const int next = slot[topo.find_edge(x, y)];
                    succ[c] = next;
                    pred[next] = c;
                }
            }
            break;
        }
    }
    std::vector<TracedLoop> loops;
    std::vector<std::uint8_t> seen(nc, 0);
    for (int c0 = 0; c0 < nc; ++c0) {
        if (seen[c0]) continue;
        // Walk back to the start of an open chain (or once around a loop).
        int s = c0;
        while (pred[s] >= 0 && pred[s] != c0) s = pred[s];
        TracedLoop loop;
        loop.closed = pred[s] >= 0;  // the walk back ended at c0's successor: a closed loop
        for (int c = s; c >= 0 && !seen[c]; c = succ[c]) {
            seen[c] = 1;
            loop.edges.push_back(cand[c]);
        }
        loops.push_back(std::move(loop));
    }
    return loops;
}

}  // namespace

std::vector<ContourLoop> trace_contour(const std::vector<int>& F, const EdgeTopology& topo,
                                       const std::vector<std::uint8_t>& inside)
{
    std::vector<ContourLoop> out;
    for (TracedLoop& l : trace_loops(F, topo, inside)) {
        ContourLoop loop;
        loop.closed = l.closed;
        for (int e : l.edges) {
            const int a = topo.edge_vertices[2 * e], b = topo.edge_vertices[2 * e + 1];
            loop.inside_vertex.push_back(inside[a] ? a : b);
            loop.outside_vertex.push_back(inside[a] ? b : a);
        }
        loop.t.assign(l.edges.size(), 0.5);
        loop.edges = std::move(l.edges);
        out.push_back(std::move(loop));
    }
    return out;
}

double internal_energy(const std::vector<double>& V, const ContourLoop& loop)
{
    return qp_energy(loop_qp(V, loop), loop.t);
}

double optimize_contour(const std::vector<double>& V, ContourLoop& loop)
{
    const LoopQP q = loop_qp(V, loop);
    solve_qp(q, loop.t);
    return qp_energy(q, loop.t);
}

void check_smooth_region_options(const SmoothRegionOptions& o)
{
    if (!(o.alpha >= 0 && o.alpha <= 1))
        throw InputError("alpha must be in [0, 1] (got " + std::to_string(o.alpha) + ").");
    if (o.max_rounds < 0) throw InputError("max_rounds: the round cap must be >= 0.");
    if (o.window < 0 || o.window > 64) throw InputError("window: the window must be in [0, 64].");
}

namespace {

// The greedy moves of steps (c)-(e) (see the header) on the live contour (active_contour.h),
// with the t-optimisation of step (b) for whole loops. One trial move (try_move) of a simple
// vertex v: find_run finds the run of v's neighbours on the other side and the piece of the
// contour that the move replaces; screen rejects the move when even the lower bound of the new
// internal energy cannot lower J; relax re-optimises the t's of the stretch around the piece
// before and after the move; commit writes a kept move into the contour and the regions.
// Coordinates in mean edge lengths and areas in kAreaUnit mean vertex areas
// (docs/design.md#units-of-stage-3).
class BoundaryOptimiser
{
public:
    BoundaryOptimiser(const std::vector<double>& V, const std::vector<int>& F, const EdgeTopology& topo,
                      const std::vector<int>& raw_region, int regions, const SmoothRegionOptions& o,
                      const VertexAdjacency* adjacency, const std::vector<double>* vertex_area, double mean_edge);
    BoundaryOptimiser(const BoundaryOptimiser&) = delete;  // it points into itself (vertex_area_)
    BoundaryOptimiser& operator=(const BoundaryOptimiser&) = delete;

    // Exact t's of every loop (in the order of trace_loops); returns I(C). A loop that no kept move
    // has touched has the same optimum as before: it is not solved again.
    double optimize_all(bool warm);
    // Round 0 tries every boundary vertex: the vertices of the candidate edges.
    void mark_boundary();
    // One round: (c) removals, then (d) additions, over the vertices near the moves of the
    // previous round; counts the moves into `out`. Returns how many moves were kept.
    int round(SmoothRegions& out);
    // The loops in the order and with the starts of trace_loops.
    void restore_trace_order();
    // The loops, the external energy and the regions into `out`; the last call.
    void take_result(SmoothRegions& out);

private:
    struct Where {
        int loop, idx;
    };
    // A trial move of v. With the one run r_a .. r_b of neighbours on the other side of v (ring
    // indices mod d), the contour crosses the star of v from the link edge l_b = (r_b, r_b+1) to
    // l_a-1 along the spokes r_b, ..., r_a when v is inside, and from l_a-1 to l_b along r_a, ...,
    // r_b when v is outside; after the move it runs between the same link edges along the other
    // spokes. The piece that the move replaces is points i_in .. i_out (unwrapped) of loop `loop`
    // (n points); the stretch around it holds nb points before and na after it, or the whole
    // loop (`cyclic`) when those would meet.
    struct Move {
        int v = -1;
        VertexRingCache::Ring r{};
        const std::uint8_t* inside = nullptr;
        int d = 0, a = -1, b = -1, run = 0, rest = 0, before_a = 0, link_in = 0, link_out = 0;
        bool was = false, now = false;
        int loop = -1, n = 0, i_in = 0, i_out = 0, m_old = 0;
        bool closed = true, cyclic = false;
        int nb = 0, na = 0;
        bool other(int k) const { return inside[r.ring[k]] != was; }
        int wrap(int i) const { return closed ? ((i % n) + n) % n : i; }
        // Spoke k's position in the piece (1 .. m - 2) before and after the move.
        int old_pos(int k) const { return other(k) ? 1 + (was ? (b - k + d) % d : (k - a + d) % d) : -1; }
        int new_pos(int k) const
        {
            return other(k) ? -1 : 1 + (was ? (k - b - 1 + 2 * d) % d : (before_a - k + d) % d);
        }
    };

    P3 scaled(int v) const { return P3{V_[3 * v] / L_, V_[3 * v + 1] / L_, V_[3 * v + 2] / L_}; }
    void trace_raw_contour(const std::vector<int>& F);
    Point make_point(int e, int in, int out, double t) const;
    void index_loop(int li, int from);
    void mark(int v);
    bool simple(const VertexRingCache::Ring& r) const;
    int inside_neighbours(int v);
    bool strip_end(int v);
    double local_internal(int v, const VertexRingCache::Ring& r) const;
    bool movable(int v, const VertexRingCache::Ring& r);
    bool find_run(Move& m) const;
    bool screen(const Move& m, double de);
    void push_point(LocalContour& lc, const Move& m, int pos) const;
    int gather(LocalContour& lc, const Move& m, bool moved_side);
    void select_star(LocalContour& lc, const Move& m, bool moved_side, int base);
    double relax(const Move& m, int& base);
    void commit(const Move& m, int base);
    bool try_move(int v);

    const std::vector<double>& V_;
    const EdgeTopology& topo_;
    const SmoothRegionOptions& o_;
    const int regions_, window_;
    double L_ = 1;  // the mean edge length
    // Vertex areas in kAreaUnit mean vertex areas: area(v). The areas are the caller's (or
    // own_area_), divided on use: a scaled copy per kind took 18 MiB of the all-stages filter's
    // peak at 2.4M vertices, for each kind.
    double area(int v) const { return (*vertex_area_)[v] / area_unit_; }
    std::vector<double> own_area_;
    const std::vector<double>* vertex_area_ = nullptr;
    double area_unit_ = 1;
    std::vector<std::uint8_t> raw_, inside_;  // in the raw region; in the current one
    ScratchArray<Where> where_;               // where each candidate edge's point is
    std::vector<Loop> loops_;
    VertexCorners own_corners_;  // when the caller gave none
    VertexRingCache rings_;
    // The region of each inside vertex: a vertex that joins takes the region of its inside
    // neighbours (one run of them, so one region: moves never merge regions).
    std::vector<int> label_;
    // The area of each region, raw and now: a removal that would leave a region less than
    // kMinKeptArea of its raw area is refused (thin regions would otherwise be eaten: J favours
    // short boundaries, and a band two vertices wide is mostly boundary).
    // Likewise for the vertex count: no removal below stage 2's floor (or below the raw count of
    // a region that the user made smaller than that), so that stage 3 never makes a speck.
    std::vector<double> raw_area_, region_area_;
    std::vector<int> region_size_, min_size_;
    // The vertices to try in this round and in the next (queued_: in next_dirty_), and every
    // vertex that a kept move moved (for E).
    std::vector<int> dirty_, next_dirty_, moved_;
    std::vector<std::uint8_t> queued_;
    // Scratch arrays, kept from one trial move to the next: the order of a pass, strip_end's
    // search, the stretch before and after a move (relax), the screened stretch after and before
    // it (ap_, ad_: points and directions; bp_), the star's points and a kept move's new points.
    std::vector<std::pair<double, int>> order_;
    std::vector<int> band_path_, band_depth_;
    LocalContour before_, after_;
    std::vector<P3> ap_, ad_, bp_;
    BoundScratch bound_scratch_;
    std::vector<int> core_;
    std::vector<Point> fresh_;
};

BoundaryOptimiser::BoundaryOptimiser(const std::vector<double>& V, const std::vector<int>& F, const EdgeTopology& topo,
                                     const std::vector<int>& raw_region, int regions, const SmoothRegionOptions& o,
                                     const VertexAdjacency* adjacency, const std::vector<double>* vertex_area,
                                     double mean_edge)
    : V_(V),
      topo_(topo),
      o_(o),
      regions_(regions),
      window_(o.window),
      where_(topo.num_edges(), ScratchArray<Where>::Use::Sparse),
      own_corners_(adjacency ? VertexCorners{} : vertex_corners(static_cast<int>(V.size() / 3), F)),
      rings_(adjacency ? VertexRingCache(*adjacency, topo, F) : VertexRingCache(own_corners_, F)),
      label_(raw_region)
{
    const int nv = static_cast<int>(V.size() / 3);
    // Scale-free units: lengths in mean edge lengths, areas in mean vertex areas.
    L_ = mean_edge > 0 ? mean_edge : mean_edge_length(V, topo);
    if (!vertex_area) own_area_ = vertex_areas(V, F);
    vertex_area_ = vertex_area ? vertex_area : &own_area_;
    double total = 0;
    int with_area = 0;
    for (double a : *vertex_area_) {
        total += a;
        with_area += a > 0;
    }
    area_unit_ = kAreaUnit * total / std::max(with_area, 1);

    raw_.resize(nv);
    for (int v = 0; v < nv; ++v) raw_[v] = raw_region[v] >= 0;
    inside_ = raw_;
    trace_raw_contour(F);
    raw_area_.assign(std::max(regions, 0), 0.0);
    region_size_.assign(std::max(regions, 0), 0);
    for (int v = 0; v < nv; ++v)
        if (label_[v] >= 0 && label_[v] < regions) raw_area_[label_[v]] += area(v), ++region_size_[label_[v]];
    region_area_ = raw_area_;
    const int size_floor = RawRegionOptions{}.min_region_vertices;
    min_size_ = region_size_;
    for (int& n : min_size_) n = std::min(n, size_floor);
    queued_.assign(nv, 0);
}

// Step (a): the contour of the raw regions, every t = 0.5.
void BoundaryOptimiser::trace_raw_contour(const std::vector<int>& F)
{
    const std::vector<int>& ev = topo_.edge_vertices;
    for (TracedLoop& tl : trace_loops(F, topo_, inside_)) {
        Loop l;
        l.closed = tl.closed;
        l.pts.reserve(tl.edges.size());
        for (int e : tl.edges) {
            const int a = ev[2 * e], b = ev[2 * e + 1];
            l.pts.push_back(make_point(e, inside_[a] ? a : b, inside_[a] ? b : a, 0.5));
        }
        loops_.push_back(std::move(l));
        index_loop(static_cast<int>(loops_.size()) - 1, 0);
    }
}

Point BoundaryOptimiser::make_point(int e, int in, int out, double t) const
{
    Point p;
    p.edge = e;
    p.in = in;
    p.out = out;
    p.t = t;
    p.o = scaled(out);
    p.d = scaled(in) - p.o;
    return p;
}

void BoundaryOptimiser::index_loop(int li, int from)
{
    const std::vector<Point>& pts = loops_[li].pts;
    for (int i = from; i < static_cast<int>(pts.size()); ++i) where_[pts[i].edge] = {li, i};
}

void BoundaryOptimiser::mark(int v)
{
    if (!queued_[v]) {
        queued_[v] = 1;
        next_dirty_.push_back(v);
    }
}

double BoundaryOptimiser::optimize_all(bool warm)
{
    double internal = 0;
    std::vector<double> t;
    QPWork work;
    for (Loop& l : loops_) {
        if (l.changed) {
            const LoopQP q = loop_qp(l);
            t.resize(q.n);
            for (int i = 0; i < q.n; ++i) t[i] = l.pts[i].t;
            solve_qp(q, t, work, warm);
            l.internal = qp_energy(q, t);
            for (int i = 0; i < q.n; ++i) l.pts[i].t = t[i];
            l.changed = false;
        }
        internal += l.internal;
    }
    return internal;
}

// A vertex may move when it is an interior manifold vertex whose ring has exactly one run of
// inside neighbours and one run of outside neighbours (removing or adding it keeps the topology).
bool BoundaryOptimiser::simple(const VertexRingCache::Ring& r) const
{
    if (r.kind != VertexRings::Closed) return false;
    int changes = 0;
    for (int k = 0; k < r.size; ++k) changes += inside_[r.ring[k]] != inside_[r.ring[(k + 1) % r.size]];
    return changes == 2;
}

int BoundaryOptimiser::inside_neighbours(int v)
{
    const VertexRingCache::Ring r = rings_.get(v);
    int n = 0;
    for (int k = 0; k < r.size; ++k) n += inside_[r.ring[k]];
    return n;
}

// The end of a band one or two vertices wide is kept: a vertex with at most two inside
// neighbours from which a path of kBandLength thin inside vertices (at most four inside
// neighbours each; inside a thick region a vertex has six) runs into the region. Locally such
// an end is the same as a one-vertex spike, and removing it would pay in the same way, so
// without this rule such bands (the creases of CAD parts, the eyelids of a scan) would be
// eaten from their ends one vertex at a time; a spike of a thick region's jagged boundary
// reaches thick vertices within a step or two and stays removable.
bool BoundaryOptimiser::strip_end(int v)
{
    constexpr int kBandLength = 4;
    const int n = inside_neighbours(v);
    if (n == 0 || n > 2) return false;
    band_path_.assign(1, v);
    band_depth_.assign(1, 0);
    for (size_t head = 0; head < band_path_.size(); ++head) {
        if (band_depth_[head] == kBandLength) return true;
        const VertexRingCache::Ring r = rings_.get(band_path_[head]);
        for (int k = 0; k < r.size; ++k) {
            const int u = r.ring[k];
            if (!inside_[u] || std::find(band_path_.begin(), band_path_.end(), u) != band_path_.end()) continue;
            if (inside_neighbours(u) > 4) continue;
            band_path_.push_back(u);
            band_depth_.push_back(band_depth_[head] + 1);
            if (band_path_.size() > 64) return true;  // a thin part this large is a band
        }
    }
    return false;
}

// Local internal energy (Eq. 16): the terms of the contour points on the edges of v.
double BoundaryOptimiser::local_internal(int v, const VertexRingCache::Ring& r) const
{
    double s = 0;
    for (int k = 0; k < r.size; ++k)
        if (inside_[r.ring[k]] != inside_[v]) {
            const Where w = where_[topo_.find_edge(v, r.ring[k])];
            s += loops_[w.loop].l_term(w.idx) + loops_[w.loop].k_term(w.idx);
        }
    return s;
}

// A simple vertex that is not the end of a band, and whose removal leaves its region above the
// floors of area and vertex count.
bool BoundaryOptimiser::movable(int v, const VertexRingCache::Ring& r)
{
    if (!simple(r) || (inside_[v] && strip_end(v))) return false;
    const int l = label_[v];
    return !(inside_[v] && l >= 0 && l < regions_ &&
             (region_area_[l] - area(v) < kMinKeptArea * raw_area_[l] || region_size_[l] - 1 < min_size_[l]));
}

// The run of m.v's neighbours on the other side, the link edges and the piece of the contour
// between them (see Move), and the stretch around it. False when the contour does not cross the
// star as expected.
bool BoundaryOptimiser::find_run(Move& m) const
{
    const VertexRingCache::Ring& r = m.r;
    const int d = m.d = r.size;
    m.inside = inside_.data();
    m.was = inside_[m.v];
    m.now = !m.was;
    for (int k = 0; k < d; ++k) {
        if (m.other(k) && !m.other((k + d - 1) % d)) m.a = k;
        if (m.other(k) && !m.other((k + 1) % d)) m.b = k;
    }
    m.run = (m.b - m.a + d) % d + 1;
    m.rest = d - m.run;
    m.before_a = (m.a + d - 1) % d;
    m.link_in = m.was ? m.b : m.before_a;
    m.link_out = m.was ? m.before_a : m.b;
    auto link_edge = [&](int k) { return topo_.find_edge(r.ring[k], r.ring[(k + 1) % d]); };
    const int e_in = link_edge(m.link_in);
    const Where w_in = where_[e_in];
    if (w_in.loop < 0 || w_in.loop >= static_cast<int>(loops_.size())) return false;
    const Loop& lp = loops_[w_in.loop];
    m.loop = w_in.loop;
    m.n = static_cast<int>(lp.pts.size());
    m.closed = lp.closed;
    m.i_in = w_in.idx;
    if (m.i_in < 0 || m.i_in >= m.n || lp.pts[m.i_in].edge != e_in) return false;
    m.m_old = m.run + 2;
    m.i_out = m.i_in + m.m_old - 1;  // unwrapped
    if ((!lp.closed && m.i_out >= m.n) || lp.pts[m.wrap(m.i_out)].edge != link_edge(m.link_out)) return false;
    // The stretch: `window` + 2 points before and after the piece, or the whole loop when those
    // would meet.
    const int g = window_ + 2;
    if (lp.closed) {
        m.cyclic = m.n - m.m_old < 2 * g;
        if (!m.cyclic) m.nb = m.na = g;
    } else {
        m.nb = std::min(g, m.i_in);
        m.na = std::min(g, m.n - 1 - m.i_out);
    }
    return true;
}

// Screening on plain arrays of points: the stretch after the move with the new points at
// t = 0.5, and a lower bound of the change of I over all t's of the stretch. When even the bound
// (less a margin for rounding) does not lower J, the relaxation could not either, and most trial
// moves end here (returns false). Only the terms that involve a point of the piece differ
// between the two stretches (the others cancel), so the change of I at the current t's is taken
// on those. de: the change of E.
bool BoundaryOptimiser::screen(const Move& m, double de)
{
    const Loop& lp = loops_[m.loop];
    const int n = m.n, nb = m.nb, na = m.na, rest = m.rest, d = m.d;
    const int back = std::min(window_, nb), fwd = std::min(window_, na);
    const int la = nb + rest + 2 + na, hi = nb + rest + 1 + fwd;
    ap_.resize(la);
    ad_.resize(la);
    for (int j = 0, i = m.wrap(m.i_in - nb); j <= nb; ++j, i = i + 1 < n ? i + 1 : 0) {
        ap_[j] = lp.pts[i].pos();
        ad_[j] = lp.pts[i].d;
    }
    for (int pos = 1; pos <= rest; ++pos) {
        const int u = m.r.ring[m.was ? (m.b + pos) % d : (m.before_a - pos + 1 + d) % d];
        const P3 q = scaled(m.now ? u : m.v);
        ad_[nb + pos] = scaled(m.now ? m.v : u) - q;
        ap_[nb + pos] = q + 0.5 * ad_[nb + pos];
    }
    for (int j = nb + rest + 1, i = m.wrap(m.i_out); j < la; ++j, i = i + 1 < n ? i + 1 : 0) {
        ap_[j] = lp.pts[i].pos();
        ad_[j] = lp.pts[i].d;
    }
    const int k0 = std::min(2, nb), k1 = std::min(2, na), lb = k0 + m.m_old + k1;
    bp_.resize(lb);
    for (int j = 0, i = m.wrap(m.i_in - k0); j < lb; ++j, i = i + 1 < n ? i + 1 : 0) bp_[j] = lp.pts[i].pos();
    const double e_old = stretch_energy(bp_.data(), lb, k0, k0 + m.m_old - 1);
    const double e_new = stretch_energy(ap_.data(), la, nb, nb + rest + 1);
    const double drop = stretch_bound(ap_.data(), ad_.data(), la, nb - back, hi, 0.0, bound_scratch_);
    const double change = e_new - e_old + drop - 1e-9 * (1 + e_new + e_old - drop);
    return o_.alpha * change + (1 - o_.alpha) * de < -1e-9;
}

void BoundaryOptimiser::push_point(LocalContour& lc, const Move& m, int pos) const
{
    const Point& q = loops_[m.loop].pts[pos];
    lc.p.push_back({q.pos(), q.o, q.d, q.t, -1, -1, pos, q.in, q.out});
}

// The stretch of the move into lc, before the move (moved_side false) or after it with the new
// points at t = 0.5, and its selection (select_star). Returns the index of the piece's first
// point (on the link edge l_in) in lc.
int BoundaryOptimiser::gather(LocalContour& lc, const Move& m, bool moved_side)
{
    const VertexRingCache::Ring& r = m.r;
    const int d = m.d;
    lc.p.clear();
    for (int j = m.nb; j > 0; --j) push_point(lc, m, m.wrap(m.i_in - j));
    const int base = static_cast<int>(lc.p.size());
    push_point(lc, m, m.i_in);
    if (!moved_side) {
        for (int j = 1; j <= m.run; ++j) push_point(lc, m, m.wrap(m.i_in + j));
    } else {
        lc.p.resize(base + 1 + m.rest);
        for (int k = 0; k < d; ++k) {
            const int pos = m.new_pos(k);
            if (pos < 0) continue;
            const int u = r.ring[k], in = m.now ? m.v : u, outv = m.now ? u : m.v;
            LocalContour::LP& q = lc.p[base + pos];
            q.o = scaled(outv);
            q.d = scaled(in) - q.o;
            q.t = 0.5;
            q.pos = q.o + 0.5 * q.d;
            q.src = -1 - k;
            q.in = in;
            q.out = outv;
        }
    }
    push_point(lc, m, m.wrap(m.i_out));
    const int tail = m.cyclic ? m.n - m.m_old : m.na;
    for (int j = 1; j <= tail; ++j) push_point(lc, m, m.wrap(m.i_out + j));
    lc.link(m.cyclic);
    select_star(lc, m, moved_side, base);
    return base;
}

// The selection of the stretch lc (gather): the candidate edges of the star of v in the order of
// its faces and their corners, and `window` points on either side.
void BoundaryOptimiser::select_star(LocalContour& lc, const Move& m, bool moved_side, int base)
{
    const VertexRingCache::Ring& r = m.r;
    const int d = m.d;
    const int piece = moved_side ? m.rest + 2 : m.m_old;
    auto spoke = [&](int k) {
        const int pos = moved_side ? m.new_pos(k) : m.old_pos(k);
        return pos < 0 ? -1 : base + pos;
    };
    core_.clear();
    for (int k = 0; k < d; ++k) {
        const int c = r.corner[k] % 3;
        for (int j = 0; j < 3; ++j) {
            const int which = (j - c + 3) % 3;  // 0: spoke k, 1: link k, 2: spoke k + 1
            const int i = which == 0        ? spoke(k)
                          : which == 2      ? spoke((k + 1) % d)
                          : k == m.link_in  ? base
                          : k == m.link_out ? base + piece - 1
                                            : -1;
            if (i >= 0) core_.push_back(i);
        }
    }
    lc.select(core_.data(), static_cast<int>(core_.size()), window_);
}

// The change of I by the move with the t's of the stretch re-optimised (two projected
// Gauss-Seidel sweeps, the others fixed): before_ and after_ hold the stretch before and after
// the move, base the piece's first point in after_.
double BoundaryOptimiser::relax(const Move& m, int& base)
{
    gather(before_, m, false);
    const double i_before = before_.energy();
    base = gather(after_, m, true);
    after_.relax(2);
    const double i_after = after_.energy();
    return i_after - i_before;
}

// Keeps the move: the new t's, then the new piece in place of the old one; v changes side and
// region, and the vertices of the re-optimised points are tried again in the next round.
void BoundaryOptimiser::commit(const Move& m, int base)
{
    Loop& lp = loops_[m.loop];
    lp.changed = true;
    for (const LocalContour::LP& q : after_.p)
        if (q.src >= 0) lp.pts[q.src].t = q.t;
    fresh_.clear();
    for (int j = 0; j < m.rest; ++j) {
        const LocalContour::LP& q = after_.p[base + 1 + j];
        const int k = -1 - q.src;
        Point p;
        p.edge = topo_.find_edge(m.v, m.r.ring[k]);
        p.in = q.in;
        p.out = q.out;
        p.t = q.t;
        p.o = q.o;
        p.d = q.d;
        fresh_.push_back(p);
    }
    int i_in = m.i_in;
    if (i_in + m.m_old > m.n) {  // the piece wraps around the end of a closed loop's array
        std::rotate(lp.pts.begin(), lp.pts.begin() + i_in, lp.pts.end());
        i_in = 0;
        index_loop(m.loop, 0);
    }
    lp.pts.erase(lp.pts.begin() + i_in + 1, lp.pts.begin() + i_in + 1 + m.run);
    lp.pts.insert(lp.pts.begin() + i_in + 1, fresh_.begin(), fresh_.end());
    index_loop(m.loop, i_in + 1);
    const int v = m.v;
    inside_[v] = m.now;
    if (m.now) {
        for (int k = 0; k < m.d; ++k)
            if (inside_[m.r.ring[k]]) label_[v] = label_[m.r.ring[k]];
        if (label_[v] >= 0 && label_[v] < regions_) region_area_[label_[v]] += area(v), ++region_size_[label_[v]];
    } else {
        if (label_[v] >= 0 && label_[v] < regions_) region_area_[label_[v]] -= area(v), --region_size_[label_[v]];
        label_[v] = -1;
    }
    for (int i : after_.items) {
        mark(after_.p[i].in);
        mark(after_.p[i].out);
    }
    moved_.push_back(v);
}

// Tries moving v to the other side; keeps the move when J drops. Returns whether kept.
bool BoundaryOptimiser::try_move(int v)
{
    Move m;
    m.v = v;
    m.r = rings_.get(v);
    if (!movable(v, m.r) || !find_run(m)) return false;
    const double de = (m.now == raw_[v] ? -1.0 : 1.0) * area(v);
    if (!m.cyclic && !screen(m, de)) return false;
    int base = 0;
    const double dj = o_.alpha * relax(m, base) + (1 - o_.alpha) * de;
    if (!(dj < -1e-9)) return false;  // a margin, so that rounding never decides a move
    commit(m, base);
    return true;
}

void BoundaryOptimiser::mark_boundary()
{
    for (const Loop& l : loops_)
        for (const Point& p : l.pts) {
            mark(p.in);
            mark(p.out);
        }
}

int BoundaryOptimiser::round(SmoothRegions& out)
{
    dirty_.swap(next_dirty_);
    next_dirty_.clear();
    for (int v : dirty_) queued_[v] = 0;
    int moves = 0;
    for (int pass = 0; pass < 2; ++pass) {  // (c) removals, then (d) additions
        // Boundary vertices in decreasing (removals) or increasing (additions) local internal
        // energy (Eq. 16).
        order_.clear();
        for (int v : dirty_) {
            if (inside_[v] != (pass == 0)) continue;
            const VertexRingCache::Ring r = rings_.get(v);
            bool boundary = false;
            for (int k = 0; k < r.size && !boundary; ++k) boundary = inside_[r.ring[k]] != inside_[v];
            if (boundary && simple(r)) order_.emplace_back(pass == 0 ? -local_internal(v, r) : local_internal(v, r), v);
        }
        std::sort(order_.begin(), order_.end());
        for (const auto& [key, v] : order_) {
            (void)key;
            if (inside_[v] != (pass == 0)) continue;
            if (try_move(v)) {
                ++moves;
                ++(pass == 0 ? out.removed : out.added);
            }
        }
    }
    return moves;
}

void BoundaryOptimiser::restore_trace_order()
{
    std::vector<std::pair<int, int>> first;  // (first edge, loop)
    for (int li = 0; li < static_cast<int>(loops_.size()); ++li) {
        std::vector<Point>& pts = loops_[li].pts;
        int m = 0;
        for (int i = 1; i < static_cast<int>(pts.size()); ++i)
            if (pts[i].edge < pts[m].edge) m = i;
        first.emplace_back(pts[m].edge, li);
        if (loops_[li].closed) std::rotate(pts.begin(), pts.begin() + (m + 1) % pts.size(), pts.end());
    }
    std::sort(first.begin(), first.end());
    std::vector<Loop> sorted;
    sorted.reserve(loops_.size());
    for (const auto& [e, li] : first) {
        (void)e;
        sorted.push_back(std::move(loops_[li]));
    }
    loops_.swap(sorted);
}

void BoundaryOptimiser::take_result(SmoothRegions& out)
{
    for (const Loop& l : loops_) {
        ContourLoop c;
        c.closed = l.closed;
        for (const Point& p : l.pts) {
            c.edges.push_back(p.edge);
            c.inside_vertex.push_back(p.in);
            c.outside_vertex.push_back(p.out);
            c.t.push_back(p.t);
        }
        c.region = label_[c.inside_vertex.front()];
        out.loops.push_back(std::move(c));
    }
    std::sort(moved_.begin(), moved_.end());
    moved_.erase(std::unique(moved_.begin(), moved_.end()), moved_.end());
    double ext = 0;
    for (int v : moved_) ext += inside_[v] != raw_[v] ? area(v) : 0.0;
    out.external_after = ext;
    out.region = std::move(label_);
}

}  // namespace

SmoothRegions compute_smooth_regions(const std::vector<double>& V, const std::vector<int>& F, const EdgeTopology& topo,
                                     const std::vector<int>& raw_region, const SmoothRegionOptions& o,
                                     const Progress& progress, const VertexAdjacency* adjacency,
                                     const std::vector<double>* vertex_area, double mean_edge)
{
    const int nv = static_cast<int>(V.size() / 3);
    check_smooth_region_options(o);
    if (static_cast<int>(raw_region.size()) != nv) throw InputError("There must be one region label per vertex.");
    check_vertex_area(vertex_area, static_cast<size_t>(nv));
    int regions = 0;
    for (int r : raw_region) regions = std::max(regions, r + 1);

    BoundaryOptimiser optimiser(V, F, topo, raw_region, regions, o, adjacency, vertex_area,
                                mean_edge);  // step (a): S = R
    SmoothRegions out;
    out.regions = regions;
    report(progress, 5, "Smooth regions: optimising the initial contour");
    out.internal_before = optimiser.optimize_all(false);  // step (b)
    out.external_before = 0;
    out.energy_before = o.alpha * out.internal_before;

    optimiser.mark_boundary();  // steps (c)-(e)
    for (out.rounds = 0; out.rounds < o.max_rounds && o.alpha > 0; ++out.rounds) {
        const int moves = optimiser.round(out);
        report(progress, 10 + std::min(80, 8 * out.rounds), "Smooth regions: moving the boundary");
        if (moves == 0) {
            out.converged = true;
            break;
        }
    }
    if (o.alpha == 0) out.converged = true;

    report(progress, 92, "Smooth regions: optimising the final contour");
    optimiser.restore_trace_order();
    out.internal_after = optimiser.optimize_all(true);  // from the t's of the moves: near the optimum
    optimiser.take_result(out);
    out.energy_after = o.alpha * out.internal_after + (1 - o.alpha) * out.external_after;
    report(progress, 100, "Smooth regions: done");
    return out;
}

}  // namespace featreg
