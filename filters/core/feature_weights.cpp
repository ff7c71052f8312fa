#include "feature_weights.h"

#include <algorithm>
#include <numeric>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <thread>

#include "bending_at_scale.h"
#include "components.h"
#include "fast_atan2.h"
#include "mesh_checks.h"
#include "mesh_geometry.h"
#include "normal_filtering.h"
#include "parallel.h"
#include "spikes.h"
#include "scratch.h"
#include "vec3.h"

namespace featreg {
namespace {

// The vectors of the interior edge a -> b between the faces (a, b, c0) and (b, a, c1): ab = b - a,
// the faces' normals n0 = ab x (c0 - a) and n1 = (c1 - a) x ab (of length twice the faces'
// areas), and x = n0 x n1, along ab when the normals turn away from each other around a -> b (a
// convex edge), against it when they turn towards each other (a concave one).
struct HingeVectors {
    P3 ab, n0, n1, x;
};
inline HingeVectors hinge_vectors(const double* V, int a, int b, int c0, int c1)
{
    const P3 pa = at(V, a);
    const P3 ab = at(V, b) - pa;
    const P3 n0 = cross(ab, at(V, c0) - pa);
    const P3 n1 = cross(at(V, c1) - pa, ab);
    return {ab, n0, n1, cross(n0, n1)};
}

// The hinge angle of that edge as atan2(sin, cos) of the angle between the face normals: `sin` is
// |n0 x n1|, negative for a concave edge, `cos` is n0 . n1. (atan2 keeps full precision near 0
// and pi where acos of a dot product would not.)
inline double hinge_angle(const double* V, int a, int b, int c0, int c1)
{
    const HingeVectors h = hinge_vectors(V, a, b, c0, c1);
    const double s = std::sqrt(dot(h.x, h.x));
    return fast_atan2(dot(h.x, h.ab) >= 0 ? s : -s, dot(h.n0, h.n1));
}

// tan(d / 2) of the hinge angle d of that edge: increasing in d, so the largest hinge angle at a
// vertex is the one with the largest tan(d / 2), and d = 2 atan(tan(d / 2)) needs only one atan
// per vertex. With sin = +-|n0 x n1|, cos = n0 . n1 and r = |n0| |n1|, tan(d / 2) = sin / (r + cos),
// or (r - cos) / sin for cos < 0 (no cancellation either way). Exact at 0 (sin = 0) and at pi/2
// (cos = 0 gives r = |sin| to the last bit, so the ratio is 1); +infinity at d = pi.
inline double hinge_half_tangent(const double* V, int a, int b, int c0, int c1)
{
    const HingeVectors h = hinge_vectors(V, a, b, c0, c1);
    const double xx = dot(h.x, h.x), cos = dot(h.n0, h.n1);
    const double s = std::sqrt(xx), r = std::sqrt(xx + cos * cos);
    const double sin = dot(h.x, h.ab) >= 0 ? s : -s;
    return cos >= 0 ? sin / (r + cos) : (r - cos) / sin;
}

}  // namespace

std::vector<double> hinge_angles(const std::vector<double>& V, const std::vector<int>& F, const EdgeTopology& topo)
{
    const int ne = topo.num_edges();
    std::vector<double> d(ne, std::numeric_limits<double>::quiet_NaN());
    for (int e = 0; e < ne; ++e) {
        if (topo.edge_face_count[e] != 2 || topo.edge_flipped[e]) continue;
        const int a = topo.edge_vertices[2 * e], b = topo.edge_vertices[2 * e + 1];
        int opposite[2];
        for (int s = 0; s < 2; ++s) {
            const int* f = F.data() + 3 * topo.edge_faces[2 * e + s];
            opposite[s] = f[0] != a && f[0] != b ? f[0] : f[1] != a && f[1] != b ? f[1] : f[2];
        }
        d[e] = hinge_angle(V.data(), a, b, opposite[0], opposite[1]);
    }
    return d;
}

namespace {

// Nearest-rank percentile p in (0, 100] of the values [first, last), not empty (reordered):
// invariant under vertex reordering.
double percentile_of(double* first, double* last, double p)
{
    const size_t n = static_cast<size_t>(last - first);
    const size_t k = std::min(n - 1, static_cast<size_t>(std::ceil(p / 100.0 * n)) - 1);
    std::nth_element(first, first + k, last);
    return first[k];
}
double percentile_of(ScratchList<double>& x, double p)
{
    return percentile_of(x.begin(), x.end(), p);
}

// Edges (a, b, c0, c1: the vertices and the opposite corners, c0 < 0 for a border edge) computed
// in batches, so that the vertices of an edge a few places ahead can be prefetched while one is
// computed (the larger and the opposite vertices of consecutive edges, as for_each_edge gives
// them, are scattered in memory). A for_each_edge visitor fills next() and calls push() for each
// edge to compute, and flush() runs after the last: compute(q) then sees the edges pushed, in
// their order, each after prefetch(ahead) for the edge kAhead places later (zeros past the end).
template <class Prefetch, class Compute>
class EdgeBatch
{
public:
    EdgeBatch(Prefetch prefetch, Compute compute) : prefetch_(prefetch), compute_(compute) {}
    // The slot of the next edge: a, b, c0, c1.
    int* next() { return quad_ + 4 * pending_; }
    // Takes the edge written to next(); a full batch is computed.
    void push()
    {
        if (++pending_ == kBatch) flush();
    }
    // Computes the edges taken and not computed yet.
    void flush()
    {
        std::fill(quad_ + 4 * pending_, quad_ + 4 * (pending_ + kAhead), 0);
        for (int i = 0; i < pending_; ++i) {
            const int* q = quad_ + 4 * i;
            prefetch_(q + 4 * kAhead);
            compute_(q);
        }
        pending_ = 0;
    }

private:
    static constexpr int kBatch = 256, kAhead = 16;
    Prefetch prefetch_;
    Compute compute_;
    int quad_[4 * (kBatch + kAhead)] = {};  // a, b, c0, c1 per edge; zeros past the end
    int pending_ = 0;
};

// Eq. 1: the largest and minus the smallest hinge angle at each vertex (-infinity for a vertex
// without interior edge), checking the edges on the way.
void eq1_weights(const std::vector<double>& V, const std::vector<int>& F, FeatureWeights& w, EdgeCheck& check)
{
    const int nv = static_cast<int>(V.size() / 3);
    const double lowest = -std::numeric_limits<double>::infinity();

    // One pass over the edges checks them and folds every hinge angle d into its two vertices,
    // as max(tan(d / 2)) and max(tan(-d / 2)) side by side so that each end of an edge costs one
    // cache miss; the angles come after the pass, one atan per vertex and kind. The edge
    // topology is never stored (stage 1 is a single pass; see for_each_edge). The interior edges
    // are taken in batches (EdgeBatch).
    std::vector<double> best(2 * static_cast<size_t>(nv), lowest);
    const double* Vp = V.data();
    auto prefetch = [&](const int* ahead) {
        __builtin_prefetch(Vp + 3 * ahead[1]);
        __builtin_prefetch(Vp + 3 * ahead[2]);
        __builtin_prefetch(Vp + 3 * ahead[3]);
        __builtin_prefetch(best.data() + 2 * ahead[1]);
    };
    long flat = 0, hinged = 0;  // interior edges with |hinge angle| < kFlatAngle, and all
    const double flat_tangent = std::tan(kFlatAngle / 2);
    auto fold = [&](const int* q) {
        const double h = hinge_half_tangent(Vp, q[0], q[1], q[2], q[3]);
        ++hinged;
        flat += std::abs(h) < flat_tangent;
        const int a = q[0], b = q[1];
        best[2 * a] = std::max(best[2 * a], h);
        best[2 * a + 1] = std::max(best[2 * a + 1], 0.0 - h);  // 0.0 - h: no negative zero
        best[2 * b] = std::max(best[2 * b], h);
        best[2 * b + 1] = std::max(best[2 * b + 1], 0.0 - h);
    };
    EdgeBatch batch(prefetch, fold);
    for_each_edge(nv, F, [&](const EdgeRecord& e) {
        check.add(e);
        if (e.count != 2 || e.flipped) return;
        int* q = batch.next();
        q[0] = e.a;
        q[1] = e.b;
        q[2] = e.opposite[0];
        q[3] = e.opposite[1];
        batch.push();
    });
    batch.flush();
    w.flat_edge_share = hinged > 0 ? static_cast<double>(flat) / hinged : 0.0;
    w.convex = huge_page_vector<double>(nv);
    w.concave = huge_page_vector<double>(nv);
    for (int v = 0; v < nv; ++v) {  // d = 2 atan(tan(d / 2))
        const bool any = best[2 * v] != lowest;
        w.convex[v] = any ? 2.0 * fast_atan2(best[2 * v], 1.0) : lowest;
        w.concave[v] = any ? 2.0 * fast_atan2(best[2 * v + 1], 1.0) : lowest;
    }
}

// The convex and concave weights from the tensors T at scale `scale` (bending_at_scale.h), and
// w.opposite_floor: the bending b is the trace, P and N the sums of the positive and negative
// eigenvalues (P - N = b), and
//     convex = max(b, P - floor, 0),  concave = max(-b, N - floor, 0),
// floor = max(kOppositeNoiseFactor x roughness / scale, min(kTypicalFactor x the median |b|,
// kOppositeTypicalCap)), `roughness` the median Eq. 1 magnitude of the mesh the tensors were
// measured on. So a
// kind's part cancels the other's (as in b) up to the floor only: where both stand above it,
// as at a reflex corner where a concave crease meets convex rims, each keeps its own strength
// instead of their difference. The floor keeps noise (whose opposite parts fall only as
// 1 / scale, against 1 / scale^2 for b) and the saddles of smooth surfaces (which bend a little
// both ways) out, so that there the weights are those of b alone. Only vertices whose tensor is
// large enough for both parts to pass the floor need its eigenvalues: with trace b and squared
// Frobenius norm S, eigenvalues of both signs with min(P, N) = m imply S >= m^2 + (m + |b|)^2 / 2
// (one kind has a single eigenvalue, the other at most two, and a sum of k values has squares of
// at least sum^2 / k), so a tensor with S below floor^2 + (floor + |b|)^2 / 2 keeps the weights
// of b (with a margin that covers rounding; for floor 0, it has eigenvalues of one sign only,
// whose weights are b's too). On the 35K-vertex bunny of benchmarks/bench_stages.py it leaves 176 vertices for the
// eigenvalues, against 4,062 with the bound sqrt(3) / 2 times the Frobenius norm. -infinity for
// a vertex without interior edge. The loop over the vertices runs on `threads` (the same weights).
void split_bending(const ScratchArray<double>& T, const std::vector<std::uint8_t>& hinge, double scale,
                   double roughness, int threads, FeatureWeights& w)
{
    const int nv = static_cast<int>(hinge.size());
    ScratchArray<double> b(nv);
    ScratchList<double> magnitude(nv);
    for (int v = 0; v < nv; ++v) {
        const double* t = T.data() + kTensorComponents * static_cast<size_t>(v);
        b[v] = t[0] + t[1] + t[2];
        if (hinge[v]) magnitude.push_back(std::abs(b[v]));
    }
    const double median = magnitude.empty() ? 0.0 : percentile_of(magnitude, 50.0);
    const double floor =
        std::max(kOppositeNoiseFactor * roughness / scale, std::min(kTypicalFactor * median, kOppositeTypicalCap));
    w.opposite_floor = floor;
    const double lowest = -std::numeric_limits<double>::infinity();
    w.convex = huge_page_vector<double>(nv);
    w.concave = huge_page_vector<double>(nv);
    parallel_ranges(nv, threads, [&](int lo, int hi) {
        for (int v = lo; v < hi; ++v) {
            if (!hinge[v]) {
                w.convex[v] = w.concave[v] = lowest;
                continue;
            }
            w.convex[v] = std::max(b[v], 0.0);
            w.concave[v] = std::max(-b[v], 0.0);
            const double* t = T.data() + kTensorComponents * static_cast<size_t>(v);
            const double frobenius2 =
                t[0] * t[0] + t[1] * t[1] + t[2] * t[2] + 2 * (t[3] * t[3] + t[4] * t[4] + t[5] * t[5]);
            const double reach = floor + std::abs(b[v]);
            if (frobenius2 < (1 - 1e-9) * (floor * floor + 0.5 * reach * reach)) continue;
            double positive, negative;
            tensor_parts(t, positive, negative);
            w.convex[v] = std::max(w.convex[v], positive - floor);
            w.concave[v] = std::max(w.concave[v], negative - floor);
        }
    });
}

// The bending at scale (bending_at_scale.h) split into its convex and concave parts, checking
// the edges on the way; -infinity for a vertex without interior edge, as in eq1_weights, so that
// it is counted alike (its weight is then the bending around it, not 0). Throws InputError for a
// mesh that check_edges refuses. Sets w.flat_share; returns false, without weights, when
// opt.eq1_on_clean_cad finds a noise-free CAD mesh (at least kFlatShare of the vertices with
// hinge angles all below kFlatAngle), whose weights are then Eq. 1's.
bool bending_weights(const std::vector<double>& V, const std::vector<int>& F, const FeatureWeightsOptions& opt,
                     FeatureWeights& w, EdgeCheck& check, const Progress& progress)
{
    const int nv = static_cast<int>(V.size() / 3);
    std::vector<int> order;  // the renumbering of curvature_tensor_at_scale, sorted while the edges are read
    // Per vertex: its share of the tensor measure (kTensorComponents values) and its largest
    // |hinge angle| side by side in a row of a cache line (one cache miss per edge end), and
    // whether it has an interior edge.
    constexpr int kRow = 8;
    static_assert(kRow >= kTensorComponents + 1);
    ScratchArray<double> measure_rough(kRow * static_cast<size_t>(nv));
    std::vector<std::uint8_t> hinge(nv, 0);
    const double* Vp = V.data();
    double* mr = measure_rough.data();
    ScratchArray<int> edges(0);
    double length = 0, longest = 0;  // of the edges at the positions of the last pass
    long count = 0;
    long flat_edges = 0, hinged_edges = 0;  // interior edges with |hinge angle| < kFlatAngle, and all

    // One pass over the edges at the positions P (V, or its denoised copy): the rows of
    // measure_rough, hinge, the edge list, their total length and count, the Morton order of P
    // (sorted meanwhile), and the edges' checks into `into`.
    auto edge_pass = [&](const std::vector<double>& P, EdgeCheck& into) {
        Vp = P.data();
        // The Morton order of V is the identity where V is in the canonical order (opt.canonical):
        // the check that finds it so, a pass over the vertices on a third thread, slowed the two
        // threads of the pass over the edges on a machine with two cores.
        const bool known = opt.canonical && &P == &V;
        if (known) {
            order.resize(nv);
            std::iota(order.begin(), order.end(), 0);
        }
        std::thread sorter([&]() {
            if (!known) order = morton_order(P);
        });
        std::fill(mr, mr + kRow * static_cast<size_t>(nv), 0.0);
        std::fill(hinge.begin(), hinge.end(), 0);
        // The pass over the edges in two parts, the edges whose smaller vertex is below `mid` and the
        // others, run in parallel (one thread each when opt.threads > 1). Each part writes only the
        // rows of its own vertices: the second one first takes the edges that cross from the first
        // part's vertices into its own (their larger vertex's row), in the order of the edges, then
        // its own, so that every row sums its edges in the order of a single pass, whatever the
        // number of threads. The edge list, lengths and checks come from the part that owns the edge.
        struct Part {
            explicit Part(size_t capacity) : edges(capacity) {}
            ScratchArray<int> edges;  // 2 vertices per edge, edges[0, 2 * count)
            double length = 0, longest = 0;
            long count = 0;
            long flat = 0, hinged = 0;  // its interior edges with |hinge angle| < kFlatAngle, and all
            EdgeCheck check;
        };
        const int mid = nv / 2;
        // `parts`: the range's edges in that many parts one after the other (for_each_edge_in_parts).
        auto pass = [&](edge_sort::HalfEdgeRange range, int parts, int write_lo, int write_hi, Part* owner) {
            auto mine = [&](int v) { return v >= write_lo && v < write_hi; };
            // The edges are taken in batches (EdgeBatch); the sums run in the order of the
            // edges, as they would one edge at a time.
            auto prefetch = [&](const int* ahead) {
                __builtin_prefetch(Vp + 3 * ahead[1]);
                __builtin_prefetch(Vp + 3 * std::max(ahead[2], 0));
                __builtin_prefetch(Vp + 3 * std::max(ahead[3], 0));
                __builtin_prefetch(mr + kRow * ahead[1]);
                __builtin_prefetch(hinge.data() + ahead[1]);
            };
            auto add = [&](const int* q) {
                const int a = q[0], b = q[1];
                const P3 d = at(Vp, b) - at(Vp, a);
                const double len = norm(d);
                if (owner) {
                    owner->length += len;
                    owner->longest = std::max(owner->longest, len);
                }
                if (q[2] < 0) return;
                const double angle = hinge_angle(Vp, a, b, q[2], q[3]);
                if (owner) {
                    ++owner->hinged;
                    owner->flat += std::abs(angle) < kFlatAngle;
                }
                // half of angle |e| u u^T, u = d / |d| (through u, so that no quotient overflows on an
                // edge of subnormal length; an edge of length 0, which the mesh checks refuse with its
                // faces, would give 0)
                const double half = 0.5 * angle * len;
                const P3 u = len > 0 ? P3{d.x / len, d.y / len, d.z / len} : P3{};
                const double t[kTensorComponents] = {half * u.x * u.x, half * u.y * u.y, half * u.z * u.z,
                                                     half * u.x * u.y, half * u.x * u.z, half * u.y * u.z};
                for (const int v : {a, b}) {
                    if (!mine(v)) continue;
                    for (int k = 0; k < kTensorComponents; ++k) mr[kRow * v + k] += t[k];
                    mr[kRow * v + kTensorComponents] = std::max(mr[kRow * v + kTensorComponents], std::abs(angle));
                    hinge[v] = 1;
                }
            };
            EdgeBatch batch(prefetch, add);
            for_each_edge_in_parts(nv, F, range, parts, [&](const EdgeRecord& e) {
                if (owner) owner->check.add(e);
                if (e.count > 2) return;  // refused by check_edges below
                const bool interior = e.count == 2 && !e.flipped;
                if (owner) {
                    owner->edges[2 * owner->count] = e.a;
                    owner->edges[2 * owner->count + 1] = e.b;
                    ++owner->count;
                } else if (!interior) {
                    return;  // a crossing edge without hinge angle adds nothing to the other part's rows
                }
                int* q = batch.next();
                q[0] = e.a;
                q[1] = e.b;
                q[2] = interior ? e.opposite[0] : -1;
                q[3] = interior ? e.opposite[1] : -1;
                batch.push();
            });
            batch.flush();
        };
        // Room for every edge in each part (at most 3 per face); the pages a part does not fill are
        // never touched.
        Part low(2 * F.size()), high(2 * F.size());
        // Each half's own edges in parts that keep its sort within kEdgeSortBytes (the two halves'
        // sorts run side by side); the crossing edges, few, in one.
        const int parts = edge_sort_parts(F.size() / 2);
        auto second = [&]() {
            pass({0, mid, mid}, 1, mid, nv, nullptr);
            pass({mid, nv, 0}, parts, mid, nv, &high);
        };
        // The second part on another thread; an exception (e.g. bad_alloc) is rethrown here, after
        // the sorter too has ended, rather than ending the process.
        try {
            parallel_invoke(opt.threads, second, [&]() { pass({0, mid, 0}, parts, 0, mid, &low); });
        } catch (...) {
            sorter.join();
            throw;
        }
        into.add(low.check);
        into.add(high.check);
        length = low.length + high.length;
        longest = std::max(low.longest, high.longest);
        flat_edges = low.flat + high.flat;
        hinged_edges = low.hinged + high.hinged;
        count = low.count + high.count;
        edges = ScratchArray<int>(2 * static_cast<size_t>(count));
        std::copy(low.edges.data(), low.edges.data() + 2 * low.count, edges.data());
        std::copy(high.edges.data(), high.edges.data() + 2 * high.count, edges.data() + 2 * low.count);
        low.edges.release();
        high.edges.release();
        sorter.join();
    };
    report(progress, 0, "Feature weights: hinge angles of the edges");
    edge_pass(V, check);
    check_edges(V, check);  // before the search, which assumes a valid mesh
    w.flat_edge_share = hinged_edges > 0 ? static_cast<double>(flat_edges) / hinged_edges : 0.0;
    w.longest_edge = longest;
    const double mean_edge = length / static_cast<double>(count);
    w.radius = opt.radius > 0 ? opt.radius : opt.scale * length / static_cast<double>(count);
    w.scale_used = opt.radius > 0 ? w.radius / mean_edge : opt.scale;
    if (!(w.scale_used <= kMaximumScale))
        throw InputError("radius: " + std::to_string(opt.radius) + " is " + std::to_string(w.scale_used) +
                         " mean edge lengths of this mesh, more than the " +
                         std::to_string(static_cast<int>(kMaximumScale)) +
                         " its ball can hold: use a smaller radius, or 0 for scale x the mean edge length.");
    // the Eq. 1 magnitudes of the vertices with a hinge angle, for the roughness (their median)
    ScratchList<double> with_hinge(nv);
    // with_hinge from the rows of the last edge pass, and where `candidates` is given, the spike
    // candidates of ignore_spikes (spikes.h) in the same pass over the rows: the trace of a
    // vertex's own share of the measure is m(v).
    auto read_magnitudes = [&](std::vector<int>* candidates) {
        with_hinge.clear();
        const double least = kSpikeCandidate * mean_edge;
        for (int v = 0; v < nv; ++v) {
            if (!hinge[v]) continue;
            const double* row = mr + kRow * static_cast<size_t>(v);
            with_hinge.push_back(row[kTensorComponents]);
            if (candidates && std::abs(row[0] + row[1] + row[2]) >= least) candidates->push_back(v);
        }
    };
    // Not on meshes with exactly flat edges (a CAD model's coarse cone would lose its apex).
    const bool look_for_spikes = opt.ignore_spikes && w.flat_edge_share < kNoiselessFlatEdgeShare;
    std::vector<int> candidates;
    read_magnitudes(look_for_spikes ? &candidates : nullptr);
    const size_t flat = static_cast<size_t>(
        std::count_if(with_hinge.begin(), with_hinge.end(), [](double a) { return a < kFlatAngle; }));
    w.flat_share = nv > 0 ? static_cast<double>(flat) / nv : 0.0;
    if (opt.eq1_on_clean_cad && w.flat_share >= kFlatShare) return false;
    if (!with_hinge.empty()) w.roughness = percentile_of(with_hinge, 50.0);
    // ignore_spikes: where spikes are found, the edges are read again at the positions P with the
    // spikes on the surface, and all that follows measures P; the roughness is that of the mesh as
    // given (a median, which 0.1% of spikes do not move). Up to kSpikeRounds rounds: a spike of a
    // few vertices shows its last ones once the others are on the surface (of three vertices
    // raised together, the first round finds two). P always has every spike found so far moved
    // from V at once (with_spikes_on_surface), as stages 2-4 move them.
    std::vector<double> despiked;
    for (int round = 0; round < kSpikeRounds && !candidates.empty(); ++round) {
        const std::vector<int> found = find_spikes(despiked.empty() ? V : despiked, edges.data(),
                                                   static_cast<size_t>(count), candidates, mean_edge);
        std::vector<int> fresh;
        std::set_difference(found.begin(), found.end(), w.spikes.begin(), w.spikes.end(), std::back_inserter(fresh));
        if (fresh.empty()) break;
        std::vector<int> all;
        std::set_union(w.spikes.begin(), w.spikes.end(), fresh.begin(), fresh.end(), std::back_inserter(all));
        w.spikes = std::move(all);
        despiked = with_spikes_on_surface(V, edges.data(), static_cast<size_t>(count), w.spikes);
        EdgeCheck again;  // the same edges, checked already
        edge_pass(despiked, again);
        candidates.clear();
        read_magnitudes(round + 1 < kSpikeRounds ? &candidates : nullptr);
    }
    const std::vector<double>& P = despiked.empty() ? V : despiked;
    // denoise_iterations: the bending of the denoised copy, at the radius of the mesh as given.
    // The noise level of the unit (normalize) is that of the mesh as given, times
    // kDenoisedNoiseShare: with the copy's own roughness (its curvature more than its noise), the
    // noise's remaining bumps on a noisy bumpy sphere became regions. The floor of the tensor's
    // opposite parts takes the copy's, whose opposite parts it bounds: with the mesh's, the
    // ravines of the extruded shapes at noise 0.3 e lost 4-5% of their recall at the reflex
    // corners.
    double floor_roughness = w.roughness;
    // The automatic choice: the noise level is measured only where the roughness leaves room for
    // noise of that level, and the exactly flat edges do not rule noise out: its passes over the
    // faces in the mesh's own order took a quarter of stage 1 on the 1M-vertex mesh of
    // benchmarks/bench_stages.py, for nothing on a clean mesh.
    int iterations = opt.denoise_iterations;
    const bool automatic = iterations == kAutoDenoise;
    if (automatic) {
        const bool may_be_noisy = w.roughness >= kNoiseRoughness && w.flat_edge_share < kNoiselessFlatEdgeShare;
        w.noise_level = may_be_noisy ? normal_noise_level(P, F, mean_edge, opt.threads) : -1.0;
        iterations = w.noise_level >= kAutoDenoiseLevel ? kAutoDenoiseIterations : 0;
    }
    std::vector<double> denoised;
    if (iterations > 0) {
        DenoiseOptions d;
        d.iterations = iterations;
        d.threads = opt.threads;
        // 10-70%: the denoising, which takes about two thirds of stage 1 where it applies.
        denoised =
            bilateral_denoised(P, F, d, [&](int pc, const char* what) { report(progress, 10 + 6 * pc / 10, what); });
        report(progress, 70, "Feature weights: hinge angles of the denoised copy");
        EdgeCheck again;  // the same edges, checked already
        edge_pass(denoised, again);
        w.denoise_iterations_used = d.iterations;
        read_magnitudes(nullptr);
        floor_roughness = with_hinge.empty() ? 0.0 : percentile_of(with_hinge, 50.0);
    }
    with_hinge.release();  // read: its memory goes before the search's
    report(progress, iterations > 0 ? 75 : 30, "Feature weights: the bending over the ball");
    const ScratchArray<double> T =
        curvature_tensor_at_scale(denoised.empty() ? P : denoised, std::move(edges), std::move(measure_rough), kRow,
                                  w.radius, opt.threads, std::move(order));
    split_bending(T, hinge, w.scale_used, floor_roughness, opt.threads, w);
    return true;
}

// Vertices without hinge get 0; then the normalisation of the options (see the header), for the
// weights of w.scale_used.
void normalize(const FeatureWeightsOptions& options, const std::vector<int>& component, FeatureWeights& w)
{
    const int nv = static_cast<int>(w.convex.size());
    const double lowest = -std::numeric_limits<double>::infinity();
    // The vertices whose bending sets the unit: those of the components of at least
    // kUnitComponentShare of the vertices, where they hold at least half of them; else all.
    const double least = kUnitComponentShare * nv;
    long in_large = 0;
    for (int size : component) in_large += size >= least;
    const bool all = component.empty() || 2 * in_large < nv;
    // max(|convex|, |concave|) of those vertices that have a hinge angle
    ScratchList<double> mag(nv);
    for (int v = 0; v < nv; ++v) {
        if (w.convex[v] == lowest) {
            w.convex[v] = w.concave[v] = 0.0;
            ++w.vertices_without_hinge;
        } else if (all || component[v] >= least) {
            mag.push_back(std::max(std::abs(w.convex[v]), std::abs(w.concave[v])));
        }
    }
    w.unit_left_out = all ? 0 : static_cast<int>(nv - in_large);
    if (!all) {
        double components = 0;  // each small component's vertices add up to 1
        for (int size : component)
            if (size < least) components += 1.0 / size;
        w.small_components = static_cast<int>(std::lround(components));
    }
    if (options.normalization == WeightNormalization::Radians || mag.empty()) return;
    double s = 0;
    if (options.normalization == WeightNormalization::RobustScale) {
        s = percentile_of(mag, options.percentile);
        // A flat mesh (every hinge angle 0) has no feature scale: keep radians (all zeros anyway).
        if (!(s > 0)) s = 1.0;
    } else {
        const double median = percentile_of(mag, 50.0);
        // The crease share is of the vertices that bend at all: on a fine sampling of a CAD model
        // (a refined coarse tessellation, a dense remesh of large flat faces) the creases hold
        // far less than 1% of the vertices, and the 99th percentile of all of them would be
        // the seams of a faceted cylinder (5.6 degrees at 64 facets), which then became ridges.
        double* const bends = std::partition(mag.begin(), mag.end(), [](double x) { return x < kFlatAngle; });
        const double p99 = bends == mag.end() ? 0.0 : percentile_of(bends, mag.end(), 99.0);
        // The noise of the bending at scale s: about the roughness (the median Eq. 1 magnitude,
        // the noise's own hinge angles on a rough surface) over s^2 (bending_at_scale.h).
        const double scale = w.scale_used;
        // On a denoised copy, kDenoisedNoiseShare of it (the copy's noise bends the ball less).
        const double share = w.denoise_iterations_used > 0 ? kDenoisedNoiseShare : 1.0;
        const double noise = scale > 0 ? share * kNoiseFactor * w.roughness / (scale * scale) : 0.0;
        // No cap on a ball bent alike everywhere (kAlikeSpread): a coarse mesh of a smooth shape,
        // whose ball spans its fillets or a torus's tube.
        const bool alike = scale > 0 && p99 <= kAlikeSpread * median;
        const double cap = alike ? std::numeric_limits<double>::infinity() : kMaximumUnit;
        s = std::clamp(std::max({kTypicalFactor * median, kCreaseShare * p99, noise}), kMinimumUnit, cap);
    }
    w.scale = s;
    const bool clamp = options.normalization == WeightNormalization::RobustScale;
    parallel_ranges(nv, options.threads, [&](int lo, int hi) {
        if (clamp) {
            for (int v = lo; v < hi; ++v) {
                w.convex[v] = std::clamp(w.convex[v] / s, -1.0, 1.0);
                w.concave[v] = std::clamp(w.concave[v] / s, -1.0, 1.0);
            }
            return;
        }
        // tanh rather than a clamp: a clamp makes the weight flat across the middle of a strong
        // crease, where stage 4 needs its crest to follow.
        // One of the two is 0 at most vertices, and tanh(0 / s) is that 0 (its sign too).
        for (int v = lo; v < hi; ++v) {
            if (w.convex[v] != 0) w.convex[v] = std::tanh(w.convex[v] / s);
            if (w.concave[v] != 0) w.concave[v] = std::tanh(w.concave[v] / s);
        }
    });
}

// The share of the area of the faces whose longest edge exceeds `limit` (kCoarseRefinePercent of
// the bounding box diagonal: the faces that refining would split).
double long_face_share(const std::vector<double>& V, const std::vector<int>& F, double limit)
{
    const size_t nf = F.size() / 3;
    const double limit2 = limit * limit;
    double total = 0, long_area = 0;
    for (size_t f = 0; f < nf; ++f) {
        const P3 a = at(V, F[3 * f]), b = at(V, F[3 * f + 1]), c = at(V, F[3 * f + 2]);
        const double area = norm(cross(b - a, c - a));
        total += area;
        if (std::max({dot(b - a, b - a), dot(c - b, c - b), dot(a - c, a - c)}) > limit2) long_area += area;
    }
    return total > 0 ? long_area / total : 0.0;
}

// The share of the length of the interior edges that are exactly flat (|hinge angle| < kFlatAngle).
double flat_edge_length_share(const std::vector<double>& V, const std::vector<int>& F)
{
    const EdgeTopology topo = build_edge_topology(static_cast<int>(V.size() / 3), F);
    const std::vector<double> hinge = hinge_angles(V, F, topo);
    double flat = 0, total = 0;
    for (int e = 0; e < topo.num_edges(); ++e) {
        if (std::isnan(hinge[e])) continue;
        const double length = norm(at(V, topo.edge_vertices[2 * e + 1]) - at(V, topo.edge_vertices[2 * e]));
        total += length;
        flat += std::abs(hinge[e]) < kFlatAngle ? length : 0.0;
    }
    return total > 0 ? flat / total : 0.0;
}

}  // namespace

Tessellation judge_tessellation(const std::vector<double>& V, const std::vector<int>& F, const FeatureWeights& w,
                                const FeatureWeightsOptions& options, double threshold)
{
    Tessellation t;
    t.flat_edge_share = w.flat_edge_share;
    const size_t nf = F.size() / 3;
    if (nf == 0) return t;
    if (t.flat_edge_share < kCoarseFlatEdgeShare) {
        // No face is long where no edge is (a pass over the faces saved on dense meshes).
        const double limit = kCoarseRefinePercent / 100 * bounding_box_diagonal(V);
        if (w.longest_edge >= 0 && w.longest_edge < limit * (1 - 1e-9)) return t;
        t.long_face_share = long_face_share(V, F, limit);
        if (t.long_face_share < kCoarseLongFaceShare) return t;
        t.flat_edge_length_share = flat_edge_length_share(V, F);
        if (t.flat_edge_length_share < kCoarseFlatEdgeShare) return t;
    }
    FeatureWeights at_zero;
    if (w.scale_used > 0) {
        FeatureWeightsOptions eq1 = options;
        eq1.scale = 0;
        at_zero = compute_feature_weights(V, F, eq1);
    }
    const FeatureWeights& u = w.scale_used > 0 ? at_zero : w;
    size_t spanning[2] = {0, 0};
    double spanning_area[2] = {0, 0}, total_area = 0;
    for (size_t f = 0; f < nf; ++f) {
        const int a = F[3 * f], b = F[3 * f + 1], c = F[3 * f + 2];
        const double area = norm(cross(at(V, b) - at(V, a), at(V, c) - at(V, a)));
        total_area += area;
        const bool convex = u.convex[a] >= threshold && u.convex[b] >= threshold && u.convex[c] >= threshold;
        const bool concave = u.concave[a] >= threshold && u.concave[b] >= threshold && u.concave[c] >= threshold;
        spanning[0] += convex;
        spanning[1] += concave;
        spanning_area[0] += convex ? area : 0.0;
        spanning_area[1] += concave ? area : 0.0;
    }
    t.spanning_share = static_cast<double>(std::max(spanning[0], spanning[1])) / static_cast<double>(nf);
    t.spanning_area_share = total_area > 0 ? std::max(spanning_area[0], spanning_area[1]) / total_area : 0.0;
    const size_t nv = u.convex.size();
    size_t on_crease = 0;
    for (size_t v = 0; v < nv; ++v) on_crease += std::max(u.convex[v], u.concave[v]) >= threshold;
    t.crease_vertex_share = nv ? static_cast<double>(on_crease) / static_cast<double>(nv) : 0.0;
    t.coarse = t.spanning_share >= kCoarseSpanningShare || t.crease_vertex_share >= kCoarseCreaseVertexShare ||
               t.spanning_area_share >= kCoarseSpanningAreaShare;
    return t;
}

FeatureWeights compute_feature_weights(const std::vector<double>& V, const std::vector<int>& F,
                                       const FeatureWeightsOptions& options, const Progress& progress)
{
    if (!(options.percentile > 0.0 && options.percentile <= 100.0))
        throw InputError("percentile: the percentile of the robust scale must be in (0, 100]; got " +
                         std::to_string(options.percentile) + ".");
    if (!(options.scale >= 0.0 && options.scale <= kMaximumScale))
        throw InputError("scale: the scale must be 0 (Eq. 1, one edge) or a radius of up to " +
                         std::to_string(static_cast<int>(kMaximumScale)) + " mean edge lengths; got " +
                         std::to_string(options.scale) + ".");
    if (!(options.radius >= 0.0 && std::isfinite(options.radius)))
        throw InputError("radius: must be 0 (scale x the mean edge length) or a length in the mesh's units; got " +
                         std::to_string(options.radius) + ".");
    if (options.orientation != FaceOrientation::Outward && options.orientation != FaceOrientation::AsGiven)
        throw InputError("orientation: must be 0 (outward) or 1 (as given); got " +
                         std::to_string(static_cast<int>(options.orientation)) + ".");
    if (!(options.denoise_iterations >= kAutoDenoise && options.denoise_iterations <= kMaximumDenoiseIterations))
        throw InputError("denoise_iterations: must be " + std::to_string(kAutoDenoise) +
                         " (automatic: only on very noisy meshes), 0 (off) or 1 to " +
                         std::to_string(kMaximumDenoiseIterations) + "; got " +
                         std::to_string(options.denoise_iterations) + ".");
    check_vertices_and_faces(V, F, options.threads);
    FeatureWeights w;
    EdgeCheck check;
    w.scale_used = options.scale;
    // The components' sizes, for the unit (normalize): on a thread of their own beside the passes
    // below (a union-find over the faces, about 3% of stage 1 at 1M vertices on one thread).
    const int nv = static_cast<int>(V.size() / 3);
    std::vector<int> component;
    auto components = [&]() {
        if (options.normalization != WeightNormalization::Radians) component = component_sizes(nv, F);
    };
    // The passes on this thread, which reports the progress; an exception of either (an
    // InputError of the passes, bad_alloc) is rethrown here once both have ended.
    parallel_invoke(options.threads, components, [&]() {
        if (options.scale > 0 && !bending_weights(V, F, options, w, check, progress)) {
            // A noise-free CAD mesh: Eq. 1, from a pass of its own (the mesh is checked already).
            EdgeCheck again;
            eq1_weights(V, F, w, again);
            w.radius = w.scale_used = 0.0;
        } else if (options.scale == 0) {
            eq1_weights(V, F, w, check);
            check_edges(V, check);
        }
    });
    w.interior_edges = static_cast<int>(check.interior);
    w.border_edges = static_cast<int>(check.border);
    if (check.border > 0) {
        double length = 0;
        for (size_t k = 0; k + 1 < check.border_edges.size(); k += 2) {
            const int a = check.border_edges[k], b = check.border_edges[k + 1];
            length += std::hypot(V[3 * a] - V[3 * b], V[3 * a + 1] - V[3 * b + 1], V[3 * a + 2] - V[3 * b + 2]);
        }
        w.seam_tolerance = kSeamTolerance * length / static_cast<double>(check.border);
        w.seam_vertices = static_cast<int>(close_border_vertices(V, check.border_edges, w.seam_tolerance));
    }
    const Enclosure enclosed = enclosure(V, F, check.border_edges, options.threads);
    w.volume_ratio = enclosed.volume_ratio;
    w.cap_share = enclosed.cap_share;
    w.turned = options.orientation == FaceOrientation::Outward && points_inward(enclosed);
    // Turning every face negates every hinge angle and the tensors: Eq. 1's max and -min, and
    // split_bending's b, P and N, then give each kind the other's weights (the normalisation is
    // symmetric in the kinds).
    if (w.turned) std::swap(w.convex, w.concave);
    normalize(options, component, w);
    report(progress, 100, "Feature weights: done");
    return w;
}

}  // namespace featreg
