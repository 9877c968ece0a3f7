#pragma once
/// \file aligned_allocator.h
/// std::allocator replacement that aligns storage to a cache line (or more), so hot arrays
/// (BVH nodes, leaf blocks) start on a line boundary. On Linux, an array of 2 MiB or more is
/// aligned to 2 MiB and advised onto transparent huge pages (MADV_HUGEPAGE), as Embree does
/// with its BVHs: traversal touches nodes all over a big tree, and with 4 KiB pages nearly every
/// node costs a TLB miss (Stanford dragon, 871k triangles, 1 thread: primary rays 7%, diffuse 10%
/// faster with huge pages; the bunny and Sibenik, whose trees the TLB covers, unchanged). The
/// advice is ignored where huge pages are off ("never"). Such arrays are rounded up to whole
/// 2 MiB pages, and freed ones are kept for the next array of the same size (block_cache.h).
#include <algorithm>
#include <cstddef>
#include <new>
#include <type_traits>
#include <utility>

#include "boxwood/core/block_cache.h"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace boxwood {

inline constexpr std::size_t huge_page_bytes = std::size_t(2) << 20;

/// With ValueInit false, resize() leaves new elements unwritten, for arrays that are filled
/// right after, in parallel: no serial zeroing pass, and the pages are first touched by the
/// threads that fill them. So do vector(n) and emplace_back() with no arguments, unlike
/// std::vector's; push_back(T{}) still writes zeros. Types with a trivial default constructor
/// are default-initialised; trivially copyable aggregates whose members have initialisers
/// (Triangle, whose Vec3s start at 0) are not constructed at all: storage from operator new
/// implicitly holds such implicit-lifetime objects (C++20 [intro.object]), and they are
/// assigned before they are read.
template <typename T, std::size_t Alignment = 64, bool ValueInit = true>
struct AlignedAllocator {
    using value_type = T;
    template <typename U>
    struct rebind {
        using other = AlignedAllocator<U, Alignment, ValueInit>;
    };
    AlignedAllocator() = default;
    template <typename U>
    AlignedAllocator(const AlignedAllocator<U, Alignment, ValueInit>&) {}
    template <typename U, typename... Args>
    void construct(U* p, Args&&... args) {
        if constexpr (sizeof...(Args) == 0 && !ValueInit && std::is_aggregate_v<U> && std::is_trivially_copyable_v<U> &&
                      std::is_trivially_destructible_v<U>) {
            (void)p;  // left unwritten (see above)
        } else if constexpr (sizeof...(Args) == 0 && !ValueInit) {
            ::new (static_cast<void*>(p)) U;
        } else ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
    T* allocate(std::size_t n) {
        const std::size_t bytes = block_bytes(n);
        const std::size_t alignment = alignment_for(bytes);
        if (bytes >= huge_page_bytes)
            if (void* kept = BlockCache::instance().take(bytes, alignment)) return static_cast<T*>(kept);
        void* p = ::operator new(bytes, std::align_val_t(alignment));
#if defined(__linux__) && defined(MADV_HUGEPAGE)
        if (bytes >= huge_page_bytes) ::madvise(p, bytes, MADV_HUGEPAGE);  // advice: failure is harmless
#endif
        return static_cast<T*>(p);
    }
    void deallocate(T* p, std::size_t n) {
        const std::size_t bytes = block_bytes(n);
        const std::size_t alignment = alignment_for(bytes);
        if (bytes >= huge_page_bytes && BlockCache::instance().keep(p, bytes, alignment)) return;
        ::operator delete(p, std::align_val_t(alignment));
    }
    template <typename U>
    bool operator==(const AlignedAllocator<U, Alignment, ValueInit>&) const { return true; }

private:
    /// The bytes behind n elements: arrays of 2 MiB or more take whole 2 MiB pages, so arrays of
    /// nearly the same size share kept blocks (the tail past n elements is never touched).
    static constexpr std::size_t block_bytes(std::size_t n) {
        const std::size_t bytes = n * sizeof(T);
        if (bytes < huge_page_bytes) return bytes;
        return (bytes + huge_page_bytes - 1) / huge_page_bytes * huge_page_bytes;
    }
    /// The alignment of an allocation of `bytes` (the same in allocate and deallocate).
    static constexpr std::size_t alignment_for(std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
        if (bytes >= huge_page_bytes) return std::max(Alignment, huge_page_bytes);
#endif
        return Alignment;
    }
};

}  // namespace boxwood
