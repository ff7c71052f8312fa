#include "mesh_checks.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <utility>

#include "parallel.h"

namespace featreg {
namespace {

std::string plural(long n, const char* one, const char* many)
{
    std::ostringstream s;
    s << n << ' ' << (n == 1 ? one : many);
    return s.str();
}

}  // namespace

void check_coordinate_range(const std::vector<double>& V)
{
    // Areas are products of four coordinates: with coordinates beyond about 1e75 they overflow a
    // double, below about 1e-75 they underflow, and every face would look degenerate.
    double largest = 0;
    for (double x : V) largest = std::max(largest, std::abs(x));
    double lo[3] = {V[0], V[1], V[2]}, hi[3] = {V[0], V[1], V[2]};
    for (size_t i = 0; i + 2 < V.size(); i += 3)
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], V[i + k]);
            hi[k] = std::max(hi[k], V[i + k]);
        }
    const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    char buf[64];
    if (largest > kMaxCoordinate) {
        std::snprintf(buf, sizeof buf, "%.3g", largest);
        throw InputError(std::string("Vertex coordinates reach ") + buf +
                         ": out of the range this filter computes in (magnitudes up to 1e75). Scale the "
                         "mesh down first (Filters > Normals, Curvatures and Orientation > Transform: Scale, "
                         "Normalize; pymeshlab: compute_matrix_from_scaling_or_normalization).");
    }
    if (extent > 0 && extent < kMinExtent) {
        std::snprintf(buf, sizeof buf, "%.3g", extent);
        throw InputError(std::string("The mesh is ") + buf +
                         " across: out of the range this filter computes in (at least 1e-70). Scale the mesh "
                         "up first (Filters > Normals, Curvatures and Orientation > Transform: Scale, "
                         "Normalize; pymeshlab: compute_matrix_from_scaling_or_normalization).");
    }
}

