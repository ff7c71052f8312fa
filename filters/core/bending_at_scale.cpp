#include "bending_at_scale.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numeric>
#include <thread>
#include <utility>

#include <Eigen/Eigenvalues>

#include "mesh_topology.h"
#include "parallel.h"
#include "scratch.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#endif

namespace featreg {
namespace {

// The mesh renumbered along a Morton (Z-order) curve of its vertex positions, so that the
// vertices of a ball are close in memory: the searches then run from the cache instead of missing
// it on nearly every neighbour (3x faster on a 1M-vertex mesh whose order is that of a
// subdivision). Points and per-vertex measures are stored in that order; the adjacency is in
// compressed rows of the new indices. Its arrays are scratch arrays (scratch.h): uninitialised,
// on huge pages. A mesh in the canonical numbering (every stage's, canonical_order.h) is in that
// order already: its positions and measure are then searched in place, not copied.
// The measure is apart from the positions, which the searches read alone: at 1M vertices,
// positions and tensors side by side (9 doubles a vertex) made stage 1 a quarter slower.
// The size of the measure's rows from which LocalMesh packs them (about 1M vertices at 8 values).
constexpr std::size_t kPackRowsBytes = std::size_t(64) << 20;

struct LocalMesh {
    // `threads` > 1 copies the positions and measures while the adjacency is built.
    LocalMesh(const std::vector<double>& V, std::vector<int> order, const ScratchArray<int>& E,
              ScratchArray<double>&& measure, int measure_stride, int threads);
    int nv;
    std::vector<int> order;          // new index -> old index; empty where it is the identity
    const double* xyz;               // per new vertex: x, y, z (V itself where the order is the identity)
    ScratchArray<double> own_xyz;    // the copy that xyz points to where the order is not the identity
    ScratchArray<double> m;          // per new vertex: its share of the measure, kTensorComponents values
    int m_stride;                    // values per vertex in m (the rows' kTensorComponents, or the input's stride)
    ScratchArray<int> offsets, adj;  // neighbours of new vertex v: adj[offsets[v], offsets[v + 1])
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
    return morton_order(V.data(), static_cast<int>(V.size() / 3));
}

std::vector<int> morton_order(const double* V, int nv)
{
    // Any input, NaN and infinite coordinates included (the mesh checks that refuse them run on
    // the canonical numbering): the box is that of the finite coordinates, the others and
    // anything whose offset overflows get the cell at the box's end. Casting NaN or a value out of
    // the range of uint64 to it would be undefined behaviour.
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
    struct Key {
        std::uint64_t code;
        int v;
    };
    auto code_of = [&](int v) {
        std::uint64_t code = 0;
        for (int k = 0; k < 3; ++k) {
            const double x = V[3 * v + k];
            double t = (x / 2 - lo[k] / 2) * q;
            if (!std::isfinite(x) || !(t < kCells)) t = kCells;  // NaN fails t < kCells too
            if (!(t > 0)) t = 0;
            code |= spread_bits(static_cast<std::uint64_t>(t)) << k;
        }
        return code;
    };
    // Ties by position, then by index (coincident vertices only): the order then depends on the
    // geometry, not on the input's numbering (canonical_mesh relies on it).
    const auto less = [V](const Key& a, const Key& b) {
        if (a.code != b.code) return a.code < b.code;
        for (int k = 0; k < 3; ++k) {
            const double x = V[3 * a.v + k], y = V[3 * b.v + k];
            if (position_less(x, y)) return true;
            if (position_less(y, x)) return false;
        }
        return a.v < b.v;
    };
    // Every stage runs on the canonical numbering (canonical_order.h), which is this order: one
    // linear check then spares stage 1 a sort of the whole mesh, and the keys' memory (38 MB at
    // 2.4M vertices, while stage 1's pass over the edges runs beside it).
    std::vector<int> order = scratch_pool::reused_vector<int>(nv);
    bool sorted = true;
    Key previous{nv > 0 ? code_of(0) : 0, 0};
    for (int v = 1; v < nv && sorted; ++v) {
        const Key next{code_of(v), v};
        sorted = less(previous, next);
        previous = next;
    }
    if (sorted) {
        std::iota(order.begin(), order.end(), 0);
        return order;
    }
    // An LSD radix sort of the codes' top digits, kDigitBits at a time (stable: equal digits keep
    // the index order), enough of them for about 2^10 cells per vertex, then the runs of equal top
    // digits (a few vertices at most, but for coincident ones) sorted by `less`: the order of one
    // std::sort by `less`, a strict total order, in half the time of the two std::sorts on two
    // threads and their merge that it replaces (at 1M vertices).
    constexpr int kDigitBits = 11, kCodeBits = 63, kBuckets = 1 << kDigitBits;
    int digits = 1;
    while (digits * kDigitBits < kCodeBits && (std::uint64_t(1) << std::min(62, digits * kDigitBits)) < 1024ULL * nv)
        ++digits;
    const int low = std::max(0, kCodeBits - digits * kDigitBits);  // the bits below the digits sorted
    ScratchArray<Key> key(nv), other(nv);
    const size_t histogram = static_cast<size_t>(digits) * kBuckets;
    std::vector<std::uint32_t> count(2 * histogram, 0);  // the digits' histograms of each half's keys
    const auto digit = [low](std::uint64_t code, int d) { return (code >> (low + d * kDigitBits)) & (kBuckets - 1); };
    const int threads = machine_threads();
    parallel_ranges(nv, threads, [&](int lo, int hi) {
        std::uint32_t* c = count.data() + (lo > 0 ? histogram : 0);
        for (int v = lo; v < hi; ++v) {
            const std::uint64_t code = code_of(v);
            key[v] = {code, v};
            for (int d = 0; d < digits; ++d) ++c[d * kBuckets + digit(code, d)];
        }
    });
    for (size_t k = 0; k < histogram; ++k) count[k] += count[histogram + k];
    Key *from = key.data(), *to = other.data();
    for (int d = 0; d < digits; ++d) {
        std::uint32_t* c = count.data() + static_cast<size_t>(d) * kBuckets;
        if (std::find(c, c + kBuckets, static_cast<std::uint32_t>(nv)) != c + kBuckets) continue;  // one value
        std::uint32_t sum = 0;
        for (int k = 0; k < kBuckets; ++k) sum += std::exchange(c[k], sum);
        for (int i = 0; i < nv; ++i) {
            const Key k = from[i];
            to[c[digit(k.code, d)]++] = k;
        }
        std::swap(from, to);
    }
    for (int i = 0; i < nv;) {
        int j = i + 1;
        while (j < nv && (from[j].code >> low) == (from[i].code >> low)) ++j;
        if (j - i > 1) std::sort(from + i, from + j, less);
        i = j;
    }
    for (int i = 0; i < nv; ++i) order[i] = from[i].v;
    return order;
}

namespace {

LocalMesh::LocalMesh(const std::vector<double>& V, std::vector<int> order_, const ScratchArray<int>& E,
                     ScratchArray<double>&& measure, int measure_stride, int threads)
    : nv(static_cast<int>(V.size() / 3)),
      order(std::move(order_)),
      xyz(V.data()),
      own_xyz(0),
      m(0),
      m_stride(kTensorComponents),
      offsets(static_cast<size_t>(nv) + 1),
      adj(E.size())
{
    // In the canonical numbering the Morton order is the identity: the positions are read from V
    // and the measure is taken over as it is, rows and all, rather than copied (at 2.4M vertices
    // the copies were 180 MiB of stage 1's peak memory).
    bool identity = true;
    for (int i = 0; i < nv && identity; ++i) identity = order[i] == i;
    const double* from_measure = measure.data();
    if (identity) {
        m = std::move(measure);
        m_stride = measure_stride;
        // On a large mesh the rows are packed to their kTensorComponents values in place and the
        // memory of the rest goes back (2 of stage 1's 8 values a vertex: 36 MiB of its peak at
        // 2.4M vertices); not on smaller ones, where the pass would cost time and save little.
        if (m_stride > kTensorComponents && m.size() * sizeof(double) >= kPackRowsBytes) {
            double* d = m.data();
            for (size_t v = 0; v < static_cast<size_t>(nv); ++v)  // row v moves down: never over a later one
                std::memmove(d + kTensorComponents * v, d + m_stride * v, kTensorComponents * sizeof(double));
            m.shrink(static_cast<size_t>(kTensorComponents) * nv);
            m_stride = kTensorComponents;
        }
    } else {
        m = ScratchArray<double>(static_cast<size_t>(kTensorComponents) * nv);
        own_xyz = ScratchArray<double>(3 * static_cast<size_t>(nv));
        xyz = own_xyz.data();
    }
    const size_t ne = E.size() / 2;
    ScratchArray<int> rank(identity ? 0 : nv), fill(nv);  // rank: old index -> new index
    if (!identity)
        for (int i = 0; i < nv; ++i) rank[order[i]] = i;
    const auto renumbered = [&](int v) { return identity ? v : rank[v]; };
    auto copy = [&]() {
        if (identity) return;
        for (int i = 0; i < nv; ++i) {
            const int v = order[i];
            std::copy(V.data() + 3 * v, V.data() + 3 * v + 3, own_xyz.data() + 3 * static_cast<size_t>(i));
            const double* from = from_measure + static_cast<size_t>(measure_stride) * v;
            std::copy(from, from + kTensorComponents, m.data() + static_cast<size_t>(kTensorComponents) * i);
        }
    };
    // adjacency_from_edges of the renumbered edges, without storing them renumbered: the same
    // rows, in the same order.
    auto adjacency = [&]() {
        std::fill(offsets.data(), offsets.data() + nv + 1, 0);
        for (size_t k = 0; k < 2 * ne; ++k) ++offsets[renumbered(E[k]) + 1];
        for (int v = 0; v < nv; ++v) offsets[v + 1] += offsets[v];
        std::copy(offsets.data(), offsets.data() + nv, fill.data());
        for (size_t e = 0; e < ne; ++e) {
            const int u = renumbered(E[2 * e]), w = renumbered(E[2 * e + 1]);
            adj[fill[u]++] = w;
            adj[fill[w]++] = u;
        }
    };
    parallel_invoke(nv >= kParallelMinimum ? threads : 1, copy, adjacency);
    if (identity)
        std::vector<int>().swap(order);  // the identity, not stored
    else
        measure.release();  // copied: its memory goes before the search's
}

// The clusters: runs of consecutive (Morton) vertices, cluster k the vertices
// [starts[k], starts[k + 1]), each as long as its bounding box's diagonal stays within
// kClusterDiagonal r, of at most kCluster vertices. A larger cluster shares its search among more
// balls but gathers more points for each of them; 3 r (22 vertices and 120 points gathered per
// cluster on average at the default scale) measured best, against 2 r, 2.5 r and 3.5 r, and
// against clusters grown breadth first along the mesh (10 vertices, with 75 points gathered,
// at the cost of a search over the mesh that took a tenth of the bending). A function of the
// mesh alone (not of the threads).
constexpr int kCluster = 48;
constexpr double kClusterDiagonal = 3.0;

std::vector<int> make_clusters(const LocalMesh& L, double r)
{
    const int nv = L.nv;
    const double D2 = kClusterDiagonal * r * kClusterDiagonal * r;
    const double* X = L.xyz;
    std::vector<int> starts;
    starts.reserve(nv / 8 + 2);
    for (int c = 0; c < nv;) {
        starts.push_back(c);
        double lo[3] = {X[3 * c], X[3 * c + 1], X[3 * c + 2]}, hi[3] = {lo[0], lo[1], lo[2]};
        int e = c + 1;
        for (; e < nv && e - c < kCluster; ++e) {
            double l[3], h[3], d2 = 0;
            for (int k = 0; k < 3; ++k) {
                l[k] = std::min(lo[k], X[3 * e + k]);
                h[k] = std::max(hi[k], X[3 * e + k]);
                d2 += (h[k] - l[k]) * (h[k] - l[k]);
            }
            if (d2 > D2) break;
            std::copy(l, l + 3, lo);
            std::copy(h, h + 3, hi);
        }
        c = e;
    }
    starts.push_back(nv);
    return starts;
}

// Q[j] = 1 - |p_j - v|^2 / r^2 (inv = 1 / r^2) for the points p_j = (X[j], Y[j], Z[j]), j < n
// (the arrays padded to a multiple of 4 with points at infinity), and bit j of `inside` set where
// Q[j] > 0. The compilers leave this loop scalar, because of the mask, so it is written with
// SSE2 (two points at a time, part of every x86-64) and with AVX2 (four, where the processor
// has it); the same operations in the same order in every version, without fused multiply-adds,
// so the same results to the bit.
#if !defined(__SSE2__)
void kernel_terms_scalar(const double* X, const double* Y, const double* Z, size_t n, double xv, double yv, double zv,
                         double inv, double* Q, std::uint64_t* inside)
{
    for (size_t j = 0; j < n; ++j) {
        const double dx = X[j] - xv, dy = Y[j] - yv, dz = Z[j] - zv;
        Q[j] = 1.0 - (dx * dx + dy * dy + dz * dz) * inv;
        inside[j / 64] |= std::uint64_t(Q[j] > 0) << (j % 64);
    }
}
#else
void kernel_terms_sse2(const double* X, const double* Y, const double* Z, size_t n, double xv, double yv, double zv,
                       double inv, double* Q, std::uint64_t* inside)
{
    const __m128d vx = _mm_set1_pd(xv), vy = _mm_set1_pd(yv), vz = _mm_set1_pd(zv);
    const __m128d vinv = _mm_set1_pd(inv), one = _mm_set1_pd(1.0), zero = _mm_setzero_pd();
    for (size_t j = 0; j < n; j += 2) {
        const __m128d dx = _mm_sub_pd(_mm_loadu_pd(X + j), vx);
        const __m128d dy = _mm_sub_pd(_mm_loadu_pd(Y + j), vy);
        const __m128d dz = _mm_sub_pd(_mm_loadu_pd(Z + j), vz);
        const __m128d d2 = _mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)), _mm_mul_pd(dz, dz));
        const __m128d q = _mm_sub_pd(one, _mm_mul_pd(d2, vinv));
        _mm_storeu_pd(Q + j, q);
        inside[j / 64] |= static_cast<std::uint64_t>(_mm_movemask_pd(_mm_cmpgt_pd(q, zero))) << (j % 64);
    }
}
#endif

