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
// No region is left with less than this share of its raw area (see label / region_area below).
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
    ScratchArray<int> slot(ne);  // read only at candidate edges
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

SmoothRegions compute_smooth_regions(const std::vector<double>& V, const std::vector<int>& F, const EdgeTopology& topo,
                                     const std::vector<int>& raw_region, const SmoothRegionOptions& o,
                                     const Progress& progress)
{
    const int nv = static_cast<int>(V.size() / 3);
    check_smooth_region_options(o);
    if (static_cast<int>(raw_region.size()) != nv) throw InputError("There must be one region label per vertex.");
    int regions = 0;
    for (int r : raw_region) regions = std::max(regions, r + 1);

    // Scale-free units: lengths in mean edge lengths, areas in mean vertex areas.
    const double L = mean_edge_length(V, topo);
    auto scaled = [&](int v) { return P3{V[3 * v] / L, V[3 * v + 1] / L, V[3 * v + 2] / L}; };
    std::vector<double> area = vertex_areas(V, F);
    double total = 0;
    int with_area = 0;
    for (double a : area) {
        total += a;
        with_area += a > 0;
    }
    const double area_unit = kAreaUnit * total / std::max(with_area, 1);
    for (double& a : area) a /= area_unit;

    std::vector<std::uint8_t> raw(nv);
    for (int v = 0; v < nv; ++v) raw[v] = raw_region[v] >= 0;
    std::vector<std::uint8_t> inside = raw;
    const std::vector<int>& ev = topo.edge_vertices;

    // The contour: loops of points, and where each candidate edge's point is.
    struct Where {
        int loop, idx;
    };
    ScratchArray<Where> where(topo.num_edges());  // read only at candidate edges
    std::vector<Loop> loops;
    auto make_point = [&](int e, int in, int out, double t) {
        Point p;
        p.edge = e;
        p.in = in;
        p.out = out;
        p.t = t;
        p.o = scaled(out);
        p.d = scaled(in) - p.o;
        return p;
    };
    auto index_loop = [&](int li, int from) {
        const std::vector<Point>& pts = loops[li].pts;
        for (int i = from; i < static_cast<int>(pts.size()); ++i) where[pts[i].edge] = {li, i};
    };
    for (TracedLoop& tl : trace_loops(F, topo, inside)) {
        Loop l;
        l.closed = tl.closed;
        l.pts.reserve(tl.edges.size());
        for (int e : tl.edges) {
            const int a = ev[2 * e], b = ev[2 * e + 1];
            l.pts.push_back(make_point(e, inside[a] ? a : b, inside[a] ? b : a, 0.5));
        }
        loops.push_back(std::move(l));
        index_loop(static_cast<int>(loops.size()) - 1, 0);
    }
    // Exact t's of every loop (in the order of trace_loops); returns I(C).
    // A loop that no kept move has touched has the same optimum as before: it is not solved again.
    auto optimize_all = [&](bool warm) {
        double internal = 0;
        std::vector<double> t;
        QPWork work;
        for (Loop& l : loops) {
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
    };

    SmoothRegions out;
    out.regions = regions;
    report(progress, 5, "Smooth regions: optimising the initial contour");
    out.internal_before = optimize_all(false);
    out.external_before = 0;
    out.energy_before = o.alpha * out.internal_before;

    VertexRingCache rings(nv, F);
    // A vertex may move when it is an interior manifold vertex whose ring has exactly one run of
    // inside neighbours and one run of outside neighbours (removing or adding it keeps the topology).
    auto simple = [&](const VertexRingCache::Ring& r) {
        if (r.kind != VertexRings::Closed) return false;
        int changes = 0;
        for (int k = 0; k < r.size; ++k) changes += inside[r.ring[k]] != inside[r.ring[(k + 1) % r.size]];
        return changes == 2;
    };
    // The end of a band one or two vertices wide is kept: a vertex with at most two inside
    // neighbours from which a path of kBandLength thin inside vertices (at most four inside
    // neighbours each; inside a thick region a vertex has six) runs into the region. Locally such
    // an end is the same as a one-vertex spike, and removing it would pay in the same way, so
    // without this rule such bands (the creases of CAD parts, the eyelids of a scan) would be
    // eaten from their ends one vertex at a time; a spike of a thick region's jagged boundary
    // reaches thick vertices within a step or two and stays removable.
    constexpr int kBandLength = 4;
    auto inside_neighbours = [&](int v) {
        const VertexRingCache::Ring r = rings.get(v);
        int n = 0;
        for (int k = 0; k < r.size; ++k) n += inside[r.ring[k]];
        return n;
    };
    std::vector<int> band_path, band_depth;
    auto strip_end = [&](int v) {
        const int n = inside_neighbours(v);
        if (n == 0 || n > 2) return false;
        band_path.assign(1, v);
        band_depth.assign(1, 0);
        for (size_t head = 0; head < band_path.size(); ++head) {
            if (band_depth[head] == kBandLength) return true;
            const VertexRingCache::Ring r = rings.get(band_path[head]);
            for (int k = 0; k < r.size; ++k) {
                const int u = r.ring[k];
                if (!inside[u] || std::find(band_path.begin(), band_path.end(), u) != band_path.end()) continue;
                if (inside_neighbours(u) > 4) continue;
                band_path.push_back(u);
                band_depth.push_back(band_depth[head] + 1);
                if (band_path.size() > 64) return true;  // a thin part this large is a band
            }
        }
        return false;
    };
    // Local internal energy (Eq. 16): the terms of the contour points on the edges of v.
    auto local_internal = [&](int v, const VertexRingCache::Ring& r) {
        double s = 0;
        for (int k = 0; k < r.size; ++k)
            if (inside[r.ring[k]] != inside[v]) {
                const Where w = where[topo.find_edge(v, r.ring[k])];
                s += loops[w.loop].l_term(w.idx) + loops[w.loop].k_term(w.idx);
            }
        return s;
    };

    // The region of each inside vertex: a vertex that joins takes the region of its inside
    // neighbours (one run of them, so one region: moves never merge regions).
    std::vector<int> label(raw_region);
    // The area of each region, raw and now: a removal that would leave a region less than
    // kMinKeptArea of its raw area is refused (thin regions would otherwise be eaten: J favours
    // short boundaries, and a band two vertices wide is mostly boundary).
    // Likewise for the vertex count: no removal below stage 2's floor (or below the raw count of
    // a region that the user made smaller than that), so that stage 3 never makes a speck.
    std::vector<double> raw_area(std::max(regions, 0), 0.0);
    std::vector<int> region_size(std::max(regions, 0), 0);
    for (int v = 0; v < nv; ++v)
        if (label[v] >= 0 && label[v] < regions) raw_area[label[v]] += area[v], ++region_size[label[v]];
    std::vector<double> region_area(raw_area);
    const int size_floor = RawRegionOptions{}.min_region_vertices;
    std::vector<int> min_size(region_size);
    for (int& n : min_size) n = std::min(n, size_floor);
    std::vector<int> dirty, next_dirty, moved;
    std::vector<std::uint8_t> queued(nv, 0);
    auto mark = [&](int v) {
        if (!queued[v]) {
            queued[v] = 1;
            next_dirty.push_back(v);
        }
    };
    LocalContour before, after;
    std::vector<P3> ap_, ad_, bp_;
    BoundScratch bound_scratch;
    std::vector<int> core;
    std::vector<Point> fresh;
    const int window = o.window;

    // Tries moving v to the other side; keeps the move when J drops. Returns whether kept.
    // With the one run r_a .. r_b of neighbours on the other side of v (ring indices mod d), the
    // contour crosses the star of v from the link edge l_b = (r_b, r_b+1) to l_a-1 along the spokes
    // r_b, ..., r_a when v is inside, and from l_a-1 to l_b along r_a, ..., r_b when v is outside;
    // after the move it runs between the same link edges along the other spokes.
    auto try_move = [&](int v) {
        const VertexRingCache::Ring r = rings.get(v);
        if (!simple(r) || (inside[v] && strip_end(v))) return false;
        if (inside[v] && label[v] >= 0 && label[v] < regions &&
            (region_area[label[v]] - area[v] < kMinKeptArea * raw_area[label[v]] ||
             region_size[label[v]] - 1 < min_size[label[v]]))
            return false;
        const int d = r.size;
        const bool was = inside[v], now = !was;
        auto other = [&](int k) { return inside[r.ring[k]] != was; };
        int a = -1, b = -1;
        for (int k = 0; k < d; ++k) {
            if (other(k) && !other((k + d - 1) % d)) a = k;
            if (other(k) && !other((k + 1) % d)) b = k;
        }
        const int run = (b - a + d) % d + 1, rest = d - run;
        const int before_a = (a + d - 1) % d;
        const int link_in = was ? b : before_a, link_out = was ? before_a : b;
        auto link_edge = [&](int k) { return topo.find_edge(r.ring[k], r.ring[(k + 1) % d]); };
        const int e_in = link_edge(link_in);
        const Where w_in = where[e_in];
        if (w_in.loop < 0 || w_in.loop >= static_cast<int>(loops.size())) return false;
        Loop& lp = loops[w_in.loop];
        const int n = static_cast<int>(lp.pts.size());
        int i_in = w_in.idx;
        if (i_in < 0 || i_in >= n || lp.pts[i_in].edge != e_in) return false;
        const int m_old = run + 2;
        auto wrap = [&](int i) { return lp.closed ? ((i % n) + n) % n : i; };
        const int i_out = i_in + m_old - 1;  // unwrapped
        if ((!lp.closed && i_out >= n) || lp.pts[wrap(i_out)].edge != link_edge(link_out)) return false;

        // The stretch: `window` + 2 points before and after the piece, or the whole loop when
        // those would meet.
        const int g = window + 2;
        bool cyclic = false;
        int nb = 0, na = 0;
        if (lp.closed) {
            cyclic = n - m_old < 2 * g;
            if (!cyclic) nb = na = g;
        } else {
            nb = std::min(g, i_in);
            na = std::min(g, n - 1 - i_out);
        }
        // Spoke k's position in the piece (1 .. m - 2) before and after the move.
        auto old_pos = [&](int k) { return other(k) ? 1 + (was ? (b - k + d) % d : (k - a + d) % d) : -1; };
        auto new_pos = [&](int k) {
            return other(k) ? -1 : 1 + (was ? (k - b - 1 + 2 * d) % d : (before_a - k + d) % d);
        };
        auto gather = [&](LocalContour& lc, bool moved_side) {
            lc.p.clear();
            auto push = [&](int pos) {
                const Point& q = lp.pts[pos];
                lc.p.push_back({q.pos(), q.o, q.d, q.t, -1, -1, pos, q.in, q.out});
            };
            for (int j = nb; j > 0; --j) push(wrap(i_in - j));
            const int base = static_cast<int>(lc.p.size());
            push(i_in);
            if (!moved_side) {
                for (int j = 1; j <= run; ++j) push(wrap(i_in + j));
            } else {
                lc.p.resize(base + 1 + rest);
                for (int k = 0; k < d; ++k) {
                    const int pos = new_pos(k);
                    if (pos < 0) continue;
                    const int u = r.ring[k], in = now ? v : u, outv = now ? u : v;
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
            push(wrap(i_out));
            const int tail = cyclic ? n - m_old : na;
            for (int j = 1; j <= tail; ++j) push(wrap(i_out + j));
            lc.link(cyclic);
            // The candidate edges of the star of v in the order of its faces and their corners.
            const int m = moved_side ? rest + 2 : m_old;
            auto spoke = [&](int k) {
                const int pos = moved_side ? new_pos(k) : old_pos(k);
                return pos < 0 ? -1 : base + pos;
            };
            core.clear();
            for (int k = 0; k < d; ++k) {
                const int c = r.corner[k] % 3;
                for (int j = 0; j < 3; ++j) {
                    const int which = (j - c + 3) % 3;  // 0: spoke k, 1: link k, 2: spoke k + 1
                    const int i = which == 0      ? spoke(k)
                                  : which == 2    ? spoke((k + 1) % d)
                                  : k == link_in  ? base
                                  : k == link_out ? base + m - 1
                                                  : -1;
                    if (i >= 0) core.push_back(i);
                }
            }
            lc.select(core.data(), static_cast<int>(core.size()), window);
            return base;
        };
        const double de = (now == raw[v] ? -1.0 : 1.0) * area[v];
        if (!cyclic) {
            // Screening on plain arrays of points: the stretch after the move with the new points
            // at t = 0.5, and a lower bound of the change of I over all t's of the stretch. When
            // even the bound (less a margin for rounding) does not lower J, the relaxation below
            // could not either, and most trial moves end here.
            // Only the terms that involve a point of the piece differ between the two stretches
            // (the others cancel), so the change of I at the current t's is taken on those.
            const int back = std::min(window, nb), fwd = std::min(window, na);
            const int la = nb + rest + 2 + na, hi = nb + rest + 1 + fwd;
            ap_.resize(la);
            ad_.resize(la);
            for (int j = 0, i = wrap(i_in - nb); j <= nb; ++j, i = i + 1 < n ? i + 1 : 0) {
                ap_[j] = lp.pts[i].pos();
                ad_[j] = lp.pts[i].d;
            }
            for (int pos = 1; pos <= rest; ++pos) {
                const int u = r.ring[was ? (b + pos) % d : (before_a - pos + 1 + d) % d];
                const P3 q = scaled(now ? u : v);
                ad_[nb + pos] = scaled(now ? v : u) - q;
                ap_[nb + pos] = q + 0.5 * ad_[nb + pos];
            }
            for (int j = nb + rest + 1, i = wrap(i_out); j < la; ++j, i = i + 1 < n ? i + 1 : 0) {
                ap_[j] = lp.pts[i].pos();
                ad_[j] = lp.pts[i].d;
            }
            const int k0 = std::min(2, nb), k1 = std::min(2, na), lb = k0 + m_old + k1;
            bp_.resize(lb);
            for (int j = 0, i = wrap(i_in - k0); j < lb; ++j, i = i + 1 < n ? i + 1 : 0) bp_[j] = lp.pts[i].pos();
            const double e_old = stretch_energy(bp_.data(), lb, k0, k0 + m_old - 1);
            const double e_new = stretch_energy(ap_.data(), la, nb, nb + rest + 1);
            const double drop = stretch_bound(ap_.data(), ad_.data(), la, nb - back, hi, 0.0, bound_scratch);
            const double change = e_new - e_old + drop - 1e-9 * (1 + e_new + e_old - drop);
            if (!(o.alpha * change + (1 - o.alpha) * de < -1e-9)) return false;
        }
        gather(before, false);
        const double i_before = before.energy();
        const int base = gather(after, true);
        after.relax(2);
        const double i_after = after.energy();
        const double dj = o.alpha * (i_after - i_before) + (1 - o.alpha) * de;
        if (!(dj < -1e-9)) return false;  // a margin, so that rounding never decides a move

        // Keep the move: the new t's, then the new piece in place of the old one.
        lp.changed = true;
        for (const LocalContour::LP& q : after.p)
            if (q.src >= 0) lp.pts[q.src].t = q.t;
        fresh.clear();
        for (int j = 0; j < rest; ++j) {
            const LocalContour::LP& q = after.p[base + 1 + j];
            const int k = -1 - q.src;
            Point p;
            p.edge = topo.find_edge(v, r.ring[k]);
            p.in = q.in;
            p.out = q.out;
            p.t = q.t;
            p.o = q.o;
            p.d = q.d;
            fresh.push_back(p);
        }
        if (i_in + m_old > n) {  // the piece wraps around the end of a closed loop's array
            std::rotate(lp.pts.begin(), lp.pts.begin() + i_in, lp.pts.end());
            i_in = 0;
            index_loop(w_in.loop, 0);
        }
        lp.pts.erase(lp.pts.begin() + i_in + 1, lp.pts.begin() + i_in + 1 + run);
        lp.pts.insert(lp.pts.begin() + i_in + 1, fresh.begin(), fresh.end());
        index_loop(w_in.loop, i_in + 1);
        inside[v] = now;
        if (now) {
            for (int k = 0; k < d; ++k)
                if (inside[r.ring[k]]) label[v] = label[r.ring[k]];
            if (label[v] >= 0 && label[v] < regions) region_area[label[v]] += area[v], ++region_size[label[v]];
        } else {
            if (label[v] >= 0 && label[v] < regions) region_area[label[v]] -= area[v], --region_size[label[v]];
            label[v] = -1;
        }
        for (int i : after.items) {
            mark(after.p[i].in);
            mark(after.p[i].out);
        }
        moved.push_back(v);
        return true;
    };

    // Round 0 tries every boundary vertex: the vertices of the candidate edges.
    for (const Loop& l : loops)
        for (const Point& p : l.pts) {
            mark(p.in);
            mark(p.out);
        }
    std::vector<std::pair<double, int>> order;
    for (out.rounds = 0; out.rounds < o.max_rounds && o.alpha > 0; ++out.rounds) {
        dirty.swap(next_dirty);
        next_dirty.clear();
        for (int v : dirty) queued[v] = 0;
        int moves = 0;
        for (int pass = 0; pass < 2; ++pass) {  // (c) removals, then (d) additions
            order.clear();
            for (int v : dirty) {
                if (inside[v] != (pass == 0)) continue;
                const VertexRingCache::Ring r = rings.get(v);
                bool boundary = false;
                for (int k = 0; k < r.size && !boundary; ++k) boundary = inside[r.ring[k]] != inside[v];
                if (boundary && simple(r))
                    order.emplace_back(pass == 0 ? -local_internal(v, r) : local_internal(v, r), v);
            }
            std::sort(order.begin(), order.end());
            for (const auto& [key, v] : order) {
                (void)key;
                if (inside[v] != (pass == 0)) continue;
                if (try_move(v)) {
                    ++moves;
                    ++(pass == 0 ? out.removed : out.added);
                }
            }
        }
        report(progress, 10 + std::min(80, 8 * out.rounds), "Smooth regions: moving the boundary");
        if (moves == 0) {
            out.converged = true;
            break;
        }
    }
    if (o.alpha == 0) out.converged = true;

    report(progress, 92, "Smooth regions: optimising the final contour");
    // The loops in the order and with the starts of trace_loops.
    std::vector<std::pair<int, int>> first;  // (first edge, loop)
    for (int li = 0; li < static_cast<int>(loops.size()); ++li) {
        std::vector<Point>& pts = loops[li].pts;
        int m = 0;
        for (int i = 1; i < static_cast<int>(pts.size()); ++i)
            if (pts[i].edge < pts[m].edge) m = i;
        first.emplace_back(pts[m].edge, li);
        if (loops[li].closed) std::rotate(pts.begin(), pts.begin() + (m + 1) % pts.size(), pts.end());
    }
    std::sort(first.begin(), first.end());
    {
        std::vector<Loop> sorted;
        sorted.reserve(loops.size());
        for (const auto& [e, li] : first) {
            (void)e;
            sorted.push_back(std::move(loops[li]));
        }
        loops.swap(sorted);
    }
    out.internal_after = optimize_all(true);  // from the t's of the moves: near the optimum
    for (const Loop& l : loops) {
        ContourLoop c;
        c.closed = l.closed;
        for (const Point& p : l.pts) {
            c.edges.push_back(p.edge);
            c.inside_vertex.push_back(p.in);
            c.outside_vertex.push_back(p.out);
            c.t.push_back(p.t);
        }
        c.region = label[c.inside_vertex.front()];
        out.loops.push_back(std::move(c));
    }
    std::sort(moved.begin(), moved.end());
    moved.erase(std::unique(moved.begin(), moved.end()), moved.end());
    double ext = 0;
    for (int v : moved) ext += inside[v] != raw[v] ? area[v] : 0.0;
    out.external_after = ext;
    out.energy_after = o.alpha * out.internal_after + (1 - o.alpha) * out.external_after;
    out.region = std::move(label);
    report(progress, 100, "Smooth regions: done");
    return out;
}

}  // namespace featreg