void check_vertices_and_faces(const std::vector<double>& V, const std::vector<int>& F, int threads)
{
    const long nv = static_cast<long>(V.size() / 3);
    const long nf = static_cast<long>(F.size() / 3);
    if (nv == 0) throw InputError("The mesh is empty: it has no vertices. Load or select a triangle mesh.");
    if (nf == 0)
        throw InputError("The mesh has " + plural(nv, "vertex", "vertices") +
                         " but no faces (a point cloud?): this filter needs a triangle mesh. "
                         "Reconstruct a surface first, e.g. Filters > Remeshing, Simplification and "
                         "Reconstruction > Surface Reconstruction: Screened Poisson.");
    if (nv > 0x7fffffffL / 2 || nf > 0x7fffffffL / 3)
        throw InputError("The mesh is too large for this filter (more than 2^30 vertices or faces).");

    long bad = 0, first = -1;
    for (long i = 0; i < nv; ++i)
        if (!std::isfinite(V[3 * i]) || !std::isfinite(V[3 * i + 1]) || !std::isfinite(V[3 * i + 2])) {
            if (bad++ == 0) first = i;
        }
    if (bad)
        throw InputError(plural(bad, "vertex has", "vertices have") +
                         " NaN or infinite coordinates (the first is vertex " + std::to_string(first) +
                         "). Remove or repair them before computing features.");
    check_coordinate_range(V);

    // The faces in parts (parallel_ranges), each counting its zero-area faces and its first one;
    // a face with a vertex out of range throws at once, the lowest such face of its part (and
    // the lower part's exception wins): the error of a single pass.
    struct Zero {
        long count = 0, first = -1;
    } part[2];
    parallel_ranges(static_cast<int>(nf), threads, [&](int lo, int hi) {
        Zero& z = part[lo == 0 ? 0 : 1];  // the first part starts at 0, the second after it
        for (long f = lo; f < hi; ++f) {
            const int a = F[3 * f], b = F[3 * f + 1], c = F[3 * f + 2];
            if (a < 0 || b < 0 || c < 0 || a >= nv || b >= nv || c >= nv)
                throw InputError("Face " + std::to_string(f) + " references a vertex that does not exist.");
            if (a == b || b == c || a == c) {
                if (z.count++ == 0) z.first = f;
                continue;
            }
            const double* p = &V[3 * a];
            const double* q = &V[3 * b];
            const double* r = &V[3 * c];
            const double u[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
            const double w[3] = {r[0] - p[0], r[1] - p[1], r[2] - p[2]};
            const double x = u[1] * w[2] - u[2] * w[1], y = u[2] * w[0] - u[0] * w[2], z2 = u[0] * w[1] - u[1] * w[0];
            const double cross2 = x * x + y * y + z2 * z2;
            const double l0 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
            const double l1 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
            const double l2 =
                (r[0] - q[0]) * (r[0] - q[0]) + (r[1] - q[1]) * (r[1] - q[1]) + (r[2] - q[2]) * (r[2] - q[2]);
            const double lmax2 = std::max(l0, std::max(l1, l2));
            if (!(cross2 > 1e-24 * lmax2 * lmax2)) {
                if (z.count++ == 0) z.first = f;
            }
        }
    });
    const long zero = part[0].count + part[1].count;
    first = part[0].count ? part[0].first : part[1].first;
    if (zero)
        throw InputError(plural(zero, "face has", "faces have") + " zero area (the first is face " +
                         std::to_string(first) +
                         "): their normals and hinge angles are undefined. Run Filters > Cleaning and "
                         "Repairing > Remove Zero Area Faces (pymeshlab: meshing_remove_null_faces).");
}

void check_vertex_area(const std::vector<double>* vertex_area, std::size_t nv)
{
    if (vertex_area && vertex_area->size() != nv)
        throw InputError("vertex_area: one area per vertex expected, got " + std::to_string(vertex_area->size()) +
                         " for " + std::to_string(nv) + " vertices.");
}

void check_edges(const std::vector<double>& V, const EdgeCheck& check)
{
    const long nonmanifold = check.nonmanifold, flipped = check.flipped, border = check.border,
               interior = check.interior;
    if (nonmanifold)
        throw InputError(plural(nonmanifold, "edge is", "edges are") +
                         " shared by more than two faces (non-manifold). Run Filters > Cleaning and "
                         "Repairing > Repair non Manifold Edges (pymeshlab: meshing_repair_non_manifold_edges).");
    if (flipped)
        throw InputError(plural(flipped, "edge joins faces", "edges join faces") +
                         " with opposite orientations, so convex and concave cannot be told apart there. "
                         "Run Filters > Normals, Curvatures and Orientation > Re-Orient all faces coherently "
                         "(pymeshlab: meshing_re_orient_faces_coherently).");

    if (border) {
        // Duplicated vertices show up as border edges whose vertices share their position with
        // another border vertex. Only border vertices can be affected, so only they are sorted.
        std::vector<int> bv = check.border_edges;  // a copy: stage 1 reads the border edges after the checks
        std::sort(bv.begin(), bv.end());
        bv.erase(std::unique(bv.begin(), bv.end()), bv.end());
        auto pos = [&](int i) { return std::array<double, 3>{V[3 * i], V[3 * i + 1], V[3 * i + 2]}; };
        std::sort(bv.begin(), bv.end(), [&](int i, int j) { return pos(i) < pos(j); });
        long dup = 0;
        for (size_t k = 1; k < bv.size(); ++k)
            if (pos(bv[k]) == pos(bv[k - 1])) ++dup;
        if (dup)
            throw InputError(plural(dup, "border vertex shares its", "border vertices share their") +
                             " position with another vertex: the surface is cut open along duplicated "
                             "vertices. Run Filters > Cleaning and Repairing > Remove Duplicate Vertices "
                             "(pymeshlab: meshing_remove_duplicate_vertices).");
    }
    if (interior == 0)
        throw InputError(
            "The mesh has no interior edge (no two faces share an edge), so it has no hinge "
            "angles: this filter needs a connected triangle surface, not isolated triangles.");
}

long close_border_vertices(const std::vector<double>& V, const std::vector<int>& border_edges, double tolerance)
{
    std::vector<int> bv = border_edges;
    std::sort(bv.begin(), bv.end());
    bv.erase(std::unique(bv.begin(), bv.end()), bv.end());
    if (bv.size() < 2 || !(tolerance > 0)) return 0;
    std::vector<std::pair<int, int>> joined;  // the border edges, smaller vertex first, sorted
    joined.reserve(border_edges.size() / 2);
    for (size_t k = 0; k + 1 < border_edges.size(); k += 2)
        joined.emplace_back(std::min(border_edges[k], border_edges[k + 1]),
                            std::max(border_edges[k], border_edges[k + 1]));
    std::sort(joined.begin(), joined.end());
    // The border vertices in cells of side `tolerance` from the corner of their box, sorted by
    // cell; each vertex is compared with those of its cell and the 26 around it (a sorted array
    // rather than a hash map: the same cost here, and no order of its own). A sweep along one
    // axis would compare every pair of a border that lies in a plane across it.
    double lo[3] = {V[3 * bv[0]], V[3 * bv[0] + 1], V[3 * bv[0] + 2]};
    for (int v : bv)
        for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], V[3 * v + k]);
    using Cell = std::array<long long, 3>;
    auto cell_of = [&](int v) {
        Cell c;
        for (int k = 0; k < 3; ++k) c[k] = static_cast<long long>(std::floor((V[3 * v + k] - lo[k]) / tolerance));
        return c;
    };
    std::vector<std::pair<Cell, int>> cells;
    cells.reserve(bv.size());
    for (int v : bv) cells.emplace_back(cell_of(v), v);
    std::sort(cells.begin(), cells.end());
    std::vector<std::uint8_t> close(V.size() / 3, 0);
    const double t2 = tolerance * tolerance;
    for (const auto& [c, i] : cells)
        for (long long dx = -1; dx <= 1; ++dx)
            for (long long dy = -1; dy <= 1; ++dy)
                for (long long dz = -1; dz <= 1; ++dz) {
                    const Cell n = {c[0] + dx, c[1] + dy, c[2] + dz};
                    auto at = std::lower_bound(cells.begin(), cells.end(), std::make_pair(n, -1));
                    for (; at != cells.end() && at->first == n; ++at) {
                        const int j = at->second;
                        if (j <= i) continue;  // each pair once
                        double d2 = 0;
                        for (int k = 0; k < 3; ++k) d2 += (V[3 * j + k] - V[3 * i + k]) * (V[3 * j + k] - V[3 * i + k]);
                        if (d2 > t2) continue;
                        if (std::binary_search(joined.begin(), joined.end(), std::make_pair(i, j))) continue;
                        close[i] = close[j] = 1;
                    }
                }
    return static_cast<long>(std::count(close.begin(), close.end(), std::uint8_t{1}));
}

