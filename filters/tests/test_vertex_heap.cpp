// VertexHeap (filters/core/vertex_heap.h) against an ordered set of (key, vertex) pairs.
#include <gtest/gtest.h>

#include <random>
#include <set>
#include <utility>
#include <vector>

#include "vertex_heap.h"

using featreg::VertexHeap;

TEST(VertexHeap, PopsInOrderOfKeyThenIndex)
{
    VertexHeap heap(6);
    EXPECT_TRUE(heap.empty());
    for (int v : {4, 1, 5, 0, 3, 2}) heap.push(v, v % 2 ? 1.0 : 2.0);  // ties within each key
    EXPECT_TRUE(heap.contains(3));
    std::vector<int> order;
    while (!heap.empty()) order.push_back(heap.pop());
    EXPECT_EQ(order, (std::vector<int>{1, 3, 5, 0, 2, 4}));
    EXPECT_FALSE(heap.contains(3));
}

TEST(VertexHeap, DecreaseKeyMovesAVertexForward)
{
    VertexHeap heap(3);
    heap.push(0, 3.0);
    heap.push(1, 2.0);
    heap.push(2, 1.0);
    heap.push(0, 0.5);  // decrease-key: 0 is in the heap once
    EXPECT_EQ(heap.pop(), 0);
    EXPECT_EQ(heap.pop(), 2);
    EXPECT_EQ(heap.pop(), 1);
    EXPECT_TRUE(heap.empty());
}

TEST(VertexHeap, RandomPushesDecreasesAndPopsMatchAnOrderedSet)
{
    const int n = 500;
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> vertex(0, n - 1), key(0, 40), action(0, 3);  // few keys: many ties
    VertexHeap heap(n);
    std::set<std::pair<double, int>> ref;
    std::vector<double> in(n, -1);  // the key of each vertex in the reference, -1 outside
    for (int step = 0; step < 20000; ++step) {
        if (action(rng) == 0 && !ref.empty()) {
            const int v = heap.pop();
            ASSERT_EQ(v, ref.begin()->second);
            ref.erase(ref.begin());
            in[v] = -1;
            continue;
        }
        const int v = vertex(rng);
        const double k = key(rng);
        if (in[v] >= 0 && k >= in[v]) continue;  // only decreases
        if (in[v] >= 0) ref.erase({in[v], v});
        ref.insert({k, v});
        in[v] = k;
        heap.push(v, k);
        ASSERT_TRUE(heap.contains(v));
    }
    while (!ref.empty()) {
        ASSERT_EQ(heap.pop(), ref.begin()->second);
        ref.erase(ref.begin());
    }
    EXPECT_TRUE(heap.empty());
}
