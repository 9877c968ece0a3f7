#pragma once
/// \file wide_bvh.h
/// Wide BVH: the binary binned-SAH (or any builder's) tree collapsed into 4- or 8-wide nodes
/// whose child boxes are stored as structure-of-arrays, traversed by a scalar, AVX2 or AVX-512
/// node test chosen at build time from BuildOptions::isa and the CPU's features.
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "boxwood/accel/accel.h"
#include "boxwood/accel/bvh/bvh.h"
#include "boxwood/core/aligned_allocator.h"

namespace boxwood {

/// One wide node of W children. bounds[k][i] is child i's lo x, y, z (k = 0, 1, 2) and hi
/// x, y, z (k = 3, 4, 5); an empty slot has lo = +inf and hi = -inf, which no ray enters.
/// Child i is an inner node when count[i] == 0 (then child[i] is its reference,
/// WideBvh::node()), a leaf of count[i] triangles otherwise: starting at triangles()[child[i]]
/// (scalar ISA), or at WideBvh::leaf_blocks(child[i]) (SIMD ISAs, which test triangles four at a
/// time); empty slots have count 0 and child = empty_slot.
template <int W>
struct alignas(64) WideNode {
    float bounds[6][W];
    std::uint32_t child[W];
    std::uint32_t count[W];

    static constexpr std::uint32_t empty_slot = 0xFFFFFFFFu;
    bool is_empty(int i) const { return count[i] == 0 && child[i] == empty_slot; }
    bool is_leaf(int i) const { return count[i] != 0; }
};
static_assert(sizeof(WideNode<4>) == 128 && sizeof(WideNode<8>) == 256);

/// Four triangles of one leaf in structure-of-arrays form for the SIMD triangle test:
/// p[3 * v + axis][lane] is vertex v's coordinate, prim[lane] the triangle's primitive id. A
/// leaf of n triangles owns ceil(n / 4) consecutive blocks; lanes past n repeat nothing (prim =
/// invalid_prim, coordinates 0). With the Moller-Trumbore test (WideBvh::edge_blocks()) rows
/// 3-8 hold the edges e1 = p1 - p0 and e2 = p2 - p0 instead of p1 and p2, the float
/// differences the test itself would take. The blocks are the leaves' only copy of the
/// triangles (triangles() is empty with block leaves).
struct alignas(16) TriBlock4 {
    float p[9][4];
    std::uint32_t prim[4];
    /// Zero. Without it (160 bytes) the bunny's diffuse rays ran 1.4% more instructions (callgrind:
    /// 40.16M against 39.61M) and at 0.979 against 1.006 of the rate before (performance.md, part 16).
    std::uint32_t pad[4];
};
static_assert(sizeof(TriBlock4) == 176);

class WideBvh final : public Accel {
public:
    /// Builds the binary tree with options.builder, then collapses it to options.width
    /// (resolve_bvh_width: 4 or 8) children per node. Throws InvalidArgument on bad options.
    WideBvh(std::span<const Triangle> triangles, const BuildOptions& options);

    Hit intersect(const Ray& ray) const override { return intersect_fn_(*this, ray); }
    bool occluded(const Ray& ray) const override { return occluded_fn_(*this, ray); }
    Hit intersect_counted(const Ray& ray, TraversalCounters& counters) const override {
        return counted_fn_(*this, ray, counters);
    }
    /// The tree's own figures (nodes, leaves, max_depth, sah_cost) take a walk over every node, so
    /// they are counted on the first call, once, not in the build (build_ms).
    AccelStats stats() const override;
    /// Packet traversal (8 lanes for up to 8 rays, else 16) with the BVH's triangle test.
    void intersect_packet(std::span<const Ray> rays, std::uint32_t active, std::span<Hit> hits) const override;
    std::uint32_t occluded_packet(std::span<const Ray> rays, std::uint32_t active) const override;

