#include "raw_regions.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "components.h"
#include "mesh_checks.h"
#include "mesh_geometry.h"

namespace featreg {
namespace {

const double kPi = 3.14159265358979323846;

void check_options(const RawRegionOptions& o, size_t nv, const std::vector<double>& u0)
{
    auto bad = [](const std::string& what) { throw InputError(what); };
    if (!std::isfinite(o.T)) bad("threshold: T must be a finite number.");
    if (!(o.lambda1 >= 0) || !(o.lambda2 >= 0) || !std::isfinite(o.lambda1) || !std::isfinite(o.lambda2))
        bad("lambda1 and lambda2 must be finite and >= 0 (got " + std::to_string(o.lambda1) + ", " +
            std::to_string(o.lambda2) + ").");
    if (!(o.nu >= 0) || !std::isfinite(o.nu)) bad("nu must be finite and >= 0 (got " + std::to_string(o.nu) + ").");
    if (!(o.dt > 0) || !std::isfinite(o.dt)) bad("dt must be > 0 (got " + std::to_string(o.dt) + ").");
    if (o.max_iterations < 1)
        bad("max_iterations: the iteration cap must be at least 1 (got " + std::to_string(o.max_iterations) + ").");
    if (!(o.min_region_area >= 0 && o.min_region_area <= 1) || !(o.max_hole_area >= 0 && o.max_hole_area <= 1))
        bad("min_region_percent, max_hole_percent: the minimum region and maximum hole sizes must be "
            "percentages of the mesh area in [0, 100].");
    if (o.min_region_vertices < 0)
        bad("min_region_vertices: the minimum region size must be >= 0 vertices (got " +
            std::to_string(o.min_region_vertices) + ").");
    if (u0.size() != nv) bad("There must be one weight per vertex.");
    size_t nonfinite = 0;
    for (double x : u0) nonfinite += !std::isfinite(x);
    if (nonfinite)
        bad(std::to_string(nonfinite) +
            " vertices have a NaN or infinite quality. Recompute the weights "
            "(stage 1) or repair the quality before extracting regions.");
    const auto [lo, hi] = std::minmax_element(u0.begin(), u0.end());
    if (u0.empty() || *lo == *hi)
        bad("The vertex quality is the same on every vertex (" + std::to_string(u0.empty() ? 0.0 : *lo) +
            "): there is no feature to separate. Compute feature weights first (stage 1).");
}

struct Means {
    double c1, c2;
};

// Area-weighted means inside and outside; an empty side gets T (the level at which a region
// would start), so that its term neither attracts nor repels arbitrarily.
Means means(const std::vector<double>& u0, const std::vector<double>& area, const std::vector<std::uint8_t>& inside,
            double total_au, double total_a, double T)
{
    double au = 0, a = 0;
    const size_t n = u0.size();
    for (size_t v = 0; v < n; ++v)
        if (inside[v]) {
            au += area[v] * u0[v];
            a += area[v];
        }
    const double out_a = total_a - a;
    return {a > 0 ? au / a : T, out_a > 1e-300 ? (total_au - au) / out_a : T};
}

// The initial level set phi_0 = u0 - T (into phi) and its inside (phi > 0); returns the
// candidates (u0 > T), in increasing order.
std::vector<int> initial_level_set(const std::vector<double>& u0, double T, std::vector<double>& phi,
                                   std::vector<std::uint8_t>& inside)
{
    const size_t nv = u0.size();
    phi.resize(nv);
    inside.assign(nv, 0);
    std::vector<int> cand;
    for (size_t v = 0; v < nv; ++v) {
        phi[v] = u0[v] - T;
        if (phi[v] > 0) {
            inside[v] = 1;
            cand.push_back(static_cast<int>(v));
        }
    }
    return cand;
}

// The area and the area-weighted sum of u0 over the vertices inside, kept up to date as vertices
// change side. Used as a local copy during a pass over the candidates, so that the sums stay in
// registers while `inside` is written.
struct InsideSums {
    const std::vector<double>& u0;
    const std::vector<double>& area;
    std::vector<std::uint8_t>& inside;
    double au, a;
    // Moves v to the side `now` (1 inside).
    void set_side(int v, std::uint8_t now)
    {
        const double sgn = now ? 1.0 : -1.0;
        au += sgn * area[v] * u0[v];
        a += sgn * area[v];
        inside[v] = now;
    }
};

// The level-set evolution (Eq. 11, time-stepped as Eq. 12; see the header) over the
// candidates (u0 > T; the other vertices stay outside), with the area and area-weighted sums of
// u0 inside kept up to date as vertices change side (outside = total - inside).
class LevelSet
{
public:
    static constexpr double kEps = 1.0;  // eps of delta_eps

