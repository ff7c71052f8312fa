// Minimal fork-join over contiguous index ranges, on std::thread.
//
// Why not OpenMP: pymeshlab ships its own libgomp, and a plugin built against the system's
// libgomp would bind to whichever copy the host process loaded first. std::thread has no such
// issue. Results never depend on the number of threads: every parallel loop in the core writes
// disjoint outputs or combines per-thread results in thread order.
#pragma once

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <thread>
#include <vector>

namespace featreg {

// Threads used by the core: the hardware's, capped by the environment variable FEATREG_THREADS
// (FEATREG_THREADS=1 runs everything on the calling thread), at most 16.
inline int max_threads()
{
    int n = static_cast<int>(std::thread::hardware_concurrency());
    if (const char* env = std::getenv("FEATREG_THREADS")) {
        const int cap = std::atoi(env);
        if (cap > 0) n = std::min(n, cap);
    }
    return std::clamp(n, 1, 16);
}

// Number of chunks for n items with at least `grain` items per chunk.
inline int chunk_count(long n, long grain)
{
    return static_cast<int>(std::clamp<long>(n / std::max(grain, 1L), 1, max_threads()));
}

// Calls body(chunk, begin, end) for `chunks` contiguous pieces of [0, n), in parallel. The first
// exception thrown by a body is rethrown after all threads have joined.
template <class Body>
void parallel_chunks(long n, int chunks, Body&& body)
{
    if (chunks <= 1) {
        body(0, 0L, n);
        return;
    }
    std::vector<std::exception_ptr> errors(chunks);
    std::vector<std::thread> pool;
    pool.reserve(chunks - 1);
    auto run = [&](int c) {
        try {
            body(c, n * c / chunks, n * (c + 1) / chunks);
        } catch (...) {
            errors[c] = std::current_exception();
        }
    };
    for (int c = 1; c < chunks; ++c) pool.emplace_back(run, c);
    run(0);
    for (auto& t : pool) t.join();
    for (auto& e : errors)
        if (e) std::rethrow_exception(e);
}

}  // namespace featreg
