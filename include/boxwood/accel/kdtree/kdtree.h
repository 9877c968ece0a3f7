#pragma once
/// \file kdtree.h
/// SAH kD-tree: built in O(n log n) from sorted event lists (Wald and Havran 2006) with perfect
/// splits (triangles clipped to the cell), a cost-based termination rule, and caps on depth and
/// references; traversed front to back with a stack. See docs/accel.md "kdtree".
#include <bit>
#include <cstdint>
#include <vector>

#include "boxwood/accel/accel.h"

namespace boxwood {

/// 8-byte node. Inner: `flags` = axis (0..2) | (index of the right child << 2), the left child
/// is the next node; `payload` is the split position's bits. Leaf: `flags` = 3 | (count << 2),
/// `payload` is the first of its entries in KdTree::references().
struct KdNode {
    std::uint32_t flags;
    std::uint32_t payload;

    bool is_leaf() const { return (flags & 3u) == 3u; }
    int axis() const { return int(flags & 3u); }
    std::uint32_t right_child() const { return flags >> 2; }
    std::uint32_t count() const { return flags >> 2; }
    std::uint32_t first() const { return payload; }
    float split() const { return std::bit_cast<float>(payload); }
};
static_assert(sizeof(KdNode) == 8, "KdNode must stay 8 bytes");

class KdTree final : public Accel {
public:
    /// Builds over `triangles` (degenerate ones skipped and counted) with the kd_* options and
    /// the SAH costs of `options`.
    KdTree(std::span<const Triangle> triangles, const BuildOptions& options);

    Hit intersect(const Ray& ray) const override;
    bool occluded(const Ray& ray) const override;
    Hit intersect_counted(const Ray& ray, TraversalCounters& counters) const override;
    AccelStats stats() const override { return stats_; }

    /// For inspection and structure checks: nodes in depth-first order (root at 0), the leaf
    /// entries (indices into triangles()), the non-degenerate triangles and their primitive ids,
    /// and the root cell (the bounds of every non-degenerate triangle).
    const std::vector<KdNode>& nodes() const { return nodes_; }
    const std::vector<std::uint32_t>& references() const { return references_; }
    const std::vector<Triangle>& triangles() const { return triangles_; }
    const std::vector<std::uint32_t>& prim_ids() const { return prim_ids_; }
    const BBox& bounds() const { return bounds_; }

private:
    template <TriangleTest Test, bool AnyHit, bool Count>
    bool traverse(const Ray& ray, Hit& hit, TraversalCounters* counters) const;

    std::vector<KdNode> nodes_;
    std::vector<std::uint32_t> references_;
    std::vector<Triangle> triangles_;
    std::vector<std::uint32_t> prim_ids_;
    BBox bounds_;
    TriangleTest test_;
    AccelStats stats_;
};

}  // namespace boxwood
