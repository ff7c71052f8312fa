// A priority queue of vertices for the ordered sweeps of stage 4 (filters/core/feature_curves.cpp):
// the fast marching of the distance to the region boundaries (fast_marching.h) and the peeling in
// ascending skeleton weight. Header-only so that its short methods inline into those loops.
#pragma once

#include <algorithm>
#include <vector>

namespace featreg {

// A min-heap of the vertices [0, n) ordered by (key, vertex index), each vertex in it at most once,
// with decrease-key. Ties in the key go to the smaller index, so that an ordered sweep does not
// depend on the order of insertion. Four children per node: fewer levels, and the children share
// a cache line.
class VertexHeap
{
public:
    // An empty heap for the vertices [0, n).
    explicit VertexHeap(int n) : at_(n, -1) {}
    bool empty() const { return heap_.empty(); }
    // Whether v is in the heap.
    bool contains(int v) const { return at_[v] >= 0; }
    // Inserts v with `key`, or sets its key to `key` if it is in the heap already. A key may only
    // be lowered (decrease-key); a larger key than the one in the heap breaks the order.
    void push(int v, double key)
    {
        int i = at_[v];
        if (i < 0) {
            i = static_cast<int>(heap_.size());
            heap_.push_back({key, v});
        }
        up(i, {key, v});
    }
    // Removes and returns the vertex of smallest (key, index). The heap must not be empty.
    int pop()
    {
        const int top = heap_[0].v;
        at_[top] = -1;
        const Node last = heap_.back();
        heap_.pop_back();
        if (!heap_.empty()) down(0, last);
        return top;
    }

private:
    struct Node {
        double key;
        int v;
    };
    static bool less(const Node& a, const Node& b) { return a.key < b.key || (a.key == b.key && a.v < b.v); }
    void place(int i, const Node& x)
    {
        heap_[i] = x;
        at_[x.v] = i;
    }
    void up(int i, const Node& x)
    {
        while (i > 0) {
            const int p = (i - 1) / 4;
            if (!less(x, heap_[p])) break;
            place(i, heap_[p]);
            i = p;
        }
        place(i, x);
    }
    void down(int i, const Node& x)
    {
        const int n = static_cast<int>(heap_.size());
        for (;;) {
            const int c = 4 * i + 1;
            if (c >= n) break;
            int best = c;
            for (int d = c + 1; d < std::min(c + 4, n); ++d)
                if (less(heap_[d], heap_[best])) best = d;
            if (!less(heap_[best], x)) break;
            place(i, heap_[best]);
            i = best;
        }
        place(i, x);
    }
    std::vector<Node> heap_;
    std::vector<int> at_;  // per vertex: its node in heap_, -1 when not in the heap
};

}  // namespace featreg
