#include "bending_at_scale.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <thread>

#include "mesh_topology.h"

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

// A strict weak order on coordinates that NaN cannot break: NaN after every number, NaNs equal.
bool position_less(double a, double b)
{
    if (std::isnan(a) || std::isnan(b)) return !std::isnan(a) && std::isnan(b);
    return a < b;
}

}  // namespace

std::vector<int> morton_order(const std::vector<double>& V)
{
    // Any input, NaN and infinite coordinates included (the mesh checks that refuse them run on
    // the canonical numbering): the box is that of the finite coordinates, the others and
    // anything whose offset overflows get the cell at the box's end. Casting NaN or a value out of
    // the range of uint64 to it would be undefined behaviour.
    const int nv = static_cast<int>(V.size() / 3);
    constexpr double kCells = 2097151.0;  // 2^21 - 1, 21 bits per axis
    double lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
        lo[k] = std::numeric_limits<double>::infinity();
        hi[k] = -std::numeric_limits<double>::infinity();
    }
    for (int v = 0; v < nv; ++v)
        for (int k = 0; k < 3; ++k)
            if (std::isfinite(V[3 * v + k])) {
                lo[k] = std::min(lo[k], V[3 * v + k]);
                hi[k] = std::max(hi[k], V[3 * v + k]);
            }
    // Halves of the offsets, finite for any finite coordinates (a full offset may pass DBL_MAX);
    // the same cells as (x - lo) * 2^21 / extent, halving being exact.
    double half_extent = 0.0;
    for (int k = 0; k < 3; ++k)
        if (lo[k] <= hi[k]) half_extent = std::max(half_extent, hi[k] / 2 - lo[k] / 2);
    const double q = half_extent > 0 ? kCells / half_extent : 0.0;  // cells per half unit
    std::vector<std::pair<std::uint64_t, int>> key(nv);
    for (int v = 0; v < nv; ++v) {
        std::uint64_t code = 0;
        for (int k = 0; k < 3; ++k) {
            const double x = V[3 * v + k];
            double t = (x / 2 - lo[k] / 2) * q;
            if (!std::isfinite(x) || !(t < kCells)) t = kCells;  // NaN fails t < kCells too
            if (!(t > 0)) t = 0;
            code |= spread_bits(static_cast<std::uint64_t>(t)) << k;
        }
        key[v] = {code, v};
    }
    // Ties by position, then by index (coincident vertices only): the order then depends on the
    // geometry, not on the input's numbering (canonical_mesh relies on it).
    std::sort(key.begin(), key.end(), [&V](const std::pair<std::uint64_t, int>& a, const std::pair<std::uint64_t, int>& b) {
        if (a.first != b.first) return a.first < b.first;
        for (int k = 0; k < 3; ++k) {
            const double x = V[3 * a.second + k], y = V[3 * b.second + k];
            if (position_less(x, y)) return true;
            if (position_less(y, x)) return false;
        }
        return a.second < b.second;
    });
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
    for (size_t k = 0; k < 2 * ne; ++k) R[k] = rank[E[k]];
    VertexAdjacency adjacency = adjacency_from_edges(nv, R);
    L.offsets = std::move(adjacency.offsets);
    L.adj = std::move(adjacency.adj);
    return L;
}

// The kernel sums of the (new) vertices [begin, end), a cluster at a time. A cluster is a run of
// up to kCluster consecutive vertices (close in space, thanks to the Morton order) within the
// radius r of its first vertex c. One search, from all its vertices at once, gathers the vertices
// within r + rho of c (rho: the cluster's largest distance from c) that are connected to the
// cluster through such vertices, into compact arrays with their own adjacency, as bit sets: they
// hold the ball of every vertex of the cluster. Each vertex then searches its ball in those
// arrays (the vertices within r connected to it within r, the rule of the header, whatever the
// clusters), a front of bits at a time. One search per vertex through the whole mesh's arrays
// costs about 3x more (it misses the cache on most neighbours), and one over the compact arrays
// by a queue 1.4x more.
class ClusterSums {
public:
    static constexpr int kCluster = 16;

    ClusterSums(const LocalMesh& L, double r)
        : L_(L), r_(r), mark_(L.offsets.size() - 1, -1), slot_(L.offsets.size() - 1, -1) {}

