#include "cut_mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "mesh_checks.h"
#include "vec3.h"

namespace featreg {
namespace {

// The vertex standing for each cut edge's contour point (-1: the edge is not cut), the new
// points appended to `out`.
std::vector<int> cut_points(const std::vector<double>& V, const EdgeTopology& topo,
                            const std::vector<ContourLoop>& loops, CutMesh& out)
{
    std::vector<int> point(topo.num_edges(), -1);
    for (const ContourLoop& l : loops)
        for (size_t i = 0; i < l.edges.size(); ++i) {
            const int e = l.edges[i], in = l.inside_vertex[i], outv = l.outside_vertex[i];
            if (point[e] >= 0) continue;  // an edge is on the contour once; keep the first point
            const double t = std::clamp(l.t[i], 0.0, 1.0);
            if (t >= 1 - kCutSnap || t <= kCutSnap) {
                point[e] = t >= 1 - kCutSnap ? in : outv;
                ++out.snapped;
                continue;
            }
            point[e] = static_cast<int>(out.V.size() / 3);
            for (int k = 0; k < 3; ++k) out.V.push_back(t * V[3 * in + k] + (1 - t) * V[3 * outv + k]);
            out.point_inside.push_back(in);
            out.point_outside.push_back(outv);
            out.point_t.push_back(t);
        }
    return point;
}

double triangle_area(const std::vector<double>& V, int a, int b, int c)
{
    const P3 pa = at(V, a);
    return 0.5 * norm(cross(at(V, b) - pa, at(V, c) - pa));
}

class FaceCutter
{
public:
    FaceCutter(CutMesh& out) : out_(out) {}

    // Adds the polygon `poly` (3 or 4 corners in the source face's order) as triangles of
    // `region`, after merging corners that a snapped point made equal.
    void add_polygon(std::array<int, 4> poly, int n, int region, int source)
    {
        int m = 0;
        for (int i = 0; i < n; ++i)
            if (m == 0 || poly[i] != poly[m - 1]) poly[m++] = poly[i];
        while (m > 1 && poly[m - 1] == poly[0]) --m;
        if (m < 3) return;  // nothing left of this piece
        if (m == 3) {
            add_triangle(poly[0], poly[1], poly[2], region, source);
            return;
        }
        // Of the two diagonals, the one whose smaller triangle is larger.
        const auto& V = out_.V;
        const double a02 =
            std::min(triangle_area(V, poly[0], poly[1], poly[2]), triangle_area(V, poly[0], poly[2], poly[3]));
        const double a13 =
            std::min(triangle_area(V, poly[0], poly[1], poly[3]), triangle_area(V, poly[1], poly[2], poly[3]));
        if (a02 >= a13) {
            add_triangle(poly[0], poly[1], poly[2], region, source);
            add_triangle(poly[0], poly[2], poly[3], region, source);
        } else {
            add_triangle(poly[0], poly[1], poly[3], region, source);
            add_triangle(poly[1], poly[2], poly[3], region, source);
        }
    }

    void add_triangle(int a, int b, int c, int region, int source)
    {
        out_.F.insert(out_.F.end(), {a, b, c});
        out_.face_region.push_back(region);
        out_.source_face.push_back(source);
    }

private:
    CutMesh& out_;
};

}  // namespace

CutMesh cut_mesh_along_contour(const std::vector<double>& V, const std::vector<int>& F, const EdgeTopology& topo,
                               const std::vector<int>& region, const std::vector<ContourLoop>& loops)
{
    const int nv = static_cast<int>(V.size() / 3), nf = static_cast<int>(F.size() / 3);
    if (static_cast<int>(region.size()) != nv)
        throw InputError("cut mesh: one region label per vertex is needed, got " + std::to_string(region.size()) +
                         " for " + std::to_string(nv) + " vertices");
    CutMesh out;
    out.source_vertices = nv;
    out.V = V;
    const std::vector<int> point = cut_points(V, topo, loops, out);
    const std::vector<int> face_edges = face_edge_table(topo, F);
    out.F.reserve(F.size() + 9 * loops.size());
    FaceCutter cutter(out);

    for (int f = 0; f < nf; ++f) {
        const int* c = &F[3 * f];
        const bool in[3] = {region[c[0]] >= 0, region[c[1]] >= 0, region[c[2]] >= 0};
        const int inside = in[0] + in[1] + in[2];
        if (inside == 0 || inside == 3) {
            cutter.add_triangle(c[0], c[1], c[2], inside ? region[c[0]] : -1, f);
            continue;
        }
        // The corner alone on its side, and the two cut edges next to it: k-1 -> k and k -> k+1.
        int k = 0;
        while (in[k] == (inside == 1 ? false : true)) ++k;
        const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
        const int p_next = point[face_edges[3 * f + k]];   // on edge (k, k+1)
        const int p_prev = point[face_edges[3 * f + k2]];  // on edge (k+2, k)
        if (p_next < 0 || p_prev < 0)
            throw InputError(
                "cut mesh: an edge between a region and the outside has no contour point "
                "(the loops do not belong to these region labels)");
        const int lone_region = in[k] ? region[c[k]] : -1;
        const int other_region = in[k] ? -1 : region[in[k1] ? c[k1] : c[k2]];
        cutter.add_polygon({c[k], p_next, p_prev, -1}, 3, lone_region, f);
        cutter.add_polygon({p_next, c[k1], c[k2], p_prev}, 4, other_region, f);
        ++out.cut_faces;
    }
    return out;
}

}  // namespace featreg
