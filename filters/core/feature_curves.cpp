#include "feature_curves.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numeric>
#include <queue>
#include <string>
#include <utility>

#include "mesh_checks.h"
#include "mesh_geometry.h"
#include "vec3.h"

namespace featreg {
namespace {


// Distance from p to the segment [a, b].
double segment_distance(P3 p, P3 a, P3 b)
{
    const P3 d = b - a;
    const double dd = dot(d, d);
    const double s = dd > 0 ? std::clamp(dot(p - a, d) / dd, 0.0, 1.0) : 0.0;
    return norm(p - (a + s * d));
}

// The point of triangle (a, b, c) nearest to p (Ericson, Real-Time Collision Detection, 5.1.5),
// returned as a barycentric combination of the corners so that it lies on the triangle.
P3 closest_on_triangle(P3 p, P3 a, P3 b, P3 c)
{
    const P3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return a;
    const P3 bp = p - b;
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        const double s = d1 / (d1 - d3);
        return (1 - s) * a + s * b;
    }
    const P3 cp = p - c;
    const double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        const double s = d2 / (d2 - d6);
        return (1 - s) * a + s * c;
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        const double s = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (1 - s) * b + s * c;
    }
    const double denom = 1 / (va + vb + vc);
    const double v = vb * denom, w = vc * denom;
    return (1 - v - w) * a + v * b + w * c;
}

// The distance at w from a planar front that reaches a at time da and b at time db (the fast
// marching update of Kimmel and Sethian), or +infinity when the front does not reach w through the
// inside of the triangle (then the edge updates apply).
double front_update(P3 w, P3 a, P3 b, double da, double db)
{
    const double inf = std::numeric_limits<double>::infinity();
    const P3 ea = a - w, eb = b - w;
    const double g11 = dot(ea, ea), g12 = dot(ea, eb), g22 = dot(eb, eb);
    const double det = g11 * g22 - g12 * g12;
    if (!(det > 1e-12 * g11 * g22)) return inf;
    // With t = (da - d, db - d) and Q the inverse Gram matrix, the gradient n = (ea eb) Q t has
    // unit length: a quadratic in d.
    const double q11 = g22 / det, q12 = -g12 / det, q22 = g11 / det;
    const double A = q11 + 2 * q12 + q22;
    const double B = q11 * da + q12 * (da + db) + q22 * db;
    const double C = q11 * da * da + 2 * q12 * da * db + q22 * db * db - 1;
    const double disc = B * B - A * C;
    if (!(A > 0) || disc < 0) return inf;
    const double d = (B + std::sqrt(disc)) / A;
    const double ta = da - d, tb = db - d;
    // Causal when the front arrives from the segment [a, b]: -n in the cone of ea and eb.
    const double ca = q11 * ta + q12 * tb, cb = q12 * ta + q22 * tb;
    const double tol = 1e-12 * (std::fabs(ca) + std::fabs(cb));
    if (ca > tol || cb > tol || d < std::max(da, db)) return inf;
    return d;
}

using MinHeap = std::priority_queue<std::pair<double, int>, std::vector<std::pair<double, int>>, std::greater<>>;