    // The initial level set (initial_level_set): fills r.phi, r.candidates and `inside`.
    LevelSet(const std::vector<double>& u0, const std::vector<double>& area, const RawRegionOptions& o, RawRegions& r,
             std::vector<std::uint8_t>& inside)
        : u0_(u0),
          area_(area),
          o_(o),
          phi_(r.phi),
          inside_(inside),
          cand_(initial_level_set(u0, o.T, r.phi, inside)),
          force_(u0.size(), 0.0)
    {
        const size_t nv = u0.size();
        double total_au = 0, total_a = 0;
        for (size_t v = 0; v < nv; ++v) {
            total_au += area[v] * u0[v];
            total_a += area[v];
        }
        total_au_ = total_au;
        total_a_ = total_a;
        r.candidates = static_cast<int>(cand_.size());
        double in_au = 0, in_a = 0;
        for (int v : cand_) {
            in_au += area[v] * u0[v];
            in_a += area[v];
        }
        in_au_ = in_au;
        in_a_ = in_a;
    }

    int candidates() const { return static_cast<int>(cand_.size()); }

    // c1 and c2 of the current partition; an empty side gets T (see means()).
    Means current_means() const
    {
        const double out_a = total_a_ - in_a_;
        return {in_a_ > 0 ? in_au_ / in_a_ : o_.T, out_a > 1e-300 * total_a_ ? (total_au_ - in_au_) / out_a : o_.T};
    }

    // One explicit Euler step (Eq. 12) at the current c1 and c2 (kept as they are during the
    // step, each vertex moving to its side at once). Returns how many vertices changed side, and
    // in `pending` how many candidates' forces point away from the side they are on.
    int step(int& pending)
    {
        const Means m = current_means();
        const std::vector<double>& u0 = u0_;
        const RawRegionOptions& o = o_;
        std::vector<double>&phi = phi_, &force = force_;
        InsideSums in{u0_, area_, inside_, in_au_, in_a_};
        int changes = 0;
        pending = 0;
        for (int v : cand_) {
            const double u = u0[v];
            const double f =
                -o.lambda1 * (u - m.c1) * (u - m.c1) + o.lambda2 * (u - m.c2) * (u - m.c2) + o.nu * (u - o.T);
            force[v] = f;
            double& p = phi[v];
            p += o.dt * (kEps / (kPi * (kEps * kEps + p * p))) * f;
            const std::uint8_t now = p > 0;
            if (now != in.inside[v]) {
                ++changes;
                in.set_side(v, now);
            }
            pending += (f > 0 && !now) || (f < 0 && now);
        }
        in_au_ = in.au;
        in_a_ = in.a;
        return changes;
    }

