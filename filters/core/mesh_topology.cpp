#include "mesh_topology.h"

#include <algorithm>

#include "parallel.h"
#include "scratch.h"

namespace featreg {

EdgeTopology build_edge_topology(int nv, const std::vector<int>& F)
{
    const int nf = static_cast<int>(F.size() / 3);
    const size_t nh = 3 * static_cast<size_t>(nf);  // half-edges

    // The half-edges are sorted by their smaller vertex with a cache-conscious two-level counting
    // sort: first partitioned into blocks of 4096 vertices (a few hundred sequential write
    // streams), then each block, small enough for the L2 cache, is counting-sorted by vertex. A
    // direct scatter into per-vertex buckets misses the cache on every half-edge and is several
    // times slower on meshes with a million vertices. The half-edges of one vertex are then sorted
    // by (larger vertex, corner), so that the numbering does not depend on the number of threads.
    struct HalfEdge {
        int small;           // the smaller vertex
        int opposite;        // 2 * (vertex at corner k + 2) + (1 if the face walks small -> other)
        std::uint64_t key;   // (larger vertex << 32) | corner, where corner = 3 * face + k and the
                             // half-edge joins corners k and k + 1 of the face
        int other() const { return static_cast<int>(key >> 32); }
        int face() const { return static_cast<int>(key & 0xffffffffu) / 3; }
    };
    constexpr int kBlockBits = 12;
    const long parts = (static_cast<long>(nv) >> kBlockBits) + 1;
    std::vector<size_t> part_start(parts + 1, 0);
    for (int f = 0; f < nf; ++f)
        for (int k = 0; k < 3; ++k)
            ++part_start[(std::min(F[3 * f + k], F[3 * f + (k + 1) % 3]) >> kBlockBits) + 1];
    for (long p = 0; p < parts; ++p) part_start[p + 1] += part_start[p];
    ScratchArray<HalfEdge> staged(nh);
    {
        std::vector<size_t> fill(part_start.begin(), part_start.end() - 1);
        for (int f = 0; f < nf; ++f)
            for (int k = 0; k < 3; ++k) {
                const int a = F[3 * f + k], b = F[3 * f + (k + 1) % 3], m = std::min(a, b);
                staged[fill[m >> kBlockBits]++] = {
                    m, 2 * F[3 * f + (k + 2) % 3] + (a < b),
                    (static_cast<std::uint64_t>(std::max(a, b)) << 32) | static_cast<std::uint32_t>(3 * f + k)};
            }
    }

    // Per block, in parallel: counting sort by vertex, sort within each vertex, count the edges.
    ScratchArray<HalfEdge> sorted(nh);
    std::vector<size_t> start(static_cast<size_t>(nv) + 1, nh);  // half-edges of v: [start[v], start[v+1])
    std::vector<int> part_edges(parts + 1, 0);
    const int chunks = chunk_count(nf, 100000);
    parallel_chunks(parts, chunks, [&](int, long p0, long p1) {
        std::vector<size_t> pos(static_cast<size_t>(1) << kBlockBits);
        for (long p = p0; p < p1; ++p) {
            const int vlo = static_cast<int>(p << kBlockBits);
            const int vhi = std::min<long>(nv, vlo + (1L << kBlockBits));
            std::fill(pos.begin(), pos.end(), 0);
            for (size_t i = part_start[p]; i < part_start[p + 1]; ++i) ++pos[staged[i].small - vlo];
            size_t at = part_start[p];
            for (int v = vlo; v < vhi; ++v) {
                start[v] = at;
                at += pos[v - vlo];
                pos[v - vlo] = start[v];
            }
            for (size_t i = part_start[p]; i < part_start[p + 1]; ++i) sorted[pos[staged[i].small - vlo]++] = staged[i];
            int edges = 0;
            for (int v = vlo; v < vhi; ++v) {
                HalfEdge* first = sorted.data() + start[v];
                HalfEdge* last = sorted.data() + pos[v - vlo];
                for (HalfEdge* a = first + 1; a < last; ++a) {  // insertion sort by key
                    const HalfEdge x = *a;
                    HalfEdge* q = a;
                    for (; q > first && q[-1].key > x.key; --q) *q = q[-1];
                    *q = x;
                }
                for (HalfEdge* a = first; a != last; ++a) edges += a == first || a->other() != a[-1].other();
            }
            part_edges[p + 1] = edges;
        }
    });
    staged.release();
    for (long p = 0; p < parts; ++p) part_edges[p + 1] += part_edges[p];

    const size_t ne = part_edges[parts];
    EdgeTopology t;
    t.vertex_edge_start.resize(static_cast<size_t>(nv) + 1);
    t.edge_vertices.resize(2 * ne);
    t.edge_faces.resize(2 * ne);
    t.edge_opposite.resize(2 * ne);
    t.edge_face_count.resize(ne);
    t.edge_flipped.resize(ne);
    t.vertex_edge_start[nv] = static_cast<int>(ne);
    parallel_chunks(parts, chunks, [&](int, long p0, long p1) {
        for (long p = p0; p < p1; ++p) {
            int e = part_edges[p];
            const int vlo = static_cast<int>(p << kBlockBits);
            const int vhi = std::min<long>(nv, vlo + (1L << kBlockBits));
            for (int v = vlo; v < vhi; ++v) {
                t.vertex_edge_start[v] = e;
                const HalfEdge* last = sorted.data() + (v + 1 < nv ? start[v + 1] : nh);
                for (const HalfEdge* h = sorted.data() + start[v]; h != last; ++e) {
                    const int w = h->other();
                    int count = 0, face[2] = {-1, -1}, opposite[2] = {-1, -1};
                    bool forward[2] = {false, false};
                    for (; h != last && h->other() == w; ++h, ++count)
                        if (count < 2) {
                            face[count] = h->face();
                            opposite[count] = h->opposite >> 1;
                            forward[count] = h->opposite & 1;  // this face walks v -> w
                        }
                    const int first_face = (count >= 2 && !forward[0] && forward[1]) ? 1 : 0;
                    t.edge_vertices[2 * e] = v;
                    t.edge_vertices[2 * e + 1] = w;
                    t.edge_faces[2 * e] = face[first_face];
                    t.edge_faces[2 * e + 1] = face[1 - first_face];
                    t.edge_opposite[2 * e] = opposite[first_face];
                    t.edge_opposite[2 * e + 1] = opposite[1 - first_face];
                    t.edge_face_count[e] = count;
                    t.edge_flipped[e] = count >= 2 && forward[0] == forward[1];
                }
            }
        }
    });
    return t;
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
    const size_t nh = F.size() - F.size() % 3;
    std::vector<int> fe(nh);
    for (size_t h = 0; h < nh; ++h) fe[h] = topo.find_edge(F[h], F[h - h % 3 + (h % 3 + 1) % 3]);
    return fe;
}

VertexAdjacency build_vertex_adjacency(int nv, const EdgeTopology& topo)
{
    VertexAdjacency a;
    const int ne = topo.num_edges();
    a.offsets.assign(static_cast<size_t>(nv) + 1, 0);
    for (int e = 0; e < ne; ++e) {
        ++a.offsets[topo.edge_vertices[2 * e] + 1];
        ++a.offsets[topo.edge_vertices[2 * e + 1] + 1];
    }
    for (int v = 0; v < nv; ++v) a.offsets[v + 1] += a.offsets[v];
    a.adj.resize(static_cast<size_t>(2) * ne);
    std::vector<int> fill(a.offsets.begin(), a.offsets.end() - 1);
    for (int e = 0; e < ne; ++e) {
        const int u = topo.edge_vertices[2 * e], w = topo.edge_vertices[2 * e + 1];
        a.adj[fill[u]++] = w;
        a.adj[fill[w]++] = u;
    }
    return a;
}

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
    std::vector<int> chain;
    std::vector<int> chain_face;
    for (int v = 0; v < nv; ++v) {
        const Link* first = links.data() + start[v];
        const int d = start[v + 1] - start[v];
        chain.clear();
        chain_face.clear();
        if (d > 0) {
            // Start at a link whose start is no link's end (a border fan), else anywhere.
            int s0 = 0, starts = 0;
            for (int i = 0; i < d; ++i) {
                bool is_end = false;
                for (int j = 0; j < d; ++j) is_end |= first[j].b == first[i].a;
                if (!is_end) {
                    s0 = i;
                    ++starts;
                }
            }
            std::vector<std::uint8_t> used(d, 0);
            int cur = s0, count = 0;
            chain.push_back(first[cur].a);
            while (cur >= 0 && !used[cur]) {
                used[cur] = 1;
                ++count;
                chain.push_back(first[cur].b);
                chain_face.push_back(first[cur].face);
                int next = -1;
                for (int j = 0; j < d; ++j)
                    if (!used[j] && first[j].a == first[cur].b) next = next < 0 ? j : -2;
                cur = next;
                if (cur == -2) break;
            }
            const bool closed = starts == 0 && count == d && chain.front() == chain.back();
            const bool open = starts == 1 && count == d;
            if (closed) {
                chain.pop_back();
                r.kind[v] = VertexRings::Closed;
            } else if (open) {
                chain_face.push_back(-1);
                r.kind[v] = VertexRings::Open;
            } else {
                // Non-manifold vertex: keep the neighbours, in no particular order.
                chain.clear();
                chain_face.clear();
                for (int j = 0; j < d; ++j) {
                    chain.push_back(first[j].a);
                    chain_face.push_back(-1);
                }
            }
        }
        r.ring.insert(r.ring.end(), chain.begin(), chain.end());
        r.ring_face.insert(r.ring_face.end(), chain_face.begin(), chain_face.end());
        r.offsets[v + 1] = static_cast<int>(r.ring.size());
    }
    return r;
}

}  // namespace featreg
