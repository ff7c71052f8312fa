#include "feature_curves.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <utility>

#include "closest_point.h"
#include "fast_marching.h"
#include "mesh_checks.h"
#include "mesh_geometry.h"
#include "vec3.h"
#include "vertex_heap.h"

namespace featreg {
namespace {

// The region vertices in a compact numbering, with what the stage needs of their neighbourhoods.
// Local indices follow the mesh's vertex indices in increasing order, so every tie broken by
// vertex index is broken as on the mesh. Everything after one pass over the faces is then
// proportional to the size of the regions and runs on small arrays.
struct RegionMesh {
    std::vector<int> global;  // per local vertex: its mesh vertex
    std::vector<int> region;  // per local vertex: its region
    std::vector<P3> pos;      // per local vertex: its position
    // The one-ring of each vertex exactly as build_vertex_rings gives it (same start, order, faces
    // and kind), with the neighbours as local indices and -1 for a neighbour outside the vertex's
    // region: rings.ring[rings.offsets[v] .. rings.offsets[v+1]), rings.ring_face the mesh face
    // (v, ring[j], ring[j+1]) (-1 after the last neighbour of an open fan and at non-manifold
    // vertices).
    VertexRings rings;
    // The neighbours of each vertex in its own region, in increasing order (the order of
    // build_vertex_adjacency).
    VertexAdjacency adjacency;
    // The seeds of u1: the distance from the vertex to its region's midpoint contour in the
    // triangles around it (+infinity where none crosses them), 0 on the mesh border and at
    // non-manifold vertices.
    std::vector<double> seed;
    int size() const { return static_cast<int>(global.size()); }
};

// Builds the RegionMesh of the vertices with local[v] >= 0 (global: the inverse of local).
RegionMesh build_region_mesh(const std::vector<double>& V, const std::vector<int>& F, const std::vector<int>& region,
                             const std::vector<int>& local, std::vector<int> global)
{
    RegionMesh g;
    const int m = static_cast<int>(global.size());
    g.global = std::move(global);
    g.region.resize(m);
    g.pos.resize(m);
    for (int i = 0; i < m; ++i) {
        g.region[i] = region[g.global[i]];
        g.pos[i] = at(V, g.global[i]);
    }
    // The link of each region vertex v: the edge (a, b) opposite to it in each face (v, a, b), in
    // the order of the faces (as build_vertex_rings has them).
    struct Link {
        int a, b;    // mesh vertices
        int la, lb;  // their local indices, -1 outside every region
        int face;
    };
    const int nf = static_cast<int>(F.size() / 3);
    std::vector<int> start(static_cast<size_t>(m) + 1, 0);
    for (size_t h = 0; h < 3 * static_cast<size_t>(nf); ++h) {
        const int l = local[F[h]];
        if (l >= 0) ++start[l + 1];
    }
    for (int v = 0; v < m; ++v) start[v + 1] += start[v];
    std::vector<Link> links(start[m]);
    {
        std::vector<int> fill(start.begin(), start.end() - 1);
        for (int f = 0; f < nf; ++f) {
            const int c[3] = {F[3 * f], F[3 * f + 1], F[3 * f + 2]};
            const int l[3] = {local[c[0]], local[c[1]], local[c[2]]};
            if (l[0] < 0 && l[1] < 0 && l[2] < 0) continue;
            for (int k = 0; k < 3; ++k)
                if (l[k] >= 0) {
                    const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
                    links[fill[l[k]]++] = {c[k1], c[k2], l[k1], l[k2], f};
                }
        }
    }

    g.rings.offsets.assign(static_cast<size_t>(m) + 1, 0);
    g.rings.kind.assign(m, VertexRings::Irregular);
    g.seed.assign(m, std::numeric_limits<double>::infinity());
    g.rings.ring.reserve(links.size() + m);
    g.rings.ring_face.reserve(links.size() + m);
    std::vector<int> chain, chain_face;  // local indices (-1 outside the region) and faces
    std::vector<int> A, B, order;
    std::vector<int> nbr, nbr_offsets(static_cast<size_t>(m) + 1, 0), stamp(m, -1);
    nbr.reserve(links.size());
    for (int v = 0; v < m; ++v) {
        const Link* first = links.data() + start[v];
        const int d = start[v + 1] - start[v];
        const int r = g.region[v];
        auto same = [&](int l) { return l >= 0 && g.region[l] == r ? l : -1; };
        chain.clear();
        chain_face.clear();
        if (d > 0) {
            // As build_vertex_rings: start at a link whose start is no link's end (a border fan),
            // else at the first; follow the links; closed, open or non-manifold. The searches run
            // over small contiguous copies of the link ends, without branches.
            A.resize(d);
            B.resize(d);
            for (int j = 0; j < d; ++j) {
                A[j] = first[j].a;
                B[j] = first[j].b;
            }
            int s0 = 0, starts = 0;
            for (int i = 0; i < d; ++i) {
                bool is_end = false;
                for (int j = 0; j < d; ++j) is_end |= B[j] == A[i];
                s0 = is_end ? s0 : i;
                starts += !is_end;
            }
            // The next link after cur is the unused one starting where cur ends; build_vertex_rings
            // takes, of k such links, the last when k is odd and none (-2) when k is even.
            order.clear();
            int cur = s0;
            while (cur >= 0) {
                order.push_back(cur);
                A[cur] = -1;  // used (vertex indices are >= 0)
                const int end = B[cur];
                int hits = 0, last = -1;
                for (int j = 0; j < d; ++j) {
                    const bool hit = A[j] == end;
                    hits += hit;
                    last = hit ? j : last;
                }
                cur = hits == 0 ? -1 : (hits & 1) ? last : -2;
            }
            const int count = static_cast<int>(order.size());
            const bool closed = starts == 0 && count == d && first[order.front()].a == first[order.back()].b;
            const bool open = starts == 1 && count == d;
            if (closed || open) {
                chain.push_back(same(first[order.front()].la));
                for (int i : order) {
                    chain.push_back(same(first[i].lb));
                    chain_face.push_back(first[i].face);
                }
            }
            if (closed) {
                chain.pop_back();
                g.rings.kind[v] = VertexRings::Closed;
            } else if (open) {
                chain_face.push_back(-1);
                g.rings.kind[v] = VertexRings::Open;
            } else {
                for (int j = 0; j < d; ++j) {
                    chain.push_back(same(first[j].la));
                    chain_face.push_back(-1);
                }
            }
        }
        g.rings.ring.insert(g.rings.ring.end(), chain.begin(), chain.end());
        g.rings.ring_face.insert(g.rings.ring_face.end(), chain_face.begin(), chain_face.end());
        g.rings.offsets[v + 1] = static_cast<int>(g.rings.ring.size());

        // Neighbours in the region: the other corners of the faces around v, once each (in no
        // particular order; sorted below).
        for (int j = 0; j < d; ++j)
            for (int l : {first[j].la, first[j].lb})
                if (same(l) >= 0 && l != v && stamp[l] != v) {
                    stamp[l] = v;
                    nbr.push_back(l);
                }
        nbr_offsets[v + 1] = static_cast<int>(nbr.size());

        // Seed of u1: 0 on the border and at non-manifold vertices; else the distance to the
        // segment joining the midpoints of the crossing edges of each triangle (v, a, b) that
        // leaves the region (the contour with t = 0.5).
        double& s = g.seed[v];
        if (g.rings.kind[v] != VertexRings::Closed) s = 0;
        const P3 px = g.pos[v];
        for (int j = 0; j < d; ++j) {
            const bool iy = same(first[j].la) >= 0, iz = same(first[j].lb) >= 0;
            if (iy && iz) continue;
            const P3 py = at(V, first[j].a), pz = at(V, first[j].b);
            auto mid = [](P3 a, P3 b) { return 0.5 * (a + b); };
            double dd;
            if (!iy && !iz)
                dd = segment_distance(px, mid(px, py), mid(px, pz));
            else if (iy)
                dd = segment_distance(px, mid(px, pz), mid(py, pz));
            else
                dd = segment_distance(px, mid(px, py), mid(pz, py));
            s = std::min(s, dd);
        }
    }
    // The adjacency in increasing order: the relation is symmetric, so appending each u, in
    // increasing order, to the rows of its neighbours sorts every row.
    g.adjacency.offsets = nbr_offsets;  // the same row sizes
    g.adjacency.adj.resize(nbr.size());
    std::vector<int>& fill = stamp;
    std::copy(nbr_offsets.begin(), nbr_offsets.end() - 1, fill.begin());
    for (int u = 0; u < m; ++u)
        for (int j = nbr_offsets[u]; j < nbr_offsets[u + 1]; ++j) g.adjacency.adj[fill[nbr[j]]++] = u;
    return g;
}

// The peeling process: removes simple vertices in ascending k (see the header).
class Peeler
{
public:
    Peeler(const RegionMesh& g, const std::vector<double>& k, std::vector<std::uint8_t>& alive)
        : g_(g), k_(k), alive_(alive), heap_(g.size())
    {
    }

