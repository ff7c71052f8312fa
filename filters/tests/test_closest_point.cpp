// segment_distance and closest_on_triangle (filters/core/closest_point.h).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "closest_point.h"

using namespace featreg;

namespace {

P3 nearest(P3 p, P3 a, P3 b, P3 c)
{
    return closest_on_triangle(p, a, b, c, b - a, c - a, p - a);
}

}  // namespace

TEST(ClosestPoint, SegmentDistance)
{
    const P3 a{0, 0, 0}, b{2, 0, 0};
    EXPECT_DOUBLE_EQ(segment_distance({1, 3, 0}, a, b), 3.0);   // above the middle
    EXPECT_DOUBLE_EQ(segment_distance({-3, 4, 0}, a, b), 5.0);  // beyond a
    EXPECT_DOUBLE_EQ(segment_distance({5, 0, 4}, a, b), 5.0);   // beyond b
    EXPECT_DOUBLE_EQ(segment_distance({3, 4, 0}, a, a), 5.0);   // a point
}

TEST(ClosestPoint, RegionsOfTheTriangle)
{
    const P3 a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0};
    auto same = [](P3 x, P3 y) { return x.x == y.x && x.y == y.y && x.z == y.z; };
    EXPECT_TRUE(same(nearest({0.25, 0.25, 2}, a, b, c), P3{0.25, 0.25, 0}));  // above the face
    EXPECT_TRUE(same(nearest({-1, -2, 1}, a, b, c), a));                      // beyond each corner
    EXPECT_TRUE(same(nearest({3, -1, 0}, a, b, c), b));
    EXPECT_TRUE(same(nearest({-1, 3, -1}, a, b, c), c));
    EXPECT_TRUE(same(nearest({0.5, -1, 1}, a, b, c), P3{0.5, 0, 0}));  // beyond each edge
    EXPECT_TRUE(same(nearest({-1, 0.5, 0}, a, b, c), P3{0, 0.5, 0}));
    const P3 q = nearest({1, 1, 0}, a, b, c);
    EXPECT_DOUBLE_EQ(q.x, 0.5);
    EXPECT_DOUBLE_EQ(q.y, 0.5);
}

// q is the nearest point of the (convex) triangle to p exactly when q is on the triangle and
// (p - q) . (x - q) <= 0 for its three corners x.
TEST(ClosestPoint, RandomPointsAndTrianglesSatisfyTheOptimalityCondition)
{
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    auto random_point = [&] { return P3{u(rng), u(rng), u(rng)}; };
    for (int i = 0; i < 20000; ++i) {
        const P3 a = random_point(), b = random_point(), c = random_point(), p = random_point();
        const P3 n = cross(b - a, c - a);
        const double area2 = norm(n);
        if (area2 < 1e-3) continue;
        const P3 q = nearest(p, a, b, c);
        // On the triangle: in its plane, with barycentric coordinates in [0, 1].
        EXPECT_NEAR(dot(q - a, n) / area2, 0.0, 1e-12);
        const double wa = dot(cross(b - q, c - q), n) / (area2 * area2);
        const double wb = dot(cross(c - q, a - q), n) / (area2 * area2);
        const double wc = 1 - wa - wb;
        for (double w : {wa, wb, wc}) {
            EXPECT_GE(w, -1e-9);
            EXPECT_LE(w, 1 + 1e-9);
        }
        const double scale = norm(p - q) * (norm(b - a) + norm(c - a)) + 1e-12;
        for (const P3& x : {a, b, c}) EXPECT_LE(dot(p - q, x - q), 1e-9 * scale);
    }
}