#if defined(__GNUC__) && defined(__x86_64__)
#define FEATREG_KERNEL_TERMS_AVX2 1
__attribute__((target("avx2"))) void kernel_terms_avx2(const double* X, const double* Y, const double* Z, size_t n,
                                                       double xv, double yv, double zv, double inv, double* Q,
                                                       std::uint64_t* inside)
{
    const __m256d vx = _mm256_set1_pd(xv), vy = _mm256_set1_pd(yv), vz = _mm256_set1_pd(zv);
    const __m256d vinv = _mm256_set1_pd(inv), one = _mm256_set1_pd(1.0), zero = _mm256_setzero_pd();
    for (size_t j = 0; j < n; j += 4) {
        const __m256d dx = _mm256_sub_pd(_mm256_loadu_pd(X + j), vx);
        const __m256d dy = _mm256_sub_pd(_mm256_loadu_pd(Y + j), vy);
        const __m256d dz = _mm256_sub_pd(_mm256_loadu_pd(Z + j), vz);
        const __m256d d2 =
            _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz));
        const __m256d q = _mm256_sub_pd(one, _mm256_mul_pd(d2, vinv));
        _mm256_storeu_pd(Q + j, q);
        const int mask = _mm256_movemask_pd(_mm256_cmp_pd(q, zero, _CMP_GT_OQ));
        inside[j / 64] |= static_cast<std::uint64_t>(mask) << (j % 64);
    }
}
#endif

