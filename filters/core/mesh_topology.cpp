#include "mesh_topology.h"

#include <algorithm>

namespace featreg {

EdgeTopology build_edge_topology(int nv, const std::vector<int>& F)
{
    const int nf = static_cast<int>(F.size() / 3);
    const int nh = 3 * nf;  // half-edges

    // Bucket the half-edges by their smaller vertex (counting sort), then match within buckets.
    std::vector<int> start(static_cast<size_t>(nv) + 1, 0);
    for (int h = 0; h < nh; ++h) {
        const int a = F[h], b = F[(h / 3) * 3 + (h % 3 + 1) % 3];
        ++start[std::min(a, b) + 1];
    }
    for (int v = 0; v < nv; ++v) start[v + 1] += start[v];
    std::vector<int> fill(start.begin(), start.end() - 1);
    std::vector<std::int64_t> bucket(nh);  // (larger vertex << 32) | half-edge, sorted per bucket
    for (int h = 0; h < nh; ++h) {
        const int a = F[h], b = F[(h / 3) * 3 + (h % 3 + 1) % 3];
        bucket[fill[std::min(a, b)]++] = (static_cast<std::int64_t>(std::max(a, b)) << 32) | h;
    }

    EdgeTopology t;
    t.face_edges.assign(nh, -1);
    t.edge_vertices.reserve(static_cast<size_t>(nh / 2 + 16) * 2);
    t.edge_faces.reserve(static_cast<size_t>(nh / 2 + 16) * 2);
    t.edge_face_count.reserve(nh / 2 + 16);
    t.edge_flipped.reserve(nh / 2 + 16);
    for (int v = 0; v < nv; ++v) {
        std::int64_t* first = bucket.data() + start[v];
        std::int64_t* last = bucket.data() + start[v + 1];
        std::sort(first, last);  // buckets hold about three half-edges: effectively insertion sort
        for (std::int64_t* p = first; p != last;) {
            const int w = static_cast<int>(*p >> 32);
            const int e = static_cast<int>(t.edge_face_count.size());
            t.edge_vertices.push_back(v);
            t.edge_vertices.push_back(w);
            int count = 0, f0 = -1, f1 = -1;
            bool dir0 = false, flipped = false;
            for (; p != last && static_cast<int>(*p >> 32) == w; ++p) {
                const int h = static_cast<int>(*p & 0xffffffff);
                const bool forward = F[h] == v;  // this face walks v -> w
                t.face_edges[h] = e;
                if (count == 0) {
                    f0 = h / 3;
                    dir0 = forward;
                } else if (count == 1) {
                    f1 = h / 3;
                    flipped = forward == dir0;
                }
                ++count;
            }
            t.edge_faces.push_back(f0);
            t.edge_faces.push_back(f1);
            t.edge_face_count.push_back(count);
            t.edge_flipped.push_back(flipped ? 1 : 0);
        }
    }
    return t;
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

}  // namespace featreg
