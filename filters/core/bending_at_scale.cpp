#include "bending_at_scale.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <thread>

namespace featreg {
namespace {

// The mesh renumbered along a Morton (Z-order) curve of its vertex positions, so that the
// vertices of a ball are close in memory: the searches then run from the cache instead of missing
// it on nearly every neighbour (3x faster on a 1M-vertex mesh whose order is that of a
// subdivision). Points and per-vertex measures are stored in that order; the adjacency is in
// compressed rows of the new indices.
struct LocalMesh {
    std::vector<int> order;        // new index -> old index
    std::vector<double> xyzm;      // per new vertex: x, y, z, its share of the measure
    std::vector<int> offsets, adj;  // neighbours of new vertex v: adj[offsets[v], offsets[v + 1])
};

std::uint64_t spread_bits(std::uint64_t x)  // the 21 low bits of x, two zero bits between each
{
    x &= 0x1fffff;
    x = (x | x << 32) & 0x1f00000000ffffULL;
    x = (x | x << 16) & 0x1f0000ff0000ffULL;
    x = (x | x << 8) & 0x100f00f00f00f00fULL;
    x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
    x = (x | x << 2) & 0x1249249249249249ULL;
    return x;
}

}  // namespace

std::vector<int> morton_order(const std::vector<double>& V)
{
    const int nv = static_cast<int>(V.size() / 3);
    double lo[3], hi[3];
    for (int k = 0; k < 3; ++k) lo[k] = hi[k] = nv ? V[k] : 0.0;
    for (int v = 0; v < nv; ++v)
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], V[3 * v + k]);
            hi[k] = std::max(hi[k], V[3 * v + k]);
        }
    const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    const double q = extent > 0 ? 2097151.0 / extent : 0.0;
    std::vector<std::pair<std::uint64_t, int>> key(nv);
    for (int v = 0; v < nv; ++v) {
        std::uint64_t code = 0;
        for (int k = 0; k < 3; ++k)
            code |= spread_bits(static_cast<std::uint64_t>((V[3 * v + k] - lo[k]) * q)) << k;
        key[v] = {code, v};  // ties broken by index: the order is a function of the input alone
    }
    std::sort(key.begin(), key.end());
    std::vector<int> order(nv);
    for (int i = 0; i < nv; ++i) order[i] = key[i].second;
    return order;
}

namespace {

LocalMesh local_mesh(const std::vector<double>& V, std::vector<int> order, const std::vector<int>& E,
                     const std::vector<double>& measure)
{
    const int nv = static_cast<int>(V.size() / 3);
    const size_t ne = E.size() / 2;
    LocalMesh L;
    L.order = std::move(order);
    std::vector<int> rank(nv);
    for (int i = 0; i < nv; ++i) rank[L.order[i]] = i;
    L.xyzm.resize(4 * static_cast<size_t>(nv));
    for (int i = 0; i < nv; ++i) {
        const int v = L.order[i];
        L.xyzm[4 * i] = V[3 * v];
        L.xyzm[4 * i + 1] = V[3 * v + 1];
        L.xyzm[4 * i + 2] = V[3 * v + 2];
        L.xyzm[4 * i + 3] = measure[v];
    }
    std::vector<int> R(2 * ne);
    L.offsets.assign(nv + 1, 0);
    for (size_t k = 0; k < 2 * ne; ++k) ++L.offsets[(R[k] = rank[E[k]]) + 1];
    for (int v = 0; v < nv; ++v) L.offsets[v + 1] += L.offsets[v];
    L.adj.resize(2 * ne);
    std::vector<int> fill(L.offsets.begin(), L.offsets.end() - 1);
    for (size_t e = 0; e < ne; ++e) {
        const int a = R[2 * e], b = R[2 * e + 1];
        L.adj[fill[a]++] = b;
        L.adj[fill[b]++] = a;
    }
    return L;
}

// The kernel sums of the (new) vertices [begin, end), a cluster at a time. A cluster is a run of
// up to kCluster consecutive vertices (close in space, thanks to the Morton order) within the
// radius r of its first vertex c. One search, from all its vertices at once, gathers the vertices
// within r + rho of c (rho: the cluster's largest distance from c) that are connected to the
// cluster through such vertices; this holds the ball of every vertex of the cluster. Each vertex
// then sums the kernel over the gathered points, a branch-free loop over contiguous arrays.
// (One search per vertex costs about 10x more: it chases the adjacency of every point of every
// ball.) A point is thus counted when it lies within r of v and is connected to v's cluster within
// r + rho: a slightly wider rule than "connected to v within r", the same on any sheet whose
// parts within 2r of each other are connected within 2r.
class ClusterSums {
public:
    static constexpr int kCluster = 16;

    ClusterSums(const LocalMesh& L, double r) : L_(L), r_(r), mark_(L.offsets.size() - 1, -1) {}

    void run(int begin, int end, std::vector<double>& out)
    {
        for (int c = begin; c < end;) {
            const int stop = cluster_end(c, end);
            gather(c, stop);
            for (int v = c; v < stop; ++v) out[v] = kernel_sum(v);
            c = stop;
        }
    }

private:
    const double* at(int v) const { return L_.xyzm.data() + 4 * v; }

    static double dist2(const double* a, const double* b)
    {
        const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
        return dx * dx + dy * dy + dz * dz;
    }

