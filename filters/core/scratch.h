// Large temporary arrays for the core: uninitialised, and backed by transparent huge pages where
// the kernel allows it. Page faults are a large share of the cost of a pass over a big mesh
// (about 0.4 ms per MB with 4 KiB pages on the machines we measured, 3x less with huge pages),
// and a std::vector would also zero the memory before it is overwritten.
//
// Released mappings are kept for the next arrays (up to 16, 512 MB in all), their pages
// marked free (MADV_FREE): the kernel takes them back when it needs memory, and until then the
// next filter run, or the next pass of the same run, reuses them without faulting them in again.
#pragma once

#include <cstddef>
#include <mutex>
#include <new>
#include <type_traits>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace featreg {

namespace scratch_detail {

#if defined(__linux__) && defined(MADV_FREE)
// The released mappings kept for reuse.
class MappingCache
{
public:
    // A kept mapping of at least `bytes` (the smallest one), its size in `size`; nullptr if none.
    void* take(std::size_t bytes, std::size_t& size)
    {
        std::lock_guard<std::mutex> lock(mutex_);
        int best = -1;
        for (int i = 0; i < kSlots; ++i)
            if (kept_[i].p && kept_[i].bytes >= bytes && (best < 0 || kept_[i].bytes < kept_[best].bytes)) best = i;
        if (best < 0) return nullptr;
        void* p = kept_[best].p;
        size = kept_[best].bytes;
        total_ -= size;
        kept_[best] = {};
        return p;
    }
    // Keeps the mapping (replacing the smallest kept one if all slots are taken), or unmaps it.
    void give(void* p, std::size_t bytes)
    {
        madvise(p, bytes, MADV_FREE);
        std::lock_guard<std::mutex> lock(mutex_);
        int slot = -1;
        for (int i = 0; i < kSlots && slot < 0; ++i)
            if (!kept_[i].p) slot = i;
        if (slot < 0) {
            slot = 0;
            for (int i = 1; i < kSlots; ++i)
                if (kept_[i].bytes < kept_[slot].bytes) slot = i;
            if (kept_[slot].bytes >= bytes) {
                munmap(p, bytes);
                return;
            }
            munmap(kept_[slot].p, kept_[slot].bytes);
            total_ -= kept_[slot].bytes;
            kept_[slot] = {};
        }
        if (total_ + bytes > kMaxBytes) {
            munmap(p, bytes);
            return;
        }
        kept_[slot] = {p, bytes};
        total_ += bytes;
    }

private:
    static constexpr int kSlots = 16;
    static constexpr std::size_t kMaxBytes = std::size_t(512) << 20;
    struct Kept {
        void* p = nullptr;
        std::size_t bytes = 0;
    };
    std::mutex mutex_;
    Kept kept_[kSlots];
    std::size_t total_ = 0;
};

inline MappingCache& mapping_cache()
{
    static MappingCache* cache = new MappingCache;  // never destroyed: usable until the process ends
    return *cache;
}
#endif

}  // namespace scratch_detail

template <class T>
class ScratchArray
{
    static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>);

public:
    explicit ScratchArray(std::size_t n) : n_(n)
    {
        if (n == 0) return;
        bytes_ = n * sizeof(T);
#if defined(__linux__)
        if (bytes_ >= (std::size_t(4) << 20)) {
#if defined(MADV_FREE)
            if (void* kept = scratch_detail::mapping_cache().take(bytes_, bytes_)) {
                data_ = static_cast<T*>(kept);
                mapped_ = true;
                return;
            }
#endif
            void* p = mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
            if (p == MAP_FAILED) throw std::bad_alloc();
            madvise(p, bytes_, MADV_HUGEPAGE);  // a hint: ignored where huge pages are off
            data_ = static_cast<T*>(p);
            mapped_ = true;
            return;
        }
#endif
        data_ = static_cast<T*>(::operator new(bytes_));
    }
    ~ScratchArray()
    {
        release();
    }
    ScratchArray(const ScratchArray&) = delete;
    ScratchArray& operator=(const ScratchArray&) = delete;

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
    // Frees the memory now rather than at the end of the scope.
    void release()
    {
        if (!data_) return;
#if defined(__linux__)
        if (mapped_) {
#if defined(MADV_FREE)
            scratch_detail::mapping_cache().give(data_, bytes_);
#else
            munmap(data_, bytes_);
#endif
            data_ = nullptr;
            return;
        }
#endif
        ::operator delete(data_);
        data_ = nullptr;
    }

private:
    T* data_ = nullptr;
    std::size_t n_ = 0, bytes_ = 0;  // bytes_: of the allocation (a kept mapping may be larger)
    bool mapped_ = false;
};

}  // namespace featreg