using KernelTerms = void (*)(const double*, const double*, const double*, size_t, double, double, double, double,
                             double*, std::uint64_t*);

KernelTerms pick_kernel_terms()
{
#if defined(FEATREG_KERNEL_TERMS_AVX2)
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx2")) return kernel_terms_avx2;
#endif
#if defined(__SSE2__)
    return kernel_terms_sse2;
#else
    return kernel_terms_scalar;
#endif
}

// The kernel sums of the vertices of clusters [begin, end) (make_clusters). One search, from
// all the vertices of a cluster at once, gathers the vertices within r + rho of its centre c (the
// middle of its bounding box; rho: the cluster's largest distance from c) that are connected to
// the cluster through such vertices, into compact arrays with their own adjacency, as bit sets:
// they hold the ball of every vertex of the cluster. Each vertex then searches its ball in those
// arrays (the vertices within r connected to it within r, the rule of the header, whatever the
// clusters), a front of bits at a time. One search per vertex through the whole mesh's arrays
// costs about 3x more (it misses the cache on most neighbours), and one over the compact arrays
// by a queue 1.4x more.
class ClusterSums
{
    static constexpr int K = kTensorComponents;  // values per vertex

public:
    ClusterSums(const LocalMesh& L, const std::vector<int>& starts, double r, double scale)
        : L_(L), starts_(starts), r_(r), scale_(scale), mark_(L.nv), kernel_terms_(pick_kernel_terms())
    {
        std::fill(mark_.data(), mark_.data() + L.nv, Mark{-1, -1});
    }

