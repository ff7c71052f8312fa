#include "spikes.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace featreg {

std::vector<int> flatten_spikes(const std::vector<double>& V, const int* edges, std::size_t edge_count,
                                const std::vector<int>& candidates, double mean_edge, std::vector<double>& moved)
{
    moved.clear();
    std::vector<int> spikes;
    if (candidates.empty()) return spikes;
    const int nv = static_cast<int>(V.size() / 3);
    // The neighbours of a set of vertices (slot[v] >= 0 its index in the set), as compressed rows,
    // from one pass over the edges that counts and one that fills.
    struct Rows {
        std::vector<int> start, items;
    };
    auto neighbours = [&](const std::vector<int>& slot, int n) {
        Rows r;
        r.start.assign(n + 1, 0);
        for (std::size_t e = 0; e < edge_count; ++e) {
            const int a = edges[2 * e], b = edges[2 * e + 1];
            if (slot[a] >= 0) ++r.start[slot[a] + 1];
            if (slot[b] >= 0) ++r.start[slot[b] + 1];
        }
        for (int i = 0; i < n; ++i) r.start[i + 1] += r.start[i];
        r.items.resize(r.start[n]);
        std::vector<int> fill(r.start.begin(), r.start.end() - 1);
        for (std::size_t e = 0; e < edge_count; ++e) {
            const int a = edges[2 * e], b = edges[2 * e + 1];
            if (slot[a] >= 0) r.items[fill[slot[a]]++] = b;
            if (slot[b] >= 0) r.items[fill[slot[b]]++] = a;
        }
        return r;
    };
    std::vector<int> sorted = candidates;
    std::sort(sorted.begin(), sorted.end());
    sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
    std::vector<int> slot(nv, -1);
    for (size_t i = 0; i < sorted.size(); ++i) slot[sorted[i]] = static_cast<int>(i);
    const std::vector<char> candidate = [&] {
        std::vector<char> c(nv, 0);
        for (int v : sorted) c[v] = 1;
        return c;
    }();
    const Rows first = neighbours(slot, static_cast<int>(sorted.size()));
    // The first rings' vertices, and their own neighbours.
    std::vector<int> ring_slot(nv, -1);
    int rings = 0;
    for (int u : first.items)
        if (ring_slot[u] < 0) ring_slot[u] = rings++;
    const Rows second = neighbours(ring_slot, rings);

    std::vector<int> inner, outer;
    std::vector<std::pair<int, Eigen::Vector3d>> onto;  // spike, its position on the surface
    auto at = [&](int v) { return Eigen::Vector3d(V[3 * v], V[3 * v + 1], V[3 * v + 2]); };
    for (size_t i = 0; i < sorted.size(); ++i) {
        const int v = sorted[i];
        inner.assign(first.items.begin() + first.start[i], first.items.begin() + first.start[i + 1]);
        std::sort(inner.begin(), inner.end());
        inner.erase(std::unique(inner.begin(), inner.end()), inner.end());
        outer.clear();
        for (int u : inner) {
            const int s = ring_slot[u];
            outer.insert(outer.end(), second.items.begin() + second.start[s],
                         second.items.begin() + second.start[s + 1]);
        }
        std::sort(outer.begin(), outer.end());
        outer.erase(std::unique(outer.begin(), outer.end()), outer.end());
        outer.erase(
            std::remove_if(
                outer.begin(), outer.end(),
                [&](int u) { return u == v || candidate[u] || std::binary_search(inner.begin(), inner.end(), u); }),
            outer.end());
        inner.erase(std::remove_if(inner.begin(), inner.end(), [&](int u) { return candidate[u] != 0; }), inner.end());
        if (static_cast<int>(outer.size()) < kSpikeRingPoints || inner.empty()) continue;
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        for (int u : outer) c += at(u);
        c /= static_cast<double>(outer.size());
        Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
        for (int u : outer) {
            const Eigen::Vector3d d = at(u) - c;
            cov += d * d.transpose();
        }
        cov /= static_cast<double>(outer.size());
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
        // Eigenvalues in increasing order: the first is the mean squared distance from the plane.
        const Eigen::Vector3d n = eig.eigenvectors().col(0);
        const double spread = std::sqrt(std::max(eig.eigenvalues()(0), 0.0));
        const double r = (at(v) - c).dot(n);
        double lift = 0;  // the first ring's mean height over the plane, on v's side
        for (int u : inner) lift += (at(u) - c).dot(n);
        lift /= static_cast<double>(inner.size());
        if (r < 0) lift = -lift;
        const double height = std::abs(r);
        if (height >= kSpikeRatio * spread && height >= kSpikeHeight * mean_edge && lift <= kSpikeLift * height)
            onto.emplace_back(v, at(v) - (r - (r < 0 ? -lift : lift)) * n);
    }
    if (onto.empty()) return spikes;
    moved = V;
    for (const auto& [v, p] : onto) {
        spikes.push_back(v);
        for (int k = 0; k < 3; ++k) moved[3 * v + k] = p(k);
    }
    return spikes;
}

}  // namespace featreg
