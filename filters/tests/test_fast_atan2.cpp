// fast_atan2 (filters/core/fast_atan2.h) against std::atan2.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "fast_atan2.h"

using featreg::fast_atan2;

TEST(FastAtan2, MatchesStdAtan2WithinAnUlpOfPi)
{
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::uniform_int_distribution<int> e(-30, 30);
    const double ulp_pi = std::nextafter(M_PI, 4.0) - M_PI;
    double worst = 0;
    for (int i = 0; i < 2000000; ++i) {
        const double y = std::ldexp(u(rng), e(rng)), x = std::ldexp(u(rng), e(rng));
        worst = std::max(worst, std::abs(fast_atan2(y, x) - std::atan2(y, x)));
    }
    EXPECT_LE(worst, ulp_pi);
}

TEST(FastAtan2, ExactAtTheAnglesTheTestsUse)
{
    const double inf = std::numeric_limits<double>::infinity();
    EXPECT_EQ(fast_atan2(0.0, 1.0), 0.0);
    EXPECT_EQ(fast_atan2(1.0, 1.0), std::atan2(1.0, 1.0));
    EXPECT_EQ(fast_atan2(1.0, 0.0), std::atan2(1.0, 0.0));
    EXPECT_EQ(fast_atan2(-1.0, 0.0), std::atan2(-1.0, 0.0));
    EXPECT_EQ(fast_atan2(0.0, -1.0), std::atan2(0.0, -1.0));
    EXPECT_EQ(fast_atan2(inf, 1.0), std::atan2(1.0, 0.0));
    EXPECT_EQ(fast_atan2(0.0, 0.0), 0.0);
}
