#include "components.h"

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
    std::vector<double> total(count, 0.0);
    for (size_t v = 0; v < label.size(); ++v)
        if (label[v] >= 0) total[label[v]] += weight[v];
    std::vector<int> order(count);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return total[a] > total[b]; });
    std::vector<int> rank(count);
    for (int i = 0; i < count; ++i) rank[order[i]] = i;
    for (int& l : label)
        if (l >= 0) l = rank[l];
    return label;
}

}  // namespace featreg