    // One run of inside neighbours, one run of others (the outside of the mesh closing an open
    // fan), and at least two inside neighbours.
    bool removable(int v) const
    {
        const std::uint8_t kind = g_.rings.kind[v];
        if (kind == VertexRings::Irregular) return false;
        const int b = g_.rings.offsets[v], e = g_.rings.offsets[v + 1];
        if (b == e) return false;
        auto inside = [&](int w) { return w >= 0 && alive_[w]; };
        bool prev = kind == VertexRings::Closed ? inside(g_.rings.ring[e - 1]) : false;
        int n_in = 0, changes = 0;
        for (int j = b; j < e; ++j) {
            const bool cur = inside(g_.rings.ring[j]);
            n_in += cur;
            changes += cur != prev;
            prev = cur;
        }
        if (kind == VertexRings::Open) changes += prev;  // back to the virtual outside neighbour
        return n_in >= 2 && changes == 2;
    }

    void offer(int v)
    {
        if (alive_[v] && !heap_.contains(v) && removable(v)) heap_.push(v, k_[v]);
    }
    void offer_neighbours(int v)
    {
        for (int j = g_.adjacency.offsets[v]; j < g_.adjacency.offsets[v + 1]; ++j) offer(g_.adjacency.adj[j]);
    }
    // Removes removable vertices in ascending k until none is left; returns how many.
    long run()
    {
        long removed = 0;
        while (!heap_.empty()) {
            const int v = heap_.pop();
            if (!alive_[v] || !removable(v)) continue;  // re-offered when a neighbour goes
            alive_[v] = 0;
            ++removed;
            offer_neighbours(v);
        }
        return removed;
    }

private:
    const RegionMesh& g_;
    const std::vector<double>& k_;
    std::vector<std::uint8_t>& alive_;
    VertexHeap heap_;
};

// A maximal chain of the skeleton graph between junction clusters and end points.
struct Branch {
    std::vector<int> path;      // skeleton vertices; a branch that touches a cluster starts in it
    int cluster[2] = {-1, -1};  // cluster at path.front() and at path.back(), -1: none
    bool loop = false;          // a closed loop without junction
    double length = 0;          // along the path, in the units of V
    bool spur() const { return !loop && cluster[0] >= 0 && cluster[1] < 0; }
};

// The skeleton graph: vertices of the same region, alive, joined by mesh edges.
class Tracer
{
public:
    Tracer(const RegionMesh& g, const std::vector<std::uint8_t>& alive)
        : g_(g), alive_(alive), visited_(alive.size(), 0)
    {
        deg.assign(alive.size(), 0);
        cluster_of.assign(alive.size(), -1);
    }