// u1 of Eq. 20 before normalisation (see the header), by fast marching. Vertices of a region
// component without any boundary are left at +infinity.
std::vector<double> boundary_distance(const std::vector<double>& V, const std::vector<int>& F,
                                      const VertexRings& rings, const VertexAdjacency& adj,
                                      const std::vector<int>& region)
{
    const int nv = static_cast<int>(region.size());
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> dist(nv, inf);
    for (int v = 0; v < nv; ++v)
        if (region[v] >= 0 && rings.kind[v] != VertexRings::Closed) dist[v] = 0;
    const size_t nf = F.size() / 3;
    for (size_t f = 0; f < nf; ++f)
        for (int k = 0; k < 3; ++k) {
            const int x = F[3 * f + k], y = F[3 * f + (k + 1) % 3], z = F[3 * f + (k + 2) % 3];
            const int r = region[x];
            if (r < 0) continue;
            const bool iy = region[y] == r, iz = region[z] == r;
            if (iy && iz) continue;
            const P3 px = at(V, x), py = at(V, y), pz = at(V, z);
            auto mid = [](P3 a, P3 b) { return 0.5 * (a + b); };
            double d;
            if (!iy && !iz) d = segment_distance(px, mid(px, py), mid(px, pz));
            else if (iy) d = segment_distance(px, mid(px, pz), mid(py, pz));
            else d = segment_distance(px, mid(px, py), mid(pz, py));
            dist[x] = std::min(dist[x], d);
        }
    // Fast marching: vertices are accepted in increasing distance (Dijkstra's order); an accepted
    // vertex v updates each neighbour along their edge and, in each triangle (v, a, w) of its ring
    // with a accepted too, from the planar front through v and a.
    std::vector<std::uint8_t> accepted(nv, 0);
    MinHeap heap;
    for (int v = 0; v < nv; ++v)
        if (dist[v] < inf) heap.emplace(dist[v], v);
    auto relax = [&](int w, double d) {
        if (d < dist[w]) {
            dist[w] = d;
            heap.emplace(d, w);
        }
    };
    while (!heap.empty()) {
        const auto [d, v] = heap.top();
        heap.pop();
        if (accepted[v] || d > dist[v]) continue;
        accepted[v] = 1;
        const int r = region[v];
        const P3 pv = at(V, v);
        for (int j = adj.offsets[v]; j < adj.offsets[v + 1]; ++j) {
            const int w = adj.adj[j];
            if (region[w] == r && !accepted[w]) relax(w, d + norm(at(V, w) - pv));
        }
        const int b = rings.offsets[v], e = rings.offsets[v + 1];
        for (int j = b; j < e; ++j) {
            if (rings.ring_face[j] < 0) continue;
            const int x = rings.ring[j], y = rings.ring[j + 1 < e ? j + 1 : b];  // face (v, x, y)
            if (region[x] != r || region[y] != r || accepted[x] == accepted[y]) continue;
            const int a = accepted[x] ? x : y, w = accepted[x] ? y : x;
            relax(w, front_update(at(V, w), pv, at(V, a), d, dist[a]));
        }
    }
    return dist;
}

// The peeling process: removes simple vertices in ascending k (see the header).
class Peeler {
public:
    Peeler(const VertexRings& rings, const VertexAdjacency& adj, const std::vector<int>& region,
           const std::vector<double>& k, std::vector<std::uint8_t>& alive)
        : rings_(rings), adj_(adj), region_(region), k_(k), alive_(alive), queued_(alive.size(), 0)
    {
    }

    bool inside(int r, int w) const { return alive_[w] && region_[w] == r; }

    // One run of inside neighbours, one run of others (the outside of the mesh closing an open
    // fan), and at least two inside neighbours.
    bool removable(int v) const
    {
        const std::uint8_t kind = rings_.kind[v];
        if (kind == VertexRings::Irregular) return false;
        const int r = region_[v], b = rings_.offsets[v], e = rings_.offsets[v + 1];
        if (b == e) return false;
        bool prev = kind == VertexRings::Closed ? inside(r, rings_.ring[e - 1]) : false;
        int n_in = 0, changes = 0;
        for (int j = b; j < e; ++j) {
            const bool cur = inside(r, rings_.ring[j]);
            n_in += cur;
            changes += cur != prev;
            prev = cur;
        }
        if (kind == VertexRings::Open) changes += prev;  // back to the virtual outside neighbour
        return n_in >= 2 && changes == 2;
    }

    void offer(int v)
    {
        if (alive_[v] && !queued_[v] && removable(v)) {
            queued_[v] = 1;
            heap_.emplace(k_[v], v);
        }
    }
    void offer_neighbours(int v)
    {
        for (int j = adj_.offsets[v]; j < adj_.offsets[v + 1]; ++j) {
            const int w = adj_.adj[j];
            if (region_[w] == region_[v]) offer(w);
        }
    }
    // Removes removable vertices in ascending k until none is left; returns how many.
    long run()
    {
        long removed = 0;
        while (!heap_.empty()) {
            const int v = heap_.top().second;
            heap_.pop();
            queued_[v] = 0;
            if (!alive_[v] || !removable(v)) continue;  // re-offered when a neighbour goes
            alive_[v] = 0;
            ++removed;
            offer_neighbours(v);
        }
        return removed;
    }

private:
    const VertexRings& rings_;
    const VertexAdjacency& adj_;
    const std::vector<int>& region_;
    const std::vector<double>& k_;
    std::vector<std::uint8_t>& alive_;
    std::vector<std::uint8_t> queued_;
    MinHeap heap_;
};