EdgeTopology check_triangle_mesh(const std::vector<double>& V, const std::vector<int>& F)
{
    check_vertices_and_faces(V, F);
    return checked_edge_topology(V, F);
}

EdgeTopology checked_edge_topology(const std::vector<double>& V, const std::vector<int>& F)
{
    EdgeCheck check;
    EdgeTopology topo =
        build_edge_topology(static_cast<int>(V.size() / 3), F, [&](const EdgeRecord& e) { check.add(e); });
    check_edges(V, check);
    return topo;
}

VertexGraph check_triangle_mesh_graph(const std::vector<double>& V, const std::vector<int>& F,
                                      std::vector<int>* edges_out)
{
    check_vertices_and_faces(V, F);
    const int nv = static_cast<int>(V.size() / 3);
    std::vector<int> edges;
    edges.reserve(F.size() + 16);
    EdgeCheck check;
    for_each_edge(nv, F, [&](const EdgeRecord& e) {
        check.add(e);
        edges.push_back(e.a);
        edges.push_back(e.b);
    });
    VertexGraph g;
    g.border.assign(nv, 0);
    for (int v : check.border_edges) g.border[v] = 1;
    check_edges(V, check);
    g.adjacency = adjacency_from_edges(nv, edges);
    if (edges_out) *edges_out = std::move(edges);
    return g;
}

}  // namespace featreg
