#include "mesh_topology.h"

#include <algorithm>

namespace featreg {

EdgeTopology build_edge_topology(int nv, const std::vector<int>& F)
{
    return build_edge_topology(nv, F, [](const EdgeRecord&) {});
}

int EdgeTopology::find_edge(int a, int b) const
{
    if (a > b) std::swap(a, b);
    for (int e = vertex_edge_start[a]; e < vertex_edge_start[a + 1]; ++e)
        if (edge_vertices[2 * e + 1] == b) return e;
    return -1;
}

std::vector<int> face_edge_table(const EdgeTopology& topo, const std::vector<int>& F)
{
    // From the (up to two) faces stored on each edge: O(edges). Faces beyond the second on a
    // non-manifold edge, which check_triangle_mesh refuses, fall back to find_edge.
    const size_t nh = F.size() - F.size() % 3;
    std::vector<int> fe(nh, -1);
    for (int e = 0; e < topo.num_edges(); ++e)
        for (int s = 0; s < 2; ++s) {
            const int f = topo.edge_faces[2 * e + s];
            if (f < 0) continue;
            const int a = topo.edge_vertices[2 * e], b = topo.edge_vertices[2 * e + 1];
            for (int k = 0; k < 3; ++k) {
                const int p = F[3 * f + k], q = F[3 * f + (k + 1) % 3];
                if ((p == a && q == b) || (p == b && q == a)) fe[3 * static_cast<size_t>(f) + k] = e;
            }
        }
    for (size_t h = 0; h < nh; ++h)
        if (fe[h] < 0) fe[h] = topo.find_edge(F[h], F[h - h % 3 + (h % 3 + 1) % 3]);
    return fe;
}

VertexAdjacency build_vertex_adjacency(int nv, const EdgeTopology& topo)
{
    return adjacency_from_edges(nv, topo.edge_vertices);
}

VertexAdjacency adjacency_from_edges(int nv, const std::vector<int>& edge_vertices)
{
    VertexAdjacency a;
    const size_t ne = edge_vertices.size() / 2;
    a.offsets.assign(static_cast<size_t>(nv) + 1, 0);
    for (size_t e = 0; e < ne; ++e) {
        ++a.offsets[edge_vertices[2 * e] + 1];
        ++a.offsets[edge_vertices[2 * e + 1] + 1];
    }
    for (int v = 0; v < nv; ++v) a.offsets[v + 1] += a.offsets[v];
    a.adj.resize(2 * ne);
    std::vector<int> fill(a.offsets.begin(), a.offsets.end() - 1);
    for (size_t e = 0; e < ne; ++e) {
        const int u = edge_vertices[2 * e], w = edge_vertices[2 * e + 1];
        a.adj[fill[u]++] = w;
        a.adj[fill[w]++] = u;
    }
    return a;
}

namespace {

// Orders the d links (a_i -> b_i, tagged tag_i) of one vertex's faces (v, a_i, b_i) into its ring,
// appended to `ring` and `ring_tag` (see VertexRings). `used` is scratch.
template <class A, class B, class Tag>
VertexRings::Kind order_ring(int d, A a, B b, Tag tag, std::vector<std::uint8_t>& used, std::vector<int>& ring,
                             std::vector<int>& ring_tag)
{
    if (d == 0) return VertexRings::Irregular;
    const size_t r0 = ring.size(), t0 = ring_tag.size();
    // Start at a link whose start is no link's end (a border fan), else anywhere.
    int s0 = 0, starts = 0;
    for (int i = 0; i < d; ++i) {
        bool is_end = false;
        for (int j = 0; j < d; ++j) is_end |= b(j) == a(i);
        if (!is_end) {
            s0 = i;
            ++starts;
        }
    }
    used.assign(d, 0);
    int cur = s0, count = 0;
    ring.push_back(a(cur));
    while (cur >= 0 && !used[cur]) {
        used[cur] = 1;
        ++count;
        ring.push_back(b(cur));
        ring_tag.push_back(tag(cur));
        int next = -1;
        for (int j = 0; j < d; ++j)
            if (!used[j] && a(j) == b(cur)) next = next < 0 ? j : -2;
        cur = next;
        if (cur == -2) break;
    }
    const bool closed = starts == 0 && count == d && ring[r0] == ring.back();
    const bool open = starts == 1 && count == d;
    if (closed) {
        ring.pop_back();
        return VertexRings::Closed;
    }
    if (open) {
        ring_tag.push_back(-1);
        return VertexRings::Open;
    }
    // Non-manifold vertex: keep the neighbours, in no particular order.
    ring.resize(r0);
    ring_tag.resize(t0);
    for (int j = 0; j < d; ++j) {
        ring.push_back(a(j));
        ring_tag.push_back(-1);
    }
    return VertexRings::Irregular;
}

}  // namespace

VertexRings build_vertex_rings(int nv, const std::vector<int>& F)
{
    const int nf = static_cast<int>(F.size() / 3);
    // Per vertex, the directed link edges a -> b of its faces (v, a, b).
    std::vector<int> start(static_cast<size_t>(nv) + 1, 0);
    for (int h = 0; h < 3 * nf; ++h) ++start[F[h] + 1];
    for (int v = 0; v < nv; ++v) start[v + 1] += start[v];
    struct Link {
        int a, b, face;
    };
    std::vector<Link> links(3 * static_cast<size_t>(nf));
    {
        std::vector<int> fill(start.begin(), start.end() - 1);
        for (int f = 0; f < nf; ++f)
            for (int k = 0; k < 3; ++k)
                links[fill[F[3 * f + k]]++] = {F[3 * f + (k + 1) % 3], F[3 * f + (k + 2) % 3], f};
    }
    VertexRings r;
    r.offsets.assign(static_cast<size_t>(nv) + 1, 0);
    r.kind.assign(nv, VertexRings::Irregular);
    r.ring.reserve(3 * static_cast<size_t>(nf) + 16);
    r.ring_face.reserve(3 * static_cast<size_t>(nf) + 16);
    std::vector<std::uint8_t> used;
    for (int v = 0; v < nv; ++v) {
        const Link* first = links.data() + start[v];
        r.kind[v] = order_ring(
            start[v + 1] - start[v], [&](int i) { return first[i].a; }, [&](int i) { return first[i].b; },
            [&](int i) { return first[i].face; }, used, r.ring, r.ring_face);
        r.offsets[v + 1] = static_cast<int>(r.ring.size());
    }
    return r;
}

VertexCorners vertex_corners(int nv, const std::vector<int>& F)
{
    VertexCorners c;
    const size_t nh = F.size() - F.size() % 3;
    c.start.assign(static_cast<size_t>(nv) + 1, 0);
    for (size_t h = 0; h < nh; ++h) ++c.start[F[h] + 1];
    for (int v = 0; v < nv; ++v) c.start[v + 1] += c.start[v];
    c.corners.resize(nh);
    std::vector<int> fill(c.start.begin(), c.start.end() - 1);
    for (size_t h = 0; h < nh; ++h) c.corners[fill[F[h]]++] = static_cast<int>(h);
    return c;
}

VertexRingCache::VertexRingCache(const VertexCorners& corners, const std::vector<int>& F)
    : F_(F), c_(&corners), first_(corners.start.empty() ? 0 : corners.start.size() - 1, -1)
{
}

VertexRingCache::VertexRingCache(const VertexAdjacency& adjacency, const EdgeTopology& topo, const std::vector<int>& F)
    : F_(F), adj_(&adjacency), topo_(&topo), first_(adjacency.offsets.empty() ? 0 : adjacency.offsets.size() - 1, -1)
{
}

const int* VertexRingCache::corners(int v, int& d)
{
    if (c_) {
        d = c_->start[v + 1] - c_->start[v];
        return c_->corners.data() + c_->start[v];
    }
    // Each face of v lies on two of its edges (at most two faces per edge): the faces of its
    // edges, each once, by increasing face, with v's corner in each.
    // v's edges to larger vertices are its own range of the topology; those to smaller ones are
    // found in theirs.
    corners_of_.clear();
    auto faces_of = [&](int e) {
        for (int s = 0; e >= 0 && s < 2; ++s)
            if (topo_->edge_faces[2 * e + s] >= 0) corners_of_.push_back(topo_->edge_faces[2 * e + s]);
    };
    for (int e = topo_->vertex_edge_start[v]; e < topo_->vertex_edge_start[v + 1]; ++e) faces_of(e);
    for (int k = adj_->offsets[v]; k < adj_->offsets[v + 1]; ++k)
        if (adj_->adj[k] < v) faces_of(topo_->find_edge(adj_->adj[k], v));
    std::sort(corners_of_.begin(), corners_of_.end());
    corners_of_.erase(std::unique(corners_of_.begin(), corners_of_.end()), corners_of_.end());
    for (int& f : corners_of_) f = 3 * f + (F_[3 * f] == v ? 0 : F_[3 * f + 1] == v ? 1 : 2);
    d = static_cast<int>(corners_of_.size());
    return corners_of_.data();
}

int VertexRingCache::faces(int v)
{
    int d = 0;
    corners(v, d);
    return d;
}

void VertexRingCache::compute(int v)
{
    int d = 0;
    const int* c = corners(v, d);
    // Room for the ring in the pool: kind, size, up to d + 1 neighbours and as many corners.
    const int need = 2 + 2 * (d + 1);
    if (chunk_used_ + need > chunk_capacity_) {
        chunk_capacity_ = std::max(kChunk, need);
        chunks_.emplace_back(new int[chunk_capacity_]);
        chunk_used_ = 0;
    }
    int* p = chunks_.back().get() + chunk_used_;
    a_.resize(d);
    b_.resize(d);
    for (int i = 0; i < d; ++i) {
        const int f3 = c[i] - c[i] % 3, k = c[i] % 3;
        a_[i] = F_[f3 + (k + 1) % 3];
        b_[i] = F_[f3 + (k + 2) % 3];
    }
    int n = 0;
    VertexRings::Kind kind = VertexRings::Irregular;
    if (d > 0 && d <= 64) {
        // order_ring on plain arrays, written straight into the pool (same result).
        const int* a = a_.data();
        const int* b = b_.data();
        int s0 = 0, starts = 0;
        for (int i = 0; i < d; ++i) {
            bool is_end = false;
            for (int j = 0; j < d; ++j) is_end |= b[j] == a[i];
            if (!is_end) {
                s0 = i;
                ++starts;
            }
        }
        std::uint64_t used = 0;
        int* ring = p + 2;
        int* tag = p + 2 + (d + 1);
        int cur = s0, count = 0, nr = 0, nt = 0;
        ring[nr++] = a[cur];
        while (cur >= 0 && !(used >> cur & 1)) {
            used |= std::uint64_t(1) << cur;
            ++count;
            ring[nr++] = b[cur];
            tag[nt++] = c[cur];
            int next = -1;
            for (int j = 0; j < d; ++j)
                if (!(used >> j & 1) && a[j] == b[cur]) next = next < 0 ? j : -2;
            cur = next;
            if (cur == -2) break;
        }
        if (starts == 0 && count == d && ring[0] == ring[nr - 1]) {
            kind = VertexRings::Closed;
            n = d;
        } else if (starts == 1 && count == d) {
            kind = VertexRings::Open;
            tag[nt++] = -1;
            n = d + 1;
        } else {
            kind = VertexRings::Irregular;
            n = d;
            for (int j = 0; j < d; ++j) {
                ring[j] = a[j];
                tag[j] = -1;
            }
        }
        if (n != d + 1) std::copy(tag, tag + n, p + 2 + n);  // corners right after the n neighbours
    } else if (d > 0) {
        ring_.clear();
        tag_.clear();
        kind = order_ring(
            d, [&](int i) { return a_[i]; }, [&](int i) { return b_[i]; }, [&](int i) { return c[i]; }, used_, ring_,
            tag_);
        n = static_cast<int>(ring_.size());
        std::copy(ring_.begin(), ring_.end(), p + 2);
        std::copy(tag_.begin(), tag_.end(), p + 2 + n);
    }
    // Layout in the pool: kind, size, n neighbours, n corners.
    p[0] = kind;
    p[1] = n;
    ptr_.push_back(p);
    first_[v] = static_cast<int>(ptr_.size()) - 1;
    chunk_used_ += 2 + 2 * n;
}

}  // namespace featreg