// A maximal chain of the skeleton graph between junction clusters and end points.
struct Branch {
    std::vector<int> path;            // skeleton vertices; a branch that touches a cluster starts in it
    int cluster[2] = {-1, -1};        // cluster at path.front() and at path.back(), -1: none
    bool loop = false;                // a closed loop without junction
    double length = 0;                // along the path, in the units of V
    bool spur() const { return !loop && cluster[0] >= 0 && cluster[1] < 0; }
};

// The skeleton graph: vertices of the same region, alive, joined by mesh edges.
class Tracer {
public:
    Tracer(const std::vector<double>& V, const VertexAdjacency& adj, const std::vector<int>& region,
           const std::vector<std::uint8_t>& alive)
        : V_(V), adj_(adj), region_(region), alive_(alive), visited_(alive.size(), 0)
    {
        deg.assign(alive.size(), 0);
        cluster_of.assign(alive.size(), -1);
    }

    std::vector<int> cluster_offsets, cluster_members;
    std::vector<Branch> branches;
    std::vector<int> deg, cluster_of;

    bool linked(int v, int w) const { return alive_[w] && region_[w] == region_[v]; }
    int clusters() const { return static_cast<int>(cluster_offsets.size()) - 1; }

    void trace(const std::vector<int>& verts)
    {
        for (int v : verts) {
            int d = 0;
            for (int j = adj_.offsets[v]; j < adj_.offsets[v + 1]; ++j) d += linked(v, adj_.adj[j]);
            deg[v] = d;
            cluster_of[v] = -1;
            visited_[v] = 0;
        }
        // Clusters: connected components of the vertices with >= 3 skeleton neighbours.
        cluster_offsets.assign(1, 0);
        cluster_members.clear();
        for (int s : verts) {
            if (deg[s] < 3 || cluster_of[s] >= 0) continue;
            const int c = clusters();
            cluster_of[s] = c;
            size_t head = cluster_members.size();
            cluster_members.push_back(s);
            while (head < cluster_members.size()) {
                const int v = cluster_members[head++];
                for (int j = adj_.offsets[v]; j < adj_.offsets[v + 1]; ++j) {
                    const int w = adj_.adj[j];
                    if (linked(v, w) && deg[w] >= 3 && cluster_of[w] < 0) {
                        cluster_of[w] = c;
                        cluster_members.push_back(w);
                    }
                }
            }
            cluster_offsets.push_back(static_cast<int>(cluster_members.size()));
        }
        branches.clear();
        // Branches leaving the clusters.
        for (int m = 0; m < static_cast<int>(cluster_members.size()); ++m) {
            const int j0 = cluster_members[m];
            for (int j = adj_.offsets[j0]; j < adj_.offsets[j0 + 1]; ++j) {
                const int n = adj_.adj[j];
                if (!linked(j0, n) || deg[n] >= 3 || visited_[n]) continue;
                Branch b;
                b.path.push_back(j0);
                b.cluster[0] = cluster_of[j0];
                b.cluster[1] = walk(j0, n, b.path);
                finish(b);
            }
        }
        // Components without junction: paths and single vertices, then loops (what is left).
        for (int pass = 0; pass < 2; ++pass)
            for (int v : verts) {
                if (visited_[v] || deg[v] >= 3 || (pass == 0) != (deg[v] <= 1)) continue;
                Branch b;
                b.path.push_back(v);
                visited_[v] = 1;
                if (deg[v] == 1) walk(v, first_neighbour(v, -1), b.path);
                else if (deg[v] == 2) b.loop = walk(v, first_neighbour(v, -1), b.path) == -2;
                finish(b);
            }
    }

