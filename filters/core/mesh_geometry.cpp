#include "mesh_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "parallel.h"
#include "vec3.h"

namespace featreg {

std::vector<double> vertex_areas(const std::vector<double>& V, const std::vector<int>& F)
{
    std::vector<double> area(V.size() / 3, 0.0);
    const size_t nf = F.size() / 3;
    for (size_t f = 0; f < nf; ++f) {
        const double* p = &V[3 * F[3 * f]];
        const double* q = &V[3 * F[3 * f + 1]];
        const double* r = &V[3 * F[3 * f + 2]];
        const double u[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
        const double w[3] = {r[0] - p[0], r[1] - p[1], r[2] - p[2]};
        const double x = u[1] * w[2] - u[2] * w[1], y = u[2] * w[0] - u[0] * w[2], z = u[0] * w[1] - u[1] * w[0];
        const double third = std::sqrt(x * x + y * y + z * z) / 6.0;  // (triangle area) / 3
        for (int k = 0; k < 3; ++k) area[F[3 * f + k]] += third;
    }
    return area;
}

double mean_edge_length(const std::vector<double>& V, const EdgeTopology& topo)
{
    const int ne = topo.num_edges();
    if (ne == 0) return 0.0;
    double sum = 0.0;
    for (int e = 0; e < ne; ++e) {
        const double* a = &V[3 * topo.edge_vertices[2 * e]];
        const double* b = &V[3 * topo.edge_vertices[2 * e + 1]];
        sum += std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
    }
    return sum / ne;
}

std::vector<double> vertex_normals(const std::vector<double>& V, const std::vector<int>& F)
{
    std::vector<double> N(V.size(), 0.0);
    for (size_t f = 0; f + 2 < F.size(); f += 3) {
        const int a = F[f], b = F[f + 1], c = F[f + 2];
        const P3 n = cross(at(V, b) - at(V, a), at(V, c) - at(V, a));  // twice the area, outwards
        for (const int v : {a, b, c}) {
            N[3 * v] += n.x;
            N[3 * v + 1] += n.y;
            N[3 * v + 2] += n.z;
        }
    }
    for (size_t v = 0; v < N.size(); v += 3) {
        const double len = std::sqrt(N[v] * N[v] + N[v + 1] * N[v + 1] + N[v + 2] * N[v + 2]);
        if (len > 0)
            for (int k = 0; k < 3; ++k) N[v + k] /= len;
    }
    return N;
}

double bounding_box_diagonal(const std::vector<double>& V)
{
    const size_t nv = V.size() / 3;
    if (nv == 0) return 0.0;
    P3 lo = at(V, 0), hi = lo;
    for (size_t v = 1; v < nv; ++v) {
        const P3 p = at(V, static_cast<int>(v));
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
    return norm(hi - lo);
}

Enclosure enclosure(const std::vector<double>& V, const std::vector<int>& F, const std::vector<int>& border_edges,
                    int threads)
{
    // Positions relative to a corner of the first face, in units of the bounding box's largest
    // half extent: products of three coordinates can then neither overflow nor lose the mesh to
    // its offset (a point of the mesh, not the box's centre, which an unreferenced vertex far
    // away would move off the mesh).
    const size_t nv = V.size() / 3, nf = F.size() / 3;
    P3 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::infinity()};
    P3 hi{-lo.x, -lo.y, -lo.z};
    for (size_t v = 0; v < nv; ++v) {
        lo = {std::min(lo.x, V[3 * v]), std::min(lo.y, V[3 * v + 1]), std::min(lo.z, V[3 * v + 2])};
        hi = {std::max(hi.x, V[3 * v]), std::max(hi.y, V[3 * v + 1]), std::max(hi.z, V[3 * v + 2])};
    }
    const double extent = std::max({hi.x / 2 - lo.x / 2, hi.y / 2 - lo.y / 2, hi.z / 2 - lo.z / 2});
    Enclosure out;
    if (!(extent > 0) || nf == 0) return out;
    const double unit = 1.0 / extent;
    const P3 origin = at(V, F[0]);
    const auto point = [&](int v) { return unit * (at(V, v) - origin); };

    // 6 x the volume and 2 x the area of the faces, in two fixed halves.
    struct Sums {
        double volume = 0, area = 0;
    } half[2];
    const size_t mid = nf / 2;
    auto faces = [&](size_t begin, size_t end, Sums& s) {
        for (size_t f = begin; f < end; ++f) {
            const P3 a = point(F[3 * f]), b = point(F[3 * f + 1]), c = point(F[3 * f + 2]);
            s.volume += dot(a, cross(b, c));
            s.area += norm(cross(b - a, c - a));
        }
    };
    parallel_invoke(
        threads, [&]() { faces(mid, nf, half[1]); }, [&]() { faces(0, mid, half[0]); });
    double volume = half[0].volume + half[1].volume, area = half[0].area + half[1].area, cap = 0;

    // The borders: components of the border edges by union-find over their vertices, numbered
    // among the sorted distinct border vertices (a scan's few thousand at most; label_components
    // of components.h would need an adjacency over every vertex of the mesh).
    if (!border_edges.empty()) {
        std::vector<int> vertices(border_edges);
        std::sort(vertices.begin(), vertices.end());
        vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
        const auto index = [&](int v) {
            return static_cast<int>(std::lower_bound(vertices.begin(), vertices.end(), v) - vertices.begin());
        };
        std::vector<int> parent(vertices.size());
        std::iota(parent.begin(), parent.end(), 0);
        const auto root = [&](int i) {
            while (parent[i] != i) i = parent[i] = parent[parent[i]];
            return i;
        };
        for (size_t k = 0; k + 1 < border_edges.size(); k += 2) {
            const int i = root(index(border_edges[k])), j = root(index(border_edges[k + 1]));
            if (i != j) parent[std::max(i, j)] = std::min(i, j);
        }
        std::vector<P3> mean(vertices.size(), P3{});
        std::vector<int> count(vertices.size(), 0);
        for (size_t i = 0; i < vertices.size(); ++i) {
            const int r = root(static_cast<int>(i));
            mean[r] = mean[r] + point(vertices[i]);
            ++count[r];
        }
        for (size_t i = 0; i < vertices.size(); ++i)
            if (count[i]) mean[i] = (1.0 / count[i]) * mean[i];
        // The fan triangle (centre, b, a) of a border edge a -> b walks it backwards, as the
        // face beyond it would.
        for (size_t k = 0; k + 1 < border_edges.size(); k += 2) {
            const P3 a = point(border_edges[k]), b = point(border_edges[k + 1]);
            const P3 c = mean[root(index(border_edges[k]))];
            volume += dot(c, cross(b, a));
            cap += norm(cross(b - c, a - c));
        }
    }
    const double surface = area / 2;
    out.volume_ratio = surface > 0 ? (volume / 6) / (surface * std::sqrt(surface)) : 0.0;
    out.cap_share = surface > 0 ? (cap / 2) / surface : 0.0;
    return out;
}

bool faces_point_inward(const std::vector<double>& V, const std::vector<int>& F, const EdgeTopology& topo, int threads)
{
    std::vector<int> border;  // two vertices per border edge, in the direction its one face walks it
    for (int e = 0; e < topo.num_edges(); ++e) {
        if (topo.edge_face_count[e] != 1) continue;
        const int a = topo.edge_vertices[2 * e], b = topo.edge_vertices[2 * e + 1];
        const int f = topo.edge_faces[2 * e] >= 0 ? topo.edge_faces[2 * e] : topo.edge_faces[2 * e + 1];
        bool forward = false;
        for (int k = 0; k < 3; ++k) forward |= F[3 * f + k] == a && F[3 * f + (k + 1) % 3] == b;
        border.push_back(forward ? a : b);
        border.push_back(forward ? b : a);
    }
    return points_inward(enclosure(V, F, border, threads));
}

std::vector<int> turned_faces(std::vector<int> F)
{
    for (size_t f = 0; f + 2 < F.size(); f += 3) std::swap(F[f + 1], F[f + 2]);
    return F;
}

}  // namespace featreg
