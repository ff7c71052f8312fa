// Large temporary arrays for the core: uninitialised, and backed by transparent huge pages where
// the kernel allows it. Page faults are a large share of the cost of a pass over a big mesh
// (0.7 ms per MB with 4 KiB pages on the machine we measured, 0.1 ms with huge pages), and a
// std::vector would also zero the memory before it is overwritten.
//
// A released mapped array (4 MB and more) goes back to the system at once. An earlier version kept
// released mappings for the next arrays (MADV_FREE), which saved their page faults on a later run
// in the same process; but kept pages stay resident until the kernel needs them, and a smaller
// array took a larger kept mapping whole: at 662K vertices they made 170 MB of the all-stages
// filter's peak memory (697 MB against 528 without them, the loaded mesh 216).
//
// Smaller arrays, from the heap, are kept for reuse instead (scratch_pool below), and so are the
// vectors of the mesh in its canonical order that every filter reads: on a small mesh they are
// most of a filter's memory, and the heap gave them back to the system when they were freed (glibc
// returns the top of its heap beyond a threshold of a few MB), so that every run of a filter paid
// their page faults again (at 35K vertices some 2,450 a stage 1 run, 14% of its processor time in
// the kernel on the machine we measured; 45 with the pool). What the pool keeps stays with the
// process between runs: at most kPoolMaxBytes of blocks and kVectorsPerType vectors of each type
// below kVectorMaxBytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace featreg {

// The heap blocks of released scratch arrays, kept for the next ones: a block of at least
// kPoolMinBytes bytes goes to the pool when its array is released and serves the next array of its
// size up to a quarter less (the arrays of a run on the same mesh come back with the same sizes);
// the pool keeps at most kPoolMaxBytes bytes and kPoolMaxBlocks blocks, and frees the oldest
// beyond. The memory it keeps stays with the process between runs (at most kPoolMaxBytes). While
// kLargeRunBytes or more of mapped scratch arrays are live (a large mesh, whose own arrays are
// mappings and whose page faults the blocks would save little of), released blocks are freed
// instead: kept, they added some 10 MiB to the all-stages filter's peak at 2.4M vertices.
// Thread-safe. Off in builds with AddressSanitizer, which then sees every block freed.
namespace scratch_pool {
constexpr std::size_t kPoolMinBytes = std::size_t(64) << 10;
constexpr std::size_t kPoolMaxBytes = std::size_t(16) << 20;
constexpr std::size_t kPoolMaxBlocks = 64;
constexpr std::size_t kLargeRunBytes = std::size_t(64) << 20;
// The bytes of the mapped scratch arrays, as ScratchArray maps (bytes > 0) and unmaps them (< 0).
void count_mapped(std::ptrdiff_t bytes);
// Whether blocks are kept (false under AddressSanitizer).
bool enabled();
// A block of at least `bytes` bytes, kept or new; `capacity` gets its size (to give it back).
void* take(std::size_t bytes, std::size_t& capacity);
// Gives back a block of take(); kept or freed.
void give(void* block, std::size_t capacity);
// The bytes and blocks kept now.
std::size_t kept_bytes();
std::size_t kept_blocks();
// Frees every kept block, and the vectors recycle() keeps (below).
void clear();
}  // namespace scratch_pool

template <class T>
class ScratchArray
{
    static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>);

public:
    // How the array is used: Dense, written whole (on huge pages), or Sparse, read and written
    // at scattered entries only (on 4 KiB pages, of which only those touched take memory: on huge
    // pages, stage 3's table of the contour's edges took most of its 58 MB at 2.4M vertices).
    enum class Use { Dense, Sparse };

    explicit ScratchArray(std::size_t n, Use use = Use::Dense) : n_(n)
    {
        if (n == 0) return;
        bytes_ = n * sizeof(T);
#if defined(__linux__)
        if (bytes_ >= (std::size_t(4) << 20)) {
            void* p = mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
            if (p == MAP_FAILED) throw std::bad_alloc();
            scratch_pool::count_mapped(static_cast<std::ptrdiff_t>(bytes_));
            // A hint: ignored where huge pages are off.
            madvise(p, bytes_, use == Use::Dense ? MADV_HUGEPAGE : MADV_NOHUGEPAGE);
            data_ = static_cast<T*>(p);
            storage_ = Storage::Mapped;
            return;
        }
#endif
        if (bytes_ >= scratch_pool::kPoolMinBytes) {
            data_ = static_cast<T*>(scratch_pool::take(bytes_, bytes_));
            storage_ = Storage::Pooled;
            return;
        }
        data_ = static_cast<T*>(::operator new(bytes_));
    }
    ~ScratchArray()
    {
        release();
    }
    ScratchArray(const ScratchArray&) = delete;
    ScratchArray& operator=(const ScratchArray&) = delete;
    ScratchArray(ScratchArray&& o) noexcept : data_(o.data_), n_(o.n_), bytes_(o.bytes_), storage_(o.storage_)
    {
        o.data_ = nullptr;
        o.n_ = o.bytes_ = 0;
    }
    ScratchArray& operator=(ScratchArray&& o) noexcept
    {
        if (this != &o) {
            release();
            data_ = o.data_;
            n_ = o.n_;
            bytes_ = o.bytes_;
            storage_ = o.storage_;
            o.data_ = nullptr;
            o.n_ = o.bytes_ = 0;
        }
        return *this;
    }

    T* data()
    {
        return data_;
    }
    const T* data() const
    {
        return data_;
    }
    T& operator[](std::size_t i)
    {
        return data_[i];
    }
    const T& operator[](std::size_t i) const
    {
        return data_[i];
    }
    std::size_t size() const
    {
        return n_;
    }
    // Keeps the first n elements (n <= size()); a mapped array gives the whole pages beyond them
    // back to the system at once (a pooled block stays whole, for the pool).
    void shrink(std::size_t n)
    {
        if (n >= n_) return;
        if (n == 0) {
            release();
            n_ = bytes_ = 0;
            return;
        }
#if defined(__linux__)
        if (storage_ == Storage::Mapped) {
            const std::size_t page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));  // a huge page is split
            const std::size_t keep = (n * sizeof(T) + page - 1) / page * page;
            if (keep < bytes_ && munmap(reinterpret_cast<char*>(data_) + keep, bytes_ - keep) == 0) {
                scratch_pool::count_mapped(-static_cast<std::ptrdiff_t>(bytes_ - keep));
                bytes_ = keep;
            }
        }
