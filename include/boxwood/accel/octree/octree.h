#pragma once
/// \file octree.h
/// Adaptive octree: a cell is split into eight equal children while it holds more than
/// octree_leaf_size triangles and its depth is below octree_max_depth (and while the reference
/// cap allows). Traversal visits children front to back in the order given by the ray's octant
/// and skips every cell that starts beyond the closest hit found so far.
#include <vector>

#include "boxwood/accel/accel.h"

namespace boxwood {

/// One octree node (8 bytes). Inner: the eight children are nodes[index .. index + 7], child c
/// being the upper half in x if c & 1, in y if c & 2, in z if c & 4. Leaf: refs[index ..
/// index + count).
struct OctreeNode {
    static constexpr std::uint32_t inner = 0xFFFFFFFFu;
    std::uint32_t index = 0;
    std::uint32_t count = 0;  ///< triangles in a leaf; `inner` for an inner node
    bool is_leaf() const { return count != inner; }
};

class Octree final : public Accel {
public:
    Octree(std::span<const Triangle> triangles, const BuildOptions& options);

    Hit intersect(const Ray& ray) const override;
    bool occluded(const Ray& ray) const override;
    Hit intersect_counted(const Ray& ray, TraversalCounters& counters) const override;
    AccelStats stats() const override { return stats_; }

    const std::vector<OctreeNode>& nodes() const { return nodes_; }
    const std::vector<std::uint32_t>& refs() const { return refs_; }  ///< kept-triangle indices
    const std::vector<Triangle>& triangles() const { return triangles_; }
    const std::vector<std::uint32_t>& prim_ids() const { return prim_ids_; }
    /// The root box (double): lo[0..2], hi[0..2].
    const double* root_lo() const { return lo_; }
    const double* root_hi() const { return hi_; }

private:
    template <TriangleTest Test, bool AnyHit, bool Count>
    bool trace(const Ray& ray, Hit& hit, TraversalCounters* counters) const;

    std::vector<OctreeNode> nodes_;
    std::vector<std::uint32_t> refs_;
    std::vector<Triangle> triangles_;
    std::vector<std::uint32_t> prim_ids_;
    double lo_[3] = {0, 0, 0}, hi_[3] = {0, 0, 0};
    int max_depth_ = 0;
    TriangleTest test_;
    AccelStats stats_;
};

}  // namespace boxwood
