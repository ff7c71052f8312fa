// The core's scratch arrays (filters/core/scratch.h).
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <functional>
#include <memory>
#include <thread>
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

TEST(ScratchPool, ReleasedBlocksServeTheNextArraysOfTheirSize)
{
    scratch_pool::clear();
    const std::size_t n = 100000;  // 800 KB of doubles: from the heap, pooled
    const double* first = nullptr;
    {
        ScratchArray<double> a(n);
        first = a.data();
        a[n - 1] = 1.0;
    }
    if (!scratch_pool::enabled()) {  // AddressSanitizer: every block freed
        EXPECT_EQ(scratch_pool::kept_blocks(), 0u);
        return;
    }
    EXPECT_EQ(scratch_pool::kept_blocks(), 1u);
    EXPECT_GE(scratch_pool::kept_bytes(), n * sizeof(double));
    {
        // A much smaller array does not take the kept block whole; it comes from the heap while
        // the block stays kept, so its memory is not the block's.
        ScratchArray<double> small(n / 2);
        EXPECT_NE(small.data(), first);
        EXPECT_EQ(scratch_pool::kept_blocks(), 1u);
        // One of about the same size does.
        ScratchArray<double> again(n - 1000);
        EXPECT_EQ(again.data(), first);
        EXPECT_EQ(scratch_pool::kept_blocks(), 0u);
        // Shrinking keeps the whole block for the pool.
        again.shrink(10);
    }
    EXPECT_EQ(scratch_pool::kept_blocks(), 2u);  // the block and the small array's
    scratch_pool::clear();
    EXPECT_EQ(scratch_pool::kept_blocks(), 0u);
    EXPECT_EQ(scratch_pool::kept_bytes(), 0u);
}

TEST(ScratchPool, KeepsAtMostItsBoundsAndSmallArraysNotAtAll)
{
    scratch_pool::clear();
    {
        ScratchArray<char> tiny(scratch_pool::kPoolMinBytes - 1);
    }
    EXPECT_EQ(scratch_pool::kept_blocks(), 0u);
    {
        // More blocks than the pool keeps, and more bytes.
        std::vector<ScratchArray<char>> arrays;
        for (std::size_t k = 0; k < 2 * scratch_pool::kPoolMaxBlocks; ++k)
            arrays.emplace_back(scratch_pool::kPoolMinBytes + 4096 * k);
        for (std::size_t k = 0; k < 24; ++k) arrays.emplace_back(std::size_t(3) << 20);
    }
    EXPECT_LE(scratch_pool::kept_blocks(), scratch_pool::kPoolMaxBlocks);
    EXPECT_LE(scratch_pool::kept_bytes(), scratch_pool::kPoolMaxBytes);
    if (scratch_pool::enabled()) EXPECT_GT(scratch_pool::kept_blocks(), 0u);
    scratch_pool::clear();
}

TEST(ScratchPool, ArraysOnTwoThreadsKeepTheirOwnContents)
{
    scratch_pool::clear();
    auto work = [](int seed, bool& ok) {
        ok = true;
        for (int round = 0; round < 200; ++round) {
            const std::size_t n = 20000 + 1000 * static_cast<std::size_t>((round * 7 + seed) % 13);
            ScratchArray<std::uint32_t> a(n), b(n / 2 + 9000);
            for (std::size_t i = 0; i < n; ++i) a[i] = static_cast<std::uint32_t>(seed * 1000003 + i);
            for (std::size_t i = 0; i < b.size(); ++i) b[i] = static_cast<std::uint32_t>(i ^ seed);
            for (std::size_t i = 0; i < n; ++i) ok = ok && a[i] == static_cast<std::uint32_t>(seed * 1000003 + i);
            for (std::size_t i = 0; i < b.size(); ++i) ok = ok && b[i] == static_cast<std::uint32_t>(i ^ seed);
        }
    };
    bool ok1 = false, ok2 = false;
    std::thread other(work, 1, std::ref(ok1));
    work(2, ok2);
    other.join();
    EXPECT_TRUE(ok1);
    EXPECT_TRUE(ok2);
    EXPECT_LE(scratch_pool::kept_bytes(), scratch_pool::kPoolMaxBytes);
    scratch_pool::clear();
}

