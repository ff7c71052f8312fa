#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "parallel.h"

using namespace featreg;

TEST(Parallel, RangesCoverEveryIndexOnce)
{
    for (int threads : {1, 2})
        for (int n : {0, 1, kParallelMinimum - 1, kParallelMinimum, 3 * kParallelMinimum + 7}) {
            std::vector<int> hits(n, 0);
            parallel_ranges(n, threads, [&](int lo, int hi) {
                for (int i = lo; i < hi; ++i) ++hits[i];
            });
            EXPECT_EQ(std::count(hits.begin(), hits.end(), 1), n) << threads << " " << n;
        }
}

TEST(Parallel, ExceptionsOfEitherPartReachTheCaller)
{
    const int n = 2 * kParallelMinimum;
    for (int failing : {0, 1}) {
        EXPECT_THROW(parallel_ranges(n, 2,
                                     [&](int lo, int) {
                                         if ((lo == 0 ? 0 : 1) == failing) throw std::runtime_error("part");
                                     }),
                     std::runtime_error);
    }
    int ran = 0;
    auto first = [&]() {
        ++ran;
        throw std::runtime_error("first");
    };
    auto second = [&]() { ++ran; };
    for (int threads : {1, 2}) {
        ran = 0;
        try {
            parallel_invoke(threads, first, second);
            ADD_FAILURE();
        } catch (const std::runtime_error& e) {
            EXPECT_STREQ(e.what(), "first");
        }
        EXPECT_EQ(ran, threads == 2 ? 2 : 1) << threads;  // on two threads the second ran too
    }
    // Both throw: the first's exception.
    try {
        parallel_invoke(2, first, []() { throw std::logic_error("second"); });
        ADD_FAILURE();
    } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "first");
    }
}

TEST(Parallel, MachineThreadsAreOneOrTwo)
{
    const int t = machine_threads();
    EXPECT_TRUE(t == 1 || t == 2) << t;
    EXPECT_EQ(t, std::thread::hardware_concurrency() > 1 ? 2 : 1);
}
