// Small meshes with known answers for the core unit tests.
#pragma once

#include <array>
#include <cmath>
#include <map>
#include <set>
#include <tuple>
#include <algorithm>
#include <numeric>
#include <random>
#include <vector>

#include "mesh_geometry.h"

namespace featreg::test {

struct Mesh {
    std::vector<double> V;
    std::vector<int> F;
    int nv() const { return static_cast<int>(V.size() / 3); }
};

inline Mesh tetrahedron()
{
    return {{0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3}};
}

// The boundary surface of a union of unit voxels (integer cell coordinates), each boundary
// square split into two triangles, vertices shared, faces oriented outwards. The voxels must not
// touch along an edge or a corner only (that would make the surface non-manifold).
inline Mesh voxel_surface(const std::set<std::array<int, 3>>& cells)
{
    Mesh m;
    std::map<std::array<int, 3>, int> index;
    auto vid = [&](std::array<int, 3> p) {
        auto it = index.find(p);
        if (it != index.end()) return it->second;
        const int i = static_cast<int>(index.size());
        index[p] = i;
        m.V.insert(m.V.end(), {double(p[0]), double(p[1]), double(p[2])});
        return i;
    };
    for (const auto& c : cells)
        for (int axis = 0; axis < 3; ++axis)
            for (int side = 0; side < 2; ++side) {
                std::array<int, 3> n = c;
                n[axis] += side ? 1 : -1;
                if (cells.count(n)) continue;
                const int u = (axis + 1) % 3, w = (axis + 2) % 3;
                std::array<int, 3> o = c;
                o[axis] += side;
                std::array<int, 3> p[4] = {o, o, o, o};
                p[1][u] += 1;
                p[2][u] += 1;
                p[2][w] += 1;
                p[3][w] += 1;
                // (u, w, axis) is right-handed: p0 p1 p2 p3 turns counter-clockwise about +axis.
                int q[4] = {vid(p[0]), vid(p[1]), vid(p[2]), vid(p[3])};
                if (!side) std::swap(q[1], q[3]);
                m.F.insert(m.F.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
            }
    return m;
}

// A cube of side n made of n^3 voxels: an n x n grid on each face.
inline Mesh cube(int n)
{
    std::set<std::array<int, 3>> cells;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) cells.insert({i, j, k});
    return voxel_surface(cells);
}

// An L-shaped prism: three voxels, with one reflex (concave) vertical edge at x = y = 1.
inline Mesh l_prism()
{
    return voxel_surface({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
}

// A flat n x m grid of unit squares in the plane z = 0, two triangles per square, vertex (i, j)
// at index j * (n + 1) + i.
inline Mesh grid(int n, int m)
{
    Mesh g;
    for (int j = 0; j <= m; ++j)
        for (int i = 0; i <= n; ++i) g.V.insert(g.V.end(), {double(i), double(j), 0.0});
    for (int j = 0; j < m; ++j)
        for (int i = 0; i < n; ++i) {
            const int a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
            g.F.insert(g.F.end(), {a, b, c, a, c, d});
        }
    return g;
}

// Two 6 x 6 grids sharing one vertex: the corner (6, 6) of the first is the corner (0, 0) of the
// second, shifted by (6, 6) (a bowtie: a non-manifold vertex). `shared` is that vertex's index.
inline Mesh bowtie_grids(int& shared)
{
    Mesh a = grid(6, 6);
    shared = a.nv() - 1;
    const Mesh b = grid(6, 6);
    std::vector<int> map(b.nv());
    for (int v = 0; v < b.nv(); ++v) {
        if (v == 0) {
            map[v] = shared;
            continue;
        }
        map[v] = a.nv();
        a.V.insert(a.V.end(), {b.V[3 * v] + 6, b.V[3 * v + 1] + 6, 0.0});
    }
    for (int x : b.F) a.F.push_back(map[x]);
    return a;
}

// The mesh m with its vertices renumbered by a random permutation (seeded): vertex v of m is
// vertex perm[v] of the result, and the faces follow.
inline Mesh permuted(const Mesh& m, std::vector<int>& perm, unsigned seed)
{
    perm.resize(m.nv());
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), std::mt19937(seed));
    Mesh p;
    p.V.resize(m.V.size());
    for (int v = 0; v < m.nv(); ++v)
        for (int k = 0; k < 3; ++k) p.V[3 * perm[v] + k] = m.V[3 * v + k];
    for (int i : m.F) p.F.push_back(perm[i]);
    return p;
}

// The mesh m turned inside out: every face walks its corners the other way.
inline Mesh inside_out(Mesh m)
{
    m.F = turned_faces(std::move(m.F));
    return m;
}

// The mesh m without the faces whose three corners have z == top (the lid of a box).
inline Mesh without_lid(Mesh m, double top)
{
    std::vector<int> kept;
    for (size_t f = 0; f < m.F.size(); f += 3) {
        bool lid = true;
        for (int k = 0; k < 3; ++k) lid = lid && m.V[3 * m.F[f + k] + 2] == top;
        if (!lid) kept.insert(kept.end(), {m.F[f], m.F[f + 1], m.F[f + 2]});
    }
    m.F = kept;
    return m;
}

}  // namespace featreg::test
