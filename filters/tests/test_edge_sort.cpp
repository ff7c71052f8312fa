// The half-edge sort behind for_each_edge (filters/core/edge_sort.h) against std::sort.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <random>
#include <tuple>
#include <vector>

#include "edge_sort.h"
#include "test_meshes.h"

using namespace featreg;
using edge_sort::HalfEdge;

namespace {

bool same(const HalfEdge& a, const HalfEdge& b)
{
    return a.small == b.small && a.opposite == b.opposite && a.key == b.key;
}

// What sort_half_edges gives, as (vertex, its sorted half-edges) in call order.
std::vector<std::pair<int, std::vector<HalfEdge>>> sorted_groups(int nv, const std::vector<int>& F,
                                                                 std::size_t one_level_bytes,
                                                                 edge_sort::HalfEdgeRange range = {})
{
    std::vector<std::pair<int, std::vector<HalfEdge>>> groups;
    edge_sort::sort_half_edges(
        nv, F,
        [&](int v, const HalfEdge* lo, const HalfEdge* hi) {
            groups.push_back({v, {lo, hi}});
        },
        one_level_bytes, range);
    return groups;
}

}  // namespace

TEST(EdgeSort, LastLevelCacheSizeIsPositiveAndFixed)
{
    EXPECT_GT(edge_sort::last_level_cache_bytes(), 0u);
    EXPECT_EQ(edge_sort::last_level_cache_bytes(), edge_sort::last_level_cache_bytes());
    // The direct scatter stays within its bound whatever cache the machine reports.
    EXPECT_LE(edge_sort::direct_scatter_bytes(), edge_sort::kDirectScatterMaxBytes);
    EXPECT_LE(edge_sort::direct_scatter_bytes(), edge_sort::last_level_cache_bytes());
}

TEST(EdgeSort, SortByKeyByRankAndByInsertion)
{
    std::mt19937_64 rng(5);
    HalfEdge out[16];
    for (int n = 0; n <= 40; ++n)  // up to 16 by rank into `out`, more by insertion in place
        for (int trial = 0; trial < 20; ++trial) {
            std::vector<HalfEdge> x(n);
            for (int i = 0; i < n; ++i) x[i] = {i, -i, (rng() >> 8) * 64 + static_cast<std::uint64_t>(i)};
            std::vector<HalfEdge> expected = x;
            std::sort(expected.begin(), expected.end(),
                      [](const HalfEdge& a, const HalfEdge& b) { return a.key < b.key; });
            const HalfEdge* s = edge_sort::sort_by_key(x.data(), x.data() + n, out);
            EXPECT_EQ(s == out, n <= 16);
            for (int i = 0; i < n; ++i) ASSERT_TRUE(same(s[i], expected[i])) << n << " " << i;
        }
}

TEST(EdgeSort, BothScattersGroupTheHalfEdgesByVertexInKeyOrder)
{
    // A 100 x 100 grid (10201 vertices: three blocks of the two-level sort) with its vertices
    // shuffled, so that the smaller and larger vertices of the half-edges are scattered.
    std::vector<int> perm;
    const test::Mesh m = test::permuted(test::grid(100, 100), perm, 11);
    const int nv = m.nv(), nf = static_cast<int>(m.F.size() / 3);
    std::vector<HalfEdge> all;
    for (int f = 0; f < nf; ++f)
        for (int k = 0; k < 3; ++k) all.push_back(edge_sort::half_edge(m.F, f, k));
    std::sort(all.begin(), all.end(),
              [](const HalfEdge& a, const HalfEdge& b) { return std::tie(a.small, a.key) < std::tie(b.small, b.key); });
    for (std::size_t one_level_bytes : {std::numeric_limits<std::size_t>::max(), std::size_t(0)}) {
        const auto groups = sorted_groups(nv, m.F, one_level_bytes);
        ASSERT_EQ(static_cast<int>(groups.size()), nv);
        std::size_t at = 0;
        for (int v = 0; v < nv; ++v) {
            ASSERT_EQ(groups[v].first, v);
            for (const HalfEdge& h : groups[v].second) {
                ASSERT_LT(at, all.size());
                ASSERT_TRUE(same(h, all[at++])) << "vertex " << v << ", one_level_bytes " << one_level_bytes;
            }
        }
        EXPECT_EQ(at, all.size());
    }
    // The half-edge of corner k of face f: its vertices, the opposite corner and the direction.
    const HalfEdge h = edge_sort::half_edge({4, 2, 7}, 0, 0);
    EXPECT_EQ(h.small, 2);
    EXPECT_EQ(h.other(), 4);
    EXPECT_EQ(h.face(), 0);
    EXPECT_EQ(h.opposite, 2 * 7 + 0);  // the face walks 4 -> 2, from the larger vertex
}

TEST(EdgeSort, ARangeGivesItsHalfEdgesInTheOrderOfTheWholeSort)
{
    // Stage 1 enumerates the edges in two parts in parallel: the smaller vertex below the middle,
    // the rest, and the edges that cross from the first part into the second. Each range gives
    // exactly its half-edges of the whole sort, in the same order, with either scatter.
    std::vector<int> perm;
    const test::Mesh m = test::permuted(test::grid(100, 100), perm, 11);
    const int nv = m.nv(), mid = nv / 2 + 7;
    const auto whole = sorted_groups(nv, m.F, std::numeric_limits<std::size_t>::max());
    const edge_sort::HalfEdgeRange ranges[] = {{0, mid, 0}, {mid, nv, 0}, {0, mid, mid}, {mid, -1, 0}};
    for (const edge_sort::HalfEdgeRange& range : ranges)
        for (std::size_t one_level_bytes : {std::numeric_limits<std::size_t>::max(), std::size_t(0)}) {
            std::vector<HalfEdge> expected, got;
            for (const auto& [v, hs] : whole)
                for (const HalfEdge& h : hs)
                    if (v >= range.small_lo && (range.small_hi < 0 || v < range.small_hi) &&
                        h.other() >= range.large_lo)
                        expected.push_back(h);
            int last = -1;
            for (const auto& [v, hs] : sorted_groups(nv, m.F, one_level_bytes, range)) {
                EXPECT_GT(v, last);
                last = v;
                EXPECT_GE(v, range.small_lo);
                got.insert(got.end(), hs.begin(), hs.end());
            }
            ASSERT_EQ(got.size(), expected.size()) << range.small_lo << " " << range.large_lo;
            for (std::size_t i = 0; i < got.size(); ++i) ASSERT_TRUE(same(got[i], expected[i])) << i;
        }
    // The two parts call every vertex once.
    EXPECT_EQ(sorted_groups(nv, m.F, 0, ranges[0]).size() + sorted_groups(nv, m.F, 0, ranges[1]).size(),
              static_cast<std::size_t>(nv));
}
