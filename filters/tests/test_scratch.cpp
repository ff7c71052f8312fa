// The core's scratch arrays (filters/core/scratch.h).
#include <gtest/gtest.h>

#include <cstddef>

#include "scratch.h"

using namespace featreg;

TEST(ScratchArray, ShrinkKeepsTheFirstElements)
{
    for (const std::size_t n : {std::size_t(1000), std::size_t(3) << 20}) {  // on the heap, and mapped
        ScratchArray<int> x(n);
        for (std::size_t i = 0; i < n; ++i) x[i] = static_cast<int>(i);
        x.shrink(n / 3 + 1);
        ASSERT_EQ(x.size(), n / 3 + 1);
        for (std::size_t i = 0; i < x.size(); ++i) ASSERT_EQ(x[i], static_cast<int>(i));
        x.shrink(n);  // no growth
        EXPECT_EQ(x.size(), n / 3 + 1);
        x.shrink(0);
        EXPECT_EQ(x.size(), 0u);
        EXPECT_EQ(x.data(), nullptr);
    }
}
