#pragma once
/// \file prefetch_child.h
/// The prefetch both wide-BVH kernels (single ray and packet) issue for a child they push: its
/// cache lines arrive while the nearer subtree is walked. Only the traversal's timing changes,
/// never which nodes it visits.
#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "boxwood/accel/bvh/wide_bvh.h"

namespace boxwood::bvh {

/// An inner child (count == 0): its node's lines. A leaf: its first TriBlock4 with block leaves
/// (the SIMD ISAs), else its first triangles (up to four).
template <int W>
[[gnu::always_inline]] inline void prefetch_child(const WideBvh& bvh, std::uint32_t ref, std::uint32_t count,
                                                  bool block_leaves) {
    // Fixed line counts where the size is known at compile time: the loops unroll (a loop over
    // a size picked at run time cost 4 instructions a line: bunny diffuse rays -5% instructions).
    if (count == 0) {
        const char* p = reinterpret_cast<const char*>(&bvh.template node<W>(ref));
        for (std::size_t line = 0; line < sizeof(WideNode<W>); line += 64) __builtin_prefetch(p + line);
    } else if (block_leaves) {
        // A 176-byte block may straddle four lines: the last request is at its last byte.
        const char* p = reinterpret_cast<const char*>(bvh.leaf_blocks(ref));
        for (std::size_t line = 0; line < sizeof(TriBlock4); line += 64) __builtin_prefetch(p + line);
        __builtin_prefetch(p + sizeof(TriBlock4) - 1);
    } else {
        const char* p = reinterpret_cast<const char*>(bvh.triangles().data() + ref);
        const std::size_t bytes = sizeof(Triangle) * std::min<std::uint32_t>(count, 4);
        for (std::size_t line = 0; line < bytes; line += 64) __builtin_prefetch(p + line);
    }
}

}  // namespace boxwood::bvh