    int width() const { return width_; }
    SimdIsa isa() const { return isa_; }
    /// The nodes and the leaf blocks share one array, addressed in units of 16 bytes: a
    /// reference is a unit's index. Each node is followed by its leaves' blocks, then (from the
    /// next 64-byte line) by its inner children's subtrees in slot order, depth first; so a
    /// node's leaves share its neighbourhood in memory (performance.md, part 18).
    static constexpr std::size_t unit_bytes = 16;
    /// The node at reference `ref`: the root is 0 (no nodes for an empty scene), the others are
    /// their parents' child[]. Valid for width() == W only.
    template <int W>
    const WideNode<W>& node(std::uint32_t ref) const {
        return *reinterpret_cast<const WideNode<W>*>(storage() + std::size_t(ref) * unit_bytes);
    }
    /// A leaf's first block, at reference `ref` (its parent's child[]), with block_leaves().
    const TriBlock4* leaf_blocks(std::uint32_t ref) const {
        return reinterpret_cast<const TriBlock4*>(storage() + std::size_t(ref) * unit_bytes);
    }
    const unsigned char* storage() const { return reinterpret_cast<const unsigned char*>(node_storage_.data()); }
    /// The array's size in bytes: the nodes, the blocks and the padding before nodes.
    std::size_t storage_bytes() const { return node_storage_.size() * sizeof(Line); }
    std::size_t node_count() const { return node_count_; }
    /// The triangles in leaf order for the scalar ISA's leaves; empty with block leaves.
    const LeafTriangles& triangles() const { return triangles_; }
    const LeafPrimIds& prim_ids() const { return prim_ids_; }
    /// True when leaves reference leaf_blocks() (the SIMD ISAs) rather than triangles().
    bool block_leaves() const { return block_leaves_; }
    /// True when the blocks hold edges (the Moller-Trumbore test; see TriBlock4).
    bool edge_blocks() const { return edge_blocks_; }
    std::size_t block_count() const { return block_count_; }

    using IntersectFn = Hit (*)(const WideBvh&, const Ray&);
    using OccludedFn = bool (*)(const WideBvh&, const Ray&);
    using CountedFn = Hit (*)(const WideBvh&, const Ray&, TraversalCounters&);
    using IntersectFromFn = void (*)(const WideBvh&, const Ray&, std::uint32_t node, float& best_t, Hit& hit);
    using OccludedFromFn = bool (*)(const WideBvh&, const Ray&, std::uint32_t node);
    struct KernelSet {
        IntersectFn intersect = nullptr;
        OccludedFn occluded = nullptr;
        CountedFn counted = nullptr;
        IntersectFromFn intersect_from = nullptr;
        OccludedFromFn occluded_from = nullptr;
    };

    /// The single-ray kernel over the subtree of the inner node at reference `node` alone, for a
    /// ray that is_valid_ray() with tmin >= 0: folds the subtree's closest hit within [tmin, best_t] into
    /// (best_t, hit) as keep_closest() does (at t == best_t the lower primitive id wins). The
    /// packet kernels hand it a subtree that only a few of their lanes enter.
    void intersect_from(const Ray& ray, std::uint32_t node, float& best_t, Hit& hit) const {
        intersect_from_fn_(*this, ray, node, best_t, hit);
    }
    /// Whether a triangle of the subtree at `node` occludes the ray (as intersect_from).
    bool occluded_from(const Ray& ray, std::uint32_t node) const { return occluded_from_fn_(*this, ray, node); }

    using PacketIntersectFn = void (*)(const WideBvh&, const Ray* rays, int count, std::uint32_t active, Hit* hits);
    using PacketOccludedFn = std::uint32_t (*)(const WideBvh&, const Ray* rays, int count, std::uint32_t active);
    /// The packet kernels of one ISA: 8 and 16 lanes.
    struct PacketKernelSet {
        PacketIntersectFn intersect8 = nullptr;
        PacketOccludedFn occluded8 = nullptr;
        PacketIntersectFn intersect16 = nullptr;
        PacketOccludedFn occluded16 = nullptr;
    };

private:
    struct alignas(64) Line {
        unsigned char bytes[64];
    };
    /// The nodes and blocks (node()), written in place by the collapse.
    std::vector<Line, AlignedAllocator<Line, 64, false>> node_storage_;
    std::size_t node_count_ = 0;
    std::size_t block_count_ = 0;
    LeafTriangles triangles_;
    LeafPrimIds prim_ids_;
    bool block_leaves_ = false;
    bool edge_blocks_ = false;
    int width_ = 8;
    SimdIsa isa_ = SimdIsa::scalar;
    mutable AccelStats stats_;  ///< the tree's figures filled in by the first stats()
    int build_threads_ = 0;     ///< options.threads, for stats()'s walk
    /// stats()'s walk, once: behind a pointer, so that WideBvh stays movable.
    mutable std::unique_ptr<std::once_flag> tree_stats_once_ = std::make_unique<std::once_flag>();
    IntersectFn intersect_fn_ = nullptr;
    OccludedFn occluded_fn_ = nullptr;
    CountedFn counted_fn_ = nullptr;
    IntersectFromFn intersect_from_fn_ = nullptr;
    OccludedFromFn occluded_from_fn_ = nullptr;
    PacketKernelSet packet_;  ///< the ISA's packet kernels for the triangle test (never null)
};

}  // namespace boxwood
