#pragma once
/// \file bvh_node.h
/// The flattened binary BVH node: 32 bytes, two to a cache line.
#include <cstdint>

namespace boxwood {

/// Byte budget: 12 (lo) + 4 (index) + 12 (hi) + 4 (count and axis bits) = 32.
/// Inner node: `index` is the first of its two children, which are adjacent in the array;
/// `bits` holds no count (0 in the low 27 bits) but the split axis (bits 27-28), the centroid
/// axis (bits 29-30) and whether the first child lies lower on that centroid axis (bit 31).
/// Leaf: `index` is its first triangle (in leaf order) and the low 27 bits its triangle count.
struct alignas(32) BvhNode {
    float lo[3];
    std::uint32_t index;
    float hi[3];
    std::uint32_t bits;

    static constexpr std::uint32_t count_mask = (1u << 27) - 1;

    bool is_leaf() const { return (bits & count_mask) != 0; }
    std::uint32_t count() const { return bits & count_mask; }
    int split_axis() const { return int((bits >> 27) & 3u); }
    int centroid_axis() const { return int((bits >> 29) & 3u); }
    bool first_child_lower_on_centroid_axis() const { return (bits >> 31) != 0; }

    static std::uint32_t inner_bits(int split_axis, int centroid_axis, bool first_lower) {
        return (std::uint32_t(split_axis) << 27) | (std::uint32_t(centroid_axis) << 29) |
               (first_lower ? (1u << 31) : 0u);
    }
};
static_assert(sizeof(BvhNode) == 32, "BvhNode must stay 32 bytes");

}  // namespace boxwood