TEST(ScratchList, FillsFromTheFront)
{
    ScratchList<double> x(100000);
    EXPECT_TRUE(x.empty());
    for (int i = 0; i < 1000; ++i) x.push_back(0.5 * i);
    ASSERT_EQ(x.size(), 1000u);
    EXPECT_EQ(x.end() - x.begin(), 1000);
    for (int i = 0; i < 1000; ++i) ASSERT_EQ(x.begin()[i], 0.5 * i);
    x.clear();
    EXPECT_TRUE(x.empty());
    x.push_back(3.0);
    EXPECT_EQ(*x.begin(), 3.0);
    x.release();
    EXPECT_TRUE(x.empty());
    EXPECT_EQ(x.begin(), nullptr);
}

TEST(ScratchPool, RecycledVectorsServeTheNextOfTheirSizeZeroed)
{
    scratch_pool::clear();
    const std::size_t n = 100000;  // 800 KB of doubles
    std::vector<double> v = scratch_pool::reused_vector<double>(n);
    ASSERT_EQ(v.size(), n);
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(v[i], 0.0);
    for (std::size_t i = 0; i < n; ++i) v[i] = 1.0 + static_cast<double>(i);
    const double* memory = v.data();
    scratch_pool::recycle(std::move(v));
    if (!scratch_pool::enabled()) {
        EXPECT_EQ(scratch_pool::kept_vectors(), 0u);
        return;
    }
    EXPECT_EQ(scratch_pool::kept_vectors(), 1u);
    std::vector<int> other = scratch_pool::reused_vector<int>(2 * n);  // another type: a new vector
    EXPECT_EQ(scratch_pool::kept_vectors(), 1u);
    std::vector<double> small = scratch_pool::reused_vector<double>(n / 2);  // too small for it
    EXPECT_NE(small.data(), memory);
    std::vector<double> again = scratch_pool::reused_vector<double>(n - 100);
    EXPECT_EQ(again.data(), memory);
    ASSERT_EQ(again.size(), n - 100);
    for (std::size_t i = 0; i < again.size(); ++i) ASSERT_EQ(again[i], 0.0) << i;  // value-initialised
    EXPECT_EQ(scratch_pool::kept_vectors(), 0u);
    // At most kVectorsPerType of a type are kept, none too small or too large.
    for (std::size_t k = 0; k < 2 * scratch_pool::kVectorsPerType; ++k)
        scratch_pool::recycle(std::vector<int>(100000 + 1000 * k));
    scratch_pool::recycle(std::vector<int>(10));
    scratch_pool::recycle(std::vector<int>(scratch_pool::kVectorMaxBytes / sizeof(int) + 1));
    EXPECT_EQ(scratch_pool::kept_vectors(), scratch_pool::kVectorsPerType);
    scratch_pool::clear();
    EXPECT_EQ(scratch_pool::kept_vectors(), 0u);
}

TEST(ScratchPool, NothingKeptWhileALargeRunsArraysAreMapped)
{
    scratch_pool::clear();
    {
        ScratchArray<char> large(scratch_pool::kLargeRunBytes);  // a mapping of its own
        ScratchArray<double> block(100000);
        block[0] = 1.0;
        large[0] = 1;
    }  // block released first, while `large` is mapped
    EXPECT_EQ(scratch_pool::kept_blocks(), 0u);
    {
        ScratchArray<double> block(100000);
        block[0] = 1.0;
    }
    EXPECT_EQ(scratch_pool::kept_blocks(), scratch_pool::enabled() ? 1u : 0u);
    scratch_pool::clear();
}