    // The sums of the clusters [begin, end), times `scale`, into out: K values per vertex in the
    // input's numbering (each vertex written by its cluster only).
    void run(int begin, int end, double* out)
    {
        for (int k = begin; k < end; ++k) {
            const int c = starts_[k], size = starts_[k + 1] - c;
            gather(c, size);
            for (int i = 0; i < size; ++i) {
                const size_t v = L_.order.empty() ? c + i : L_.order[c + i];
                ball_sum(i, out + static_cast<size_t>(K) * v);
            }
        }
    }

private:
    const double* at(int v) const { return L_.xyz + 3 * v; }

    static double dist2(const double* a, const double* b)
    {
        const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
        return dx * dx + dy * dy + dz * dz;
    }

    // The points within r + rho of the centre connected to the cluster [c, c + size) (the
    // cluster's vertices first, in order), as x_, y_, z_, m_ and their adjacency as bit sets
    // (bits_), in one pass: a point's compact index is decided when it is first met, so the
    // neighbours of each point are known when it leaves the queue. mark_ holds per vertex the
    // first vertex c of the last cluster that met it and its compact index (-1 for a point met but
    // outside), side by side so that a neighbour costs one cache miss. The loop over the
    // neighbours has no branch but its own: whether a neighbour is new and whether it is inside
    // are as likely as not, and mispredicted branches on them cost more than the stores done in
    // vain. A cluster that gathers more than kMaxBitPoints points gets the compressed rows of
    // the plain search instead (compact_rows).
    void gather(int c, int size)
    {
        // The centre: the middle of the cluster's bounding box, so that rho is at most half its
        // diagonal (from its first vertex, up to the whole diagonal): fewer points gathered.
        double lo[3], hi[3];
        for (int k = 0; k < 3; ++k) lo[k] = hi[k] = at(c)[k];
        for (int v = c + 1; v < c + size; ++v)
            for (int k = 0; k < 3; ++k) {
                lo[k] = std::min(lo[k], at(v)[k]);
                hi[k] = std::max(hi[k], at(v)[k]);
            }
        const double pc[3] = {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
        double rho2 = 0;
        for (int v = c; v < c + size; ++v) rho2 = std::max(rho2, dist2(at(v), pc));
        const double R = r_ + std::sqrt(rho2), R2 = R * R;
        const double cx = pc[0], cy = pc[1], cz = pc[2];
        reserve(size);
        int n = 0;
        for (int i = 0; i < size; ++i) {
            mark_[c + i] = Mark{c, i};
            queue_[n++] = c + i;
        }
        const int* offsets = L_.offsets.data();
        const int* adj = L_.adj.data();
        const double* X = L_.xyz;
        Mark* mark = mark_.data();
        for (int head = 0; head < n; ++head) {
            const int u = queue_[head];
            const int* nb = adj + offsets[u];
            const int degree = offsets[u + 1] - offsets[u];
            if (n + degree > capacity_) reserve(n + degree);
            int* queue = queue_.data();
            std::uint64_t* row = bits_.data() + kRowWords * head;
            std::fill(row, row + kRowWords, 0);
            for (int k = 0; k < degree; ++k) {
                const int w = nb[k];
                const Mark mw = mark[w];
                const double* p = X + 3 * w;
                const double dx = p[0] - cx, dy = p[1] - cy, dz = p[2] - cz;
                const int fresh = mw.cluster != c;
                const int inside = dx * dx + dy * dy + dz * dz < R2;
                // slot = fresh ? (inside ? n : -1) : mw.slot, in arithmetic (compilers turn the
                // conditional expression into a branch)
                const int slot = (((n + 1) * inside - 1) & -fresh) | (mw.slot & (fresh - 1));
                mark[w] = Mark{c, slot};
                queue[n] = w;  // kept only if new and inside
                n += fresh & inside;
                row[(slot >> 6) & (kRowWords - 1)] |= std::uint64_t(slot >= 0) << (slot & 63);
            }
        }
        n_ = n;
        // The gathered points' coordinates and measures, padded to fours with points at infinity
        // (outside every ball) for the loop over groups of points of kernel_terms.
        for (int j = 0; j < n; ++j) {
            const double* p = X + 3 * queue_[j];
            x_[j] = p[0];
            y_[j] = p[1];
            z_[j] = p[2];
            const double* mp = L_.m.data() + static_cast<size_t>(L_.m_stride) * queue_[j];
            std::copy(mp, mp + K, m_.data() + static_cast<size_t>(K) * j);
        }
        for (int j = n; j < n + 3; ++j) {
            x_[j] = std::numeric_limits<double>::infinity();
            y_[j] = z_[j] = 0.0;
            std::fill(m_.data() + static_cast<size_t>(K) * j, m_.data() + static_cast<size_t>(K) * (j + 1), 0.0);
        }
        // The bit sets serve the searches of ball_sum when they fit (words_ words per point; 0
        // when the cluster gathered too many points, which then use the plain search).
        words_ = static_cast<size_t>(n) <= kMaxBitPoints ? (n + 63) / 64 : 0;
        if (!words_) compact_rows();
    }

    // The gathered points' adjacency in compressed rows (adj_offsets_, adj_), for the plain
    // search, and its stamps reset.
    void compact_rows()
    {
        adj_offsets_.assign(1, 0);
        adj_.clear();
        for (size_t i = 0; i < n_; ++i) {
            const int u = queue_[i];
            for (int k = L_.offsets[u]; k < L_.offsets[u + 1]; ++k) {
                const int slot = mark_[L_.adj[k]].slot;  // the marks are this cluster's
                if (slot >= 0) adj_.push_back(slot);
            }
            adj_offsets_.push_back(static_cast<int>(adj_.size()));
        }
        seen_.assign(n_, 0);
        stamp_ = 0;
    }

    // Room for `points` gathered points, and the padding of gather.
    void reserve(int points)
    {
        if (points <= capacity_) return;
        capacity_ = std::max(2 * capacity_, points);
        const size_t room = static_cast<size_t>(capacity_) + 4;
        queue_.resize(room);
        x_.resize(room);
        y_.resize(room);
        z_.resize(room);
        m_.resize(K * room);
        q_.resize(room);
        bits_.resize(kRowWords * room);
    }

    // out[0, K) = scale_ times the sum over the points p of the ball of the gathered point i
    // (those within r connected to it within r) of k(|p - x_i| / r) m(p), k(t) = (1 - t^2)^2.
    void ball_sum(int i, double* out)
    {
        switch (words_) {  // the word count as a constant, so that the loops over words unroll
            case 1:
                return ball_sum_bits<1>(i, out);
            case 2:
                return ball_sum_bits<2>(i, out);
            case 3:
                return ball_sum_bits<3>(i, out);
            case 4:
                return ball_sum_bits<4>(i, out);
            case 5:
                return ball_sum_bits<5>(i, out);
            case 6:
                return ball_sum_bits<6>(i, out);
            case 7:
                return ball_sum_bits<7>(i, out);
            case 8:
                return ball_sum_bits<8>(i, out);
            default:
                return ball_sum_search(i, out);
        }
    }

    // ball_sum with the search on bit sets: the points within r (a mask; 1 - t^2 of every point
    // in q_, one loop over the compact coordinates), then fronts grown by OR-ing the neighbour
    // sets of the front, kept within the mask. The same points as ball_sum_search, summed in
    // increasing gathered order.
    template <size_t W>
    void ball_sum_bits(int i, double* out)
    {
        static_assert(W >= 1 && W <= kRowWords);
        const size_t n = n_;
        const double xv = x_[i], yv = y_[i], zv = z_[i];
        const double inv = 1.0 / (r_ * r_);
        std::uint64_t inside[kRowWords] = {}, reached[kRowWords] = {}, front[kRowWords] = {}, next[kRowWords];
        const double *X = x_.data(), *Y = y_.data(), *Z = z_.data();
        double* Q = q_.data();
        kernel_terms_(X, Y, Z, n, xv, yv, zv, inv, Q, inside);
        reached[i / 64] = front[i / 64] = std::uint64_t(1) << (i % 64);
        for (bool any = true; any;) {
            std::fill(next, next + W, 0);
            for (size_t w = 0; w < W; ++w)
                for (std::uint64_t f = front[w]; f; f &= f - 1) {
                    const std::uint64_t* a = &bits_[(64 * w + __builtin_ctzll(f)) * kRowWords];
                    for (size_t k = 0; k < W; ++k) next[k] |= a[k];
                }
            any = false;
            for (size_t k = 0; k < W; ++k) {
                front[k] = next[k] & inside[k] & ~reached[k];
                reached[k] |= front[k];
                any = any || front[k];
            }
        }
        double sum[K] = {};
        const double* M = m_.data();
        for (size_t w = 0; w < W; ++w)
            for (std::uint64_t b = reached[w]; b; b &= b - 1) {
                const size_t j = 64 * w + __builtin_ctzll(b);
                const double k = Q[j] * Q[j];
                for (int c = 0; c < K; ++c) sum[c] += k * M[K * j + c];
            }
        for (int k = 0; k < K; ++k) out[k] = sum[k] * scale_;
    }

    void ball_sum_search(int i, double* out)
    {
        const double xv = x_[i], yv = y_[i], zv = z_[i];
        const double inv = 1.0 / (r_ * r_);
        if (++stamp_ == 0) {  // the stamps wrapped: clear them
            std::fill(seen_.begin(), seen_.end(), 0);
            stamp_ = 1;
        }
        double sum[K];
        for (int c = 0; c < K; ++c) sum[c] = m_[K * i + c];
        local_.clear();
        local_.push_back(i);
        seen_[i] = stamp_;
        for (size_t head = 0; head < local_.size(); ++head) {
            const int u = local_[head];
            for (int k = adj_offsets_[u]; k < adj_offsets_[u + 1]; ++k) {
                const int w = adj_[k];
                if (seen_[w] == stamp_) continue;
                seen_[w] = stamp_;
                const double dx = x_[w] - xv, dy = y_[w] - yv, dz = z_[w] - zv;
                const double q = 1.0 - (dx * dx + dy * dy + dz * dz) * inv;
                if (q <= 0) continue;
                for (int c = 0; c < K; ++c) sum[c] += q * q * m_[K * w + c];
                local_.push_back(w);
            }
        }
        for (int k = 0; k < K; ++k) out[k] = sum[k] * scale_;
    }

    struct Mark {
        int cluster, slot;
    };
    const LocalMesh& L_;
    const std::vector<int>& starts_;
    const double r_, scale_;
    ScratchArray<Mark> mark_;
    const KernelTerms kernel_terms_;
    std::vector<int> queue_;
    std::vector<double> x_, y_, z_, m_, q_;
    std::vector<int> adj_offsets_, adj_, local_;
    std::vector<std::uint32_t> seen_;
    std::uint32_t stamp_ = 0;
    // Bit sets of up to kMaxBitPoints points, kRowWords words a row (a cache line).
    static constexpr size_t kMaxBitPoints = 512, kRowWords = kMaxBitPoints / 64;
    size_t n_ = 0, words_ = 0;
    int capacity_ = 0;
    std::vector<std::uint64_t> bits_;
};

}  // namespace

