#pragma once
/// \file build_binary.h
/// The binary BVH build shared by Bvh and WideBvh: drop degenerate triangles, run the builder,
/// flatten, put the primitive ids (and, unless told not to, copies of the triangles) in leaf order.
#include <functional>
#include <span>
#include <vector>

#include "boxwood/accel/accel.h"
#include "boxwood/accel/bvh/bvh.h"
#include "builders/build_tree.h"

namespace boxwood::bvh {

struct BinaryBuild {
    BvhNodeArray nodes;  ///< the flattened tree (empty when `tree` is kept instead)
    /// With keep_tree and a builder whose leaves are in order (BuildTree::leaves_in_order): the
    /// builder's nodes, unflattened (a leaf's first() indexes `triangles`); prim_order is freed.
    BuildTree tree;
    LeafTriangles triangles;  ///< in leaf order (empty unless leaf_triangles)
    LeafPrimIds prim_ids;     ///< prim_ids[i] = primitive id of the i-th triangle in leaf order
    std::uint64_t degenerate = 0;
    /// Leaf references, duplicates included, for builders that may reference a triangle from
    /// several leaves (sbvh; AccelStats::references); 0 for the others.
    std::uint64_t references = 0;
};

/// Builds with options.builder on options.threads threads (0 = all cores). keep_tree: return the
/// builder's tree itself when its leaves are in order, rather than flattening it (for WideBvh,
/// whose collapse reads either: the flattening took 6% of a bunny build). leaf_triangles: also
/// copy the triangles into leaf order (`triangles`); WideBvh's SIMD leaves read the input through
/// prim_ids instead and keep no copy.
BinaryBuild build_binary(std::span<const Triangle> triangles, const BuildOptions& options, bool keep_tree = false,
                         bool leaf_triangles = true);

/// Runs fn() with every parallel step inside it (oneTBB) on `threads` threads (0 = all cores).
void run_on_threads(int threads, const std::function<void()>& fn);

}  // namespace boxwood::bvh
