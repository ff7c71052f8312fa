// The sort behind for_each_edge (mesh_topology.h): the half-edges of a triangle mesh grouped by
// their smaller vertex and, within a vertex, ordered by (larger vertex, corner), so that the
// half-edges of each undirected edge are adjacent and the edges come in increasing order of
// (smaller vertex, larger vertex).
//
// The half-edges are sorted by their smaller vertex with a cache-conscious two-level counting sort:
// first their corners are partitioned into blocks of 4096 vertices (a few hundred sequential write
// streams), then each block's half-edges, small enough for the L2 cache, are counting-sorted by
// vertex (with the counts per
// vertex taken in the first pass over the faces). A direct scatter into per-vertex buckets misses
// the cache on every half-edge and is several times slower on meshes with a million vertices;
// while the half-edges fit in the last-level cache (8 MB: some 80K vertices) that direct scatter
// is the cheaper one and is used, up to kDirectScatterMaxBytes (-5% of stage 1 at 35K and 67K). The half-edges of one
// vertex are then sorted by (larger vertex, corner): by rank (each key counts the smaller keys, no branches to
// mispredict) for the usual handful of them, by insertion above 16 (sort_by_key).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "scratch.h"

#if defined(__unix__)
#include <unistd.h>
#endif

namespace featreg::edge_sort {

// The size of the last-level (L3) cache as the C library reports it, 4 MB where it does not.
inline std::size_t last_level_cache_bytes()
{
    static const std::size_t bytes = [] {
        long l3 = -1;
#if defined(_SC_LEVEL3_CACHE_SIZE)
        l3 = sysconf(_SC_LEVEL3_CACHE_SIZE);
#endif
        return l3 > 0 ? static_cast<std::size_t>(l3) : std::size_t(4) << 20;
    }();
    return bytes;
}

// The most that the direct scatter may stage (16 bytes per half-edge, and 16 per vertex for its
// fill and end positions, where the two-level sort stages 4 per half-edge): a virtual machine may
// report its host's whole last-level cache (hundreds of MB), under which the 14.4M half-edges of a
// 2.4M-vertex mesh were scattered directly, 230 MB for the topology of stages 2-4 and 270 MB for
// stage 1's two halves side by side, which made the all-stages filter's peak memory there. Above
// it, the two-level sort took some 10% longer in runs of the sort alone at 1M vertices.
constexpr std::size_t kDirectScatterMaxBytes = std::size_t(64) << 20;

// Where the direct scatter is used: up to the last-level cache, within kDirectScatterMaxBytes.
inline std::size_t direct_scatter_bytes()
{
    return std::min(last_level_cache_bytes(), kDirectScatterMaxBytes);
}

// The half-edge from corner k to corner k + 1 of face f.
struct HalfEdge {
    int small;          // the smaller vertex
    int opposite;       // 2 * (vertex at corner k + 2) + (1 if the face walks small -> other)
    std::uint64_t key;  // (larger vertex << 32) | corner, where corner = 3 * face + k
    int other() const { return static_cast<int>(key >> 32); }
    int face() const { return static_cast<int>(key & 0xffffffffu) / 3; }
};

// The half-edge of corner k of face f of the triangles F.
inline HalfEdge half_edge(const std::vector<int>& F, int f, int k)
{
    const int a = F[3 * f + k], b = F[3 * f + (k + 1) % 3];
    return HalfEdge{std::min(a, b), 2 * F[3 * f + (k + 2) % 3] + (a < b),
                    (static_cast<std::uint64_t>(std::max(a, b)) << 32) | static_cast<std::uint32_t>(3 * f + k)};
}

// The half-edges [lo, hi) sorted by key (the keys are distinct): up to 16 by rank into `out`
// (room for 16), without branches; more by insertion in place. Returns where the sorted run starts
// (`out` or lo), of the same length.
inline HalfEdge* sort_by_key(HalfEdge* lo, HalfEdge* hi, HalfEdge* out)
{
    const long k = hi - lo;
    if (k <= 16) {
        for (long i = 0; i < k; ++i) {
            int rank = 0;
            for (long j = 0; j < k; ++j) rank += lo[j].key < lo[i].key;
            out[rank] = lo[i];
        }
        return out;
    }
    for (HalfEdge* x = lo + 1; x < hi; ++x) {
        const HalfEdge h = *x;
        HalfEdge* q = x;
        for (; q > lo && q[-1].key > h.key; --q) *q = q[-1];
        *q = h;
    }
    return lo;
}

// The memory of the sort per half-edge beyond the last-level cache: the corner that its first
// level stages (the second sorts one block of vertices at a time, in the cache).
constexpr std::size_t kStagedBytes = sizeof(int);

// Which half-edges sort_half_edges takes: those whose smaller vertex is in [small_lo, small_hi)
// and whose larger vertex is at least large_lo (all of them by default). A range of the smaller
// vertex splits the edges into parts that can be enumerated in parallel, in order within each.
struct HalfEdgeRange {
    int small_lo = 0, small_hi = -1;  // small_hi -1: nv
    int large_lo = 0;
};

// Calls group(v, first, last) for every vertex v in [range.small_lo, range.small_hi) in
// increasing order, [first, last) its half-edges of the range (those whose smaller vertex is v)
// sorted by key. Faces must reference vertices in [0, nv). The half-edges are scattered by vertex
// in one pass when they take at most `one_level_bytes` (direct_scatter_bytes), else by the
// two-level sort (see above). O(nv + nf).
template <class Group>
void sort_half_edges(int nv, const std::vector<int>& F, Group&& group,
                     std::size_t one_level_bytes = direct_scatter_bytes(), HalfEdgeRange range = {})
{
    constexpr int kBlockBits = 12;
    const int nf = static_cast<int>(F.size() / 3);
    const int vlo = std::max(range.small_lo, 0);
    const int vn = std::max((range.small_hi < 0 ? nv : std::min(range.small_hi, nv)) - vlo, 0);
    const long parts = (static_cast<long>(vn) >> kBlockBits) + 1;
    std::vector<size_t> part_start(parts + 1, 0);
    std::vector<int> vcount(static_cast<size_t>(vn), 0);  // half-edges per smaller vertex - vlo
    // Whether the half-edge between a and b is in the range; m becomes its smaller vertex - vlo
    // (one unsigned comparison for the smaller vertex).
    auto taken = [&](int a, int b, int& m) {
        m = std::min(a, b) - vlo;
        return static_cast<unsigned>(m) < static_cast<unsigned>(vn) && std::max(a, b) >= range.large_lo;
    };
    for (int f = 0; f < nf; ++f)
        for (int k = 0; k < 3; ++k) {
            int m;
            if (!taken(F[3 * f + k], F[3 * f + (k + 1) % 3], m)) continue;
            ++part_start[(m >> kBlockBits) + 1];
            ++vcount[m];
        }
    for (long p = 0; p < parts; ++p) part_start[p + 1] += part_start[p];
    const size_t nh = part_start[parts];
    // The vertices [vlo, vhi), whose half-edges are in `data` grouped by vertex, vertex v's ending
    // at end[v - vlo].
    HalfEdge sorted[16];
    // The vertices [lo, hi) (relative to vlo), whose half-edges are in `data` grouped by vertex,
    // vertex v's ending at end[v - lo].
    auto group_vertices = [&](HalfEdge* data, int lo, int hi, const size_t* end) {
        size_t first = 0;
        for (int v = lo; v < hi; ++v) {
            HalfEdge* from = data + first;
            HalfEdge* to = data + end[v - lo];
            first = end[v - lo];
            const HalfEdge* s = sort_by_key(from, to, sorted);
            group(vlo + v, s, s + (to - from));
        }
    };
    if (nh * sizeof(HalfEdge) <= one_level_bytes) {
        // Few enough half-edges for the cache: scattered by vertex straight away.
        ScratchArray<HalfEdge> staged(nh);
        std::vector<size_t> fill(vn), end(vn);
        size_t at = 0;
        for (int v = 0; v < vn; ++v) {
            fill[v] = at;
            at += vcount[v];
            end[v] = at;
        }
        for (int f = 0; f < nf; ++f)
            for (int k = 0; k < 3; ++k) {
                int m;
                if (taken(F[3 * f + k], F[3 * f + (k + 1) % 3], m)) staged[fill[m]++] = half_edge(F, f, k);
            }
        group_vertices(staged.data(), 0, vn, end.data());
        return;
    }
    // The first level stages corners (3 * face + k), not half-edges: a quarter of the memory, and
    // of the fresh pages that the kernel clears for it (a tenth of stage 1 at 1M vertices with
    // the half-edges), and the second level reads each block's faces in increasing order.
    ScratchArray<int> staged(nh);
    {
        std::vector<size_t> fill(part_start.begin(), part_start.end() - 1);
        for (int f = 0; f < nf; ++f)
            for (int k = 0; k < 3; ++k) {
                int m;
                if (taken(F[3 * f + k], F[3 * f + (k + 1) % 3], m)) staged[fill[m >> kBlockBits]++] = 3 * f + k;
            }
    }
    std::vector<HalfEdge> block;
    std::vector<size_t> pos(static_cast<size_t>(1) << kBlockBits), end(static_cast<size_t>(1) << kBlockBits);
    for (long p = 0; p < parts; ++p) {
        const int lo = static_cast<int>(p << kBlockBits);
        const int hi = std::min<long>(vn, lo + (1L << kBlockBits));
        const size_t base = part_start[p], count = part_start[p + 1] - base;
        block.resize(count);
        size_t at = 0;
        for (int v = lo; v < hi; ++v) {
            pos[v - lo] = at;
            at += vcount[v];
            end[v - lo] = at;
        }
        for (size_t i = 0; i < count; ++i) {
            const int c = staged[base + i];
            const HalfEdge h = half_edge(F, c / 3, c % 3);
            block[pos[h.small - vlo - lo]++] = h;
        }
        group_vertices(block.data(), lo, hi, end.data());
    }
}

}  // namespace featreg::edge_sort
