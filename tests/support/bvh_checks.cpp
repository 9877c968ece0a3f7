#include "bvh_checks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <functional>
#include <vector>

namespace boxwood::test {

namespace {
BBox box_of(const BvhNode& n) { return {{n.lo[0], n.lo[1], n.lo[2]}, {n.hi[0], n.hi[1], n.hi[2]}}; }

}  // namespace

void check_structure(const Bvh& bvh, std::span<const Triangle> input, int leaf_size, bool sah) {
    const auto& nodes = bvh.nodes();
    const AccelStats s = bvh.stats();
    std::size_t non_degenerate = 0;
    for (const auto& t : input) non_degenerate += !is_degenerate(t);
    EXPECT_EQ(s.triangles, input.size());
    EXPECT_EQ(s.degenerate, input.size() - non_degenerate);
    ASSERT_EQ(bvh.triangles().size(), non_degenerate);
    if (non_degenerate == 0) {
        EXPECT_TRUE(nodes.empty());
        EXPECT_EQ(s.sah_cost, 0.0);
        return;
    }
    std::vector<int> referenced(input.size(), 0);
    std::uint64_t leaves = 0, max_depth = 0, reached = 0;
    double cost = 0.0;
    const double root_area = box_of(nodes[0]).surface_area();
    std::function<void(std::uint32_t, std::uint64_t)> walk = [&](std::uint32_t i, std::uint64_t depth) {
        ASSERT_LT(i, nodes.size());
        const BvhNode& n = nodes[i];
        const BBox box = box_of(n);
        ++reached;
        max_depth = std::max(max_depth, depth);
        if (n.is_leaf()) {
            ++leaves;
            cost += box.surface_area() / root_area * n.count();
            // SAH builders may keep a larger leaf when no split is cheaper, up to 32 triangles.
            EXPECT_LE(n.count(), std::uint32_t(sah ? std::max(leaf_size, 32) : leaf_size)) << "leaf " << i;
            ASSERT_LE(n.index + n.count(), bvh.triangles().size());
            BBox tight;
            for (std::uint32_t k = n.index; k < n.index + n.count(); ++k) {
                const std::uint32_t prim = bvh.prim_ids()[k];
                ASSERT_LT(prim, input.size());
                referenced[prim]++;
                EXPECT_FALSE(is_degenerate(input[prim]));
                EXPECT_TRUE(box.contains(input[prim].bounds())) << "triangle " << prim << " outside leaf " << i;
                const Triangle& t = bvh.triangles()[k];
                EXPECT_TRUE(t.p0 == input[prim].p0 && t.p1 == input[prim].p1 && t.p2 == input[prim].p2);
                tight.extend(input[prim].bounds());
            }
            EXPECT_TRUE(tight.lo == box.lo && tight.hi == box.hi) << "leaf box not tight, node " << i;
            return;
        }
        cost += box.surface_area() / root_area;
        ASSERT_LT(n.index + 1, nodes.size());
        EXPECT_GT(n.index, i) << "children must come after their parent";
        EXPECT_EQ(n.index % 2, 0u) << "sibling pairs share a cache line";
        for (std::uint32_t c : {n.index, n.index + 1}) {
            EXPECT_TRUE(box.contains(box_of(nodes[c]))) << "child " << c << " outside parent " << i;
            walk(c, depth + 1);
        }
        // Parent box is the union of its children (tight).
        BBox u = merge(box_of(nodes[n.index]), box_of(nodes[n.index + 1]));
        EXPECT_TRUE(u.lo == box.lo && u.hi == box.hi) << "inner box not tight, node " << i;
    };
    walk(0, 0);
    for (std::size_t p = 0; p < input.size(); ++p)
        EXPECT_EQ(referenced[p], is_degenerate(input[p]) ? 0 : 1) << "triangle " << p;
    EXPECT_EQ(s.nodes, reached);
    EXPECT_EQ(nodes.size(), reached + (nodes.size() > 1 ? 1 : 0)) << "only the pad slot is unreachable";
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(nodes.data()) % 64, 0u);
    EXPECT_EQ(s.leaves, leaves);
    EXPECT_EQ(s.nodes, 2 * leaves - 1) << "a binary tree with no empty nodes";
    EXPECT_EQ(s.max_depth, max_depth);
    EXPECT_NEAR(s.sah_cost, cost, 1e-9 * cost);
    EXPECT_LT(max_depth, 128u);
    EXPECT_EQ(s.bytes, nodes.size() * 32 + bvh.triangles().size() * (sizeof(Triangle) + 4));
    EXPECT_GT(s.build_ms, 0.0);
}


}  // namespace boxwood::test
