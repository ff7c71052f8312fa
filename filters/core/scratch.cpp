#include "scratch.h"

#include <algorithm>
#include <mutex>
#include <utility>

namespace featreg {
namespace scratch_pool {
namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kEnabled = false;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kEnabled = false;
#else
constexpr bool kEnabled = true;
#endif
#else
constexpr bool kEnabled = true;
#endif

// The kept blocks, oldest first. Written here rather than taken from a library: the C++17
// standard library's pools (std::pmr) either never give memory back (monotonic) or keep every
// block they ever held (synchronized_pool_resource, until destroyed), and neither bounds what it
// keeps between uses.
struct Pool {
    std::mutex mutex;
    std::vector<std::pair<void*, std::size_t>> blocks;
    std::size_t bytes = 0;
};

// Never destroyed: an array released during the process's exit still finds it.
Pool& pool()
{
    static Pool* const p = new Pool;
    return *p;
}

}  // namespace

bool enabled()
{
    return kEnabled;
}

void* take(std::size_t bytes, std::size_t& capacity)
{
    if (kEnabled) {
        Pool& p = pool();
        const std::lock_guard<std::mutex> lock(p.mutex);
        auto best = p.blocks.end();
        for (auto it = p.blocks.begin(); it != p.blocks.end(); ++it)
            if (it->second >= bytes && it->second - bytes <= bytes / 4 &&
                (best == p.blocks.end() || it->second < best->second))
                best = it;
        if (best != p.blocks.end()) {
            void* block = best->first;
            capacity = best->second;
            p.bytes -= capacity;
            p.blocks.erase(best);
            return block;
        }
    }
    capacity = bytes;
    return ::operator new(bytes);
}

void give(void* block, std::size_t capacity)
{
    if (!block) return;
    if (!kEnabled || capacity > kPoolMaxBytes) {
        ::operator delete(block);
        return;
    }
    std::vector<void*> freed;  // freed outside the lock
    {
        Pool& p = pool();
        const std::lock_guard<std::mutex> lock(p.mutex);
        p.blocks.emplace_back(block, capacity);
        p.bytes += capacity;
        std::size_t oldest = 0;
        while (p.bytes > kPoolMaxBytes || p.blocks.size() - oldest > kPoolMaxBlocks) {
            freed.push_back(p.blocks[oldest].first);
            p.bytes -= p.blocks[oldest].second;
            ++oldest;
        }
        p.blocks.erase(p.blocks.begin(), p.blocks.begin() + static_cast<std::ptrdiff_t>(oldest));
    }
    for (void* b : freed) ::operator delete(b);
}

std::size_t kept_bytes()
{
    Pool& p = pool();
    const std::lock_guard<std::mutex> lock(p.mutex);
    return p.bytes;
}

std::size_t kept_blocks()
{
    Pool& p = pool();
    const std::lock_guard<std::mutex> lock(p.mutex);
    return p.blocks.size();
}

void clear()
{
    std::vector<std::pair<void*, std::size_t>> blocks;
    {
        Pool& p = pool();
        const std::lock_guard<std::mutex> lock(p.mutex);
        blocks.swap(p.blocks);
        p.bytes = 0;
    }
    for (const auto& b : blocks) ::operator delete(b.first);
}

}  // namespace scratch_pool
}  // namespace featreg