    // The attachments of each cluster: (branch, side) pairs in compressed rows.
    void attachments(std::vector<int>& offsets, std::vector<std::pair<int, int>>& items) const
    {
        const int nc = clusters();
        offsets.assign(nc + 1, 0);
        for (const Branch& b : branches)
            for (int s = 0; s < 2; ++s)
                if (b.cluster[s] >= 0) ++offsets[b.cluster[s] + 1];
        for (int c = 0; c < nc; ++c) offsets[c + 1] += offsets[c];
        items.resize(offsets[nc]);
        std::vector<int> fill(offsets.begin(), offsets.end() - 1);
        for (int i = 0; i < static_cast<int>(branches.size()); ++i)
            for (int s = 0; s < 2; ++s)
                if (branches[i].cluster[s] >= 0) items[fill[branches[i].cluster[s]]++] = {i, s};
    }

private:
    int first_neighbour(int v, int not_this) const
    {
        for (int j = adj_.offsets[v]; j < adj_.offsets[v + 1]; ++j) {
            const int w = adj_.adj[j];
            if (w != not_this && linked(v, w)) return w;
        }
        return -1;
    }
    // Walks from prev (already on the path) into cur along vertices with two skeleton neighbours.
    // Returns the cluster reached, -1 at an end point, -2 when back at the start of a loop.
    int walk(int prev, int cur, std::vector<int>& path)
    {
        for (;;) {
            path.push_back(cur);
            if (deg[cur] >= 3) return cluster_of[cur];
            if (visited_[cur]) {
                path.pop_back();
                return -2;
            }
            visited_[cur] = 1;
            if (deg[cur] <= 1) return -1;
            const int next = first_neighbour(cur, prev);
            prev = cur;
            cur = next;
        }
    }
    void finish(Branch& b)
    {
        for (size_t i = 0; i + 1 < b.path.size(); ++i) b.length += norm(at(V_, b.path[i + 1]) - at(V_, b.path[i]));
        if (b.loop && b.path.size() > 2) b.length += norm(at(V_, b.path.front()) - at(V_, b.path.back()));
        branches.push_back(std::move(b));
    }

    const std::vector<double>& V_;
    const VertexAdjacency& adj_;
    const std::vector<int>& region_;
    const std::vector<std::uint8_t>& alive_;
    std::vector<std::uint8_t> visited_;
};

// The centre of each junction cluster (the member nearest the cluster's centroid; ties: larger
// k, then smaller index) and a BFS tree of the cluster from it, with the length of the tree path
// from each member to the centre.
struct Centres {
    std::vector<int> centre;
    std::vector<int> parent;    // per vertex (valid for cluster members): next vertex towards the centre
    std::vector<double> depth;  // per vertex (valid for cluster members): tree path length to the centre
    std::vector<int> queue;

    void compute(const Tracer& t, const std::vector<double>& V, const std::vector<double>& k,
                 const VertexAdjacency& adj)
    {
        const int nc = t.clusters();
        if (parent.size() != k.size()) {
            parent.assign(k.size(), -1);
            depth.assign(k.size(), 0.0);
        }
        centre.assign(nc, -1);
        for (int c = 0; c < nc; ++c) {
            const int b = t.cluster_offsets[c], e = t.cluster_offsets[c + 1];
            P3 g;
            for (int m = b; m < e; ++m) {
                g = g + at(V, t.cluster_members[m]);
                parent[t.cluster_members[m]] = -1;
            }
            g = (1.0 / (e - b)) * g;
            int best = -1;
            double best_d = std::numeric_limits<double>::infinity();
            for (int m = b; m < e; ++m) {
                const int v = t.cluster_members[m];
                const P3 d = at(V, v) - g;
                const double dd = dot(d, d);
                if (best < 0 || dd < best_d || (dd == best_d && (k[v] > k[best] || (k[v] == k[best] && v < best)))) {
                    best = v;
                    best_d = dd;
                }
            }
            centre[c] = best;
            queue.assign(1, best);
            parent[best] = best;
            depth[best] = 0;
            for (size_t h = 0; h < queue.size(); ++h) {
                const int v = queue[h];
                for (int j = adj.offsets[v]; j < adj.offsets[v + 1]; ++j) {
                    const int w = adj.adj[j];
                    if (t.linked(v, w) && t.cluster_of[w] == c && parent[w] < 0) {
                        parent[w] = v;
                        depth[w] = depth[v] + norm(at(V, w) - at(V, v));
                        queue.push_back(w);
                    }
                }
            }
        }
    }
};

