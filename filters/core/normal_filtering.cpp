#include "normal_filtering.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mesh_topology.h"
#include "parallel.h"
#include "scratch.h"
#include "vec3.h"

namespace featreg {
namespace {

// The faces of the corners in the three lists [l[k], e[k]) (corner indices, each list strictly
// increasing), their union in increasing order into out; returns its end. A face is the corner
// / 3, and the lists of one face's vertices are merged without branches on which is least.
int* merge3(const int* const l[3], const int* const e[3], int* out)
{
    constexpr int kDone = std::numeric_limits<int>::max();
    const int* a = l[0];
    const int* b = l[1];
    const int* c = l[2];
    for (;;) {
        const int x = a < e[0] ? *a / 3 : kDone, y = b < e[1] ? *b / 3 : kDone, z = c < e[2] ? *c / 3 : kDone;
        const int m = std::min(x, std::min(y, z));
        if (m == kDone) return out;
        *out++ = m;
        a += x == m;
        b += y == m;
        c += z == m;
    }
}

// Unit normals (0 for a face of area 0), areas and centroids of the faces at positions X.
void face_frames(const std::vector<double>& X, const std::vector<int>& F, std::vector<P3>& normal,
                 std::vector<double>* area, std::vector<P3>& centroid)
{
    const int nf = static_cast<int>(F.size() / 3);
    for (int f = 0; f < nf; ++f) {
        const P3 a = at(X, F[3 * f]), b = at(X, F[3 * f + 1]), c = at(X, F[3 * f + 2]);
        const P3 n = cross(b - a, c - a);
        const double len = norm(n);
        normal[f] = len > 0 ? (1.0 / len) * n : P3{};
        if (area) (*area)[f] = 0.5 * len;
        centroid[f] = (1.0 / 3.0) * (a + b + c);
    }
}

}  // namespace

std::vector<double> bilateral_denoised(const std::vector<double>& V, const std::vector<int>& F,
                                       const DenoiseOptions& options, const Progress& progress)
{
    std::vector<double> X = V;
    const int nv = static_cast<int>(V.size() / 3), nf = static_cast<int>(F.size() / 3);
    if (options.iterations <= 0 || nf == 0) return X;
    const VertexCorners vc = vertex_corners(nv, F);

    // The faces that share a vertex with each face (itself included), by increasing index: a
    // CSR table, each face's list the union of its corners' vertices' faces (merge3), counted in
    // one pass and written in a second, both over the faces in parts (parallel_ranges): the same
    // table as gathering the three lists and sorting them, in half the time (0.12 s against
    // 0.25 s at 250K vertices, a fifth of the denoising's time before).
    std::vector<int> start(nf + 1, 0), neighbour;
    auto union_of_corners = [&](int f, int* out) {
        const int* l[3];
        const int* e[3];
        for (int k = 0; k < 3; ++k) {
            const int v = F[3 * f + k];
            l[k] = vc.corners.data() + vc.start[v];
            e[k] = vc.corners.data() + vc.start[v + 1];
        }
        return merge3(l, e, out);
    };
    {
        int most = 0;  // the longest union, for the buffer of the counting pass
        for (int v = 0; v < nv; ++v) most = std::max(most, vc.start[v + 1] - vc.start[v]);
        parallel_ranges(nf, options.threads, [&](int lo, int hi) {
            std::vector<int> buffer(3 * static_cast<size_t>(most));
            for (int f = lo; f < hi; ++f)
                start[f + 1] = static_cast<int>(union_of_corners(f, buffer.data()) - buffer.data());
        });
    }
    for (int f = 0; f < nf; ++f) start[f + 1] += start[f];
    neighbour.resize(start[nf]);
    parallel_ranges(nf, options.threads, [&](int lo, int hi) {
        for (int f = lo; f < hi; ++f) union_of_corners(f, neighbour.data() + start[f]);
    });
    std::vector<P3> n(nf), c(nf);
    std::vector<double> area(nf);
    face_frames(X, F, n, &area, c);

    // The spatial weights A_j exp(-|c_i - c_j|^2 / (2 sigma_s^2)), fixed over the iterations.
    // sigma_s: the distances of the pairs computed in parts, then summed in the order of one
    // pass (the same sum whatever the parts).
    std::vector<double> spatial(neighbour.size());
    parallel_ranges(nf, options.threads, [&](int lo, int hi) {
        for (int f = lo; f < hi; ++f)
            for (int k = start[f]; k < start[f + 1]; ++k) spatial[k] = norm(c[f] - c[neighbour[k]]);
    });
    double distance_sum = 0;
    long pairs = 0;
    for (int f = 0; f < nf; ++f)
        for (int k = start[f]; k < start[f + 1]; ++k)
            if (neighbour[k] != f) {
                distance_sum += spatial[k];
                ++pairs;
            }
    const double sigma_s = pairs > 0 ? distance_sum / static_cast<double>(pairs) : 1.0;
    const double inv_s = sigma_s > 0 ? 1.0 / (2 * sigma_s * sigma_s) : 0.0;
    parallel_ranges(nf, options.threads, [&](int lo, int hi) {
        for (int f = lo; f < hi; ++f)
            for (int k = start[f]; k < start[f + 1]; ++k) {
                const P3 d = c[f] - c[neighbour[k]];
                spatial[k] = area[neighbour[k]] * std::exp(-dot(d, d) * inv_s);
            }
    });

    // The range weight exp(-|n_i - n_j|^2 / (2 sigma_r^2)) from a table over |n_i - n_j|^2 in
    // [0, 4] (unit normals; faces of area 0 have normal 0), linearly interpolated, within 2e-6
    // of exp for the default sigma_r: a call to exp per pair made the denoising take 40% longer
    // (150K vertices).
    constexpr int kTable = 4096;
    const double inv_r = 1.0 / (2 * options.sigma_r * options.sigma_r);
    std::vector<double> range(kTable + 2);
    for (int k = 0; k <= kTable + 1; ++k) range[k] = std::exp(-(4.0 * k / kTable) * inv_r);
    auto range_weight = [&](double d2) {
        const double x = std::min(d2, 4.0) * (kTable / 4.0);
        const int k = static_cast<int>(x);
        return range[k] + (x - k) * (range[k + 1] - range[k]);
    };
    std::vector<P3> next(nf);
    // Progress: the normal filter's iterations take about four fifths of the time.
    for (int it = 0; it < options.iterations; ++it) {
        report(progress, 80 * it / options.iterations, "Denoising: filtering the face normals");
        parallel_ranges(nf, options.threads, [&](int lo, int hi) {
            for (int f = lo; f < hi; ++f) {
                P3 acc{};
                for (int k = start[f]; k < start[f + 1]; ++k) {
                    const P3 m = n[neighbour[k]];
                    const P3 d = n[f] - m;
                    acc = acc + (spatial[k] * range_weight(dot(d, d))) * m;
                }
                const double len = norm(acc);
                next[f] = len > 0 ? (1.0 / len) * acc : n[f];
            }
        });
        n.swap(next);
    }
    // The neighbour lists are no longer needed.
    std::vector<int>().swap(neighbour);
    std::vector<double>().swap(spatial);

    std::vector<double> moved(X.size());
    for (int it = 0; it < options.iterations; ++it) {
        report(progress, 80 + 20 * it / options.iterations, "Denoising: moving the vertices to the normals");
        parallel_ranges(nf, options.threads, [&](int lo, int hi) {
            for (int f = lo; f < hi; ++f)
                c[f] = (1.0 / 3.0) * (at(X, F[3 * f]) + at(X, F[3 * f + 1]) + at(X, F[3 * f + 2]));
        });
        parallel_ranges(nv, options.threads, [&](int lo, int hi) {
            for (int v = lo; v < hi; ++v) {
                const P3 x = at(X, v);
                P3 step{};
                const int count = vc.start[v + 1] - vc.start[v];
                for (int k = vc.start[v]; k < vc.start[v + 1]; ++k) {
                    const int f = vc.corners[k] / 3;
                    step = step + dot(n[f], c[f] - x) * n[f];
                }
                const P3 y = count > 0 ? x + (1.0 / count) * step : x;
                moved[3 * v] = y.x;
                moved[3 * v + 1] = y.y;
                moved[3 * v + 2] = y.z;
            }
        });
        X.swap(moved);
    }
    return X;
}

double normal_noise_level(const std::vector<double>& V, const std::vector<int>& F, double mean_edge, int threads)
{
    const int nv = static_cast<int>(V.size() / 3), nf = static_cast<int>(F.size() / 3);
    if (nf == 0 || !(mean_edge > 0)) return 0.0;
    // Floats, zeroed, in scratch memory: the level is a median compared with a threshold, and
    // the sums are of differences of nearby positions and of normals, well within a float's
    // precision; half the memory of doubles, and its page faults are most of the cost.
    auto zeroed = [](std::size_t n) {
        ScratchArray<float> a(n);
        std::fill(a.data(), a.data() + n, 0.0f);
        return a;
    };
    // Per vertex: the sums of the area-weighted normals of its faces (n), of its neighbours'
    // offsets from it (d), and the neighbours counted (count), each neighbour once per shared
    // face; the corners are added in the parts of the vertices that own them (parallel_ranges):
    // no two parts write one vertex, and the sums do not depend on the number of parts.
    ScratchArray<float> n = zeroed(3 * static_cast<std::size_t>(nv)), d = zeroed(3 * static_cast<std::size_t>(nv));
    ScratchArray<int> count(nv);
    std::fill(count.data(), count.data() + nv, 0);
    auto corners = [&](int lo, int hi, auto add) {
        for (int f = 0; f < nf; ++f) {
            const int* c = &F[3 * f];
            for (int k = 0; k < 3; ++k)
                if (c[k] >= lo && c[k] < hi) add(c, k);
        }
    };
    auto add3 = [](float* to, P3 p) {
        to[0] += static_cast<float>(p.x);
        to[1] += static_cast<float>(p.y);
        to[2] += static_cast<float>(p.z);
    };
    parallel_ranges(nv, threads, [&](int lo, int hi) {
        corners(lo, hi, [&](const int* c, int k) {
            const P3 a = at(V, c[k]), b = at(V, c[(k + 1) % 3]), e = at(V, c[(k + 2) % 3]);
            add3(&n[3 * static_cast<std::size_t>(c[k])], cross(b - a, e - a));
            add3(&d[3 * static_cast<std::size_t>(c[k])], (b - a) + (e - a));
            count[c[k]] += 2;
        });
    });
    // m: n summed over each vertex and its neighbours (the same neighbour counts as above).
    ScratchArray<float> m(3 * static_cast<std::size_t>(nv));
    std::copy(n.data(), n.data() + 3 * static_cast<std::size_t>(nv), m.data());
    parallel_ranges(nv, threads, [&](int lo, int hi) {
        corners(lo, hi, [&](const int* c, int k) {
            float* to = &m[3 * static_cast<std::size_t>(c[k])];
            const float *p = &n[3 * static_cast<std::size_t>(c[(k + 1) % 3])],
                        *q = &n[3 * static_cast<std::size_t>(c[(k + 2) % 3])];
            for (int i = 0; i < 3; ++i) to[i] += p[i] + q[i];
        });
    });
    n.release();
    // h: the umbrella offset -m/|m| . d / count; around: the sum of h over the neighbours.
    ScratchArray<float> h = zeroed(nv), around = zeroed(nv);
    parallel_ranges(nv, threads, [&](int lo, int hi) {
        for (int v = lo; v < hi; ++v) {
            const float* mv = &m[3 * static_cast<std::size_t>(v)];
            const float* dv = &d[3 * static_cast<std::size_t>(v)];
            const double len = std::sqrt(double(mv[0]) * mv[0] + double(mv[1]) * mv[1] + double(mv[2]) * mv[2]);
            if (count[v] > 0 && len > 0)
                h[v] = static_cast<float>(-(double(mv[0]) * dv[0] + double(mv[1]) * dv[1] + double(mv[2]) * dv[2]) /
                                          (len * count[v]));
        }
    });
    m.release();
    d.release();
    parallel_ranges(nv, threads, [&](int lo, int hi) {
        corners(lo, hi, [&](const int* c, int k) { around[c[k]] += h[c[(k + 1) % 3]] + h[c[(k + 2) % 3]]; });
    });
    std::vector<float> residual;
    residual.reserve(nv);
    for (int v = 0; v < nv; ++v)
        if (count[v] > 0) residual.push_back(std::abs(h[v] - around[v] / count[v]));
    if (residual.empty()) return 0.0;
    auto mid = residual.begin() + residual.size() / 2;
    std::nth_element(residual.begin(), mid, residual.end());
    return *mid / mean_edge;
}

}  // namespace featreg
