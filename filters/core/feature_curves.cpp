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

// Builds the RegionMesh of the vertices with local[v] >= 0 in one pass over the faces, then one
// pass over the region vertices.
class RegionMeshBuilder
{
public:
    // region: the label of each mesh vertex; local: the local index of each mesh vertex (-1
    // outside the regions).
    RegionMeshBuilder(const std::vector<double>& V, const std::vector<int>& F, const std::vector<int>& region,
                      const std::vector<int>& local)
        : V_(V), F_(F), region_(region), local_(local)
    {
    }

    // The RegionMesh, with `global` the inverse of local (once per builder).
    RegionMesh build(std::vector<int> global)
    {
        const int m = static_cast<int>(global.size());
        g_.global = std::move(global);
        g_.region.resize(m);
        g_.pos.resize(m);
        for (int i = 0; i < m; ++i) {
            g_.region[i] = region_[g_.global[i]];
            g_.pos[i] = at(V_, g_.global[i]);
        }
        collect_links(m);
        g_.rings.offsets.assign(static_cast<size_t>(m) + 1, 0);
        g_.rings.kind.assign(m, VertexRings::Irregular);
        g_.seed.assign(m, std::numeric_limits<double>::infinity());
        g_.rings.ring.reserve(links_.size() + m);
        g_.rings.ring_face.reserve(links_.size() + m);
        nbr_offsets_.assign(static_cast<size_t>(m) + 1, 0);
        stamp_.assign(m, -1);
        nbr_.reserve(links_.size());
        for (int v = 0; v < m; ++v) {
            const Link* first = links_.data() + start_[v];
            const int d = start_[v + 1] - start_[v];
            add_ring(v, first, d);
            add_neighbours(v, first, d);
            g_.seed[v] = seed(v, first, d);
        }
        sort_adjacency(m);
        return std::move(g_);
    }

private:
    // The edge (a, b) opposite to a region vertex v in a face (v, a, b).
    struct Link {
        int a, b;    // mesh vertices
        int la, lb;  // their local indices, -1 outside every region
        int face;
    };

    // The local index l when it is a vertex of region r, else -1.
    int same(int l, int r) const { return l >= 0 && g_.region[l] == r ? l : -1; }

    // The link of each region vertex: its Links in the order of the faces (as build_vertex_rings
    // has them), those of local vertex v in links_[start_[v] .. start_[v+1]).
    void collect_links(int m)
    {
        const int nf = static_cast<int>(F_.size() / 3);
        start_.assign(static_cast<size_t>(m) + 1, 0);
        for (size_t h = 0; h < 3 * static_cast<size_t>(nf); ++h) {
            const int l = local_[F_[h]];
            if (l >= 0) ++start_[l + 1];
        }
        for (int v = 0; v < m; ++v) start_[v + 1] += start_[v];
        links_.resize(start_[m]);
        std::vector<int> fill(start_.begin(), start_.end() - 1);
        for (int f = 0; f < nf; ++f) {
            const int c[3] = {F_[3 * f], F_[3 * f + 1], F_[3 * f + 2]};
            const int l[3] = {local_[c[0]], local_[c[1]], local_[c[2]]};
            if (l[0] < 0 && l[1] < 0 && l[2] < 0) continue;
            for (int k = 0; k < 3; ++k)
                if (l[k] >= 0) {
                    const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
                    links_[fill[l[k]]++] = {c[k1], c[k2], l[k1], l[k2], f};
                }
        }
    }

    // As build_vertex_rings: the order of the d > 0 links at `first` from a link whose start is no
    // link's end (a border fan), else from the first, following the links (into order_), and the
    // kind of ring they make (closed, open or non-manifold). The searches run over small
    // contiguous copies of the link ends, without branches.
    VertexRings::Kind follow_links(const Link* first, int d)
    {
        A_.resize(d);
        B_.resize(d);
        for (int j = 0; j < d; ++j) {
            A_[j] = first[j].a;
            B_[j] = first[j].b;
        }
        int s0 = 0, starts = 0;
        for (int i = 0; i < d; ++i) {
            bool is_end = false;
            for (int j = 0; j < d; ++j) is_end |= B_[j] == A_[i];
            s0 = is_end ? s0 : i;
            starts += !is_end;
        }
        // The next link after cur is the unused one starting where cur ends; build_vertex_rings
        // takes, of k such links, the last when k is odd and none (-2) when k is even.
        order_.clear();
        int cur = s0;
        while (cur >= 0) {
            order_.push_back(cur);
            A_[cur] = -1;  // used (vertex indices are >= 0)
            const int end = B_[cur];
            int hits = 0, last = -1;
            for (int j = 0; j < d; ++j) {
                const bool hit = A_[j] == end;
                hits += hit;
                last = hit ? j : last;
            }
            cur = hits == 0 ? -1 : (hits & 1) ? last : -2;
        }
        if (static_cast<int>(order_.size()) != d) return VertexRings::Irregular;
        if (starts == 0 && first[order_.front()].a == first[order_.back()].b) return VertexRings::Closed;
        return starts == 1 ? VertexRings::Open : VertexRings::Irregular;
    }

    // Appends the ring of v (its d links at `first`) to g_.rings, with its kind.
    void add_ring(int v, const Link* first, int d)
    {
        VertexRings& rings = g_.rings;
        const int r = g_.region[v];
        const VertexRings::Kind kind = d > 0 ? follow_links(first, d) : VertexRings::Irregular;
        rings.kind[v] = kind;
        if (kind != VertexRings::Irregular) {
            rings.ring.push_back(same(first[order_.front()].la, r));
            for (int i : order_) {
                rings.ring.push_back(same(first[i].lb, r));
                rings.ring_face.push_back(first[i].face);
            }
            if (kind == VertexRings::Closed)
                rings.ring.pop_back();
            else
                rings.ring_face.push_back(-1);
        } else {
            for (int j = 0; j < d; ++j) {
                rings.ring.push_back(same(first[j].la, r));
                rings.ring_face.push_back(-1);
            }
        }
        rings.offsets[v + 1] = static_cast<int>(rings.ring.size());
    }

    // The neighbours of v in its region: the other corners of the faces around v, once each (in
    // no particular order; sorted by sort_adjacency).
    void add_neighbours(int v, const Link* first, int d)
    {
        const int r = g_.region[v];
        for (int j = 0; j < d; ++j)
            for (int l : {first[j].la, first[j].lb})
                if (same(l, r) >= 0 && l != v && stamp_[l] != v) {
                    stamp_[l] = v;
                    nbr_.push_back(l);
                }
        nbr_offsets_[v + 1] = static_cast<int>(nbr_.size());
    }

