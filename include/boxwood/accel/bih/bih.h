#pragma once
/// \file bih.h
/// Bounding interval hierarchy (Wachter and Keller 2006): a binary tree whose inner nodes hold
/// one axis and two clip planes (the left child's maximum and the right child's minimum on
/// that axis), built top down by the global heuristic (halve the candidate box, not the node's
/// bounds), traversed front to back. Every triangle sits in exactly one leaf.
#include <cstdint>
#include <vector>

#include "boxwood/accel/accel.h"

namespace boxwood {

/// 16-byte node. Inner: `flags` = axis (0..2) | (index of the left child << 2), the right child
/// follows it; clip[0] = max of the left child on the axis, clip[1] = min of the right child.
/// Leaf: `flags` = 3 | (count << 2), triangles [first, first + count) of the leaf order.
struct BihNode {
    std::uint32_t flags;
    std::uint32_t first;
    float clip[2];

    bool is_leaf() const { return (flags & 3u) == 3u; }
    int axis() const { return int(flags & 3u); }
    std::uint32_t child() const { return flags >> 2; }
    std::uint32_t count() const { return flags >> 2; }
};
static_assert(sizeof(BihNode) == 16, "BihNode must stay 16 bytes");

class Bih final : public Accel {
public:
    /// Builds over `triangles` (degenerate ones skipped and counted); leaves hold at most
    /// options.leaf_size triangles unless their centres cannot be separated or the depth cap
    /// (64) is reached.
    Bih(std::span<const Triangle> triangles, const BuildOptions& options);

    Hit intersect(const Ray& ray) const override;
    bool occluded(const Ray& ray) const override;
    Hit intersect_counted(const Ray& ray, TraversalCounters& counters) const override;
    AccelStats stats() const override { return stats_; }

    /// For inspection: nodes (root at 0), triangles in leaf order, their primitive ids, and the
    /// root box.
    const std::vector<BihNode>& nodes() const { return nodes_; }
    const std::vector<Triangle>& triangles() const { return triangles_; }
    const std::vector<std::uint32_t>& prim_ids() const { return prim_ids_; }
    const BBox& bounds() const { return bounds_; }

    static constexpr int max_depth = 64;

private:
    template <TriangleTest Test, bool AnyHit, bool Count>
    bool traverse(const Ray& ray, Hit& hit, TraversalCounters* counters) const;

    std::vector<BihNode> nodes_;
    std::vector<Triangle> triangles_;
    std::vector<std::uint32_t> prim_ids_;
    BBox bounds_;
    TriangleTest test_;
    AccelStats stats_;
};

}  // namespace boxwood
