#include "mesh_geometry.h"

#include <cmath>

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

}  // namespace featreg