    // The iterations of a quiet phase in one step, at the forces of the last step: the number of
    // iterations n (at most `left`) before `quiet` pending vertices would reach zero, integrated
    // exactly with c1 and c2 frozen (see evolve_level_set). Returns n (0: none).
    int leap(int quiet, int left)
    {
        crossing_.clear();
        for (int v : cand_) {
            const double rate = o_.dt * kEps / kPi * force_[v];  // dG per iteration
            if ((rate < 0 && inside_[v]) || (rate > 0 && !inside_[v])) crossing_.push_back(-G(phi_[v]) / rate);
        }
        if (crossing_.empty()) return 0;
        const size_t k = std::min(crossing_.size(), static_cast<size_t>(quiet)) - 1;
        std::nth_element(crossing_.begin(), crossing_.begin() + static_cast<long>(k), crossing_.end());
        const double steps = std::ceil(crossing_[k]) - 1;  // the next Euler step crosses
        const int n = static_cast<int>(std::min<double>(steps, left));
        if (n <= 0) return 0;
        integrate(n);
        InsideSums in{u0_, area_, inside_, in_au_, in_a_};
        for (int v : cand_) {
            const std::uint8_t now = phi_[v] > 0;
            if (now != in.inside[v]) in.set_side(v, now);
        }
        in_au_ = in.au;
        in_a_ = in.a;
        return n;
    }

private:
    // G(phi) = eps^2 phi + phi^3 / 3, the integral of 1 / delta_eps up to the factor eps / pi.
    static double G(double p) { return kEps * kEps * p + p * p * p / 3.0; }

    // The inverse of G at g, the real root of phi^3 + 3 eps^2 phi - 3 g = 0, by Cardano's formula.
    static double cardano(double g)
    {
        const double q = -3.0 * g, h = std::sqrt(q * q / 4.0 + kEps * kEps * kEps * kEps * kEps * kEps);
        return std::cbrt(-q / 2.0 + h) + std::cbrt(-q / 2.0 - h);
    }

    // phi = G^-1(G(phi) + n rate) for every candidate, rate = dt eps / pi force. The inverse is
    // found by Newton's method from the previous phi (G is increasing and convex on each side of 0,
    // so this converges in a few steps), with Cardano's formula when six steps have not
    // converged; on blocks of candidates: the same steps for each, but the independent chains of
    // a block overlap in the CPU instead of waiting on each other's divisions.
    void integrate(int n)
    {
        constexpr size_t kBlock = 8;
        const size_t nc = cand_.size();
        for (size_t b0 = 0; b0 < nc; b0 += kBlock) {
            const size_t nb = std::min(kBlock, nc - b0);
            double p[kBlock], g[kBlock];
            bool done[kBlock];
            for (size_t l = 0; l < kBlock; ++l) {
                const int v = cand_[b0 + std::min(l, nb - 1)];
                p[l] = phi_[v];
                g[l] = G(phi_[v]) + n * o_.dt * kEps / kPi * force_[v];
                done[l] = false;
            }
            for (int k = 0; k < 6; ++k)
                for (size_t l = 0; l < kBlock; ++l) {
                    const double step = (G(p[l]) - g[l]) / (kEps * kEps + p[l] * p[l]);
                    const double next = p[l] - step;
                    const bool converged = std::abs(step) <= 1e-15 * (1.0 + std::abs(next));
                    p[l] = done[l] ? p[l] : next;
                    done[l] = done[l] || converged;
                }
            for (size_t l = 0; l < nb; ++l) phi_[cand_[b0 + l]] = done[l] ? p[l] : cardano(g[l]);
        }
    }