    std::vector<int> cluster_offsets, cluster_members;
    std::vector<Branch> branches;
    std::vector<int> deg, cluster_of;

    // The neighbours in g's adjacency are in the same region: linked when alive.
    bool linked(int w) const { return alive_[w]; }
    int clusters() const { return static_cast<int>(cluster_offsets.size()) - 1; }

    void trace(const std::vector<int>& verts)
    {
        for (int v : verts) {
            int d = 0;
            for (int j = g_.adjacency.offsets[v]; j < g_.adjacency.offsets[v + 1]; ++j)
                d += linked(g_.adjacency.adj[j]);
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
                for (int j = g_.adjacency.offsets[v]; j < g_.adjacency.offsets[v + 1]; ++j) {
                    const int w = g_.adjacency.adj[j];
                    if (linked(w) && deg[w] >= 3 && cluster_of[w] < 0) {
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
            for (int j = g_.adjacency.offsets[j0]; j < g_.adjacency.offsets[j0 + 1]; ++j) {
                const int n = g_.adjacency.adj[j];
                if (!linked(n) || deg[n] >= 3 || visited_[n]) continue;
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
                if (deg[v] == 1)
                    walk(v, first_neighbour(v, -1), b.path);
                else if (deg[v] == 2)
                    b.loop = walk(v, first_neighbour(v, -1), b.path) == -2;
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
        for (int j = g_.adjacency.offsets[v]; j < g_.adjacency.offsets[v + 1]; ++j) {
            const int w = g_.adjacency.adj[j];
            if (w != not_this && linked(w)) return w;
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
        for (size_t i = 0; i + 1 < b.path.size(); ++i) b.length += norm(g_.pos[b.path[i + 1]] - g_.pos[b.path[i]]);
        if (b.loop && b.path.size() > 2) b.length += norm(g_.pos[b.path.front()] - g_.pos[b.path.back()]);
        branches.push_back(std::move(b));
    }

    const RegionMesh& g_;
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

    void compute(const Tracer& t, const RegionMesh& g, const std::vector<double>& k)
    {
        const int nc = t.clusters();
        if (parent.size() != k.size()) {
            parent.assign(k.size(), -1);
            depth.assign(k.size(), 0.0);
        }
        centre.assign(nc, -1);
        for (int c = 0; c < nc; ++c) {
            const int b = t.cluster_offsets[c], e = t.cluster_offsets[c + 1];
            P3 s;
            for (int m = b; m < e; ++m) {
                s = s + g.pos[t.cluster_members[m]];
                parent[t.cluster_members[m]] = -1;
            }
            s = (1.0 / (e - b)) * s;
            int best = -1;
            double best_d = std::numeric_limits<double>::infinity();
            for (int m = b; m < e; ++m) {
                const int v = t.cluster_members[m];
                const P3 d = g.pos[v] - s;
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
                for (int j = g.adjacency.offsets[v]; j < g.adjacency.offsets[v + 1]; ++j) {
                    const int w = g.adjacency.adj[j];
                    if (t.linked(w) && t.cluster_of[w] == c && parent[w] < 0) {
                        parent[w] = v;
                        depth[w] = depth[v] + norm(g.pos[w] - g.pos[v]);
                        queue.push_back(w);
                    }
                }
            }
        }
    }
};

// Projected block Gauss-Seidel on I(C) (Eq. 17-19), see the header. The buffers are kept from
// curve to curve.
class CurveSmoother
{
public:
    CurveSmoother(const std::vector<double>& V, const std::vector<int>& F, const RegionMesh& g) : V_(V), F_(F), g_(g) {}

    // Smooths the points p of the curve through the local vertices `vertices`; fixed points and
    // points at vertices without a manifold star stay put.
    void run(std::vector<P3>& p, const std::vector<int>& vertices, std::vector<std::uint8_t>& fixed, bool closed,
             int iterations, double tolerance)
    {
        const int n = static_cast<int>(p.size());
        if (n < 3 || iterations <= 0) return;
        // The triangles of the star of each free point's vertex, their corners copied in ring order.
        star_offsets_.assign(static_cast<size_t>(n) + 1, 0);
        star_.clear();
        nearest_.assign(n, -1);
        double extent = 0;  // the largest coordinate magnitude of the stars
        for (int i = 0; i < n; ++i) {
            const int v = vertices[i];
            if (g_.rings.kind[v] == VertexRings::Irregular || g_.rings.offsets[v] == g_.rings.offsets[v + 1])
                fixed[i] = 1;
            if (!fixed[i])
                for (int j = g_.rings.offsets[v]; j < g_.rings.offsets[v + 1]; ++j) {
                    const int f = g_.rings.ring_face[j];
                    if (f < 0) continue;
                    Triangle t;
                    t.a = at(V_, F_[3 * f]);
                    t.b = at(V_, F_[3 * f + 1]);
                    t.c = at(V_, F_[3 * f + 2]);
                    t.ab = t.b - t.a;
                    t.ac = t.c - t.a;
                    const P3 c = cross(t.ab, t.ac);
                    const double area2 = norm(c);
                    t.n = (1 / area2) * c;  // NaN for a degenerate triangle: never skipped
                    // The normal's direction is as accurate as the cross product is well
                    // conditioned: its rounding error, relative to |c|, grows as |ab| |ac| / |c|.
                    t.slack = 1 + std::sqrt(dot(t.ab, t.ab) * dot(t.ac, t.ac)) / area2;
                    for (const P3& x : {t.a, t.b, t.c})
                        extent = std::max({extent, std::fabs(x.x), std::fabs(x.y), std::fabs(x.z)});
                    star_.push_back(t);
                }
            star_offsets_[i + 1] = static_cast<int>(star_.size());
        }
        // Rounding errors of the distances are a few units in the last place of the coordinates
        // (times the conditioning of the normal for the plane distance; the targets are affine
        // combinations of points of the stars with weights of magnitude at most 12/8), so this
        // margin exceeds them by orders of magnitude.
        const double margin = 1e-12 * extent;
        auto has = [&](int j) { return closed || (j >= 0 && j < n); };
        auto P = [&](int j) -> const P3& { return p[j < 0 ? j + n : j >= n ? j - n : j]; };  // |j - i| <= 2 < n
        // A point whose four neighbours have not moved since it was last updated has the same
        // target, hence the same nearest point: it is skipped (it would not move).
        changed_.assign(n, 0);
        updated_.assign(n, -1);
        auto idx = [&](int j) { return j < 0 ? j + n : j >= n ? j - n : j; };
        auto changed = [&](int j) { return has(j) ? changed_[idx(j)] : 0; };
        long clock = 0;
        for (int sweep = 0; sweep < iterations; ++sweep) {
            double moved = 0;
            for (int s = 0; s < n; ++s) {
                const int i = sweep % 2 == 0 ? s : n - 1 - s;
                if (fixed[i]) continue;
                ++clock;
                if (updated_[i] > std::max({changed(i - 2), changed(i - 1), changed(i + 1), changed(i + 2)})) continue;
                updated_[i] = clock;
                // Every term containing p_i is c p_i + r; the sum of their squares is minimal at -B/A.
                double A = 0;
                P3 B;
                auto add = [&](double c, P3 r) {
                    A += c * c;
                    B = B + c * r;
                };
                if (has(i - 1)) add(-1, P(i - 1));                                // l_{i-1}
                if (has(i + 1)) add(1, -1.0 * P(i + 1));                          // l_i
                if (has(i - 2) && has(i - 1)) add(1, P(i - 2) - 2.0 * P(i - 1));  // kappa_{i-1}
                if (has(i - 1) && has(i + 1)) add(-2, P(i - 1) + P(i + 1));       // kappa_i
                if (has(i + 1) && has(i + 2)) add(1, P(i + 2) - 2.0 * P(i + 1));  // kappa_{i+1}
                if (A <= 0) continue;
                const P3 target = (-1.0 / A) * B;
                // The nearest point of the star of the skeleton vertex: the first triangle in ring
                // order at the smallest distance. The triangle that was nearest last time is tried
                // first; a triangle whose plane is farther than the nearest point so far is skipped
                // (its own nearest point is farther still), with a margin far above rounding, so
                // that the result is the one of trying every triangle in ring order.
                const int t0 = star_offsets_[i], t1 = star_offsets_[i + 1];
                P3 best = p[i];
                double best_d = std::numeric_limits<double>::infinity(), bound = best_d;
                int best_t = -1;
                auto consider = [&](int t) {
                    const Triangle& tr = star_[t];
                    const P3 ap = target - tr.a;
                    const double h = std::fabs(dot(tr.n, ap)) - margin * tr.slack;
                    if (h > 0 && h * h > bound) return;
                    const P3 q = closest_on_triangle(target, tr.a, tr.b, tr.c, tr.ab, tr.ac, ap);
                    const P3 d = q - target;
                    const double dd = dot(d, d);
                    if (dd < best_d || (dd == best_d && t < best_t)) {
                        best_d = dd;
                        best = q;
                        best_t = t;
                        bound = dd * (1 + 1e-8);
                    }
                };
                const int hint = nearest_[i];
                if (hint >= 0) consider(hint);
                for (int t = t0; t < t1; ++t)
                    if (t != hint) consider(t);
                nearest_[i] = best_t;
                moved = std::max(moved, norm(best - p[i]));
                if (best.x != p[i].x || best.y != p[i].y || best.z != p[i].z) changed_[i] = clock;
                p[i] = best;
            }
            if (moved <= tolerance) break;
        }
    }

private:
    struct Triangle {
        P3 a, b, c;
        P3 ab, ac;     // b - a, c - a
        P3 n;          // unit normal
        double slack;  // 1 + |ab| |ac| / |ab x ac|: how much the rounding of n is amplified
    };
    const std::vector<double>& V_;
    const std::vector<int>& F_;
    const RegionMesh& g_;
    std::vector<int> star_offsets_;
    std::vector<Triangle> star_;
    std::vector<int> nearest_;             // per point: the star triangle nearest at its last update, -1 none
    std::vector<long> changed_, updated_;  // per point: when it last moved, when it was last updated
};

}  // namespace

void check_feature_curve_options(const FeatureCurveOptions& o)
{
    auto non_negative = [](double x, const char* what) {
        if (!(x >= 0) || !std::isfinite(x))
            throw InputError(std::string(what) + " must be a finite number >= 0 (got " + std::to_string(x) + ").");
    };
    if (!(o.omega >= 0 && o.omega <= 1))
        throw InputError("omega must be in [0, 1] (got " + std::to_string(o.omega) + ").");
    non_negative(o.min_spur_length, "min_spur_length: the minimum spur length");
    non_negative(o.spur_width_factor, "spur_width_factor: the spur width factor");
    if (o.smoothing_iterations < 0)
        throw InputError("smoothing_iterations: the number of smoothing iterations must be >= 0.");
    non_negative(o.min_curve_aspect, "min_curve_aspect: the minimum curve aspect");
    non_negative(o.min_curve_length, "min_curve_length: the minimum curve length");
}

FeatureCurves compute_feature_curves(const std::vector<double>& V, const std::vector<int>& F, const EdgeTopology& topo,
                                     const std::vector<int>& region, const std::vector<double>& u0,
                                     const FeatureCurveOptions& o, const Progress& progress)
{
    check_feature_curve_options(o);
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
    // The region vertices in a compact numbering (RegionMesh): local[v] for a mesh vertex v.
    std::vector<int> local(nv, -1), global;
    for (int v = 0; v < nv; ++v) {
        if (region[v] < -1 || region[v] >= nv)
            throw InputError("Region labels must be -1 (outside) or in [0, number of vertices).");
        if (region[v] < 0) continue;
        if (!std::isfinite(u0[v]))
            throw InputError("The feature weight of vertex " + std::to_string(v) + " in a region is not finite.");
        regions = std::max(regions, region[v] + 1);
        local[v] = static_cast<int>(global.size());
        global.push_back(v);
    }

    FeatureCurves out;
    out.skeleton.assign(nv, 0);
    out.curve.assign(nv, -1);
    out.skeleton_weight.assign(nv, 0.0);
    if (regions == 0) return out;

    report(progress, 2, "Feature curves: topology");
    double L = mean_edge_length(V, topo);
    if (!(L > 0)) L = 1;
    const RegionMesh g = build_region_mesh(V, F, region, local, std::move(global));
    const int m = g.size();
    const std::vector<int>& adj_offsets = g.adjacency.offsets;
    const std::vector<int>& adj = g.adjacency.adj;

    // ---- Skeleton weight (Eq. 20) ----
    report(progress, 10, "Feature curves: distance to the region boundaries");
    std::vector<double> u1 = fast_marching(g.pos, g.adjacency, g.rings, g.seed);  // u1 before normalisation
    // Components with no boundary: u1 = 0, punched at their lowest k below.
    std::vector<std::vector<int>> closed_components;
    {
        std::vector<int> stack;
        for (int s = 0; s < m; ++s) {
            if (std::isfinite(u1[s])) continue;
            closed_components.emplace_back();
            u1[s] = 0;
            stack.push_back(s);
            while (!stack.empty()) {
                const int v = stack.back();
                stack.pop_back();
                closed_components.back().push_back(v);
                for (int j = adj_offsets[v]; j < adj_offsets[v + 1]; ++j) {
                    const int w = adj[j];
                    if (!std::isfinite(u1[w])) {
                        u1[w] = 0;
                        stack.push_back(w);
                    }
                }
            }
        }
    }
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> lo0(regions, inf), hi0(regions, -inf), lo1(regions, inf), hi1(regions, -inf);
    for (int v = 0; v < m; ++v) {
        const int r = g.region[v];
        const double w = u0[g.global[v]];
        lo0[r] = std::min(lo0[r], w);
        hi0[r] = std::max(hi0[r], w);
        lo1[r] = std::min(lo1[r], u1[v]);
        hi1[r] = std::max(hi1[r], u1[v]);
    }
    std::vector<double> k(m);
    for (int v = 0; v < m; ++v) {
        const int r = g.region[v];
        const double w = u0[g.global[v]];
        const double a = hi0[r] > lo0[r] ? (w - lo0[r]) / (hi0[r] - lo0[r]) : 0.0;
        const double b = hi1[r] > lo1[r] ? (u1[v] - lo1[r]) / (hi1[r] - lo1[r]) : 0.0;
        k[v] = o.omega * a + (1 - o.omega) * b;
        out.skeleton_weight[g.global[v]] = k[v];
    }

    // ---- Peeling ----
    report(progress, 30, "Feature curves: peeling the regions");
    std::vector<std::uint8_t> alive(m, 1);
    Peeler peeler(g, k, alive);
    for (const std::vector<int>& comp : closed_components) {
        if (comp.size() < 3) continue;
        int punch = comp.front();
        for (int v : comp)
            if (k[v] < k[punch] || (k[v] == k[punch] && v < punch)) punch = v;
        alive[punch] = 0;
    }
    for (int v = 0; v < m; ++v)
        if (alive[v]) peeler.offer(v);
    peeler.run();

    // ---- Tracing and spur pruning ----
    report(progress, 60, "Feature curves: tracing and pruning");
    std::vector<int> verts;
    for (int v = 0; v < m; ++v)
        if (alive[v]) verts.push_back(v);
    Tracer tracer(g, alive);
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
        centres.compute(tracer, g, k);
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
    centres.compute(tracer, g, k);
    const std::vector<int>& centre = centres.centre;
    const std::vector<int>& parent = centres.parent;
    struct Raw {
        FeatureCurve curve;  // vertices: local indices until the numbering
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
            const bool flip =
                cl[0] < 0 ? (cl[1] >= 0 || above(seq[n - 1], seq[0])) : (cl[1] >= 0 && above(seq[n - 1], seq[0]));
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
        c.region = g.region[b.path.front()];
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
            r.curve.region = g.region[centre[c]];
            r.curve.vertices.push_back(centre[c]);
            raw.push_back(std::move(r));
        }

    // ---- Smoothing ----
    report(progress, 85, "Feature curves: smoothing");
    std::vector<P3> pts;
    std::vector<std::uint8_t> fixed;
    CurveSmoother smoother(V, F, g);
    for (Raw& r : raw) {
        FeatureCurve& c = r.curve;
        const int n = static_cast<int>(c.vertices.size());
        pts.resize(n);
        for (int i = 0; i < n; ++i) pts[i] = g.pos[c.vertices[i]];
        fixed.assign(n, 0);
        if (!c.closed) {
            fixed[0] = fixed[n - 1] = 1;
        } else if (r.cluster[0] >= 0) {
            fixed[0] = 1;
        }
        smoother.run(pts, c.vertices, fixed, c.closed, o.smoothing_iterations,
                     1e-4 * L);  // stop when no point moves 1e-4 edge lengths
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
        for (int& v : r.curve.vertices) {
            if (out.curve[g.global[v]] < 0) out.curve[g.global[v]] = id;
        }
        if (r.curve.vertices.size() == 1 && r.cluster[0] < 0) {  // a branchless clump's point
            const int v = r.curve.vertices[0];
            if (tracer.cluster_of[v] >= 0 && alive[v]) cluster_curve[tracer.cluster_of[v]] = id;
        }
        for (int& v : r.curve.vertices) v = g.global[v];
        out.total_length += r.length;
    }
    for (int c = 0; c < nc; ++c)
        for (int i = tracer.cluster_offsets[c]; i < tracer.cluster_offsets[c + 1]; ++i)
            out.curve[g.global[tracer.cluster_members[i]]] = cluster_curve[c];
    out.curves.reserve(raw.size());
    for (int id : order) out.curves.push_back(std::move(raw[id].curve));
    for (int v = 0; v < m; ++v) out.skeleton[g.global[v]] = alive[v];
    std::vector<double> region_area(regions, 0.0);  // for the aspect rule of drop_short_curves
    {
        const std::vector<double> area = vertex_areas(V, F);
        for (int v = 0; v < m; ++v) region_area[g.region[v]] += area[g.global[v]];
    }
    drop_short_curves(out, o.min_curve_length * L, region_area, o.min_curve_aspect);
    report(progress, 100, "Feature curves: done");
    return out;
}

void drop_short_curves(FeatureCurves& out, double min_length, const std::vector<double>& region_area, double aspect)
{
    const int nc = static_cast<int>(out.curves.size());
    if (nc == 0 || !(min_length > 0 || aspect > 0)) return;
    // Groups: curves that share a junction, by union-find over the junction ids.
    std::vector<int> parent(nc);
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    std::vector<int> first_at(out.junctions, -1);
    std::vector<double> length(nc, 0.0);
    for (int c = 0; c < nc; ++c) {
        const FeatureCurve& fc = out.curves[c];
        const size_t n = fc.points.size() / 3;
        for (size_t i = 0; i + 1 < n + (fc.closed && n > 2 ? 1 : 0); ++i) {
            const size_t j = (i + 1) % n;
            const P3 a{fc.points[3 * i], fc.points[3 * i + 1], fc.points[3 * i + 2]};
            const P3 b{fc.points[3 * j], fc.points[3 * j + 1], fc.points[3 * j + 2]};
            length[c] += norm(b - a);
        }
        for (int j : {fc.start_junction, fc.end_junction}) {
            if (j < 0) continue;
            if (first_at[j] < 0)
                first_at[j] = c;
            else
                parent[find(c)] = find(first_at[j]);
        }
    }
    // Per group: its length, the largest area of its regions, and its bounding box (whose
    // diagonal is the group's extent).
    std::vector<double> group(nc, 0.0), area(nc, 0.0);
    std::vector<std::array<double, 6>> box(nc, {1e300, 1e300, 1e300, -1e300, -1e300, -1e300});
    for (int c = 0; c < nc; ++c) {
        const int g = find(c);
        group[g] += length[c];
        const int r = out.curves[c].region;
        if (r >= 0 && r < static_cast<int>(region_area.size())) area[g] = std::max(area[g], region_area[r]);
        const std::vector<double>& p = out.curves[c].points;
        for (size_t i = 0; i < p.size(); ++i) {
            box[g][i % 3] = std::min(box[g][i % 3], p[i]);
            box[g][3 + i % 3] = std::max(box[g][3 + i % 3], p[i]);
        }
    }
    auto dropped = [&](int c) {
        const int g = find(c);
        const double dx = box[g][3] - box[g][0], dy = box[g][4] - box[g][1], dz = box[g][5] - box[g][2];
        const double extent = box[g][3] >= box[g][0] ? std::sqrt(dx * dx + dy * dy + dz * dz) : 0.0;
        return group[g] < min_length || extent * group[g] < aspect * area[g];
    };
    bool any = false;
    for (int c = 0; c < nc; ++c) any = any || dropped(c);
    if (!any) return;
    std::vector<int> new_id(nc, -1), new_junction(out.junctions, -1);
    std::vector<FeatureCurve> kept;
    int junctions = 0;
    double total = 0;
    for (int c = 0; c < nc; ++c) {
        if (dropped(c)) {
            ++out.dropped_curves;
            continue;
        }
        new_id[c] = static_cast<int>(kept.size());
        FeatureCurve& fc = out.curves[c];
        for (int* j : {&fc.start_junction, &fc.end_junction}) {
            if (*j < 0) continue;
            if (new_junction[*j] < 0) new_junction[*j] = junctions++;
            *j = new_junction[*j];
        }
        total += length[c];
        kept.push_back(std::move(fc));
    }
    for (size_t v = 0; v < out.curve.size(); ++v) {
        if (out.curve[v] < 0) continue;
        out.curve[v] = new_id[out.curve[v]];
        if (out.curve[v] < 0) out.skeleton[v] = 0;
    }
    out.curves = std::move(kept);
    out.junctions = junctions;
    out.total_length = total;
}

}  // namespace featreg
