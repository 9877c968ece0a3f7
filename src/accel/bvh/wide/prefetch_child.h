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
    if (block_leaves) {
        // Fixed line counts, no loop: a node's four lines, or a block's three or four (it may
        // straddle four: the last prefetch is at its last byte).
        if (count == 0) {
            const char* q = reinterpret_cast<const char*>(bvh.template nodes<W>() + ref);
            __builtin_prefetch(q);
            __builtin_prefetch(q + 64);
            if constexpr (sizeof(WideNode<W>) > 128) {
                __builtin_prefetch(q + 128);
                __builtin_prefetch(q + 192);
            }
        } else {
            const char* q = reinterpret_cast<const char*>(bvh.blocks() + ref);
            __builtin_prefetch(q);
            __builtin_prefetch(q + 64);
            __builtin_prefetch(q + 128);
            __builtin_prefetch(q + sizeof(TriBlock4) - 1);
        }
        return;
    }
    const char* p;
    std::size_t bytes;
    if (count == 0) {
        p = reinterpret_cast<const char*>(bvh.template nodes<W>() + ref);
        bytes = sizeof(WideNode<W>);
    } else if (block_leaves) {
        p = reinterpret_cast<const char*>(bvh.blocks() + ref);
        bytes = sizeof(TriBlock4);
    } else {
        p = reinterpret_cast<const char*>(bvh.triangles().data() + ref);
        bytes = sizeof(Triangle) * std::min<std::uint32_t>(count, 4);
    }
    for (std::size_t line = 0; line < bytes; line += 64) __builtin_prefetch(p + line);
}

}  // namespace boxwood::bvh
