// The core's scratch arrays (filters/core/scratch.h).
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <memory>
#include <utility>
#include <vector>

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

TEST(ScratchArray, LargeArraysAreDistinctAndReusable)
{
    // Arrays of 4 MB and more are mappings of their own, smaller ones come from the heap: every
    // live array must be its own memory, whatever was released before. (Sizes in 8-byte
    // elements.)
    const size_t sizes[] = {1 << 20, 3 << 20, 1 << 19, 5 << 20, 1 << 20, 2 << 20, 7 << 20, 1 << 21};
    for (int round = 0; round < 3; ++round) {
        std::vector<std::pair<size_t, std::unique_ptr<ScratchArray<std::uint64_t>>>> live;
        for (size_t k = 0; k < std::size(sizes); ++k) {
            live.emplace_back(k, std::make_unique<ScratchArray<std::uint64_t>>(sizes[k]));
            ScratchArray<std::uint64_t>& a = *live.back().second;
            ASSERT_EQ(a.size(), sizes[k]);
            for (size_t i = 0; i < a.size(); i += 509) a[i] = (static_cast<std::uint64_t>(k) << 40) | i;
            if (k % 3 == 2) live.erase(live.begin());  // release some on the way
        }
        for (const auto& [k, a] : live)
            for (size_t i = 0; i < a->size(); i += 509)
                ASSERT_EQ((*a)[i], (static_cast<std::uint64_t>(k) << 40) | i) << "array " << k << " at " << i;
    }
}
