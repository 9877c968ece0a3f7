#pragma once
/// \file build_tree.h
/// The plain binary tree every BVH builder emits (the build layout), before flattening into
/// 32-byte traversal nodes. Builders work on primitive boxes, whose centres are the centroids (as
/// in madmann91/bvh); binned SAH makes the boxes from the triangles itself (no array of them), and
/// spatial splits clip the triangles.
#include <cstdint>
#include <memory>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

#include "boxwood/core/aligned_allocator.h"
#include "boxwood/core/bbox.h"
#include "boxwood/geometry/triangle.h"

namespace boxwood::bvh {

/// One node of the build tree, 32 bytes (the tree of a 10M-triangle build is large). A leaf
/// covers prim_order[first(), first() + count()); an inner node has two adjacent children,
/// left() and right() = left() + 1 (indices into BuildTree::nodes), and a split axis: the left
/// child holds the primitives with the smaller centroids on that axis. Trivially constructible,
/// so a builder can size the array for the worst case (2n - 1 nodes) without writing it: the
/// pages it never uses are never touched.
struct BuildNode {
    float lo[3];
    std::uint32_t index;  ///< leaf: first primitive; inner: left child
    float hi[3];
    std::uint32_t bits;   ///< leaf: count (>= 1) in the low 30 bits; inner: 0 there, axis in bits 30-31

    static constexpr std::uint32_t count_mask = (1u << 30) - 1;

    BBox box() const { return {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}}; }
    void set_box(const BBox& b) {
        for (int a = 0; a < 3; ++a) lo[a] = b.lo[a], hi[a] = b.hi[a];
    }
    bool leaf() const { return (bits & count_mask) != 0; }
    std::uint32_t first() const { return index; }
    std::uint32_t count() const { return bits & count_mask; }
    std::uint32_t left() const { return index; }
    std::uint32_t right() const { return index + 1; }
    int axis() const { return int(bits >> 30); }

    void set_leaf(std::uint32_t first_prim, std::uint32_t prim_count) {
        index = first_prim;
        bits = prim_count;  // builders keep counts far below 2^30 (at most the primitive count)
    }
    void set_inner(std::uint32_t left_child, int split_axis) {
        index = left_child;
        bits = std::uint32_t(split_axis) << 30;
    }
};
static_assert(sizeof(BuildNode) == 32 && std::is_trivially_default_constructible_v<BuildNode>);

/// A vector whose resize() default-initialises (leaves trivial types unwritten) instead of
/// zeroing: for arrays a builder overwrites anyway, so their pages are first touched by the
/// (parallel) code that fills them, or never. Big ones get transparent huge pages, as the BVH's
/// own arrays do (aligned_allocator.h): one page fault per 2 MiB instead of per 4 KiB.
template <typename T>
using UninitVector = std::vector<T, AlignedAllocator<T, 64, false>>;

/// Output of a builder: nodes (root at index 0 when non-empty) and the primitive order, a
/// permutation of [0, n) such that every leaf's primitives are contiguous (sbvh: a primitive
/// may be listed by several leaves, see build_sbvh).
struct BuildTree {
    UninitVector<BuildNode> nodes;
    UninitVector<std::uint32_t> prim_order;
    /// True when the leaves, left child first, cover prim_order from 0 to its end in order, each
    /// subtree one contiguous range (every builder but sbvh, whose ranges keep room for the
    /// references a split adds): prim_order is then the leaf order, and the tree needs no
    /// flattening to be collapsed (WideBvh).
    bool leaves_in_order = false;
};

/// Inputs and knobs shared by the builders.
struct BuildInput {
    /// One box per primitive; its centre is the centroid. Empty for binned SAH, which makes
    /// primitive i's box, triangle(i).bounds(), as it makes its reference.
    std::span<const BBox> boxes;
    int leaf_size = 4;
    int bins = 32;
    float traversal_cost = 1.0f;
    float intersection_cost = 1.0f;
    /// For binned SAH (the boxes) and spatial splits (sbvh, which clip the geometry itself):
    /// primitive i is triangles[triangle_of[i]], or triangles[i] with every_triangle (none was
    /// left out; triangle_of is then empty). See triangle().
    std::span<const Triangle> triangles;
    std::span<const std::uint32_t> triangle_of;
    bool every_triangle = false;
    std::size_t primitive_count() const { return every_triangle ? triangles.size() : triangle_of.size(); }
    /// Primitive i's index into triangles (its primitive id).
    std::uint32_t triangle_id(std::size_t i) const { return every_triangle ? std::uint32_t(i) : triangle_of[i]; }
    const Triangle& triangle(std::size_t i) const { return triangles[triangle_id(i)]; }
    float sbvh_budget = 1.3f;  ///< sbvh: at most this many references per primitive in all leaves
};

/// Primitive i's centroid on `axis`: its box's centre, exactly as BBox::center() rounds it.
inline float centroid(const BuildInput& in, std::uint32_t i, int axis) {
    const BBox& b = in.boxes[i];
    return (b.lo[axis] + b.hi[axis]) * 0.5f;
}

/// Past this depth SAH builders split at the median index, so any tree stays under
/// max_tree_depth levels (the traversal stack size) whatever the input.
inline constexpr int sah_depth_limit = 96;
/// SAH builders make a leaf of a node larger than leaf_size only when no split beats the
/// leaf's cost, and never of more than this many triangles.
inline constexpr int sah_max_leaf_size = 32;
inline constexpr int max_tree_depth = 128;

enum class MedianAxis { alternate, longest };

/// Median split: axis = depth % 3 (alternate) or the node box's longest axis (longest);
/// nth_element at the middle index; split while a node holds more than leaf_size.
BuildTree build_median_split(const BuildInput& input, MedianAxis axis_rule);
/// Full-sweep SAH over centroids presorted on all three axes: O(n log n). Both SAH builders
/// make a leaf when a node holds at most leaf_size triangles, or when no split beats the
/// leaf's cost (Ci * N against Ct + Ci * (A_L N_L + A_R N_R) / A).
BuildTree build_sweep_sah(const BuildInput& input);
/// Binned SAH on the centroid bounds; large nodes are binned and split in parallel (oneTBB).
BuildTree build_binned_sah(const BuildInput& input);
/// Spatial-split BVH (Stich et al. 2009): binned object splits and binned spatial splits that
/// clip triangles at the plane, chosen by SAH, within input.sbvh_budget references per
/// primitive. A primitive may appear in several leaves: prim_order then holds it several times
/// (and has unused slots between nodes, which no leaf covers).
BuildTree build_sbvh(const BuildInput& input);

/// sbvh: a spatial split is only tried where the best object split's children overlap by more
/// than this fraction of the root's surface area (Stich et al.'s alpha).
inline constexpr double sbvh_alpha = 1e-5;

/// SAH cost of splitting a node of area node_area into (left_area, left_count) and
/// (right_area, right_count), relative to the node: Ct + Ci * (A_L N_L + A_R N_R) / A.
inline double split_cost(const BuildInput& in, double node_area, double left_area,
                         std::size_t left_count, double right_area, std::size_t right_count) {
    if (node_area <= 0.0)  // every box is a point: only the counts matter
        return in.traversal_cost + in.intersection_cost * 0.5 * double(left_count + right_count);
    return in.traversal_cost + in.intersection_cost *
                                   (left_area * double(left_count) + right_area * double(right_count)) /
                                   node_area;
}

}  // namespace boxwood::bvh
