#pragma once
/// \file aligned_allocator.h
/// std::allocator replacement that aligns storage to a cache line (or more), so hot arrays
/// (BVH nodes) start on a line boundary.
#include <cstddef>
#include <new>

namespace boxwood {

template <typename T, std::size_t Alignment = 64>
struct AlignedAllocator {
    using value_type = T;
    template <typename U>
    struct rebind {
        using other = AlignedAllocator<U, Alignment>;
    };
    AlignedAllocator() = default;
    template <typename U>
    AlignedAllocator(const AlignedAllocator<U, Alignment>&) {}
    T* allocate(std::size_t n) {
        return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(Alignment)));
    }
    void deallocate(T* p, std::size_t) { ::operator delete(p, std::align_val_t(Alignment)); }
    template <typename U>
    bool operator==(const AlignedAllocator<U, Alignment>&) const { return true; }
};

}  // namespace boxwood