    // The end of the cluster that starts at c (at most kCluster vertices, all within r of c), and
    // its radius rho.
    int cluster_end(int c, int end)
    {
        int stop = c + 1;
        rho2_ = 0;
        const double r2 = r_ * r_;
        for (; stop < end && stop - c < kCluster; ++stop) {
            const double d2 = dist2(at(stop), at(c));
            if (d2 >= r2) break;
            rho2_ = std::max(rho2_, d2);
        }
        return stop;
    }

    // The points within r + rho of c connected to the cluster [c, stop), into the arrays x_, y_,
    // z_, m_ (the search's marks are the cluster's first vertex, unique per cluster).
    void gather(int c, int stop)
    {
        const double R = r_ + std::sqrt(rho2_), R2 = R * R;
        const double* pc = at(c);
        queue_.clear();
        for (int v = c; v < stop; ++v) {
            mark_[v] = c;
            queue_.push_back(v);
        }
        for (size_t head = 0; head < queue_.size(); ++head) {
            const int u = queue_[head];
            for (int k = L_.offsets[u]; k < L_.offsets[u + 1]; ++k) {
                const int w = L_.adj[k];
                if (mark_[w] == c) continue;
                mark_[w] = c;
                if (dist2(at(w), pc) < R2) queue_.push_back(w);
            }
        }
        const size_t n = queue_.size(), padded = (n + 3) & ~size_t(3);
        x_.assign(padded, 0.0);
        y_.assign(padded, 0.0);
        z_.assign(padded, 0.0);
        m_.assign(padded, 0.0);  // padding: points at the origin with measure 0
        for (size_t i = 0; i < n; ++i) {
            const double* p = at(queue_[i]);
            x_[i] = p[0];
            y_[i] = p[1];
            z_[i] = p[2];
            m_[i] = p[3];
        }
    }

    // sum over the gathered points of k(|p - x_v| / r) m(p), k(t) = (1 - t^2)^2 for t < 1: two
    // points at a time in vectors of two doubles (GCC's vector extensions: SSE2 or NEON), with
    // the points padded to a multiple of 4 by a zero measure. (Single precision, four at a time,
    // measured no faster: the search of gather costs as much.)
    double kernel_sum(int v) const
    {
        typedef double v2 __attribute__((vector_size(16)));
        const double* pv = at(v);
        const v2 cx = {pv[0], pv[0]}, cy = {pv[1], pv[1]}, cz = {pv[2], pv[2]};
        const double inv = 1.0 / (r_ * r_);
        const v2 vinv = {inv, inv}, one = {1.0, 1.0}, zero = {0.0, 0.0};
        v2 s0 = zero, s1 = zero;
        const size_t n = x_.size();
        for (size_t i = 0; i < n; i += 4) {
            v2 x0, y0, z0, m0, x1, y1, z1, m1;
            __builtin_memcpy(&x0, &x_[i], 16);
            __builtin_memcpy(&y0, &y_[i], 16);
            __builtin_memcpy(&z0, &z_[i], 16);
            __builtin_memcpy(&m0, &m_[i], 16);
            __builtin_memcpy(&x1, &x_[i + 2], 16);
            __builtin_memcpy(&y1, &y_[i + 2], 16);
            __builtin_memcpy(&z1, &z_[i + 2], 16);
            __builtin_memcpy(&m1, &m_[i + 2], 16);
            x0 -= cx, y0 -= cy, z0 -= cz, x1 -= cx, y1 -= cy, z1 -= cz;
            v2 q0 = one - (x0 * x0 + y0 * y0 + z0 * z0) * vinv;
            v2 q1 = one - (x1 * x1 + y1 * y1 + z1 * z1) * vinv;
            q0 = q0 > zero ? q0 : zero;
            q1 = q1 > zero ? q1 : zero;
            s0 += q0 * q0 * m0;
            s1 += q1 * q1 * m1;
        }
        const v2 s = s0 + s1;
        return s[0] + s[1];
    }

    const LocalMesh& L_;
    const double r_;
    double rho2_ = 0;
    std::vector<int> mark_, queue_;
    std::vector<double> x_, y_, z_, m_;
};

}  // namespace

std::vector<double> bending_at_scale(const std::vector<double>& V, const std::vector<int>& edge_vertices,
                                     const std::vector<double>& measure, double radius, int threads,
                                     std::vector<int> order)
{
    const int nv = static_cast<int>(V.size() / 3);
    if (order.size() != static_cast<size_t>(nv)) order = morton_order(V);
    const LocalMesh L = local_mesh(V, std::move(order), edge_vertices, measure);
    std::vector<double> sums(nv, 0.0);
    threads = std::max(1, std::min(threads, nv / 4096 + 1));
    // Blocks taken in turn, so that each thread gets dense and sparse parts of the mesh alike.
    constexpr int kBlock = 4096;
    auto run = [&](int t) {
        ClusterSums sums_of(L, radius);
        for (int b = t * kBlock; b < nv; b += threads * kBlock) sums_of.run(b, std::min(nv, b + kBlock), sums);
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(run, t);
    run(0);
    for (auto& th : pool) th.join();
    std::vector<double> out(nv);
    const double norm = 15.0 / (16.0 * radius);
    for (int i = 0; i < nv; ++i) out[L.order[i]] = sums[i] * norm;
    return out;
}

}  // namespace featreg