    // The seed of u1 at v: 0 on the border and at non-manifold vertices; else the distance to the
    // segment joining the midpoints of the crossing edges of each triangle (v, a, b) that leaves
    // the region (the contour with t = 0.5), +infinity when none does.
    double seed(int v, const Link* first, int d) const
    {
        const int r = g_.region[v];
        double s = g_.rings.kind[v] != VertexRings::Closed ? 0 : std::numeric_limits<double>::infinity();
        const P3 px = g_.pos[v];
        for (int j = 0; j < d; ++j) {
            const bool iy = same(first[j].la, r) >= 0, iz = same(first[j].lb, r) >= 0;
            if (iy && iz) continue;
            const P3 py = at(V_, first[j].a), pz = at(V_, first[j].b);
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
        return s;
    }

    // The adjacency in increasing order: the relation is symmetric, so appending each u, in
    // increasing order, to the rows of its neighbours sorts every row.
    void sort_adjacency(int m)
    {
        g_.adjacency.offsets = nbr_offsets_;  // the same row sizes
        g_.adjacency.adj.resize(nbr_.size());
        std::vector<int>& fill = stamp_;
        std::copy(nbr_offsets_.begin(), nbr_offsets_.end() - 1, fill.begin());
        for (int u = 0; u < m; ++u)
            for (int j = nbr_offsets_[u]; j < nbr_offsets_[u + 1]; ++j) g_.adjacency.adj[fill[nbr_[j]]++] = u;
    }

    const std::vector<double>& V_;
    const std::vector<int>& F_;
    const std::vector<int>& region_;
    const std::vector<int>& local_;
    RegionMesh g_;
    std::vector<int> start_;
    std::vector<Link> links_;
    std::vector<int> A_, B_, order_;              // follow_links
    std::vector<int> nbr_, nbr_offsets_, stamp_;  // add_neighbours
};

// The peeling process: removes simple vertices in ascending k (see the header).
class Peeler
{
public:
    // Peels the vertices with alive[v] = 1 (set to 0 as they go) in ascending k.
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

    // Queues v when it is alive, not queued yet and removable.
    void offer(int v)
    {
        if (alive_[v] && !heap_.contains(v) && removable(v)) heap_.push(v, k_[v]);
    }
    // Offers the neighbours of v (after v has gone).
    void offer_neighbours(int v)
    {
        for (int j = g_.adjacency.offsets[v]; j < g_.adjacency.offsets[v + 1]; ++j) offer(g_.adjacency.adj[j]);
    }
    // The first peeling: every component without boundary (of three vertices or more) loses its
    // vertex of lowest k (ties: smaller index), so that peeling can start there, then every
    // vertex is offered and the removable ones go (run).
    void peel(const std::vector<std::vector<int>>& closed_components)
    {
        for (const std::vector<int>& comp : closed_components) {
            if (comp.size() < 3) continue;
            int punch = comp.front();
            for (int v : comp)
                if (k_[v] < k_[punch] || (k_[v] == k_[punch] && v < punch)) punch = v;
            alive_[punch] = 0;
        }
        for (int v = 0; v < g_.size(); ++v)
            if (alive_[v]) offer(v);
        run();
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
    // The skeleton is the vertices with alive[v] = 1, read at each trace.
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

    // Traces the skeleton vertices `verts` (alive, in increasing order): their clusters and the
    // branches between clusters and end points.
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
        find_clusters(verts);
        branches.clear();
        trace_cluster_branches();
        trace_free_components(verts);
    }