#endif
        n_ = n;
    }
    // Frees the memory now rather than at the end of the scope.
    void release()
    {
        if (!data_) return;
        switch (storage_) {
            case Storage::Mapped:
#if defined(__linux__)
                munmap(data_, bytes_);
                scratch_pool::count_mapped(-static_cast<std::ptrdiff_t>(bytes_));
#endif
                break;
            case Storage::Pooled:
                scratch_pool::give(data_, bytes_);
                break;
            case Storage::Heap:
                ::operator delete(data_);
                break;
        }
        data_ = nullptr;
    }

private:
    // Where the memory is: operator new, a block of scratch_pool, or a mapping of its own.
    enum class Storage { Heap, Pooled, Mapped };
    T* data_ = nullptr;
    std::size_t n_ = 0, bytes_ = 0;  // bytes_: of the block or mapping
    Storage storage_ = Storage::Heap;
};

// A scratch array filled from the front, as a std::vector with reserved room that never grows:
// push_back up to the capacity given.
template <class T>
class ScratchList
{
public:
    explicit ScratchList(std::size_t capacity) : a_(capacity) {}

    void push_back(const T& x) { a_[n_++] = x; }
    void clear() { n_ = 0; }
    // Frees the memory now (the list is then empty, with no room).
    void release()
    {
        a_.shrink(0);
        n_ = 0;
    }
    std::size_t size() const { return n_; }
    bool empty() const { return n_ == 0; }
    T* begin() { return a_.data(); }
    T* end() { return a_.data() + n_; }
    const T* begin() const { return a_.data(); }
    const T* end() const { return a_.data() + n_; }

private:
    ScratchArray<T> a_;
    std::size_t n_ = 0;
};

// Room for n elements reserved in an empty std::vector, on transparent huge pages where the
// kernel allows it: for the large arrays that the core's functions take and return as
// std::vector (positions, faces, orders, weights). The whole 2 MiB pages inside the buffer are
// advised as huge before anything touches them. malloc serves such sizes from a mapping of their
// own, which goes back to the system with the vector; on 4 KiB pages, their page faults made
// half the time of reading a 1M-vertex mesh into arrays.
template <class T>
std::vector<T> huge_page_reserved(std::size_t n)
{
    std::vector<T> v;
    v.reserve(n);
#if defined(__linux__)
    constexpr std::uintptr_t kHuge = std::uintptr_t(2) << 20;
    const std::size_t bytes = n * sizeof(T);
    if (bytes >= (std::size_t(4) << 20)) {
        const std::uintptr_t at = reinterpret_cast<std::uintptr_t>(v.data());
        const std::uintptr_t lo = (at + kHuge - 1) & ~(kHuge - 1), hi = (at + bytes) & ~(kHuge - 1);
        if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);  // a hint
    }
#endif
    return v;
}

// huge_page_reserved with its n elements value-initialised.
template <class T>
std::vector<T> huge_page_vector(std::size_t n)
{
    std::vector<T> v = huge_page_reserved<T>(n);
    v.resize(n);
    return v;
}

// std::vectors whose memory is kept for reuse as the scratch pool keeps its blocks: for the arrays
// of the mesh in its canonical order, which every filter reads and frees (read_mesh_arrays in the
// plugin). reused_vector<T>(n) is n value-initialised elements on the memory of a vector given back
// by recycle() of about that capacity (up to a quarter more), where one is kept, else
// huge_page_vector<T>(n). recycle() keeps a vector of kPoolMinBytes up to kVectorMaxBytes,
// at most kVectorsPerType of each type (the oldest go beyond), and frees any other. T is double
// or int. Thread-safe; off in builds with AddressSanitizer, as the pool.
namespace scratch_pool {
constexpr std::size_t kVectorMaxBytes = std::size_t(4) << 20;
constexpr std::size_t kVectorsPerType = 2;
template <class T>
std::vector<T> reused_vector(std::size_t n);
template <class T>
void recycle(std::vector<T>&& v);
// The vectors kept now (both types).
std::size_t kept_vectors();
}  // namespace scratch_pool

}  // namespace featreg
