// The core's one way of splitting a loop between threads: contiguous parts, so that each thread
// writes only its own range and the results do not depend on the number of threads.
#pragma once

#include <exception>
#include <thread>

namespace featreg {

// The smallest n that parallel_ranges splits: below it a thread costs more than it saves.
constexpr int kParallelMinimum = 4096;

// The threads parallel_ranges can use here: 2 where the machine has two cores or more, else 1.
inline int machine_threads()
{
    return std::thread::hardware_concurrency() > 1 ? 2 : 1;
}

// body(lo, hi) over [0, n) in `threads` contiguous parts (at most 2: the machines the project is
// measured on have two cores), the calling thread taking the first; one part where threads < 2
// or n < kParallelMinimum. An exception of a part is rethrown here, after both have ended.
template <class Body>
void parallel_ranges(int n, int threads, Body body)
{
    if (threads < 2 || n < kParallelMinimum) {
        body(0, n);
        return;
    }
    const int mid = n / 2;
    std::exception_ptr failed;
    std::thread worker([&]() {
        try {
            body(mid, n);
        } catch (...) {
            failed = std::current_exception();
        }
    });
    try {
        body(0, mid);
    } catch (...) {
        worker.join();
        throw;
    }
    worker.join();
    if (failed) std::rethrow_exception(failed);
}

// first() on another thread and second() on the calling one where threads > 1; they must not
// depend on each other. An exception of either is rethrown here, after both have ended (the
// first's if both threw). Where threads < 2, they run in turn, and an exception of first() ends
// the call before second() runs.
template <class First, class Second>
void parallel_invoke(int threads, First first, Second second)
{
    if (threads < 2) {
        first();
        second();
        return;
    }
    std::exception_ptr failed;
    std::thread worker([&]() {
        try {
            first();
        } catch (...) {
            failed = std::current_exception();
        }
    });
    try {
        second();
    } catch (...) {
        worker.join();
        if (failed) std::rethrow_exception(failed);
        throw;
    }
    worker.join();
    if (failed) std::rethrow_exception(failed);
}

}  // namespace featreg
