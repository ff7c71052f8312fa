#include "scratch.h"

#include <algorithm>
#include <atomic>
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

std::atomic<std::ptrdiff_t> mapped_bytes{0};

// Never destroyed: an array released during the process's exit still finds it.
Pool& pool()
{
    static Pool* const p = new Pool;
    return *p;
}

// Of the kept items [first, last), the one of the smallest size(item) in [n, n + n / 4] (a smaller
// request does not take a larger block whole), else last.
template <class It, class Size>
It best_fit(It first, It last, std::size_t n, Size size)
{
    It best = last;
    for (It it = first; it != last; ++it)
        if (size(*it) >= n && size(*it) - n <= n / 4 && (best == last || size(*it) < size(*best))) best = it;
    return best;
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
        const auto best = best_fit(p.blocks.begin(), p.blocks.end(), bytes, [](const auto& b) { return b.second; });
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

void count_mapped(std::ptrdiff_t bytes)
{
    mapped_bytes.fetch_add(bytes, std::memory_order_relaxed);
}

void give(void* block, std::size_t capacity)
{
    if (!block) return;
    if (!kEnabled || capacity > kPoolMaxBytes ||
        mapped_bytes.load(std::memory_order_relaxed) >= static_cast<std::ptrdiff_t>(kLargeRunBytes)) {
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

namespace {

template <class T>
struct VectorPool {
    std::mutex mutex;
    std::vector<std::vector<T>> kept;  // oldest first
};

template <class T>
VectorPool<T>& vector_pool()
{
    static VectorPool<T>* const p = new VectorPool<T>;  // never destroyed, as the pool
    return *p;
}

template <class T>
bool keeps(std::size_t capacity)
{
    const std::size_t bytes = capacity * sizeof(T);
    return kEnabled && bytes >= kPoolMinBytes && bytes <= kVectorMaxBytes;
}

}  // namespace

template <class T>
std::vector<T> reused_vector(std::size_t n)
{
    if (keeps<T>(n)) {
        VectorPool<T>& p = vector_pool<T>();
        std::vector<T> v;
        {
            const std::lock_guard<std::mutex> lock(p.mutex);
            const auto best =
                best_fit(p.kept.begin(), p.kept.end(), n, [](const std::vector<T>& k) { return k.capacity(); });
            if (best != p.kept.end()) {
                v = std::move(*best);
                p.kept.erase(best);
            }
        }
        if (v.capacity() >= n) {
            v.clear();
            v.resize(n);
            return v;
        }
    }
    return huge_page_vector<T>(n);
}

template <class T>
void recycle(std::vector<T>&& v)
{
    std::vector<T> gone = std::move(v);
    if (!keeps<T>(gone.capacity())) return;
    std::vector<T> oldest;  // freed outside the lock
    VectorPool<T>& p = vector_pool<T>();
    const std::lock_guard<std::mutex> lock(p.mutex);
    p.kept.push_back(std::move(gone));
    if (p.kept.size() > kVectorsPerType) {
        oldest = std::move(p.kept.front());
        p.kept.erase(p.kept.begin());
    }
}

template std::vector<double> reused_vector<double>(std::size_t);
template std::vector<int> reused_vector<int>(std::size_t);
template void recycle<double>(std::vector<double>&&);
template void recycle<int>(std::vector<int>&&);

std::size_t kept_vectors()
{
    std::size_t n = 0;
    {
        VectorPool<double>& p = vector_pool<double>();
        const std::lock_guard<std::mutex> lock(p.mutex);
        n += p.kept.size();
    }
    VectorPool<int>& p = vector_pool<int>();
    const std::lock_guard<std::mutex> lock(p.mutex);
    return n + p.kept.size();
}

void clear()
{
    std::vector<std::pair<void*, std::size_t>> blocks;
    std::vector<std::vector<double>> doubles;
    std::vector<std::vector<int>> ints;
    {
        Pool& p = pool();
        const std::lock_guard<std::mutex> lock(p.mutex);
        blocks.swap(p.blocks);
        p.bytes = 0;
    }
    {
        VectorPool<double>& p = vector_pool<double>();
        const std::lock_guard<std::mutex> lock(p.mutex);
        doubles.swap(p.kept);
    }
    {
        VectorPool<int>& p = vector_pool<int>();
        const std::lock_guard<std::mutex> lock(p.mutex);
        ints.swap(p.kept);
    }
    for (const auto& b : blocks) ::operator delete(b.first);
}

}  // namespace scratch_pool
}  // namespace featreg
