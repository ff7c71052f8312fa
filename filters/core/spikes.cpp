#include "spikes.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace featreg {

namespace {

// The rings of a few vertices (`of`, distinct, increasing), the vertices marked in `left_out`
// taken out of them: per vertex, its first ring R1 and the second R2 (the neighbours of R1
// outside R1 and the vertex), each sorted, so that every sum over them runs in one order. Built
// from two passes over the edges for the vertices and two for their first rings, without the
// adjacency of the other vertices.
class Rings
{
public:
    Rings(int nv, const int* edges, std::size_t edge_count, const std::vector<int>& of,
          const std::vector<char>& left_out)
        : edges_(edges), edge_count_(edge_count)
    {
        std::vector<int> slot(nv, -1);
        for (size_t i = 0; i < of.size(); ++i) slot[of[i]] = static_cast<int>(i);
        first_ = neighbours(slot, static_cast<int>(of.size()));
        std::vector<int> ring_slot(nv, -1);
        int rings = 0;
        for (int u : first_.items)
            if (ring_slot[u] < 0) ring_slot[u] = rings++;
        const Rows second = neighbours(ring_slot, rings);
        inner_.resize(of.size());
        outer_.resize(of.size());
        for (size_t i = 0; i < of.size(); ++i) {
            const int v = of[i];
            std::vector<int>& inner = inner_[i];
            std::vector<int>& outer = outer_[i];
            inner.assign(first_.items.begin() + first_.start[i], first_.items.begin() + first_.start[i + 1]);
            std::sort(inner.begin(), inner.end());
            inner.erase(std::unique(inner.begin(), inner.end()), inner.end());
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
                    [&](int u) { return u == v || left_out[u] || std::binary_search(inner.begin(), inner.end(), u); }),
                outer.end());
            inner.erase(std::remove_if(inner.begin(), inner.end(), [&](int u) { return left_out[u] != 0; }),
                        inner.end());
        }
    }
    const std::vector<int>& inner(size_t i) const { return inner_[i]; }
    const std::vector<int>& outer(size_t i) const { return outer_[i]; }

private:
    struct Rows {
        std::vector<int> start, items;
    };
    // The neighbours of the vertices v with slot[v] >= 0 (their index in a set of n), as
    // compressed rows: one pass over the edges counts them, one fills them.
    Rows neighbours(const std::vector<int>& slot, int n) const
    {
        Rows r;
        r.start.assign(n + 1, 0);
        for (std::size_t e = 0; e < edge_count_; ++e) {
            const int a = edges_[2 * e], b = edges_[2 * e + 1];
            if (slot[a] >= 0) ++r.start[slot[a] + 1];
            if (slot[b] >= 0) ++r.start[slot[b] + 1];
        }
        for (int i = 0; i < n; ++i) r.start[i + 1] += r.start[i];
        r.items.resize(r.start[n]);
        std::vector<int> fill(r.start.begin(), r.start.end() - 1);
        for (std::size_t e = 0; e < edge_count_; ++e) {
            const int a = edges_[2 * e], b = edges_[2 * e + 1];
            if (slot[a] >= 0) r.items[fill[slot[a]]++] = b;
            if (slot[b] >= 0) r.items[fill[slot[b]]++] = a;
        }
        return r;
    }

    const int* edges_;
    std::size_t edge_count_;
    Rows first_;
    std::vector<std::vector<int>> inner_, outer_;
};

// The plane of a vertex's second ring and where the vertex stands against it (see spikes.h).
struct Fit {
    bool valid = false;    // R2 has at least kSpikeRingPoints points and R1 at least one
    double height = 0;     // |r|, v's distance from the plane
    double spread = 0;     // the root-mean-square distance of R2 from it
    double lift = 0;       // R1's mean height over it, on v's side
    Eigen::Vector3d onto;  // v moved along the plane's normal to R1's mean height
};