    // Junctions joined by a branch shorter than `limit` become one junction: the branch goes and
    // its vertices join the merged cluster, so that a crossing traced as two junctions and a short
    // link between them is one crossing, and the curves meet at one point instead of leaving a
    // curve of a few edges between them. A short loop through one junction goes the same way.
    // The clusters are renumbered in the order of their smallest old number.
    bool absorb_short_links(double limit)
    {
        if (!(limit > 0)) return false;
        const int nc = clusters();
        std::vector<int> root(nc);
        std::iota(root.begin(), root.end(), 0);
        auto find = [&](int c) {
            while (root[c] != c) c = root[c] = root[root[c]];
            return c;
        };
        std::vector<std::uint8_t> absorbed(branches.size(), 0);
        bool any = false;
        for (size_t i = 0; i < branches.size(); ++i) {
            const Branch& b = branches[i];
            if (b.loop || b.cluster[0] < 0 || b.cluster[1] < 0 || !(b.length < limit)) continue;
            const int x = find(b.cluster[0]), y = find(b.cluster[1]);
            root[std::max(x, y)] = std::min(x, y);
            absorbed[i] = 1;
            any = true;
        }
        if (!any) return false;
        std::vector<int> renumber(nc, -1);
        int merged = 0;
        for (int c = 0; c < nc; ++c)
            if (find(c) == c) renumber[c] = merged++;
        std::vector<std::vector<int>> members(merged);
        for (int c = 0; c < nc; ++c)
            for (int m = cluster_offsets[c]; m < cluster_offsets[c + 1]; ++m)
                members[renumber[find(c)]].push_back(cluster_members[m]);
        for (size_t i = 0; i < branches.size(); ++i)
            if (absorbed[i]) {
                const std::vector<int>& path = branches[i].path;  // its ends are cluster members
                auto& into = members[renumber[find(branches[i].cluster[0])]];
                into.insert(into.end(), path.begin() + 1, path.end() - 1);
            }
        cluster_offsets.assign(1, 0);
        cluster_members.clear();
        for (int c = 0; c < merged; ++c) {
            for (int v : members[c]) {
                cluster_of[v] = c;
                cluster_members.push_back(v);
            }
            cluster_offsets.push_back(static_cast<int>(cluster_members.size()));
        }
        size_t kept = 0;
        for (size_t i = 0; i < branches.size(); ++i) {
            if (absorbed[i]) continue;
            Branch& b = branches[i];
            for (int& c : b.cluster)
                if (c >= 0) c = renumber[find(c)];
            if (kept != i) branches[kept] = std::move(b);
            ++kept;
        }
        branches.resize(kept);
        return true;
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
    // Clusters: connected components of the vertices with >= 3 skeleton neighbours.
    void find_clusters(const std::vector<int>& verts)
    {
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
    }
    // Branches leaving the clusters.
    void trace_cluster_branches()
    {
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
    }
    // Components without junction: paths and single vertices, then loops (what is left).
    void trace_free_components(const std::vector<int>& verts)
    {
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
    std::vector<int> queue;     // scratch

    // The centres and trees of the clusters of t's last trace.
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
    // points at vertices without a manifold star stay put. Sweeps alternate direction and stop
    // after `iterations` or when no point moves more than `tolerance`.
    void run(std::vector<P3>& p, const std::vector<int>& vertices, std::vector<std::uint8_t>& fixed, bool closed,
             int iterations, double tolerance)
    {
        const int n = static_cast<int>(p.size());
        if (n < 3 || iterations <= 0) return;
        n_ = n;
        closed_ = closed;
        const double margin = build_stars(vertices, fixed);
        // A point whose four neighbours have not moved since it was last updated has the same
        // target, hence the same nearest point: it is skipped (it would not move).
        changed_.assign(n, 0);
        updated_.assign(n, -1);
        long clock = 0;
        for (int sweep = 0; sweep < iterations; ++sweep) {
            double moved = 0;
            for (int s = 0; s < n; ++s) {
                const int i = sweep % 2 == 0 ? s : n - 1 - s;
                if (fixed[i]) continue;
                ++clock;
                if (updated_[i] > std::max({changed(i - 2), changed(i - 1), changed(i + 1), changed(i + 2)})) continue;
                updated_[i] = clock;
                P3 target;
                if (!minimiser(p, i, target)) continue;
                const P3 best = nearest_on_star(i, target, p[i], margin);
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

    // The triangles of the star of each free point's vertex, their corners copied in ring order
    // (points at vertices without a manifold star become fixed); returns the margin of the plane
    // test of nearest_on_star.
    double build_stars(const std::vector<int>& vertices, std::vector<std::uint8_t>& fixed)
    {
        const int n = n_;
        star_offsets_.assign(static_cast<size_t>(n) + 1, 0);
        star_.clear();
        nearest_.assign(n, -1);
        double extent = 0;  // the largest coordinate magnitude of the stars
        for (int i = 0; i < n; ++i) {
            const int v = vertices[i];
            const int b = g_.rings.offsets[v], e = g_.rings.offsets[v + 1];
            if (g_.rings.kind[v] == VertexRings::Irregular || b == e) fixed[i] = 1;
            if (!fixed[i])
                for (int j = b; j < e; ++j) {
                    const int f = g_.rings.ring_face[j];
                    if (f < 0) continue;
                    star_.push_back(triangle(f));
                    for (const P3& x : {star_.back().a, star_.back().b, star_.back().c})
                        extent = std::max({extent, std::fabs(x.x), std::fabs(x.y), std::fabs(x.z)});
                }
            star_offsets_[i + 1] = static_cast<int>(star_.size());
        }
        // Rounding errors of the distances are a few units in the last place of the coordinates
        // (times the conditioning of the normal for the plane distance; the targets are affine
        // combinations of points of the stars with weights of magnitude at most 12/8), so this
        // margin exceeds them by orders of magnitude.
        return 1e-12 * extent;
    }

    // Mesh face f with what the projection needs of it.
    Triangle triangle(int f) const
    {
        Triangle t;
        t.a = at(V_, F_[3 * f]);
        t.b = at(V_, F_[3 * f + 1]);
        t.c = at(V_, F_[3 * f + 2]);
        t.ab = t.b - t.a;
        t.ac = t.c - t.a;
        const P3 c = cross(t.ab, t.ac);
        const double area2 = norm(c);
        t.n = (1 / area2) * c;  // NaN for a degenerate triangle: never skipped
        // The normal's direction is as accurate as the cross product is well conditioned: its
        // rounding error, relative to |c|, grows as |ab| |ac| / |c|.
        t.slack = 1 + std::sqrt(dot(t.ab, t.ab) * dot(t.ac, t.ac)) / area2;
        return t;
    }

    // Point j of the curve (|j - i| <= 2 < n for the point i being updated): whether it exists,
    // its index, when it last moved.
    bool has(int j) const { return closed_ || (j >= 0 && j < n_); }
    int idx(int j) const { return j < 0 ? j + n_ : j >= n_ ? j - n_ : j; }
    long changed(int j) const { return has(j) ? changed_[idx(j)] : 0; }

    // The minimiser of I over p_i with the other points fixed (false when no term contains p_i):
    // every term containing p_i is c p_i + r; the sum of their squares is minimal at -B/A.
    bool minimiser(const std::vector<P3>& p, int i, P3& target) const
    {
        auto P = [&](int j) -> const P3& { return p[idx(j)]; };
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
        if (A <= 0) return false;
        target = (-1.0 / A) * B;
        return true;
    }

    // The nearest point to `target` of the star of point i's skeleton vertex (`current` when the
    // star is empty): the first triangle in ring order at the smallest distance. The triangle
    // that was nearest last time is tried first; a triangle whose plane is farther than the
    // nearest point so far is skipped (its own nearest point is farther still), with a margin far
    // above rounding, so that the result is the one of trying every triangle in ring order.
    P3 nearest_on_star(int i, P3 target, P3 current, double margin)
    {
        const int t0 = star_offsets_[i], t1 = star_offsets_[i + 1];
        P3 best = current;
        double best_d = std::numeric_limits<double>::infinity(), bound = best_d;
        int best_t = -1;
        const int hint = nearest_[i];
        for (int j = hint >= 0 ? t0 - 1 : t0; j < t1; ++j) {  // j = t0 - 1: the hint
            const int t = j < t0 ? hint : j;
            if (j >= t0 && t == hint) continue;
            const Triangle& tr = star_[t];
            const P3 ap = target - tr.a;
            const double h = std::fabs(dot(tr.n, ap)) - margin * tr.slack;
            if (h > 0 && h * h > bound) continue;
            const P3 q = closest_on_triangle(target, tr.a, tr.b, tr.c, tr.ab, tr.ac, ap);
            const P3 d = q - target;
            const double dd = dot(d, d);
            if (dd < best_d || (dd == best_d && t < best_t)) {
                best_d = dd;
                best = q;
                best_t = t;
                bound = dd * (1 + 1e-8);
            }
        }
        nearest_[i] = best_t;
        return best;
    }

    const std::vector<double>& V_;
    const std::vector<int>& F_;
    const RegionMesh& g_;
    int n_ = 0;            // the points of the curve being smoothed
    bool closed_ = false;  // whether it is closed
    std::vector<int> star_offsets_;
    std::vector<Triangle> star_;
    std::vector<int> nearest_;             // per point: the star triangle nearest at its last update, -1 none
    std::vector<long> changed_, updated_;  // per point: when it last moved, when it was last updated
};

// The skeleton of the regions (see the header): the vertices that the peeling and the spur pruning
// leave alive, and the last trace of them (its branches and junction clusters, with their centres).
class Skeleton
{
public:
    Skeleton(const RegionMesh& g, const std::vector<double>& k, const std::vector<double>& u1)
        : alive(g.size(), 1), tracer(g, alive), g_(g), k_(k), u1_(u1), peeler_(g, k, alive)
    {
    }
    Skeleton(const Skeleton&) = delete;  // the tracer and the peeler refer to `alive`
    Skeleton& operator=(const Skeleton&) = delete;

    std::vector<std::uint8_t> alive;  // per local vertex: 1 on the skeleton
    Tracer tracer;
    Centres centres;

    // The first peeling (Peeler::peel).
    void peel(const std::vector<std::vector<int>>& closed_components) { peeler_.peel(closed_components); }

    // Traces the skeleton and removes its short spurs in rounds: after a round that removed some,
    // the peeling resumes around them and the skeleton is traced again, until a round removes
    // none (no round with min_spur_length and spur_width_factor 0). Counts the spurs and the
    // rounds in `out`.
    void trace_and_prune(const FeatureCurveOptions& o, double L, FeatureCurves& out)
    {
        std::vector<int> verts;
        for (int v = 0; v < g_.size(); ++v)
            if (alive[v]) verts.push_back(v);
        const double twig = o.min_curve_length * L;
        for (;;) {
            tracer.trace(verts);
            if (o.min_spur_length <= 0 && o.spur_width_factor <= 0) {
                tracer.absorb_short_links(twig);
                break;
            }
            prune(o.spur_width_factor, o.min_spur_length * L, twig, out);
            // Once no spur goes, the junctions joined by short links merge (absorb_short_links),
            // and the twigs of the merged junctions go too; the next round traces the skeleton
            // afresh.
            if (removed_.empty() && (!tracer.absorb_short_links(twig) || prune(0, 0, twig, out) == 0)) break;
            ++out.pruning_rounds;
            for (int v : removed_) peeler_.offer_neighbours(v);
            peeler_.run();
            verts.erase(std::remove_if(verts.begin(), verts.end(), [&](int v) { return !alive[v]; }), verts.end());
        }
    }

private:
    // One pass of prune_at over the clusters of the current trace; returns how many spurs went.
    int prune(double width_factor, double limit, double twig_limit, FeatureCurves& out)
    {
        centres.compute(tracer, g_, k_);
        tracer.attachments(att_offsets_, att_);
        removed_.clear();
        int pruned = 0;
        for (int c = 0; c < tracer.clusters(); ++c) pruned += prune_at(c, width_factor, limit, twig_limit);
        out.pruned_spurs += pruned;
        return pruned;
    }

    // A spur's length runs from its junction point (the cluster centre) to its end point, as its
    // curve will.
    double spur_length(const Branch& b) const { return b.length + centres.depth[b.path.front()]; }

    // The length of a branch as its junctions see it: a spur's spur_length, another branch's path.
    double attached_length(const Branch& b) const { return b.spur() ? spur_length(b) : b.length; }

    // How far a spur sticks out of the region's width: its length minus width_factor times the
    // part of it that lies within the inscribed disc at its junction, u1(junction) - u1(end point).
    double protrusion(const Branch& b, double width_factor) const
    {
        const double inside = u1_[centres.centre[b.cluster[0]]] - u1_[b.path.back()];
        return spur_length(b) - width_factor * std::max(0.0, inside);
    }

    // Removes the spurs at cluster c that stick out by less than `limit`, and the twigs: where at
    // least two other branches of at least `twig_limit` meet, the spurs that stick out by less
    // than `twig_limit` (their vertices but the first, which is in the cluster, go to removed_).
    // When every branch of the cluster is such a spur (the component is this star), its two
    // longest stay. Returns how many went.
    int prune_at(int c, double width_factor, double limit, double twig_limit)
    {
        shorts_.clear();
        const int total = att_offsets_[c + 1] - att_offsets_[c];
        int long_branches = 0;  // attachments of branches of at least twig_limit
        for (int a = att_offsets_[c]; a < att_offsets_[c + 1]; ++a)
            long_branches += attached_length(tracer.branches[att_[a].first]) >= twig_limit;
        for (int a = att_offsets_[c]; a < att_offsets_[c + 1]; ++a) {
            const Branch& b = tracer.branches[att_[a].first];
            if (!b.spur()) continue;
            const double out_by = protrusion(b, width_factor);
            const bool twig =
                twig_limit > 0 && out_by < twig_limit && long_branches - (attached_length(b) >= twig_limit) >= 2;
            if (out_by < limit || twig) shorts_.push_back(att_[a].first);
        }
        if (shorts_.empty()) return 0;
        size_t keep = 0;
        if (total - static_cast<int>(shorts_.size()) < 1) {
            keep = std::min<size_t>(2, shorts_.size());
            std::sort(shorts_.begin(), shorts_.end(), [&](int x, int y) {
                const Branch &bx = tracer.branches[x], &by = tracer.branches[y];
                if (spur_length(bx) != spur_length(by)) return spur_length(bx) > spur_length(by);
                return bx.path.back() < by.path.back();
            });
        }
        for (size_t s = keep; s < shorts_.size(); ++s) {
            const Branch& b = tracer.branches[shorts_[s]];
            for (size_t i = 1; i < b.path.size(); ++i) {
                alive[b.path[i]] = 0;
                removed_.push_back(b.path[i]);
            }
        }
        return static_cast<int>(shorts_.size() - keep);
    }

    const RegionMesh& g_;
    const std::vector<double>& k_;
    const std::vector<double>& u1_;
    Peeler peeler_;
    std::vector<int> att_offsets_;  // the attachments of each cluster (Tracer::attachments)
    std::vector<std::pair<int, int>> att_;
    std::vector<int> removed_;  // the vertices removed in the current round
    std::vector<int> shorts_;   // prune_at
};

// A curve before the numbering.
struct RawCurve {
    FeatureCurve curve;         // vertices: local indices until the numbering
    int cluster[2] = {-1, -1};  // the junction clusters at its first and last point, -1: none
    double length = 0;          // smoothed
};

// A canonical start and direction for a curve through the local vertices `seq`, independent of the
// vertex numbering (the smoothing sweeps follow it): a junction before an end point, else the end
// (junction centre) of larger k; a loop without junction starts at its vertex of largest k; a loop
// goes towards its neighbour of larger k. Ties: smaller vertex index. `cl` are the clusters at
// the two ends, swapped when the curve is reversed.
void orient(std::vector<int>& seq, bool closed, int* cl, const std::vector<double>& k)
{
    auto above = [&](int a, int b) { return k[a] > k[b] || (k[a] == k[b] && a < b); };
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
}

// The curve of a branch: its path, extended through the cluster at each end to the cluster's
// centre, oriented. `chain` is scratch.
RawCurve branch_curve(const Branch& b, const Centres& centres, const RegionMesh& g, const std::vector<double>& k,
                      std::vector<int>& chain)
{
    const std::vector<int>& centre = centres.centre;
    const std::vector<int>& parent = centres.parent;
    RawCurve r;
    r.cluster[0] = b.cluster[0];
    r.cluster[1] = b.cluster[1] >= 0 ? b.cluster[1] : -1;
    FeatureCurve& c = r.curve;
    c.region = g.region[b.path.front()];
    std::vector<int>& seq = c.vertices;
    if (b.cluster[0] >= 0) {  // centre -> path.front() through the cluster
        chain.clear();
        for (int v = b.path.front(); v != centre[b.cluster[0]]; v = parent[v]) chain.push_back(parent[v]);
        seq.assign(chain.rbegin(), chain.rend());
    }
    seq.insert(seq.end(), b.path.begin(), b.path.end());
    if (b.cluster[1] >= 0)  // path.back() -> centre through the cluster
        for (int v = b.path.back(); v != centre[b.cluster[1]]; v = parent[v]) seq.push_back(parent[v]);
    c.closed = b.loop;
    if (b.cluster[0] >= 0 && b.cluster[0] == b.cluster[1]) {  // a loop through a junction
        seq.pop_back();
        c.closed = true;
    }
    orient(seq, c.closed, r.cluster, k);
    return r;
}

// The curves of the skeleton's trace (its centres computed): one per branch, then a one-point
// curve at the centre of each clump with no branch.
std::vector<RawCurve> skeleton_curves(const Skeleton& s, const RegionMesh& g, const std::vector<double>& k)
{
    const int nc = s.tracer.clusters();
    std::vector<RawCurve> raw;
    std::vector<int> branch_count(nc, 0);
    std::vector<int> chain;
    for (const Branch& b : s.tracer.branches) {
        raw.push_back(branch_curve(b, s.centres, g, k, chain));
        for (int side = 0; side < 2; ++side)
            if (b.cluster[side] >= 0) ++branch_count[b.cluster[side]];
    }
    for (int c = 0; c < nc; ++c)
        if (branch_count[c] == 0) {
            RawCurve r;
            r.curve.region = g.region[s.centres.centre[c]];
            r.curve.vertices.push_back(s.centres.centre[c]);
            raw.push_back(std::move(r));
        }
    return raw;
}

// Extends each open end of a curve that is an end point (not a junction) through its region,
// straight on, to the region's boundary: the peeling eats a band's tip back to about the band's
// half-width, so without this a ridge stops that far short of the end of its crease. The ray
// starts at the centroid of the curve's last kBack + 1 vertices, along their chord (a staircase
// skeleton's end alternates between two directions: a short chord points off the band); each step goes forward (at most
// kMaxTurn off the ray's direction) to the neighbour in the region, not on the skeleton, nearest the ray (ties: larger
// k, then smaller index) and without another skeleton neighbour, until none is left or the extension passes kReach u1 +
// L of the end point (about the distance to the tip). The extension then ends at its last vertex within L / 2 of the
// ray. Only the ends of bands grow: a curve no longer than kMinAspect times the end's u1 (a round region's) keeps its
// end. The new vertices join the skeleton.
void extend_open_ends(const RegionMesh& g, const std::vector<double>& u1, const std::vector<double>& k, double L,
                      std::vector<std::uint8_t>& alive, std::vector<RawCurve>& raw)
{
    constexpr int kBack = 8;
    constexpr double kReach = 1.5, kMinAspect = 3.0;
    const double min_cos = 0.5;  // kMaxTurn: 60 degrees
    // w has a skeleton neighbour other than u: a step there would make a triangle or touch
    // another curve (the skeleton stays one vertex wide)
    auto touches_skeleton = [&](int w, int u) {
        for (int j = g.adjacency.offsets[w]; j < g.adjacency.offsets[w + 1]; ++j)
            if (g.adjacency.adj[j] != u && alive[g.adjacency.adj[j]]) return true;
        return false;
    };
    std::vector<int> tail;
    for (RawCurve& r : raw) {
        std::vector<int>& seq = r.curve.vertices;
        if (r.curve.closed || seq.size() < 2) continue;
        double length = 0;  // along the skeleton vertices, before either end grows
        for (size_t i = 1; i < seq.size(); ++i) length += norm(g.pos[seq[i]] - g.pos[seq[i - 1]]);
        for (int side = 0; side < 2; ++side) {
            // Only a band's end: its curve is longer than kMinAspect times the end's u1 (the
            // half-width there); the end of a curve in a round region (its centre) stays.
            const int end = side == 0 ? seq.front() : seq.back();
            if (r.cluster[side] >= 0 || length < kMinAspect * u1[end]) continue;
            if (side == 0) std::reverse(seq.begin(), seq.end());  // extend at the back
            const int n = static_cast<int>(seq.size()), first = std::max(0, n - 1 - kBack);
            int u = seq.back();
            P3 c{0, 0, 0};
            for (int i = first; i < n; ++i) c = c + g.pos[seq[i]];
            c = (1.0 / (n - first)) * c;
            P3 d = g.pos[u] - g.pos[seq[first]];
            const double budget = kReach * u1[u] + L, dl = norm(d);
            if (dl > 0) d = (1.0 / dl) * d;
            auto off = [&](int w) {  // distance of vertex w from the ray
                const P3 a = g.pos[w] - c;
                return norm(a - dot(a, d) * d);
            };
            double walked = 0;
            tail.clear();
            while (dl > 0) {
                int best = -1;
                double best_off = 0;
                for (int j = g.adjacency.offsets[u]; j < g.adjacency.offsets[u + 1]; ++j) {
                    const int w = g.adjacency.adj[j];
                    const P3 step = g.pos[w] - g.pos[u];
                    const double sl = norm(step);
                    if (alive[w] || !(sl > 0) || dot(step, d) < min_cos * sl || touches_skeleton(w, u)) continue;
                    const double o = off(w);
                    const bool better = best < 0 || o < best_off ||
                                        (o == best_off && (k[w] > k[best] || (k[w] == k[best] && w < best)));
                    if (better) {
                        best = w;
                        best_off = o;
                    }
                }
                if (best < 0) break;
                walked += norm(g.pos[best] - g.pos[u]);
                if (walked > budget) break;
                alive[best] = 1;  // not taken again while this end walks
                tail.push_back(best);
                u = best;
            }
            size_t keep = tail.size();
            while (keep > 0 && off(tail[keep - 1]) > 0.5 * L) --keep;
            for (size_t i = keep; i < tail.size(); ++i) alive[tail[i]] = 0;
            seq.insert(seq.end(), tail.begin(), tail.begin() + keep);
            if (side == 0) std::reverse(seq.begin(), seq.end());
        }
    }
}

// Whether the mesh edge (a, b) is a sharp crease (kSharpEdgeAngle, kSharpEdgeContrast): its
// hinge angle at least kSharpEdgeAngle and kSharpEdgeContrast times that of every other edge of
// its two faces. False for a border edge or an edge not in `topo`.
class SharpEdges
{
public:
    SharpEdges(const std::vector<double>& V, const std::vector<int>& F, const EdgeTopology& topo)
        : V_(V), F_(F), topo_(topo)
    {
    }

    bool sharp(int a, int b) const
    {
        const int e = topo_.find_edge(a, b);
        if (!interior(e)) return false;
        const double angle = hinge(e);
        if (angle < kSharpEdgeAngle) return false;
        for (const int f : {topo_.edge_faces[2 * e], topo_.edge_faces[2 * e + 1]})
            for (int k = 0; k < 3; ++k) {
                const int x = F_[3 * f + k], y = F_[3 * f + (k + 1) % 3];
                if ((x == a && y == b) || (x == b && y == a)) continue;
                const int other = topo_.find_edge(x, y);
                if (interior(other) && kSharpEdgeContrast * hinge(other) > angle) return false;
            }
        return true;
    }

private:
    // (edge_face_count may have been released: the all-stages filter frees it before stage 2.)
    bool interior(int e) const { return e >= 0 && topo_.edge_faces[2 * e] >= 0 && topo_.edge_faces[2 * e + 1] >= 0; }
    // The unsigned angle between the normals of the two faces of interior edge e.
    double hinge(int e) const
    {
        const P3 n0 = normal(topo_.edge_faces[2 * e]), n1 = normal(topo_.edge_faces[2 * e + 1]);
        return std::atan2(norm(cross(n0, n1)), dot(n0, n1));
    }
    P3 normal(int f) const
    {
        const P3 a = at(V_, F_[3 * f]);
        return cross(at(V_, F_[3 * f + 1]) - a, at(V_, F_[3 * f + 2]) - a);
    }

    const std::vector<double>& V_;
    const std::vector<int>& F_;
    const EdgeTopology& topo_;
};

// Smooths each curve from its skeleton vertices (CurveSmoother) and sets its points and smoothed
// length. End points, the first point of a loop through a junction and the points between two
// sharp crease edges of the curve (SharpEdges) stay put.
void smooth_curves(const std::vector<double>& V, const std::vector<int>& F, const EdgeTopology& topo,
                   const RegionMesh& g, int iterations, double tolerance, std::vector<RawCurve>& raw)
{
    std::vector<P3> pts;
    std::vector<std::uint8_t> fixed, sharp;
    CurveSmoother smoother(V, F, g);
    const SharpEdges edges(V, F, topo);
    for (RawCurve& r : raw) {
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
        // sharp[i]: the curve's edge from point i to point i + 1 (to point 0 after the last of a loop).
        const int links = c.closed ? n : n - 1;
        sharp.assign(n, 0);
        for (int i = 0; i < links && n > 1; ++i)
            sharp[i] = edges.sharp(g.global[c.vertices[i]], g.global[c.vertices[(i + 1) % n]]);
        for (int i = 0; i < n; ++i) {
            const int before = i > 0 ? i - 1 : (c.closed ? n - 1 : -1);
            if (before >= 0 && i < links && sharp[before] && sharp[i]) fixed[i] = 1;
        }
        smoother.run(pts, c.vertices, fixed, c.closed, iterations, tolerance);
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
}

// Numbers the curves by region, then by decreasing length, and the junctions in the order in which
// the curves reach them, and moves them into `out` with their vertices as mesh indices; sets the
// curve id of every skeleton vertex (the vertices of a cluster: the smallest id meeting there),
// the skeleton, the number of junctions and the total length.
void number_curves(const RegionMesh& g, const Skeleton& s, std::vector<RawCurve>& raw, FeatureCurves& out)
{
    const int nc = s.tracer.clusters();
    std::vector<int> order(raw.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        if (raw[a].curve.region != raw[b].curve.region) return raw[a].curve.region < raw[b].curve.region;
        return raw[a].length > raw[b].length;
    });
    std::vector<int> junction_id(nc, -1), cluster_curve(nc, -1);
    for (int id = 0; id < static_cast<int>(order.size()); ++id) {
        RawCurve& r = raw[order[id]];
        for (int side = 0; side < 2; ++side) {
            const int c = r.cluster[side];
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
            if (s.tracer.cluster_of[v] >= 0 && s.alive[v]) cluster_curve[s.tracer.cluster_of[v]] = id;
        }
        for (int& v : r.curve.vertices) v = g.global[v];
        out.total_length += r.length;
    }
    for (int c = 0; c < nc; ++c)
        for (int i = s.tracer.cluster_offsets[c]; i < s.tracer.cluster_offsets[c + 1]; ++i)
            out.curve[g.global[s.tracer.cluster_members[i]]] = cluster_curve[c];
    out.curves.reserve(raw.size());
    for (int id : order) out.curves.push_back(std::move(raw[id].curve));
    for (int v = 0; v < g.size(); ++v) out.skeleton[g.global[v]] = s.alive[v];
}

// Throws InputError for arrays of the wrong sizes, faces out of range or a topology of another mesh.
void check_curve_inputs(const std::vector<double>& V, const std::vector<int>& F, const EdgeTopology& topo,
                        const std::vector<int>& region, const std::vector<double>& u0)
{
    if (V.size() % 3 != 0 || F.size() % 3 != 0)
        throw InputError("V and F must hold 3 numbers per vertex and per face.");
    const int nv = static_cast<int>(V.size() / 3);
    if (static_cast<int>(topo.vertex_edge_start.size()) != nv + 1)
        throw InputError("The edge topology does not belong to this mesh.");
    for (int x : F)
        if (x < 0 || x >= nv) throw InputError("A face references a vertex out of range.");
    if (static_cast<int>(region.size()) != nv) throw InputError("There must be one region label per vertex.");
    if (static_cast<int>(u0.size()) != nv) throw InputError("There must be one feature weight per vertex.");
}

// The region vertices in a compact numbering (RegionMesh): local[v] for a mesh vertex v (-1
// outside the regions) and its inverse `global`. Throws InputError for a label out of range or a
// non-finite weight in a region. Returns the number of regions (the largest label + 1).
int number_region_vertices(const std::vector<int>& region, const std::vector<double>& u0, std::vector<int>& local,
                           std::vector<int>& global)
{
    const int nv = static_cast<int>(region.size());
    int regions = 0;
    local.assign(nv, -1);
    global.clear();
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
    return regions;
}

// The components of the regions that have no boundary (u1 = +infinity after the fast marching):
// their u1 becomes 0 and their vertices are returned, for the peeling to punch.
std::vector<std::vector<int>> unbounded_components(const RegionMesh& g, std::vector<double>& u1)
{
    std::vector<std::vector<int>> closed_components;
    std::vector<int> stack;
    for (int s = 0; s < g.size(); ++s) {
        if (std::isfinite(u1[s])) continue;
        closed_components.emplace_back();
        u1[s] = 0;
        stack.push_back(s);
        while (!stack.empty()) {
            const int v = stack.back();
            stack.pop_back();
            closed_components.back().push_back(v);
            for (int j = g.adjacency.offsets[v]; j < g.adjacency.offsets[v + 1]; ++j) {
                const int w = g.adjacency.adj[j];
                if (!std::isfinite(u1[w])) {
                    u1[w] = 0;
                    stack.push_back(w);
                }
            }
        }
    }
    return closed_components;
}

// The skeleton weight k of Eq. 20 at each local vertex: omega u0n + (1 - omega) u1n, with u0 and u1
// mapped affinely to [0, 1] over the vertices of each region (a constant gives 0).
std::vector<double> skeleton_weights(const RegionMesh& g, const std::vector<double>& u0, const std::vector<double>& u1,
                                     int regions, double omega)
{
    const int m = g.size();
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
        k[v] = omega * a + (1 - omega) * b;
    }
    return k;
}

// The area of each region, the sum of its vertices' areas `area` (for the aspect rule of
// drop_short_curves).
std::vector<double> region_areas(const std::vector<double>& area, const RegionMesh& g, int regions)
{
    std::vector<double> region_area(regions, 0.0);
    for (int v = 0; v < g.size(); ++v) region_area[g.region[v]] += area[g.global[v]];
    return region_area;
}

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
                                     const FeatureCurveOptions& o, const Progress& progress,
                                     const std::vector<double>* vertex_area, double mean_edge)
{
    check_feature_curve_options(o);
    check_curve_inputs(V, F, topo, region, u0);
    check_vertex_area(vertex_area, V.size() / 3);
    const int nv = static_cast<int>(V.size() / 3);
    std::vector<int> local, global;
    const int regions = number_region_vertices(region, u0, local, global);
    FeatureCurves out;
    out.skeleton.assign(nv, 0);
    out.curve.assign(nv, -1);
    out.skeleton_weight.assign(nv, 0.0);
    if (regions == 0) return out;

    report(progress, 2, "Feature curves: topology");
    double L = mean_edge > 0 ? mean_edge : mean_edge_length(V, topo);
    if (!(L > 0)) L = 1;
    const RegionMesh g = RegionMeshBuilder(V, F, region, local).build(std::move(global));

    report(progress, 10, "Feature curves: distance to the region boundaries");
    std::vector<double> u1 = fast_marching(g.pos, g.adjacency, g.rings, g.seed);  // u1 before normalisation
    const std::vector<std::vector<int>> closed_components = unbounded_components(g, u1);
    const std::vector<double> k = skeleton_weights(g, u0, u1, regions, o.omega);
    for (int v = 0; v < g.size(); ++v) out.skeleton_weight[g.global[v]] = k[v];

    report(progress, 30, "Feature curves: peeling the regions");
    Skeleton skeleton(g, k, u1);
    skeleton.peel(closed_components);

    report(progress, 60, "Feature curves: tracing and pruning");
    skeleton.trace_and_prune(o, L, out);

    report(progress, 75, "Feature curves: building the curves");
    skeleton.centres.compute(skeleton.tracer, g, k);
    std::vector<RawCurve> raw = skeleton_curves(skeleton, g, k);
    if (o.extend_curve_ends) extend_open_ends(g, u1, k, L, skeleton.alive, raw);

    report(progress, 85, "Feature curves: smoothing");
    smooth_curves(V, F, topo, g, o.smoothing_iterations, 1e-4 * L, raw);  // stop when no point moves 1e-4 edge lengths

    report(progress, 95, "Feature curves: numbering");
    number_curves(g, skeleton, raw, out);
    const std::vector<double> own_area = vertex_area ? std::vector<double>{} : vertex_areas(V, F);
    drop_short_curves(out, o.min_curve_length * L, region_areas(vertex_area ? *vertex_area : own_area, g, regions),
                      o.min_curve_aspect);
    report(progress, 100, "Feature curves: done");
    return out;
}

namespace {

// The compactness rule of drop_short_curves: a tree of curves whose points' diameter D has
// D^2 < kCompact x aspect x A (1.6 A at the default aspect 2.5) lies in a compact region and goes.
// A disc has D^2 = 1.27 A whatever its skeleton; on noisy scans the skeleton of a bump's top
// wanders between the lobes of its ragged border (a star of arms whose longest path was twice
// the region's diameter, which e l counts), while D stays the region's size (the noisy bumps of
// benchmarks/robustness.py had D^2 / A of 1.16-1.39). A band of length l and width w has D^2 / A
// = l / w, which the e l rule judges already; a band bent into a semicircle of radius R keeps
// its curve from R = 1.26 w, a three-quarter ring from R = 1.9 w. Loops are never compact (a
// ring around an eye socket is drawn).
constexpr double kCompact = 1.0;

// The groups of curves joined at junctions (union-find over the junction ids) with, per group, its
// length, the largest area of its regions and its bounding box (whose diagonal is its extent).
struct CurveGroups {
    std::vector<int> parent;                 // union-find forest over the curves
    std::vector<double> length;              // per curve: its length
    std::vector<double> group, area;         // per group root: total length, largest region area
    std::vector<double> span;                // per group root: its longest path if a tree, else group
    std::vector<std::uint8_t> tree;          // per group root: whether it is a tree of 2 curves or more
    std::vector<double> diameter2;           // per group root: squared diameter of its points, or
                                             // +infinity where it cannot make the group compact
    std::vector<std::array<double, 6>> box;  // per group root: min x, y, z, max x, y, z

    // The groups of out's curves, with region_area the area of each region.
    CurveGroups(const FeatureCurves& out, const std::vector<double>& region_area, double aspect)
    {
        const int nc = static_cast<int>(out.curves.size());
        parent.resize(nc);
        std::iota(parent.begin(), parent.end(), 0);
        length.assign(nc, 0.0);
        std::vector<int> first_at(out.junctions, -1);
        for (int c = 0; c < nc; ++c) {
            const FeatureCurve& fc = out.curves[c];
            length[c] = curve_length(fc);
            for (int j : {fc.start_junction, fc.end_junction}) {
                if (j < 0) continue;
                if (first_at[j] < 0)
                    first_at[j] = c;
                else
                    parent[find(c)] = find(first_at[j]);
            }
        }
        group.assign(nc, 0.0);
        area.assign(nc, 0.0);
        box.assign(nc, {1e300, 1e300, 1e300, -1e300, -1e300, -1e300});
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
        longest_paths(out);
        diameters(out, aspect);
    }

    // diameter2 of the trees that the compactness rule of `dropped` may drop: the largest
    // distance between two of a group's points (all pairs, of at most kSamples points spread
    // along its curves: a sparser sample moves it by a fraction of the point spacing). The box
    // diagonal e is at most sqrt(3) times the diameter, so a group with e^2 >= 3 kCompact x
    // aspect x A is not compact and keeps +infinity without the pairs.
    void diameters(const FeatureCurves& out, double aspect)
    {
        constexpr size_t kSamples = 2048;
        const int nc = static_cast<int>(out.curves.size());
        diameter2.assign(nc, std::numeric_limits<double>::infinity());
        std::vector<std::vector<int>> members(nc);
        for (int c = 0; c < nc; ++c) members[find(c)].push_back(c);
        std::vector<double> p;
        for (int g = 0; g < nc; ++g) {
            if (members[g].empty() || !tree[g] || !(extent2(g) < 3 * kCompact * aspect * area[g])) continue;
            size_t points = 0;
            for (int c : members[g]) points += out.curves[c].points.size() / 3;
            const size_t stride = (points + kSamples - 1) / kSamples;
            p.clear();
            size_t i = 0;
            for (int c : members[g])
                for (size_t q = 0; q + 2 < out.curves[c].points.size(); q += 3, ++i)
                    if (i % stride == 0)
                        p.insert(p.end(), out.curves[c].points.begin() + q, out.curves[c].points.begin() + q + 3);
            double d2 = 0;
            for (size_t a = 0; a < p.size(); a += 3)
                for (size_t b = a + 3; b < p.size(); b += 3) {
                    const double dx = p[a] - p[b], dy = p[a + 1] - p[b + 1], dz = p[a + 2] - p[b + 2];
                    d2 = std::max(d2, dx * dx + dy * dy + dz * dz);
                }
            diameter2[g] = d2;
        }
    }

    // The squared diagonal of group root g's bounding box (0 without points).
    double extent2(int g) const
    {
        const double dx = box[g][3] - box[g][0], dy = box[g][4] - box[g][1], dz = box[g][5] - box[g][2];
        return box[g][3] >= box[g][0] ? dx * dx + dy * dy + dz * dz : 0.0;
    }

    // span: for a group whose curves form a tree (its junctions and free ends the nodes, its
    // curves the edges), the length of its longest path, found by two passes from a node to the
    // farthest one; for a group with a loop, its total length.
    void longest_paths(const FeatureCurves& out)
    {
        const int nc = static_cast<int>(out.curves.size()), nj = out.junctions;
        auto node = [&](int c, int side) {
            const int j = side == 0 ? out.curves[c].start_junction : out.curves[c].end_junction;
            return j >= 0 ? j : nj + 2 * c + side;
        };
        std::vector<std::vector<std::pair<int, double>>> adj(nj + 2 * static_cast<size_t>(nc));
        std::vector<int> edges(nc, 0), nodes(nc, 0), seen_junction(nj, -1);
        for (int c = 0; c < nc; ++c) {
            const int g = find(c);
            ++edges[g];
            const bool loop = out.curves[c].closed && out.curves[c].start_junction < 0;
            for (int side = 0; side < (loop ? 1 : 2); ++side) {
                const int j = side == 0 ? out.curves[c].start_junction : out.curves[c].end_junction;
                if (j < 0 || seen_junction[j] < 0) ++nodes[g];
                if (j >= 0) seen_junction[j] = c;
            }
            if (loop) continue;
            adj[node(c, 0)].push_back({node(c, 1), length[c]});
            adj[node(c, 1)].push_back({node(c, 0), length[c]});
        }
        span = group;
        tree.assign(nc, 0);
        std::vector<double> dist(adj.size(), -1.0);
        std::vector<int> stack;
        auto farthest = [&](int from, double& best) {  // over the tree of `from`
            int far = from;
            best = 0;
            dist[from] = 0;
            stack.assign(1, from);
            std::vector<int> visited(1, from);
            while (!stack.empty()) {
                const int u = stack.back();
                stack.pop_back();
                if (dist[u] > best) best = dist[u], far = u;
                for (const auto& [w, l] : adj[u])
                    if (dist[w] < 0) {
                        dist[w] = dist[u] + l;
                        stack.push_back(w);
                        visited.push_back(w);
                    }
            }
            for (int v : visited) dist[v] = -1.0;
            return far;
        };
        for (int c = 0; c < nc; ++c) {
            const int g = find(c);
            if (g != c || nodes[g] != edges[g] + 1) continue;  // one pass per group, trees only
            double d = 0;
            farthest(farthest(node(c, 0), d), d);
            span[g] = d;
            tree[g] = edges[g] > 1;  // a single curve is judged by its length
        }
    }

    // The root of curve x's group (with path halving).
    int find(int x)
    {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    }

    // Whether the group of curve c is dropped: shorter than min_length, or e l < aspect A, l its
    // span (the longest path of a tree: a star of k arms in a round region counts as a diameter,
    // not as k radii), or a compact tree: D^2 < kCompact aspect A, D its diameter.
    bool dropped(int c, double min_length, double aspect)
    {
        const int g = find(c);
        return group[g] < min_length || std::sqrt(extent2(g)) * span[g] < aspect * area[g] ||
               diameter2[g] < kCompact * aspect * area[g];
    }

    // The length of the polyline of a curve's points (closed: with the closing segment).
    static double curve_length(const FeatureCurve& fc)
    {
        double length = 0;
        const size_t n = fc.points.size() / 3;
        for (size_t i = 0; i + 1 < n + (fc.closed && n > 2 ? 1 : 0); ++i) {
            const size_t j = (i + 1) % n;
            const P3 a{fc.points[3 * i], fc.points[3 * i + 1], fc.points[3 * i + 2]};
            const P3 b{fc.points[3 * j], fc.points[3 * j + 1], fc.points[3 * j + 2]};
            length += norm(b - a);
        }
        return length;
    }
};

}  // namespace

void drop_short_curves(FeatureCurves& out, double min_length, const std::vector<double>& region_area, double aspect)
{
    const int nc = static_cast<int>(out.curves.size());
    if (nc == 0 || !(min_length > 0 || aspect > 0)) return;
    CurveGroups groups(out, region_area, aspect);
    bool any = false;
    for (int c = 0; c < nc; ++c) any = any || groups.dropped(c, min_length, aspect);
    if (!any) return;
    // The kept curves and their junctions, renumbered in their order; the skeleton vertices of
    // the dropped ones leave the skeleton.
    std::vector<int> new_id(nc, -1), new_junction(out.junctions, -1);
    std::vector<FeatureCurve> kept;
    int junctions = 0;
    double total = 0;
    for (int c = 0; c < nc; ++c) {
        if (groups.dropped(c, min_length, aspect)) {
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
        total += groups.length[c];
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
