#include "mesh_topology.h"

#include <algorithm>


namespace featreg {

EdgeTopology build_edge_topology(int nv, const std::vector<int>& F)
{
    EdgeTopology t;
    const size_t guess = 3 * (F.size() / 3) / 2 + 16;
    t.edge_vertices.reserve(2 * guess);
    t.edge_faces.reserve(2 * guess);
    t.edge_opposite.reserve(2 * guess);
    t.edge_face_count.reserve(guess);
    t.edge_flipped.reserve(guess);
    t.vertex_edge_start.assign(static_cast<size_t>(nv) + 1, 0);
    for_each_edge(nv, F, [&](const EdgeRecord& e) {
        ++t.vertex_edge_start[e.a + 1];
        t.edge_vertices.insert(t.edge_vertices.end(), {e.a, e.b});
        t.edge_faces.insert(t.edge_faces.end(), {e.face[0], e.face[1]});
        t.edge_opposite.insert(t.edge_opposite.end(), {e.opposite[0], e.opposite[1]});
        t.edge_face_count.push_back(e.count);
        t.edge_flipped.push_back(e.flipped ? 1 : 0);
    });
    for (int v = 0; v < nv; ++v) t.vertex_edge_start[v + 1] += t.vertex_edge_start[v];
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