    void run(int begin, int end, std::vector<double>& out)
    {
        for (int c = begin; c < end;) {
            const int stop = cluster_end(c, end);
            gather(c, stop);
            for (int v = c; v < stop; ++v) out[v] = ball_sum(v - c);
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

    // The points within r + rho of c connected to the cluster [c, stop) (the cluster's vertices
    // first, in order), as xyzm_ and the compact adjacency adj_offsets_ / adj_. The marks of the
    // search are the cluster's first vertex, unique per cluster; slot_ holds each gathered
    // point's compact index (-1 for a point met but outside).
    void gather(int c, int stop)
    {
        const double R = r_ + std::sqrt(rho2_), R2 = R * R;
        const double* pc = at(c);
        queue_.clear();
        for (int v = c; v < stop; ++v) {
            mark_[v] = c;
            slot_[v] = static_cast<int>(queue_.size());
            queue_.push_back(v);
        }
        for (size_t head = 0; head < queue_.size(); ++head) {
            const int u = queue_[head];
            for (int k = L_.offsets[u]; k < L_.offsets[u + 1]; ++k) {
                const int w = L_.adj[k];
                if (mark_[w] == c) continue;
                mark_[w] = c;
                slot_[w] = -1;
                if (dist2(at(w), pc) < R2) {
                    slot_[w] = static_cast<int>(queue_.size());
                    queue_.push_back(w);
                }
            }
        }
        const size_t n = queue_.size();
        xyzm_.resize(4 * n);
        adj_offsets_.assign(n + 1, 0);
        adj_.clear();
        for (size_t i = 0; i < n; ++i) {
            const int u = queue_[i];
            std::copy(at(u), at(u) + 4, xyzm_.begin() + 4 * i);
            for (int k = L_.offsets[u]; k < L_.offsets[u + 1]; ++k) {
                const int w = L_.adj[k];
                if (mark_[w] == c && slot_[w] >= 0) adj_.push_back(slot_[w]);
            }
            adj_offsets_[i + 1] = static_cast<int>(adj_.size());
        }
        // The gathered points' adjacency as bit sets, for the searches of ball_sum (words_ words
        // per point; 0 when the cluster gathered too many points, which then use the plain search
        // and its stamps).
        words_ = n <= kMaxBitPoints ? (n + 63) / 64 : 0;
        if (!words_) {
            seen_.assign(n, 0);
            stamp_ = 0;
        }
        bits_.assign(words_ * n, 0);
        for (size_t i = 0; i < n && words_; ++i)
            for (int k = adj_offsets_[i]; k < adj_offsets_[i + 1]; ++k)
                bits_[i * words_ + adj_[k] / 64] |= std::uint64_t(1) << (adj_[k] % 64);
    }

    // sum over the points of the ball of the gathered point i (those within r connected to it
    // within r) of k(|p - x_i| / r) m(p), k(t) = (1 - t^2)^2.
    double ball_sum(int i) { return words_ ? ball_sum_bits(i) : ball_sum_search(i); }

    // ball_sum with the search on bit sets: the points within r (a mask, with their kernel
    // terms), then fronts grown by OR-ing the neighbour sets of the front, kept within the mask.
    // The same points as ball_sum_search, summed in increasing gathered order.
    double ball_sum_bits(int i)
    {
        const size_t n = xyzm_.size() / 4, W = words_;
        const double* pv = &xyzm_[4 * i];
        const double inv = 1.0 / (r_ * r_);
        term_.resize(n);
        std::uint64_t inside[kMaxBitPoints / 64] = {}, reached[kMaxBitPoints / 64] = {},
                      front[kMaxBitPoints / 64] = {}, next[kMaxBitPoints / 64];
        for (size_t j = 0; j < n; ++j) {
            const double q = 1.0 - dist2(&xyzm_[4 * j], pv) * inv;
            term_[j] = q * q * xyzm_[4 * j + 3];
            if (q > 0) inside[j / 64] |= std::uint64_t(1) << (j % 64);
        }
        reached[i / 64] = front[i / 64] = std::uint64_t(1) << (i % 64);
        for (bool any = true; any;) {
            std::fill(next, next + W, 0);
            for (size_t w = 0; w < W; ++w)
                for (std::uint64_t f = front[w]; f; f &= f - 1) {
                    const std::uint64_t* a = &bits_[(64 * w + __builtin_ctzll(f)) * W];
                    for (size_t k = 0; k < W; ++k) next[k] |= a[k];
                }
            any = false;
            for (size_t k = 0; k < W; ++k) {
                front[k] = next[k] & inside[k] & ~reached[k];
                reached[k] |= front[k];
                any = any || front[k];
            }
        }
        double sum = 0;
        for (size_t w = 0; w < W; ++w)
            for (std::uint64_t b = reached[w]; b; b &= b - 1) sum += term_[64 * w + __builtin_ctzll(b)];
        return sum;
    }

    double ball_sum_search(int i)
    {
        const double* pv = &xyzm_[4 * i];
        const double inv = 1.0 / (r_ * r_);
        if (++stamp_ == 0) {  // the stamps wrapped: clear them
            std::fill(seen_.begin(), seen_.end(), 0);
            stamp_ = 1;
        }
        double sum = pv[3];
        local_.clear();
        local_.push_back(i);
        seen_[i] = stamp_;
        for (size_t head = 0; head < local_.size(); ++head) {
            const int u = local_[head];
            for (int k = adj_offsets_[u]; k < adj_offsets_[u + 1]; ++k) {
                const int w = adj_[k];
                if (seen_[w] == stamp_) continue;
                seen_[w] = stamp_;
                const double* p = &xyzm_[4 * w];
                const double q = 1.0 - dist2(p, pv) * inv;
                if (q <= 0) continue;
                sum += q * q * p[3];
                local_.push_back(w);
            }
        }
        return sum;
    }

    const LocalMesh& L_;
    const double r_;
    double rho2_ = 0;
    std::vector<int> mark_, slot_, queue_;
    std::vector<double> xyzm_;
    std::vector<int> adj_offsets_, adj_, local_;
    std::vector<std::uint32_t> seen_;
    std::uint32_t stamp_ = 0;
    static constexpr size_t kMaxBitPoints = 512;
    size_t words_ = 0;
    std::vector<std::uint64_t> bits_;
    std::vector<double> term_;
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
