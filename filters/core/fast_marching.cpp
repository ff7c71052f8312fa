#include "fast_marching.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "vertex_heap.h"

namespace featreg {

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

std::vector<double> fast_marching(const std::vector<P3>& pos, const VertexAdjacency& adjacency,
                                  const VertexRings& rings, std::vector<double> dist)
{
    const int m = static_cast<int>(pos.size());
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<std::uint8_t> accepted(m, 0);
    VertexHeap heap(m);
    for (int v = 0; v < m; ++v)
        if (dist[v] < inf) heap.push(v, dist[v]);
    auto relax = [&](int w, double d) {
        if (d < dist[w]) {
            dist[w] = d;
            heap.push(w, d);
        }
    };
    while (!heap.empty()) {
        const int v = heap.pop();
        const double d = dist[v];
        accepted[v] = 1;
        const P3 pv = pos[v];
        for (int j = adjacency.offsets[v]; j < adjacency.offsets[v + 1]; ++j) {
            const int w = adjacency.adj[j];
            if (!accepted[w]) relax(w, d + norm(pos[w] - pv));
        }
        const int b = rings.offsets[v], e = rings.offsets[v + 1];
        for (int j = b; j < e; ++j) {
            if (rings.ring_face[j] < 0) continue;
            const int x = rings.ring[j], y = rings.ring[j + 1 < e ? j + 1 : b];  // face (v, x, y)
            if (x < 0 || y < 0 || accepted[x] == accepted[y]) continue;
            const int a = accepted[x] ? x : y, w = accepted[x] ? y : x;
            relax(w, front_update(pos[w], pv, pos[a], d, dist[a]));
        }
    }
    return dist;
}

}  // namespace featreg