    const std::vector<double>& u0_;
    const std::vector<double>& area_;
    const RawRegionOptions& o_;
    std::vector<double>& phi_;
    std::vector<std::uint8_t>& inside_;
    std::vector<int> cand_;                 // the candidates, in increasing order
    std::vector<double> force_, crossing_;  // per vertex: the force of the last step; leap's scratch
    double total_au_ = 0, total_a_ = 0;     // over all vertices
    double in_au_ = 0, in_a_ = 0;           // over the vertices inside
};

}  // namespace

double raw_region_energy(const std::vector<double>& u0, const std::vector<double>& area,
                         const std::vector<std::uint8_t>& inside, const RawRegionOptions& o)
{
    double total_au = 0, total_a = 0;
    for (size_t v = 0; v < u0.size(); ++v) {
        total_au += area[v] * u0[v];
        total_a += area[v];
    }
    const Means m = means(u0, area, inside, total_au, total_a, o.T);
    double e = 0;
    for (size_t v = 0; v < u0.size(); ++v) {
        const double u = u0[v];
        e += inside[v] ? area[v] * (o.lambda1 * (u - m.c1) * (u - m.c1) + o.nu * (o.T - u))
                       : area[v] * o.lambda2 * (u - m.c2) * (u - m.c2);
    }
    return e;
}

void evolve_level_set(const std::vector<double>& u0, const std::vector<double>& area, const RawRegionOptions& o,
                      RawRegions& r, std::vector<std::uint8_t>& inside, const Progress& progress)
{
    LevelSet level_set(u0, area, o, r, inside);
    r.energy_initial = raw_region_energy(u0, area, inside, o);

    // Stationary when no vertex changed side in an iteration and every candidate's force points
    // to the side it is on: c1 and c2 change only when a vertex changes side, so from then on
    // every phi moves away from zero and the partition is final.
    //
    // Quiet phases are integrated in one step: while few vertices change side, c1 and c2 hardly
    // move, and with them frozen Eq. 11 can be integrated exactly per vertex: with
    // G(phi) = eps^2 phi + phi^3 / 3, dG/dt = (eps / pi) force, so G is linear in time. After an
    // iteration in which at most K = max(1, candidates / 1000) vertices changed side, the
    // iterations until K more vertices would change side are done in one step (and counted as
    // iterations). This is exact when K = 1 and otherwise freezes c1 and c2 while 0.1% of the
    // candidates move; it turns thousands of iterations near a tie into a few, and keeps the
    // number of passes over the candidates independent of the mesh size.
    const int quiet = std::max(1, level_set.candidates() / 1000);
    for (int it = 1; it <= o.max_iterations && level_set.candidates() > 0; ++it) {
        int pending = 0;
        const int changes = level_set.step(pending);
        r.iterations = it;
        if (changes == 0 && pending == 0) {
            r.converged = true;
            break;
        }
        if (changes <= quiet) {
            it += level_set.leap(quiet, o.max_iterations - it);
            r.iterations = it;
        }
        if (it % 16 == 0)
            report(progress, 10 + 70 * std::min(it, o.max_iterations) / o.max_iterations,
                   "Raw regions: level-set evolution");
    }
    if (level_set.candidates() == 0) r.converged = true;  // nothing can be inside: the empty region is final
    r.energy_final = raw_region_energy(u0, area, inside, o);
    const Means m = level_set.current_means();
    r.c1 = m.c1;
    r.c2 = m.c2;
}

namespace {

// The components of `inside` (labels, -1 outside) without those smaller than min_region_area of the
// total area `total_a` or with fewer than min_region_vertices vertices, which leave `inside`;
// counts them in r.removed_regions.
std::vector<int> drop_small_regions(const VertexAdjacency& adj, const std::vector<double>& area, double total_a,
                                    std::vector<std::uint8_t>& inside, const RawRegionOptions& o, RawRegions& r)
{
    const size_t nv = inside.size();
    int count = 0;
    std::vector<int> label = label_components(adj, inside, count);
    std::vector<double> comp_area(count, 0.0);
    std::vector<int> comp_size(count, 0);
    for (size_t v = 0; v < nv; ++v)
        if (label[v] >= 0) comp_area[label[v]] += area[v], ++comp_size[label[v]];
    std::vector<std::uint8_t> small(count, 0);
    for (int c = 0; c < count; ++c) {
        small[c] = comp_area[c] < o.min_region_area * total_a || comp_size[c] < o.min_region_vertices;
        r.removed_regions += small[c];
    }
    for (size_t v = 0; v < nv; ++v)
        if (label[v] >= 0 && small[label[v]]) {
            inside[v] = 0;
            label[v] = -1;
        }
    return label;
}

}  // namespace

void remove_noise(const VertexGraph& graph, const std::vector<double>& area, std::vector<std::uint8_t>& inside,
                  const RawRegionOptions& o, RawRegions& r)
{
    const size_t nv = inside.size();
    double total_a = 0;
    for (size_t v = 0; v < nv; ++v) total_a += area[v];
    const VertexAdjacency& adj = graph.adjacency;
    const std::vector<std::uint8_t>& border = graph.border;
    std::vector<int> label = drop_small_regions(adj, area, total_a, inside, o, r);

    // Holes: the components of the outside that touch exactly one region, do not reach the mesh
    // border and have less than max_hole_area of the area or fewer than min_region_vertices
    // vertices. Only components next to a region can
    // qualify, so each is flooded from the region's rim, and a flood stops as soon as its
    // component cannot qualify (the background component is never walked whole). Those vertices
    // are marked rejected, and a later flood that meets one is rejected too (same component).
    // The area of a complete component is summed in increasing vertex order, as a pass over the
    // vertices would, so that the comparison with the limit is the same.
    const double hole_limit = o.max_hole_area * total_a;
    enum : std::uint8_t { kUnseen = 0, kSeen = 1, kRejected = 2 };
    std::vector<std::uint8_t> mark(nv, kUnseen);
    std::vector<int> flood, fill, fill_label;
    auto flood_hole = [&](int s) {
        flood.assign(1, s);
        mark[s] = kSeen;
        int around = -1;
        bool reject = false;
        double partial = 0;
        for (size_t head = 0; head < flood.size() && !reject; ++head) {
            const int v = flood[head];
            partial += area[v];
            // (1 + 1e-9): the exact sum is larger still
            reject = border[v] ||
                     (partial > hole_limit * (1 + 1e-9) && static_cast<int>(flood.size()) >= o.min_region_vertices);
            for (int k = adj.offsets[v]; k < adj.offsets[v + 1] && !reject; ++k) {
                const int w = adj.adj[k];
                if (label[w] >= 0) {
                    around = around == -1 || around == label[w] ? label[w] : -2;
                    reject = around == -2;
                } else if (!inside[w]) {
                    if (mark[w] == kRejected)
                        reject = true;
                    else if (mark[w] == kUnseen) {
                        mark[w] = kSeen;
                        flood.push_back(w);
                    }
                }
            }
        }
        if (reject) {
            for (int v : flood) mark[v] = kRejected;
            return;
        }
        std::sort(flood.begin(), flood.end());
        double hole_area = 0;
        for (int v : flood) hole_area += area[v];
        if (!(hole_area < hole_limit) && static_cast<int>(flood.size()) >= o.min_region_vertices) return;
        for (int v : flood) fill.push_back(v), fill_label.push_back(around);
        ++r.filled_holes;
    };
    for (size_t v = 0; v < nv; ++v) {
        if (label[v] < 0) continue;
        for (int k = adj.offsets[v]; k < adj.offsets[v + 1]; ++k) {
            const int w = adj.adj[k];
            if (!inside[w] && mark[w] == kUnseen) flood_hole(w);
        }
    }
    // Final regions, numbered by decreasing area: a filled hole joins the one region around it,
    // so the components of the final selection are the kept regions with their holes.
    for (size_t i = 0; i < fill.size(); ++i) label[fill[i]] = fill_label[i];
    int regions = 0;
    number_components_by_weight(label, area, regions);
    r.region = std::move(label);
    r.regions = regions;
}

RawRegions compute_raw_regions(const std::vector<double>& V, const std::vector<int>& F, const VertexGraph& graph,
                               const std::vector<double>& u0, const RawRegionOptions& o, const Progress& progress,
                               const std::vector<double>* vertex_area)
{
    check_options(o, V.size() / 3, u0);
    check_vertex_area(vertex_area, V.size() / 3);
    const std::vector<double> own = vertex_area ? std::vector<double>{} : vertex_areas(V, F);
    const std::vector<double>& area = vertex_area ? *vertex_area : own;
    RawRegions r;
    std::vector<std::uint8_t> inside;
    evolve_level_set(u0, area, o, r, inside, progress);
    report(progress, 85, "Raw regions: removing small regions and holes");
    remove_noise(graph, area, inside, o, r);
    report(progress, 100, "Raw regions: done");
    return r;
}

}  // namespace featreg
