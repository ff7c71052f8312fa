#include "components.h"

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

}  // namespace featreg