// Projected block Gauss-Seidel on I(C) (Eq. 17-19), see the header.
void smooth_curve(const std::vector<double>& V, const std::vector<int>& F, const VertexRings& rings,
                  std::vector<P3>& p, const std::vector<int>& vertices, std::vector<std::uint8_t>& fixed,
                  bool closed, int iterations, double tolerance)
{
    const int n = static_cast<int>(p.size());
    if (n < 3 || iterations <= 0) return;
    for (int i = 0; i < n; ++i) {
        const int v = vertices[i];
        if (rings.kind[v] == VertexRings::Irregular || rings.offsets[v] == rings.offsets[v + 1]) fixed[i] = 1;
    }
    auto has = [&](int j) { return closed || (j >= 0 && j < n); };
    auto P = [&](int j) -> const P3& { return p[closed ? ((j % n) + n) % n : j]; };
    for (int sweep = 0; sweep < iterations; ++sweep) {
        double moved = 0;
        for (int s = 0; s < n; ++s) {
            const int i = sweep % 2 == 0 ? s : n - 1 - s;
            if (fixed[i]) continue;
            // Every term containing p_i is c p_i + r; the sum of their squares is minimal at -B/A.
            double A = 0;
            P3 B;
            auto add = [&](double c, P3 r) {
                A += c * c;
                B = B + c * r;
            };
            if (has(i - 1)) add(-1, P(i - 1));                                      // l_{i-1}
            if (has(i + 1)) add(1, -1.0 * P(i + 1));                                // l_i
            if (has(i - 2) && has(i - 1)) add(1, P(i - 2) - 2.0 * P(i - 1));        // kappa_{i-1}
            if (has(i - 1) && has(i + 1)) add(-2, P(i - 1) + P(i + 1));             // kappa_i
            if (has(i + 1) && has(i + 2)) add(1, P(i + 2) - 2.0 * P(i + 1));        // kappa_{i+1}
            if (A <= 0) continue;
            const P3 target = (-1.0 / A) * B;
            // The nearest point of the star of the skeleton vertex.
            const int v = vertices[i];
            P3 best = p[i];
            double best_d = std::numeric_limits<double>::infinity();
            for (int j = rings.offsets[v]; j < rings.offsets[v + 1]; ++j) {
                const int f = rings.ring_face[j];
                if (f < 0) continue;
                const P3 q = closest_on_triangle(target, at(V, F[3 * f]), at(V, F[3 * f + 1]), at(V, F[3 * f + 2]));
                const P3 d = q - target;
                const double dd = dot(d, d);
                if (dd < best_d) {
                    best_d = dd;
                    best = q;
                }
            }
            moved = std::max(moved, norm(best - p[i]));
            p[i] = best;
        }
        if (moved <= tolerance) break;
    }
}

}  // namespace

