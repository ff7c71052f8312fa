#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "mesh_checks.h"
#include "mesh_geometry.h"
#include "mesh_topology.h"
#include "test_meshes.h"

using namespace featreg;

namespace {

// The border edges of m as EdgeCheck collects them (each in the direction its face walks it).
std::vector<int> border_edges(const test::Mesh& m)
{
    EdgeCheck check;
    for_each_edge(m.nv(), m.F, [&](const EdgeRecord& e) { check.add(e); });
    return check.border_edges;
}

Enclosure enclosure_of(const test::Mesh& m, int threads = 1)
{
    return enclosure(m.V, m.F, border_edges(m), threads);
}

}  // namespace

TEST(Enclosure, ClosedBoxEnclosesItsVolume)
{
    const test::Mesh box = test::cube(3);  // side 3: volume 27, area 54
    ASSERT_TRUE(border_edges(box).empty());
    const Enclosure e = enclosure_of(box);
    EXPECT_NEAR(e.volume_ratio, 27.0 / std::pow(54.0, 1.5), 1e-12);
    EXPECT_EQ(e.cap_share, 0.0);
    // Turned inside out: the same volume, negative.
    const Enclosure turned = enclosure_of(test::inside_out(box));
    EXPECT_NEAR(turned.volume_ratio, -e.volume_ratio, 1e-12);
    // Whatever the size, the place and the threads.
    test::Mesh far = box;
    for (size_t i = 0; i < far.V.size(); ++i) far.V[i] = far.V[i] * 1e150 + (i % 3 == 0 ? 7e152 : -3e151);
    const Enclosure f = enclosure_of(far);
    EXPECT_NEAR(f.volume_ratio, e.volume_ratio, 1e-12);
    EXPECT_EQ(enclosure_of(box, 2).volume_ratio, e.volume_ratio);
    // An unreferenced vertex far away moves the bounding box, not the result.
    test::Mesh lone = box;
    lone.V.insert(lone.V.end(), {1e12, -1e12, 1e12});
    EXPECT_NEAR(enclosure_of(lone).volume_ratio, e.volume_ratio, 1e-12);
}

TEST(Enclosure, OpenBoxIsClosedByTheFanOfItsHole)
{
    // The box of side 3 without its lid: 45 of area and a hole of 9, whose fan restores the volume.
    const test::Mesh open = test::without_lid(test::cube(3), 3.0);
    ASSERT_EQ(border_edges(open).size(), 2u * 12);  // the rim: 12 edges
    const Enclosure e = enclosure_of(open);
    EXPECT_NEAR(e.volume_ratio, 27.0 / std::pow(45.0, 1.5), 1e-12);
    EXPECT_NEAR(e.cap_share, 9.0 / 45.0, 1e-12);
    EXPECT_NEAR(enclosure_of(test::inside_out(open)).volume_ratio, -e.volume_ratio, 1e-12);
}

TEST(Enclosure, FlatPatchEnclosesNothingAndNeedsAFanOfItsOwnArea)
{
    const test::Mesh g = test::grid(4, 4);
    const Enclosure e = enclosure_of(g);
    EXPECT_NEAR(e.volume_ratio, 0.0, 1e-12);
    EXPECT_NEAR(e.cap_share, 1.0, 1e-12);
}
