#pragma once
/// \file bvh.h
/// Binary BVH: built by one of four top-down builders, flattened into 32-byte nodes, with the
/// triangles reordered into leaf order, traversed by an iterative or recursive kernel.
#include <vector>

#include "boxwood/accel/accel.h"
#include "boxwood/accel/bvh/bvh_node.h"
#include "boxwood/core/aligned_allocator.h"

namespace boxwood {

/// Node array: 64-byte aligned, and with sibling pairs starting at even indices (slot 1 is an
/// unused pad), so both children of a node share one cache line. resize() leaves nodes
/// unwritten: the build's parallel flatten writes each one (and zeroes the pad).
using BvhNodeArray = std::vector<BvhNode, AlignedAllocator<BvhNode, 64, false>>;

/// The BVHs' triangles in leaf order and their primitive ids: resize() leaves them unwritten
/// (AlignedAllocator with ValueInit false), so the build's parallel reorder is the first to
/// touch their pages, and big ones sit on huge pages (std::vector's serial zeroing pass, with a
/// page fault per 4 KiB, took 21 ms of the dragon's build on two threads).
using LeafTriangles = std::vector<Triangle, AlignedAllocator<Triangle, 64, false>>;
using LeafPrimIds = std::vector<std::uint32_t, AlignedAllocator<std::uint32_t, 64, false>>;

class Bvh final : public Accel {
public:
    /// Builds over `triangles` (degenerate ones are skipped and counted) with options.builder.
    Bvh(std::span<const Triangle> triangles, const BuildOptions& options);

    Hit intersect(const Ray& ray) const override { return intersect_fn_(*this, ray); }
    bool occluded(const Ray& ray) const override { return occluded_fn_(*this, ray); }
    Hit intersect_counted(const Ray& ray, TraversalCounters& counters) const override {
        return counted_fn_(*this, ray, counters);
    }
    AccelStats stats() const override { return stats_; }

    /// The flattened tree (root at index 0, index 1 a pad when the tree has children) and the
    /// triangles in leaf order, for inspection and structure checks. prim_ids()[i] is the
    /// primitive id of triangles()[i].
    const BvhNodeArray& nodes() const { return nodes_; }
    const LeafTriangles& triangles() const { return triangles_; }
    const LeafPrimIds& prim_ids() const { return prim_ids_; }

    using IntersectFn = Hit (*)(const Bvh&, const Ray&);
    using OccludedFn = bool (*)(const Bvh&, const Ray&);
    using CountedFn = Hit (*)(const Bvh&, const Ray&, TraversalCounters&);

private:
    BvhNodeArray nodes_;
    LeafTriangles triangles_;
    LeafPrimIds prim_ids_;
    AccelStats stats_;
    // Chosen once at construction from kernel x order x triangle test: one indirect call per ray.
    IntersectFn intersect_fn_ = nullptr;
    OccludedFn occluded_fn_ = nullptr;
    CountedFn counted_fn_ = nullptr;
};

}  // namespace boxwood