FeatureCurves compute_feature_curves(const std::vector<double>& V, const std::vector<int>& F,
                                     const EdgeTopology& topo, const std::vector<int>& region,
                                     const std::vector<double>& u0, const FeatureCurveOptions& o,
                                     const Progress& progress)
{
    if (!(o.omega >= 0 && o.omega <= 1))
        throw InputError("omega must be in [0, 1] (got " + std::to_string(o.omega) + ").");
    if (!(o.min_spur_length >= 0) || !std::isfinite(o.min_spur_length))
        throw InputError("The minimum spur length must be a finite number >= 0 (got " +
                         std::to_string(o.min_spur_length) + ").");
    if (!(o.spur_width_factor >= 0) || !std::isfinite(o.spur_width_factor))
        throw InputError("The spur width factor must be a finite number >= 0 (got " +
                         std::to_string(o.spur_width_factor) + ").");
    if (o.smoothing_iterations < 0) throw InputError("The number of smoothing iterations must be >= 0.");
    if (V.size() % 3 != 0 || F.size() % 3 != 0)
        throw InputError("V and F must hold 3 numbers per vertex and per face.");
    const int nv = static_cast<int>(V.size() / 3);
    if (static_cast<int>(topo.vertex_edge_start.size()) != nv + 1)
        throw InputError("The edge topology does not belong to this mesh.");
    for (int x : F)
        if (x < 0 || x >= nv) throw InputError("A face references a vertex out of range.");
    if (static_cast<int>(region.size()) != nv) throw InputError("There must be one region label per vertex.");
    if (static_cast<int>(u0.size()) != nv) throw InputError("There must be one feature weight per vertex.");
    int regions = 0;
    for (int v = 0; v < nv; ++v) {
        if (region[v] < -1 || region[v] >= nv)
            throw InputError("Region labels must be -1 (outside) or in [0, number of vertices).");
        if (region[v] >= 0 && !std::isfinite(u0[v]))
            throw InputError("The feature weight of vertex " + std::to_string(v) + " in a region is not finite.");
        regions = std::max(regions, region[v] + 1);
    }

    FeatureCurves out;
    out.skeleton.assign(nv, 0);
    out.curve.assign(nv, -1);
    out.skeleton_weight.assign(nv, 0.0);
    if (regions == 0) return out;

    report(progress, 2, "Feature curves: topology");
    double L = mean_edge_length(V, topo);
    if (!(L > 0)) L = 1;
    const VertexRings rings = build_vertex_rings(nv, F);
    const VertexAdjacency adj = build_vertex_adjacency(nv, topo);

    // ---- Skeleton weight (Eq. 20) ----
    report(progress, 10, "Feature curves: distance to the region boundaries");
    std::vector<double> u1 = boundary_distance(V, F, rings, adj, region);
    // Components with no boundary: u1 = 0, punched at their lowest k below.
    std::vector<std::vector<int>> closed_components;
    {
        std::vector<int> stack;
        for (int s = 0; s < nv; ++s) {
            if (region[s] < 0 || std::isfinite(u1[s])) continue;
            closed_components.emplace_back();
            u1[s] = 0;
            stack.push_back(s);
            while (!stack.empty()) {
                const int v = stack.back();
                stack.pop_back();
                closed_components.back().push_back(v);
                for (int j = adj.offsets[v]; j < adj.offsets[v + 1]; ++j) {
                    const int w = adj.adj[j];
                    if (region[w] == region[v] && !std::isfinite(u1[w])) {
                        u1[w] = 0;
                        stack.push_back(w);
                    }
                }
            }
        }
    }
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> lo0(regions, inf), hi0(regions, -inf), lo1(regions, inf), hi1(regions, -inf);
    for (int v = 0; v < nv; ++v) {
        const int r = region[v];
        if (r < 0) continue;
        lo0[r] = std::min(lo0[r], u0[v]);
        hi0[r] = std::max(hi0[r], u0[v]);
        lo1[r] = std::min(lo1[r], u1[v]);
        hi1[r] = std::max(hi1[r], u1[v]);
    }
    std::vector<double>& k = out.skeleton_weight;
    for (int v = 0; v < nv; ++v) {
        const int r = region[v];
        if (r < 0) continue;
        const double a = hi0[r] > lo0[r] ? (u0[v] - lo0[r]) / (hi0[r] - lo0[r]) : 0.0;
        const double b = hi1[r] > lo1[r] ? (u1[v] - lo1[r]) / (hi1[r] - lo1[r]) : 0.0;
        k[v] = o.omega * a + (1 - o.omega) * b;
    }

    // ---- Peeling ----
    report(progress, 30, "Feature curves: peeling the regions");
    std::vector<std::uint8_t> alive(nv, 0);
    for (int v = 0; v < nv; ++v) alive[v] = region[v] >= 0;
    Peeler peeler(rings, adj, region, k, alive);
    for (const std::vector<int>& comp : closed_components) {
        if (comp.size() < 3) continue;
        int punch = comp.front();
        for (int v : comp)
            if (k[v] < k[punch] || (k[v] == k[punch] && v < punch)) punch = v;
        alive[punch] = 0;
    }
    for (int v = 0; v < nv; ++v)
        if (alive[v]) peeler.offer(v);
    peeler.run();

    // ---- Tracing and spur pruning ----
    report(progress, 60, "Feature curves: tracing and pruning");
    std::vector<int> verts;
    for (int v = 0; v < nv; ++v)
        if (alive[v]) verts.push_back(v);
    Tracer tracer(V, adj, region, alive);
    std::vector<int> att_offsets;
    std::vector<std::pair<int, int>> att;
    std::vector<int> removed;
    std::vector<int> shorts;
    Centres centres;
    // A spur's length runs from its junction point (the cluster centre) to its end point, as
    // its curve will.
    auto spur_length = [&](const Branch& b) { return b.length + centres.depth[b.path.front()]; };
    // How far a spur sticks out of the region's width: its length minus width_factor times the part
    // of it that lies within the inscribed disc at its junction, u1(junction) - u1(end point).
    auto protrusion = [&](const Branch& b) {
        const double inside = u1[centres.centre[b.cluster[0]]] - u1[b.path.back()];
        return spur_length(b) - o.spur_width_factor * std::max(0.0, inside);
    };
    for (;;) {
        tracer.trace(verts);
        if (o.min_spur_length <= 0 && o.spur_width_factor <= 0) break;
        centres.compute(tracer, V, k, adj);
        tracer.attachments(att_offsets, att);
        removed.clear();
        for (int c = 0; c < tracer.clusters(); ++c) {
            shorts.clear();
            const int total = att_offsets[c + 1] - att_offsets[c];
            for (int a = att_offsets[c]; a < att_offsets[c + 1]; ++a) {
                const Branch& b = tracer.branches[att[a].first];
                if (b.spur() && protrusion(b) < o.min_spur_length * L) shorts.push_back(att[a].first);
            }
            if (shorts.empty()) continue;
            size_t keep = 0;
            if (total - static_cast<int>(shorts.size()) < 1) {
                // Every branch is a short spur: the component is this star; keep its two longest.
                keep = std::min<size_t>(2, shorts.size());
                std::sort(shorts.begin(), shorts.end(), [&](int x, int y) {
                    const Branch &bx = tracer.branches[x], &by = tracer.branches[y];
                    if (spur_length(bx) != spur_length(by)) return spur_length(bx) > spur_length(by);
                    return bx.path.back() < by.path.back();
                });
            }
            for (size_t s = keep; s < shorts.size(); ++s) {
                const Branch& b = tracer.branches[shorts[s]];
                for (size_t i = 1; i < b.path.size(); ++i) {
                    alive[b.path[i]] = 0;
                    removed.push_back(b.path[i]);
                }
                ++out.pruned_spurs;
            }
        }
        if (removed.empty()) break;
        ++out.pruning_rounds;
        for (int v : removed) peeler.offer_neighbours(v);
        peeler.run();
        verts.erase(std::remove_if(verts.begin(), verts.end(), [&](int v) { return !alive[v]; }), verts.end());
    }

    // ---- Curves ----
    report(progress, 75, "Feature curves: building the curves");
    const int nc = tracer.clusters();
    centres.compute(tracer, V, k, adj);
    const std::vector<int>& centre = centres.centre;
    const std::vector<int>& parent = centres.parent;
    struct Raw {
        FeatureCurve curve;
        int cluster[2];
        double length;
    };
    std::vector<Raw> raw;
    // A canonical start and direction for each curve, independent of the vertex numbering (the
    // smoothing sweeps follow it): a junction before an end point, else the end (junction
    // centre) of larger k; a loop without junction starts at its vertex of largest k; a loop goes
    // towards its neighbour of larger k. Ties: smaller vertex index.
    auto above = [&](int a, int b) { return k[a] > k[b] || (k[a] == k[b] && a < b); };
    auto orient = [&](std::vector<int>& seq, bool closed, int* cl) {
        const int n = static_cast<int>(seq.size());
        if (n < 2) return;
        if (!closed) {
            const bool flip = cl[0] < 0 ? (cl[1] >= 0 || above(seq[n - 1], seq[0]))
                                        : (cl[1] >= 0 && above(seq[n - 1], seq[0]));
            if (flip) {
                std::reverse(seq.begin(), seq.end());
                std::swap(cl[0], cl[1]);
            }
            return;
        }
        if (cl[0] < 0) {
            int best = 0;
            for (int i = 1; i < n; ++i)
                if (above(seq[i], seq[best])) best = i;
            std::rotate(seq.begin(), seq.begin() + best, seq.end());
        }
        if (n > 2 && above(seq[n - 1], seq[1])) std::reverse(seq.begin() + 1, seq.end());
    };
    std::vector<int> branch_count(nc, 0);
    std::vector<int> chain;
    for (const Branch& b : tracer.branches) {
        Raw r;
        r.cluster[0] = b.cluster[0];
        r.cluster[1] = b.cluster[1] >= 0 ? b.cluster[1] : -1;
        FeatureCurve& c = r.curve;
        c.region = region[b.path.front()];
        std::vector<int>& seq = c.vertices;
        if (b.cluster[0] >= 0) {  // centre -> path.front() through the cluster
            chain.clear();
            for (int v = b.path.front(); v != centre[b.cluster[0]]; v = parent[v]) chain.push_back(parent[v]);
            seq.assign(chain.rbegin(), chain.rend());
            ++branch_count[b.cluster[0]];
        }
        seq.insert(seq.end(), b.path.begin(), b.path.end());
        if (b.cluster[1] >= 0) {  // path.back() -> centre through the cluster
            for (int v = b.path.back(); v != centre[b.cluster[1]]; v = parent[v]) seq.push_back(parent[v]);
            ++branch_count[b.cluster[1]];
        }
        c.closed = b.loop;
        if (b.cluster[0] >= 0 && b.cluster[0] == b.cluster[1]) {  // a loop through a junction
            seq.pop_back();
            c.closed = true;
        }
        orient(seq, c.closed, r.cluster);
        raw.push_back(std::move(r));
    }
    for (int c = 0; c < nc; ++c)
        if (branch_count[c] == 0) {  // a clump with no branch: one point at its centre
            Raw r;
            r.cluster[0] = r.cluster[1] = -1;
            r.curve.region = region[centre[c]];
            r.curve.vertices.push_back(centre[c]);
            raw.push_back(std::move(r));
        }

    // ---- Smoothing ----
    report(progress, 85, "Feature curves: smoothing");
    std::vector<P3> pts;
    std::vector<std::uint8_t> fixed;
    for (Raw& r : raw) {
        FeatureCurve& c = r.curve;
        const int n = static_cast<int>(c.vertices.size());
        pts.resize(n);
        for (int i = 0; i < n; ++i) pts[i] = at(V, c.vertices[i]);
        fixed.assign(n, 0);
        if (!c.closed) {
            fixed[0] = fixed[n - 1] = 1;
        } else if (r.cluster[0] >= 0) {
            fixed[0] = 1;
        }
        smooth_curve(V, F, rings, pts, c.vertices, fixed, c.closed, o.smoothing_iterations, 1e-4 * L);  // stop when no point moves 1e-4 edge lengths
        c.points.resize(3 * static_cast<size_t>(n));
        r.length = 0;
        for (int i = 0; i < n; ++i) {
            c.points[3 * i] = pts[i].x;
            c.points[3 * i + 1] = pts[i].y;
            c.points[3 * i + 2] = pts[i].z;
            if (i + 1 < n) r.length += norm(pts[i + 1] - pts[i]);
        }
        if (c.closed && n > 2) r.length += norm(pts[0] - pts[n - 1]);
    }

    // ---- Numbering ----
    report(progress, 95, "Feature curves: numbering");
    std::vector<int> order(raw.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        if (raw[a].curve.region != raw[b].curve.region) return raw[a].curve.region < raw[b].curve.region;
        return raw[a].length > raw[b].length;
    });
    std::vector<int> junction_id(nc, -1), cluster_curve(nc, -1);
    for (int id = 0; id < static_cast<int>(order.size()); ++id) {
        Raw& r = raw[order[id]];
        for (int s = 0; s < 2; ++s) {
            const int c = r.cluster[s];
            if (c < 0) continue;
            if (junction_id[c] < 0) junction_id[c] = out.junctions++;
            if (cluster_curve[c] < 0) cluster_curve[c] = id;
        }
        r.curve.start_junction = r.cluster[0] >= 0 ? junction_id[r.cluster[0]] : -1;
        r.curve.end_junction = r.cluster[1] >= 0 ? junction_id[r.cluster[1]] : -1;
        for (int v : r.curve.vertices)
            if (out.curve[v] < 0) out.curve[v] = id;
        if (r.curve.vertices.size() == 1 && r.cluster[0] < 0) {  // a branchless clump's point
            const int v = r.curve.vertices[0];
            if (tracer.cluster_of[v] >= 0 && alive[v]) cluster_curve[tracer.cluster_of[v]] = id;
        }
        out.total_length += r.length;
    }
    for (int c = 0; c < nc; ++c)
        for (int m = tracer.cluster_offsets[c]; m < tracer.cluster_offsets[c + 1]; ++m) {
            const int v = tracer.cluster_members[m];
            out.curve[v] = cluster_curve[c];
        }
    out.curves.reserve(raw.size());
    for (int id : order) out.curves.push_back(std::move(raw[id].curve));
    for (int v = 0; v < nv; ++v) out.skeleton[v] = alive[v];
    report(progress, 100, "Feature curves: done");
    return out;
}

}  // namespace featreg