Fit fit(const std::vector<double>& V, int v, const std::vector<int>& inner, const std::vector<int>& outer)
{
    Fit f;
    if (static_cast<int>(outer.size()) < kSpikeRingPoints || inner.empty()) return f;
    auto at = [&](int u) { return Eigen::Vector3d(V[3 * u], V[3 * u + 1], V[3 * u + 2]); };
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
    const double r = (at(v) - c).dot(n);
    double rise = 0;  // R1's mean signed height
    for (int u : inner) rise += (at(u) - c).dot(n);
    rise /= static_cast<double>(inner.size());
    f.valid = true;
    f.height = std::abs(r);
    f.spread = std::sqrt(std::max(eig.eigenvalues()(0), 0.0));
    f.lift = r < 0 ? -rise : rise;
    // Where it goes: onto the quadric z = q(x, y) fitted to R1 and R2 in the plane's frame (a
    // height field over the plane, as jet fitting takes it), at v's own (x, y): the first ring's
    // mean height sits below a convex surface and above a concave one, and left a dimple that a
    // curved scan (lion-head) took for a feature. The mean height where the fit has too few points
    // or is degenerate.
    f.onto = at(v) - (r - rise) * n;
    const Eigen::Vector3d t1 = eig.eigenvectors().col(1), t2 = eig.eigenvectors().col(2);
    const size_t k = inner.size() + outer.size();
    if (k >= kSpikeQuadricPoints) {
        Eigen::MatrixXd A(k, 6);
        Eigen::VectorXd z(k);
        size_t row = 0;
        for (const std::vector<int>* ring : {&inner, &outer})
            for (int u : *ring) {
                const Eigen::Vector3d d = at(u) - c;
                const double x = d.dot(t1), y = d.dot(t2);
                A.row(row) << x * x, x * y, y * y, x, y, 1.0;
                z(row++) = d.dot(n);
            }
        // Columns scaled to the rings' extent, so that the rank test does not depend on the units.
        const double extent = std::sqrt(std::max(eig.eigenvalues()(2), 0.0));
        if (extent > 0) {
            const Eigen::Vector<double, 6> unit(extent * extent, extent * extent, extent * extent, extent, extent, 1.0);
            const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A * unit.cwiseInverse().asDiagonal());
            if (qr.rank() == 6) {
                const Eigen::Vector<double, 6> q = unit.cwiseInverse().cwiseProduct(qr.solve(z));
                const Eigen::Vector3d d = at(v) - c;
                const double x = d.dot(t1), y = d.dot(t2);
                const double height = q(0) * x * x + q(1) * x * y + q(2) * y * y + q(3) * x + q(4) * y + q(5);
                if (std::isfinite(height)) f.onto = c + x * t1 + y * t2 + height * n;
            }
        }
    }
    return f;
}

// The fits of the given vertices (each once, in increasing order), those vertices left out of one
// another's rings.
std::vector<std::pair<int, Fit>> fits(const std::vector<double>& V, const int* edges, std::size_t edge_count,
                                      std::vector<int> of)
{
    std::sort(of.begin(), of.end());
    of.erase(std::unique(of.begin(), of.end()), of.end());
    std::vector<char> left_out(V.size() / 3, 0);
    for (int v : of) left_out[v] = 1;
    const Rings rings(static_cast<int>(V.size() / 3), edges, edge_count, of, left_out);
    std::vector<std::pair<int, Fit>> out;
    out.reserve(of.size());
    for (size_t i = 0; i < of.size(); ++i) out.emplace_back(of[i], fit(V, of[i], rings.inner(i), rings.outer(i)));
    return out;
}

}  // namespace

std::vector<double> with_spikes_on_surface(const std::vector<double>& V, const int* edges, std::size_t edge_count,
                                           const std::vector<int>& spikes)
{
    std::vector<double> out = V;
    if (spikes.empty()) return out;
    for (const auto& [v, f] : fits(V, edges, edge_count, spikes))
        if (f.valid)
            for (int k = 0; k < 3; ++k) out[3 * v + k] = f.onto(k);
    return out;
}

std::vector<int> find_spikes(const std::vector<double>& V, const int* edges, std::size_t edge_count,
                             const std::vector<int>& candidates, double mean_edge)
{
    std::vector<int> spikes;
    if (candidates.empty()) return spikes;
    for (const auto& [v, f] : fits(V, edges, edge_count, candidates))
        if (f.valid && f.height >= kSpikeRatio * f.spread && f.height >= kSpikeHeight * mean_edge &&
            f.lift <= kSpikeLift * f.height)
            spikes.push_back(v);
    return spikes;
}

}  // namespace featreg
