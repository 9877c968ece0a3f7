#pragma once
/// \file flatten.h
/// Converts the build layout (BuildTree) into the traversal layout (32-byte BvhNode array,
/// children adjacent, depth-first order) and reorders the primitives into leaf order.
#include <vector>

#include "boxwood/accel/accel.h"
#include "boxwood/accel/bvh/bvh.h"
#include "builders/build_tree.h"

namespace boxwood::bvh {

struct FlatTree {
    BvhNodeArray nodes;
    UninitVector<std::uint32_t> leaf_order;  ///< leaf_order[i] = build-input index of slot i
};

FlatTree flatten(const BuildTree& tree);

/// Fills nodes (reachable ones: the pad is not counted), leaves, max_depth and sah_cost (DESIGN.md s.3, costs fixed at 1) of `stats`.
void compute_tree_stats(const BvhNodeArray& nodes, AccelStats& stats);

}  // namespace boxwood::bvh
