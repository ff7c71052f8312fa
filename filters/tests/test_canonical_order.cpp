#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "bending_at_scale.h"
#include "canonical_order.h"
#include "mesh_geometry.h"
#include "test_meshes.h"

using namespace featreg;

namespace {

// m with its faces shuffled and each face's corners rotated (orientation kept).
test::Mesh shuffled_faces(const test::Mesh& m, unsigned seed)
{
    std::mt19937 rng(seed);
    const int nf = static_cast<int>(m.F.size() / 3);
    std::vector<int> order(nf);
    for (int f = 0; f < nf; ++f) order[f] = f;
    std::shuffle(order.begin(), order.end(), rng);
    test::Mesh out;
    out.V = m.V;
    for (int f : order) {
        const int r = static_cast<int>(rng() % 3);
        for (int k = 0; k < 3; ++k) out.F.push_back(m.F[3 * f + (k + r) % 3]);
    }
    return out;
}

// The canonical mesh c of m is that of m renumbered (vertices, faces and corners) by each of
// `seeds` seeds, and its vertices map to the renumbered ones.
void expect_the_same_for_any_numbering(const test::Mesh& m, const CanonicalMesh& c, unsigned seeds)
{
    for (unsigned seed = 1; seed <= seeds; ++seed) {
        std::vector<int> perm;
        const test::Mesh p = shuffled_faces(test::permuted(m, perm, seed), seed);
        const CanonicalMesh q = canonical_mesh(p.V, p.F);
        EXPECT_EQ(q.V, c.V);
        EXPECT_EQ(q.F, c.F);
        for (size_t i = 0; i < q.vertex.size(); ++i) EXPECT_EQ(q.vertex[i], perm[c.vertex[i]]);
    }
}

}  // namespace

TEST(CanonicalOrder, SameForAnyNumberingOfVerticesFacesAndCorners)
{
    const test::Mesh m = test::cube(5);
    expect_the_same_for_any_numbering(m, canonical_mesh(m.V, m.F), 4);
}

TEST(CanonicalOrder, KeepsEveryFaceWithItsOrientation)
{
    const test::Mesh m = test::grid(7, 5);
    const CanonicalMesh c = canonical_mesh(m.V, m.F);
    ASSERT_EQ(c.F.size(), m.F.size());
    for (size_t f = 0; f < c.face.size(); ++f) {
        const int* in = &m.F[3 * c.face[f]];
        const int* out = &c.F[3 * f];
        // The same triangle, its corners rotated: a cyclic shift of the input's corners.
        bool same = false;
        for (int r = 0; r < 3; ++r)
            same = same || (c.vertex[out[0]] == in[r] && c.vertex[out[1]] == in[(r + 1) % 3] &&
                            c.vertex[out[2]] == in[(r + 2) % 3]);
        EXPECT_TRUE(same) << f;
        EXPECT_LT(out[0], out[1]);
        EXPECT_LT(out[0], out[2]);
    }
    for (size_t f = 1; f < c.face.size(); ++f) EXPECT_LE(c.F[3 * (f - 1)], c.F[3 * f]);
}

TEST(CanonicalOrder, AFanAroundOneVertexIsSortedToo)
{
    // A cone of 40 faces whose apex is the first vertex of the Morton order (the corner of the
    // box): its 40 faces share their smallest corner, more than the insertion sort takes, and
    // come out in the order of their other corners whatever the input's numbering.
    test::Mesh m;
    m.V = {0.0, 0.0, 0.0};
    const int n = 40;
    for (int i = 0; i < n; ++i) {
        const double t = 2 * 3.14159265358979 * i / n;
        m.V.insert(m.V.end(), {2 + std::cos(t), 2 + std::sin(t), 1.0 + 0.01 * i});
    }
    for (int i = 0; i < n; ++i) m.F.insert(m.F.end(), {0, 1 + i, 1 + (i + 1) % n});
    const CanonicalMesh c = canonical_mesh(m.V, m.F);
    ASSERT_EQ(c.vertex[0], 0);
    for (size_t f = 1; f < c.face.size(); ++f)
        EXPECT_TRUE(std::lexicographical_compare(c.F.data() + 3 * (f - 1), c.F.data() + 3 * f, c.F.data() + 3 * f,
                                                 c.F.data() + 3 * f + 3))
            << f;
    expect_the_same_for_any_numbering(m, c, 3);
}

TEST(CanonicalOrder, TurnedFacesOfACanonicalMeshAreTheTurnedMeshsCanonicalFaces)
{
    // What stage 3 runs on for a mesh whose faces point inward (stage3::outward_faces): the
    // canonical faces of the canonical mesh turned are those of the turned input, whatever its
    // numbering, so the mesh and its inside-out copy reach stage 3 alike.
    const test::Mesh m = test::cube(4);
    const CanonicalMesh c = canonical_mesh(m.V, m.F);
    const std::vector<int> turned = canonical_faces(static_cast<int>(c.V.size() / 3), turned_faces(c.F));
    for (unsigned seed = 1; seed <= 3; ++seed) {
        const test::Mesh inside_out = test::inside_out(shuffled_faces(m, seed));
        const CanonicalMesh t = canonical_mesh(inside_out.V, inside_out.F);
        EXPECT_EQ(t.vertex, c.vertex);
        EXPECT_EQ(t.F, turned) << seed;
    }
    EXPECT_EQ(canonical_faces(static_cast<int>(c.V.size() / 3), c.F), c.F);  // the canonical faces are canonical
}

// On two threads, the faces part splits the faces and the buckets between them: the same faces
// and the same face map as on one (a mesh large enough to be split).
TEST(CanonicalOrder, TheSameOnTwoThreads)
{
    std::vector<int> perm;
    const test::Mesh m = shuffled_faces(test::permuted(test::grid(90, 70), perm, 2), 2);
    const int nv = m.nv();
    std::vector<int> rank(nv);
    const std::vector<int> order = morton_order(m.V);
    for (int i = 0; i < nv; ++i) rank[order[i]] = i;
    std::vector<int> one, two;
    const std::vector<int> F1 = canonical_faces(nv, m.F, &rank, &one, 1);
    const std::vector<int> F2 = canonical_faces(nv, m.F, &rank, &two, 2);
    ASSERT_GE(m.F.size() / 3, 4096u);
    EXPECT_EQ(F1, F2);
    EXPECT_EQ(one, two);
    EXPECT_EQ(canonical_faces(nv, F1, nullptr, nullptr, 2), F1);
}
