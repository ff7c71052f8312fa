#include "components.h"
#include "scratch.h"

#include <algorithm>
#include <numeric>

namespace featreg {

std::vector<int> label_components(const VertexAdjacency& adj, const std::vector<std::uint8_t>& member, int& count)
{
    const int nv = static_cast<int>(member.size());
    std::vector<int> label(nv, -1);
    std::vector<int> stack;
    count = 0;
    for (int s = 0; s < nv; ++s) {
        if (!member[s] || label[s] >= 0) continue;
        label[s] = count;
        stack.push_back(s);
        while (!stack.empty()) {
            const int v = stack.back();
            stack.pop_back();
            for (int k = adj.offsets[v]; k < adj.offsets[v + 1]; ++k) {
                const int w = adj.adj[k];
                if (member[w] && label[w] < 0) {
                    label[w] = count;
                    stack.push_back(w);
                }
            }
        }
        ++count;
    }
    return label;
}

std::vector<int> label_components_by_weight(const VertexAdjacency& adj, const std::vector<std::uint8_t>& member,
                                            const std::vector<double>& weight, int& count)
{
    std::vector<int> label = label_components(adj, member, count);
    number_components_by_weight(label, weight, count);
    return label;
}

void number_components_by_weight(std::vector<int>& label, const std::vector<double>& weight, int& count)
{
    // First by smallest vertex index (the order of label_components), with the totals summed in
    // vertex order; then a stable sort by decreasing total.
    int labels = 0;
    for (int l : label) labels = std::max(labels, l + 1);
    std::vector<int> first(labels, -1);  // old label -> order of first appearance
    std::vector<double> total;
    for (size_t v = 0; v < label.size(); ++v) {
        int& l = label[v];
        if (l < 0) continue;
        if (first[l] < 0) {
            first[l] = static_cast<int>(total.size());
            total.push_back(0.0);
        }
        l = first[l];
        total[l] += weight[v];
    }
    count = static_cast<int>(total.size());
    std::vector<int> order(count);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return total[a] > total[b]; });
    std::vector<int> rank(count);
    for (int i = 0; i < count; ++i) rank[order[i]] = i;
    for (int& l : label)
        if (l >= 0) l = rank[l];
}

std::vector<int> component_sizes(int nv, const std::vector<int>& F)
{
    // Path halving, and the larger index joined under the smaller, so that the roots and the
    // sizes do not depend on the order of the faces.
    std::vector<int> parent = huge_page_vector<int>(nv);
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&parent](int x) {
        while (parent[x] != x) {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        return x;
    };
    auto unite = [&](int a, int b) {
        a = find(a);
        b = find(b);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
    };
    for (size_t f = 0; f + 2 < F.size(); f += 3) {
        unite(F[f], F[f + 1]);
        unite(F[f], F[f + 2]);
    }
    ScratchArray<int> size(nv);
    std::fill(size.data(), size.data() + nv, 0);
    for (int v = 0; v < nv; ++v) ++size[parent[v] = find(v)];
    for (int v = 0; v < nv; ++v) parent[v] = size[parent[v]];
    return parent;
}

}  // namespace featreg