ScratchArray<double> curvature_tensor_at_scale(const std::vector<double>& V, ScratchArray<int> edge_vertices,
                                               ScratchArray<double> measure, int measure_stride, double radius,
                                               int threads, std::vector<int> order)
{
    constexpr int K = kTensorComponents;
    const int nv = static_cast<int>(V.size() / 3);
    if (order.size() != static_cast<size_t>(nv)) order = morton_order(V);
    const LocalMesh L(V, std::move(order), edge_vertices, std::move(measure), measure_stride, threads);
    // L holds the adjacency: the edges go before the search's memory (on a large mesh the peak of
    // stage 1 is here).
    edge_vertices.release();
    const std::vector<int> starts = make_clusters(L, radius);
    const int nc = static_cast<int>(starts.size() - 1);
    ScratchArray<double> out(static_cast<size_t>(K) * nv);  // every value written by its vertex's cluster
    // Blocks of clusters taken in turn, so that each thread gets dense and sparse parts of the
    // mesh alike.
    constexpr int kBlock = 256;
    threads = std::max(1, std::min(threads, nc / kBlock + 1));
    auto run = [&](int t) {
        ClusterSums sums_of(L, starts, radius, 15.0 / (16.0 * radius));
        for (int b = t * kBlock; b < nc; b += threads * kBlock) sums_of.run(b, std::min(nc, b + kBlock), out.data());
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(run, t);
    run(0);
    for (auto& th : pool) th.join();
    return out;
}

void tensor_parts(const double* t, double& positive, double& negative)
{
    Eigen::Matrix3d A;
    A << t[0], t[3], t[4], t[3], t[1], t[5], t[4], t[5], t[2];
    // The iterative solver (accurate to round-off of the largest eigenvalue), not the closed
    // form, whose error near repeated eigenvalues would break the invariance under rotations.
    const Eigen::Vector3d lambda =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(A, Eigen::EigenvaluesOnly).eigenvalues();
    positive = negative = 0;
    for (int k = 0; k < 3; ++k) (lambda[k] > 0 ? positive : negative) += std::abs(lambda[k]);
}

}  // namespace featreg
